//! Pictures of an episode: the lifted chair in the arms at the end of the hold,
//! drawn from the ground truth of the cell (chair pose, measured joint angles).
#![allow(non_snake_case)]

use std::path::Path;

use control::cell::{ArmId, X_WB};
use control::kinematics::UR10;
use geometry::chair::cylinder_between;
use geometry::render::{render_png, Layer, RenderOptions};
use geometry::TriMesh;
use nalgebra::{Isometry3, Point3, Vector3};

use super::execute::Execution;
use crate::physics::chair_body::ChairBody;

/// The arm as cylinders through its DH frame origins (base, shoulder, elbow,
/// wrists, flange) plus the gripper's axis to the TCP.
fn arm_mesh(arm: ArmId, q: &[f64; 6], X_WT: &Isometry3<f64>) -> TriMesh {
    let X = X_WB(arm);
    let mut pts = vec![X * Point3::origin()];
    for f in UR10.fk_frames(q) {
        pts.push(X * Point3::new(f[(0, 3)], f[(1, 3)], f[(2, 3)]));
    }
    let mut mesh = TriMesh { vertices: vec![], triangles: vec![] };
    let mut add = |m: TriMesh| {
        let o = mesh.vertices.len() as u32;
        mesh.vertices.extend(m.vertices);
        mesh.triangles.extend(m.triangles.into_iter().map(|t| [t[0] + o, t[1] + o, t[2] + o]));
    };
    for w in pts.windows(2) {
        if (w[1] - w[0]).norm() > 1e-3 {
            add(cylinder_between(w[0], w[1], 0.045, 14));
        }
    }
    let flange = *pts.last().expect("frames");
    add(cylinder_between(flange, X_WT * Point3::origin(), 0.03, 10));
    // the two pads' closing line
    let y = X_WT.rotation * Vector3::y();
    let c = X_WT * Point3::origin();
    add(cylinder_between(c - y * 0.07, c + y * 0.07, 0.015, 8));
    mesh
}

/// `chair` (its mesh as it stood at the start) moved to where the cell left it,
/// with both arms at their final joint angles.
pub fn write_lift_png(chair_mesh: &TriMesh, body: &ChairBody, exec: &Execution, path: &Path) -> Result<(), String> {
    let X_move = exec.X_WC_end * body.X_WI.inverse();
    let moved = TriMesh { vertices: chair_mesh.vertices.iter().map(|p| X_move * p).collect(), triangles: chair_mesh.triangles.clone() };
    let arms = [arm_mesh(ArmId::A, &exec.q_end[0], &exec.X_WT_end[0]), arm_mesh(ArmId::B, &exec.q_end[1], &exec.X_WT_end[1])];
    let layers = [
        Layer { mesh: &moved, colour: [205, 190, 170] },
        Layer { mesh: &arms[0], colour: [70, 110, 200] },
        Layer { mesh: &arms[1], colour: [200, 110, 70] },
    ];
    let opts = RenderOptions { width: 560, height: 480, azimuth_deg: -80.0, elevation_deg: 20.0, ..Default::default() };
    render_png(&layers, path, &opts).map_err(|e| e.to_string())
}
