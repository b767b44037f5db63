//! Mass properties that do not trust winding (sim::physics::mass): the same
//! mass, centre of mass and inertia whatever the faces' winding, open shells
//! with sensible mass, clear errors for broken meshes, and every real chair in
//! ../shared/chairs loading into a physics body.
#![allow(non_snake_case)]

use std::path::PathBuf;

use geometry::chair::{Chair, ChairKind, PartShape};
use geometry::mesh::LoadOptions;
use geometry::TriMesh;
use nalgebra::Point3;
use rand::{Rng, SeedableRng};
use sim::episode::{ChairSource, WorldChair};
use sim::physics::chair_body::{ChairBody, ChairMass};
use sim::physics::mass::{mesh_mass, moments::Moments, ComponentKind, MassOptions, MeshMass};

/// Cleaned as `TriMesh::load` cleans a file (welded vertices, a face listed
/// twice kept once, whatever its winding).
fn cleaned(mesh: TriMesh) -> TriMesh {
    mesh.validated("test mesh", &LoadOptions::any_size()).unwrap().0
}

fn mass_of(mesh: &TriMesh) -> MeshMass {
    mesh_mass(mesh, &MassOptions::default()).unwrap()
}

fn flipped(mut mesh: TriMesh, which: impl Fn(usize) -> bool) -> TriMesh {
    for (k, t) in mesh.triangles.iter_mut().enumerate() {
        if which(k) {
            t.swap(1, 2);
        }
    }
    mesh
}

fn assert_same(a: &MeshMass, b: &MeshMass, what: &str) {
    let size = 1.0; // chairs are about a metre: absolute COM tolerance 1 % of that is 10 mm, we ask far less
    assert!((a.volume - b.volume).abs() <= 1e-9 * a.volume, "{what}: volume {} vs {}", b.volume, a.volume);
    assert!((a.com - b.com).norm() <= 1e-9 * size, "{what}: COM {} vs {}", b.com, a.com);
    assert!((a.inertia - b.inertia).norm() <= 1e-9 * a.inertia.norm(), "{what}: inertia {} vs {}", b.inertia, a.inertia);
}

#[test]
fn a_chair_has_the_same_mass_com_and_inertia_whatever_its_winding() {
    for (kind, seed) in [(ChairKind::Dining, 3), (ChairKind::Desk, 1), (ChairKind::Stool, 2), (ChairKind::Arched, 0)] {
        let chair = Chair::generate(kind, seed);
        let mesh = chair.mesh();
        let n = mesh.triangles.len();
        let clean = mass_of(&cleaned(mesh.clone()));
        // on the clean, outward-wound mesh: exactly the signed tetrahedra of its faces
        let r = clean.reference;
        let tetra = Moments::of_oriented_surface(&r, (0..n).map(|t| mesh.triangle(t)));
        let (com, inertia) = tetra.com_and_inertia(&r).unwrap();
        assert!((clean.volume - tetra.volume).abs() < 1e-12 * tetra.volume, "{kind:?}: {} vs {}", clean.volume, tetra.volume);
        assert!((clean.com - com).norm() < 1e-12);
        assert!((clean.inertia - inertia).norm() < 1e-12 * inertia.norm());
        assert_eq!(clean.count(ComponentKind::Solid), chair.parts.len(), "{kind:?}: every part a closed solid");

        // every face duplicated with the opposite winding (double-sided)
        let mut double = mesh.clone();
        double.triangles.extend(mesh.triangles.iter().map(|t| [t[0], t[2], t[1]]));
        let double = cleaned(double);
        assert_eq!(double.triangles.len(), n, "the loader's cleaning keeps one of each pair");
        assert_same(&clean, &mass_of(&double), &format!("{kind:?} double-sided"));

        // the opposite copy first (the loader keeps whichever comes first)
        let mut double_inv = flipped(mesh.clone(), |_| true);
        double_inv.triangles.extend(mesh.triangles.iter().copied());
        assert_same(&clean, &mass_of(&cleaned(double_inv)), &format!("{kind:?} double-sided, inverted first"));

        // all faces flipped
        let inverted = cleaned(flipped(mesh.clone(), |_| true));
        assert!(inverted.signed_volume() < 0.0);
        assert_same(&clean, &mass_of(&inverted), &format!("{kind:?} inverted"));

        // a random half flipped (seeded)
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(15 + seed);
        let pick: Vec<bool> = (0..n).map(|_| rng.random_bool(0.5)).collect();
        let mixed = cleaned(flipped(mesh.clone(), |k| pick[k]));
        assert_same(&clean, &mass_of(&mixed), &format!("{kind:?} half flipped"));

        // and the physics body built from each agrees with the clean one
        let body = ChairBody::from_mesh(&mesh, ChairMass::Total(6.0)).unwrap();
        let body_mixed = ChairBody::from_mesh(&mixed, ChairMass::Total(6.0)).unwrap();
        assert!((body.mass - body_mixed.mass).abs() < 1e-9);
        assert!((body.X_WI.translation.vector - body_mixed.X_WI.translation.vector).norm() < 1e-9);
        assert!((body.inertia_diag - body_mixed.inertia_diag).norm() < 1e-9 * body.inertia_diag.norm());
    }
}

/// The triangle range of each part in `Chair::mesh` (parts appended in order).
fn part_ranges(chair: &Chair) -> Vec<std::ops::Range<usize>> {
    let mut start = 0;
    chair
        .parts
        .iter()
        .map(|p| {
            let n = p.mesh().triangles.len();
            start += n;
            start - n..start
        })
        .collect()
}

#[test]
fn a_leg_without_its_bottom_face_is_filled_back_to_the_closed_solid() {
    let chair = Chair::generate(ChairKind::Dining, 3);
    let mesh = chair.mesh();
    let ranges = part_ranges(&chair);
    let leg = chair.parts.iter().position(|p| p.name.starts_with("leg") && matches!(p.shape, PartShape::Cuboid { .. })).expect("dining:3 has cuboid legs");
    // cuboid triangles 0 and 1 are its -z face (geometry::chair::shapes)
    let drop = [ranges[leg].start, ranges[leg].start + 1];
    let mut open = mesh.clone();
    open.triangles = mesh.triangles.iter().enumerate().filter(|(k, _)| !drop.contains(k)).map(|(_, t)| *t).collect();
    let open = mass_of(&cleaned(open));
    assert_eq!(open.count(ComponentKind::Filled), 1);
    assert_same(&mass_of(&mesh), &open, "leg without its bottom");
}

#[test]
fn a_seat_without_top_and_bottom_is_a_ring_shell_of_the_stated_thickness() {
    let chair = Chair::generate(ChairKind::Dining, 3);
    let mesh = chair.mesh();
    let ranges = part_ranges(&chair);
    let seat = chair.parts.iter().position(|p| p.name == "seat").unwrap();
    let PartShape::Cuboid { half_extents: h } = chair.parts[seat].shape else { panic!("dining seat is a cuboid") };
    // cuboid triangles 0..4 are its -z and +z faces: what is left are four thin sides
    let drop: Vec<usize> = (ranges[seat].start..ranges[seat].start + 4).collect();
    let mut open = mesh.clone();
    open.triangles = mesh.triangles.iter().enumerate().filter(|(k, _)| !drop.contains(k)).map(|(_, t)| *t).collect();
    let open = cleaned(open);
    let t = 0.004;
    let mp = mesh_mass(&open, &MassOptions { shell_thickness: t }).unwrap();
    assert_eq!(mp.count(ComponentKind::Shell), 1);
    let sides = 2.0 * (2.0 * h.x + 2.0 * h.y) * 2.0 * h.z;
    let expected = chair.mass_properties(1.0).mass - chair.parts[seat].shape.volume() + sides * t;
    assert!((mp.volume - expected).abs() < 1e-12, "{} vs {expected}", mp.volume);
    let (lo, hi) = open.aabb();
    assert!((0..3).all(|k| lo[k] < mp.com[k] && mp.com[k] < hi[k]), "COM {} outside {lo}..{hi}", mp.com);
    // the shell's share scales with the thickness
    let thicker = mesh_mass(&open, &MassOptions { shell_thickness: 2.0 * t }).unwrap();
    assert!((thicker.volume - mp.volume - sides * t).abs() < 1e-12);
}

#[test]
fn a_broken_mesh_gets_one_clear_error_naming_it() {
    // in memory: every triangle degenerate (collinear corners)
    let v = vec![Point3::new(0.0, 0.0, 0.0), Point3::new(0.5, 0.0, 0.0), Point3::new(1.0, 0.0, 0.0), Point3::new(0.0, 0.0, 1.0)];
    let flat = TriMesh::new(v, vec![[0, 1, 2], [2, 1, 0], [0, 2, 1]]);
    let e = ChairBody::from_mesh(&flat, ChairMass::Total(6.0)).unwrap_err().to_string();
    assert!(e.contains("no material") && e.contains("zero area"), "{e}");
    assert!(mesh_mass(&TriMesh::default(), &MassOptions::default()).is_err());
    assert!(mesh_mass(&flat, &MassOptions { shell_thickness: -0.01 }).unwrap_err().to_string().contains("thickness"));
    // a file: the loader names it
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("flat_chair.obj");
    std::fs::write(&path, "v 0 0 0\nv 0.5 0 0\nv 1 0 0\nv 0 0 1\nf 1 2 3\nf 3 2 1\n").unwrap();
    let e = WorldChair::load(&ChairSource::Mesh(path.clone()), 6.0).unwrap_err().to_string();
    assert!(e.contains("flat_chair.obj") && e.lines().count() == 1, "{e}");
}

#[test]
fn every_real_chair_loads_into_a_physics_body_with_its_com_inside_it() {
    let dir = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../shared/chairs");
    let Ok(entries) = std::fs::read_dir(&dir) else {
        eprintln!("skipped: {} not found", dir.display());
        return;
    };
    let mut paths: Vec<PathBuf> = entries
        .filter_map(|e| e.ok().map(|e| e.path()))
        .filter(|p| matches!(p.extension().and_then(|e| e.to_str()), Some("obj" | "ply" | "stl")))
        .collect();
    paths.sort();
    assert!(paths.len() >= 19, "{} meshes in {}", paths.len(), dir.display());
    let mut failures = Vec::new();
    for path in &paths {
        match WorldChair::load(&ChairSource::Mesh(path.clone()), 6.0) {
            Ok(chair) => {
                assert!((chair.body.mass - 6.0).abs() < 1e-9);
                let com = Point3::from(chair.body.X_WI.translation.vector);
                let (lo, hi) = chair.mesh.aabb();
                assert!((0..3).all(|k| lo[k] < com[k] && com[k] < hi[k]), "{}: COM {com} outside {lo}..{hi}", path.display());
                // the same mesh inverted gives the same body mass properties
                let inverted = flipped(chair.mesh.clone(), |_| true);
                let a = mass_of(&chair.mesh);
                let b = mass_of(&inverted);
                assert_same(&a, &b, &path.display().to_string());
            }
            Err(e) => failures.push(e.to_string()),
        }
    }
    assert!(failures.is_empty(), "load failures:\n{}", failures.join("\n"));
}
