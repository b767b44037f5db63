//! Draws a point cloud (PLY or XYZ, normals optional) as a PNG, or samples a mesh
//! first: `cargo run -p geometry --example render_cloud -- IN OUT.png [--sample N]`.
//! Points whose normals face away from the camera are drawn dark red.

use geometry::cloud_io::read_cloud;
use geometry::render::{render_points_png, PointLayer, RenderOptions};
use geometry::sampling::sample_surface;
use geometry::TriMesh;

fn main() {
    let args: Vec<String> = std::env::args().collect();
    if args.len() < 3 {
        eprintln!("usage: render_cloud IN OUT.png [--sample N]");
        std::process::exit(2);
    }
    let sample: Option<usize> = args.iter().position(|a| a == "--sample").and_then(|i| args.get(i + 1)).and_then(|s| s.parse().ok());
    let cloud = match sample {
        Some(n) => TriMesh::load(&args[1]).map(|m| sample_surface(&m, n, 1)).map_err(|e| e.to_string()),
        None => read_cloud(&args[1]).map_err(|e| e.to_string()),
    };
    let result = cloud.and_then(|c| {
        let layer = PointLayer { points: &c.points, normals: c.normals.as_deref(), colour: [90, 140, 200], radius_px: 1.6 };
        render_points_png(&[layer], &args[2], &RenderOptions::default()).map_err(|e| e.to_string())
    });
    if let Err(e) = result {
        eprintln!("render_cloud: error: {e}");
        std::process::exit(1);
    }
}
