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
