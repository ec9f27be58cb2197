//! Output files, one exporter per file kind. Every file is written to a temporary file in
//! the destination folder and renamed into place ([`atomic`]), so a crash or a failed
//! record never leaves a half-written file behind and a re-run replaces files cleanly.

pub mod atomic;
pub mod records_csv;
pub mod spectra_csv;

use std::path::PathBuf;

/// An output file could not be written or read.
#[derive(Debug, thiserror::Error)]
pub enum OutputError {
    #[error("{path}: {source}")]
    Io {
        path: PathBuf,
        #[source]
        source: std::io::Error,
    },
    #[error("{path}:{line}: {message}")]
    Parse {
        path: PathBuf,
        line: usize,
        message: String,
    },
}

impl OutputError {
    pub fn io(path: impl Into<PathBuf>, source: std::io::Error) -> Self {
        OutputError::Io {
            path: path.into(),
            source,
        }
    }
}

/// Format an f64 so it round-trips exactly (Rust's `{}` prints the shortest string that
/// parses back to the same value).
pub fn fmt_f64(x: f64) -> String {
    format!("{x}")
}
