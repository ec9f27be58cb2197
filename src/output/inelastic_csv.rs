//! `inelastic.csv`: the constant-ductility and constant-strength spectra of a run, tidy:
//! one row per (record, damping, period, target μ) and per (record, damping, period, R)
//! (docs/INELASTIC.md). Constant-ductility rows leave `strength_reduction` empty;
//! constant-strength rows leave `target_ductility` and `multiple_solutions` empty. Where a
//! target μ is not reached above the scan's weakest strength the strength columns are
//! empty.
//!
//! fy_norm = fy/f0 (f0 the elastic peak force), r_y = 1/fy_norm, ay_g = fy/(m·g) the yield
//! pseudo-acceleration, uy_<L> = fy/k, um_<L> the peak |u|, ductility = um/uy achieved;
//! `<L>` is the run's `--length-unit` (m, cm, mm, in, ft), as in spectra.csv's `sd_<L>`.

use std::path::Path;

use super::atomic::AtomicFile;
use super::csv_read::{CsvTableReader, Row};
use super::{OutputError, WholeFile, csv_writer, fmt_f64};
use crate::inelastic::Hysteresis;
use crate::inelastic::cpu::RecordSpectra;
use crate::units::{G_MPS2, LengthUnit};

/// The columns of `inelastic.csv` with lengths in `unit`, in order.
pub fn columns(unit: LengthUnit) -> [String; 13] {
    let l = unit.suffix();
    [
        "record".into(),
        "hysteresis".into(),
        "damping".into(),
        "period_s".into(),
        "target_ductility".into(),
        "fy_norm".into(),
        "r_y".into(),
        "ay_g".into(),
        format!("uy_{l}"),
        format!("um_{l}"),
        "ductility".into(),
        "multiple_solutions".into(),
        "strength_reduction".into(),
    ]
}

/// `inelastic.csv` of every record's spectra.
#[derive(Debug, Clone, Copy)]
pub struct InelasticCsv<'a> {
    pub hysteresis: Hysteresis,
    /// The unit of `uy_<L>` and `um_<L>`.
    pub length_unit: LengthUnit,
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
        w.write_record(columns(self.length_unit))?;
        for rec in self.spectra {
            write_record_rows(&mut w, self.hysteresis, self.length_unit, rec)?;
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
    unit: LengthUnit,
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
        // fy_norm, r_y, ay_g, uy_<L>, um_<L>, ductility: the columns both kinds of row fill.
        let system = |fy_norm: f64, fy_mps2: f64, uy_m: f64, um_m: f64, ductility: f64| {
            [
                num(fy_norm),
                num(1.0 / fy_norm),
                num(fy_mps2 / G_MPS2),
                num(unit.from_m(uy_m)),
                num(unit.from_m(um_m)),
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
    unit: LengthUnit,
}

impl InelasticCsvWriter {
    /// With lengths in `unit` (`uy_<L>`, `um_<L>`).
    pub fn create(path: &Path, unit: LengthUnit) -> Result<Self, OutputError> {
        Ok(InelasticCsvWriter {
            csv: super::create_csv(path, columns(unit))?,
            unit,
        })
    }

    /// Append a record's rows, computed with `hysteresis`.
    pub fn write_record(
        &mut self,
        hysteresis: Hysteresis,
        spectra: &RecordSpectra,
    ) -> Result<(), OutputError> {
        write_record_rows(&mut self.csv, hysteresis, self.unit, spectra)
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

/// One row of an `inelastic.csv` read back, lengths in metres; NaN where the file leaves a
/// number empty (μ not reached above the scan floor).
#[derive(Debug, Clone, PartialEq)]
pub struct InelasticRow {
    pub record: String,
    pub damping: f64,
    pub period_s: f64,
    /// The target μ of a constant-ductility row; `None` on a constant-strength row.
    pub target_ductility: Option<f64>,
    pub fy_norm: f64,
    pub ay_g: f64,
    pub uy_m: f64,
    pub um_m: f64,
    pub ductility: f64,
    /// R of a constant-strength row; `None` on a constant-ductility row.
    pub strength_reduction: Option<f64>,
}

/// An `inelastic.csv` as quakespec writes it: one hysteresis law for every row.
#[derive(Debug, Clone, PartialEq)]
pub struct InelasticTable {
    pub hysteresis: Hysteresis,
    /// The unit its `uy_<L>`/`um_<L>` were written in (the rows hold metres).
    pub length_unit: LengthUnit,
    pub rows: Vec<InelasticRow>,
}

/// Whether `path`'s header is an inelastic.csv's (its second column `hysteresis`: a
/// spectra.csv also starts with `record`), for readers that take several kinds of file.
pub fn is_inelastic_csv(path: &Path) -> Result<bool, OutputError> {
    let r = CsvTableReader::open(path, EXPECTED)?;
    Ok(r.header().get(1).map(String::as_str) == Some("hysteresis"))
}

/// What an inelastic.csv's first line should be, for the message when there is none.
const EXPECTED: &str = "an inelastic.csv header";

/// Read an `inelastic.csv` written by `quakespec inelastic` or `compute --ductility` (any
/// `--length-unit`, from the `uy_<L>` column's name).
pub fn read(path: &Path) -> Result<InelasticTable, OutputError> {
    let mut r = CsvTableReader::open(path, EXPECTED)?;
    let unit = r.expect_unit_header(
        |c| c.strip_prefix("uy_"),
        |u| columns(u).to_vec(),
        " (is this a quakespec inelastic.csv? <L> in uy_<L>, um_<L> is m, cm, mm, in or ft)",
    )?;
    let mut hysteresis: Option<Hysteresis> = None;
    let mut rows = Vec::new();
    while let Some(row) = r.next_row()? {
        row.expect_columns()?;
        let law: Hysteresis = row
            .field(1)
            .trim()
            .parse()
            .map_err(|e| row.error(format!("hysteresis: {e}")))?;
        match hysteresis {
            None => hysteresis = Some(law),
            Some(h) if h != law => {
                return Err(row.error(format!(
                    "hysteresis {law}, where the rows above are {h}: a run has one law; give one run's inelastic.csv"
                )));
            }
            Some(_) => {}
        }
        let target_ductility = optional(&row, 4)?;
        let strength_reduction = optional(&row, 12)?;
        if target_ductility.is_some() == strength_reduction.is_some() {
            return Err(row.error(
                "a row has either target_ductility (constant ductility) or strength_reduction (constant strength), not both or neither".into(),
            ));
        }
        let nan = |k: usize| optional(&row, k).map(|v| v.unwrap_or(f64::NAN));
        rows.push(InelasticRow {
            record: row.field(0).to_string(),
            damping: row.number(2)?,
            period_s: row.number(3)?,
            target_ductility,
            fy_norm: nan(5)?,
            ay_g: nan(7)?,
            uy_m: unit.to_m(nan(8)?),
            um_m: unit.to_m(nan(9)?),
            ductility: nan(10)?,
            strength_reduction,
        });
    }
    Ok(InelasticTable {
        hysteresis: hysteresis.unwrap_or(Hysteresis::Epp),
        length_unit: unit,
        rows,
    })
}

/// Field `k` as a number, `None` where it is empty.
fn optional(row: &Row<'_>, k: usize) -> Result<Option<f64>, OutputError> {
    if row.field(k).trim().is_empty() {
        Ok(None)
    } else {
        row.number(k).map(Some)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn file(text: &str) -> (tempfile::TempDir, std::path::PathBuf) {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("inelastic.csv");
        std::fs::write(&path, text).unwrap();
        (dir, path)
    }

    const HEAD_CM: &str = "record,hysteresis,damping,period_s,target_ductility,fy_norm,r_y,ay_g,uy_cm,um_cm,ductility,multiple_solutions,strength_reduction\n";

    /// Both kinds of row, lengths back in metres, an unreached target as NaN; the file is
    /// told from a spectra.csv by its header.
    #[test]
    fn reads_both_kinds_of_row_in_its_unit() {
        let (_d, path) = file(&format!(
            "{HEAD_CM}a,bilinear:0.05,0.05,0.5,2,0.5,2,0.25,1.5,3,2,false,\n\
             a,bilinear:0.05,0.05,0.5,8,,,,,,,false,\n\
             a,bilinear:0.05,0.05,0.5,,0.25,4,0.125,0.75,6,8,,4\n"
        ));
        assert!(is_inelastic_csv(&path).unwrap());
        let t = read(&path).unwrap();
        assert_eq!(t.hysteresis, Hysteresis::Bilinear { alpha: 0.05 });
        assert_eq!(t.length_unit, LengthUnit::Cm);
        assert_eq!(t.rows.len(), 3);
        let r = &t.rows[0];
        assert_eq!(
            (r.target_ductility, r.strength_reduction),
            (Some(2.0), None)
        );
        assert_eq!((r.fy_norm, r.ay_g, r.ductility), (0.5, 0.25, 2.0));
        assert!((r.uy_m - 0.015).abs() < 1e-17 && (r.um_m - 0.03).abs() < 1e-17);
        assert!(t.rows[1].fy_norm.is_nan() && t.rows[1].ay_g.is_nan());
        let r = &t.rows[2];
        assert_eq!(
            (r.target_ductility, r.strength_reduction),
            (None, Some(4.0))
        );
        let (_d2, spectra) = file("record,damping,period_s,sd_m,sv_mps,sa_g,psv_mps,psa_g\n");
        assert!(!is_inelastic_csv(&spectra).unwrap());
    }

    /// Two laws in one file, and a row that is both or neither kind, are refused naming
    /// the line.
    #[test]
    fn refuses_mixed_laws_and_rows_of_no_kind() {
        for (rows, needle) in [
            (
                "a,epp,0.05,0.5,2,0.5,2,0.25,1.5,3,2,false,\nb,bilinear:0.1,0.05,0.5,2,0.5,2,0.25,1.5,3,2,false,\n",
                ":3: hysteresis bilinear:0.1, where the rows above are epp",
            ),
            (
                "a,epp,0.05,0.5,2,0.5,2,0.25,1.5,3,2,false,4\n",
                ":2: a row has either",
            ),
            (
                "a,epp,0.05,0.5,,0.5,2,0.25,1.5,3,2,,\n",
                ":2: a row has either",
            ),
        ] {
            let (_d, path) = file(&format!("{HEAD_CM}{rows}"));
            let e = read(&path).unwrap_err().to_string();
            assert!(e.contains(needle), "{e}");
        }
    }
}
