//! `suite.csv` (and `scaled_suite.csv`): tidy, one row per damping, period and measure;
//! empty fields where a statistic is undefined (see `stats`). Read back by [`read_from`]
//! for `rsa`, which takes one statistic of the suite's PSA as its spectrum.

use std::io::Read;
use std::path::Path;

use super::csv_read::CsvTableReader;
use super::{Num, OutputError, WholeFile, render_rows};
use crate::stats::SuiteStats;

/// The `suite.csv` columns.
pub const SUITE_COLUMNS: [&str; 12] = [
    "damping", "period_s", "measure", "count", "mean", "geomean", "sigma_ln", "min", "p16", "p50",
    "p84", "max",
];

#[derive(serde::Serialize)]
struct Row {
    damping: Num,
    period_s: Num,
    measure: String,
    count: usize,
    mean: Num,
    geomean: Option<Num>,
    sigma_ln: Option<Num>,
    min: Num,
    p16: Num,
    p50: Num,
    p84: Num,
    max: Num,
}

/// `suite.csv` of `stats`.
#[derive(Debug, Clone, Copy)]
pub struct SuiteCsv<'a>(pub &'a SuiteStats);

impl WholeFile for SuiteCsv<'_> {
    fn render(&self, buf: &mut Vec<u8>) -> Result<(), csv::Error> {
        let rows = self.0.rows.iter().map(|r| {
            let q = &r.summary;
            Row {
                damping: Num(r.damping),
                period_s: Num(r.period_s),
                measure: self.0.of.column(r.measure, self.0.length_unit),
                count: q.count,
                mean: Num(q.mean),
                geomean: q.geomean.map(Num),
                sigma_ln: q.sigma_ln.map(Num),
                min: Num(q.min),
                p16: Num(q.p16),
                p50: Num(q.p50),
                p84: Num(q.p84),
                max: Num(q.max),
            }
        });
        render_rows(buf, &SUITE_COLUMNS, rows)
    }
}

/// The statistics of `suite.csv` that are values of the measure itself (not `count`, not
/// `sigma_ln`), in column order: what a spectrum can be taken from.
pub const SUITE_VALUE_STATISTICS: [&str; 7] =
    ["mean", "geomean", "min", "p16", "p50", "p84", "max"];

/// One row of a `suite.csv` read back, in the file's units.
#[derive(Debug, Clone, PartialEq)]
pub struct SuiteFileRow {
    pub damping: f64,
    pub period_s: f64,
    /// The column summarized: `psa_g`, `sd_m`, `rotd50_psa_g`, ...
    pub measure: String,
    /// [`SUITE_VALUE_STATISTICS`] in order; `None` where the field is empty (a geometric
    /// mean of values that are not all > 0).
    pub values: [Option<f64>; 7],
}

impl SuiteFileRow {
    /// The value of statistic `name` (one of [`SUITE_VALUE_STATISTICS`]): `None` if no
    /// such statistic, `Some(None)` if the field is empty.
    pub fn statistic(&self, name: &str) -> Option<Option<f64>> {
        let k = SUITE_VALUE_STATISTICS.iter().position(|&s| s == name)?;
        Some(self.values[k])
    }
}

/// Read a `suite.csv` from `reader`; `name` stands for the file in messages.
pub fn read_from(name: &Path, reader: impl Read) -> Result<Vec<SuiteFileRow>, OutputError> {
    let mut r = CsvTableReader::from_reader(name, reader, "a suite.csv header")?;
    r.expect_header(&SUITE_COLUMNS, " (is this a quakespec suite.csv?)")?;
    let mut rows = Vec::new();
    while let Some(row) = r.next_row()? {
        row.expect_columns()?;
        let mut values = [None; 7];
        for (slot, name) in values.iter_mut().zip(SUITE_VALUE_STATISTICS) {
            let k = SUITE_COLUMNS
                .iter()
                .position(|&c| c == name)
                .expect("every value statistic is a column");
            if !row.field(k).trim().is_empty() {
                *slot = Some(row.number(k)?);
            }
        }
        rows.push(SuiteFileRow {
            damping: row.number(0)?,
            period_s: row.number(1)?,
            measure: row.field(2).trim().to_string(),
            values,
        });
    }
    Ok(rows)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::stats::{Measure, PairMeasure, SuiteOf, SuiteRow, Summary};
    use crate::units::LengthUnit;

    #[test]
    fn undefined_statistics_are_empty_fields() {
        let summary = Summary {
            count: 3,
            mean: 0.5,
            geomean: None,
            sigma_ln: None,
            min: 0.0,
            p16: 0.1,
            p50: 0.5,
            p84: 0.9,
            max: 1.0,
        };
        let mut stats = SuiteStats {
            length_unit: LengthUnit::Cm,
            of: SuiteOf::Records,
            rows: vec![
                SuiteRow {
                    damping: 0.05,
                    period_s: 0.0,
                    measure: Measure::Sd,
                    summary,
                },
                SuiteRow {
                    damping: 0.05,
                    period_s: 1.5,
                    measure: Measure::Psa,
                    summary: Summary {
                        geomean: Some(0.25),
                        sigma_ln: Some(0.125),
                        ..summary
                    },
                },
            ],
        };
        let mut buf = Vec::new();
        SuiteCsv(&stats).render(&mut buf).unwrap();
        assert_eq!(
            String::from_utf8(buf).unwrap(),
            "damping,period_s,measure,count,mean,geomean,sigma_ln,min,p16,p50,p84,max\n\
             0.05,0,sd_cm,3,0.5,,,0,0.1,0.5,0.9,1\n\
             0.05,1.5,psa_g,3,0.5,0.25,0.125,0,0.1,0.5,0.9,1\n"
        );
        // A suite of pairs names the rotd.csv column summarized.
        stats.of = SuiteOf::Pairs(PairMeasure::RotD100);
        let mut buf = Vec::new();
        SuiteCsv(&stats).render(&mut buf).unwrap();
        let text = String::from_utf8(buf).unwrap();
        let measures: Vec<&str> = text
            .lines()
            .skip(1)
            .map(|l| l.split(',').nth(2).unwrap())
            .collect();
        assert_eq!(measures, ["rotd100_sd_cm", "rotd100_psa_g"]);

        // Read back: the values as written, the empty fields as None.
        let back = read_from(Path::new("suite.csv"), text.as_bytes()).unwrap();
        assert_eq!(back.len(), 2);
        assert_eq!(back[0].measure, "rotd100_sd_cm");
        assert_eq!(back[0].statistic("geomean"), Some(None));
        assert_eq!(back[1].statistic("geomean"), Some(Some(0.25)));
        assert_eq!(back[1].statistic("p84"), Some(Some(0.9)));
        assert_eq!(back[1].statistic("sigma_ln"), None);
        assert_eq!((back[1].damping, back[1].period_s), (0.05, 1.5));
        let bad = text.replace("0.25", "x");
        let e = read_from(Path::new("suite.csv"), bad.as_bytes()).unwrap_err();
        assert!(e.to_string().contains("suite.csv:3: geomean 'x'"), "{e}");
    }
}
