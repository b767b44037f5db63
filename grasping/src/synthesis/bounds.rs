//! Upper bounds on a pair's `v1`, cheap enough to compute for every pair.
//!
//! `W_L1 = conv(W_a ∪ W_b)` lives in R^3 (force) × R^3 (torque/r). For a convex
//! body K in a product space, vol6(K) = ∫ over its force projection of the
//! volume of each torque fibre, and each fibre lies inside the torque
//! projection, so
//!
//! ```text
//! v1 <= vol3(conv(forces of a ∪ b)) * vol3(conv(torques of a ∪ b))
//!    <= vol3(ball of radius sqrt(1 + mu^2)) * vol3(bbox(torques of a ∪ b))  (level 0, a few flops)
//! ```
//!
//! since every pyramid edge force has length sqrt(1 + mu^2) and a hull lies in
//! its bounding box (the union's box is the box of the two per-hypothesis boxes).
//!
//! The product bound ignores that torque is nearly a linear function of force
//! (tau = [d]x f / r), and measured 50-6000x above v1. The shear
//! (f, tau) -> (f, tau - M f) has determinant 1 and keeps volumes, so the same
//! argument in sheared coordinates gives, for any 3x3 M,
//!
//! ```text
//! v1 <= vol3(conv(f)) * vol3(conv(tau - M f))     and symmetrically   vol3(conv(tau)) * vol3(conv(f - N tau))
//! ```
//!
//! Level 1 takes the least-squares M over the pair's 32 wrenches (two 3-D hulls):
//! measured 4-12x above v1.
//! All bounds are valid for every pair, so pruning with them never changes the result.

use nalgebra::{Matrix3, Point3, Vector3};

use crate::analysis::convex_hull::{convex_hull, HullFailure};
use crate::analysis::{grasp_wrenches, ContactModel, Wrench};
use crate::hypothesis::GraspHypothesis;

/// What the bounds need from one hypothesis (its 16 wrenches, split).
#[derive(Debug, Clone)]
pub struct HypothesisWrenches {
    pub wrenches: Vec<Wrench>,
    pub forces: Vec<Vector3<f64>>,
    pub torques: Vec<Vector3<f64>>,
    pub torque_lo: Vector3<f64>,
    pub torque_hi: Vector3<f64>,
    pub force_lo: Vector3<f64>,
    pub force_hi: Vector3<f64>,
    /// Sums of f f^T and tau f^T: a pair's least-squares shear from two additions.
    pub ff: Matrix3<f64>,
    pub tf: Matrix3<f64>,
}

impl HypothesisWrenches {
    pub fn new(h: &GraspHypothesis, model: &ContactModel) -> Self {
        let wrenches = grasp_wrenches(&h.contacts, model);
        let forces: Vec<Vector3<f64>> = wrenches.iter().map(|w| Vector3::new(w[0], w[1], w[2])).collect();
        let torques: Vec<Vector3<f64>> = wrenches.iter().map(|w| Vector3::new(w[3], w[4], w[5])).collect();
        let torque_lo = torques.iter().fold(Vector3::repeat(f64::INFINITY), |a, t| a.inf(t));
        let torque_hi = torques.iter().fold(Vector3::repeat(f64::NEG_INFINITY), |a, t| a.sup(t));
        let force_lo = forces.iter().fold(Vector3::repeat(f64::INFINITY), |a, t| a.inf(t));
        let force_hi = forces.iter().fold(Vector3::repeat(f64::NEG_INFINITY), |a, t| a.sup(t));
        let ff = forces.iter().map(|f| f * f.transpose()).sum();
        let tf = torques.iter().zip(&forces).map(|(t, f)| t * f.transpose()).sum();
        HypothesisWrenches { wrenches, forces, torques, torque_lo, torque_hi, force_lo, force_hi, ff, tf }
    }
}

/// Volume of the ball containing every pyramid edge force.
pub fn force_ball_volume(mu: f64) -> f64 {
    4.0 / 3.0 * std::f64::consts::PI * (1.0 + mu * mu).powf(1.5)
}

/// Volume of the box of the three coordinates' ranges.
fn box_volume(lo: Vector3<f64>, hi: Vector3<f64>) -> f64 {
    let e = hi - lo;
    e.x * e.y * e.z
}

/// The pair's least-squares shear: torque ~ M force over its 32 wrenches, from
/// the per-hypothesis sums (None if the forces are degenerate; any M is valid).
pub fn pair_shear(a: &HypothesisWrenches, b: &HypothesisWrenches) -> Option<Matrix3<f64>> {
    (a.ff + b.ff).try_inverse().map(|inv| (a.tf + b.tf) * inv)
}

fn sheared_torques<'a>(a: &'a HypothesisWrenches, b: &'a HypothesisWrenches) -> impl Iterator<Item = Vector3<f64>> + 'a {
    let m = pair_shear(a, b).unwrap_or_else(Matrix3::zeros);
    [a, b].into_iter().flat_map(move |h| h.torques.iter().zip(&h.forces).map(move |(t, f)| t - m * f))
}

/// Bound on the volume of the pair's force projection without a hull: the ball
/// holding every pyramid edge force, or the forces' box.
pub fn force_volume_box(a: &HypothesisWrenches, b: &HypothesisWrenches, force_ball: f64) -> f64 {
    force_ball.min(box_volume(a.force_lo.inf(&b.force_lo), a.force_hi.sup(&b.force_hi)))
}

/// Level-0 bound on v1 of the pair (a, b): [`force_volume_box`] times the box of
/// the torques or of the sheared torques `tau - M f`, whichever is smaller. A few
/// hundred flops, no hull.
pub fn v1_bound_box(a: &HypothesisWrenches, b: &HypothesisWrenches, force_ball: f64) -> f64 {
    let (mut lo, mut hi) = (Vector3::repeat(f64::INFINITY), Vector3::repeat(f64::NEG_INFINITY));
    for r in sheared_torques(a, b) {
        lo = lo.inf(&r);
        hi = hi.sup(&r);
    }
    let fibre = box_volume(a.torque_lo.inf(&b.torque_lo), a.torque_hi.sup(&b.torque_hi)).min(box_volume(lo, hi));
    force_volume_box(a, b, force_ball) * fibre
}

/// vol3(conv(tau - M f)), the hull of the sheared torques: level 1a multiplies
/// it by [`force_volume_box`], level 1b by [`force_hull_volume`].
pub fn sheared_torque_volume(a: &HypothesisWrenches, b: &HypothesisWrenches) -> f64 {
    let r: Vec<Vector3<f64>> = sheared_torques(a, b).collect();
    hull_volume_3d(&r)
}

/// vol3(conv f) of the pair's 32 forces: level 1b is this times
/// [`sheared_torque_volume`].
///
/// The symmetric product vol3(conv tau) · vol3(conv(f - N tau)) is not taken:
/// measured on dining:0 (4,000 samples, exact), of the 24,781 pairs whose force-side
/// bound reached the top of the search, the torque side pruned 164, for two more
/// 3-D hulls on each.
pub fn force_hull_volume(a: &HypothesisWrenches, b: &HypothesisWrenches) -> f64 {
    let f: Vec<Vector3<f64>> = a.forces.iter().chain(&b.forces).cloned().collect();
    hull_volume_3d(&f)
}

/// Volume of the 3-D convex hull of the points (0 for a flat set), with
/// chairlift's own hull ([`crate::analysis::convex_hull`]); qhull when round-off
/// makes that one inconsistent.
pub fn hull_volume_3d(points: &[Vector3<f64>]) -> f64 {
    match convex_hull(points) {
        Ok(h) => h.volume(),
        Err(HullFailure::Flat) => 0.0,
        Err(HullFailure::Inconsistent) => hull_volume_3d_qhull(points),
    }
}

/// [`hull_volume_3d`] by qhull alone (the reference of the tests).
pub fn hull_volume_3d_qhull(points: &[Vector3<f64>]) -> f64 {
    let n = points.len();
    if n < 4 {
        return 0.0;
    }
    let centroid: Vector3<f64> = points.iter().sum::<Vector3<f64>>() / n as f64;
    // qhull's stderr is captured (a temporary file per hull) only for nearly flat
    // sets, the ones it may fail on; the others cannot print anything.
    let mut scatter = nalgebra::Matrix3::zeros();
    for p in points {
        let d = p - centroid;
        scatter += d * d.transpose();
    }
    let ev = scatter.symmetric_eigenvalues();
    let nearly_flat = !(ev.min() > ev.max() * 1e-10);
    let builder = match qhull::Qh::builder().qhull_args(["Qt"]) {
        Ok(b) => b.compute(true).capture_stderr(nearly_flat),
        Err(_) => return 0.0,
    };
    let Ok(qh) = builder.build_from_iter(points.iter().map(|p| [p.x, p.y, p.z])) else {
        return 0.0; // flat or degenerate
    };
    let c = Point3::from(centroid);
    let mut vol = 0.0;
    for facet in qh.facets() {
        let Some(vs) = facet.vertices() else { continue };
        let p: Vec<Point3<f64>> = vs.iter().filter_map(|v| v.point().map(|q| Point3::new(q[0], q[1], q[2]))).collect();
        if p.len() >= 3 {
            vol += ((p[0] - c).cross(&(p[1] - c))).dot(&(p[2] - c)).abs() / 6.0;
        }
    }
    vol
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::analysis::{wrench_hull_metrics, Contact};
    use nalgebra::{Isometry3, Point3};
    use rand::{Rng, SeedableRng};
    use rand_chacha::ChaCha8Rng;

    #[test]
    fn unit_cube_volume() {
        let pts: Vec<Vector3<f64>> = (0..8).map(|i| Vector3::new((i & 1) as f64, ((i >> 1) & 1) as f64, ((i >> 2) & 1) as f64)).collect();
        assert!((hull_volume_3d(&pts) - 1.0).abs() < 1e-12);
        assert!((hull_volume_3d_qhull(&pts) - 1.0).abs() < 1e-12);
    }

    /// The own 3-D hull gives qhull's volume on the bounds' real inputs (a pair's
    /// 32 forces and its sheared torques) without falling back.
    #[test]
    fn own_3d_hull_agrees_with_qhull_on_pair_wrenches() {
        let mut rng = ChaCha8Rng::seed_from_u64(5);
        let model = ContactModel { mu: 0.8, com: Point3::new(0.0, 0.0, 0.45), r: 0.6 };
        for _ in 0..40 {
            let a = HypothesisWrenches::new(&random_hyp(&mut rng), &model);
            let b = HypothesisWrenches::new(&random_hyp(&mut rng), &model);
            let f: Vec<Vector3<f64>> = a.forces.iter().chain(&b.forces).cloned().collect();
            let t: Vec<Vector3<f64>> = a.torques.iter().chain(&b.torques).cloned().collect();
            let m = pair_shear(&a, &b).unwrap();
            let sheared: Vec<Vector3<f64>> = f.iter().zip(&t).map(|(x, y)| y - m * x).collect();
            for set in [&f, &t, &sheared] {
                let own = convex_hull(set).expect("own hull").volume();
                let qh = hull_volume_3d_qhull(set);
                assert!((own - qh).abs() <= 1e-9 * qh.max(1e-12), "own {own} vs qhull {qh}");
            }
        }
    }

    fn random_hyp(rng: &mut ChaCha8Rng) -> GraspHypothesis {
        let c = Point3::new(rng.random_range(-0.3..0.3), rng.random_range(-0.3..0.3), rng.random_range(0.2..0.9));
        let n = Vector3::new(rng.random_range(-1.0..1.0), rng.random_range(-1.0..1.0), rng.random_range(-1.0..1.0)).normalize();
        let w = rng.random_range(0.01..0.06);
        let tilt = Vector3::new(rng.random_range(-0.05..0.05), rng.random_range(-0.05..0.05), rng.random_range(-0.05..0.05));
        GraspHypothesis {
            X_WG: Isometry3::translation(c.x, c.y, c.z),
            contacts: [Contact { p: c + n * w, n: (n + tilt).normalize() }, Contact { p: c - n * w, n: (-n + tilt).normalize() }],
            closed_y: [w, w],
            sample: 0,
            reach_arms: None,
            reach_turns: Vec::new(),
        }
    }

    /// Every level the search uses is an upper bound of the true v1.
    #[test]
    fn bounds_dominate_the_true_volume() {
        let mut rng = ChaCha8Rng::seed_from_u64(3);
        let model = ContactModel { mu: 0.8, com: Point3::new(0.0, 0.0, 0.45), r: 0.6 };
        let ball = force_ball_volume(model.mu);
        let mut positive = 0;
        for _ in 0..40 {
            let a = HypothesisWrenches::new(&random_hyp(&mut rng), &model);
            let b = HypothesisWrenches::new(&random_hyp(&mut rng), &model);
            let w: Vec<_> = a.wrenches.iter().chain(b.wrenches.iter()).cloned().collect();
            let v1 = wrench_hull_metrics(&w).volume;
            let fibre = sheared_torque_volume(&a, &b);
            let l1a = force_volume_box(&a, &b, ball) * fibre;
            let l1 = force_hull_volume(&a, &b) * fibre;
            let l0 = v1_bound_box(&a, &b, ball);
            assert!(v1 <= l1 * (1.0 + 1e-9) + 1e-15, "v1 {v1} > level1 {l1}");
            assert!(v1 <= l1a * (1.0 + 1e-9) + 1e-15, "v1 {v1} > level1a {l1a}");
            assert!(v1 <= l0 * (1.0 + 1e-9) + 1e-15, "v1 {v1} > level0 {l0}");
            if v1 > 0.0 {
                positive += 1;
            }
        }
        assert!(positive > 20);
    }
}
