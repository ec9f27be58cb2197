//! The Newmark–Hall R–μ–T relation: the strength reduction factor Ry an elastoplastic
//! system of ductility μ may be designed for, against its period Tn (Newmark & Hall
//! 1982, *Earthquake Spectra and Design*, EERI; in the form of Chopra, *Dynamics of
//! Structures*, 5th ed., §7.10, eq. 7.10.2 and Fig. 7.10.2):
//!
//! ```text
//! Ry = 1                   Tn < Ta
//! Ry = (2μ − 1)^(β/2)      Ta < Tn < Tb,   β = ln(Tn/Ta) / ln(Tb/Ta)
//! Ry = √(2μ − 1)           Tb < Tn < Tc'
//! Ry = μ·Tn/Tc             Tc' < Tn < Tc
//! Ry = μ                   Tn > Tc
//! ```
//!
//! with Ta = 1/33 s and Tb = 1/8 s (the corners of the elastic design spectrum,
//! [`super::newmark_hall`]), Tc the period where its acceleration- and velocity-sensitive
//! branches meet (2π·αV·PGV/(αA·PGA), [`NewmarkHall::tc_s`]) and Tc' = Tc·√(2μ − 1)/μ
//! where the plateau √(2μ − 1) meets the line μ·Tn/Tc. The pieces are continuous at every
//! corner: β = 0 at Ta and 1 at Tb, and μ·Tc'/Tc = √(2μ − 1). Physically: rigid systems
//! feel the ground acceleration whatever their strength (no reduction), the acceleration-
//! sensitive region keeps equal energy (√(2μ − 1)), and beyond Tc equal displacement (μ).

use super::newmark_hall::{NewmarkHall, Percentile, TA_S, TB_S};
use super::{DesignError, positive};

/// Tc', s: where the plateau √(2μ − 1) meets μ·Tn/Tc (Chopra §7.10), Tc·√(2μ − 1)/μ.
/// Tc' ≤ Tc for every μ ≥ 1 (equal at μ = 1).
pub fn tc_prime_s(ductility: f64, tc_s: f64) -> f64 {
    tc_s * (2.0 * ductility - 1.0).sqrt() / ductility
}

/// Ry of the Newmark–Hall relation (module notes) for ductility μ ≥ 1 at period
/// `period_s` ≥ 0, Tc = `tc_s`. NaN for μ < 1 or a Tc that is not above Tb (the relation
/// assumes Ta < Tb < Tc' ≤ Tc).
pub fn newmark_hall_ry(ductility: f64, period_s: f64, tc_s: f64) -> f64 {
    if !(ductility >= 1.0 && tc_s > TB_S && period_s >= 0.0) {
        return f64::NAN;
    }
    let mu = ductility;
    let plateau = (2.0 * mu - 1.0).sqrt();
    let tc_prime = tc_prime_s(mu, tc_s);
    if period_s <= TA_S {
        1.0
    } else if period_s < TB_S {
        let beta = (period_s / TA_S).ln() / (TB_S / TA_S).ln();
        (2.0 * mu - 1.0).powf(beta / 2.0)
    } else if period_s <= tc_prime.max(TB_S) {
        plateau
    } else if period_s < tc_s {
        mu * period_s / tc_s
    } else {
        mu
    }
}

/// The corner periods of the relation for μ, s, ascending: Ta, Tb, Tc', Tc (Tc' clamped
/// to Tb where it would fall below it). What a plot samples so the kinks are drawn
/// exactly.
pub fn newmark_hall_corners_s(ductility: f64, tc_s: f64) -> [f64; 4] {
    [TA_S, TB_S, tc_prime_s(ductility, tc_s).max(TB_S), tc_s]
}

/// Tc, s, of the Newmark–Hall elastic design spectrum with the given peak ground
/// acceleration and velocity, at `damping`, with the amplification factors of `level`
/// (Chopra Table 6.9.1): 2π·αV·PGV/(αA·PGA), through [`NewmarkHall`] so every check it
/// makes (Tb < Tc < Td < Te, 0 < ξ ≤ 20 %) applies. PGD takes the firm-ground ratio; it
/// does not enter Tc.
pub fn newmark_hall_tc_s(
    pga_g: f64,
    pgv_mps: f64,
    damping: f64,
    level: Percentile,
) -> Result<f64, DesignError> {
    positive("PGV", pgv_mps, "the peak ground velocity in m/s")?;
    Ok(NewmarkHall::new(pga_g, Some(pgv_mps), None, damping, level)?.tc_s())
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::units::G_MPS2;

    const TC_S: f64 = 0.66;

    #[test]
    fn mu_4_by_hand() {
        // μ = 4: 2μ − 1 = 7, plateau √7 = 2.6457513; Tc' = 0.66·√7/4 = 0.43654897 s.
        let mu = 4.0;
        let close = |t: f64, want: f64| {
            let got = newmark_hall_ry(mu, t, TC_S);
            assert!(
                (got - want).abs() <= 1e-12 * want,
                "μ = 4, T = {t} s: Ry = {got}, closed form {want}"
            );
        };
        let sqrt7 = 7.0_f64.sqrt();
        assert!((tc_prime_s(mu, TC_S) - 0.436_548_97).abs() < 1e-8);
        close(0.0, 1.0);
        close(0.02, 1.0);
        close(TA_S, 1.0);
        // Geometric middle of Ta..Tb: β = 1/2, Ry = 7^(1/4) = 1.6265766.
        close((TA_S * TB_S).sqrt(), 7.0_f64.powf(0.25));
        assert!((7.0_f64.powf(0.25) - 1.626_576_6).abs() < 1e-7);
        close(TB_S, sqrt7);
        close(0.3, sqrt7);
        // On the line: Ry = 4·0.55/0.66 = 3.3333333.
        close(0.55, 4.0 * 0.55 / 0.66);
        close(TC_S, 4.0);
        close(3.0, 4.0);
        close(10.0, 4.0);
    }

    #[test]
    fn continuous_at_every_corner_for_every_mu() {
        for mu in [1.0, 1.5, 2.0, 4.0, 6.0, 8.0] {
            for (k, t) in newmark_hall_corners_s(mu, TC_S).into_iter().enumerate() {
                let lo = newmark_hall_ry(mu, t * (1.0 - 1e-12), TC_S);
                let hi = newmark_hall_ry(mu, t * (1.0 + 1e-12), TC_S);
                assert!(
                    (lo - hi).abs() <= 1e-9 * lo,
                    "μ = {mu}: jump at corner {k} (T = {t} s): {lo} vs {hi}"
                );
            }
            // μ = 1 is the elastic system: no reduction anywhere.
            if mu == 1.0 {
                for t in [0.01, 0.1, 0.5, 1.0, 5.0] {
                    assert_eq!(newmark_hall_ry(mu, t, TC_S), 1.0, "μ = 1, T = {t}");
                }
            }
            // Non-decreasing in T.
            let mut prev = 0.0;
            for i in 0..400 {
                let t = 0.01 * 1.02_f64.powi(i);
                let r = newmark_hall_ry(mu, t, TC_S);
                assert!(
                    r >= prev - 1e-15,
                    "μ = {mu}: Ry falls at T = {t}: {prev} -> {r}"
                );
                prev = r;
            }
        }
    }

    #[test]
    fn refuses_what_the_relation_does_not_cover() {
        assert!(newmark_hall_ry(0.5, 1.0, TC_S).is_nan());
        assert!(newmark_hall_ry(2.0, 1.0, 0.1).is_nan());
        assert!(newmark_hall_ry(2.0, -1.0, TC_S).is_nan());
    }

    #[test]
    fn tc_is_the_design_spectrum_corner() {
        // Chopra §6.9's 84.1th-percentile spectrum at 5 %, PGA = 1 g, firm-ground PGV
        // 48 in/s = 1.2192 m/s: Tc = 2π·2.30168·1.2192/(2.70618·9.80665) = 0.664387 s
        // (the value the newmark_hall tests check by hand).
        let tc = newmark_hall_tc_s(1.0, 1.2192, 0.05, Percentile::P84).unwrap();
        assert!((tc - 0.664_387).abs() < 1e-6, "Tc = {tc}");
        // Median factors (αA = 3.21 − 0.68 ln 5 = 2.1156, αV = 2.31 − 0.41 ln 5 = 1.6501)
        // with PGV/PGA = 0.1 s: Tc = 2π·1.6501·0.1/2.1156 = 0.490081 s, at any PGA.
        let l5 = 5.0_f64.ln();
        let want = 2.0 * std::f64::consts::PI * (2.31 - 0.41 * l5) * 0.1 / (3.21 - 0.68 * l5);
        assert!((want - 0.490_081).abs() < 1e-6, "{want}");
        for pga_g in [0.2, 0.5] {
            let pgv = 0.1 * pga_g * G_MPS2;
            let tc = newmark_hall_tc_s(pga_g, pgv, 0.05, Percentile::Median).unwrap();
            assert!(
                (tc - want).abs() < 1e-12 * want,
                "PGA {pga_g} g: {tc} vs {want}"
            );
        }
        assert!(newmark_hall_tc_s(0.5, 0.0, 0.05, Percentile::Median).is_err());
        assert!(newmark_hall_tc_s(0.5, 0.5, 0.0, Percentile::Median).is_err());
    }
}
