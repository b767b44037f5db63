//! The paper's reachability score (DESIGN.md §3 step 13):
//! `Q_reach = 1/2 Σ_i [w_pos (1 - |p_i - b_i| / r) + w_ang (1 - angle_xy(p_i - b_i, z_i) / phi)]`.
//!
//! `angle_xy` is the angle between the horizontal projections of the base→TCP
//! vector and the approach axis z_i: 0 when the gripper approaches straight away
//! from its base. Decision: a vertical approach (horizontal projection shorter than
//! 1e-9) counts as angle 0 — it is equally easy from any side. Defaults
//! w_pos = w_ang = 0.5 so a perfect pair scores 1.

use nalgebra::{Point3, Vector3};

/// (distance term, angle in rad) of one grasp.
pub fn grasp_terms(p: &Point3<f64>, b: &Point3<f64>, z: &Vector3<f64>) -> (f64, f64) {
    let d = p - b;
    let u = Vector3::new(d.x, d.y, 0.0);
    let v = Vector3::new(z.x, z.y, 0.0);
    let ang = if u.norm() < 1e-9 || v.norm() < 1e-9 { 0.0 } else { u.angle(&v) };
    (d.norm(), ang)
}

/// Q_reach of two grasps (p_i, z_i) on arms with bases b_i.
pub fn q_reach(p: [Point3<f64>; 2], z: [Vector3<f64>; 2], b: [Point3<f64>; 2], r: f64, phi: f64, w_pos: f64, w_ang: f64) -> f64 {
    let mut q = 0.0;
    for i in 0..2 {
        let (dist, ang) = grasp_terms(&p[i], &b[i], &z[i]);
        q += w_pos * (1.0 - dist / r) + w_ang * (1.0 - ang / phi);
    }
    0.5 * q
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::f64::consts::FRAC_PI_2;

    #[test]
    fn known_values() {
        let b = [Point3::new(1.0, 1.0, 0.0), Point3::new(-1.0, -1.0, 0.0)];
        // Both TCPs 0.75 m from their base, approaching straight away from it.
        let s = 0.75 / 2f64.sqrt();
        let p = [Point3::new(1.0 - s, 1.0 - s, 0.0), Point3::new(-1.0 + s, -1.0 + s, 0.0)];
        let z = [Vector3::new(-1.0, -1.0, 0.0).normalize(), Vector3::new(1.0, 1.0, 0.0).normalize()];
        let q = q_reach(p, z, b, 1.5, FRAC_PI_2, 0.5, 0.5);
        assert!((q - (0.5 * 0.5 + 0.5)).abs() < 1e-12, "{q}");
        // Approach at 90° to the radial direction: the angle term vanishes.
        let z90 = [Vector3::new(1.0, -1.0, 0.0), Vector3::new(-1.0, 1.0, 0.0)];
        let q90 = q_reach(p, z90, b, 1.5, FRAC_PI_2, 0.5, 0.5);
        assert!((q90 - 0.25).abs() < 1e-12);
        // Vertical approach counts as aligned.
        let zv = [-Vector3::z(), -Vector3::z()];
        assert!((q_reach(p, zv, b, 1.5, FRAC_PI_2, 0.5, 0.5) - q).abs() < 1e-12);
    }
}
