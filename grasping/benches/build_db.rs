//! Benchmark of the offline build (DESIGN.md §3 steps 1-7), stage by stage, on
//! the dining template dining:0 and on the paper's own template
//! (../shared/chairs/paper_dining_chair.ply, skipped if absent), plus which
//! constraint of Algorithm 1 rejects the samples.
//!
//! ```sh
//! cargo bench -p grasping --bench build_db        # 10,000 samples, exact (about 30 s per template)
//! CHAIRLIFT_BENCH_SAMPLES=2000 cargo bench -p grasping --bench build_db        # the reference's 2,000 trials
//! CHAIRLIFT_BENCH_MAX_EVALUATIONS=3000 cargo bench -p grasping --bench build_db # at most 3,000 exact pair evaluations
//! ```
//!
//! Prints one table row per template; times are wall seconds of this process
//! (the machine may be shared: compare with `/usr/bin/time` CPU seconds).

use std::path::Path;

use grasping::build::{build_template, shell_centroid, BuildOptions, Progress, CHAIR_DENSITY};
use grasping::gripper::GripperParams;
use grasping::hypothesis::antipodal::{find_antipodal, find_palm_point, tcp_pose};
use grasping::hypothesis::{AntipodalParams, OrientedCloud};
use grasping::synthesis::SynthesisParams;

/// Why Algorithm 1 rejected the samples, step by step: no point within d with a
/// near-opposite normal; such points but none with the closing line within psi of
/// the normal; an antipodal point but no palm point within l; degenerate frame.
#[derive(Default, Debug)]
struct ConstraintBreakdown {
    no_opposite_normal: usize,
    closing_line_off: usize,
    no_palm_point: usize,
    degenerate_frame: usize,
    passed: usize,
}

fn constraint_breakdown(mesh: &geometry::TriMesh, opts: &BuildOptions) -> ConstraintBreakdown {
    let cloud = geometry::sampling::sample_surface(mesh, opts.samples.max(opts.cloud_points), opts.seed);
    let oriented = OrientedCloud::new(cloud.points.clone(), cloud.normals.clone().unwrap_or_default()).expect("sampled cloud");
    let g: &GripperParams = &opts.gripper;
    let p: &AntipodalParams = &opts.sampler;
    let cos_phi = p.phi_deg.to_radians().cos();
    let mut b = ConstraintBreakdown::default();
    for i in 0..opts.samples.min(oriented.len()) {
        let (pi, n) = (oriented.points[i], oriented.normals[i]);
        match find_antipodal(&oriented, i, p, g.d()) {
            None => {
                let opposite = oriented.within(&pi, g.d()).any(|j| (oriented.points[j] - pi).norm() > 1e-9 && oriented.normals[j].dot(&n) <= cos_phi);
                if opposite { b.closing_line_off += 1 } else { b.no_opposite_normal += 1 }
            }
            Some(j) => match find_palm_point(&oriented, i, p, g.l()) {
                None => b.no_palm_point += 1,
                Some(k) => {
                    if tcp_pose(&pi, &oriented.points[j], &n, &oriented.normals[k]).is_some() { b.passed += 1 } else { b.degenerate_frame += 1 }
                }
            },
        }
    }
    b
}

fn env_usize(name: &str) -> Option<usize> {
    std::env::var(name).ok().and_then(|v| v.parse().ok())
}

fn main() {
    let samples = env_usize("CHAIRLIFT_BENCH_SAMPLES").unwrap_or(10_000);
    let max_evaluations = env_usize("CHAIRLIFT_BENCH_MAX_EVALUATIONS");
    let opts = BuildOptions { samples, seed: 1, synthesis: SynthesisParams { max_evaluations, ..Default::default() }, ..Default::default() };
    let mut templates: Vec<(String, geometry::TriMesh, nalgebra::Point3<f64>)> = Vec::new();
    let chair = geometry::chair::Chair::generate(geometry::chair::ChairKind::Dining, 0);
    templates.push(("dining:0".into(), chair.mesh(), chair.mass_properties(CHAIR_DENSITY).com));
    let paper = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../shared/chairs/paper_dining_chair.ply");
    match geometry::TriMesh::load(&paper) {
        Ok(m) => {
            let com = shell_centroid(&m).expect("mesh with area");
            templates.push(("paper_dining_chair".into(), m, com));
        }
        Err(e) => eprintln!("skipping the paper chair: {e}"),
    }
    let quiet_s = |_: u64| {};
    let quiet_k = |_: usize| {};
    let progress = Progress { samples_done: &quiet_s, kept: &quiet_k };
    println!("samples {samples}, seed 1, max evaluations {}", max_evaluations.map_or("none (exact)".into(), |m| m.to_string()));
    println!("| template | accepted / constraints / collision / simulation | acc. % | constr./coll. | constraint rejections: no opposite normal / closing line / no palm / frame | pairs | bounded | evaluated | pruned by NMS | force closure | kept | exact | s: sampling | hypotheses | synthesis | cloud | total |");
    println!("|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|");
    for (name, mesh, com) in &templates {
        let br = constraint_breakdown(mesh, &opts);
        let (_, r) = build_template(name, name, mesh, *com, &opts, &progress).expect("build");
        let (c, s, t) = (r.counts, r.synthesis, r.seconds);
        println!(
            "| {name} | {} / {} / {} / {} | {:.1} | {:.1} | {} / {} / {} / {} | {} | {} | {} | {} | {} | {} | {} | {:.2} | {:.2} | {:.2} | {:.2} | {:.2} |",
            c.accepted, c.rejected_constraints, c.rejected_collision, c.rejected_simulation,
            100.0 * c.accepted as f64 / c.samples as f64,
            c.rejected_constraints as f64 / c.rejected_collision.max(1) as f64,
            br.no_opposite_normal, br.closing_line_off, br.no_palm_point, br.degenerate_frame,
            s.pairs_total, s.pairs_bounded, s.pairs_evaluated, s.pruned_by_nms, s.force_closure_pairs, s.kept, s.exact,
            t.surface_sampling, t.hypotheses, t.synthesis, t.template_cloud, t.total
        );
        assert_eq!(br.no_opposite_normal + br.closing_line_off + br.no_palm_point + br.degenerate_frame, c.rejected_constraints, "{name}: breakdown must partition the constraint rejections");
    }
}
