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
//!
//! Where peaks are read (`--peaks`, docs/NUMERICS.md, "Where peaks are read"):
//! - `samples`: at the record's samples, as above.
//! - `peer`: at PEER's ns sub-step instants k + j/ns of each record step. Newmark's own
//!   sub-step count is raised to the least multiple of ns at or above the one asked for
//!   (auto or `--substeps`), so that those instants are Newmark sub-step ends, and the state
//!   is read at every (n/ns)-th of them. Raising n only refines the integration.
//! - `exact`: the continuous-time maximum of the motion Newmark itself assumes inside each
//!   sub-step: the relative acceleration constant at the mean of its end values (average
//!   acceleration, β = 1/4) or linear between them (linear acceleration, β = 1/6), so u is
//!   a cubic and u' a quadratic in τ (Chopra §5.4.1). The absolute acceleration is read
//!   as −(2ξω u' + ω² u) of that motion (the equation of motion's form, which the
//!   samples read too; the assumed ü itself jumps between sub-steps under average
//!   acceleration). Each extremum is a root of a polynomial of degree ≤ 2.

use super::peak_mode::peer_substeps;
use super::{
    Method, PeakMode, Peaks, RecordPeaks, ResponseError, ResponseOptions, Substeps, excitation,
    rigid_peaks,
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

/// Newmark sub-steps per sample, and every how many of them peaks are read, for `n` asked
/// for and the reading `mode` (module docs): (n, n) for `samples` and `exact`; for `peer`
/// n raised to a multiple of PEER's ns, read every n/ns.
pub fn substeps_and_reading(n: u32, mode: PeakMode, period_s: f64, dt_s: f64) -> (u32, u32) {
    let n = n.max(1);
    match mode {
        PeakMode::Samples | PeakMode::Exact => (n, n),
        PeakMode::Peer => {
            let ns = peer_substeps(period_s, dt_s);
            let n = n.div_ceil(ns) * ns;
            (n, n / ns)
        }
    }
}

/// Peaks of one oscillator by Newmark's method with `n` sub-steps per sample (raised for
/// `peer`, [`substeps_and_reading`]), read where `mode` says.
pub fn oscillator_peaks(
    method: Method,
    osc: Oscillator,
    dt_s: f64,
    n: u32,
    accel_mps2: &[f64],
    mode: PeakMode,
) -> Result<Peaks, ResponseError> {
    if osc.period_s == 0.0 {
        return Ok(rigid_peaks(accel_mps2));
    }
    let (gamma, beta) = gamma_beta(method);
    let (n, every) = substeps_and_reading(n, mode, osc.period_s, dt_s);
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
            if mode == PeakMode::Exact {
                let p = within_substep(method, h, (k, c), (u, v), (acc, acc + da));
                peaks.sd_m = peaks.sd_m.max(p.sd_m);
                peaks.sv_mps = peaks.sv_mps.max(p.sv_mps);
                peaks.sa_mps2 = peaks.sa_mps2.max(p.sa_mps2);
            }
            u += du;
            v += dv;
            acc += da;
            if (j + 1) % every == 0 {
                let at = -(c * v + k * u);
                peaks.sd_m = peaks.sd_m.max(u.abs());
                peaks.sv_mps = peaks.sv_mps.max(v.abs());
                peaks.sa_mps2 = peaks.sa_mps2.max(at.abs());
            }
        }
    }
    Ok(peaks)
}

/// The maxima over one sub-step of length `h` of the motion `method` assumes (module
/// docs), from state (u, v) with relative accelerations `acc` at its two ends; (k, c) are
/// ω² and 2ξω. The ends are included.
fn within_substep(
    method: Method,
    h: f64,
    (k, c): (f64, f64),
    (u0, v0): (f64, f64),
    (acc0, acc1): (f64, f64),
) -> Peaks {
    // ü(τ) = α0 + α1 τ over the sub-step.
    let (al0, al1) = match method {
        Method::NewmarkAverage => (0.5 * (acc0 + acc1), 0.0),
        _ => (acc0, (acc1 - acc0) / h),
    };
    let u = |t: f64| u0 + t * (v0 + t * (al0 / 2.0 + t * al1 / 6.0));
    let v = |t: f64| v0 + t * (al0 + t * al1 / 2.0);
    let g = |t: f64| k * u(t) + c * v(t);
    let mut p = Peaks::default();
    let mut read = |t: f64| {
        p.sd_m = p.sd_m.max(u(t).abs());
        p.sv_mps = p.sv_mps.max(v(t).abs());
        p.sa_mps2 = p.sa_mps2.max(g(t).abs());
    };
    read(0.0);
    read(h);
    let mut roots = Vec::with_capacity(5);
    // u' = v: v0 + α0 τ + (α1/2) τ²; v' = α0 + α1 τ; g' = k v + c ü.
    quadratic_roots(al1 / 2.0, al0, v0, &mut roots);
    quadratic_roots(0.0, al1, al0, &mut roots);
    quadratic_roots(
        k * al1 / 2.0,
        k * al0 + c * al1,
        k * v0 + c * al0,
        &mut roots,
    );
    // Reading all three quantities at every root only adds values inside the sub-step
    // that the motion takes, so the maximum of each is unchanged by the others' roots.
    for t in roots.into_iter().filter(|&t| t > 0.0 && t < h) {
        read(t);
    }
    p
}

/// Real roots of a x² + b x + c = 0 (a linear or constant equation where a, or a and b, are
/// zero), without cancellation (Press et al., Numerical Recipes, 3rd ed., eq. 5.6.4).
fn quadratic_roots(a: f64, b: f64, c: f64, out: &mut Vec<f64>) {
    if a == 0.0 {
        if b != 0.0 {
            out.push(-c / b);
        }
        return;
    }
    let disc = b * b - 4.0 * a * c;
    if disc < 0.0 {
        return;
    }
    let q = -0.5 * (b + b.signum() * disc.sqrt());
    if q != 0.0 {
        out.push(q / a);
        out.push(c / q);
    } else {
        out.push(0.0);
    }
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
            oscillator_peaks(opts.method, osc, record.dt_s, n, &accel, opts.peaks)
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
        let s = PeakMode::Samples;
        let e = oscillator_peaks(Method::NewmarkLinear, osc, 0.01, 1, &accel, s).unwrap_err();
        assert!(e.to_string().contains("unstable"), "{e}");
        assert!(oscillator_peaks(Method::NewmarkLinear, osc, 0.01, 2, &accel, s).is_ok());
        assert!(oscillator_peaks(Method::NewmarkAverage, osc, 0.01, 1, &accel, s).is_ok());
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
        let exact =
            reference::oscillator_peaks(osc, dt, &accel, crate::response::PeakMode::Samples).sd_m;
        let coarse = oscillator_peaks(
            Method::NewmarkAverage,
            osc,
            dt,
            1,
            &accel,
            PeakMode::Samples,
        )
        .unwrap()
        .sd_m;
        let n = auto_substeps(dt, osc.period_s);
        assert_eq!(n, 20);
        let fine = oscillator_peaks(
            Method::NewmarkAverage,
            osc,
            dt,
            n,
            &accel,
            PeakMode::Samples,
        )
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

    /// Peer's reading: n raised to the least multiple of PEER's ns, read every n/ns.
    #[test]
    fn peer_reading_lands_on_newmark_substeps() {
        // T = 0.05 s at dt = 0.01 s: ns = floor(2 − 0.01) + 1 = 2; auto n = 20.
        assert_eq!(
            substeps_and_reading(20, PeakMode::Peer, 0.05, 0.01),
            (20, 10)
        );
        // T = 0.03 s: ns = floor(3.333 − 0.01) + 1 = 4; auto n = ⌈33.3⌉ = 34 → 36, every 9.
        assert_eq!(auto_substeps(0.01, 0.03), 34);
        assert_eq!(
            substeps_and_reading(34, PeakMode::Peer, 0.03, 0.01),
            (36, 9)
        );
        assert_eq!(substeps_and_reading(1, PeakMode::Peer, 0.03, 0.01), (4, 1));
        assert_eq!(
            substeps_and_reading(34, PeakMode::Samples, 0.03, 0.01),
            (34, 34)
        );
        assert_eq!(
            substeps_and_reading(34, PeakMode::Exact, 0.03, 0.01),
            (34, 34)
        );
    }

    /// The assumed motions in closed form (k = c = 0, so the absolute-acceleration reading
    /// is 0): average acceleration with ü = −2 from (0, 1) over h = 1 is u = τ − τ², peak
    /// 1/4 at τ = 1/2; linear acceleration with ü from 0 to −6 is u = τ − τ³, peak
    /// 2/(3√3) at τ = 1/√3, and u' = 1 − 3τ² reaches −2 at τ = 1.
    #[test]
    fn within_substep_closed_forms() {
        let p = within_substep(
            Method::NewmarkAverage,
            1.0,
            (0.0, 0.0),
            (0.0, 1.0),
            (-2.0, -2.0),
        );
        assert!((p.sd_m - 0.25).abs() < 1e-15, "{p:?}");
        assert_eq!(p.sv_mps, 1.0);
        let p = within_substep(
            Method::NewmarkLinear,
            1.0,
            (0.0, 0.0),
            (0.0, 1.0),
            (0.0, -6.0),
        );
        assert!((p.sd_m - 2.0 / (3.0 * 3f64.sqrt())).abs() < 1e-15, "{p:?}");
        assert!((p.sv_mps - 2.0).abs() < 1e-15, "{p:?}");
        // k = 4, c = 0: the reading 4u peaks at 4 × the displacement peak.
        let p = within_substep(
            Method::NewmarkLinear,
            1.0,
            (4.0, 0.0),
            (0.0, 1.0),
            (0.0, -6.0),
        );
        assert!(
            (p.sa_mps2 - 8.0 / (3.0 * 3f64.sqrt())).abs() < 1e-14,
            "{p:?}"
        );
    }

    /// For each method, exact ≥ peer ≥ samples for every quantity (each reads at a
    /// superset of the other's instants), and each mode agrees with the exact method's
    /// reading in the same mode within Newmark's 0.5 % (module docs).
    #[test]
    fn modes_are_ordered_and_match_the_exact_method() {
        let dt = 0.01;
        let accel: Vec<f64> = (0..3000)
            .map(|k| {
                let t = k as f64 * dt;
                (2.0 * std::f64::consts::PI * (0.5 + 0.8 * t) * t).sin() * (-(t / 15.0)).exp()
            })
            .collect();
        for method in [Method::NewmarkAverage, Method::NewmarkLinear] {
            for &t in &[0.02, 0.05, 0.3, 2.0] {
                let osc = Oscillator {
                    period_s: t,
                    damping: 0.05,
                };
                let n = auto_substeps(dt, t);
                let get = |mode| oscillator_peaks(method, osc, dt, n, &accel, mode).unwrap();
                let [s, p, e] = [PeakMode::Samples, PeakMode::Peer, PeakMode::Exact].map(get);
                for (q, s, p, e) in [
                    ("SD", s.sd_m, p.sd_m, e.sd_m),
                    ("SV", s.sv_mps, p.sv_mps, e.sv_mps),
                    ("SA", s.sa_mps2, p.sa_mps2, e.sa_mps2),
                ] {
                    assert!(
                        e >= p && p >= s,
                        "{method} T={t} {q}: exact {e} peer {p} samples {s}"
                    );
                }
                for mode in [PeakMode::Samples, PeakMode::Peer, PeakMode::Exact] {
                    let nm = get(mode);
                    let ex = reference::oscillator_peaks(osc, dt, &accel, mode);
                    for (q, a, b) in [
                        ("SD", nm.sd_m, ex.sd_m),
                        ("SV", nm.sv_mps, ex.sv_mps),
                        ("SA", nm.sa_mps2, ex.sa_mps2),
                    ] {
                        assert!(
                            (a / b - 1.0).abs() < 0.005,
                            "{method} {mode} T={t} {q}: newmark {a} vs exact {b}"
                        );
                    }
                }
            }
        }
    }
}
