//! Reconstruction of the observed chair's mesh by warping the template's mesh.
//!
//! The paper triangulated the warped template cloud greedily; but the
//! template's own triangles are known, so chairlift moves the template mesh's
//! vertices through F and keeps its connectivity: closed parts stay closed,
//! thin parts keep both faces, and nothing depends on the cloud's density.
//! [`mean_distance_to_mesh`] measures a reconstruction against the true surface.

use nalgebra::{Point3, Vector3};

use super::warp::Warp;

/// The template mesh `(vertices, triangles)` with every vertex moved by F.
pub fn warp_mesh(vertices: &[Point3<f64>], warp: &Warp) -> Vec<Point3<f64>> {
    use rayon::prelude::*;
    vertices.par_iter().map(|v| warp.apply(v)).collect()
}

/// Closest point on triangle (a, b, c) to p (Ericson, Real-Time Collision
/// Detection, 5.1.5).
pub fn closest_point_on_triangle(p: &Point3<f64>, a: &Point3<f64>, b: &Point3<f64>, c: &Point3<f64>) -> Point3<f64> {
    let (ab, ac, ap) = (b - a, c - a, p - a);
    let (d1, d2) = (ab.dot(&ap), ac.dot(&ap));
    if d1 <= 0.0 && d2 <= 0.0 {
        return *a;
    }
    let bp = p - b;
    let (d3, d4) = (ab.dot(&bp), ac.dot(&bp));
    if d3 >= 0.0 && d4 <= d3 {
        return *b;
    }
    let vc = d1 * d4 - d3 * d2;
    if vc <= 0.0 && d1 >= 0.0 && d3 <= 0.0 {
        return a + ab * (d1 / (d1 - d3));
    }
    let cp = p - c;
    let (d5, d6) = (ab.dot(&cp), ac.dot(&cp));
    if d6 >= 0.0 && d5 <= d6 {
        return *c;
    }
    let vb = d5 * d2 - d1 * d6;
    if vb <= 0.0 && d2 >= 0.0 && d6 <= 0.0 {
        return a + ac * (d2 / (d2 - d6));
    }
    let va = d3 * d6 - d5 * d4;
    if va <= 0.0 && (d4 - d3) >= 0.0 && (d5 - d6) >= 0.0 {
        return b + (c - b) * ((d4 - d3) / ((d4 - d3) + (d5 - d6)));
    }
    let denom = 1.0 / (va + vb + vc);
    a + ab * (vb * denom) + ac * (vc * denom)
}

/// Distance from p to the mesh surface (brute force over triangles with a
/// bounding-sphere reject; meshes here have thousands of triangles).
pub fn distance_to_mesh(p: &Point3<f64>, vertices: &[Point3<f64>], triangles: &[[u32; 3]]) -> f64 {
    let mut best = f64::INFINITY;
    for t in triangles {
        let (a, b, c) = (&vertices[t[0] as usize], &vertices[t[1] as usize], &vertices[t[2] as usize]);
        let centre = Point3::from((a.coords + b.coords + c.coords) / 3.0);
        let rad = (a - centre).norm().max((b - centre).norm()).max((c - centre).norm());
        let dc = (p - centre).norm();
        if dc - rad >= best {
            continue;
        }
        best = best.min((p - closest_point_on_triangle(p, a, b, c)).norm());
    }
    best
}

/// Mean distance from `points` to the surface of (vertices, triangles).
pub fn mean_distance_to_mesh(points: &[Point3<f64>], vertices: &[Point3<f64>], triangles: &[[u32; 3]]) -> f64 {
    use rayon::prelude::*;
    points.par_iter().map(|p| distance_to_mesh(p, vertices, triangles)).sum::<f64>() / points.len().max(1) as f64
}

/// Area-weighted deterministic samples of a mesh (triangle centroids and
/// edge midpoints), for measuring a reconstruction from the true side.
pub fn surface_probe_points(vertices: &[Point3<f64>], triangles: &[[u32; 3]]) -> Vec<Point3<f64>> {
    let mut out = Vec::with_capacity(triangles.len() * 4);
    for t in triangles {
        let (a, b, c) = (vertices[t[0] as usize], vertices[t[1] as usize], vertices[t[2] as usize]);
        out.push(Point3::from((a.coords + b.coords + c.coords) / 3.0));
        out.push(Point3::from((a.coords + b.coords) / 2.0));
        out.push(Point3::from((b.coords + c.coords) / 2.0));
        out.push(Point3::from((c.coords + a.coords) / 2.0));
    }
    out
}

/// A closed axis-aligned box mesh (12 triangles, outward winding): a fixture for
/// tests and for callers without the geometry crate's chairs.
pub fn box_mesh(lo: Point3<f64>, hi: Point3<f64>) -> (Vec<Point3<f64>>, Vec<[u32; 3]>) {
    let v: Vec<Point3<f64>> = (0..8)
        .map(|i| Point3::new(if i & 1 == 0 { lo.x } else { hi.x }, if i & 2 == 0 { lo.y } else { hi.y }, if i & 4 == 0 { lo.z } else { hi.z }))
        .collect();
    let t = vec![
        [0, 2, 1], [1, 2, 3], [4, 5, 6], [5, 7, 6], // z- , z+
        [0, 1, 4], [1, 5, 4], [2, 6, 3], [3, 6, 7], // y-, y+
        [0, 4, 2], [2, 4, 6], [1, 3, 5], [3, 7, 5], // x-, x+
    ];
    (v, t)
}

/// Subdivide every triangle into 4 (`levels` times): the warp bends a mesh only
/// where it has vertices.
pub fn subdivide(vertices: &[Point3<f64>], triangles: &[[u32; 3]], levels: usize) -> (Vec<Point3<f64>>, Vec<[u32; 3]>) {
    let mut v = vertices.to_vec();
    let mut t = triangles.to_vec();
    for _ in 0..levels {
        let mut mid = std::collections::HashMap::new();
        let mut nt = Vec::with_capacity(t.len() * 4);
        let mut m = |a: u32, b: u32, v: &mut Vec<Point3<f64>>| -> u32 {
            *mid.entry((a.min(b), a.max(b))).or_insert_with(|| {
                v.push(Point3::from((v[a as usize].coords + v[b as usize].coords) / 2.0));
                (v.len() - 1) as u32
            })
        };
        for [a, b, c] in t {
            let (ab, bc, ca) = (m(a, b, &mut v), m(b, c, &mut v), m(c, a, &mut v));
            nt.extend_from_slice(&[[a, ab, ca], [ab, b, bc], [ca, bc, c], [ab, bc, ca]]);
        }
        t = nt;
    }
    (v, t)
}

/// Unit outward normal of a triangle (for callers that carry normals too).
pub fn triangle_normal(a: &Point3<f64>, b: &Point3<f64>, c: &Point3<f64>) -> Option<Vector3<f64>> {
    (b - a).cross(&(c - a)).try_normalize(1e-18)
}

#[cfg(test)]
mod tests {
    use super::super::warp::WarpOrder;
    use super::*;

    #[test]
    fn distances_are_right_on_a_box() {
        let (v, t) = box_mesh(Point3::new(0.0, 0.0, 0.0), Point3::new(1.0, 1.0, 1.0));
        assert!((distance_to_mesh(&Point3::new(0.5, 0.5, 1.3), &v, &t) - 0.3).abs() < 1e-12);
        assert!((distance_to_mesh(&Point3::new(0.5, 0.5, 0.4), &v, &t) - 0.4).abs() < 1e-12);
        assert!((distance_to_mesh(&Point3::new(2.0, 2.0, 0.5), &v, &t) - 2f64.sqrt()).abs() < 1e-12);
        for tri in &t {
            let n = triangle_normal(&v[tri[0] as usize], &v[tri[1] as usize], &v[tri[2] as usize]).unwrap();
            let c = (v[tri[0] as usize].coords + v[tri[1] as usize].coords + v[tri[2] as usize].coords) / 3.0;
            assert!(n.dot(&(c - Vector3::repeat(0.5))) > 0.0, "inward triangle {tri:?}");
        }
    }

    #[test]
    fn warped_seat_lands_on_the_true_seat() {
        // Template seat plate, and the "observed" plate 6 cm higher and 10 % wider:
        // a warp learned from surface points carries the whole mesh onto it.
        let (v, t) = subdivide(&box_mesh(Point3::new(0.0, 0.0, 0.41), Point3::new(0.45, 0.45, 0.45)).0, &box_mesh(Point3::new(0.0, 0.0, 0.41), Point3::new(0.45, 0.45, 0.45)).1, 2);
        let map = |p: &Point3<f64>| Point3::new(p.x * 1.1, p.y, p.z + 0.06);
        let (tv, tt) = (v.iter().map(map).collect::<Vec<_>>(), t.clone());
        let samples = surface_probe_points(&v, &t);
        let warp = Warp::new(&samples, &samples.iter().map(map).collect::<Vec<_>>(), 10, WarpOrder::Linear).unwrap();
        let rec = warp_mesh(&v, &warp);
        let before = mean_distance_to_mesh(&v, &tv, &tt);
        let after = mean_distance_to_mesh(&rec, &tv, &tt);
        assert!(before > 0.02, "{before}");
        assert!(after < 1e-6, "reconstruction {after} m from the true surface");
    }
}
