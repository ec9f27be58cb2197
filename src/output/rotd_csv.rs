//! `rotd.csv`: the orientation-independent spectra of horizontal pairs, tidy, a row per
//! (pair, damping, period), and its reader for `suite`, `scale` and `plot`.
//!
//! Columns: `pair,h1,h2,damping,period_s,rotd00_psa_g,rotd50_psa_g,rotd100_psa_g,
//! rotd100_angle_deg,gmroti50_psa_g,gm_psa_g,rotd50_sd_<L>,rotd100_sd_<L>`, <L> the length
//! unit (`--length-unit`, as spectra.csv's `sd_<L>`). h1 and h2 are the record ids of the
//! pair's components (h1 the one angles are measured from). Values are printed to
//! round-trip an f64; ids are quoted where they must be and read back as written.
//!
//! Rows arrive a pair at a time ([`RotdCsvWriter`], streamed like spectra.csv: a run may
//! hold 10,000 pairs) as the measures' [`RotdRow`]s in SI units with the pair's ids; the
//! reader gives them back as a [`RotdTable`].

use std::collections::HashMap;
use std::fmt::Write as _;
use std::io::Read;
use std::marker::PhantomData;
use std::path::Path;

use super::OutputError;
use super::atomic::AtomicFile;
use super::csv_read::{CsvTableReader, Row};
use crate::response::coefficients::omega;
pub use crate::spectra::rotd::RotdRow;
use crate::spectra::{SpectraRow, SpectraTable, SpectrumPoint};
use crate::stats::PairMeasure;
use crate::units::{G_MPS2, LengthUnit};

/// A pair's id and its components' record ids (h1: the one angles are measured from).
#[derive(Debug, Clone, PartialEq, Eq, Hash)]
pub struct PairIds {
    pub pair: String,
    pub h1: String,
    pub h2: String,
}

/// The column names, `unit` naming the SD columns.
pub fn columns(unit: LengthUnit) -> [String; 13] {
    let l = unit.suffix();
    [
        "pair".into(),
        "h1".into(),
        "h2".into(),
        "damping".into(),
        "period_s".into(),
        "rotd00_psa_g".into(),
        "rotd50_psa_g".into(),
        "rotd100_psa_g".into(),
        "rotd100_angle_deg".into(),
        "gmroti50_psa_g".into(),
        "gm_psa_g".into(),
        format!("rotd50_sd_{l}"),
        format!("rotd100_sd_{l}"),
    ]
}

/// Fields after the three ids.
const VALUES: usize = 10;

/// The value fields of `r` in the file's units, in column order.
fn values_in(r: &RotdRow, unit: LengthUnit) -> [f64; VALUES] {
    [
        r.damping,
        r.period_s,
        r.rotd00_psa_mps2 / G_MPS2,
        r.rotd50_psa_mps2 / G_MPS2,
        r.rotd100_psa_mps2 / G_MPS2,
        r.rotd100_angle_deg,
        r.gmroti50_psa_mps2 / G_MPS2,
        r.gm_psa_mps2 / G_MPS2,
        unit.from_m(r.rotd50_sd_m),
        unit.from_m(r.rotd100_sd_m),
    ]
}

/// A row back in SI from its value fields in the file's units.
fn row_from(v: [f64; VALUES], unit: LengthUnit) -> RotdRow {
    RotdRow {
        damping: v[0],
        period_s: v[1],
        rotd00_psa_mps2: v[2] * G_MPS2,
        rotd50_psa_mps2: v[3] * G_MPS2,
        rotd100_psa_mps2: v[4] * G_MPS2,
        rotd100_angle_deg: v[5],
        gmroti50_psa_mps2: v[6] * G_MPS2,
        gm_psa_mps2: v[7] * G_MPS2,
        rotd50_sd_m: unit.to_m(v[8]),
        rotd100_sd_m: unit.to_m(v[9]),
    }
}

/// Append one row: `ids` as written, then `values` printed to round-trip (formatted into
/// `text`, reused from row to row).
fn write_fields(
    csv: &mut csv::Writer<AtomicFile>,
    text: &mut String,
    ids: &[&str],
    values: &[f64],
) -> Result<(), OutputError> {
    text.clear();
    let mut ends = Vec::with_capacity(values.len());
    for v in values {
        write!(text, "{v}").expect("writing to a String cannot fail");
        ends.push(text.len());
    }
    let fields = (0..values.len()).map(|k| {
        let start = if k == 0 { 0 } else { ends[k - 1] };
        &text.as_bytes()[start..ends[k]]
    });
    let ids = ids.iter().map(|s| s.as_bytes());
    if let Err(e) = csv.write_record(ids.chain(fields)) {
        return Err(OutputError::csv(csv.get_ref().path(), e));
    }
    Ok(())
}

/// What a file written a pair at a time holds in each row after the pair's three ids:
/// rotd.csv's [`Rotd`] and pairs.csv's `Pairs` (its module).
pub trait PairCsvKind {
    /// A row as the measures give it, in SI.
    type Row;
    /// The value fields of a row in the file's units, in column order.
    type Values: AsRef<[f64]>;
    /// The header, `unit` naming the length columns.
    fn header(unit: LengthUnit) -> Vec<String>;
    fn values(row: &Self::Row, unit: LengthUnit) -> Self::Values;
}

/// Streams a [`PairCsvKind`] pair by pair; renamed into place on `finish` (until then the rows
/// are in a temporary file beside it: a failed run leaves no half-written file).
pub struct PairCsvWriter<K: PairCsvKind> {
    csv: csv::Writer<AtomicFile>,
    unit: LengthUnit,
    text: String,
    kind: PhantomData<K>,
}

impl<K: PairCsvKind> PairCsvWriter<K> {
    pub fn create(path: &Path, unit: LengthUnit) -> Result<Self, OutputError> {
        Ok(PairCsvWriter {
            csv: super::create_csv(path, K::header(unit))?,
            unit,
            text: String::new(),
            kind: PhantomData,
        })
    }

    pub fn unit(&self) -> LengthUnit {
        self.unit
    }

    /// Append pair `pair`'s rows (in the order given: the measures' order), h1 and h2 its
    /// components' record ids.
    pub fn write_pair(
        &mut self,
        pair: &str,
        h1: &str,
        h2: &str,
        rows: &[K::Row],
    ) -> Result<(), OutputError> {
        for r in rows {
            let values = K::values(r, self.unit);
            write_fields(
                &mut self.csv,
                &mut self.text,
                &[pair, h1, h2],
                values.as_ref(),
            )?;
        }
        Ok(())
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

/// rotd.csv as a [`PairCsvKind`]: a row per (damping, period).
pub struct Rotd;

impl PairCsvKind for Rotd {
    type Row = RotdRow;
    type Values = [f64; VALUES];

    fn header(unit: LengthUnit) -> Vec<String> {
        columns(unit).into()
    }

    fn values(row: &RotdRow, unit: LengthUnit) -> [f64; VALUES] {
        values_in(row, unit)
    }
}

/// Streams `rotd.csv` pair by pair (a run may hold 10,000 pairs).
pub type RotdCsvWriter = PairCsvWriter<Rotd>;

/// One row of a [`RotdTable`]: the pair (an index into [`RotdTable::pairs`]) and its
/// values at one damping and period.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PairRotdRow {
    pub pair: usize,
    pub row: RotdRow,
}

/// The rows of a rotd.csv, e.g. read back: each pair's ids once, and the rows in file
/// order.
#[derive(Debug, Clone, PartialEq)]
pub struct RotdTable {
    /// The length unit of its SD columns.
    pub length_unit: LengthUnit,
    /// Pairs in order of first appearance.
    pub pairs: Vec<PairIds>,
    pub rows: Vec<PairRotdRow>,
}

impl RotdTable {
    /// Pair ids in order of first appearance.
    pub fn pair_ids(&self) -> Vec<&str> {
        self.pairs.iter().map(|p| p.pair.as_str()).collect()
    }

    /// The pair named `pair`.
    pub fn pair(&self, pair: &str) -> Option<&PairIds> {
        self.pairs.iter().find(|p| p.pair == pair)
    }

    /// Each pair's component record ids (h1, h2), by pair id.
    pub fn components(&self) -> HashMap<&str, (&str, &str)> {
        self.pairs
            .iter()
            .map(|p| (p.pair.as_str(), (p.h1.as_str(), p.h2.as_str())))
            .collect()
    }

    /// Each pair with its rows (in file order), pairs in order of first appearance: what
    /// [`crate::plot::pairs::pair_plots`] takes.
    pub fn rows_by_pair(&self) -> Vec<(&PairIds, Vec<RotdRow>)> {
        let mut out: Vec<(&PairIds, Vec<RotdRow>)> =
            self.pairs.iter().map(|p| (p, Vec::new())).collect();
        for r in &self.rows {
            out[r.pair].1.push(r.row);
        }
        out
    }

    /// The spectra of one measure as a spectra table, a "record" per pair (named by the
    /// pair id), so suite statistics, scaling and overlay plots work on pairs as on
    /// records. Each point has the measure's PSA and SD ([`PairMeasure::sd_m`]), PSV =
    /// ω·SD; SA (the total acceleration, which the measures do not define) is set to PSA
    /// and is never written for pairs.
    pub fn spectra_of(&self, measure: PairMeasure) -> SpectraTable {
        let rows = self
            .rows
            .iter()
            .map(|r| {
                let (sd_m, psa_mps2) = (measure.sd_m(&r.row), measure.psa_mps2(&r.row));
                let period_s = r.row.period_s;
                let psv_mps = if period_s > 0.0 {
                    omega(period_s) * sd_m
                } else {
                    0.0
                };
                SpectraRow {
                    record: self.pairs[r.pair].pair.clone(),
                    point: SpectrumPoint {
                        period_s,
                        damping: r.row.damping,
                        sd_m,
                        sv_mps: psv_mps,
                        sa_mps2: psa_mps2,
                        psv_mps,
                        psa_mps2,
                    },
                }
            })
            .collect();
        SpectraTable {
            length_unit: self.length_unit,
            rows,
        }
    }
}

/// What a rotd.csv's first line should be, for the message when there is none.
const EXPECTED: &str = "a rotd.csv header";

/// Read a `rotd.csv` written by quakespec (any `--length-unit`, taken from the
/// `rotd50_sd_<L>` column name).
pub fn read(path: &Path) -> Result<RotdTable, OutputError> {
    read_table(CsvTableReader::open(path, EXPECTED)?)
}

/// [`read`] on bytes from `reader`: `name` stands for the file in messages.
pub fn read_from(name: &Path, reader: impl Read) -> Result<RotdTable, OutputError> {
    read_table(CsvTableReader::from_reader(name, reader, EXPECTED)?)
}

fn read_table(mut r: CsvTableReader<impl Read>) -> Result<RotdTable, OutputError> {
    let unit = r.expect_unit_header(
        |c| c.strip_prefix("rotd50_sd_"),
        |u| columns(u).to_vec(),
        " (is this a quakespec rotd.csv? <L> in rotd50_sd_<L>, rotd100_sd_<L> is m, cm, mm, in or ft; pairs.csv, a row per pair and damping, is another file)",
    )?;
    let mut rows = Vec::new();
    let mut pairs = PairIndex::default();
    while let Some(row) = r.next_row()? {
        row.expect_columns()?;
        let mut v = [0.0_f64; VALUES];
        for (k, slot) in v.iter_mut().enumerate() {
            *slot = row.number(k + 3)?;
        }
        rows.push(PairRotdRow {
            pair: pairs.index(&row)?,
            row: row_from(v, unit),
        });
    }
    Ok(RotdTable {
        length_unit: unit,
        pairs: pairs.pairs,
        rows,
    })
}

/// The pairs of a file being read, in order of first appearance, found by id.
#[derive(Default)]
pub(crate) struct PairIndex {
    pub(crate) pairs: Vec<PairIds>,
    at: HashMap<String, usize>,
}

impl PairIndex {
    /// The index of the pair of `row` (fields 0, 1, 2: pair, h1, h2). Refuses a pair id
    /// given other components on an earlier line: a pair id names one pair of records
    /// throughout a file.
    pub(crate) fn index(&mut self, row: &Row<'_>) -> Result<usize, OutputError> {
        let (pair, h1, h2) = (row.field(0), row.field(1), row.field(2));
        if let Some(&k) = self.at.get(pair) {
            let p = &self.pairs[k];
            if p.h1 != h1 || p.h2 != h2 {
                return Err(row.error(format!(
                    "pair '{pair}' has components h1 '{h1}', h2 '{h2}' here but '{}', '{}' on an earlier line: a pair id names one pair of records",
                    p.h1, p.h2
                )));
            }
            return Ok(k);
        }
        self.pairs.push(PairIds {
            pair: pair.to_string(),
            h1: h1.to_string(),
            h2: h2.to_string(),
        });
        self.at.insert(pair.to_string(), self.pairs.len() - 1);
        Ok(self.pairs.len() - 1)
    }
}

/// What a spectra file given to `suite`, `scale` or `plot` turned out to be.
#[derive(Debug, Clone, PartialEq)]
pub enum SpectraInput {
    /// A spectra.csv: a spectrum per record.
    Components(SpectraTable),
    /// A rotd.csv: the measures of horizontal pairs.
    Pairs(RotdTable),
}

/// Bytes read ahead to tell the files apart: far more than a header line.
const SNIFF_BYTES: u64 = 4096;

/// Read a spectra.csv or a rotd.csv, told apart by the first column of the header
/// (`record` or `pair`); the file is opened once and read once (the bytes looked at are
/// handed on to the reader).
pub fn read_spectra_or_rotd(path: &Path) -> Result<SpectraInput, OutputError> {
    let mut file = std::fs::File::open(path).map_err(|e| OutputError::io(path, e))?;
    let mut head = Vec::new();
    (&mut file)
        .take(SNIFF_BYTES)
        .read_to_end(&mut head)
        .map_err(|e| OutputError::io(path, e))?;
    let reader = head.as_slice().chain(file);
    if first_column(&head) == Some("pair") {
        Ok(SpectraInput::Pairs(read_from(path, reader)?))
    } else {
        Ok(SpectraInput::Components(super::spectra_csv::read_from(
            path, reader,
        )?))
    }
}

/// The header's first column name, trimmed: after a BOM and blank lines, up to the first
/// comma or line end. `None` if `head` holds no such text.
pub(crate) fn first_column(head: &[u8]) -> Option<&str> {
    let head = head.strip_prefix("\u{feff}".as_bytes()).unwrap_or(head);
    let start = head.iter().position(|b| !matches!(b, b'\r' | b'\n'))?;
    let rest = &head[start..];
    let end = memchr::memchr3(b',', b'\r', b'\n', rest).unwrap_or(rest.len());
    std::str::from_utf8(&rest[..end]).ok().map(str::trim)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn row(period_s: f64, k: f64) -> RotdRow {
        let w = if period_s > 0.0 { omega(period_s) } else { 0.0 };
        let (r50, r100) = (0.3 * k * G_MPS2, 0.4 * k * G_MPS2);
        let sd = |psa: f64| if w > 0.0 { psa / (w * w) } else { 0.0 };
        RotdRow {
            damping: 0.05,
            period_s,
            rotd00_psa_mps2: 0.1 * k * G_MPS2,
            rotd50_psa_mps2: r50,
            rotd100_psa_mps2: r100,
            rotd100_angle_deg: 37.0,
            gmroti50_psa_mps2: 0.29 * k * G_MPS2,
            gm_psa_mps2: 0.28 * k * G_MPS2,
            rotd50_sd_m: sd(r50),
            rotd100_sd_m: sd(r100),
        }
    }

    fn near(a: f64, b: f64) -> bool {
        // g → m/s² and in → m multiply by exact-ish constants: one rounding each way.
        (a - b).abs() <= 4.0 * f64::EPSILON * b.abs()
    }

    #[test]
    fn rotd_round_trip_in_inches_with_any_id() {
        let dir = tempfile::tempdir().unwrap();
        let p = dir.path().join("rotd.csv");
        let pairs = [
            ("RSN6_I-ELC", "RSN6_I-ELC180", "RSN6_I-ELC270"),
            ("a,b", "q\"1", "two\nlines"),
        ];
        let mut w = RotdCsvWriter::create(&p, LengthUnit::In).unwrap();
        let mut all = Vec::new();
        for (i, &(pair, h1, h2)) in pairs.iter().enumerate() {
            let rows: Vec<RotdRow> = [0.0, 0.1, 1.0]
                .iter()
                .map(|&t| row(t, 1.0 + i as f64))
                .collect();
            w.write_pair(pair, h1, h2, &rows).unwrap();
            all.extend(rows.into_iter().map(|r| (i, r)));
        }
        w.finish().unwrap();
        let text = std::fs::read_to_string(&p).unwrap();
        assert!(
            text.starts_with(
                "pair,h1,h2,damping,period_s,rotd00_psa_g,rotd50_psa_g,rotd100_psa_g,rotd100_angle_deg,gmroti50_psa_g,gm_psa_g,rotd50_sd_in,rotd100_sd_in\n\
             RSN6_I-ELC,RSN6_I-ELC180,RSN6_I-ELC270,0.05,0,0.1,0.3,0.4,37,0.29,0.28,0,0\n"
            ),
            "{text}"
        );
        let t = read(&p).unwrap();
        assert_eq!(read_from(&p, text.as_bytes()).unwrap(), t);
        assert_eq!(t.length_unit, LengthUnit::In);
        assert_eq!(t.pair_ids(), ["RSN6_I-ELC", "a,b"]);
        assert_eq!(t.components()["a,b"], ("q\"1", "two\nlines"));
        assert_eq!(t.rows.len(), all.len());
        for (a, (i, b)) in t.rows.iter().zip(&all) {
            assert_eq!(a.pair, *i);
            let a = a.row;
            assert_eq!((a.damping, a.period_s), (b.damping, b.period_s));
            assert_eq!(a.rotd100_angle_deg, b.rotd100_angle_deg);
            for (x, y) in [
                (a.rotd00_psa_mps2, b.rotd00_psa_mps2),
                (a.rotd50_psa_mps2, b.rotd50_psa_mps2),
                (a.rotd100_psa_mps2, b.rotd100_psa_mps2),
                (a.gmroti50_psa_mps2, b.gmroti50_psa_mps2),
                (a.gm_psa_mps2, b.gm_psa_mps2),
                (a.rotd50_sd_m, b.rotd50_sd_m),
                (a.rotd100_sd_m, b.rotd100_sd_m),
            ] {
                assert!(near(x, y), "pair {i}, T = {} s: {x} vs {y}", a.period_s);
            }
        }
        let by = t.rows_by_pair();
        assert_eq!(by[1].0.h2, "two\nlines");
        assert_eq!(by[1].1.len(), 3);
        // Sniffed by its header, through the same reader.
        match read_spectra_or_rotd(&p).unwrap() {
            SpectraInput::Pairs(s) => assert_eq!(s, t),
            other => panic!("{other:?}"),
        }
    }

    #[test]
    fn spectra_of_a_measure_is_a_table_of_pseudo_spectra() {
        let t = RotdTable {
            length_unit: LengthUnit::M,
            pairs: vec![PairIds {
                pair: "p".into(),
                h1: "a".into(),
                h2: "b".into(),
            }],
            rows: vec![
                PairRotdRow {
                    pair: 0,
                    row: row(0.0, 1.0),
                },
                PairRotdRow {
                    pair: 0,
                    row: row(0.5, 2.0),
                },
            ],
        };
        let s = t.spectra_of(PairMeasure::Gm);
        assert_eq!(s.record_ids(), ["p"]);
        let p = s.rows[1].point;
        // GM at 0.5 s is 0.28·2 g; SD = PSA/ω², ω = 4π; PSV = ω·SD.
        let w = 4.0 * std::f64::consts::PI;
        assert_eq!(p.psa_mps2, 0.56 * G_MPS2);
        assert!(near(p.sd_m, 0.56 * G_MPS2 / (w * w)));
        assert!(near(p.psv_mps, 0.56 * G_MPS2 / w));
        // At T = 0: PSA is the peak ground acceleration, SD and PSV 0.
        let p0 = s.rows[0].point;
        assert_eq!(
            (p0.sd_m, p0.psv_mps, p0.psa_mps2),
            (0.0, 0.0, 0.28 * G_MPS2)
        );
        // RotD100 takes the file's SD column.
        let s = t.spectra_of(PairMeasure::RotD100);
        assert_eq!(s.rows[1].point.sd_m, t.rows[1].row.rotd100_sd_m);
        // The suite statistics accept them as quakespec spectra (PSV = ω·SD, PSA = ω²·SD).
        crate::stats::suite_statistics(&s).unwrap();
    }

    #[test]
    fn bad_rotd_files_name_the_line_and_the_problem() {
        let dir = tempfile::tempdir().unwrap();
        let p = dir.path().join("r.csv");
        let head = columns(LengthUnit::Cm).join(",") + "\n";
        let ok = "p,a,b,0.05,0.1,1,2,3,4,5,6,7,8\n";
        let cases = [
            (
                format!("{head}{ok}p,a,b,0.05,0.2,1,2,x,4,5,6,7,8\n"),
                ":3:",
                "rotd100_psa_g 'x' is not a number".to_string(),
            ),
            (
                format!("{head}\n{ok}p,a,c,0.05,0.2,1,2,3,4,5,6,7,8\n"),
                ":4:",
                "pair 'p' has components h1 'a', h2 'c' here but 'a', 'b'".into(),
            ),
            (
                format!("{head}p,a,b,0.05\n"),
                ":2:",
                "4 fields, expected 13".into(),
            ),
            (
                "pair,h1,h2,damping,gmroti50_angle_deg,pga_rotd50_g\n".into(),
                ":1:",
                "column 5 is 'gmroti50_angle_deg', not 'period_s'".into(),
            ),
            (
                "".into(),
                ":1:",
                "file is empty: expected a rotd.csv header".into(),
            ),
        ];
        for (text, line, what) in cases {
            std::fs::write(&p, &text).unwrap();
            let e = read(&p).unwrap_err().to_string();
            assert!(
                e.contains("r.csv") && e.contains(line) && e.contains(&what),
                "{text:?}: {e}"
            );
            assert_eq!(read_from(&p, text.as_bytes()).unwrap_err().to_string(), e);
        }
        // A BOM and blank lines before the header: still told to be a rotd.csv.
        std::fs::write(&p, format!("\u{feff}\n\r\n{head}{ok}")).unwrap();
        match read_spectra_or_rotd(&p).unwrap() {
            SpectraInput::Pairs(t) => assert_eq!(t.length_unit, LengthUnit::Cm),
            other => panic!("{other:?}"),
        }
    }

    #[test]
    fn sniffing_hands_a_spectra_csv_to_its_reader() {
        let dir = tempfile::tempdir().unwrap();
        let p = dir.path().join("spectra.csv");
        let pts = [SpectrumPoint::from_psa_g(1.0, 0.05, 0.3)];
        // More rows than the bytes looked at: the reader gets every byte once.
        let mut w = crate::output::SpectraCsvWriter::create(&p, LengthUnit::M).unwrap();
        for k in 0..200 {
            w.write_record(&format!("record-{k}"), &pts).unwrap();
        }
        w.finish().unwrap();
        assert!(std::fs::metadata(&p).unwrap().len() > SNIFF_BYTES);
        match read_spectra_or_rotd(&p).unwrap() {
            SpectraInput::Components(t) => {
                assert_eq!(t, crate::output::spectra_csv::read(&p).unwrap())
            }
            other => panic!("{other:?}"),
        }
        assert_eq!(first_column(b"\xef\xbb\xbf\r\n pair ,h1"), Some("pair"));
        assert_eq!(first_column(b"\n\n"), None);
    }
}
