//! Writing a file so that it is either whole or not there: a temporary file, then a rename.

use std::io::Write as _;
use std::path::{Path, PathBuf};

/// The temporary file next to `out` that is renamed onto it.
fn temporary_path(out: &Path) -> PathBuf {
    let name = out
        .file_name()
        .map(|n| n.to_string_lossy().into_owned())
        .unwrap_or_default();
    out.with_file_name(format!(".{name}.{}.tmp", std::process::id()))
}

/// Writes `bytes` to `out`: to a temporary file in the same directory, synced, then renamed
/// over `out`. On any error the temporary file is removed and `out` is left as it was.
pub fn write_atomically(out: &Path, bytes: &[u8]) -> std::io::Result<()> {
    if out.is_dir() {
        return Err(std::io::Error::other("is a directory"));
    }
    let tmp = temporary_path(out);
    let result = (|| {
        let mut file = std::fs::File::create(&tmp)?;
        file.write_all(bytes)?;
        file.sync_all()?;
        drop(file);
        std::fs::rename(&tmp, out)
    })();
    if result.is_err() {
        let _ = std::fs::remove_file(&tmp);
    }
    result
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn replaces_the_file_and_leaves_no_temporary() {
        let dir = tempfile::tempdir().unwrap();
        let out = dir.path().join("path.csv");
        std::fs::write(&out, "old").unwrap();
        write_atomically(&out, b"new").unwrap();
        assert_eq!(std::fs::read(&out).unwrap(), b"new");
        assert_eq!(std::fs::read_dir(dir.path()).unwrap().count(), 1);
        assert!(write_atomically(dir.path(), b"x").is_err());
        let missing = dir.path().join("no/such/dir.csv");
        assert!(write_atomically(&missing, b"x").is_err());
    }
}
