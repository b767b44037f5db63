//! Kinematics of a UR-type arm.
//!
//! * [`dh`]: the UR10's published DH parameters and forward kinematics of the
//!   standard DH chain `T_06 = prod Rz(q_i) Tz(d_i) Tx(a_i) Rx(alpha_i)`.
//! * [`urdf_chain`]: any serial arm from a URDF file (urdf-rs), its forward
//!   kinematics and its collision solids; the bundled `urdf/ur10_2f140.urdf` is
//!   tested to give the same FK as the DH model.
//! * [`limits`]: joint limits and the ±2π wrapping of revolute joints.
//! * [`ik_analytic`]: closed-form IK (up to 8 solutions) with a status for
//!   unreachable and singular poses.
//! * [`ik_numeric`]: damped least squares IK, the numeric reference the analytic
//!   solver is tested against.

pub mod dh;
pub mod ik_analytic;
pub mod ik_numeric;
pub mod limits;
pub mod urdf_chain;

pub use dh::{UrParams, UR10};
pub use ik_analytic::{solve_ik, IkResult, IkStatus};
pub use limits::{JointLimits, UR10_LIMITS};
pub use urdf_chain::{ChainError, SerialChain};

/// Joint configuration of a 6-axis arm (rad).
pub type Joints = [f64; 6];
