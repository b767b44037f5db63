//! Edge-connected components of a triangle mesh, each consistently oriented by
//! walking shared edges, and whether each is a closed surface.
//!
//! Two triangles are neighbours when they are the only two triangles on an edge
//! (a manifold edge). Components grow by breadth-first search over neighbours;
//! a neighbour that runs the shared edge the same way as the triangle it is
//! reached from is flipped, so that a component ends up with one winding
//! whatever winding its faces had in the file. Edges with three or more faces
//! (two solids meeting on an edge, a fin on a box) join nothing: the faces on
//! them are joined to the rest of their component through their other edges.
//!
//! Counting only a component's own faces, each edge it uses is either a
//! *paired* edge (two faces running it in opposite directions once oriented),
//! a *boundary* edge (one face), or a *bad* edge (three or more faces, or two
//! running it the same way: the surface is not orientable there). A component
//! is *manifold* without bad edges, *closed* when manifold without boundary.

use geometry::TriMesh;
use std::collections::VecDeque;

/// One edge-connected component.
#[derive(Debug, Clone, PartialEq)]
pub struct Component {
    /// Its triangles (indices into the mesh), in the order the walk met them.
    pub triangles: Vec<u32>,
    /// For each entry of `triangles`: whether it must be flipped to agree with
    /// the component's winding (the first triangle's).
    pub flipped: Vec<bool>,
    /// No edge with three or more of its faces or with two run the same way.
    pub manifold: bool,
    /// Edges with one face of the component, directed as that face runs them
    /// in the component's winding.
    pub boundary: Vec<(u32, u32)>,
    /// Manifold, without boundary, more than one triangle.
    pub closed: bool,
}

impl Component {
    /// The triangle `k` of the component with the component's winding.
    pub fn oriented(&self, mesh: &TriMesh, k: usize) -> [u32; 3] {
        let [a, b, c] = mesh.triangles[self.triangles[k] as usize];
        if self.flipped[k] {
            [a, c, b]
        } else {
            [a, b, c]
        }
    }
}

/// An edge use: the undirected edge (smaller vertex first), the triangle, and
/// whether the triangle runs it from the smaller vertex to the larger.
#[derive(Clone, Copy)]
struct EdgeUse {
    key: (u32, u32),
    triangle: u32,
    forward: bool,
}

fn edge_uses(mesh: &TriMesh) -> Vec<EdgeUse> {
    let mut uses = Vec::with_capacity(3 * mesh.triangles.len());
    for (t, tri) in mesh.triangles.iter().enumerate() {
        for k in 0..3 {
            let (a, b) = (tri[k], tri[(k + 1) % 3]);
            if a == b {
                continue;
            }
            let (key, forward) = if a < b { ((a, b), true) } else { ((b, a), false) };
            uses.push(EdgeUse { key, triangle: t as u32, forward });
        }
    }
    uses.sort_unstable_by_key(|u| (u.key, u.triangle));
    uses
}

/// Groups of uses of the same edge (slices of the sorted uses).
fn edge_groups(uses: &[EdgeUse]) -> impl Iterator<Item = &[EdgeUse]> {
    uses.chunk_by(|a, b| a.key == b.key)
}

/// The mesh's edge-connected components, oriented, with their closedness.
/// Triangles with a repeated vertex belong to no edge and end up as components
/// of their own (open); callers drop zero-area triangles first.
pub fn oriented_components(mesh: &TriMesh) -> Vec<Component> {
    let n = mesh.triangles.len();
    let uses = edge_uses(mesh);
    // Manifold neighbours: (other triangle, same direction).
    let mut neighbours: Vec<Vec<(u32, bool)>> = vec![Vec::new(); n];
    for group in edge_groups(&uses) {
        if let [a, b] = group {
            if a.triangle != b.triangle {
                let same = a.forward == b.forward;
                neighbours[a.triangle as usize].push((b.triangle, same));
                neighbours[b.triangle as usize].push((a.triangle, same));
            }
        }
    }
    let mut component_of = vec![u32::MAX; n];
    let mut flip = vec![false; n];
    let mut components = Vec::new();
    let mut queue = VecDeque::new();
    for seed in 0..n {
        if component_of[seed] != u32::MAX {
            continue;
        }
        let id = components.len() as u32;
        let mut triangles = Vec::new();
        component_of[seed] = id;
        queue.push_back(seed as u32);
        while let Some(t) = queue.pop_front() {
            triangles.push(t);
            for &(u, same) in &neighbours[t as usize] {
                let want = flip[t as usize] ^ same;
                if component_of[u as usize] == u32::MAX {
                    component_of[u as usize] = id;
                    flip[u as usize] = want;
                    queue.push_back(u);
                }
                // a neighbour already met with the other flip (a non-orientable
                // surface) fails the closedness check below
            }
        }
        let flipped = triangles.iter().map(|&t| flip[t as usize]).collect();
        components.push(Component { triangles, flipped, manifold: true, boundary: Vec::new(), closed: false });
    }
    let mut tally: Vec<(u32, u32, bool)> = Vec::new();
    for group in edge_groups(&uses) {
        tally.clear();
        tally.extend(group.iter().map(|u| {
            let t = u.triangle as usize;
            (component_of[t], u.triangle, u.forward ^ flip[t])
        }));
        tally.sort_unstable_by_key(|x| x.0);
        for same in tally.chunk_by(|a, b| a.0 == b.0) {
            let c = &mut components[same[0].0 as usize];
            match same {
                [a, b] if a.1 != b.1 && a.2 != b.2 => {}
                [a] => {
                    let (lo, hi) = group[0].key;
                    c.boundary.push(if a.2 { (lo, hi) } else { (hi, lo) });
                }
                _ => c.manifold = false,
            }
        }
    }
    for c in &mut components {
        // a lone triangle with all corners equal has no edge to say it is open
        c.closed = c.manifold && c.boundary.is_empty() && c.triangles.len() > 1;
    }
    components
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::Point3;

    /// A unit cube with outward faces, as 12 triangles.
    pub(crate) fn cube() -> TriMesh {
        let v: Vec<Point3<f64>> = (0..8)
            .map(|i| Point3::new((i & 1) as f64, ((i >> 1) & 1) as f64, ((i >> 2) & 1) as f64))
            .collect();
        let quads = [[0, 2, 3, 1], [4, 5, 7, 6], [0, 1, 5, 4], [2, 6, 7, 3], [0, 4, 6, 2], [1, 3, 7, 5]];
        let mut t = Vec::new();
        for q in quads {
            t.push([q[0], q[1], q[2]]);
            t.push([q[0], q[2], q[3]]);
        }
        TriMesh::new(v, t)
    }

    #[test]
    fn a_cube_with_scrambled_winding_is_one_closed_consistently_oriented_component() {
        let mut m = cube();
        assert!((m.signed_volume() - 1.0).abs() < 1e-12);
        for t in [1usize, 4, 5, 9] {
            m.triangles[t].swap(1, 2);
        }
        let c = oriented_components(&m);
        assert_eq!(c.len(), 1);
        assert!(c[0].closed);
        let oriented = TriMesh::new(m.vertices.clone(), (0..12).map(|k| c[0].oriented(&m, k)).collect());
        assert!((oriented.signed_volume().abs() - 1.0).abs() < 1e-12, "{}", oriented.signed_volume());
    }

    #[test]
    fn a_cube_without_its_top_is_open_and_two_cubes_are_two_components() {
        let mut m = cube();
        m.triangles.truncate(10); // drops the x = 1 face
        let c = oriented_components(&m);
        assert_eq!(c.len(), 1);
        assert!(!c[0].closed && c[0].manifold);
        assert_eq!(c[0].boundary.len(), 4);
        let mut two = cube();
        let mut other = cube();
        other.translate(&nalgebra::Vector3::new(3.0, 0.0, 0.0));
        two.append(&other);
        let c = oriented_components(&two);
        assert_eq!(c.len(), 2);
        assert!(c.iter().all(|c| c.closed && c.triangles.len() == 12));
    }

    #[test]
    fn two_cubes_sharing_an_edge_stay_two_closed_components() {
        // the second cube touches the first along the edge x = 1, y = 1 (vertices 3 and 7)
        let mut m = cube();
        let mut other = cube();
        other.translate(&nalgebra::Vector3::new(1.0, 1.0, 0.0));
        m.append(&other);
        let (m, _) = m.validated("two cubes", &geometry::mesh::LoadOptions::any_size()).unwrap();
        assert_eq!(m.vertices.len(), 14, "the shared edge is welded");
        let c = oriented_components(&m);
        assert_eq!(c.len(), 2);
        assert!(c.iter().all(|c| c.closed));
    }
}
