//! The reference integrator: serial f64, one oscillator at a time, written to be read.
//! Everything else is tested against it; it is tested against closed forms.

use super::coefficients::{self, Coefficients};
use super::within_step::WithinStep;
use super::{
    Backend, PeakMode, Peaks, RecordPeaks, ResponseError, ResponseOptions, excitation, rigid_peaks,
};
use crate::grid::{Oscillator, OscillatorGrid};
use crate::record::Record;

/// Peaks of one oscillator under `accel_mps2` sampled at `dt_s`, from rest, by the exact
/// recurrence x[k+1] = A x[k] + B0 a[k] + B1 a[k+1], read where `mode` says
/// (docs/NUMERICS.md, "Where peaks are read"):
///
/// - `Samples`: at the samples k = 1 … n−1 (the state at k = 0 is rest).
/// - `Peer`: each step is split into ns = [`super::peak_mode::peer_substeps`] sub-steps
///   h = dt/ns, the input interpolated linearly between a[k] and a[k+1]; the recurrence
///   with h's coefficients advances the state and peaks are read at every sub-step.
/// - `Exact`: the continuous-time maximum inside every step ([`WithinStep`]), its ends
///   included.
pub fn oscillator_peaks(osc: Oscillator, dt_s: f64, accel_mps2: &[f64], mode: PeakMode) -> Peaks {
    if osc.period_s == 0.0 {
        return rigid_peaks(accel_mps2);
    }
    let ns = mode.substeps(osc.period_s, dt_s);
    let h = dt_s / ns as f64;
    let c: Coefficients = coefficients::exact(osc, h);
    let a = c.a();
    let within = (mode == PeakMode::Exact).then(|| WithinStep::new(osc, dt_s));
    let (mut u, mut v) = (0.0_f64, 0.0_f64);
    let mut peaks = Peaks::default();
    for k in 0..accel_mps2.len().saturating_sub(1) {
        let (ak, ak1) = (accel_mps2[k], accel_mps2[k + 1]);
        if let Some(w) = &within {
            let p = w.max_abs(u, v, ak, ak1);
            peaks.sd_m = peaks.sd_m.max(p.sd_m);
            peaks.sv_mps = peaks.sv_mps.max(p.sv_mps);
            peaks.sa_mps2 = peaks.sa_mps2.max(p.sa_mps2);
        }
        for j in 0..ns {
            let (a0, a1) = (interpolate(ak, ak1, j, ns), interpolate(ak, ak1, j + 1, ns));
            (u, v) = step(&a, &c, (u, v), a0, a1);
            // Absolute acceleration u'' + a_g = −(2ξω u' + ω² u), from the equation of motion.
            let at = -(c.two_xi_omega * v + c.omega2 * u);
            peaks.sd_m = peaks.sd_m.max(u.abs());
            peaks.sv_mps = peaks.sv_mps.max(v.abs());
            peaks.sa_mps2 = peaks.sa_mps2.max(at.abs());
        }
    }
    peaks
}

/// The input at sub-step `j` of `ns` on the line from `ak` to `ak1`: ak + (ak1 − ak)·j/ns,
/// exactly ak at j = 0 and ak1 at j = ns (every backend forms it this way).
#[inline(always)]
pub fn interpolate(ak: f64, ak1: f64, j: u32, ns: u32) -> f64 {
    if j == ns {
        ak1
    } else {
        ak + (ak1 - ak) * (j as f64 / ns as f64)
    }
}

/// One step of the recurrence, x[k+1] = A x[k] + B0 a[k] + B1 a[k+1], with x = (u, u') and
/// `a` = A ([`Coefficients::a`], formed once per oscillator).
#[inline(always)]
pub(crate) fn step(
    a: &[[f64; 2]; 2],
    c: &Coefficients,
    (u, v): (f64, f64),
    ak: f64,
    ak1: f64,
) -> (f64, f64) {
    (
        a[0][0] * u + a[0][1] * v + c.b0[0] * ak + c.b1[0] * ak1,
        a[1][0] * u + a[1][1] * v + c.b0[1] * ak + c.b1[1] * ak1,
    )
}

/// Peaks of every oscillator of the grid for one record (exact method).
pub fn record_peaks(record: &Record, grid: &OscillatorGrid, opts: &ResponseOptions) -> RecordPeaks {
    let accel = excitation(record, opts.tail_s);
    grid.oscillators()
        .map(|osc| oscillator_peaks(osc, record.dt_s, &accel, opts.peaks))
        .collect()
}

/// The reference as a backend: to measure it beside the others (`quakespec bench`) and to
/// run the behaviour tests on it as on every backend. Exact method only: the Newmark
/// methods have no second implementation to be the reference of.
#[derive(Debug, Clone, Copy, Default)]
pub struct ReferenceBackend;

impl Backend for ReferenceBackend {
    fn describe(&self) -> String {
        "reference (f64, serial, one thread)".into()
    }

    fn compute(
        &self,
        records: &[Record],
        grid: &OscillatorGrid,
        opts: &ResponseOptions,
    ) -> Result<Vec<Result<RecordPeaks, ResponseError>>, ResponseError> {
        super::require_exact(opts, "reference", "")?;
        Ok(records
            .iter()
            .map(|r| Ok(record_peaks(r, grid, opts)))
            .collect())
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::response::coefficients::omega;
    use std::f64::consts::PI;

    fn exact(period_s: f64, damping: f64, dt_s: f64) -> Coefficients {
        coefficients::exact(Oscillator { period_s, damping }, dt_s)
    }

    /// The state (u, u') at samples 1 … n−1 from rest, by the reference's own step.
    fn states(c: &Coefficients, accel_mps2: &[f64]) -> impl Iterator<Item = (f64, f64)> {
        let a = c.a();
        accel_mps2.windows(2).scan((0.0, 0.0), move |x, w| {
            *x = step(&a, c, *x, w[0], w[1]);
            Some(*x)
        })
    }

    /// A step of constant acceleration a0 from rest (docs/NUMERICS.md, "The oscillator"): the peak displacement is
    /// (a0/ω²)(1 + exp(−πξ/√(1−ξ²))), reached at t = π/ω_d. Piecewise-linear input represents
    /// a step exactly, so sampling the time of the peak exactly (π/ω_d a multiple of dt)
    /// must reproduce it to rounding, in every mode (the peak is at a sample).
    #[test]
    fn step_input_peak_displacement() {
        for (z, mode) in [0.0, 0.02, 0.05, 0.2]
            .into_iter()
            .flat_map(|z| [PeakMode::Samples, PeakMode::Peer, PeakMode::Exact].map(|m| (z, m)))
        {
            let a0 = 1.7;
            // Choose T so that t_peak = π/ω_d = 200 dt exactly.
            let dt = 0.005;
            let wd = PI / (200.0 * dt);
            let w = wd / (1.0_f64 - z * z).sqrt();
            let t = 2.0 * PI / w;
            // Start the step at sample 0 with a[0] = a0: the record is a constant a0 from t = 0.
            let accel = vec![a0; 1000];
            let p = oscillator_peaks(
                Oscillator {
                    period_s: t,
                    damping: z,
                },
                dt,
                &accel,
                mode,
            );
            let expected = a0 / (w * w) * (1.0 + (-PI * z / (1.0 - z * z).sqrt()).exp());
            let rel = (p.sd_m - expected).abs() / expected;
            assert!(
                rel < 1e-12,
                "z={z} {mode}: SD {} vs closed form {expected} (rel {rel:e})",
                p.sd_m
            );
        }
    }

    /// The same step input with the peak time π/ω_d = 2.5 dt, half-way between samples
    /// (T ≈ 5 dt): `exact` finds the closed form; `samples` reads at 2 dt and 3 dt, where
    /// 1 − cos(0.8π) = 1.81 instead of 2 (9.5 % short at this damping); `peer`
    /// (ns = floor(10/4.99 − 0.01) + 1 = 2 sub-steps) reads at 2.5 dt itself, a sub-step
    /// instant, so it too finds the closed form.
    #[test]
    fn step_input_peak_between_samples() {
        let (z, a0, dt) = (0.05_f64, 1.7, 0.01);
        let wd = PI / (2.5 * dt);
        let w = wd / (1.0 - z * z).sqrt();
        let osc = Oscillator {
            period_s: 2.0 * PI / w,
            damping: z,
        };
        assert_eq!(PeakMode::Peer.substeps(osc.period_s, dt), 2);
        let accel = vec![a0; 50];
        let expected = a0 / (w * w) * (1.0 + (-PI * z / (1.0 - z * z).sqrt()).exp());
        let sd = |mode| oscillator_peaks(osc, dt, &accel, mode).sd_m;
        for mode in [PeakMode::Exact, PeakMode::Peer] {
            let rel = (sd(mode) - expected).abs() / expected;
            assert!(
                rel < 1e-12,
                "{mode}: SD {} vs closed form {expected}",
                sd(mode)
            );
        }
        assert!(
            sd(PeakMode::Samples) < 0.95 * expected,
            "samples: {} vs {expected}",
            sd(PeakMode::Samples)
        );
    }

    /// `peer` is `samples` on the record resampled linearly to dt/ns: the same states,
    /// computed by the same recurrence at step dt/ns, so equal to rounding (1e-13).
    #[test]
    fn peer_is_samples_on_the_linearly_resampled_record() {
        let rec = crate::bench::broadband_record("r", 800, 0.01, 3);
        for &t in &[0.011, 0.02, 0.045, 0.09, 0.3] {
            let osc = Oscillator {
                period_s: t,
                damping: 0.05,
            };
            let ns = PeakMode::Peer.substeps(t, rec.dt_s);
            let fine: Vec<f64> = rec
                .accel_mps2
                .windows(2)
                .flat_map(|w| (0..ns).map(move |j| interpolate(w[0], w[1], j, ns)))
                .chain(rec.accel_mps2.last().copied())
                .collect();
            let peer = oscillator_peaks(osc, rec.dt_s, &rec.accel_mps2, PeakMode::Peer);
            let resampled = oscillator_peaks(osc, rec.dt_s / ns as f64, &fine, PeakMode::Samples);
            for (q, a, b) in [
                ("SD", peer.sd_m, resampled.sd_m),
                ("SV", peer.sv_mps, resampled.sv_mps),
                ("SA", peer.sa_mps2, resampled.sa_mps2),
            ] {
                assert!(
                    (a - b).abs() <= 1e-13 * b,
                    "T={t} ns={ns} {q}: peer {a:e} vs resampled {b:e}"
                );
            }
        }
    }

    /// Free vibration, Chopra Example 3.7 (the textbook's units): m = 10/386.4 lb·s²/in and
    /// k = 20 lb/in give ω = √(k/m) = 27.8 rad/s, T = 0.226 s; a displacement ratio of 1.18
    /// per cycle means ξ = ln(1.18)/(2π) = 0.026 (eq. 2.2.4, small-damping form). We give the
    /// oscillator an initial velocity with a one-sample acceleration pulse and check that
    /// successive positive peaks of u decay by exp(2πξ/√(1−ξ²)) per cycle, with the cycle
    /// T_D = T/√(1−ξ²).
    #[test]
    fn free_vibration_textbook_example_3_7() {
        let m: f64 = 10.0 / 386.4;
        let k: f64 = 20.0;
        let w: f64 = (k / m).sqrt();
        assert!((w - 27.8).abs() < 0.05, "ω = {w}");
        let t = 2.0 * PI / w;
        let ratio: f64 = 1.18;
        let z = ratio.ln() / (2.0 * PI);
        assert!((z - 0.026).abs() < 0.0005, "ξ = {z}");
        // Integrate a pulse then zeros; track u at every sample with the reference's own
        // recurrence and find peaks by parabola fit.
        let dt = 1e-4;
        let mut accel = vec![0.0; 40_000];
        accel[1] = -1.0;
        let us: Vec<f64> = states(&exact(t, z, dt), &accel).map(|(u, _)| u).collect();
        // Successive maxima after the pulse.
        let maxima: Vec<(f64, f64)> = (10..us.len() - 1)
            .filter(|&i| us[i] > us[i - 1] && us[i] >= us[i + 1] && us[i] > 0.0)
            .map(|i| {
                // Parabolic interpolation of the peak.
                let (y0, y1, y2) = (us[i - 1], us[i], us[i + 1]);
                let d = 0.5 * (y0 - y2) / (y0 - 2.0 * y1 + y2);
                ((i as f64 + d) * dt, y1 - 0.25 * (y0 - y2) * d)
            })
            .collect();
        assert!(maxima.len() > 5);
        let td = t / (1.0 - z * z).sqrt();
        let expected_ratio = (2.0 * PI * z / (1.0 - z * z).sqrt()).exp();
        for w2 in maxima.windows(2) {
            let (t0, u0) = w2[0];
            let (t1, u1) = w2[1];
            assert!(((t1 - t0) - td).abs() < 1e-7, "period {} vs {td}", t1 - t0);
            assert!(
                ((u0 / u1) - expected_ratio).abs() < 1e-7,
                "ratio {} vs {expected_ratio}",
                u0 / u1
            );
        }
        // The textbook's rounded 1.18 per cycle.
        assert!((expected_ratio - 1.18).abs() < 1e-3);
    }

    /// Harmonic steady state: a_g = a0 sin(Ω t) drives u to amplitude
    /// (a0/ω²)/√((1−r²)² + (2ξr)²), r = Ω/ω (Chopra eq. 3.2.4–3.2.7). With heavy damping the
    /// transient dies, and the late-time peak of |u| must match; the piecewise-linear input
    /// with 1000 samples a cycle is within (Ωdt)²/12 ≈ 3e-6 of the sine.
    #[test]
    fn harmonic_steady_state_amplitude() {
        let (t, z) = (0.5, 0.2);
        let w = omega(t);
        let big_w = 0.8 * w;
        let a0 = 2.0;
        let dt = 2.0 * PI / big_w / 1000.0;
        let n = 60_000;
        let accel: Vec<f64> = (0..n).map(|k| a0 * (big_w * k as f64 * dt).sin()).collect();
        // The transient decays as e^{−ξωt}: over 60 forcing cycles it falls by e^{−0.2·2π·60/0.8}
        // ≈ 1e-41, so the peak over the last 3 cycles is the steady amplitude.
        let r: f64 = big_w / w;
        let expected = (a0 / (w * w)) / ((1.0 - r * r).powi(2) + (2.0 * z * r).powi(2)).sqrt();
        let late_peak = states(&exact(t, z, dt), &accel)
            .skip(n - 3000)
            .fold(0.0_f64, |m, (u, _)| m.max(u.abs()));
        let rel = (late_peak - expected).abs() / expected;
        assert!(
            rel < 1e-5,
            "steady amplitude {late_peak} vs {expected} (rel {rel:e})"
        );
    }

    /// The reference has no Newmark of its own: asked for one it refuses, rather than
    /// answer with the exact method under another name.
    #[test]
    fn reference_backend_refuses_newmark() {
        let rec = crate::bench::broadband_record("r", 100, 0.01, 1);
        let grid = OscillatorGrid::new(vec![0.0, 1.0], vec![0.05]).unwrap();
        let newmark = ResponseOptions {
            method: crate::response::Method::NewmarkAverage,
            ..Default::default()
        };
        assert!(matches!(
            ReferenceBackend.compute_one(&rec, &grid, &newmark),
            Err(ResponseError::Unsupported(m)) if m.contains("newmark-average")
        ));
    }

    #[test]
    fn rigid_oscillator_gives_pga() {
        let accel = [0.0, 0.3, -1.2, 0.5];
        let p = oscillator_peaks(
            Oscillator {
                period_s: 0.0,
                damping: 0.05,
            },
            0.01,
            &accel,
            PeakMode::Exact,
        );
        assert_eq!(p.sa_mps2, 1.2);
        assert_eq!(p.sd_m, 0.0);
    }
}
