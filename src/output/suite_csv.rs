//! `suite.csv` (and `scaled_suite.csv`): tidy, one row per damping, period and measure;
//! empty fields where a statistic is undefined (see `stats`).

use super::{Num, WholeFile, render_rows};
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
    }
}
