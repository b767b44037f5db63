//! STL files, ASCII and binary (stl_io, which also indexes equal vertices).

use super::validate::RawMesh;
use super::MeshError;
use nalgebra::Point3;
use std::path::Path;

pub(super) fn read(path: &Path, name: &str) -> Result<RawMesh, MeshError> {
    let mut f = std::fs::File::open(path)
        .map_err(|source| MeshError::Io { name: name.into(), source })?;
    let len = f.metadata().map(|m| m.len()).unwrap_or(0);
    if len == 0 {
        return Err(MeshError::Empty { name: name.into(), what: "empty file" });
    }
    let mesh = stl_io::read_stl(&mut f).map_err(|e| MeshError::Parse {
        name: name.into(),
        format: "STL",
        message: e.to_string(),
    })?;
    Ok(RawMesh {
        vertices: mesh
            .vertices
            .iter()
            .map(|v| Point3::new(v[0] as f64, v[1] as f64, v[2] as f64))
            .collect(),
        faces: mesh
            .faces
            .iter()
            .map(|t| t.vertices.iter().map(|&i| i as i64).collect())
            .collect(),
    })
}
