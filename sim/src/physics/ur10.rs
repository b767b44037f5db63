//! UR10 (CB3) as a Bullet multibody built from its DH parameters (DESIGN.md §2),
//! with the 2F-140 gripper on the flange.
//!
//! Link i's frame L_i is DH frame i-1 turned by joint i about its z, so
//! F_i = L_i · Tz(d_i) · Tx(a_i) · Rx(alpha_i) and link i+1 hangs on link i at that
//! constant transform. The base link is DH frame 0 (the arm's base frame), the
//! flange is F_6, the TCP G = F_6 · Tz(0.20) (DESIGN.md §1). Masses are the
//! published ones of Universal Robots' ur_description (4.0, 7.778, 12.93, 3.87,
//! 1.96, 1.96, 0.202 kg), each link modelled as a 5 cm solid rod along its DH
//! segment for the centre of mass and inertia.
//!
//! Arm links carry no collision geometry (a DH skeleton does not have the UR10's
//! real shoulder/elbow offsets); only the gripper collides. Until the control
//! engineer's URDF (`control/urdf/ur10_2f140.urdf`) is wired in, this is the arm.
#![allow(non_snake_case)]

use super::bullet::{Inertial, JointKind, LinkSpec, MultiBodySpec};
use super::gripper::{box_inertia, GripperLinks, GripperModel};
use nalgebra::{Isometry3, Translation3, Unit, UnitQuaternion, Vector3};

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

/// The arm with base pose `X_WB` and the gripper on its flange.
pub fn ur10_with_gripper(X_WB: Isometry3<f64>, gripper: &GripperModel) -> (MultiBodySpec, ArmLinks) {
    const R: f64 = 0.05;
    let mut links = Vec::new();
    for i in 0..6 {
        // segment of link i in its frame: origin -> (a_i, 0, d_i)
        let seg = Vector3::new(A[i], 0.0, D[i]);
        let len = seg.norm().max(0.02);
        let m = MASS[i];
        let along_x = A[i].abs() > D[i].abs();
        let (ia, ip) = (m * R * R / 2.0, m * (3.0 * R * R + len * len) / 12.0);
        let inertia = if along_x { Vector3::new(ia, ip, ip) } else { Vector3::new(ip, ip, ia) };
        links.push(LinkSpec {
            name: format!("joint{}", i + 1),
            parent: if i == 0 { None } else { Some(i - 1) },
            X_PL: if i == 0 { Isometry3::identity() } else { dh_const(i - 1) },
            joint: JointKind::Revolute { axis: Unit::new_normalize(Vector3::z()) },
            inertial: Inertial {
                mass: m,
                X_LI: Isometry3::from_parts(Translation3::from(seg / 2.0), UnitQuaternion::identity()),
                inertia_diag: inertia,
            },
            collision: vec![],
        });
    }
    let X_6G = dh_const(5) * Isometry3::translation(0.0, 0.0, gripper.tcp_offset);
    let (grip, gl) = gripper.links(Some(5), X_6G, 6);
    links.extend(grip);
    (
        MultiBodySpec {
            X_WB,
            fixed_base: true,
            base_inertial: Inertial {
                mass: BASE_MASS,
                X_LI: Isometry3::translation(0.0, 0.0, 0.05),
                inertia_diag: box_inertia(BASE_MASS, Vector3::new(0.075, 0.075, 0.05)),
            },
            base_collision: vec![],
            links,
        },
        ArmLinks { joints: [0, 1, 2, 3, 4, 5], gripper: gl },
    )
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
