//! Suite statistics: what a set of records' spectra look like together, per damping ratio
//! and period, and `suite.csv` / `suite.svg`.
//!
//! Definitions (the ones users ask about, fixed here and tested below):
//! - mean: arithmetic mean of the n values.
//! - geomean: exp(mean of ln x) — the median of a lognormal suite.
//! - sigma_ln: the *sample* standard deviation of ln x, with n − 1 in the denominator
//!   (unbiased variance), so it is empty for a single record.
//! - p16, p50, p84: Hyndman & Fan (1996) type 7 percentiles — linear interpolation between
//!   order statistics at h = (n − 1)·p (0-based), numpy's and R's default. For a lognormal
//!   suite p16/p84 approach geomean·exp(∓sigma_ln).
//! - min, max over the records.
//! - geomean and sigma_ln need ln x: where any value is ≤ 0 (SD and PSV at T = 0 are 0 by
//!   definition) those two fields are written empty; the other statistics are still given.

use std::collections::HashMap;
use std::path::{Path, PathBuf};

use crate::design::DesignSpectrum;
use crate::output::spectra_csv::SpectraTable;
use crate::output::{OutputError, atomic, fmt_f64};
use crate::spectra::SpectrumPoint;
use crate::units::{G_MPS2, LengthUnit};

/// Statistics of one set of values.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Summary {
    pub count: usize,
    pub mean: f64,
    /// exp(mean ln x); `None` where a value is ≤ 0.
    pub geomean: Option<f64>,
    /// Sample (n − 1) standard deviation of ln x; `None` where a value is ≤ 0 or n < 2.
    pub sigma_ln: Option<f64>,
    pub min: f64,
    pub p16: f64,
    pub p50: f64,
    pub p84: f64,
    pub max: f64,
}

/// Percentile `p` (0..=1) of values sorted ascending: Hyndman & Fan (1996) type 7,
/// x[⌊h⌋] + (h − ⌊h⌋)(x[⌊h⌋+1] − x[⌊h⌋]) with h = (n − 1)·p.
///
/// Panics on an empty slice (callers summarize non-empty groups only).
pub fn percentile_type7(sorted: &[f64], p: f64) -> f64 {
    assert!(!sorted.is_empty(), "percentile of no values");
    let h = (sorted.len() - 1) as f64 * p.clamp(0.0, 1.0);
    let lo = h.floor() as usize;
    let hi = (lo + 1).min(sorted.len() - 1);
    sorted[lo] + (h - lo as f64) * (sorted[hi] - sorted[lo])
}

/// Summarize values (any order). `None` for no values.
pub fn summarize(values: &[f64]) -> Option<Summary> {
    if values.is_empty() {
        return None;
    }
    let n = values.len();
    let mut sorted = values.to_vec();
    sorted.sort_by(f64::total_cmp);
    let mean = values.iter().sum::<f64>() / n as f64;
    let (geomean, sigma_ln) = if values.iter().all(|&x| x > 0.0) {
        let ln: Vec<f64> = values.iter().map(|x| x.ln()).collect();
        let mean_ln = ln.iter().sum::<f64>() / n as f64;
        let sigma = (n >= 2).then(|| {
            let ss: f64 = ln.iter().map(|l| (l - mean_ln).powi(2)).sum();
            (ss / (n - 1) as f64).sqrt()
        });
        (Some(mean_ln.exp()), sigma)
    } else {
        (None, None)
    };
    Some(Summary {
        count: n,
        mean,
        geomean,
        sigma_ln,
        min: sorted[0],
        p16: percentile_type7(&sorted, 0.16),
        p50: percentile_type7(&sorted, 0.50),
        p84: percentile_type7(&sorted, 0.84),
        max: sorted[n - 1],
    })
}

/// The spectral ordinates summarized, in `spectra.csv` column order.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Measure {
    Sd,
    Sa,
    Psv,
    Psa,
}

impl Measure {
    pub const ALL: [Measure; 4] = [Measure::Sd, Measure::Sa, Measure::Psv, Measure::Psa];

    /// The `spectra.csv` column name, e.g. `psa_g`, `sd_cm`.
    pub fn column(self, unit: LengthUnit) -> String {
        match self {
            Measure::Sd => format!("sd_{}", unit.suffix()),
            Measure::Sa => "sa_g".into(),
            Measure::Psv => format!("psv_{}ps", unit.suffix()),
            Measure::Psa => "psa_g".into(),
        }
    }

    /// The value as `spectra.csv` writes it (g for accelerations, `unit` for lengths).
    pub fn value(self, p: &SpectrumPoint, unit: LengthUnit) -> f64 {
        match self {
            Measure::Sd => unit.from_m(p.sd_m),
            Measure::Sa => p.sa_mps2 / G_MPS2,
            Measure::Psv => unit.from_m(p.psv_mps),
            Measure::Psa => p.psa_mps2 / G_MPS2,
        }
    }
}

/// One row of `suite.csv`.
#[derive(Debug, Clone, PartialEq)]
pub struct SuiteRow {
    pub damping: f64,
    pub period_s: f64,
    pub measure: Measure,
    pub summary: Summary,
}

/// The statistics of a suite, in the table's length unit.
#[derive(Debug, Clone, PartialEq)]
pub struct SuiteStats {
    pub length_unit: LengthUnit,
    /// Damping in order of first appearance, then period ascending, then measure.
    pub rows: Vec<SuiteRow>,
}

impl SuiteStats {
    /// The rows of one damping and measure, period ascending.
    pub fn series(&self, damping: f64, measure: Measure) -> Vec<&SuiteRow> {
        self.rows
            .iter()
            .filter(|r| r.damping == damping && r.measure == measure)
            .collect()
    }
}

/// Why suite statistics could not be made or written.
#[derive(Debug, thiserror::Error)]
pub enum SuiteError {
    #[error("the spectra file has no rows: nothing to summarize")]
    Empty,
    #[error(
        "record '{record}' has two rows for damping {damping}, period {period_s} s: each record may appear once per damping and period (are two files' rows concatenated?)"
    )]
    Duplicate {
        record: String,
        damping: f64,
        period_s: f64,
    },
    #[error(
        "record '{record}', damping {damping}, period {period_s} s: {column} is {value}, not a finite number >= 0"
    )]
    BadValue {
        record: String,
        damping: f64,
        period_s: f64,
        column: String,
        value: f64,
    },
    #[error(transparent)]
    Output(#[from] OutputError),
}

/// The row indices of each record, records in order of first appearance: one pass with a
/// hash map, so suites of thousands of records stay linear in the rows.
pub fn rows_by_record(table: &SpectraTable) -> Vec<(&str, Vec<usize>)> {
    let mut at: HashMap<&str, usize> = HashMap::new();
    let mut out: Vec<(&str, Vec<usize>)> = Vec::new();
    for (i, r) in table.rows.iter().enumerate() {
        let k = *at.entry(r.record.as_str()).or_insert_with(|| {
            out.push((r.record.as_str(), Vec::new()));
            out.len() - 1
        });
        out[k].1.push(i);
    }
    out
}

/// Statistics over the records of `table`, per damping, period and measure. A period that
/// only some records have is summarized over those (its `count` says how many).
pub fn suite_statistics(table: &SpectraTable) -> Result<SuiteStats, SuiteError> {
    if table.rows.is_empty() {
        return Err(SuiteError::Empty);
    }
    let unit = table.length_unit;
    let dampings = table.dampings();
    // Group rows by (damping, period) using the exact bit patterns: the values come from
    // one grid, written to round-trip, so equal periods are bit-equal.
    let mut groups: HashMap<(u64, u64), Vec<usize>> = HashMap::new();
    for (i, r) in table.rows.iter().enumerate() {
        for m in Measure::ALL {
            let v = m.value(&r.point, unit);
            if !(v.is_finite() && v >= 0.0) {
                return Err(SuiteError::BadValue {
                    record: r.record.clone(),
                    damping: r.point.damping,
                    period_s: r.point.period_s,
                    column: m.column(unit),
                    value: v,
                });
            }
        }
        groups
            .entry((r.point.damping.to_bits(), r.point.period_s.to_bits()))
            .or_default()
            .push(i);
    }
    let mut keys: Vec<(usize, f64)> = groups
        .keys()
        .map(|&(d, t)| {
            let d = f64::from_bits(d);
            let di = dampings.iter().position(|&x| x == d).unwrap_or(0);
            (di, f64::from_bits(t))
        })
        .collect();
    keys.sort_by(|a, b| a.0.cmp(&b.0).then(a.1.total_cmp(&b.1)));
    let mut rows = Vec::with_capacity(keys.len() * Measure::ALL.len());
    for (di, period_s) in keys {
        let damping = dampings[di];
        let idx = &groups[&(damping.to_bits(), period_s.to_bits())];
        let mut seen: Vec<&str> = idx.iter().map(|&i| table.rows[i].record.as_str()).collect();
        seen.sort_unstable();
        if let Some(w) = seen.windows(2).find(|w| w[0] == w[1]) {
            return Err(SuiteError::Duplicate {
                record: w[0].to_string(),
                damping,
                period_s,
            });
        }
        for m in Measure::ALL {
            let values: Vec<f64> = idx
                .iter()
                .map(|&i| m.value(&table.rows[i].point, unit))
                .collect();
            let summary = summarize(&values).expect("a group has at least one row");
            rows.push(SuiteRow {
                damping,
                period_s,
                measure: m,
                summary,
            });
        }
    }
    Ok(SuiteStats {
        length_unit: unit,
        rows,
    })
}

/// The `suite.csv` header.
pub const SUITE_CSV_HEADER: &str =
    "damping,period_s,measure,count,mean,geomean,sigma_ln,min,p16,p50,p84,max";

/// `suite.csv` as text: tidy, one row per damping, period and measure; empty fields where
/// a statistic is undefined (see the module notes).
pub fn suite_csv(stats: &SuiteStats) -> String {
    let opt = |x: Option<f64>| x.map(fmt_f64).unwrap_or_default();
    let mut s = String::from(SUITE_CSV_HEADER);
    s.push('\n');
    for r in &stats.rows {
        let q = &r.summary;
        let fields = [
            fmt_f64(r.damping),
            fmt_f64(r.period_s),
            r.measure.column(stats.length_unit),
            q.count.to_string(),
            fmt_f64(q.mean),
            opt(q.geomean),
            opt(q.sigma_ln),
            fmt_f64(q.min),
            fmt_f64(q.p16),
            fmt_f64(q.p50),
            fmt_f64(q.p84),
            fmt_f64(q.max),
        ];
        s.push_str(&fields.join(","));
        s.push('\n');
    }
    s
}

/// The damping ratio a suite plot shows: the one closest to 5 % (what design spectra are
/// stated for), the first such in file order.
pub fn plot_damping(dampings: &[f64]) -> Option<f64> {
    dampings
        .iter()
        .copied()
        .min_by(|a, b| (a - 0.05).abs().total_cmp(&(b - 0.05).abs()))
}

/// Write `suite.csv` and `suite.svg` (PSA of each record, the geometric mean and its
/// ±1 σ_ln band, and `target` when given) into `out_dir`; returns the paths written.
/// Every file goes through [`atomic::write`].
pub fn write_suite(
    table: &SpectraTable,
    out_dir: &Path,
    target: Option<&DesignSpectrum>,
) -> Result<Vec<PathBuf>, SuiteError> {
    write_suite_named(table, out_dir, "suite", "Suite", target)
}

/// [`write_suite`] with a file stem and a plot title (`scale` writes `scaled_suite.*`).
pub fn write_suite_named(
    table: &SpectraTable,
    out_dir: &Path,
    stem: &str,
    title: &str,
    target: Option<&DesignSpectrum>,
) -> Result<Vec<PathBuf>, SuiteError> {
    let stats = suite_statistics(table)?;
    let csv_path = out_dir.join(format!("{stem}.csv"));
    atomic::write(&csv_path, suite_csv(&stats).as_bytes())?;
    let svg_path = out_dir.join(format!("{stem}.svg"));
    let svg = crate::design::plots::suite_svg(table, &stats, title, target)?;
    atomic::write(&svg_path, svg.as_bytes())?;
    Ok(vec![csv_path, svg_path])
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::output::spectra_csv::SpectraRow;

    fn close(a: f64, b: f64, tol: f64) -> bool {
        (a - b).abs() <= tol * b.abs().max(1.0)
    }

    #[test]
    fn type7_percentiles_match_numpy() {
        // numpy.percentile([1, 2, 3, 4, 5], [16, 50, 84]) = [1.64, 3.0, 4.36]:
        // h = 4·0.16 = 0.64 → 1 + 0.64·(2 − 1); h = 4·0.84 = 3.36 → 4 + 0.36·(5 − 4).
        let s = summarize(&[5.0, 1.0, 4.0, 2.0, 3.0]).unwrap();
        assert!(close(s.p16, 1.64, 1e-15), "{}", s.p16);
        assert_eq!(s.p50, 3.0);
        assert!(close(s.p84, 4.36, 1e-15), "{}", s.p84);
        // Even count: numpy.percentile([10, 20, 30, 40], 50) = 25 (h = 1.5).
        assert_eq!(percentile_type7(&[10.0, 20.0, 30.0, 40.0], 0.5), 25.0);
        // Ends are the order statistics themselves; one value is every percentile.
        assert_eq!(percentile_type7(&[1.0, 9.0], 0.0), 1.0);
        assert_eq!(percentile_type7(&[1.0, 9.0], 1.0), 9.0);
        assert_eq!(percentile_type7(&[7.0], 0.84), 7.0);
    }

    #[test]
    fn lognormal_style_suite_has_known_geomean_and_sigma() {
        // Values g·e^{-s}, g, g·e^{+s}: mean ln = ln g, so geomean = g exactly (to
        // rounding); sample variance of ln = (s² + 0 + s²)/(3 − 1) = s², so sigma_ln = s.
        let (g, s) = (0.4_f64, 0.6_f64);
        let v = [g * (-s).exp(), g, g * s.exp()];
        let q = summarize(&v).unwrap();
        assert!(close(q.geomean.unwrap(), g, 1e-14));
        assert!(close(q.sigma_ln.unwrap(), s, 1e-14));
        // Arithmetic mean = g·(1 + 2 cosh s)/3 > geomean.
        assert!(close(q.mean, g * (1.0 + 2.0 * s.cosh()) / 3.0, 1e-14));
        assert_eq!(q.min, v[0]);
        assert_eq!(q.max, v[2]);
        assert_eq!(q.p50, g);
        assert_eq!(q.count, 3);
    }

    #[test]
    fn zero_values_leave_ln_statistics_empty() {
        let q = summarize(&[0.0, 1.0, 2.0]).unwrap();
        assert_eq!(q.geomean, None);
        assert_eq!(q.sigma_ln, None);
        assert_eq!(q.mean, 1.0);
        let one = summarize(&[2.0]).unwrap();
        assert_eq!(one.geomean, Some(2.0));
        assert_eq!(one.sigma_ln, None, "n − 1 = 0: sample sigma undefined");
        assert!(summarize(&[]).is_none());
    }

    use crate::spectra::point_from_psa_g as point;

    fn table(records: &[(&str, Vec<SpectrumPoint>)]) -> SpectraTable {
        SpectraTable {
            length_unit: LengthUnit::Cm,
            rows: records
                .iter()
                .flat_map(|(id, pts)| {
                    pts.iter().map(|p| SpectraRow {
                        record: id.to_string(),
                        point: *p,
                    })
                })
                .collect(),
        }
    }

    #[test]
    fn suite_statistics_group_by_damping_and_period() {
        // Three records at periods 0 (PGA), 0.5 and 1.0 s, two dampings; PSA at 1.0 s,
        // 5 %, is 0.1, 0.2, 0.4: geomean = (0.1·0.2·0.4)^(1/3) = 0.2, sigma_ln = ln 2
        // (ln values ln0.2 − ln2, ln0.2, ln0.2 + ln2).
        let rec = |k: f64| {
            let mut v = Vec::new();
            for d in [0.05, 0.02] {
                for t in [1.0, 0.0, 0.5] {
                    v.push(point(t, d, k * if t == 1.0 { 1.0 } else { 2.0 }));
                }
            }
            v
        };
        let t = table(&[("a", rec(0.1)), ("b", rec(0.2)), ("c", rec(0.4))]);
        let s = suite_statistics(&t).unwrap();
        assert_eq!(s.rows.len(), 2 * 3 * 4);
        // Damping in file order (0.05 first), periods ascending.
        assert_eq!(s.rows[0].damping, 0.05);
        assert_eq!(s.rows[0].period_s, 0.0);
        assert_eq!(s.rows[4].period_s, 0.5);
        let psa = s.series(0.05, Measure::Psa);
        let at1 = psa.iter().find(|r| r.period_s == 1.0).unwrap().summary;
        assert!(close(at1.geomean.unwrap(), 0.2, 1e-14));
        assert!(close(at1.sigma_ln.unwrap(), 2f64.ln(), 1e-13));
        assert_eq!(at1.count, 3);
        // SD at T = 0 is 0: ln statistics empty in the CSV.
        let sd0 = s.series(0.05, Measure::Sd)[0];
        assert_eq!(sd0.period_s, 0.0);
        assert_eq!(sd0.summary.geomean, None);
        let csv = suite_csv(&s);
        let mut lines = csv.lines();
        assert_eq!(lines.next(), Some(SUITE_CSV_HEADER));
        assert_eq!(lines.next().unwrap(), "0.05,0,sd_cm,3,0,,,0,0,0,0,0");
        assert!(csv.contains(",psa_g,3,"));
    }

    #[test]
    fn duplicate_rows_and_bad_values_are_refused() {
        let p = point(1.0, 0.05, 0.3);
        let t = table(&[("a", vec![p]), ("a", vec![p])]);
        let e = suite_statistics(&t).unwrap_err().to_string();
        assert!(e.contains("'a'") && e.contains("two rows"), "{e}");
        let mut bad = p;
        bad.psa_mps2 = f64::NAN;
        let e = suite_statistics(&table(&[("x", vec![bad])]))
            .unwrap_err()
            .to_string();
        assert!(e.contains("psa_g") && e.contains("'x'"), "{e}");
        assert!(matches!(
            suite_statistics(&table(&[])),
            Err(SuiteError::Empty)
        ));
    }

    #[test]
    fn plot_damping_prefers_five_percent() {
        assert_eq!(plot_damping(&[0.02, 0.05, 0.1]), Some(0.05));
        assert_eq!(plot_damping(&[0.02, 0.1]), Some(0.02));
        assert_eq!(plot_damping(&[]), None);
    }
}
