//! Newmark & Hall (1982), *Earthquake Spectra and Design*, EERI monograph: the elastic
//! design spectrum built from peak ground acceleration, velocity and displacement and
//! their amplification factors, in the form of Chopra, *Dynamics of Structures*, §6.9
//! (Table 6.9.1 for the factors, Fig. 6.9.3 for the construction).
//!
//! Amplification factors, ζ in percent (Chopra Table 6.9.1, after Newmark & Hall 1982):
//! - median (50th percentile): αA = 3.21 − 0.68 ln ζ, αV = 2.31 − 0.41 ln ζ,
//!   αD = 1.82 − 0.27 ln ζ;
//! - 84.1th percentile: αA = 4.38 − 1.04 ln ζ, αV = 3.38 − 0.67 ln ζ,
//!   αD = 2.73 − 0.45 ln ζ.
//!
//! Construction on tripartite (log) axes (Chopra Fig. 6.9.3):
//! - T ≤ Ta = 1/33 s: PSA = PGA;
//! - Ta..Tb (Tb = 1/8 s): straight line (in log–log) from PGA up to αA·PGA;
//! - Tb..Tc: PSA = αA·PGA;
//! - Tc..Td: PSV = αV·PGV, PSA = (2π/T)·αV·PGV; Tc = 2π·αV·PGV/(αA·PGA) where they meet;
//! - Td..Te (Te = 10 s): SD = αD·PGD, PSA = (2π/T)²·αD·PGD; Td = 2π·αD·PGD/(αV·PGV);
//! - Te..Tf (Tf = 33 s): straight line (log–log) from αD·PGD down to PGD;
//! - T ≥ Tf: SD = PGD.
//!
//! PGV and PGD default to the ratios Chopra §6.9 gives for firm ground after Newmark &
//! Hall: PGV/PGA = 48 in/s per g and PGA·PGD/PGV² = 6 (PGV = 48 in/s, PGD ≈ 36 in for
//! PGA = 1 g; here PGD = 6·PGV²/PGA unrounded, 35.805 in at 1 g).

use std::f64::consts::PI;
use std::fmt;
use std::str::FromStr;

use super::{DesignCode, DesignError, positive};
use crate::units::G_MPS2;

/// Ta, s: below it the spectrum is PGA (Chopra Fig. 6.9.3).
pub const TA_S: f64 = 1.0 / 33.0;
/// Tb, s: start of the constant-acceleration branch.
pub const TB_S: f64 = 1.0 / 8.0;
/// Te, s: end of the constant-displacement branch.
pub const TE_S: f64 = 10.0;
/// Tf, s: beyond it SD = PGD.
pub const TF_S: f64 = 33.0;

/// Firm-ground PGV/PGA: 48 in/s per g, as seconds (m/s per m/s²).
pub const FIRM_PGV_PER_PGA_S: f64 = 48.0 * 0.0254 / G_MPS2;
/// Firm-ground PGA·PGD/PGV², dimensionless.
pub const FIRM_PGA_PGD_PER_PGV2: f64 = 6.0;

/// The non-exceedance level of the amplification factors.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Percentile {
    /// 50th percentile.
    Median,
    /// 84.1th percentile (median + one lognormal σ).
    P84,
}

impl FromStr for Percentile {
    type Err = DesignError;
    fn from_str(s: &str) -> Result<Self, Self::Err> {
        match s.trim() {
            "50" | "median" => Ok(Percentile::Median),
            "84" | "84.1" => Ok(Percentile::P84),
            other => Err(DesignError::Parameter(format!(
                "percentile '{other}': Newmark & Hall give factors for the 50th and 84.1th percentiles; give 50 or 84"
            ))),
        }
    }
}

impl fmt::Display for Percentile {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(match self {
            Percentile::Median => "50th",
            Percentile::P84 => "84.1th",
        })
    }
}

/// αA, αV, αD.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct AmplificationFactors {
    pub alpha_a: f64,
    pub alpha_v: f64,
    pub alpha_d: f64,
}

/// The largest damping ratio the factors are used for: Chopra Table 6.9.2 tabulates them
/// to 20 %, and beyond it αA (median) falls toward 1 — the fit is not meant for it.
pub const MAX_DAMPING: f64 = 0.20;

/// Newmark & Hall (1982) amplification factors (Chopra Table 6.9.1); `damping` a ratio.
pub fn amplification_factors(damping: f64, level: Percentile) -> AmplificationFactors {
    let l = (100.0 * damping).ln();
    let (a, v, d) = match level {
        Percentile::Median => (3.21 - 0.68 * l, 2.31 - 0.41 * l, 1.82 - 0.27 * l),
        Percentile::P84 => (4.38 - 1.04 * l, 3.38 - 0.67 * l, 2.73 - 0.45 * l),
    };
    AmplificationFactors {
        alpha_a: a,
        alpha_v: v,
        alpha_d: d,
    }
}

/// The Newmark–Hall elastic design spectrum, SI inside.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct NewmarkHall {
    pub pga_g: f64,
    pub pgv_mps: f64,
    pub pgd_m: f64,
    pub damping: f64,
    pub level: Percentile,
    pub factors: AmplificationFactors,
}

impl NewmarkHall {
    /// PGV and PGD default to the firm-ground ratios (module notes) when `None`.
    pub fn new(
        pga_g: f64,
        pgv_mps: Option<f64>,
        pgd_m: Option<f64>,
        damping: f64,
        level: Percentile,
    ) -> Result<Self, DesignError> {
        positive("PGA", pga_g, "the peak ground acceleration in g, e.g. 0.5")?;
        let pga_mps2 = pga_g * G_MPS2;
        let pgv_mps = match pgv_mps {
            Some(v) => positive(
                "PGV",
                v,
                "the peak ground velocity in the length unit per second",
            )?,
            None => FIRM_PGV_PER_PGA_S * pga_mps2,
        };
        let pgd_m = match pgd_m {
            Some(d) => positive("PGD", d, "the peak ground displacement in the length unit")?,
            None => FIRM_PGA_PGD_PER_PGV2 * pgv_mps * pgv_mps / pga_mps2,
        };
        if !(damping.is_finite() && damping > 0.0 && damping <= MAX_DAMPING) {
            return Err(DesignError::Parameter(format!(
                "damping = {damping} is not allowed: the Newmark-Hall factors take 0 < damping <= {MAX_DAMPING} (a ratio: 0.05 for 5 %)"
            )));
        }
        let nh = NewmarkHall {
            pga_g,
            pgv_mps,
            pgd_m,
            damping,
            level,
            factors: amplification_factors(damping, level),
        };
        let (tc, td) = (nh.tc_s(), nh.td_s());
        if !(TB_S < tc && tc < td && td < TE_S) {
            return Err(DesignError::Parameter(format!(
                "PGA = {pga_g} g, PGV = {pgv_mps} m/s, PGD = {pgd_m} m put the corner periods at Tc = {tc:.4} s, Td = {td:.4} s; the construction needs 1/8 s < Tc < Td < 10 s (check --pgv, --pgd and --length-unit)"
            )));
        }
        Ok(nh)
    }

    fn pga_mps2(&self) -> f64 {
        self.pga_g * G_MPS2
    }

    /// Tc, s: where αA·PGA meets (2π/T)·αV·PGV.
    pub fn tc_s(&self) -> f64 {
        2.0 * PI * self.factors.alpha_v * self.pgv_mps / (self.factors.alpha_a * self.pga_mps2())
    }

    /// Td, s: where (2π/T)·αV·PGV meets (2π/T)²·αD·PGD.
    pub fn td_s(&self) -> f64 {
        2.0 * PI * self.factors.alpha_d * self.pgd_m / (self.factors.alpha_v * self.pgv_mps)
    }

    fn psa_mps2(&self, t: f64) -> f64 {
        let f = self.factors;
        let a = self.pga_mps2();
        let w = |t: f64| 2.0 * PI / t;
        // Log–log straight line through (t0, y0) and (t1, y1).
        let loglog = |t0: f64, y0: f64, t1: f64, y1: f64| {
            (y0.ln() + (t / t0).ln() / (t1 / t0).ln() * (y1 / y0).ln()).exp()
        };
        if t <= TA_S {
            a
        } else if t < TB_S {
            loglog(TA_S, a, TB_S, f.alpha_a * a)
        } else if t <= self.tc_s() {
            f.alpha_a * a
        } else if t <= self.td_s() {
            w(t) * f.alpha_v * self.pgv_mps
        } else if t <= TE_S {
            w(t).powi(2) * f.alpha_d * self.pgd_m
        } else if t < TF_S {
            loglog(
                TE_S,
                w(TE_S).powi(2) * f.alpha_d * self.pgd_m,
                TF_S,
                w(TF_S).powi(2) * self.pgd_m,
            )
        } else {
            w(t).powi(2) * self.pgd_m
        }
    }
}

impl DesignCode for NewmarkHall {
    fn psa_g(&self, period_s: f64) -> f64 {
        self.psa_mps2(period_s) / G_MPS2
    }

    fn label(&self) -> String {
        format!(
            "Newmark-Hall (1982) {} percentile, PGA = {} g, PGV = {:.4} m/s, PGD = {:.4} m, ζ = {} %",
            self.level,
            self.pga_g,
            self.pgv_mps,
            self.pgd_m,
            100.0 * self.damping
        )
    }

    fn corner_periods_s(&self) -> Vec<(&'static str, f64)> {
        vec![
            ("Ta", TA_S),
            ("Tb", TB_S),
            ("Tc", self.tc_s()),
            ("Td", self.td_s()),
            ("Te", TE_S),
            ("Tf", TF_S),
        ]
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn factors_reproduce_the_published_table() {
        // Chopra Table 6.9.2 (Newmark & Hall 1982), two decimals as printed:
        // damping %: (median αA, αV, αD), (84.1th αA, αV, αD).
        let table = [
            (1.0, [3.21, 2.31, 1.82], [4.38, 3.38, 2.73]),
            (2.0, [2.74, 2.03, 1.63], [3.66, 2.92, 2.42]),
            (5.0, [2.12, 1.65, 1.39], [2.71, 2.30, 2.01]),
            (10.0, [1.64, 1.37, 1.20], [1.99, 1.84, 1.69]),
            (20.0, [1.17, 1.08, 1.01], [1.26, 1.37, 1.38]),
        ];
        for (z, med, p84) in table {
            for (level, want) in [(Percentile::Median, med), (Percentile::P84, p84)] {
                let f = amplification_factors(z / 100.0, level);
                for (got, want) in [f.alpha_a, f.alpha_v, f.alpha_d].into_iter().zip(want) {
                    // Printed to two decimals: the formula must round to the entry.
                    assert!(
                        (got - want).abs() <= 0.005 + 1e-12,
                        "{z} % {level}: {got} vs {want}"
                    );
                }
            }
        }
    }

    #[test]
    fn spectrum_by_hand_84th_5_percent_1g() {
        // PGA = 1 g, firm-ground defaults: PGV = 48 in/s = 1.2192 m/s,
        // PGD = 6·1.2192²/9.80665 = 0.909453 m (35.805 in).
        // 84.1th, 5 %: αA = 4.38 − 1.04 ln5 = 2.70618, αV = 3.38 − 0.67 ln5 = 2.30168,
        // αD = 2.73 − 0.45 ln5 = 2.00575.
        // Tc = 2π·2.30168·1.2192/(2.70618·9.80665) = 0.664387 s;
        // Td = 2π·2.00575·0.909453/(2.30168·1.2192) = 4.08431 s.
        // PSA: 1 g below 1/33 s; 2.70618 g on Tb..Tc; at 1 s (2π/1)·2.30168·1.2192/g
        // = 1.79795 g; at Te = 10 s (2π/10)²·2.00575·0.909453/g = 0.073434 g; at
        // Tf = 33 s (2π/33)²·0.909453/g = 0.0033620 g.
        let nh = NewmarkHall::new(1.0, None, None, 0.05, Percentile::P84).unwrap();
        assert!((nh.pgv_mps - 1.2192).abs() < 1e-12);
        assert!((nh.pgd_m - 0.909453).abs() < 1e-6);
        assert!((nh.tc_s() - 0.664387).abs() < 1e-6, "{}", nh.tc_s());
        assert!((nh.td_s() - 4.08431).abs() < 1e-5, "{}", nh.td_s());
        let close = |t: f64, want: f64, tol: f64| {
            let got = nh.psa_g(t);
            assert!(
                (got - want).abs() <= tol * want,
                "PSA({t}) = {got} not {want}"
            );
        };
        close(0.0, 1.0, 1e-15);
        close(TA_S, 1.0, 1e-15);
        close(TB_S, 2.70618, 1e-5);
        close(0.4, 2.70618, 1e-5);
        close(1.0, 1.79795, 1e-5);
        close(TE_S, 0.073434, 1e-4);
        close(TF_S, 0.0033620, 1e-4);
        // Continuity at every corner.
        for (name, tc) in nh.corner_periods_s() {
            let (lo, hi) = (nh.psa_g(tc * (1.0 - 1e-10)), nh.psa_g(tc * (1.0 + 1e-10)));
            assert!(
                (lo - hi).abs() < 1e-8 * lo,
                "jump at {name} = {tc}: {lo} vs {hi}"
            );
        }
        // The ramp Ta..Tb is a straight line in log–log: the geometric middle period
        // gets the geometric mean ordinate √(1·αA).
        close((TA_S * TB_S).sqrt(), nh.factors.alpha_a.sqrt(), 1e-12);
    }

    #[test]
    fn bad_parameters() {
        assert!(NewmarkHall::new(-0.3, None, None, 0.05, Percentile::Median).is_err());
        assert!(NewmarkHall::new(0.3, None, None, 0.0, Percentile::Median).is_err());
        assert!(NewmarkHall::new(0.3, None, None, 0.3, Percentile::Median).is_err());
        // PGV far too small: Tc below 1/8 s.
        let e = NewmarkHall::new(1.0, Some(0.01), None, 0.05, Percentile::Median)
            .unwrap_err()
            .to_string();
        assert!(e.contains("Tc") && e.contains("--pgv"), "{e}");
        assert!("70".parse::<Percentile>().is_err());
        assert_eq!("84.1".parse::<Percentile>().unwrap(), Percentile::P84);
    }
}
