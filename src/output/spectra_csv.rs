//! `spectra.csv` (tidy: a row per record, damping, period) and `records/<stem>.csv` (the
//! same columns without `record`), and the reader that `plot`, `suite` and `scale` use to
//! work from a file written before.
//!
//! Columns: `record,damping,period_s,sd_<L>,sv_<L>ps,sa_g,psv_<L>ps,psa_g`, <L> the length
//! unit (`--length-unit`). Values are printed to round-trip an f64; a record id is quoted
//! where it must be (a comma, quote, CR or LF in it) and reads back as written.

use std::fmt::Write as _;
use std::io::Read;
use std::path::Path;

use super::csv_read::CsvTableReader;
use super::{OutputError, WholeFile, atomic::AtomicFile, csv_writer};
use crate::spectra::{SpectraRow, SpectraTable, SpectrumPoint};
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

/// The value fields of a record's points, formatted once in a length unit for both
/// `spectra.csv` and the record's own file (f64 formatting is their main cost).
#[derive(Debug, Clone, PartialEq)]
pub struct SpectrumRows {
    unit: LengthUnit,
    /// Every field's text, one after another.
    text: String,
    /// Where each field ends in `text`, 7 per row (u32: a record's rows are far below
    /// 4 GB, and this is held for a whole batch of records).
    ends: Vec<u32>,
}

const FIELDS: usize = 7;

impl SpectrumRows {
    pub fn new(points: &[SpectrumPoint], unit: LengthUnit) -> Self {
        let mut text = String::with_capacity(points.len() * 120);
        let mut ends = Vec::with_capacity(points.len() * FIELDS);
        for p in points {
            for v in [
                p.damping,
                p.period_s,
                unit.from_m(p.sd_m),
                unit.from_m(p.sv_mps),
                p.sa_mps2 / G_MPS2,
                unit.from_m(p.psv_mps),
                p.psa_mps2 / G_MPS2,
            ] {
                write!(text, "{v}").expect("writing to a String cannot fail");
                ends.push(u32::try_from(text.len()).expect("a record's rows under 4 GB"));
            }
        }
        SpectrumRows { unit, text, ends }
    }

    pub fn unit(&self) -> LengthUnit {
        self.unit
    }

    pub fn len(&self) -> usize {
        self.ends.len() / FIELDS
    }

    pub fn is_empty(&self) -> bool {
        self.ends.is_empty()
    }

    /// The fields of row `k`.
    fn row(&self, k: usize) -> impl Iterator<Item = &[u8]> {
        (k * FIELDS..(k + 1) * FIELDS).map(move |i| {
            let start = if i == 0 { 0 } else { self.ends[i - 1] as usize };
            &self.text.as_bytes()[start..self.ends[i] as usize]
        })
    }
}

/// Streams `spectra.csv` record by record (a 20,000-record suite never needs all its
/// spectra in memory); renamed into place on `finish`.
pub struct SpectraCsvWriter {
    csv: csv::Writer<AtomicFile>,
    unit: LengthUnit,
}

impl SpectraCsvWriter {
    pub fn create(path: &Path, unit: LengthUnit) -> Result<Self, OutputError> {
        let header = std::iter::once("record".to_string()).chain(value_columns(unit));
        Ok(SpectraCsvWriter {
            csv: super::create_csv(path, header)?,
            unit,
        })
    }

    fn path(&self) -> &Path {
        self.csv.get_ref().path()
    }

    /// Append a record's rows.
    pub fn write_record(&mut self, id: &str, points: &[SpectrumPoint]) -> Result<(), OutputError> {
        self.write_rows(id, &SpectrumRows::new(points, self.unit))
    }

    /// Append rows already formatted (lets callers format in parallel and write in order).
    ///
    /// Panics if `rows` were formatted in another length unit than this file's.
    pub fn write_rows(&mut self, id: &str, rows: &SpectrumRows) -> Result<(), OutputError> {
        assert_eq!(
            rows.unit, self.unit,
            "rows formatted in another length unit"
        );
        for k in 0..rows.len() {
            let fields = std::iter::once(id.as_bytes()).chain(rows.row(k));
            if let Err(e) = self.csv.write_record(fields) {
                return Err(OutputError::csv(self.path(), e));
            }
        }
        Ok(())
    }

    /// Append rows as another run wrote them (resume, merge): byte for byte, since they
    /// go out through the same csv settings they came in by.
    pub fn write_raw(&mut self, rows: &[csv::ByteRecord]) -> Result<(), OutputError> {
        super::write_raw(&mut self.csv, rows)
    }

    /// Flush, sync and rename into place.
    pub fn finish(self) -> Result<(), OutputError> {
        super::commit_csv(self.csv)
    }
}

/// `records/<stem>.csv`: one record's rows, without the `record` column.
#[derive(Debug, Clone, Copy)]
pub struct RecordCsv<'a>(pub &'a SpectrumRows);

impl WholeFile for RecordCsv<'_> {
    fn render(&self, buf: &mut Vec<u8>) -> Result<(), csv::Error> {
        let mut w = csv_writer(buf);
        w.write_record(value_columns(self.0.unit))?;
        for k in 0..self.0.len() {
            w.write_record(self.0.row(k))?;
        }
        w.flush()?;
        Ok(())
    }
}

/// What a spectra.csv's first line should be, for the message when there is none.
const EXPECTED: &str = "a spectra.csv header";

/// Read a `spectra.csv` written by quakespec (any `--length-unit`); the length unit is
/// taken from the `sd_<L>` column name.
pub fn read(path: &Path) -> Result<SpectraTable, OutputError> {
    read_table(CsvTableReader::open(path, EXPECTED)?)
}

/// [`read`] on bytes from `reader` (in memory, a stream): `name` stands for the file in
/// messages.
pub fn read_from(name: &Path, reader: impl Read) -> Result<SpectraTable, OutputError> {
    read_table(CsvTableReader::from_reader(name, reader, EXPECTED)?)
}

fn read_table(r: CsvTableReader<impl Read>) -> Result<SpectraTable, OutputError> {
    let mut rows = Vec::new();
    let length_unit = for_each_row(r, |record, point| {
        rows.push(SpectraRow {
            record: record.to_string(),
            point,
        })
    })?;
    Ok(SpectraTable { length_unit, rows })
}

/// The reading skeleton of [`read`] and [`read_from`]: header checked, each row parsed
/// back to SI units.
fn for_each_row(
    mut r: CsvTableReader<impl Read>,
    mut each: impl FnMut(&str, SpectrumPoint),
) -> Result<LengthUnit, OutputError> {
    let unit = r.expect_unit_header(
        |c| c.strip_prefix("sd_"),
        |u| {
            std::iter::once("record".to_string())
                .chain(value_columns(u))
                .collect()
        },
        " (is this a quakespec spectra.csv? <L> in sd_<L>, sv_<L>ps, psv_<L>ps is m, cm, mm, in or ft)",
    )?;
    while let Some(row) = r.next_row()? {
        row.expect_columns()?;
        let mut v = [0.0_f64; FIELDS];
        for (k, slot) in v.iter_mut().enumerate() {
            *slot = row.number(k + 1)?;
        }
        each(row.field(0), point_from_fields(v, unit));
    }
    Ok(unit)
}

/// A row's seven value fields (after `record`), in the file's units, back in SI.
fn point_from_fields(v: [f64; FIELDS], unit: LengthUnit) -> SpectrumPoint {
    SpectrumPoint {
        damping: v[0],
        period_s: v[1],
        sd_m: unit.to_m(v[2]),
        sv_mps: unit.to_m(v[3]),
        sa_mps2: v[4] * G_MPS2,
        psv_mps: unit.to_m(v[5]),
        psa_mps2: v[6] * G_MPS2,
    }
}

/// The points of spectra.csv rows taken back raw ([`crate::run::rows`]), for the suite
/// statistics of records a resumed run carries over. `Err` names the bad field.
pub fn points_from_raw(
    rows: &[csv::ByteRecord],
    unit: LengthUnit,
) -> Result<Vec<SpectrumPoint>, String> {
    rows.iter()
        .map(|r| {
            let mut v = [0.0_f64; FIELDS];
            for (k, slot) in v.iter_mut().enumerate() {
                let f = r.get(k + 1).unwrap_or_default();
                *slot = std::str::from_utf8(f)
                    .ok()
                    .and_then(|t| t.parse().ok())
                    .ok_or_else(|| {
                        format!(
                            "field {} '{}' is not a number",
                            k + 2,
                            String::from_utf8_lossy(f)
                        )
                    })?;
            }
            Ok(point_from_fields(v, unit))
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    fn pts() -> Vec<SpectrumPoint> {
        vec![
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
        ]
    }

    #[test]
    fn spectra_round_trip_in_inches_with_any_id() {
        let dir = tempfile::tempdir().unwrap();
        let p = dir.path().join("spectra.csv");
        let pts = pts();
        // Ids as file names can hold: a comma, a quote, a line end, CR, leading and
        // trailing spaces, non-ASCII. Each must read back exactly.
        let ids = [
            "a,b",
            "say \"hi\"",
            "two\nlines",
            "cr\rhere",
            " padded ",
            "東京",
            "c",
        ];
        let mut w = SpectraCsvWriter::create(&p, LengthUnit::In).unwrap();
        for id in ids {
            w.write_record(id, &pts).unwrap();
        }
        w.finish().unwrap();
        let text = std::fs::read_to_string(&p).unwrap();
        assert!(text.starts_with("record,damping,period_s,sd_in,sv_inps,sa_g,psv_inps,psa_g\n"));
        assert!(text.contains("\n\"a,b\",0.05,0.1,"));
        let t = read(&p).unwrap();
        assert_eq!(read_from(&p, text.as_bytes()).unwrap(), t);
        assert_eq!(t.length_unit, LengthUnit::In);
        assert_eq!(t.record_ids(), ids);
        let back = &t.points_by_record()[0].1;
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
    fn record_file_is_spectra_csv_without_the_record_column() {
        let rows = SpectrumRows::new(&pts(), LengthUnit::M);
        let mut buf = Vec::new();
        RecordCsv(&rows).render(&mut buf).unwrap();
        let g = G_MPS2;
        let want = format!(
            "damping,period_s,sd_m,sv_mps,sa_g,psv_mps,psa_g\n\
             0.05,0.1,0.0123456789012345,0.3,{},0.77,{}\n\
             0.05,1,0.2,1.3,{},1.25,{}\n",
            4.4 / g,
            4.1 / g,
            2.4 / g,
            2.3 / g
        );
        assert_eq!(String::from_utf8(buf).unwrap(), want);
    }

    #[test]
    fn bad_spectra_files_name_the_line_and_the_difference() {
        let dir = tempfile::tempdir().unwrap();
        let p = dir.path().join("s.csv");
        let head = "record,damping,period_s,sd_m,sv_mps,sa_g,psv_mps,psa_g\n";
        let cases = [
            (
                format!("{head}x,0.05,0.1,1,2,3,4,oops\n"),
                ":2:",
                "psa_g 'oops' is not a number",
            ),
            (
                format!("{head}\n\nx,0.05,0.1,1\n"),
                ":4:",
                "4 fields, expected 8",
            ),
            ("a,b\n".into(), ":1:", "column 1 is 'a', not 'record'"),
            (
                head.replace("sv_mps", "sv_mps\u{200b}"),
                ":1:",
                "'sv_mps\\u{200b}', not 'sv_mps'",
            ),
            ("".into(), ":1:", "file is empty"),
        ];
        for (text, line, what) in cases {
            std::fs::write(&p, &text).unwrap();
            let e = read(&p).unwrap_err().to_string();
            assert!(
                e.contains("s.csv") && e.contains(line) && e.contains(what),
                "{text:?}: {e}"
            );
            // The same bytes in memory, named as the file: the same message.
            let from_bytes = read_from(&p, text.as_bytes()).unwrap_err().to_string();
            assert_eq!(from_bytes, e);
        }
        // A BOM before the header is accepted.
        std::fs::write(&p, format!("\u{feff}{head}x,0.05,0.1,1,2,3,4,5\n")).unwrap();
        assert_eq!(read(&p).unwrap().rows.len(), 1);
    }
}
