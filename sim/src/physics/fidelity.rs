//! How well a physics body (a union of convex pieces) matches the chair mesh.
//!
//! [`measure`] samples both surfaces (area-uniform, seeded) and reports:
//! - mesh → body: the share of mesh samples within [`FidelityOptions::within`]
//!   of the body (distance to the solid union of the pieces, 0 inside one) and
//!   the 95th percentile of that distance: where the chair has a surface the
//!   body has material;
//! - body → mesh: the share of the body's surface samples within the distance of
//!   the mesh's surface, and the 95th percentile, twice: over every piece's whole
//!   surface (`body_all_*`), and over its exposed part only (`body_*`: samples a
//!   small step outside their own piece does not land in another piece, i.e. the
//!   outer surface of the union, the part a gripper can touch);
//! - volumes: the union of the pieces and, where the mesh is made of closed
//!   parts, the mesh's (Monte Carlo on the same seeded points; a point is in
//!   a closed part when a ray from it crosses that part an odd number of
//!   times, which does not depend on winding), and the share of the body's
//!   volume outside the mesh, the space the body fills and the chair does not.

use super::decompose::{hull_surface, hulls_compound, is_exposed, sample_hulls, HullSurface};
use geometry::sampling::area::AreaSampler;
use geometry::TriMesh;
use nalgebra::{Point3, Vector3};
use parry3d_f64::query::{PointQuery, Ray, RayCast};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use rayon::prelude::*;
use std::collections::HashMap;

/// Options of [`measure`].
#[derive(Debug, Clone)]
pub struct FidelityOptions {
    /// Samples of the mesh surface.
    pub mesh_samples: usize,
    /// Samples of the body surface.
    pub body_samples: usize,
    /// Monte Carlo points for the volumes.
    pub volume_samples: usize,
    /// The distance that counts as "on" the other surface (m).
    pub within: f64,
    pub seed: u64,
}

impl Default for FidelityOptions {
    fn default() -> Self {
        FidelityOptions { mesh_samples: 20_000, body_samples: 20_000, volume_samples: 40_000, within: 0.005, seed: 1 }
    }
}

#[derive(Debug, thiserror::Error, PartialEq)]
pub enum FidelityError {
    #[error("fidelity: the mesh has no surface area to sample")]
    EmptyMesh,
    #[error("fidelity: the body has no solid piece")]
    EmptyBody,
    #[error("fidelity: {0}")]
    BadOption(String),
}

/// The figures of [`measure`] (distances in m, shares in 0..=1).
#[derive(Debug, Clone, serde::Serialize)]
pub struct Fidelity {
    pub pieces: usize,
    pub within_m: f64,
    /// Mesh samples within `within_m` of the body.
    pub mesh_within: f64,
    pub mesh_p95_m: f64,
    /// Exposed body-surface samples within `within_m` of the mesh surface.
    pub body_within: f64,
    pub body_p95_m: f64,
    /// Share of the body's surface that is exposed.
    pub body_exposed_share: f64,
    /// All body-surface samples (interior faces too) within `within_m` of the mesh.
    pub body_all_within: f64,
    pub body_all_p95_m: f64,
    /// Volume of the union of the pieces (m³, Monte Carlo).
    pub body_volume_m3: f64,
    /// The mesh's volume when every part is closed (m³, Monte Carlo), else None.
    pub mesh_volume_m3: Option<f64>,
    /// Share of the body's volume outside the mesh (when the mesh volume is known).
    pub body_outside_mesh: Option<f64>,
}

impl Fidelity {
    /// Both shares at least `share` (the goal: 0.95).
    pub fn meets(&self, share: f64) -> bool {
        self.mesh_within >= share && self.body_within >= share
    }
}

/// Measures the body `hulls` (convex hull point sets, in the mesh's frame) against `mesh`.
pub fn measure(mesh: &TriMesh, hulls: &[Vec<Point3<f64>>], opts: &FidelityOptions) -> Result<Fidelity, FidelityError> {
    if opts.mesh_samples == 0 || opts.body_samples == 0 || opts.volume_samples == 0 {
        return Err(FidelityError::BadOption("sample counts must be positive".into()));
    }
    if !(opts.within > 0.0 && opts.within.is_finite()) {
        return Err(FidelityError::BadOption(format!("within {} m must be positive", opts.within)));
    }
    let sampler = AreaSampler::new(mesh).ok_or(FidelityError::EmptyMesh)?;
    let surface = mesh.try_to_parry().map_err(|_| FidelityError::EmptyMesh)?;
    let union = hulls_compound(hulls).ok_or(FidelityError::EmptyBody)?;
    let mut rng = ChaCha8Rng::seed_from_u64(opts.seed);

    // mesh -> body
    let mesh_pts: Vec<Point3<f64>> = (0..opts.mesh_samples).map(|_| sampler.sample(&mut rng).1).collect();
    let d_mesh: Vec<f64> = mesh_pts.par_iter().map(|p| union.distance_to_local_point(p, true).max(0.0)).collect();

    // body -> mesh
    let surfaces: Vec<HullSurface> = hulls.iter().map(|h| hull_surface(h)).collect();
    let body = sample_hulls(&surfaces, opts.body_samples, &mut rng);
    if body.is_empty() {
        return Err(FidelityError::EmptyBody);
    }
    let d_body: Vec<(f64, bool)> = body
        .par_iter()
        .map(|s| (surface.distance_to_local_point(&s.point, false).max(0.0), is_exposed(s, &union)))
        .collect();
    let all: Vec<f64> = d_body.iter().map(|d| d.0).collect();
    let exposed: Vec<f64> = d_body.iter().filter(|d| d.1).map(|d| d.0).collect();

    // volumes
    let (lo, hi) = mesh.aabb();
    let (blo, bhi) = aabb(hulls.iter().flatten());
    let (lo, hi) = (lo.inf(&blo), hi.sup(&bhi));
    let vol_box = (hi - lo).product();
    let pts: Vec<Point3<f64>> = (0..opts.volume_samples)
        .map(|_| Point3::from(lo.coords + (hi - lo).component_mul(&Vector3::new(rng.random(), rng.random(), rng.random()))))
        .collect();
    let closed = closed_parts(mesh);
    let in_body: Vec<bool> = pts.par_iter().map(|p| union.contains_local_point(p)).collect();
    let n = pts.len() as f64;
    let body_volume = in_body.iter().filter(|b| **b).count() as f64 / n * vol_box;
    let (mesh_volume, outside) = match &closed {
        Some(parts) => {
            let in_mesh: Vec<bool> = pts.par_iter().map(|p| parts.iter().any(|part| part.contains(p))).collect();
            let nm = in_mesh.iter().filter(|b| **b).count() as f64;
            let nb = in_body.iter().filter(|b| **b).count() as f64;
            let out = in_body.iter().zip(&in_mesh).filter(|(b, m)| **b && !**m).count() as f64;
            (Some(nm / n * vol_box), Some(if nb > 0.0 { out / nb } else { 0.0 }))
        }
        None => (None, None),
    };

    let share = |d: &[f64]| if d.is_empty() { 0.0 } else { d.iter().filter(|x| **x <= opts.within).count() as f64 / d.len() as f64 };
    Ok(Fidelity {
        pieces: hulls.len(),
        within_m: opts.within,
        mesh_within: share(&d_mesh),
        mesh_p95_m: percentile(&d_mesh, 0.95),
        body_within: share(&exposed),
        body_p95_m: percentile(&exposed, 0.95),
        body_exposed_share: exposed.len() as f64 / all.len() as f64,
        body_all_within: share(&all),
        body_all_p95_m: percentile(&all, 0.95),
        body_volume_m3: body_volume,
        mesh_volume_m3: mesh_volume,
        body_outside_mesh: outside,
    })
}

fn aabb<'a>(points: impl Iterator<Item = &'a Point3<f64>>) -> (Point3<f64>, Point3<f64>) {
    let mut lo = Point3::from(Vector3::repeat(f64::INFINITY));
    let mut hi = Point3::from(Vector3::repeat(f64::NEG_INFINITY));
    for p in points {
        lo = lo.inf(p);
        hi = hi.sup(p);
    }
    (lo, hi)
}

/// The `q` quantile (0..=1) of the values (nearest rank); 0 for none.
pub fn percentile(values: &[f64], q: f64) -> f64 {
    if values.is_empty() {
        return 0.0;
    }
    let mut v = values.to_vec();
    v.sort_by(f64::total_cmp);
    let i = ((q * v.len() as f64).ceil() as usize).clamp(1, v.len()) - 1;
    v[i]
}

/// One closed connected part of a mesh, for inside tests by ray parity.
struct ClosedPart {
    mesh: parry3d_f64::shape::TriMesh,
    lo: Point3<f64>,
    hi: Point3<f64>,
}

impl ClosedPart {
    /// Odd number of crossings along a fixed, oblique ray direction.
    fn contains(&self, p: &Point3<f64>) -> bool {
        if (0..3).any(|i| p[i] < self.lo[i] || p[i] > self.hi[i]) {
            return false;
        }
        let dir = Vector3::new(0.5773, 0.5901, 0.5644).normalize();
        let mut origin = *p;
        let mut crossings = 0;
        for _ in 0..256 {
            match self.mesh.cast_local_ray(&Ray::new(origin, dir), 10.0, false) {
                Some(t) => {
                    crossings += 1;
                    origin = origin + dir * (t + 1e-7);
                }
                None => break,
            }
        }
        crossings % 2 == 1
    }
}

/// The mesh's parts if every one is closed (every edge shared by exactly two of
/// its triangles), else None: then the mesh has no meaningful volume.
fn closed_parts(mesh: &TriMesh) -> Option<Vec<ClosedPart>> {
    let parts = mesh.parts();
    let mut edges: HashMap<(u32, u32), u32> = HashMap::new();
    for t in &mesh.triangles {
        for e in 0..3 {
            let (a, b) = (t[e], t[(e + 1) % 3]);
            *edges.entry((a.min(b), a.max(b))).or_default() += 1;
        }
    }
    if edges.values().any(|c| *c != 2) {
        return None;
    }
    let mut out = Vec::new();
    for k in 0..parts.count as u32 {
        let tris: Vec<[u32; 3]> = mesh.triangles.iter().zip(&parts.of_triangle).filter(|(_, p)| **p == k).map(|(t, _)| *t).collect();
        let part = TriMesh::new(mesh.vertices.clone(), tris);
        let m = part.try_to_parry().ok()?;
        let (lo, hi) = aabb(part.triangles.iter().flat_map(|t| t.iter()).map(|i| &mesh.vertices[*i as usize]));
        out.push(ClosedPart { mesh: m, lo, hi });
    }
    Some(out)
}

#[cfg(test)]
mod tests {
    use super::*;
    use geometry::chair::PartShape;

    fn box_mesh() -> TriMesh {
        PartShape::Cuboid { half_extents: Vector3::new(0.2, 0.15, 0.1) }.local_mesh()
    }

    fn scaled(points: &[Point3<f64>], s: f64) -> Vec<Point3<f64>> {
        points.iter().map(|p| Point3::from(p.coords * s)).collect()
    }

    #[test]
    fn a_box_is_its_own_body_and_a_bloated_or_shrunk_hull_is_not() {
        let mesh = box_mesh();
        let opts = FidelityOptions { mesh_samples: 4000, body_samples: 4000, volume_samples: 20_000, ..Default::default() };
        let own = measure(&mesh, &[mesh.vertices.clone()], &opts).unwrap();
        assert_eq!((own.mesh_within, own.body_within, own.body_all_within), (1.0, 1.0, 1.0), "{own:?}");
        assert!(own.mesh_p95_m < 1e-9 && own.body_p95_m < 1e-9);
        let vol = own.mesh_volume_m3.unwrap();
        assert!((vol - 0.4 * 0.3 * 0.2).abs() < 0.03 * vol, "{vol}");
        assert!((own.body_volume_m3 / vol - 1.0).abs() < 1e-9 && own.body_outside_mesh.unwrap() < 1e-9);
        assert!(own.meets(0.95));

        // 10 % larger: 10-20 mm outside every face; the box is inside it
        let bloated = measure(&mesh, &[scaled(&mesh.vertices, 1.1)], &opts).unwrap();
        assert_eq!(bloated.mesh_within, 1.0);
        assert!(bloated.body_within < 0.01 && bloated.body_p95_m > 0.009, "{bloated:?}");
        assert!((bloated.body_volume_m3 / vol - 1.331).abs() < 0.05, "{bloated:?}");
        assert!((bloated.body_outside_mesh.unwrap() - (1.0 - 1.0 / 1.331)).abs() < 0.03);
        assert!(!bloated.meets(0.95));

        // 10 % smaller: the box's surface is 10-20 mm from the body
        let shrunk = measure(&mesh, &[scaled(&mesh.vertices, 0.9)], &opts).unwrap();
        assert!(shrunk.mesh_within < 0.01 && shrunk.mesh_p95_m > 0.009, "{shrunk:?}");
        assert!(!shrunk.meets(0.95));
    }

    #[test]
    fn two_boxes_meeting_have_their_shared_face_unexposed() {
        // the box as two halves: the cut face is inside the union, not its surface
        let mesh = box_mesh();
        let half = |sx: f64| -> Vec<Point3<f64>> {
            mesh.vertices.iter().map(|p| Point3::new(if p.x * sx > 0.0 { p.x } else { 0.0 }, p.y, p.z)).collect()
        };
        let opts = FidelityOptions { mesh_samples: 2000, body_samples: 8000, volume_samples: 5000, ..Default::default() };
        let f = measure(&mesh, &[half(1.0), half(-1.0)], &opts).unwrap();
        assert_eq!((f.mesh_within, f.body_within), (1.0, 1.0), "{f:?}");
        // the two cut faces are 2 × 0.3 × 0.2 of the 2 × 0.4 × 0.3 + … surface: all samples see them
        let cut = 2.0 * 0.3 * 0.2 / (mesh.area() + 2.0 * 0.3 * 0.2);
        assert!((f.body_exposed_share - (1.0 - cut)).abs() < 0.03, "{f:?} {cut}");
        assert!(f.body_all_within < 1.0 - cut + 0.05);
    }

    #[test]
    fn bad_options_and_empty_inputs_are_errors() {
        let mesh = box_mesh();
        let bad = FidelityOptions { within: -1.0, ..Default::default() };
        assert!(matches!(measure(&mesh, &[mesh.vertices.clone()], &bad), Err(FidelityError::BadOption(_))));
        assert_eq!(measure(&mesh, &[], &FidelityOptions::default()).unwrap_err(), FidelityError::EmptyBody);
        assert_eq!(measure(&TriMesh::default(), &[mesh.vertices.clone()], &FidelityOptions::default()).unwrap_err(), FidelityError::EmptyMesh);
        assert_eq!(percentile(&[3.0, 1.0, 2.0, 4.0], 0.5), 2.0);
        assert_eq!(percentile(&[], 0.95), 0.0);
    }
}
