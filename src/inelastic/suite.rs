//! Suite statistics of constant-ductility spectra: for each (damping, period, target μ),
//! the strength reduction factor Ry = 1/f̄y and the yield pseudo-acceleration Ay/g over
//! the records, summarized as the elastic suite is ([`crate::stats::summarize`]: mean,
//! geomean = exp(mean ln x), sample σ_ln, Hyndman–Fan type-7 p16/p50/p84, min, max).
//!
//! The median of a suite is taken as the geometric mean, exp(mean ln Ry): Ry and Ay are
//! close to lognormal over records, and the R–μ–T relations (Newmark & Hall 1982;
//! Miranda & Bertero 1994, *Earthquake Spectra* 10(2)) are fitted to it. The type-7 p50 is
//! reported beside it.
//!
//! Records that do not reach μ above the strength scan's floor (f̄y empty in
//! `inelastic.csv`) are left out of the statistics and counted apart (`reached` against
//! `records`): their Ry exceeds 1/floor, so where many miss the statistics of the rest
//! understate Ry.
//!
//! Beside it, the Newmark–Hall R–μ–T relation ([`crate::design::r_mu_t`]) needs Tc, the
//! corner of the elastic design spectrum: given by the user, or that of the Newmark–Hall
//! spectrum (median amplification factors, Chopra Table 6.9.1) for the suite's own
//! median (geometric mean) PGA and PGV ([`TcChoice`]).

use std::collections::HashMap;

use super::Hysteresis;
use super::cpu::RecordSpectra;
use crate::design::DesignError;
use crate::design::newmark_hall::{Percentile, TB_S};
use crate::design::r_mu_t::newmark_hall_tc_s;
use crate::output::inelastic_csv::InelasticTable;
use crate::record::Record;
use crate::record::ground::ground_peaks;
use crate::stats::{Summary, summarize};
use crate::units::G_MPS2;

/// One (damping, period, target μ) of the suite.
#[derive(Debug, Clone, PartialEq)]
pub struct InelasticSuiteRow {
    pub damping: f64,
    pub period_s: f64,
    pub target_ductility: f64,
    /// Records with this oscillator and target.
    pub records: usize,
    /// Ry = 1/f̄y over the records that reached μ (`count` of them); `None` if none did.
    pub r_y: Option<Summary>,
    /// Ay/g = fy/(m·g) over the same records.
    pub ay_g: Option<Summary>,
}

impl InelasticSuiteRow {
    /// Records that reached the target μ above the scan's floor.
    pub fn reached(&self) -> usize {
        self.r_y.map_or(0, |s| s.count)
    }
}

/// The statistics of a run's constant-ductility spectra over its records.
#[derive(Debug, Clone, PartialEq)]
pub struct InelasticSuite {
    pub hysteresis: Hysteresis,
    /// Records summarized.
    pub records: usize,
    /// Damping in order of first appearance, then period ascending, then target μ in the
    /// order given.
    pub rows: Vec<InelasticSuiteRow>,
    /// Tc (s) of the Newmark–Hall comparison per damping, where there is one.
    pub newmark_hall_tc_s: Vec<(f64, f64)>,
}

impl InelasticSuite {
    /// The damping ratios, in row order.
    pub fn dampings(&self) -> Vec<f64> {
        first_appearances(self.rows.iter().map(|r| r.damping))
    }

    /// The target ductilities, in row order.
    pub fn targets(&self) -> Vec<f64> {
        first_appearances(self.rows.iter().map(|r| r.target_ductility))
    }

    /// The rows of one damping and target, period ascending.
    pub fn series(&self, damping: f64, target: f64) -> Vec<&InelasticSuiteRow> {
        self.rows
            .iter()
            .filter(|r| r.damping == damping && r.target_ductility == target)
            .collect()
    }

    /// Tc (s) of the Newmark–Hall comparison at `damping`, if there is one.
    pub fn tc_s(&self, damping: f64) -> Option<f64> {
        self.newmark_hall_tc_s
            .iter()
            .find(|(d, _)| *d == damping)
            .map(|&(_, t)| t)
    }
}

fn first_appearances(values: impl Iterator<Item = f64>) -> Vec<f64> {
    let mut v: Vec<f64> = Vec::new();
    for x in values {
        if !v.contains(&x) {
            v.push(x);
        }
    }
    v
}

/// Summarize the constant-ductility points of `spectra` over its records (module notes).
/// Constant-strength points are not summarized.
pub fn inelastic_suite(hysteresis: Hysteresis, spectra: &[RecordSpectra]) -> InelasticSuite {
    let points = spectra.iter().flat_map(|rec| {
        rec.oscillators.iter().flat_map(|osc| {
            osc.ductility.iter().map(|p| SuitePoint {
                damping: osc.damping,
                period_s: osc.period_s,
                target_ductility: p.target_ductility,
                fy_norm: p.fy_norm,
                ay_g: p.fy_mps2 / G_MPS2,
            })
        })
    });
    summarize_points(hysteresis, spectra.len(), points)
}

/// [`inelastic_suite`] of an inelastic.csv read back (`quakespec suite RUN/inelastic.csv`):
/// the same numbers, since the file holds f̄y and Ay/g to their round-trip digits.
/// `records` counts the record ids the file names (a record of zeros has no rows there).
pub fn inelastic_suite_of_table(table: &InelasticTable) -> InelasticSuite {
    let mut ids: Vec<&str> = table.rows.iter().map(|r| r.record.as_str()).collect();
    ids.sort_unstable();
    ids.dedup();
    let points = table.rows.iter().filter_map(|r| {
        r.target_ductility.map(|target_ductility| SuitePoint {
            damping: r.damping,
            period_s: r.period_s,
            target_ductility,
            fy_norm: r.fy_norm,
            ay_g: r.ay_g,
        })
    });
    summarize_points(table.hysteresis, ids.len(), points)
}

/// One record's constant-ductility point, as the statistics take it.
struct SuitePoint {
    damping: f64,
    period_s: f64,
    target_ductility: f64,
    /// NaN where μ was not reached above the scan's floor.
    fy_norm: f64,
    ay_g: f64,
}

fn summarize_points(
    hysteresis: Hysteresis,
    records: usize,
    points: impl Iterator<Item = SuitePoint>,
) -> InelasticSuite {
    // (damping, period, target) → (records, Ry of those that reached μ, Ay/g of them).
    type Key = (u64, u64, u64);
    let mut order: Vec<(f64, f64, f64)> = Vec::new();
    let mut groups: HashMap<Key, (usize, Vec<f64>, Vec<f64>)> = HashMap::new();
    for p in points {
        let key = (
            p.damping.to_bits(),
            p.period_s.to_bits(),
            p.target_ductility.to_bits(),
        );
        let g = groups.entry(key).or_insert_with(|| {
            order.push((p.damping, p.period_s, p.target_ductility));
            (0, Vec::new(), Vec::new())
        });
        g.0 += 1;
        if p.fy_norm.is_finite() && p.fy_norm > 0.0 {
            g.1.push(1.0 / p.fy_norm);
            g.2.push(p.ay_g);
        }
    }
    let dampings = first_appearances(order.iter().map(|k| k.0));
    let targets = first_appearances(order.iter().map(|k| k.2));
    let rank = |v: &[f64], x: f64| v.iter().position(|&y| y == x).unwrap_or(usize::MAX);
    order.sort_by(|a, b| {
        rank(&dampings, a.0)
            .cmp(&rank(&dampings, b.0))
            .then(a.1.total_cmp(&b.1))
            .then(rank(&targets, a.2).cmp(&rank(&targets, b.2)))
    });
    let rows = order
        .into_iter()
        .map(|(damping, period_s, target_ductility)| {
            let (records, ry, ay) = &groups[&(
                damping.to_bits(),
                period_s.to_bits(),
                target_ductility.to_bits(),
            )];
            InelasticSuiteRow {
                damping,
                period_s,
                target_ductility,
                records: *records,
                r_y: summarize(ry),
                ay_g: summarize(ay),
            }
        })
        .collect();
    InelasticSuite {
        hysteresis,
        records,
        rows,
        newmark_hall_tc_s: Vec::new(),
    }
}

/// Where Tc of the Newmark–Hall R–μ–T comparison comes from.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum TcChoice {
    /// Given by the user, s (every damping).
    Given(f64),
    /// The Newmark–Hall elastic design spectrum's Tc (median factors, at each damping) for
    /// this PGA and PGV: [`suite_ground_motion`] gives the suite's.
    GroundMotion { pga_g: f64, pgv_mps: f64 },
}

/// The suite's median (geometric mean over the records) PGA, g, and PGV, m/s (PGV
/// integrated exactly from the piecewise-linear record, from rest, as `records.csv` has
/// it: [`ground_peaks`]). `None` for no records or a record of zeros.
pub fn suite_ground_motion(records: &[Record]) -> Option<(f64, f64)> {
    let pga: Vec<f64> = records.iter().map(|r| r.pga_mps2() / G_MPS2).collect();
    let pgv: Vec<f64> = records
        .iter()
        .map(|r| ground_peaks(&r.accel_mps2, r.dt_s).0)
        .collect();
    suite_ground_motion_of(&pga, &pgv)
}

/// [`suite_ground_motion`] of the records' PGA (g) and PGV (m/s) as given (records.csv's
/// columns, for a suite read back from a run folder).
pub fn suite_ground_motion_of(pga_g: &[f64], pgv_mps: &[f64]) -> Option<(f64, f64)> {
    Some((summarize(pga_g)?.geomean?, summarize(pgv_mps)?.geomean?))
}

/// Tc (s) at `damping` for `choice`: a given Tc must exceed Tb = 1/8 s (the relation's
/// plateau starts there); a ground motion's is [`newmark_hall_tc_s`] with the median
/// factors, which refuses a damping outside (0, 20 %].
pub fn tc_for(choice: TcChoice, damping: f64) -> Result<f64, DesignError> {
    match choice {
        TcChoice::Given(t) => {
            if t.is_finite() && t > TB_S {
                Ok(t)
            } else {
                Err(DesignError::Parameter(format!(
                    "--tc {t}: Tc must be a period in seconds above Tb = 1/8 s (the corner of the design spectrum's velocity branch, e.g. 0.5)"
                )))
            }
        }
        TcChoice::GroundMotion { pga_g, pgv_mps } => {
            newmark_hall_tc_s(pga_g, pgv_mps, damping, Percentile::Median)
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::inelastic::spectrum::{DuctilityPoint, OscillatorSpectra};

    fn point(target: f64, fy_norm: f64, f0: f64) -> DuctilityPoint {
        DuctilityPoint {
            target_ductility: target,
            fy_norm,
            fy_mps2: fy_norm * f0,
            uy_m: f64::NAN,
            um_m: f64::NAN,
            ductility: target,
            multiple_solutions: false,
            ill_conditioned: false,
        }
    }

    fn record(id: &str, f0: f64, points: [(f64, f64); 2]) -> RecordSpectra {
        RecordSpectra {
            record_id: id.into(),
            oscillators: vec![OscillatorSpectra {
                period_s: 1.0,
                damping: 0.05,
                u0_m: f0 / (2.0 * std::f64::consts::PI).powi(2),
                f0_mps2: f0,
                ductility: points.iter().map(|&(m, f)| point(m, f, f0)).collect(),
                strength: Vec::new(),
                system_steps: 0,
            }],
        }
    }

    #[test]
    fn medians_by_hand() {
        // μ = 2: f̄y = 1/2, 1/8, 1/4 → Ry = 2, 8, 4: geomean (2·8·4)^(1/3) = 4, type-7
        // p50 = 4, mean 14/3, σ_ln = ln 2 (ln Ry = ln4 ∓ ln2, ln4: sample sd of
        // {−1, 1, 0}·ln 2 is ln 2). Ay/g = f̄y·f0/g with f0 = g, 2g, 4g → 0.5, 0.25, 1:
        // geomean (0.125)^(1/3) = 0.5.
        // μ = 4: one record misses (NaN), the others give Ry = 3 and 12: geomean 6.
        let g = G_MPS2;
        let spectra = [
            record("a", g, [(2.0, 0.5), (4.0, 1.0 / 3.0)]),
            record("b", 2.0 * g, [(2.0, 0.125), (4.0, f64::NAN)]),
            record("c", 4.0 * g, [(2.0, 0.25), (4.0, 1.0 / 12.0)]),
        ];
        let suite = inelastic_suite(Hysteresis::Epp, &spectra);
        assert_eq!(suite.records, 3);
        assert_eq!(suite.rows.len(), 2);
        assert_eq!(suite.targets(), vec![2.0, 4.0]);
        assert_eq!(suite.dampings(), vec![0.05]);
        let close = |what: &str, got: f64, want: f64| {
            assert!(
                (got - want).abs() <= 1e-12 * want.abs(),
                "{what}: {got} vs hand {want}"
            );
        };
        let r2 = &suite.rows[0];
        assert_eq!((r2.target_ductility, r2.records, r2.reached()), (2.0, 3, 3));
        let ry = r2.r_y.unwrap();
        close("μ=2 geomean Ry", ry.geomean.unwrap(), 4.0);
        close("μ=2 p50 Ry", ry.p50, 4.0);
        close("μ=2 mean Ry", ry.mean, 14.0 / 3.0);
        close("μ=2 σ_ln Ry", ry.sigma_ln.unwrap(), 2.0_f64.ln());
        close("μ=2 geomean Ay", r2.ay_g.unwrap().geomean.unwrap(), 0.5);
        let r4 = &suite.rows[1];
        assert_eq!((r4.records, r4.reached()), (3, 2));
        close("μ=4 geomean Ry", r4.r_y.unwrap().geomean.unwrap(), 6.0);
        // p16 of {3, 12}: 3 + 0.16·9 = 4.44.
        close("μ=4 p16 Ry", r4.r_y.unwrap().p16, 4.44);
        assert_eq!(suite.series(0.05, 4.0).len(), 1);
    }

    #[test]
    fn nobody_reaching_mu_leaves_no_statistics() {
        let spectra = [record("a", 1.0, [(2.0, f64::NAN), (8.0, f64::NAN)])];
        let suite = inelastic_suite(Hysteresis::Epp, &spectra);
        assert!(
            suite
                .rows
                .iter()
                .all(|r| r.reached() == 0 && r.r_y.is_none())
        );
    }

    #[test]
    fn tc_choices() {
        assert_eq!(tc_for(TcChoice::Given(0.5), 0.05).unwrap(), 0.5);
        let e = tc_for(TcChoice::Given(0.1), 0.05).unwrap_err().to_string();
        assert!(e.contains("--tc 0.1") && e.contains("1/8 s"), "{e}");
        // PGV/PGA = 0.1 s at 5 %: the median-factor Tc of design::r_mu_t's test.
        let tc = tc_for(
            TcChoice::GroundMotion {
                pga_g: 0.4,
                pgv_mps: 0.4 * G_MPS2 * 0.1,
            },
            0.05,
        )
        .unwrap();
        assert!((tc - 0.490_081).abs() < 1e-6, "{tc}");
    }
}
