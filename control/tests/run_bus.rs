//! `chairlift-control run` on a real LCM bus (udpm, ttl=0) against a perfect
//! simulated robot in this test: grasp set in, setpoints and gripper commands out,
//! watchdog stop when the robot goes silent. Needs `scripts/netns-run` (loopback-only
//! namespace); skipped with a message otherwise.

mod common;
use common::side_grasp;
use lcmtypes::channels;
use lcmtypes::transport::Lcm;
use lcmtypes::{DualGrasp, DualGraspSet, GripperCommand, GripperState, JointSetpoint, JointState};
use nalgebra::{Point3, Vector3};
use std::process::{Command, Stdio};
use std::sync::{Arc, Mutex};
use std::time::{Duration, Instant};

fn in_netns() -> bool {
    if std::env::var("CHAIRLIFT_NETNS").as_deref() != Ok("1") {
        eprintln!("skipped: run inside scripts/netns-run (UDP multicast test)");
        return false;
    }
    true
}

fn grasp_set() -> DualGraspSet {
    let poses = [side_grasp(Point3::new(0.2, 0.2, 0.435), Vector3::new(-1.0, -1.0, 0.0)), side_grasp(Point3::new(-0.12, -0.20, 0.435), Vector3::new(1.0, 1.0, 0.0))];
    let mut d = DualGrasp::default();
    for (i, x) in poses.iter().enumerate() {
        let g = control::reach::grasp_json::ArmGrasp::from_pose(x, None);
        d.arms[i].position = g.position;
        d.arms[i].rotation = g.rotation;
    }
    DualGraspSet { num_grasps: 1, grasps: vec![d], ..Default::default() }
}

struct Robot {
    setpoints: Arc<Mutex<Vec<JointSetpoint>>>,
    grippers: Arc<Mutex<Vec<GripperCommand>>>,
    selected: Arc<Mutex<usize>>,
}

/// Runs the process and a robot that echoes every setpoint as the joint state
/// until `silent_after` setpoints (then it stops publishing joint states), and
/// reports its grippers as a 2F-140 on a 40 mm part would: closed means stopped on
/// an object at 40 mm, open means 140 mm and no object (the controller checks both
/// grippers before it lifts).
fn session(port: u16, silent_after: usize, abort_after: usize) -> (Robot, serde_json::Value) {
    let url = format!("udpm://239.255.76.67:{port}?ttl=0");
    let mut child = Command::new(env!("CARGO_BIN_EXE_chairlift-control"))
        .args(["run", "--url", &url, "--once", "--rate", "250", "--watchdog-ms", "100", "--max-seconds", "40", "--json", "--channel-prefix", "T_"])
        .stdout(Stdio::piped())
        .spawn()
        .unwrap();
    let mut lcm = Lcm::new(&url).unwrap();
    let robot = Robot { setpoints: Default::default(), grippers: Default::default(), selected: Default::default() };
    let pending: Arc<Mutex<Vec<JointSetpoint>>> = Default::default();
    for name in [channels::JOINT_SETPOINT_A, channels::JOINT_SETPOINT_B] {
        let (s, p) = (robot.setpoints.clone(), pending.clone());
        lcm.subscribe(&format!("T_{name}"), move |_, m: JointSetpoint| {
            s.lock().unwrap().push(m.clone());
            p.lock().unwrap().push(m);
        })
        .unwrap();
    }
    let closed: Arc<Mutex<[bool; 2]>> = Default::default();
    for name in [channels::GRIPPER_COMMAND_A, channels::GRIPPER_COMMAND_B] {
        let (g, c) = (robot.grippers.clone(), closed.clone());
        lcm.subscribe(&format!("T_{name}"), move |_, m: GripperCommand| {
            let i = usize::from(m.arm == "b");
            match m.action {
                GripperCommand::ACTION_CLOSE => c.lock().unwrap()[i] = true,
                GripperCommand::ACTION_OPEN => c.lock().unwrap()[i] = false,
                _ => {}
            }
            g.lock().unwrap().push(m);
        })
        .unwrap();
    }
    let sel = robot.selected.clone();
    lcm.subscribe(&format!("T_{}", channels::GRASP_SELECTED), move |_, _m: DualGrasp| *sel.lock().unwrap() += 1).unwrap();
    let set = grasp_set();
    let t0 = Instant::now();
    let mut last_offer = None::<Instant>;
    let mut echoed = 0usize;
    let mut aborted = false;
    while t0.elapsed() < Duration::from_secs(45) {
        if *robot.selected.lock().unwrap() == 0 && last_offer.is_none_or(|t| t.elapsed() > Duration::from_millis(300)) {
            lcm.publish(&format!("T_{}", channels::GRASPS), &set).unwrap();
            last_offer = Some(Instant::now());
        }
        lcm.handle_timeout(Duration::from_millis(5)).unwrap();
        for m in pending.lock().unwrap().drain(..) {
            echoed += 1;
            if echoed <= silent_after {
                let js = JointState { arm: m.arm.clone(), position: m.position, velocity: m.velocity, ..Default::default() };
                let name = if m.arm == "a" { channels::JOINT_STATE_A } else { channels::JOINT_STATE_B };
                lcm.publish(&format!("T_{name}"), &js).unwrap();
                let holds = closed.lock().unwrap()[usize::from(m.arm == "b")];
                let gs = GripperState { arm: m.arm.clone(), width: if holds { 0.04 } else { 0.14 }, object_detected: holds, ..Default::default() };
                let name = if m.arm == "a" { channels::GRIPPER_STATE_A } else { channels::GRIPPER_STATE_B };
                lcm.publish(&format!("T_{name}"), &gs).unwrap();
            }
        }
        if echoed > abort_after && !aborted {
            let st = lcmtypes::EpisodeStatus { outcome: lcmtypes::EpisodeStatus::OUTCOME_ABORTED, reason: "test abort".into(), ..Default::default() };
            lcm.publish(&format!("T_{}", channels::EPISODE_STATUS), &st).unwrap();
            aborted = true;
        }
        if let Ok(Some(_)) = child.try_wait() {
            break;
        }
    }
    let out = child.wait_with_output().unwrap();
    assert!(out.status.success());
    let summary: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    (robot, summary)
}

#[test]
fn streams_the_plan_to_the_goal_with_gripper_commands() {
    if !in_netns() {
        return;
    }
    let (robot, summary) = session(7711, usize::MAX, usize::MAX);
    assert_eq!(summary["goals_reached"], 1, "{summary}");
    let sp = robot.setpoints.lock().unwrap();
    for arm in ["a", "b"] {
        let mine: Vec<_> = sp.iter().filter(|m| m.arm == arm).collect();
        assert!(mine.len() > 500, "{} setpoints for {arm}", mine.len());
        // Contiguous sequence numbers (no loss on loopback) and the fixed period.
        for w in mine.windows(2) {
            assert_eq!(w[1].sequence, w[0].sequence + 1);
            assert!((w[1].time - w[0].time - 0.004).abs() < 1e-9);
        }
        assert!(mine.iter().all(|m| m.mode == JointSetpoint::MODE_TRACK));
        assert_eq!(mine.last().unwrap().velocity, [0.0; 6]);
    }
    let g = robot.grippers.lock().unwrap();
    assert_eq!(g.len(), 2);
    assert!(g.iter().all(|c| c.action == GripperCommand::ACTION_CLOSE));
}

#[test]
fn watchdog_stops_and_holds_when_joint_states_stop() {
    if !in_netns() {
        return;
    }
    let (robot, summary) = session(7712, 300, usize::MAX);
    assert_eq!(summary["goals_reached"], 0, "{summary}");
    assert_eq!(summary["stops"][0], "Watchdog");
    let sp = robot.setpoints.lock().unwrap();
    let last = sp.iter().rev().find(|m| m.arm == "a").unwrap();
    assert_eq!(last.mode, JointSetpoint::MODE_HOLD);
    assert_eq!(last.velocity, [0.0; 6]);
}

#[test]
fn abort_message_stops_and_holds() {
    if !in_netns() {
        return;
    }
    let (robot, summary) = session(7713, usize::MAX, 400);
    assert_eq!(summary["goals_reached"], 0, "{summary}");
    assert_eq!(summary["stops"][0], "Abort");
    let sp = robot.setpoints.lock().unwrap();
    let last = sp.iter().rev().find(|m| m.arm == "b").unwrap();
    assert_eq!(last.mode, JointSetpoint::MODE_HOLD);
    assert_eq!(last.velocity, [0.0; 6]);
}
