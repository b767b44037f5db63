//! Robustness of a transferred grasp to the registration's error.
//!
//! Measured on the first benchmark runs: a transferred grasp whose contacts sit
//! at a pad's edge closes on the reconstruction but misses the true chair by a
//! few millimetres (the pads close on air; the paper's "CPD cannot follow fine
//! local shape"). So before planning, each gripper of a dual grasp is closed
//! again on the reconstruction with its TCP shifted by ±`shift` along the pad's
//! two in-plane axes (TCP x and z): a grasp that still closes with both pads in
//! all four shifted poses tolerates a registration error of that size. The
//! detection ranks robust grasps before the others (after reachability), so the
//! planner — in the episode runner and in the controller process alike — tries
//! them first.
//!
//! How large the shift is ([`FitShift`]): a fixed 8 mm was the first choice,
//! but on real chairs the reconstruction is 9-43 mm off the true surface at the
//! fingers, so the shift is sized to the detection's own error estimate, the
//! registered points' mean distance to the observed surface
//! (`RegistrationReport::fit_surface`): clamp(k · fit_surface, lo, hi). The
//! part's thickness at the contacts enters through the test's geometry: a pad
//! shifted by s along x still overlaps a leg of width w only while
//! s < (pad width + w) / 2, so a thin leg tolerates less than a wide rail.
//! Along the closing direction y a shift does not stop the fingers (each
//! closes until it touches), but the opened pads must still clear the part:
//! with the part `shift` off to one side, a part thicker than the opening less
//! twice the shift collides ([`tolerates_closing_shift`]; optional, off by
//! default, see [`FitShift::along_closing`]).
#![allow(non_snake_case)]

use crate::gripper::GripperParams;
use crate::hypothesis::{close_fingers, ChairCollider};
use crate::synthesis::DualGrasp;
use nalgebra::{Isometry3, Translation3, Vector3};

/// Whether both grippers of `g` still close on `collider` with their TCPs shifted by
/// ±`shift` (m) along TCP x and along TCP z.
pub fn tolerates_shift(collider: &ChairCollider, gripper: &GripperParams, g: &DualGrasp, shift: f64) -> bool {
    g.arms.iter().all(|a| {
        [Vector3::x(), -Vector3::x(), Vector3::z(), -Vector3::z()].iter().all(|d| {
            let X_WG = a.X_WG * Isometry3::from_parts(Translation3::from(d * shift), nalgebra::UnitQuaternion::identity());
            close_fingers(collider, gripper, &X_WG).is_ok()
        })
    })
}

/// The shift a detection's grasps must tolerate: clamp(k · fit_surface, lo, hi) (m).
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub struct FitShift {
    /// Factor on the estimated surface fit. Default 1.5: the fit is a mean over
    /// the registered points, the error at a grasp is often larger (on real
    /// chairs 9-43 mm at the fingers for fits of 7-15 mm).
    pub k: f64,
    /// Smallest shift (m): the former fixed 8 mm.
    pub lo: f64,
    /// Largest shift (m): 20 mm, half a pad's length; beyond it hardly a grasp
    /// tolerates it and the test stops telling grasps apart.
    pub hi: f64,
    /// Also shift along the closing direction ([`tolerates_closing_shift`]).
    /// Default off: measured with `detect-bench` (grasping/README.md), at
    /// shifts near `hi` it left no grasp robust on ikea_ivar, and the first
    /// grasp was in force closure on the true chair on one accepted chair fewer
    /// (15 of 23 against 16). The surface fit measures the error along the
    /// surface normal, which is the closing direction of a pinch, so it is
    /// already the smaller error there.
    pub along_closing: bool,
}

impl Default for FitShift {
    fn default() -> Self {
        FitShift { k: 1.5, lo: 0.008, hi: 0.02, along_closing: false }
    }
}

impl FitShift {
    /// The shift for a detection whose estimated surface fit is `fit_surface` (m).
    pub fn shift(&self, fit_surface: f64) -> f64 {
        if fit_surface.is_finite() { (self.k * fit_surface).clamp(self.lo, self.hi) } else { self.hi }
    }

    pub fn validate(&self) -> Result<(), String> {
        if !(self.k.is_finite() && self.k >= 0.0) {
            return Err(format!("robust shift factor k = {} must be non-negative", self.k));
        }
        if !(self.lo.is_finite() && self.hi.is_finite() && 0.0 <= self.lo && self.lo <= self.hi && self.hi <= 0.05) {
            return Err(format!("robust shift bounds lo = {} m, hi = {} m must satisfy 0 <= lo <= hi <= 0.05", self.lo, self.hi));
        }
        Ok(())
    }
}

/// Whether both grippers of `g`, with their TCPs shifted by ±`shift` along
/// their closing direction (TCP y), are still free of `collider` when open and
/// still close with both pads.
pub fn tolerates_closing_shift(collider: &ChairCollider, gripper: &GripperParams, g: &DualGrasp, shift: f64) -> bool {
    let open = gripper.max_opening / 2.0;
    g.arms.iter().all(|a| {
        [Vector3::y(), -Vector3::y()].iter().all(|d| {
            let X_WG = a.X_WG * Isometry3::from_parts(Translation3::from(d * shift), nalgebra::UnitQuaternion::identity());
            !collider.gripper_collides(&X_WG, gripper, open, open) && close_fingers(collider, gripper, &X_WG).is_ok()
        })
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::analysis::Contact;
    use crate::synthesis::ArmGrasp;
    use geometry::TriMesh;
    use nalgebra::Point3;

    fn box_mesh(lo: Point3<f64>, hi: Point3<f64>) -> TriMesh {
        let v: Vec<Point3<f64>> = (0..8)
            .map(|i| Point3::new(if i & 1 == 0 { lo.x } else { hi.x }, if i & 2 == 0 { lo.y } else { hi.y }, if i & 4 == 0 { lo.z } else { hi.z }))
            .collect();
        let t = vec![[0, 2, 1], [1, 2, 3], [4, 5, 6], [5, 7, 6], [0, 1, 4], [1, 5, 4], [2, 6, 3], [3, 6, 7], [0, 4, 2], [2, 4, 6], [1, 3, 5], [3, 7, 5]];
        TriMesh { vertices: v, triangles: t }
    }

    fn grasp_at(X_WG: Isometry3<f64>) -> DualGrasp {
        let c = Contact { p: Point3::origin(), n: Vector3::z() };
        let arm = ArmGrasp { X_WG, contacts: [c, c], closed_y: [0.0, 0.0] };
        DualGrasp { q: 1.0, v1: 0.0, epsilon: 0.0, arms: [arm.clone(), arm] }
    }

    /// A 4 cm bar along x, 4 cm thick in y, long in z: a gripper closing along y
    /// around its middle tolerates a 1 cm shift; one whose pads just catch the
    /// bar's end (pads overlap it by 3 mm) does not.
    #[test]
    fn a_grasp_at_a_parts_end_is_not_robust_and_one_in_the_middle_is() {
        let bar = box_mesh(Point3::new(-0.02, -0.02, -0.3), Point3::new(0.02, 0.02, 0.3));
        let gripper = GripperParams::robotiq_2f140();
        // TCP z (approach) along world +x, closing along world y, TCP x = y × z = world -z
        let R = nalgebra::UnitQuaternion::from_basis_unchecked(&[-Vector3::z(), Vector3::y(), Vector3::x()]);
        let middle = grasp_at(Isometry3::from_parts(Translation3::new(0.0, 0.0, 0.0), R));
        let end = grasp_at(Isometry3::from_parts(Translation3::new(0.0, 0.0, 0.3 + 0.012), R));
        let collider = ChairCollider::new(&bar).unwrap();
        assert!(tolerates_shift(&collider, &gripper, &middle, 0.01));
        assert!(!tolerates_shift(&collider, &gripper, &end, 0.01));
        assert!(tolerates_shift(&collider, &gripper, &end, 0.0), "unshifted, the pads still catch the end");
    }

    #[test]
    fn the_shift_grows_with_the_fit_within_its_bounds() {
        let f = FitShift::default();
        assert_eq!(f.shift(0.002), f.lo);
        assert!((f.shift(0.010) - 0.015).abs() < 1e-12);
        assert!(f.shift(0.006) < f.shift(0.010) && f.shift(0.010) < f.shift(0.012));
        assert_eq!(f.shift(0.030), f.hi);
        assert_eq!(f.shift(f64::NAN), f.hi);
        assert!(f.validate().is_ok());
        assert!(FitShift { lo: 0.03, hi: 0.02, ..f }.validate().is_err());
        assert!(FitShift { k: -1.0, ..f }.validate().is_err());
    }

    /// A grasp whose pads overlap the bar's end by 13 mm tolerates the small
    /// shift of a good fit and not the large one of a poor fit; one in the
    /// middle tolerates both.
    #[test]
    fn a_grasp_near_an_edge_stops_being_robust_as_the_fit_gets_worse() {
        let bar = box_mesh(Point3::new(-0.02, -0.02, -0.3), Point3::new(0.02, 0.02, 0.3));
        let gripper = GripperParams::robotiq_2f140();
        let R = nalgebra::UnitQuaternion::from_basis_unchecked(&[-Vector3::z(), Vector3::y(), Vector3::x()]);
        let collider = ChairCollider::new(&bar).unwrap();
        // pads ±15 mm about the TCP along TCP x = world -z; the end at world z 0.3
        let near_end = grasp_at(Isometry3::from_parts(Translation3::new(0.0, 0.0, 0.3 + 0.015 - 0.004 - 0.009), R));
        let middle = grasp_at(Isometry3::from_parts(Translation3::new(0.0, 0.0, 0.0), R));
        let f = FitShift::default();
        let (good, poor) = (f.shift(0.004), f.shift(0.012));
        assert!(good < 0.01 && poor > 0.015, "{good} {poor}");
        assert!(tolerates_shift(&collider, &gripper, &near_end, good));
        assert!(!tolerates_shift(&collider, &gripper, &near_end, poor));
        assert!(tolerates_shift(&collider, &gripper, &middle, poor));
    }

    #[test]
    fn a_thick_part_does_not_tolerate_a_shift_along_the_closing_direction() {
        let gripper = GripperParams::robotiq_2f140();
        let R = nalgebra::UnitQuaternion::from_basis_unchecked(&[-Vector3::z(), Vector3::y(), Vector3::x()]);
        let g = grasp_at(Isometry3::from_parts(Translation3::new(0.0, 0.0, 0.0), R));
        // 4 cm thick in y: 48 mm of clearance on each side; 11 cm thick: 13 mm
        for (half, tolerates) in [(0.02, true), (0.055, false)] {
            let part = box_mesh(Point3::new(-0.02, -half, -0.3), Point3::new(0.02, half, 0.3));
            let collider = ChairCollider::new(&part).unwrap();
            assert!(tolerates_closing_shift(&collider, &gripper, &g, 0.0));
            assert_eq!(tolerates_closing_shift(&collider, &gripper, &g, 0.015), tolerates, "half thickness {half}");
        }
    }
}
