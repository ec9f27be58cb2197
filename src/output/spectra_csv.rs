//! `spectra.csv` (tidy: a row per record, damping, period) and `<record>.csv` (the same
//! columns without `record`), and the reader that `plot`, `suite` and `scale` use to work
//! from a file written before.
//!
//! Columns: `record,damping,period_s,sd_<L>,sv_<L>ps,sa_g,psv_<L>ps,psa_g`, <L> the length
//! unit (`--length-unit`). Values are printed to round-trip an f64.

use std::io::Write;
use std::path::{Path, PathBuf};

use super::{OutputError, atomic::AtomicFile, fmt_f64};
use crate::spectra::SpectrumPoint;
use crate::units::{G_MPS2, LengthUnit};

/// Column names after `record` (or alone, for a per-record file).
pub fn value_columns(unit: LengthUnit) -> [String; 7] {
    let l = unit.suffix();
    [
        "damping".into(),
        "period_s".into(),
        format!("sd_{l}"),
        format!("sv_{l}ps"),
        "sa_g".into(),
        format!("psv_{l}ps"),
        "psa_g".into(),
    ]
}

fn value_fields(p: &SpectrumPoint, unit: LengthUnit) -> [String; 7] {
    [
        fmt_f64(p.damping),
        fmt_f64(p.period_s),
        fmt_f64(unit.from_m(p.sd_m)),
        fmt_f64(unit.from_m(p.sv_mps)),
        fmt_f64(p.sa_mps2 / G_MPS2),
        fmt_f64(unit.from_m(p.psv_mps)),
        fmt_f64(p.psa_mps2 / G_MPS2),
    ]
}

/// Streams `spectra.csv` record by record (a 20,000-record suite never needs all its
/// spectra in memory); renamed into place on `finish`.
pub struct SpectraWriter {
    file: AtomicFile,
    unit: LengthUnit,
}

impl SpectraWriter {
    pub fn create(path: &Path, unit: LengthUnit) -> Result<Self, OutputError> {
        let mut file = AtomicFile::create(path)?;
        let header = format!("record,{}\n", value_columns(unit).join(","));
        file.writer()
            .write_all(header.as_bytes())
            .map_err(|e| OutputError::io(path, e))?;
        Ok(SpectraWriter { file, unit })
    }

    pub fn write_record(
        &mut self,
        record: &str,
        points: &[SpectrumPoint],
    ) -> Result<(), OutputError> {
        self.write_value_rows(record, &value_rows(points, self.unit))
    }

    /// Append rows already formatted by [`value_rows`] (in this writer's unit), prefixed with
    /// the record column. Lets callers format in parallel and write in order.
    pub fn write_value_rows(&mut self, record: &str, rows: &str) -> Result<(), OutputError> {
        let id = csv_field(record);
        let mut s = String::with_capacity(rows.len() + rows.lines().count() * (id.len() + 1));
        for line in rows.lines() {
            s.push_str(&id);
            s.push(',');
            s.push_str(line);
            s.push('\n');
        }
        self.file
            .writer()
            .write_all(s.as_bytes())
            .map_err(|e| OutputError::io(PathBuf::from("spectra.csv"), e))
    }

    pub fn finish(self) -> Result<(), OutputError> {
        self.file.commit()
    }
}

/// The value columns of each point as CSV lines (each ends in a newline), formatted once
/// for both `spectra.csv` and `<record>.csv` (f64 formatting is their main cost).
pub fn value_rows(points: &[SpectrumPoint], unit: LengthUnit) -> String {
    let mut s = String::with_capacity(points.len() * 120);
    for p in points {
        s.push_str(&value_fields(p, unit).join(","));
        s.push('\n');
    }
    s
}

/// Write `<record>.csv` from rows formatted by [`value_rows`] in `unit`.
pub fn write_record_file_rows(
    path: &Path,
    rows: &str,
    unit: LengthUnit,
) -> Result<(), OutputError> {
    let mut s = value_columns(unit).join(",");
    s.push('\n');
    s.push_str(rows);
    super::atomic::write(path, s.as_bytes())
}

/// Quote a CSV field when it needs it (ids are file names and may hold commas).
pub fn csv_field(s: &str) -> String {
    if s.contains([',', '"', '\n']) {
        format!("\"{}\"", s.replace('"', "\"\""))
    } else {
        s.to_string()
    }
}

/// Split one CSV line, honouring double quotes.
pub fn split_csv_line(line: &str) -> Vec<String> {
    let mut out = Vec::new();
    let mut cur = String::new();
    let mut quoted = false;
    let mut chars = line.chars().peekable();
    while let Some(c) = chars.next() {
        match (c, quoted) {
            ('"', true) if chars.peek() == Some(&'"') => {
                cur.push('"');
                chars.next();
            }
            ('"', _) => quoted = !quoted,
            (',', false) => out.push(std::mem::take(&mut cur)),
            _ => cur.push(c),
        }
    }
    out.push(cur);
    out
}

/// One row of a spectra file, back in SI units.
#[derive(Debug, Clone, PartialEq)]
pub struct SpectraRow {
    pub record: String,
    pub point: SpectrumPoint,
}

/// A spectra file read back.
#[derive(Debug, Clone, PartialEq)]
pub struct SpectraTable {
    /// The length unit its columns were written in.
    pub length_unit: LengthUnit,
    pub rows: Vec<SpectraRow>,
}

impl SpectraTable {
    /// Record ids in order of first appearance (one pass: suites run to 20,000 records).
    pub fn record_ids(&self) -> Vec<String> {
        let mut seen = std::collections::HashSet::new();
        self.rows
            .iter()
            .filter(|r| seen.insert(r.record.as_str()))
            .map(|r| r.record.clone())
            .collect()
    }

    /// Damping ratios in order of first appearance.
    pub fn dampings(&self) -> Vec<f64> {
        let mut v: Vec<f64> = Vec::new();
        for r in &self.rows {
            if !v.contains(&r.point.damping) {
                v.push(r.point.damping);
            }
        }
        v
    }

    /// The points of one record (in file order).
    pub fn record(&self, id: &str) -> Vec<SpectrumPoint> {
        self.rows
            .iter()
            .filter(|r| r.record == id)
            .map(|r| r.point)
            .collect()
    }
}

/// Read a `spectra.csv` written by quakespec (any `--length-unit`); the length unit is
/// taken from the `sd_<L>` column name.
pub fn read(path: &Path) -> Result<SpectraTable, OutputError> {
    let text = std::fs::read_to_string(path).map_err(|e| OutputError::io(path, e))?;
    let perr = |line: usize, message: String| OutputError::Parse {
        path: path.to_path_buf(),
        line,
        message,
    };
    let mut lines = text
        .lines()
        .enumerate()
        .filter(|(_, l)| !l.trim().is_empty());
    let (_, header) = lines
        .next()
        .ok_or_else(|| perr(1, "file is empty: expected a spectra.csv header".into()))?;
    let cols = split_csv_line(header.trim_end_matches('\r'));
    let unit = cols
        .iter()
        .find_map(|c| c.strip_prefix("sd_"))
        .ok_or_else(|| {
            perr(
                1,
                "no sd_<unit> column: is this a quakespec spectra.csv?".into(),
            )
        })?
        .parse::<LengthUnit>()
        .map_err(|e| perr(1, e))?;
    let want: Vec<String> = std::iter::once("record".to_string())
        .chain(value_columns(unit))
        .collect();
    if cols != want {
        return Err(perr(
            1,
            format!(
                "columns are '{}', expected '{}'",
                cols.join(","),
                want.join(",")
            ),
        ));
    }
    let mut rows = Vec::new();
    for (i, line) in lines {
        let f = split_csv_line(line.trim_end_matches('\r'));
        if f.len() != want.len() {
            return Err(perr(
                i + 1,
                format!("{} fields, expected {}", f.len(), want.len()),
            ));
        }
        let mut v = [0.0_f64; 7];
        for (k, slot) in v.iter_mut().enumerate() {
            *slot = f[k + 1].trim().parse().map_err(|_| {
                perr(
                    i + 1,
                    format!("{} '{}' is not a number", want[k + 1], f[k + 1]),
                )
            })?;
        }
        rows.push(SpectraRow {
            record: f[0].clone(),
            point: SpectrumPoint {
                damping: v[0],
                period_s: v[1],
                sd_m: unit.to_m(v[2]),
                sv_mps: unit.to_m(v[3]),
                sa_mps2: v[4] * G_MPS2,
                psv_mps: unit.to_m(v[5]),
                psa_mps2: v[6] * G_MPS2,
            },
        });
    }
    Ok(SpectraTable {
        length_unit: unit,
        rows,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn spectra_round_trip_in_inches() {
        let dir = tempfile::tempdir().unwrap();
        let p = dir.path().join("spectra.csv");
        let pts = vec![
            SpectrumPoint {
                period_s: 0.1,
                damping: 0.05,
                sd_m: 0.0123456789012345,
                sv_mps: 0.3,
                sa_mps2: 4.4,
                psv_mps: 0.77,
                psa_mps2: 4.1,
            },
            SpectrumPoint {
                period_s: 1.0,
                damping: 0.05,
                sd_m: 0.2,
                sv_mps: 1.3,
                sa_mps2: 2.4,
                psv_mps: 1.25,
                psa_mps2: 2.3,
            },
        ];
        let mut w = SpectraWriter::create(&p, LengthUnit::In).unwrap();
        w.write_record("a,b", &pts).unwrap();
        w.write_record("c", &pts[..1]).unwrap();
        w.finish().unwrap();
        let text = std::fs::read_to_string(&p).unwrap();
        assert!(text.starts_with("record,damping,period_s,sd_in,sv_inps,sa_g,psv_inps,psa_g\n"));
        let t = read(&p).unwrap();
        assert_eq!(t.length_unit, LengthUnit::In);
        assert_eq!(t.record_ids(), vec!["a,b".to_string(), "c".to_string()]);
        let back = t.record("a,b");
        for (a, b) in back.iter().zip(&pts) {
            // in → m and g → m/s² multiply by exact-ish constants: one rounding each way.
            for (x, y) in [
                (a.sd_m, b.sd_m),
                (a.sv_mps, b.sv_mps),
                (a.sa_mps2, b.sa_mps2),
                (a.psa_mps2, b.psa_mps2),
            ] {
                assert!((x - y).abs() <= 4.0 * f64::EPSILON * y.abs(), "{x} vs {y}");
            }
            assert_eq!(a.period_s, b.period_s);
        }
    }

    #[test]
    fn bad_spectra_file_names_the_line() {
        let dir = tempfile::tempdir().unwrap();
        let p = dir.path().join("s.csv");
        std::fs::write(
            &p,
            "record,damping,period_s,sd_m,sv_mps,sa_g,psv_mps,psa_g\nx,0.05,0.1,1,2,3,4,oops\n",
        )
        .unwrap();
        let e = read(&p).unwrap_err().to_string();
        assert!(e.contains(":2:") && e.contains("psa_g"), "{e}");
        std::fs::write(&p, "a,b\n").unwrap();
        assert!(read(&p).is_err());
    }
}
