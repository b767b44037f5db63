//! Done-when test of the physics layer: a scripted lift of a procedural dining
//! chair by hand-placed grasps (front leg, backrest corner) succeeds; the same
//! lift with the pads on air fails. Also: the dropped chair rests on its legs.
#![allow(non_snake_case)]

use geometry::chair::{Chair, ChairKind};
use nalgebra::{Isometry3, Vector3};
use sim::physics::chair_body::{ChairBody, ChairMass};
use sim::physics::lift::{backrest_and_leg_grasps, scripted_lift, LiftConfig};
use sim::physics::{Shape, World};

#[test]
fn dropped_dining_chair_rests_on_its_legs_at_the_generated_height() {
    let chair = Chair::generate(ChairKind::Dining, 3);
    let body = ChairBody::from_chair(&chair, ChairMass::default()).unwrap();
    assert!((body.mass - 6.0).abs() < 1e-9);
    let mut world = World::new().unwrap();
    let plane = world.add_plane_shape(Vector3::z(), 0.0).unwrap();
    world.add_rigid_body(plane, 0.0, Vector3::zeros(), &Isometry3::identity()).unwrap();
    let shape = world.add_compound(&body.pieces).unwrap();
    let X0 = Isometry3::translation(0.0, 0.0, 0.05) * body.X_WI;
    let h = world.add_rigid_body(shape, body.mass, body.inertia_diag, &X0).unwrap();
    world.step(1e-3, 1500).unwrap();
    let X = world.rigid_pose(h).unwrap();
    // back on the floor, where it was generated, upright
    assert!(body.lowest_z(&X).abs() < 3e-3, "lowest point {}", body.lowest_z(&X));
    let dz = X.translation.z - body.X_WI.translation.z;
    assert!(dz.abs() < 3e-3, "COM height off by {dz}");
    let tilt = X.rotation.angle_to(&body.X_WI.rotation);
    assert!(tilt < 0.01, "tilted {tilt} rad");
    let _ = Shape::Box { half_extents: Vector3::zeros() };
}

#[test]
fn dining_chair_lifts_with_grasps_on_leg_and_backrest_but_not_with_pads_on_air() {
    let chair = Chair::generate(ChairKind::Dining, 3);
    let body = ChairBody::from_chair(&chair, ChairMass::default()).unwrap();
    let grasps = backrest_and_leg_grasps(&chair).unwrap();
    let cfg = LiftConfig::default();
    let ok = scripted_lift(&body, grasps, &cfg).unwrap();
    eprintln!("held: {:?} rtf {:.1}", ok.verdict, ok.real_time_factor());
    assert!(ok.verdict.lifted, "{:?}", ok.verdict);
    assert!(ok.verdict.lift_height > 0.2, "{:?}", ok.verdict);
    assert!(ok.verdict.peak_contact_force > 50.0, "{:?}", ok.verdict);

    // the same lift with both TCPs moved off the chair: pads close on air
    let air = [
        Isometry3::translation(0.15, 0.0, 0.0) * grasps[0],
        Isometry3::translation(0.0, 0.0, 0.12) * grasps[1],
    ];
    let bad = scripted_lift(&body, air, &cfg).unwrap();
    eprintln!("air: {:?}", bad.verdict);
    assert!(!bad.verdict.lifted, "{:?}", bad.verdict);
    assert!(bad.verdict.lift_height < 0.01, "{:?}", bad.verdict);
}

#[test]
fn friction_threshold_of_the_lift_follows_coulomb() {
    // 4 pads x mu x 125 N against m g = 58.9 N: mu 0.1 gives 50 N (drops), 0.3 gives 150 N (holds)
    let chair = Chair::generate(ChairKind::Dining, 3);
    let body = ChairBody::from_chair(&chair, ChairMass::default()).unwrap();
    let grasps = backrest_and_leg_grasps(&chair).unwrap();
    let low = scripted_lift(&body, grasps, &LiftConfig { mu: 0.1, ..Default::default() }).unwrap();
    assert!(!low.verdict.lifted, "{:?}", low.verdict);
    let high = scripted_lift(&body, grasps, &LiftConfig { mu: 0.3, ..Default::default() }).unwrap();
    assert!(high.verdict.lifted, "{:?}", high.verdict);
}

#[test]
fn dining_chair_lifts_with_the_ur10_arms_and_not_with_pads_on_air() {
    use sim::physics::arm_lift::arm_lift;
    let cfg = LiftConfig::default();
    let chair = Chair::generate(ChairKind::Dining, 3);
    let body = ChairBody::from_chair(&chair, ChairMass::default()).unwrap();
    // the highest grasp on the back post that arm b reaches at both ends of the lift
    let bases = [sim::physics::ur10::base_pose('a').unwrap(), sim::physics::ur10::base_pose('b').unwrap()];
    let reachable = |g: &[Isometry3<f64>; 2]| {
        (0..2).all(|i| {
            [0.0, cfg.lift_height].iter().all(|dz| {
                let X = Isometry3::translation(0.0, 0.0, *dz) * g[i];
                sim::physics::arm_lift::ik_nearest(&bases[i], &X, cfg.gripper.hand.tcp_offset, &[0.0, -1.57, 1.57, -1.57, -1.57, 0.0]).is_some()
            })
        })
    };
    let grasps = (0..12)
        .map(|i| sim::physics::lift::back_post_and_leg_grasps(&chair, 0.03 + 0.03 * i as f64).unwrap())
        .find(|g| reachable(g))
        .expect("no reachable grasp on the back post");
    eprintln!("back post grasp at z = {:.3}", grasps[1].translation.z);
    let ok = arm_lift(&body, grasps, &cfg).unwrap();
    eprintln!("arms held: {:?} rtf {:.1}", ok.verdict, ok.real_time_factor());
    assert!(ok.verdict.lifted, "{:?}", ok.verdict);
    let air = [
        Isometry3::translation(0.15, 0.0, 0.0) * grasps[0],
        Isometry3::translation(0.0, -0.1, 0.0) * grasps[1],
    ];
    let bad = arm_lift(&body, air, &cfg).unwrap();
    eprintln!("arms air: {:?}", bad.verdict);
    assert!(!bad.verdict.lifted, "{:?}", bad.verdict);
}
