//! Output files. Every file kind has one writer type here, of one of two shapes:
//!
//! - streamed, where rows arrive a record at a time and a run may hold 20,000 records:
//!   [`spectra_csv::SpectraCsvWriter`], [`records_csv::RecordsCsvWriter`] and
//!   [`problems_csv::ProblemsCsvWriter`] (`create`,
//!   then a row group per record, then `finish`);
//! - whole, where the content is at hand: a value borrowing it that implements
//!   [`WholeFile`] (`write(path)`): [`spectra_csv::RecordCsv`], [`tripartite_csv::TripartiteCsv`],
//!   [`suite_csv::SuiteCsv`], [`scale_factors_csv::ScaleFactorsCsv`],
//!   [`target_csv::TargetCsv`], [`modes_csv::ModesCsv`], [`modes_csv::ModeShapesCsv`],
//!   [`rsa_csv::RsaModesCsv`], [`rsa_csv::RsaCsv`],
//!   [`code_csv::CodeCsv`],
//!   [`rha_csv::RhaCsv`], [`rha_csv::RhaRecordsCsv`], [`rha_csv::RhaSuiteCsv`],
//!   [`inelastic_csv::InelasticCsv`], [`inelastic_suite_csv::InelasticSuiteCsv`],
//!   [`run_json::RunJson`], [`image::SvgFile`], [`image::PngFile`].
//!
//! Either way the file is written to a temporary file in the destination folder and
//! renamed into place ([`atomic`]), so a crash or a failed record never leaves a
//! half-written file behind and a re-run replaces files cleanly. Where files go in a run
//! folder is decided in one place, [`layout::RunLayout`]. CSV is written and read with
//! the `csv` crate; [`csv_read`] is the reading skeleton every reader shares.

pub mod atomic;
pub mod code_csv;
pub mod csv_read;
pub mod image;
pub mod inelastic_csv;
pub mod inelastic_history_csv;
pub mod inelastic_suite_csv;
pub mod layout;
pub mod modes_csv;
pub mod pair_plot_files;
pub mod pair_scale_factors_csv;
pub mod pairs_csv;
pub mod problems_csv;
pub mod records_csv;
pub mod rha_csv;
pub mod rotd_csv;
pub mod rsa_csv;
pub mod run_json;
pub mod scale_factors_csv;
pub mod spectra_csv;
pub mod suite_csv;
pub mod target_csv;
pub mod tripartite_csv;

use std::path::{Path, PathBuf};

pub use code_csv::CodeCsv;
pub use image::{PngFile, RecordPlotFiles, SvgFile};
pub use inelastic_csv::{InelasticCsv, InelasticCsvWriter};
pub use inelastic_history_csv::InelasticHistoryCsv;
pub use inelastic_suite_csv::InelasticSuiteCsv;
pub use layout::{PairFile, RecordFile, RunLayout, record_stem};
pub use modes_csv::{ModeShapesCsv, ModesCsv};
pub use problems_csv::{ProblemStatus, ProblemsCsvWriter};
pub use records_csv::RecordsCsvWriter;
pub use rha_csv::{RhaCsv, RhaRecordsCsv, RhaSuiteCsv};
pub use rsa_csv::{RsaCsv, RsaModesCsv};
pub use run_json::RunJson;
pub use scale_factors_csv::ScaleFactorsCsv;
pub use spectra_csv::{RecordCsv, SpectraCsvWriter, SpectrumRows};
pub use suite_csv::SuiteCsv;
pub use target_csv::TargetCsv;
pub use tripartite_csv::TripartiteCsv;

/// An output file could not be written or read.
#[derive(Debug, thiserror::Error)]
pub enum OutputError {
    /// The cause is written into the message and not also chained as a `source`: main
    /// prints the chain (`{:#}`), which would repeat it.
    #[error("{path}: {cause}")]
    Io {
        path: PathBuf,
        cause: std::io::Error,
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
            cause: source,
        }
    }

    /// A CSV writer's error: I/O underneath, or (never for the plain fields written here)
    /// a serialization error, reported as I/O on `path` all the same.
    pub(crate) fn csv(path: &Path, e: csv::Error) -> Self {
        let source = match e.into_kind() {
            csv::ErrorKind::Io(e) => e,
            other => std::io::Error::other(format!("{other:?}")),
        };
        OutputError::io(path, source)
    }
}

/// Format an f64 so it round-trips exactly (Rust's `{}` prints the shortest string that
/// parses back to the same value). Every number in every output goes through here (the
/// csv crate's own serializer prints floats differently: `1e-5`, `0.0`).
pub fn fmt_f64(x: f64) -> String {
    format!("{x}")
}

/// An f64 that serializes as [`fmt_f64`] prints it, for the serde row types of the CSV
/// writers.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Num(pub f64);

impl serde::Serialize for Num {
    fn serialize<S: serde::Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        s.collect_str(&self.0)
    }
}

/// A file kind written whole: its bytes are made in memory, then written atomically
/// ([`atomic::write`]: whole or not at all, no fsync, as suits many small files).
pub trait WholeFile {
    /// The file's bytes, appended to `buf`.
    fn render(&self, buf: &mut Vec<u8>) -> Result<(), csv::Error>;

    /// Write the file at `path` (its folder is created if missing).
    fn write(&self, path: &Path) -> Result<(), OutputError> {
        let mut buf = Vec::new();
        self.render(&mut buf)
            .map_err(|e| OutputError::csv(path, e))?;
        atomic::write(path, &buf)
    }
}

/// A CSV writer over `w` as every output writes: `,`, `\n` line ends, fields quoted only
/// where they must be (a delimiter, quote, CR or LF inside).
pub(crate) fn csv_writer<W: std::io::Write>(w: W) -> csv::Writer<W> {
    csv::WriterBuilder::new()
        .has_headers(false)
        .buffer_capacity(64 * 1024)
        .from_writer(w)
}

/// A streamed CSV at `path` (a temporary file until [`commit_csv`]), its header written.
pub(crate) fn create_csv<I, T>(
    path: &Path,
    header: I,
) -> Result<csv::Writer<atomic::AtomicFile>, OutputError>
where
    I: IntoIterator<Item = T>,
    T: AsRef<[u8]>,
{
    let mut csv = csv_writer(atomic::AtomicFile::create(path)?);
    csv.write_record(header)
        .map_err(|e| OutputError::csv(path, e))?;
    Ok(csv)
}

/// Flush a streamed CSV, sync it and rename it into place.
pub(crate) fn commit_csv(csv: csv::Writer<atomic::AtomicFile>) -> Result<(), OutputError> {
    let file = csv.into_inner().map_err(|e| {
        let source = std::io::Error::new(e.error().kind(), e.error().to_string());
        OutputError::io(e.into_inner().get_ref().path(), source)
    })?;
    file.commit()
}

/// Append raw rows to a streamed CSV.
pub(crate) fn write_raw(
    csv: &mut csv::Writer<atomic::AtomicFile>,
    rows: &[csv::ByteRecord],
) -> Result<(), OutputError> {
    for r in rows {
        if let Err(e) = csv.write_byte_record(r) {
            return Err(OutputError::csv(csv.get_ref().path(), e));
        }
    }
    Ok(())
}

/// Serialize `header` then `rows` to `buf`: the body of every serde-row CSV kind.
pub(crate) fn render_rows<T: serde::Serialize>(
    buf: &mut Vec<u8>,
    header: &[&str],
    rows: impl IntoIterator<Item = T>,
) -> Result<(), csv::Error> {
    let mut w = csv_writer(buf);
    w.write_record(header)?;
    for r in rows {
        w.serialize(r)?;
    }
    w.flush()?;
    Ok(())
}
