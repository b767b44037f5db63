//! `chairlift-perception register`: CPD of one plain `x y z` cloud onto another,
//! so this implementation can be compared with other CPD programs on identical
//! input (scripts/bench-cpd.py does).

use std::path::PathBuf;

use anyhow::{ensure, Context, Result};
use clap::Args;

use super::cpd::{register_nonrigid, CpdParams, CpdStatus};
use super::matching::mean_nearest_distance;
use super::normalize::Normalization;
use super::xyz::{read_xyz, write_xyz};

#[derive(Debug, Args)]
pub struct RegisterArgs {
    /// Template cloud (moves), plain `x y z` lines
    #[arg(long)]
    pub template: PathBuf,
    /// Target cloud (observed), plain `x y z` lines
    #[arg(long)]
    pub target: PathBuf,
    /// Output: the warped template, plain `x y z` lines, template order (written atomically)
    #[arg(long)]
    pub out: PathBuf,
    /// Start from the paper's settings (lambda = beta = 3 in metres, no normalisation, exact kernel)
    #[arg(long)]
    pub paper: bool,
    /// Smoothness weight lambda (pycpd's alpha) [default 0.37; --paper: 3]
    #[arg(long)]
    pub lambda: Option<f64>,
    /// Kernel width beta, in normalised units unless --normalization none [default 14; --paper: 3]
    #[arg(long)]
    pub beta: Option<f64>,
    /// Iteration cap [default 30]
    #[arg(long)]
    pub iterations: Option<usize>,
    /// Outlier weight w in [0, 1) [default 0]
    #[arg(long)]
    pub w: Option<f64>,
    /// Relative change of the negative log-likelihood that counts as converged [default 1e-5]
    #[arg(long)]
    pub tolerance: Option<f64>,
    /// Low-rank kernel with K eigenpairs; 0 = exact kernel [default 20; --paper: 0]
    #[arg(long)]
    pub low_rank: Option<usize>,
    /// none | joint | separate (reference C++ CPD) [default joint; --paper: none]
    #[arg(long)]
    pub normalization: Option<Normalization>,
    /// Initial sigma2 in normalised units; 0 = CPD's all-pairs variance [default 0.08; --paper: 0]
    #[arg(long)]
    pub sigma2_init: Option<f64>,
    /// Truncated E-step: per column, drop less than this share of its mass; 0 = dense [default 1e-6; --paper: 0]
    #[arg(long)]
    pub truncation: Option<f64>,
    /// Run the E-step on one thread
    #[arg(long)]
    pub serial: bool,
    /// Seed of the low-rank eigensolver's random start
    #[arg(long, default_value_t = 0)]
    pub seed: u64,
    /// Ground-truth positions of the template points (same rows): report the mean error
    #[arg(long)]
    pub ground_truth: Option<PathBuf>,
    /// Print the result as JSON on stdout
    #[arg(long)]
    pub json: bool,
}

pub fn params_from(args: &RegisterArgs) -> CpdParams {
    let mut p = if args.paper { CpdParams::paper() } else { CpdParams::default() };
    if let Some(v) = args.lambda {
        p.lambda = v;
    }
    if let Some(v) = args.beta {
        p.beta = v;
    }
    if let Some(v) = args.iterations {
        p.max_iterations = v;
    }
    if let Some(v) = args.w {
        p.w = v;
    }
    if let Some(v) = args.tolerance {
        p.tolerance = v;
    }
    if let Some(k) = args.low_rank {
        p.low_rank = if k == 0 { None } else { Some(k) };
    }
    if let Some(n) = args.normalization {
        p.normalization = n;
    }
    if let Some(s) = args.sigma2_init {
        p.sigma2_init = if s == 0.0 { None } else { Some(s) };
    }
    if let Some(e) = args.truncation {
        p.truncation = if e == 0.0 { None } else { Some(e) };
    }
    p.parallel = !args.serial;
    p.seed = args.seed;
    p
}

pub fn run(args: &RegisterArgs) -> Result<()> {
    let template = read_xyz(&args.template).context("reading --template")?;
    let target = read_xyz(&args.target).context("reading --target")?;
    let gt = match &args.ground_truth {
        Some(p) => {
            let g = read_xyz(p).context("reading --ground-truth")?;
            ensure!(
                g.len() == template.len(),
                "--ground-truth {}: {} points, the template has {}",
                p.display(),
                g.len(),
                template.len()
            );
            Some(g)
        }
        None => None,
    };
    let params = params_from(args);
    let r = register_nonrigid(&template, &target, &params).context("registration")?;
    write_xyz(&args.out, &r.warped).context("writing --out")?;
    let error = gt.as_ref().map(|g| r.warped.iter().zip(g).map(|(a, b)| (a - b).norm()).sum::<f64>() / g.len() as f64);
    let fit = mean_nearest_distance(&r.warped, &target);
    if args.json {
        let mut j = serde_json::json!({
            "iterations": r.stats.iterations,
            "sigma2": r.stats.sigma2_input_units,
            "sigma2_normalized": r.stats.sigma2,
            "seconds": r.stats.seconds,
            "status": r.status,
            "converged": r.status == CpdStatus::Converged,
            "template_points": template.len(),
            "target_points": target.len(),
            "fit": fit,
            "rank": r.stats.rank,
            "kernel_captured": r.stats.kernel_captured,
            "kernel_iterations": r.stats.kernel_iterations,
            "setup_seconds": r.stats.setup_seconds,
            "estep_seconds": r.stats.estep_seconds,
            "pairs_share": r.stats.pairs_share,
            "params": params,
        });
        if let Some(e) = error {
            j["error"] = serde_json::json!(e);
        }
        println!("{}", serde_json::to_string_pretty(&j)?);
    } else {
        println!(
            "{:?} after {} iterations in {:.3} s: sigma2 {:.3e} m^2, fit {:.1} mm{}",
            r.status,
            r.stats.iterations,
            r.stats.seconds,
            r.stats.sigma2_input_units,
            fit * 1e3,
            error.map(|e| format!(", error {:.1} mm", e * 1e3)).unwrap_or_default()
        );
    }
    Ok(())
}
