//! The chair as one dynamic Bullet body: a compound of convex pieces with the
//! chair's mass, centre of mass and inertia.
//!
//! A procedural chair (geometry::chair) is already a union of convex parts
//! (cuboids, cylinders): those are the pieces. An arbitrary mesh is split into
//! convex pieces that follow its surface ([`super::decompose`]). Bullet wants
//! the body frame I at the centre of mass along the principal axes, so the world
//! inertia tensor is diagonalised and every piece is re-expressed in I.
#![allow(non_snake_case)]

use super::bullet::Shape;
use super::mass::{self, MassOptions};
use geometry::chair::{Chair, PartShape};
use geometry::TriMesh;
use nalgebra::{Isometry3, Matrix3, Point3, Rotation3, Translation3, UnitQuaternion, Vector3};

/// Default chair mass (kg) when no density is given.
pub const DEFAULT_CHAIR_MASS: f64 = 6.0;

/// How the chair's mass is chosen.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum ChairMass {
    /// Uniform density (kg/m³).
    Density(f64),
    /// Total mass (kg); the density follows from the volume.
    Total(f64),
}

impl Default for ChairMass {
    fn default() -> Self {
        ChairMass::Total(DEFAULT_CHAIR_MASS)
    }
}

#[derive(Debug, thiserror::Error, PartialEq)]
pub enum ChairBodyError {
    #[error("chair mass: {0}")]
    BadMass(String),
    #[error("chair has no parts")]
    Empty,
    #[error("chair mesh: {0}")]
    BadMesh(String),
}

/// A chair ready to become a rigid body.
#[derive(Debug, Clone)]
pub struct ChairBody {
    /// Convex pieces with poses in the body frame I.
    pub pieces: Vec<(Shape, Isometry3<f64>)>,
    pub mass: f64,
    /// Principal inertia about I's axes.
    pub inertia_diag: Vector3<f64>,
    /// Pose of I in W when the chair stands as generated (on z = 0).
    pub X_WI: Isometry3<f64>,
    /// Corner / rim points of the pieces in I, for the lowest point.
    pub support_I: Vec<Point3<f64>>,
}

impl ChairBody {
    /// Pieces from a procedural chair's parts.
    pub fn from_chair(chair: &Chair, mass: ChairMass) -> Result<ChairBody, ChairBodyError> {
        if chair.parts.is_empty() {
            return Err(ChairBodyError::Empty);
        }
        let volume = chair.mass_properties(1.0).mass;
        let density = density_for(mass, volume)?;
        let mp = chair.mass_properties(density);
        let (X_WI, inertia_diag) = principal_frame(mp.com, &mp.inertia_W);
        let X_IW = X_WI.inverse();
        let mut pieces = Vec::new();
        let mut support_I = Vec::new();
        for part in &chair.parts {
            let X_IP = X_IW * part.X_WP;
            let (shape, local) = match &part.shape {
                PartShape::Cuboid { half_extents: h } => {
                    let mut pts = Vec::new();
                    for sx in [-1.0, 1.0] {
                        for sy in [-1.0, 1.0] {
                            for sz in [-1.0, 1.0] {
                                pts.push(Point3::new(sx * h.x, sy * h.y, sz * h.z));
                            }
                        }
                    }
                    (Shape::Box { half_extents: *h }, pts)
                }
                PartShape::Cylinder { radius, half_height } => {
                    let mut pts = Vec::new();
                    for k in 0..32 {
                        let a = k as f64 * std::f64::consts::TAU / 32.0;
                        for z in [-half_height, *half_height] {
                            pts.push(Point3::new(radius * a.cos(), radius * a.sin(), z));
                        }
                    }
                    (Shape::CylinderZ { radius: *radius, half_height: *half_height }, pts)
                }
            };
            support_I.extend(local.iter().map(|p| X_IP * p));
            pieces.push((shape, X_IP));
        }
        Ok(ChairBody { pieces, mass: mp.mass, inertia_diag, X_WI, support_I })
    }

    /// Pieces from an arbitrary mesh, built part by part so they follow its
    /// surface ([`super::decompose`]); the mass properties are those of the
    /// mesh itself, uniform density, whatever its winding: closed parts solid,
    /// open parts filled or 10 mm shells ([`super::mass`]).
    pub fn from_mesh(mesh: &TriMesh, mass: ChairMass) -> Result<ChairBody, ChairBodyError> {
        if mesh.triangles.is_empty() || mesh.vertices.len() < 4 {
            return Err(ChairBodyError::BadMesh("fewer than 4 vertices or no triangles".into()));
        }
        let mp = mass::mesh_mass(mesh, &MassOptions::default()).map_err(|e| ChairBodyError::BadMesh(e.to_string()))?;
        let (volume, com, inertia_unit) = (mp.volume, mp.com, mp.inertia);
        if !(volume > 1e-9) {
            return Err(ChairBodyError::BadMesh(format!("material volume {volume} m³ is below 1 mm³")));
        }
        let density = density_for(mass, volume)?;
        let total = density * volume;
        let (X_WI, inertia_diag) = principal_frame(com, &(inertia_unit * density));
        let decomp = super::decompose::decompose(mesh, &super::decompose::DecomposeOptions::default())
            .map_err(|e| ChairBodyError::BadMesh(e.to_string()))?;
        let X_IW = X_WI.inverse();
        let mut pieces = Vec::new();
        let mut support_I = Vec::new();
        for piece in decomp.pieces {
            let pts: Vec<Point3<f64>> = piece.points.iter().map(|p| X_IW * p).collect();
            support_I.extend(pts.iter().copied());
            pieces.push((Shape::ConvexHull { points: pts }, Isometry3::identity()));
        }
        if pieces.is_empty() {
            return Err(ChairBodyError::BadMesh("convex decomposition produced no hull".into()));
        }
        Ok(ChairBody { pieces, mass: total, inertia_diag, X_WI, support_I })
    }

    /// Height of the lowest point of the chair with its body frame at `X_WI`.
    pub fn lowest_z(&self, X_WI: &Isometry3<f64>) -> f64 {
        self.support_I.iter().map(|p| (X_WI * p).z).fold(f64::INFINITY, f64::min)
    }
}

fn density_for(mass: ChairMass, volume: f64) -> Result<f64, ChairBodyError> {
    match mass {
        ChairMass::Density(d) if d.is_finite() && d > 0.0 => Ok(d),
        ChairMass::Density(d) => Err(ChairBodyError::BadMass(format!("density {d} kg/m³ must be positive"))),
        ChairMass::Total(m) if m.is_finite() && m > 0.0 => Ok(m / volume),
        ChairMass::Total(m) => Err(ChairBodyError::BadMass(format!("mass {m} kg must be positive"))),
    }
}

/// Principal frame (COM, eigenvectors of the inertia as a right-handed rotation)
/// and the principal moments.
pub fn principal_frame(com: Point3<f64>, inertia_W: &Matrix3<f64>) -> (Isometry3<f64>, Vector3<f64>) {
    let sym = (inertia_W + inertia_W.transpose()) * 0.5;
    let eig = sym.symmetric_eigen();
    let mut R = eig.eigenvectors;
    if R.determinant() < 0.0 {
        R.set_column(2, &(-R.column(2)));
    }
    let rot = UnitQuaternion::from_rotation_matrix(&Rotation3::from_matrix_unchecked(R));
    let d = eig.eigenvalues.map(|v| v.max(1e-9));
    (Isometry3::from_parts(Translation3::from(com.coords), rot), d)
}

/// Volume, centroid and inertia about the centroid (world axes) of a mesh of
/// unit density, whatever its winding: closed components are solids, open ones
/// shells of [`mass::DEFAULT_SHELL_THICKNESS`] (see [`super::mass`]). A mesh
/// without material gives (0, origin, 0).
pub fn mesh_mass_properties(mesh: &TriMesh) -> (f64, Point3<f64>, Matrix3<f64>) {
    match mass::mesh_mass(mesh, &MassOptions::default()) {
        Ok(m) => (m.volume, m.com, m.inertia),
        Err(_) => (0.0, Point3::origin(), Matrix3::zeros()),
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use geometry::chair::ChairKind;

    #[test]
    fn mesh_mass_properties_agree_with_the_parts_of_a_procedural_chair() {
        let chair = Chair::generate(ChairKind::Dining, 3);
        let parts = chair.mass_properties(1.0);
        let (vol, com, inertia) = mesh_mass_properties(&chair.mesh());
        assert!((vol - parts.mass).abs() < 1e-9 * parts.mass.max(1.0) + 1e-6, "{vol} vs {}", parts.mass);
        assert!((com - parts.com).norm() < 1e-6, "{com} vs {}", parts.com);
        assert!((inertia - parts.inertia_W).norm() < 1e-6 * parts.inertia_W.norm().max(1.0) + 1e-9);
    }

    #[test]
    fn principal_frame_diagonalises_the_inertia() {
        let chair = Chair::generate(ChairKind::Armchair, 1);
        let body = ChairBody::from_chair(&chair, ChairMass::Total(6.0)).unwrap();
        let mp = chair.mass_properties(1.0);
        let R = body.X_WI.rotation.to_rotation_matrix();
        let I_W = mp.inertia_W * (6.0 / mp.mass);
        let D = R.matrix().transpose() * I_W * R.matrix();
        assert!((D - Matrix3::from_diagonal(&body.inertia_diag)).norm() < 1e-9 * D.norm());
        assert!(ChairBody::from_chair(&chair, ChairMass::Density(-1.0)).is_err());
    }

    #[test]
    fn mesh_pieces_cover_a_mesh_chair_and_keep_its_mass() {
        let chair = Chair::generate(ChairKind::Stool, 2);
        let mesh = chair.mesh();
        let body = ChairBody::from_mesh(&mesh, ChairMass::Total(6.0)).unwrap();
        assert!((body.mass - 6.0).abs() < 1e-9);
        assert!(!body.pieces.is_empty());
        // the hulls' support points span the mesh's bounding box (within a voxel)
        let (lo, hi) = mesh.aabb();
        let pts: Vec<Point3<f64>> = body.support_I.iter().map(|p| body.X_WI * p).collect();
        let zmin = pts.iter().map(|p| p.z).fold(f64::INFINITY, f64::min);
        let zmax = pts.iter().map(|p| p.z).fold(f64::NEG_INFINITY, f64::max);
        let tol = 0.03 * (hi - lo).norm();
        assert!((zmin - lo.z).abs() < tol && (zmax - hi.z).abs() < tol, "{zmin}..{zmax} vs {}..{}", lo.z, hi.z);
    }
}
