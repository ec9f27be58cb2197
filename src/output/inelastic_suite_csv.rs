//! `inelastic_suite.csv`: the statistics of a run's constant-ductility spectra over its
//! records ([`crate::inelastic::suite`]), tidy: one row per (damping, period, target μ,
//! measure), the measure `r_y` (Ry = 1/f̄y, dimensionless) or `ay_g` (yield
//! pseudo-acceleration, g). `records` counts the records, `reached` those that reached μ
//! above the scan's floor: the statistics are over them, and empty where none did
//! (geomean and sigma_ln as in `suite.csv`). On `r_y` rows, `newmark_hall_tc_s` and
//! `newmark_hall_r_y` give the Newmark–Hall R–μ–T relation at that period (Chopra §7.10,
//! eq. 7.10.2), empty where no Tc was found for the damping, and on `ay_g` rows.
//!
//! Also where the files of `quakespec inelastic` go in its output folder.

use super::{Num, WholeFile, render_rows};
use crate::design::r_mu_t::newmark_hall_ry;
use crate::inelastic::suite::InelasticSuite;
use crate::stats::Summary;

/// The `inelastic_suite.csv` columns.
pub const INELASTIC_SUITE_COLUMNS: [&str; 17] = [
    "hysteresis",
    "damping",
    "period_s",
    "target_ductility",
    "measure",
    "records",
    "reached",
    "mean",
    "geomean",
    "sigma_ln",
    "min",
    "p16",
    "p50",
    "p84",
    "max",
    "newmark_hall_tc_s",
    "newmark_hall_r_y",
];

#[derive(serde::Serialize)]
struct Row {
    hysteresis: String,
    damping: Num,
    period_s: Num,
    target_ductility: Num,
    measure: &'static str,
    records: usize,
    reached: usize,
    mean: Option<Num>,
    geomean: Option<Num>,
    sigma_ln: Option<Num>,
    min: Option<Num>,
    p16: Option<Num>,
    p50: Option<Num>,
    p84: Option<Num>,
    max: Option<Num>,
    newmark_hall_tc_s: Option<Num>,
    newmark_hall_r_y: Option<Num>,
}

/// `inelastic_suite.csv` of a suite.
#[derive(Debug, Clone, Copy)]
pub struct InelasticSuiteCsv<'a>(pub &'a InelasticSuite);

impl WholeFile for InelasticSuiteCsv<'_> {
    fn render(&self, buf: &mut Vec<u8>) -> Result<(), csv::Error> {
        let suite = self.0;
        let hysteresis = suite.hysteresis.name();
        let rows = suite.rows.iter().flat_map(|r| {
            let tc = suite.tc_s(r.damping);
            let row = |measure: &'static str, s: Option<Summary>, nh: bool| {
                let f = |get: fn(&Summary) -> f64| s.as_ref().map(|s| Num(get(s)));
                Row {
                    hysteresis: hysteresis.clone(),
                    damping: Num(r.damping),
                    period_s: Num(r.period_s),
                    target_ductility: Num(r.target_ductility),
                    measure,
                    records: r.records,
                    reached: r.reached(),
                    mean: f(|s| s.mean),
                    geomean: s.and_then(|s| s.geomean).map(Num),
                    sigma_ln: s.and_then(|s| s.sigma_ln).map(Num),
                    min: f(|s| s.min),
                    p16: f(|s| s.p16),
                    p50: f(|s| s.p50),
                    p84: f(|s| s.p84),
                    max: f(|s| s.max),
                    newmark_hall_tc_s: tc.filter(|_| nh).map(Num),
                    newmark_hall_r_y: tc
                        .filter(|_| nh)
                        .map(|tc| Num(newmark_hall_ry(r.target_ductility, r.period_s, tc))),
                }
            };
            [row("r_y", r.r_y, true), row("ay_g", r.ay_g, false)]
        });
        render_rows(buf, &INELASTIC_SUITE_COLUMNS, rows)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::inelastic::Hysteresis;
    use crate::inelastic::suite::InelasticSuiteRow;
    use crate::output::RunLayout;
    use crate::stats::summarize;
    use std::path::PathBuf;

    #[test]
    fn rows_per_measure_with_the_relation_beside_ry() {
        let mut suite = InelasticSuite {
            hysteresis: Hysteresis::Bilinear { alpha: 0.05 },
            records: 2,
            rows: vec![
                InelasticSuiteRow {
                    damping: 0.05,
                    period_s: 1.0,
                    target_ductility: 4.0,
                    records: 2,
                    r_y: summarize(&[2.0, 8.0]),
                    ay_g: summarize(&[0.5, 0.125]),
                },
                InelasticSuiteRow {
                    damping: 0.05,
                    period_s: 2.0,
                    target_ductility: 8.0,
                    records: 2,
                    r_y: None,
                    ay_g: None,
                },
            ],
            newmark_hall_tc_s: vec![(0.05, 0.5)],
        };
        let mut buf = Vec::new();
        InelasticSuiteCsv(&suite).render(&mut buf).unwrap();
        // Ry {2, 8}: geomean 4, σ_ln = |ln 8 − ln 2|/√2 = ln 4/√2 = 0.980258...;
        // p16 = 2 + 0.16·6 = 2.96, p84 = 2 + 0.84·6 = 7.04. Beyond Tc = 0.5 s the
        // relation gives Ry = μ.
        let text = String::from_utf8(buf).unwrap();
        let sigma_field = text.lines().nth(1).unwrap().split(',').nth(9).unwrap();
        let sigma: f64 = sigma_field.parse().unwrap();
        let want = (4.0_f64).ln() / 2.0_f64.sqrt();
        assert!((sigma - want).abs() < 1e-15, "σ_ln {sigma} vs hand {want}");
        assert_eq!(
            text.replace(sigma_field, "S"),
            format!(
                "{}\n\
                 bilinear:0.05,0.05,1,4,r_y,2,2,5,4,S,2,2.96,5,7.04,8,0.5,4\n\
                 bilinear:0.05,0.05,1,4,ay_g,2,2,0.3125,0.25,S,0.125,0.185,0.3125,0.44,0.5,,\n\
                 bilinear:0.05,0.05,2,8,r_y,2,0,,,,,,,,,0.5,8\n\
                 bilinear:0.05,0.05,2,8,ay_g,2,0,,,,,,,,,,\n",
                INELASTIC_SUITE_COLUMNS.join(",")
            )
        );
        suite.newmark_hall_tc_s.clear();
        let mut buf = Vec::new();
        InelasticSuiteCsv(&suite).render(&mut buf).unwrap();
        assert!(
            String::from_utf8(buf)
                .unwrap()
                .contains("r_y,2,0,,,,,,,,,,\n")
        );
    }

    #[test]
    fn record_plots_use_safe_stems() {
        let l = RunLayout::new("out");
        assert_eq!(
            l.inelastic_record_plot("elcentro", "svg"),
            PathBuf::from("out/plots/elcentro.inelastic.svg")
        );
        let hostile = l.inelastic_record_plot("../../etc/passwd", "svg");
        assert!(hostile.starts_with("out/plots"), "{}", hostile.display());
        assert_eq!(hostile.components().count(), 3, "{}", hostile.display());
        assert_eq!(
            l.inelastic_suite_csv(),
            PathBuf::from("out/inelastic_suite.csv")
        );
    }
}
