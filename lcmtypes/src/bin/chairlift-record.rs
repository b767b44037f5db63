//! chairlift-record: record all LCM traffic into MCAP, or replay a recording.
//!
//!   chairlift-record F.mcap [--duration S] [--channels REGEX] [--json]
//!   chairlift-record --replay F.mcap [--speed X] [--json]
use std::path::{Path, PathBuf};
use std::time::{Duration, Instant};

use anyhow::{bail, Context, Result};
use clap::Parser;
use lcmtypes::record::{self, RecordingFile, RecordSummary};
use lcmtypes::transport::{Lcm, UrlPolicy};

/// Record all chairlift LCM traffic into an MCAP file (message encoding `lcm`,
/// schema = the type's .lcm text, fingerprint in the channel metadata), or play
/// a recording back onto the bus with its recorded timing.
#[derive(Parser, Debug)]
#[command(name = "chairlift-record", version)]
struct Args {
    /// Output MCAP file (recording mode).
    #[arg(required_unless_present = "replay", conflicts_with = "replay")]
    out: Option<PathBuf>,
    /// Play this MCAP file back onto the bus instead of recording.
    #[arg(long, value_name = "F.mcap")]
    replay: Option<PathBuf>,
    /// LCM URL; default $LCM_DEFAULT_URL, else udpm://239.255.76.67:7667?ttl=0.
    #[arg(long)]
    url: Option<String>,
    /// Allow a udpm URL whose ttl is not 0 (traffic may leave this host).
    #[arg(long)]
    allow_nonzero_ttl: bool,
    /// Record only channels matching this regular expression (liblcm syntax).
    #[arg(long, default_value = ".*")]
    channels: String,
    /// Stop recording after this many seconds (default: until SIGINT/SIGTERM).
    #[arg(long, value_name = "SECONDS", allow_negative_numbers = true)]
    duration: Option<f64>,
    /// Chunk compression of the recording: none, zstd or lz4.
    #[arg(long, default_value = "zstd")]
    compression: record::Compression,
    /// Replay speed multiplier (2 = twice as fast).
    #[arg(long, default_value_t = 1.0, allow_negative_numbers = true)]
    speed: f64,
    /// Print a machine-readable summary on stdout (logs go to stderr).
    #[arg(long)]
    json: bool,
}

fn main() {
    let args = Args::parse();
    if let Err(e) = run(&args) {
        eprintln!("chairlift-record: error: {e:#}");
        std::process::exit(1);
    }
}

fn run(args: &Args) -> Result<()> {
    lcmtypes::shutdown::install_shutdown_handler().context("installing the SIGINT/SIGTERM handler")?;
    let policy = if args.allow_nonzero_ttl { UrlPolicy::AllowNonzeroTtl } else { UrlPolicy::LocalOnly };
    let open_bus = || Lcm::from_url_or_env(args.url.as_deref(), policy).context("opening the LCM bus");
    match (&args.replay, &args.out) {
        (Some(input), _) => {
            if !(args.speed.is_finite() && args.speed > 0.0) {
                bail!("--speed {}: must be a positive number", args.speed);
            }
            let messages = record::read_recording(input).with_context(|| format!("reading {}", input.display()))?;
            replay(args, &open_bus()?, input, &messages)
        }
        (None, Some(out)) => {
            let duration = match args.duration {
                Some(d) if !(d.is_finite() && d > 0.0) => bail!("--duration {d}: must be a positive number of seconds"),
                Some(d) => Some(Duration::from_secs_f64(d)),
                None => None,
            };
            record(args, &mut open_bus()?, out, duration)
        }
        (None, None) => bail!("give an output file to record into, or --replay F.mcap"),
    }
}

fn record(args: &Args, lcm: &mut Lcm, out: &Path, duration: Option<Duration>) -> Result<()> {
    let registry = lcmtypes::record::TypeRegistry::chairlift();
    let mut file = RecordingFile::create_with(out, registry, args.compression).with_context(|| format!("creating {}", out.display()))?;
    eprintln!(
        "chairlift-record: recording {:?} on {} into {} ({:?} compression){}",
        args.channels,
        lcm.url(),
        out.display(),
        args.compression,
        duration.map_or(" until SIGINT/SIGTERM".to_string(), |d| format!(" for {:.1} s", d.as_secs_f64()))
    );
    let start = Instant::now();
    // A spinner with the count on a terminal only (indicatif draws nothing otherwise).
    let spinner = indicatif::ProgressBar::new_spinner();
    spinner.set_style(
        indicatif::ProgressStyle::with_template("{spinner} {elapsed} recording: {msg}").expect("valid template"),
    );
    record::record_until(lcm, &args.channels, file.recorder(), |rec| {
        let s = rec.summary_counts();
        spinner.set_message(format!("{} messages, {:.1} MB", s.0, s.1 as f64 / 1e6));
        spinner.tick();
        lcmtypes::shutdown::shutdown_requested() || duration.is_some_and(|d| start.elapsed() >= d)
    })
    .with_context(|| format!("recording into {}", out.display()))?;
    spinner.finish_and_clear();
    let seconds = start.elapsed().as_secs_f64();
    let summary = file.finish().with_context(|| format!("finishing {}", out.display()))?;
    eprintln!(
        "chairlift-record: wrote {} messages ({} bytes, {} of unknown types) on {} channels to {}",
        summary.messages,
        summary.bytes,
        summary.unknown_messages,
        summary.channels.len(),
        out.display()
    );
    if args.json {
        println!("{}", record_json(out, &summary, seconds, lcmtypes::shutdown::shutdown_requested()));
    }
    Ok(())
}

fn record_json(out: &Path, s: &RecordSummary, seconds: f64, interrupted: bool) -> serde_json::Value {
    serde_json::json!({
        "file": out.display().to_string(),
        "messages": s.messages,
        "bytes": s.bytes,
        "unknown_messages": s.unknown_messages,
        "seconds": seconds,
        "interrupted": interrupted,
        "first_utime": s.first_utime,
        "last_utime": s.last_utime,
        "channels": s.channels.iter().map(|c| serde_json::json!({
            "channel": c.channel, "type": c.type_name, "fingerprint": c.fingerprint,
            "messages": c.messages, "bytes": c.bytes,
        })).collect::<Vec<_>>(),
    })
}

fn replay(args: &Args, lcm: &Lcm, input: &Path, messages: &[record::ReplayMessage]) -> Result<()> {
    eprintln!(
        "chairlift-record: replaying {} messages from {} onto {} at speed {}",
        messages.len(),
        input.display(),
        lcm.url(),
        args.speed
    );
    // A progress bar on a terminal only (indicatif draws nothing otherwise).
    let bar = indicatif::ProgressBar::new(messages.len() as u64);
    bar.set_style(
        indicatif::ProgressStyle::with_template("{bar:40} {pos}/{len} messages, {elapsed} ({msg})")
            .expect("valid template"),
    );
    let summary = record::replay_with_progress(messages, &lcm.publisher(), args.speed, lcmtypes::shutdown::shutdown_flag(), |m| {
        bar.set_message(m.channel.clone());
        bar.inc(1);
    })
    .with_context(|| format!("replaying {}", input.display()))?;
    bar.finish_and_clear();
    eprintln!(
        "chairlift-record: published {} messages in {:.2} s{}",
        summary.messages,
        summary.seconds,
        if summary.interrupted { " (interrupted)" } else { "" }
    );
    if args.json {
        println!(
            "{}",
            serde_json::json!({
                "file": input.display().to_string(),
                "messages": summary.messages,
                "bytes": summary.bytes,
                "recorded_seconds": summary.recorded_seconds,
                "seconds": summary.seconds,
                "speed": args.speed,
                "interrupted": summary.interrupted,
            })
        );
    }
    Ok(())
}
