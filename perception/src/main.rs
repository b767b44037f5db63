//! `chairlift-perception`: the perception process's command line, a thin
//! dispatcher onto the library (segmentation; registration).

use clap::{Parser, Subcommand};

#[derive(Parser)]
#[command(name = "chairlift-perception", version, about = "chairlift perception: segmentation and registration of depth-camera clouds")]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand)]
enum Command {
    /// Segment the chair from the cameras' world-frame clouds
    Segment(perception::segmentation::command::SegmentArgs),
    /// Time the segmentation stages on the same clouds (median of --repeat runs)
    Bench(perception::segmentation::command::BenchArgs),
    /// Non-rigid CPD of a template cloud onto a target cloud (plain x y z files)
    Register(perception::registration::command::RegisterArgs),
    /// Serve on LCM: depth frame pairs in, segmented chair cloud and status out
    Run(perception::node::RunArgs),
}

fn main() {
    let cli = Cli::parse();
    let result = match cli.command {
        Command::Segment(args) => perception::segmentation::command::run(&args),
        Command::Bench(args) => perception::segmentation::command::run_bench(&args),
        Command::Register(args) => perception::registration::command::run(&args),
        Command::Run(args) => perception::node::run(&args),
    };
    if let Err(e) = result {
        eprintln!("chairlift-perception: error: {e:#}");
        std::process::exit(1);
    }
}
