//! The perception pipeline on scenes rendered by the simulator's Kinect model:
//! procedural chairs of several kinds and the real chairs in ../shared/chairs.
//!
//! For each scene: at least 99 % of the segmented points lie within 1 cm of the
//! true chair surface (parry distance to the mesh), no floor point remains (none
//! is nearer the floor than the chair), and the object covers what the cameras
//! saw of the chair: at least 97 % of the chair points in the raw clouds (more
//! than 5 cm above the floor) have an object point within 3 cm, and, for the
//! procedural chairs, every part the cameras saw has object points on it.

#![allow(non_snake_case)]

use std::path::PathBuf;

use geometry::{Chair, ChairKind, TriMesh};
use nalgebra::Point3;
use parry3d_f64::query::PointQuery;
use perception::segmentation::{segment, SegmentParams, View};
use sim::camera::{render_scene, KinectModel};
use sim::scene::{default_camera_poses, Scene};

struct Outcome {
    on_surface: f64,
    floor_points: usize,
    coverage: f64,
    object: usize,
}

fn views_of(mesh: &TriMesh, seed: u64) -> Vec<View> {
    let scene = Scene::new(mesh).unwrap();
    let model = KinectModel::default();
    render_scene(&scene, &model, &default_camera_poses(), seed)
        .into_iter()
        .map(|c| View {
            name: c.info.name.clone(),
            X_WC: c.info.X_WC().unwrap(),
            intrinsics: c.info.intrinsics,
            cloud: c.cloud,
        })
        .collect()
}

/// Nearest-point distances by brute force over a modest cloud, made fast enough
/// by a coarse hash grid.
struct Near {
    cell: f64,
    map: std::collections::HashMap<[i64; 3], Vec<Point3<f64>>>,
}

impl Near {
    fn new(points: &[Point3<f64>], cell: f64) -> Near {
        let mut map: std::collections::HashMap<[i64; 3], Vec<Point3<f64>>> = Default::default();
        for p in points {
            map.entry(Self::key(p, cell)).or_default().push(*p);
        }
        Near { cell, map }
    }
    fn key(p: &Point3<f64>, cell: f64) -> [i64; 3] {
        [(p.x / cell).floor() as i64, (p.y / cell).floor() as i64, (p.z / cell).floor() as i64]
    }
    /// Whether some point lies within `r` (<= cell) of `p`.
    fn any_within(&self, p: &Point3<f64>, r: f64) -> bool {
        let k = Self::key(p, self.cell);
        for dx in -1..=1 {
            for dy in -1..=1 {
                for dz in -1..=1 {
                    if let Some(v) = self.map.get(&[k[0] + dx, k[1] + dy, k[2] + dz]) {
                        if v.iter().any(|q| (q - p).norm() <= r) {
                            return true;
                        }
                    }
                }
            }
        }
        false
    }
}

fn evaluate(mesh: &TriMesh, parts: Option<&Chair>, seed: u64, label: &str) -> Outcome {
    let views = views_of(mesh, seed);
    let seg = segment(&views, &SegmentParams::default()).unwrap_or_else(|e| panic!("{label}: {e}"));
    let chair = mesh.to_parry();
    let obj = &seg.object.points;
    assert!(obj.len() >= 250, "{label}: {} object points", obj.len());
    let dist: Vec<f64> = obj.iter().map(|p| chair.distance_to_local_point(p, false)).collect();
    let on_surface = dist.iter().filter(|&&d| d <= 0.01).count() as f64 / obj.len() as f64;
    let floor_points = obj.iter().zip(&dist).filter(|(p, d)| p.z.abs() < **d).count();

    // Coverage: the raw chair points the cameras saw, well above the floor.
    let near_obj = Near::new(obj, 0.05);
    let raw: Vec<Point3<f64>> = views
        .iter()
        .flat_map(|v| v.cloud.points.iter().step_by(3))
        .filter(|p| p.z > 0.05 && chair.distance_to_local_point(p, false) < 0.01)
        .copied()
        .collect();
    let covered = raw.iter().filter(|p| near_obj.any_within(p, 0.03)).count();
    let coverage = covered as f64 / raw.len().max(1) as f64;

    if let Some(chair_parts) = parts {
        for part in &chair_parts.parts {
            let pm = part.mesh().to_parry();
            let seen = raw.iter().filter(|p| pm.distance_to_local_point(p, false) < 0.005).count();
            if seen >= 30 {
                let hit = obj.iter().filter(|p| pm.distance_to_local_point(p, false) < 0.015).count();
                assert!(hit > 0, "{label}: part {} seen by {seen} raw points has no object point", part.name);
            }
        }
    }
    eprintln!(
        "{label}: object {} points, {:.2} % within 1 cm, {floor_points} floor points, coverage {:.1} % (ms total {:.1})",
        obj.len(),
        100.0 * on_surface,
        100.0 * coverage,
        seg.ms.total
    );
    Outcome { on_surface, floor_points, coverage, object: obj.len() }
}

fn check(o: &Outcome, label: &str) {
    assert!(o.on_surface >= 0.99, "{label}: only {:.2} % of {} points within 1 cm", 100.0 * o.on_surface, o.object);
    assert_eq!(o.floor_points, 0, "{label}: floor points remain");
    assert!(o.coverage >= 0.97, "{label}: object covers only {:.1} % of the seen chair", 100.0 * o.coverage);
}

#[test]
fn procedural_chairs_of_every_kind_segment_cleanly() {
    for (i, kind) in ChairKind::ALL.iter().enumerate() {
        let chair = Chair::generate(*kind, 3 + i as u64);
        let label = format!("{}:{}", kind.name(), 3 + i);
        let o = evaluate(&chair.mesh(), Some(&chair), 100 + i as u64, &label);
        check(&o, &label);
    }
}

#[test]
fn real_chairs_segment_cleanly() {
    let dir = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../shared/chairs");
    if !dir.is_dir() {
        eprintln!("skipping: {} is absent", dir.display());
        return;
    }
    for name in ["ikea_ivar_0668.obj", "ikea_agne_0010.obj", "ikea_bernhard_0146.obj", "aws_ChairA_01.obj"] {
        let mesh = TriMesh::load(dir.join(name)).unwrap_or_else(|e| panic!("{name}: {e}"));
        let o = evaluate(&mesh, None, 7, name);
        check(&o, name);
    }
}

/// desk:1009 rendered as the lift benchmark renders it (`--seed 1`): its gas
/// column is hidden under the seat from both cameras, so the star base (legs and
/// casters, below 0.26 m) is a cluster of its own below the seat-and-back.
/// The stacked-cluster rule keeps it: the base the cameras saw is covered by the
/// object; the paper's rule (largest cluster only) drops all of it, which is what
/// made the benchmark's desk chairs refused at detect.
#[test]
fn a_desk_chair_split_at_its_hidden_column_keeps_its_star_base() {
    const BASE_TOP: f64 = 0.26;
    let chair = Chair::generate(ChairKind::Desk, 1009);
    let mesh = chair.mesh();
    let views = views_of(&mesh, sim::node::frame_seed(1, 0));
    let surface = mesh.to_parry();
    let base_seen: Vec<Point3<f64>> = views
        .iter()
        .flat_map(|v| v.cloud.points.iter().step_by(3))
        .filter(|p| p.z > 0.05 && p.z < BASE_TOP && surface.distance_to_local_point(p, false) < 0.01)
        .copied()
        .collect();
    assert!(base_seen.len() >= 300, "the cameras see the star base: {} raw points", base_seen.len());

    let paper = segment(&views, &SegmentParams { stacked_min_points: 0, ..Default::default() }).unwrap();
    let low = paper.object.points.iter().filter(|p| p.z < BASE_TOP).count();
    assert_eq!(low, 0, "desk:1009 no longer splits at its column (largest cluster has {low} base points): the test needs a chair that does");

    let seg = segment(&views, &SegmentParams::default()).unwrap();
    assert!(seg.stacked >= 1, "stacked clusters kept: {}", seg.stacked);
    let obj = &seg.object.points;
    let base_kept = obj.iter().filter(|p| p.z < BASE_TOP).count();
    let near_obj = Near::new(obj, 0.05);
    let covered = base_seen.iter().filter(|p| near_obj.any_within(p, 0.03)).count() as f64 / base_seen.len() as f64;
    eprintln!("desk:1009: object {} points, {base_kept} below {BASE_TOP} m, {} stacked, base coverage {:.1} %", obj.len(), seg.stacked, 100.0 * covered);
    assert!(base_kept >= 200, "star base kept: only {base_kept} object points below {BASE_TOP} m");
    assert!(covered >= 0.97, "the object covers only {:.1} % of the star base the cameras saw", 100.0 * covered);
    // and the whole chair still segments cleanly: on the surface, no floor, every seen part
    let o = evaluate(&mesh, Some(&chair), sim::node::frame_seed(1, 0), "desk:1009");
    check(&o, "desk:1009");
}
