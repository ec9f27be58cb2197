//! `run.json`, a run's options and progress ([`crate::run::manifest::Manifest`]), written
//! whole and read back by `--resume` and `merge`.

use std::path::Path;

use super::{OutputError, WholeFile};
use crate::run::manifest::Manifest;

/// `run.json` for a manifest.
#[derive(Debug, Clone, Copy)]
pub struct RunJson<'a>(pub &'a Manifest);

impl WholeFile for RunJson<'_> {
    fn render(&self, buf: &mut Vec<u8>) -> Result<(), csv::Error> {
        // Plain fields and string keys: serializing cannot fail.
        serde_json::to_writer_pretty(&mut *buf, self.0).expect("a manifest serializes");
        buf.push(b'\n');
        Ok(())
    }
}

impl RunJson<'_> {
    /// Read a folder's `run.json` (at `path`); `Ok(None)` when there is none.
    pub fn read(path: &Path) -> Result<Option<Manifest>, OutputError> {
        let text = match std::fs::read_to_string(path) {
            Ok(t) => t,
            Err(e) if e.kind() == std::io::ErrorKind::NotFound => return Ok(None),
            Err(e) => return Err(OutputError::io(path, e)),
        };
        serde_json::from_str(&text)
            .map(Some)
            .map_err(|e| OutputError::Parse {
                path: path.to_path_buf(),
                line: e.line(),
                message: format!(
                    "{e}: not a run.json this quakespec can read (written by quakespec {}?)",
                    text.split("\"quakespec\"")
                        .nth(1)
                        .and_then(|r| r.split('"').nth(1))
                        .unwrap_or("unknown")
                ),
            })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn run_json_round_trips() {
        let dir = tempfile::tempdir().unwrap();
        let p = dir.path().join("run.json");
        assert_eq!(RunJson::read(&p).unwrap(), None);
        let m = crate::run::manifest::tests::manifest();
        RunJson(&m).write(&p).unwrap();
        // Floats round-trip (serde_json's float_roundtrip): the periods compare equal.
        assert_eq!(RunJson::read(&p).unwrap(), Some(m));
    }

    #[test]
    fn a_foreign_run_json_is_refused_with_its_version() {
        let dir = tempfile::tempdir().unwrap();
        let p = dir.path().join("run.json");
        std::fs::write(&p, "{\"quakespec\": \"9.0\", \"x\": 1}").unwrap();
        let e = RunJson::read(&p).unwrap_err().to_string();
        assert!(e.contains("9.0") && e.contains("run.json"), "{e}");
    }
}
