//! Greedy non-maximum suppression of dual grasps on position and orientation.
//!
//! Two single-arm grasps are similar when their TCPs are closer than
//! `position` and their orientations differ by less than `angle_deg`; the
//! orientation difference is taken modulo the gripper's symmetry (a half turn
//! about the approach axis z swaps the fingers and is the same grasp). Two dual
//! grasps are similar when their arms are pairwise similar in either
//! assignment. Exact duplicates (distance 0, angle 0) are always similar.

use nalgebra::{Isometry3, UnitQuaternion, Vector3};

#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct NmsParams {
    pub position: f64,
    pub angle_deg: f64,
}

impl Default for NmsParams {
    fn default() -> Self {
        NmsParams { position: 0.2, angle_deg: 20.0 }
    }
}

impl NmsParams {
    pub fn validate(&self) -> Result<(), String> {
        if !(self.position.is_finite() && self.position >= 0.0) {
            return Err(format!("NMS position threshold {} must be a non-negative length", self.position));
        }
        if !(self.angle_deg.is_finite() && (0.0..=180.0).contains(&self.angle_deg)) {
            return Err(format!("NMS angle threshold {}° must lie in [0, 180]", self.angle_deg));
        }
        Ok(())
    }
}

/// Rotation angle between two gripper orientations, modulo the half turn about z.
pub fn gripper_angle(a: &UnitQuaternion<f64>, b: &UnitQuaternion<f64>) -> f64 {
    let flip = UnitQuaternion::from_axis_angle(&Vector3::z_axis(), std::f64::consts::PI);
    a.angle_to(b).min((a * flip).angle_to(b))
}

/// Are two single-arm grasps similar (closer than both thresholds, or identical)?
pub fn arms_similar(a: &Isometry3<f64>, b: &Isometry3<f64>, p: &NmsParams) -> bool {
    let dist = (a.translation.vector - b.translation.vector).norm();
    let angle = gripper_angle(&a.rotation, &b.rotation);
    (dist < p.position || dist == 0.0) && (angle < p.angle_deg.to_radians() || angle <= 1e-12)
}

/// Are the dual grasps (a1, a2) and (b1, b2) similar?
pub fn dual_similar(a: [&Isometry3<f64>; 2], b: [&Isometry3<f64>; 2], p: &NmsParams) -> bool {
    (arms_similar(a[0], b[0], p) && arms_similar(a[1], b[1], p)) || (arms_similar(a[0], b[1], p) && arms_similar(a[1], b[0], p))
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::Translation3;

    fn iso(x: f64, yaw_deg: f64) -> Isometry3<f64> {
        Isometry3::from_parts(Translation3::new(x, 0.0, 0.5), UnitQuaternion::from_euler_angles(0.0, 0.0, yaw_deg.to_radians()))
    }

    #[test]
    fn similarity_thresholds_symmetry_and_duplicates() {
        let p = NmsParams::default();
        let (a, b) = (iso(0.0, 0.0), iso(1.0, 0.0));
        assert!(dual_similar([&a, &b], [&a, &b], &p), "exact duplicate");
        assert!(dual_similar([&a, &b], [&b, &a], &p), "swapped arms");
        assert!(dual_similar([&a, &b], [&iso(0.15, 10.0), &b], &p));
        assert!(!dual_similar([&a, &b], [&iso(0.25, 0.0), &b], &p), "too far");
        assert!(!dual_similar([&a, &b], [&iso(0.0, 30.0), &b], &p), "too rotated");
        assert!(dual_similar([&a, &b], [&iso(0.0, 180.0), &b], &p), "half turn about z is the same grasp");
        let zero = NmsParams { position: 0.0, angle_deg: 0.0 };
        assert!(dual_similar([&a, &b], [&a, &b], &zero), "duplicates are suppressed even with zero thresholds");
    }
}
