//! `run --db DB [--lcm-url U] [--channel-prefix P] [--seed S] [--clouds N] [--json]`:
//! the grasp-selection process on LCM ([`crate::node::GraspingNode`]): segmented
//! chair clouds in, ranked dual grasp sets and DETECT statuses out, heartbeat,
//! until SIGINT/SIGTERM (or `--clouds` handled). `--json`: the counters on stdout
//! at the end (keys `clouds bad_messages superseded grasp_sets failures`).

use std::path::PathBuf;
use std::time::Duration;

use anyhow::Context;

use crate::detect::DetectParams;
use crate::node::{CloudOutcome, GraspingConfig, GraspingNode, PROCESS_NAME};
use lcmtypes::transport::{Lcm, UrlPolicy};
use perception::node::{install_shutdown_handler, shutdown_requested};

#[derive(Debug, clap::Args)]
#[command(about = "Serve on LCM: detect ranked dual grasps on every segmented chair cloud, publish them and a DETECT status")]
pub struct RunArgs {
    /// Grasp database file (build-db).
    #[arg(long)]
    pub db: PathBuf,
    /// LCM URL (default: $LCM_DEFAULT_URL, else udpm://239.255.76.67:7667?ttl=0; udpm must say ttl=0)
    #[arg(long)]
    pub lcm_url: Option<String>,
    /// Prefix of every channel name (default: $CHAIRLIFT_CHANNEL_PREFIX, else none)
    #[arg(long)]
    pub channel_prefix: Option<String>,
    /// Seed of the registration's random eigensolver start.
    #[arg(long, default_value_t = 0)]
    pub seed: u64,
    /// Stop after this many clouds were detected on (0 = serve until SIGINT/SIGTERM).
    #[arg(long, default_value_t = 0)]
    pub clouds: u64,
    /// Print a JSON summary (counters) on stdout at the end.
    #[arg(long)]
    pub json: bool,
}

pub fn run(a: &RunArgs) -> anyhow::Result<()> {
    let templates = crate::database::load(&a.db).context("--db")?;
    if templates.is_empty() {
        anyhow::bail!("--db {}: the database holds no template", a.db.display());
    }
    let prefix = lcmtypes::channels::resolve_prefix(a.channel_prefix.as_deref()).context("--channel-prefix")?;
    let mut lcm = Lcm::from_url_or_env(a.lcm_url.as_deref(), UrlPolicy::LocalOnly).context("opening the LCM bus")?;
    install_shutdown_handler().context("installing the SIGINT/SIGTERM handler")?;
    let mut params = DetectParams::default();
    params.cpd.seed = a.seed;
    let names: Vec<String> = templates.iter().map(|t| t.name.clone()).collect();
    let mut node = GraspingNode::new(&mut lcm, templates, GraspingConfig { prefix, params }).context("subscribing to the cloud channel")?;
    eprintln!("{PROCESS_NAME}: serving on {} (channel {}, templates {names:?})", lcm.url(), node.cloud_channel());
    let handled = |n: &GraspingNode| n.stats().grasp_sets + n.stats().failures;
    while !shutdown_requested() && (a.clouds == 0 || handled(&node) < a.clouds) {
        node.step(&mut lcm, Duration::from_millis(100)).context("serving")?;
        for o in node.take_outcomes() {
            if let CloudOutcome::Published { utime, set, status } = o {
                let reachable = set.grasps.iter().filter(|g| g.reachable).count();
                eprintln!(
                    "{PROCESS_NAME}: cloud at {utime}: template {}, {} grasps ({reachable} reachable), registration RMS {:.4} m, {:.3} s",
                    set.template_name,
                    set.num_grasps,
                    set.registration_rms,
                    status.stage_seconds.last().copied().unwrap_or(0.0)
                );
            } // failures are logged by the node
        }
    }
    let s = node.stats();
    if a.json {
        println!("{}", serde_json::to_string(s)?);
    }
    eprintln!("{PROCESS_NAME}: stopped after {} grasp sets ({} failures, {} bad messages)", s.grasp_sets, s.failures, s.bad_messages);
    Ok(())
}
