//! Small file helpers: atomic writes and plain CSV (numbers and simple names only, so no
//! quoting is needed).

use crate::error::ExpError;
use std::io::Write;
use std::path::Path;

/// Writes `bytes` to `path` through a temporary file in the same directory, fsynced and
/// renamed, so that a reader (or a crash) never sees a half-written file.
pub fn write_atomic(path: &Path, bytes: &[u8]) -> Result<(), ExpError> {
    let tmp = path.with_extension(format!(
        "{}.tmp",
        path.extension().and_then(|e| e.to_str()).unwrap_or("")
    ));
    let write = || -> std::io::Result<()> {
        let mut f = std::fs::File::create(&tmp)?;
        f.write_all(bytes)?;
        f.sync_all()?;
        std::fs::rename(&tmp, path)
    };
    write().map_err(|e| ExpError::io(path, e))
}

/// Reads a CSV file written by this crate: the header and the rows, split at commas.
pub fn read_csv(path: &Path) -> Result<(Vec<String>, Vec<Vec<String>>), ExpError> {
    let text = std::fs::read_to_string(path).map_err(|e| ExpError::io(path, e))?;
    let mut lines = text.lines().filter(|l| !l.trim().is_empty());
    let header: Vec<String> = lines
        .next()
        .ok_or_else(|| ExpError::io(path, "empty CSV file"))?
        .split(',')
        .map(str::to_string)
        .collect();
    let rows: Vec<Vec<String>> = lines.map(|l| l.split(',').map(str::to_string).collect()).collect();
    if let Some((i, r)) = rows.iter().enumerate().find(|(_, r)| r.len() != header.len()) {
        return Err(ExpError::io(
            path,
            format!("row {} has {} fields, the header {}", i + 1, r.len(), header.len()),
        ));
    }
    Ok((header, rows))
}

/// A field of a numeric CSV row by position, as f64 or u64, with an error naming the file, the
/// row and the text.
pub(crate) struct Fields<'a> {
    path: &'a Path,
    row: usize,
    values: &'a [String],
}

impl Fields<'_> {
    fn bad(&self, k: usize) -> ExpError {
        ExpError::io(
            self.path,
            format!("row {}: `{}` is not a number", self.row + 1, self.values[k]),
        )
    }
    /// Field `k` as a float.
    pub(crate) fn f(&self, k: usize) -> Result<f64, ExpError> {
        self.values[k].parse().map_err(|_| self.bad(k))
    }
    /// Field `k` as an unsigned integer.
    pub(crate) fn u(&self, k: usize) -> Result<u64, ExpError> {
        self.values[k].parse().map_err(|_| self.bad(k))
    }
}

/// Reads a CSV file whose header must be `header`, turning each row into a `T`.
pub(crate) fn read_rows<T>(
    path: &Path,
    header: &str,
    row: impl Fn(&Fields) -> Result<T, ExpError>,
) -> Result<Vec<T>, ExpError> {
    let (found, rows) = read_csv(path)?;
    if found.join(",") != header {
        return Err(ExpError::io(path, format!("unexpected header `{}`", found.join(","))));
    }
    rows.iter()
        .enumerate()
        .map(|(i, values)| row(&Fields { path, row: i, values }))
        .collect()
}

/// Formats a float for CSV: full precision, `NaN` and `inf` spelled as Rust does.
pub(crate) fn num(x: f64) -> String {
    if x == x.trunc() && x.abs() < 1e15 {
        format!("{x:.1}")
    } else {
        format!("{x}")
    }
}
