//! Which camera saw a point: each view's own cloud is projected back into its
//! image as a z-buffer; a point was seen by a view if it projects into the image
//! where that view measured (about) the same depth. This survives the voxel grid
//! (which mixes both cameras' points) without carrying labels through it. The
//! pipeline builds the buffers from the points near the object only (its bounds
//! grown by the cluster tolerance): an occluder farther away is not considered.

use std::sync::atomic::{AtomicU32, Ordering};

use nalgebra::{Isometry3, Point3};
use rayon::prelude::*;

use crate::depth::Intrinsics;

/// Per-view depth buffer rebuilt from the view's world-frame cloud.
pub struct ZBuffer {
    intrinsics: Intrinsics,
    X_CW: Isometry3<f64>,
    depth: Vec<f32>,
}

impl ZBuffer {
    pub fn new(points_W: &[Point3<f64>], intrinsics: &Intrinsics, X_WC: &Isometry3<f64>) -> Self {
        let X_CW = X_WC.inverse();
        let (w, h) = (intrinsics.width as usize, intrinsics.height as usize);
        // Non-negative f32s order like their bit patterns: an atomic u32 minimum
        // is an f32 minimum, so the points are projected in parallel.
        let depth: Vec<AtomicU32> = (0..w * h).map(|_| AtomicU32::new(f32::INFINITY.to_bits())).collect();
        points_W.par_iter().for_each(|p| {
            if let Some((i, z)) = pixel_of(intrinsics, &X_CW, p) {
                depth[i].fetch_min(z.to_bits(), Ordering::Relaxed);
            }
        });
        let depth = depth.into_iter().map(|d| f32::from_bits(d.into_inner())).collect();
        ZBuffer { intrinsics: *intrinsics, X_CW, depth }
    }

    /// Smallest |measured - z| over the 3 × 3 pixels around p's projection, m.
    pub fn depth_gap(&self, p_W: &Point3<f64>) -> Option<f64> {
        let p_C = self.X_CW * p_W;
        if p_C.z <= 0.0 {
            return None;
        }
        let (u, v) = self.intrinsics.project(&p_C);
        let (w, h) = (self.intrinsics.width as i64, self.intrinsics.height as i64);
        let (u, v) = (u.round() as i64, v.round() as i64);
        let mut best = f64::INFINITY;
        for dv in -1..=1 {
            for du in -1..=1 {
                let (uu, vv) = (u + du, v + dv);
                if uu >= 0 && vv >= 0 && uu < w && vv < h {
                    let d = self.depth[(vv * w + uu) as usize] as f64;
                    best = best.min((d - p_C.z).abs());
                }
            }
        }
        best.is_finite().then_some(best)
    }

    /// Distance from the camera centre, m.
    pub fn distance(&self, p_W: &Point3<f64>) -> f64 {
        (self.X_CW * p_W).coords.norm()
    }
}

fn pixel_of(intr: &Intrinsics, X_CW: &Isometry3<f64>, p_W: &Point3<f64>) -> Option<(usize, f32)> {
    let p_C = X_CW * p_W;
    if p_C.z <= 0.0 {
        return None;
    }
    let (u, v) = intr.project(&p_C);
    let (u, v) = (u.round(), v.round());
    if u < 0.0 || v < 0.0 || u >= intr.width as f64 || v >= intr.height as f64 {
        return None;
    }
    Some((v as usize * intr.width as usize + u as usize, p_C.z as f32))
}

/// For each point, the index of the view that saw it: among the views whose
/// z-buffer agrees within `tolerance`, the nearest; if none agrees, the view with
/// the smallest gap (then the nearest camera).
pub fn seen_by(points: &[Point3<f64>], buffers: &[ZBuffer], tolerance: f64) -> Vec<usize> {
    points
        .par_iter()
        .map(|p| {
            let mut best: Option<(bool, f64, usize)> = None; // (agrees, rank key, view)
            for (k, b) in buffers.iter().enumerate() {
                let gap = b.depth_gap(p).unwrap_or(f64::INFINITY);
                let agrees = gap <= tolerance;
                let rank = if agrees { b.distance(p) } else { gap };
                let better = match best {
                    None => true,
                    Some((a, r, _)) => (agrees && !a) || (agrees == a && rank < r),
                };
                if better {
                    best = Some((agrees, rank, k));
                }
            }
            best.map_or(0, |b| b.2)
        })
        .collect()
}

/// Axis-aligned bounds of `points`, grown by `margin` on every side.
pub fn bounds(points: &[Point3<f64>], margin: f64) -> (Point3<f64>, Point3<f64>) {
    let mut lo = Point3::new(f64::INFINITY, f64::INFINITY, f64::INFINITY);
    let mut hi = -lo;
    for p in points {
        for a in 0..3 {
            lo[a] = lo[a].min(p[a] - margin);
            hi[a] = hi[a].max(p[a] + margin);
        }
    }
    (lo, hi)
}

pub fn inside(p: &Point3<f64>, lo: &Point3<f64>, hi: &Point3<f64>) -> bool {
    p.x >= lo.x && p.y >= lo.y && p.z >= lo.z && p.x <= hi.x && p.y <= hi.y && p.z <= hi.z
}
