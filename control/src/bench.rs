//! Benchmarks behind `chairlift-control bench`: IK per pose, FK, reachability of a
//! dual grasp, a full dual-arm plan, and the stream core's cost per setpoint.
//! Times are measured, printed, never asserted.

use crate::collision::{ChairObstacle, Scene};
use crate::kinematics::ik_analytic::solve_ik_into;
use crate::kinematics::{Joints, UR10, UR10_LIMITS};
use crate::plan::{plan_dual, PlanConfig};
use crate::reach::assess_dual;
use geometry::chair::{Chair, ChairKind, PartShape};
use nalgebra::{Isometry3, Matrix3, Rotation3, Translation3, UnitQuaternion, Vector3};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use std::time::Instant;

#[derive(Debug, Clone, serde::Serialize)]
pub struct BenchRow {
    pub name: String,
    pub value: f64,
    pub unit: &'static str,
    pub target: Option<f64>,
    pub samples: usize,
}

/// Seat-rim grasps of a procedural chair: `n` points around the seat's rim, 3 cm
/// in, approaching horizontally toward the seat centre, closing vertically.
pub fn seat_rim_grasps(chair: &Chair, n: usize) -> Vec<Isometry3<f64>> {
    let Some(seat) = chair.parts.iter().find(|p| p.name == "seat") else { return vec![] };
    let c = seat.X_WP.translation.vector;
    (0..n)
        .map(|k| {
            let a = k as f64 * std::f64::consts::TAU / n as f64;
            let dir = Vector3::new(a.cos(), a.sin(), 0.0);
            let reach = match seat.shape {
                PartShape::Cuboid { half_extents } => {
                    let local = seat.X_WP.rotation.inverse() * dir;
                    (half_extents.x / local.x.abs().max(1e-9)).min(half_extents.y / local.y.abs().max(1e-9))
                }
                PartShape::Cylinder { radius, .. } => radius,
            };
            let p = c + dir * (reach - 0.03);
            let z = -dir;
            let y = Vector3::z();
            let r = Rotation3::from_matrix_unchecked(Matrix3::from_columns(&[y.cross(&z), y, z]));
            Isometry3::from_parts(Translation3::from(p), UnitQuaternion::from_rotation_matrix(&r))
        })
        .collect()
}

/// A plannable dual grasp on `chair` from its seat rim, if there is one.
pub fn find_plannable(scene: &Scene, chair: &Chair, cfg: &PlanConfig) -> Option<[Isometry3<f64>; 2]> {
    let g = seat_rim_grasps(chair, 16);
    for i in 0..g.len() {
        for j in i + 1..g.len() {
            let pair = [g[i], g[j]];
            if plan_dual(scene, &pair, [None, None], cfg).is_ok() {
                return Some(pair);
            }
        }
    }
    None
}

fn time_per<F: FnMut()>(n: usize, mut f: F) -> f64 {
    let t = Instant::now();
    for _ in 0..n {
        f();
    }
    t.elapsed().as_secs_f64() / n as f64
}

pub fn run_bench(poses: usize, plans: usize, seed: u64, json: bool) -> anyhow::Result<()> {
    anyhow::ensure!(poses > 0 && plans > 0, "--poses and --plans must be positive");
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let qs: Vec<Joints> = (0..poses).map(|_| std::array::from_fn(|i| rng.random_range(UR10_LIMITS.lower[i]..UR10_LIMITS.upper[i]))).collect();
    let ts: Vec<_> = qs.iter().map(|q| UR10.fk_matrix(q)).collect();
    let mut rows = Vec::new();
    let mut out = [[0.0; 6]; 8];
    let mut total = 0usize;
    let t = Instant::now();
    for m in &ts {
        total += solve_ik_into(&UR10, m, &mut out).0;
    }
    let ik = t.elapsed().as_secs_f64() / poses as f64;
    rows.push(BenchRow { name: "IK per pose (all solutions)".into(), value: ik * 1e6, unit: "µs", target: Some(10.0), samples: poses });
    rows.push(BenchRow { name: "IK solutions per pose (mean)".into(), value: total as f64 / poses as f64, unit: "", target: None, samples: poses });
    let mut k = 0;
    let fk = time_per(poses, || {
        std::hint::black_box(UR10.fk_matrix(&qs[k % poses]));
        k += 1;
    });
    rows.push(BenchRow { name: "FK per pose".into(), value: fk * 1e6, unit: "µs", target: None, samples: poses });

    // A chair at the origin and a plannable dual grasp on its seat rim.
    let cfg = PlanConfig::default();
    let mut found = None;
    for kind in ChairKind::ALL {
        let chair = Chair::generate(kind, seed);
        let scene = Scene::ur10_cell(Some(ChairObstacle::from_mesh(&chair.mesh())?));
        if let Some(pair) = find_plannable(&scene, &chair, &cfg) {
            found = Some((kind, scene, pair));
            break;
        }
    }
    let (kind, scene, pair) = found.ok_or_else(|| anyhow::anyhow!("no plannable seat-rim dual grasp on any chair kind with seed {seed}"))?;
    let reach = time_per(plans, || {
        std::hint::black_box(assess_dual(&scene, &pair, [None, None], &cfg.reach));
    });
    rows.push(BenchRow { name: format!("dual reachability + collision ({}:{seed})", kind.name()), value: reach * 1e3, unit: "ms", target: None, samples: plans });
    let mut last = None;
    let plan_t = time_per(plans, || {
        last = Some(plan_dual(&scene, &pair, [None, None], &cfg).expect("planned above"));
    });
    rows.push(BenchRow { name: format!("full dual-arm plan ({}:{seed})", kind.name()), value: plan_t * 1e3, unit: "ms", target: Some(100.0), samples: plans });
    let plan = last.expect("plans > 0");
    let traj = (*plan.trajectory).clone();
    let ticks = traj.total_ticks() as usize + 1;
    let mut st = stream_core::Streamer::new(traj, u64::MAX).expect("non-empty");
    let t = Instant::now();
    for _ in 0..ticks {
        std::hint::black_box(st.next_setpoint());
    }
    let per = t.elapsed().as_secs_f64() / ticks as f64;
    rows.push(BenchRow { name: "stream core setpoint (12 joints)".into(), value: per * 1e6, unit: "µs", target: Some(2000.0), samples: ticks });
    rows.push(BenchRow { name: "plan duration (robot time)".into(), value: plan.trajectory.duration(), unit: "s", target: None, samples: 1 });

    if json {
        println!("{}", serde_json::to_string(&serde_json::json!({ "rows": rows, "release": !cfg!(debug_assertions) }))?);
    } else {
        if cfg!(debug_assertions) {
            eprintln!("note: debug build; run the release binary for representative numbers");
        }
        println!("{:<48} {:>12} {:>6} {:>10} {:>8}", "benchmark", "value", "unit", "target", "samples");
        for r in &rows {
            let target = r.target.map(|t| format!("< {t}")).unwrap_or_default();
            println!("{:<48} {:>12.3} {:>6} {:>10} {:>8}", r.name, r.value, r.unit, target, r.samples);
        }
    }
    Ok(())
}
