//! chairlift-control: UR10 IK, dual-arm plans, and benchmarks (thin layer over
//! the `control` library).

use anyhow::{bail, Context, Result};
use clap::{Parser, Subcommand};
use control::cell::{ik_tcp_world, ArmId};
use control::kinematics::UR10_LIMITS;
use nalgebra::{Isometry3, Quaternion, Translation3, UnitQuaternion};

#[derive(Parser)]
#[command(name = "chairlift-control", version, about = "UR10 kinematics, reachability, dual-arm plans and the joint-setpoint stream")]
struct Cli {
    #[command(subcommand)]
    cmd: Cmd,
}

#[derive(Subcommand)]
enum Cmd {
    /// All analytic IK solutions (within the UR10 limits) for a TCP pose in the world.
    Ik {
        /// Arm: a (base at (1,1,0)) or b (base at (-1,-1,0)).
        #[arg(long)]
        arm: String,
        /// TCP pose in W: X Y Z QW QX QY QZ (m, unit quaternion).
        #[arg(long, num_args = 7, allow_negative_numbers = true, value_names = ["X", "Y", "Z", "QW", "QX", "QY", "QZ"])]
        pose: Vec<f64>,
        /// Also list the ±2π equivalents of each solution that stay within limits.
        #[arg(long)]
        all_wraps: bool,
        /// Machine-readable result on stdout.
        #[arg(long)]
        json: bool,
    },
}

fn parse_pose(v: &[f64]) -> Result<Isometry3<f64>> {
    if v.len() != 7 {
        bail!("--pose: expected 7 numbers X Y Z QW QX QY QZ, got {}", v.len());
    }
    if v.iter().any(|x| !x.is_finite()) {
        bail!("--pose: numbers must be finite, got {v:?}");
    }
    let q = Quaternion::new(v[3], v[4], v[5], v[6]);
    let n = q.norm();
    if (n - 1.0).abs() > 1e-3 {
        bail!("--pose: quaternion (QW QX QY QZ) must have unit norm, got norm {n}");
    }
    Ok(Isometry3::from_parts(Translation3::new(v[0], v[1], v[2]), UnitQuaternion::from_quaternion(q)))
}

fn cmd_ik(arm: &str, pose: &[f64], all_wraps: bool, json: bool) -> Result<()> {
    let arm: ArmId = arm.parse().map_err(anyhow::Error::msg).context("--arm")?;
    let x = parse_pose(pose)?;
    let res = ik_tcp_world(arm, &x);
    let mut sols = res.solutions.clone();
    if all_wraps {
        sols = sols.iter().flat_map(|q| UR10_LIMITS.equivalents(q)).collect();
    }
    if json {
        let out = serde_json::json!({ "arm": arm.name(), "solutions": sols, "status": res.status, "count": sols.len() });
        println!("{}", serde_json::to_string(&out)?);
    } else {
        println!("arm {}: {:?}, {} solution(s)", arm.name(), res.status, sols.len());
        for q in &sols {
            println!("  {}", q.iter().map(|v| format!("{v:+.6}")).collect::<Vec<_>>().join(" "));
        }
    }
    Ok(())
}

fn run() -> Result<()> {
    let cli = Cli::parse();
    match cli.cmd {
        Cmd::Ik { arm, pose, all_wraps, json } => cmd_ik(&arm, &pose, all_wraps, json),
    }
}

fn main() {
    if let Err(e) = run() {
        eprintln!("chairlift-control: error: {e:#}");
        std::process::exit(1);
    }
}
