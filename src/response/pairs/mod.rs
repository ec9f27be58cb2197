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
//! way for every backend, elsewhere.

use crate::grid::OscillatorGrid;

use super::{ResponseError, ResponseOptions};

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
