//! Design spectra: code spectra tabulated on a period grid, and user targets read from a
//! `period_s,psa_g` file — the same type either way, so `suite` and `scale` take any of
//! them.
//!
//! - [`asce7`]: ASCE/SEI 7-16 §11.4.6 (same form as 7-10 §11.4.5), the two-parameter
//!   (SDS, SD1, TL) spectrum. Not ASCE 7-22's multi-period spectrum (§11.4.5.2 there).
//! - [`eurocode8`]: EN 1998-1:2004 §3.2.2.2, horizontal elastic spectrum, eq. 3.2–3.6.
//! - [`newmark_hall`]: Newmark & Hall (1982) elastic design spectrum with their
//!   amplification factors (as tabulated in Chopra, *Dynamics of Structures*, §6.9).
//! - [`r_mu_t`]: Newmark & Hall's R–μ–T relation, the strength reduction factor of an
//!   elastoplastic system against period and ductility (Chopra §7.10, eq. 7.10.2).
//! - [`target`]: the `period_s,psa_g` file every one of these is written as.
//!
//! Between tabulated periods a target is interpolated linearly in ln T – ln PSA (design
//! spectra are straight lines or power laws on log axes), and never extrapolated.

pub mod asce7;
pub mod eurocode8;
pub mod newmark_hall;
pub mod r_mu_t;
pub mod target;

use crate::output::OutputError;

/// A bad design parameter, a bad target file (`Output`: file, line and problem), or a
/// period the target does not cover.
#[derive(Debug, thiserror::Error)]
pub enum DesignError {
    #[error("{0}")]
    Parameter(String),
    #[error("{0}")]
    Span(String),
    #[error(transparent)]
    Output(#[from] OutputError),
}

/// A code spectrum as a function of period.
pub trait DesignCode {
    /// Pseudo-spectral acceleration, g, at `period_s` (≥ 0; 0 = PGA).
    fn psa_g(&self, period_s: f64) -> f64;
    /// What the spectrum is, with its parameters (legends, summaries).
    fn label(&self) -> String;
    /// The named corner periods, s, ascending.
    fn corner_periods_s(&self) -> Vec<(&'static str, f64)>;
    /// The longest period the code defines the spectrum for, if it stops somewhere.
    fn max_period_s(&self) -> Option<f64> {
        None
    }
}

/// PSA (g) on a period grid, periods strictly ascending. Period 0, if present, is PGA.
#[derive(Debug, Clone, PartialEq)]
pub struct DesignSpectrum {
    pub label: String,
    pub periods_s: Vec<f64>,
    pub psa_g: Vec<f64>,
}

impl DesignSpectrum {
    /// Check and build: equal lengths, periods finite, ≥ 0 and strictly ascending, PSA
    /// finite and > 0 (its logarithm is interpolated).
    pub fn new(
        label: impl Into<String>,
        periods_s: Vec<f64>,
        psa_g: Vec<f64>,
    ) -> Result<Self, DesignError> {
        let p = |m: String| Err(DesignError::Parameter(m));
        if periods_s.len() != psa_g.len() {
            return p(format!(
                "{} periods but {} PSA values",
                periods_s.len(),
                psa_g.len()
            ));
        }
        if periods_s.is_empty() {
            return p("a design spectrum needs at least one period".into());
        }
        for (i, (&t, &a)) in periods_s.iter().zip(&psa_g).enumerate() {
            if !(t.is_finite() && t >= 0.0) {
                return p(format!("period {t} s: periods must be finite and >= 0"));
            }
            if i > 0 && t <= periods_s[i - 1] {
                return p(format!(
                    "periods must increase strictly: {t} s follows {} s",
                    periods_s[i - 1]
                ));
            }
            if !(a.is_finite() && a > 0.0) {
                return p(format!(
                    "PSA {a} g at {t} s: target ordinates must be finite and > 0"
                ));
            }
        }
        Ok(DesignSpectrum {
            label: label.into(),
            periods_s,
            psa_g,
        })
    }

    /// Tabulate a code spectrum on `periods_s` (sorted, duplicates dropped).
    pub fn tabulate(code: &dyn DesignCode, periods_s: &[f64]) -> Result<Self, DesignError> {
        let mut t = periods_s.to_vec();
        t.sort_by(f64::total_cmp);
        t.dedup();
        if let (Some(max), Some(&last)) = (code.max_period_s(), t.last())
            && last > max
        {
            return Err(DesignError::Parameter(format!(
                "{} is defined only up to T = {max} s, but the period grid reaches {last} s: give --periods within 0..{max} s",
                code.label()
            )));
        }
        let psa = t.iter().map(|&x| code.psa_g(x)).collect();
        DesignSpectrum::new(code.label(), t, psa)
    }

    /// The smallest and largest positive periods: the span log-log interpolation covers.
    pub fn positive_span_s(&self) -> Option<(f64, f64)> {
        let lo = *self.periods_s.iter().find(|&&t| t > 0.0)?;
        Some((lo, *self.periods_s.last()?))
    }

    /// Refuse a period range the target does not cover (no extrapolation).
    pub fn check_covers(&self, min_s: f64, max_s: f64) -> Result<(), DesignError> {
        match self.positive_span_s() {
            Some((lo, hi)) if lo <= min_s && max_s <= hi => Ok(()),
            Some((lo, hi)) => {
                let what = if min_s == max_s {
                    format!("period {min_s} s is outside")
                } else {
                    format!("the range {min_s}–{max_s} s is not inside")
                };
                Err(DesignError::Span(format!(
                    "{what} the target's periods ({lo}–{hi} s): targets are not extrapolated; give periods inside them or a target on a wider period grid"
                )))
            }
            None => Err(DesignError::Span(
                "the target has no period > 0 to interpolate between".into(),
            )),
        }
    }

    /// PSA (g) at `period_s`: exact at a tabulated period, else linear in ln T – ln PSA
    /// between the two neighbours. T = 0 only where the target tabulates it.
    pub fn psa_g_at(&self, period_s: f64) -> Result<f64, DesignError> {
        if period_s == 0.0 {
            return match self.periods_s.first() {
                Some(&0.0) => Ok(self.psa_g[0]),
                _ => Err(DesignError::Span(
                    "the target has no T = 0 (PGA) ordinate".into(),
                )),
            };
        }
        self.check_covers(period_s, period_s)?;
        let i = self.periods_s.partition_point(|&t| t < period_s);
        if self.periods_s[i] == period_s {
            return Ok(self.psa_g[i]);
        }
        let (t0, t1) = (self.periods_s[i - 1], self.periods_s[i]);
        let (a0, a1) = (self.psa_g[i - 1], self.psa_g[i]);
        let w = (period_s / t0).ln() / (t1 / t0).ln();
        Ok((a0.ln() + w * (a1 / a0).ln()).exp())
    }

    /// The same target on another period grid (sorted, duplicates dropped).
    pub fn resample(&self, periods_s: &[f64]) -> Result<Self, DesignError> {
        let mut t = periods_s.to_vec();
        t.sort_by(f64::total_cmp);
        t.dedup();
        let psa = t
            .iter()
            .map(|&x| self.psa_g_at(x))
            .collect::<Result<Vec<_>, _>>()?;
        DesignSpectrum::new(self.label.clone(), t, psa)
    }
}

/// Check a design parameter is finite and > 0.
pub(crate) fn positive(name: &str, value: f64, hint: &str) -> Result<f64, DesignError> {
    if value.is_finite() && value > 0.0 {
        Ok(value)
    } else {
        Err(DesignError::Parameter(format!(
            "{name} = {value} is not allowed: it must be a positive number ({hint})"
        )))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn log_log_interpolation_is_exact_on_power_laws() {
        // PSA = 0.6/T between 1 and 4 s (ASCE 7's velocity branch): a straight line on
        // log axes, so interpolation at 2 s from the ends gives 0.3 exactly (to rounding).
        let s = DesignSpectrum::new("x", vec![0.0, 1.0, 4.0], vec![0.4, 0.6, 0.15]).unwrap();
        assert!((s.psa_g_at(2.0).unwrap() - 0.3).abs() < 1e-15);
        assert_eq!(s.psa_g_at(4.0).unwrap(), 0.15);
        assert_eq!(s.psa_g_at(0.0).unwrap(), 0.4);
        assert_eq!(s.positive_span_s(), Some((1.0, 4.0)));
        // Outside the positive span: refused, not extrapolated (0 < T < 1 s included).
        let e = s.psa_g_at(5.0).unwrap_err().to_string();
        assert!(e.contains("not extrapolated"), "{e}");
        assert!(s.psa_g_at(0.5).is_err());
        assert!(s.check_covers(1.0, 4.0).is_ok());
        let r = s.resample(&[4.0, 2.0, 2.0]).unwrap();
        assert_eq!(r.periods_s, vec![2.0, 4.0]);
    }

    #[test]
    fn bad_tables_are_refused() {
        assert!(DesignSpectrum::new("x", vec![1.0, 1.0], vec![1.0, 1.0]).is_err());
        assert!(DesignSpectrum::new("x", vec![1.0, 2.0], vec![1.0, 0.0]).is_err());
        assert!(DesignSpectrum::new("x", vec![-1.0], vec![1.0]).is_err());
        assert!(DesignSpectrum::new("x", vec![], vec![]).is_err());
        let no_pga = DesignSpectrum::new("x", vec![0.1, 1.0], vec![1.0, 1.0]).unwrap();
        assert!(no_pga.psa_g_at(0.0).is_err());
    }
}
