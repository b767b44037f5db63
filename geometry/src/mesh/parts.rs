//! A mesh's parts: its connected components (triangles joined through shared
//! vertices), and the mesh without some of them. A procedural chair is built
//! part by part (seat, each leg, each slat), so its components are those parts;
//! a real mesh may be one component or many, and nothing downstream relies on
//! either.

use nalgebra::Point3;
use parry3d_f64::query::PointQueryWithLocation;

use super::TriMesh;

/// Connected components of a mesh.
#[derive(Debug, Clone, PartialEq, Eq, Default)]
pub struct Parts {
    /// Part of each triangle, numbered 0..count in order of first appearance.
    pub of_triangle: Vec<u32>,
    pub count: usize,
}

/// Root of `x` in a union-find forest, halving the path on the way.
fn root(parent: &mut [u32], mut x: u32) -> u32 {
    while parent[x as usize] != x {
        parent[x as usize] = parent[parent[x as usize] as usize];
        x = parent[x as usize];
    }
    x
}

impl TriMesh {
    /// The connected components (union-find over each triangle's vertices).
    pub fn parts(&self) -> Parts {
        let mut parent: Vec<u32> = (0..self.vertices.len() as u32).collect();
        for t in &self.triangles {
            let a = root(&mut parent, t[0]);
            for &v in &t[1..] {
                let b = root(&mut parent, v);
                if a != b {
                    parent[b as usize] = a;
                }
            }
        }
        let mut label = vec![u32::MAX; self.vertices.len()];
        let mut count = 0u32;
        let of_triangle = self
            .triangles
            .iter()
            .map(|t| {
                let r = root(&mut parent, t[0]) as usize;
                if label[r] == u32::MAX {
                    label[r] = count;
                    count += 1;
                }
                label[r]
            })
            .collect();
        Parts { of_triangle, count: count as usize }
    }

    /// The part each point lies on: the part of its nearest triangle (a cloud
    /// sampled from this mesh gets the parts it was sampled from). `None` for
    /// a mesh without triangles.
    pub fn part_of_points(&self, parts: &Parts, points: &[Point3<f64>]) -> Option<Vec<u32>> {
        let mesh = self.try_to_parry().ok()?;
        Some(
            points
                .iter()
                .map(|p| {
                    let (_, (t, _)) = mesh.project_local_point_and_get_location(p, false);
                    parts.of_triangle[t as usize]
                })
                .collect(),
        )
    }

    /// The mesh without the triangles of the parts in `drop` (ascending), and
    /// without the vertices only they used (the others renumbered in order).
    pub fn without_parts(&self, parts: &Parts, drop: &[u32]) -> TriMesh {
        let kept: Vec<[u32; 3]> = self.triangles.iter().zip(&parts.of_triangle).filter(|(_, k)| drop.binary_search(k).is_err()).map(|(t, _)| *t).collect();
        let mut index = vec![u32::MAX; self.vertices.len()];
        let mut vertices = Vec::new();
        let triangles = kept
            .iter()
            .map(|t| {
                t.map(|v| {
                    if index[v as usize] == u32::MAX {
                        index[v as usize] = vertices.len() as u32;
                        vertices.push(self.vertices[v as usize]);
                    }
                    index[v as usize]
                })
            })
            .collect();
        TriMesh { vertices, triangles }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::chair::{Chair, ChairKind};

    #[test]
    fn a_procedural_stool_has_its_seat_and_legs_as_parts() {
        // stool:0: a square seat on four legs, no stretchers (5 parts)
        let mesh = Chair::generate(ChairKind::Stool, 0).mesh();
        let parts = mesh.parts();
        assert_eq!(parts.count, 5);
        assert_eq!(parts.of_triangle.len(), mesh.triangles.len());
        // each part's triangles are a closed box or prism: its volume is positive
        for k in 0..parts.count as u32 {
            let triangles = mesh.triangles.iter().zip(&parts.of_triangle).filter(|(_, p)| **p == k).map(|(t, _)| *t).collect();
            let part = TriMesh::new(mesh.vertices.clone(), triangles);
            assert!(part.signed_volume() > 0.0, "part {k}");
        }
    }

    #[test]
    fn triangles_sharing_a_vertex_are_one_part_and_points_find_theirs() {
        // two triangles joined at vertex 2, and a third one apart
        let v = |x: f64, y: f64| Point3::new(x, y, 0.0);
        let mesh = TriMesh::new(
            vec![v(0.0, 0.0), v(1.0, 0.0), v(1.0, 1.0), v(2.0, 1.0), v(2.0, 2.0), v(5.0, 0.0), v(6.0, 0.0), v(6.0, 1.0)],
            vec![[0, 1, 2], [2, 3, 4], [5, 6, 7]],
        );
        let parts = mesh.parts();
        assert_eq!(parts, Parts { of_triangle: vec![0, 0, 1], count: 2 });
        let on = mesh.part_of_points(&parts, &[Point3::new(0.9, 0.2, 0.1), Point3::new(5.9, 0.5, -0.1), Point3::new(1.9, 1.5, 0.0)]).unwrap();
        assert_eq!(on, vec![0, 1, 0]);
        assert_eq!(TriMesh::default().part_of_points(&parts, &[Point3::origin()]), None);
        // without part 0: the third triangle alone, its vertices renumbered
        let rest = mesh.without_parts(&parts, &[0]);
        assert_eq!(rest, TriMesh::new(vec![v(5.0, 0.0), v(6.0, 0.0), v(6.0, 1.0)], vec![[0, 1, 2]]));
        assert_eq!(mesh.without_parts(&parts, &[]).triangles, mesh.triangles);
    }
}
