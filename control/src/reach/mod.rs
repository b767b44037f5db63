//! Reachability of dual grasps (DESIGN.md §3 step 13) and what the paper left out.
//!
//! * [`grasp_json`]: the dual grasp JSON of DESIGN.md §6, validated.
//! * [`assignment`]: each grasp to the nearest arm, one grasp per arm.
//! * [`q_reach`]: the paper's reachability score.
//! * [`check`]: IK within limits, whole-arm collision (chair, floor, other arm) at
//!   the grasp and along the approach from the pre-grasp, a status per grasp.

pub mod assignment;
pub mod check;
pub mod grasp_json;
pub mod q_reach;

pub use assignment::assign_arms;
pub use check::{assess_dual, assess_single, ApproachPath, DualReach, GraspReport, GraspStatus, Phase, ReachConfig};
pub use grasp_json::{DualGrasp, GraspError};
pub use q_reach::q_reach;
