//! Surface sampling: area uniformity, determinism, and outward normals against
//! ground truth on procedural chairs whose winding was scrambled.

use geometry::chair::{Chair, ChairKind};
use geometry::sampling::{sample_surface, sample_surface_with, SampleOptions};
use geometry::TriMesh;
use nalgebra::{Point3, Vector3};

fn box_mesh(hx: f64, hy: f64, hz: f64) -> TriMesh {
    let c = Chair {
        kind: ChairKind::Dining,
        seed: 0,
        seat_height: 0.0,
        parts: vec![geometry::chair::Part {
            name: "box".into(),
            shape: geometry::chair::PartShape::Cuboid { half_extents: Vector3::new(hx, hy, hz) },
            X_WP: nalgebra::Isometry3::identity(),
        }],
    };
    c.mesh()
}

fn scramble_winding(mut m: TriMesh) -> TriMesh {
    for (i, t) in m.triangles.iter_mut().enumerate() {
        if (i * 7 + i / 3) % 2 == 0 {
            t.swap(0, 1);
        }
    }
    m
}

#[test]
fn area_uniform_on_a_box() {
    // Faces of a 0.1 x 0.2 x 0.3 box: areas 0.06 (±x), 0.03 (±y), 0.02 (±z) of
    // a total 0.22; count points by the face their normal names.
    let m = box_mesh(0.05, 0.1, 0.15);
    let cloud = sample_surface(&m, 22000, 4);
    assert_eq!(cloud.points.len(), 22000);
    let ns = cloud.normals.as_ref().unwrap();
    let mut counts = [0usize; 6];
    for n in ns {
        let k = (0..3).max_by(|&a, &b| n[a].abs().total_cmp(&n[b].abs())).unwrap();
        counts[2 * k + (n[k] < 0.0) as usize] += 1;
    }
    let expected = [0.06f64, 0.06, 0.03, 0.03, 0.02, 0.02].map(|a| a / 0.22 * 22000.0);
    for k in 0..6 {
        let sd = (expected[k] * (1.0 - expected[k] / 22000.0)).sqrt();
        assert!((counts[k] as f64 - expected[k]).abs() < 5.0 * sd, "face {k}: {} vs {}", counts[k], expected[k]);
    }
    // On the box's surface, and normals exactly outward.
    for (p, n) in cloud.points.iter().zip(ns) {
        let k = (0..3).max_by(|&a, &b| n[a].abs().total_cmp(&n[b].abs())).unwrap();
        let h = [0.05, 0.1, 0.15][k];
        assert!((p[k].abs() - h).abs() < 1e-12 && p[k] * n[k] > 0.0);
        assert!((n.norm() - 1.0).abs() < 1e-12);
    }
    // Uniform within a face: the mean of the +x face's points is its centre.
    let on_px: Vec<_> = cloud.points.iter().zip(ns).filter(|(_, n)| n.x > 0.9).map(|(p, _)| p.coords).collect();
    let mean = on_px.iter().sum::<Vector3<f64>>() / on_px.len() as f64;
    assert!(mean.y.abs() < 0.005 && mean.z.abs() < 0.005, "{mean:?}");
}

#[test]
fn seeded_and_exact_count() {
    let m = Chair::generate(ChairKind::Stool, 1).mesh();
    let a = sample_surface(&m, 500, 9);
    let b = sample_surface(&m, 500, 9);
    let c = sample_surface(&m, 500, 10);
    assert_eq!(a, b);
    assert_ne!(a.points, c.points);
    assert_eq!(a.points.len(), 500);
    assert!(sample_surface(&TriMesh::default(), 10, 0).points.is_empty());
}

#[test]
fn inverted_box_still_gets_outward_normals() {
    let mut m = box_mesh(0.2, 0.2, 0.2);
    for t in &mut m.triangles {
        t.swap(1, 2);
    }
    let s = sample_surface_with(&m, &SampleOptions::new(400, 1));
    assert_eq!(s.agree_with_winding, 0);
    for (p, n) in s.cloud.points.iter().zip(s.cloud.normals.as_ref().unwrap()) {
        assert!(p.coords.dot(n) > 0.0);
    }
}

/// Ground truth: the generator's winding is outward (closed parts with positive
/// volume, see tests/chairs.rs). Scramble it, sample, and count normals that
/// disagree with the true outward normal of their triangle.
#[test]
fn procedural_chairs_normals_match_ground_truth() {
    let mut worst: f64 = 0.0;
    for kind in ChairKind::ALL {
        for seed in 0..2 {
            let truth = Chair::generate(kind, seed).mesh();
            let m = scramble_winding(truth.clone());
            let s = sample_surface_with(&m, &SampleOptions::new(2000, seed));
            let ns = s.cloud.normals.as_ref().unwrap();
            let wrong = s
                .triangles
                .iter()
                .zip(ns)
                .filter(|(&t, n)| truth.face_cross(t).dot(n) <= 0.0)
                .count();
            let frac = wrong as f64 / ns.len() as f64;
            worst = worst.max(frac);
            eprintln!(
                "{kind}:{seed}: {wrong}/{} normals disagree with ground truth ({:.3} %); {} buried points replaced",
                ns.len(),
                100.0 * frac,
                s.buried_dropped
            );
            assert!(frac < 0.005, "{kind}:{seed}: {wrong} of {} wrong", ns.len());
            // No kept point lies inside any part (the parts are convex, so this is exact).
            let chair = Chair::generate(kind, seed);
            for p in &s.cloud.points {
                for part in &chair.parts {
                    let q = part.X_WP.inverse_transform_point(p);
                    let depth = match part.shape {
                        geometry::chair::PartShape::Cuboid { half_extents: h } => (h.x - q.x.abs()).min(h.y - q.y.abs()).min(h.z - q.z.abs()),
                        // Inscribed polygon of the mesh: cos(π/n) of the radius.
                        geometry::chair::PartShape::Cylinder { radius, half_height } => {
                            let n = geometry::chair::CYLINDER_SEGMENTS as f64;
                            (radius * (std::f64::consts::PI / n).cos() - q.coords.xy().norm()).min(half_height - q.z.abs())
                        }
                    };
                    assert!(depth < 1e-4, "{kind}:{seed}: point {p:?} is {depth} m inside {}", part.name);
                }
            }
        }
    }
    eprintln!("worst disagreement fraction: {worst:.4}");
}

/// Points inside another part (a leg's top inside the seat) are not sampled.
#[test]
fn buried_points_are_dropped() {
    // Two overlapping boxes: the lower one's top face is half inside the upper.
    let mut m = box_mesh(0.1, 0.1, 0.1);
    let mut upper = box_mesh(0.1, 0.1, 0.1);
    upper.translate(&Vector3::new(0.1, 0.0, 0.15));
    m.append(&upper);
    let s = sample_surface_with(&m, &SampleOptions::new(3000, 2));
    assert!(s.buried_dropped > 0);
    let inside = |p: &Point3<f64>| {
        let q = p - Vector3::new(0.1, 0.0, 0.15);
        q.x.abs() < 0.099 && q.y.abs() < 0.099 && q.z.abs() < 0.099
    };
    let inside_lower = |p: &Point3<f64>| p.x.abs() < 0.099 && p.y.abs() < 0.099 && p.z.abs() < 0.099;
    assert!(s.cloud.points.iter().all(|p| !inside(p) && !inside_lower(p)));
}
