//! Grasp transfer from a template onto an observed chair (DESIGN.md section 3,
//! steps 11-12).
//!
//! - [`warp`]: F(z) from a registration's template correspondences (the paper's
//!   kernel-weighted mean displacement, and the first-order version that is
//!   exact for affine deformations; the default).
//! - [`orientation`]: frames by `L(r) = F(alpha r + p) - F(p)` and Gram-Schmidt
//!   with z first; contact normals by the inverse-transpose Jacobian.
//! - [`reconstruct`]: the observed chair's mesh as the template mesh warped by
//!   F, and its distance to a true surface.
//! - [`robust`]: whether a transferred grasp still closes with its TCP shifted
//!   by the registration's error, and how large that error is taken to be
//!   (sized to the detection's estimated surface fit).
//! - [`observed`]: whether a transferred grasp agrees with what the cameras
//!   saw: the open gripper clear of the observed cloud at the pre-grasp, along
//!   the approach and at the grasp, and observed points between its pads.

pub mod observed;
pub mod orientation;
pub mod reconstruct;
pub mod robust;
pub mod warp;

pub use orientation::{transfer_contact, transfer_pose, transfer_rotation, TransferError};
pub use reconstruct::{mean_distance_to_mesh, warp_mesh};
pub use warp::{Warp, WarpError, WarpOrder};
