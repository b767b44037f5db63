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

use nalgebra::{Point3, Vector3};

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
}
