//! A whole episode in one process over `memq://`: the simulator's depth
//! publisher, `PerceptionNode`, `GraspingNode`, `ControlNode` (robot clock: one
//! setpoint per pair of joint states) and the simulated robot `RobotNode`
//! (lockstep with the setpoint stream) are stepped round-robin on one bus, and
//! the simulator's `EpisodeMonitor` follows the episode from what is on the bus
//! (wait → sense → segment → detect → plan → approach → grasp → lift → hold),
//! as `chairlift-sim run --episode` does with separate processes.
//!
//! - An unseen procedural dining chair (dining:3) with a one-template database
//!   (dining:0, built here with an evaluation budget) is lifted: every stage
//!   passes and the simulator's verdict says lifted (chair's lowest point
//!   ≥ 0.1 m above the floor through the hold, tilt < 30°).
//! - Two runs with the same seed give identical joint-state streams (every
//!   `joint_state_t` of both arms, bit for bit, over the simulated time both
//!   covered). The robot also reports while idle on the wall clock (125 Hz, as
//!   real hardware); those reports repeat the last state unchanged (same utime,
//!   same values) and are dropped before comparing, which is the only wall-clock
//!   dependence left.

use std::sync::{Arc, Mutex};
use std::time::{Duration, Instant};

use geometry::chair::ChairKind;
use grasping::database::Template;
use grasping::detect::DetectParams;
use grasping::node::{GraspingConfig, GraspingNode};
use lcmtypes::channels::{self, channel};
use lcmtypes::transport::Lcm;
use lcmtypes::{DualGrasp, DualGraspSet, EpisodeStatus, Heartbeat, JointState, PointCloud};
use perception::node::{NodeConfig, PerceptionNode};
use perception::segmentation::SegmentParams;
use sim::camera::KinectModel;
use sim::node::episode_monitor::StageResult;
use sim::node::{DepthPublisher, DepthPublisherConfig, EpisodeMonitor, MonitorConfig, MonitorEvent, RobotEvent, RobotNode, RobotNodeConfig, Stage};
use sim::physics::cell::{GripperAction, RobotCell};
use sim::physics::chair_body::{ChairBody, ChairMass};
use sim::physics::lift::LiftConfig;
use sim::physics::verdict::VerdictParams;

use control::bus::process::{Clock, ControlNode, NodeOptions};
use control::cell::{home, ArmId};
use control::collision::Scene as CellScene;
use control::plan::PlanConfig;

/// dining:0 with cell-aware hypotheses and a small evaluation budget.
fn template() -> Template {
    tests::cell_template(ChairKind::Dining, 0)
}

type Shared<T> = Arc<Mutex<Vec<T>>>;

struct Episode {
    lines: Vec<String>,
    reached_done: bool,
    lifted: bool,
    verdict: String,
    /// Joint states of arm a and b, idle repeats dropped.
    states: [Vec<JointState>; 2],
    sim_seconds: f64,
    setpoints: u64,
    wall_seconds: f64,
}

/// Consecutive identical reports (the robot's idle reports) dropped.
fn dedup(v: Vec<JointState>) -> Vec<JointState> {
    let mut out: Vec<JointState> = Vec::with_capacity(v.len());
    for m in v {
        if out.last() != Some(&m) {
            out.push(m);
        }
    }
    out
}

fn run_episode(templates: &[Template], chair: &str, seed: u64, prefix: &str) -> Episode {
    let wall = Instant::now();
    let spec: geometry::ChairSpec = chair.parse().unwrap();
    let chair_model = spec.generate();
    let mesh = chair_model.mesh();
    let mut lcm = Lcm::new("memq://").unwrap();

    // the simulator: cameras and robot
    let depth_config = DepthPublisherConfig { prefix: prefix.into(), rate_hz: 2.0, frames: 0, seed, model: KinectModel::default() };
    let mut depth = DepthPublisher::new(sim::scene::Scene::new(&mesh).unwrap(), depth_config, lcm.publisher()).unwrap();
    let body = ChairBody::from_chair(&chair_model, ChairMass::Total(6.0)).unwrap();
    let cell = RobotCell::new(&body, [home(ArmId::A), home(ArmId::B)], &LiftConfig::default()).unwrap();
    let mut robot = RobotNode::new(&mut lcm, cell, body, RobotNodeConfig { prefix: prefix.into(), ..Default::default() }).unwrap();

    // the processes
    let pconfig = NodeConfig { prefix: prefix.into(), params: SegmentParams::default(), pair_tolerance_us: 20_000 };
    let mut perception = PerceptionNode::new(&mut lcm, pconfig).unwrap();
    let mut params = DetectParams::default();
    params.cpd.seed = seed;
    let mut grasping = GraspingNode::new(&mut lcm, templates.to_vec(), GraspingConfig { prefix: prefix.into(), params }).unwrap();
    let copts = NodeOptions {
        prefix: prefix.into(),
        plan: PlanConfig { rate_hz: 125.0, ..PlanConfig::default() },
        watchdog: Duration::from_millis(50),
        clock: Clock::Robot,
    };
    let mut control = ControlNode::new(&mut lcm, CellScene::ur10_cell(None), copts).unwrap();

    // what the episode monitor sees on the bus (as chairlift-sim run --episode watches it)
    let seen: Shared<MonitorEvent> = Arc::default();
    let push = |s: &Shared<MonitorEvent>, e: MonitorEvent| s.lock().unwrap().push(e);
    let s = Arc::clone(&seen);
    lcm.subscribe::<Heartbeat, _>(&channel(prefix, channels::HEARTBEAT), move |_, m| push(&s, MonitorEvent::Heartbeat { process: m.process })).unwrap();
    let s = Arc::clone(&seen);
    lcm.subscribe::<EpisodeStatus, _>(&channel(prefix, channels::EPISODE_STATUS), move |_, m| {
        if m.stage == EpisodeStatus::STAGE_SEGMENT {
            push(&s, MonitorEvent::SegmentStatus { ok: m.outcome != EpisodeStatus::OUTCOME_FAILURE, reason: m.reason })
        }
    })
    .unwrap();
    let s = Arc::clone(&seen);
    lcm.subscribe::<PointCloud, _>(&channel(prefix, channels::CLOUD_CHAIR), move |_, m| push(&s, MonitorEvent::Cloud { points: m.points.len() })).unwrap();
    let s = Arc::clone(&seen);
    lcm.subscribe::<DualGraspSet, _>(&channel(prefix, channels::GRASPS), move |_, m| {
        push(&s, MonitorEvent::Grasps { template: m.template_name.clone(), count: m.grasps.len() })
    })
    .unwrap();
    let s = Arc::clone(&seen);
    lcm.subscribe::<DualGrasp, _>(&channel(prefix, channels::GRASP_SELECTED), move |_, m| push(&s, MonitorEvent::GraspSelected { q: m.q })).unwrap();
    let states: [Shared<JointState>; 2] = Default::default();
    for (i, name) in [channels::JOINT_STATE_A, channels::JOINT_STATE_B].iter().enumerate() {
        let s = Arc::clone(&states[i]);
        lcm.subscribe::<JointState, _>(&channel(prefix, name), move |_, m| s.lock().unwrap().push(m)).unwrap();
    }

    let now = || wall.elapsed().as_secs_f64();
    let mut monitor = EpisodeMonitor::new(MonitorConfig::default(), now());
    let mut lines = Vec::new();
    let mut frames_for_failures = 0usize;
    let mut segment_failures = 0usize;
    let mut last_change = None;
    for _round in 0..2_000_000 {
        if monitor.finished() {
            break;
        }
        robot.step(&mut lcm, Duration::ZERO).unwrap();
        let mut events: Vec<MonitorEvent> = robot
            .take_events()
            .into_iter()
            .map(|e| match e {
                RobotEvent::Advanced { sim_time, stationary, hold, .. } => MonitorEvent::Advanced { sim_time, stationary, hold },
                RobotEvent::Gripper { arm, action } => MonitorEvent::GripperCommand { arm, close: matches!(action, GripperAction::Close { .. }) },
            })
            .collect();
        let o = robot.observe().unwrap();
        events.push(MonitorEvent::Robot {
            sim_time: o.sim_time,
            object_detected: o.grippers.map(|g| g.object_detected),
            closed_empty: o.grippers.map(|g| g.width < 2e-3 && !g.moving && !g.object_detected),
            chair_rise: o.chair_rise,
            max_joint_speed: o.joints.iter().flat_map(|j| j.velocity).fold(0.0f64, |m, v| m.max(v.abs())),
        });
        perception.step(&mut lcm, Duration::ZERO).unwrap();
        grasping.step(&mut lcm, Duration::ZERO).unwrap();
        control.step(&mut lcm, Instant::now()).unwrap();
        events.extend(std::mem::take(&mut *seen.lock().unwrap()));
        let mut changes = Vec::new();
        for e in &events {
            if matches!(e, MonitorEvent::SegmentStatus { ok: false, .. }) {
                segment_failures += 1;
            }
            changes.extend(monitor.on_event(e, now()));
        }
        // one frame pair when sensing starts, another after a segmentation failure
        if matches!(monitor.stage(), Stage::Sense | Stage::Segment) && (depth.frames_sent() == 0 || segment_failures > frames_for_failures) {
            frames_for_failures = segment_failures;
            let utime = robot.sim_utime() + depth.frames_sent() as i64 * 500_000;
            assert!(depth.step(utime).unwrap().frame.is_some());
            changes.extend(monitor.on_event(&MonitorEvent::FramesPublished { pairs: depth.frames_sent() }, now()));
        }
        changes.extend(monitor.tick(now()));
        for c in changes {
            eprintln!("{}", c.line());
            lines.push(c.line());
            last_change = Some(c);
        }
        if monitor.stage() == Stage::Hold {
            robot.set_free_run(true);
        }
    }
    robot.set_free_run(false);
    let verdict = robot.cell().verdict(&VerdictParams::default());
    let reached_done = last_change.as_ref().is_some_and(|c| c.next == Some(Stage::Done) && matches!(c.result, StageResult::Ok(_)));
    let states = [0, 1].map(|i| dedup(std::mem::take(&mut *states[i].lock().unwrap())));
    Episode {
        lines,
        reached_done,
        lifted: reached_done && verdict.lifted,
        verdict: format!(
            "lifted {} ({}): lift height {:.3} m, tilt {:.1} deg, held {:.1} s, held by {:?}",
            verdict.lifted, verdict.reason, verdict.lift_height, verdict.tilt_deg, verdict.hold_seconds, verdict.held
        ),
        states,
        sim_seconds: robot.cell().time(),
        setpoints: control.summary().setpoints,
        wall_seconds: wall.elapsed().as_secs_f64(),
    }
}

#[test]
fn one_process_episode_lifts_a_dining_chair_and_repeats_exactly() {
    let templates = vec![template()];
    let a = run_episode(&templates, "dining:3", 7, "BUSEP1_");
    eprintln!(
        "run 1: {}; {:.2} s simulated in {:.2} s wall, {} setpoint pairs, {} / {} joint states",
        a.verdict,
        a.sim_seconds,
        a.wall_seconds,
        a.setpoints,
        a.states[0].len(),
        a.states[1].len()
    );
    assert!(a.reached_done, "episode did not get through hold:\n{}", a.lines.join("\n"));
    assert!(a.lifted, "{}\n{}", a.verdict, a.lines.join("\n"));

    let b = run_episode(&templates, "dining:3", 7, "BUSEP2_");
    eprintln!("run 2: {}; {:.2} s simulated, {} setpoint pairs", b.verdict, b.sim_seconds, b.setpoints);
    assert!(b.lifted, "{}", b.verdict);
    for arm in 0..2 {
        let (x, y) = (&a.states[arm], &b.states[arm]);
        // the span both runs simulated (the end of the hold is seen per round, so
        // one run may have simulated a period or two more)
        let end = x.last().unwrap().utime.min(y.last().unwrap().utime);
        let x: Vec<&JointState> = x.iter().filter(|m| m.utime <= end).collect();
        let y: Vec<&JointState> = y.iter().filter(|m| m.utime <= end).collect();
        assert!(x.len() > 1000, "a whole episode of states: {}", x.len());
        assert_eq!(x.len(), y.len(), "arm {arm}: as many states");
        for (k, (p, q)) in x.iter().zip(&y).enumerate() {
            assert_eq!(p, q, "arm {arm}: state {k} differs");
        }
    }
}
