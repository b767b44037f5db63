//! Segmentation of the chair from two depth cameras (DESIGN.md §3 step 8).
//!
//! Stages, each a plain function in its own file:
//! 1. merge both views' world-frame clouds;
//! 2. voxel grid (`geometry::voxel`, centroid per voxel, 0.02 m);
//! 3. statistical outlier removal ([`outliers`], 50 neighbours, 3 sigma);
//! 4. RANSAC ground plane ([`ground`], 0.03 m) — its inliers are dropped;
//! 5. Euclidean clustering ([`cluster`], 0.2 m, >= 250 points), keep the largest;
//! 6. normals by PCA ([`normals`]), oriented toward the camera that saw each
//!    point ([`visibility`]).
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
pub use cluster::euclidean_clusters;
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
    /// The largest cluster, with normals.
    pub object: PointCloud,
    /// For each object point, the index of the view that saw it.
    pub object_view: Vec<usize>,
    pub ground: Plane,
    pub ransac_iterations: usize,
    /// Clusters of at least `cluster_min_points`.
    pub clusters: usize,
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

    let t = Instant::now();
    let keep = statistical_outlier_mask(&voxelised, params.sor_neighbours, params.sor_std_ratio, params.voxel_size);
    let inlier_idx: Vec<usize> = (0..voxelised.len()).filter(|&i| keep[i]).collect();
    let inliers: Vec<Point3<f64>> = inlier_idx.iter().map(|&i| voxelised[i]).collect();
    counts.outliers = inliers.len();
    ms.outliers = ms_since(t);
    let mut fate = vec![PointFate::Outlier; voxelised.len()];

    let t = Instant::now();
    let settings = RansacSettings {
        threshold: params.plane_threshold,
        max_iterations: params.plane_iterations,
        confidence: params.plane_confidence,
        min_normal_z: params.plane_max_tilt_deg.to_radians().cos(),
        seed: params.seed,
    };
    let required = ((params.plane_min_inlier_fraction * inliers.len() as f64).ceil() as usize).max(3);
    let fit = fit_ground_plane(&inliers, &settings)
        .ok_or(SegmentError::NoPlane { best: 0, total: inliers.len(), required })?;
    if fit.inlier_count < required {
        return Err(SegmentError::NoPlane { best: fit.inlier_count, total: inliers.len(), required });
    }
    // Keep what is off the plane and above it: below the floor is noise.
    let above_idx: Vec<usize> = (0..inliers.len())
        .filter(|&i| !fit.inliers[i] && fit.plane.signed_distance(&inliers[i]) > 0.0)
        .collect();
    for (i, &vi) in inlier_idx.iter().enumerate() {
        fate[vi] = if above_idx.binary_search(&i).is_ok() { PointFate::Unclustered } else { PointFate::Ground };
    }
    let above: Vec<Point3<f64>> = above_idx.iter().map(|&i| inliers[i]).collect();
    counts.ground = above.len();
    ms.ground = ms_since(t);

    let t = Instant::now();
    let clusters = euclidean_clusters(&above, params.cluster_tolerance, params.cluster_min_points);
    let Some(largest) = clusters.first() else {
        let largest = euclidean_clusters(&above, params.cluster_tolerance, 1).first().map_or(0, |c| c.len());
        return Err(SegmentError::NoCluster {
            min_points: params.cluster_min_points,
            largest,
            above_ground: above.len(),
        });
    };
    for (rank, c) in clusters.iter().enumerate() {
        for &i in c {
            fate[inlier_idx[above_idx[i]]] = if rank == 0 { PointFate::Object } else { PointFate::OtherCluster };
        }
    }
    let object_points: Vec<Point3<f64>> = largest.iter().map(|&i| above[i]).collect();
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
        ground: fit.plane,
        ransac_iterations: fit.iterations,
        clusters: clusters.len(),
        counts,
        ms,
        voxelised,
        fate,
        voxel_size: params.voxel_size,
    })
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
