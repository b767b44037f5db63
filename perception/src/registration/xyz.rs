//! Plain-text point clouds: one point per line, `x y z` separated by white space
//! (blank lines and `#` comments skipped), the format other CPD programs exchange.
//! Writing goes to a temporary file beside the target and is renamed into place,
//! so a failed run never leaves a half-written cloud.

use std::io::Write;
use std::path::{Path, PathBuf};

use nalgebra::Point3;
use thiserror::Error;

#[derive(Debug, Error)]
pub enum XyzError {
    #[error("{path}: {err}")]
    Io { path: PathBuf, err: std::io::Error },
    #[error("{path} line {line}: {problem}")]
    Parse { path: PathBuf, line: usize, problem: String },
    #[error("{path}: no points")]
    Empty { path: PathBuf },
}

pub fn parse_xyz(text: &str, path: &Path) -> Result<Vec<Point3<f64>>, XyzError> {
    let mut pts = Vec::new();
    for (i, raw) in text.lines().enumerate() {
        let l = raw.split('#').next().unwrap_or("").trim();
        if l.is_empty() {
            continue;
        }
        let perr = |problem: String| XyzError::Parse { path: path.to_path_buf(), line: i + 1, problem };
        let fields: Vec<&str> = l.split_whitespace().collect();
        if fields.len() != 3 {
            return Err(perr(format!("expected 3 numbers (x y z), found {} fields", fields.len())));
        }
        let mut v = [0.0; 3];
        for (k, f) in fields.iter().enumerate() {
            v[k] = f.parse::<f64>().map_err(|_| perr(format!("{f:?} is not a number")))?;
            if !v[k].is_finite() {
                return Err(perr(format!("{f:?} is not finite")));
            }
        }
        pts.push(Point3::new(v[0], v[1], v[2]));
    }
    if pts.is_empty() {
        return Err(XyzError::Empty { path: path.to_path_buf() });
    }
    Ok(pts)
}

pub fn read_xyz(path: &Path) -> Result<Vec<Point3<f64>>, XyzError> {
    let text = std::fs::read_to_string(path).map_err(|err| XyzError::Io { path: path.to_path_buf(), err })?;
    parse_xyz(&text, path)
}

/// Write atomically: `path.tmp.<pid>` then rename.
pub fn write_xyz(path: &Path, points: &[Point3<f64>]) -> Result<(), XyzError> {
    let io = |err| XyzError::Io { path: path.to_path_buf(), err };
    let mut tmp = path.as_os_str().to_owned();
    tmp.push(format!(".tmp.{}", std::process::id()));
    let tmp = PathBuf::from(tmp);
    let result = (|| {
        let mut f = std::io::BufWriter::new(std::fs::File::create(&tmp)?);
        for p in points {
            writeln!(f, "{} {} {}", p.x, p.y, p.z)?;
        }
        f.into_inner().map_err(|e| e.into_error())?.sync_all()?;
        std::fs::rename(&tmp, path)
    })();
    if result.is_err() {
        let _ = std::fs::remove_file(&tmp);
    }
    result.map_err(io)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn round_trip_and_errors() {
        let dir = std::env::temp_dir().join(format!("chairlift-xyz-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let p = dir.join("a.xyz");
        let pts = vec![Point3::new(0.1, -2.5, 3e-7), Point3::new(1.0, 2.0, 3.0)];
        write_xyz(&p, &pts).unwrap();
        assert_eq!(read_xyz(&p).unwrap(), pts);
        let e = parse_xyz("1 2 3\n1 2\n", Path::new("b.xyz")).unwrap_err().to_string();
        assert!(e.contains("b.xyz line 2"), "{e}");
        assert!(parse_xyz("1 2 x\n", Path::new("c")).unwrap_err().to_string().contains("not a number"));
        assert!(matches!(parse_xyz("# nothing\n", Path::new("d")), Err(XyzError::Empty { .. })));
        assert!(write_xyz(&dir.join("missing/dir/x.xyz"), &pts).is_err());
        std::fs::remove_dir_all(&dir).unwrap();
    }
}
