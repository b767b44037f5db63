//! Stage `execute`: stream a dual-arm plan into the Bullet cell as the controller
//! process does, then hold and judge.
//!
//! The controller's stream core ([`stream_core::Streamer`]) turns the plan into
//! fixed-rate setpoints (the plan's rate, 500 Hz by default); each setpoint becomes
//! both arms' servo targets for `period / dt` physics steps; the trajectory's
//! gripper event closes the grippers with the controller's speed and force
//! (`control::bus::translate::{CLOSE_SPEED, CLOSE_FORCE}`). After the goal the cell
//! holds the last setpoint for `hold_s` of simulated time, then the verdict is
//! taken over the last `verdict.hold_seconds`.

#![allow(non_snake_case)]

use std::time::Instant;

use control::bus::translate::{CLOSE_FORCE, CLOSE_SPEED};
use control::plan::DualPlan;
use serde::Serialize;
use stream_core::{Event, StreamState, Streamer};

use crate::physics::bullet::PhysicsError;
use crate::physics::cell::{GripperAction, RobotCell};
use crate::physics::chair_body::ChairBody;
use crate::physics::lift::LiftConfig;
use crate::physics::verdict::{Verdict, VerdictParams};

/// Simulated time at which each phase began (s from the start of the stream).
#[derive(Debug, Clone, Copy, Default, Serialize, PartialEq)]
pub struct PhaseTimes {
    pub approach: f64,
    pub close: f64,
    pub lift: f64,
    pub hold: f64,
    pub end: f64,
    /// When both grippers first reported an object (None: they never did).
    pub grasped: Option<f64>,
    /// Distance of each measured TCP from the setpoint's TCP when the close
    /// command went out (m): how well the arms tracked the approach.
    pub tracking_error_at_close: [f64; 2],
}

/// What the execution produced.
#[derive(Debug, Clone)]
pub struct Execution {
    pub verdict: Verdict,
    pub phases: PhaseTimes,
    pub wall_seconds: f64,
    /// Chair pose and TCP poses at the end (for pictures).
    pub X_WC_end: nalgebra::Isometry3<f64>,
    pub X_WT_end: [nalgebra::Isometry3<f64>; 2],
    /// Measured joint angles of arms a and b at the end.
    pub q_end: [crate::physics::cell::Joints; 2],
}

impl Execution {
    pub fn real_time_factor(&self) -> f64 {
        self.phases.end / self.wall_seconds.max(1e-9)
    }
}

/// Run `plan` on `chair` in a fresh cell. `hold_s`: simulated time after the goal.
pub fn execute(chair: &ChairBody, plan: &DualPlan, physics: &LiftConfig, hold_s: f64, verdict: &VerdictParams) -> Result<Execution, PhysicsError> {
    let wall = Instant::now();
    let mut cell = RobotCell::new(chair, plan.home, physics)?;
    let trajectory = (*plan.trajectory).clone();
    let period = trajectory.dt;
    let Some(mut stream) = Streamer::new(trajectory, u64::MAX) else {
        return Err(PhysicsError::BadArgument { call: "execute", detail: "the plan has no segment".into() });
    };
    let substeps = ((period / physics.dt).round() as u64).max(1);
    let seg_start = |name: &str| plan.segments.iter().find(|s| s.name == name).map_or(0.0, |s| s.start);
    let mut phases = PhaseTimes { approach: seg_start("approach"), close: seg_start("close"), lift: seg_start("lift"), ..Default::default() };
    let mut last = None;
    // the stream: one setpoint per period until the goal (a cap guards a broken plan)
    let cap = (plan.trajectory.duration() / period).ceil() as u64 + 10;
    for _ in 0..cap {
        let sp = stream.next_setpoint();
        let (qa, qb) = (std::array::from_fn(|i| sp.q[i]), std::array::from_fn(|i| sp.q[6 + i]));
        let (va, vb) = (std::array::from_fn(|i| sp.qd[i]), std::array::from_fn(|i| sp.qd[6 + i]));
        cell.set_joint_target(0, &qa, &va);
        cell.set_joint_target(1, &qb, &vb);
        let gripper = match sp.event {
            Event::GripperClose(mask) => Some((mask, GripperAction::Close { speed: CLOSE_SPEED, force: CLOSE_FORCE })),
            Event::GripperOpen(mask) => Some((mask, GripperAction::Open { speed: CLOSE_SPEED })),
            Event::None => None,
        };
        if let Some((mask, action)) = gripper {
            for g in (0..2).filter(|g| mask & (1 << g) != 0) {
                cell.set_gripper(g, action);
            }
            // how far each TCP is from the plan when the fingers start to close
            if let GripperAction::Close { .. } = action {
                let planned = control::plan::dual_plan::tcp_poses(&sp.q);
                for g in 0..2 {
                    let measured = cell.tcp_pose(g)?;
                    phases.tracking_error_at_close[g] = (measured.translation.vector - planned[g].translation.vector).norm();
                }
            }
        }
        for _ in 0..substeps {
            cell.step()?;
        }
        last = Some((qa, qb));
        if sp.state != StreamState::Running {
            break;
        }
    }
    // hold the goal
    phases.hold = cell.time();
    // slip counts from the start of the lift if the grippers never both reported an object
    cell.mark_grasped(phases.lift);
    if let Some((qa, qb)) = last {
        cell.set_joint_target(0, &qa, &[0.0; 6]);
        cell.set_joint_target(1, &qb, &[0.0; 6]);
    }
    let hold_steps = (hold_s / physics.dt).round() as u64;
    for _ in 0..hold_steps {
        cell.step()?;
    }
    phases.end = cell.time();
    phases.grasped = cell.grasped_at();
    let verdict = cell.verdict(verdict);
    Ok(Execution {
        verdict,
        phases,
        wall_seconds: wall.elapsed().as_secs_f64(),
        X_WC_end: cell.chair_pose()?,
        X_WT_end: [cell.tcp_pose(0)?, cell.tcp_pose(1)?],
        q_end: [cell.joint_state(0)?.position, cell.joint_state(1)?.position],
    })
}
