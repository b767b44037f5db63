//! Issue 7's "done when": for the database grasps of each procedural chair kind at
//! the origin, at least one dual grasp is reachable by both arms without collision.
//!
//! Per kind (seed fixed): a database template built in-process through the grasping
//! library (small sample count, capped exact synthesis so it takes seconds), then
//! `control::reach::assess_dual` on every kept dual grasp with the chair's own mesh
//! as the obstacle, under both definitions:
//! * paper (`lift: None`): nearest arm, IK within limits, whole arm free of chair,
//!   floor and other arm at the grasp and along the approach;
//! * ours (default `ReachConfig`): the same plus the 0.3 m lift.
//!
//! Two databases per kind: the paper's, and the cell-aware one
//! (`BuildOptions::cell_reach`, `build-db --cell-reach`). Asserted: the paper's
//! database has a dual grasp reachable under the paper's definition on every kind;
//! the cell-aware one has one reachable with the lift on every kind, and at least as
//! many as the paper's database; every grasp reachable with the lift is reachable
//! without it (the lift only adds checks). Both counts are printed (`cargo test --release -p tests --test
//! reach_database -- --nocapture`); control/README.md holds the table.

use control::collision::{ChairObstacle, Scene};
use control::reach::{assess_dual, GraspStatus, ReachConfig};
use geometry::chair::{Chair, ChairKind};
use grasping::build::{build_template, BuildOptions, CHAIR_DENSITY};
use grasping::synthesis::SynthesisParams;
use std::collections::BTreeMap;
use tests::quiet;

const CHAIR_SEED: u64 = 0;
const BUILD_SEED: u64 = 1;

fn options(cell_reach: Option<ReachConfig>) -> BuildOptions {
    BuildOptions {
        samples: 2000,
        cloud_points: 8000,
        seed: BUILD_SEED,
        synthesis: SynthesisParams { max_evaluations: Some(400), ..Default::default() },
        cell_reach,
        ..Default::default()
    }
}

fn status_name(s: &GraspStatus) -> String {
    match s {
        GraspStatus::Reachable => "reachable".into(),
        GraspStatus::NoIk { .. } => "no_ik".into(),
        GraspStatus::NoPath { phase } => format!("no_path@{phase:?}"),
        GraspStatus::Collision { phase, with, .. } => {
            let w = format!("{with:?}");
            format!("collision@{phase:?}:{}", w.split([' ', '{', '(']).next().unwrap_or(""))
        }
    }
}

struct Row {
    kept: usize,
    hypotheses: usize,
    dropped: usize,
    paper: usize,
    lift: usize,
    why: BTreeMap<String, usize>,
}

/// Build the template of `kind` and count its dual grasps reachable under both definitions.
fn measure(kind: ChairKind, cell_reach: Option<ReachConfig>) -> Row {
    let paper = ReachConfig { lift: None, ..ReachConfig::default() };
    let ours = ReachConfig::default();
    let chair = Chair::generate(kind, CHAIR_SEED);
    let mesh = chair.mesh();
    let name = format!("{}:{CHAIR_SEED}", kind.name());
    let (template, report) = build_template(&name, &name, &mesh, chair.mass_properties(CHAIR_DENSITY).com, &options(cell_reach), &quiet()).unwrap();
    let scene = Scene::ur10_cell(Some(ChairObstacle::from_mesh(&mesh).unwrap()));
    let mut row = Row { kept: template.grasps.len(), hypotheses: report.counts.accepted, dropped: report.unreachable_hypotheses, paper: 0, lift: 0, why: BTreeMap::new() };
    for g in &template.grasps {
        let x = [g.arms[0].X_WG, g.arms[1].X_WG];
        let rp = assess_dual(&scene, &x, [None, None], &paper);
        let ro = assess_dual(&scene, &x, [None, None], &ours);
        assert!(!ro.reachable || rp.reachable, "{name}: reachable with the lift but not without it");
        row.paper += rp.reachable as usize;
        row.lift += ro.reachable as usize;
        if !ro.reachable {
            for r in &ro.grasps {
                *row.why.entry(format!("{}:{}", r.arm.name(), status_name(&r.status))).or_default() += 1;
            }
        }
    }
    row
}

#[test]
fn database_grasps_of_every_procedural_kind_include_a_reachable_dual_grasp() {
    let mut failures = Vec::new();
    eprintln!("database      kind      hyps  dropped  kept  reachable(no lift)  reachable(lift)   why not (lift definition)");
    for kind in ChairKind::ALL {
        let mut paper_lift = 0;
        for (label, cell) in [("paper", None), ("cell-reach", Some(ReachConfig::default()))] {
            let r = measure(kind, cell);
            if cell.is_none() {
                paper_lift = r.lift;
            } else {
                // The filter only removes what no arm can execute and pairs by the
                // dual check's assignment: it must not lose liftable grasps.
                assert!(r.lift >= paper_lift, "{}: cell-aware database has {} liftable dual grasps, the paper's {paper_lift}", kind.name(), r.lift);
            }
            eprintln!("{label:<13} {:<9} {:>4}  {:>7}  {:>4}  {:>18}  {:>15}   {:?}", kind.name(), r.hypotheses, r.dropped, r.kept, r.paper, r.lift, r.why);
            // The paper's database under the paper's definition; the cell-aware
            // database under ours (with the lift).
            let n = if cell.is_none() { r.paper } else { r.lift };
            if n == 0 {
                failures.push(format!("{}:{CHAIR_SEED} ({label})", kind.name()));
            }
        }
    }
    assert!(failures.is_empty(), "no database dual grasp reachable by both arms without collision: {failures:?}");
}
