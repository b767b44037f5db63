//! Sanity tests that would catch a broken physics layer: resting height, friction
//! grasp threshold (mu·2F vs m·g), joint tracking of a multibody arm, handle checks.
#![allow(non_snake_case)]

use nalgebra::{Isometry3, Translation3, UnitQuaternion, Vector3};
use sim::physics::gripper::GripperModel;
use sim::physics::mount::gantry_gripper;
use sim::physics::ur10;
use sim::physics::{PhysicsError, Shape, World};

const DT: f64 = 1e-3;

fn floor(world: &mut World) -> sim::physics::ObjectId {
    let plane = world.add_plane_shape(Vector3::z(), 0.0).unwrap();
    world.add_rigid_body(plane, 0.0, Vector3::zeros(), &Isometry3::identity()).unwrap()
}

#[test]
fn dropped_box_comes_to_rest_at_its_half_height() {
    let mut world = World::new().unwrap();
    floor(&mut world);
    let h = Vector3::new(0.2, 0.1, 0.05);
    let shape = world.add_compound(&[(Shape::Box { half_extents: h }, Isometry3::identity())]).unwrap();
    let tilt = UnitQuaternion::from_euler_angles(0.2, 0.1, 0.3);
    let body = world
        .add_rigid_body(shape, 2.0, sim::physics::gripper::box_inertia(2.0, h), &Isometry3::from_parts(Translation3::new(0.0, 0.0, 0.5), tilt))
        .unwrap();
    world.step(DT, 3000).unwrap();
    let X = world.rigid_pose(body).unwrap();
    let (v, w) = world.rigid_velocity(body).unwrap();
    // it lands on its largest face: centre at the smallest half extent
    assert!((X.translation.z - h.z).abs() < 2e-3, "resting height {} vs {}", X.translation.z, h.z);
    assert!(v.norm() < 1e-2 && w.norm() < 1e-1, "still moving: v {v:?} w {w:?}");
    let up = X.rotation * Vector3::z();
    assert!(up.z.abs() > 0.999, "box not flat: its z axis is {up:?}");
}

/// Close a gantry gripper (fixed in space) on a free box without gravity, then
/// switch gravity on and measure how far the box slides down in 1 s.
fn squeeze_drop(force: f64, mu: f64, mass: f64) -> f64 {
    let mut world = World::new().unwrap();
    world.set_gravity(Vector3::zeros()).unwrap();
    let model = GripperModel { max_force: force, ..Default::default() };
    // TCP at 1 m height, approach along -z (from above), closing along world x
    let (y, z) = (Vector3::x(), -Vector3::z());
    let R = UnitQuaternion::from_basis_unchecked(&[y.cross(&z), y, z]);
    let X_WG = Isometry3::from_parts(Translation3::new(0.0, 0.0, 1.0), R);
    let (spec, idx) = gantry_gripper(&model, X_WG);
    let g = world.add_multibody(&spec).unwrap();
    let h = Vector3::new(0.04, 0.04, 0.04);
    let shape = world.add_compound(&[(Shape::Box { half_extents: h }, Isometry3::identity())]).unwrap();
    let body = world
        .add_rigid_body(shape, mass, sim::physics::gripper::box_inertia(mass, h), &Isometry3::translation(0.0, 0.0, 1.0))
        .unwrap();
    world.set_friction(body, 1.0).unwrap(); // Bullet multiplies the two frictions
    let mut motors = Vec::new();
    for j in 0..3 {
        motors.push(world.add_motor(g.id, j, 1000.0 * DT).unwrap());
    }
    for &p in &idx.pads {
        world.set_friction(g.link_objects[p].unwrap(), mu).unwrap();
        world.add_joint_limit(g.id, p, 0.0, model.stroke()).unwrap();
        let m = world.add_motor(g.id, p, force * DT).unwrap();
        world.set_motor(m, 0.0, 0.0, model.closing_speed, 1.0, force * DT).unwrap();
    }
    for &m in &motors {
        world.set_motor(m, 0.0, 0.5, 0.0, 1.0, 1000.0 * DT).unwrap();
    }
    world.step(DT, 500).unwrap();
    // both pads are in contact and the force matches the actuator limit
    let mut total = 0.0;
    for &p in &idx.pads {
        let c = world.contacts(body, g.link_objects[p].unwrap()).unwrap();
        let f: f64 = c.iter().map(|c| c.impulse).sum::<f64>() / DT;
        assert!((f - force).abs() < 0.1 * force, "pad squeezes with {f} N, actuator limit {force} N");
        total += f;
    }
    assert!(total > 0.0);
    // slip = how far the box moved down relative to the palm
    let rel = |world: &World| world.rigid_pose(body).unwrap().translation.z - world.link_pose(&g, Some(idx.palm)).unwrap().translation.z;
    // load the grasp gradually (0.5 s ramp of gravity, like a lift's start),
    // then measure the slide over the next second
    for k in 1..=50 {
        world.set_gravity(Vector3::new(0.0, 0.0, -9.81 * k as f64 / 50.0)).unwrap();
        world.step(DT, 10).unwrap();
    }
    let z0 = rel(&world);
    for _ in 0..10 {
        world.step(DT, 100).unwrap();
        if std::env::var("DBG").is_ok() {
            let q: Vec<f64> = (0..6).map(|j| world.joint_state(g.id, j).unwrap().0).collect();
            eprintln!("F {force} q {q:.4?} rel {:.4}", rel(&world) - z0);
        }
    }
    z0 - rel(&world)
}

#[test]
fn pads_hold_a_box_iff_two_mu_f_exceeds_m_g() {
    let (mu, m) = (0.5, 1.0);
    let f_min = m * 9.81 / (2.0 * mu); // 9.81 N
    let held = squeeze_drop(3.0 * f_min, mu, m);
    assert!(held.abs() < 5e-3, "box slid {held} m with 2 mu F = 3 m g");
    let dropped = squeeze_drop(0.6 * f_min, mu, m);
    assert!(dropped > 0.1, "box slid only {dropped} m with 2 mu F = 0.6 m g");
    // the same squeeze with friction halved lets go too
    let dropped_mu = squeeze_drop(3.0 * f_min, mu / 5.0, m);
    assert!(dropped_mu > 0.1, "box slid only {dropped_mu} m with mu too low");
}

#[test]
fn ur10_multibody_matches_dh_forward_kinematics() {
    let mut world = World::new().unwrap();
    let model = GripperModel::default();
    let X_WB = ur10::base_pose('a').unwrap();
    let (spec, idx) = ur10::ur10_with_gripper(X_WB, &model);
    let arm = world.add_multibody(&spec).unwrap();
    let q = [0.3, -1.2, 1.4, -0.7, 1.1, 0.4];
    for (j, &qj) in q.iter().enumerate() {
        world.set_joint_position(arm.id, idx.joints[j], qj).unwrap();
    }
    let X_WG = world.link_pose(&arm, Some(idx.gripper.palm)).unwrap();
    let expected = X_WB * ur10::flange_in_base(&q) * Isometry3::translation(0.0, 0.0, model.hand.tcp_offset);
    let dp = (X_WG.translation.vector - expected.translation.vector).norm();
    let dr = X_WG.rotation.angle_to(&expected.rotation);
    assert!(dp < 1e-9 && dr < 1e-9, "TCP off by {dp} m, {dr} rad");
}

#[test]
fn ur10_tracks_a_joint_trajectory_under_gravity() {
    let mut world = World::new().unwrap();
    let model = GripperModel::default();
    let (spec, idx) = ur10::ur10_with_gripper(ur10::base_pose('b').unwrap(), &model);
    let arm = world.add_multibody(&spec).unwrap();
    let q0 = [0.0, -1.57, 1.57, -1.57, -1.57, 0.0];
    let q1 = [0.6, -1.0, 1.2, -1.8, -1.2, 0.5];
    let mut motors = Vec::new();
    for j in 0..6 {
        world.set_joint_position(arm.id, idx.joints[j], q0[j]).unwrap();
        motors.push(world.add_motor(arm.id, idx.joints[j], ur10::EFFORT[j] * DT).unwrap());
    }
    let T = 2.0;
    let n = (T / DT) as usize + 500;
    let mut worst: f64 = 0.0;
    for k in 0..n {
        let t = ((k + 1) as f64 * DT).min(T);
        // quintic time scaling
        let s = t / T;
        let (a, da) = (10.0 * s.powi(3) - 15.0 * s.powi(4) + 6.0 * s.powi(5), (30.0 * s * s - 60.0 * s.powi(3) + 30.0 * s.powi(4)) / T);
        for j in 0..6 {
            let qd = q0[j] + (q1[j] - q0[j]) * a;
            let vd = (q1[j] - q0[j]) * da;
            world.set_motor(motors[j], qd, 0.2, vd, 1.0, ur10::EFFORT[j] * DT).unwrap();
        }
        world.step(DT, 1).unwrap();
        for j in 0..6 {
            let (q, _) = world.joint_state(arm.id, idx.joints[j]).unwrap();
            let qd = q0[j] + (q1[j] - q0[j]) * a;
            worst = worst.max((q - qd).abs());
        }
    }
    assert!(worst < 0.01, "worst joint tracking error {worst} rad");
    // the motors carried the arm: the shoulder held a real gravity torque
    let shoulder = world.motor_impulse(motors[1]).unwrap().abs() / DT;
    assert!(shoulder > 10.0 && shoulder <= ur10::EFFORT[1] + 1e-6, "shoulder torque {shoulder} N m");
}

#[test]
fn effort_limit_makes_an_overloaded_joint_sag() {
    // shoulder limited to 5 N m cannot hold the horizontal arm
    let mut world = World::new().unwrap();
    let (spec, idx) = ur10::ur10_with_gripper(Isometry3::identity(), &GripperModel::default());
    let arm = world.add_multibody(&spec).unwrap();
    let q0 = [0.0, 0.0, 0.0, -1.57, -1.57, 0.0];
    let mut motors = Vec::new();
    for j in 0..6 {
        world.set_joint_position(arm.id, idx.joints[j], q0[j]).unwrap();
        let limit = if j == 1 { 5.0 } else { ur10::EFFORT[j] };
        let m = world.add_motor(arm.id, idx.joints[j], limit * DT).unwrap();
        world.set_motor(m, q0[j], 0.2, 0.0, 1.0, limit * DT).unwrap();
        motors.push(m);
    }
    world.step(DT, 500).unwrap();
    let (q, _) = world.joint_state(arm.id, 1).unwrap();
    assert!((q - q0[1]).abs() > 0.2, "shoulder held with 5 N m: q = {q}");
}

#[test]
fn foreign_and_invalid_handles_are_errors_not_ub() {
    let mut a = World::new().unwrap();
    let mut b = World::new().unwrap();
    let s = a.add_shape(&Shape::Box { half_extents: Vector3::new(0.1, 0.1, 0.1) }).unwrap();
    let e = b.add_rigid_body(s, 1.0, Vector3::new(1.0, 1.0, 1.0), &Isometry3::identity()).unwrap_err();
    assert!(matches!(e, PhysicsError::ForeignHandle(_)), "{e}");
    let e = a.add_rigid_body(s, -1.0, Vector3::new(1.0, 1.0, 1.0), &Isometry3::identity()).unwrap_err();
    assert!(matches!(e, PhysicsError::Shim { .. }), "{e}");
    assert!(a.add_shape(&Shape::Box { half_extents: Vector3::new(f64::NAN, 0.1, 0.1) }).is_err());
    assert!(a.add_shape(&Shape::ConvexHull { points: vec![nalgebra::Point3::origin(); 3] }).is_err());
    assert!(a.step(f64::INFINITY, 1).is_err());
    let (spec, _) = ur10::ur10_with_gripper(Isometry3::identity(), &GripperModel::default());
    let arm = a.add_multibody(&spec).unwrap();
    assert!(a.set_joint_position(arm.id, 99, 0.0).is_err());
    assert!(b.joint_state(arm.id, 0).is_err());
    let mut broken = spec.clone();
    broken.links[3].inertial.mass = 0.0;
    assert!(a.add_multibody(&broken).is_err());
    broken = spec;
    broken.links[2].parent = Some(4);
    assert!(a.add_multibody(&broken).is_err());
}
