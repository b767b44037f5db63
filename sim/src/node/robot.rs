//! The simulated robot on the bus: both UR10 arms with their 2F-140 grippers
//! ([`RobotCell`]) driven and read exactly like the real hardware.
//!
//! In: `joint_setpoint_t` on `CHAIRLIFT_JOINT_SETPOINT_A/B` and
//! `gripper_command_t` on `CHAIRLIFT_GRIPPER_COMMAND_A/B`. Out: `joint_state_t`
//! on `CHAIRLIFT_JOINT_STATE_A/B` and `gripper_state_t` on
//! `CHAIRLIFT_GRIPPER_STATE_A/B`. Nothing else: the chair's pose (ground truth)
//! is only handed to the episode monitor in this process, never published.
//!
//! # Time: lockstep with the setpoint stream (decision)
//!
//! Simulated time advances only with the setpoint stream, so a run is
//! deterministic whatever the wall clock does (a loaded machine, a slow render):
//!
//! - Setpoints of arm a and arm b with the same `sequence` form a pair. When a
//!   pair is complete, both servo targets are set (position + velocity
//!   feed-forward; `MODE_HOLD` holds the position measured when the hold began)
//!   and the cell is stepped `round(period / dt)` times (`period` of the
//!   setpoint, cell `dt` 1 ms), times the sequence gap if setpoints were lost
//!   (so simulated time stays stream time; a sequence that goes back starts a new
//!   stream). Then both joint states and both gripper states are published,
//!   stamped with the simulated clock: `epoch_us` + simulated time (µs).
//! - A gripper command applies at the step boundary where it arrives: messages
//!   are handled strictly in arrival order, a pair is stepped as soon as it is
//!   complete, so a command the controller sends after the setpoints of tick k
//!   acts from tick k + 1 on, every time.
//! - With no setpoints arriving, the world is at rest and is **not** stepped
//!   (nothing moves it but the controller; stepping it on the wall clock would
//!   make results depend on timing). The states are still published about every
//!   `idle_period` of wall clock (125 Hz by default), as a real robot reports
//!   while idle, with an unchanged `utime` (the simulated clock stands still).
//! - [`RobotNode::set_free_run`] is the one exception, for the end of an episode:
//!   the controller has reached its goal and may stop streaming, while a real arm
//!   keeps holding its last setpoint as time goes on. With free run on, a step
//!   that found no setpoint pair advances one period holding the last targets.
//!   Because the targets are then constant (the goal, zero velocity), the physics
//!   is the same whether a period was driven by a setpoint or by free run.
//!
//! # Bad input
//!
//! A message that does not decode (truncated, foreign type), names the other arm
//! than its channel, holds a non-finite number, an unknown mode or action, or a
//! period outside (0, 1] s is logged on stderr, counted and skipped; the node keeps
//! serving. Gripper speed and force outside the 2F-140's ranges (0.03–0.25 m/s,
//! 10–125 N) are clamped, as the gripper does. `ACTION_MOVE` to fully open or fully
//! closed is an open or a close; to a width in between the cell cannot do it
//! (no position mode for the pads): logged, counted as unsupported, ignored.

#![allow(non_snake_case)]

use std::collections::VecDeque;
use std::sync::{Arc, Mutex};
use std::time::{Duration, Instant};

use lcmtypes::channels::{self, channel};
use lcmtypes::transport::{error_chain, BusError, Lcm, Publisher};
use lcmtypes::{GripperCommand, GripperState, JointSetpoint, JointState};

use crate::physics::cell::{GripperAction, GripperReading, JointReading, Joints, RobotCell, ARMS};
use crate::physics::chair_body::ChairBody;
use crate::physics::PhysicsError;

/// Default epoch of the simulated clock: 2026-01-01T00:00:00Z, µs since the Unix epoch.
pub const SIM_EPOCH_US: i64 = 1_767_225_600_000_000;
/// Default wall-clock period of the idle state reports (125 Hz).
pub const IDLE_PERIOD: Duration = Duration::from_millis(8);
/// 2F-140 ranges (gripper_command_t).
const SPEED_RANGE: (f64, f64) = (0.03, 0.25);
const FORCE_RANGE: (f64, f64) = (10.0, 125.0);
/// Largest sequence gap made up for (a bigger jump is taken as a new stream).
const MAX_GAP: i64 = 100;

/// Settings of the node.
#[derive(Debug, Clone)]
pub struct RobotNodeConfig {
    pub prefix: String,
    /// Simulated time 0 as a `utime` (µs).
    pub epoch_us: i64,
    /// Wall-clock period of the state reports while no setpoints arrive; `None` = never.
    pub idle_period: Option<Duration>,
}

impl Default for RobotNodeConfig {
    fn default() -> Self {
        RobotNodeConfig { prefix: String::new(), epoch_us: SIM_EPOCH_US, idle_period: Some(IDLE_PERIOD) }
    }
}

#[derive(Debug, thiserror::Error)]
pub enum RobotNodeError {
    #[error(transparent)]
    Bus(#[from] BusError),
    #[error("physics: {0}")]
    Physics(#[from] PhysicsError),
}

/// Counters, for logs and tests.
#[derive(Debug, Clone, Default, PartialEq, Eq)]
pub struct RobotStats {
    pub setpoints: u64,
    /// Complete pairs stepped.
    pub pairs: u64,
    /// Setpoints missing from the stream (sequence gaps) and setpoints replaced
    /// before their partner came.
    pub lost_setpoints: u64,
    pub gripper_commands: u64,
    pub bad_messages: u64,
    pub unsupported_commands: u64,
    /// Periods advanced by free run.
    pub free_run_periods: u64,
    /// State reports (one = both arms' joint and gripper states).
    pub reports: u64,
}

/// What happened in a step, in order.
#[derive(Debug, Clone, PartialEq)]
pub enum RobotEvent {
    /// The world advanced by one setpoint pair (or a free-run period).
    Advanced {
        /// Sequence of the pair (`None` for free run).
        sequence: Option<i64>,
        /// Simulated time after the advance (s).
        sim_time: f64,
        /// Both setpoints equal the previous pair's positions with zero velocity.
        stationary: bool,
        /// Either arm's setpoint said MODE_HOLD.
        hold: bool,
    },
    /// A gripper command was applied (arm index 0 = a, 1 = b).
    Gripper { arm: usize, action: GripperAction },
}

/// What the robot would measure plus the ground truth the monitor judges by.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RobotObservation {
    pub sim_time: f64,
    pub joints: [JointReading; 2],
    pub grippers: [GripperReading; 2],
    /// Rise of the chair's lowest point above where it started (m), ground truth.
    pub chair_rise: f64,
    /// Height of each TCP (m), ground truth.
    pub tcp_z: [f64; 2],
}

enum Input {
    Setpoint(usize, JointSetpoint),
    Gripper(usize, GripperCommand),
}

type Inbox = Arc<Mutex<VecDeque<Input>>>;

pub struct RobotNode {
    cell: RobotCell,
    chair: ChairBody,
    lowest_z0: f64,
    config: RobotNodeConfig,
    publisher: Publisher,
    inbox: Inbox,
    setpoint_channels: [String; 2],
    command_channels: [String; 2],
    state_channels: [String; 2],
    gripper_channels: [String; 2],
    pending: [Option<JointSetpoint>; 2],
    last_sequence: Option<i64>,
    last_positions: Option<[Joints; 2]>,
    /// Target while holding (set when MODE_HOLD begins), per arm.
    holding: [Option<Joints>; 2],
    last_period: f64,
    free_run: bool,
    last_report: Option<Instant>,
    stats: RobotStats,
    events: Vec<RobotEvent>,
    last_error: Option<String>,
}

impl RobotNode {
    /// The node over `cell` (already built: chair, arms at their start), subscribed
    /// on `lcm` to both setpoint and both gripper command channels.
    pub fn new(lcm: &mut Lcm, cell: RobotCell, chair: ChairBody, config: RobotNodeConfig) -> Result<Self, RobotNodeError> {
        let ch = |base: &str| -> [String; 2] {
            ARMS.map(|a| channel(&config.prefix, &channels::arm_channel(base, &a.to_string()).expect("arm channel names")))
        };
        let setpoint_channels = ch(channels::JOINT_SETPOINT_A);
        let command_channels = ch(channels::GRIPPER_COMMAND_A);
        let inbox: Inbox = Arc::default();
        for arm in 0..2 {
            let ib = Arc::clone(&inbox);
            lcm.subscribe::<JointSetpoint, _>(&setpoint_channels[arm], move |_, m| {
                ib.lock().unwrap_or_else(|e| e.into_inner()).push_back(Input::Setpoint(arm, m))
            })?;
            let ib = Arc::clone(&inbox);
            lcm.subscribe::<GripperCommand, _>(&command_channels[arm], move |_, m| {
                ib.lock().unwrap_or_else(|e| e.into_inner()).push_back(Input::Gripper(arm, m))
            })?;
        }
        let lowest_z0 = chair.lowest_z(&cell.chair_pose()?);
        let last_period = 8.0 * cell.dt();
        Ok(RobotNode {
            state_channels: ch(channels::JOINT_STATE_A),
            gripper_channels: ch(channels::GRIPPER_STATE_A),
            setpoint_channels,
            command_channels,
            publisher: lcm.publisher(),
            inbox,
            cell,
            chair,
            lowest_z0,
            config,
            pending: [None, None],
            last_sequence: None,
            last_positions: None,
            holding: [None, None],
            last_period,
            free_run: false,
            last_report: None,
            stats: RobotStats::default(),
            events: Vec::new(),
            last_error: None,
        })
    }

    pub fn stats(&self) -> &RobotStats {
        &self.stats
    }

    pub fn cell(&self) -> &RobotCell {
        &self.cell
    }

    /// The last problem logged, if any.
    pub fn last_error(&self) -> Option<&str> {
        self.last_error.as_deref()
    }

    /// Events since the last call, oldest first.
    pub fn take_events(&mut self) -> Vec<RobotEvent> {
        std::mem::take(&mut self.events)
    }

    /// Advance on its own while no setpoints come (see the module docs).
    pub fn set_free_run(&mut self, on: bool) {
        self.free_run = on;
    }

    /// Simulated clock as a utime (µs).
    pub fn sim_utime(&self) -> i64 {
        self.config.epoch_us + (self.cell.time() * 1e6).round() as i64
    }

    /// Current readings and ground truth.
    pub fn observe(&self) -> Result<RobotObservation, RobotNodeError> {
        let j = [self.cell.joint_state(0)?, self.cell.joint_state(1)?];
        let g = [self.cell.gripper_state(0)?, self.cell.gripper_state(1)?];
        let chair_rise = self.chair.lowest_z(&self.cell.chair_pose()?) - self.lowest_z0;
        let tcp_z = [self.cell.tcp_pose(0)?.translation.z, self.cell.tcp_pose(1)?.translation.z];
        Ok(RobotObservation { sim_time: self.cell.time(), joints: j, grippers: g, chair_rise, tcp_z })
    }

    fn log(&mut self, message: String) {
        eprintln!("{}: {message}", super::depth_publisher::PROCESS_NAME);
        self.last_error = Some(message);
    }

    fn bad(&mut self, message: String) {
        self.stats.bad_messages += 1;
        self.log(format!("ignoring a message: {message}"));
    }

    /// One round: handle the bus for up to `timeout` (messages acted on in arrival
    /// order, until one setpoint pair has advanced the world or nothing more comes
    /// within `timeout`), then a free-run period if on and nothing advanced, then
    /// the idle report if due. Only a failure to publish or of the physics is an
    /// error; bad messages are logged and counted.
    pub fn step(&mut self, lcm: &mut Lcm, timeout: Duration) -> Result<(), RobotNodeError> {
        let deadline = Instant::now() + timeout;
        let pairs_before = self.stats.pairs;
        // At most one pair per round (the rest stays queued for the next round), so
        // whoever reads the cell after a round sees every period's end state.
        for _ in 0..512 {
            let left = deadline.saturating_duration_since(Instant::now());
            match lcm.handle_timeout(left) {
                Ok(true) => {
                    self.process_inbox()?;
                    if self.stats.pairs > pairs_before {
                        break;
                    }
                }
                Ok(false) => break,
                Err(e @ (BusError::Decode { .. } | BusError::HandlerPanic { .. })) => self.bad(error_chain(&e)),
                Err(e) => return Err(e.into()),
            }
        }
        self.process_inbox()?;
        if self.free_run && self.stats.pairs == pairs_before {
            self.advance(self.steps_for(self.last_period), None, false, false)?;
            self.stats.free_run_periods += 1;
        }
        if let Some(p) = self.config.idle_period {
            if self.last_report.is_none_or(|t| t.elapsed() >= p) {
                self.report()?;
            }
        }
        Ok(())
    }

    fn process_inbox(&mut self) -> Result<(), RobotNodeError> {
        loop {
            let next = self.inbox.lock().unwrap_or_else(|e| e.into_inner()).pop_front();
            match next {
                None => return Ok(()),
                Some(Input::Setpoint(arm, m)) => self.on_setpoint(arm, m)?,
                Some(Input::Gripper(arm, m)) => self.on_gripper(arm, &m),
            }
        }
    }

    /// One decoded setpoint from arm `arm`'s channel.
    pub fn on_setpoint(&mut self, arm: usize, m: JointSetpoint) -> Result<(), RobotNodeError> {
        if let Err(problem) = check_setpoint(arm, &m) {
            self.bad(format!("{}: {problem}", self.setpoint_channels[arm]));
            return Ok(());
        }
        self.stats.setpoints += 1;
        if self.pending[arm].replace(m).is_some() {
            self.stats.lost_setpoints += 1;
        }
        let complete = matches!(&self.pending, [Some(a), Some(b)] if a.sequence == b.sequence);
        if !complete {
            return Ok(());
        }
        let [Some(a), Some(b)] = std::mem::take(&mut self.pending) else { return Ok(()) };
        self.on_pair(&a, &b)
    }

    fn on_pair(&mut self, a: &JointSetpoint, b: &JointSetpoint) -> Result<(), RobotNodeError> {
        self.stats.pairs += 1;
        let seq = a.sequence;
        let gap = match self.last_sequence {
            Some(l) if seq > l && seq - l <= MAX_GAP => seq - l,
            _ => 1,
        };
        self.stats.lost_setpoints += 2 * (gap - 1) as u64;
        self.last_sequence = Some(seq);
        if a.period != b.period {
            self.log(format!("setpoint pair {seq}: periods differ (a {} s, b {} s); stepping arm a's", a.period, b.period));
        }
        let mut hold = false;
        for (g, m) in [a, b].into_iter().enumerate() {
            if m.mode == JointSetpoint::MODE_HOLD {
                hold = true;
                let q = match self.holding[g] {
                    Some(q) => q,
                    None => {
                        let q = self.cell.joint_state(g)?.position;
                        self.holding[g] = Some(q);
                        q
                    }
                };
                self.cell.set_joint_target(g, &q, &[0.0; 6]);
            } else {
                self.holding[g] = None;
                self.cell.set_joint_target(g, &m.position, &m.velocity);
            }
        }
        let positions = [a.position, b.position];
        let still = a.velocity.iter().chain(&b.velocity).all(|v| *v == 0.0);
        let stationary = still && self.last_positions == Some(positions);
        self.last_positions = Some(positions);
        self.last_period = a.period;
        let steps = self.steps_for(a.period) * gap as u64;
        self.advance(steps, Some(seq), stationary, hold)
    }

    fn steps_for(&self, period: f64) -> u64 {
        ((period / self.cell.dt()).round() as u64).max(1)
    }

    fn advance(&mut self, steps: u64, sequence: Option<i64>, stationary: bool, hold: bool) -> Result<(), RobotNodeError> {
        for _ in 0..steps {
            self.cell.step()?;
        }
        self.events.push(RobotEvent::Advanced { sequence, sim_time: self.cell.time(), stationary, hold });
        self.report()
    }

    /// One decoded gripper command from arm `arm`'s channel.
    pub fn on_gripper(&mut self, arm: usize, m: &GripperCommand) {
        let action = match gripper_action(arm, m, self.cell.gripper_model().hand.max_opening) {
            Ok(Some(a)) => a,
            Ok(None) => {
                self.stats.unsupported_commands += 1;
                self.log(format!(
                    "{}: ACTION_MOVE to width {} m is not supported by the simulated gripper (only fully open or closed); ignored",
                    self.command_channels[arm], m.width
                ));
                return;
            }
            Err(problem) => {
                self.bad(format!("{}: {problem}", self.command_channels[arm]));
                return;
            }
        };
        self.stats.gripper_commands += 1;
        self.cell.set_gripper(arm, action);
        self.events.push(RobotEvent::Gripper { arm, action });
    }

    /// Publishes both arms' joint and gripper states at the simulated clock.
    pub fn report(&mut self) -> Result<(), RobotNodeError> {
        let utime = self.sim_utime();
        for (g, name) in ARMS.iter().enumerate() {
            let arm = name.to_string();
            let j = self.cell.joint_state(g)?;
            let js = JointState { utime, arm: arm.clone(), position: j.position, velocity: j.velocity, effort: j.effort };
            self.publisher.publish(&self.state_channels[g], &js)?;
            let r = self.cell.gripper_state(g)?;
            let gs = GripperState {
                utime,
                arm,
                width: r.width,
                velocity: r.velocity,
                force: r.force,
                moving: r.moving,
                object_detected: r.object_detected,
            };
            self.publisher.publish(&self.gripper_channels[g], &gs)?;
        }
        self.stats.reports += 1;
        self.last_report = Some(Instant::now());
        Ok(())
    }
}

/// Why a setpoint on arm `arm`'s channel is refused, if it is.
fn check_setpoint(arm: usize, m: &JointSetpoint) -> Result<(), String> {
    let name = ARMS[arm].to_string();
    if m.arm != name {
        return Err(format!("setpoint for arm {:?} on arm {name}'s channel", m.arm));
    }
    if m.sequence < 0 {
        return Err(format!("negative sequence {}", m.sequence));
    }
    if !(m.period.is_finite() && m.period > 0.0 && m.period <= 1.0) {
        return Err(format!("period {} s: must be in (0, 1]", m.period));
    }
    if m.mode != JointSetpoint::MODE_HOLD && m.mode != JointSetpoint::MODE_TRACK {
        return Err(format!("unknown mode {}", m.mode));
    }
    if m.mode == JointSetpoint::MODE_TRACK && !m.position.iter().chain(&m.velocity).chain(&m.acceleration).all(|v| v.is_finite()) {
        return Err(format!("sequence {}: non-finite position, velocity or acceleration", m.sequence));
    }
    if !m.time.is_finite() {
        return Err(format!("sequence {}: non-finite time", m.sequence));
    }
    Ok(())
}

/// The cell's action for a command, `Ok(None)` for an unsupported intermediate move.
fn gripper_action(arm: usize, m: &GripperCommand, max_opening: f64) -> Result<Option<GripperAction>, String> {
    let name = ARMS[arm].to_string();
    if m.arm != name {
        return Err(format!("gripper command for arm {:?} on arm {name}'s channel", m.arm));
    }
    if !(m.speed.is_finite() && m.force.is_finite() && m.width.is_finite()) {
        return Err("non-finite width, speed or force".into());
    }
    let speed = m.speed.clamp(SPEED_RANGE.0, SPEED_RANGE.1);
    let force = m.force.clamp(FORCE_RANGE.0, FORCE_RANGE.1);
    Ok(Some(match m.action {
        GripperCommand::ACTION_STOP => GripperAction::Stop,
        GripperCommand::ACTION_CLOSE => GripperAction::Close { speed, force },
        GripperCommand::ACTION_OPEN => GripperAction::Open { speed },
        GripperCommand::ACTION_MOVE if m.width >= max_opening - 1e-3 => GripperAction::Open { speed },
        GripperCommand::ACTION_MOVE if m.width <= 1e-3 => GripperAction::Close { speed, force },
        GripperCommand::ACTION_MOVE => return Ok(None),
        other => return Err(format!("unknown action {other}")),
    }))
}


#[cfg(test)]
mod tests {
    use super::*;
    use crate::physics::chair_body::ChairMass;
    use crate::physics::lift::LiftConfig;
    use geometry::chair::{Chair, ChairKind};

    fn home() -> [Joints; 2] {
        [control::cell::home(control::cell::ArmId::A), control::cell::home(control::cell::ArmId::B)]
    }

    fn node(lcm: &mut Lcm, prefix: &str) -> RobotNode {
        let chair = ChairBody::from_chair(&Chair::generate(ChairKind::Dining, 3), ChairMass::Total(6.0)).unwrap();
        let cell = RobotCell::new(&chair, home(), &LiftConfig::default()).unwrap();
        let config = RobotNodeConfig { prefix: prefix.into(), idle_period: None, ..Default::default() };
        RobotNode::new(lcm, cell, chair, config).unwrap()
    }

    fn setpoint(arm: &str, seq: i64, q: Joints) -> JointSetpoint {
        JointSetpoint { arm: arm.into(), sequence: seq, period: 0.002, time: seq as f64 * 0.002, mode: JointSetpoint::MODE_TRACK, position: q, ..Default::default() }
    }

    #[test]
    fn a_pair_advances_by_its_period_and_a_half_pair_does_not() {
        let mut lcm = Lcm::new("memq://").unwrap();
        let mut n = node(&mut lcm, "");
        let q = home();
        n.on_setpoint(0, setpoint("a", 0, q[0])).unwrap();
        assert_eq!(n.cell().time(), 0.0, "arm b's setpoint 0 has not come");
        n.on_setpoint(1, setpoint("b", 0, q[1])).unwrap();
        assert!((n.cell().time() - 0.002).abs() < 1e-12);
        // lost setpoints (sequence 1, 2): made up so simulated time stays stream time
        n.on_setpoint(0, setpoint("a", 3, q[0])).unwrap();
        n.on_setpoint(1, setpoint("b", 3, q[1])).unwrap();
        assert!((n.cell().time() - 0.008).abs() < 1e-12);
        assert_eq!(n.stats().lost_setpoints, 4);
        // repeated equal positions at rest are stationary
        let ev = n.take_events();
        assert!(matches!(ev[1], RobotEvent::Advanced { sequence: Some(3), stationary: true, hold: false, .. }), "{ev:?}");
        // a setpoint naming the other arm is refused
        n.on_setpoint(0, setpoint("b", 4, q[0])).unwrap();
        assert_eq!(n.stats().bad_messages, 1);
        assert_eq!(n.stats().pairs, 2);
    }

    #[test]
    fn gripper_commands_are_validated_and_clamped() {
        let cmd = |arm: &str, action, width, speed, force| GripperCommand { arm: arm.into(), action, width, speed, force, utime: 0 };
        let c = gripper_action(0, &cmd("a", GripperCommand::ACTION_CLOSE, 0.0, 5.0, 500.0), 0.14).unwrap();
        assert_eq!(c, Some(GripperAction::Close { speed: 0.25, force: 125.0 }));
        assert_eq!(gripper_action(1, &cmd("b", GripperCommand::ACTION_MOVE, 0.14, 0.1, 50.0), 0.14).unwrap(), Some(GripperAction::Open { speed: 0.1 }));
        assert_eq!(gripper_action(1, &cmd("b", GripperCommand::ACTION_MOVE, 0.07, 0.1, 50.0), 0.14).unwrap(), None);
        assert!(gripper_action(0, &cmd("b", GripperCommand::ACTION_OPEN, 0.0, 0.1, 50.0), 0.14).unwrap_err().contains("arm \"b\""));
        assert!(gripper_action(0, &cmd("a", 9, 0.0, 0.1, 50.0), 0.14).unwrap_err().contains("unknown action 9"));
        assert!(gripper_action(0, &cmd("a", GripperCommand::ACTION_OPEN, 0.0, f64::NAN, 50.0), 0.14).is_err());
    }
}
