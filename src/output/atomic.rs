//! Write-then-rename: the file appears whole or not at all.

use std::io::Write;
use std::path::Path;

use super::OutputError;

/// Write `bytes` to `path` atomically: a temporary file in the same folder (same file
/// system, so the rename is atomic), then renamed over `path`.
pub fn write(path: &Path, bytes: &[u8]) -> Result<(), OutputError> {
    let dir = path
        .parent()
        .filter(|p| !p.as_os_str().is_empty())
        .unwrap_or(Path::new("."));
    std::fs::create_dir_all(dir).map_err(|e| OutputError::io(dir, e))?;
    let mut tmp = tempfile::Builder::new()
        .prefix(".quakespec-")
        .suffix(".tmp")
        .tempfile_in(dir)
        .map_err(|e| OutputError::io(dir, e))?;
    tmp.write_all(bytes).map_err(|e| OutputError::io(path, e))?;
    // No fsync here: these are the many small per-record files, and an fsync each cost
    // more than computing them (1000 records: 2.2 s against 0.3 s). The rename still makes
    // each file appear whole; the streamed tidy files (AtomicFile) are synced.
    make_readable(tmp.path(), path)?;
    tmp.persist(path)
        .map_err(|e| OutputError::io(path, e.error))?;
    Ok(())
}

/// An output being built in memory or streamed to a temporary file, renamed on `commit`.
/// Dropped without `commit`, the temporary file is removed and `path` is untouched.
pub struct AtomicFile {
    path: std::path::PathBuf,
    tmp: tempfile::NamedTempFile,
    writer: std::io::BufWriter<std::fs::File>,
}

impl AtomicFile {
    pub fn create(path: &Path) -> Result<Self, OutputError> {
        let dir = path
            .parent()
            .filter(|p| !p.as_os_str().is_empty())
            .unwrap_or(Path::new("."));
        std::fs::create_dir_all(dir).map_err(|e| OutputError::io(dir, e))?;
        let tmp = tempfile::Builder::new()
            .prefix(".quakespec-")
            .suffix(".tmp")
            .tempfile_in(dir)
            .map_err(|e| OutputError::io(dir, e))?;
        let file = tmp.reopen().map_err(|e| OutputError::io(path, e))?;
        Ok(AtomicFile {
            path: path.to_path_buf(),
            tmp,
            writer: std::io::BufWriter::new(file),
        })
    }

    pub fn writer(&mut self) -> &mut impl Write {
        &mut self.writer
    }

    pub fn commit(self) -> Result<(), OutputError> {
        let AtomicFile { path, tmp, writer } = self;
        let file = writer
            .into_inner()
            .map_err(|e| OutputError::io(&path, e.into_error()))?;
        file.sync_all().map_err(|e| OutputError::io(&path, e))?;
        make_readable(tmp.path(), &path)?;
        tmp.persist(&path)
            .map_err(|e| OutputError::io(&path, e.error))?;
        Ok(())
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
            f.writer().write_all(b"half").unwrap();
            // dropped: simulates a failure mid-write
        }
        assert_eq!(std::fs::read_to_string(&p).unwrap(), "old");
        assert_eq!(std::fs::read_dir(dir.path()).unwrap().count(), 1);
        let mut f = AtomicFile::create(&p).unwrap();
        f.writer().write_all(b"new").unwrap();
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
