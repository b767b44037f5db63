//! Triangle meshes: the type, its files and its validation.
//!
//! - [`TriMesh`]: indexed triangles in metres (world frame unless said otherwise).
//! - Files: [`TriMesh::load`] reads OBJ (tobj), STL ASCII/binary (stl_io) and PLY
//!   ASCII/binary (ply-rs); [`TriMesh::save`] writes OBJ or PLY by extension
//!   (atomically: temporary file, then rename).
//! - Parts ([`TriMesh::parts`]): connected components, and the part a point lies on.
//! - Validation ([`validate`]): every loaded mesh is checked (empty, non-finite,
//!   index range, degenerate faces, plausible chair size in metres) and cleaned
//!   (duplicate vertices welded, faces listed twice — with either winding —
//!   kept once). Face winding is never trusted downstream: outward normals come
//!   from geometry (see [`crate::sampling`]).

mod error;
mod obj;
mod parts;
mod ply;
mod stl;
pub mod validate;

pub use error::MeshError;
pub use parts::Parts;
pub use validate::{CleanReport, LoadOptions};

use nalgebra::{Point3, Vector3};
use std::path::Path;

/// An indexed triangle mesh in metres, world frame unless said otherwise.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct TriMesh {
    pub vertices: Vec<Point3<f64>>,
    pub triangles: Vec<[u32; 3]>,
}

/// Mesh file formats by extension.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum MeshFormat {
    Obj,
    Stl,
    Ply,
}

impl MeshFormat {
    /// The format named by a path's extension (case-insensitive).
    pub fn from_path(path: &Path) -> Option<MeshFormat> {
        let ext = path.extension()?.to_str()?.to_ascii_lowercase();
        match ext.as_str() {
            "obj" => Some(MeshFormat::Obj),
            "stl" => Some(MeshFormat::Stl),
            "ply" => Some(MeshFormat::Ply),
            _ => None,
        }
    }
}

impl TriMesh {
    pub fn new(vertices: Vec<Point3<f64>>, triangles: Vec<[u32; 3]>) -> TriMesh {
        TriMesh { vertices, triangles }
    }

    /// Reads an OBJ, STL or PLY file, validates and cleans it, with the default
    /// [`LoadOptions`] (which include the chair-size check).
    pub fn load(path: impl AsRef<Path>) -> Result<TriMesh, MeshError> {
        Self::load_with(path, &LoadOptions::default()).map(|(m, _)| m)
    }

    /// [`TriMesh::load`] with explicit options; also returns what cleaning did.
    pub fn load_with(
        path: impl AsRef<Path>,
        options: &LoadOptions,
    ) -> Result<(TriMesh, CleanReport), MeshError> {
        let path = path.as_ref();
        let name = path.display().to_string();
        let raw = match MeshFormat::from_path(path) {
            Some(MeshFormat::Obj) => obj::read(path, &name)?,
            Some(MeshFormat::Stl) => stl::read(path, &name)?,
            Some(MeshFormat::Ply) => ply::read(path, &name)?,
            None => return Err(MeshError::UnsupportedFormat { name, write: false }),
        };
        validate::validate_and_clean(raw, &name, options)
    }

    /// Writes the mesh as OBJ or (binary little-endian) PLY, chosen by extension.
    /// The file appears complete or not at all.
    pub fn save(&self, path: impl AsRef<Path>) -> Result<(), MeshError> {
        let path = path.as_ref();
        let name = path.display().to_string();
        match MeshFormat::from_path(path) {
            Some(MeshFormat::Obj) => obj::write(self, path, &name),
            Some(MeshFormat::Ply) => ply::write(self, path, &name),
            _ => Err(MeshError::UnsupportedFormat { name, write: true }),
        }
    }

    /// Axis-aligned bounding box (min, max). For an empty mesh both are the origin.
    pub fn aabb(&self) -> (Point3<f64>, Point3<f64>) {
        aabb_of(&self.vertices)
    }

    /// The parry mesh (with its BVH) for ray casts and collision queries.
    ///
    /// Panics if the mesh has no triangles (parry cannot represent that); every
    /// loaded or generated mesh has some. Use [`TriMesh::try_to_parry`] otherwise.
    pub fn to_parry(&self) -> parry3d_f64::shape::TriMesh {
        self.try_to_parry()
            .expect("TriMesh::to_parry on a mesh without triangles")
    }

    /// The parry mesh, or an error for an empty mesh.
    pub fn try_to_parry(&self) -> Result<parry3d_f64::shape::TriMesh, MeshError> {
        parry3d_f64::shape::TriMesh::new(self.vertices.clone(), self.triangles.clone()).map_err(
            |_| MeshError::Empty {
                name: "<to_parry>".into(),
                what: "no triangles",
            },
        )
    }

    /// The three corners of triangle `t`.
    pub fn triangle(&self, t: usize) -> [Point3<f64>; 3] {
        let [a, b, c] = self.triangles[t];
        [
            self.vertices[a as usize],
            self.vertices[b as usize],
            self.vertices[c as usize],
        ]
    }

    /// Unnormalised normal (b - a) × (c - a) of triangle `t`, following its winding;
    /// its length is twice the area.
    pub fn face_cross(&self, t: usize) -> Vector3<f64> {
        let [a, b, c] = self.triangle(t);
        (b - a).cross(&(c - a))
    }

    /// Area of triangle `t`.
    pub fn triangle_area(&self, t: usize) -> f64 {
        0.5 * self.face_cross(t).norm()
    }

    /// Total surface area.
    pub fn area(&self) -> f64 {
        (0..self.triangles.len()).map(|t| self.triangle_area(t)).sum()
    }

    /// Signed volume by the divergence theorem. Exact for closed, consistently
    /// outward-wound meshes (such as [`crate::chair::Chair::mesh`], where it is the
    /// sum of the part volumes); meaningless for arbitrary real meshes.
    pub fn signed_volume(&self) -> f64 {
        (0..self.triangles.len())
            .map(|t| {
                let [a, b, c] = self.triangle(t);
                a.coords.dot(&b.coords.cross(&c.coords)) / 6.0
            })
            .sum()
    }

    /// Appends another mesh (its vertex indices shifted).
    pub fn append(&mut self, other: &TriMesh) {
        let offset = self.vertices.len() as u32;
        self.vertices.extend_from_slice(&other.vertices);
        self.triangles.extend(
            other
                .triangles
                .iter()
                .map(|t| [t[0] + offset, t[1] + offset, t[2] + offset]),
        );
    }

    /// Moves every vertex by `v`.
    pub fn translate(&mut self, v: &Vector3<f64>) {
        for p in &mut self.vertices {
            *p += v;
        }
    }

    /// The mesh moved by a rigid motion.
    pub fn transformed(&self, X: &nalgebra::Isometry3<f64>) -> TriMesh {
        TriMesh {
            vertices: self.vertices.iter().map(|p| X * p).collect(),
            triangles: self.triangles.clone(),
        }
    }

    /// The shift that puts the mesh in the chair convention (footprint centred at
    /// the origin, lowest point on z = 0), e.g. for the paper's template whose
    /// origin is at a corner. Apply it with [`TriMesh::translate`].
    pub fn floor_centring_shift(&self) -> Vector3<f64> {
        let (lo, hi) = self.aabb();
        Vector3::new(-(lo.x + hi.x) / 2.0, -(lo.y + hi.y) / 2.0, -lo.z)
    }

    /// Validates and cleans an in-memory mesh (as [`TriMesh::load`] does for files);
    /// `name` labels it in errors.
    pub fn validated(
        self,
        name: &str,
        options: &LoadOptions,
    ) -> Result<(TriMesh, CleanReport), MeshError> {
        let raw = validate::RawMesh {
            vertices: self.vertices,
            faces: self
                .triangles
                .iter()
                .map(|t| t.iter().map(|&i| i as i64).collect())
                .collect(),
        };
        validate::validate_and_clean(raw, name, options)
    }
}

pub(crate) fn aabb_of(points: &[Point3<f64>]) -> (Point3<f64>, Point3<f64>) {
    if points.is_empty() {
        return (Point3::origin(), Point3::origin());
    }
    let mut lo = points[0];
    let mut hi = points[0];
    for p in points {
        for i in 0..3 {
            lo[i] = lo[i].min(p[i]);
            hi[i] = hi[i].max(p[i]);
        }
    }
    (lo, hi)
}
