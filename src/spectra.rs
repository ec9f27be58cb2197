//! Spectra from peaks: SD, SV, SA and the pseudo-spectra PSV = ω·SD, PSA = ω²·SD; and
//! [`table`], the spectra of many records as rows; [`rotd`], the orientation-independent
//! measures of horizontal pairs (RotD00/50/100, GMRotI50).

pub mod rotd;
pub mod table;

pub use table::{SpectraRow, SpectraTable};

use crate::grid::OscillatorGrid;
use crate::response::{Peaks, coefficients::omega};
use crate::units::G_MPS2;

/// One point of a record's spectra, SI units (accelerations in m/s²; see the `_g`
/// accessors for g).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SpectrumPoint {
    pub period_s: f64,
    pub damping: f64,
    pub sd_m: f64,
    pub sv_mps: f64,
    pub sa_mps2: f64,
    pub psv_mps: f64,
    pub psa_mps2: f64,
}

impl SpectrumPoint {
    /// Build from peaks. At T = 0 (PGA) PSA is taken as SA = PGA and PSV = 0: the limit of
    /// ω²·SD as T → 0 for any record (ω²·SD → PGA), not the product 0·∞.
    pub fn from_peaks(period_s: f64, damping: f64, p: Peaks) -> Self {
        let (psv_mps, psa_mps2) = if period_s == 0.0 {
            (0.0, p.sa_mps2)
        } else {
            let w = omega(period_s);
            (w * p.sd_m, w * w * p.sd_m)
        };
        SpectrumPoint {
            period_s,
            damping,
            sd_m: p.sd_m,
            sv_mps: p.sv_mps,
            sa_mps2: p.sa_mps2,
            psv_mps,
            psa_mps2,
        }
    }

    /// A point given by its PSA (g) alone, every other ordinate its pseudo value:
    /// SD = PSA/ω², SV = PSV = ω·SD, SA = PSA (at T = 0, SA = PSA = PGA and the rest 0).
    /// What a design spectrum or a synthetic test spectrum is.
    pub fn from_psa_g(period_s: f64, damping: f64, psa_g: f64) -> Self {
        let psa = psa_g * G_MPS2;
        let w = if period_s > 0.0 { omega(period_s) } else { 0.0 };
        let sd = if w > 0.0 { psa / (w * w) } else { 0.0 };
        SpectrumPoint {
            period_s,
            damping,
            sd_m: sd,
            sv_mps: w * sd,
            sa_mps2: psa,
            psv_mps: w * sd,
            psa_mps2: psa,
        }
    }

    pub fn sa_g(&self) -> f64 {
        self.sa_mps2 / G_MPS2
    }

    pub fn psa_g(&self) -> f64 {
        self.psa_mps2 / G_MPS2
    }
}

/// The damping ratios of `points`, in order of first appearance (the order curves, rows
/// and statistics follow).
pub fn dampings_in_order<'a>(points: impl IntoIterator<Item = &'a SpectrumPoint>) -> Vec<f64> {
    let mut v: Vec<f64> = Vec::new();
    for p in points {
        if !v.contains(&p.damping) {
            v.push(p.damping);
        }
    }
    v
}

/// A record's spectra in grid order (damping-major, period-minor).
pub fn from_peaks(grid: &OscillatorGrid, peaks: &[Peaks]) -> Vec<SpectrumPoint> {
    grid.oscillators()
        .zip(peaks)
        .map(|(o, p)| SpectrumPoint::from_peaks(o.period_s, o.damping, *p))
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn pseudo_relations() {
        let p = Peaks {
            sd_m: 0.1,
            sv_mps: 0.5,
            sa_mps2: 3.0,
        };
        let s = SpectrumPoint::from_peaks(2.0, 0.05, p);
        let w = std::f64::consts::PI;
        assert!((s.psv_mps - w * 0.1).abs() < 1e-15);
        assert!((s.psa_mps2 - w * w * 0.1).abs() < 1e-15);
        assert!((s.sa_g() - 3.0 / 9.80665).abs() < 1e-15);
        let r = SpectrumPoint::from_peaks(
            0.0,
            0.05,
            Peaks {
                sd_m: 0.0,
                sv_mps: 0.0,
                sa_mps2: 2.0,
            },
        );
        assert_eq!(r.psa_mps2, 2.0);
    }
}
