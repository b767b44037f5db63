//! Voxel-grid downsampling: one point per occupied voxel, the centroid of the
//! points in it (and the normalised mean of their normals, if any).
//!
//! Voxel keys are `i64` cell indices relative to the cloud's minimum corner, kept
//! in a hash map, so a voxel far smaller than the cloud (1e-9 m on a 1 km cloud)
//! neither overflows a flat index nor allocates a dense grid. The output order is
//! the order in which voxels are first met, so the result is deterministic.

use crate::PointCloud;
use nalgebra::{Point3, Vector3};
use std::collections::HashMap;

/// Centroid per voxel of edge `voxel_size` (metres). A non-positive or non-finite
/// voxel size returns the cloud unchanged (nothing to merge at zero size).
/// Points with non-finite coordinates are dropped.
pub fn voxel_downsample(cloud: &PointCloud, voxel_size: f64) -> PointCloud {
    if !(voxel_size.is_finite() && voxel_size > 0.0) || cloud.points.is_empty() {
        return cloud.clone();
    }
    let finite = |p: &Point3<f64>| p.iter().all(|c| c.is_finite());
    let Some(first) = cloud.points.iter().find(|p| finite(p)) else {
        return PointCloud { points: vec![], normals: cloud.normals.as_ref().map(|_| vec![]) };
    };
    let mut lo = *first;
    for p in cloud.points.iter().filter(|p| finite(p)) {
        for i in 0..3 {
            lo[i] = lo[i].min(p[i]);
        }
    }
    let mut slot: HashMap<[i64; 3], usize> = HashMap::new();
    let mut sums: Vec<(Vector3<f64>, Vector3<f64>, usize)> = Vec::new();
    for (i, p) in cloud.points.iter().enumerate() {
        if !finite(p) {
            continue;
        }
        let key = voxel_key(p, &lo, voxel_size);
        let k = *slot.entry(key).or_insert_with(|| {
            sums.push((Vector3::zeros(), Vector3::zeros(), 0));
            sums.len() - 1
        });
        let s = &mut sums[k];
        s.0 += p.coords - lo.coords;
        if let Some(ns) = &cloud.normals {
            s.1 += ns[i];
        }
        s.2 += 1;
    }
    let points = sums
        .iter()
        .map(|(sum, _, n)| Point3::from(lo.coords + sum / *n as f64))
        .collect();
    let normals = cloud.normals.as_ref().map(|_| {
        sums.iter()
            .map(|(_, ns, _)| {
                let len = ns.norm();
                if len > 1e-12 {
                    ns / len
                } else {
                    Vector3::z()
                }
            })
            .collect()
    });
    PointCloud { points, normals }
}

/// Cell index of `p`; saturating at ±i64::MAX (only for absurd size ratios).
fn voxel_key(p: &Point3<f64>, lo: &Point3<f64>, voxel_size: f64) -> [i64; 3] {
    [0, 1, 2].map(|i| ((p[i] - lo[i]) / voxel_size).floor() as i64)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn cloud(points: Vec<Point3<f64>>) -> PointCloud {
        PointCloud { points, normals: None }
    }

    #[test]
    fn centroid_per_voxel() {
        let c = cloud(vec![
            Point3::new(0.01, 0.01, 0.01),
            Point3::new(0.03, 0.01, 0.01),
            Point3::new(0.15, 0.01, 0.01),
        ]);
        let d = voxel_downsample(&c, 0.1);
        assert_eq!(d.points.len(), 2);
        assert!((d.points[0] - Point3::new(0.02, 0.01, 0.01)).norm() < 1e-12);
        assert!((d.points[1] - Point3::new(0.15, 0.01, 0.01)).norm() < 1e-12);
    }

    #[test]
    fn tiny_voxels_on_a_large_cloud_do_not_overflow() {
        // 1 km extent, 1e-9 m voxels: 1e12 cells per axis, 1e36 in total.
        let c = cloud(vec![
            Point3::new(0.0, 0.0, 0.0),
            Point3::new(1000.0, 1000.0, 1000.0 + 0.3e-9),
            Point3::new(1000.0, 1000.0, 1000.0 + 0.6e-9),
            Point3::new(500.0, -500.0, 3.0),
        ]);
        let d = voxel_downsample(&c, 1e-9);
        assert_eq!(d.points.len(), 3);
        assert!((d.points[1] - Point3::new(1000.0, 1000.0, 1000.0)).norm() < 1e-6);
    }

    #[test]
    fn grid_of_points_counts_cells_and_averages_normals() {
        let mut pts = Vec::new();
        let mut ns = Vec::new();
        for i in 0..10 {
            for j in 0..10 {
                pts.push(Point3::new(i as f64 * 0.01 + 0.005, j as f64 * 0.01 + 0.005, 0.0));
                ns.push(if i % 2 == 0 { Vector3::x() } else { Vector3::y() });
            }
        }
        let c = PointCloud { points: pts, normals: Some(ns) };
        let d = voxel_downsample(&c, 0.02);
        assert_eq!(d.points.len(), 25);
        let n = d.normals.unwrap();
        let e = Vector3::new(1.0, 1.0, 0.0).normalize();
        assert!(n.iter().all(|v| (v - e).norm() < 1e-9));
    }
}
