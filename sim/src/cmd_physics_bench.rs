//! `chairlift-sim physics-bench`: real-time factor of the lift scene (floor, the
//! chair as a compound body, two force-limited grippers on driven mounts, 1 kHz)
//! running the scripted lift with hand-placed grasps, plus the verdict.

use anyhow::{bail, Context, Result};
use geometry::chair::{Chair, ChairSpec};
use sim::physics::chair_body::{ChairBody, ChairMass};
use sim::physics::lift::{backrest_and_leg_grasps, scripted_lift, LiftConfig};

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
    if a.repeat == 0 || a.repeat > 100 {
        bail!("--repeat {}: must be 1..=100", a.repeat);
    }
    let chair = Chair::generate(a.chair.kind, a.chair.seed);
    let body = ChairBody::from_chair(&chair, ChairMass::Total(a.mass)).with_context(|| format!("chair {}", a.chair))?;
    let Some(grasps) = backrest_and_leg_grasps(&chair) else {
        bail!("chair {}: no front-left leg and backrest plate to place the scripted grasps on", a.chair);
    };
    let cfg = LiftConfig { mu: a.mu, dt: a.dt, ..Default::default() };
    let mut rows = Vec::new();
    for _ in 0..a.repeat {
        let out = scripted_lift(&body, grasps, &cfg).context("lift simulation")?;
        rows.push(out);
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
            "dt": a.dt,
            "mu": a.mu,
            "pieces": body.pieces.len(),
            "runs": runs,
            "best_real_time_factor": best,
            "lifted": last.verdict.lifted,
            "reason": last.verdict.reason,
            "verdict": last.verdict,
        });
        println!("{}", serde_json::to_string_pretty(&v)?);
    } else {
        println!("lift scene: chair {} ({} convex pieces, {:.1} kg), 2 grippers, dt {} s, mu {}", a.chair, body.pieces.len(), body.mass, a.dt, a.mu);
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
