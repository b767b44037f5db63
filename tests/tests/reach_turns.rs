//! `BuildOptions::cell_reach_turns` (`build-db --cell-reach --cell-reach-turns 4`):
//! a chair in the cell may face another way than its template (the paper's
//! chair faces +y, the procedural ones +x). A database built for the template
//! as it stands keeps grasps the cell can use in that orientation only; built
//! for four quarter turns it must also hold dual grasps the cell can use with
//! the chair turned, and still some for the chair as it stands.
//!
//! Per database (dining:0, small sample count, capped synthesis): every kept
//! dual grasp is turned with the chair by 90° about the footprint centre and
//! checked with `control::reach::assess_dual` (lift included) against the
//! turned chair.

use control::collision::{ChairObstacle, Scene};
use control::reach::{assess_dual, ReachConfig};
use geometry::chair::{Chair, ChairKind};
use grasping::build::{build_template, footprint_turn, BuildOptions, CHAIR_DENSITY};
use grasping::synthesis::SynthesisParams;
use tests::quiet;

/// Dual grasps of a dining:0 database built for `turns`, reachable with the
/// chair as it stands and turned by a quarter turn.
fn reachable(turns: usize) -> (usize, [usize; 2]) {
    let chair = Chair::generate(ChairKind::Dining, 0);
    let mesh = chair.mesh();
    let opts = BuildOptions {
        samples: 2000,
        cloud_points: 8000,
        seed: 1,
        synthesis: SynthesisParams { max_evaluations: Some(400), ..Default::default() },
        cell_reach: Some(ReachConfig::default()),
        cell_reach_turns: turns,
        ..Default::default()
    };
    let (template, _) = build_template("dining:0", "dining:0", &mesh, chair.mass_properties(CHAIR_DENSITY).com, &opts, &quiet()).unwrap();
    let mut counts = [0; 2];
    for (k, yaw) in [0.0, std::f64::consts::FRAC_PI_2].into_iter().enumerate() {
        let turn = footprint_turn(&mesh, yaw);
        let scene = Scene::ur10_cell(Some(ChairObstacle::from_mesh(&mesh.transformed(&turn)).unwrap()));
        counts[k] = template.grasps.iter().filter(|g| assess_dual(&scene, &[turn * g.arms[0].X_WG, turn * g.arms[1].X_WG], [None, None], &ReachConfig::default()).reachable).count();
    }
    (template.grasps.len(), counts)
}

#[test]
#[cfg_attr(debug_assertions, ignore = "heavy (two template builds): run with cargo test --release")]
fn a_database_built_for_quarter_turns_serves_a_turned_chair() {
    let (kept1, [standing1, turned1]) = reachable(1);
    let (kept4, [standing4, turned4]) = reachable(4);
    eprintln!("turns 1: {kept1} kept, {standing1} reachable standing, {turned1} turned; turns 4: {kept4} kept, {standing4} standing, {turned4} turned");
    assert!(standing1 > 0 && standing4 > 0, "standing: {standing1} / {standing4}");
    assert!(turned4 > 0 && turned4 > turned1, "turned by 90°: {turned4} (4 turns) vs {turned1} (1 turn)");
}
