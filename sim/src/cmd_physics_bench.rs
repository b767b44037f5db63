//! `chairlift-sim physics-bench`: real-time factor of the lift scene (floor, the
//! chair as a compound body, two force-limited grippers on driven mounts, 1 kHz)
//! running the scripted lift with hand-placed grasps, plus the verdict.

use anyhow::{bail, Context, Result};
use geometry::chair::{Chair, ChairSpec};
use sim::physics::chair_body::{ChairBody, ChairMass};
use nalgebra::Isometry3;
use sim::physics::arm_lift::{arm_lift, ik_nearest};
use sim::physics::lift::{back_post_and_leg_grasps, backrest_and_leg_grasps, scripted_lift, LiftConfig};
use sim::physics::ur10;

/// The highest grasp on the -y back post (plus the front-left leg) that both arms
/// reach at the start and the end of the lift.
fn arm_grasps(chair: &Chair, cfg: &LiftConfig) -> Option<[Isometry3<f64>; 2]> {
    let bases = [ur10::base_pose('a')?, ur10::base_pose('b')?];
    let home = [0.0, -1.57, 1.57, -1.57, -1.57, 0.0];
    (0..12).filter_map(|i| back_post_and_leg_grasps(chair, 0.03 + 0.03 * i as f64)).find(|g| {
        (0..2).all(|k| {
            [0.0, cfg.lift_height].iter().all(|dz| {
                ik_nearest(&bases[k], &(Isometry3::translation(0.0, 0.0, *dz) * g[k]), cfg.gripper.hand.tcp_offset, &home).is_some()
            })
        })
    })
}

#[derive(clap::Args)]
pub struct Args {
    /// Chair as KIND:SEED (a four-legged kind with a backrest: dining, ladder, armchair).
    #[arg(long, default_value = "dining:3")]
    chair: ChairSpec,
    /// Coulomb friction coefficient.
    #[arg(long, default_value_t = 0.8)]
    mu: f64,
    /// Chair mass (kg).
    #[arg(long, default_value_t = 6.0)]
    mass: f64,
    /// Physics step (s).
    #[arg(long, default_value_t = 1e-3)]
    dt: f64,
    /// Number of repetitions (the table shows each and the best).
    #[arg(long, default_value_t = 3)]
    repeat: u32,
    /// Solver iterations per step (20 converges the 125 N grip; 10 does not).
    #[arg(long, default_value_t = 20)]
    iterations: u32,
    /// Drive the grippers with the two UR10 multibodies (IK setpoints) instead of gantry mounts.
    #[arg(long)]
    arms: bool,
    /// Print the result as JSON on stdout.
    #[arg(long)]
    json: bool,
}

pub fn run(a: Args) -> Result<()> {
    if !(a.mu.is_finite() && a.mu >= 0.0) {
        bail!("--mu {}: must be a finite non-negative number", a.mu);
    }
    if !(a.dt > 0.0 && a.dt <= 0.002) {
        bail!("--dt {}: must be in (0, 0.002] s (1 kHz or finer)", a.dt);
    }
    if a.iterations == 0 || a.iterations > 1000 {
        bail!("--iterations {}: must be 1..=1000", a.iterations);
    }
    if a.repeat == 0 || a.repeat > 100 {
        bail!("--repeat {}: must be 1..=100", a.repeat);
    }
    let chair = Chair::generate(a.chair.kind, a.chair.seed);
    let body = ChairBody::from_chair(&chair, ChairMass::Total(a.mass)).with_context(|| format!("chair {}", a.chair))?;
    let cfg = LiftConfig { mu: a.mu, dt: a.dt, solver_iterations: a.iterations, ..Default::default() };
    let grasps = if a.arms { arm_grasps(&chair, &cfg) } else { backrest_and_leg_grasps(&chair) };
    let Some(grasps) = grasps else {
        bail!("chair {}: no front-left leg and backrest (reachable by the arms) to place the scripted grasps on", a.chair);
    };
    let mut rows = Vec::new();
    for _ in 0..a.repeat {
        let out = if a.arms { arm_lift(&body, grasps, &cfg) } else { scripted_lift(&body, grasps, &cfg) };
        rows.push(out.context("lift simulation")?);
    }
    let best = rows.iter().map(|r| r.real_time_factor()).fold(0.0, f64::max);
    let last = rows.last().expect("repeat >= 1");
    if a.json {
        let runs: Vec<_> = rows
            .iter()
            .map(|r| serde_json::json!({"steps": r.steps, "sim_seconds": r.sim_seconds, "wall_seconds": r.wall_seconds, "real_time_factor": r.real_time_factor()}))
            .collect();
        let v = serde_json::json!({
            "chair": a.chair.to_string(),
            "driver": if a.arms { "ur10" } else { "gantry" },
            "dt": a.dt,
            "mu": a.mu,
            "solver_iterations": a.iterations,
            "pieces": body.pieces.len(),
            "runs": runs,
            "best_real_time_factor": best,
            "lifted": last.verdict.lifted,
            "reason": last.verdict.reason,
            "verdict": last.verdict,
        });
        use std::io::Write;
        writeln!(std::io::stdout(), "{}", serde_json::to_string_pretty(&v)?).context("writing JSON to stdout")?;
    } else {
        println!(
            "lift scene: chair {} ({} convex pieces, {:.1} kg), 2 grippers on {}, dt {} s, mu {}",
            a.chair,
            body.pieces.len(),
            body.mass,
            if a.arms { "UR10 arms" } else { "gantry mounts" },
            a.dt,
            a.mu
        );
        println!("{:>4} {:>7} {:>8} {:>8} {:>7}", "run", "steps", "sim s", "wall s", "RTF");
        for (i, r) in rows.iter().enumerate() {
            println!("{:>4} {:>7} {:>8.2} {:>8.3} {:>6.1}x", i + 1, r.steps, r.sim_seconds, r.wall_seconds, r.real_time_factor());
        }
        println!("best real-time factor: {best:.1}x");
        let v = &last.verdict;
        println!(
            "verdict: {} ({}); lift height {:.3} m, tilt {:.2} deg, slip a {:.4}/{:.4} m b {:.4}/{:.4} m, peak pad force {:.1} N",
            if v.lifted { "lifted" } else { "not lifted" },
            v.reason,
            v.lift_height,
            v.tilt_deg,
            v.slip[0][0],
            v.slip[0][1],
            v.slip[1][0],
            v.slip[1][1],
            v.peak_contact_force
        );
    }
    Ok(())
}
