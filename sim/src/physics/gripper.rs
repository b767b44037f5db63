//! Robotiq 2F-140 as three links of a multibody: a palm fixed to its parent and
//! two pads on force-limited prismatic joints.
//!
//! Frame G of the palm link is the TCP frame (DESIGN.md §1): origin midway between
//! the open pads, y = closing direction, z = approach, the flange at z = -0.20.
//! Geometry mirrors `grasping::gripper::GripperParams::robotiq_2f140` (the box
//! model the grasp planner checks collisions with): pads 30 (x) × 7.5 (y) × 40 (z)
//! mm with inner faces at y = ±0.068 when open, 12 mm finger links behind each pad
//! from the palm face (z = -0.075) to the pad tip, palm from the flange to the
//! palm face. Each pad's joint coordinate is its closing travel from fully open,
//! in [0, 0.068] m; a velocity motor with max impulse F·dt pushes with at most F
//! (10-125 N, DESIGN.md §2) — when the pad is blocked it squeezes with exactly F.
#![allow(non_snake_case)]

use super::bullet::{Inertial, JointKind, LinkSpec, Shape};
use nalgebra::{Isometry3, Translation3, Vector3};

/// Dimensions and actuator of the gripper model.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct GripperModel {
    pub max_opening: f64,
    pub pad_length: f64,
    pub pad_width: f64,
    pub pad_thickness: f64,
    pub finger_thickness: f64,
    pub palm_face_z: f64,
    pub palm_half_x: f64,
    pub palm_half_y: f64,
    pub tcp_offset: f64,
    pub palm_mass: f64,
    pub pad_mass: f64,
    /// Largest grip force (N).
    pub max_force: f64,
    /// Closing speed of each pad (m/s).
    pub closing_speed: f64,
}

impl Default for GripperModel {
    fn default() -> Self {
        // The geometry is the grasp planner's hand, so the hand that lifts is the
        // hand the grasps were planned and checked for.
        let g = grasping::gripper::GripperParams::robotiq_2f140();
        GripperModel {
            max_opening: g.max_opening,
            pad_length: g.pad_length,
            pad_width: g.pad_width,
            pad_thickness: g.pad_thickness,
            finger_thickness: g.finger_thickness,
            palm_face_z: g.palm_face_z,
            palm_half_x: g.palm_half_x,
            palm_half_y: g.palm_half_y,
            tcp_offset: g.tcp_offset,
            palm_mass: 0.9,
            pad_mass: 0.1,
            max_force: 125.0,
            closing_speed: 0.1,
        }
    }
}

/// Indices (within a multibody) of a gripper's links.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct GripperLinks {
    pub palm: usize,
    /// Pad on +y (closes along -y) and on -y.
    pub pads: [usize; 2],
}

impl GripperModel {
    /// Largest closing travel of one pad.
    pub fn stroke(&self) -> f64 {
        self.max_opening / 2.0
    }

    /// Pose of the flange in G.
    pub fn X_GF(&self) -> Isometry3<f64> {
        Isometry3::translation(0.0, 0.0, -self.tcp_offset)
    }

    /// Palm and pad links, appended after `first_index`; the palm hangs on `parent`
    /// with its G frame at `X_PG` in the parent link frame.
    pub fn links(&self, parent: Option<usize>, X_PG: Isometry3<f64>, first_index: usize) -> (Vec<LinkSpec>, GripperLinks) {
        let palm_len = self.palm_face_z + self.tcp_offset;
        let palm = LinkSpec {
            name: "palm".into(),
            parent,
            X_PL: X_PG,
            joint: JointKind::Fixed,
            inertial: Inertial {
                mass: self.palm_mass,
                X_LI: Isometry3::translation(0.0, 0.0, self.palm_face_z - palm_len / 2.0),
                inertia_diag: box_inertia(
                    self.palm_mass,
                    Vector3::new(self.palm_half_x, self.palm_half_y, palm_len / 2.0),
                ),
            },
            collision: vec![(
                Shape::Box { half_extents: Vector3::new(self.palm_half_x, self.palm_half_y, palm_len / 2.0) },
                Isometry3::translation(0.0, 0.0, self.palm_face_z - palm_len / 2.0),
            )],
        };
        let mut links = vec![palm];
        let half_pad = Vector3::new(self.pad_width / 2.0, self.pad_thickness / 2.0, self.pad_length / 2.0);
        let finger_len = self.pad_length / 2.0 - self.palm_face_z;
        for (k, sign) in [1.0f64, -1.0].into_iter().enumerate() {
            // pad link frame: centre of the pad when fully open
            let y = sign * (self.max_opening / 2.0 + self.pad_thickness / 2.0);
            let finger_y = sign * (self.pad_thickness / 2.0 + self.finger_thickness / 2.0);
            let finger_z = self.palm_face_z + finger_len / 2.0;
            links.push(LinkSpec {
                name: if k == 0 { "pad_pos".into() } else { "pad_neg".into() },
                parent: Some(first_index),
                X_PL: Isometry3::translation(0.0, y, 0.0),
                joint: JointKind::Prismatic { axis: nalgebra::Unit::new_normalize(Vector3::new(0.0, -sign, 0.0)) },
                inertial: Inertial {
                    mass: self.pad_mass,
                    X_LI: Isometry3::identity(),
                    inertia_diag: box_inertia(self.pad_mass, Vector3::new(0.015, 0.01, 0.05)),
                },
                collision: vec![
                    (Shape::Box { half_extents: half_pad }, Isometry3::identity()),
                    (
                        Shape::Box {
                            half_extents: Vector3::new(self.pad_width / 2.0, self.finger_thickness / 2.0, finger_len / 2.0),
                        },
                        Isometry3::from_parts(Translation3::new(0.0, finger_y, finger_z), Default::default()),
                    ),
                ],
            });
        }
        (links, GripperLinks { palm: first_index, pads: [first_index + 1, first_index + 2] })
    }
}

/// Principal inertia of a solid box.
pub fn box_inertia(mass: f64, h: Vector3<f64>) -> Vector3<f64> {
    let (x, y, z) = (2.0 * h.x, 2.0 * h.y, 2.0 * h.z);
    Vector3::new(y * y + z * z, x * x + z * z, x * x + y * y) * (mass / 12.0)
}
