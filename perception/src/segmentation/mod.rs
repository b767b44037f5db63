//! Segmentation of the chair from two depth cameras (DESIGN.md §3 step 8).
//!
//! Stages, each a plain function in its own file:
//! 1. merge both views' world-frame clouds;
//! 2. voxel grid (`geometry::voxel`, centroid per voxel, 0.02 m);
//! 3. RANSAC ground plane ([`ground`], 0.03 m) — its inliers are dropped;
//! 4. statistical outlier removal ([`outliers`], 50 neighbours, 3 sigma);
//! 5. Euclidean clustering ([`cluster`], 0.2 m, >= 250 points), keep the largest
//!    and the clusters stacked under or over it (>= 50 points, half inside its
//!    xy footprint: a desk chair's star base, cut off from the seat because the
//!    column is hidden under it; the paper kept the largest only);
//! 6. normals by PCA ([`normals`]), oriented toward the camera that saw each
//!    point ([`visibility`]).
//!
//! The paper removes outliers before the ground; here that order is the option
//! `sor_after_ground = false`. By default the outliers go after the ground: on
//! the whole scene the floor's tens of thousands of evenly spaced voxels set the
//! statistics, their spread is tiny, and thin chair legs (a line of voxels, so a
//! larger mean neighbour distance) fall beyond 3 sigma and vanish — on a stool
//! (ikea_agne) a third of the chair went. On the points above the ground the
//! statistics are the chair's own, the legs stay, and the search is 15 × smaller.
//!
//! [`segment`] runs them all and reports the point count after, and the time of,
//! each stage. Failures are data: an empty input, no ground plane, or no cluster
//! large enough is a [`SegmentError`], never a panic.

#![allow(non_snake_case)] // frame names: X_WC, p_W (DESIGN.md §1)

pub mod cluster;
pub mod command;
pub mod ground;
pub mod kdtree;
pub mod knn;
pub mod normals;
pub mod outliers;
pub mod params;
pub mod picture;
pub mod visibility;

use std::time::Instant;

use geometry::PointCloud;
use nalgebra::{Isometry3, Point3};
use rayon::prelude::*;
use serde::Serialize;

use crate::depth::Intrinsics;
pub use cluster::{euclidean_clusters, stacked_clusters};
pub use ground::{fit_ground_plane, Plane, PlaneFit, RansacSettings};
pub use normals::estimate_normals;
pub use outliers::statistical_outlier_mask;
pub use params::SegmentParams;

/// One camera's cloud in the world frame with the camera that took it.
#[derive(Debug, Clone)]
pub struct View {
    pub name: String,
    pub cloud: PointCloud,
    pub intrinsics: Intrinsics,
    pub X_WC: Isometry3<f64>,
}

#[derive(Debug, thiserror::Error, PartialEq)]
pub enum SegmentError {
    #[error("no views given")]
    NoViews,
    #[error("cloud of {view} is empty")]
    EmptyCloud { view: String },
    #[error("cloud of {view} has a non-finite point at index {index}")]
    NonFinite { view: String, index: usize },
    #[error("parameter {name} = {value}: {reason}")]
    InvalidParameter { name: &'static str, value: String, reason: &'static str },
    #[error("too few points left after {stage} ({count})")]
    TooFewPoints { stage: &'static str, count: usize },
    #[error("no ground plane: best near-horizontal plane holds {best} of {total} points, at least {required} needed")]
    NoPlane { best: usize, total: usize, required: usize },
    #[error("no cluster of at least {min_points} points above the ground (largest: {largest} points, {above_ground} points above the ground)")]
    NoCluster { min_points: usize, largest: usize, above_ground: usize },
}

/// Point count after each stage.
#[derive(Debug, Clone, Default, PartialEq, Serialize)]
pub struct StageCounts {
    /// Per view, in the order given.
    pub views: Vec<usize>,
    pub merged: usize,
    pub voxel: usize,
    pub outliers: usize,
    pub ground: usize,
    pub cluster: usize,
}

/// Milliseconds spent in each stage.
#[derive(Debug, Clone, Default, PartialEq, Serialize)]
pub struct StageTimes {
    pub merge: f64,
    pub voxel: f64,
    pub outliers: f64,
    pub ground: f64,
    pub cluster: f64,
    pub normals: f64,
    pub total: f64,
}

/// What became of each voxelised point (for pictures and tests).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
pub enum PointFate {
    Outlier,
    Ground,
    /// Above the ground, in no cluster large enough.
    Unclustered,
    /// In a large enough cluster other than the largest.
    OtherCluster,
    Object,
}

#[derive(Debug, Clone)]
pub struct Segmentation {
    /// The largest cluster and those stacked under or over it, with normals.
    pub object: PointCloud,
    /// For each object point, the index of the view that saw it.
    pub object_view: Vec<usize>,
    pub ground: Plane,
    pub ransac_iterations: usize,
    /// Clusters of at least `cluster_min_points`.
    pub clusters: usize,
    /// Clusters under or over the largest, kept with it in `object`
    /// ([`cluster::stacked_clusters`], `stacked_min_points`).
    pub stacked: usize,
    pub counts: StageCounts,
    pub ms: StageTimes,
    /// The voxelised cloud and what became of each of its points.
    pub voxelised: Vec<Point3<f64>>,
    pub fate: Vec<PointFate>,
    /// The voxel edge used, m.
    pub voxel_size: f64,
}

fn ms_since(t: Instant) -> f64 {
    t.elapsed().as_secs_f64() * 1e3
}

/// Runs the whole pipeline on the views (clouds in W).
pub fn segment(views: &[View], params: &SegmentParams) -> Result<Segmentation, SegmentError> {
    params.validate()?;
    check_views(views)?;
    let t_all = Instant::now();
    let mut counts = StageCounts { views: views.iter().map(|v| v.cloud.points.len()).collect(), ..Default::default() };
    let mut ms = StageTimes::default();

    let t = Instant::now();
    let merged = merge_views(views);
    counts.merged = merged.points.len();
    ms.merge = ms_since(t);

    let t = Instant::now();
    let voxelised = geometry::voxel::voxel_downsample(&merged, params.voxel_size).points;
    drop(merged);
    counts.voxel = voxelised.len();
    ms.voxel = ms_since(t);
    if voxelised.len() < 3 {
        return Err(SegmentError::TooFewPoints { stage: "voxel grid", count: voxelised.len() });
    }

    // `alive` indexes the voxelised points still in play; `fate` records why the
    // others left. Outlier removal runs before or after the ground (see params).
    let mut fate = vec![PointFate::Unclustered; voxelised.len()];
    let mut alive: Vec<usize> = (0..voxelised.len()).collect();
    if !params.sor_after_ground {
        let t = Instant::now();
        alive = remove_outliers(&voxelised, alive, params, &mut fate);
        counts.outliers = alive.len();
        ms.outliers = ms_since(t);
    }

    let t = Instant::now();
    let (ground, ransac_iterations, kept) = remove_ground(&voxelised, alive, params, &mut fate)?;
    alive = kept;
    counts.ground = alive.len();
    ms.ground = ms_since(t);

    if params.sor_after_ground {
        let t = Instant::now();
        alive = remove_outliers(&voxelised, alive, params, &mut fate);
        counts.outliers = alive.len();
        ms.outliers = ms_since(t);
    }

    let t = Instant::now();
    let above: Vec<Point3<f64>> = alive.iter().map(|&i| voxelised[i]).collect();
    let smallest = match params.stacked_min_points {
        0 => params.cluster_min_points,
        s => s.min(params.cluster_min_points),
    };
    let mut clusters = euclidean_clusters(&above, params.cluster_tolerance, smallest);
    if clusters.first().is_some_and(|c| c.len() < params.cluster_min_points) {
        clusters.clear();
    }
    let Some(largest) = clusters.first() else {
        let largest = euclidean_clusters(&above, params.cluster_tolerance, 1).first().map_or(0, |c| c.len());
        return Err(SegmentError::NoCluster {
            min_points: params.cluster_min_points,
            largest,
            above_ground: above.len(),
        });
    };
    let stacked = if params.stacked_min_points > 0 { stacked_clusters(&above, &clusters, 0, params.stacked_min_points) } else { Vec::new() };
    let mut object_index: Vec<usize> = largest.clone();
    for (rank, c) in clusters.iter().enumerate() {
        let in_object = rank == 0 || stacked.contains(&rank);
        if in_object && rank > 0 {
            object_index.extend_from_slice(c);
        }
        for &i in c {
            fate[alive[i]] = match (in_object, c.len() >= params.cluster_min_points) {
                (true, _) => PointFate::Object,
                (false, true) => PointFate::OtherCluster,
                (false, false) => PointFate::Unclustered,
            };
        }
    }
    object_index.sort_unstable();
    let object_points: Vec<Point3<f64>> = object_index.iter().map(|&i| above[i]).collect();
    counts.cluster = object_points.len();
    ms.cluster = ms_since(t);

    let t = Instant::now();
    // Only the views' points near the object can show it (or hide it from nearby).
    let tolerance = 2.0 * params.voxel_size;
    let (lo, hi) = visibility::bounds(&object_points, params.cluster_tolerance);
    let buffers: Vec<visibility::ZBuffer> = views
        .par_iter()
        .map(|v| {
            let near: Vec<Point3<f64>> = v.cloud.points.iter().filter(|p| visibility::inside(p, &lo, &hi)).copied().collect();
            visibility::ZBuffer::new(&near, &v.intrinsics, &v.X_WC)
        })
        .collect();
    let object_view = visibility::seen_by(&object_points, &buffers, tolerance);
    let viewpoints: Vec<Point3<f64>> =
        object_view.iter().map(|&k| Point3::from(views[k].X_WC.translation.vector)).collect();
    let normals = estimate_normals(&object_points, params.normal_neighbours, &viewpoints, params.voxel_size);
    ms.normals = ms_since(t);
    ms.total = ms_since(t_all);

    Ok(Segmentation {
        object: PointCloud { points: object_points, normals: Some(normals) },
        object_view,
        ground,
        ransac_iterations,
        clusters: clusters.iter().filter(|c| c.len() >= params.cluster_min_points).count(),
        stacked: stacked.len(),
        counts,
        ms,
        voxelised,
        fate,
        voxel_size: params.voxel_size,
    })
}

/// Statistical outlier removal over the points in `alive`; returns the survivors.
fn remove_outliers(points: &[Point3<f64>], alive: Vec<usize>, params: &SegmentParams, fate: &mut [PointFate]) -> Vec<usize> {
    let pts: Vec<Point3<f64>> = alive.iter().map(|&i| points[i]).collect();
    let keep = statistical_outlier_mask(&pts, params.sor_neighbours, params.sor_std_ratio, params.voxel_size);
    let mut kept = Vec::with_capacity(alive.len());
    for (k, i) in keep.into_iter().zip(alive) {
        if k {
            kept.push(i);
        } else {
            fate[i] = PointFate::Outlier;
        }
    }
    kept
}

/// RANSAC ground plane over the points in `alive`; returns the plane, the
/// iterations used and the points off the plane and above it (below the floor
/// is noise).
fn remove_ground(
    points: &[Point3<f64>],
    alive: Vec<usize>,
    params: &SegmentParams,
    fate: &mut [PointFate],
) -> Result<(Plane, usize, Vec<usize>), SegmentError> {
    let pts: Vec<Point3<f64>> = alive.iter().map(|&i| points[i]).collect();
    let settings = RansacSettings {
        threshold: params.plane_threshold,
        max_iterations: params.plane_iterations,
        confidence: params.plane_confidence,
        min_normal_z: params.plane_max_tilt_deg.to_radians().cos(),
        seed: params.seed,
    };
    let required = ((params.plane_min_inlier_fraction * pts.len() as f64).ceil() as usize).max(3);
    let fit = fit_ground_plane(&pts, &settings).ok_or(SegmentError::NoPlane { best: 0, total: pts.len(), required })?;
    if fit.inlier_count < required {
        return Err(SegmentError::NoPlane { best: fit.inlier_count, total: pts.len(), required });
    }
    let mut kept = Vec::new();
    for (k, i) in alive.into_iter().enumerate() {
        if !fit.inliers[k] && fit.plane.signed_distance(&pts[k]) > 0.0 {
            kept.push(i);
        } else {
            fate[i] = PointFate::Ground;
        }
    }
    Ok((fit.plane, fit.iterations, kept))
}

fn check_views(views: &[View]) -> Result<(), SegmentError> {
    if views.is_empty() {
        return Err(SegmentError::NoViews);
    }
    for v in views {
        if v.cloud.points.is_empty() {
            return Err(SegmentError::EmptyCloud { view: v.name.clone() });
        }
        if let Some(index) = v.cloud.points.iter().position(|p| !(p.x.is_finite() && p.y.is_finite() && p.z.is_finite())) {
            return Err(SegmentError::NonFinite { view: v.name.clone(), index });
        }
    }
    Ok(())
}

/// Stage 1: all views' points in one cloud (they are all in W already).
pub fn merge_views(views: &[View]) -> PointCloud {
    let mut points = Vec::with_capacity(views.iter().map(|v| v.cloud.points.len()).sum());
    for v in views {
        points.extend_from_slice(&v.cloud.points);
    }
    PointCloud { points, normals: None }
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::Vector3;

    fn view(points: Vec<Point3<f64>>) -> View {
        let X_WC = crate::depth::look_at(&Point3::new(2.0, -2.0, 1.5), &Point3::new(0.0, 0.0, 0.4), &Vector3::z()).unwrap();
        View { name: "test".into(), cloud: PointCloud { points, normals: None }, intrinsics: Intrinsics::kinect_v1(), X_WC }
    }

    fn floor() -> Vec<Point3<f64>> {
        let mut pts = Vec::new();
        for i in -75..75 {
            for j in -75..75 {
                pts.push(Point3::new(i as f64 * 0.01, j as f64 * 0.01, 0.0));
            }
        }
        pts
    }

    /// Surface points of an axis-aligned box standing on the floor, 1 cm apart.
    fn crate_box() -> Vec<Point3<f64>> {
        let mut pts = Vec::new();
        let (hx, hy, h) = (0.2, 0.15, 0.6);
        let n = |a: f64| (a / 0.01).round() as i64;
        for i in -n(hx)..=n(hx) {
            for k in 0..=n(h) {
                for y in [-hy, hy] {
                    pts.push(Point3::new(i as f64 * 0.01, y, k as f64 * 0.01));
                }
            }
        }
        for j in -n(hy)..=n(hy) {
            for k in 0..=n(h) {
                for x in [-hx, hx] {
                    pts.push(Point3::new(x, j as f64 * 0.01, k as f64 * 0.01));
                }
            }
            for i in -n(hx)..=n(hx) {
                pts.push(Point3::new(i as f64 * 0.01, j as f64 * 0.01, h));
            }
        }
        pts
    }

    #[test]
    fn a_box_on_the_floor_is_found_in_both_stage_orders() {
        let mut pts = floor();
        pts.extend(crate_box());
        pts.push(Point3::new(0.7, 0.7, 0.9)); // a stray return
        for sor_after_ground in [true, false] {
            let params = SegmentParams { sor_after_ground, ..Default::default() };
            let seg = segment(&[view(pts.clone())], &params).unwrap();
            assert_eq!(seg.clusters, 1);
            assert!(seg.ground.normal.z > 0.999 && seg.ground.offset.abs() < 0.005);
            let obj = &seg.object.points;
            assert!(obj.iter().all(|p| p.z > 0.03 && p.x.abs() < 0.21 && p.y.abs() < 0.16), "floor or stray kept");
            // the box's voxels above the ground threshold, roughly: 4 walls + the top
            assert!(obj.len() > 700, "{}", obj.len());
            let normals = seg.object.normals.as_ref().unwrap();
            // top face normals point up (toward the camera above it)
            for (p, n) in obj.iter().zip(normals) {
                if p.z > 0.595 && p.x.abs() < 0.15 && p.y.abs() < 0.1 {
                    assert!(n.z > 0.95, "{p:?} {n:?}");
                }
            }
            assert_eq!(seg.fate.iter().filter(|f| **f == PointFate::Object).count(), obj.len());
        }
    }

    /// Points filling the box lo..hi on a 1 cm grid.
    fn solid(lo: [f64; 3], hi: [f64; 3]) -> Vec<Point3<f64>> {
        let n = |a: f64, b: f64| ((b - a) / 0.01).round() as i64;
        let mut pts = Vec::new();
        for i in 0..=n(lo[0], hi[0]) {
            for j in 0..=n(lo[1], hi[1]) {
                for k in 0..=n(lo[2], hi[2]) {
                    pts.push(Point3::new(lo[0] + i as f64 * 0.01, lo[1] + j as f64 * 0.01, lo[2] + k as f64 * 0.01));
                }
            }
        }
        pts
    }

    #[test]
    fn a_base_cut_off_under_the_seat_stays_with_the_chair() {
        // a desk chair without its (hidden) column: the seat box above 0.45 m, and
        // a star base (a cross of bars, 0.05-0.1 m) 0.35 m below it; beside it, a
        // small crate 0.3 m from the seat's edge
        let mut pts = floor();
        pts.extend(crate_box().into_iter().filter(|q| q.z > 0.45));
        let base: Vec<Point3<f64>> = solid([-0.2, -0.02, 0.05], [0.2, 0.02, 0.1]).into_iter().chain(solid([-0.02, -0.15, 0.05], [0.02, 0.15, 0.1])).collect();
        pts.extend(base);
        pts.extend(solid([0.5, -0.08, 0.3], [0.66, 0.08, 0.36]));
        let seg = segment(&[view(pts.clone())], &SegmentParams::default()).unwrap();
        let obj = &seg.object.points;
        let low = obj.iter().filter(|p| p.z < 0.15).count();
        assert!(low > 100, "base points kept: {low}");
        assert!(obj.iter().all(|p| p.x < 0.45), "the crate beside the chair was kept");
        assert_eq!(seg.stacked, 1);
        assert_eq!(seg.fate.iter().filter(|f| **f == PointFate::Object).count(), obj.len());
        // the paper's rule (largest cluster only) loses the base
        let paper = SegmentParams { stacked_min_points: 0, ..Default::default() };
        let seg = segment(&[view(pts)], &paper).unwrap();
        assert!(seg.object.points.iter().all(|p| p.z > 0.4));
        assert_eq!(seg.stacked, 0);
    }

    #[test]
    fn bad_scenes_are_errors_not_panics() {
        let p = SegmentParams::default();
        assert_eq!(segment(&[], &p).unwrap_err(), SegmentError::NoViews);
        assert!(matches!(segment(&[view(vec![])], &p), Err(SegmentError::EmptyCloud { .. })));
        let mut nan = floor();
        nan[5].x = f64::NAN;
        assert!(matches!(segment(&[view(nan)], &p), Err(SegmentError::NonFinite { index: 5, .. })));
        // a wall only: no near-horizontal plane
        let wall: Vec<_> = floor().iter().map(|q| Point3::new(0.5, q.x, q.y + 1.0)).collect();
        assert!(matches!(segment(&[view(wall)], &p), Err(SegmentError::NoPlane { .. })));
        // floor only: nothing above it
        let e = segment(&[view(floor())], &p).unwrap_err();
        assert!(matches!(e, SegmentError::NoCluster { .. }), "{e}");
        // floor and a small box: a cluster, but below 250 points
        let mut small = floor();
        small.extend(crate_box().into_iter().filter(|q| q.z > 0.45));
        let big = SegmentParams { cluster_min_points: 5000, ..Default::default() };
        let e = segment(&[view(small)], &big).unwrap_err();
        assert!(matches!(e, SegmentError::NoCluster { largest, .. } if largest > 100), "{e}");
        let bad = SegmentParams { voxel_size: 0.0, ..Default::default() };
        assert!(matches!(segment(&[view(floor())], &bad), Err(SegmentError::InvalidParameter { name: "voxel_size", .. })));
    }
}
