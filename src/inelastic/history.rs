//! Response histories of the systems a spectrum reports (issue 12, "Outputs per step"):
//! for each constant-ductility solution and each constant-strength system of a record's
//! spectra, the exact-branch integrator run again on that strength with its history traced
//! ([`ExactOscillator::run_traced`]): u, the running peak |u|, the yield excursions and the
//! hysteretic energy at every sample. The run is the one the spectrum point came from (the
//! same integrator, the same f64 strength), so its final peak is the point's u_m.

use rayon::prelude::*;

use super::cpu::RecordSpectra;
use super::oscillator::{ExactOscillator, Hysteresis, Sample, System};

/// One system's history.
#[derive(Debug, Clone, PartialEq)]
pub struct SystemHistory {
    pub period_s: f64,
    pub damping: f64,
    /// The constant-ductility target this strength solves, or None.
    pub target_ductility: Option<f64>,
    /// The constant-strength R of this system, or None.
    pub strength_reduction: Option<f64>,
    pub fy_norm: f64,
    /// fy per unit mass, m/s².
    pub fy_mps2: f64,
    /// The state at sample k (index k; sample 0 is rest).
    pub samples: Vec<Sample>,
}

/// The history of every system `spectra` reports for the record `accel_mps2` (sampled at
/// `dt_s`) it was computed from, in the spectra's order: per oscillator its
/// constant-ductility points (those with a solution), then its constant-strength points.
/// A record of zeros has no points and so no history.
pub fn record_histories(
    spectra: &RecordSpectra,
    hysteresis: Hysteresis,
    dt_s: f64,
    accel_mps2: &[f64],
) -> Vec<SystemHistory> {
    let mut systems = Vec::new();
    for o in &spectra.oscillators {
        let at = |target, r, fy_norm, fy_mps2| SystemHistory {
            period_s: o.period_s,
            damping: o.damping,
            target_ductility: target,
            strength_reduction: r,
            fy_norm,
            fy_mps2,
            samples: Vec::new(),
        };
        for p in o.ductility.iter().filter(|p| p.fy_norm.is_finite()) {
            systems.push(at(Some(p.target_ductility), None, p.fy_norm, p.fy_mps2));
        }
        for s in &o.strength {
            systems.push(at(None, Some(s.strength_reduction), s.fy_norm, s.fy_mps2));
        }
    }
    systems.par_iter_mut().with_max_len(1).for_each(|h| {
        let sys = System {
            period_s: h.period_s,
            damping: h.damping,
            hysteresis,
            fy_mps2: h.fy_mps2,
        };
        let mut samples = Vec::with_capacity(accel_mps2.len());
        ExactOscillator::new(sys, dt_s).run_traced(accel_mps2, None, Some(&mut samples));
        h.samples = samples;
    });
    systems
}
