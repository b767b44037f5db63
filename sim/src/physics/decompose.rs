//! Convex decomposition of a chair mesh into pieces that follow its surface.
//!
//! Bullet needs convex pieces; a chair mesh is not convex. [`decompose`] works
//! part by part (the mesh's connected components, [`TriMesh::parts`]: a leg, a
//! slat, a seat) and takes, for each part, the first of these that stays within
//! [`DecomposeOptions::tolerance`] of the part's own surface:
//!
//! 1. [`PieceKind::PartHull`]: the part's convex hull (a leg, a board, a
//!    polygonal cylinder: exact);
//! 2. [`PieceKind::Vhacd`]: parry's V-HACD on that part alone (closed parts
//!    of more than [`VHACD_MIN_TRIANGLES`] triangles: an open part has no
//!    inside to voxelise), with the hulls rebuilt from the part's own triangles
//!    clipped to each voxel cluster (`compute_exact_convex_hulls`), so a
//!    piece's faces lie on the mesh where the mesh has material. The grid is
//!    relative to the part's box (a thin part gets fine voxels), at most 64
//!    voxels along it, then 128 if that is not faithful;
//! 3. [`PieceKind::Prism`]: thin convex prisms over the part's surface, one per
//!    patch of nearly coplanar triangles whose outline is convex, extruded
//!    ±[`DecomposeOptions::prism_half_thickness`] along the patch normal. They
//!    follow the surface whatever its shape (curved sheets, open shells,
//!    double-sided faces) and do not depend on face winding.
//!
//! "Within tolerance" is judged on samples of the candidate pieces' surfaces
//! that are exposed (not covered by another candidate piece of the same part):
//! at least [`DecomposeOptions::accept_share`] of them within the tolerance of
//! the part's surface. A piece's interior faces where two pieces meet are not
//! the body's surface and are not counted. The same measure, on the whole
//! body, is [`super::fidelity`].

use geometry::TriMesh;
use nalgebra::{Point3, Vector3};
use parry3d_f64::query::PointQuery;
use parry3d_f64::shape::{Compound, ConvexPolyhedron, SharedShape};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use std::collections::HashMap;

/// How a piece was made.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, serde::Serialize)]
#[serde(rename_all = "snake_case")]
pub enum PieceKind {
    /// The convex hull of a whole connected part.
    PartHull,
    /// One V-HACD hull of a part.
    Vhacd,
    /// A thin prism over a surface patch.
    Prism,
}

impl PieceKind {
    pub const ALL: [PieceKind; 3] = [PieceKind::PartHull, PieceKind::Vhacd, PieceKind::Prism];

    pub fn name(self) -> &'static str {
        match self {
            PieceKind::PartHull => "part hull",
            PieceKind::Vhacd => "v-hacd",
            PieceKind::Prism => "prism",
        }
    }
}

/// One convex piece, its points in the mesh's frame.
#[derive(Debug, Clone)]
pub struct Piece {
    pub points: Vec<Point3<f64>>,
    pub kind: PieceKind,
    /// The connected part of the mesh it was made from.
    pub part: u32,
}

/// Options of [`decompose`].
#[derive(Debug, Clone)]
pub struct DecomposeOptions {
    /// A piece's exposed surface must lie within this of the part's surface (m).
    pub tolerance: f64,
    /// Share of exposed surface samples that must be within the tolerance.
    pub accept_share: f64,
    /// At most this many V-HACD voxels along the longest side of a part's box
    /// (fewer for a small part: voxels of half the tolerance). A part is tried
    /// at half of it first, then at it.
    pub vhacd_resolution: u32,
    /// At most this many V-HACD hulls per part.
    pub vhacd_max_hulls: u32,
    /// V-HACD's concavity threshold (relative to the part's size): 0.0001 splits
    /// a bent tube into pieces that follow it.
    pub vhacd_concavity: f64,
    /// Half the thickness of a surface prism (m).
    pub prism_half_thickness: f64,
    /// Patch growth: largest angle between a triangle's normal and the patch's (deg).
    pub patch_angle_deg: f64,
    /// Patch growth: farthest a patch vertex may be from the patch plane (m).
    pub patch_flatness: f64,
    /// Patch growth: at most this many triangles per patch.
    pub patch_max_triangles: usize,
    /// Surface samples per m² of candidate piece surface when judging it (at
    /// least 64 per candidate set).
    pub probe_density: f64,
    /// Seed of the judging samples.
    pub seed: u64,
}

impl Default for DecomposeOptions {
    fn default() -> Self {
        DecomposeOptions {
            tolerance: 0.004,
            accept_share: 0.97,
            vhacd_resolution: 128,
            vhacd_max_hulls: 64,
            vhacd_concavity: 0.0001,
            prism_half_thickness: 0.002,
            patch_angle_deg: 35.0,
            patch_flatness: 0.002,
            patch_max_triangles: 256,
            probe_density: 20_000.0,
            seed: 7,
        }
    }
}

#[derive(Debug, thiserror::Error, PartialEq)]
pub enum DecomposeError {
    #[error("decomposition: {0}")]
    BadOption(String),
    #[error("mesh has no triangle with area to decompose")]
    Empty,
}

/// The decomposition and what it took.
#[derive(Debug, Clone)]
pub struct Decomposition {
    pub pieces: Vec<Piece>,
    /// Connected parts of the mesh.
    pub parts: usize,
}

impl Decomposition {
    /// Pieces of each kind, in [`PieceKind::ALL`] order.
    pub fn count_by_kind(&self) -> [usize; 3] {
        let mut n = [0; 3];
        for p in &self.pieces {
            n[PieceKind::ALL.iter().position(|k| *k == p.kind).unwrap()] += 1;
        }
        n
    }
}

/// Decomposes `mesh` part by part (see the module doc).
pub fn decompose(mesh: &TriMesh, opts: &DecomposeOptions) -> Result<Decomposition, DecomposeError> {
    check_options(opts)?;
    let parts = mesh.parts();
    let mut by_part: Vec<Vec<[u32; 3]>> = vec![Vec::new(); parts.count];
    for (t, k) in mesh.triangles.iter().zip(&parts.of_triangle) {
        by_part[*k as usize].push(*t);
    }
    use rayon::prelude::*;
    let per_part: Vec<Vec<Piece>> = by_part
        .par_iter()
        .enumerate()
        .map(|(k, tris)| {
            let part = compact(&mesh.vertices, tris);
            decompose_part(&part, k as u32, opts)
        })
        .collect();
    let pieces: Vec<Piece> = per_part.into_iter().flatten().collect();
    if pieces.is_empty() {
        return Err(DecomposeError::Empty);
    }
    Ok(Decomposition { pieces, parts: parts.count })
}

fn check_options(o: &DecomposeOptions) -> Result<(), DecomposeError> {
    let bad = |s: String| Err(DecomposeError::BadOption(s));
    if !(o.tolerance > 0.0 && o.tolerance < 0.1) {
        return bad(format!("tolerance {} m must be in (0, 0.1)", o.tolerance));
    }
    if !(o.accept_share > 0.0 && o.accept_share <= 1.0) {
        return bad(format!("accept share {} must be in (0, 1]", o.accept_share));
    }
    if !(o.prism_half_thickness > 0.0 && o.prism_half_thickness <= o.tolerance) {
        return bad(format!("prism half thickness {} m must be in (0, tolerance]", o.prism_half_thickness));
    }
    if !(o.patch_flatness >= 0.0 && o.patch_angle_deg >= 0.0 && o.patch_angle_deg < 90.0 && o.patch_max_triangles >= 1) {
        return bad("patch flatness >= 0, angle in [0, 90) deg and at least one triangle per patch".into());
    }
    if o.vhacd_resolution < 16 || o.vhacd_resolution > 512 || o.vhacd_max_hulls == 0 || !(o.vhacd_concavity > 0.0 && o.vhacd_concavity < 1.0) {
        return bad(format!("V-HACD resolution {} must be 16..=512, max hulls >= 1, concavity in (0, 1)", o.vhacd_resolution));
    }
    if !(o.probe_density > 0.0 && o.probe_density.is_finite()) {
        return bad(format!("probe density {} must be positive", o.probe_density));
    }
    Ok(())
}

/// The triangles `tris` of `vertices` as a mesh of their own vertices only.
fn compact(vertices: &[Point3<f64>], tris: &[[u32; 3]]) -> TriMesh {
    let mut index: HashMap<u32, u32> = HashMap::new();
    let mut out = Vec::new();
    let triangles = tris
        .iter()
        .map(|t| {
            t.map(|v| {
                *index.entry(v).or_insert_with(|| {
                    out.push(vertices[v as usize]);
                    (out.len() - 1) as u32
                })
            })
        })
        .collect();
    TriMesh::new(out, triangles)
}

fn decompose_part(part: &TriMesh, k: u32, opts: &DecomposeOptions) -> Vec<Piece> {
    if part.area() <= 1e-12 {
        return Vec::new();
    }
    let surface = part.try_to_parry().ok();
    let mut rng = ChaCha8Rng::seed_from_u64(opts.seed ^ (k as u64).wrapping_mul(0x9E37_79B9_7F4A_7C15));
    if let Some(surface) = &surface {
        // 1. the part's own hull
        if hull_is_solid(&part.vertices) {
            let hull = vec![part.vertices.clone()];
            if faithful_to(&hull, part, surface, opts, &mut rng) {
                return hull.into_iter().map(|points| Piece { points, kind: PieceKind::PartHull, part: k }).collect();
            }
        }
        // 2. V-HACD on the part alone, hulls from its own triangles
        // (an open part has no inside to voxelise; a part of few triangles has
        // no more prisms than V-HACD would give hulls)
        if part.triangles.len() > VHACD_MIN_TRIANGLES && is_closed(part) {
            // at the coarser grid first, then twice as fine (a closed part that
            // fails both becomes a hollow shell of prisms: solid is better)
            for resolution in [opts.vhacd_resolution / 2, opts.vhacd_resolution] {
                let hulls = vhacd_part(part, resolution, opts);
                if !hulls.is_empty() && faithful_to(&hulls, part, surface, opts, &mut rng) {
                    return hulls.into_iter().map(|points| Piece { points, kind: PieceKind::Vhacd, part: k }).collect();
                }
            }
        }
    }
    // 3. surface prisms
    surface_prisms(part, opts).into_iter().map(|points| Piece { points, kind: PieceKind::Prism, part: k }).collect()
}

/// A patch's outline counts as convex while its planar hull is at most this
/// much larger than the patch (the extra is where the prism would add material).
pub const PATCH_CONVEX_SLACK: f64 = 1.01;

/// Parts of at most this many triangles go to prisms without trying V-HACD.
pub const VHACD_MIN_TRIANGLES: usize = 24;

/// True when every edge of the mesh is shared by exactly two of its triangles.
pub fn is_closed(mesh: &TriMesh) -> bool {
    let mut edges: HashMap<(u32, u32), u32> = HashMap::new();
    for t in &mesh.triangles {
        for e in 0..3 {
            let (a, b) = (t[e], t[(e + 1) % 3]);
            *edges.entry((a.min(b), a.max(b))).or_default() += 1;
        }
    }
    edges.values().all(|c| *c == 2)
}

/// True when the points span a solid (not all on a plane or a line).
pub fn hull_is_solid(points: &[Point3<f64>]) -> bool {
    if points.len() < 4 {
        return false;
    }
    let (lo, hi) = geometry_aabb(points);
    let scale = (hi - lo).norm().max(1e-12);
    let a = points[0];
    let Some(b) = points.iter().max_by(|p, q| (*p - a).norm().total_cmp(&(*q - a).norm())) else { return false };
    let ab = b - a;
    if ab.norm() < 1e-9 * scale {
        return false;
    }
    let Some(c) = points.iter().max_by(|p, q| ab.cross(&(*p - a)).norm().total_cmp(&ab.cross(&(*q - a)).norm())) else { return false };
    let n = ab.cross(&(c - a));
    if n.norm() < 1e-9 * scale * scale {
        return false;
    }
    let n = n.normalize();
    points.iter().any(|p| (p - a).dot(&n).abs() > 1e-6 * scale)
}

fn geometry_aabb(points: &[Point3<f64>]) -> (Point3<f64>, Point3<f64>) {
    let mut lo = points[0];
    let mut hi = points[0];
    for p in points {
        lo = lo.inf(p);
        hi = hi.sup(p);
    }
    (lo, hi)
}

fn vhacd_part(part: &TriMesh, max_resolution: u32, opts: &DecomposeOptions) -> Vec<Vec<Point3<f64>>> {
    use parry3d_f64::transformation::vhacd::{VHACDParameters, VHACD};
    // voxels of about half the tolerance, at most the resolution option
    let (lo, hi) = part.aabb();
    let longest = (hi - lo).max();
    let resolution = ((longest / (0.5 * opts.tolerance)).ceil() as u32).clamp(16.min(max_resolution), max_resolution);
    let params = VHACDParameters {
        resolution,
        concavity: opts.vhacd_concavity,
        max_convex_hulls: opts.vhacd_max_hulls,
        ..Default::default()
    };
    let decomp = VHACD::decompose(&params, &part.vertices, &part.triangles, true);
    decomp
        .compute_exact_convex_hulls(&part.vertices, &part.triangles)
        .into_iter()
        .map(|(points, _)| points)
        .filter(|points| hull_is_solid(points))
        .collect()
}

/// A convex piece's surface as triangles with outward unit normals.
pub struct HullSurface {
    pub triangles: Vec<[Point3<f64>; 3]>,
    pub normals: Vec<Vector3<f64>>,
    pub areas: Vec<f64>,
}

/// The surface of the convex hull of `points` (empty when the hull is flat).
pub fn hull_surface(points: &[Point3<f64>]) -> HullSurface {
    let (v, idx) = parry3d_f64::transformation::convex_hull(points);
    let mut s = HullSurface { triangles: Vec::new(), normals: Vec::new(), areas: Vec::new() };
    if v.len() < 4 {
        return s;
    }
    let centre = v.iter().fold(Vector3::zeros(), |a, p| a + p.coords) / v.len() as f64;
    for t in idx {
        let [a, b, c] = t.map(|i| v[i as usize]);
        let cross = (b - a).cross(&(c - a));
        let area = 0.5 * cross.norm();
        if !(area > 0.0) {
            continue;
        }
        let mut n = cross.normalize();
        if n.dot(&(a.coords - centre)) < 0.0 {
            n = -n;
        }
        s.triangles.push([a, b, c]);
        s.normals.push(n);
        s.areas.push(area);
    }
    s
}

/// A parry compound of the convex hulls (for containment and distance queries).
pub fn hulls_compound(hulls: &[Vec<Point3<f64>>]) -> Option<Compound> {
    let shapes: Vec<_> = hulls
        .iter()
        .filter_map(|h| ConvexPolyhedron::from_convex_hull(h))
        .map(|c| (nalgebra::Isometry3::identity(), SharedShape::new(c)))
        .collect();
    (!shapes.is_empty()).then(|| Compound::new(shapes))
}

/// One sample of a body's surface: the point, its outward normal, its piece.
#[derive(Debug, Clone, Copy)]
pub struct SurfaceSample {
    pub point: Point3<f64>,
    pub normal: Vector3<f64>,
    pub piece: usize,
}

/// `count` area-uniform samples over the surfaces of all hulls.
pub fn sample_hulls(surfaces: &[HullSurface], count: usize, rng: &mut impl Rng) -> Vec<SurfaceSample> {
    let mut cdf = Vec::new();
    let mut owner = Vec::new();
    let mut acc = 0.0;
    for (h, s) in surfaces.iter().enumerate() {
        for (t, a) in s.areas.iter().enumerate() {
            acc += a;
            cdf.push(acc);
            owner.push((h, t));
        }
    }
    if cdf.is_empty() || acc <= 0.0 {
        return Vec::new();
    }
    (0..count)
        .map(|_| {
            let x = rng.random::<f64>() * acc;
            let i = cdf.partition_point(|&c| c <= x).min(cdf.len() - 1);
            let (h, t) = owner[i];
            let [a, b, c] = surfaces[h].triangles[t];
            let (mut u, mut v) = (rng.random::<f64>(), rng.random::<f64>());
            if u + v > 1.0 {
                u = 1.0 - u;
                v = 1.0 - v;
            }
            SurfaceSample { point: a + (b - a) * u + (c - a) * v, normal: surfaces[h].normals[t], piece: h }
        })
        .collect()
}

/// How far outside a sample's own piece the exposure probe steps (m).
pub const EXPOSURE_STEP: f64 = 5e-4;

/// True when the sample is on the outside of the union of the hulls: a step
/// outward from its own piece does not land in another piece.
pub fn is_exposed(s: &SurfaceSample, union: &Compound) -> bool {
    !union.contains_local_point(&(s.point + s.normal * EXPOSURE_STEP))
}

/// Whether the candidate pieces `hulls` stand for the part: at least the
/// accept share of their exposed surface samples within the tolerance of the
/// part's surface, and at least the accept share of the part's surface samples
/// within the tolerance of the pieces (nothing of the part lost).
fn faithful_to(hulls: &[Vec<Point3<f64>>], part: &TriMesh, surface: &parry3d_f64::shape::TriMesh, opts: &DecomposeOptions, rng: &mut impl Rng) -> bool {
    let Some(union) = hulls_compound(hulls) else { return false };
    let surfaces: Vec<HullSurface> = hulls.iter().map(|h| hull_surface(h)).collect();
    let area: f64 = surfaces.iter().flat_map(|s| s.areas.iter()).sum();
    let count = ((area * opts.probe_density) as usize).clamp(64, 20_000);
    let samples = sample_hulls(&surfaces, count, rng);
    let exposed: Vec<&SurfaceSample> = samples.iter().filter(|s| hulls.len() == 1 || is_exposed(s, &union)).collect();
    if exposed.is_empty() {
        return false;
    }
    let near = exposed.iter().filter(|s| surface.distance_to_local_point(&s.point, false) <= opts.tolerance).count();
    if (near as f64) < opts.accept_share * exposed.len() as f64 {
        return false;
    }
    let Some(sampler) = geometry::sampling::area::AreaSampler::new(part) else { return false };
    let count = ((part.area() * opts.probe_density) as usize).clamp(64, 20_000);
    let covered = (0..count).filter(|_| union.distance_to_local_point(&sampler.sample(rng).1, true) <= opts.tolerance).count();
    covered as f64 >= opts.accept_share * count as f64
}

/// Thin prisms over the part's surface: triangles grown into patches (edge
/// neighbours within the angle and flatness of the patch's first triangle, the
/// patch's outline kept convex), each extruded ± the half thickness along the
/// patch normal. The normal's sign does not matter (the prism is symmetric).
pub fn surface_prisms(part: &TriMesh, opts: &DecomposeOptions) -> Vec<Vec<Point3<f64>>> {
    let n_tri = part.triangles.len();
    let normals: Vec<Option<Vector3<f64>>> = (0..n_tri).map(|t| part.face_cross(t).try_normalize(1e-18)).collect();
    // edge -> triangles
    let mut edges: HashMap<(u32, u32), Vec<u32>> = HashMap::new();
    for (t, tri) in part.triangles.iter().enumerate() {
        for e in 0..3 {
            let (a, b) = (tri[e], tri[(e + 1) % 3]);
            edges.entry((a.min(b), a.max(b))).or_default().push(t as u32);
        }
    }
    let cos_max = opts.patch_angle_deg.to_radians().cos();
    let mut used = vec![false; n_tri];
    let mut prisms = Vec::new();
    for seed in 0..n_tri {
        if used[seed] {
            continue;
        }
        used[seed] = true;
        let Some(n) = normals[seed] else { continue };
        let origin = part.vertices[part.triangles[seed][0] as usize];
        let mut patch = vec![seed as u32];
        let mut verts: Vec<u32> = part.triangles[seed].to_vec();
        let mut area = part.triangle_area(seed);
        let mut frontier = vec![seed as u32];
        while let Some(t) = frontier.pop() {
            if patch.len() >= opts.patch_max_triangles {
                break;
            }
            let tri = part.triangles[t as usize];
            for e in 0..3 {
                let (a, b) = (tri[e], tri[(e + 1) % 3]);
                for &u in &edges[&(a.min(b), a.max(b))] {
                    if used[u as usize] || patch.len() >= opts.patch_max_triangles {
                        continue;
                    }
                    let Some(nu) = normals[u as usize] else { continue };
                    if nu.dot(&n).abs() < cos_max {
                        continue;
                    }
                    let ut = part.triangles[u as usize];
                    if ut.iter().any(|v| (part.vertices[*v as usize] - origin).dot(&n).abs() > opts.patch_flatness) {
                        continue;
                    }
                    let mut cand = verts.clone();
                    cand.extend(ut.iter().copied().filter(|v| !verts.contains(v)));
                    let cand_area = area + part.triangle_area(u as usize);
                    if planar_hull_area(&part.vertices, &cand, &n) > cand_area * PATCH_CONVEX_SLACK + 1e-12 {
                        continue;
                    }
                    used[u as usize] = true;
                    patch.push(u);
                    verts = cand;
                    area = cand_area;
                    frontier.push(u);
                }
            }
        }
        let h = opts.prism_half_thickness;
        let mut pts = Vec::with_capacity(2 * verts.len());
        for v in &verts {
            let p = part.vertices[*v as usize];
            pts.push(p + n * h);
            pts.push(p - n * h);
        }
        prisms.push(pts);
    }
    prisms
}

/// Area of the 2-D convex hull of the vertices projected on the plane of normal `n`.
fn planar_hull_area(vertices: &[Point3<f64>], idx: &[u32], n: &Vector3<f64>) -> f64 {
    let u = n.cross(&if n.x.abs() < 0.9 { Vector3::x() } else { Vector3::y() }).normalize();
    let w = n.cross(&u);
    let mut p: Vec<(f64, f64)> = idx.iter().map(|i| {
        let q = vertices[*i as usize].coords;
        (q.dot(&u), q.dot(&w))
    }).collect();
    p.sort_by(|a, b| a.0.total_cmp(&b.0).then(a.1.total_cmp(&b.1)));
    p.dedup();
    if p.len() < 3 {
        return 0.0;
    }
    let cross = |o: (f64, f64), a: (f64, f64), b: (f64, f64)| (a.0 - o.0) * (b.1 - o.1) - (a.1 - o.1) * (b.0 - o.0);
    let mut hull: Vec<(f64, f64)> = Vec::new();
    for pass in 0..2 {
        let start = hull.len();
        let iter: Box<dyn Iterator<Item = &(f64, f64)>> = if pass == 0 { Box::new(p.iter()) } else { Box::new(p.iter().rev()) };
        for &q in iter {
            while hull.len() >= start + 2 && cross(hull[hull.len() - 2], hull[hull.len() - 1], q) <= 0.0 {
                hull.pop();
            }
            hull.push(q);
        }
        hull.pop();
    }
    let mut a = 0.0;
    for i in 0..hull.len() {
        let (p0, p1) = (hull[i], hull[(i + 1) % hull.len()]);
        a += p0.0 * p1.1 - p1.0 * p0.1;
    }
    0.5 * a.abs()
}

/// The body the simulator used before [`decompose`]: parry's V-HACD on the whole
/// mesh (resolution 64, concavity 0.005, at most 32 hulls, voxel hulls
/// downsampled by 4). Kept to measure against (`chairlift-sim body --before`).
pub fn whole_mesh_vhacd(mesh: &TriMesh) -> Decomposition {
    use parry3d_f64::transformation::vhacd::{VHACDParameters, VHACD};
    let params = VHACDParameters { resolution: 64, concavity: 0.005, max_convex_hulls: 32, ..Default::default() };
    let decomp = VHACD::decompose(&params, &mesh.vertices, &mesh.triangles, false);
    let pieces = decomp
        .compute_convex_hulls(4)
        .into_iter()
        .filter(|(points, _)| points.len() >= 4)
        .map(|(points, _)| Piece { points, kind: PieceKind::Vhacd, part: 0 })
        .collect();
    Decomposition { pieces, parts: 1 }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::physics::fidelity::{measure, FidelityOptions};
    use geometry::chair::{Chair, ChairKind};
    use geometry::sampling::area::AreaSampler;
    use parry3d_f64::query::PointQuery;

    fn hulls(d: &Decomposition) -> Vec<Vec<Point3<f64>>> {
        d.pieces.iter().map(|p| p.points.clone()).collect()
    }

    /// Every leg (a desk chair: star arm, caster) of the chair has all of 200
    /// samples within 5 mm of the body.
    fn assert_legs_kept(chair: &Chair, body: &Compound) {
        let mut legs = 0;
        for part in chair.parts.iter().filter(|p| ["leg", "star_arm", "caster"].iter().any(|n| p.name.contains(n))) {
            legs += 1;
            let leg = part.shape.local_mesh().transformed(&part.X_WP);
            let sampler = AreaSampler::new(&leg).unwrap();
            let mut rng = ChaCha8Rng::seed_from_u64(3);
            for _ in 0..200 {
                let p = sampler.sample(&mut rng).1;
                let d = body.distance_to_local_point(&p, true);
                assert!(d <= 0.005, "{}: {p} is {d} m from the body", part.name);
            }
        }
        assert!(legs >= 3, "{legs} legs");
    }

    #[test]
    fn a_procedural_chair_mesh_becomes_its_parts_and_keeps_every_leg() {
        for (kind, seed) in [(ChairKind::Dining, 3), (ChairKind::Stool, 1005), (ChairKind::Desk, 1003)] {
            let chair = Chair::generate(kind, seed);
            let mesh = chair.mesh();
            let d = decompose(&mesh, &DecomposeOptions::default()).unwrap();
            // every part is convex: one exact hull each
            assert_eq!(d.count_by_kind(), [chair.parts.len(), 0, 0], "{kind:?}:{seed}");
            let f = measure(&mesh, &hulls(&d), &FidelityOptions { mesh_samples: 5000, body_samples: 5000, volume_samples: 5000, ..Default::default() }).unwrap();
            assert!(f.meets(0.99) && f.mesh_p95_m < 1e-6 && f.body_p95_m < 1e-6, "{kind:?}:{seed} {f:?}");
            assert_legs_kept(&chair, &hulls_compound(&hulls(&d)).unwrap());
            // the former whole-mesh V-HACD body does not meet the goal here
            let old = measure(&mesh, &hulls(&whole_mesh_vhacd(&mesh)), &FidelityOptions { mesh_samples: 5000, body_samples: 5000, volume_samples: 5000, ..Default::default() }).unwrap();
            assert!(!old.meets(0.95), "{kind:?}:{seed} {old:?}");
        }
    }

    /// One connected open mesh: a curved sheet (a 90° arc of radius 0.3 m, 0.4 m
    /// wide) with a 15 mm square leg (four open sides) hanging from a corner
    /// that it shares with the sheet.
    fn sheet_with_leg() -> (TriMesh, TriMesh) {
        let mut v = Vec::new();
        let mut t = Vec::new();
        let (na, nw) = (24, 8);
        for i in 0..=na {
            let a = std::f64::consts::FRAC_PI_2 * i as f64 / na as f64;
            for j in 0..=nw {
                v.push(Point3::new(0.3 * a.cos(), -0.2 + 0.4 * j as f64 / nw as f64, 0.5 + 0.3 * a.sin()));
            }
        }
        let id = |i: usize, j: usize| (i * (nw + 1) + j) as u32;
        for i in 0..na {
            for j in 0..nw {
                t.push([id(i, j), id(i + 1, j), id(i + 1, j + 1)]);
                t.push([id(i, j), id(i + 1, j + 1), id(i, j + 1)]);
            }
        }
        // the leg: corner (0.3, -0.2, 0.5) is the sheet's vertex id(0, 0)
        let c = v[id(0, 0) as usize];
        let w = 0.015;
        let base = v.len() as u32;
        let ring = |z: f64| [c + Vector3::new(0.0, 0.0, z), c + Vector3::new(-w, 0.0, z), c + Vector3::new(-w, w, z), c + Vector3::new(0.0, w, z)];
        let (top, bottom) = (ring(0.0), ring(-0.4));
        v.extend(top.iter().skip(1));
        v.extend(bottom.iter());
        let top_id = |k: usize| if k == 0 { id(0, 0) } else { base + k as u32 - 1 };
        let bot_id = |k: usize| base + 3 + k as u32;
        let mut leg_t = Vec::new();
        for k in 0..4 {
            let k1 = (k + 1) % 4;
            leg_t.push([top_id(k), top_id(k1), bot_id(k1)]);
            leg_t.push([top_id(k), bot_id(k1), bot_id(k)]);
        }
        t.extend(leg_t.iter().copied());
        let mesh = TriMesh::new(v, t);
        let leg = TriMesh::new(mesh.vertices.clone(), leg_t);
        (mesh, leg)
    }

    #[test]
    fn an_open_curved_sheet_with_a_thin_leg_gets_prisms_that_follow_it() {
        let (mesh, leg) = sheet_with_leg();
        assert_eq!(mesh.parts().count, 1);
        let d = decompose(&mesh, &DecomposeOptions::default()).unwrap();
        assert_eq!(d.count_by_kind()[0..2], [0, 0], "an open, non-convex part is neither one hull nor V-HACD");
        // the prisms merge the sheet's coplanar-enough triangles: fewer than the triangles
        assert!(d.pieces.len() < mesh.triangles.len(), "{} pieces", d.pieces.len());
        let f = measure(&mesh, &hulls(&d), &FidelityOptions { mesh_samples: 5000, body_samples: 5000, volume_samples: 2000, ..Default::default() }).unwrap();
        assert!(f.meets(0.99) && f.body_all_within > 0.99, "{f:?}");
        assert!(f.body_p95_m <= DecomposeOptions::default().tolerance, "{f:?}");
        // the leg is there: every sample of it within 5 mm of the body
        let body = hulls_compound(&hulls(&d)).unwrap();
        let sampler = AreaSampler::new(&leg).unwrap();
        let mut rng = ChaCha8Rng::seed_from_u64(5);
        for _ in 0..500 {
            let p = sampler.sample(&mut rng).1;
            assert!(body.distance_to_local_point(&p, true) <= 0.005, "{p}");
        }
        // and no prism fills the space under the sheet: the arc's centre line is empty
        for k in 0..10 {
            let p = Point3::new(0.05, -0.2 + 0.04 * k as f64, 0.55);
            assert!(!body.contains_local_point(&p), "{p}");
        }
    }

    #[test]
    fn the_decomposition_does_not_depend_on_winding_and_rejects_bad_options() {
        let (mesh, _) = sheet_with_leg();
        let mut flipped = mesh.clone();
        for (i, t) in flipped.triangles.iter_mut().enumerate() {
            if i % 2 == 0 {
                t.swap(1, 2);
            }
        }
        let a = decompose(&mesh, &DecomposeOptions::default()).unwrap();
        let b = decompose(&flipped, &DecomposeOptions::default()).unwrap();
        assert_eq!(a.pieces.len(), b.pieces.len());
        for (p, q) in a.pieces.iter().zip(&b.pieces) {
            let (hp, hq) = (hull_surface(&p.points), hull_surface(&q.points));
            let (ap, aq): (f64, f64) = (hp.areas.iter().sum(), hq.areas.iter().sum());
            assert!((ap - aq).abs() < 1e-9 * ap.max(1e-9), "{ap} vs {aq}");
        }
        let bad = DecomposeOptions { prism_half_thickness: 0.01, ..Default::default() };
        assert!(matches!(decompose(&mesh, &bad), Err(DecomposeError::BadOption(_))));
        assert_eq!(decompose(&TriMesh::default(), &DecomposeOptions::default()).unwrap_err(), DecomposeError::Empty);
    }

    #[test]
    fn real_chairs_get_a_faithful_body() {
        let dir = std::path::PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../shared/chairs");
        if !dir.is_dir() {
            eprintln!("skipping: {} is absent", dir.display());
            return;
        }
        // small meshes of three kinds: solid one-part low-poly, many open parts, splayed thin legs
        for name in ["pal_kitchen_chair.obj", "drake_painted_wooden_stool.obj", "aws_ChairB_01.obj"] {
            let (mesh, _) = crate::scene::load_chair_mesh(&dir.join(name)).unwrap_or_else(|e| panic!("{name}: {e}"));
            let d = decompose(&mesh, &DecomposeOptions::default()).unwrap();
            let f = measure(&mesh, &hulls(&d), &FidelityOptions { mesh_samples: 5000, body_samples: 5000, volume_samples: 2000, ..Default::default() }).unwrap();
            assert!(f.meets(0.95), "{name}: {f:?}");
        }
    }
}
