//! Area-weighted choice of a triangle and a uniform point in it.

use crate::TriMesh;
use nalgebra::Point3;
use rand::Rng;

pub struct AreaSampler<'a> {
    mesh: &'a TriMesh,
    /// Cumulative triangle areas.
    cdf: Vec<f64>,
}

impl<'a> AreaSampler<'a> {
    /// `None` when the mesh has no area to sample.
    pub fn new(mesh: &'a TriMesh) -> Option<AreaSampler<'a>> {
        let mut acc = 0.0;
        let cdf: Vec<f64> = (0..mesh.triangles.len())
            .map(|t| {
                let a = mesh.triangle_area(t);
                if a.is_finite() {
                    acc += a;
                }
                acc
            })
            .collect();
        (acc > 0.0).then_some(AreaSampler { mesh, cdf })
    }

    pub fn total_area(&self) -> f64 {
        *self.cdf.last().unwrap_or(&0.0)
    }

    /// One draw: (triangle index, point).
    pub fn sample(&self, rng: &mut impl Rng) -> (usize, Point3<f64>) {
        let x = rng.random::<f64>() * self.total_area();
        let t = self.cdf.partition_point(|&c| c <= x).min(self.cdf.len() - 1);
        let [a, b, c] = self.mesh.triangle(t);
        // Uniform in the triangle: fold the unit square onto it.
        let (mut u, mut v) = (rng.random::<f64>(), rng.random::<f64>());
        if u + v > 1.0 {
            u = 1.0 - u;
            v = 1.0 - v;
        }
        (t, a + (b - a) * u + (c - a) * v)
    }
}
