//! Embedded core of the chairlift joint-trajectory controller.
//!
//! `no_std`, no allocation, deterministic (no clocks, no randomness, no global
//! state: the same calls give bit-identical setpoints). Sized by const generics:
//! `J` joints, at most `K` knots per segment, at most `S` segments.
//!
//! * [`spline`]: a segment's path `q(s)`, `s ∈ [0, 1]`: a natural cubic spline
//!   through joint-space knots at uniform `s` (the planner puts IK solutions of
//!   Cartesian waypoints there), with exact bounds on `|q'|`, `|q''|` and the
//!   position range.
//! * [`profile`]: a trapezoidal time law `s(t)` that keeps every joint inside
//!   its velocity and acceleration limits (`q̇ = q' ṡ`, `q̈ = q' s̈ + q'' ṡ²`),
//!   stretched to a whole number of stream periods so the last setpoint of a
//!   segment is exactly its last knot.
//! * [`trajectory`]: segments (moves and holds, each with an optional gripper
//!   event) in a fixed-capacity array, validated on insertion.
//! * [`streamer`]: the fixed-rate setpoint stream (seq, time, q, q̇, q̈), with a
//!   watchdog on joint-state arrival and an abort, both of which brake along the
//!   path at the segment's acceleration and then hold.
#![no_std]

pub mod profile;
pub mod spline;
pub mod streamer;
pub mod trajectory;

pub use profile::Profile;
pub use spline::JointSpline;
pub use streamer::{Setpoint, StopReason, StreamState, Streamer};
pub use trajectory::{CoreError, Event, Limits, Segment, Trajectory};

#[inline]
pub(crate) fn fabs(x: f64) -> f64 {
    libm::fabs(x)
}
#[inline]
pub(crate) fn fmax(a: f64, b: f64) -> f64 {
    if a > b {
        a
    } else {
        b
    }
}
#[inline]
pub(crate) fn fmin(a: f64, b: f64) -> f64 {
    if a < b {
        a
    } else {
        b
    }
}
