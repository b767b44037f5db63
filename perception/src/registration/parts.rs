//! Absent parts: after registration, a template part (a connected component of
//! the template mesh, [`geometry::TriMesh::parts`]) whose camera-facing points
//! found nothing observed near them is not on the observed chair, and is left
//! out of the fit and of the reconstruction.
//!
//! Why: chairs of one kind differ in topology, not only in shape. A
//! four-legged template registered onto a three-legged stool puts three legs on
//! the observed ones and leaves the fourth in the air, 0.11-0.12 m from the
//! true chair (measured on rendered stools 101 and 103). Its points alone raised
//! the mean fit from about 6 mm to 22-24 mm, so the detection was refused; CPD
//! cannot remove a leg, it can only move one.
//!
//! The test is free-space evidence, as a depth camera gives it: a registered
//! point is *seen through* when it has no observed point within
//! [`PartParams::support_distance`] (the segmented cloud is a 2 cm voxel grid;
//! the parts that are there had 48-100 % of their points within it, the extra
//! legs 0 %) and the line of sight from some camera to it passes no observed
//! point either: that camera would have seen whatever stood there, and saw
//! nothing. A part is absent when at least [`PartParams::min_seen_through`] of
//! its registered points are seen through and they lie, on average, more than
//! [`PartParams::min_gap`] from the observed cloud. The gap tells an absent
//! part from a misplaced one: the dining template's legs on ikea_bernhard (a
//! cantilever chair on thin tubes, rendered with seeds 0-2) were seen through,
//! 24-30 mm from the observed tubes; removing them halved the grasps that
//! transferred, and the lift failed. The stools' extra legs lie 0.11-0.23 m off.
//! The line-of-sight half matters:
//! a desk chair's seat mechanism faces the cameras but lies under the seat, so
//! nothing of it is observed (support 0 %), and it is there; the rays to it
//! pass through the observed seat.
//!
//! Guards: a part with fewer than [`PartParams::min_points`] registered
//! points is never judged (too little evidence, and a real mesh may be many
//! tiny components), and if the absent parts would hold more than
//! [`PartParams::max_absent_share`] of the template, nothing is removed: that
//! template does not explain this chair, and the confidence check is left to
//! refuse it. Without cameras nothing is judged.

use kiddo::SquaredEuclidean;
use nalgebra::Point3;
use serde::Serialize;

use crate::segmentation::kdtree::{build_tree, key, Tree};

/// When a template part counts as absent.
#[derive(Debug, Clone, Serialize)]
pub struct PartParams {
    /// A registered point is supported when an observed point lies within this
    /// (m), and a line of sight is blocked by an observed point within this of it.
    pub support_distance: f64,
    /// A part is absent when at least this share of its registered points is seen through...
    pub min_seen_through: f64,
    /// ... and its registered points lie farther than this from the observed cloud on average (m).
    pub min_gap: f64,
    /// Parts with fewer registered points than this are kept without judging.
    pub min_points: usize,
    /// Largest share of the template's points that may be removed; above it nothing is.
    pub max_absent_share: f64,
}

impl Default for PartParams {
    fn default() -> Self {
        PartParams { support_distance: 0.02, min_seen_through: 0.5, min_gap: 0.05, min_points: 5, max_absent_share: 0.25 }
    }
}

/// Which template points remain after the absent parts are removed.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct PartJudgement {
    /// Per template point: false when its part is absent.
    pub present: Vec<bool>,
    /// The absent parts' numbers, ascending.
    pub absent_parts: Vec<u32>,
    /// Template points on absent parts.
    pub absent_points: usize,
}

impl PartJudgement {
    /// Every part present.
    pub fn all_present(n: usize) -> PartJudgement {
        PartJudgement { present: vec![true; n], absent_parts: Vec::new(), absent_points: 0 }
    }
}

/// Whether the segment from `camera` to `q` passes no observed point (within
/// `r`), up to `r` short of `q`. Sphere tracing: where the nearest observed
/// point is d > r away, the next d - r of the ray are free (at least r / 2 is
/// stepped, the resolution of a uniform march).
fn line_of_sight_is_free(tree: &Tree, camera: &Point3<f64>, q: &Point3<f64>, r: f64) -> bool {
    let d = q - camera;
    let len = d.norm() - r;
    if len <= 0.0 {
        return true;
    }
    let dir = d / d.norm();
    let mut t = 0.0;
    loop {
        let clearance = tree.nearest_one::<SquaredEuclidean>(&key(&(camera + dir * t))).distance.sqrt();
        if clearance <= r {
            return false;
        }
        if t >= len {
            return true;
        }
        t = (t + (clearance - r).max(r / 2.0)).min(len);
    }
}

/// Judges every part of a registered template (module doc). `warped`: all
/// template points after registration; `part`: each point's part;
/// `registered`: the points that took part in the registration (camera-facing);
/// `observed`: the observed cloud; `cameras`: where it was seen from (world frame, like the clouds).
pub fn judge_parts(warped: &[Point3<f64>], part: &[u32], registered: &[bool], observed: &[Point3<f64>], cameras: &[Point3<f64>], p: &PartParams) -> PartJudgement {
    let n = warped.len();
    if observed.is_empty() || cameras.is_empty() || part.len() != n || registered.len() != n {
        return PartJudgement::all_present(n);
    }
    let tree = build_tree(observed);
    let r = p.support_distance;
    let parts = part.iter().map(|k| *k as usize + 1).max().unwrap_or(0);
    let gap: Vec<f64> = (0..n).map(|i| if registered[i] { tree.nearest_one::<SquaredEuclidean>(&key(&warped[i])).distance.sqrt() } else { 0.0 }).collect();
    let unsupported: Vec<bool> = (0..n).map(|i| registered[i] && gap[i] > r).collect();
    // per part: all points, registered ones, unsupported ones; summed gap
    let mut count = vec![[0usize; 3]; parts];
    let mut gap_sum = vec![0.0; parts];
    for i in 0..n {
        let c = &mut count[part[i] as usize];
        c[0] += 1;
        c[1] += registered[i] as usize;
        c[2] += unsupported[i] as usize;
        gap_sum[part[i] as usize] += gap[i];
    }
    let enough = |k: usize, of: usize| count[k][1] >= p.min_points.max(1) && of as f64 >= p.min_seen_through * count[k][1] as f64;
    // the lines of sight only for the parts that can still be absent
    let absent_parts: Vec<u32> = (0..parts)
        .filter(|&k| enough(k, count[k][2]) && gap_sum[k] > p.min_gap * count[k][1] as f64)
        .filter(|&k| {
            let through = (0..n).filter(|&i| part[i] as usize == k && unsupported[i] && cameras.iter().any(|c| line_of_sight_is_free(&tree, c, &warped[i], r))).count();
            enough(k, through)
        })
        .map(|k| k as u32)
        .collect();
    let absent_points: usize = absent_parts.iter().map(|&k| count[k as usize][0]).sum();
    if absent_parts.is_empty() || absent_points as f64 > p.max_absent_share * n as f64 {
        return PartJudgement::all_present(n);
    }
    let present = part.iter().map(|k| absent_parts.binary_search(k).is_err()).collect();
    PartJudgement { present, absent_parts, absent_points }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A seat (part 0, 40 points on z = 0.45) and four legs (parts 1-4, 10 points
    /// each, vertical at the seat's corners).
    fn stool(legs: &[usize]) -> (Vec<Point3<f64>>, Vec<u32>) {
        let corners = [(0.15, 0.15), (-0.15, 0.15), (-0.15, -0.15), (0.15, -0.15)];
        let (mut pts, mut part) = (Vec::new(), Vec::new());
        for i in 0..40 {
            pts.push(Point3::new(-0.15 + 0.3 * (i % 8) as f64 / 7.0, -0.15 + 0.3 * (i / 8) as f64 / 4.0, 0.45));
            part.push(0);
        }
        for &l in legs {
            let (x, y) = corners[l];
            for j in 0..10 {
                pts.push(Point3::new(x, y, 0.04 * j as f64));
                part.push(l as u32 + 1);
            }
        }
        (pts, part)
    }

    /// The design's two cameras (DESIGN.md §1).
    fn cameras() -> Vec<Point3<f64>> {
        vec![Point3::new(1.0, -1.0, 1.0), Point3::new(-1.0, 1.0, 1.0)]
    }

    #[test]
    fn a_leg_the_observation_lacks_is_absent_and_the_rest_is_kept() {
        let (template, part) = stool(&[0, 1, 2, 3]);
        let (observed, _) = stool(&[0, 1, 2]);
        let all = vec![true; template.len()];
        let j = judge_parts(&template, &part, &all, &observed, &cameras(), &PartParams::default());
        assert_eq!(j.absent_parts, vec![4]);
        assert_eq!(j.absent_points, 10);
        assert_eq!(j.present, part.iter().map(|k| *k != 4).collect::<Vec<_>>());
        // a leg 3 cm beside its observed place is misplaced, not absent: kept
        let off: Vec<Point3<f64>> = template.iter().zip(&part).map(|(q, k)| if *k == 4 { q + nalgebra::Vector3::new(0.03, 0.0, 0.0) } else { *q }).collect();
        let (four, _) = stool(&[0, 1, 2, 3]);
        assert_eq!(judge_parts(&off, &part, &all, &four, &cameras(), &PartParams::default()), PartJudgement::all_present(template.len()));
        let no_gap = PartParams { min_gap: 0.0, ..PartParams::default() };
        assert_eq!(judge_parts(&off, &part, &all, &four, &cameras(), &no_gap).absent_parts, vec![4]);
        // the same template on a four-legged observation keeps everything
        assert_eq!(judge_parts(&template, &part, &all, &four, &cameras(), &PartParams::default()), PartJudgement::all_present(template.len()));
        // without cameras there is no line of sight to judge by
        assert_eq!(judge_parts(&template, &part, &all, &observed, &[], &PartParams::default()), PartJudgement::all_present(template.len()));
    }

    #[test]
    fn a_part_hidden_behind_an_observed_one_is_kept() {
        // a plate (part 0) seen from above, a block (part 1) under its middle:
        // nothing of the block is observed, and every ray to it crosses the plate
        let plate = (0..31).flat_map(|i| (0..31).map(move |j| Point3::new(-0.3 + 0.02 * i as f64, -0.3 + 0.02 * j as f64, 0.45)));
        let block = (0..10).map(|k| Point3::new(0.0, 0.0, 0.30 + 0.01 * k as f64));
        let template: Vec<Point3<f64>> = plate.clone().chain(block).collect();
        let part: Vec<u32> = (0..template.len()).map(|i| (i >= 961) as u32).collect();
        let observed: Vec<Point3<f64>> = plate.collect();
        let all = vec![true; template.len()];
        assert_eq!(judge_parts(&template, &part, &all, &observed, &cameras(), &PartParams::default()), PartJudgement::all_present(template.len()));
        // the same block beside the plate is in plain view, and absent
        let beside: Vec<Point3<f64>> = template.iter().enumerate().map(|(i, q)| if i >= 961 { q + nalgebra::Vector3::new(0.6, -0.6, 0.0) } else { *q }).collect();
        assert_eq!(judge_parts(&beside, &part, &all, &observed, &cameras(), &PartParams::default()).absent_parts, vec![1]);
    }

    #[test]
    fn unjudged_parts_and_too_large_removals_keep_everything() {
        let (template, part) = stool(&[0, 1, 2, 3]);
        let (observed, _) = stool(&[0, 1, 2]);
        // the missing leg faced no camera: nothing to judge it by
        let registered: Vec<bool> = part.iter().map(|k| *k != 4).collect();
        let j = judge_parts(&template, &part, &registered, &observed, &cameras(), &PartParams::default());
        assert_eq!(j, PartJudgement::all_present(template.len()));
        // two legs missing: 20 of 80 points = 25 %, allowed; three: 30 of 80, not
        let (two, _) = stool(&[0, 1]);
        let all = vec![true; template.len()];
        assert_eq!(judge_parts(&template, &part, &all, &two, &cameras(), &PartParams::default()).absent_parts, vec![3, 4]);
        let (one, _) = stool(&[0]);
        assert_eq!(judge_parts(&template, &part, &all, &one, &cameras(), &PartParams::default()), PartJudgement::all_present(template.len()));
        // a part below min_points is not judged
        let p = PartParams { min_points: 11, ..PartParams::default() };
        assert_eq!(judge_parts(&template, &part, &all, &observed, &cameras(), &p), PartJudgement::all_present(template.len()));
    }
}
