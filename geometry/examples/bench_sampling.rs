//! Sampling benchmark: prints a table of points per second of oriented surface
//! sampling on procedural and real chairs.
//! `cargo run --release -p geometry --example bench_sampling -- [POINTS] [MESH...]`

use geometry::chair::{Chair, ChairKind};
use geometry::sampling::{sample_surface_with, SampleOptions};
use geometry::TriMesh;
use std::time::Instant;

fn main() {
    let args: Vec<String> = std::env::args().collect();
    let n: usize = args.get(1).and_then(|s| s.parse().ok()).unwrap_or(20000);
    let mut meshes: Vec<(String, TriMesh)> = ChairKind::ALL
        .iter()
        .map(|&k| (format!("{k}:0"), Chair::generate(k, 0).mesh()))
        .collect();
    for f in args.iter().skip(2) {
        match TriMesh::load(f) {
            Ok(m) => meshes.push((f.clone(), m)),
            Err(e) => eprintln!("bench_sampling: skipping: {e}"),
        }
    }
    println!("{:<50} {:>9} {:>9} {:>9} {:>10} {:>9}", "mesh", "triangles", "points", "seconds", "points/s", "buried");
    for (name, m) in &meshes {
        let t = Instant::now();
        let s = sample_surface_with(m, &SampleOptions::new(n, 1));
        let dt = t.elapsed().as_secs_f64();
        println!("{:<50} {:>9} {:>9} {:>9.3} {:>10.0} {:>9}", name, m.triangles.len(), s.cloud.points.len(), dt, n as f64 / dt, s.buried_dropped);
    }
}
