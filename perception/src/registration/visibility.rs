//! Which template points the cameras could have seen.
//!
//! The paper's registration pulls a seat seen only from above half a plate too
//! low: the template's seat underside, never observed, competes for the seat-top
//! points. Registering only the template points that face at least one camera
//! ([`super::cpd::register_visible`]) removes that bias; the hidden points follow
//! the fitted displacement field. This is a back-face test (outward normal toward
//! the camera by more than `min_cos`), not a ray cast: it drops faces turned away
//! from every camera, the case that biases CPD, and keeps faces occluded by other
//! parts (legs behind legs), which the cloud may still show from the other camera.
//!
//! [`above_ground_band`] is an optional second mask, off by default (detect's
//! `ground_band` is 0) and reachable through `detect-bench --ground-band`: the
//! segmentation drops every point within its ground band
//! (`SegmentParams::plane_threshold`, 3 cm) of the floor, so template points in
//! that band (leg ends, a desk chair's casters) can never be observed, whichever
//! way they face. Measured with `--ground-band 0.03`, it did not help (mean fit
//! +0.1 mm, fewer grasps; see the top-level README and `grasping::detect`), so
//! the leg ends keep pulling toward the lowest observed points.

use nalgebra::{Point3, Vector3};

/// Whether each point lies above the ground band (`band` m over the floor z = 0):
/// the ones below it were removed from the observation with the ground.
pub fn above_ground_band(points: &[Point3<f64>], band: f64) -> Vec<bool> {
    points.iter().map(|p| p.z >= band).collect()
}

pub fn facing_cameras(points: &[Point3<f64>], normals: &[Vector3<f64>], cameras: &[Point3<f64>], min_cos: f64) -> Vec<bool> {
    points
        .iter()
        .zip(normals)
        .map(|(p, n)| {
            cameras.iter().any(|c| {
                let v = c - p;
                let d = v.norm() * n.norm();
                d > 0.0 && n.dot(&v) > min_cos * d
            })
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn seat_underside_is_hidden_from_cameras_above() {
        // DESIGN.md cameras at (1, -1, 1) and (-1, 1, 1).
        let cams = [Point3::new(1.0, -1.0, 1.0), Point3::new(-1.0, 1.0, 1.0)];
        let pts = [Point3::new(0.0, 0.0, 0.45), Point3::new(0.0, 0.0, 0.41), Point3::new(0.2, 0.0, 0.2), Point3::new(0.0, -0.2, 0.7)];
        let nrm = [Vector3::z(), -Vector3::z(), Vector3::x(), -Vector3::x()];
        let v = facing_cameras(&pts, &nrm, &cams, 0.05);
        assert_eq!(v, vec![true, false, true, true]);
        // A face turned away from both (normal toward +x+y) is hidden.
        let v = facing_cameras(&[Point3::new(0.0, 0.0, 0.5)], &[Vector3::new(1.0, 1.0, 0.0).normalize()], &cams, 0.05);
        assert_eq!(v, vec![false]);
    }

    #[test]
    fn caster_points_within_the_ground_band_are_hidden() {
        let pts = [Point3::new(0.3, 0.0, 0.01), Point3::new(0.3, 0.0, 0.029), Point3::new(0.3, 0.0, 0.031), Point3::new(0.0, 0.0, 0.45)];
        assert_eq!(above_ground_band(&pts, 0.03), vec![false, false, true, true]);
        assert_eq!(above_ground_band(&pts, 0.0), vec![true; 4]);
    }
}
