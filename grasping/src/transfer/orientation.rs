//! Carrying grasp frames and contacts through the warp F.
//!
//! A frame's axes are carried by `L(r) = F(alpha r + p) - F(p)` (a finite
//! difference of F over a short lever `alpha`), then re-orthonormalised by
//! Gram-Schmidt with z first: z is the approach direction, the axis a grasp
//! must keep most faithfully; y (the closing direction) is made orthogonal to
//! it; x = y × z. The result is a rotation (orthonormal, det +1) by
//! construction. A contact normal is carried by the inverse transpose of F's
//! Jacobian (normals are covectors), a contact point by F itself.

use nalgebra::{Isometry3, Matrix3, Point3, Rotation3, Translation3, UnitQuaternion, Vector3};

use super::warp::Warp;

#[derive(Debug, thiserror::Error, PartialEq)]
pub enum TransferError {
    #[error("the warp collapses the frame at {0:?} (axis images parallel or zero)")]
    Degenerate([f64; 3]),
}

/// Gram-Schmidt with z first: the rotation whose z is along `lz` and whose y is
/// `ly` made orthogonal to it.
pub fn gram_schmidt_z_first(lz: &Vector3<f64>, ly: &Vector3<f64>) -> Option<Matrix3<f64>> {
    let z = lz.try_normalize(1e-12)?;
    let y = (ly - z * ly.dot(&z)).try_normalize(1e-9 * ly.norm().max(1e-300))?;
    let x = y.cross(&z);
    Some(Matrix3::from_columns(&[x, y, z]))
}

/// The rotation of a frame at `p` with axes `r` after the warp.
pub fn transfer_rotation(warp: &Warp, p: &Point3<f64>, r: &Matrix3<f64>, alpha: f64) -> Result<Matrix3<f64>, TransferError> {
    let f0 = warp.apply(p);
    let l = |axis: Vector3<f64>| warp.apply(&(p + axis * alpha)) - f0;
    let lz = l(r.column(2).into_owned());
    let ly = l(r.column(1).into_owned());
    gram_schmidt_z_first(&lz, &ly).ok_or(TransferError::Degenerate([p.x, p.y, p.z]))
}

/// A pose `X_WG` (gripper TCP in the template's world frame) after the warp.
pub fn transfer_pose(warp: &Warp, X_WG: &Isometry3<f64>, alpha: f64) -> Result<Isometry3<f64>, TransferError> {
    let p = Point3::from(X_WG.translation.vector);
    let r = X_WG.rotation.to_rotation_matrix().into_inner();
    let r2 = transfer_rotation(warp, &p, &r, alpha)?;
    let q = UnitQuaternion::from_rotation_matrix(&Rotation3::from_matrix_unchecked(r2));
    Ok(Isometry3::from_parts(Translation3::from(warp.apply(&p).coords), q))
}

/// A contact (point, outward unit normal) after the warp.
pub fn transfer_contact(warp: &Warp, p: &Point3<f64>, n: &Vector3<f64>, alpha: f64) -> Result<(Point3<f64>, Vector3<f64>), TransferError> {
    let j = warp.jacobian(p, alpha);
    let n2 = j.try_inverse().map(|ji| ji.transpose() * n).and_then(|v| v.try_normalize(1e-12));
    match n2 {
        Some(n2) => Ok((warp.apply(p), n2)),
        None => Err(TransferError::Degenerate([p.x, p.y, p.z])),
    }
}

#[cfg(test)]
mod tests {
    use super::super::warp::{tests::scatter, WarpOrder};
    use super::*;

    fn some_pose() -> Isometry3<f64> {
        Isometry3::new(Vector3::new(0.2, 0.15, 0.5), Vector3::new(0.3, -1.1, 0.7))
    }

    fn assert_rotation(r: &Matrix3<f64>) {
        assert!((r.transpose() * r - Matrix3::identity()).amax() < 1e-12, "not orthonormal: {r}");
        assert!((r.determinant() - 1.0).abs() < 1e-12, "det {}", r.determinant());
    }

    #[test]
    fn translation_and_scaling_keep_the_rotation_exactly() {
        let y = scatter(300);
        let pose = some_pose();
        let t = Vector3::new(0.05, 0.02, -0.01);
        let w = Warp::new(&y, &y.iter().map(|p| p + t).collect::<Vec<_>>(), 10, WarpOrder::Linear).unwrap();
        let out = transfer_pose(&w, &pose, 0.02).unwrap();
        assert!((out.translation.vector - (pose.translation.vector + t)).norm() < 1e-12);
        assert!(out.rotation.angle_to(&pose.rotation) < 1e-9);
        let w = Warp::new(&y, &y.iter().map(|p| Point3::from(p.coords * 1.15)).collect::<Vec<_>>(), 10, WarpOrder::Linear).unwrap();
        let out = transfer_pose(&w, &pose, 0.02).unwrap();
        assert!((out.translation.vector - pose.translation.vector * 1.15).norm() < 1e-9);
        assert!(out.rotation.angle_to(&pose.rotation) < 1e-8);
    }

    #[test]
    fn rigid_rotation_rotates_the_frame_and_normals() {
        let y = scatter(300);
        let q = Rotation3::from_euler_angles(0.1, -0.2, 0.4);
        let w = Warp::new(&y, &y.iter().map(|p| q * p).collect::<Vec<_>>(), 12, WarpOrder::Linear).unwrap();
        let pose = some_pose();
        let out = transfer_pose(&w, &pose, 0.02).unwrap();
        let want = q.into_inner() * pose.rotation.to_rotation_matrix().into_inner();
        assert!((out.rotation.to_rotation_matrix().into_inner() - want).amax() < 1e-8);
        let n = Vector3::new(0.0, 0.6, 0.8);
        let (p2, n2) = transfer_contact(&w, &Point3::new(0.1, 0.2, 0.3), &n, 0.02).unwrap();
        assert!((p2 - q * Point3::new(0.1, 0.2, 0.3)).norm() < 1e-9);
        assert!((n2 - q * n).norm() < 1e-8);
    }

    #[test]
    fn non_rigid_warp_gives_a_proper_rotation() {
        let y = scatter(400);
        // Bend the backrest back and stretch the legs, as on ../shared/cpd.
        let bent: Vec<_> = y.iter().map(|p| Point3::new(p.x, p.y + 0.2 * (p.z - 0.45).max(0.0).powi(2), p.z * 1.1)).collect();
        for order in [WarpOrder::Linear, WarpOrder::Mean] {
            let w = Warp::new(&y, &bent, 10, order).unwrap();
            for i in 0..20 {
                let pose = Isometry3::new(Vector3::new(0.02 * i as f64, 0.2, 0.04 * i as f64), Vector3::new(0.1 * i as f64, 1.0, -0.3));
                let out = transfer_pose(&w, &pose, 0.02).unwrap();
                let r = out.rotation.to_rotation_matrix().into_inner();
                assert_rotation(&r);
                // z is kept as the image of z (Gram-Schmidt z first).
                let lz = w.apply(&(Point3::from(pose.translation.vector) + pose.rotation * Vector3::z() * 0.02))
                    - w.apply(&Point3::from(pose.translation.vector));
                assert!(lz.normalize().dot(&r.column(2)) > 1.0 - 1e-12);
            }
        }
    }

    #[test]
    fn collapsed_frame_is_an_error() {
        let r = gram_schmidt_z_first(&Vector3::z(), &(Vector3::z() * 2.0));
        assert!(r.is_none());
        assert!(gram_schmidt_z_first(&Vector3::zeros(), &Vector3::y()).is_none());
    }
}
