//! Convex hull of a small point set in D dimensions (beneath-beyond), for the
//! 32 wrenches of a dual grasp (D = 6) and the 3-D hulls of the synthesis bounds.
//!
//! qhull answers the same question, but for a few dozen points its start-up and
//! its merging of coplanar facets cost far more than the hull itself (3.3 ms for
//! a pair's 6-D hull, 0.18 ms for a 3-D one). Here the hull is simplicial and
//! built incrementally:
//!
//! 1. [`initial_simplex`]: D + 1 points spanning the most volume, greedily (the
//!    point farthest from the affine span of those chosen so far). If no point
//!    lies farther than a tolerance from a lower-dimensional span, the set is
//!    flat: [`HullFailure::Flat`].
//! 2. [`insert_point`], farthest from the simplex's centre first: the facets the
//!    point sees (distance above the tolerance) are removed, and each horizon
//!    ridge (between a seen and an unseen facet) is joined to the point. New
//!    facets find each other through their shared (D-3)-faces, which the horizon
//!    has exactly twice each; anything else means the visible set was not a disc
//!    (round-off on a nearly degenerate set) and the hull reports
//!    [`HullFailure::Inconsistent`] instead of a wrong answer, so the caller can
//!    use qhull.
//!    A new facet's hyperplane is the combination of its two old neighbours'
//!    that passes through the point ([`Builder::pencil_plane`]), a few flops;
//!    Gram-Schmidt on its vertices only when that combination cancels.
//! 3. Volume: the sum over facets of the simplex spanned with the interior point.
//!    A new facet's simplex volume follows from the one it replaces by a ratio
//!    of two values of the same pencil ([`Builder::new_cone`]); its sign is the
//!    orientation check: a facet folded over by round-off (part of the boundary
//!    covered twice) comes out negative, [`HullFailure::Inconsistent`], instead of
//!    a volume too large.
//!
//! Points within the tolerance of a facet count as inside; a coplanar piece of the
//! boundary (the 8 pyramid edges of one contact lie in one 2-plane) is simply
//! triangulated. The error this allows in the volume is of the order of the
//! tolerance times the surface, 1e-9 relative.

use nalgebra::SVector;

/// One simplicial facet: `normal · x + offset = 0` on it, `< 0` inside.
#[derive(Debug, Clone, Copy)]
pub struct Facet<const D: usize> {
    pub vertices: [u32; D],
    /// Unit outward normal.
    pub normal: SVector<f64, D>,
    pub offset: f64,
    /// Volume of the simplex spanned by the facet and the hull's interior point.
    pub cone_volume: f64,
}

/// A convex hull as its facets.
#[derive(Debug, Clone)]
pub struct ConvexHull<const D: usize> {
    pub facets: Vec<Facet<D>>,
    /// A point strictly inside (the centre of the initial simplex).
    pub interior: SVector<f64, D>,
    /// Facets made on the way (the work done; the final ones included).
    pub created: usize,
}

impl<const D: usize> ConvexHull<D> {
    /// D-dimensional volume.
    pub fn volume(&self) -> f64 {
        self.facets.iter().map(|f| f.cone_volume).sum()
    }

    /// Signed distance from `x` to the nearest facet: positive inside.
    pub fn depth(&self, x: &SVector<f64, D>) -> f64 {
        self.facets.iter().map(|f| -(f.normal.dot(x) + f.offset)).fold(f64::INFINITY, f64::min)
    }
}

/// Why no hull came out.
#[derive(Debug, Clone, Copy, PartialEq, Eq, thiserror::Error)]
pub enum HullFailure {
    /// Fewer than D + 1 points, or they do not span D dimensions (also returned
    /// for D > 6 or more than 65,535 points, which this hull does not handle).
    #[error("the points do not span the full dimension")]
    Flat,
    /// Round-off made the visible region of a point not a disc.
    #[error("round-off made the incremental hull inconsistent")]
    Inconsistent,
}

/// Relative tolerance of the visibility test (times the points' extent).
const VISIBLE_TOLERANCE: f64 = 1e-10;
/// A set whose next simplex vertex is closer than this (times the extent) to the
/// span of the others counts as flat.
const FLAT_TOLERANCE: f64 = 1e-7;

struct Work<const D: usize> {
    vertices: [u32; D],
    /// `neighbours[k]`: the facet across the ridge without `vertices[k]`.
    neighbours: [u32; D],
    normal: SVector<f64, D>,
    offset: f64,
    /// Signed volume of the simplex (interior, vertices...) in this vertex order.
    cone: f64,
    alive: bool,
}

/// Convex hull of `points`.
pub fn convex_hull<const D: usize>(points: &[SVector<f64, D>]) -> Result<ConvexHull<D>, HullFailure> {
    if points.len() < D + 1 || points.len() > u16::MAX as usize || D > 6 {
        return Err(HullFailure::Flat);
    }
    let extent = points.iter().flat_map(|p| p.iter()).fold(0.0_f64, |a, v| a.max(v.abs())).max(f64::MIN_POSITIVE);
    let simplex = initial_simplex(points, FLAT_TOLERANCE * extent)?;
    let interior: SVector<f64, D> = simplex.iter().map(|&i| points[i as usize]).sum::<SVector<f64, D>>() / (D + 1) as f64;
    let mut hull = Builder::new(points, interior, VISIBLE_TOLERANCE * extent);
    hull.add_simplex(&simplex)?;
    let mut rest: Vec<(f64, u32)> =
        (0..points.len() as u32).filter(|i| !simplex.contains(i)).map(|i| ((points[i as usize] - interior).norm_squared(), i)).collect();
    rest.sort_by(|a, b| b.0.total_cmp(&a.0).then(a.1.cmp(&b.1)));
    for (_, i) in rest {
        hull.insert_point(i)?;
    }
    Ok(hull.finish())
}

/// Step 1: D + 1 affinely independent points, greedily spanning the most volume.
fn initial_simplex<const D: usize>(points: &[SVector<f64, D>], flat: f64) -> Result<Vec<u32>, HullFailure> {
    let first = (0..points.len()).min_by(|&a, &b| points[a][0].total_cmp(&points[b][0])).unwrap_or(0);
    let mut chosen = vec![first as u32];
    let mut basis: Vec<SVector<f64, D>> = Vec::with_capacity(D);
    let origin = points[first];
    for _ in 0..D {
        let residual = |p: &SVector<f64, D>| {
            let mut r = p - origin;
            for q in &basis {
                r -= q * q.dot(&r);
            }
            r
        };
        let (best, r) = points
            .iter()
            .enumerate()
            .map(|(i, p)| (i, residual(p)))
            .max_by(|a, b| a.1.norm_squared().total_cmp(&b.1.norm_squared()))
            .ok_or(HullFailure::Flat)?;
        let norm = r.norm();
        if !(norm > flat) {
            return Err(HullFailure::Flat);
        }
        // Second Gram-Schmidt pass for an orthonormal basis to round-off.
        let mut q = r / norm;
        for b in &basis {
            q -= b * b.dot(&q);
        }
        basis.push(q.normalize());
        chosen.push(best as u32);
    }
    Ok(chosen)
}

struct Builder<'a, const D: usize> {
    points: &'a [SVector<f64, D>],
    interior: SVector<f64, D>,
    tolerance: f64,
    facets: Vec<Work<D>>,
    alive: Vec<u32>,
    free: Vec<u32>,
    /// Per facet: the insertion (epoch) that found it visible.
    seen: Vec<u32>,
    epoch: u32,
    /// Open-addressing table pairing new facets across their shared (D-3)-faces.
    table: Vec<Slot>,
    /// Per facet: its distance to the point being inserted (valid when seen).
    distance: Vec<f64>,
    visible: Vec<u32>,
    created_buffer: Vec<(u32, usize)>,
    created: usize,
}

const EMPTY: u32 = u32::MAX;

/// An entry of the table that pairs new facets: facet `facet`'s ridge without
/// its vertex at `position` contains the (D-3)-face `key`.
#[derive(Clone, Copy)]
struct Slot {
    key: u128,
    facet: u32,
    position: u32,
    matched: bool,
    stamp: u32,
}

impl<'a, const D: usize> Builder<'a, D> {
    fn new(points: &'a [SVector<f64, D>], interior: SVector<f64, D>, tolerance: f64) -> Self {
        // Facets made on the way: about 2n in 3-D, up to about 60n for 32 points in 6-D.
        let slots = if D <= 3 { 4 * points.len() } else { 64 * points.len() };
        Builder {
            points,
            interior,
            tolerance,
            facets: Vec::with_capacity(slots),
            alive: Vec::with_capacity(slots),
            free: Vec::new(),
            seen: Vec::with_capacity(slots),
            distance: Vec::with_capacity(slots),
            epoch: 0,
            table: Vec::new(),
            visible: Vec::new(),
            created_buffer: Vec::new(),
            created: 0,
        }
    }

    /// Hyperplane through the facet's vertices, oriented away from the interior.
    fn plane(&self, vertices: &[u32; D]) -> Option<(SVector<f64, D>, f64)> {
        let v0 = self.points[vertices[0] as usize];
        // Modified Gram-Schmidt on the D - 1 edges, twice for orthogonality.
        let mut basis = [SVector::<f64, D>::zeros(); D];
        for k in 1..D {
            let mut e = self.points[vertices[k] as usize] - v0;
            for b in &basis[..k - 1] {
                e -= b * b.dot(&e);
            }
            let norm = e.norm();
            if !(norm > 0.0) {
                return None;
            }
            let mut q = e / norm;
            for b in &basis[..k - 1] {
                q -= b * b.dot(&q);
            }
            basis[k - 1] = q.normalize();
        }
        // The normal: the unit vector e_j least in the span, minus its projection.
        let j = (0..D)
            .min_by(|&a, &b| {
                let sa: f64 = basis[..D - 1].iter().map(|q| q[a] * q[a]).sum();
                let sb: f64 = basis[..D - 1].iter().map(|q| q[b] * q[b]).sum();
                sa.total_cmp(&sb)
            })
            .unwrap_or(0);
        let mut n = SVector::<f64, D>::zeros();
        n[j] = 1.0;
        for _ in 0..2 {
            for b in &basis[..D - 1] {
                n -= b * b.dot(&n);
            }
        }
        let norm = n.norm();
        if !(norm > 0.0) {
            return None;
        }
        n /= norm;
        let mut offset = -n.dot(&v0);
        if n.dot(&self.interior) + offset > 0.0 {
            n = -n;
            offset = -offset;
        }
        Some((n, offset))
    }

    /// The new facet on the horizon ridge between the visible facet `f` and the
    /// hidden `g`, through point `x` at signed distances `d_f > 0`, `d_g` from them.
    /// Every hyperplane through the ridge is a combination of f's and g's, and
    /// `d_f · g - d_g · f` vanishes at x: D + 1 multiply-adds instead of a
    /// Gram-Schmidt. Accepted only if it passes through the facet's vertices to
    /// round-off (a very sharp ridge would cancel); otherwise None.
    fn pencil_plane(&self, f: &Work<D>, g: &Work<D>, d_f: f64, d_g: f64, vertices: &[u32; D]) -> Option<(SVector<f64, D>, f64)> {
        let mut n = g.normal * d_f - f.normal * d_g;
        let scale = d_f.abs() + d_g.abs();
        let norm = n.norm();
        if !(norm > 1e-6 * scale) {
            return None;
        }
        n /= norm;
        let offset = (g.offset * d_f - f.offset * d_g) / norm;
        let worst = vertices.iter().map(|&v| (n.dot(&self.points[v as usize]) + offset).abs()).fold(0.0, f64::max);
        if !(worst <= self.tolerance * 1e-2) || n.dot(&self.interior) + offset >= 0.0 {
            return None;
        }
        Some((n, offset))
    }

    /// Signed volume of the simplex (interior, vertices...).
    fn cone_by_determinant(&self, vertices: &[u32; D]) -> f64 {
        let factorial: f64 = (1..=D).map(|k| k as f64).product();
        determinant(std::array::from_fn(|k| self.points[vertices[k] as usize] - self.interior)) / factorial
    }

    /// Signed cone volume of the new facet (f with p in place of `v_k`) from
    /// f's: both simplices share the interior point and the ridge, and the
    /// determinant is affine in the one column that differs, vanishing on the
    /// hyperplane through the interior point and the ridge. That hyperplane is
    /// `H(x) = d_f(c) d_g(x) - d_g(c) d_f(x)` in the pencil of f and g, so the
    /// ratio of the volumes is `H(p) / H(v_k)`: three dot products instead of a
    /// determinant. None when `v_k` lies too close to g's plane for the ratio.
    fn new_cone(&self, f: &Work<D>, g: &Work<D>, d_f_p: f64, d_g_p: f64, k: usize) -> Option<f64> {
        let c = &self.interior;
        let (d_f_c, d_g_c) = (f.normal.dot(c) + f.offset, g.normal.dot(c) + g.offset);
        let v_k = &self.points[f.vertices[k] as usize];
        let (d_f_v, d_g_v) = (f.normal.dot(v_k) + f.offset, g.normal.dot(v_k) + g.offset);
        let h_v = d_f_c * d_g_v - d_g_c * d_f_v;
        if !(d_g_v.abs() > self.tolerance * 10.0) {
            return None;
        }
        Some(f.cone * (d_f_c * d_g_p - d_g_c * d_f_p) / h_v)
    }

    fn push(&mut self, vertices: [u32; D], neighbours: [u32; D], plane: Option<(SVector<f64, D>, f64)>, cone: f64) -> Result<u32, HullFailure> {
        let (normal, offset) = match plane {
            Some(p) => p,
            None => self.plane(&vertices).ok_or(HullFailure::Inconsistent)?,
        };
        self.created += 1;
        let w = Work { vertices, neighbours, normal, offset, cone, alive: true };
        let id = match self.free.pop() {
            Some(id) => {
                self.facets[id as usize] = w;
                id
            }
            None => {
                self.facets.push(w);
                self.seen.push(0);
                self.distance.push(0.0);
                (self.facets.len() - 1) as u32
            }
        };
        Ok(id)
    }

    fn add_simplex(&mut self, s: &[u32]) -> Result<(), HullFailure> {
        // Facet i leaves out simplex vertex i; across its ridge without s[j] lies facet j.
        for i in 0..=D {
            let mut vertices = [0u32; D];
            let mut neighbours = [0u32; D];
            let mut k = 0;
            for j in 0..=D {
                if j != i {
                    vertices[k] = s[j];
                    neighbours[k] = j as u32;
                    k += 1;
                }
            }
            // Orient every facet alike: det(vertices - interior) > 0. New facets
            // inherit the order of the facet they replace (p in place of one
            // vertex), which keeps the sign on a correct hull; see `finish`.
            let mut cone = self.cone_by_determinant(&vertices);
            if cone < 0.0 {
                vertices.swap(0, 1);
                neighbours.swap(0, 1);
                cone = -cone;
            }
            let id = self.push(vertices, neighbours, None, cone)?;
            self.alive.push(id);
        }
        Ok(())
    }

    /// The facet's vertices as a bit mask (sets of up to 128 points).
    fn vertex_set(&self, vertices: &[u32; D]) -> u128 {
        if self.points.len() <= 128 {
            vertices.iter().fold(0u128, |m, &v| m | (1u128 << v))
        } else {
            0
        }
    }

    /// Key of the (D-3)-face `vertices` minus positions `skip_a` and `skip_b`:
    /// the vertex set as a bit mask (up to 128 points, no sorting), else the
    /// sorted indices packed 16 bits each (D <= 6).
    fn face_key(&self, vertices: &[u32; D], all: u128, skip_a: usize, skip_b: usize) -> u128 {
        if self.points.len() <= 128 {
            return all & !(1u128 << vertices[skip_a]) & !(1u128 << vertices[skip_b]);
        }
        let mut ids = [0u16; D];
        let mut n = 0;
        for (k, &v) in vertices.iter().enumerate() {
            if k != skip_a && k != skip_b {
                ids[n] = v as u16;
                n += 1;
            }
        }
        ids[..n].sort_unstable();
        ids[..n].iter().fold(0u128, |key, &v| (key << 16) | v as u128)
    }

    /// Step 2: add point `p` if it lies outside the current hull.
    fn insert_point(&mut self, p: u32) -> Result<(), HullFailure> {
        self.epoch += 1;
        let epoch = self.epoch;
        let x = self.points[p as usize];
        let mut visible = std::mem::take(&mut self.visible);
        let mut created = std::mem::take(&mut self.created_buffer);
        visible.clear();
        created.clear();
        for &f in &self.alive {
            let w = &self.facets[f as usize];
            let d = w.normal.dot(&x) + w.offset;
            if d > self.tolerance {
                self.seen[f as usize] = epoch;
                self.distance[f as usize] = d;
                visible.push(f);
            }
        }
        let result = if visible.is_empty() { Ok(()) } else { self.replace_visible(p, &x, &visible, &mut created) };
        self.visible = visible;
        self.created_buffer = created;
        result
    }

    /// One new facet per horizon ridge: the visible facet's vertices with the
    /// ridge's missing vertex replaced by p; then the visible facets go.
    fn replace_visible(&mut self, p: u32, x: &SVector<f64, D>, visible: &[u32], created: &mut Vec<(u32, usize)>) -> Result<(), HullFailure> {
        let epoch = self.epoch;
        for &f in visible {
            for k in 0..D {
                let g = self.facets[f as usize].neighbours[k];
                if self.seen[g as usize] == epoch {
                    continue;
                }
                let mut vertices = self.facets[f as usize].vertices;
                vertices[k] = p;
                let mut neighbours = [EMPTY; D];
                neighbours[k] = g;
                let (wf, wg) = (&self.facets[f as usize], &self.facets[g as usize]);
                let (d_f, d_g) = (self.distance[f as usize], wg.normal.dot(x) + wg.offset);
                let plane = self.pencil_plane(wf, wg, d_f, d_g, &vertices);
                let cone = self.new_cone(wf, wg, d_f, d_g, k).unwrap_or_else(|| self.cone_by_determinant(&vertices));
                // A correct hull keeps every facet positively oriented; a negative
                // cone is a facet folded over by round-off.
                if !(cone > 0.0) {
                    return Err(HullFailure::Inconsistent);
                }
                let id = self.push(vertices, neighbours, plane, cone)?;
                let back = self.facets[g as usize].neighbours.iter().position(|&n| n == f).ok_or(HullFailure::Inconsistent)?;
                self.facets[g as usize].neighbours[back] = id;
                created.push((id, k));
            }
        }
        self.link_new_facets(created)?;
        for &f in visible {
            self.facets[f as usize].alive = false;
            self.free.push(f);
        }
        let facets = &self.facets;
        self.alive.retain(|&f| facets[f as usize].alive);
        self.alive.extend(created.iter().map(|c| c.0));
        Ok(())
    }

    /// New facets around p share, pairwise, their ridges through p; such a ridge
    /// is p plus a (D-3)-face of the horizon, the key here.
    fn link_new_facets(&mut self, created: &[(u32, usize)]) -> Result<(), HullFailure> {
        // Entries are valid only with this insertion's stamp: no clearing.
        let stamp = self.epoch;
        let wanted = (created.len() * (D - 1) * 2).next_power_of_two().max(16);
        if self.table.len() < wanted {
            self.table.resize(wanted, Slot { key: 0, facet: 0, position: 0, matched: false, stamp: 0 });
        }
        let mask = self.table.len() - 1;
        let mut open = 0usize;
        for &(id, k) in created {
            let vertices = self.facets[id as usize].vertices;
            let all = self.vertex_set(&vertices);
            for j in 0..D {
                if j == k {
                    continue;
                }
                let key = self.face_key(&vertices, all, j, k);
                let mut slot = (((key as u64) ^ ((key >> 64) as u64)).wrapping_mul(0x9E37_79B9_7F4A_7C15) >> 40) as usize & mask;
                loop {
                    let e = self.table[slot];
                    if e.stamp != stamp {
                        self.table[slot] = Slot { key, facet: id, position: j as u32, matched: false, stamp };
                        open += 1;
                        break;
                    }
                    if e.key == key {
                        // A (D-3)-face on more than two horizon ridges: not a disc.
                        if e.matched {
                            return Err(HullFailure::Inconsistent);
                        }
                        let (other, oj) = (e.facet, e.position as usize);
                        self.facets[id as usize].neighbours[j] = other;
                        self.facets[other as usize].neighbours[oj] = id;
                        self.table[slot].matched = true;
                        open -= 1;
                        break;
                    }
                    slot = (slot + 1) & mask;
                }
            }
        }
        if open != 0 {
            return Err(HullFailure::Inconsistent);
        }
        Ok(())
    }

    /// Step 3: the facets with their cone volumes (kept up to date on creation).
    fn finish(self) -> ConvexHull<D> {
        let facets = self
            .alive
            .iter()
            .map(|&f| {
                let w = &self.facets[f as usize];
                Facet { vertices: w.vertices, normal: w.normal, offset: w.offset, cone_volume: w.cone }
            })
            .collect();
        ConvexHull { facets, interior: self.interior, created: self.created }
    }
}

/// Determinant of the matrix with these columns (LU, partial pivoting).
fn determinant<const D: usize>(mut a: [SVector<f64, D>; D]) -> f64 {
    let mut det = 1.0;
    for c in 0..D {
        let pivot = (c..D).max_by(|&i, &j| a[c][i].abs().total_cmp(&a[c][j].abs())).unwrap_or(c);
        if a[c][pivot] == 0.0 {
            return 0.0;
        }
        if pivot != c {
            for col in a.iter_mut() {
                col.swap_rows(pivot, c);
            }
            det = -det;
        }
        let p = a[c][c];
        det *= p;
        for r in c + 1..D {
            let factor = a[c][r] / p;
            if factor != 0.0 {
                for k in c + 1..D {
                    let v = a[k][c];
                    a[k][r] -= factor * v;
                }
            }
        }
    }
    det
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::{Vector3, Vector6};
    use rand::{Rng, SeedableRng};
    use rand_chacha::ChaCha8Rng;

    fn cube<const D: usize>(half: f64) -> Vec<SVector<f64, D>> {
        (0..1u32 << D).map(|bits| SVector::<f64, D>::from_fn(|i, _| if bits & (1 << i) != 0 { half } else { -half })).collect()
    }

    #[test]
    fn cubes_have_their_volume_and_inradius() {
        let h = convex_hull(&cube::<3>(0.5)).unwrap();
        assert!((h.volume() - 1.0).abs() < 1e-12, "{}", h.volume());
        assert_eq!(h.facets.len(), 12); // 6 squares, 2 triangles each
        let h = convex_hull(&cube::<6>(1.0)).unwrap();
        assert!((h.volume() - 64.0).abs() < 1e-9, "{}", h.volume());
        assert!((h.depth(&Vector6::zeros()) - 1.0).abs() < 1e-12);
    }

    #[test]
    fn cross_polytope_and_simplex() {
        let pts = crate::analysis::fixtures::cross_polytope();
        let h = convex_hull(&pts).unwrap();
        assert!((h.volume() - 64.0 / 720.0).abs() < 1e-12);
        assert_eq!(h.facets.len(), 64);
        assert!((h.depth(&Vector6::zeros()) - 1.0 / 6f64.sqrt()).abs() < 1e-12);
        // The corner simplex conv(0, e_1..e_6): 1/6!.
        let mut s = vec![Vector6::zeros()];
        s.extend((0..6).map(|i| Vector6::from_fn(|r, _| if r == i { 1.0 } else { 0.0 })));
        assert!((convex_hull(&s).unwrap().volume() - 1.0 / 720.0).abs() < 1e-15);
    }

    #[test]
    fn random_points_are_all_inside_and_vertices_on_the_boundary() {
        let mut rng = ChaCha8Rng::seed_from_u64(3);
        for _ in 0..20 {
            let pts: Vec<Vector6<f64>> = (0..32).map(|_| Vector6::from_fn(|_, _| rng.random_range(-1.0..1.0))).collect();
            let h = convex_hull(&pts).unwrap();
            for p in &pts {
                assert!(h.depth(p) > -1e-9, "a point outside the hull");
            }
            for f in &h.facets {
                for &v in &f.vertices {
                    assert!((f.normal.dot(&pts[v as usize]) + f.offset).abs() < 1e-9);
                }
            }
            // Every facet ridge is shared by exactly two facets: sum of cone volumes
            // equals the volume seen from another interior point.
            let c: Vector6<f64> = pts.iter().sum::<Vector6<f64>>() / 32.0;
            let from_c: f64 = h
                .facets
                .iter()
                .map(|f| {
                    let m = nalgebra::Matrix6::from_columns(&std::array::from_fn::<_, 6, _>(|k| pts[f.vertices[k] as usize] - c));
                    m.determinant().abs() / 720.0
                })
                .sum();
            assert!((from_c - h.volume()).abs() < 1e-9 * h.volume(), "{from_c} vs {}", h.volume());
        }
    }

    #[test]
    fn coplanar_and_duplicate_points_are_handled() {
        // A cube with every face centre and a duplicate vertex added: same hull.
        let mut pts = cube::<3>(0.5);
        for i in 0..3 {
            for s in [-0.5, 0.5] {
                let mut c = Vector3::zeros();
                c[i] = s;
                pts.push(c);
            }
        }
        pts.push(pts[0]);
        pts.push(Vector3::new(0.1, -0.2, 0.3)); // inside
        let h = convex_hull(&pts).unwrap();
        assert!((h.volume() - 1.0).abs() < 1e-12);
    }

    #[test]
    fn flat_sets_are_reported() {
        let pts: Vec<Vector6<f64>> = cube::<6>(1.0).into_iter().map(|mut p| { p[5] = 0.0; p }).collect();
        assert_eq!(convex_hull(&pts).unwrap_err(), HullFailure::Flat);
        assert_eq!(convex_hull::<3>(&[Vector3::zeros(); 3]).unwrap_err(), HullFailure::Flat);
    }
}
