//! The fast CPU backend of the exact-branch integrator: many yielding systems under one
//! record advanced side by side, step by step, [`LANES`] at a time.
//!
//! One system alone is bound by the latency of its recurrence (each step waits for the
//! last: about 40 cycles a step on the development machine, measured with perf), so the
//! lanes of a group run the same step together, independent of each other: the whole steps
//! of every lane in one branch-free loop the compiler can vectorize, then the few lanes
//! whose step could not be taken whole ([`ExactOscillator::advance`]: a branch change inside
//! the step, or an extremum the cheap screen cannot rule out) one by one on the reference's
//! own code. The whole-step test here is [`ExactOscillator::whole_step`]'s on the same
//! numbers, in the same order, so every lane ends bit for bit where a lone
//! [`ExactOscillator::run`] ends (tested); what is left to the reference is only what this
//! test cannot prove.
//!
//! The strength search is run in rounds ([`record_spectra`]): the elastic peaks of every
//! oscillator; then scan point i of every oscillator still scanning; then one bisection of
//! every (oscillator, target) still searching ([`super::spectrum::Search`]) — each round
//! one side-by-side run, each system the one [`super::spectrum::oscillator_spectra`] would
//! run, so the spectra are bit for bit the same.

use super::oscillator::{ExactOscillator, Lane, LaneTerms, Response, System};
use super::spectrum::{OscillatorSpectra, Search, SpectrumOptions, StrengthPoint};
use crate::grid::Oscillator;
use crate::response::within_step::{ScreenTerms, hermite_bound_u, plastic_velocity_low};

/// Systems a group advances side by side: one AVX-512 register of f64, two of AVX2.
pub const LANES: usize = 8;

/// Run every system of `oscs` (all for records sampled at the same dt) over `accel_mps2`
/// from rest; the responses in `oscs`' order, each what [`ExactOscillator::run`] returns.
pub fn run_side_by_side(oscs: &[ExactOscillator], accel_mps2: &[f64]) -> Vec<Response> {
    let mut out = Vec::with_capacity(oscs.len());
    for group in oscs.chunks(LANES) {
        out.extend(run_group(group, accel_mps2));
    }
    out
}

#[cfg(target_arch = "x86_64")]
fn run_group(group: &[ExactOscillator], accel: &[f64]) -> Vec<Response> {
    if std::arch::is_x86_feature_detected!("avx512f") {
        // SAFETY: the feature was detected on this CPU just above.
        unsafe { run_group_avx512(group, accel) }
    } else if std::arch::is_x86_feature_detected!("avx2") {
        // SAFETY: as above.
        unsafe { run_group_avx2(group, accel) }
    } else {
        run_group_body(group, accel)
    }
}

#[cfg(not(target_arch = "x86_64"))]
fn run_group(group: &[ExactOscillator], accel: &[f64]) -> Vec<Response> {
    run_group_body(group, accel)
}

// No "fma" among the features: Rust never contracts a·b + c into a fused multiply-add by
// itself, and the lanes must round exactly as the reference does.
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx512f")]
unsafe fn run_group_avx512(group: &[ExactOscillator], accel: &[f64]) -> Vec<Response> {
    run_group_body(group, accel)
}

#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2")]
unsafe fn run_group_avx2(group: &[ExactOscillator], accel: &[f64]) -> Vec<Response> {
    run_group_body(group, accel)
}

/// One group of at most [`LANES`] systems. Lanes past the group's end repeat its first
/// system and are never read.
#[inline(always)]
fn run_group_body(group: &[ExactOscillator], accel: &[f64]) -> Vec<Response> {
    let n = group.len();
    assert!(n > 0 && n <= LANES, "a group holds 1 to {LANES} systems");
    let dt_s = group[0].lane_terms().dt_s;
    let terms: [LaneTerms; LANES] = std::array::from_fn(|i| group[i.min(n - 1)].lane_terms());
    assert!(
        terms.iter().all(|t| t.dt_s == dt_s),
        "systems run side by side share the record's dt"
    );
    // The whole-step terms, one array per term (structure of arrays, for the vector loop).
    let col =
        |f: &dyn Fn(&LaneTerms) -> f64| -> [f64; LANES] { std::array::from_fn(|i| f(&terms[i])) };
    let (a00, a01, a10, a11) = (
        col(&|t| t.a[0][0]),
        col(&|t| t.a[0][1]),
        col(&|t| t.a[1][0]),
        col(&|t| t.a[1][1]),
    );
    let (b00, b01, b10, b11) = (
        col(&|t| t.b0[0]),
        col(&|t| t.b0[1]),
        col(&|t| t.b1[0]),
        col(&|t| t.b1[1]),
    );
    let (uy, alpha, fy, c) = (
        col(&|t| t.uy),
        col(&|t| t.alpha),
        col(&|t| t.fy),
        col(&|t| t.c),
    );
    let one_minus_alpha = col(&|t| 1.0 - t.alpha);
    let p: [[f64; LANES]; 6] = std::array::from_fn(|j| col(&|t| t.plastic[j]));
    let (ws_c, ws_k, ws_inv_k, ws_h, ws_inv_h, margin) = (
        col(&|t| t.screen.two_xi_omega),
        col(&|t| t.screen.omega2),
        col(&|t| t.screen.inv_omega2),
        col(&|t| t.screen.h_s),
        col(&|t| t.screen.inv_h_s),
        col(&|t| t.screen.margin),
    );
    // 1 where the vector loop may take this lane's whole steps, 0 where it leaves every
    // step to the reference (bilinear, or long steps).
    let simple: [bool; LANES] = std::array::from_fn(|i| terms[i].simple);

    let mut lanes = [Lane::at_rest(); LANES];
    let (mut u, mut v, mut up, mut sigma, mut umax) = (
        [0.0_f64; LANES],
        [0.0_f64; LANES],
        [0.0_f64; LANES],
        [0.0_f64; LANES],
        [0.0_f64; LANES],
    );
    // Whether the lane has not yielded yet (its elastic steps still raise the peak).
    let mut fresh = [true; LANES];
    for k in 0..accel.len().saturating_sub(1) {
        let (a0, a1) = (accel[k], accel[k + 1]);
        // As yielding_full_step computes it.
        let slope = (a1 - a0) / dt_s;
        let mut taken = [false; LANES];
        for i in 0..LANES {
            // The elastic branch's whole step and its proof (whole_step, Branch::Elastic).
            let shift = one_minus_alpha[i] * up[i];
            let w0 = u[i] - shift;
            let w1 = a00[i] * w0 + a01[i] * v[i] + b00[i] * a0 + b10[i] * a1;
            let v1 = a10[i] * w0 + a11[i] * v[i] + b01[i] * a0 + b11[i] * a1;
            let g1 = w1 + shift - up[i];
            let level = uy[i] - alpha[i] * up[i].abs();
            // WithinStep::may_peak_inside for the displacement: u' or u'' changes sign.
            let acc0 = -ws_c[i] * v[i] - ws_k[i] * w0 - a0;
            let acc1 = -ws_c[i] * v1 - ws_k[i] * w1 - a1;
            let may_peak = v[i] * v1 <= 0.0 || acc0 * acc1 <= 0.0;
            // The Hermite bound on max |w| over the step, as whole_step and elastic_peak
            // compute it (where it is at most the level, the step stays elastic whatever
            // the other bounds say).
            let screen = ScreenTerms {
                two_xi_omega: ws_c[i],
                omega2: ws_k[i],
                inv_omega2: ws_inv_k[i],
                h_s: ws_h[i],
                inv_h_s: ws_inv_h[i],
                margin: margin[i],
            };
            let bound = hermite_bound_u(&screen, (w0, v[i]), (w1, v1), a0, a1);
            // The peak before the first yield, as elastic_peak raises it: by the step's
            // end, the inside ruled out by the same bound.
            let end_peak = umax[i].max(w1.abs());
            let elastic_ok = g1.abs() < uy[i]
                && level > 0.0
                && (!may_peak || (bound <= level && (!fresh[i] || bound <= end_peak)));
            // The EPP plastic branch's whole step (yielding_full_step, α = 0).
            let s = sigma[i];
            let g0 = -a0 - s * fy[i];
            let pu1 = u[i] + p[0][i] * v[i] + p[1][i] * g0 - p[2][i] * slope;
            let pv1 = p[3][i] * v[i] + p[4][i] * g0 - p[5][i] * slope;
            let pacc0 = g0 - c[i] * v[i];
            let pacc1 = -a1 - s * fy[i] - c[i] * pv1;
            let plastic_ok = s * pv1 > 0.0
                && (pacc0 * pacc1 > 0.0
                    || plastic_velocity_low(s, (v[i], pacc0), (pv1, pacc1), c[i], slope, dt_s)
                        > 0.0);
            let elastic = s == 0.0;
            let ok = simple[i] && if elastic { elastic_ok } else { plastic_ok };
            let (nu, nv) = if elastic {
                (w1 + shift, v1)
            } else {
                (pu1, pv1)
            };
            // The peak: an elastic step raises it only before the first yield (and then by
            // its end: no extremum inside); a yielding step by its end.
            let raise = if elastic { fresh[i] } else { true };
            let peak = if raise {
                umax[i].max(nu.abs())
            } else {
                umax[i]
            };
            u[i] = if ok { nu } else { u[i] };
            v[i] = if ok { nv } else { v[i] };
            umax[i] = if ok { peak } else { umax[i] };
            taken[i] = ok;
        }
        for i in 0..n {
            if taken[i] {
                continue;
            }
            let lane = &mut lanes[i];
            (lane.u, lane.v, lane.up, lane.r.u_max_m) = (u[i], v[i], up[i], umax[i]);
            lane.set_sigma(sigma[i]);
            group[i].advance(lane, k, a0, a1, None);
            (u[i], v[i], up[i], umax[i]) = (lane.u, lane.v, lane.up, lane.r.u_max_m);
            sigma[i] = lane.sigma();
            fresh[i] = lane.r.yield_excursions == 0;
        }
    }
    (0..n)
        .map(|i| {
            let mut lane = lanes[i];
            (lane.u, lane.v, lane.up, lane.r.u_max_m) = (u[i], v[i], up[i], umax[i]);
            lane.set_sigma(sigma[i]);
            group[i].finish(lane)
        })
        .collect()
}

/// Both spectra of every oscillator of `oscs` under one record (exact-branch method), as
/// [`super::spectrum::oscillator_spectra`] gives them one by one, computed in rounds of
/// side-by-side runs (module docs). `opts` must have passed [`SpectrumOptions::validate`].
pub fn record_spectra(
    oscs: &[Oscillator],
    dt_s: f64,
    accel_mps2: &[f64],
    opts: &SpectrumOptions,
) -> Vec<OscillatorSpectra> {
    let steps = accel_mps2.len().saturating_sub(1) as u64;
    let system = |o: &Oscillator, fy_mps2: f64| {
        ExactOscillator::new(
            System {
                period_s: o.period_s,
                damping: o.damping,
                hysteresis: opts.hysteresis,
                fy_mps2,
            },
            dt_s,
        )
    };
    // Round 0: the elastic peaks (spectrum::elastic_peak_m: EPP with a strength no force
    // reaches, whatever the hysteresis).
    let elastic: Vec<ExactOscillator> = oscs
        .iter()
        .map(|o| ExactOscillator::new(System::elastic(o.period_s, o.damping), dt_s))
        .collect();
    let mut out: Vec<OscillatorSpectra> = run_side_by_side(&elastic, accel_mps2)
        .iter()
        .zip(oscs)
        .map(|(r, o)| {
            let k = crate::response::coefficients::omega(o.period_s).powi(2);
            OscillatorSpectra {
                period_s: o.period_s,
                damping: o.damping,
                u0_m: r.u_max_m,
                f0_mps2: k * r.u_max_m,
                ductility: Vec::new(),
                strength: Vec::new(),
                system_steps: steps,
            }
        })
        .collect();
    let k_of = |o: &OscillatorSpectra| crate::response::coefficients::omega(o.period_s).powi(2);
    let yields = |o: &OscillatorSpectra| !(o.f0_mps2.is_nan() || o.f0_mps2 <= 0.0);
    // (μ, u_max) of the systems (oscillator index, f̄y), one side-by-side run, counted.
    let run_round = |out: &mut Vec<OscillatorSpectra>, jobs: &[(usize, f64)]| {
        let systems: Vec<ExactOscillator> = jobs
            .iter()
            .map(|&(o, fy_norm)| system(&oscs[o], fy_norm * out[o].f0_mps2))
            .collect();
        let rs = run_side_by_side(&systems, accel_mps2);
        jobs.iter()
            .zip(&systems)
            .zip(rs)
            .map(|((&(o, _), sys), r)| {
                out[o].system_steps += steps;
                (r.u_max_m / sys.system().uy_m(), r.u_max_m)
            })
            .collect::<Vec<_>>()
    };
    // Constant-strength rows (R > 1 yields; R ≤ 1 is the elastic response itself).
    let strength_jobs: Vec<(usize, f64)> = (0..oscs.len())
        .filter(|&o| yields(&out[o]))
        .flat_map(|o| {
            opts.strength_reductions
                .iter()
                .filter(|&&r| r > 1.0)
                .map(move |&r| (o, 1.0 / r))
        })
        .collect();
    let strength_results = run_round(&mut out, &strength_jobs);
    // The scan, one point a round for every oscillator still scanning.
    let strengths = opts.scan.strengths();
    let stop = opts.scan_stop_ductility();
    let mut scans: Vec<Vec<(f64, f64)>> = vec![Vec::new(); oscs.len()];
    let mut scanning: Vec<usize> = if opts.ductilities.is_empty() {
        Vec::new()
    } else {
        (0..oscs.len()).filter(|&o| yields(&out[o])).collect()
    };
    for &f in &strengths {
        if scanning.is_empty() {
            break;
        }
        let jobs: Vec<(usize, f64)> = scanning.iter().map(|&o| (o, f)).collect();
        let rs = run_round(&mut out, &jobs);
        for (&o, r) in scanning.iter().zip(&rs) {
            scans[o].push(*r);
        }
        scanning.retain(|&o| scans[o].last().is_some_and(|r| r.0 < stop));
    }
    // The searches, one bisection a round for every (oscillator, target) still searching.
    let mut searches: Vec<(usize, Search)> = (0..oscs.len())
        .filter(|&o| yields(&out[o]) && !opts.ductilities.is_empty())
        .flat_map(|o| {
            let (f0, k) = (out[o].f0_mps2, k_of(&out[o]));
            let scan = &scans[o];
            let strengths = &strengths[..scan.len()];
            opts.ductilities
                .iter()
                .map(move |&t| (o, Search::new(t, strengths, scan, f0, k)))
        })
        .collect();
    loop {
        let active: Vec<usize> = (0..searches.len())
            .filter(|&j| searches[j].1.next_strength().is_some())
            .collect();
        if active.is_empty() {
            break;
        }
        let jobs: Vec<(usize, f64)> = active
            .iter()
            .map(|&j| {
                (
                    searches[j].0,
                    searches[j].1.next_strength().expect("active"),
                )
            })
            .collect();
        let rs = run_round(&mut out, &jobs);
        for (&j, r) in active.iter().zip(rs) {
            searches[j].1.update(r);
        }
    }
    for (o, s) in searches {
        out[o].ductility.push(s.point());
    }
    let mut strength_results = strength_jobs.iter().zip(strength_results);
    for (o, spectra) in out.iter_mut().enumerate() {
        if !yields(spectra) {
            continue;
        }
        let (u0, f0, k) = (spectra.u0_m, spectra.f0_mps2, k_of(spectra));
        for &r in &opts.strength_reductions {
            let point = StrengthPoint::at(r, u0, f0, k, || {
                let (&(jo, _), res) = strength_results.next().expect("a run per R > 1");
                debug_assert_eq!(jo, o);
                res
            });
            spectra.strength.push(point);
        }
    }
    out
}
