//! Encode/decode speed of the generated code on pipeline-sized messages.
//! `cargo bench -p lcmtypes --bench codegen_bench` prints a table.

use lcmtypes::fill::Fill;
use lcmtypes::{DepthFrame, DualGraspSet, Message, PointCloud};
use std::time::Instant;

fn depth_frame() -> DepthFrame {
    let (w, h) = (640usize, 480usize);
    DepthFrame {
        width: w as i32,
        height: h as i32,
        fx: 525.0,
        fy: 525.0,
        cx: 319.5,
        cy: 239.5,
        depth_mm: (0..h).map(|v| (0..w).map(|u| ((u * 7 + v * 3) % 4000) as i16).collect()).collect(),
        ..Default::default()
    }
}

fn cloud(n: usize) -> PointCloud {
    let points: Vec<[f32; 3]> = (0..n).map(|i| [i as f32 * 1e-4, 0.5, 1.0]).collect();
    PointCloud {
        frame: "world".into(),
        num_points: n as i32,
        num_normals: n as i32,
        normals: points.iter().map(|_| [0.0, 0.0, 1.0]).collect(),
        points,
        ..Default::default()
    }
}

fn grasp_set(n: usize) -> DualGraspSet {
    let g = DualGraspSet::filled(7);
    let one = g.grasps.first().cloned().unwrap_or_default();
    DualGraspSet { num_grasps: n as i32, grasps: vec![one; n], ..g }
}

fn row<T: Message>(name: &str, m: &T, reps: usize) {
    let t = Instant::now();
    let mut bytes = Vec::new();
    for _ in 0..reps {
        bytes = std::hint::black_box(m.encode());
    }
    let enc = t.elapsed().as_secs_f64() / reps as f64;
    let t = Instant::now();
    for _ in 0..reps {
        std::hint::black_box(T::decode(&bytes).expect("decodes"));
    }
    let dec = t.elapsed().as_secs_f64() / reps as f64;
    let mb = bytes.len() as f64 / 1e6;
    println!(
        "| {name:<28} | {:>10} | {:>9.3} | {:>9.3} | {:>8.0} | {:>8.0} |",
        bytes.len(),
        enc * 1e3,
        dec * 1e3,
        mb / enc,
        mb / dec
    );
}

fn main() {
    println!("| message                      |      bytes | encode ms | decode ms | enc MB/s | dec MB/s |");
    println!("|---|---:|---:|---:|---:|---:|");
    row("depth_frame_t 640x480", &depth_frame(), 20);
    row("point_cloud_t 300k + normals", &cloud(300_000), 5);
    row("dual_grasp_set_t 50 grasps", &grasp_set(50), 200);
}
