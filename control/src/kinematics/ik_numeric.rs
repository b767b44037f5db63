//! Damped least squares IK: the numeric reference for the analytic solver.

use super::dh::{matrix_to_iso, UrParams};
use super::Joints;
use nalgebra::{Isometry3, Matrix6, Vector3, Vector6};

#[derive(Debug, Clone, Copy)]
pub struct DlsOptions {
    pub max_iterations: usize,
    pub damping: f64,
    /// Converged when position and angle errors are both below this.
    pub tolerance: f64,
}

impl Default for DlsOptions {
    fn default() -> Self {
        DlsOptions { max_iterations: 300, damping: 0.05, tolerance: 1e-11 }
    }
}

/// Geometric Jacobian of the flange (rows: linear, angular) in the base frame.
pub fn jacobian(p: &UrParams, q: &Joints) -> Matrix6<f64> {
    let frames = p.fk_frames(q);
    let pe = frames[5].fixed_view::<3, 1>(0, 3).into_owned();
    let mut j = Matrix6::zeros();
    for i in 0..6 {
        let (z, o) = if i == 0 {
            (Vector3::z(), Vector3::zeros())
        } else {
            (frames[i - 1].fixed_view::<3, 1>(0, 2).into_owned(), frames[i - 1].fixed_view::<3, 1>(0, 3).into_owned())
        };
        let lin = z.cross(&(pe - o));
        j.fixed_view_mut::<3, 1>(0, i).copy_from(&lin);
        j.fixed_view_mut::<3, 1>(3, i).copy_from(&z);
    }
    j
}

/// DLS from `seed`; `Some(q)` only when it converged to the pose.
#[allow(non_snake_case)]
pub fn dls_ik(p: &UrParams, X_BF: &Isometry3<f64>, seed: &Joints, o: &DlsOptions) -> Option<Joints> {
    let mut q = *seed;
    for _ in 0..o.max_iterations {
        let x = matrix_to_iso(&p.fk_matrix(&q));
        let dp = X_BF.translation.vector - x.translation.vector;
        let dr = (X_BF.rotation * x.rotation.inverse()).scaled_axis();
        if dp.norm() < o.tolerance && dr.norm() < o.tolerance {
            return Some(q);
        }
        let e = Vector6::new(dp.x, dp.y, dp.z, dr.x, dr.y, dr.z);
        let j = jacobian(p, &q);
        // Damping fades near the solution so the last steps are Gauss-Newton.
        let lambda = o.damping * e.norm().min(1.0);
        let a = j * j.transpose() + Matrix6::identity() * (lambda * lambda);
        let step = j.transpose() * a.lu().solve(&e)?;
        let scale = (0.5 / step.amax()).min(1.0);
        for i in 0..6 {
            q[i] += scale * step[i];
        }
    }
    None
}
