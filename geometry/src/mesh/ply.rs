//! PLY meshes: `vertex` element with x y z, `face` element with a list property
//! `vertex_indices` (or `vertex_index`); polygons are fanned into triangles.

use super::validate::RawMesh;
use super::{MeshError, TriMesh};
use crate::atomic::write_atomically;
use crate::plyfile::{self, PlyReadError};
use nalgebra::Point3;
use std::io::Write;
use std::path::Path;

pub(super) fn read(path: &Path, name: &str) -> Result<RawMesh, MeshError> {
    let parse = |message: String| MeshError::Parse { name: name.into(), format: "PLY", message };
    let ply = plyfile::read(path).map_err(|e| match e {
        PlyReadError::Io(source) => MeshError::Io { name: name.into(), source },
        PlyReadError::Parse(m) => parse(m),
    })?;
    let mut raw = RawMesh::default();
    if let Some(vs) = ply.payload.get("vertex") {
        for (i, v) in vs.iter().enumerate() {
            let [x, y, z] = plyfile::xyz(v, ["x", "y", "z"])
                .ok_or_else(|| parse(format!("vertex {i} lacks numeric x, y, z")))?;
            raw.vertices.push(Point3::new(x, y, z));
        }
    }
    if let Some(fs) = ply.payload.get("face") {
        for (i, f) in fs.iter().enumerate() {
            let list = f
                .get("vertex_indices")
                .or_else(|| f.get("vertex_index"))
                .and_then(plyfile::index_list)
                .ok_or_else(|| parse(format!("face {i} lacks an integer list vertex_indices")))?;
            if list.len() < 3 {
                return Err(parse(format!("face {i} has {} vertices (need 3 or more)", list.len())));
            }
            raw.faces.push(list);
        }
    }
    Ok(raw)
}

pub(super) fn write(mesh: &TriMesh, path: &Path, name: &str) -> Result<(), MeshError> {
    let io = |source| MeshError::Io { name: name.into(), source };
    write_atomically(path, io, |w| {
        (|| -> std::io::Result<()> {
            plyfile::header(
                w,
                true,
                "chairlift mesh, metres, z up",
                &[
                    ("vertex", mesh.vertices.len(), &["double x", "double y", "double z"]),
                    ("face", mesh.triangles.len(), &["list uchar int vertex_indices"]),
                ],
            )?;
            for p in &mesh.vertices {
                for c in [p.x, p.y, p.z] {
                    w.write_all(&c.to_le_bytes())?;
                }
            }
            for t in &mesh.triangles {
                w.write_all(&[3u8])?;
                for &i in t {
                    w.write_all(&(i as i32).to_le_bytes())?;
                }
            }
            Ok(())
        })()
        .map_err(io)
    })
}
