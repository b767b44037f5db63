//! Draws a mesh file as a PNG: `cargo run -p geometry --example render_mesh -- IN OUT.png [AZIMUTH_DEG ELEVATION_DEG]`.

use geometry::mesh::LoadOptions;
use geometry::render::{render_png, Layer, RenderOptions};
use geometry::TriMesh;

fn main() {
    let args: Vec<String> = std::env::args().collect();
    if args.len() < 3 {
        eprintln!("usage: render_mesh IN.(obj|stl|ply) OUT.png [AZIMUTH_DEG ELEVATION_DEG]");
        std::process::exit(2);
    }
    let mut opts = RenderOptions::default();
    if args.len() >= 5 {
        opts.azimuth_deg = args[3].parse().unwrap_or(opts.azimuth_deg);
        opts.elevation_deg = args[4].parse().unwrap_or(opts.elevation_deg);
    }
    let result = TriMesh::load_with(&args[1], &LoadOptions::any_size())
        .map_err(|e| e.to_string())
        .and_then(|(m, _)| {
            render_png(&[Layer { mesh: &m, colour: [190, 150, 110] }], &args[2], &opts).map_err(|e| e.to_string())
        });
    if let Err(e) = result {
        eprintln!("render_mesh: error: {e}");
        std::process::exit(1);
    }
}
