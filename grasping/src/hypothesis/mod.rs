//! Grasp hypotheses on a template (DESIGN.md §3 steps 2-4).
//!
//! For each sampled surface point, [`antipodal::propose_grasp`] runs the paper's
//! Algorithm 1 (antipodal point, palm point, TCP pose) on a k-d tree of the
//! oriented cloud; [`collision::ChairCollider`] rejects poses where the opened
//! gripper intersects the mesh; [`simulate::close_fingers`] closes each finger
//! on its own until its pad touches and records one contact per finger.
//! [`sample_hypotheses`] runs the three steps over many samples (rayon) and
//! counts every sample as accepted, rejected by constraints, rejected by
//! collision or rejected by the grasp simulation.

pub mod antipodal;
pub mod collision;
pub mod simulate;

pub use antipodal::{propose_grasp, AntipodalParams, OrientedCloud};
pub use collision::{ChairCollider, CollisionError};
pub use simulate::{close_fingers, SimulationFailure};

use nalgebra::Isometry3;
use rayon::prelude::*;

use crate::analysis::Contact;
use crate::gripper::GripperParams;

/// A grasp that passed constraints, collision and simulation.
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct GraspHypothesis {
    /// TCP pose in W (columns of the rotation: x, y = closing, z = approach).
    pub X_WG: Isometry3<f64>,
    /// One contact per finger: [+y pad, -y pad], outward normals.
    pub contacts: [Contact; 2],
    /// Inner-face positions of the two pads when closed on the object (|y| in G).
    pub closed_y: [f64; 2],
    /// Index of the sample point that generated it.
    pub sample: usize,
    /// Which arms of the UR10 cell ([a, b]) can execute it alone, when checked
    /// (`BuildOptions::cell_reach`); `None`: not checked, any pairing allowed.
    #[serde(default)]
    pub reach_arms: Option<[bool; 2]>,
    /// The same with the template turned about its footprint centre by k/N of
    /// a full turn, k = 1..N (`BuildOptions::cell_reach_turns` = N; empty for 1).
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub reach_turns: Vec<TurnedReach>,
}

/// Reachability of a hypothesis with its template turned ([`GraspHypothesis::reach_turns`]).
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct TurnedReach {
    /// The TCP position with the template turned (world frame).
    pub p_WG: [f64; 3],
    /// Which arms ([a, b]) can execute it alone there.
    pub arms: [bool; 2],
}

/// What happened to one sample.
#[derive(Debug, Clone, PartialEq)]
pub enum SampleOutcome {
    Accepted(GraspHypothesis),
    RejectedConstraints,
    RejectedCollision,
    RejectedSimulation(SimulationFailure),
}

/// Counts over all samples (they partition `samples`).
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
pub struct SampleCounts {
    pub samples: usize,
    pub accepted: usize,
    pub rejected_constraints: usize,
    pub rejected_collision: usize,
    /// Passed constraints and collision, but a finger could not touch with its pad.
    pub rejected_simulation: usize,
}

/// Steps 2-4 for one sample point.
pub fn evaluate_sample(
    cloud: &OrientedCloud,
    index: usize,
    params: &AntipodalParams,
    gripper: &GripperParams,
    collider: &ChairCollider,
) -> SampleOutcome {
    let Some(X_WG) = propose_grasp(cloud, index, params, gripper) else {
        return SampleOutcome::RejectedConstraints;
    };
    if collider.gripper_collides(&X_WG, gripper, gripper.max_opening / 2.0, gripper.max_opening / 2.0) {
        return SampleOutcome::RejectedCollision;
    }
    match close_fingers(collider, gripper, &X_WG) {
        Ok((contacts, closed_y)) => SampleOutcome::Accepted(GraspHypothesis { X_WG, contacts, closed_y, sample: index, reach_arms: None, reach_turns: Vec::new() }),
        Err(f) => SampleOutcome::RejectedSimulation(f),
    }
}

/// Run steps 2-4 over samples `0..samples` of the cloud (in parallel); returns
/// the accepted hypotheses in sample order and the counts. `progress` is called
/// with the number of finished samples (from worker threads).
pub fn sample_hypotheses(
    cloud: &OrientedCloud,
    samples: usize,
    params: &AntipodalParams,
    gripper: &GripperParams,
    collider: &ChairCollider,
    progress: &(dyn Fn(u64) + Sync),
) -> (Vec<GraspHypothesis>, SampleCounts) {
    let samples = samples.min(cloud.len());
    let outcomes: Vec<SampleOutcome> = (0..samples)
        .into_par_iter()
        .map(|i| {
            let o = evaluate_sample(cloud, i, params, gripper, collider);
            progress(1);
            o
        })
        .collect();
    let mut counts = SampleCounts { samples, ..Default::default() };
    let mut accepted = Vec::new();
    for o in outcomes {
        match o {
            SampleOutcome::Accepted(h) => {
                counts.accepted += 1;
                accepted.push(h);
            }
            SampleOutcome::RejectedConstraints => counts.rejected_constraints += 1,
            SampleOutcome::RejectedCollision => counts.rejected_collision += 1,
            SampleOutcome::RejectedSimulation(_) => counts.rejected_simulation += 1,
        }
    }
    (accepted, counts)
}
