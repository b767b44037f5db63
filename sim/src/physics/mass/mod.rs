//! Mass properties of a chair mesh that do not trust its winding.
//!
//! Real meshes are double-sided, inverted, of mixed winding or open; signed
//! tetrahedra over the faces as written then give a negative or meaningless
//! volume and a centre of mass off the chair. Here (unit density, then scaled
//! by [`super::chair_body::ChairMass`]):
//!
//! 1. The mesh is expected cleaned as [`geometry::TriMesh::load`] cleans it:
//!    vertices welded, a face listed twice (either winding) kept once. For an
//!    in-memory mesh use [`geometry::TriMesh::validated`]; this module does
//!    not clean again.
//! 2. It is split into edge-connected components and each is oriented
//!    consistently by walking shared edges ([`orient`]).
//! 3. A *closed* component (every edge shared by exactly two of its faces) is
//!    a solid: signed tetrahedra, with the sign that makes its volume
//!    positive ([`moments`]). A closed (or filled, below) component that
//!    encloses (almost) no volume — less than 1e-9 of its area^1.5 — is a
//!    shell instead.
//! 4. An *open* component (boundary edges) that is otherwise a manifold and
//!    *nearly closed* is *filled*: each hole (each edge-connected set of
//!    boundary edges) is capped by a fan from the mean of its vertices, and
//!    the capped surface is a solid as in 3. Nearly closed: the caps' area is
//!    at most [`FILL_MAX_CAP_RATIO`] (2/3) of the component's own area (at
//!    least 60 % of the closed surface is there: a leg tube without its end,
//!    a box or an upholstered body without its bottom), unless most of
//!    another component lies inside the filled solid: then it is a container
//!    (a bowl, the egg of an egg chair) and stays open. A box with one face
//!    missing gets exactly its closed volume back.
//! 5. Any other open component (a sheet, a dished seat, a shallow tray, or
//!    one with edges of three or more of its faces, non-orientable) is a thin
//!    shell of [`MassOptions::shell_thickness`] (default 10 mm): each triangle
//!    a plate of `area × thickness` on the surface (its mid-surface), with
//!    the triangle's area moments.
//! 6. A component lying wholly inside a solid, closed or filled (all of up to
//!    [`NEST_SAMPLES`] of its vertices have winding number > 1/2 with respect
//!    to a larger solid) is material already counted: it is left out (union
//!    semantics, so a solid inside a solid is not counted twice; a cavity
//!    modelled as an inner surface is filled). Parts that interpenetrate
//!    without one containing the other are counted twice where they overlap.
//! 7. Volume, centre of mass and inertia of the whole are the sums of the
//!    counted components'.
//!
//! A clean closed mesh gets exactly the signed-tetrahedra result, whatever its
//! winding.

pub mod moments;
pub mod orient;

use geometry::TriMesh;
use moments::Moments;
use nalgebra::{Matrix3, Point3, Vector3};
use orient::{oriented_components, Component};

/// Shell thickness of open components unless told otherwise (m).
pub const DEFAULT_SHELL_THICKNESS: f64 = 0.010;

/// Largest caps-to-surface area ratio of an open component that is filled.
pub const FILL_MAX_CAP_RATIO: f64 = 2.0 / 3.0;

/// Vertices of a component tested for lying inside a solid.
pub const NEST_SAMPLES: usize = 16;

/// How open surfaces become material.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct MassOptions {
    /// Thickness (m) of the shell an open component becomes.
    pub shell_thickness: f64,
}

impl Default for MassOptions {
    fn default() -> Self {
        MassOptions { shell_thickness: DEFAULT_SHELL_THICKNESS }
    }
}

#[derive(Debug, thiserror::Error, PartialEq)]
pub enum MassError {
    #[error("no triangles")]
    NoTriangles,
    #[error("no material: all {triangles} triangles have zero area")]
    NoMaterial { triangles: usize },
    #[error("shell thickness {0} m must be positive and finite")]
    BadThickness(f64),
}

/// What a component became.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ComponentKind {
    /// Closed surface: the solid it encloses.
    Solid,
    /// Nearly closed surface: the solid it encloses once its holes are capped.
    Filled,
    /// Open surface: a shell of the stated thickness.
    Shell,
}

/// One edge-connected component's share.
#[derive(Debug, Clone, PartialEq)]
pub struct ComponentMass {
    pub kind: ComponentKind,
    pub triangles: usize,
    /// Unit-density moments about [`MeshMass::reference`].
    pub moments: Moments,
    /// Index (into [`MeshMass::components`]) of a solid that contains this
    /// component; such a component is not counted.
    pub inside_of: Option<usize>,
}

/// Mass properties of a mesh at unit density.
#[derive(Debug, Clone, PartialEq)]
pub struct MeshMass {
    /// Material volume (m³) = mass at unit density.
    pub volume: f64,
    pub com: Point3<f64>,
    /// Inertia about the centre of mass, world axes, unit density.
    pub inertia: Matrix3<f64>,
    /// Point the component moments are taken about (bounding-box centre).
    pub reference: Point3<f64>,
    pub components: Vec<ComponentMass>,
}

impl MeshMass {
    /// Counted components of a kind.
    pub fn count(&self, kind: ComponentKind) -> usize {
        self.components.iter().filter(|c| c.inside_of.is_none() && c.kind == kind).count()
    }

    /// Components left out because a solid contains them.
    pub fn nested(&self) -> usize {
        self.components.iter().filter(|c| c.inside_of.is_some()).count()
    }
}

/// The winding-independent mass properties of a cleaned mesh (module docs).
pub fn mesh_mass(mesh: &TriMesh, options: &MassOptions) -> Result<MeshMass, MassError> {
    let t = options.shell_thickness;
    if !(t.is_finite() && t > 0.0) {
        return Err(MassError::BadThickness(t));
    }
    if mesh.triangles.is_empty() {
        return Err(MassError::NoTriangles);
    }
    let (lo, hi) = mesh.aabb();
    let r = Point3::from((lo.coords + hi.coords) / 2.0);
    let comps = oriented_components(mesh);
    let mut out: Vec<ComponentMass> = Vec::with_capacity(comps.len());
    // per component: the closed outward surface of a solid or filled one
    let mut surfaces: Vec<Option<Vec<Triangle>>> = Vec::with_capacity(comps.len());
    let mut shells = Vec::with_capacity(comps.len());
    for c in &comps {
        let tris: Vec<Triangle> = tris_of(mesh, c).collect();
        let area: f64 = tris.iter().map(triangle_area).sum();
        let shell = Moments::of_shell(&r, t, tris.iter().copied());
        let solid = if c.closed {
            Some((ComponentKind::Solid, tris))
        } else {
            filled_surface(mesh, c, tris, area).map(|s| (ComponentKind::Filled, s))
        };
        let solid = solid.and_then(|(kind, mut surface)| {
            let mut m = Moments::of_oriented_surface(&r, surface.iter().copied());
            if m.volume < 0.0 {
                m = m.negated();
                surface.iter_mut().for_each(|tri| tri.swap(1, 2));
            }
            (m.volume > 1e-9 * area.powf(1.5)).then_some((kind, m, surface))
        });
        match solid {
            Some((kind, moments, surface)) => {
                out.push(ComponentMass { kind, triangles: c.triangles.len(), moments, inside_of: None });
                surfaces.push(Some(surface));
            }
            None => {
                out.push(ComponentMass { kind: ComponentKind::Shell, triangles: c.triangles.len(), moments: shell, inside_of: None });
                surfaces.push(None);
            }
        }
        shells.push(shell);
    }
    let boxes: Vec<_> = comps.iter().map(|c| component_box(mesh, c)).collect();
    let samples: Vec<_> = comps.iter().map(|c| sample_vertices(mesh, c)).collect();
    // A filled component with most of another component inside is a container
    // (a bowl, an egg chair's shell): it stays a shell.
    for a in 0..out.len() {
        if out[a].kind != ComponentKind::Filled {
            continue;
        }
        let surface = surfaces[a].as_ref().unwrap();
        let container = (0..out.len()).any(|b| {
            b != a && box_within(&boxes[b], &boxes[a]) && {
                let inside = samples[b].iter().filter(|p| winding_number(surface, p) > 0.5).count();
                2 * inside > samples[b].len()
            }
        });
        if container {
            out[a].kind = ComponentKind::Shell;
            out[a].moments = shells[a];
            surfaces[a] = None;
        }
    }
    // A component wholly inside a larger solid is already counted.
    let mut solids: Vec<usize> = (0..out.len()).filter(|&i| surfaces[i].is_some()).collect();
    solids.sort_by(|&a, &b| out[a].moments.volume.total_cmp(&out[b].moments.volume));
    for b in 0..out.len() {
        out[b].inside_of = solids.iter().copied().find(|&a| {
            a != b
                && (surfaces[b].is_none() || out[a].moments.volume > out[b].moments.volume)
                && box_within(&boxes[b], &boxes[a])
                && samples[b].iter().all(|p| winding_number(surfaces[a].as_ref().unwrap(), p) > 0.5)
        });
    }
    let mut total = Moments::zero();
    for c in out.iter().filter(|c| c.inside_of.is_none()) {
        total.add(&c.moments);
    }
    let (com, inertia) = total.com_and_inertia(&r).ok_or(MassError::NoMaterial { triangles: mesh.triangles.len() })?;
    Ok(MeshMass { volume: total.volume, com, inertia, reference: r, components: out })
}

type Triangle = [Point3<f64>; 3];

fn triangle_area([a, b, c]: &Triangle) -> f64 {
    0.5 * (b - a).cross(&(c - a)).norm()
}

fn tris_of<'a>(mesh: &'a TriMesh, c: &'a Component) -> impl Iterator<Item = Triangle> + 'a {
    (0..c.triangles.len()).map(move |k| c.oriented(mesh, k).map(|v| mesh.vertices[v as usize]))
}

/// The component's triangles plus a fan over each hole (boundary edges joined
/// through shared vertices, fanned from the mean of the hole's vertices), if
/// it is a manifold and the caps are small enough ([`FILL_MAX_CAP_RATIO`]).
fn filled_surface(mesh: &TriMesh, c: &Component, mut tris: Vec<Triangle>, area: f64) -> Option<Vec<Triangle>> {
    if !c.manifold || c.boundary.is_empty() {
        return None;
    }
    let mut verts: Vec<u32> = c.boundary.iter().flat_map(|&(a, b)| [a, b]).collect();
    verts.sort_unstable();
    verts.dedup();
    let index = |v: u32| verts.binary_search(&v).unwrap();
    let mut parent: Vec<usize> = (0..verts.len()).collect();
    fn root(p: &mut [usize], mut x: usize) -> usize {
        while p[x] != x {
            p[x] = p[p[x]];
            x = p[x];
        }
        x
    }
    for &(a, b) in &c.boundary {
        let (ra, rb) = (root(&mut parent, index(a)), root(&mut parent, index(b)));
        parent[ra] = rb;
    }
    // per hole: sum and count of the edges' start vertices (each once on a loop)
    let mut centre = vec![(Vector3::zeros(), 0usize); verts.len()];
    for &(a, _) in &c.boundary {
        let h = root(&mut parent, index(a));
        centre[h].0 += mesh.vertices[a as usize].coords;
        centre[h].1 += 1;
    }
    let mut cap_area = 0.0;
    for &(a, b) in &c.boundary {
        let (sum, n) = centre[root(&mut parent, index(a))];
        // the cap runs the edge the other way (b → a), closing the winding
        let cap = [Point3::from(sum / n as f64), mesh.vertices[b as usize], mesh.vertices[a as usize]];
        cap_area += triangle_area(&cap);
        tris.push(cap);
    }
    (cap_area <= FILL_MAX_CAP_RATIO * area).then_some(tris)
}

fn component_box(mesh: &TriMesh, c: &Component) -> (Point3<f64>, Point3<f64>) {
    let mut lo = Point3::from(Vector3::repeat(f64::INFINITY));
    let mut hi = Point3::from(Vector3::repeat(f64::NEG_INFINITY));
    for &t in &c.triangles {
        for &v in &mesh.triangles[t as usize] {
            let p = mesh.vertices[v as usize];
            lo = lo.inf(&p);
            hi = hi.sup(&p);
        }
    }
    (lo, hi)
}

fn box_within(inner: &(Point3<f64>, Point3<f64>), outer: &(Point3<f64>, Point3<f64>)) -> bool {
    (0..3).all(|k| outer.0[k] <= inner.0[k] && inner.1[k] <= outer.1[k])
}

/// Up to [`NEST_SAMPLES`] vertices spread over the component's triangles.
fn sample_vertices(mesh: &TriMesh, c: &Component) -> Vec<Point3<f64>> {
    let step = (c.triangles.len() / NEST_SAMPLES).max(1);
    c.triangles.iter().step_by(step).take(NEST_SAMPLES).map(|&t| mesh.vertices[mesh.triangles[t as usize][0] as usize]).collect()
}

/// Generalised winding number of `p` with respect to a closed oriented
/// surface (solid angles, Van Oosterom & Strackee): 1 inside an outward
/// surface, 0 outside.
fn winding_number(surface: &[Triangle], p: &Point3<f64>) -> f64 {
    let mut omega = 0.0;
    for [a, b, c] in surface {
        let (a, b, c) = (a - p, b - p, c - p);
        let (la, lb, lc) = (a.norm(), b.norm(), c.norm());
        let num = a.dot(&b.cross(&c));
        let den = la * lb * lc + a.dot(&b) * lc + b.dot(&c) * la + c.dot(&a) * lb;
        omega += 2.0 * num.atan2(den);
    }
    omega / (4.0 * std::f64::consts::PI)
}

#[cfg(test)]
#[allow(non_snake_case)]
mod tests {
    use super::*;
    use nalgebra::Isometry3;

    /// An axis-aligned box [lo, hi] as 12 outward triangles; `skip_top` leaves
    /// out its +z face.
    fn boxed(lo: Point3<f64>, hi: Point3<f64>, skip_top: bool) -> TriMesh {
        let v: Vec<Point3<f64>> = (0..8)
            .map(|i| Point3::new(if i & 1 == 0 { lo.x } else { hi.x }, if i & 2 == 0 { lo.y } else { hi.y }, if i & 4 == 0 { lo.z } else { hi.z }))
            .collect();
        let quads = [[0, 2, 3, 1], [4, 5, 7, 6], [0, 1, 5, 4], [2, 6, 7, 3], [0, 4, 6, 2], [1, 3, 7, 5]];
        let mut t = Vec::new();
        for (k, q) in quads.iter().enumerate() {
            if skip_top && k == 1 {
                continue;
            }
            t.push([q[0], q[1], q[2]]);
            t.push([q[0], q[2], q[3]]);
        }
        TriMesh::new(v, t)
    }

    fn p(x: f64, y: f64, z: f64) -> Point3<f64> {
        Point3::new(x, y, z)
    }

    #[test]
    fn an_open_box_is_filled_and_a_shallow_tray_is_a_shell() {
        // a unit box without its top: the lid is 1/5 of its area, it is filled
        let open = boxed(p(0.0, 0.0, 0.0), p(1.0, 1.0, 1.0), true);
        let m = mesh_mass(&open, &MassOptions::default()).unwrap();
        assert_eq!(m.count(ComponentKind::Filled), 1);
        assert!((m.volume - 1.0).abs() < 1e-12);
        assert!((m.com - p(0.5, 0.5, 0.5)).norm() < 1e-12);
        assert!((m.inertia - Matrix3::identity() / 6.0).norm() < 1e-12);
        // a 1 × 1 × 0.1 tray: the lid would be 1/1.4 of its area, it is a shell
        let tray = boxed(p(0.0, 0.0, 0.0), p(1.0, 1.0, 0.1), true);
        let t = 0.01;
        let m = mesh_mass(&tray, &MassOptions { shell_thickness: t }).unwrap();
        assert_eq!(m.count(ComponentKind::Shell), 1);
        assert!((m.volume - 1.4 * t).abs() < 1e-15);
        // walls (area 0.4 at z = 0.05) and bottom (area 1 at z = 0)
        assert!((m.com - p(0.5, 0.5, 0.02 / 1.4)).norm() < 1e-12, "{}", m.com);
    }

    #[test]
    fn a_thin_tube_without_end_caps_is_filled_to_its_prism() {
        // a 12-sided leg tube of radius 15 mm, 0.7 m long, sides only (as aws_ChairB_01's legs)
        let (n, r, l) = (12u32, 0.015, 0.7);
        let mut v = Vec::new();
        for k in 0..n {
            let a = k as f64 / n as f64 * std::f64::consts::TAU;
            v.push(p(r * a.cos(), r * a.sin(), 0.0));
            v.push(p(r * a.cos(), r * a.sin(), l));
        }
        let t: Vec<[u32; 3]> = (0..n)
            .flat_map(|k| {
                let (a, b, c, d) = (2 * k, 2 * k + 1, 2 * ((k + 1) % n), 2 * ((k + 1) % n) + 1);
                [[a, c, d], [a, d, b]]
            })
            .collect();
        let m = mesh_mass(&TriMesh::new(v, t), &MassOptions::default()).unwrap();
        assert_eq!(m.count(ComponentKind::Filled), 1);
        let prism = 0.5 * n as f64 * r * r * (std::f64::consts::TAU / n as f64).sin() * l;
        assert!((m.volume - prism).abs() < 1e-12 * prism, "{} vs {prism}", m.volume);
        assert!((m.com - p(0.0, 0.0, l / 2.0)).norm() < 1e-12);
    }

    #[test]
    fn a_solid_inside_a_solid_is_counted_once() {
        let mut m = boxed(p(0.0, 0.0, 0.0), p(1.0, 1.0, 1.0), false);
        m.append(&boxed(p(0.2, 0.3, 0.4), p(0.5, 0.6, 0.7), false));
        let mp = mesh_mass(&m, &MassOptions::default()).unwrap();
        assert_eq!(mp.nested(), 1);
        assert!((mp.volume - 1.0).abs() < 1e-12);
        assert!((mp.com - p(0.5, 0.5, 0.5)).norm() < 1e-12);
        // side by side they are both counted
        let mut m = boxed(p(0.0, 0.0, 0.0), p(1.0, 1.0, 1.0), false);
        m.append(&boxed(p(1.5, 0.0, 0.0), p(2.0, 1.0, 1.0), false));
        let mp = mesh_mass(&m, &MassOptions::default()).unwrap();
        assert_eq!((mp.nested(), mp.count(ComponentKind::Solid)), (0, 2));
        assert!((mp.volume - 1.5).abs() < 1e-12);
    }

    #[test]
    fn an_open_box_holding_a_cushion_is_a_container_not_a_block() {
        // the unit box without its top with a small cube resting inside
        let mut m = boxed(p(0.0, 0.0, 0.0), p(1.0, 1.0, 1.0), true);
        let cushion = boxed(p(0.1, 0.1, 0.01), p(0.9, 0.9, 0.2), false);
        m.append(&cushion);
        let t = 0.01;
        let mp = mesh_mass(&m, &MassOptions { shell_thickness: t }).unwrap();
        assert_eq!((mp.count(ComponentKind::Shell), mp.count(ComponentKind::Solid)), (1, 1));
        assert!((mp.volume - (5.0 * t + 0.8 * 0.8 * 0.19)).abs() < 1e-12, "{}", mp.volume);
    }

    #[test]
    fn mass_properties_move_with_the_mesh() {
        let mut m = boxed(p(0.0, 0.0, 0.0), p(0.4, 0.3, 0.9), true);
        m.append(&boxed(p(0.0, 0.0, 0.0), p(0.05, 0.6, 0.02), false));
        let X = Isometry3::new(nalgebra::Vector3::new(120.0, -40.0, 3.0), nalgebra::Vector3::new(0.3, -0.2, 1.1));
        let a = mesh_mass(&m, &MassOptions::default()).unwrap();
        let b = mesh_mass(&m.transformed(&X), &MassOptions::default()).unwrap();
        let R = X.rotation.to_rotation_matrix();
        assert!((a.volume - b.volume).abs() < 1e-12);
        assert!((X * a.com - b.com).norm() < 1e-9);
        assert!((R.matrix() * a.inertia * R.matrix().transpose() - b.inertia).norm() < 1e-9 * a.inertia.norm());
    }
}
