//! Robotiq 2F-140 parallel gripper as collision boxes in its TCP frame G.
//!
//! Frame G (DESIGN.md §1): origin midway between the pads, y = closing
//! direction (the pad on +y closes along -y), z = approach (palm toward the
//! object), x = y × z. The flange is at z = -`tcp_offset` (0.20 m).
//!
//! Boxes (published 2F-140 facts, DESIGN.md §2, simplified to cuboids):
//! - two pads 30 mm (x) × 7.5 mm (y) × `pad_length` (z), inner faces at
//!   y = ±opening/2; pads stay parallel. The paper's pad length l = 0.04 m is the
//!   contact length along z of the pad (the 70 mm collision pad of the reference
//!   URDF includes its rounded tip, which is modelled as finger).
//! - two finger links, 12 mm thick, behind each pad (|y| beyond the pad's
//!   outer face) from the palm face to the pad tip: they move with the pad but
//!   must never touch the object ("only pads may touch").
//! - the palm (gripper body and coupling) from the flange to `palm_face_z`.
//!
//! The open pad distance d = `max_opening` (0.136 m, between the 128-140 mm of
//! the URDF's open state) and the pad length l are the parameters Algorithm 1
//! uses ([`GripperParams::d`], [`GripperParams::l`]). The linkage's rise of the
//! pads along z while closing (about 24 mm over the whole stroke) is neglected:
//! each finger closes straight along y.

use nalgebra::{Isometry3, Translation3, Vector3};
use parry3d_f64::shape::Cuboid;

/// Which part of the gripper a box is.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum GripperPart {
    Palm,
    /// Finger link on the +y (sign = +1) or -y (sign = -1) side.
    Finger(i8),
    /// Contact pad on the +y or -y side.
    Pad(i8),
}

/// Dimensions of the gripper (metres).
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct GripperParams {
    /// Pad distance when fully open (the paper's d).
    pub max_opening: f64,
    /// Pad length along the approach axis z (the paper's l).
    pub pad_length: f64,
    /// Pad width along x.
    pub pad_width: f64,
    /// Pad thickness along y.
    pub pad_thickness: f64,
    /// Finger link thickness along y (behind the pad).
    pub finger_thickness: f64,
    /// z of the palm's front face in G (negative: behind the pads).
    pub palm_face_z: f64,
    /// Palm half extents (x, y); its z extent runs from the flange to `palm_face_z`.
    pub palm_half_x: f64,
    pub palm_half_y: f64,
    /// Distance flange -> TCP along z (DESIGN.md §1).
    pub tcp_offset: f64,
}

impl Default for GripperParams {
    fn default() -> Self {
        Self::robotiq_2f140()
    }
}

impl GripperParams {
    /// The Robotiq 2F-140.
    pub fn robotiq_2f140() -> Self {
        GripperParams {
            max_opening: 0.136,
            pad_length: 0.04,
            pad_width: 0.03,
            pad_thickness: 0.0075,
            finger_thickness: 0.012,
            palm_face_z: -0.075,
            palm_half_x: 0.035,
            palm_half_y: 0.085,
            tcp_offset: 0.20,
        }
    }
    /// The paper's d: largest pad distance.
    pub fn d(&self) -> f64 {
        self.max_opening
    }
    /// The paper's l: pad length.
    pub fn l(&self) -> f64 {
        self.pad_length
    }

    /// Reject nonsense dimensions.
    pub fn validate(&self) -> Result<(), String> {
        let positive = [
            ("max_opening", self.max_opening),
            ("pad_length", self.pad_length),
            ("pad_width", self.pad_width),
            ("pad_thickness", self.pad_thickness),
            ("finger_thickness", self.finger_thickness),
            ("palm_half_x", self.palm_half_x),
            ("palm_half_y", self.palm_half_y),
            ("tcp_offset", self.tcp_offset),
        ];
        for (name, v) in positive {
            if !(v.is_finite() && v > 0.0) {
                return Err(format!("gripper parameter {name} = {v} must be a positive number"));
            }
        }
        if !(self.palm_face_z < -self.pad_length / 2.0 && self.palm_face_z > -self.tcp_offset) {
            return Err(format!("gripper palm face z = {} must lie between the flange and the pads", self.palm_face_z));
        }
        Ok(())
    }

    /// The gripper's boxes in G with the +y pad's inner face at y = `y_pos` and
    /// the -y pad's inner face at y = -`y_neg` (both `max_opening/2` when open).
    pub fn boxes(&self, y_pos: f64, y_neg: f64) -> Vec<(GripperPart, Isometry3<f64>, Cuboid)> {
        let mut out = Vec::with_capacity(5);
        let palm_len = self.palm_face_z + self.tcp_offset;
        out.push((
            GripperPart::Palm,
            Isometry3::from_parts(Translation3::new(0.0, 0.0, self.palm_face_z - palm_len / 2.0), Default::default()),
            Cuboid::new(Vector3::new(self.palm_half_x, self.palm_half_y, palm_len / 2.0)),
        ));
        for (sign, inner) in [(1i8, y_pos), (-1i8, y_neg)] {
            let s = sign as f64;
            let finger_len = self.pad_length / 2.0 - self.palm_face_z;
            out.push((
                GripperPart::Finger(sign),
                Isometry3::from_parts(
                    Translation3::new(
                        0.0,
                        s * (inner + self.pad_thickness + self.finger_thickness / 2.0),
                        self.palm_face_z + finger_len / 2.0,
                    ),
                    Default::default(),
                ),
                Cuboid::new(Vector3::new(self.pad_width / 2.0, self.finger_thickness / 2.0, finger_len / 2.0)),
            ));
            out.push((
                GripperPart::Pad(sign),
                Isometry3::from_parts(Translation3::new(0.0, s * (inner + self.pad_thickness / 2.0), 0.0), Default::default()),
                Cuboid::new(Vector3::new(self.pad_width / 2.0, self.pad_thickness / 2.0, self.pad_length / 2.0)),
            ));
        }
        out
    }

    /// The fully opened gripper.
    pub fn open_boxes(&self) -> Vec<(GripperPart, Isometry3<f64>, Cuboid)> {
        self.boxes(self.max_opening / 2.0, self.max_opening / 2.0)
    }

    /// Pose of the flange in G (the TCP is the flange moved `tcp_offset` along z).
    pub fn X_GF(&self) -> Isometry3<f64> {
        Isometry3::translation(0.0, 0.0, -self.tcp_offset)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::Point3;

    #[test]
    fn open_pads_are_d_apart_and_l_long_and_centred_on_the_tcp() {
        let g = GripperParams::robotiq_2f140();
        let boxes = g.open_boxes();
        let pads: Vec<_> = boxes.iter().filter(|(p, _, _)| matches!(p, GripperPart::Pad(_))).collect();
        assert_eq!(pads.len(), 2);
        let inner: Vec<f64> = pads
            .iter()
            .map(|(_, iso, c)| iso.translation.y - iso.translation.y.signum() * c.half_extents.y)
            .collect();
        assert!(((inner[0] - inner[1]).abs() - g.d()).abs() < 1e-12);
        for (_, iso, c) in &pads {
            assert!((2.0 * c.half_extents.z - g.l()).abs() < 1e-12);
            assert!(iso.translation.z.abs() < 1e-12 && iso.translation.x.abs() < 1e-12);
        }
    }

    #[test]
    fn palm_reaches_back_to_the_flange_and_nothing_is_between_the_pads() {
        let g = GripperParams::robotiq_2f140();
        let flange = g.X_GF() * Point3::origin();
        assert!((flange.z + 0.20).abs() < 1e-12);
        for (part, iso, c) in g.open_boxes() {
            let lo = iso.translation.vector - c.half_extents;
            let hi = iso.translation.vector + c.half_extents;
            match part {
                GripperPart::Palm => {
                    assert!((lo.z + 0.20).abs() < 1e-12 && hi.z < -g.l() / 2.0);
                }
                _ => {
                    // fingers and pads stay outside the slot |y| < d/2
                    assert!(lo.y >= g.d() / 2.0 - 1e-12 || hi.y <= -g.d() / 2.0 + 1e-12, "{part:?}");
                }
            }
        }
        assert!(g.validate().is_ok());
        let mut bad = g;
        bad.pad_length = -1.0;
        assert!(bad.validate().is_err());
    }
}
