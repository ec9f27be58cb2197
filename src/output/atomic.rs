//! Write-then-rename: the file appears whole or not at all.

use std::io::Write;
use std::path::Path;

use super::OutputError;

fn temp_in(path: &Path) -> Result<tempfile::NamedTempFile, OutputError> {
    let dir = path
        .parent()
        .filter(|p| !p.as_os_str().is_empty())
        .unwrap_or(Path::new("."));
    std::fs::create_dir_all(dir).map_err(|e| OutputError::io(dir, e))?;
    tempfile::Builder::new()
        .prefix(".quakespec-")
        .suffix(".tmp")
        .tempfile_in(dir)
        .map_err(|e| OutputError::io(dir, e))
}

/// Write `bytes` to `path` atomically: a temporary file in the same folder (same file
/// system, so the rename is atomic), then renamed over `path`.
pub fn write(path: &Path, bytes: &[u8]) -> Result<(), OutputError> {
    let mut tmp = temp_in(path)?;
    tmp.write_all(bytes).map_err(|e| OutputError::io(path, e))?;
    // No fsync here: these are the many small per-record files, and an fsync each cost
    // more than computing them (1000 records: 2.2 s against 0.3 s). The rename still makes
    // each file appear whole; the streamed tidy files (AtomicFile) are synced.
    make_readable(tmp.path(), path)?;
    tmp.persist(path)
        .map_err(|e| OutputError::io(path, e.error))?;
    Ok(())
}

/// An output streamed to a temporary file, renamed on `commit`. Dropped without `commit`,
/// the temporary file is removed and `path` is untouched. Unbuffered: the CSV writer on
/// top buffers.
pub struct AtomicFile {
    path: std::path::PathBuf,
    tmp: tempfile::NamedTempFile,
}

impl AtomicFile {
    pub fn create(path: &Path) -> Result<Self, OutputError> {
        Ok(AtomicFile {
            path: path.to_path_buf(),
            tmp: temp_in(path)?,
        })
    }

    pub fn path(&self) -> &Path {
        &self.path
    }

    /// Sync and rename into place.
    pub fn commit(self) -> Result<(), OutputError> {
        let AtomicFile { path, tmp } = self;
        tmp.as_file()
            .sync_all()
            .map_err(|e| OutputError::io(&path, e))?;
        make_readable(tmp.path(), &path)?;
        tmp.persist(&path)
            .map_err(|e| OutputError::io(&path, e.error))?;
        Ok(())
    }
}

impl Write for AtomicFile {
    fn write(&mut self, buf: &[u8]) -> std::io::Result<usize> {
        self.tmp.write(buf)
    }

    fn flush(&mut self) -> std::io::Result<()> {
        self.tmp.flush()
    }
}

/// tempfile creates files 0600 (private); results are ordinary files others may read, so
/// give them the usual 0644 before they take their final name.
fn make_readable(tmp: &Path, path: &Path) -> Result<(), OutputError> {
    #[cfg(unix)]
    {
        use std::os::unix::fs::PermissionsExt;
        std::fs::set_permissions(tmp, std::fs::Permissions::from_mode(0o644))
            .map_err(|e| OutputError::io(path, e))?;
    }
    let _ = (tmp, path);
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn uncommitted_file_leaves_nothing() {
        let dir = tempfile::tempdir().unwrap();
        let p = dir.path().join("out.csv");
        std::fs::write(&p, "old").unwrap();
        {
            let mut f = AtomicFile::create(&p).unwrap();
            f.write_all(b"half").unwrap();
            // dropped: simulates a failure mid-write
        }
        assert_eq!(std::fs::read_to_string(&p).unwrap(), "old");
        assert_eq!(std::fs::read_dir(dir.path()).unwrap().count(), 1);
        let mut f = AtomicFile::create(&p).unwrap();
        f.write_all(b"new").unwrap();
        f.commit().unwrap();
        assert_eq!(std::fs::read_to_string(&p).unwrap(), "new");
        write(&p, b"again").unwrap();
        assert_eq!(std::fs::read_to_string(&p).unwrap(), "again");
        #[cfg(unix)]
        {
            use std::os::unix::fs::PermissionsExt;
            assert_eq!(
                std::fs::metadata(&p).unwrap().permissions().mode() & 0o777,
                0o644
            );
        }
        assert_eq!(std::fs::read_dir(dir.path()).unwrap().count(), 1);
    }
}
