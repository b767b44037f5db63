//! The fixed-rate loop of `chairlift-control run`.
//!
//! Wait for a ranked grasp set → plan the best plannable dual grasp from the
//! arms' measured joint states (pure planner) → stream it at the configured rate
//! through the stream core, feeding its watchdog with joint-state arrivals of
//! *both* arms and aborting on an episode status with outcome ABORTED → after the
//! goal (or a stop) keep publishing the hold setpoint until the next grasp set.
//! A message that does not decode or validate is logged and skipped.

use super::translate::{dual_grasp_poses, gripper_messages, joint_state, setpoint_messages};
use crate::cell::ArmId;
use crate::collision::Scene;
use crate::kinematics::Joints;
use crate::plan::{plan_dual, DualPlan, PlanConfig};
use lcmtypes::channels::{self, channel};
use lcmtypes::transport::{Lcm, UrlPolicy};
use lcmtypes::{DualGraspSet, EpisodeStatus, JointState};
use std::sync::{Arc, Mutex};
use std::time::{Duration, Instant, SystemTime, UNIX_EPOCH};
use stream_core::{StreamState, Streamer};

#[derive(Debug, Clone)]
pub struct RunOptions {
    pub url: Option<String>,
    pub prefix: String,
    pub plan: PlanConfig,
    /// Watchdog: stop when no joint state of both arms arrived for this long.
    pub watchdog: Duration,
    /// Exit after the first stream ends (goal or stop) plus `hold_after`.
    pub once: bool,
    pub hold_after: Duration,
    /// Exit after this long in any case.
    pub max_run: Option<Duration>,
}

#[derive(Debug, Default, Clone, serde::Serialize)]
pub struct RunSummary {
    pub grasp_sets: usize,
    pub plans: usize,
    pub plan_failures: usize,
    pub setpoints: u64,
    pub gripper_commands: usize,
    pub bad_messages: usize,
    pub stops: Vec<String>,
    pub goals_reached: usize,
}

#[derive(Default)]
struct Inbox {
    grasps: Option<DualGraspSet>,
    q: [Option<Joints>; 2],
    fresh: [bool; 2],
    abort: bool,
    bad: Vec<String>,
}

fn now_utime() -> i64 {
    SystemTime::now().duration_since(UNIX_EPOCH).map(|d| d.as_micros() as i64).unwrap_or(0)
}

/// Step "plan": the first grasp of the ranked set that plans.
fn plan_best(scene: &Scene, set: &DualGraspSet, cfg: &PlanConfig, log: &mut Vec<String>) -> Option<(usize, DualPlan)> {
    for (i, g) in set.grasps.iter().enumerate() {
        let (poses, named) = match dual_grasp_poses(g) {
            Ok(v) => v,
            Err(e) => {
                log.push(format!("grasp set entry {i}: {e}"));
                continue;
            }
        };
        match plan_dual(scene, &poses, named, cfg) {
            Ok(p) => return Some((i, p)),
            Err(e) => log.push(format!("grasp set entry {i}: {e}")),
        }
    }
    None
}

pub fn run(scene: &Scene, opts: &RunOptions) -> anyhow::Result<RunSummary> {
    let mut lcm = Lcm::from_url_or_env(opts.url.as_deref(), UrlPolicy::LocalOnly)?;
    let inbox = Arc::new(Mutex::new(Inbox::default()));
    let ch = |name: &str| channel(&opts.prefix, name);
    {
        let ib = inbox.clone();
        lcm.subscribe(&ch(channels::GRASPS), move |_, m: DualGraspSet| ib.lock().unwrap().grasps = Some(m))?;
    }
    for name in [channels::JOINT_STATE_A, channels::JOINT_STATE_B] {
        let ib = inbox.clone();
        lcm.subscribe(&ch(name), move |c, m: JointState| {
            let mut ib = ib.lock().unwrap();
            match joint_state(&m) {
                Ok((arm, q)) => {
                    let i = if arm == ArmId::A { 0 } else { 1 };
                    ib.q[i] = Some(q);
                    ib.fresh[i] = true;
                }
                Err(e) => ib.bad.push(format!("{c}: {e}")),
            }
        })?;
    }
    {
        let ib = inbox.clone();
        lcm.subscribe(&ch(channels::EPISODE_STATUS), move |_, m: EpisodeStatus| {
            if m.outcome == EpisodeStatus::OUTCOME_ABORTED {
                ib.lock().unwrap().abort = true;
            }
        })?;
    }
    let period = 1.0 / opts.plan.rate_hz;
    let watchdog_ticks = (opts.watchdog.as_secs_f64() / period).ceil() as u64;
    let mut summary = RunSummary::default();
    let mut streamer: Option<Streamer<12, 32, 8>> = None;
    let mut ended_at: Option<Instant> = None;
    let mut seq_base = 0u64;
    let t_start = Instant::now();
    let mut stream_start = Instant::now();
    let mut log = Vec::new();
    loop {
        if opts.max_run.is_some_and(|m| t_start.elapsed() >= m) {
            break;
        }
        if opts.once && ended_at.is_some_and(|t| t.elapsed() >= opts.hold_after) {
            break;
        }
        // Wait for the next tick (or, without a stream, for messages).
        let next_tick = match &streamer {
            Some(s) => stream_start + Duration::from_secs_f64((s.seq() - seq_base) as f64 * period),
            None => Instant::now() + Duration::from_millis(20),
        };
        loop {
            let now = Instant::now();
            let wait = next_tick.saturating_duration_since(now);
            match lcm.handle_timeout(wait) {
                Ok(_) => {}
                Err(e) => {
                    summary.bad_messages += 1;
                    eprintln!("chairlift-control run: bad message: {e:#}");
                }
            }
            if Instant::now() >= next_tick {
                break;
            }
        }
        let mut ib = inbox.lock().unwrap();
        for b in ib.bad.drain(..) {
            summary.bad_messages += 1;
            eprintln!("chairlift-control run: bad message: {b}");
        }
        // A new grasp set: (re)plan from where the arms are.
        if let Some(set) = ib.grasps.take() {
            summary.grasp_sets += 1;
            let mut cfg = opts.plan;
            if let [Some(a), Some(b)] = ib.q {
                cfg.start = Some([a, b]);
            }
            drop(ib);
            match plan_best(scene, &set, &cfg, &mut log) {
                Some((i, plan)) => {
                    summary.plans += 1;
                    let mut sel = set.grasps[i].clone();
                    sel.utime = now_utime();
                    sel.q_reach = plan.reach.q_reach;
                    sel.reachable = true;
                    lcm.publish(&ch(channels::GRASP_SELECTED), &sel)?;
                    eprintln!("chairlift-control run: streaming grasp {i} ({:.2} s)", plan.trajectory.duration());
                    streamer = Streamer::new(*plan.trajectory, watchdog_ticks);
                    if let Some(s) = &mut streamer {
                        s.joint_state_received();
                        seq_base = s.seq();
                    }
                    stream_start = Instant::now();
                    ended_at = None;
                }
                None => {
                    summary.plan_failures += 1;
                    for l in log.drain(..) {
                        eprintln!("chairlift-control run: {l}");
                    }
                    if opts.once {
                        break;
                    }
                }
            }
            continue;
        }
        let Some(s) = &mut streamer else { continue };
        let before = s.state();
        if ib.fresh[0] && ib.fresh[1] {
            s.joint_state_received();
            ib.fresh = [false, false];
        }
        if std::mem::take(&mut ib.abort) {
            s.abort();
        }
        drop(ib);
        let sp = s.next_setpoint();
        let utime = now_utime();
        for m in setpoint_messages(&sp, utime, period) {
            let name = if m.arm == "a" { channels::JOINT_SETPOINT_A } else { channels::JOINT_SETPOINT_B };
            lcm.publish(&ch(name), &m)?;
        }
        summary.setpoints += 1;
        for g in gripper_messages(sp.event, utime) {
            let name = if g.arm == "a" { channels::GRIPPER_COMMAND_A } else { channels::GRIPPER_COMMAND_B };
            lcm.publish(&ch(name), &g)?;
            summary.gripper_commands += 1;
        }
        if before != sp.state {
            match sp.state {
                StreamState::Done => {
                    summary.goals_reached += 1;
                    ended_at = Some(Instant::now());
                }
                StreamState::Stopping(r) | StreamState::Holding(r) => {
                    if before == StreamState::Running {
                        summary.stops.push(format!("{r:?}"));
                        eprintln!("chairlift-control run: stopping ({r:?}) at t = {:.3} s", sp.t);
                    }
                    if matches!(sp.state, StreamState::Holding(_)) {
                        ended_at = Some(Instant::now());
                    }
                }
                StreamState::Running => {}
            }
        }
    }
    Ok(summary)
}
