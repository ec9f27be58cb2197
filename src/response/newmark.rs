//! Newmark's method (Newmark 1959; Chopra, Dynamics of Structures, §5.4, Table 5.4.2),
//! sub-stepped: the record is interpolated linearly (the same piecewise-linear input the
//! exact method integrates) to `n` sub-steps per sample, and peaks are read at the record's
//! samples only, so both methods answer the same question and differ only by Newmark's
//! discretization error.
//!
//! Sub-step rule (`--substeps auto`): h = dt/n with n = max(⌈100·dt/T⌉, 4), i.e. at least
//! 100 sub-steps per oscillator period and at least 4 per record sample. Two errors set it:
//! - Newmark's own period error (average acceleration lengthens the period by
//!   ΔT/T ≈ (ω h)²/12, Chopra §5.5): measured on SYL090 (dt 0.02 s, 5 %), 50 steps a
//!   period left 0.68 % in SV, 100 left 0.17 %.
//! - Newmark treats the relative acceleration, and so the ground acceleration, as constant
//!   at its step average, where the exact method integrates the straight line: a flexible
//!   oscillator's u then drifts by ≈ a_g·h²/12 from the exact one. On SYL090 at h = dt =
//!   0.02 s that was 0.49 % of SD for every T ≥ 4 s; h = dt/4 cuts it 16-fold.
//!
//! Together they keep both Newmark variants within 0.5 % of the exact method at 5 % damping
//! for T ≥ 0.05 s (tests/spectra.rs checks it on a sample record).
//!
//! Linear acceleration is stable only for h/T < √3/π ≈ 0.551 (Chopra eq. 5.5.1): a fixed
//! `--substeps` that breaks this is refused.

use super::{
    Method, Peaks, RecordPeaks, ResponseError, ResponseOptions, Substeps, excitation, rigid_peaks,
};
use crate::grid::{Oscillator, OscillatorGrid};
use crate::record::Record;

/// Sub-steps per oscillator period that `--substeps auto` guarantees.
pub const AUTO_STEPS_PER_PERIOD: f64 = 100.0;

/// Sub-steps per record sample that `--substeps auto` guarantees (see the module docs).
pub const AUTO_MIN_SUBSTEPS: u32 = 4;

/// Stability limit of linear acceleration, h/T < √3/π (Chopra eq. 5.5.1).
pub const LINEAR_STABILITY_LIMIT: f64 = 0.551_328_895_421_792_1;

/// Sub-steps per record step for period `period_s` under the auto rule.
pub fn auto_substeps(dt_s: f64, period_s: f64) -> u32 {
    ((AUTO_STEPS_PER_PERIOD * dt_s / period_s).ceil() as u32).max(AUTO_MIN_SUBSTEPS)
}

fn gamma_beta(method: Method) -> (f64, f64) {
    match method {
        Method::NewmarkAverage => (0.5, 0.25),
        Method::NewmarkLinear => (0.5, 1.0 / 6.0),
        Method::Exact => unreachable!("exact is not a Newmark method"),
    }
}

/// Peaks of one oscillator by Newmark's method with `n` sub-steps per sample.
pub fn oscillator_peaks(
    method: Method,
    osc: Oscillator,
    dt_s: f64,
    n: u32,
    accel_mps2: &[f64],
) -> Result<Peaks, ResponseError> {
    if osc.period_s == 0.0 {
        return Ok(rigid_peaks(accel_mps2));
    }
    let (gamma, beta) = gamma_beta(method);
    let h = dt_s / n as f64;
    if method == Method::NewmarkLinear && h / osc.period_s >= LINEAR_STABILITY_LIMIT {
        return Err(ResponseError::Unstable(format!(
            "newmark-linear is unstable for T = {} s with step {h} s (h/T = {:.3} >= {:.3}): \
             use more --substeps (or auto), or --method newmark-average or exact",
            osc.period_s,
            h / osc.period_s,
            LINEAR_STABILITY_LIMIT
        )));
    }
    let w = 2.0 * std::f64::consts::PI / osc.period_s;
    let (k, c) = (w * w, 2.0 * osc.damping * w); // per unit mass, m = 1
    // Chopra Table 5.4.2, initial calculations.
    let k_hat = k + gamma / (beta * h) * c + 1.0 / (beta * h * h);
    let a_coef = 1.0 / (beta * h) + gamma / beta * c;
    let b_coef = 1.0 / (2.0 * beta) + h * (gamma / (2.0 * beta) - 1.0) * c;
    let (mut u, mut v) = (0.0_f64, 0.0_f64);
    // p = −a_g; at rest the relative acceleration is ü0 = p0 − c v0 − k u0 = −a_g[0].
    let mut acc = -accel_mps2.first().copied().unwrap_or(0.0);
    let mut peaks = Peaks::default();
    for s in 0..accel_mps2.len().saturating_sub(1) {
        let (ag0, ag1) = (accel_mps2[s], accel_mps2[s + 1]);
        for j in 0..n {
            // Linear interpolation of the record to the sub-step ends.
            let f0 = j as f64 / n as f64;
            let f1 = (j + 1) as f64 / n as f64;
            let p0 = -(ag0 + (ag1 - ag0) * f0);
            let p1 = -(ag0 + (ag1 - ag0) * f1);
            let dp_hat = (p1 - p0) + a_coef * v + b_coef * acc;
            let du = dp_hat / k_hat;
            let dv =
                gamma / (beta * h) * du - gamma / beta * v + h * (1.0 - gamma / (2.0 * beta)) * acc;
            let da = du / (beta * h * h) - v / (beta * h) - acc / (2.0 * beta);
            u += du;
            v += dv;
            acc += da;
        }
        let at = -(c * v + k * u);
        peaks.sd_m = peaks.sd_m.max(u.abs());
        peaks.sv_mps = peaks.sv_mps.max(v.abs());
        peaks.sa_mps2 = peaks.sa_mps2.max(at.abs());
    }
    Ok(peaks)
}

/// Peaks of every oscillator of the grid for one record.
pub fn record_peaks(
    record: &Record,
    grid: &OscillatorGrid,
    opts: &ResponseOptions,
) -> Result<RecordPeaks, ResponseError> {
    let accel = excitation(record, opts.tail_s);
    grid.oscillators()
        .map(|osc| {
            let n = match opts.substeps {
                Substeps::Auto if osc.period_s > 0.0 => auto_substeps(record.dt_s, osc.period_s),
                Substeps::Auto => 1,
                Substeps::Fixed(n) => n.max(1),
            };
            oscillator_peaks(opts.method, osc, record.dt_s, n, &accel)
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::response::reference;

    #[test]
    fn linear_acceleration_past_its_limit_is_refused() {
        let osc = Oscillator {
            period_s: 0.01,
            damping: 0.05,
        };
        let accel = vec![0.0, 1.0, 0.0, -1.0];
        let e = oscillator_peaks(Method::NewmarkLinear, osc, 0.01, 1, &accel).unwrap_err();
        assert!(e.to_string().contains("unstable"), "{e}");
        assert!(oscillator_peaks(Method::NewmarkLinear, osc, 0.01, 2, &accel).is_ok());
        assert!(oscillator_peaks(Method::NewmarkAverage, osc, 0.01, 1, &accel).is_ok());
    }

    /// Without sub-steps Newmark is visibly off at short periods (docs/NUMERICS.md, "Newmark's method", measured
    /// −7 % at T = 0.05 s, dt = 0.01 s), and the auto rule brings it within 0.5 %.
    #[test]
    fn substepping_converges_to_exact_on_a_chirp() {
        let dt = 0.01;
        let accel: Vec<f64> = (0..3000)
            .map(|k| {
                let t = k as f64 * dt;
                (2.0 * std::f64::consts::PI * (0.5 + 0.8 * t) * t).sin() * (-(t / 15.0)).exp()
            })
            .collect();
        let osc = Oscillator {
            period_s: 0.05,
            damping: 0.05,
        };
        let exact = reference::oscillator_peaks(osc, dt, &accel).sd_m;
        let coarse = oscillator_peaks(Method::NewmarkAverage, osc, dt, 1, &accel)
            .unwrap()
            .sd_m;
        let n = auto_substeps(dt, osc.period_s);
        assert_eq!(n, 20);
        let fine = oscillator_peaks(Method::NewmarkAverage, osc, dt, n, &accel)
            .unwrap()
            .sd_m;
        assert!(
            (coarse / exact - 1.0).abs() > 0.01,
            "coarse {coarse} exact {exact}"
        );
        assert!(
            (fine / exact - 1.0).abs() < 0.005,
            "fine {fine} exact {exact}"
        );
    }
}
