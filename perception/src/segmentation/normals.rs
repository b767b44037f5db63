//! Normal estimation: the smallest principal axis of each point's k nearest
//! neighbours (PCA, as PCL and Open3D do), oriented toward a viewpoint.

use nalgebra::{Matrix3, Point3, SymmetricEigen, Vector3};

use super::knn::{cell_for, knn_map};

/// One unit normal per point, with `n · (viewpoint_i - p_i) >= 0`. `viewpoints[i]`
/// is the sensor origin that saw point i. A point whose neighbourhood is
/// degenerate (all neighbours on a line) gets the unit vector toward its viewpoint.
/// `spacing` (typical neighbour distance) only tunes the neighbour search.
pub fn estimate_normals(
    points: &[Point3<f64>],
    neighbours: usize,
    viewpoints: &[Point3<f64>],
    spacing: f64,
) -> Vec<Vector3<f64>> {
    assert_eq!(points.len(), viewpoints.len(), "one viewpoint per point");
    let k = neighbours.max(1);
    knn_map(points, k, cell_for(k, spacing), |i, nb| {
        let nbrs: Vec<Point3<f64>> = nb.iter().map(|n| points[n.1 as usize]).collect();
        let to_view = viewpoints[i] - points[i];
        let n = pca_normal(&nbrs).unwrap_or_else(|| to_view.try_normalize(1e-12).unwrap_or(Vector3::z()));
        if n.dot(&to_view) < 0.0 { -n } else { n }
    })
}

/// Smallest principal axis of `pts`, `None` if they do not span a plane.
pub fn pca_normal(pts: &[Point3<f64>]) -> Option<Vector3<f64>> {
    if pts.len() < 3 {
        return None;
    }
    let c = pts.iter().fold(Vector3::zeros(), |s, p| s + p.coords) / pts.len() as f64;
    let cov = pts.iter().fold(Matrix3::zeros(), |s, p| {
        let d = p.coords - c;
        s + d * d.transpose()
    });
    let eig = SymmetricEigen::new(cov);
    let mut order = [0usize, 1, 2];
    order.sort_by(|&a, &b| eig.eigenvalues[a].total_cmp(&eig.eigenvalues[b]));
    // Degenerate when the middle eigenvalue is (numerically) zero: a line or a point.
    if eig.eigenvalues[order[1]] <= 1e-12 * eig.eigenvalues[order[2]].max(1e-300) {
        return None;
    }
    eig.eigenvectors.column(order[0]).into_owned().try_normalize(1e-12)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn sphere_normals_are_radial_and_face_the_viewpoint() {
        // points on a unit sphere (Fibonacci lattice), viewpoint at the centre: the
        // normals must point inward; with a far viewpoint on the point's own ray, outward.
        let n = 2000;
        let golden = std::f64::consts::PI * (3.0 - 5f64.sqrt());
        let points: Vec<_> = (0..n)
            .map(|i| {
                let z = 1.0 - 2.0 * (i as f64 + 0.5) / n as f64;
                let r = (1.0 - z * z).sqrt();
                let t = golden * i as f64;
                Point3::new(r * t.cos(), r * t.sin(), z)
            })
            .collect();
        let centre = vec![Point3::origin(); n];
        let inward = estimate_normals(&points, 12, &centre, 0.05);
        let outside: Vec<_> = points.iter().map(|p| Point3::from(p.coords * 5.0)).collect();
        let outward = estimate_normals(&points, 12, &outside, 0.05);
        for i in 0..n {
            let radial = points[i].coords.normalize();
            assert!(inward[i].dot(&radial) < -0.99, "{i}: {:?}", inward[i]);
            assert!(outward[i].dot(&radial) > 0.99);
        }
    }

    #[test]
    fn collinear_points_have_no_pca_normal() {
        let line: Vec<_> = (0..10).map(|i| Point3::new(i as f64, 2.0 * i as f64, 0.0)).collect();
        assert!(pca_normal(&line).is_none());
    }
}
