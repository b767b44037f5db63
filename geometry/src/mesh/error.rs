//! Errors of mesh input, output and validation.

use thiserror::Error;

/// Everything that can be wrong with a mesh file or an in-memory mesh. Every
/// variant names the input (`name`: the file path, or a label such as
/// `"<generated>"` for meshes that never came from a file).
#[derive(Debug, Error)]
pub enum MeshError {
    #[error("{name}: cannot read or write: {source}")]
    Io {
        name: String,
        #[source]
        source: std::io::Error,
    },
    #[error("{name}: not a valid {format} file: {message}")]
    Parse {
        name: String,
        format: &'static str,
        message: String,
    },
    #[error("{name}: unsupported mesh format (extension must be .obj, .stl or .ply{writable})", writable = if *.write { "; writing supports .obj and .ply" } else { "" })]
    UnsupportedFormat { name: String, write: bool },
    #[error("{name}: mesh is empty ({what})")]
    Empty { name: String, what: &'static str },
    #[error("{name}: vertex {vertex} has a NaN or infinite coordinate")]
    NonFinite { name: String, vertex: usize },
    #[error("{name}: face {face} refers to vertex {index}, but the mesh has only {vertex_count} vertices")]
    IndexOutOfRange {
        name: String,
        face: usize,
        index: i64,
        vertex_count: usize,
    },
    #[error("{name}: {count} of {total} faces are degenerate (zero area or repeated vertex; first is face {first}); the mesh is broken")]
    Degenerate {
        name: String,
        count: usize,
        total: usize,
        first: usize,
    },
    #[error("{name}: implausible size for a chair in metres: {extent:.4} units along its longest side; {suggestion}")]
    ImplausibleSize {
        name: String,
        extent: f64,
        suggestion: String,
    },
}
