//! Loading and sampling the real chair meshes in ../shared/chairs (skipped with a
//! message when the folder is absent).

use geometry::mesh::LoadOptions;
use geometry::sampling::{sample_surface_with, SampleOptions};
use geometry::TriMesh;
use nalgebra::Vector3;
use std::path::PathBuf;

fn chairs_dir() -> Option<PathBuf> {
    let d = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../shared/chairs");
    if d.is_dir() {
        Some(d)
    } else {
        eprintln!("SKIP: {} not found; real-chair tests skipped", d.display());
        None
    }
}

const REAL: [&str; 6] = [
    "ikea_agne_0010.obj",
    "ikea_ivar_0668.obj",
    "aws_ChairA_01.obj",
    "ikea_bernhard_0146.obj",
    "paper_dining_chair.ply",
    "paper_dining_chair.stl",
];

#[test]
fn real_chairs_load_and_clean() {
    let Some(dir) = chairs_dir() else { return };
    for f in REAL {
        let (m, r) = TriMesh::load_with(dir.join(f), &LoadOptions::default()).unwrap_or_else(|e| panic!("{e}"));
        let (lo, hi) = m.aabb();
        eprintln!("{f}: {} v {} t, size {:.3?}, {r:?}", m.vertices.len(), m.triangles.len(), hi - lo);
        assert!(m.triangles.len() > 10);
        assert!((hi - lo).max() > 0.3 && (hi - lo).max() < 1.2);
    }
}

/// Independent check by ray parity (the real chairs are closed surfaces, though
/// parts may overlap): just outside a sampled point along its normal, most rays
/// cross the surface an even number of times; just inside, an odd number.
#[test]
fn real_chairs_normals_agree_with_ray_parity() {
    let Some(dir) = chairs_dir() else { return };
    for f in REAL {
        // Winding scrambled on purpose: orientation must come from geometry.
        let m = scramble_winding(TriMesh::load(dir.join(f)).unwrap(), 11);
        let bvh = m.to_parry();
        let s = sample_surface_with(&m, &SampleOptions::new(600, 3));
        let ns = s.cloud.normals.as_ref().unwrap();
        let dirs = [Vector3::new(0.31, 0.52, 0.79), Vector3::new(-0.77, 0.21, -0.6), Vector3::new(0.12, -0.93, 0.35)]
            .map(|d| d.normalize());
        let inside = |q: nalgebra::Point3<f64>| {
            let odd = dirs.iter().filter(|d| crossings(&bvh, q, **d) % 2 == 1).count();
            odd >= 2
        };
        let delta = 2e-4;
        let good = s
            .cloud
            .points
            .iter()
            .zip(ns)
            .filter(|(p, n)| !inside(**p + **n * delta) && inside(**p - **n * delta))
            .count();
        let total = s.cloud.points.len();
        eprintln!("{f}: {good}/{total} normals agree with ray parity (winding scrambled); buried dropped {}; winding agreed {}", s.buried_dropped, s.agree_with_winding);
        // Half the faces were flipped, so about half the points disagree with the winding.
        assert!(s.agree_with_winding > total / 4 && s.agree_with_winding < total * 3 / 4);
        assert!(good as f64 >= 0.95 * total as f64, "{f}: {good}/{total}");
    }
}

/// Number of surface crossings of the ray from q along d.
fn crossings(bvh: &parry3d_f64::shape::TriMesh, q: nalgebra::Point3<f64>, d: Vector3<f64>) -> usize {
    use parry3d_f64::query::{Ray, RayCast};
    let mut o = q;
    let mut k = 0;
    while let Some(t) = bvh.cast_local_ray(&Ray::new(o, d), 100.0, false) {
        k += 1;
        o += d * (t + 1e-7);
        if k > 1000 {
            break;
        }
    }
    k
}

/// Sampled points on the legs' side faces (a slab just above the floor, one leg
/// per quadrant) have normals pointing away from their leg's axis.
#[test]
fn real_chairs_leg_normals_point_away_from_leg_axis() {
    let Some(dir) = chairs_dir() else { return };
    for f in ["ikea_ivar_0668.obj", "aws_ChairA_01.obj", "ikea_agne_0010.obj", "paper_dining_chair.ply"] {
        // Winding scrambled on purpose: orientation must come from geometry.
        let m = scramble_winding(TriMesh::load(dir.join(f)).unwrap(), 12);
        let s = sample_surface_with(&m, &SampleOptions::new(8000, 2));
        let ns = s.cloud.normals.as_ref().unwrap();
        let slab = |z: f64| z > 0.01 && z < 0.05;
        // Group the slab's points into legs: greedy clustering in x-y (legs are
        // far more than 6 cm apart and a few centimetres thick).
        let mut seeds: Vec<Vector3<f64>> = Vec::new();
        let leg_of = |seeds: &Vec<Vector3<f64>>, p: &nalgebra::Point3<f64>| {
            seeds.iter().position(|c| ((p.x - c.x).powi(2) + (p.y - c.y).powi(2)).sqrt() < 0.06)
        };
        for p in s.cloud.points.iter().filter(|p| slab(p.z)) {
            if leg_of(&seeds, p).is_none() {
                seeds.push(p.coords);
            }
        }
        let mut sum = vec![Vector3::zeros(); seeds.len()];
        let mut cnt = vec![0usize; seeds.len()];
        for p in s.cloud.points.iter().filter(|p| slab(p.z)) {
            let q = leg_of(&seeds, p).unwrap();
            sum[q] += p.coords;
            cnt[q] += 1;
        }
        let (mut good, mut total) = (0, 0);
        for (p, n) in s.cloud.points.iter().zip(ns) {
            if !slab(p.z) || n.z.abs() > 0.5 {
                continue;
            }
            let q = leg_of(&seeds, p).unwrap();
            let axis = sum[q] / cnt[q] as f64;
            let mut r = p.coords - axis;
            r.z = 0.0;
            total += 1;
            if n.dot(&r) > 0.0 {
                good += 1;
            }
        }
        eprintln!("{f}: {good}/{total} leg side normals point away from the leg axis (points per leg {cnt:?})");
        assert_eq!(cnt.len(), 4, "{f}: legs found {cnt:?}");
        assert!(total >= 30, "{f}: too few leg points ({total})");
        assert!(good as f64 >= 0.97 * total as f64, "{f}: {good}/{total}");
    }
}

/// Flips about half of the triangles (seeded), as broken exporters do.
fn scramble_winding(mut m: TriMesh, seed: u64) -> TriMesh {
    let mut x = seed.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
    for t in &mut m.triangles {
        x = x.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
        if (x >> 33) & 1 == 1 {
            t.swap(1, 2);
        }
    }
    m
}
