//! PLY reading shared by meshes and clouds (ply-rs, ASCII and binary), and a
//! small writer for the two layouts this project writes.

use ply_rs::parser::Parser;
use ply_rs::ply::{DefaultElement, Ply, Property};
use std::io::{BufReader, Write};
use std::path::Path;

/// Parses a whole PLY file; errors are plain messages, the caller names the file.
pub(crate) fn read(path: &Path) -> Result<Ply<DefaultElement>, PlyReadError> {
    let f = std::fs::File::open(path).map_err(PlyReadError::Io)?;
    let mut r = BufReader::new(f);
    let parser = Parser::<DefaultElement>::new();
    parser
        .read_ply(&mut r)
        .map_err(|e| PlyReadError::Parse(e.to_string()))
}

pub(crate) enum PlyReadError {
    Io(std::io::Error),
    Parse(String),
}

/// A scalar property as f64.
pub(crate) fn scalar(p: &Property) -> Option<f64> {
    Some(match *p {
        Property::Char(v) => v as f64,
        Property::UChar(v) => v as f64,
        Property::Short(v) => v as f64,
        Property::UShort(v) => v as f64,
        Property::Int(v) => v as f64,
        Property::UInt(v) => v as f64,
        Property::Float(v) => v as f64,
        Property::Double(v) => v,
        _ => return None,
    })
}

/// An integer list property as i64s.
pub(crate) fn index_list(p: &Property) -> Option<Vec<i64>> {
    Some(match p {
        Property::ListChar(v) => v.iter().map(|&x| x as i64).collect(),
        Property::ListUChar(v) => v.iter().map(|&x| x as i64).collect(),
        Property::ListShort(v) => v.iter().map(|&x| x as i64).collect(),
        Property::ListUShort(v) => v.iter().map(|&x| x as i64).collect(),
        Property::ListInt(v) => v.iter().map(|&x| x as i64).collect(),
        Property::ListUInt(v) => v.iter().map(|&x| x as i64).collect(),
        _ => return None,
    })
}

/// Reads `x y z` of every vertex element entry.
pub(crate) fn xyz(el: &DefaultElement, names: [&str; 3]) -> Option<[f64; 3]> {
    Some([
        scalar(el.get(names[0])?)?,
        scalar(el.get(names[1])?)?,
        scalar(el.get(names[2])?)?,
    ])
}

/// Writes a PLY header.
pub(crate) fn header(
    w: &mut impl Write,
    binary: bool,
    comment: &str,
    elements: &[(&str, usize, &[&str])],
) -> std::io::Result<()> {
    writeln!(w, "ply")?;
    writeln!(
        w,
        "format {} 1.0",
        if binary { "binary_little_endian" } else { "ascii" }
    )?;
    writeln!(w, "comment {comment}")?;
    for (name, count, props) in elements {
        writeln!(w, "element {name} {count}")?;
        for p in props.iter() {
            writeln!(w, "property {p}")?;
        }
    }
    writeln!(w, "end_header")
}
