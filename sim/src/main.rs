//! `chairlift-sim`: thin dispatcher over the simulator's subcommands. Each
//! subcommand lives in its own `cmd_*.rs` beside this file; to add one, add a
//! `mod`, a variant of [`Command`] and a match arm.

use clap::{Parser, Subcommand};
use std::process::ExitCode;

mod cmd_bench;
mod cmd_body;
mod cmd_chair;
mod cmd_episode;
mod cmd_physics_bench;
mod cmd_render;
mod cmd_run;

#[derive(Parser)]
#[command(name = "chairlift-sim", version, about = "chairlift simulator: procedural chairs, depth cameras, physics episodes")]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand)]
enum Command {
    /// Generate one procedural chair: mesh (OBJ or PLY), optional PNG picture.
    Chair(cmd_chair::Args),
    /// Render both depth cameras' frames of one chair on the floor: 16-bit depth PNGs, world-frame PLYs, cameras.json.
    Render(cmd_render::Args),
    /// Real-time factor of the physics lift scene (scripted lift, hand-placed grasps) and its verdict.
    PhysicsBench(cmd_physics_bench::Args),
    /// The simulator on LCM: depth frames; --physics: the arms and grippers like real hardware; --episode: one judged episode (exit 0 lifted, 1 not, 2 error).
    Run(cmd_run::Args),
    /// One grasp-and-lift episode in one process: sense, segment, detect, plan, execute in Bullet, verdict (exit 0 only if lifted).
    Episode(cmd_episode::Args),
    /// The lift benchmark: an episode per chair (procedural of every kind, plus a mesh directory), rows and a summary.
    Bench(cmd_bench::Args),
    /// The chair's physics body (convex pieces) against its mesh: fidelity figures, build time, --png picture, --mesh-dir table.
    Body(cmd_body::Args),
}

/// Commands whose success is not just "no error" (an episode that did not lift exits 1).
fn exit(result: anyhow::Result<ExitCode>) -> ExitCode {
    result.unwrap_or_else(|e| {
        eprintln!("chairlift-sim: error: {e:#}");
        ExitCode::from(2)
    })
}

fn main() -> ExitCode {
    let cli = Cli::parse();
    let result = match cli.command {
        Command::Chair(args) => cmd_chair::run(args),
        Command::Render(args) => cmd_render::run(args),
        Command::PhysicsBench(args) => cmd_physics_bench::run(args),
        Command::Body(args) => cmd_body::run(args),
        // exit codes of its own: 0 lifted / done, 1 episode failed, 2 error
        Command::Run(args) => return cmd_run::main(args),
        Command::Episode(args) => return exit(cmd_episode::run(args)),
        Command::Bench(args) => return exit(cmd_bench::run(args)),
    };
    match result {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("chairlift-sim: error: {e:#}");
            ExitCode::FAILURE
        }
    }
}
