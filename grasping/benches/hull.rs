//! Benchmark of the convex hulls the pair search spends its time in: the 6-D
//! hull of a dual grasp's 32 wrenches (exact v1, epsilon, closure) and the 3-D
//! hulls of the level-1 bound, chairlift's own incremental hull against qhull,
//! on random pairs of dining:0's hypotheses (2,000 samples, seed 1).
//!
//! ```sh
//! cargo bench -p grasping --bench hull
//! CHAIRLIFT_BENCH_HULL_PAIRS=20000 cargo bench -p grasping --bench hull   # more pairs
//! ```
//!
//! Prints a Markdown table: microseconds of thread CPU time per hull (one thread), how often the own
//! hull fell back to qhull, and the largest relative volume difference.

use rand::{Rng, SeedableRng};

use grasping::analysis::convex_hull::convex_hull;
use grasping::analysis::hull::{wrench_hull_metrics, wrench_hull_metrics_qhull};
use grasping::analysis::{grasp_wrenches, ContactModel};
use grasping::build::{BuildOptions, CHAIR_DENSITY};
use grasping::hypothesis::collision::ChairCollider;
use grasping::hypothesis::{sample_hypotheses, OrientedCloud};
use grasping::synthesis::bounds::{hull_volume_3d, hull_volume_3d_qhull};

fn main() {
    let chair = geometry::chair::Chair::generate(geometry::chair::ChairKind::Dining, 0);
    let mesh = chair.mesh();
    let opts = BuildOptions { samples: 2000, seed: 1, ..Default::default() };
    let cloud = geometry::sampling::sample_surface(&mesh, opts.cloud_points, opts.seed);
    let oriented = OrientedCloud::new(cloud.points.clone(), cloud.normals.clone().unwrap_or_default()).expect("sampled cloud");
    let collider = ChairCollider::new(&mesh).expect("chair mesh");
    let (hyps, _) = sample_hypotheses(&oriented, opts.samples, &opts.sampler, &opts.gripper, &collider, &|_| {});
    let com = chair.mass_properties(CHAIR_DENSITY).com;
    let r = mesh.vertices.iter().map(|v| (v - com).norm()).fold(0.0, f64::max);
    let model = ContactModel { mu: opts.mu, com, r };
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(1);
    let count: usize = std::env::var("CHAIRLIFT_BENCH_HULL_PAIRS").ok().and_then(|v| v.parse().ok()).unwrap_or(1000);
    let pairs: Vec<Vec<grasping::analysis::Wrench>> = (0..count)
        .map(|_| {
            let (a, b) = (&hyps[rng.random_range(0..hyps.len())], &hyps[rng.random_range(0..hyps.len())]);
            grasp_wrenches(&[a.contacts[0], a.contacts[1], b.contacts[0], b.contacts[1]], &model)
        })
        .collect();
    let forces: Vec<Vec<nalgebra::Vector3<f64>>> = pairs.iter().map(|w| w.iter().map(|w| w.fixed_rows::<3>(3).into_owned()).collect()).collect();

    // CPU time of this thread, so other load on the machine does not count.
    let thread_seconds = || {
        let mut t = libc::timespec { tv_sec: 0, tv_nsec: 0 };
        // SAFETY: clock_gettime writes one timespec to a valid pointer.
        unsafe { libc::clock_gettime(libc::CLOCK_THREAD_CPUTIME_ID, &mut t) };
        t.tv_sec as f64 + t.tv_nsec as f64 * 1e-9
    };
    let time = |f: &dyn Fn()| {
        let t = thread_seconds();
        f();
        (thread_seconds() - t) * 1e6 / pairs.len() as f64
    };
    let own6 = time(&|| pairs.iter().for_each(|w| { std::hint::black_box(wrench_hull_metrics(w)); }));
    let qh6 = time(&|| pairs.iter().for_each(|w| { std::hint::black_box(wrench_hull_metrics_qhull(w)); }));
    let own3 = time(&|| forces.iter().for_each(|t| { std::hint::black_box(hull_volume_3d(t)); }));
    let qh3 = time(&|| forces.iter().for_each(|t| { std::hint::black_box(hull_volume_3d_qhull(t)); }));
    let fallbacks6 = pairs.iter().filter(|w| convex_hull(w).is_err() && wrench_hull_metrics_qhull(w).full_dimensional).count();
    let fallbacks3 = forces.iter().filter(|t| convex_hull(t).is_err() && hull_volume_3d_qhull(t) > 0.0).count();
    let rel = |a: f64, b: f64| if b > 0.0 { (a - b).abs() / b } else { (a - b).abs() };
    let diff6 = pairs.iter().map(|w| rel(wrench_hull_metrics(w).volume, wrench_hull_metrics_qhull(w).volume)).fold(0.0, f64::max);
    let diff3 = forces.iter().map(|t| rel(hull_volume_3d(t), hull_volume_3d_qhull(t))).fold(0.0, f64::max);
    let facets: f64 = pairs.iter().map(|w| wrench_hull_metrics(w).facets as f64).sum::<f64>() / pairs.len() as f64;
    let created: f64 = pairs.iter().filter_map(|w| convex_hull(w).ok()).map(|h| h.created as f64).sum::<f64>() / pairs.len() as f64;
    println!("mean facets created per 6-D hull: {created:.0}");
    println!("dining:0, {} hypotheses, {} random pairs, one thread", hyps.len(), pairs.len());
    println!("| hull | own µs | qhull µs | speed-up | own fell back to qhull | max rel. volume diff |");
    println!("|---|---|---|---|---|---|");
    println!("| 6-D, 32 wrenches (mean {facets:.0} facets) | {own6:.0} | {qh6:.0} | {:.1}x | {fallbacks6} of {} | {diff6:.1e} |", qh6 / own6, pairs.len());
    println!("| 3-D, 32 torques | {own3:.1} | {qh3:.1} | {:.1}x | {fallbacks3} of {} | {diff3:.1e} |", qh3 / own3, forces.len());
}
