//! Closed-loop execution with retries (`control::attempt`) in the Bullet cell.
//!
//! Scene: the unseen dining:3 detected against a dining:0 template (the
//! episode of `episode_lift.rs`, which lifts it with its chosen grasp).
//!
//! - A gripper that closes on air triggers a retry that succeeds with the next
//!   grasp: a ranked list whose first grasp is the chosen one pulled 0.12 m
//!   back along the approach axes (the pads close in front of the parts, where
//!   the chair has no material) and whose second is the chosen one. Attempt 1
//!   must end "closed on nothing", attempt 2 lift, and the verdict must say
//!   lifted.
//! - Lift-off detection of a one-gripper hold: the chosen grasp closes, passes
//!   the grasp check, then gripper b lets go (commanded open, as a gripper
//!   that lost its part reports); at the lift-off height the check names
//!   gripper b, and the attempt machine sets the chair down, releases and asks
//!   for the next grasp.
#![allow(non_snake_case)]

use control::attempt::{check_grasp, check_liftoff, phases, AttemptEnd, Attempts, CheckParams, Phase, Step};
use control::collision::Scene as ArmScene;
use control::plan::{plan_dual, DualTrajectory};
use geometry::chair::ChairKind;
use nalgebra::{Isometry3, Translation3};
use sim::episode::execute::{observe, stream_phase};
use sim::episode::runner::{execute_ranked, expected_widths};
use sim::episode::{run_episode, EpisodeConfig};
use sim::physics::cell::{GripperAction, RobotCell};

use tests::world_chair as chair;

fn stream(cell: &mut RobotCell, t: DualTrajectory, physics: &sim::physics::lift::LiftConfig, phase: Phase) {
    stream_phase(cell, t, physics, &mut Default::default(), phase).unwrap();
}

/// The machine's next step after the phase that just ended, streaming the
/// settle holds it asks for while a gripper still moves; with the observation
/// it decided on.
fn decide(machine: &mut Attempts, cell: &mut RobotCell, physics: &sim::physics::lift::LiftConfig) -> (Step, control::attempt::Observation) {
    loop {
        let obs = observe(cell).unwrap();
        match machine.phase_done(&obs) {
            Step::Stream { phase: Phase::Settle, trajectory } => stream(cell, *trajectory, physics, Phase::Settle),
            step => return (step, obs),
        }
    }
}

#[test]
fn a_gripper_closing_on_air_is_retried_with_the_next_grasp_and_a_one_gripper_hold_is_caught_at_liftoff() {
    let templates = vec![tests::cell_template(ChairKind::Dining, 0)];
    // the retry on the first detection's list (the fresh look: episode_relook.rs)
    let cfg = EpisodeConfig { seed: 7, relook: false, ..Default::default() };
    let dining = chair("dining:3");
    let ep = run_episode(&dining, &templates, &cfg).unwrap();
    assert!(ep.report.lifted, "the scene's own episode lifts: {}", ep.report.reason);
    let good = ep.artifacts.chosen.clone().unwrap();

    // 1. closed on air → retry → lifted
    let mut result = ep.artifacts.detect.clone().unwrap();
    let back = Isometry3::from(Translation3::new(0.0, 0.0, -0.12));
    let mut air = good.clone();
    for a in &mut air.grasp.arms {
        a.X_WG *= back;
    }
    result.grasps = vec![air.clone(), good.clone()];
    let X_WT = [air.grasp.arms[0].X_WG, air.grasp.arms[1].X_WG];
    let plan = plan_dual(&ArmScene::ur10_cell(None), &X_WT, air.arms(), &cfg.plan).expect("the pulled-back grasps plan");
    let (exec, _) = execute_ranked(&dining, &result, 0, plan, &cfg).unwrap();
    for a in &exec.attempts {
        eprintln!("attempt {} grasp {}: {} at grasp {:?}", a.number, a.rank, a.reason, a.at_grasp);
    }
    assert_eq!(exec.attempts.len(), 2, "{:?}", exec.attempts);
    assert_eq!(exec.attempts[0].rank, 0);
    assert!(matches!(exec.attempts[0].end, Some(AttemptEnd::ClosedOnNothing { .. })), "{:?}", exec.attempts[0]);
    assert!(exec.attempts[0].reason.contains("closed on nothing"), "{}", exec.attempts[0].reason);
    assert_eq!((exec.attempts[1].rank, exec.attempts[1].end.clone()), (1, Some(AttemptEnd::Lifted)));
    assert_eq!(exec.gave_up, None);
    assert!(exec.verdict.lifted, "the retry lifts: {}", exec.verdict);

    // 2. a one-gripper hold at lift-off
    let p = CheckParams::default();
    let plan = plan_dual(&ArmScene::ur10_cell(None), &[good.grasp.arms[0].X_WG, good.grasp.arms[1].X_WG], good.arms(), &cfg.plan).unwrap();
    let mut cell = RobotCell::new(&dining.body, plan.home, &cfg.physics).unwrap();
    let mut machine = Attempts::new(p);
    let Step::Stream { phase: Phase::Reach, trajectory } = machine.begin(0, &plan, expected_widths(&good)) else { panic!("reach first") };
    stream(&mut cell, *trajectory, &cfg.physics, Phase::Reach);
    let (step, at_grasp) = decide(&mut machine, &mut cell, &cfg.physics);
    let expected = machine.records()[0].expected_width;
    assert_eq!(check_grasp(&at_grasp.grippers, &expected, &p), Ok(()), "both hold at the grasp: {:?}", at_grasp.grippers);
    let Step::Stream { phase: Phase::Liftoff, trajectory } = step else { panic!("lift-off after a good grasp") };
    // gripper b lets go, as a gripper that lost its part
    cell.set_gripper(1, GripperAction::Open { speed: 0.1 });
    stream(&mut cell, *trajectory, &cfg.physics, Phase::Liftoff);
    let (step, at_liftoff) = decide(&mut machine, &mut cell, &cfg.physics);
    let verdict = check_liftoff(&at_grasp, &at_liftoff, &p);
    assert!(matches!(verdict, Err(AttemptEnd::LostAtLiftoff { arm: control::cell::ArmId::B, .. })), "{verdict:?}, {:?}", at_liftoff.grippers);
    assert!(at_liftoff.grippers[0].object_detected, "gripper a still holds: {:?}", at_liftoff.grippers[0]);
    // the machine: set down, release, then the next grasp from where the arms are
    let Step::Stream { phase: Phase::SetDown, trajectory } = step else { panic!("set down after a failed lift-off: {step:?}") };
    stream(&mut cell, *trajectory, &cfg.physics, Phase::SetDown);
    let end = observe(&cell).unwrap();
    assert!(end.grippers.iter().all(|g| !g.object_detected), "released: {:?}", end.grippers);
    let Step::Replan { after_rank: 0, q } = machine.phase_done(&end) else { panic!("replan after the set-down") };
    assert_eq!(q, end.q);
    let knots = phases::PlanKnots::of(&plan, &p).unwrap();
    let pre = control::plan::dual_plan::tcp_poses(&knots.approach[0]);
    assert!((cell.tcp_pose(0).unwrap().translation.vector - pre[0].translation.vector).norm() < 0.01, "arm a backed out to its pre-grasp");
    let r = &machine.records()[0];
    assert!(matches!(r.end, Some(AttemptEnd::LostAtLiftoff { arm: control::cell::ArmId::B, .. })), "{r:?}");
    assert!(r.reason.contains("gripper b lost the chair at lift-off"), "{}", r.reason);
}
