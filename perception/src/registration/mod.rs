//! Non-rigid registration of a template chair onto an observed cloud
//! (DESIGN.md section 3, step 10).
//!
//! - [`command`]: the `register` subcommand (plain `x y z` in and out).
//! - [`cpd`]: non-rigid Coherent Point Drift, the EM loop, parameters, result.
//! - [`estep`]: the streamed, parallel, vectorised E-step.
//! - [`kernel`]: the Gaussian kernel G and its low-rank (dominant eigenpairs)
//!   approximation for the fast M-step.
//! - [`matching`]: pick the template that explains the observed cloud best;
//!   residual and coverage as the detection's confidence.
//! - [`normalize`]: coordinate normalisation (none / joint / separate as the
//!   reference C++ code does).
//! - [`parts`]: template parts the observation shows are absent (a four-legged
//!   template on a three-legged stool).
//! - [`visibility`]: which template points face a camera (register only those).
//! - [`xyz`]: plain `x y z` text clouds, as other CPD programs read and write.

pub mod command;
pub mod cpd;
pub mod estep;
pub mod kernel;
pub mod matching;
pub mod normalize;
pub mod parts;
pub mod visibility;
pub mod xyz;

pub use cpd::{register_nonrigid, register_visible, CpdError, CpdParams, CpdResult, CpdStats, CpdStatus, DisplacementField};
pub use normalize::Normalization;
