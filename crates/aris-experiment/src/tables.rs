//! Atomic file writes.

use crate::error::ExpError;
use std::io::Write;
use std::path::Path;

/// Writes `bytes` to `path` through a temporary file in the same directory, fsynced and
/// renamed, so that a reader (or a crash) never sees a half-written file. A path that names a
/// device or a pipe (`--emit-jobs /dev/stdout`) is written as it is: a rename would put a
/// regular file in its place (as root, over `/dev/null` itself).
pub fn write_atomic(path: &Path, bytes: &[u8]) -> Result<(), ExpError> {
    if std::fs::metadata(path).is_ok_and(|m| !m.is_file() && !m.is_dir()) {
        return std::fs::write(path, bytes).map_err(|e| ExpError::io(path, e));
    }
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

#[cfg(test)]
mod tests {
    use super::*;

    /// A device is written to, not replaced by a regular file (as a rename would, as root).
    #[cfg(unix)]
    #[test]
    fn a_device_is_written_not_replaced() {
        use std::os::unix::fs::FileTypeExt;
        let null = Path::new("/dev/null");
        write_atomic(null, b"job lines\n").unwrap();
        assert!(std::fs::metadata(null).unwrap().file_type().is_char_device());
    }

    /// A regular file is replaced whole.
    #[test]
    fn a_file_is_replaced_whole() {
        let dir = crate::testing::scratch("aris-write-atomic");
        let path = dir.join("a.csv");
        write_atomic(&path, b"first, longer\n").unwrap();
        write_atomic(&path, b"second\n").unwrap();
        assert_eq!(std::fs::read(&path).unwrap(), b"second\n");
        assert!(!dir.join("a.csv.tmp").exists(), "no temporary file left");
    }
}
