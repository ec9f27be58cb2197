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
//! A step's vector work is done in passes: the elastic whole step and the cheap tests for
//! every lane (after a lane's first yield, [`cheap_bound_u`] with no square root or
//! division, which decides most of its elastic steps); the EPP plastic whole step, and the
//! Hermite bounds (square roots and divisions, most of a step's cost), only in a step where
//! some lane needs them (7 % of the bench's group-steps for the Hermite bounds, counted);
//! then the decisions.
//!
//! The strength search is run in rounds ([`record_spectra`]): the elastic peaks of every
//! oscillator; then scan point i of every oscillator still scanning; then one bisection of
//! every (oscillator, target) still searching ([`super::spectrum::Search`]) — each round
//! one side-by-side run, each system the one [`super::spectrum::oscillator_spectra`] would
//! run, so the spectra are bit for bit the same.
//!
//! Until it first yields a system moves exactly as its oscillator's elastic system does, so
//! the elastic run of round 0 leaves checkpoints ([`Checkpoint`]) and every later system
//! starts at the latest one it is proved to pass unchanged, instead of from rest: the steps
//! before it are not integrated again (they still count as system-steps: their results are
//! the system's own, bit for bit, tested). This skips a fifth of the system-steps on the
//! bench's synthetic records and on the nine bundled PEER records (measured), and almost
//! every exact within-step peak read before the first yield, which was a fifth of the run
//! time (perf).

use super::oscillator::{ExactOscillator, Lane, LaneTerms, Response, System};
use super::spectrum::{OscillatorSpectra, Search, SpectrumOptions, StrengthPoint};
use crate::grid::Oscillator;
use crate::response::within_step::{
    ScreenTerms, cheap_bound_u, hermite_bound_u, plastic_velocity_low,
};

/// Systems a group advances side by side: one AVX-512 register of f64, two of AVX2.
pub const LANES: usize = 8;

/// Run every system of `oscs` (all for records sampled at the same dt) over `accel_mps2`
/// from rest; the responses in `oscs`' order, each what [`ExactOscillator::run`] returns.
pub fn run_side_by_side(oscs: &[ExactOscillator], accel_mps2: &[f64]) -> Vec<Response> {
    let starts = vec![Start::REST; oscs.len()];
    run_from(oscs, &starts, accel_mps2, None)
}

/// Steps between the checkpoints the elastic run leaves ([`Checkpoint`]).
const CHECKPOINT_STEPS: usize = 16;

/// The state of an elastic system (round 0) before step `c·CHECKPOINT_STEPS`, for the
/// systems of the same oscillator that have not yielded by then to start from.
///
/// Before its first yield a system moves exactly as the elastic one does: the same
/// recurrence on the same numbers, the same peak (u_p = 0, w = u, level = u_y). It takes
/// each of those steps as the elastic system does, bit for bit, as long as the step's
/// whole-step test passes at its own level: |u1| < u_y and, where the step may peak inside,
/// the Hermite bound ≤ u_y ([`ExactOscillator::whole_step`], and the lanes' copy of it).
/// `reach` is the largest of those two numbers over every step before the checkpoint, so a
/// system with u_y > reach would have reached the checkpoint in this very state; starting
/// it there skips steps whose results are known, and changes no bit (tested).
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct Checkpoint {
    u: f64,
    v: f64,
    u_max: f64,
    reach: f64,
}

/// Where a system starts: at record step `step` in state `lane` (rest: step 0, at rest).
#[derive(Debug, Clone, Copy)]
struct Start {
    step: usize,
    lane: Lane,
}

impl Start {
    const REST: Start = Start {
        step: 0,
        lane: Lane::AT_REST,
    };

    /// The latest checkpoint a system of yield displacement `uy_m` passes unchanged.
    fn from_checkpoints(cps: &[Checkpoint], uy_m: f64) -> Start {
        let c = cps.partition_point(|cp| cp.reach < uy_m);
        if c == 0 {
            return Start::REST;
        }
        let cp = cps[c - 1];
        let mut lane = Lane::AT_REST;
        (lane.u, lane.v, lane.r.u_max_m) = (cp.u, cp.v, cp.u_max);
        Start {
            step: (c - 1) * CHECKPOINT_STEPS,
            lane,
        }
    }
}

/// Run every system of `oscs` from its start ([`Start`]); with `checkpoints`, also leave
/// each system's [`Checkpoint`]s there (for elastic systems, round 0).
fn run_from(
    oscs: &[ExactOscillator],
    starts: &[Start],
    accel_mps2: &[f64],
    mut checkpoints: Option<&mut Vec<Vec<Checkpoint>>>,
) -> Vec<Response> {
    let mut out = Vec::with_capacity(oscs.len());
    for (i, group) in oscs.chunks(LANES).enumerate() {
        let st = &starts[i * LANES..i * LANES + group.len()];
        let cps = checkpoints.as_deref_mut().map(|c| {
            let at = c.len();
            c.resize(at + group.len(), Vec::new());
            &mut c[at..]
        });
        out.extend(run_group(GroupRun {
            group,
            starts: st,
            accel: accel_mps2,
            checkpoints: cps,
        }));
    }
    out
}

/// One group's run: at most [`LANES`] systems, their starts, the record, and where to
/// leave the systems' checkpoints (round 0).
struct GroupRun<'a> {
    group: &'a [ExactOscillator],
    starts: &'a [Start],
    accel: &'a [f64],
    checkpoints: Option<&'a mut [Vec<Checkpoint>]>,
}

#[cfg(target_arch = "x86_64")]
fn run_group(run: GroupRun) -> Vec<Response> {
    if std::arch::is_x86_feature_detected!("avx512f") {
        // SAFETY: the feature was detected on this CPU just above.
        unsafe { run_group_avx512(run) }
    } else if std::arch::is_x86_feature_detected!("avx2") {
        // SAFETY: as above.
        unsafe { run_group_avx2(run) }
    } else {
        run_group_body(run)
    }
}

#[cfg(not(target_arch = "x86_64"))]
fn run_group(run: GroupRun) -> Vec<Response> {
    run_group_body(run)
}

// No "fma" among the features: Rust never contracts a·b + c into a fused multiply-add by
// itself, and the lanes must round exactly as the reference does.
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx512f")]
unsafe fn run_group_avx512(run: GroupRun) -> Vec<Response> {
    run_group_body(run)
}

#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2")]
unsafe fn run_group_avx2(run: GroupRun) -> Vec<Response> {
    run_group_body(run)
}

/// The lanes' [`ScreenTerms`], one array per term (structure of arrays, for the vector
/// loop), and each lane's as the within-step bounds take them.
struct Screens {
    two_xi_omega: [f64; LANES],
    omega2: [f64; LANES],
    inv_omega2: [f64; LANES],
    inv_omega: [f64; LANES],
    h_s: [f64; LANES],
    inv_h_s: [f64; LANES],
    margin: [f64; LANES],
}

impl Screens {
    #[inline(always)]
    fn lane(&self, i: usize) -> ScreenTerms {
        ScreenTerms {
            two_xi_omega: self.two_xi_omega[i],
            omega2: self.omega2[i],
            inv_omega2: self.inv_omega2[i],
            inv_omega: self.inv_omega[i],
            h_s: self.h_s[i],
            inv_h_s: self.inv_h_s[i],
            margin: self.margin[i],
        }
    }
}

/// One group of at most [`LANES`] systems. Lanes past the group's end repeat its last
/// system and are never read.
#[inline(always)]
fn run_group_body(run: GroupRun) -> Vec<Response> {
    let GroupRun {
        group,
        starts,
        accel,
        checkpoints: mut cps,
    } = run;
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
    let screens = Screens {
        two_xi_omega: col(&|t| t.screen.two_xi_omega),
        omega2: col(&|t| t.screen.omega2),
        inv_omega2: col(&|t| t.screen.inv_omega2),
        inv_omega: col(&|t| t.screen.inv_omega),
        h_s: col(&|t| t.screen.h_s),
        inv_h_s: col(&|t| t.screen.inv_h_s),
        margin: col(&|t| t.screen.margin),
    };
    let (ws_c, ws_k) = (screens.two_xi_omega, screens.omega2);
    // 1 where the vector loop may take this lane's whole steps, 0 where it leaves every
    // step to the reference (bilinear, or long steps).
    let simple: [bool; LANES] = std::array::from_fn(|i| terms[i].simple);

    // Lanes past the group's end start when the group does and are never read.
    let start: [Start; LANES] = std::array::from_fn(|i| starts[i.min(n - 1)]);
    let mut lanes: [Lane; LANES] = std::array::from_fn(|i| start[i].lane);
    let begin: [usize; LANES] = std::array::from_fn(|i| start[i].step);
    let col_lane =
        |f: &dyn Fn(&Lane) -> f64| -> [f64; LANES] { std::array::from_fn(|i| f(&lanes[i])) };
    let (mut u, mut v, mut up, mut sigma, mut umax) = (
        col_lane(&|l| l.u),
        col_lane(&|l| l.v),
        col_lane(&|l| l.up),
        col_lane(&|l| l.sigma()),
        col_lane(&|l| l.r.u_max_m),
    );
    // Whether the lane has not yielded yet (its elastic steps still raise the peak).
    let mut fresh: [bool; LANES] = std::array::from_fn(|i| lanes[i].r.yield_excursions == 0);
    // With checkpoints: the largest whole-step test value so far (Checkpoint::reach); a
    // lane the vector loop cannot vouch for (not simple) never shares its steps.
    let mut reach: [f64; LANES] =
        std::array::from_fn(|i| if simple[i] { 0.0 } else { f64::INFINITY });
    let recording = cps.is_some();
    let first = begin.iter().take(n).copied().min().unwrap_or(0);
    for k in first..accel.len().saturating_sub(1) {
        if let Some(cps) = cps.as_deref_mut()
            && k % CHECKPOINT_STEPS == 0
        {
            for (i, c) in cps.iter_mut().enumerate() {
                c.push(Checkpoint {
                    u: u[i],
                    v: v[i],
                    u_max: umax[i],
                    reach: reach[i],
                });
            }
        }
        let (a0, a1) = (accel[k], accel[k + 1]);
        // As yielding_full_step computes it.
        let slope = (a1 - a0) / dt_s;
        // Pass 1: the elastic branch's whole step and cheap tests for every lane.
        let mut w0 = [0.0_f64; LANES];
        let (mut w1, mut v1, mut pu1, mut pv1) =
            ([0.0; LANES], [0.0; LANES], [0.0; LANES], [0.0; LANES]);
        let (mut pacc0, mut pacc1) = ([0.0; LANES], [0.0; LANES]);
        let (mut cheap_e, mut may_peak) = ([false; LANES], [false; LANES]);
        let mut level = [0.0_f64; LANES];
        let mut cheap_inside = [false; LANES];
        let (mut need_e, mut need_p) = ([false; LANES], [false; LANES]);
        for i in 0..LANES {
            // The elastic branch's whole step and its proof (whole_step, Branch::Elastic).
            let shift = one_minus_alpha[i] * up[i];
            w0[i] = u[i] - shift;
            w1[i] = a00[i] * w0[i] + a01[i] * v[i] + b00[i] * a0 + b10[i] * a1;
            v1[i] = a10[i] * w0[i] + a11[i] * v[i] + b01[i] * a0 + b11[i] * a1;
            let g1 = w1[i] + shift - up[i];
            level[i] = uy[i] - alpha[i] * up[i].abs();
            // WithinStep::may_peak_inside for the displacement: u' or u'' changes sign.
            let acc0 = -ws_c[i] * v[i] - ws_k[i] * w0[i] - a0;
            let acc1 = -ws_c[i] * v1[i] - ws_k[i] * w1[i] - a1;
            may_peak[i] = v[i] * v1[i] <= 0.0 || acc0 * acc1 <= 0.0;
            cheap_e[i] = g1.abs() < uy[i] && level[i] > 0.0;
            // After the first yield, where the cheap bound proves the step inside the
            // level, the Hermite bound is not needed (whole_step decides the same way).
            let screen = screens.lane(i);
            cheap_inside[i] = !fresh[i]
                && cheap_bound_u(&screen, (w0[i], v[i]), (w1[i], v1[i]), a0, a1) <= level[i];
            need_e[i] = sigma[i] == 0.0 && cheap_e[i] && may_peak[i] && !cheap_inside[i];
        }
        // The EPP plastic branch's whole step (yielding_full_step, α = 0), where some lane
        // is yielding (zeros elsewhere: no lane reads them then).
        if sigma.iter().any(|&s| s != 0.0) {
            for i in 0..LANES {
                let s = sigma[i];
                let g0 = -a0 - s * fy[i];
                pu1[i] = u[i] + p[0][i] * v[i] + p[1][i] * g0 - p[2][i] * slope;
                pv1[i] = p[3][i] * v[i] + p[4][i] * g0 - p[5][i] * slope;
                pacc0[i] = g0 - c[i] * v[i];
                pacc1[i] = -a1 - s * fy[i] - c[i] * pv1[i];
                need_p[i] = s != 0.0 && s * pv1[i] > 0.0 && pacc0[i] * pacc1[i] <= 0.0;
            }
        }
        // Pass 2, only where some lane needs it (its square roots and divisions are most of
        // a step's cost): the Hermite bound on max |w| over the step, as whole_step and
        // elastic_peak compute it (at most the level: the step stays elastic whatever the
        // other bounds say). ∞ where not computed: no lane reads it then.
        let mut bound = [f64::INFINITY; LANES];
        if need_e.iter().any(|&b| b) {
            for i in 0..LANES {
                let screen = screens.lane(i);
                bound[i] = hermite_bound_u(&screen, (w0[i], v[i]), (w1[i], v1[i]), a0, a1);
            }
        }
        // Pass 3, likewise: the proof that u' keeps its sign where u'' turns (plastic).
        let mut plastic_low = [-1.0_f64; LANES];
        if need_p.iter().any(|&b| b) {
            for i in 0..LANES {
                plastic_low[i] = plastic_velocity_low(
                    sigma[i],
                    (v[i], pacc0[i]),
                    (pv1[i], pacc1[i]),
                    c[i],
                    slope,
                    dt_s,
                );
            }
        }
        // Pass 4, every lane: the decision and the update.
        let mut taken = [false; LANES];
        for i in 0..LANES {
            // The peak before the first yield, as elastic_peak raises it: by the step's
            // end, the inside ruled out by the same bound.
            let end_peak = umax[i].max(w1[i].abs());
            let elastic_ok = cheap_e[i]
                && (!may_peak[i]
                    || cheap_inside[i]
                    || (bound[i] <= level[i] && (!fresh[i] || bound[i] <= end_peak)));
            let s = sigma[i];
            let plastic_ok =
                s * pv1[i] > 0.0 && (pacc0[i] * pacc1[i] > 0.0 || plastic_low[i] > 0.0);
            let elastic = s == 0.0;
            // A lane not started yet keeps its state and needs no fallback.
            let active = k >= begin[i];
            let ok = simple[i] && if elastic { elastic_ok } else { plastic_ok };
            let (nu, nv) = if elastic {
                (w1[i] + one_minus_alpha[i] * up[i], v1[i])
            } else {
                (pu1[i], pv1[i])
            };
            // The peak: an elastic step raises it only before the first yield (and then by
            // its end: no extremum inside); a yielding step by its end.
            let raise = if elastic { fresh[i] } else { true };
            let peak = if raise {
                umax[i].max(nu.abs())
            } else {
                umax[i]
            };
            let update = ok && active;
            u[i] = if update { nu } else { u[i] };
            v[i] = if update { nv } else { v[i] };
            umax[i] = if update { peak } else { umax[i] };
            taken[i] = ok || !active;
        }
        if recording {
            for i in 0..LANES {
                let z = w1[i].abs().max(if may_peak[i] { bound[i] } else { 0.0 });
                reach[i] = reach[i].max(z);
            }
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
    let system = |o: &Oscillator, fy_mps2: f64| System {
        period_s: o.period_s,
        damping: o.damping,
        hysteresis: opts.hysteresis,
        fy_mps2,
    };
    // Round 0: the elastic peaks (spectrum::elastic_peak_m: EPP with a strength no force
    // reaches, whatever the hysteresis).
    let elastic: Vec<ExactOscillator> = oscs
        .iter()
        .map(|o| ExactOscillator::new(System::elastic(o.period_s, o.damping), dt_s))
        .collect();
    let rest = vec![Start::REST; elastic.len()];
    let mut checkpoints = Vec::with_capacity(elastic.len());
    let mut out: Vec<OscillatorSpectra> =
        run_from(&elastic, &rest, accel_mps2, Some(&mut checkpoints))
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
    // Each system starts at the latest checkpoint of its oscillator's elastic run it passes
    // unchanged (Checkpoint), the systems ordered by that step so that a group's lanes
    // start close together (a lane not started yet still costs its group the vector work).
    let run_round = |out: &mut Vec<OscillatorSpectra>, jobs: &[(usize, f64)]| {
        let systems: Vec<System> = jobs
            .iter()
            .map(|&(o, fy_norm)| system(&oscs[o], fy_norm * out[o].f0_mps2))
            .collect();
        let starts: Vec<Start> = jobs
            .iter()
            .zip(&systems)
            .map(|(&(o, _), sys)| Start::from_checkpoints(&checkpoints[o], sys.uy_m()))
            .collect();
        let mut order: Vec<usize> = (0..jobs.len()).collect();
        order.sort_by_key(|&j| starts[j].step);
        // Prepared in the order they run (each once: the preparation builds tables).
        let sorted_systems: Vec<ExactOscillator> = order
            .iter()
            .map(|&j| ExactOscillator::new(systems[j], dt_s))
            .collect();
        let sorted_starts: Vec<Start> = order.iter().map(|&j| starts[j]).collect();
        let mut rs = vec![Response::default(); jobs.len()];
        for (&j, r) in order
            .iter()
            .zip(run_from(&sorted_systems, &sorted_starts, accel_mps2, None))
        {
            rs[j] = r;
        }
        jobs.iter()
            .zip(&systems)
            .zip(rs)
            .map(|((&(o, _), sys), r)| {
                out[o].system_steps += steps;
                (r.u_max_m / sys.uy_m(), r.u_max_m)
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

#[cfg(test)]
mod tests {
    use super::*;
    use crate::inelastic::Hysteresis;

    /// A deterministic broadband record: xorshift noise under a rising-then-decaying
    /// envelope, 3000 steps at 0.01 s, peak near 3 m/s².
    fn record() -> Vec<f64> {
        let mut x = 0x9e37_79b9_7f4a_7c15_u64;
        (0..3000)
            .map(|k| {
                x ^= x >> 12;
                x ^= x << 25;
                x ^= x >> 27;
                let r = (x.wrapping_mul(0x2545_f491_4f6c_dd1d) >> 11) as f64 / (1u64 << 53) as f64;
                let t = k as f64 * 0.01;
                3.0 * (2.0 * r - 1.0) * (t / 8.0).min(1.0) * (-(t - 8.0).max(0.0) / 6.0).exp()
            })
            .collect()
    }

    /// Systems started at their oscillator's checkpoints end bit for bit where the same
    /// systems run alone from rest end, for strengths from one that never yields to one
    /// that yields in the first seconds, both laws; and the checkpoints are really used:
    /// the strong systems start well into the record (else this test would prove nothing).
    #[test]
    fn checkpoint_starts_change_no_bit() {
        let accel = record();
        let dt = 0.01;
        for (period_s, damping) in [(0.1, 0.05), (0.5, 0.02), (2.0, 0.05)] {
            let elastic = [ExactOscillator::new(System::elastic(period_s, damping), dt)];
            let mut cps = Vec::new();
            let r0 = run_from(&elastic, &[Start::REST], &accel, Some(&mut cps))[0];
            assert_eq!(
                r0,
                elastic[0].run(&accel),
                "T={period_s}: the elastic run itself"
            );
            let k = crate::response::coefficients::omega(period_s).powi(2);
            let f0 = k * r0.u_max_m;
            for hysteresis in [Hysteresis::Epp, Hysteresis::Bilinear { alpha: 0.1 }] {
                let systems: Vec<ExactOscillator> = [1.2, 1.0, 0.8, 0.5, 0.2, 0.05]
                    .iter()
                    .map(|&f| {
                        let sys = System {
                            period_s,
                            damping,
                            hysteresis,
                            fy_mps2: f * f0,
                        };
                        ExactOscillator::new(sys, dt)
                    })
                    .collect();
                let starts: Vec<Start> = systems
                    .iter()
                    .map(|s| Start::from_checkpoints(&cps[0], s.system().uy_m()))
                    .collect();
                let got = run_from(&systems, &starts, &accel, None);
                for ((s, st), r) in systems.iter().zip(&starts).zip(&got) {
                    assert_eq!(
                        *r,
                        s.run(&accel),
                        "T={period_s} {hysteresis} fy={}: started at step {}",
                        s.system().fy_mps2,
                        st.step
                    );
                }
                // fy ≥ f0 never yields: its start is near the record's end; fy = 0.8 f0 at
                // least past the envelope's first second.
                assert!(starts[0].step > 2500, "T={period_s}: {}", starts[0].step);
                assert!(starts[2].step > 100, "T={period_s}: {}", starts[2].step);
            }
        }
    }
}
