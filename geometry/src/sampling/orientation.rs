//! Which side of a surface point is outside, decided by visibility.
//!
//! For a point p on triangle t with unit face normal n (sign arbitrary), rays
//! leave p + ε n over the hemisphere around +n and p − ε n over the hemisphere
//! around −n (one fixed Fibonacci set of directions, randomly rotated per point so
//! no direction is systematically missed). A side's *escape fraction* is the
//! cosine-weighted share of its rays that hit nothing (BVH ray casts with parry).
//! The outside is the side with the larger escape fraction. If neither side
//! escapes at all, the point is *buried* (inside a closed part, or in a joint)
//! and the side with the longer mean free path is taken as the best guess.
//!
//! Why not the winding number: the generalised winding number needs consistent
//! winding, which real chair meshes do not have; ray parity needs watertight,
//! non-overlapping parts. Escape visibility needs neither: a solid's inside never
//! sees infinity, whatever the faces' order, holes elsewhere or overlaps.

use crate::TriMesh;
use nalgebra::{Point3, UnitQuaternion, Vector3};
use parry3d_f64::query::{Ray, RayCast};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

pub struct OutwardOracle<'a> {
    mesh: &'a TriMesh,
    bvh: parry3d_f64::shape::TriMesh,
    /// Unit directions over the sphere, in an order whose prefixes are spread out.
    dirs: Vec<Vector3<f64>>,
    /// Offset off the surface and the longest ray (m).
    eps: f64,
    max_toi: f64,
}

/// The oracle's answer for one point.
#[derive(Debug, Clone, Copy)]
pub struct Orientation {
    /// Outward unit normal.
    pub normal: Vector3<f64>,
    /// Escape fraction of the outward side minus the other side's.
    pub confidence: f64,
    /// No ray escaped on either side.
    pub buried: bool,
    /// The outward normal agrees with the triangle's winding.
    pub agrees_with_winding: bool,
}

impl<'a> OutwardOracle<'a> {
    pub fn new(mesh: &'a TriMesh, rays: usize) -> Result<Self, crate::MeshError> {
        let bvh = mesh.try_to_parry()?;
        let (lo, hi) = mesh.aabb();
        let diag = (hi - lo).norm().max(1e-9);
        Ok(OutwardOracle {
            mesh,
            bvh,
            dirs: fibonacci_sphere(rays.max(8)),
            eps: diag * 1e-6,
            max_toi: diag * 4.0,
        })
    }

    /// Orients the point `p` on triangle `t`; `key` seeds the per-point rotation.
    pub fn orient(&self, p: Point3<f64>, t: usize, key: u64) -> Orientation {
        let cross = self.mesh.face_cross(t);
        let n = cross.normalize();
        let mut rng = ChaCha8Rng::seed_from_u64(key);
        let rot = random_rotation(&mut rng);
        // Per side: weighted escapes, weights, weighted free path.
        let mut esc = [0.0f64; 2];
        let mut wsum = [0.0f64; 2];
        let mut path = [0.0f64; 2];
        let origins = [p + n * self.eps, p - n * self.eps];
        for (k, d0) in self.dirs.iter().enumerate() {
            let d = rot * d0;
            let s = d.dot(&n);
            if s.abs() < 0.05 {
                continue; // grazing: neither side learns much
            }
            let side = if s > 0.0 { 0 } else { 1 };
            let w = s.abs();
            let ray = Ray::new(origins[side], d);
            match self.bvh.cast_local_ray(&ray, self.max_toi, false) {
                None => {
                    esc[side] += w;
                    path[side] += w * self.max_toi;
                }
                Some(toi) => path[side] += w * toi,
            }
            wsum[side] += w;
            // Early decision after a quarter of the rays: one side clearly open,
            // the other fully closed.
            if k + 1 == self.dirs.len() / 4 && wsum[0] > 0.0 && wsum[1] > 0.0 {
                let (f0, f1) = (esc[0] / wsum[0], esc[1] / wsum[1]);
                if (f0 >= 0.2 && f1 == 0.0) || (f1 >= 0.2 && f0 == 0.0) {
                    break;
                }
            }
        }
        let frac = |i: usize| if wsum[i] > 0.0 { esc[i] / wsum[i] } else { 0.0 };
        let mean_path = |i: usize| if wsum[i] > 0.0 { path[i] / wsum[i] } else { 0.0 };
        let (f0, f1) = (frac(0), frac(1));
        let buried = f0 == 0.0 && f1 == 0.0;
        let plus = if f0 != f1 { f0 > f1 } else { mean_path(0) >= mean_path(1) };
        Orientation {
            normal: if plus { n } else { -n },
            confidence: (f0 - f1).abs(),
            buried,
            agrees_with_winding: plus,
        }
    }
}

/// `n` nearly uniform unit vectors (Fibonacci spiral), reordered so that every
/// prefix is spread over the sphere (stride by a number coprime to n).
fn fibonacci_sphere(n: usize) -> Vec<Vector3<f64>> {
    let golden = std::f64::consts::PI * (3.0 - 5f64.sqrt());
    let pts: Vec<Vector3<f64>> = (0..n)
        .map(|i| {
            let z = 1.0 - 2.0 * (i as f64 + 0.5) / n as f64;
            let r = (1.0 - z * z).sqrt();
            let a = golden * i as f64;
            Vector3::new(r * a.cos(), r * a.sin(), z)
        })
        .collect();
    let mut stride = (n as f64 * 0.618) as usize | 1;
    while gcd(stride, n) != 1 {
        stride += 2;
    }
    (0..n).map(|i| pts[(i * stride) % n]).collect()
}

fn gcd(a: usize, b: usize) -> usize {
    if b == 0 { a } else { gcd(b, a % b) }
}

fn random_rotation(rng: &mut impl Rng) -> UnitQuaternion<f64> {
    // Shoemake's uniform random unit quaternion.
    let (u1, u2, u3): (f64, f64, f64) = (rng.random(), rng.random(), rng.random());
    let tau = std::f64::consts::TAU;
    let q = nalgebra::Quaternion::new(
        u1.sqrt() * (tau * u3).cos(),
        (1.0 - u1).sqrt() * (tau * u2).sin(),
        (1.0 - u1).sqrt() * (tau * u2).cos(),
        u1.sqrt() * (tau * u3).sin(),
    );
    UnitQuaternion::from_quaternion(q)
}
