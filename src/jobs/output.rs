//! Writing results: CSV time series with a units header (charts: [`crate::charts`]).

use crate::error::{Error, Result};
use std::io::Write;
use std::path::Path;

/// The error for a failed read or write of `path`.
pub(super) fn io(path: &Path, e: std::io::Error) -> Error {
    Error::Io {
        path: path.display().to_string(),
        source: e,
    }
}

/// Writes `bytes` to `path` aside first (a file of this process's own beside it) and moves
/// it over: a write cut short, by a fault or a kill, leaves whatever was at `path` whole.
/// Creates the folder.
pub fn write_aside(path: &Path, bytes: &[u8]) -> Result<()> {
    if let Some(dir) = path.parent() {
        std::fs::create_dir_all(dir).map_err(|e| io(dir, e))?;
    }
    let tmp = path.with_extension(format!("part{}", std::process::id()));
    std::fs::write(&tmp, bytes).map_err(|e| io(path, e))?;
    std::fs::rename(&tmp, path).map_err(|e| io(path, e))
}

/// Writes `rows` under a header of column names that carry their SI units, e.g. `t_s`.
pub fn write_csv(
    path: &Path,
    header: &[&str],
    rows: impl IntoIterator<Item = Vec<f64>>,
) -> Result<()> {
    if let Some(dir) = path.parent() {
        std::fs::create_dir_all(dir).map_err(|e| io(dir, e))?;
    }
    let f = std::fs::File::create(path).map_err(|e| io(path, e))?;
    let mut w = std::io::BufWriter::new(f);
    writeln!(w, "{}", header.join(",")).map_err(|e| io(path, e))?;
    for r in rows {
        let line: Vec<String> = r.iter().map(|x| format!("{x}")).collect();
        writeln!(w, "{}", line.join(",")).map_err(|e| io(path, e))?;
    }
    w.flush().map_err(|e| io(path, e))
}
