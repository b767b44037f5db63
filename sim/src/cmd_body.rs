//! `chairlift-sim body`: the physics body of a chair mesh (its convex pieces),
//! how faithful it is to the mesh ([`sim::physics::fidelity`]), how long it takes
//! to build, and a picture of the pieces beside the mesh. With `--mesh-dir`,
//! one table row per mesh of a directory; `--before` adds the rows of the
//! whole-mesh V-HACD body the simulator used before.

#![allow(non_snake_case)]

use anyhow::{bail, Context, Result};
use geometry::chair::{Chair, ChairSpec};
use geometry::render::{Layer, RenderOptions};
use geometry::TriMesh;
use image::{Rgb, RgbImage};
use nalgebra::Point3;
use serde::Serialize;
use sim::physics::decompose::{self, Decomposition, DecomposeOptions, PieceKind};
use sim::physics::fidelity::{self, Fidelity, FidelityOptions};
use std::path::{Path, PathBuf};
use std::time::Instant;

#[derive(clap::Args)]
pub struct Args {
    /// A chair mesh (OBJ, STL, PLY), placed on the floor as an episode places it.
    #[arg(long, conflicts_with_all = ["chair", "mesh_dir"])]
    mesh: Option<PathBuf>,
    /// A procedural chair KIND:SEED, as its mesh (the path `--mesh-dir` takes for an exported chair).
    #[arg(long, conflicts_with = "mesh_dir")]
    chair: Option<ChairSpec>,
    /// Every mesh of a directory: one table row each.
    #[arg(long)]
    mesh_dir: Option<PathBuf>,
    /// Also measure the former body (whole-mesh V-HACD, resolution 64, 32 hulls).
    #[arg(long)]
    before: bool,
    /// Draw the mesh (grey) and the body's pieces (coloured) from two views into this PNG (one chair only).
    #[arg(long, conflicts_with = "mesh_dir")]
    png: Option<PathBuf>,
    /// Seed of the fidelity samples.
    #[arg(long, default_value_t = 1)]
    seed: u64,
    /// Print the rows as JSON on stdout.
    #[arg(long)]
    json: bool,
    /// Also time the body in Bullet: the chair (6 kg) dropped 2 cm onto the floor, 1 s at 1 kHz.
    #[arg(long)]
    drop: bool,
}

/// The body dropped in Bullet: cost of a step with the chair on the floor.
#[derive(Serialize)]
struct Drop {
    /// Seconds to build the Bullet world (shapes, compound, body).
    world_s: f64,
    /// Mean wall time of a 1 ms step (ms).
    step_ms: f64,
    /// The chair's lowest point after 1 s (m): about 0 when it rests on the floor.
    rest_z: f64,
}

/// Drops the chair's body (built the episode's way, [`ChairBody::from_mesh`]
/// with the pieces of `d`) 2 cm onto the floor and steps 1 s at 1 kHz.
fn drop_test(mesh: &TriMesh, d: &Decomposition) -> Result<Drop> {
    use sim::physics::chair_body::{ChairBody, ChairMass};
    use sim::physics::{Shape, World};
    // the episode's mass properties; for a mesh the physics refuses them for,
    // a 6 kg box of the mesh's bounding box (the step cost is what is measured)
    let mut body = ChairBody::from_mesh(mesh, ChairMass::Total(6.0)).unwrap_or_else(|e| {
        eprintln!("drop test: {e}; the body gets the inertia of a 6 kg box instead");
        let (lo, hi) = mesh.aabb();
        let s = hi - lo;
        let m = 6.0;
        ChairBody {
            pieces: Vec::new(),
            mass: m,
            inertia_diag: nalgebra::Vector3::new(s.y * s.y + s.z * s.z, s.x * s.x + s.z * s.z, s.x * s.x + s.y * s.y) * (m / 12.0),
            X_WI: nalgebra::Isometry3::translation((lo.x + hi.x) / 2.0, (lo.y + hi.y) / 2.0, (lo.z + hi.z) / 2.0),
            support_I: Vec::new(),
        }
    });
    // the pieces measured here (from_mesh builds the faithful ones; --before's differ)
    let X_IW = body.X_WI.inverse();
    body.pieces = d.pieces.iter().map(|p| (Shape::ConvexHull { points: p.points.iter().map(|q| X_IW * q).collect() }, nalgebra::Isometry3::identity())).collect();
    body.support_I = d.pieces.iter().flat_map(|p| p.points.iter().map(|q| X_IW * q)).collect();
    let t0 = Instant::now();
    let mut world = World::new()?;
    world.set_solver_iterations(20)?;
    let plane = world.add_plane_shape(nalgebra::Vector3::z(), 0.0)?;
    let floor = world.add_rigid_body(plane, 0.0, nalgebra::Vector3::zeros(), &nalgebra::Isometry3::identity())?;
    world.set_friction(floor, 0.8)?;
    let shape = world.add_compound(&body.pieces)?;
    let X_WI = nalgebra::Isometry3::translation(0.0, 0.0, 0.02) * body.X_WI;
    let chair = world.add_rigid_body(shape, body.mass, body.inertia_diag, &X_WI)?;
    world.set_friction(chair, 1.0)?;
    let world_s = t0.elapsed().as_secs_f64();
    let t1 = Instant::now();
    world.step(1e-3, 1000)?;
    let step_ms = t1.elapsed().as_secs_f64();
    let rest_z = body.lowest_z(&world.rigid_pose(chair)?);
    Ok(Drop { world_s, step_ms, rest_z })
}

#[derive(Serialize)]
struct Row {
    chair: String,
    method: &'static str,
    parts: usize,
    /// Pieces by kind: part hulls, V-HACD hulls, prisms.
    part_hulls: usize,
    vhacd_hulls: usize,
    prisms: usize,
    build_s: f64,
    fidelity: Fidelity,
    #[serde(skip_serializing_if = "Option::is_none")]
    drop: Option<Drop>,
}

fn chairs(a: &Args) -> Result<Vec<(String, TriMesh)>> {
    if let Some(spec) = a.chair {
        return Ok(vec![(spec.to_string(), Chair::generate(spec.kind, spec.seed).mesh())]);
    }
    let paths = match (&a.mesh, &a.mesh_dir) {
        (Some(p), _) => vec![p.clone()],
        (None, Some(dir)) => {
            let list = sim::episode::bench::mesh_chairs(dir).with_context(|| format!("--mesh-dir {}", dir.display()))?;
            let paths: Vec<PathBuf> = list
                .into_iter()
                .filter_map(|c| match c {
                    sim::episode::ChairSource::Mesh(p) => Some(p),
                    _ => None,
                })
                .collect();
            if paths.is_empty() {
                bail!("--mesh-dir {}: no .obj, .stl or .ply file", dir.display());
            }
            paths
        }
        (None, None) => bail!("give the chair with --mesh FILE, --chair KIND:SEED or --mesh-dir DIR"),
    };
    paths
        .into_iter()
        .map(|p| {
            let (mesh, _) = sim::scene::load_chair_mesh(&p).with_context(|| format!("chair mesh {}", p.display()))?;
            let name = p.file_name().map(|n| n.to_string_lossy().into_owned()).unwrap_or_else(|| p.display().to_string());
            Ok((name, mesh))
        })
        .collect()
}

fn row(name: &str, mesh: &TriMesh, method: &'static str, seed: u64, drop: bool) -> Result<(Row, Decomposition)> {
    let t0 = Instant::now();
    let d = match method {
        "faithful" => decompose::decompose(mesh, &DecomposeOptions::default()).with_context(|| format!("chair {name}"))?,
        _ => decompose::whole_mesh_vhacd(mesh),
    };
    let build_s = t0.elapsed().as_secs_f64();
    let hulls: Vec<Vec<Point3<f64>>> = d.pieces.iter().map(|p| p.points.clone()).collect();
    let fidelity = fidelity::measure(mesh, &hulls, &FidelityOptions { seed, ..Default::default() }).with_context(|| format!("chair {name}, body {method}"))?;
    let [part_hulls, vhacd_hulls, prisms] = d.count_by_kind();
    // the drop needs the mesh's mass properties; a mesh the physics refuses
    // still gets its fidelity row
    let drop = if drop {
        match drop_test(mesh, &d) {
            Ok(d) => Some(d),
            Err(e) => {
                eprintln!("chair {name}, body {method}: no drop test: {e:#}");
                None
            }
        }
    } else {
        None
    };
    Ok((Row { chair: name.to_string(), method, parts: d.parts, part_hulls, vhacd_hulls, prisms, build_s, fidelity, drop }, d))
}

pub fn run(a: Args) -> Result<()> {
    let chairs = chairs(&a)?;
    if a.png.is_some() && chairs.len() != 1 {
        bail!("--png draws one chair: give --mesh or --chair");
    }
    let methods: &[&'static str] = if a.before { &["v-hacd 64", "faithful"] } else { &["faithful"] };
    let mut rows = Vec::new();
    if !a.json {
        let (h, l) = if a.drop { (" step (ms) | rest z (mm) |", "---:|---:|") } else { ("", "") };
        println!("| chair | body | parts | pieces (hull/vhacd/prism) | mesh ≤5 mm | mesh p95 (mm) | body ≤5 mm | body p95 (mm) | all body ≤5 mm | all p95 (mm) | volume body/mesh | body outside mesh | build (s) |{h}");
        println!("|---|---|---:|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|{l}");
    }
    for (name, mesh) in &chairs {
        for method in methods {
            let (r, d) = row(name, mesh, method, a.seed, a.drop)?;
            if !a.json {
                let f = &r.fidelity;
                let vol = match f.mesh_volume_m3 {
                    Some(m) if m > 0.0 => format!("{:.2}", f.body_volume_m3 / m),
                    _ => "n/a".into(),
                };
                let out = f.body_outside_mesh.map(|o| format!("{:.0} %", 100.0 * o)).unwrap_or_else(|| "n/a".into());
                let drop = match (&r.drop, a.drop) {
                    (Some(d), _) => format!(" {:.3} | {:.1} |", d.step_ms, 1e3 * d.rest_z),
                    (None, true) => " n/a | n/a |".into(),
                    (None, false) => String::new(),
                };
                let mm = |m: f64| 1e3 * m.max(0.0);
                println!(
                    "| {} | {} | {} | {} ({}/{}/{}) | {:.1} % | {:.1} | {:.1} % | {:.1} | {:.1} % | {:.1} | {} | {} | {:.2} |{drop}",
                    r.chair, r.method, r.parts, f.pieces, r.part_hulls, r.vhacd_hulls, r.prisms,
                    100.0 * f.mesh_within, mm(f.mesh_p95_m), 100.0 * f.body_within, mm(f.body_p95_m),
                    100.0 * f.body_all_within, mm(f.body_all_p95_m), vol, out, r.build_s
                );
            }
            if let (Some(png), "faithful") = (&a.png, *method) {
                draw(mesh, &d, &r, png).with_context(|| format!("--png {}", png.display()))?;
            }
            rows.push(r);
        }
    }
    if a.json {
        println!("{}", serde_json::to_string_pretty(&rows)?);
    } else {
        let faithful: Vec<&Row> = rows.iter().filter(|r| r.method == "faithful").collect();
        let meets = faithful.iter().filter(|r| r.fidelity.meets(0.95)).count();
        println!("\nfaithful body: {meets} of {} chairs with 95 % of mesh and body samples within 5 mm", faithful.len());
    }
    Ok(())
}

/// A colour per piece (golden-angle hues), by kind a little apart in lightness.
fn piece_colour(i: usize, kind: PieceKind) -> [u8; 3] {
    let h = (i as f64 * 137.508) % 360.0;
    let (s, v) = match kind {
        PieceKind::PartHull => (0.65, 0.90),
        PieceKind::Vhacd => (0.80, 0.75),
        PieceKind::Prism => (0.45, 0.95),
    };
    let c = v * s;
    let x = c * (1.0 - ((h / 60.0) % 2.0 - 1.0).abs());
    let (r, g, b) = match (h / 60.0) as u32 {
        0 => (c, x, 0.0),
        1 => (x, c, 0.0),
        2 => (0.0, c, x),
        3 => (0.0, x, c),
        4 => (x, 0.0, c),
        _ => (c, 0.0, x),
    };
    let m = v - c;
    [((r + m) * 255.0) as u8, ((g + m) * 255.0) as u8, ((b + m) * 255.0) as u8]
}

/// Two views (front-right, back-left), each: the mesh grey, the pieces coloured;
/// a caption with the figures under them.
fn draw(mesh: &TriMesh, d: &Decomposition, r: &Row, path: &Path) -> Result<()> {
    let piece_meshes: Vec<(TriMesh, [u8; 3])> = d
        .pieces
        .iter()
        .enumerate()
        .filter_map(|(i, p)| {
            let (v, t) = parry3d_f64::transformation::convex_hull(&p.points);
            (t.len() >= 4).then(|| (TriMesh::new(v, t), piece_colour(i, p.kind)))
        })
        .collect();
    let size = 360;
    let mut panels = Vec::new();
    for az in [-38.0, 142.0] {
        let opts = RenderOptions { width: size, height: size, azimuth_deg: az, ..Default::default() };
        panels.push(geometry::render::render(&[Layer { mesh, colour: [150, 150, 150] }], &opts)?);
        let layers: Vec<Layer> = piece_meshes.iter().map(|(m, c)| Layer { mesh: m, colour: *c }).collect();
        panels.push(geometry::render::render(&layers, &opts)?);
    }
    let caption_h = 40;
    let mut img = RgbImage::from_pixel(size * 4, size + caption_h, Rgb([246, 246, 242]));
    for (k, p) in panels.iter().enumerate() {
        image::imageops::overlay(&mut img, p, (k as u32 * size) as i64, 0);
    }
    let f = &r.fidelity;
    let line1 = format!("{}  MESH GREY, PIECES COLOURED: {} ({} HULL, {} VHACD, {} PRISM)", r.chair, f.pieces, r.part_hulls, r.vhacd_hulls, r.prisms);
    let line2 = format!(
        "MESH WITHIN 5MM {:.1}%  BODY WITHIN 5MM {:.1}%  P95 {:.1}/{:.1} MM  BUILD {:.2} S",
        100.0 * f.mesh_within, 100.0 * f.body_within, 1e3 * f.mesh_p95_m, 1e3 * f.body_p95_m, r.build_s
    );
    text(&mut img, 8, size + 6, &line1, [30, 30, 30]);
    text(&mut img, 8, size + 22, &line2, [30, 30, 30]);
    let tmp = path.with_extension("png.tmp");
    img.save_with_format(&tmp, image::ImageFormat::Png).with_context(|| format!("writing {}", tmp.display()))?;
    std::fs::rename(&tmp, path).with_context(|| format!("writing {}", path.display()))?;
    Ok(())
}

/// 3×5 pixel glyphs (drawn at 2×) for the caption: digits, capitals, a few signs.
fn glyph(c: char) -> [u8; 5] {
    match c.to_ascii_uppercase() {
        '0' => [7, 5, 5, 5, 7],
        '1' => [2, 6, 2, 2, 7],
        '2' => [7, 1, 7, 4, 7],
        '3' => [7, 1, 7, 1, 7],
        '4' => [5, 5, 7, 1, 1],
        '5' => [7, 4, 7, 1, 7],
        '6' => [7, 4, 7, 5, 7],
        '7' => [7, 1, 1, 2, 2],
        '8' => [7, 5, 7, 5, 7],
        '9' => [7, 5, 7, 1, 7],
        'A' => [2, 5, 7, 5, 5],
        'B' => [6, 5, 6, 5, 6],
        'C' => [3, 4, 4, 4, 3],
        'D' => [6, 5, 5, 5, 6],
        'E' => [7, 4, 6, 4, 7],
        'F' => [7, 4, 6, 4, 4],
        'G' => [3, 4, 5, 5, 3],
        'H' => [5, 5, 7, 5, 5],
        'I' => [7, 2, 2, 2, 7],
        'J' => [1, 1, 1, 5, 2],
        'K' => [5, 5, 6, 5, 5],
        'L' => [4, 4, 4, 4, 7],
        'M' => [5, 7, 7, 5, 5],
        'N' => [6, 5, 5, 5, 5],
        'O' => [2, 5, 5, 5, 2],
        'P' => [6, 5, 6, 4, 4],
        'Q' => [2, 5, 5, 6, 3],
        'R' => [6, 5, 6, 5, 5],
        'S' => [3, 4, 2, 1, 6],
        'T' => [7, 2, 2, 2, 2],
        'U' => [5, 5, 5, 5, 7],
        'V' => [5, 5, 5, 5, 2],
        'W' => [5, 5, 7, 7, 5],
        'X' => [5, 5, 2, 5, 5],
        'Y' => [5, 5, 2, 2, 2],
        'Z' => [7, 1, 2, 4, 7],
        '.' => [0, 0, 0, 0, 2],
        ',' => [0, 0, 0, 2, 4],
        ':' => [0, 2, 0, 2, 0],
        '%' => [5, 1, 2, 4, 5],
        '/' => [1, 1, 2, 4, 4],
        '(' => [1, 2, 2, 2, 1],
        ')' => [4, 2, 2, 2, 4],
        '-' => [0, 0, 7, 0, 0],
        '_' => [0, 0, 0, 0, 7],
        _ => [0; 5],
    }
}

fn text(img: &mut RgbImage, x0: u32, y0: u32, s: &str, c: [u8; 3]) {
    for (k, ch) in s.chars().enumerate() {
        let g = glyph(ch);
        for (row, bits) in g.iter().enumerate() {
            for col in 0..3 {
                if bits & (4 >> col) != 0 {
                    for dy in 0..2 {
                        for dx in 0..2 {
                            let (x, y) = (x0 + k as u32 * 8 + col * 2 + dx, y0 + row as u32 * 2 + dy);
                            if x < img.width() && y < img.height() {
                                img.put_pixel(x, y, Rgb(c));
                            }
                        }
                    }
                }
            }
        }
    }
}
