//! The paper's Algorithm 1: a grasp pose from one sampled surface point.
//!
//! For the sample `p` with outward normal `n`:
//! 1. antipodal point: among the cloud points within the pad distance d of `p`,
//!    those whose normal makes an angle >= phi with `n` (near-opposite) and that
//!    lie on the closing line (the direction p -> q makes an angle <= psi with
//!    -n); the nearest one is taken. None: REJECT.
//! 2. palm point: among the points within the pad length l of `p`, those whose
//!    normal is within gamma of perpendicular to `n`; the nearest one is taken.
//!    None: REJECT.
//! 3. TCP at the midpoint of p and q; y = n; z = -n_palm made orthogonal to y and
//!    normalised; x = y × z.
//!
//! "Nearest" is our reading where the paper leaves the choice open: the nearest
//! antipodal point is the surface the closing finger meets first, and the nearest
//! palm point is the edge the palm faces.

use kiddo::{ImmutableKdTree, SquaredEuclidean};
use nalgebra::{Isometry3, Matrix3, Point3, Rotation3, Translation3, UnitQuaternion, Vector3};

use crate::gripper::GripperParams;

/// Angle thresholds of Algorithm 1 (degrees).
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct AntipodalParams {
    /// Smallest angle between the sample's and the antipodal point's normals (ideal 180°).
    pub phi_deg: f64,
    /// Largest angle between the closing line and -n (ideal 0°).
    pub psi_deg: f64,
    /// Largest deviation of the palm normal from 90° to n (ideal 0°).
    pub gamma_deg: f64,
}

impl Default for AntipodalParams {
    fn default() -> Self {
        AntipodalParams { phi_deg: 175.0, psi_deg: 5.0, gamma_deg: 5.0 }
    }
}

impl AntipodalParams {
    pub fn validate(&self) -> Result<(), String> {
        let ok = |v: f64, lo: f64, hi: f64| v.is_finite() && v >= lo && v <= hi;
        if !ok(self.phi_deg, 90.0, 180.0) {
            return Err(format!("phi = {}° must lie in [90, 180]", self.phi_deg));
        }
        if !ok(self.psi_deg, 0.0, 90.0) {
            return Err(format!("psi = {}° must lie in [0, 90]", self.psi_deg));
        }
        if !ok(self.gamma_deg, 0.0, 90.0) {
            return Err(format!("gamma = {}° must lie in [0, 90]", self.gamma_deg));
        }
        Ok(())
    }
}

/// Surface points with outward unit normals and a k-d tree over them.
pub struct OrientedCloud {
    pub points: Vec<Point3<f64>>,
    pub normals: Vec<Vector3<f64>>,
    tree: ImmutableKdTree<f64, 3>,
}

impl OrientedCloud {
    /// Build the tree. Normals are re-normalised; `points` and `normals` must have the same length.
    pub fn new(points: Vec<Point3<f64>>, normals: Vec<Vector3<f64>>) -> Result<Self, String> {
        if points.len() != normals.len() {
            return Err(format!("{} points but {} normals", points.len(), normals.len()));
        }
        if points.is_empty() {
            return Err("the cloud is empty".into());
        }
        let mut normals = normals;
        for (i, (p, n)) in points.iter().zip(normals.iter_mut()).enumerate() {
            let len = n.norm();
            if !(p.coords.iter().all(|c| c.is_finite()) && len.is_finite() && len > 1e-12) {
                return Err(format!("point {i} has a non-finite coordinate or a zero normal"));
            }
            *n /= len;
        }
        let coords: Vec<[f64; 3]> = points.iter().map(|p| [p.x, p.y, p.z]).collect();
        let tree = ImmutableKdTree::new_from_slice(&coords);
        Ok(OrientedCloud { points, normals, tree })
    }
    pub fn len(&self) -> usize {
        self.points.len()
    }
    pub fn is_empty(&self) -> bool {
        self.points.is_empty()
    }
    /// Indices of the points within `radius` of `p`.
    pub fn within(&self, p: &Point3<f64>, radius: f64) -> impl Iterator<Item = usize> + '_ {
        self.tree
            .within_unsorted::<SquaredEuclidean>(&[p.x, p.y, p.z], radius * radius)
            .into_iter()
            .map(|nn| nn.item as usize)
    }
}

/// Step 1: the nearest antipodal point of sample `i`, if any.
pub fn find_antipodal(cloud: &OrientedCloud, i: usize, params: &AntipodalParams, d: f64) -> Option<usize> {
    let p = cloud.points[i];
    let n = cloud.normals[i];
    let cos_phi = params.phi_deg.to_radians().cos();
    let cos_psi = params.psi_deg.to_radians().cos();
    let mut best: Option<(f64, usize)> = None;
    for j in cloud.within(&p, d) {
        let v = cloud.points[j] - p;
        let dist = v.norm();
        if dist < 1e-9 || cloud.normals[j].dot(&n) > cos_phi || -n.dot(&v) < cos_psi * dist {
            continue;
        }
        if best.is_none_or(|(bd, bj)| dist < bd || (dist == bd && j < bj)) {
            best = Some((dist, j));
        }
    }
    best.map(|(_, j)| j)
}

/// Step 2: the nearest palm point of sample `i`, if any.
pub fn find_palm_point(cloud: &OrientedCloud, i: usize, params: &AntipodalParams, l: f64) -> Option<usize> {
    let p = cloud.points[i];
    let n = cloud.normals[i];
    let sin_gamma = params.gamma_deg.to_radians().sin();
    let mut best: Option<(f64, usize)> = None;
    for j in cloud.within(&p, l) {
        if j == i || cloud.normals[j].dot(&n).abs() > sin_gamma {
            continue;
        }
        let dist = (cloud.points[j] - p).norm();
        if best.is_none_or(|(bd, bj)| dist < bd || (dist == bd && j < bj)) {
            best = Some((dist, j));
        }
    }
    best.map(|(_, j)| j)
}

/// Step 3: the TCP pose from sample, antipodal point and palm normal.
pub fn tcp_pose(p: &Point3<f64>, q: &Point3<f64>, n_sample: &Vector3<f64>, n_palm: &Vector3<f64>) -> Option<Isometry3<f64>> {
    let y = n_sample.normalize();
    let z = -(n_palm - n_palm.dot(&y) * y);
    let zn = z.norm();
    if zn < 1e-9 {
        return None;
    }
    let z = z / zn;
    let x = y.cross(&z);
    let r = Rotation3::from_matrix_unchecked(Matrix3::from_columns(&[x, y, z]));
    let c = Point3::from((p.coords + q.coords) / 2.0);
    Some(Isometry3::from_parts(Translation3::from(c.coords), UnitQuaternion::from_rotation_matrix(&r)))
}

/// Algorithm 1 for sample `i`: the TCP pose, or None (rejected by constraints).
pub fn propose_grasp(cloud: &OrientedCloud, i: usize, params: &AntipodalParams, gripper: &GripperParams) -> Option<Isometry3<f64>> {
    let j = find_antipodal(cloud, i, params, gripper.d())?;
    let k = find_palm_point(cloud, i, params, gripper.l())?;
    tcp_pose(&cloud.points[i], &cloud.points[j], &cloud.normals[i], &cloud.normals[k])
}

#[cfg(test)]
pub(crate) mod tests {
    use super::*;

    /// Oriented grid points on the faces of an axis-aligned box (test fixture).
    pub fn box_cloud(lo: Point3<f64>, hi: Point3<f64>, step: f64) -> (Vec<Point3<f64>>, Vec<Vector3<f64>>) {
        let mut pts = Vec::new();
        let mut nrm = Vec::new();
        for axis in 0..3 {
            let (a, b) = ((axis + 1) % 3, (axis + 2) % 3);
            let na = ((hi[a] - lo[a]) / step).round().max(1.0) as usize;
            let nb = ((hi[b] - lo[b]) / step).round().max(1.0) as usize;
            for side in [0, 1] {
                for ia in 0..=na {
                    for ib in 0..=nb {
                        // keep face interiors (and half-open edges) so each face has its own normal
                        let mut p = Point3::origin();
                        p[axis] = if side == 0 { lo[axis] } else { hi[axis] };
                        p[a] = lo[a] + (hi[a] - lo[a]) * (ia as f64 + 0.5) / (na as f64 + 1.0);
                        p[b] = lo[b] + (hi[b] - lo[b]) * (ib as f64 + 0.5) / (nb as f64 + 1.0);
                        let mut n = Vector3::zeros();
                        n[axis] = if side == 0 { -1.0 } else { 1.0 };
                        pts.push(p);
                        nrm.push(n);
                    }
                }
            }
        }
        (pts, nrm)
    }

    #[test]
    fn plate_edge_gives_pinch_across_the_thickness_and_approach_into_the_edge() {
        // a 0.4 x 0.4 x 0.03 plate; a sample on top, near the +x edge
        let (mut pts, mut nrm) = box_cloud(Point3::new(-0.2, -0.2, 0.45), Point3::new(0.2, 0.2, 0.48), 0.01);
        pts.insert(0, Point3::new(0.185, 0.0, 0.48));
        nrm.insert(0, Vector3::z());
        let cloud = OrientedCloud::new(pts, nrm).unwrap();
        let g = GripperParams::robotiq_2f140();
        let X = propose_grasp(&cloud, 0, &AntipodalParams::default(), &g).expect("accepted");
        let r = X.rotation.to_rotation_matrix();
        assert!((r.matrix().column(1) - Vector3::z()).norm() < 1e-9, "y = sample normal");
        assert!((r.matrix().column(2) + Vector3::x()).norm() < 1e-9, "z approaches from +x");
        assert!((X.translation.z - 0.465).abs() < 1e-3 && (X.translation.x - 0.185).abs() < 6e-3);
        assert!((r.matrix().determinant() - 1.0).abs() < 1e-9);
    }

    #[test]
    fn centre_of_a_plate_has_no_palm_point_and_thick_block_no_antipode() {
        let (mut pts, mut nrm) = box_cloud(Point3::new(-0.2, -0.2, 0.45), Point3::new(0.2, 0.2, 0.48), 0.01);
        pts.insert(0, Point3::new(0.0, 0.0, 0.48));
        nrm.insert(0, Vector3::z());
        let cloud = OrientedCloud::new(pts, nrm).unwrap();
        let g = GripperParams::robotiq_2f140();
        assert!(find_antipodal(&cloud, 0, &AntipodalParams::default(), g.d()).is_some());
        assert!(propose_grasp(&cloud, 0, &AntipodalParams::default(), &g).is_none());
        // 0.2 m thick block: the opposite face is beyond d
        let (mut pts, mut nrm) = box_cloud(Point3::new(-0.1, -0.1, 0.0), Point3::new(0.1, 0.1, 0.2), 0.01);
        pts.insert(0, Point3::new(0.095, 0.0, 0.2));
        nrm.insert(0, Vector3::z());
        let cloud = OrientedCloud::new(pts, nrm).unwrap();
        assert!(find_antipodal(&cloud, 0, &AntipodalParams::default(), g.d()).is_none());
    }

    #[test]
    fn bad_clouds_are_refused() {
        assert!(OrientedCloud::new(vec![], vec![]).is_err());
        assert!(OrientedCloud::new(vec![Point3::origin()], vec![Vector3::zeros()]).is_err());
        assert!(OrientedCloud::new(vec![Point3::origin()], vec![]).is_err());
    }
}
