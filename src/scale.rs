//! Amplitude scaling of records to a target spectrum, over a period range.
//!
//! Scaling a record's accelerations by f scales every linear-oscillator response by f, so
//! SD, SV, SA, PSV and PSA all scale by f; the factors are found on PSA (the target's
//! ordinate) and applied to every column.
//!
//! - `lsq`, one factor per record: f minimizing Σ (ln(f·PSA_i) − ln Target_i)² over the
//!   record's periods in the range. Setting the derivative to zero gives the closed form
//!   ln f = mean(ln Target_i − ln PSA_i): the geometric-mean ratio.
//! - `asce7`, one factor for the suite: ASCE/SEI 7-16 §16.2.3.2 ("Amplitude Scaling"):
//!   the ground motions are scaled "such that the average of the maximum-direction
//!   spectra of the suite does not fall below 90 % of the target spectrum in the period
//!   range" of §16.2.3.1. One common factor f multiplies the arithmetic suite mean, so the
//!   smallest f that satisfies it is f = max over the range of 0.9·Target(T)/mean_i PSA_i(T);
//!   the suite mean then touches 90 % of the target at the controlling period and lies
//!   above it elsewhere. The clause asks for maximum-direction (RotD100) spectra of
//!   pairs: [`scale_pairs`] applies it to a rotd.csv's RotD100, a factor per pair scaling
//!   both components; [`scale`] applies it to whatever spectra a table holds (a record's
//!   own, from a spectra.csv). §16.2.2 asks for at least 11 motions (pairs).
//!   `--t1 T` gives 0.2·T1 to 2.0·T1, §16.2.3.1's range for one fundamental period.
//!
//! Misfit of a scaled record: RMS over the range of ln(f·PSA_i/Target_i) (0 = a perfect
//! match). The target is interpolated log-log onto the record's periods and never
//! extrapolated: a range outside the target's periods is refused.

use std::collections::HashMap;
use std::str::FromStr;

use crate::design::{DesignError, DesignSpectrum};
use crate::output::rotd_csv::RotdTable;
use crate::spectra::{SpectraRow, SpectraTable};
use crate::stats::PairMeasure;
use crate::units::G_MPS2;

/// ASCE 7-16 §16.2.3.2: the suite mean may not fall below this fraction of the target.
pub const ASCE7_16_SUITE_FRACTION: f64 = 0.9;
/// ASCE 7-16 §16.2.2: the number of ground motions (for 3-D analysis, pairs of horizontal
/// components) a suite needs at least.
pub const ASCE7_16_MIN_RECORDS: usize = 11;

/// Relative slack on the range ends, so 0.2·T1 computed in floating point still includes
/// the grid period it is meant to.
const RANGE_SLACK: f64 = 1e-9;

/// Why records could not be scaled.
#[derive(Debug, thiserror::Error)]
pub enum ScaleError {
    #[error("{0}")]
    Parameter(String),
    #[error("{0}")]
    Data(String),
    #[error(transparent)]
    Design(#[from] DesignError),
}

/// How the factors are chosen.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ScaleMethod {
    /// One factor per record, least squares in ln PSA.
    Lsq,
    /// One suite factor, ASCE 7-16 §16.2.3.2 (suite mean ≥ 90 % of the target).
    Asce7,
}

impl FromStr for ScaleMethod {
    type Err = ScaleError;
    fn from_str(s: &str) -> Result<Self, Self::Err> {
        match s.trim().to_ascii_lowercase().as_str() {
            "lsq" => Ok(ScaleMethod::Lsq),
            "asce7" | "asce7-16" => Ok(ScaleMethod::Asce7),
            other => Err(ScaleError::Parameter(format!(
                "unknown scaling method '{other}': use lsq (a factor per record) or asce7 (one suite factor, ASCE 7-16 §16.2.3.2)"
            ))),
        }
    }
}

/// The period range the match is made over, s, ends included.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PeriodRange {
    pub min_s: f64,
    pub max_s: f64,
}

impl PeriodRange {
    pub fn new(min_s: f64, max_s: f64) -> Result<Self, ScaleError> {
        if !(min_s.is_finite() && max_s.is_finite() && min_s > 0.0 && max_s > min_s) {
            return Err(ScaleError::Parameter(format!(
                "period range {min_s}:{max_s} s is empty or invalid: give A:B with 0 < A < B, in s (e.g. 0.2:2.0)"
            )));
        }
        Ok(PeriodRange { min_s, max_s })
    }

    /// `A:B`, in s.
    pub fn parse(spec: &str) -> Result<Self, ScaleError> {
        let bad = || {
            ScaleError::Parameter(format!(
                "period range '{spec}': expected A:B in s with 0 < A < B, e.g. 0.2:2.0"
            ))
        };
        let (a, b) = spec.split_once(':').ok_or_else(bad)?;
        let a: f64 = a.trim().parse().map_err(|_| bad())?;
        let b: f64 = b.trim().parse().map_err(|_| bad())?;
        PeriodRange::new(a, b)
    }

    /// 0.2·T1 to 2.0·T1 (ASCE 7-16 §16.2.3.1, one fundamental period T1).
    pub fn from_t1(t1_s: f64) -> Result<Self, ScaleError> {
        if !(t1_s.is_finite() && t1_s > 0.0) {
            return Err(ScaleError::Parameter(format!(
                "T1 = {t1_s} s is not allowed: give the fundamental period in s, > 0"
            )));
        }
        PeriodRange::new(0.2 * t1_s, 2.0 * t1_s)
    }

    pub fn contains(&self, period_s: f64) -> bool {
        period_s >= self.min_s * (1.0 - RANGE_SLACK) && period_s <= self.max_s * (1.0 + RANGE_SLACK)
    }
}

/// The factor of one record at one damping, and how well the scaled record matches.
#[derive(Debug, Clone, PartialEq)]
pub struct RecordScale {
    pub record: String,
    pub damping: f64,
    pub scale_factor: f64,
    /// RMS of ln(f·PSA/Target) over the range.
    pub misfit_ln_rms: f64,
    /// How many of the record's periods fell in the range.
    pub n_periods: usize,
}

/// The ASCE 7 suite factor at one damping.
#[derive(Debug, Clone, PartialEq)]
pub struct SuiteFactor {
    pub damping: f64,
    pub scale_factor: f64,
    /// Where the scaled suite mean equals 90 % of the target.
    pub controlling_period_s: f64,
    pub n_records: usize,
}

/// The result of a scaling run.
#[derive(Debug, Clone, PartialEq)]
pub struct Scaling {
    pub method: ScaleMethod,
    pub range: PeriodRange,
    /// Ranked by misfit, best first (ties by record id, then damping).
    pub records: Vec<RecordScale>,
    /// ASCE 7 only: the suite factor per damping.
    pub suite: Vec<SuiteFactor>,
}

/// One record's (period, PSA g) points inside the range, from its rows at one damping.
fn points_in_range(
    member: &str,
    table: &SpectraTable,
    record: &str,
    rows: &[usize],
    damping: f64,
    range: &PeriodRange,
) -> Result<Vec<(f64, f64)>, ScaleError> {
    let mut v = Vec::new();
    for r in rows.iter().map(|&i| &table.rows[i]) {
        let (t, psa_g) = (r.point.period_s, r.point.psa_mps2 / G_MPS2);
        if !range.contains(t) {
            continue;
        }
        if !(psa_g.is_finite() && psa_g > 0.0) {
            return Err(ScaleError::Data(format!(
                "{member} '{record}', damping {damping}, period {t} s: PSA is {psa_g} g; scaling in log needs PSA > 0"
            )));
        }
        v.push((t, psa_g));
    }
    v.sort_by(|a, b| a.0.total_cmp(&b.0));
    if v.windows(2).any(|w| w[0].0 == w[1].0) {
        return Err(ScaleError::Data(format!(
            "{member} '{record}' has two rows for one period at damping {damping}: each {member} may appear once per damping and period"
        )));
    }
    if v.is_empty() {
        return Err(ScaleError::Data(format!(
            "{member} '{record}' (damping {damping}) has no periods in the range {}–{} s: widen the range or compute the spectra on a grid with periods inside it",
            range.min_s, range.max_s
        )));
    }
    Ok(v)
}

/// Target PSA (g) at each period (inside the range, so inside the target's span; the
/// clamp only absorbs the range slack).
fn target_at(target: &DesignSpectrum, pts: &[(f64, f64)]) -> Result<Vec<f64>, ScaleError> {
    let (lo, hi) = target
        .positive_span_s()
        .ok_or_else(|| DesignError::Span("the target has no period > 0".into()))?;
    pts.iter()
        .map(|&(t, _)| Ok(target.psa_g_at(t.clamp(lo, hi))?))
        .collect()
}

/// One record's (period, PSA g) points in the range at one damping, and the target there.
struct InRange {
    record: String,
    points: Vec<(f64, f64)>,
    target_g: Vec<f64>,
}

fn misfit_ln_rms(f: f64, pts: &[(f64, f64)], tgt: &[f64]) -> f64 {
    let ss: f64 = pts
        .iter()
        .zip(tgt)
        .map(|(&(_, a), &g)| (f * a / g).ln().powi(2))
        .sum();
    (ss / pts.len() as f64).sqrt()
}

/// Least-squares factor in log: ln f = mean(ln Target − ln PSA).
pub fn lsq_factor(psa_g: &[f64], target_g: &[f64]) -> f64 {
    let s: f64 = psa_g
        .iter()
        .zip(target_g)
        .map(|(a, g)| g.ln() - a.ln())
        .sum();
    (s / psa_g.len() as f64).exp()
}

/// Scale the records of `table` to `target` over `range`, at `damping` or (None) at every
/// damping in the file.
pub fn scale(
    table: &SpectraTable,
    target: &DesignSpectrum,
    range: PeriodRange,
    method: ScaleMethod,
    damping: Option<f64>,
) -> Result<Scaling, ScaleError> {
    scale_members("record", table, target, range, method, damping)
}

/// [`scale`], messages calling a member of the table `member` ("record", "pair").
fn scale_members(
    member: &str,
    table: &SpectraTable,
    target: &DesignSpectrum,
    range: PeriodRange,
    method: ScaleMethod,
    damping: Option<f64>,
) -> Result<Scaling, ScaleError> {
    target.check_covers(range.min_s, range.max_s)?;
    let all = table.dampings();
    if all.is_empty() {
        return Err(ScaleError::Data("the spectra file has no rows".into()));
    }
    let dampings = match damping {
        Some(d) if all.contains(&d) => vec![d],
        Some(d) => {
            let have: Vec<String> = all.iter().map(|x| x.to_string()).collect();
            return Err(ScaleError::Parameter(format!(
                "damping {d} is not in the spectra file (it has {})",
                have.join(", ")
            )));
        }
        None => all,
    };
    let by_record = table.rows_by_record();
    let mut records = Vec::new();
    let mut suite = Vec::new();
    for &d in &dampings {
        // The records that have this damping, with their in-range points and targets.
        let mut per = Vec::new();
        for (id, idx) in &by_record {
            let rows: Vec<usize> = idx
                .iter()
                .copied()
                .filter(|&i| table.rows[i].point.damping == d)
                .collect();
            if rows.is_empty() {
                continue;
            }
            let pts = points_in_range(member, table, id, &rows, d, &range)?;
            let tgt = target_at(target, &pts)?;
            per.push(InRange {
                record: id.to_string(),
                points: pts,
                target_g: tgt,
            });
        }
        match method {
            ScaleMethod::Lsq => {
                for r in per {
                    let a: Vec<f64> = r.points.iter().map(|p| p.1).collect();
                    let f = lsq_factor(&a, &r.target_g);
                    records.push(RecordScale {
                        misfit_ln_rms: misfit_ln_rms(f, &r.points, &r.target_g),
                        n_periods: r.points.len(),
                        record: r.record,
                        damping: d,
                        scale_factor: f,
                    });
                }
            }
            ScaleMethod::Asce7 => {
                let sf = asce7_suite_factor(member, d, &per)?;
                for r in per {
                    records.push(RecordScale {
                        misfit_ln_rms: misfit_ln_rms(sf.scale_factor, &r.points, &r.target_g),
                        n_periods: r.points.len(),
                        record: r.record,
                        damping: d,
                        scale_factor: sf.scale_factor,
                    });
                }
                suite.push(sf);
            }
        }
    }
    records.sort_by(|a, b| {
        a.misfit_ln_rms
            .total_cmp(&b.misfit_ln_rms)
            .then_with(|| a.record.cmp(&b.record))
            .then(a.damping.total_cmp(&b.damping))
    });
    Ok(Scaling {
        method,
        range,
        records,
        suite,
    })
}

/// Scale horizontal pairs (a rotd.csv) to `target`: [`scale`] on the pairs' `measure`
/// spectra, a "record" per pair, so a factor is a pair's and multiplies both its
/// components (every measure of a pair is linear in the pair's accelerations, so it scales
/// each by the same f).
///
/// - `Asce7`: ASCE/SEI 7-16 §16.2.3.2 on pairs: one factor for the suite, the suite
///   mean of the maximum-direction spectra (RotD100) at ≥ 90 % of the target over the
///   range. The clause names RotD100, so another `measure` is refused.
/// - `Lsq`: a factor per pair, log least squares on its `measure` (RotD100 for the
///   clause; RotD50 where the target is a ground-motion model's median).
pub fn scale_pairs(
    pairs: &RotdTable,
    measure: PairMeasure,
    target: &DesignSpectrum,
    range: PeriodRange,
    method: ScaleMethod,
    damping: Option<f64>,
) -> Result<Scaling, ScaleError> {
    if method == ScaleMethod::Asce7 && measure != PairMeasure::RotD100 {
        return Err(ScaleError::Parameter(format!(
            "--method asce7 on pairs bounds the suite mean of the maximum-direction spectra (ASCE/SEI 7-16 §16.2.3.2): give --measure rotd100 (the default), not {measure}; --method lsq fits any measure"
        )));
    }
    if pairs.rows.is_empty() {
        return Err(ScaleError::Data("the rotd.csv file has no rows".into()));
    }
    scale_members(
        "pair",
        &pairs.spectra_of(measure),
        target,
        range,
        method,
        damping,
    )
}

/// ASCE 7-16 §16.2.3.2: the smallest common factor with suite mean ≥ 90 % of the target
/// at every period in the range. Every record must have the same periods there (the
/// suite mean is taken period by period).
fn asce7_suite_factor(
    member: &str,
    damping: f64,
    per: &[InRange],
) -> Result<SuiteFactor, ScaleError> {
    let first = &per[0];
    let (first_id, first_pts, tgt) = (&first.record, &first.points, &first.target_g);
    for InRange {
        record: id,
        points: pts,
        ..
    } in per
    {
        if pts.len() != first_pts.len() || pts.iter().zip(first_pts).any(|(a, b)| a.0 != b.0) {
            return Err(ScaleError::Data(format!(
                "{member}s '{first_id}' and '{id}' have different periods in the range at damping {damping}: the ASCE 7 suite mean needs every {member} on the same period grid"
            )));
        }
    }
    let n = per.len() as f64;
    let mut best = (f64::NEG_INFINITY, 0.0);
    for (k, &(t, _)) in first_pts.iter().enumerate() {
        let mean_g = per.iter().map(|r| r.points[k].1).sum::<f64>() / n;
        let f = ASCE7_16_SUITE_FRACTION * tgt[k] / mean_g;
        if f > best.0 {
            best = (f, t);
        }
    }
    Ok(SuiteFactor {
        damping,
        scale_factor: best.0,
        controlling_period_s: best.1,
        n_records: per.len(),
    })
}

/// The scaled spectra: each (record, damping) that was scaled, every column × its factor.
pub fn scaled_table(table: &SpectraTable, scaling: &Scaling) -> SpectraTable {
    let factors: HashMap<(&str, u64), f64> = scaling
        .records
        .iter()
        .map(|s| ((s.record.as_str(), s.damping.to_bits()), s.scale_factor))
        .collect();
    let factor = |r: &SpectraRow| {
        factors
            .get(&(r.record.as_str(), r.point.damping.to_bits()))
            .copied()
    };
    let rows = table
        .rows
        .iter()
        .filter_map(|r| {
            let f = factor(r)?;
            let mut p = r.point;
            p.sd_m *= f;
            p.sv_mps *= f;
            p.sa_mps2 *= f;
            p.psv_mps *= f;
            p.psa_mps2 *= f;
            Some(SpectraRow {
                record: r.record.clone(),
                point: p,
            })
        })
        .collect();
    SpectraTable {
        length_unit: table.length_unit,
        rows,
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::design::DesignCode;
    use crate::design::asce7::Asce7;
    use crate::units::LengthUnit;

    const PERIODS: [f64; 8] = [0.0, 0.1, 0.2, 0.5, 1.0, 2.0, 3.0, 5.0];

    use crate::spectra::SpectrumPoint;

    fn pt(t: f64, d: f64, psa_g: f64) -> SpectrumPoint {
        SpectrumPoint::from_psa_g(t, d, psa_g)
    }

    fn target() -> DesignSpectrum {
        DesignSpectrum::tabulate(&Asce7::new(1.0, 0.6, 8.0).unwrap(), &PERIODS).unwrap()
    }

    /// A record whose PSA is `shape(T)` × the target.
    fn record(id: &str, shape: impl Fn(f64) -> f64) -> Vec<SpectraRow> {
        let a = Asce7::new(1.0, 0.6, 8.0).unwrap();
        PERIODS
            .iter()
            .map(|&t| SpectraRow {
                record: id.into(),
                point: pt(t, 0.05, a.psa_g(t) * shape(t)),
            })
            .collect()
    }

    fn table(rows: Vec<Vec<SpectraRow>>) -> SpectraTable {
        SpectraTable {
            length_unit: LengthUnit::M,
            rows: rows.into_iter().flatten().collect(),
        }
    }

    #[test]
    fn a_record_at_half_the_target_gets_factor_two_and_no_misfit() {
        let t = table(vec![record("half", |_| 0.5)]);
        let range = PeriodRange::new(0.1, 3.0).unwrap();
        let s = scale(&t, &target(), range, ScaleMethod::Lsq, None).unwrap();
        let r = &s.records[0];
        assert!((r.scale_factor - 2.0).abs() < 1e-14, "{}", r.scale_factor);
        assert!(r.misfit_ln_rms < 1e-14, "{}", r.misfit_ln_rms);
        assert_eq!(r.n_periods, 6); // 0.1, 0.2, 0.5, 1, 2, 3
        // Scaled spectra are the target (every column × 2).
        let scaled = scaled_table(&t, &s);
        let a = Asce7::new(1.0, 0.6, 8.0).unwrap();
        for row in &scaled.rows {
            let want = a.psa_g(row.point.period_s);
            assert!((row.point.psa_mps2 / G_MPS2 - want).abs() < 1e-14 * want);
        }
    }

    #[test]
    fn lsq_is_the_geometric_mean_ratio_and_ranks_by_misfit() {
        // Record "tilted": PSA/target = 0.5 at two periods and 2.0 at two others:
        // ln ratios −ln2, −ln2, ln2, ln2 → ln f = 0, f = 1, misfit = ln 2.
        let tilt = |t: f64| if t < 0.4 { 0.5 } else { 2.0 };
        let t = table(vec![record("tilted", tilt), record("flat", |_| 0.25)]);
        let range = PeriodRange::new(0.1, 1.0).unwrap(); // 0.1, 0.2, 0.5, 1.0
        let s = scale(&t, &target(), range, ScaleMethod::Lsq, Some(0.05)).unwrap();
        assert_eq!(s.records[0].record, "flat");
        assert!((s.records[0].scale_factor - 4.0).abs() < 1e-13);
        let tilted = &s.records[1];
        assert!((tilted.scale_factor - 1.0).abs() < 1e-14);
        assert!((tilted.misfit_ln_rms - 2f64.ln()).abs() < 1e-14);
        let mut csv = Vec::new();
        crate::output::WholeFile::render(&crate::output::ScaleFactorsCsv(&s), &mut csv).unwrap();
        let csv = String::from_utf8(csv).unwrap();
        assert!(
            csv.starts_with("record,damping,scale_factor,misfit_ln_rms\nflat,0.05,"),
            "{csv}"
        );
    }

    #[test]
    fn asce7_suite_mean_touches_ninety_percent_of_the_target() {
        // Three records, PSA/target = 0.5, 1.0, shape: suite mean/target = (0.5 + 1 + s)/3.
        // With s = 1.5 except at T = 2 s where s ≈ 0: mean ratio 1.0 everywhere but 0.5
        // at 2 s, so f = 0.9/0.5 = 1.8, controlling period 2 s.
        // (1e-300 stands for 0: PSA must stay > 0 for the logarithms.)
        let dip = |t: f64| if t == 2.0 { 1e-300 } else { 1.5 };
        let t = table(vec![
            record("a", |_| 0.5),
            record("b", |_| 1.0),
            record("c", dip),
        ]);
        let range = PeriodRange::from_t1(1.0).unwrap(); // 0.2–2.0 s
        let s = scale(&t, &target(), range, ScaleMethod::Asce7, None).unwrap();
        let sf = &s.suite[0];
        assert!((sf.scale_factor - 1.8).abs() < 1e-12, "{}", sf.scale_factor);
        assert_eq!(sf.controlling_period_s, 2.0);
        assert_eq!(sf.n_records, 3);
        assert!(s.records.iter().all(|r| r.scale_factor == sf.scale_factor));
        // The scaled suite mean is ≥ 90 % of the target at every period in the range,
        // with equality at the controlling one.
        let scaled = scaled_table(&t, &s);
        let tg = target();
        for &p in PERIODS.iter().filter(|&&p| range.contains(p)) {
            let mean: f64 = scaled
                .rows
                .iter()
                .filter(|r| r.point.period_s == p)
                .map(|r| r.point.psa_mps2 / G_MPS2)
                .sum::<f64>()
                / 3.0;
            let floor = 0.9 * tg.psa_g_at(p).unwrap();
            assert!(mean >= floor * (1.0 - 1e-12), "T = {p}: {mean} < {floor}");
            if p == 2.0 {
                assert!((mean - floor).abs() < 1e-12 * floor);
            }
        }
    }

    #[test]
    fn bad_ranges_and_parameters() {
        assert!(PeriodRange::parse("2:1").is_err());
        assert!(PeriodRange::parse("0:1").is_err());
        assert!(PeriodRange::parse("1").is_err());
        let e = PeriodRange::parse("1:1").unwrap_err().to_string();
        assert!(e.contains("empty"), "{e}");
        assert!(PeriodRange::from_t1(-1.0).is_err());
        assert!("foo".parse::<ScaleMethod>().is_err());
        let t = table(vec![record("a", |_| 1.0)]);
        let err = |lo: f64, hi: f64, damping: Option<f64>| {
            let range = PeriodRange::new(lo, hi).unwrap();
            scale(&t, &target(), range, ScaleMethod::Lsq, damping)
                .unwrap_err()
                .to_string()
        };
        // Outside the target's periods (0.1–5 s): refused.
        let e = err(0.05, 1.0, None);
        assert!(e.contains("not extrapolated"), "{e}");
        // No record period inside the range.
        let e = err(1.1, 1.9, None);
        assert!(e.contains("no periods in the range"), "{e}");
        let e = err(0.1, 1.0, Some(0.02));
        assert!(e.contains("0.02") && e.contains("0.05"), "{e}");
    }

    #[test]
    fn range_slack_keeps_the_intended_end_periods() {
        // 0.2 · 1.5 = 0.30000000000000004 in f64: a grid period 0.3 must still count.
        let r = PeriodRange::from_t1(1.5).unwrap();
        assert!(r.contains(0.3) && r.contains(3.0));
        assert!(!r.contains(0.299));
    }
}
