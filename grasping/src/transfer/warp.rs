//! The warp F that carries template-frame points onto the observed chair
//! (DESIGN.md section 3, step 11).
//!
//! From a registration we know, for every template point `y_j`, where it went:
//! `y'_j`, displacement `d_j = y'_j - y_j`. The paper defines
//! `F(z) = z + sum_j w_j d_j / sum_j w_j` over the k nearest template points of
//! z with Gaussian weights `w_j = exp(-|z - y_j|^2 / (2 h^2))`
//! ([`WarpOrder::Mean`]). That is a zeroth-order (Shepard) interpolation: it
//! moves a grasp centre that sits off-centre among its neighbours with their
//! average instead of its own displacement, so even a uniform scaling does not
//! transfer exactly. Chairlift's default, [`WarpOrder::Linear`], is the
//! first-order moving least-squares version of the same kernel-weighted
//! neighbourhood: fit `d(y) ~ c + B (y - z)` by weighted least squares over the
//! same k neighbours and weights, and take `F(z) = z + c`. It reproduces every
//! affine deformation (translation, scaling, shear, rotation) exactly and reduces
//! to the paper's mean where the neighbourhood cannot support a gradient (a
//! small ridge term keeps the fit defined for coplanar neighbours: the
//! unsupported gradient components go to zero, i.e. back toward the mean).
//!
//! Bandwidth h: the distance to the k-th neighbour of z (scale-free: it works
//! the same on a 300-point and a 2,000-point template).

use nalgebra::{Matrix4, Point3, Vector3, Vector4};

#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum WarpOrder {
    /// The paper: kernel-weighted mean displacement.
    Mean,
    /// Kernel-weighted local affine fit (moving least squares), exact for affine maps.
    Linear,
}

/// A warp built from corresponding template points before and after registration.
#[derive(Debug, Clone)]
pub struct Warp {
    pub from: Vec<Point3<f64>>,
    pub displacement: Vec<Vector3<f64>>,
    pub k: usize,
    pub order: WarpOrder,
}

#[derive(Debug, thiserror::Error, PartialEq)]
pub enum WarpError {
    #[error("warp needs at least one template point")]
    Empty,
    #[error("template has {from} points but the registered cloud has {to}")]
    Mismatch { from: usize, to: usize },
    #[error("template point {0} is not finite")]
    NonFinite(usize),
}

impl Warp {
    pub fn new(from: &[Point3<f64>], to: &[Point3<f64>], k: usize, order: WarpOrder) -> Result<Warp, WarpError> {
        if from.is_empty() {
            return Err(WarpError::Empty);
        }
        if from.len() != to.len() {
            return Err(WarpError::Mismatch { from: from.len(), to: to.len() });
        }
        if let Some(i) = from.iter().zip(to).position(|(a, b)| !(a.coords.iter().chain(b.coords.iter()).all(|v| v.is_finite()))) {
            return Err(WarpError::NonFinite(i));
        }
        Ok(Warp {
            from: from.to_vec(),
            displacement: from.iter().zip(to).map(|(a, b)| b - a).collect(),
            k: k.clamp(1, from.len()),
            order,
        })
    }

    /// Indices and squared distances of the k nearest template points (brute force:
    /// templates hold a few hundred points).
    fn neighbours(&self, z: &Point3<f64>) -> Vec<(usize, f64)> {
        let mut d: Vec<(usize, f64)> = self.from.iter().enumerate().map(|(i, y)| (i, (y - z).norm_squared())).collect();
        let k = self.k;
        if k < d.len() {
            d.select_nth_unstable_by(k - 1, |a, b| a.1.total_cmp(&b.1));
            d.truncate(k);
        }
        d
    }

    /// F(z).
    pub fn apply(&self, z: &Point3<f64>) -> Point3<f64> {
        let nb = self.neighbours(z);
        let h2 = nb.iter().map(|n| n.1).fold(0.0, f64::max).max(1e-18);
        let weights: Vec<f64> = nb.iter().map(|n| (-n.1 / (2.0 * h2)).exp()).collect();
        let wsum: f64 = weights.iter().sum();
        let mean: Vector3<f64> = nb.iter().zip(&weights).map(|(n, w)| self.displacement[n.0] * *w).sum::<Vector3<f64>>() / wsum;
        match self.order {
            WarpOrder::Mean => z + mean,
            WarpOrder::Linear => {
                // Weighted LS for [c; B] with rows [1, (y_j - z)^T]; ridge on B only.
                let mut ata = Matrix4::<f64>::zeros();
                let mut atb = [Vector4::<f64>::zeros(); 3];
                for (n, w) in nb.iter().zip(&weights) {
                    let r = self.from[n.0] - z;
                    let a = Vector4::new(1.0, r.x, r.y, r.z);
                    ata += a * a.transpose() * *w;
                    for d in 0..3 {
                        atb[d] += a * (*w * self.displacement[n.0][d]);
                    }
                }
                let ridge = 1e-10 * (ata[(1, 1)] + ata[(2, 2)] + ata[(3, 3)]).max(1e-30);
                for i in 1..4 {
                    ata[(i, i)] += ridge;
                }
                match ata.cholesky() {
                    Some(ch) => z + Vector3::new(ch.solve(&atb[0])[0], ch.solve(&atb[1])[0], ch.solve(&atb[2])[0]),
                    None => z + mean,
                }
            }
        }
    }

    /// Finite-difference Jacobian of F at z with step `alpha`.
    pub fn jacobian(&self, z: &Point3<f64>, alpha: f64) -> nalgebra::Matrix3<f64> {
        let f0 = self.apply(z);
        let mut j = nalgebra::Matrix3::zeros();
        for i in 0..3 {
            let mut e = Vector3::zeros();
            e[i] = alpha;
            j.set_column(i, &((self.apply(&(z + e)) - f0) / alpha));
        }
        j
    }
}

#[cfg(test)]
pub(crate) mod tests {
    use super::*;

    /// A deterministic 3-D scatter (chair-sized).
    pub fn scatter(n: usize) -> Vec<Point3<f64>> {
        let mut s = 12345u64;
        let mut r = || {
            s = s.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
            (s >> 11) as f64 / (1u64 << 53) as f64
        };
        (0..n).map(|_| Point3::new(0.45 * r(), 0.45 * r(), 0.9 * r())).collect()
    }

    #[test]
    fn translation_and_scaling_transfer_exactly() {
        let y = scatter(300);
        let t = Vector3::new(0.1, -0.05, 0.03);
        let queries = [Point3::new(0.2, 0.2, 0.45), Point3::new(0.01, 0.4, 0.8), Point3::new(0.3, 0.1, 0.05)];
        for order in [WarpOrder::Mean, WarpOrder::Linear] {
            let w = Warp::new(&y, &y.iter().map(|p| p + t).collect::<Vec<_>>(), 10, order).unwrap();
            for q in &queries {
                assert!((w.apply(q) - (q + t)).norm() < 1e-12, "{order:?} translation");
            }
        }
        let s = 1.2;
        let c = Point3::new(0.2, 0.2, 0.4);
        let scaled: Vec<_> = y.iter().map(|p| c + (p - c) * s).collect();
        let lin = Warp::new(&y, &scaled, 10, WarpOrder::Linear).unwrap();
        let mean = Warp::new(&y, &scaled, 10, WarpOrder::Mean).unwrap();
        let mut mean_err = 0.0f64;
        for q in &queries {
            let want = c + (q - c) * s;
            assert!((lin.apply(q) - want).norm() < 1e-9, "linear warp under scaling: {}", (lin.apply(q) - want).norm());
            mean_err = mean_err.max((mean.apply(q) - want).norm());
        }
        // The paper's mean is not exact here (that is why Linear is the default).
        assert!(mean_err > 1e-4, "{mean_err}");
    }

    #[test]
    fn coplanar_neighbours_do_not_break_the_fit() {
        let y: Vec<_> = (0..100).map(|i| Point3::new((i % 10) as f64 * 0.05, (i / 10) as f64 * 0.05, 0.45)).collect();
        let to: Vec<_> = y.iter().map(|p| Point3::new(p.x * 1.1, p.y, p.z + 0.06)).collect();
        let w = Warp::new(&y, &to, 8, WarpOrder::Linear).unwrap();
        let q = Point3::new(0.22, 0.22, 0.45);
        assert!((w.apply(&q) - Point3::new(0.242, 0.22, 0.51)).norm() < 1e-6);
        // Off the plane: the unsupported normal gradient is zero, the rest still holds.
        let q = Point3::new(0.22, 0.22, 0.47);
        assert!((w.apply(&q) - Point3::new(0.242, 0.22, 0.53)).norm() < 1e-3);
    }

    #[test]
    fn bad_input() {
        assert_eq!(Warp::new(&[], &[], 3, WarpOrder::Linear).unwrap_err(), WarpError::Empty);
        let y = scatter(5);
        assert_eq!(Warp::new(&y, &y[..4], 3, WarpOrder::Linear).unwrap_err(), WarpError::Mismatch { from: 5, to: 4 });
    }
}
