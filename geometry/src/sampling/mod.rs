//! Area-uniform surface sampling with outward normals.
//!
//! Steps ([`sample_surface_with`]):
//! 1. [`area`]: draw triangles with probability proportional to their area and a
//!    uniform point in each (seeded, sequential, so the points depend only on the
//!    mesh and the seed);
//! 2. [`orientation`]: decide for every point which side of its triangle is
//!    outside by *visibility*, not by the file's winding: rays leave each side of
//!    the surface and the side from which more of them escape to infinity is the
//!    outside (ties and fully enclosed cases fall back to the mean free distance).
//!    This works on meshes with unreliable winding, holes, and interpenetrating
//!    parts;
//! 3. points from which no ray escapes on either side lie inside the solid (a leg
//!    top buried in the seat, a glued joint) — they cannot be touched, so they are
//!    dropped and replaced by new draws (see [`SampleOptions::drop_buried`]).

pub mod area;
pub mod orientation;

use crate::{PointCloud, TriMesh};
use orientation::OutwardOracle;
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use rayon::prelude::*;

/// Called with (points kept so far, points wanted) while sampling runs.
pub type Progress = std::sync::Arc<dyn Fn(usize, usize) + Send + Sync>;

/// Options of [`sample_surface_with`].
#[derive(Clone)]
pub struct SampleOptions {
    pub count: usize,
    pub seed: u64,
    /// Drop points inside the solid (no ray escapes from either side).
    pub drop_buried: bool,
    /// Ray directions per point over the whole sphere (about half for each side).
    pub rays: usize,
    /// Progress callback (e.g. an indicatif bar in a binary), called every few
    /// thousand points.
    pub progress: Option<Progress>,
}

impl std::fmt::Debug for SampleOptions {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("SampleOptions")
            .field("count", &self.count)
            .field("seed", &self.seed)
            .field("drop_buried", &self.drop_buried)
            .field("rays", &self.rays)
            .field("progress", &self.progress.is_some())
            .finish()
    }
}

impl SampleOptions {
    pub fn new(count: usize, seed: u64) -> SampleOptions {
        SampleOptions { count, seed, drop_buried: true, rays: 64, progress: None }
    }
}

/// Sampled points with what the sampler knows about each.
#[derive(Debug, Clone, Default)]
pub struct SurfaceSamples {
    /// Points with outward unit normals.
    pub cloud: PointCloud,
    /// Triangle each point lies on.
    pub triangles: Vec<usize>,
    /// Per point: escape fraction of the chosen side minus the other side's
    /// (0 = undecided, 1 = certain).
    pub confidence: Vec<f64>,
    /// Candidates dropped because they were buried inside the solid.
    pub buried_dropped: usize,
    /// Points whose outward side agrees with the triangle's winding.
    pub agree_with_winding: usize,
}

/// `count` area-uniform points with outward normals (see the module docs).
/// An empty mesh gives an empty cloud.
pub fn sample_surface(mesh: &TriMesh, count: usize, seed: u64) -> PointCloud {
    sample_surface_with(mesh, &SampleOptions::new(count, seed)).cloud
}

/// Samples at a density (points per square metre of surface).
pub fn sample_surface_density(mesh: &TriMesh, points_per_m2: f64, seed: u64) -> PointCloud {
    let count = (mesh.area() * points_per_m2).round().max(0.0) as usize;
    sample_surface(mesh, count, seed)
}

/// The full sampler.
pub fn sample_surface_with(mesh: &TriMesh, opts: &SampleOptions) -> SurfaceSamples {
    let mut out = SurfaceSamples {
        cloud: PointCloud { points: Vec::new(), normals: Some(Vec::new()) },
        ..Default::default()
    };
    let Some(sampler) = area::AreaSampler::new(mesh) else {
        return out;
    };
    let Ok(oracle) = OutwardOracle::new(mesh, opts.rays) else {
        return out;
    };
    let mut rng = ChaCha8Rng::seed_from_u64(opts.seed);
    let mut drawn = 0u64;
    // Draw in rounds until enough points survive; a mesh that is buried
    // everywhere (impossible for a real surface) keeps its best guesses at the end.
    for round in 0..8 {
        let missing = opts.count - out.cloud.points.len();
        if missing == 0 {
            break;
        }
        let batch = if round == 0 { missing + missing / 20 + 8 } else { missing * 2 + 8 };
        let candidates: Vec<(usize, nalgebra::Point3<f64>, u64)> = (0..batch)
            .map(|_| {
                let (t, p) = sampler.sample(&mut rng);
                drawn += 1;
                (t, p, drawn)
            })
            .collect();
        let mut oriented = Vec::with_capacity(candidates.len());
        for chunk in candidates.chunks(4096) {
            oriented.par_extend(
                chunk
                    .par_iter()
                    .map(|&(t, p, k)| oracle.orient(p, t, opts.seed.wrapping_mul(0x2545_F491_4F6C_DD1D) ^ k)),
            );
            if let Some(progress) = &opts.progress {
                let kept = out.cloud.points.len() + oriented.len();
                progress(kept.min(opts.count), opts.count);
            }
        }
        let last = round == 7;
        for (&(t, p, _), o) in candidates.iter().zip(&oriented) {
            if out.cloud.points.len() == opts.count {
                break;
            }
            if o.buried && opts.drop_buried && !last {
                out.buried_dropped += 1;
                continue;
            }
            out.cloud.points.push(p);
            out.cloud.normals.as_mut().unwrap().push(o.normal);
            out.triangles.push(t);
            out.confidence.push(o.confidence);
            if o.agrees_with_winding {
                out.agree_with_winding += 1;
            }
        }
    }
    if let Some(progress) = &opts.progress {
        progress(out.cloud.points.len(), opts.count);
    }
    out
}
