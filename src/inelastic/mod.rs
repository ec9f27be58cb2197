//! Inelastic spectra (issue 12): yielding single-degree-of-freedom oscillators and the
//! constant-ductility and constant-strength spectra built on them (docs/INELASTIC.md).
//!
//! - [`oscillator`]: the exact-branch integrator, f64, the reference every other path is
//!   checked against.
//! - [`newmark`]: Newmark average acceleration with Newton–Raphson iterations (Chopra,
//!   Dynamics of Structures, 5th ed., §5.7, Table 5.7.2), sub-stepped, for comparison.
//! - [`spectrum`]: the strength search (a scan of f̄y, then bisection on the bracket with
//!   the largest strength) and the constant-strength runs, for one oscillator.
//! - [`lockstep`]: the fast CPU backend: many systems of one record advanced side by side.
//! - [`gpu`]: the same on the GPU (a WGSL kernel of dyadic propagators), and its mirror.
//! - [`cpu`]: the same over records × periods × dampings, serial (the reference) or on
//!   rayon's pool (side by side).
//! - [`history`]: the response history of every system a spectrum reports.
//! - [`suite`]: statistics of the constant-ductility spectra over a suite of records, and
//!   the Tc of the Newmark–Hall R–μ–T relation they are compared with.

pub mod cpu;
pub mod gpu;
pub mod history;
pub mod lockstep;
pub mod newmark;
pub mod oscillator;
pub mod spectrum;
pub mod suite;

pub use oscillator::{ExactOscillator, Hysteresis, Response, System};
pub use spectrum::{DuctilityPoint, Scan, SpectrumOptions, StrengthPoint};

/// What the inelastic library refuses, each message saying what to change.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum InelasticError {
    #[error(
        "unknown hysteresis '{0}': use epp or bilinear:ALPHA with 0 < ALPHA <= 1 (the post-yield stiffness ratio, e.g. bilinear:0.05)"
    )]
    Hysteresis(String),
    #[error(
        "target ductility {0} is below 1: a ductility demand u_max/u_y is at least 1 once the system yields; give targets >= 1 (e.g. --ductility 1,2,4)"
    )]
    Ductility(f64),
    #[error(
        "strength reduction factor {0} must be a positive number (R = f0/fy; e.g. --strength-reduction 2,4,8)"
    )]
    StrengthReduction(f64),
    #[error("method {0} has no inelastic integrator: use exact or newmark-average")]
    Method(String),
    #[error(
        "period {0} s: an inelastic spectrum needs periods > 0 (period 0 is rigid and never yields)"
    )]
    Period(f64),
    #[error("damping {0} is outside [0, 1): give viscous damping ratios such as 0.05")]
    Damping(f64),
}
