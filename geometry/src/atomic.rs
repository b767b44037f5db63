//! Atomic file output: write to a temporary file beside the target, then rename,
//! so a failed or interrupted write never leaves a half-written file.

use std::fs::File;
use std::io::{BufWriter, Write};
use std::path::{Path, PathBuf};

/// Calls `fill` with a buffered writer on a temporary file in the target's
/// folder and renames it onto `path` if `fill` and the flush succeed; removes it
/// otherwise.
pub(crate) fn write_atomically<E>(
    path: &Path,
    io_err: impl Fn(std::io::Error) -> E,
    fill: impl FnOnce(&mut BufWriter<File>) -> Result<(), E>,
) -> Result<(), E> {
    let tmp = temp_path(path);
    let file = File::create(&tmp).map_err(&io_err)?;
    let mut w = BufWriter::new(file);
    let result = fill(&mut w).and_then(|()| {
        w.flush().map_err(&io_err)?;
        w.get_ref().sync_all().map_err(&io_err)
    });
    drop(w);
    match result.and_then(|()| std::fs::rename(&tmp, path).map_err(&io_err)) {
        Ok(()) => Ok(()),
        Err(e) => {
            let _ = std::fs::remove_file(&tmp);
            Err(e)
        }
    }
}

fn temp_path(path: &Path) -> PathBuf {
    let file_name = path
        .file_name()
        .map(|s| s.to_string_lossy().into_owned())
        .unwrap_or_else(|| "out".into());
    path.with_file_name(format!(".{file_name}.tmp-{}", std::process::id()))
}
