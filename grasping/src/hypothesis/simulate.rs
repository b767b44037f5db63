//! Grasp simulation (DESIGN.md §3 step 4): close each finger on its own until
//! it touches the chair, by casting the pad's and the finger link's boxes along
//! the closing direction (parry shape casts against the mesh BVH).
//!
//! One contact per finger: the pad's first point of contact and the mesh's
//! normal there, oriented to face the pad (outward). A finger whose link would
//! touch before its pad, or whose pad reaches the centre plane without touching,
//! fails the grasp.

use nalgebra::{Isometry3, Point3, Vector3};
use parry3d_f64::query::{self, ShapeCastOptions};

use super::collision::ChairCollider;
use crate::analysis::Contact;
use crate::gripper::{GripperParams, GripperPart};

/// Why a grasp simulation failed.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum SimulationFailure {
    /// The finger on side `sign` closed completely without touching.
    NoContact(i8),
    /// A non-pad part of the finger on side `sign` would touch first.
    FingerLinkContact(i8),
}

/// Close both fingers from the open pose; returns the contacts ([+y, -y]) and
/// the pads' closed inner-face positions.
pub fn close_fingers(
    collider: &ChairCollider,
    gripper: &GripperParams,
    X_WG: &Isometry3<f64>,
) -> Result<([Contact; 2], [f64; 2]), SimulationFailure> {
    let open = gripper.max_opening / 2.0;
    let boxes = gripper.open_boxes();
    let id = Isometry3::identity();
    let zero = Vector3::zeros();
    let y_W = X_WG.rotation * Vector3::y();
    let mut contacts = [Contact { p: Point3::origin(), n: Vector3::zeros() }; 2];
    let mut closed = [open; 2];
    for (slot, sign) in [(0usize, 1i8), (1usize, -1i8)] {
        let vel = -(sign as f64) * y_W; // unit speed: time of impact = travel in metres
        let opts = ShapeCastOptions { max_time_of_impact: open, stop_at_penetration: true, ..Default::default() };
        let cast = |part: GripperPart| {
            let (_, X_GB, cuboid) = boxes.iter().find(|(p, _, _)| *p == part).expect("gripper has both fingers");
            query::cast_shapes(&(X_WG * X_GB), &vel, cuboid, &id, &zero, &collider.mesh, opts).ok().flatten()
        };
        let Some(pad) = cast(GripperPart::Pad(sign)) else {
            return Err(SimulationFailure::NoContact(sign));
        };
        if let Some(link) = cast(GripperPart::Finger(sign)) {
            if link.time_of_impact <= pad.time_of_impact {
                return Err(SimulationFailure::FingerLinkContact(sign));
            }
        }
        let mut n = pad.normal2.into_inner();
        // orient the normal toward the pad that came from outside
        if n.dot(&vel) > 0.0 {
            n = -n;
        }
        contacts[slot] = Contact { p: pad.witness2, n };
        closed[slot] = open - pad.time_of_impact;
    }
    Ok((contacts, closed))
}

#[cfg(test)]
pub(crate) mod tests {
    use super::*;
    use crate::hypothesis::antipodal::tests::box_cloud;
    use crate::hypothesis::{evaluate_sample, AntipodalParams, OrientedCloud, SampleOutcome};
    use nalgebra::{Matrix3, Rotation3, Translation3, UnitQuaternion};

    /// Closed box surface (12 triangles, outward winding) as a test fixture.
    pub fn box_mesh(lo: Point3<f64>, hi: Point3<f64>) -> geometry::TriMesh {
        let v = |i: u32| Point3::new(if i & 1 != 0 { hi.x } else { lo.x }, if i & 2 != 0 { hi.y } else { lo.y }, if i & 4 != 0 { hi.z } else { lo.z });
        let quads = [[0, 2, 3, 1], [4, 5, 7, 6], [0, 1, 5, 4], [2, 6, 7, 3], [0, 4, 6, 2], [1, 3, 7, 5]];
        let mut triangles = Vec::new();
        for q in quads {
            triangles.push([q[0], q[1], q[2]]);
            triangles.push([q[0], q[2], q[3]]);
        }
        geometry::TriMesh { vertices: (0..8).map(v).collect(), triangles }
    }

    fn pose(p: [f64; 3], x: Vector3<f64>, y: Vector3<f64>, z: Vector3<f64>) -> Isometry3<f64> {
        let r = Rotation3::from_matrix_unchecked(Matrix3::from_columns(&[x, y, z]));
        Isometry3::from_parts(Translation3::new(p[0], p[1], p[2]), UnitQuaternion::from_rotation_matrix(&r))
    }

    #[test]
    fn pinch_on_a_plate_edge_closes_on_top_and_bottom() {
        let plate = box_mesh(Point3::new(-0.2, -0.2, 0.45), Point3::new(0.2, 0.2, 0.48));
        let col = ChairCollider::new(&plate).unwrap();
        let g = GripperParams::robotiq_2f140();
        // TCP 1.5 cm inside the +x edge, mid-thickness, approaching along -x, closing along z
        let X = pose([0.185, 0.0, 0.465], Vector3::new(0.0, -1.0, 0.0), Vector3::z(), -Vector3::x());
        assert!(!col.gripper_collides(&X, &g, g.d() / 2.0, g.d() / 2.0));
        let (c, closed) = close_fingers(&col, &g, &X).expect("both pads touch");
        assert!((c[0].p.z - 0.48).abs() < 1e-6 && (c[1].p.z - 0.45).abs() < 1e-6, "{c:?}");
        assert!((c[0].n - Vector3::z()).norm() < 1e-6 && (c[1].n + Vector3::z()).norm() < 1e-6);
        assert!((closed[0] - 0.015).abs() < 1e-6 && (closed[1] - 0.015).abs() < 1e-6, "{closed:?}");
        // pushed 5 cm deeper, the palm hits the edge face
        let deep = pose([0.2 - 0.08, 0.0, 0.465], Vector3::new(0.0, -1.0, 0.0), Vector3::z(), -Vector3::x());
        assert!(col.gripper_collides(&deep, &g, g.d() / 2.0, g.d() / 2.0));
        // turned so the closing direction lies in the plate: pads cut the plate
        let flat = pose([0.185, 0.0, 0.465], Vector3::z(), Vector3::y(), -Vector3::x());
        assert!(col.gripper_collides(&flat, &g, g.d() / 2.0, g.d() / 2.0));
    }

    #[test]
    fn a_block_thicker_than_the_slot_blocks_the_finger_links() {
        // the object fills the whole slot between the fingers: the open gripper collides
        let block = box_mesh(Point3::new(-0.5, -0.5, 0.0), Point3::new(0.5, 0.5, 0.3));
        let col = ChairCollider::new(&block).unwrap();
        let g = GripperParams::robotiq_2f140();
        let X = pose([0.49, 0.0, 0.15], Vector3::new(0.0, -1.0, 0.0), Vector3::z(), -Vector3::x());
        assert!(col.gripper_collides(&X, &g, g.d() / 2.0, g.d() / 2.0));
        // no object between the pads: no contact
        let far = pose([1.0, 0.0, 0.15], Vector3::new(0.0, -1.0, 0.0), Vector3::z(), -Vector3::x());
        assert_eq!(close_fingers(&col, &g, &far).unwrap_err(), SimulationFailure::NoContact(1));
    }

    #[test]
    fn full_pipeline_on_a_plate_sample() {
        let plate = box_mesh(Point3::new(-0.2, -0.2, 0.45), Point3::new(0.2, 0.2, 0.48));
        let col = ChairCollider::new(&plate).unwrap();
        let (mut pts, mut nrm) = box_cloud(Point3::new(-0.2, -0.2, 0.45), Point3::new(0.2, 0.2, 0.48), 0.01);
        pts.insert(0, Point3::new(0.185, 0.0, 0.48));
        nrm.insert(0, Vector3::z());
        let cloud = OrientedCloud::new(pts, nrm).unwrap();
        let g = GripperParams::robotiq_2f140();
        match evaluate_sample(&cloud, 0, &AntipodalParams::default(), &g, &col) {
            SampleOutcome::Accepted(h) => {
                assert!(h.contacts[0].n.z > 0.99 && h.contacts[1].n.z < -0.99);
            }
            o => panic!("expected acceptance, got {o:?}"),
        }
    }
}
