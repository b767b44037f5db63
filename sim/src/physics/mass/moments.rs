//! Volume integrals of unit density: volume, first moment and second moment
//! (∫ x x^T dV), all about a reference point `r` chosen by the caller (the
//! mesh's bounding-box centre, so that far-from-origin meshes lose no digits).
//!
//! - A closed, consistently oriented surface: signed tetrahedra from `r`
//!   (divergence theorem); the sign flips with the winding, so a solid is
//!   made positive by negating all three moments.
//! - A thin shell of thickness `t` over triangles: each triangle is a plate of
//!   volume `area · t`, centroid at the triangle's, second moment
//!   `t · ∫_T x x^T dA + area · t³/12 · n n^T` (the triangle's area moments plus
//!   the plate's own thickness). Nothing here depends on the winding.
#![allow(non_snake_case)]

use nalgebra::{Matrix3, Point3, Vector3};

/// Unit-density moments about a reference point.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Moments {
    pub volume: f64,
    /// ∫ (x - r) dV
    pub first: Vector3<f64>,
    /// ∫ (x - r)(x - r)^T dV
    pub second: Matrix3<f64>,
}

impl Moments {
    pub fn zero() -> Moments {
        Moments { volume: 0.0, first: Vector3::zeros(), second: Matrix3::zeros() }
    }

    pub fn add(&mut self, other: &Moments) {
        self.volume += other.volume;
        self.first += other.first;
        self.second += other.second;
    }

    pub fn negated(&self) -> Moments {
        Moments { volume: -self.volume, first: -self.first, second: -self.second }
    }

    /// Signed tetrahedra (r, a, b, c) over oriented triangles.
    pub fn of_oriented_surface(r: &Point3<f64>, triangles: impl Iterator<Item = [Point3<f64>; 3]>) -> Moments {
        let canon = Matrix3::new(2.0, 1.0, 1.0, 1.0, 2.0, 1.0, 1.0, 1.0, 2.0) / 120.0;
        let mut m = Moments::zero();
        for [a, b, c] in triangles {
            let (a, b, c) = (a - r, b - r, c - r);
            let A = Matrix3::from_columns(&[a, b, c]);
            let det = A.determinant();
            m.volume += det / 6.0;
            m.first += det / 24.0 * (a + b + c);
            m.second += A * canon * A.transpose() * det;
        }
        m
    }

    /// Thin plates of thickness `t` on the triangles.
    pub fn of_shell(r: &Point3<f64>, t: f64, triangles: impl Iterator<Item = [Point3<f64>; 3]>) -> Moments {
        let mut m = Moments::zero();
        for [a, b, c] in triangles {
            let (a, b, c) = (a - r, b - r, c - r);
            let cross = (b - a).cross(&(c - a));
            let area = 0.5 * cross.norm();
            if !(area > 0.0) {
                continue;
            }
            let n = cross / (2.0 * area);
            let s = a + b + c;
            let v = area * t;
            m.volume += v;
            m.first += v / 3.0 * s;
            // ∫_T x x^T dA = area/12 (a a^T + b b^T + c c^T + s s^T)
            m.second += v / 12.0 * (a * a.transpose() + b * b.transpose() + c * c.transpose() + s * s.transpose())
                + area * t.powi(3) / 12.0 * n * n.transpose();
        }
        m
    }

    /// Centre of mass and the inertia about it (world axes) of unit density;
    /// `None` when the volume is not positive.
    pub fn com_and_inertia(&self, r: &Point3<f64>) -> Option<(Point3<f64>, Matrix3<f64>)> {
        if !(self.volume > 0.0) {
            return None;
        }
        let d = self.first / self.volume;
        let second_c = self.second - d * d.transpose() * self.volume;
        let inertia = Matrix3::identity() * second_c.trace() - second_c;
        Some((r + d, inertia))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_thin_square_plate_has_the_textbook_inertia() {
        // unit square in z = 0 as two triangles, 10 mm thick: I_xx = I_yy = m/12 (1 + t²), I_zz = m/6
        let p = |x: f64, y: f64| Point3::new(x, y, 0.0);
        let tris = [[p(0.0, 0.0), p(1.0, 0.0), p(1.0, 1.0)], [p(0.0, 0.0), p(1.0, 1.0), p(0.0, 1.0)]];
        let t = 0.01;
        let r = Point3::new(0.3, -0.2, 0.1);
        let m = Moments::of_shell(&r, t, tris.into_iter());
        let (com, inertia) = m.com_and_inertia(&r).unwrap();
        let mass = t;
        assert!((m.volume - mass).abs() < 1e-15);
        assert!((com - Point3::new(0.5, 0.5, 0.0)).norm() < 1e-12);
        let expected = Matrix3::from_diagonal(&Vector3::new(mass / 12.0 * (1.0 + t * t), mass / 12.0 * (1.0 + t * t), mass / 6.0));
        assert!((inertia - expected).norm() < 1e-12 * mass, "{inertia} vs {expected}");
        // the winding of the plates does not matter
        let flipped = tris.map(|[a, b, c]| [a, c, b]);
        assert_eq!(Moments::of_shell(&r, t, flipped.into_iter()).volume, m.volume);
    }
}
