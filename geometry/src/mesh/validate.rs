//! Validation and cleaning of meshes read from files.
//!
//! Order of the checks (each error names the input):
//! 1. empty (no vertices / no faces);
//! 2. NaN or infinite coordinates;
//! 3. face indices out of range (negative ones included);
//! 4. weld duplicate vertices (positions equal within 1e-9 of the bounding-box
//!    diagonal), then drop faces listed more than once, whatever their winding
//!    (the set of corner indices decides; polygons are compared before they are
//!    fanned into triangles, so a quad listed twice in opposite orders is caught
//!    even though its two fans would use different diagonals);
//! 5. degenerate faces (a repeated vertex or zero area): a few are common in real
//!    models and are dropped; if more than [`LoadOptions::max_degenerate_fraction`]
//!    of the faces are degenerate the mesh is broken and rejected;
//! 6. size: a chair in metres has its longest side between 0.1 and 4 m; otherwise
//!    the error suggests the unit the numbers look like (900 → millimetres).

use super::{aabb_of, MeshError, TriMesh};
use nalgebra::Point3;
use std::collections::HashMap;
use std::collections::HashSet;

/// A mesh as a reader produced it, before any check: polygons (3 or more
/// corners, fanned into triangles after cleaning), indices as i64 so that
/// negative or huge indices survive until they are reported.
#[derive(Debug, Clone, Default)]
pub struct RawMesh {
    pub vertices: Vec<Point3<f64>>,
    pub faces: Vec<Vec<i64>>,
}

/// What validation may do.
#[derive(Debug, Clone)]
pub struct LoadOptions {
    /// Reject meshes whose longest side cannot be a chair in metres.
    pub check_chair_size: bool,
    /// Longest side bounds (metres) when `check_chair_size` is on.
    pub min_extent_m: f64,
    pub max_extent_m: f64,
    /// Largest share of degenerate faces that is silently dropped.
    pub max_degenerate_fraction: f64,
}

impl Default for LoadOptions {
    fn default() -> Self {
        LoadOptions {
            check_chair_size: true,
            min_extent_m: 0.1,
            max_extent_m: 4.0,
            max_degenerate_fraction: 0.05,
        }
    }
}

impl LoadOptions {
    /// Options for meshes that are not chairs (no size check).
    pub fn any_size() -> Self {
        LoadOptions {
            check_chair_size: false,
            ..Default::default()
        }
    }
}

/// What cleaning changed.
#[derive(Debug, Clone, Default, PartialEq, Eq)]
pub struct CleanReport {
    pub vertices_in: usize,
    pub faces_in: usize,
    pub welded_vertices: usize,
    pub duplicate_faces: usize,
    pub degenerate_faces: usize,
    pub unused_vertices: usize,
}

/// Runs every check and cleaning step; see the module docs.
pub fn validate_and_clean(
    raw: RawMesh,
    name: &str,
    options: &LoadOptions,
) -> Result<(TriMesh, CleanReport), MeshError> {
    let mut report = CleanReport {
        vertices_in: raw.vertices.len(),
        faces_in: raw.faces.len(),
        ..Default::default()
    };
    check_not_empty(&raw, name)?;
    check_finite(&raw, name)?;
    check_indices(&raw, name)?;
    let (vertices, polygons) = weld_vertices(&raw, &mut report);
    let faces = drop_duplicate_faces(polygons, &mut report);
    let faces = drop_degenerate_faces(&vertices, faces, name, options, &mut report)?;
    let mesh = compact_vertices(vertices, faces, &mut report);
    if options.check_chair_size {
        check_chair_size(&mesh, name, options)?;
    }
    Ok((mesh, report))
}

fn check_not_empty(raw: &RawMesh, name: &str) -> Result<(), MeshError> {
    if raw.vertices.is_empty() {
        return Err(MeshError::Empty { name: name.into(), what: "no vertices" });
    }
    if raw.faces.is_empty() {
        return Err(MeshError::Empty { name: name.into(), what: "no faces" });
    }
    Ok(())
}

fn check_finite(raw: &RawMesh, name: &str) -> Result<(), MeshError> {
    match raw.vertices.iter().position(|p| !p.iter().all(|c| c.is_finite())) {
        Some(vertex) => Err(MeshError::NonFinite { name: name.into(), vertex }),
        None => Ok(()),
    }
}

fn check_indices(raw: &RawMesh, name: &str) -> Result<(), MeshError> {
    let n = raw.vertices.len() as i64;
    for (face, f) in raw.faces.iter().enumerate() {
        if f.len() < 3 {
            return Err(MeshError::Parse {
                name: name.into(),
                format: "mesh",
                message: format!("face {face} has {} corners (need 3 or more)", f.len()),
            });
        }
        if let Some(&index) = f.iter().find(|&&i| i < 0 || i >= n) {
            return Err(MeshError::IndexOutOfRange {
                name: name.into(),
                face,
                index,
                vertex_count: raw.vertices.len(),
            });
        }
    }
    Ok(())
}

/// Welds vertices whose positions agree after quantisation to 1e-9 of the
/// bounding-box diagonal (exact duplicates in practice, e.g. STL soups).
fn weld_vertices(raw: &RawMesh, report: &mut CleanReport) -> (Vec<Point3<f64>>, Vec<Vec<u32>>) {
    let (lo, hi) = aabb_of(&raw.vertices);
    let diag = (hi - lo).norm();
    let q = if diag > 0.0 { diag * 1e-9 } else { 1.0 };
    let mut map: HashMap<[i64; 3], u32> = HashMap::with_capacity(raw.vertices.len());
    let mut vertices = Vec::with_capacity(raw.vertices.len());
    let remap: Vec<u32> = raw
        .vertices
        .iter()
        .map(|p| {
            let key = [
                ((p.x - lo.x) / q).round() as i64,
                ((p.y - lo.y) / q).round() as i64,
                ((p.z - lo.z) / q).round() as i64,
            ];
            *map.entry(key).or_insert_with(|| {
                vertices.push(*p);
                (vertices.len() - 1) as u32
            })
        })
        .collect();
    report.welded_vertices = raw.vertices.len() - vertices.len();
    let faces = raw
        .faces
        .iter()
        .map(|f| f.iter().map(|&i| remap[i as usize]).collect())
        .collect();
    (vertices, faces)
}

/// Keeps the first of faces with the same set of vertices (both windings count
/// as the same face: orientation is decided from geometry later), then fans the
/// polygons into triangles and drops triangles repeated across polygons.
fn drop_duplicate_faces(polygons: Vec<Vec<u32>>, report: &mut CleanReport) -> Vec<[u32; 3]> {
    let n = polygons.len();
    let mut seen_poly: HashSet<Vec<u32>> = HashSet::with_capacity(n);
    let mut dropped = 0;
    let mut triangles = Vec::with_capacity(n);
    for f in polygons {
        let mut key = f.clone();
        key.sort_unstable();
        key.dedup();
        // Faces with repeated corners are left for the degenerate check.
        if key.len() == f.len() && !seen_poly.insert(key) {
            dropped += 1;
            continue;
        }
        for k in 1..f.len() - 1 {
            triangles.push([f[0], f[k], f[k + 1]]);
        }
    }
    let mut seen: HashSet<[u32; 3]> = HashSet::with_capacity(triangles.len());
    let before = triangles.len();
    let kept: Vec<[u32; 3]> = triangles
        .into_iter()
        .filter(|t| {
            let mut k = *t;
            k.sort_unstable();
            k[0] == k[1] || k[1] == k[2] || seen.insert(k)
        })
        .collect();
    report.duplicate_faces = dropped + before - kept.len();
    kept
}

fn drop_degenerate_faces(
    vertices: &[Point3<f64>],
    faces: Vec<[u32; 3]>,
    name: &str,
    options: &LoadOptions,
    report: &mut CleanReport,
) -> Result<Vec<[u32; 3]>, MeshError> {
    let (lo, hi) = aabb_of(vertices);
    let diag = (hi - lo).norm();
    // Twice the area below this is zero for practical purposes.
    let min_cross = (diag * diag * 1e-14).max(f64::MIN_POSITIVE);
    let total = faces.len();
    let mut first = None;
    let mut kept = Vec::with_capacity(total);
    for (i, f) in faces.into_iter().enumerate() {
        let degenerate = f[0] == f[1] || f[1] == f[2] || f[0] == f[2] || {
            let [a, b, c] = f.map(|k| vertices[k as usize]);
            (b - a).cross(&(c - a)).norm() <= min_cross
        };
        if degenerate {
            first.get_or_insert(i);
        } else {
            kept.push(f);
        }
    }
    let count = total - kept.len();
    report.degenerate_faces = count;
    if count > 0 && (kept.is_empty() || count as f64 > options.max_degenerate_fraction * total as f64) {
        return Err(MeshError::Degenerate {
            name: name.into(),
            count,
            total,
            first: first.unwrap_or(0),
        });
    }
    Ok(kept)
}

fn compact_vertices(vertices: Vec<Point3<f64>>, faces: Vec<[u32; 3]>, report: &mut CleanReport) -> TriMesh {
    let mut remap = vec![u32::MAX; vertices.len()];
    let mut out = Vec::with_capacity(vertices.len());
    let triangles = faces
        .into_iter()
        .map(|f| {
            f.map(|k| {
                let r = &mut remap[k as usize];
                if *r == u32::MAX {
                    out.push(vertices[k as usize]);
                    *r = (out.len() - 1) as u32;
                }
                *r
            })
        })
        .collect();
    report.unused_vertices = vertices.len() - out.len();
    TriMesh { vertices: out, triangles }
}

/// Candidate units: (name, metres per unit).
const UNITS: [(&str, f64); 4] = [
    ("millimetres", 0.001),
    ("centimetres", 0.01),
    ("inches", 0.0254),
    ("decimetres", 0.1),
];

fn check_chair_size(mesh: &TriMesh, name: &str, options: &LoadOptions) -> Result<(), MeshError> {
    let (lo, hi) = mesh.aabb();
    let extent = (hi - lo).max();
    if extent >= options.min_extent_m && extent <= options.max_extent_m {
        return Ok(());
    }
    Err(MeshError::ImplausibleSize {
        name: name.into(),
        extent,
        suggestion: unit_suggestion(extent, options),
    })
}

/// The unit that would turn `extent` into the most chair-like size (about 0.9 m).
pub fn unit_suggestion(extent: f64, options: &LoadOptions) -> String {
    if extent > options.max_extent_m {
        let (unit, f) = UNITS
            .iter()
            .copied()
            .filter(|(_, f)| {
                let m = extent * f;
                m >= options.min_extent_m && m <= options.max_extent_m
            })
            .min_by(|a, b| {
                let da = (extent * a.1 / 0.9).ln().abs();
                let db = (extent * b.1 / 0.9).ln().abs();
                da.total_cmp(&db)
            })
            .unwrap_or(("millimetres or smaller", 0.001));
        format!(
            "looks like {unit}: scale by {f} to get metres ({:.3} m)",
            extent * f
        )
    } else {
        format!(
            "too small for a chair in metres (expected a longest side of {}-{} m)",
            options.min_extent_m, options.max_extent_m
        )
    }
}
