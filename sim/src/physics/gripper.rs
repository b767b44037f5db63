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
    /// The hand's geometry: the grasp planner's model, so the hand that lifts is
    /// the hand the grasps were planned and checked for.
    pub hand: grasping::gripper::GripperParams,
    pub palm_mass: f64,
    pub pad_mass: f64,
    /// Largest grip force (N).
    pub max_force: f64,
    /// Closing speed of each pad (m/s).
    pub closing_speed: f64,
    /// Torsional friction of a pad about its contact normal, as a length (m):
    /// Bullet's spinning friction, per contact point a torque limit of this times
    /// the point's normal force (times the other object's value, 1 for the chair).
    /// Without it a squeezed object spins about the pad normal under a load far
    /// below the Coulomb limit and slides while spinning (see
    /// [`GripperModel::set_pad_friction`]).
    pub pad_torsion: f64,
}

impl Default for GripperModel {
    fn default() -> Self {
        let g = grasping::gripper::GripperParams::robotiq_2f140();
        GripperModel {
            hand: g,
            palm_mass: 0.9,
            pad_mass: 0.1,
            max_force: 125.0,
            closing_speed: 0.1,
            pad_torsion: 0.0025,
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
        self.hand.max_opening / 2.0
    }

    /// Pose of the flange in G.
    pub fn X_GF(&self) -> Isometry3<f64> {
        Isometry3::translation(0.0, 0.0, -self.hand.tcp_offset)
    }

    /// Palm and pad links, appended after `first_index`; the palm hangs on `parent`
    /// with its G frame at `X_PG` in the parent link frame.
    pub fn links(&self, parent: Option<usize>, X_PG: Isometry3<f64>, first_index: usize) -> (Vec<LinkSpec>, GripperLinks) {
        let palm_len = self.hand.palm_face_z + self.hand.tcp_offset;
        let palm = LinkSpec {
            name: "palm".into(),
            parent,
            X_PL: X_PG,
            joint: JointKind::Fixed,
            inertial: Inertial {
                mass: self.palm_mass,
                X_LI: Isometry3::translation(0.0, 0.0, self.hand.palm_face_z - palm_len / 2.0),
                inertia_diag: box_inertia(
                    self.palm_mass,
                    Vector3::new(self.hand.palm_half_x, self.hand.palm_half_y, palm_len / 2.0),
                ),
            },
            collision: vec![(
                Shape::Box { half_extents: Vector3::new(self.hand.palm_half_x, self.hand.palm_half_y, palm_len / 2.0) },
                Isometry3::translation(0.0, 0.0, self.hand.palm_face_z - palm_len / 2.0),
            )],
        };
        let mut links = vec![palm];
        let half_pad = Vector3::new(self.hand.pad_width / 2.0, self.hand.pad_thickness / 2.0, self.hand.pad_length / 2.0);
        let finger_len = self.hand.pad_length / 2.0 - self.hand.palm_face_z;
        for (k, sign) in [1.0f64, -1.0].into_iter().enumerate() {
            // pad link frame: centre of the pad when fully open
            let y = sign * (self.hand.max_opening / 2.0 + self.hand.pad_thickness / 2.0);
            let finger_y = sign * (self.hand.pad_thickness / 2.0 + self.hand.finger_thickness / 2.0);
            let finger_z = self.hand.palm_face_z + finger_len / 2.0;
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
                            half_extents: Vector3::new(self.hand.pad_width / 2.0, self.hand.finger_thickness / 2.0, finger_len / 2.0),
                        },
                        Isometry3::from_parts(Translation3::new(0.0, finger_y, finger_z), Default::default()),
                    ),
                ],
            });
        }
        (links, GripperLinks { palm: first_index, pads: [first_index + 1, first_index + 2] })
    }
}

impl GripperModel {
    /// The torsional friction [`GripperModel::pad_torsion`] on both pads of a
    /// built gripper (their Coulomb friction is the caller's, set with the other
    /// links').
    ///
    /// Why the torsion: a box squeezed by two pads (4 contact points per face,
    /// symmetric) and loaded by gravity starts to spin about the pad normal at
    /// about 20 % of its Coulomb load (1 kg, 2 × 14.7 N × mu 0.5, gravity ramped
    /// in 0.5 s: 3.8 rad/s about the normal, sliding 14-17 mm/s at 1.5-2 × the
    /// Coulomb margin with 50 solver iterations, less with 20; how much depends
    /// on details as small as the order the constraints were made in). Bullet's
    /// sequential-impulse friction at the corner points does not hold the
    /// torsional mode of a light body between two pads; a torsional friction
    /// constraint on the normal axis does. 2.5 mm (a fifth of the mean radius of
    /// the 30 × 40 mm pad patch) makes the threshold sharp: at 0.9 × the load the
    /// box falls, at 1.1 × it holds (0.00 mm in 1 s), with 20 and 50 iterations.
    pub fn set_pad_friction(
        &self,
        world: &mut super::bullet::World,
        mb: &super::bullet::MultiBody,
        links: &GripperLinks,
    ) -> Result<(), super::bullet::PhysicsError> {
        for &p in &links.pads {
            let o = mb.link_objects[p].ok_or_else(|| super::bullet::PhysicsError::BadArgument {
                call: "pad friction",
                detail: format!("link {p} of the multibody has no collider"),
            })?;
            world.set_spinning_friction(o, self.pad_torsion)?;
        }
        Ok(())
    }
}

/// Principal inertia of a solid box.
pub fn box_inertia(mass: f64, h: Vector3<f64>) -> Vector3<f64> {
    let (x, y, z) = (2.0 * h.x, 2.0 * h.y, 2.0 * h.z);
    Vector3::new(y * y + z * z, x * x + z * z, x * x + y * y) * (mass / 12.0)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::physics::bullet::World;
    use crate::physics::mount::gantry_gripper;
    use nalgebra::{Translation3, UnitQuaternion};

    const DT: f64 = 1e-3;

    /// A gantry gripper closing along world x on a free 1 kg, 8 cm box (no
    /// gravity), then gravity ramped in over 0.5 s; how far the box slides down
    /// relative to the palm in the next second.
    fn squeeze_slide(force: f64, mu: f64, torsion: f64) -> f64 {
        let mut world = World::new().unwrap();
        world.set_gravity(Vector3::zeros()).unwrap();
        let model = GripperModel { max_force: force, pad_torsion: torsion, ..Default::default() };
        let (y, z) = (Vector3::x(), -Vector3::z());
        let R = UnitQuaternion::from_basis_unchecked(&[y.cross(&z), y, z]);
        let (spec, idx) = gantry_gripper(&model, Isometry3::from_parts(Translation3::new(0.0, 0.0, 1.0), R));
        let g = world.add_multibody(&spec).unwrap();
        let h = Vector3::new(0.04, 0.04, 0.04);
        let shape = world.add_compound(&[(Shape::Box { half_extents: h }, Isometry3::identity())]).unwrap();
        let body = world.add_rigid_body(shape, 1.0, box_inertia(1.0, h), &Isometry3::translation(0.0, 0.0, 1.0)).unwrap();
        world.set_friction(body, 1.0).unwrap();
        // same order of constraints as tests/physics_sanity.rs's squeeze rig
        let axes: Vec<_> = (0..3).map(|j| world.add_motor(g.id, j, 1000.0 * DT).unwrap()).collect();
        if torsion > 0.0 {
            model.set_pad_friction(&mut world, &g, &idx).unwrap();
            world.set_spinning_friction(body, 1.0).unwrap();
        }
        for &p in &idx.pads {
            world.set_friction(g.link_objects[p].unwrap(), mu).unwrap();
            world.add_joint_limit(g.id, p, 0.0, model.stroke()).unwrap();
            let m = world.add_motor(g.id, p, force * DT).unwrap();
            world.set_motor(m, 0.0, 0.0, model.closing_speed, 1.0, force * DT).unwrap();
        }
        for m in axes {
            world.set_motor(m, 0.0, 0.5, 0.0, 1.0, 1000.0 * DT).unwrap();
        }
        world.step(DT, 500).unwrap();
        let rel = |w: &World| w.rigid_pose(body).unwrap().translation.z - w.link_pose(&g, Some(idx.palm)).unwrap().translation.z;
        for k in 1..=50 {
            world.set_gravity(Vector3::new(0.0, 0.0, -9.81 * k as f64 / 50.0)).unwrap();
            world.step(DT, 10).unwrap();
        }
        let z0 = rel(&world);
        world.step(DT, 1000).unwrap();
        z0 - rel(&world)
    }

    #[test]
    fn with_pad_torsion_the_squeeze_holds_iff_two_mu_f_exceeds_m_g() {
        let mu = 0.5;
        let f_min = 9.81 / (2.0 * mu);
        let t = GripperModel::default().pad_torsion;
        let below = squeeze_slide(0.9 * f_min, mu, t);
        let above = squeeze_slide(1.1 * f_min, mu, t);
        let margin = squeeze_slide(1.5 * f_min, mu, t);
        let untwisted = squeeze_slide(1.5 * f_min, mu, 0.0);
        eprintln!("slide in 1 s: 0.9x {below:.4} m, 1.1x {above:.5} m, 1.5x {margin:.2e} m; 1.5x without torsion {untwisted:.5} m");
        assert!(below > 0.1, "box held at 0.9 x the Coulomb load: slid {below} m");
        assert!(above < 1e-3, "box slid {above} m at 1.1 x the Coulomb load");
        assert!(margin < 1e-3, "box slid {margin} m at 1.5 x the Coulomb load");
        // without the pads' torsional friction the box pivots about the contact
        // line and creeps down even at 1.5 x the load (17 mm in 1 s measured, vs
        // 0 with torsion): the torsion is what makes the threshold sharp
        assert!(
            untwisted > 5e-3 && untwisted > 100.0 * margin,
            "without pad torsion the box slid only {untwisted} m at 1.5 x the load (with torsion {margin} m)"
        );
    }
}
