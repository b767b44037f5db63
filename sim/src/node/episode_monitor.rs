//! The episode state machine of `chairlift-sim run --episode`: pure, fed with
//! what the simulator observes on the bus and in its own robot cell, and the
//! clock; it returns the stage changes. No bus, no physics: tested alone.
//!
//! Stages, in order, each with what completes it:
//!
//! | stage | completes when | default timeout (wall s) |
//! |---|---|---|
//! | `wait` | a heartbeat of every process in `wait_for` arrived | 30 |
//! | `sense` | the first depth frame pair is out | 10 |
//! | `segment` | a `CHAIRLIFT_CLOUD_CHAIR` arrived (perception's SEGMENT failures are kept for the reason) | 30 |
//! | `detect` | a `CHAIRLIFT_GRASPS` set arrived; an empty one, or a DETECT status with outcome FAILURE, fails | 30 |
//! | `plan` | the controller's `CHAIRLIFT_GRASP_SELECTED` arrived | 30 |
//! | `approach` | a gripper CLOSE command arrived | 60 |
//! | `grasp` | the controller's grasp check passed (both grippers hold, widths as expected) | 30 |
//! | `lift` | the controller's lift-off check passed, then the setpoint stream reached its goal: stationary setpoints after it moved again | 60 |
//! | `hold` | `hold_seconds` (2 s) of simulated time after the states became steady (joint speeds < 0.02 rad/s) past the goal | 30 |
//!
//! The timeouts are wall-clock seconds (so a process that died ends the episode
//! even though simulated time then stands still), generous for a loaded machine,
//! all scaled by `--stage-timeout-scale`. In `approach`, `grasp` and `lift`, a
//! `MODE_HOLD` setpoint (the controller stopped: watchdog or abort) fails the
//! episode. Facts are remembered as they come, so events that arrive before their
//! stage (a grasp set handled in the same round as the cloud) still count.
//! After `hold` the episode is over (`next = Done`): the caller computes the
//! verdict.
//!
//! Retries: the controller decides (`control::attempt`) and says so in
//! `episode_status_t` messages (episode id `chairlift-control`,
//! [`MonitorEvent::Attempt`]). An attempt that ended with another grasp to
//! come ends the running stage with [`StageResult::Next`] and the monitor goes
//! back to `approach`; a controller that gave up fails the running stage with
//! its reason.

use std::collections::BTreeSet;

/// Stages of an episode, in order.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord)]
pub enum Stage {
    Wait,
    Sense,
    Segment,
    Detect,
    Plan,
    Approach,
    Grasp,
    Lift,
    Hold,
    Done,
}

impl Stage {
    /// Every stage that has a completion condition, in order.
    pub const TIMED: [Stage; 9] =
        [Stage::Wait, Stage::Sense, Stage::Segment, Stage::Detect, Stage::Plan, Stage::Approach, Stage::Grasp, Stage::Lift, Stage::Hold];

    pub fn name(self) -> &'static str {
        match self {
            Stage::Wait => "wait",
            Stage::Sense => "sense",
            Stage::Segment => "segment",
            Stage::Detect => "detect",
            Stage::Plan => "plan",
            Stage::Approach => "approach",
            Stage::Grasp => "grasp",
            Stage::Lift => "lift",
            Stage::Hold => "hold",
            Stage::Done => "done",
        }
    }

    /// `episode_status_t.stage` (`wait` is `STAGE_IDLE`).
    pub fn status_code(self) -> i8 {
        use lcmtypes::EpisodeStatus as S;
        match self {
            Stage::Wait => S::STAGE_IDLE,
            Stage::Sense => S::STAGE_SENSE,
            Stage::Segment => S::STAGE_SEGMENT,
            Stage::Detect => S::STAGE_DETECT,
            Stage::Plan => S::STAGE_PLAN,
            Stage::Approach => S::STAGE_APPROACH,
            Stage::Grasp => S::STAGE_GRASP,
            Stage::Lift => S::STAGE_LIFT,
            Stage::Hold => S::STAGE_HOLD,
            Stage::Done => S::STAGE_DONE,
        }
    }

    fn index(self) -> usize {
        self as usize
    }

    fn next(self) -> Stage {
        match self {
            Stage::Wait => Stage::Sense,
            Stage::Sense => Stage::Segment,
            Stage::Segment => Stage::Detect,
            Stage::Detect => Stage::Plan,
            Stage::Plan => Stage::Approach,
            Stage::Approach => Stage::Grasp,
            Stage::Grasp => Stage::Lift,
            Stage::Lift => Stage::Hold,
            Stage::Hold | Stage::Done => Stage::Done,
        }
    }
}

/// Settings of the monitor.
#[derive(Debug, Clone, PartialEq)]
pub struct MonitorConfig {
    /// Process names whose heartbeats `wait` waits for.
    pub wait_for: Vec<String>,
    /// Wall-clock timeout of each stage in [`Stage::TIMED`] order (s).
    pub timeouts: [f64; 9],
    /// Simulated seconds the chair must be held after the states are steady.
    pub hold_seconds: f64,
    /// Joint speed (rad/s) below which the arms count as steady.
    pub steady_speed: f64,
}

/// Default process names to wait for.
pub const DEFAULT_WAIT_FOR: [&str; 3] = ["chairlift-perception", "chairlift-grasping", "chairlift-control"];
/// Default wall-clock timeouts (s), [`Stage::TIMED`] order.
pub const DEFAULT_TIMEOUTS: [f64; 9] = [30.0, 10.0, 30.0, 30.0, 30.0, 60.0, 30.0, 60.0, 30.0];

impl Default for MonitorConfig {
    fn default() -> Self {
        MonitorConfig {
            wait_for: DEFAULT_WAIT_FOR.iter().map(|s| s.to_string()).collect(),
            timeouts: DEFAULT_TIMEOUTS,
            hold_seconds: 2.0,
            steady_speed: 0.02,
        }
    }
}

impl MonitorConfig {
    /// Every timeout multiplied by `scale`.
    pub fn scaled(mut self, scale: f64) -> Self {
        for t in &mut self.timeouts {
            *t *= scale;
        }
        self
    }
}

/// What the simulator saw (times: simulated seconds where named `sim_time`).
#[derive(Debug, Clone, PartialEq)]
pub enum MonitorEvent {
    Heartbeat { process: String },
    /// Depth frame pairs published so far.
    FramesPublished { pairs: u64 },
    /// Perception's `episode_status_t` of stage SEGMENT.
    SegmentStatus { ok: bool, reason: String },
    /// Grasp detection's `episode_status_t` of stage DETECT (a failure means no
    /// grasp set will come for this cloud).
    DetectStatus { ok: bool, reason: String },
    Cloud { points: usize },
    Grasps { template: String, count: usize },
    GraspSelected { q: f64 },
    /// The world advanced by a setpoint pair (see [`super::robot::RobotEvent`]).
    Advanced { sim_time: f64, stationary: bool, hold: bool },
    /// A gripper command was applied (arm 0 = a, 1 = b).
    GripperCommand { arm: usize, close: bool },
    /// The controller's closed-loop check (an `episode_status_t` of episode
    /// `chairlift-control`): `stage` Grasp (grasp check) or Lift (lift-off check).
    Attempt { stage: Stage, outcome: AttemptOutcome, reason: String },
    /// The robot's readings after a round.
    Robot {
        sim_time: f64,
        object_detected: [bool; 2],
        /// Fully closed and stopped with nothing between the pads.
        closed_empty: [bool; 2],
        /// Rise of the chair's lowest point (m).
        chair_rise: f64,
        /// Largest joint speed of both arms (rad/s).
        max_joint_speed: f64,
    },
}

/// What the controller's check said.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum AttemptOutcome {
    /// The check passed.
    Passed,
    /// This attempt ended; the next ranked grasp is being executed.
    Retry,
    /// No attempt left: the episode fails.
    GaveUp,
}

/// How a stage ended.
#[derive(Debug, Clone, PartialEq)]
pub enum StageResult {
    /// Completed; a short summary for the stage line.
    Ok(String),
    /// The attempt ended here and the next grasp is tried (back to `approach`).
    Next(String),
    /// The episode failed here; the reason starts with the stage name.
    Failed(String),
}

/// One stage ended.
#[derive(Debug, Clone, PartialEq)]
pub struct StageChange {
    pub stage: Stage,
    /// Wall-clock seconds since the episode started, at the change.
    pub at: f64,
    /// Wall-clock seconds the stage took.
    pub seconds: f64,
    pub result: StageResult,
    /// The stage now running; `Done` after `hold` succeeded; `None` after a failure.
    pub next: Option<Stage>,
}

impl StageChange {
    /// `[  3.2 s] detect    ok   template dining:0, 23 grasps`
    pub fn line(&self) -> String {
        let (word, text) = match &self.result {
            StageResult::Ok(s) => ("ok  ", s.as_str()),
            StageResult::Next(s) => ("next", s.as_str()),
            StageResult::Failed(s) => ("FAIL", s.as_str()),
        };
        format!("[{:>5.1} s] {:<9} {word} {text}", self.at, self.stage.name())
    }
}

#[derive(Debug, Clone, Default)]
struct Facts {
    heartbeats: BTreeSet<String>,
    frames: u64,
    cloud: Option<usize>,
    segment_failure: Option<String>,
    grasps: Option<(String, usize)>,
    detect_failure: Option<String>,
    selected: Option<f64>,
    pairs: u64,
    hold_seen: bool,
    close: [bool; 2],
    moved_after_close: bool,
    goal_at: Option<f64>,
    object: [bool; 2],
    closed_empty: [bool; 2],
    steady_at: Option<f64>,
    sim_time: f64,
    chair_rise: f64,
    max_rise: f64,
    approach_sim_start: Option<f64>,
    grasp_ok: bool,
    liftoff_ok: bool,
    gave_up: Option<String>,
    retry: Option<String>,
}

/// See the module docs.
#[derive(Debug, Clone)]
pub struct EpisodeMonitor {
    config: MonitorConfig,
    start: f64,
    stage: Stage,
    stage_started: f64,
    finished: bool,
    timings: Vec<(Stage, f64)>,
    facts: Facts,
}

impl EpisodeMonitor {
    /// Starts in `wait` at wall time `now` (s, any origin).
    pub fn new(config: MonitorConfig, now: f64) -> Self {
        EpisodeMonitor { config, start: now, stage: Stage::Wait, stage_started: now, finished: false, timings: Vec::new(), facts: Facts::default() }
    }

    pub fn stage(&self) -> Stage {
        self.stage
    }

    /// Over: failed, aborted, or through `hold`.
    pub fn finished(&self) -> bool {
        self.finished
    }

    /// Wall seconds of every stage that ended, in order.
    pub fn timings(&self) -> &[(Stage, f64)] {
        &self.timings
    }

    /// Largest chair rise seen (m).
    pub fn max_rise(&self) -> f64 {
        self.facts.max_rise
    }

    /// Remembers `event` and returns the stages it (and the clock) ended.
    pub fn on_event(&mut self, event: &MonitorEvent, now: f64) -> Vec<StageChange> {
        if self.finished {
            return vec![];
        }
        let f = &mut self.facts;
        match event {
            MonitorEvent::Heartbeat { process } => {
                f.heartbeats.insert(process.clone());
            }
            MonitorEvent::FramesPublished { pairs } => f.frames = f.frames.max(*pairs),
            MonitorEvent::SegmentStatus { ok, reason } => {
                if !ok {
                    f.segment_failure = Some(reason.clone());
                }
            }
            MonitorEvent::DetectStatus { ok, reason } => {
                if !ok {
                    f.detect_failure.get_or_insert(reason.clone());
                }
            }
            MonitorEvent::Cloud { points } => {
                f.cloud.get_or_insert(*points);
            }
            MonitorEvent::Grasps { template, count } => {
                f.grasps.get_or_insert((template.clone(), *count));
            }
            MonitorEvent::GraspSelected { q } => {
                f.selected.get_or_insert(*q);
            }
            MonitorEvent::Advanced { sim_time, stationary, hold } => {
                f.pairs += 1;
                f.sim_time = *sim_time;
                f.approach_sim_start.get_or_insert(*sim_time);
                if *hold && self.stage >= Stage::Plan {
                    f.hold_seen = true;
                }
                if f.close.iter().any(|c| *c) {
                    if !*stationary {
                        f.moved_after_close = true;
                    } else if f.moved_after_close && f.goal_at.is_none() {
                        f.goal_at = Some(*sim_time);
                    }
                }
            }
            MonitorEvent::GripperCommand { arm, close } => {
                if let Some(c) = f.close.get_mut(*arm) {
                    *c = *close;
                }
            }
            MonitorEvent::Attempt { stage, outcome, reason } => match (outcome, stage) {
                (AttemptOutcome::Passed, Stage::Grasp) => f.grasp_ok = true,
                (AttemptOutcome::Passed, _) => {
                    // the stream moves on from the lift-off height: its goal is still to come
                    f.liftoff_ok = true;
                    f.moved_after_close = false;
                    f.goal_at = None;
                    f.steady_at = None;
                }
                (AttemptOutcome::Retry, _) => {
                    f.close = [false; 2];
                    f.object = [false; 2];
                    f.closed_empty = [false; 2];
                    f.moved_after_close = false;
                    f.goal_at = None;
                    f.steady_at = None;
                    f.grasp_ok = false;
                    f.liftoff_ok = false;
                    f.retry = Some(reason.clone());
                }
                (AttemptOutcome::GaveUp, _) => {
                    f.gave_up.get_or_insert(reason.clone());
                }
            },
            MonitorEvent::Robot { sim_time, object_detected, closed_empty, chair_rise, max_joint_speed } => {
                f.sim_time = f.sim_time.max(*sim_time);
                f.object = *object_detected;
                f.closed_empty = *closed_empty;
                f.chair_rise = *chair_rise;
                f.max_rise = f.max_rise.max(*chair_rise);
                if f.goal_at.is_some_and(|g| *sim_time >= g) && f.steady_at.is_none() && *max_joint_speed < self.config.steady_speed {
                    f.steady_at = Some(*sim_time);
                }
            }
        }
        self.advance(now)
    }

    /// The clock alone: timeouts (and any stage whose condition already holds).
    pub fn tick(&mut self, now: f64) -> Vec<StageChange> {
        if self.finished {
            return vec![];
        }
        self.advance(now)
    }

    /// Ends the episode at once (a signal, a process that died): the running stage fails with `reason`.
    pub fn abort(&mut self, now: f64, reason: &str) -> Option<StageChange> {
        if self.finished {
            return None;
        }
        Some(self.end(now, StageResult::Failed(format!("{}: {reason}", self.stage.name())), None))
    }

    fn end(&mut self, now: f64, result: StageResult, next: Option<Stage>) -> StageChange {
        let seconds = now - self.stage_started;
        let change = StageChange { stage: self.stage, at: now - self.start, seconds, result, next };
        self.timings.push((self.stage, seconds));
        match next {
            Some(s) if s != Stage::Done => {
                self.stage = s;
                self.stage_started = now;
            }
            Some(_) => {
                self.stage = Stage::Done;
                self.finished = true;
            }
            None => self.finished = true,
        }
        change
    }

    fn advance(&mut self, now: f64) -> Vec<StageChange> {
        let mut out = Vec::new();
        if let Some(reason) = self.facts.retry.take() {
            if matches!(self.stage, Stage::Approach | Stage::Grasp | Stage::Lift) {
                out.push(self.end(now, StageResult::Next(reason), Some(Stage::Approach)));
            }
        }
        while !self.finished {
            match self.check() {
                Some(Ok(summary)) => {
                    let next = self.stage.next();
                    out.push(self.end(now, StageResult::Ok(summary), Some(next)));
                }
                Some(Err(reason)) => {
                    let reason = format!("{}: {reason}", self.stage.name());
                    out.push(self.end(now, StageResult::Failed(reason), None));
                }
                None => {
                    let limit = self.config.timeouts[self.stage.index()];
                    if now - self.stage_started > limit {
                        let reason = format!("{}: {}", self.stage.name(), self.timeout_reason(limit));
                        out.push(self.end(now, StageResult::Failed(reason), None));
                    }
                    break;
                }
            }
        }
        out
    }

    /// The running stage's condition: completed (summary), failed (reason), or not yet.
    fn check(&self) -> Option<Result<String, String>> {
        let f = &self.facts;
        let moving_stage = matches!(self.stage, Stage::Approach | Stage::Grasp | Stage::Lift);
        if moving_stage && f.hold_seen {
            return Some(Err("the controller stopped streaming (MODE_HOLD setpoints: watchdog or abort)".into()));
        }
        if let (true, Some(r)) = (moving_stage, &f.gave_up) {
            return Some(Err(r.clone()));
        }
        match self.stage {
            Stage::Wait => {
                let missing = self.missing_heartbeats();
                missing.is_empty().then(|| Ok(if self.config.wait_for.is_empty() { "nothing to wait for".into() } else { self.config.wait_for.join(", ") }))
            }
            Stage::Sense => (f.frames > 0).then(|| Ok(format!("{} depth frame pair{} published", f.frames, if f.frames == 1 { "" } else { "s" }))),
            Stage::Segment => f.cloud.map(|n| Ok(format!("chair cloud, {n} points"))),
            Stage::Detect => match (&f.grasps, &f.detect_failure) {
                (Some((t, 0)), _) => Some(Err(format!("empty grasp set (template {t})"))),
                (Some((t, n)), _) => Some(Ok(format!("template {t}, {n} grasps"))),
                (None, Some(r)) => Some(Err(r.clone())),
                (None, None) => None,
            },
            Stage::Plan => f.selected.map(|q| Ok(format!("grasp selected (q {q:.3})"))),
            Stage::Approach => f.close.iter().any(|c| *c).then(|| {
                let t = f.sim_time - f.approach_sim_start.unwrap_or(0.0);
                Ok(format!("{} setpoint pairs, {t:.2} s simulated", f.pairs))
            }),
            Stage::Grasp => f.grasp_ok.then(|| Ok("both grippers hold the chair".into())),
            Stage::Lift => f.goal_at.filter(|_| f.liftoff_ok).map(|t| Ok(format!("lift-off checked; stream at its goal at {t:.2} s simulated, chair rose {:.3} m", f.chair_rise))),
            Stage::Hold => f.steady_at.and_then(|t| {
                (f.sim_time >= t + self.config.hold_seconds - 1e-9)
                    .then(|| Ok(format!("{:.1} s simulated, chair {:.3} m up", f.sim_time - t, f.chair_rise)))
            }),
            Stage::Done => None,
        }
    }

    fn missing_heartbeats(&self) -> Vec<&str> {
        self.config.wait_for.iter().filter(|p| !self.facts.heartbeats.contains(*p)).map(String::as_str).collect()
    }

    fn timeout_reason(&self, limit: f64) -> String {
        let f = &self.facts;
        match self.stage {
            Stage::Wait => format!("no heartbeat from {} within {limit:.0} s", self.missing_heartbeats().join(", ")),
            Stage::Sense => format!("no depth frame published within {limit:.0} s"),
            Stage::Segment => match &f.segment_failure {
                Some(r) => format!("no chair cloud within {limit:.0} s (perception: {r})"),
                None => format!("no chair cloud within {limit:.0} s"),
            },
            Stage::Detect => format!("no grasp set within {limit:.0} s"),
            Stage::Plan => format!("no grasp selected within {limit:.0} s (no plannable grasp?)"),
            Stage::Approach if f.pairs == 0 => format!("no setpoints within {limit:.0} s"),
            Stage::Approach => format!("no gripper close command within {limit:.0} s ({} setpoint pairs)", f.pairs),
            Stage::Grasp => {
                let open: Vec<&str> = (0..2).filter(|g| !(f.close[*g] && f.object[*g])).map(|g| ["a", "b"][g]).collect();
                if open.is_empty() {
                    format!("no grasp check from the controller within {limit:.0} s")
                } else {
                    format!("gripper {} reported no object and no grasp check came within {limit:.0} s", open.join(" and "))
                }
            }
            Stage::Lift => format!("the setpoint stream did not reach its goal within {limit:.0} s"),
            Stage::Hold => match f.steady_at {
                None => format!("the arms did not come to rest within {limit:.0} s"),
                Some(t) => format!("only {:.2} s of the {:.1} s hold simulated within {limit:.0} s", f.sim_time - t, self.config.hold_seconds),
            },
            Stage::Done => String::new(),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn cfg() -> MonitorConfig {
        MonitorConfig { wait_for: vec!["p".into(), "q".into()], ..Default::default() }
    }

    fn robot(sim_time: f64, object: [bool; 2], empty: [bool; 2], rise: f64, speed: f64) -> MonitorEvent {
        MonitorEvent::Robot { sim_time, object_detected: object, closed_empty: empty, chair_rise: rise, max_joint_speed: speed }
    }

    fn passed(stage: Stage) -> MonitorEvent {
        MonitorEvent::Attempt { stage, outcome: AttemptOutcome::Passed, reason: String::new() }
    }

    fn adv(sim_time: f64, stationary: bool) -> MonitorEvent {
        MonitorEvent::Advanced { sim_time, stationary, hold: false }
    }

    /// Events that take a fresh monitor through every stage before `stage`
    /// (and, with `stage = Done`, through the whole episode).
    fn script(stage: Stage) -> Vec<MonitorEvent> {
        let mut ev = vec![
            MonitorEvent::Heartbeat { process: "p".into() },
            MonitorEvent::Heartbeat { process: "q".into() },
            MonitorEvent::FramesPublished { pairs: 1 },
            MonitorEvent::Cloud { points: 5000 },
            MonitorEvent::Grasps { template: "dining:0".into(), count: 23 },
            MonitorEvent::GraspSelected { q: 0.5 },
            adv(0.002, false),
            MonitorEvent::GripperCommand { arm: 0, close: true },
            MonitorEvent::GripperCommand { arm: 1, close: true },
            robot(1.0, [true, true], [false, false], 0.0, 0.0),
            passed(Stage::Grasp),
            adv(1.2, false),
            adv(1.3, true),
            passed(Stage::Lift),
            adv(1.5, false),
            adv(3.0, true),
            robot(3.0, [true, true], [false, false], 0.2, 0.5),
            robot(3.5, [true, true], [false, false], 0.2, 0.001),
            robot(5.5, [true, true], [false, false], 0.2, 0.001),
        ];
        // how many events each stage needs before it completes
        let upto = match stage {
            Stage::Wait => 0,
            Stage::Sense => 2,
            Stage::Segment => 3,
            Stage::Detect => 4,
            Stage::Plan => 5,
            Stage::Approach => 6,
            Stage::Grasp => 8,
            Stage::Lift => 11,
            Stage::Hold => 16,
            Stage::Done => ev.len(),
        };
        ev.truncate(upto);
        ev
    }

    #[test]
    fn a_good_episode_goes_through_every_stage_in_order() {
        let mut m = EpisodeMonitor::new(cfg(), 100.0);
        let mut changes = Vec::new();
        for (i, e) in script(Stage::Done).iter().enumerate() {
            changes.extend(m.on_event(e, 100.0 + i as f64));
        }
        let stages: Vec<Stage> = changes.iter().map(|c| c.stage).collect();
        assert_eq!(stages, Stage::TIMED.to_vec());
        assert!(changes.iter().all(|c| matches!(c.result, StageResult::Ok(_))), "{changes:#?}");
        assert_eq!(changes.last().unwrap().next, Some(Stage::Done));
        assert!(m.finished());
        assert_eq!(m.stage(), Stage::Done);
        assert_eq!(m.timings().len(), 9);
        // detect ended with event 4 (t = 104), after segment at t = 103
        let detect = &changes[3];
        assert_eq!((detect.at, detect.seconds), (4.0, 1.0));
        assert_eq!(detect.line(), "[  4.0 s] detect    ok   template dining:0, 23 grasps");
        assert!((m.max_rise() - 0.2).abs() < 1e-12);
        // nothing after the end
        assert!(m.on_event(&MonitorEvent::Cloud { points: 1 }, 200.0).is_empty());
        assert!(m.tick(1e9).is_empty());
    }

    #[test]
    fn hold_needs_two_simulated_seconds_after_the_arms_are_steady() {
        let mut m = EpisodeMonitor::new(cfg(), 0.0);
        for e in script(Stage::Hold) {
            m.on_event(&e, 1.0);
        }
        assert_eq!(m.stage(), Stage::Hold);
        // goal at 3.0 s; still moving at 3.0 s; steady from 3.5 s
        assert!(m.on_event(&robot(3.0, [true, true], [false, false], 0.2, 0.5), 1.0).is_empty());
        assert!(m.on_event(&robot(3.5, [true, true], [false, false], 0.2, 0.001), 1.0).is_empty());
        assert!(m.on_event(&robot(5.49, [true, true], [false, false], 0.2, 0.001), 1.0).is_empty(), "1.99 s is not 2 s");
        let c = m.on_event(&robot(5.5, [true, true], [false, false], 0.2, 0.001), 1.0);
        assert_eq!(c.len(), 1);
        assert_eq!((c[0].stage, c[0].next), (Stage::Hold, Some(Stage::Done)));
    }

    #[test]
    fn every_stage_times_out_with_a_reason_naming_it() {
        let c = cfg().scaled(0.5);
        for (i, stage) in Stage::TIMED.iter().enumerate() {
            let mut m = EpisodeMonitor::new(c.clone(), 0.0);
            for e in script(*stage) {
                m.on_event(&e, 1.0);
            }
            assert_eq!(m.stage(), *stage, "the script stops before {stage:?}");
            let limit = DEFAULT_TIMEOUTS[i] * 0.5;
            let started = if i == 0 { 0.0 } else { 1.0 };
            assert!(m.tick(started + limit - 0.01).is_empty(), "{stage:?} not yet timed out");
            let out = m.tick(started + limit + 0.01);
            assert_eq!(out.len(), 1, "{stage:?}");
            let StageResult::Failed(reason) = &out[0].result else { panic!("{stage:?}: {:?}", out[0]) };
            assert!(reason.starts_with(&format!("{}: ", stage.name())), "{reason}");
            assert!(reason.contains(&format!("within {limit:.0} s")), "{reason}");
            assert_eq!(out[0].next, None);
            assert!(m.finished());
        }
        // the wait names who is missing
        let mut m = EpisodeMonitor::new(cfg(), 0.0);
        m.on_event(&MonitorEvent::Heartbeat { process: "q".into() }, 1.0);
        let StageResult::Failed(r) = &m.tick(31.0)[0].result else { panic!() };
        assert_eq!(r, "wait: no heartbeat from p within 30 s");
    }

    #[test]
    fn failures_end_the_episode_with_their_reason() {
        let run = |stage: Stage, extra: &[MonitorEvent]| {
            let mut m = EpisodeMonitor::new(cfg(), 0.0);
            for e in script(stage) {
                m.on_event(&e, 1.0);
            }
            let mut out = Vec::new();
            for e in extra {
                out.extend(m.on_event(e, 2.0));
            }
            assert!(m.finished(), "{stage:?}: {out:?}");
            match &out.last().unwrap().result {
                StageResult::Failed(r) => r.clone(),
                ok => panic!("{ok:?}"),
            }
        };
        assert_eq!(run(Stage::Detect, &[MonitorEvent::Grasps { template: "stool:0".into(), count: 0 }]), "detect: empty grasp set (template stool:0)");
        let refused = MonitorEvent::DetectStatus { ok: false, reason: "no template fits".into() };
        assert_eq!(run(Stage::Detect, &[MonitorEvent::DetectStatus { ok: true, reason: String::new() }, refused]), "detect: no template fits");
        // a gripper on air is the controller's to judge: nothing fails until it gives up
        let closed = [MonitorEvent::GripperCommand { arm: 0, close: true }, MonitorEvent::GripperCommand { arm: 1, close: true }, robot(1.0, [true, false], [false, true], 0.0, 0.0)];
        let mut m = EpisodeMonitor::new(cfg(), 0.0);
        for e in script(Stage::Approach).iter().chain(&closed) {
            m.on_event(e, 1.0);
        }
        assert!(!m.finished() && m.stage() == Stage::Grasp);
        let gave_up = MonitorEvent::Attempt { stage: Stage::Grasp, outcome: AttemptOutcome::GaveUp, reason: "attempt 3 (grasp 4): gripper b closed on nothing; 3 attempts used".into() };
        let r = run(Stage::Approach, &[closed[0].clone(), closed[1].clone(), closed[2].clone(), gave_up]);
        assert_eq!(r, "grasp: attempt 3 (grasp 4): gripper b closed on nothing; 3 attempts used");
        let hold = MonitorEvent::Advanced { sim_time: 2.0, stationary: false, hold: true };
        assert!(run(Stage::Lift, &[hold]).starts_with("lift: the controller stopped streaming"));
        // a perception failure is kept for the timeout's reason
        let mut m = EpisodeMonitor::new(cfg(), 0.0);
        for e in script(Stage::Segment) {
            m.on_event(&e, 1.0);
        }
        m.on_event(&MonitorEvent::SegmentStatus { ok: false, reason: "no ground plane".into() }, 2.0);
        let StageResult::Failed(r) = &m.tick(40.0)[0].result else { panic!() };
        assert_eq!(r, "segment: no chair cloud within 30 s (perception: no ground plane)");
        // abort names the running stage
        let a = m.abort(41.0, "x").map(|c| c.result);
        assert_eq!(a, None, "already over");
        let mut m = EpisodeMonitor::new(cfg(), 0.0);
        let c = m.abort(1.0, "interrupted").unwrap();
        assert_eq!(c.result, StageResult::Failed("wait: interrupted".into()));
    }

    #[test]
    fn facts_that_come_early_still_count() {
        let mut m = EpisodeMonitor::new(MonitorConfig { wait_for: vec![], ..Default::default() }, 0.0);
        // grasp set and selection handled in the same round as the cloud
        let mut out = Vec::new();
        for e in [
            MonitorEvent::GraspSelected { q: 0.4 },
            MonitorEvent::Grasps { template: "dining:0".into(), count: 3 },
            MonitorEvent::Cloud { points: 10 },
            MonitorEvent::FramesPublished { pairs: 2 },
        ] {
            out.extend(m.on_event(&e, 0.5));
        }
        let stages: Vec<Stage> = out.iter().map(|c| c.stage).collect();
        assert_eq!(stages, [Stage::Wait, Stage::Sense, Stage::Segment, Stage::Detect, Stage::Plan]);
        assert_eq!(m.stage(), Stage::Approach);
        // a stationary pair before the close is the approach's dwell, not the goal
        m.on_event(&adv(0.5, true), 0.6);
        m.on_event(&MonitorEvent::GripperCommand { arm: 0, close: true }, 0.6);
        m.on_event(&MonitorEvent::GripperCommand { arm: 1, close: true }, 0.6);
        m.on_event(&adv(0.6, true), 0.6);
        m.on_event(&robot(0.6, [true, true], [false, false], 0.0, 0.0), 0.6);
        m.on_event(&passed(Stage::Grasp), 0.6);
        assert_eq!(m.stage(), Stage::Lift, "no goal before the stream moved after the close");
        // the lift-off pause is not the goal either, nor the arms' rest there
        m.on_event(&adv(0.7, false), 0.7);
        assert!(m.on_event(&adv(0.8, true), 0.8).is_empty());
        m.on_event(&robot(0.8, [true, true], [false, false], 0.04, 0.001), 0.8);
        m.on_event(&passed(Stage::Lift), 0.8);
        m.on_event(&adv(0.9, false), 0.9);
        let c = m.on_event(&adv(1.0, true), 1.0);
        assert_eq!(c[0].stage, Stage::Lift);
        assert_eq!(m.stage(), Stage::Hold);
        // the hold counts from the rest after the goal, not from the pause's (0.8 s)
        assert!(m.on_event(&robot(2.9, [true, true], [false, false], 0.3, 0.001), 1.0).is_empty());
        assert!(m.on_event(&robot(4.8, [true, true], [false, false], 0.3, 0.001), 1.0).is_empty());
        assert_eq!(m.on_event(&robot(4.9, [true, true], [false, false], 0.3, 0.001), 1.0).len(), 1);
    }

    /// An attempt that ended with another grasp to come takes the monitor back
    /// to `approach` with a `next` line; the second attempt then lifts.
    #[test]
    fn a_retry_goes_back_to_approach_and_the_next_attempt_completes() {
        let mut m = EpisodeMonitor::new(cfg(), 0.0);
        for e in script(Stage::Lift) {
            m.on_event(&e, 1.0);
        }
        // undo: script(Lift) passed the grasp check; pretend the lift-off check failed
        let retry = MonitorEvent::Attempt { stage: Stage::Lift, outcome: AttemptOutcome::Retry, reason: "attempt 1 (grasp 0): gripper b lost the chair at lift-off; next: grasp 2".into() };
        let c = m.on_event(&retry, 2.0);
        assert_eq!(c.len(), 1, "{c:?}");
        assert_eq!((c[0].stage, c[0].next), (Stage::Lift, Some(Stage::Approach)));
        assert!(matches!(&c[0].result, StageResult::Next(r) if r.contains("lost the chair")));
        assert!(c[0].line().contains("lift      next attempt 1"), "{}", c[0].line());
        assert_eq!(m.stage(), Stage::Approach);
        // the old close no longer counts; the second attempt goes through
        let mut out = Vec::new();
        for e in script(Stage::Done).into_iter().skip(6) {
            out.extend(m.on_event(&e, 3.0));
        }
        let stages: Vec<Stage> = out.iter().map(|c| c.stage).collect();
        assert_eq!(stages, [Stage::Approach, Stage::Grasp, Stage::Lift, Stage::Hold]);
        assert!(m.finished() && m.stage() == Stage::Done);
    }
}
