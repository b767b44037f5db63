//! UR10 kinematics, reachability, trajectory generation and the joint-setpoint stream.
//!
//! * [`kinematics`]: DH model, URDF chains, analytic and numeric IK.
//! * [`cell`]: the two arms of the work cell (DESIGN.md §1): bases, TCP, world IK.
//! * [`collision`]: whole-arm collision solids (parry) against chair, floor, other arm.
//! * [`reach`]: dual-grasp reachability with a status per grasp and Q_reach.
//! * [`plan`]: dual-arm approach / close / lift trajectories for the stream core
//!   (crate `stream-core`, `no_std`, the embedded interpolator).
//! * [`attempt`]: closed-loop execution with retries (grasp and lift-off
//!   checks, the attempt state machine) shared by every driver.
//! * [`bus`]: `chairlift-control run`, the thin LCM layer around plan and stream.
#![allow(non_snake_case)]

pub mod attempt;
pub mod bench;
pub mod bus;
pub mod cell;
pub mod collision;
pub mod kinematics;
pub mod plan;
pub mod reach;
