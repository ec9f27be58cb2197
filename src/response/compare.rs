//! Agreement of two sets of peaks (SD, SV, SA), or of any per-oscillator values, within a
//! relative tolerance: how one backend is checked against another (the GPU against the CPU,
//! the CPU against the reference) and a spectrum against a published one.
//!
//! Public, not test-only, so the unit tests in `src/`, the integration tests in `tests/`
//! and a library user checking a backend on their own records share one definition of
//! "agree"; a disagreement is a typed error that names the record, period, damping,
//! quantity and both values.

use std::fmt;

use super::{Peaks, RecordPeaks};
use crate::grid::{Oscillator, OscillatorGrid};
use crate::record::Record;

/// |got − want| / |want|; 0 when they are equal (both zero included), and huge when only
/// `want` is zero, so a value that should be exactly zero must be.
pub fn relative_difference(got: f64, want: f64) -> f64 {
    if got == want {
        0.0
    } else {
        (got - want).abs() / want.abs().max(f64::MIN_POSITIVE)
    }
}

/// One value to compare.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Value {
    pub oscillator: Oscillator,
    /// "SD", "SV", "SA", "PSA", ...
    pub quantity: &'static str,
    /// Unit of `got` and `want`, for the message: "m", "m/s", "m/s²", "g".
    pub unit: &'static str,
    pub got: f64,
    pub want: f64,
    /// Largest relative difference allowed.
    pub tolerance: f64,
}

impl Value {
    /// `got` against `want`, to agree exactly unless [`Value::within`] allows more.
    pub fn new(
        oscillator: Oscillator,
        quantity: &'static str,
        unit: &'static str,
        got: f64,
        want: f64,
    ) -> Self {
        Value {
            oscillator,
            quantity,
            unit,
            got,
            want,
            tolerance: 0.0,
        }
    }

    /// The largest relative difference allowed.
    pub fn within(self, tolerance: f64) -> Self {
        Value { tolerance, ..self }
    }
}

/// Two sets that do not agree.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum Disagreement {
    #[error("{label}: {what}: {got} against {want}")]
    Count {
        label: String,
        /// "records", or "oscillators of record X".
        what: String,
        got: usize,
        want: usize,
    },
    #[error(transparent)]
    Value(Box<Mismatch>),
}

/// A value past its tolerance, and where.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error(
    "{label}: record {record}, T = {period_s} s, damping {damping}: {quantity} {got:e} {unit} \
     vs {want:e} {unit} (relative {relative:.3e} > {tolerance:e})"
)]
pub struct Mismatch {
    pub label: String,
    pub record: String,
    pub period_s: f64,
    pub damping: f64,
    pub quantity: &'static str,
    pub unit: &'static str,
    pub got: f64,
    pub want: f64,
    pub relative: f64,
    pub tolerance: f64,
}

/// The largest relative difference seen per quantity, in the order quantities first came.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Worst(Vec<(&'static str, f64)>);

impl Worst {
    /// The largest relative difference of `quantity`; 0 if it was not compared.
    pub fn of(&self, quantity: &str) -> f64 {
        self.0
            .iter()
            .find(|(q, _)| *q == quantity)
            .map_or(0.0, |&(_, r)| r)
    }

    /// The largest relative difference of any quantity.
    pub fn max(&self) -> f64 {
        self.0.iter().fold(0.0, |m, &(_, r)| m.max(r))
    }

    fn note(&mut self, quantity: &'static str, relative: f64) {
        match self.0.iter_mut().find(|(q, _)| *q == quantity) {
            Some((_, r)) => *r = r.max(relative),
            None => self.0.push((quantity, relative)),
        }
    }

    fn merge(&mut self, other: &Worst) {
        for &(q, r) in &other.0 {
            self.note(q, r);
        }
    }
}

impl fmt::Display for Worst {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let parts: Vec<String> = self.0.iter().map(|(q, r)| format!("{q} {r:.2e}")).collect();
        write!(f, "max relative difference {}", parts.join(", "))
    }
}

/// Compares every value of one record; the first past its tolerance is the error.
pub fn values(
    label: &str,
    record: &str,
    values: impl IntoIterator<Item = Value>,
) -> Result<Worst, Disagreement> {
    let mut worst = Worst::default();
    for v in values {
        let relative = relative_difference(v.got, v.want);
        if relative.is_nan() || relative > v.tolerance {
            return Err(Disagreement::Value(Box::new(Mismatch {
                label: label.to_string(),
                record: record.to_string(),
                period_s: v.oscillator.period_s,
                damping: v.oscillator.damping,
                quantity: v.quantity,
                unit: v.unit,
                got: v.got,
                want: v.want,
                relative,
                tolerance: v.tolerance,
            })));
        }
        worst.note(v.quantity, relative);
    }
    Ok(worst)
}

/// SD, SV and SA of one record's peaks over `grid` (grid order), within `tolerance`.
pub fn peaks(
    label: &str,
    record: &str,
    grid: &OscillatorGrid,
    got: &[Peaks],
    want: &[Peaks],
    tolerance: f64,
) -> Result<Worst, Disagreement> {
    for (what, n) in [("got", got.len()), ("want", want.len())] {
        if n != grid.len() {
            return Err(Disagreement::Count {
                label: label.to_string(),
                what: format!("oscillators of record {record} ({what}) against the grid's"),
                got: n,
                want: grid.len(),
            });
        }
    }
    let all = got.iter().zip(want).enumerate().flat_map(|(i, (g, w))| {
        let oscillator = grid.oscillator(i);
        [
            ("SD", "m", g.sd_m, w.sd_m),
            ("SV", "m/s", g.sv_mps, w.sv_mps),
            ("SA", "m/s²", g.sa_mps2, w.sa_mps2),
        ]
        .map(|(quantity, unit, got, want)| {
            Value::new(oscillator, quantity, unit, got, want).within(tolerance)
        })
    });
    values(label, record, all)
}

/// [`peaks`] for every record of a batch.
pub fn batches(
    label: &str,
    records: &[Record],
    grid: &OscillatorGrid,
    got: &[RecordPeaks],
    want: &[RecordPeaks],
    tolerance: f64,
) -> Result<Worst, Disagreement> {
    for n in [got.len(), want.len()] {
        if n != records.len() {
            return Err(Disagreement::Count {
                label: label.to_string(),
                what: "records with peaks against records".into(),
                got: n,
                want: records.len(),
            });
        }
    }
    let mut worst = Worst::default();
    for ((r, g), w) in records.iter().zip(got).zip(want) {
        worst.merge(&peaks(label, &r.id, grid, g, w, tolerance)?);
    }
    Ok(worst)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn grid() -> OscillatorGrid {
        OscillatorGrid::new(vec![0.0, 0.5, 2.0], vec![0.05]).unwrap()
    }

    fn p(sd_m: f64, sv_mps: f64, sa_mps2: f64) -> Peaks {
        Peaks {
            sd_m,
            sv_mps,
            sa_mps2,
        }
    }

    #[test]
    fn relative_difference_is_zero_only_when_equal() {
        assert_eq!(relative_difference(0.0, 0.0), 0.0);
        assert_eq!(relative_difference(1.5, 1.5), 0.0);
        assert_eq!(relative_difference(1.01, 1.0), 0.010000000000000009);
        assert_eq!(relative_difference(-2.0, 2.0), 2.0);
        assert!(relative_difference(1e-300, 0.0) > 1e6);
        assert!(relative_difference(f64::NAN, 1.0).is_nan());
    }

    /// The first value past the tolerance is named with its record, oscillator, quantity,
    /// unit and both values; the worst differences are kept per quantity.
    #[test]
    fn names_the_first_disagreement_and_keeps_the_worst() {
        let want = [p(0.0, 0.0, 3.0), p(0.1, 0.2, 4.0), p(0.5, 0.3, 1.0)];
        let close = [p(0.0, 0.0, 3.0), p(0.1001, 0.2, 4.0), p(0.5, 0.3, 1.0002)];
        let w = peaks("t", "rec-1", &grid(), &close, &want, 1e-3).unwrap();
        assert!((w.of("SD") - 1e-3).abs() < 1e-12, "{w:?}");
        assert_eq!(w.of("SV"), 0.0);
        assert!((w.of("SA") - 2e-4).abs() < 1e-12, "{w:?}");
        assert_eq!(w.max(), w.of("SD"));
        assert!(
            w.to_string()
                .starts_with("max relative difference SD 1.00e-3, SV 0.00e0")
        );

        let e = peaks("gpu vs cpu", "rec-1", &grid(), &close, &want, 5e-4).unwrap_err();
        assert_eq!(
            e.to_string(),
            "gpu vs cpu: record rec-1, T = 0.5 s, damping 0.05: SD 1.001e-1 m vs 1e-1 m \
             (relative 1.000e-3 > 5e-4)"
        );
    }

    #[test]
    fn nan_and_wrong_lengths_disagree() {
        let want = [p(0.0, 0.0, 3.0), p(0.1, 0.2, 4.0), p(0.5, 0.3, 1.0)];
        let mut nan = want;
        nan[2].sv_mps = f64::NAN;
        assert!(matches!(
            peaks("t", "r", &grid(), &nan, &want, 1.0),
            Err(Disagreement::Value(m)) if m.quantity == "SV"
        ));
        assert!(matches!(
            peaks("t", "r", &grid(), &want[..2], &want[..2], 1.0),
            Err(Disagreement::Count {
                got: 2,
                want: 3,
                ..
            })
        ));
        let rec = crate::bench::Workload {
            records: 1,
            samples: 10,
            ..Default::default()
        }
        .records();
        let e = batches("t", &rec, &grid(), &[], &[want.to_vec()], 1.0).unwrap_err();
        assert!(
            matches!(
                e,
                Disagreement::Count {
                    got: 0,
                    want: 1,
                    ..
                }
            ),
            "{e}"
        );
    }
}
