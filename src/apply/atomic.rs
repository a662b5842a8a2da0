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
    write_atomically_with(out, |w| w.write_all(bytes), |e| e)
}

/// Creates the temporary file next to `out`, lets `write` fill it, then syncs it and
/// renames it over `out`. When `write` or any step fails, the temporary file is removed and
/// `out` is left as it was; `write`'s error is returned, or the step's from `io_error`.
pub fn write_atomically_with<T, E>(
    out: &Path,
    write: impl FnOnce(&mut std::io::BufWriter<std::fs::File>) -> Result<T, E>,
    io_error: impl Fn(std::io::Error) -> E,
) -> Result<T, E> {
    if out.is_dir() {
        return Err(io_error(std::io::Error::other("is a directory")));
    }
    let tmp = temporary_path(out);
    let result = (|| {
        let file = std::fs::File::create(&tmp).map_err(&io_error)?;
        let mut writer = std::io::BufWriter::with_capacity(1 << 16, file);
        let value = write(&mut writer)?;
        let file = writer.into_inner().map_err(|e| io_error(e.into_error()))?;
        file.sync_all().map_err(&io_error)?;
        drop(file);
        std::fs::rename(&tmp, out).map_err(&io_error)?;
        Ok(value)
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
