//! Reachability with whole-arm collision checking, one status per grasp.
//!
//! Steps per grasp (pure function, no I/O):
//! 1. `assign_arms`: the grasp's arm.
//! 2. `candidate_solutions`: every analytic IK solution within limits, each
//!    shifted by ±2π to the equivalent nearest the arm's reference configuration
//!    (where it is now; home by default), sorted by joint distance to it (the
//!    shortest, least contorted move first).
//! 3. `track_approach`: from the grasp back to the pre-grasp (default 0.15 m along
//!    -z of the TCP) in equal Cartesian steps, at each step the IK solution nearest
//!    to the previous one; a joint jump larger than `max_joint_step` is a branch
//!    flip (a singularity on the way) and rejects that candidate.
//! 4. `check_static`: every path sample against the floor and the chair mesh.
//! 5. `track_lift` (unless `lift` is `None`): the lift after the grasp (default
//!    0.3 m up in W) must have IK all along without a branch flip — what decides
//!    in practice, since the chair is at the edge of the UR10's reach.
//! 6. pairs of surviving candidates of both arms, cheapest first, checked against
//!    each other at every (simultaneous) approach and lift sample; the first free
//!    pair wins.
//!
//! The reported status of a rejected grasp is that of its best candidate (the
//! first in step 2's order): why the most natural arm shape fails.

use super::assignment::assign_arms;
use super::q_reach::{grasp_terms, q_reach};
use crate::cell::{home, ik_tcp_world, p_WB, ArmId};
use crate::collision::{Collision, Obstacle, Scene};
use crate::kinematics::{IkStatus, Joints, UR10_LIMITS};
use nalgebra::{Isometry3, Point3, Vector3};

#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ReachConfig {
    pub r: f64,
    pub phi: f64,
    pub w_pos: f64,
    pub w_ang: f64,
    pub pregrasp_distance: f64,
    pub approach_steps: usize,
    pub max_joint_step: f64,
    /// World displacement of both TCPs after the grasp (the lift) that must be
    /// feasible too — IK all along, no branch flip, no arm-arm collision — or
    /// `None` to check the grasp and approach only (the paper's definition).
    pub lift: Option<Vector3<f64>>,
    pub lift_steps: usize,
    /// Reference configurations of arm a and arm b that IK solutions are wrapped
    /// toward and ranked by (the arms' current joints); `None`: the home poses.
    pub reference: Option<[Joints; 2]>,
}

impl Default for ReachConfig {
    fn default() -> Self {
        ReachConfig { r: 1.5, phi: std::f64::consts::FRAC_PI_2, w_pos: 0.5, w_ang: 0.5, pregrasp_distance: 0.15, approach_steps: 10, max_joint_step: 0.35, lift: Some(Vector3::new(0.0, 0.0, 0.3)), lift_steps: 15, reference: None }
    }
}

#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Phase {
    Grasp,
    PreGrasp,
    Approach,
    Lift,
}

/// Status of one grasp.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
#[serde(rename_all = "snake_case", tag = "status")]
pub enum GraspStatus {
    Reachable,
    NoIk { ik_status: IkStatus },
    /// The approach path has no IK solution at some step, or flips branch.
    NoPath { phase: Phase },
    Collision { phase: Phase, link: String, with: Obstacle },
}

/// The joint path of one arm from pre-grasp (index 0) to grasp (last), and on
/// from the grasp (`lift[0]` = grasp) through the lift when it was checked.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct ApproachPath {
    pub arm: ArmId,
    pub q: Vec<Joints>,
    pub X_WT: Vec<Isometry3<f64>>,
    pub lift: Vec<Joints>,
}

#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct GraspReport {
    pub arm: ArmId,
    #[serde(flatten)]
    pub status: GraspStatus,
    pub ik_solutions: usize,
    pub distance: f64,
    pub angle_xy_deg: f64,
    /// Joint angles at the grasp when reachable.
    pub q: Option<Joints>,
}

#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct DualReach {
    pub reachable: bool,
    pub q_reach: f64,
    pub grasps: [GraspReport; 2],
    #[serde(skip)]
    pub paths: Option<[ApproachPath; 2]>,
}

fn arm_index(arm: ArmId) -> usize {
    match arm {
        ArmId::A => 0,
        ArmId::B => 1,
    }
}

fn joint_distance(a: &Joints, b: &Joints) -> f64 {
    (0..6).map(|i| (a[i] - b[i]).abs()).fold(0.0, f64::max) + 1e-3 * (0..6).map(|i| (a[i] - b[i]).abs()).sum::<f64>()
}

/// Step 2 (`reference`: the configuration to wrap toward and rank by).
pub fn candidate_solutions(arm: ArmId, X_WT: &Isometry3<f64>, reference: &Joints) -> (IkStatus, Vec<Joints>) {
    let res = ik_tcp_world(arm, X_WT);
    let h = *reference;
    let mut c: Vec<Joints> = res.solutions.iter().filter_map(|q| UR10_LIMITS.nearest_equivalent(q, &h)).collect();
    c.sort_by(|a, b| joint_distance(a, &h).total_cmp(&joint_distance(b, &h)));
    (res.status, c)
}

/// IK solution for `X` nearest to `q_prev` (±2π shifts included), if any.
pub fn nearest_solution(arm: ArmId, X: &Isometry3<f64>, q_prev: &Joints) -> Option<Joints> {
    let res = ik_tcp_world(arm, X);
    res.solutions
        .iter()
        .filter_map(|q| UR10_LIMITS.nearest_equivalent(q, q_prev))
        .min_by(|a, b| joint_distance(a, q_prev).total_cmp(&joint_distance(b, q_prev)))
}

/// Step 3: Cartesian straight line from the pre-grasp to the grasp; `None` on a
/// missing IK or a branch flip.
pub fn track_approach(arm: ArmId, X_WT: &Isometry3<f64>, q_grasp: &Joints, cfg: &ReachConfig) -> Option<ApproachPath> {
    let n = cfg.approach_steps.max(1);
    let mut qs = vec![*q_grasp];
    let mut xs = vec![*X_WT];
    for k in (0..n).rev() {
        let back = cfg.pregrasp_distance * (1.0 - k as f64 / n as f64);
        let X = X_WT * Isometry3::translation(0.0, 0.0, -back);
        let prev = *qs.last().unwrap();
        let q = nearest_solution(arm, &X, &prev)?;
        if (0..6).any(|i| (q[i] - prev[i]).abs() > cfg.max_joint_step) {
            return None;
        }
        qs.push(q);
        xs.push(X);
    }
    qs.reverse();
    xs.reverse();
    Some(ApproachPath { arm, q: qs, X_WT: xs, lift: vec![] })
}

/// The lift: the TCP translated by `d · k / n` in the world, k = 0..=n, IK nearest to
/// the previous step; `None` on a missing IK or a branch flip.
pub fn track_lift(arm: ArmId, X_WT: &Isometry3<f64>, q_grasp: &Joints, d: &Vector3<f64>, n: usize, max_step: f64) -> Option<Vec<Joints>> {
    let n = n.max(1);
    let mut qs = vec![*q_grasp];
    for k in 1..=n {
        let X = nalgebra::Translation3::from(d * (k as f64 / n as f64)) * X_WT;
        let prev = *qs.last().unwrap();
        let q = nearest_solution(arm, &X, &prev)?;
        if (0..6).any(|i| (q[i] - prev[i]).abs() > max_step) {
            return None;
        }
        qs.push(q);
    }
    Some(qs)
}

fn phase_of(k: usize, n: usize) -> Phase {
    if k == n {
        Phase::Grasp
    } else if k == 0 {
        Phase::PreGrasp
    } else {
        Phase::Approach
    }
}

/// Steps 3-4 for one candidate: the path or why not.
fn candidate_path(scene: &Scene, arm: ArmId, X_WT: &Isometry3<f64>, q: &Joints, cfg: &ReachConfig) -> Result<ApproachPath, GraspStatus> {
    // The grasp itself first: its collision is the most telling status.
    if let Some(Collision { link, with }) = scene.check_static(arm_index(arm), q) {
        return Err(GraspStatus::Collision { phase: Phase::Grasp, link, with });
    }
    let mut path = track_approach(arm, X_WT, q, cfg).ok_or(GraspStatus::NoPath { phase: Phase::Approach })?;
    let n = path.q.len() - 1;
    for (k, qk) in path.q.iter().enumerate().rev() {
        if let Some(Collision { link, with }) = scene.check_static(arm_index(arm), qk) {
            return Err(GraspStatus::Collision { phase: phase_of(k, n), link, with });
        }
    }
    if let Some(d) = cfg.lift {
        // The chair moves with the gripper: only the floor matters (checked
        // without the chair mesh).
        path.lift = track_lift(arm, X_WT, q, &d, cfg.lift_steps, cfg.max_joint_step).ok_or(GraspStatus::NoPath { phase: Phase::Lift })?;
    }
    Ok(path)
}

/// One grasp by one given arm alone (steps 2-5, no other arm): `Reachable` when
/// some IK candidate has a collision-free approach (and lift, when configured);
/// else the status of the best candidate. A necessary condition for any dual grasp
/// that gives this grasp to `arm` — the grasp database uses it to drop, before
/// pairing, hypotheses that no arm of the cell can execute.
pub fn assess_single(scene: &Scene, arm: ArmId, X_WT: &Isometry3<f64>, cfg: &ReachConfig) -> GraspStatus {
    let reference = cfg.reference.map(|r| r[arm_index(arm)]).unwrap_or_else(|| home(arm));
    let (ik_status, cands) = candidate_solutions(arm, X_WT, &reference);
    let mut first = None;
    for q in &cands {
        match candidate_path(scene, arm, X_WT, q, cfg) {
            Ok(_) => return GraspStatus::Reachable,
            Err(s) => {
                first.get_or_insert(s);
            }
        }
    }
    first.unwrap_or(GraspStatus::NoIk { ik_status })
}

/// Reachability of a dual grasp: a status per grasp, Q_reach, and the approach
/// paths when both are reachable together.
pub fn assess_dual(scene: &Scene, X_WT: &[Isometry3<f64>; 2], named: [Option<ArmId>; 2], cfg: &ReachConfig) -> DualReach {
    let p: [Point3<f64>; 2] = [Point3::from(X_WT[0].translation.vector), Point3::from(X_WT[1].translation.vector)];
    let z: [Vector3<f64>; 2] = [X_WT[0].rotation * Vector3::z(), X_WT[1].rotation * Vector3::z()];
    let arms = assign_arms(p, named);
    let b = [p_WB(arms[0]), p_WB(arms[1])];
    let score = q_reach(p, z, b, cfg.r, cfg.phi, cfg.w_pos, cfg.w_ang);
    let mut reports = Vec::new();
    let mut survivors: Vec<Vec<ApproachPath>> = Vec::new();
    for i in 0..2 {
        let (dist, ang) = grasp_terms(&p[i], &b[i], &z[i]);
        let reference = cfg.reference.map(|r| r[arm_index(arms[i])]).unwrap_or_else(|| home(arms[i]));
        let (ik_status, cands) = candidate_solutions(arms[i], &X_WT[i], &reference);
        let mut status = if cands.is_empty() { Some(GraspStatus::NoIk { ik_status }) } else { None };
        let mut ok = Vec::new();
        for q in &cands {
            match candidate_path(scene, arms[i], &X_WT[i], q, cfg) {
                Ok(path) => ok.push(path),
                Err(s) => {
                    if status.is_none() {
                        status = Some(s);
                    }
                }
            }
        }
        reports.push(GraspReport {
            arm: arms[i],
            status: if ok.is_empty() { status.unwrap_or(GraspStatus::NoIk { ik_status }) } else { GraspStatus::Reachable },
            ik_solutions: cands.len(),
            distance: dist,
            angle_xy_deg: ang.to_degrees(),
            q: None,
        });
        survivors.push(ok);
    }
    let mut paths = None;
    if !survivors[0].is_empty() && !survivors[1].is_empty() {
        // Step 5: both arms approach at the same time, sample by sample.
        let scene_order = |i: usize| arm_index(arms[i]);
        'outer: for pa in &survivors[0] {
            for pb in &survivors[1] {
                let mut hit: Option<Collision> = None;
                let approach = (0..pa.q.len()).rev().map(|k| (&pa.q[k], &pb.q[k]));
                let lift = (1..pa.lift.len().min(pb.lift.len())).map(|k| (&pa.lift[k], &pb.lift[k]));
                for (q0, q1) in approach.chain(lift) {
                    let (qa, qb) = if scene_order(0) == 0 { (q0, q1) } else { (q1, q0) };
                    if let Some(c) = scene.check_arms(qa, qb) {
                        hit = Some(c);
                        break;
                    }
                }
                match hit {
                    None => {
                        paths = Some([pa.clone(), pb.clone()]);
                        break 'outer;
                    }
                    Some(c) => {
                        if reports[0].status == GraspStatus::Reachable {
                            // Record the first (most natural) pair's collision.
                            let (la, lb) = match &c.with {
                                Obstacle::OtherArm { link } => (c.link.clone(), link.clone()),
                                _ => (c.link.clone(), String::new()),
                            };
                            let (l0, l1) = if scene_order(0) == 0 { (la, lb) } else { (lb, la) };
                            reports[0].status = GraspStatus::Collision { phase: Phase::Grasp, link: l0.clone(), with: Obstacle::OtherArm { link: l1.clone() } };
                            reports[1].status = GraspStatus::Collision { phase: Phase::Grasp, link: l1, with: Obstacle::OtherArm { link: l0 } };
                        }
                    }
                }
            }
        }
        if let Some(ps) = &paths {
            for i in 0..2 {
                reports[i].status = GraspStatus::Reachable;
                reports[i].q = ps[i].q.last().copied();
            }
        }
    }
    let grasps: [GraspReport; 2] = [reports[0].clone(), reports[1].clone()];
    DualReach { reachable: paths.is_some(), q_reach: score, grasps, paths }
}
