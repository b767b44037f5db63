//! `chairlift-sim render`: both depth cameras' frames of one chair (the work is
//! in `sim::camera::command`).

pub use sim::camera::command::RenderArgs as Args;

pub fn run(args: Args) -> anyhow::Result<()> {
    sim::camera::command::run(&args)
}
