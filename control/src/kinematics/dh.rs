//! UR DH parameters and forward kinematics (standard DH convention).

use nalgebra::{Isometry3, Matrix4, Translation3, UnitQuaternion, Vector3, Rotation3};

/// Standard DH parameters of a UR arm: `a`, `d` and `alpha` per joint.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct UrParams {
    pub d1: f64,
    pub a2: f64,
    pub a3: f64,
    pub d4: f64,
    pub d5: f64,
    pub d6: f64,
}

/// UR10 (CB3), DESIGN.md §2.
pub const UR10: UrParams = UrParams { d1: 0.1273, a2: -0.612, a3: -0.5723, d4: 0.163941, d5: 0.1157, d6: 0.0922 };

/// UR5 (CB3), used in tests as a second arm.
pub const UR5: UrParams = UrParams { d1: 0.089159, a2: -0.425, a3: -0.39225, d4: 0.10915, d5: 0.09465, d6: 0.0823 };

/// alpha_i of every UR arm.
pub const ALPHA: [f64; 6] = [std::f64::consts::FRAC_PI_2, 0.0, 0.0, std::f64::consts::FRAC_PI_2, -std::f64::consts::FRAC_PI_2, 0.0];

impl UrParams {
    pub fn a(&self) -> [f64; 6] {
        [0.0, self.a2, self.a3, 0.0, 0.0, 0.0]
    }
    pub fn d(&self) -> [f64; 6] {
        [self.d1, 0.0, 0.0, self.d4, self.d5, self.d6]
    }

    /// DH link transform `T_(i-1),i = Rz(q) Tz(d) Tx(a) Rx(alpha)` as a 4x4 matrix.
    pub fn link_matrix(&self, i: usize, q: f64) -> Matrix4<f64> {
        let (a, d, al) = (self.a()[i], self.d()[i], ALPHA[i]);
        let (st, ct) = q.sin_cos();
        let (sa, ca) = al.sin_cos();
        Matrix4::new(
            ct, -st * ca, st * sa, a * ct, //
            st, ct * ca, -ct * sa, a * st, //
            0.0, sa, ca, d, //
            0.0, 0.0, 0.0, 1.0,
        )
    }

    /// Flange (DH frame 6) in the base (DH frame 0) as a 4x4 matrix.
    pub fn fk_matrix(&self, q: &[f64; 6]) -> Matrix4<f64> {
        let mut t = Matrix4::identity();
        for (i, qi) in q.iter().enumerate() {
            t *= self.link_matrix(i, *qi);
        }
        t
    }

    /// All frames 1..=6 in the base.
    pub fn fk_frames(&self, q: &[f64; 6]) -> [Matrix4<f64>; 6] {
        let mut out = [Matrix4::identity(); 6];
        let mut t = Matrix4::identity();
        for (i, qi) in q.iter().enumerate() {
            t *= self.link_matrix(i, *qi);
            out[i] = t;
        }
        out
    }

    /// `X_BF`: the flange in the base.
    #[allow(non_snake_case)]
    pub fn fk(&self, q: &[f64; 6]) -> Isometry3<f64> {
        matrix_to_iso(&self.fk_matrix(q))
    }
}

/// Rigid 4x4 matrix to an isometry (the rotation block is re-orthonormalised).
pub fn matrix_to_iso(m: &Matrix4<f64>) -> Isometry3<f64> {
    let r = m.fixed_view::<3, 3>(0, 0).into_owned();
    // The product of DH link matrices is orthonormal to rounding: Shepperd's
    // quaternion extraction is exact enough, no iterative re-orthonormalisation.
    let rot = Rotation3::from_matrix_unchecked(r);
    Isometry3::from_parts(Translation3::new(m[(0, 3)], m[(1, 3)], m[(2, 3)]), UnitQuaternion::from_rotation_matrix(&rot))
}

/// Isometry to a 4x4 matrix.
pub fn iso_to_matrix(x: &Isometry3<f64>) -> Matrix4<f64> {
    x.to_homogeneous()
}

/// Position and orientation error between two poses: (|dp|, rotation angle).
pub fn pose_error(a: &Isometry3<f64>, b: &Isometry3<f64>) -> (f64, f64) {
    let dp: Vector3<f64> = a.translation.vector - b.translation.vector;
    // 2 atan2(|v|, |w|) of the relative quaternion: accurate near zero, where the
    // acos of the quaternion's w loses half the digits.
    let r = a.rotation.inverse() * b.rotation;
    (dp.norm(), 2.0 * r.imag().norm().atan2(r.w.abs()))
}
