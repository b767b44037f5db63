//! Mass properties of every chair mesh in a folder (default ../shared/chairs):
//! per chair the components (solid / filled / shell / left out as nested), material
//! volume, centre of mass, its shift from the old signed-tetrahedra centre of
//! mass (faces as written), the time of the winding-independent construction
//! (median of 5), and whether the mesh loads into a physics body
//! (`WorldChair::load`, V-HACD included).
//!
//! `cargo run --release -p sim --example mass_properties -- [DIR]`

use std::path::PathBuf;
use std::time::Instant;

use sim::episode::{ChairSource, WorldChair};
use sim::physics::mass::{mesh_mass, moments::Moments, ComponentKind, MassOptions};

fn main() -> anyhow::Result<()> {
    let dir = std::env::args().nth(1).map(PathBuf::from).unwrap_or_else(|| PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../shared/chairs"));
    let mut paths: Vec<PathBuf> = std::fs::read_dir(&dir)?
        .filter_map(|e| e.ok().map(|e| e.path()))
        .filter(|p| matches!(p.extension().and_then(|e| e.to_str()).map(|e| e.to_ascii_lowercase()).as_deref(), Some("obj" | "ply" | "stl")))
        .collect();
    paths.sort();
    println!("| chair | triangles | components | solid | filled | shell | nested | volume (l) | old volume (l) | COM (m) | COM shift (mm) | mass props (ms) | physics body |");
    println!("|---|---|---|---|---|---|---|---|---|---|---|---|---|");
    let mut failures = 0;
    for path in &paths {
        let name = path.file_name().unwrap().to_string_lossy().to_string();
        let (mesh, _) = match sim::scene::load_chair_mesh(path) {
            Ok(m) => m,
            Err(e) => {
                failures += 1;
                println!("| {name} | load failed: {e} |");
                continue;
            }
        };
        let mut times = Vec::new();
        let mut mp = None;
        for _ in 0..5 {
            let t0 = Instant::now();
            mp = Some(mesh_mass(&mesh, &MassOptions::default()));
            times.push(t0.elapsed().as_secs_f64() * 1e3);
        }
        times.sort_by(f64::total_cmp);
        let mp = mp.unwrap()?;
        let (solids, filled, shells, nested) = (mp.count(ComponentKind::Solid), mp.count(ComponentKind::Filled), mp.count(ComponentKind::Shell), mp.nested());
        let r = mp.reference;
        let old = Moments::of_oriented_surface(&r, (0..mesh.triangles.len()).map(|t| mesh.triangle(t)));
        let old_com = r + old.first / old.volume;
        let body = match WorldChair::load(&ChairSource::Mesh(path.clone()), 6.0) {
            Ok(c) => format!("ok, {} hulls", c.body.pieces.len()),
            Err(e) => {
                failures += 1;
                format!("FAILED: {e}")
            }
        };
        println!(
            "| {name} | {} | {} | {solids} | {filled} | {shells} | {nested} | {:.2} | {:.2} | ({:.3}, {:.3}, {:.3}) | {:.1} | {:.2} | {body} |",
            mesh.triangles.len(),
            mp.components.len(),
            mp.volume * 1e3,
            old.volume * 1e3,
            mp.com.x,
            mp.com.y,
            mp.com.z,
            (mp.com - old_com).norm() * 1e3,
            times[2],
        );
    }
    println!("\n{} meshes, {failures} load failures", paths.len());
    Ok(())
}
