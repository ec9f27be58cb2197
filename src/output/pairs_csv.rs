//! `pairs.csv`: what a horizontal pair has once per damping rather than per period, a row
//! per (pair, damping): the GMRotI50 angle and the peak ground acceleration and velocity
//! as RotD50 and RotD100.
//!
//! Columns: `pair,h1,h2,damping,gmroti50_angle_deg,pga_rotd50_g,pga_rotd100_g,
//! pgv_rotd50_<L>ps,pgv_rotd100_<L>ps`, <L> the length unit. Streamed like rotd.csv
//! ([`PairsCsvWriter`]), rows given as the measures' [`PairSummary`]s in SI units with
//! the pair's ids.

use std::io::Read;
use std::path::Path;

use super::OutputError;
use super::csv_read::CsvTableReader;
use super::rotd_csv::{PairCsvKind, PairCsvWriter, PairIds, PairIndex};
pub use crate::spectra::rotd::PairSummary;
use crate::units::{G_MPS2, LengthUnit};

/// The column names, `unit` naming the PGV columns.
pub fn columns(unit: LengthUnit) -> [String; 9] {
    let l = unit.suffix();
    [
        "pair".into(),
        "h1".into(),
        "h2".into(),
        "damping".into(),
        "gmroti50_angle_deg".into(),
        "pga_rotd50_g".into(),
        "pga_rotd100_g".into(),
        format!("pgv_rotd50_{l}ps"),
        format!("pgv_rotd100_{l}ps"),
    ]
}

const VALUES: usize = 6;

/// pairs.csv as a [`PairCsvKind`]: a row per damping.
pub struct Pairs;

impl PairCsvKind for Pairs {
    type Row = PairSummary;
    type Values = [f64; VALUES];

    fn header(unit: LengthUnit) -> Vec<String> {
        columns(unit).into()
    }

    fn values(r: &PairSummary, unit: LengthUnit) -> [f64; VALUES] {
        [
            r.damping,
            r.gmroti50_angle_deg,
            r.pga_rotd50_mps2 / G_MPS2,
            r.pga_rotd100_mps2 / G_MPS2,
            unit.from_m(r.pgv_rotd50_mps),
            unit.from_m(r.pgv_rotd100_mps),
        ]
    }
}

/// Streams `pairs.csv`; renamed into place on `finish`.
pub type PairsCsvWriter = PairCsvWriter<Pairs>;

/// One row of a [`PairsTable`]: the pair (an index into [`PairsTable::pairs`]) and its
/// values at one damping.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PairsRow {
    pub pair: usize,
    pub summary: PairSummary,
}

/// The rows of a pairs.csv read back: each pair's ids once, the rows in file order.
#[derive(Debug, Clone, PartialEq)]
pub struct PairsTable {
    pub length_unit: LengthUnit,
    pub pairs: Vec<PairIds>,
    pub rows: Vec<PairsRow>,
}

const EXPECTED: &str = "a pairs.csv header";

/// Read a `pairs.csv` written by quakespec (any `--length-unit`, from `pgv_rotd50_<L>ps`).
pub fn read(path: &Path) -> Result<PairsTable, OutputError> {
    read_table(CsvTableReader::open(path, EXPECTED)?)
}

/// [`read`] on bytes from `reader`: `name` stands for the file in messages.
pub fn read_from(name: &Path, reader: impl Read) -> Result<PairsTable, OutputError> {
    read_table(CsvTableReader::from_reader(name, reader, EXPECTED)?)
}

fn read_table(mut r: CsvTableReader<impl Read>) -> Result<PairsTable, OutputError> {
    let unit = r.expect_unit_header(
        |c| c.strip_prefix("pgv_rotd50_")?.strip_suffix("ps"),
        |u| columns(u).to_vec(),
        " (is this a quakespec pairs.csv? <L> in pgv_rotd50_<L>ps is m, cm, mm, in or ft)",
    )?;
    let mut rows = Vec::new();
    let mut pairs = PairIndex::default();
    while let Some(row) = r.next_row()? {
        row.expect_columns()?;
        let mut v = [0.0_f64; VALUES];
        for (k, slot) in v.iter_mut().enumerate() {
            *slot = row.number(k + 3)?;
        }
        rows.push(PairsRow {
            pair: pairs.index(&row)?,
            summary: PairSummary {
                damping: v[0],
                gmroti50_angle_deg: v[1],
                pga_rotd50_mps2: v[2] * G_MPS2,
                pga_rotd100_mps2: v[3] * G_MPS2,
                pgv_rotd50_mps: unit.to_m(v[4]),
                pgv_rotd100_mps: unit.to_m(v[5]),
            },
        });
    }
    Ok(PairsTable {
        length_unit: unit,
        pairs: pairs.pairs,
        rows,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    fn row(damping: f64) -> PairSummary {
        PairSummary {
            damping,
            gmroti50_angle_deg: 41.0,
            pga_rotd50_mps2: 0.31 * G_MPS2,
            pga_rotd100_mps2: 0.5 * G_MPS2,
            pgv_rotd50_mps: 0.254,
            pgv_rotd100_mps: 0.3048,
        }
    }

    #[test]
    fn pairs_round_trip_in_centimetres() {
        let dir = tempfile::tempdir().unwrap();
        let p = dir.path().join("pairs.csv");
        let rows = [row(0.05), row(0.02), row(0.05)];
        let mut w = PairsCsvWriter::create(&p, LengthUnit::Cm).unwrap();
        w.write_pair("A-CAT", "A-CAT090", "A-CAT180", &rows[..2])
            .unwrap();
        w.write_pair("x,\"y\"", "x1", "x2", &rows[2..]).unwrap();
        // Nothing in place until finish.
        assert!(!p.exists());
        w.finish().unwrap();
        let text = std::fs::read_to_string(&p).unwrap();
        let first = text.lines().take(2).collect::<Vec<_>>();
        assert_eq!(
            first,
            [
                "pair,h1,h2,damping,gmroti50_angle_deg,pga_rotd50_g,pga_rotd100_g,pgv_rotd50_cmps,pgv_rotd100_cmps",
                "A-CAT,A-CAT090,A-CAT180,0.05,41,0.31,0.5,25.4,30.48",
            ]
        );
        let t = read(&p).unwrap();
        assert_eq!(read_from(&p, text.as_bytes()).unwrap(), t);
        assert_eq!(t.length_unit, LengthUnit::Cm);
        assert_eq!(t.pairs[1].pair, "x,\"y\"");
        assert_eq!(t.rows.len(), 3);
        for (k, (a, b)) in t.rows.iter().zip(&rows).enumerate() {
            assert_eq!(a.pair, k / 2);
            let a = a.summary;
            assert_eq!(
                (a.damping, a.gmroti50_angle_deg),
                (b.damping, b.gmroti50_angle_deg)
            );
            for (x, y) in [
                (a.pga_rotd50_mps2, b.pga_rotd50_mps2),
                (a.pga_rotd100_mps2, b.pga_rotd100_mps2),
                (a.pgv_rotd50_mps, b.pgv_rotd50_mps),
                (a.pgv_rotd100_mps, b.pgv_rotd100_mps),
            ] {
                assert!(
                    (x - y).abs() <= 4.0 * f64::EPSILON * y,
                    "row {k}: {x} vs {y}"
                );
            }
        }
    }

    #[test]
    fn bad_pairs_files_name_the_line() {
        let dir = tempfile::tempdir().unwrap();
        let p = dir.path().join("pairs.csv");
        let head = columns(LengthUnit::M).join(",");
        let text = format!("{head}\np,a,b,0.05,1,2,3,4,5\np,a,c,0.02,1,2,3,4,5\n");
        std::fs::write(&p, &text).unwrap();
        let e = read(&p).unwrap_err().to_string();
        assert!(e.contains("pairs.csv:3:") && e.contains("'a', 'b'"), "{e}");
        std::fs::write(&p, format!("{head}\np,a,b,0.05,1,2,3,4,five\n")).unwrap();
        let e = read(&p).unwrap_err().to_string();
        assert!(
            e.contains(":2: pgv_rotd100_mps 'five' is not a number"),
            "{e}"
        );
    }
}
