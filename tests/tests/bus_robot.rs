//! The simulated robot (`sim::node::robot`) over `memq://`, driven like real
//! hardware by a scripted controller in the test: setpoint pairs and gripper
//! commands in, joint and gripper states out, lockstep time.
//!
//! - A setpoint ramp on one joint is tracked and reported; the other arm holds;
//!   MODE_HOLD holds where the arm is (whatever positions it carries); states are
//!   stamped with the simulated clock.
//! - A gripper closing with nothing between the pads ends fully closed without an
//!   object; the command acts from the next period on.
//! - Truncated, foreign and invalid messages on the setpoint channels are counted
//!   and skipped; the next valid pair still advances the world.
//! - The same stream twice gives bit-identical joint states; another stream does not.

use std::sync::{Arc, Mutex};
use std::time::Duration;

use geometry::chair::{Chair, ChairKind};
use lcmtypes::channels::{self, channel};
use lcmtypes::transport::Lcm;
use lcmtypes::{GripperCommand, GripperState, JointSetpoint, JointState, Message};
use sim::node::robot::SIM_EPOCH_US;
use sim::node::{RobotEvent, RobotNode, RobotNodeConfig};
use sim::physics::cell::{Joints, RobotCell};
use sim::physics::chair_body::{ChairBody, ChairMass};
use sim::physics::lift::LiftConfig;

const PERIOD: f64 = 0.002;

fn home() -> [Joints; 2] {
    [control::cell::home(control::cell::ArmId::A), control::cell::home(control::cell::ArmId::B)]
}

#[derive(Default)]
struct Seen {
    joints: [Vec<JointState>; 2],
    grippers: [Vec<GripperState>; 2],
}

struct Rig {
    lcm: Lcm,
    robot: RobotNode,
    seen: Arc<Mutex<Seen>>,
    prefix: String,
}

fn rig(prefix: &str) -> Rig {
    let mut lcm = Lcm::new("memq://").unwrap();
    let chair = ChairBody::from_chair(&Chair::generate(ChairKind::Dining, 3), ChairMass::Total(6.0)).unwrap();
    let cell = RobotCell::new(&chair, home(), &LiftConfig::default()).unwrap();
    let config = RobotNodeConfig { prefix: prefix.into(), idle_period: None, ..Default::default() };
    let robot = RobotNode::new(&mut lcm, cell, chair, config).unwrap();
    let seen = Arc::new(Mutex::new(Seen::default()));
    for (g, arm) in ["a", "b"].iter().enumerate() {
        let s = Arc::clone(&seen);
        let ch = channels::arm_channel(channels::JOINT_STATE_A, arm).unwrap();
        lcm.subscribe::<JointState, _>(&channel(prefix, &ch), move |_, m| s.lock().unwrap().joints[g].push(m)).unwrap();
        let s = Arc::clone(&seen);
        let ch = channels::arm_channel(channels::GRIPPER_STATE_A, arm).unwrap();
        lcm.subscribe::<GripperState, _>(&channel(prefix, &ch), move |_, m| s.lock().unwrap().grippers[g].push(m)).unwrap();
    }
    Rig { lcm, robot, seen, prefix: prefix.into() }
}

impl Rig {
    fn setpoint_channel(&self, arm: &str) -> String {
        channel(&self.prefix, &channels::arm_channel(channels::JOINT_SETPOINT_A, arm).unwrap())
    }

    /// One pair as the controller sends it (a, then b), then the robot's round(s)
    /// until it advanced, then everything queued delivered to the watchers.
    fn pair(&mut self, seq: i64, mode: i8, q: [Joints; 2], qd: [Joints; 2]) {
        for (g, arm) in ["a", "b"].iter().enumerate() {
            let m = JointSetpoint {
                utime: 0,
                arm: arm.to_string(),
                sequence: seq,
                time: seq as f64 * PERIOD,
                period: PERIOD,
                mode,
                position: q[g],
                velocity: qd[g],
                acceleration: [0.0; 6],
            };
            self.lcm.publish(&self.setpoint_channel(arm), &m).unwrap();
        }
        let before = self.robot.stats().pairs;
        for _ in 0..10 {
            self.robot.step(&mut self.lcm, Duration::ZERO).unwrap();
            if self.robot.stats().pairs > before {
                break;
            }
        }
        assert_eq!(self.robot.stats().pairs, before + 1, "pair {seq} advanced the world");
        self.drain();
    }

    fn gripper(&mut self, arm: &str, action: i8) {
        let m = GripperCommand { utime: 0, arm: arm.into(), action, width: 0.0, speed: 0.1, force: 100.0 };
        self.lcm.publish(&channel(&self.prefix, &channels::arm_channel(channels::GRIPPER_COMMAND_A, arm).unwrap()), &m).unwrap();
    }

    fn drain(&mut self) {
        // the robot's own states (and anything else) still queued
        for _ in 0..100 {
            self.robot.step(&mut self.lcm, Duration::ZERO).unwrap();
            if !self.lcm.handle_timeout(Duration::ZERO).unwrap() {
                break;
            }
        }
    }
}

/// A ramp of `amp` rad on joint `joint` of arm a over 1 s, then 0.5 s at rest.
fn ramp(rig: &mut Rig, joint: usize, amp: f64, close_at: Option<i64>) -> Joints {
    let q0 = home();
    let mut goal = q0[0];
    for k in 0..750 {
        if close_at == Some(k) {
            rig.gripper("a", GripperCommand::ACTION_CLOSE);
        }
        let f = ((k + 1) as f64 * PERIOD).min(1.0);
        let mut q = q0;
        q[0][joint] += amp * f;
        let mut qd = [[0.0; 6]; 2];
        if k < 500 {
            qd[0][joint] = amp;
        }
        rig.pair(k, JointSetpoint::MODE_TRACK, q, qd);
        goal = q[0];
    }
    goal
}

#[test]
fn a_setpoint_ramp_is_tracked_reported_and_held() {
    let mut rig = rig("ROBOT1_");
    let goal = ramp(&mut rig, 1, 0.15, None);
    {
        let seen = rig.seen.lock().unwrap();
        assert_eq!(seen.joints[0].len(), 750, "one joint state per pair and arm");
        assert_eq!(seen.joints[1].len(), 750);
        assert_eq!(seen.grippers[0].len(), 750);
        // stamped with the simulated clock: epoch + (k + 1) periods
        for (k, s) in seen.joints[0].iter().enumerate() {
            assert_eq!(s.utime, SIM_EPOCH_US + (k as i64 + 1) * 2000, "state {k}");
            assert_eq!(s.arm, "a");
        }
        // tracked during the ramp (feed-forward velocity) and at the end
        let mid = &seen.joints[0][249];
        let want = home()[0][1] + 0.15 * 0.5;
        assert!((mid.position[1] - want).abs() < 0.01, "mid-ramp: {} vs {want}", mid.position[1]);
        assert!((mid.velocity[1] - 0.15).abs() < 0.05, "mid-ramp speed {}", mid.velocity[1]);
        let end = seen.joints[0].last().unwrap();
        assert!((end.position[1] - goal[1]).abs() < 3e-3, "end: {} vs {}", end.position[1], goal[1]);
        assert!(end.effort[1].abs() > 1.0, "the shoulder carries the arm: {} N m", end.effort[1]);
        let b = seen.joints[1].last().unwrap();
        for j in 0..6 {
            assert!((b.position[j] - home()[1][j]).abs() < 3e-3, "arm b holds joint {j}");
        }
    }
    let held = rig.seen.lock().unwrap().joints[0].last().unwrap().position;
    // MODE_HOLD: the values are ignored (zeros here), the arm stays where it is
    for k in 750..900 {
        rig.pair(k, JointSetpoint::MODE_HOLD, [[0.0; 6]; 2], [[0.0; 6]; 2]);
    }
    let events = rig.robot.take_events();
    assert!(events.iter().rev().take(150).all(|e| matches!(e, RobotEvent::Advanced { hold: true, .. })));
    let seen = rig.seen.lock().unwrap();
    let after = seen.joints[0].last().unwrap().position;
    for j in 0..6 {
        assert!((after[j] - held[j]).abs() < 3e-3, "held joint {j}: {} vs {}", after[j], held[j]);
    }
    assert!((rig.robot.cell().time() - 900.0 * PERIOD).abs() < 1e-9);
    assert_eq!(rig.robot.stats().bad_messages, 0);
    assert_eq!(rig.robot.stats().lost_setpoints, 0);
}

#[test]
fn a_gripper_closing_on_nothing_closes_fully_and_detects_no_object() {
    let mut rig = rig("ROBOT2_");
    let q = home();
    rig.pair(0, JointSetpoint::MODE_TRACK, q, [[0.0; 6]; 2]);
    let open = rig.seen.lock().unwrap().grippers[0][0].width;
    assert!(open > 0.13, "open at the start: {open}");
    rig.gripper("a", GripperCommand::ACTION_CLOSE);
    for k in 1..750 {
        rig.pair(k, JointSetpoint::MODE_TRACK, q, [[0.0; 6]; 2]);
    }
    let seen = rig.seen.lock().unwrap();
    // the command acted from the period after it: closing by the state after it
    assert!(seen.grippers[0][1].velocity < 0.0 || seen.grippers[0][2].velocity < 0.0, "closing: {:?}", &seen.grippers[0][1..3]);
    let end = seen.grippers[0].last().unwrap();
    assert!(end.width < 2e-3, "fully closed: {end:?}");
    // (`moving` is not asserted: the cell's pads jitter at their travel limit,
    // about 0.02 m/s, so a fully closed gripper can report moving)
    assert!(!end.object_detected, "{end:?}");
    assert!(seen.grippers[0].iter().all(|s| !s.object_detected), "never an object");
    let b = seen.grippers[1].last().unwrap();
    assert!((b.width - open).abs() < 1e-3, "arm b's gripper untouched: {b:?}");
    assert_eq!(rig.robot.stats().gripper_commands, 1);
}

#[test]
fn bad_messages_on_the_setpoint_channels_are_counted_and_skipped() {
    let mut rig = rig("ROBOT3_");
    let ch_a = rig.setpoint_channel("a");
    let ch_b = rig.setpoint_channel("b");
    let good = |arm: &str| JointSetpoint { arm: arm.into(), sequence: 0, period: PERIOD, mode: JointSetpoint::MODE_TRACK, ..Default::default() };
    // truncated: a valid setpoint cut short
    let bytes = good("a").encode();
    rig.lcm.publish_raw(&ch_a, &bytes[..bytes.len() / 2]).unwrap();
    // garbage
    rig.lcm.publish_raw(&ch_b, &[0xde, 0xad, 0xbe, 0xef]).unwrap();
    // a foreign type on the channel
    rig.lcm.publish(&ch_a, &GripperCommand { arm: "a".into(), ..Default::default() }).unwrap();
    // decodes, but wrong arm / non-finite / bad period / unknown mode
    rig.lcm.publish(&ch_a, &good("b")).unwrap();
    rig.lcm.publish(&ch_b, &JointSetpoint { position: [f64::NAN; 6], ..good("b") }).unwrap();
    rig.lcm.publish(&ch_a, &JointSetpoint { period: 0.0, ..good("a") }).unwrap();
    rig.lcm.publish(&ch_a, &JointSetpoint { mode: 7, ..good("a") }).unwrap();
    rig.drain();
    assert_eq!(rig.robot.stats().bad_messages, 7, "{:?}", rig.robot.last_error());
    assert_eq!(rig.robot.stats().pairs, 0);
    assert_eq!(rig.robot.cell().time(), 0.0, "nothing advanced the world");
    assert!(rig.robot.last_error().unwrap().contains("mode 7"), "{:?}", rig.robot.last_error());
    // still serving
    rig.pair(0, JointSetpoint::MODE_TRACK, home(), [[0.0; 6]; 2]);
    assert!((rig.robot.cell().time() - PERIOD).abs() < 1e-12);
    assert_eq!(rig.seen.lock().unwrap().joints[0].len(), 1);
}

fn run_stream(prefix: &str, amp: f64) -> Vec<JointState> {
    let mut rig = rig(prefix);
    ramp(&mut rig, 0, amp, Some(300));
    let seen = rig.seen.lock().unwrap();
    seen.joints[0].iter().chain(&seen.joints[1]).cloned().collect()
}

#[test]
fn the_same_stream_twice_gives_bit_identical_joint_states() {
    let a = run_stream("ROBOT4_", 0.2);
    let b = run_stream("ROBOT5_", 0.2);
    assert_eq!(a.len(), 1500);
    let bits = |s: &[JointState]| -> Vec<u64> {
        s.iter().flat_map(|m| m.position.iter().chain(&m.velocity).chain(&m.effort).map(|v| v.to_bits()).chain([m.utime as u64])).collect()
    };
    assert!(bits(&a) == bits(&b), "identical streams, identical states");
    let c = run_stream("ROBOT6_", 0.21);
    assert!(bits(&a) != bits(&c), "another stream, other states");
}
