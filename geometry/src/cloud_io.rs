//! Point cloud files.
//!
//! - PLY, ASCII or binary (read with ply-rs): a `vertex` element with x y z and,
//!   optionally, nx ny nz (normals are read only when all three are present and are
//!   renormalised). [`write_ply`] writes binary little-endian doubles,
//!   [`write_ply_ascii`] ASCII.
//! - XYZ text: one point a line, `x y z` or `x y z nx ny nz`, separated by spaces,
//!   tabs or commas; `#` starts a comment. Either every line has normals or none.
//!
//! Reading checks: the file has at least one point, every coordinate is finite,
//! normals are finite and non-zero. Writing is atomic (temporary file + rename).

use crate::atomic::write_atomically;
use crate::plyfile::{self, PlyReadError};
use crate::PointCloud;
use nalgebra::{Point3, Vector3};
use std::io::{BufRead, BufReader, Write};
use std::path::Path;
use thiserror::Error;

#[derive(Debug, Error)]
pub enum CloudError {
    #[error("{name}: cannot read or write: {source}")]
    Io {
        name: String,
        #[source]
        source: std::io::Error,
    },
    #[error("{name}: not a valid {format} point cloud: {message}")]
    Parse {
        name: String,
        format: &'static str,
        message: String,
    },
    #[error("{name}: point cloud is empty")]
    Empty { name: String },
    #[error("{name}: point {index} has a NaN or infinite coordinate")]
    NonFinite { name: String, index: usize },
    #[error("{name}: normal of point {index} is zero, NaN or infinite")]
    BadNormal { name: String, index: usize },
    #[error("{name}: the cloud has {points} points but {normals} normals")]
    NormalCount {
        name: String,
        points: usize,
        normals: usize,
    },
}

fn name_of(path: &Path) -> String {
    path.display().to_string()
}

/// Reads a PLY cloud (ASCII or binary; normals if nx ny nz are there).
pub fn read_ply(path: impl AsRef<Path>) -> Result<PointCloud, CloudError> {
    let path = path.as_ref();
    let name = name_of(path);
    let parse = |message: String| CloudError::Parse { name: name.clone(), format: "PLY", message };
    let ply = plyfile::read(path).map_err(|e| match e {
        PlyReadError::Io(source) => CloudError::Io { name: name.clone(), source },
        PlyReadError::Parse(m) => parse(m),
    })?;
    let vs = ply
        .payload
        .get("vertex")
        .ok_or_else(|| CloudError::Empty { name: name.clone() })?;
    let has_normals = ply
        .header
        .elements
        .get("vertex")
        .map(|e| ["nx", "ny", "nz"].iter().all(|k| e.properties.contains_key(*k)))
        .unwrap_or(false);
    let mut cloud = PointCloud {
        points: Vec::with_capacity(vs.len()),
        normals: has_normals.then(|| Vec::with_capacity(vs.len())),
    };
    for (i, v) in vs.iter().enumerate() {
        let [x, y, z] = plyfile::xyz(v, ["x", "y", "z"])
            .ok_or_else(|| parse(format!("vertex {i} lacks numeric x, y, z")))?;
        cloud.points.push(Point3::new(x, y, z));
        if let Some(ns) = &mut cloud.normals {
            let [nx, ny, nz] = plyfile::xyz(v, ["nx", "ny", "nz"])
                .ok_or_else(|| parse(format!("vertex {i} lacks numeric nx, ny, nz")))?;
            ns.push(Vector3::new(nx, ny, nz));
        }
    }
    check_and_normalise(cloud, &name)
}

/// Writes a binary little-endian PLY (doubles; nx ny nz when the cloud has normals).
pub fn write_ply(path: impl AsRef<Path>, cloud: &PointCloud) -> Result<(), CloudError> {
    write_ply_format(path.as_ref(), cloud, true)
}

/// Writes an ASCII PLY.
pub fn write_ply_ascii(path: impl AsRef<Path>, cloud: &PointCloud) -> Result<(), CloudError> {
    write_ply_format(path.as_ref(), cloud, false)
}

fn write_ply_format(path: &Path, cloud: &PointCloud, binary: bool) -> Result<(), CloudError> {
    let name = name_of(path);
    check_normal_count(cloud, &name)?;
    let io = |source| CloudError::Io { name: name.clone(), source };
    let xyz: &[&str] = &["double x", "double y", "double z"];
    let xyzn: &[&str] = &[
        "double x", "double y", "double z", "double nx", "double ny", "double nz",
    ];
    write_atomically(path, io, |w| {
        (|| -> std::io::Result<()> {
            let props = if cloud.normals.is_some() { xyzn } else { xyz };
            plyfile::header(w, binary, "chairlift point cloud, metres", &[("vertex", cloud.points.len(), props)])?;
            for (i, p) in cloud.points.iter().enumerate() {
                let mut vals = vec![p.x, p.y, p.z];
                if let Some(ns) = &cloud.normals {
                    vals.extend_from_slice(ns[i].as_slice());
                }
                if binary {
                    for v in vals {
                        w.write_all(&v.to_le_bytes())?;
                    }
                } else {
                    let line: Vec<String> = vals.iter().map(|v| v.to_string()).collect();
                    writeln!(w, "{}", line.join(" "))?;
                }
            }
            Ok(())
        })()
        .map_err(io)
    })
}

/// Reads an XYZ text cloud (`x y z` or `x y z nx ny nz` per line).
pub fn read_xyz(path: impl AsRef<Path>) -> Result<PointCloud, CloudError> {
    let path = path.as_ref();
    let name = name_of(path);
    let io = |source| CloudError::Io { name: name.clone(), source };
    let f = std::fs::File::open(path).map_err(io)?;
    let mut cloud = PointCloud::default();
    let mut columns = None;
    for (lineno, line) in BufReader::new(f).lines().enumerate() {
        let line = line.map_err(io)?;
        let content = line.split('#').next().unwrap_or("").trim();
        if content.is_empty() {
            continue;
        }
        let parse = |message: String| CloudError::Parse {
            name: name.clone(),
            format: "XYZ",
            message: format!("line {}: {message}", lineno + 1),
        };
        let vals: Vec<f64> = content
            .split(|c: char| c.is_whitespace() || c == ',')
            .filter(|s| !s.is_empty())
            .map(|s| s.parse::<f64>().map_err(|_| parse(format!("{s:?} is not a number"))))
            .collect::<Result<_, _>>()?;
        if vals.len() != 3 && vals.len() != 6 {
            return Err(parse(format!("{} numbers (expected 3 or 6)", vals.len())));
        }
        match columns {
            None => {
                columns = Some(vals.len());
                if vals.len() == 6 {
                    cloud.normals = Some(Vec::new());
                }
            }
            Some(c) if c != vals.len() => {
                return Err(parse(format!("{} numbers but earlier lines had {c}", vals.len())))
            }
            _ => {}
        }
        cloud.points.push(Point3::new(vals[0], vals[1], vals[2]));
        if let Some(ns) = &mut cloud.normals {
            ns.push(Vector3::new(vals[3], vals[4], vals[5]));
        }
    }
    check_and_normalise(cloud, &name)
}

/// Writes an XYZ text cloud (with normals when the cloud has them).
pub fn write_xyz(path: impl AsRef<Path>, cloud: &PointCloud) -> Result<(), CloudError> {
    let path = path.as_ref();
    let name = name_of(path);
    check_normal_count(cloud, &name)?;
    let io = |source| CloudError::Io { name: name.clone(), source };
    write_atomically(path, io, |w| {
        (|| -> std::io::Result<()> {
            for (i, p) in cloud.points.iter().enumerate() {
                match &cloud.normals {
                    Some(ns) => {
                        let n = ns[i];
                        writeln!(w, "{} {} {} {} {} {}", p.x, p.y, p.z, n.x, n.y, n.z)?
                    }
                    None => writeln!(w, "{} {} {}", p.x, p.y, p.z)?,
                }
            }
            Ok(())
        })()
        .map_err(io)
    })
}

/// Reads a cloud by extension (.ply or .xyz/.txt).
pub fn read_cloud(path: impl AsRef<Path>) -> Result<PointCloud, CloudError> {
    let path = path.as_ref();
    match path.extension().and_then(|e| e.to_str()).map(|e| e.to_ascii_lowercase()).as_deref() {
        Some("ply") => read_ply(path),
        _ => read_xyz(path),
    }
}

/// Writes a cloud by extension (.ply binary, anything else XYZ text).
pub fn write_cloud(path: impl AsRef<Path>, cloud: &PointCloud) -> Result<(), CloudError> {
    let path = path.as_ref();
    match path.extension().and_then(|e| e.to_str()).map(|e| e.to_ascii_lowercase()).as_deref() {
        Some("ply") => write_ply(path, cloud),
        _ => write_xyz(path, cloud),
    }
}

fn check_normal_count(cloud: &PointCloud, name: &str) -> Result<(), CloudError> {
    match &cloud.normals {
        Some(ns) if ns.len() != cloud.points.len() => Err(CloudError::NormalCount {
            name: name.into(),
            points: cloud.points.len(),
            normals: ns.len(),
        }),
        _ => Ok(()),
    }
}

fn check_and_normalise(mut cloud: PointCloud, name: &str) -> Result<PointCloud, CloudError> {
    if cloud.points.is_empty() {
        return Err(CloudError::Empty { name: name.into() });
    }
    if let Some(index) = cloud.points.iter().position(|p| !p.iter().all(|c| c.is_finite())) {
        return Err(CloudError::NonFinite { name: name.into(), index });
    }
    if let Some(ns) = &mut cloud.normals {
        for (index, n) in ns.iter_mut().enumerate() {
            let len = n.norm();
            if !(len.is_finite() && len > 1e-12) {
                return Err(CloudError::BadNormal { name: name.into(), index });
            }
            *n /= len;
        }
    }
    Ok(cloud)
}
