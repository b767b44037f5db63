//! Outward-normal accuracy on procedural chairs against ground truth (the
//! generator's outward winding), with the winding scrambled before sampling.
//! `cargo run --release -p geometry --example normal_accuracy -- [SEEDS] [POINTS]`

use geometry::chair::{Chair, ChairKind};
use geometry::sampling::{sample_surface_with, SampleOptions};

fn main() {
    let args: Vec<String> = std::env::args().collect();
    let seeds: u64 = args.get(1).and_then(|s| s.parse().ok()).unwrap_or(10);
    let n: usize = args.get(2).and_then(|s| s.parse().ok()).unwrap_or(5000);
    println!("{:<10} {:>8} {:>8} {:>10} {:>12}", "kind", "points", "wrong", "fraction", "buried");
    let (mut all, mut all_wrong) = (0usize, 0usize);
    for kind in ChairKind::ALL {
        let (mut pts, mut wrong, mut buried) = (0, 0, 0);
        for seed in 0..seeds {
            let truth = Chair::generate(kind, seed).mesh();
            let mut m = truth.clone();
            for (i, t) in m.triangles.iter_mut().enumerate() {
                if (i.wrapping_mul(2654435761) >> 7) % 2 == 0 {
                    t.swap(1, 2);
                }
            }
            let s = sample_surface_with(&m, &SampleOptions::new(n, seed));
            let ns = s.cloud.normals.as_ref().unwrap();
            wrong += s.triangles.iter().zip(ns).filter(|(&t, n)| truth.face_cross(t).dot(n) <= 0.0).count();
            pts += ns.len();
            buried += s.buried_dropped;
        }
        println!("{:<10} {:>8} {:>8} {:>10.6} {:>12}", kind.name(), pts, wrong, wrong as f64 / pts as f64, buried);
        all += pts;
        all_wrong += wrong;
    }
    println!("{:<10} {:>8} {:>8} {:>10.6}", "all", all, all_wrong, all_wrong as f64 / all as f64);
}
