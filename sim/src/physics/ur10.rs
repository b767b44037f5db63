//! UR10 (CB3) as a Bullet multibody built from the URDF
//! `control/urdf/ur10_2f140.urdf` (urdf-rs, [`super::urdf_arm`]), with the 2F-140
//! gripper on the flange.
//!
//! Joint origins, axes, position limits, efforts and speeds come from the file; the
//! URDF's link frames are UR's DH frames (link i = DH frame i-1 turned by q_i), so
//! the flange pose equals the DH forward kinematics [`flange_in_base`] (tested
//! against `control::kinematics` for random joint vectors). The URDF's efforts are
//! DESIGN.md §2's (330, 330, 150, 56, 56, 56 N m = [`EFFORT`], tested).
//!
//! Masses: the URDF carries no `<inertial>`, so each link gets the published mass
//! of Universal Robots' ur_description ([`BASE_MASS`], [`MASS`]) spread by volume
//! over its collision solids ([`urdf_arm::solids_inertial`]); a URDF with
//! inertials would be used as written.
//!
//! Collision: every arm link carries its URDF `<collision>` solids (cylinders
//! sized after the UR10's housings at the real shoulder/elbow offsets), so an arm
//! hits the chair, the floor and the other arm. The shim builds every multibody
//! without self-collision, so an arm's links (adjacent or not) and its own gripper
//! never collide with each other: the planner's IK does not check self-collision
//! either, and overlapping joint housings of neighbouring links would otherwise
//! push each other apart. The base link is static (fixed base).
#![allow(non_snake_case)]

use super::bullet::{JointKind, LinkSpec, MultiBodySpec};
use super::gripper::{GripperLinks, GripperModel};
use super::urdf_arm::{parse_urdf, solids_inertial, ArmJointKind, UrdfArm, UrdfArmError};
use control::kinematics::urdf_chain::UR10_2F140_URDF;
use nalgebra::{Isometry3, Translation3, UnitQuaternion, Vector3};
use std::sync::OnceLock;

pub const D: [f64; 6] = [0.1273, 0.0, 0.0, 0.163941, 0.1157, 0.0922];
pub const A: [f64; 6] = [0.0, -0.612, -0.5723, 0.0, 0.0, 0.0];
pub const ALPHA: [f64; 6] = [
    std::f64::consts::FRAC_PI_2,
    0.0,
    0.0,
    std::f64::consts::FRAC_PI_2,
    -std::f64::consts::FRAC_PI_2,
    0.0,
];
pub const MASS: [f64; 6] = [7.778, 12.93, 3.87, 1.96, 1.96, 0.202];
pub const BASE_MASS: f64 = 4.0;
/// Effort limits (N m), DESIGN.md §2.
pub const EFFORT: [f64; 6] = [330.0, 330.0, 150.0, 56.0, 56.0, 56.0];
/// Speed limits (rad/s): 120 deg/s base and shoulder, 180 deg/s elbow and wrists.
pub const SPEED: [f64; 6] = [
    120.0 * std::f64::consts::PI / 180.0,
    120.0 * std::f64::consts::PI / 180.0,
    std::f64::consts::PI,
    std::f64::consts::PI,
    std::f64::consts::PI,
    std::f64::consts::PI,
];
/// Joint position limits (rad): ±2π, elbow ±π.
pub const LIMIT: [f64; 6] = [
    2.0 * std::f64::consts::PI,
    2.0 * std::f64::consts::PI,
    std::f64::consts::PI,
    2.0 * std::f64::consts::PI,
    2.0 * std::f64::consts::PI,
    2.0 * std::f64::consts::PI,
];

/// Constant part of DH joint i: Tz(d) Tx(a) Rx(alpha).
pub fn dh_const(i: usize) -> Isometry3<f64> {
    Isometry3::translation(0.0, 0.0, D[i])
        * Isometry3::translation(A[i], 0.0, 0.0)
        * Isometry3::rotation(Vector3::x() * ALPHA[i])
}

/// Flange pose in the base frame (UR's forward kinematics).
pub fn flange_in_base(q: &[f64; 6]) -> Isometry3<f64> {
    let mut X = Isometry3::identity();
    for i in 0..6 {
        X = X * Isometry3::rotation(Vector3::z() * q[i]) * dh_const(i);
    }
    X
}

/// Indices of an arm multibody's links.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct ArmLinks {
    pub joints: [usize; 6],
    pub gripper: GripperLinks,
}

/// The bundled UR10 + 2F-140 URDF read as an arm from `base_link` to `flange`.
pub fn ur10_urdf() -> Result<&'static UrdfArm, UrdfArmError> {
    static ARM: OnceLock<Result<UrdfArm, UrdfArmError>> = OnceLock::new();
    ARM.get_or_init(|| parse_urdf(UR10_2F140_URDF, "flange", "control/urdf/ur10_2f140.urdf")).as_ref().map_err(Clone::clone)
}

/// A six-joint arm read from a URDF as a multibody with base pose `X_WB` and the
/// gripper on its tip. Links without a URDF mass get [`BASE_MASS`] / [`MASS`]
/// spread over their collision solids.
pub fn arm_with_gripper(
    arm: &UrdfArm,
    X_WB: Isometry3<f64>,
    gripper: &GripperModel,
) -> Result<(MultiBodySpec, ArmLinks), UrdfArmError> {
    if arm.bodies.len() != 6 || arm.bodies.iter().any(|b| b.kind != ArmJointKind::Revolute) {
        return Err(UrdfArmError::UnsupportedJoint(
            arm.robot_name.clone(),
            arm.bodies.iter().map(|b| b.joint_name.as_str()).collect::<Vec<_>>().join(", "),
            format!("a chain of {} joints (need 6 revolute)", arm.bodies.len()),
        ));
    }
    let mut links = Vec::with_capacity(9);
    for (i, b) in arm.bodies.iter().enumerate() {
        links.push(LinkSpec {
            name: b.link_name.clone(),
            parent: if i == 0 { None } else { Some(i - 1) },
            X_PL: b.X_PL,
            joint: JointKind::Revolute { axis: b.axis },
            inertial: b.inertial.clone().unwrap_or_else(|| solids_inertial(MASS[i], &b.collision)),
            collision: b.collision.clone(),
        });
    }
    let X_6G = arm.X_LT * Isometry3::translation(0.0, 0.0, gripper.hand.tcp_offset);
    let (grip, gl) = gripper.links(Some(5), X_6G, 6);
    links.extend(grip);
    let spec = MultiBodySpec {
        X_WB,
        fixed_base: true,
        base_inertial: arm.base_inertial.clone().unwrap_or_else(|| solids_inertial(BASE_MASS, &arm.base_collision)),
        base_collision: arm.base_collision.clone(),
        links,
    };
    Ok((spec, ArmLinks { joints: [0, 1, 2, 3, 4, 5], gripper: gl }))
}

/// The UR10 from the bundled URDF with base pose `X_WB` and the gripper on its
/// flange. The bundled URDF is compiled in and tested to build, so this cannot fail.
pub fn ur10_with_gripper(X_WB: Isometry3<f64>, gripper: &GripperModel) -> (MultiBodySpec, ArmLinks) {
    let arm = ur10_urdf().expect("the bundled control/urdf/ur10_2f140.urdf parses (tested)");
    arm_with_gripper(arm, X_WB, gripper).expect("the bundled URDF is a six-joint revolute arm (tested)")
}

/// Arm base poses of DESIGN.md §1: a at (1, 1, 0) yawed 225°, b at (-1, -1, 0) yawed 45°.
pub fn base_pose(arm: char) -> Option<Isometry3<f64>> {
    let (p, yaw) = match arm {
        'a' => (Vector3::new(1.0, 1.0, 0.0), 225f64.to_radians()),
        'b' => (Vector3::new(-1.0, -1.0, 0.0), 45f64.to_radians()),
        _ => return None,
    };
    Some(Isometry3::from_parts(Translation3::from(p), UnitQuaternion::from_axis_angle(&Vector3::z_axis(), yaw)))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::physics::bullet::{Shape, World};
    use control::kinematics::UR10;
    use nalgebra::Translation3;
    use rand::{Rng, SeedableRng};

    #[test]
    fn urdf_limits_are_the_published_ur10_numbers() {
        let arm = ur10_urdf().unwrap();
        assert_eq!(arm.bodies.len(), 6);
        for (i, b) in arm.bodies.iter().enumerate() {
            assert_eq!(b.effort, EFFORT[i], "effort of {}", b.joint_name);
            assert!((b.velocity - SPEED[i]).abs() < 1e-12, "speed of {}", b.joint_name);
            assert!((b.upper - LIMIT[i]).abs() < 1e-12 && (b.lower + LIMIT[i]).abs() < 1e-12, "limits of {}", b.joint_name);
            assert!(!b.collision.is_empty(), "{} has no collision solids", b.link_name);
        }
        assert!(!arm.base_collision.is_empty());
        // the flange is DH frame 6: d6 along wrist 3's z
        assert!((arm.X_LT.translation.vector - Vector3::new(0.0, 0.0, D[5])).norm() < 1e-15);
        // masses: the published ones, at the centre of the link's solids
        let (spec, _) = ur10_with_gripper(Isometry3::identity(), &GripperModel::default());
        for i in 0..6 {
            assert!((spec.links[i].inertial.mass - MASS[i]).abs() < 1e-12);
        }
        // the upper arm's mass sits along its tube (toward -x of its frame, a2 = -0.612)
        let c = spec.links[1].inertial.X_LI.translation.vector;
        assert!(c.x < -0.15 && c.x > -0.45, "upper arm COM {c:?}");
    }

    /// The multibody's flange (palm frame G moved back by the TCP offset) equals
    /// control's DH forward kinematics for random joint vectors.
    #[test]
    fn multibody_flange_equals_control_dh_fk_for_random_joints() {
        let model = GripperModel::default();
        let X_WB = base_pose('b').unwrap();
        let (spec, idx) = ur10_with_gripper(X_WB, &model);
        let mut world = World::new().unwrap();
        let arm = world.add_multibody(&spec).unwrap();
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(8);
        let mut worst: (f64, f64) = (0.0, 0.0);
        for _ in 0..200 {
            let q: [f64; 6] = std::array::from_fn(|j| rng.random_range(-LIMIT[j]..LIMIT[j]));
            for j in 0..6 {
                world.set_joint_position(arm.id, idx.joints[j], q[j]).unwrap();
            }
            let X_WF = world.link_pose(&arm, Some(idx.gripper.palm)).unwrap() * model.X_GF();
            let expected = X_WB * UR10.fk(&q);
            worst.0 = worst.0.max((X_WF.translation.vector - expected.translation.vector).norm());
            worst.1 = worst.1.max(X_WF.rotation.angle_to(&expected.rotation));
            // and the sim's own DH helper agrees
            let own = X_WB * flange_in_base(&q);
            assert!((own.translation.vector - expected.translation.vector).norm() < 1e-12);
        }
        assert!(worst.0 < 1e-6 && worst.1 < 1e-6, "flange off by {} m, {} rad", worst.0, worst.1);
    }

    /// Sweep the arm about its base joint into a static box at the height of the
    /// wrist: with the URDF collision solids the wrist hits the box and the arm
    /// stops; with the arm links' solids removed (the old DH skeleton) it passes.
    fn sweep_into_box(arm_collision: bool) -> (f64, usize) {
        const DT: f64 = 1e-3;
        let model = GripperModel::default();
        let (mut spec, idx) = ur10_with_gripper(Isometry3::identity(), &model);
        if !arm_collision {
            for j in idx.joints {
                spec.links[j].collision.clear();
            }
        }
        let q0 = [0.0, -1.57, 1.57, -1.57, -1.57, 0.0];
        // the box: centred on wrist 1's joint housing rotated 0.6 rad about the base z
        let poses = {
            let mut w = World::new().unwrap();
            let a = w.add_multibody(&spec).unwrap();
            for j in 0..6 {
                w.set_joint_position(a.id, j, q0[j]).unwrap();
            }
            (w.link_pose(&a, Some(idx.joints[3])).unwrap(), w.link_pose(&a, Some(idx.gripper.palm)).unwrap())
        };
        let p_wrist = poses.0.translation.vector;
        let p_box = UnitQuaternion::from_axis_angle(&Vector3::z_axis(), 0.6) * p_wrist;
        // the box is small and above the palm, so the gripper itself passes under it
        let h = Vector3::new(0.04, 0.04, 0.04);
        assert!(p_box.z - h.z > poses.1.translation.z + 0.05, "box {p_box:?} not above the palm {:?}", poses.1.translation);
        let mut world = World::new().unwrap();
        let shape = world.add_compound(&[(Shape::Box { half_extents: h }, Isometry3::identity())]).unwrap();
        let block = world.add_rigid_body(shape, 0.0, Vector3::zeros(), &Isometry3::translation(p_box.x, p_box.y, p_box.z)).unwrap();
        let arm = world.add_multibody(&spec).unwrap();
        let mut motors = Vec::new();
        for j in 0..6 {
            world.set_joint_position(arm.id, j, q0[j]).unwrap();
            motors.push(world.add_motor(arm.id, j, EFFORT[j] * DT).unwrap());
        }
        let mut touching = 0;
        let n = 1500;
        for k in 0..n {
            // base joint ramps 0 -> 1.2 rad in 1.2 s, the others hold
            let t = ((k + 1) as f64 * DT).min(1.2);
            for j in 0..6 {
                let (q, v) = if j == 0 { (t, if t < 1.2 { 1.0 } else { 0.0 }) } else { (q0[j], 0.0) };
                world.set_motor(motors[j], q, 0.2, v, 1.0, EFFORT[j] * DT).unwrap();
            }
            world.step(DT, 1).unwrap();
            let hit = arm.link_objects.iter().flatten().any(|o| {
                world.contacts(block, *o).unwrap().iter().any(|c| c.distance < 1e-3 && c.impulse > 0.0)
            });
            touching += hit as usize;
        }
        (world.joint_state(arm.id, 0).unwrap().0, touching)
    }

    /// Arm a sweeps about its base joint toward arm b, whose upper arm stands
    /// where a's wrist passes: moving links of two multibodies collide and a stops.
    #[test]
    fn an_arm_sweeping_into_the_other_arm_is_stopped_by_it() {
        const DT: f64 = 1e-3;
        let model = GripperModel::default();
        let q0 = [0.0, -1.57, 1.57, -1.57, -1.57, 0.0];
        let (spec_a, idx) = ur10_with_gripper(Isometry3::identity(), &model);
        let p_wrist = {
            let mut w = World::new().unwrap();
            let a = w.add_multibody(&spec_a).unwrap();
            for j in 0..6 {
                w.set_joint_position(a.id, j, q0[j]).unwrap();
            }
            w.link_pose(&a, Some(idx.joints[3])).unwrap().translation.vector
        };
        // arm b upright, reaching radially away from a, placed so that its upper
        // arm tube (vertical at q0, 0.22 m beside b's base axis, on the side a comes
        // from) stands 0.7 rad clockwise of a's wrist around a's base, a's wrist
        // height at mid-tube; a sweeps clockwise
        let yaw = -0.7;
        let reach_x = flange_in_base(&q0).translation.x;
        let out = p_wrist.y.atan2(p_wrist.x) + yaw + if reach_x < 0.0 { std::f64::consts::PI } else { 0.0 };
        let R_b = UnitQuaternion::from_axis_angle(&Vector3::z_axis(), out);
        let p_tube_B = {
            let (spec, _) = ur10_with_gripper(Isometry3::identity(), &model);
            let mut w = World::new().unwrap();
            let b = w.add_multibody(&spec).unwrap();
            for j in 0..6 {
                w.set_joint_position(b.id, j, q0[j]).unwrap();
            }
            w.link_pose(&b, Some(1)).unwrap() * nalgebra::Point3::new(-0.306, 0.0, 0.220941)
        };
        let p_target = UnitQuaternion::from_axis_angle(&Vector3::z_axis(), yaw) * p_wrist;
        let p_b = p_target - R_b * p_tube_B.coords;
        let angle = |p: &Vector3<f64>| p.y.atan2(p.x);
        let (a_tube, a_base) = (angle(&p_target), angle(&p_b));
        let cw = |x: f64| (angle(&p_wrist) - x).rem_euclid(std::f64::consts::TAU);
        assert!(cw(a_tube) < cw(a_base), "b's base ({a_base:.2} rad) comes before its upper arm ({a_tube:.2} rad)");
        let X_WB_b = Isometry3::from_parts(Translation3::from(p_b), R_b);
        let (spec_b, _) = ur10_with_gripper(X_WB_b, &model);
        let mut world = World::new().unwrap();
        let a = world.add_multibody(&spec_a).unwrap();
        let b = world.add_multibody(&spec_b).unwrap();
        let (mut ma, mut mb) = (Vec::new(), Vec::new());
        for j in 0..6 {
            world.set_joint_position(a.id, j, q0[j]).unwrap();
            world.set_joint_position(b.id, j, q0[j]).unwrap();
            ma.push(world.add_motor(a.id, j, EFFORT[j] * DT).unwrap());
            mb.push(world.add_motor(b.id, j, EFFORT[j] * DT).unwrap());
        }
        let a_b_contacts = |world: &mut World| {
            let mut n = 0;
            for oa in a.link_objects.iter().flatten() {
                for ob in b.link_objects.iter().flatten() {
                    n += world.contacts(*oa, *ob).unwrap().iter().filter(|c| c.distance < 1e-3 && c.impulse > 0.0).count();
                }
                if let Some(base) = b.base_object {
                    assert!(world.contacts(*oa, base).unwrap().is_empty(), "arm a hit arm b's (static) base, not its links");
                }
            }
            n
        };
        let mut touching = 0;
        for k in 0..1500 {
            let t = ((k + 1) as f64 * DT).min(1.2);
            for j in 0..6 {
                let (q, v) = if j == 0 { (-t, if t < 1.2 { -1.0 } else { 0.0 }) } else { (q0[j], 0.0) };
                world.set_motor(ma[j], q, 0.2, v, 1.0, EFFORT[j] * DT).unwrap();
                world.set_motor(mb[j], q0[j], 0.2, 0.0, 1.0, EFFORT[j] * DT).unwrap();
            }
            world.step(DT, 1).unwrap();
            if k == 0 {
                assert_eq!(a_b_contacts(&mut world), 0, "the arms touch before a moves");
            }
            touching += (a_b_contacts(&mut world) > 0) as usize;
        }
        let q_a = world.joint_state(a.id, 0).unwrap().0;
        eprintln!("arm a stopped at {q_a:.3} rad, {touching} steps touching arm b");
        assert!(touching > 100, "arms touched in only {touching} steps");
        assert!(q_a > yaw, "arm a swept through arm b: base joint at {q_a} rad");
    }

    #[test]
    fn arm_links_collide_with_a_box_in_their_way() {
        let (q_free, touch_free) = sweep_into_box(false);
        assert!((q_free - 1.2).abs() < 0.02 && touch_free == 0, "skeleton arm: q0 {q_free}, {touch_free} contact steps");
        let (q_hit, touch_hit) = sweep_into_box(true);
        eprintln!("skeleton: q0 {q_free:.3} rad, {touch_free} contact steps; URDF solids: q0 {q_hit:.3} rad, {touch_hit} contact steps");
        assert!(touch_hit > 100, "collision arm touched the box in only {touch_hit} steps");
        assert!(q_hit < 0.6, "collision arm passed through the box: base joint at {q_hit} rad");
    }
}
