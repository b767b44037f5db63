//! RANSAC ground plane: the plane through three random points that has the most
//! points within `threshold`, restricted to near-horizontal planes, then refitted
//! by least squares (PCA) on its inliers. Sampling stops once the probability of
//! having drawn an all-inlier triple reaches `confidence`.

use nalgebra::{Matrix3, Point3, SymmetricEigen, Vector3};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

/// A plane `normal · p + offset = 0` with a unit normal pointing up (+z side).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Plane {
    pub normal: Vector3<f64>,
    pub offset: f64,
}

impl Plane {
    pub fn signed_distance(&self, p: &Point3<f64>) -> f64 {
        self.normal.dot(&p.coords) + self.offset
    }
}

#[derive(Debug, Clone, PartialEq)]
pub struct PlaneFit {
    pub plane: Plane,
    /// One flag per input point, `true` for the plane's inliers.
    pub inliers: Vec<bool>,
    pub inlier_count: usize,
    pub iterations: usize,
}

pub struct RansacSettings {
    pub threshold: f64,
    pub max_iterations: usize,
    pub confidence: f64,
    /// Smallest allowed |n_z| (cos of the largest tilt from world z).
    pub min_normal_z: f64,
    pub seed: u64,
}

/// Best near-horizontal plane, or `None` if no sampled triple spans one.
pub fn fit_ground_plane(points: &[Point3<f64>], s: &RansacSettings) -> Option<PlaneFit> {
    let n = points.len();
    if n < 3 {
        return None;
    }
    let mut rng = ChaCha8Rng::seed_from_u64(s.seed);
    let mut best: Option<(Plane, usize)> = None;
    let mut needed = s.max_iterations;
    let mut iterations = 0;
    while iterations < needed.min(s.max_iterations) {
        iterations += 1;
        let Some(plane) = sample_plane(points, &mut rng) else { continue };
        if plane.normal.z.abs() < s.min_normal_z {
            continue;
        }
        let count = count_inliers(points, &plane, s.threshold);
        if best.is_none_or(|(_, c)| count > c) {
            best = Some((plane, count));
            needed = iterations_for(count as f64 / n as f64, s.confidence);
        }
    }
    let (plane, _) = best?;
    let plane = refit(points, &plane, s.threshold).unwrap_or(plane);
    let inliers: Vec<bool> = points.iter().map(|p| plane.signed_distance(p).abs() <= s.threshold).collect();
    let inlier_count = inliers.iter().filter(|&&b| b).count();
    Some(PlaneFit { plane, inliers, inlier_count, iterations })
}

fn sample_plane(points: &[Point3<f64>], rng: &mut ChaCha8Rng) -> Option<Plane> {
    let n = points.len();
    let i = rng.random_range(0..n);
    let j = rng.random_range(0..n);
    let k = rng.random_range(0..n);
    if i == j || j == k || i == k {
        return None;
    }
    let (a, b, c) = (points[i], points[j], points[k]);
    let normal = (b - a).cross(&(c - a)).try_normalize(1e-12)?;
    Some(oriented_up(normal, &a))
}

fn oriented_up(normal: Vector3<f64>, on_plane: &Point3<f64>) -> Plane {
    let normal = if normal.z < 0.0 { -normal } else { normal };
    Plane { normal, offset: -normal.dot(&on_plane.coords) }
}

fn count_inliers(points: &[Point3<f64>], plane: &Plane, threshold: f64) -> usize {
    let (nx, ny, nz, d) = (plane.normal.x, plane.normal.y, plane.normal.z, plane.offset);
    points.iter().filter(|p| (nx * p.x + ny * p.y + nz * p.z + d).abs() <= threshold).count()
}

/// Samples needed so that an all-inlier triple is drawn with probability `confidence`.
fn iterations_for(inlier_ratio: f64, confidence: f64) -> usize {
    let w3 = inlier_ratio.powi(3);
    if w3 >= 1.0 {
        return 1;
    }
    if w3 <= 0.0 {
        return usize::MAX;
    }
    ((1.0 - confidence).ln() / (1.0 - w3).ln()).ceil().max(1.0) as usize
}

/// Least-squares plane (smallest principal axis) through the inliers of `plane`.
fn refit(points: &[Point3<f64>], plane: &Plane, threshold: f64) -> Option<Plane> {
    let inl: Vec<&Point3<f64>> = points.iter().filter(|p| plane.signed_distance(p).abs() <= threshold).collect();
    if inl.len() < 3 {
        return None;
    }
    let c = inl.iter().fold(Vector3::zeros(), |s, p| s + p.coords) / inl.len() as f64;
    let cov = inl.iter().fold(Matrix3::zeros(), |s, p| {
        let d = p.coords - c;
        s + d * d.transpose()
    });
    let eig = SymmetricEigen::new(cov);
    let i = eig.eigenvalues.imin();
    let normal = eig.eigenvectors.column(i).into_owned().try_normalize(1e-12)?;
    Some(oriented_up(normal, &Point3::from(c)))
}

#[cfg(test)]
mod tests {
    use super::*;

    fn settings(seed: u64) -> RansacSettings {
        RansacSettings { threshold: 0.03, max_iterations: 1000, confidence: 0.999, min_normal_z: 0.866, seed }
    }

    #[test]
    fn finds_a_tilted_floor_among_clutter() {
        let mut rng = ChaCha8Rng::seed_from_u64(7);
        let normal = Vector3::new(0.1, -0.05, 1.0).normalize();
        let plane = Plane { normal, offset: -0.2 };
        let mut points = Vec::new();
        for _ in 0..2000 {
            let x: f64 = rng.random_range(-2.0..2.0);
            let y: f64 = rng.random_range(-2.0..2.0);
            let z = -(normal.x * x + normal.y * y + plane.offset) / normal.z + rng.random_range(-0.01..0.01);
            points.push(Point3::new(x, y, z));
        }
        for _ in 0..800 {
            // a vertical wall: must not be chosen even though it is a plane too
            points.push(Point3::new(0.5, rng.random_range(-1.0..1.0), rng.random_range(0.5..1.5)));
        }
        let fit = fit_ground_plane(&points, &settings(1)).unwrap();
        assert!(fit.plane.normal.angle(&normal) < 0.01, "{:?}", fit.plane);
        assert!((fit.plane.offset - plane.offset).abs() < 0.01);
        assert!(fit.inliers[..2000].iter().all(|&b| b));
        assert!(fit.inliers[2000..].iter().all(|&b| !b));
        // same seed, same result
        assert_eq!(fit, fit_ground_plane(&points, &settings(1)).unwrap());
    }

    #[test]
    fn only_walls_means_no_ground() {
        let points: Vec<_> = (0..500).map(|i| Point3::new(0.5, (i % 25) as f64 * 0.04, (i / 25) as f64 * 0.04)).collect();
        assert!(fit_ground_plane(&points, &settings(2)).is_none());
    }
}
