//! OBJ files (tobj): all objects merged, polygons triangulated.

use super::validate::RawMesh;
use super::{MeshError, TriMesh};
use crate::atomic::write_atomically;
use nalgebra::Point3;
use std::io::Write;
use std::path::Path;

pub(super) fn read(path: &Path, name: &str) -> Result<RawMesh, MeshError> {
    // Check the file can be opened first, so that "missing file" is an I/O error.
    std::fs::metadata(path).map_err(|source| MeshError::Io { name: name.into(), source })?;
    let options = tobj::LoadOptions {
        // Polygons are kept whole so that duplicates are recognised before fanning.
        triangulate: false,
        single_index: false,
        ignore_points: true,
        ignore_lines: true,
    };
    let (models, _materials) = tobj::load_obj(path, &options).map_err(|e| MeshError::Parse {
        name: name.into(),
        format: "OBJ",
        message: e.to_string(),
    })?;
    let mut raw = RawMesh::default();
    for m in &models {
        let offset = raw.vertices.len() as i64;
        raw.vertices.extend(
            m.mesh
                .positions
                .chunks_exact(3)
                .map(|c| Point3::new(c[0], c[1], c[2])),
        );
        let idx = &m.mesh.indices;
        if m.mesh.face_arities.is_empty() {
            // All triangles.
            raw.faces.extend(idx.chunks_exact(3).map(|c| c.iter().map(|&i| i as i64 + offset).collect()));
        } else {
            let mut at = 0usize;
            for &arity in &m.mesh.face_arities {
                let arity = arity as usize;
                let end = (at + arity).min(idx.len());
                raw.faces.push(idx[at..end].iter().map(|&i| i as i64 + offset).collect());
                at = end;
            }
        }
    }
    Ok(raw)
}

pub(super) fn write(mesh: &TriMesh, path: &Path, name: &str) -> Result<(), MeshError> {
    let io = |source| MeshError::Io { name: name.into(), source };
    write_atomically(path, io, |w| {
        (|| -> std::io::Result<()> {
            writeln!(w, "# chairlift mesh, metres, z up")?;
            for p in &mesh.vertices {
                writeln!(w, "v {} {} {}", p.x, p.y, p.z)?;
            }
            for t in &mesh.triangles {
                writeln!(w, "f {} {} {}", t[0] + 1, t[1] + 1, t[2] + 1)?;
            }
            Ok(())
        })()
        .map_err(io)
    })
}
