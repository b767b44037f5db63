//! A "gantry" mount for a gripper: three prismatic joints along W's x, y, z under
//! a fixed palm orientation. Used to drive a gripper base by strong position
//! motors — the lift's kinematic stand-in for an arm (see `lift.rs`). The gantry's
//! joints are the displacement of the TCP from its initial pose `X_WG`.
#![allow(non_snake_case)]

use super::bullet::{Inertial, JointKind, LinkSpec, MultiBodySpec};
use super::gripper::{GripperLinks, GripperModel};
use nalgebra::{Isometry3, Unit, Vector3};

/// A gantry-mounted gripper with its initial TCP pose `X_WG`.
pub fn gantry_gripper(model: &GripperModel, X_WG: Isometry3<f64>) -> (MultiBodySpec, GripperLinks) {
    let mut links = Vec::new();
    for (i, (name, axis)) in [("gantry_x", Vector3::x()), ("gantry_y", Vector3::y()), ("gantry_z", Vector3::z())]
        .into_iter()
        .enumerate()
    {
        links.push(LinkSpec {
            name: name.into(),
            parent: if i == 0 { None } else { Some(i - 1) },
            X_PL: Isometry3::identity(),
            joint: JointKind::Prismatic { axis: Unit::new_normalize(axis) },
            inertial: Inertial::small(1.0),
            collision: vec![],
        });
    }
    let (grip, idx) = model.links(Some(2), X_WG, 3);
    links.extend(grip);
    (
        MultiBodySpec {
            X_WB: Isometry3::identity(),
            fixed_base: true,
            base_inertial: Inertial::small(1.0),
            base_collision: vec![],
            links,
        },
        idx,
    )
}
