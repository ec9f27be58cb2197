//! `inelastic.csv`: the constant-ductility and constant-strength spectra of a run, tidy:
//! one row per (record, damping, period, target μ) and per (record, damping, period, R)
//! (docs/INELASTIC.md). Constant-ductility rows leave `strength_reduction` empty;
//! constant-strength rows leave `target_ductility` and `multiple_solutions` empty. Where a
//! target μ is not reached above the scan's weakest strength the strength columns are
//! empty.
//!
//! fy_norm = fy/f0 (f0 the elastic peak force), r_y = 1/fy_norm, ay_g = fy/(m·g) the yield
//! pseudo-acceleration, uy_m = fy/k, um_m the peak |u|, ductility = um/uy achieved.

use std::path::Path;

use super::atomic::AtomicFile;
use super::{OutputError, WholeFile, csv_writer, fmt_f64};
use crate::inelastic::Hysteresis;
use crate::inelastic::cpu::RecordSpectra;
use crate::units::G_MPS2;

/// The columns of `inelastic.csv`, in order.
pub const INELASTIC_COLUMNS: [&str; 13] = [
    "record",
    "hysteresis",
    "damping",
    "period_s",
    "target_ductility",
    "fy_norm",
    "r_y",
    "ay_g",
    "uy_m",
    "um_m",
    "ductility",
    "multiple_solutions",
    "strength_reduction",
];

/// `inelastic.csv` of every record's spectra.
#[derive(Debug, Clone, Copy)]
pub struct InelasticCsv<'a> {
    pub hysteresis: Hysteresis,
    pub spectra: &'a [RecordSpectra],
}

/// A finite value as [`fmt_f64`] prints it, empty for NaN (not reached).
fn num(x: f64) -> String {
    if x.is_nan() {
        String::new()
    } else {
        fmt_f64(x)
    }
}

impl WholeFile for InelasticCsv<'_> {
    fn render(&self, buf: &mut Vec<u8>) -> Result<(), csv::Error> {
        let mut w = csv_writer(buf);
        w.write_record(INELASTIC_COLUMNS)?;
        for rec in self.spectra {
            write_record_rows(&mut w, self.hysteresis, rec)?;
        }
        w.flush()?;
        Ok(())
    }
}

/// One record's rows: per oscillator, its constant-ductility rows then its
/// constant-strength rows. The one place rows are formatted, so the streamed file
/// (`compute`) and the whole one (`inelastic`) agree to the byte.
fn write_record_rows<W: std::io::Write>(
    w: &mut csv::Writer<W>,
    hysteresis: Hysteresis,
    rec: &RecordSpectra,
) -> Result<(), csv::Error> {
    let hyst = hysteresis.name();
    for osc in &rec.oscillators {
        let head = [
            rec.record_id.clone(),
            hyst.clone(),
            fmt_f64(osc.damping),
            fmt_f64(osc.period_s),
        ];
        // fy_norm, r_y, ay_g, uy_m, um_m, ductility: the columns both kinds of row fill.
        let system = |fy_norm: f64, fy_mps2: f64, uy_m: f64, um_m: f64, ductility: f64| {
            [
                num(fy_norm),
                num(1.0 / fy_norm),
                num(fy_mps2 / G_MPS2),
                num(uy_m),
                num(um_m),
                num(ductility),
            ]
        };
        for p in &osc.ductility {
            let mut row = head.to_vec();
            row.push(fmt_f64(p.target_ductility));
            row.extend(system(p.fy_norm, p.fy_mps2, p.uy_m, p.um_m, p.ductility));
            row.extend([p.multiple_solutions.to_string(), String::new()]);
            w.write_record(&row)?;
        }
        for p in &osc.strength {
            let mut row = head.to_vec();
            row.push(String::new());
            row.extend(system(p.fy_norm, p.fy_mps2, p.uy_m, p.um_m, p.ductility));
            row.extend([String::new(), fmt_f64(p.strength_reduction)]);
            w.write_record(&row)?;
        }
    }
    Ok(())
}

/// `inelastic.csv` streamed record by record (`compute`'s inelastic stage, `merge`): a
/// temporary file renamed into place by [`finish`](Self::finish), as the other tidy files
/// of a run are; dropped unfinished, it leaves no file.
pub struct InelasticCsvWriter {
    csv: csv::Writer<AtomicFile>,
}

impl InelasticCsvWriter {
    pub fn create(path: &Path) -> Result<Self, OutputError> {
        Ok(InelasticCsvWriter {
            csv: super::create_csv(path, INELASTIC_COLUMNS)?,
        })
    }

    /// Append a record's rows, computed with `hysteresis`.
    pub fn write_record(
        &mut self,
        hysteresis: Hysteresis,
        spectra: &RecordSpectra,
    ) -> Result<(), OutputError> {
        write_record_rows(&mut self.csv, hysteresis, spectra)
            .map_err(|e| OutputError::csv(self.csv.get_ref().path(), e))
    }

    /// Append rows as another run wrote them (resume, merge), byte for byte.
    pub fn write_raw(&mut self, rows: &[csv::ByteRecord]) -> Result<(), OutputError> {
        super::write_raw(&mut self.csv, rows)
    }

    /// Flush, sync and rename into place.
    pub fn finish(self) -> Result<(), OutputError> {
        super::commit_csv(self.csv)
    }
}
