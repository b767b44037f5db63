//! Online detection end to end (DESIGN.md §3 steps 9-13): a small database of
//! two templates (dining:0, stool:0), an unseen dining chair (dining:7) seen as
//! cameras above see it (surface points whose normal has z > -0.5), `detect`.
//! Checked against the true chair, independently of the detector: the right
//! template, the warped template on the true surface, grasps in force closure
//! on the reconstruction (hull and LP), TCPs and contacts on the true chair,
//! and the ranking order (the CLI's bad input: grasping/tests/detect_cli.rs).

use geometry::chair::{Chair, ChairKind};
use geometry::sampling::sample_surface;
use grasping::analysis::{force_closure_lp, grasp_wrenches, wrench_hull_metrics, Contact};
use grasping::build::{build_template, BuildOptions, CHAIR_DENSITY};
use grasping::database::Template;
use grasping::detect::{detect, DetectParams};
use grasping::synthesis::SynthesisParams;
use grasping::transfer::reconstruct::{distance_to_mesh, mean_distance_to_mesh};
use nalgebra::Point3;

use tests::quiet;

fn template(kind: ChairKind, seed: u64) -> Template {
    let chair = Chair::generate(kind, seed);
    let opts = BuildOptions {
        samples: 600,
        cloud_points: 4000,
        seed: 1,
        synthesis: SynthesisParams { max_grasps: 12, max_evaluations: Some(300), ..Default::default() },
        ..Default::default()
    };
    let name = format!("{}:{seed}", format!("{kind:?}").to_lowercase());
    build_template(&name, &name, &chair.mesh(), chair.mass_properties(CHAIR_DENSITY).com, &opts, &quiet()).unwrap().0
}

/// The surface of the chair that cameras above can see.
fn observed(mesh: &geometry::TriMesh) -> Vec<Point3<f64>> {
    let c = sample_surface(mesh, 6000, 11);
    let n = c.normals.as_ref().unwrap();
    c.points.iter().zip(n).filter(|(_, n)| n.z > -0.5).map(|(p, _)| *p).collect()
}

#[test]
fn unseen_dining_chair_gets_the_dining_template_and_closed_reachable_grasps() {
    let templates = vec![template(ChairKind::Stool, 0), template(ChairKind::Dining, 0)];
    assert!(templates.iter().all(|t| !t.grasps.is_empty()));
    let truth = Chair::generate(ChairKind::Dining, 7).mesh();
    let cloud = observed(&truth);
    let r = detect(&templates, &cloud, &DetectParams::default()).unwrap();
    eprintln!("scores {:?}\nregistration {:?}\ndropped {:?}\nseconds {:?}", r.scores, r.registration, r.dropped, r.seconds);

    // 1. matching: the dining template, clearly ahead of the stool
    assert_eq!(r.template, "dining:0", "{:?}", r.scores);
    assert!(r.scores[0].residual > 1.2 * r.scores[1].residual, "{:?}", r.scores);
    assert!(r.registration.accepted && r.registration.confidence > 0.8, "{:?}", r.registration);

    // 2. the warped template cloud lies on the observed chair: its visible part on
    //    the observed cloud, all of it (hidden points too) on the true surface
    let to_cloud = |p: &Point3<f64>| cloud.iter().map(|q| (p - q).norm()).fold(f64::INFINITY, f64::min);
    let vis: Vec<f64> = r.warped_cloud.iter().zip(&templates[1].cloud.normals).filter(|(_, n)| n.z > 0.1).map(|(p, _)| to_cloud(p)).collect();
    let vis_mean = vis.iter().sum::<f64>() / vis.len() as f64;
    let surf = mean_distance_to_mesh(&r.warped_cloud, &truth.vertices, &truth.triangles);
    let before = mean_distance_to_mesh(&templates[1].cloud.points, &truth.vertices, &truth.triangles);
    eprintln!("warped -> observed (upward-facing points) {vis_mean:.4} m; warped -> true surface {surf:.4} m (template before: {before:.4} m)");
    assert!(vis_mean < 0.015, "warped template {vis_mean} m from the observed cloud");
    assert!(surf < 0.015 && surf < before, "warped template {surf} m from the true surface (before {before})");

    // 3. grasps: in force closure on the reconstruction (checked here, by hull and LP),
    //    contacts on the reconstruction, TCPs and contacts near the true chair
    assert!(!r.grasps.is_empty(), "no grasp survived: {:?}", r.dropped);
    let recon = &r.reconstruction;
    let t = &templates[1];
    // the contact model as detect defines it: com carried by F, r measured on the reconstruction
    let warp = grasping::transfer::Warp::new(&t.cloud.points, &r.warped_cloud, 10, grasping::transfer::WarpOrder::Linear).unwrap();
    let com = warp.apply(&t.contact_model.com);
    let model = grasping::analysis::ContactModel { mu: t.contact_model.mu, com, r: recon.vertices.iter().map(|v| (v - com).norm()).fold(0.0, f64::max) };
    for (k, g) in r.grasps.iter().enumerate() {
        let contacts: Vec<Contact> = g.grasp.arms.iter().flat_map(|a| a.contacts).collect();
        let w = grasp_wrenches(&contacts, &model);
        assert!(force_closure_lp(&w).closed, "grasp {k}: LP says not in force closure");
        assert!(wrench_hull_metrics(&w).origin_inside, "grasp {k}: hull says not in force closure");
        for a in &g.grasp.arms {
            for c in &a.contacts {
                assert!(distance_to_mesh(&c.p, &recon.vertices, &recon.triangles) < 1e-6, "grasp {k}: contact off the reconstruction");
                let d = distance_to_mesh(&c.p, &truth.vertices, &truth.triangles);
                assert!(d < 0.03, "grasp {k}: contact {d} m from the true chair");
            }
            let p = Point3::from(a.X_WG.translation.vector);
            let d = distance_to_mesh(&p, &truth.vertices, &truth.triangles);
            assert!(d < 0.05, "grasp {k}: TCP {d} m from the true chair");
        }
        if k > 0 {
            let prev = &r.grasps[k - 1];
            // detect's order: reachable, then clear of the observed cloud, then robust, then score
            let key = |x: &grasping::detect::DetectedGrasp| (x.reachable(), x.observed_clear(), x.robust);
            assert!(key(prev) > key(g) || (key(prev) == key(g) && prev.score >= g.score), "grasp {k} out of order");
            let reach = g.reach.as_ref().unwrap();
            assert!((g.score - (g.grasp.q + reach.q_reach)).abs() < 1e-12);
        }
    }
    eprintln!("{} grasps, {} reachable; detect {:.3} s", r.grasps.len(), r.grasps.iter().filter(|g| g.reachable()).count(), r.seconds.total);

    // 4. the same chair standing 0.57 m off the origin: still found and fitted
    let off = nalgebra::Vector3::new(0.45, -0.35, 0.0);
    let shifted: Vec<Point3<f64>> = cloud.iter().map(|p| p + off).collect();
    let moved_truth: Vec<Point3<f64>> = truth.vertices.iter().map(|p| p + off).collect();
    let r2 = detect(&templates, &shifted, &DetectParams::default()).unwrap();
    let surf2 = mean_distance_to_mesh(&r2.warped_cloud, &moved_truth, &truth.triangles);
    eprintln!("shifted chair: {} residual {:.4}, warped -> true surface {surf2:.4} m", r2.template, r2.registration.residual);
    assert_eq!(r2.template, "dining:0", "{:?}", r2.scores);
    assert!(surf2 < 0.015, "shifted chair: warped template {surf2} m from the true surface");
    assert!(!r2.grasps.is_empty());
}
