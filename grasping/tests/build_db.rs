//! build-db on every procedural kind and on the real chairs: force-closure dual
//! grasps, none below 0.2 m, none in collision, distinct after NMS, and a
//! database round trip. Sample counts are small so the suite stays fast.

use std::path::{Path, PathBuf};

use grasping::analysis::{force_closure_lp, grasp_wrenches, wrench_hull_metrics, Contact};
use grasping::build::{build_template, shell_centroid, BuildOptions, Progress, CHAIR_DENSITY};
use grasping::database::Template;
use grasping::hypothesis::collision::grippers_collide;
use grasping::hypothesis::ChairCollider;
use grasping::synthesis::{dual_similar, SynthesisParams};

fn opts(seed: u64) -> BuildOptions {
    BuildOptions {
        samples: 800,
        cloud_points: 4000,
        seed,
        // a small evaluation budget keeps the suite fast; the exact search is checked
        // against the exhaustive one in synthesis::search's unit tests
        synthesis: SynthesisParams { max_grasps: 3, max_evaluations: Some(60), ..Default::default() },
        ..Default::default()
    }
}

fn quiet() -> Progress<'static> {
    static S: fn(u64) = |_| {};
    static K: fn(usize) = |_| {};
    Progress { samples_done: &S, kept: &K }
}

/// Every property the database promises, checked independently of the builder.
fn check_template(t: &Template, mesh: &geometry::TriMesh) {
    assert!(!t.grasps.is_empty(), "{}: no dual grasp", t.name);
    let collider = ChairCollider::new(mesh).unwrap();
    let g = &t.gripper;
    for (k, d) in t.grasps.iter().enumerate() {
        let contacts: Vec<Contact> = d.arms.iter().flat_map(|a| a.contacts).collect();
        let w = grasp_wrenches(&contacts, &t.contact_model);
        let hull = wrench_hull_metrics(&w);
        assert!(hull.origin_inside && force_closure_lp(&w).closed, "{}: grasp {k} not in force closure", t.name);
        assert!((hull.volume - d.v1).abs() <= 1e-9 * d.v1.max(1.0), "{}: stored v1 differs", t.name);
        for a in &d.arms {
            assert!(a.X_WG.translation.z >= 0.2, "{}: grasp {k} below 0.2 m", t.name);
            assert!(!collider.gripper_collides(&a.X_WG, g, g.max_opening / 2.0, g.max_opening / 2.0), "{}: open gripper collides", t.name);
            for c in &a.contacts {
                assert!((c.n.norm() - 1.0).abs() < 1e-9);
            }
        }
        assert!(!grippers_collide(g, &d.arms[0].X_WG, d.arms[0].closed_y, &d.arms[1].X_WG, d.arms[1].closed_y), "{}: grippers collide", t.name);
        for e in &t.grasps[..k] {
            assert!(e.q >= d.q, "{}: not ranked", t.name);
            assert!(!dual_similar([&d.arms[0].X_WG, &d.arms[1].X_WG], [&e.arms[0].X_WG, &e.arms[1].X_WG], &t.synthesis.nms), "{}: duplicates after NMS", t.name);
        }
    }
    assert!(t.cloud.points.len() >= 300 && t.cloud.points.len() <= 500, "{}: template cloud has {} points", t.name, t.cloud.points.len());
}

#[test]
fn every_procedural_kind_gets_valid_distinct_dual_grasps() {
    for kind in geometry::ChairKind::ALL {
        let chair = geometry::Chair::generate(kind, 1);
        let mesh = chair.mesh();
        let com = chair.mass_properties(CHAIR_DENSITY).com;
        let name = format!("{}:1", kind.name());
        let (t, report) = build_template(&name, &name, &mesh, com, &opts(1), &quiet()).unwrap();
        let c = report.counts;
        assert_eq!(c.samples, c.accepted + c.rejected_constraints + c.rejected_collision + c.rejected_simulation);
        check_template(&t, &mesh);
    }
}

fn shared_chairs() -> Option<PathBuf> {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../shared/chairs");
    if dir.is_dir() {
        Some(dir)
    } else {
        eprintln!("SKIP: {} is absent; real-chair tests not run", dir.display());
        None
    }
}

#[test]
fn real_chairs_get_valid_distinct_dual_grasps_and_round_trip() {
    let Some(dir) = shared_chairs() else { return };
    let mut templates = Vec::new();
    let mut meshes = Vec::new();
    for file in ["ikea_ivar_0668.obj", "ikea_agne_0010.obj", "ikea_bernhard_0146.obj", "aws_ChairA_01.obj", "paper_dining_chair.ply"] {
        let mesh = geometry::TriMesh::load(dir.join(file)).unwrap();
        let com = shell_centroid(&mesh).unwrap();
        let (t, _) = build_template(file, file, &mesh, com, &opts(2), &quiet()).unwrap();
        check_template(&t, &mesh);
        templates.push(t);
        meshes.push(mesh);
    }
    let tmp = std::env::temp_dir().join(format!("grasping-real-{}.db", std::process::id()));
    grasping::database::save(&tmp, &templates).unwrap();
    let back = grasping::database::load(&tmp).unwrap();
    std::fs::remove_file(&tmp).unwrap();
    assert_eq!(back, templates);
}
