//! Cross-crate tests live in `tests/tests/`; this library holds their shared fixtures.

use geometry::chair::{Chair, ChairKind};
use grasping::build::{build_template, BuildOptions, Progress, CHAIR_DENSITY};
use grasping::database::Template;
use grasping::synthesis::SynthesisParams;

/// A build without progress output.
pub fn quiet() -> Progress<'static> {
    static S: fn(u64) = |_| {};
    static K: fn(usize) = |_| {};
    Progress { samples_done: &S, kept: &K }
}

/// Template `kind:seed` with cell-aware hypotheses (every kept pair executable by
/// the arms with the lift) and a small evaluation budget (1,500 samples, 400 pair
/// evaluations, 12 grasps): seconds to build, enough for an episode.
pub fn cell_template(kind: ChairKind, seed: u64) -> Template {
    let chair = Chair::generate(kind, seed);
    let opts = BuildOptions {
        samples: 1500,
        cloud_points: 6000,
        seed: 1,
        synthesis: SynthesisParams { max_grasps: 12, max_evaluations: Some(400), ..Default::default() },
        cell_reach: Some(control::reach::ReachConfig::default()),
        ..Default::default()
    };
    let name = format!("{}:{seed}", kind.name());
    build_template(&name, &name, &chair.mesh(), chair.mass_properties(CHAIR_DENSITY).com, &opts, &quiet()).expect("the template builds").0
}

/// The procedural chair `spec` (e.g. `dining:3`) as an episode's 6 kg world chair.
pub fn world_chair(spec: &str) -> sim::episode::WorldChair {
    let spec = spec.parse::<geometry::ChairSpec>().expect("a chair spec KIND:SEED");
    sim::episode::WorldChair::load(&sim::episode::ChairSource::Procedural(spec), 6.0).expect("a procedural chair loads")
}
