//! Peaks of horizontal pairs over rotation angles: what RotD00/50/100 and GMRotI50 are
//! computed from (Boore, Watson-Lamprey & Abrahamson 2006; Boore 2010).
//!
//! The oscillator is linear, so the response to the input rotated by θ,
//! a_θ(t) = a1(t) cos θ + a2(t) sin θ, is the same rotation of the two components'
//! responses: u_θ(t) = u1(t) cos θ + u2(t) sin θ. Two integrations per oscillator serve
//! every angle; backends differ only in how they find each angle's peak |u_θ|.
//!
//! A backend returns, per pair and grid oscillator, the peak |u_θ| at every angle
//! ([`PairPeaks`]); the measures (percentiles, GMRotI50) are computed from those the same
//! way for every backend, elsewhere ([`crate::spectra::rotd`]).
//!
//! - [`reference`]: serial f64, every angle at every (sub)step: the root of trust.
//! - [`cpu`]: the fast CPU backend (rayon over pairs and oscillator blocks, SIMD across
//!   oscillators, and the exact skip of steps at which no angle's peak can grow).

pub mod cpu;
pub mod reference;

use std::borrow::Cow;

use crate::grid::OscillatorGrid;

use super::{MAX_EXCITATION_SAMPLES, ResponseError, ResponseOptions, excitation_of, tail_samples};

/// One horizontal pair, ready to integrate: both components at one dt, cut to their common
/// length. Rotation angles are measured from h1 towards h2.
#[derive(Debug, Clone, PartialEq)]
pub struct PairInput {
    /// The pair's id (for messages).
    pub id: String,
    pub dt_s: f64,
    pub h1_mps2: Vec<f64>,
    pub h2_mps2: Vec<f64>,
}

impl PairInput {
    pub fn npts(&self) -> usize {
        self.h1_mps2.len()
    }

    /// Refuse what no backend can integrate, before anything is allocated for it: components
    /// of different lengths, a step that is not a positive finite number, and samples plus
    /// tail beyond [`MAX_EXCITATION_SAMPLES`].
    pub fn check(&self, tail_s: f64) -> Result<(), ResponseError> {
        if self.h1_mps2.len() != self.h2_mps2.len() {
            return Err(ResponseError::Unsupported(format!(
                "pair {}: h1 has {} samples and h2 {}: cut both components to their common length first",
                self.id,
                self.h1_mps2.len(),
                self.h2_mps2.len()
            )));
        }
        if !(self.dt_s.is_finite() && self.dt_s > 0.0) {
            return Err(ResponseError::Unsupported(format!(
                "pair {}: time step {} s: it must be a positive number of seconds",
                self.id, self.dt_s
            )));
        }
        let total = self.npts().saturating_add(tail_samples(self.dt_s, tail_s));
        if total > MAX_EXCITATION_SAMPLES {
            return Err(ResponseError::Unsupported(format!(
                "pair {}: {} samples plus a {tail_s} s tail at dt = {} s make {total} samples, more than the {MAX_EXCITATION_SAMPLES} quakespec integrates per record: give a shorter --tail",
                self.id,
                self.npts(),
                self.dt_s
            )));
        }
        Ok(())
    }

    /// Both components as the oscillators see them: the record, then `tail_s` of zeros
    /// ([`super::excitation`]).
    pub fn excitation(&self, tail_s: f64) -> (Cow<'_, [f64]>, Cow<'_, [f64]>) {
        (
            excitation_of(&self.h1_mps2, self.dt_s, tail_s),
            excitation_of(&self.h2_mps2, self.dt_s, tail_s),
        )
    }
}

/// The input at sub-step `j` of `ns` inside the record step from `a0` to `a1` (PEER's
/// sub-stepping: the record taken as straight lines between samples). The ends are the
/// samples themselves, bit for bit, so `ns = 1` is reading at the samples.
#[inline(always)]
pub fn substep_accel(a0: f64, a1: f64, j: u32, ns: u32) -> f64 {
    if j == 0 {
        a0
    } else if j == ns {
        a1
    } else {
        a0 + (a1 - a0) * (j as f64 / ns as f64)
    }
}

/// Peak rotated ground acceleration |a1 cos θ + a2 sin θ| (m/s²) at every angle, over the
/// samples: what a rigid oscillator (T = 0) holds in [`PairPeaks`]. The rotated input is
/// piecewise linear, so its peak is at a sample in every peak mode.
pub fn rigid_angle_peaks(h1_mps2: &[f64], h2_mps2: &[f64], cos_sin: &[(f64, f64)]) -> Vec<f64> {
    cos_sin
        .iter()
        .map(|&(c, s)| {
            h1_mps2
                .iter()
                .zip(h2_mps2)
                .fold(0.0_f64, |m, (&a1, &a2)| m.max((a1 * c + a2 * s).abs()))
        })
        .collect()
}

/// Pair-oscillator-steps a batch costs: Σ over pairs of (npts − 1 + tail) × oscillators,
/// where one pair-oscillator-step advances both components of one (pair, period, damping)
/// one record step. The figure `quakespec bench --pairs` divides by.
pub fn pair_oscillator_steps(pairs: &[PairInput], grid: &OscillatorGrid, tail_s: f64) -> u64 {
    pairs
        .iter()
        .map(|p| {
            let steps = (p.npts().saturating_sub(1) + tail_samples(p.dt_s, tail_s)) as u64;
            steps * grid.len() as u64
        })
        .sum()
}

/// What every pair backend refuses alike: no angles, and a method other than the exact
/// recurrence (the Newmark methods have no pair reference to be checked against).
pub(crate) fn check_request(
    opts: &ResponseOptions,
    angles: Angles,
    backend: &str,
) -> Result<(), ResponseError> {
    super::require_exact(opts, backend, " for pairs: use --method exact")?;
    if angles.n == 0 {
        return Err(ResponseError::Unsupported(
            "no rotation angles: give --angles 1 or more (180 is 0..179 degrees at 1 degree)"
                .into(),
        ));
    }
    Ok(())
}

/// Rotation angles θ_i = i·180°/n, i = 0 … n−1 (`--angles n`; 180 gives 0..179° at 1°).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Angles {
    pub n: u32,
}

impl Default for Angles {
    fn default() -> Self {
        Angles { n: 180 }
    }
}

impl Angles {
    /// The i-th angle, degrees.
    pub fn deg(&self, i: usize) -> f64 {
        i as f64 * 180.0 / self.n as f64
    }

    /// (cos θ_i, sin θ_i) for every angle, f64.
    pub fn cos_sin(&self) -> Vec<(f64, f64)> {
        (0..self.n as usize)
            .map(|i| {
                let t = self.deg(i).to_radians();
                (t.cos(), t.sin())
            })
            .collect()
    }
}

/// Per grid oscillator, the peak |u_θ| (m) at every angle.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct PairPeaks {
    pub n_angles: usize,
    /// Grid order, angle-minor: `sd_m[osc * n_angles + angle]`. Rigid oscillators (T = 0)
    /// hold the peak rotated ground acceleration in m/s² instead (PGA at that angle).
    pub sd_m: Vec<f64>,
}

impl PairPeaks {
    /// The peaks of one oscillator over angles.
    pub fn angles(&self, osc: usize) -> &[f64] {
        &self.sd_m[osc * self.n_angles..(osc + 1) * self.n_angles]
    }
}

/// A way to compute pair peaks for a batch of pairs.
pub trait PairBackend: Send + Sync {
    /// Short name with details, for the summary line.
    fn describe(&self) -> String;

    /// Peaks for every pair of the batch, in order; one `Result` per pair.
    fn compute_pairs(
        &self,
        pairs: &[PairInput],
        grid: &OscillatorGrid,
        opts: &ResponseOptions,
        angles: Angles,
    ) -> Result<Vec<Result<PairPeaks, ResponseError>>, ResponseError>;
}

/// Two sets of one pair's peaks that do not agree, and where.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error(
    "{label}: pair {pair}, T = {period_s} s, damping {damping}, angle {angle_deg} deg: peak \
     {got:e} vs {want:e} (difference {relative:.3e} of the largest peak over angles, {scale:e}; \
     allowed {tolerance:e})"
)]
pub struct PairMismatch {
    pub label: String,
    pub pair: String,
    pub period_s: f64,
    pub damping: f64,
    pub angle_deg: f64,
    pub got: f64,
    pub want: f64,
    pub scale: f64,
    pub relative: f64,
    pub tolerance: f64,
}

/// Whether `got` agrees with `want` (one pair, grid order, the same angles) to `tolerance`,
/// each difference taken relative to the oscillator's largest peak over angles (its
/// RotD100), not to the value itself: a peak at an angle near the response's null is a
/// cancellation of two terms of the size of RotD100, and its rounding is relative to them
/// (the pair (a, a) has peaks of 1e-21 m at 135° that are rounding noise). Returns the
/// largest such difference seen. Shared by every backend's parity test.
pub fn compare_peaks(
    label: &str,
    pair: &str,
    grid: &OscillatorGrid,
    angles: Angles,
    got: &PairPeaks,
    want: &PairPeaks,
    tolerance: f64,
) -> Result<f64, Box<PairMismatch>> {
    let n = angles.n as usize;
    let mismatch = |i: usize, a: usize, scale: f64, relative: f64| {
        let osc = grid.oscillator(i);
        Box::new(PairMismatch {
            label: label.to_string(),
            pair: pair.to_string(),
            period_s: osc.period_s,
            damping: osc.damping,
            angle_deg: angles.deg(a),
            got: got.sd_m.get(i * n + a).copied().unwrap_or(f64::NAN),
            want: want.sd_m.get(i * n + a).copied().unwrap_or(f64::NAN),
            scale,
            relative,
            tolerance,
        })
    };
    for p in [got, want] {
        if p.n_angles != n || p.sd_m.len() != grid.len() * n {
            return Err(mismatch(0, 0, f64::NAN, f64::NAN));
        }
    }
    let mut worst = 0.0_f64;
    for i in 0..grid.len() {
        let (g, w) = (got.angles(i), want.angles(i));
        let scale = w.iter().fold(0.0_f64, |m, &x| m.max(x.abs()));
        for a in 0..n {
            let relative = if g[a] == w[a] {
                0.0
            } else {
                (g[a] - w[a]).abs() / scale.max(f64::MIN_POSITIVE)
            };
            if relative.is_nan() || relative > tolerance {
                return Err(mismatch(i, a, scale, relative));
            }
            worst = worst.max(relative);
        }
    }
    Ok(worst)
}
