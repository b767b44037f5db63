//! `W_L1`: the 6-D convex hull of the contact wrenches, its volume `v1`, the
//! force-closure test (origin strictly inside) and `epsilon_1`.
//!
//! [`wrench_hull_metrics`] builds the hull with chairlift's own incremental hull
//! ([`super::convex_hull`], about 10x faster than qhull on a dual grasp's 32
//! wrenches) and falls back to qhull when round-off makes that one inconsistent.
//! [`wrench_hull_metrics_qhull`] is the qhull path alone, the reference the tests
//! compare against.

use nalgebra::{Matrix6, Vector6};

use super::convex_hull::{convex_hull, HullFailure};
use super::Wrench;

/// The origin counts as strictly inside when every facet is farther than this.
pub const CLOSURE_TOLERANCE: f64 = 1e-9;

/// Metrics of the convex hull of a wrench set.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct HullMetrics {
    /// False when the wrenches do not span 6-D (flat hull): volume 0, no closure.
    pub full_dimensional: bool,
    /// The origin lies strictly inside the hull (force closure).
    pub origin_inside: bool,
    /// Signed distance from the origin to the nearest facet: positive inside,
    /// negative outside (then it is minus the largest violation among facets).
    pub epsilon: f64,
    /// 6-D volume of the hull.
    pub volume: f64,
    /// Number of (triangulated) facets.
    pub facets: usize,
}

impl HullMetrics {
    fn flat() -> Self {
        HullMetrics { full_dimensional: false, origin_inside: false, epsilon: 0.0, volume: 0.0, facets: 0 }
    }
}

/// Numerical rank of a point set's spread about its centroid, by SVD of the 6x6 scatter.
pub fn affine_rank(points: &[Wrench], rel_tol: f64) -> usize {
    if points.is_empty() {
        return 0;
    }
    let c: Vector6<f64> = points.iter().sum::<Vector6<f64>>() / points.len() as f64;
    let mut s = Matrix6::zeros();
    for p in points {
        let d = p - c;
        s += d * d.transpose();
    }
    let sv = s.symmetric_eigenvalues();
    let max = sv.iter().cloned().fold(0.0_f64, f64::max);
    if max <= 0.0 {
        return 0;
    }
    sv.iter().filter(|&&v| v > max * rel_tol * rel_tol).count()
}

/// Hull metrics of the wrenches: volume, closure and epsilon.
///
/// A wrench set that is not full-dimensional is data, not an error: it yields
/// `full_dimensional = false`, volume 0.
pub fn wrench_hull_metrics(wrenches: &[Wrench]) -> HullMetrics {
    if wrenches.len() < 7 || affine_rank(wrenches, 1e-7) < 6 {
        return HullMetrics::flat();
    }
    match convex_hull(wrenches) {
        Ok(hull) => {
            let epsilon = hull.depth(&Vector6::zeros());
            HullMetrics { full_dimensional: true, origin_inside: epsilon > CLOSURE_TOLERANCE, epsilon, volume: hull.volume(), facets: hull.facets.len() }
        }
        Err(HullFailure::Flat | HullFailure::Inconsistent) => wrench_hull_metrics_qhull(wrenches),
    }
}

/// The same metrics from qhull (`Qt`: triangulated output): volume as the sum of
/// the simplices centroid + facet.
pub fn wrench_hull_metrics_qhull(wrenches: &[Wrench]) -> HullMetrics {
    if wrenches.len() < 7 || affine_rank(wrenches, 1e-7) < 6 {
        return HullMetrics::flat();
    }
    // qhull's messages are captured (not printed). A rare topology error on nearly
    // degenerate input (QH6271, "wide merge due to dupridge", about 1 in 15,000 pair
    // hulls of chair grasps) is retried with Q12, which lets qhull accept the merge,
    // instead of dropping the grasp as if it were flat.
    let points = || wrenches.iter().map(|w| [w[0], w[1], w[2], w[3], w[4], w[5]]);
    let build = |args: &[&str]| qhull::Qh::builder().qhull_args(args).ok()?.compute(true).build_from_iter(points()).ok();
    let Some(qh) = build(&["Qt"]).or_else(|| build(&["Qt", "Q12"])) else {
        return HullMetrics::flat();
    };
    let centroid: Vector6<f64> = wrenches.iter().sum::<Vector6<f64>>() / wrenches.len() as f64;
    let mut volume = 0.0;
    let mut epsilon = f64::INFINITY;
    let mut facets = 0;
    for facet in qh.facets() {
        facets += 1;
        // qhull: outward unit normal n and offset o with n.x + o = 0 on the facet,
        // so the signed distance of the origin to the facet's inner side is -o.
        epsilon = epsilon.min(-facet.offset());
        let Some(vertices) = facet.vertices() else { continue };
        let mut m = Matrix6::zeros();
        let mut k = 0;
        for v in vertices.iter() {
            if k == 6 {
                break;
            }
            if let Some(p) = v.point() {
                for r in 0..6 {
                    m[(r, k)] = p[r] - centroid[r];
                }
                k += 1;
            }
        }
        if k == 6 {
            volume += m.determinant().abs() / 720.0;
        }
    }
    if facets == 0 {
        return HullMetrics::flat();
    }
    HullMetrics {
        full_dimensional: true,
        origin_inside: epsilon > CLOSURE_TOLERANCE,
        epsilon,
        volume,
        facets,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn hypercube() -> Vec<Wrench> {
        (0..64u32)
            .map(|bits| Wrench::from_fn(|i, _| if bits & (1 << i) != 0 { 1.0 } else { -1.0 }))
            .collect()
    }

    #[test]
    fn hypercube_has_volume_64_and_epsilon_1() {
        let m = wrench_hull_metrics(&hypercube());
        assert!(m.full_dimensional && m.origin_inside);
        assert!((m.volume - 64.0).abs() < 1e-9, "volume {}", m.volume);
        assert!((m.epsilon - 1.0).abs() < 1e-9, "epsilon {}", m.epsilon);
    }

    #[test]
    fn shifted_hypercube_excludes_origin() {
        let pts: Vec<Wrench> = hypercube().iter().map(|p| p + Wrench::repeat(1.5)).collect();
        let m = wrench_hull_metrics(&pts);
        assert!(m.full_dimensional && !m.origin_inside);
        assert!((m.volume - 64.0).abs() < 1e-9);
        assert!((m.epsilon + 0.5).abs() < 1e-9, "epsilon {}", m.epsilon);
    }

    #[test]
    fn cross_polytope_volume_and_inradius() {
        // conv(+-e_i): volume 2^6/6! , facet distance 1/sqrt(6)
        let pts = crate::analysis::fixtures::cross_polytope();
        let m = wrench_hull_metrics(&pts);
        assert!((m.volume - 64.0 / 720.0).abs() < 1e-12, "volume {}", m.volume);
        assert!((m.epsilon - 1.0 / 6f64.sqrt()).abs() < 1e-12);
    }

    /// Dual grasps like the synthesis sees them (two near-antipodal finger pairs,
    /// 32 wrenches, coplanar per contact): own hull and qhull agree on volume,
    /// epsilon and closure; so do random point clouds.
    #[test]
    fn own_hull_agrees_with_qhull() {
        use crate::analysis::{grasp_wrenches, Contact, ContactModel};
        use nalgebra::{Point3, Vector3};
        use rand::{Rng, SeedableRng};
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(11);
        let model = ContactModel { mu: 0.8, com: Point3::new(0.0, 0.0, 0.45), r: 0.6 };
        let pad = |rng: &mut rand_chacha::ChaCha8Rng| {
            let c = Point3::new(rng.random_range(-0.3..0.3), rng.random_range(-0.3..0.3), rng.random_range(0.2..0.9));
            let n = Vector3::new(rng.random_range(-1.0..1.0), rng.random_range(-1.0..1.0), rng.random_range(-1.0..1.0)).normalize();
            let w = rng.random_range(0.01..0.06);
            let tilt = Vector3::new(rng.random_range(-0.05..0.05), rng.random_range(-0.05..0.05), rng.random_range(-0.05..0.05));
            [Contact { p: c + n * w, n: (n + tilt).normalize() }, Contact { p: c - n * w, n: (-n + tilt).normalize() }]
        };
        let (mut closed, mut compared) = (0, 0);
        for trial in 0..80 {
            let w: Vec<Wrench> = if trial % 4 == 3 {
                (0..32).map(|_| Wrench::from_fn(|_, _| rng.random_range(-1.0..1.0))).collect()
            } else {
                let (a, b) = (pad(&mut rng), pad(&mut rng));
                grasp_wrenches(&[a[0], a[1], b[0], b[1]], &model)
            };
            let own = wrench_hull_metrics(&w);
            let qh = wrench_hull_metrics_qhull(&w);
            // The own hull itself answered (no fallback to qhull).
            assert_eq!(convex_hull(&w).is_ok(), qh.full_dimensional);
            assert_eq!(own.full_dimensional, qh.full_dimensional);
            if !qh.full_dimensional {
                continue;
            }
            compared += 1;
            assert!((own.volume - qh.volume).abs() <= 1e-7 * qh.volume, "volume {} vs qhull {}", own.volume, qh.volume);
            assert!((own.epsilon - qh.epsilon).abs() <= 1e-9, "epsilon {} vs qhull {}", own.epsilon, qh.epsilon);
            assert_eq!(own.origin_inside, qh.origin_inside);
            closed += own.origin_inside as usize;
        }
        assert!(compared > 60 && closed > 10, "compared {compared}, closed {closed}");
    }

    #[test]
    fn flat_set_is_not_full_dimensional() {
        let pts: Vec<Wrench> = hypercube().iter().map(|p| { let mut q = *p; q[5] = 0.0; q }).collect();
        let m = wrench_hull_metrics(&pts);
        assert!(!m.full_dimensional && !m.origin_inside && m.volume == 0.0);
    }
}
