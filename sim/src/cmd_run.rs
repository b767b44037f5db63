//! `chairlift-sim run`: the depth publisher process (the work is in
//! `sim::node::depth_publisher`).

use std::path::PathBuf;
use std::time::Duration;

use anyhow::{bail, Context, Result};
use geometry::ChairSpec;
use lcmtypes::transport::{Lcm, UrlPolicy};
use perception::node::{install_shutdown_handler, shutdown_requested, utime_now};
use sim::camera::KinectModel;
use sim::node::{DepthPublisher, DepthPublisherConfig};
use sim::scene::Scene;

#[derive(Debug, clap::Args)]
#[command(about = "Publish both depth cameras' frames of one chair on LCM at a steady rate (and a heartbeat)")]
pub struct Args {
    /// Procedural chair KIND:SEED (dining, ladder, armchair, desk, arched, stool)
    #[arg(long, conflicts_with = "mesh", required_unless_present = "mesh")]
    pub chair: Option<String>,
    /// Chair mesh (OBJ, STL, PLY; metres, z up, standing on z = 0)
    #[arg(long)]
    pub mesh: Option<PathBuf>,
    /// LCM URL (default: $LCM_DEFAULT_URL, else udpm://239.255.76.67:7667?ttl=0; udpm must say ttl=0)
    #[arg(long)]
    pub lcm_url: Option<String>,
    /// Prefix of every channel name (default: $CHAIRLIFT_CHANNEL_PREFIX, else none)
    #[arg(long)]
    pub channel_prefix: Option<String>,
    /// Frame pairs per second
    #[arg(long, default_value_t = 2.0)]
    pub rate: f64,
    /// Frame pairs to publish, 0 = until SIGINT/SIGTERM
    #[arg(long, default_value_t = 0)]
    pub frames: u64,
    /// Seed of the depth noise stream (frame k uses sim::node::frame_seed(seed, k))
    #[arg(long, default_value_t = 0)]
    pub seed: u64,
    /// Print a JSON summary on stdout at the end
    #[arg(long)]
    pub json: bool,
}

pub fn run(args: Args) -> Result<()> {
    let (chair_name, mesh) = match (&args.chair, &args.mesh) {
        (Some(spec), None) => {
            let spec: ChairSpec = spec.parse().with_context(|| format!("--chair {spec}"))?;
            (format!("{}:{}", spec.kind.name(), spec.seed), spec.generate().mesh())
        }
        (None, Some(path)) => (path.display().to_string(), sim::scene::load_chair_mesh(path).with_context(|| format!("--mesh {}", path.display()))?.0),
        _ => bail!("give exactly one of --chair KIND:SEED or --mesh FILE"),
    };
    if !(args.rate.is_finite() && args.rate > 0.0) {
        bail!("--rate {}: must be a finite number > 0", args.rate);
    }
    let scene = Scene::new(&mesh).with_context(|| format!("chair {chair_name}"))?;
    let prefix = lcmtypes::channels::resolve_prefix(args.channel_prefix.as_deref())?;
    let lcm = Lcm::from_url_or_env(args.lcm_url.as_deref(), UrlPolicy::LocalOnly).context("opening the LCM bus")?;
    install_shutdown_handler().context("installing the SIGINT/SIGTERM handler")?;
    let config = DepthPublisherConfig { prefix, rate_hz: args.rate, frames: args.frames, seed: args.seed, model: KinectModel::default() };
    let mut node = DepthPublisher::new(scene, config, lcm.publisher())?;
    eprintln!("chairlift-sim: publishing {chair_name} on {} at {} Hz", lcm.url(), args.rate);
    while !shutdown_requested() && !node.done() {
        let report = node.step(utime_now())?;
        // Sleep until the next frame (or heartbeat), waking often to see a signal.
        let wait_us = report.next_due.map_or(0, |due| due - utime_now()).clamp(0, 50_000);
        std::thread::sleep(Duration::from_micros(wait_us as u64));
    }
    let stopped = if shutdown_requested() { "on a signal" } else { "after the last frame" };
    eprintln!("chairlift-sim: stopped {stopped}: {} frame pairs, {} heartbeats", node.frames_sent(), node.heartbeats_sent());
    if args.json {
        println!("{}", serde_json::json!({"chair": chair_name, "frames": node.frames_sent(), "heartbeats": node.heartbeats_sent(), "seed": args.seed}));
    }
    Ok(())
}
