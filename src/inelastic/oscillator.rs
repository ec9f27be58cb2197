//! The yielding single-degree-of-freedom oscillator, integrated exactly within each linear
//! branch of its force–deformation law (docs/INELASTIC.md, "The exact-branch integrator").
//!
//! Per unit mass (m = 1, forces in m/s²), from rest, under the ground acceleration a(t)
//! taken as a straight line between samples:
//!
//! u'' + c·u' + fs(u, history) = −a(t),   c = 2ξω,  k = ω² (the initial stiffness),
//!
//! with the viscous damping on the initial stiffness and kept through yielding (Chopra,
//! Dynamics of Structures, 5th ed., §7.1 and eq. 7.3.1: ξ is defined on k and m, the
//! convention every constant-ductility spectrum of ch. 7 uses).
//!
//! Force–deformation laws ([`Hysteresis`]): a linear spring αk in parallel with an
//! elastic–perfectly-plastic spring of stiffness (1 − α)k and yield force (1 − α)fy; u_p is
//! the plastic spring's plastic deformation and u_y = fy/k:
//!
//! fs = αk·u + (1 − α)k·(u − u_p),   |u − u_p| ≤ u_y.
//!
//! α = 0 is elastic–perfectly-plastic (EPP, Chopra §7.1.2), 0 < α ≤ 1 bilinear with
//! kinematic hardening (post-yield stiffness αk). Two kinds of branch follow:
//!
//! - Elastic, |u − u_p| < u_y (u_p fixed): fs = k·(u − (1 − α)u_p), so w = u − (1 − α)u_p
//!   is a linear oscillator (ω, ξ) under −a(t): the same exact recurrence and within-step
//!   solution as the elastic spectra ([`crate::response::coefficients`],
//!   [`crate::response::within_step`]).
//! - Yielding in direction σ = ±1 (u − u_p = σu_y, σu' ≥ 0): fs = αk·u + σ(1 − α)fy. For
//!   α > 0, w = u + σ(1 − α)u_y/α is a linear oscillator of stiffness αk: ω_b = ω√α and
//!   ξ_b = c/(2ω_b) = ξ/√α, which is overdamped (ξ_b ≥ 1) where α ≤ ξ²; the within-step
//!   solution covers ξ_b ≥ 1. For α = 0 (EPP) the stiffness is 0: u'' + c·u' = −a(t) − σfy,
//!   a damped free mass under a force, solved in closed form with the φ-functions
//!   φ_j(x) = Σ_n xⁿ/(n + j)! (no cancellation for small c·τ, exact at c = 0):
//!   u'(τ) = u0'·e^{−cτ} + g0·τ·φ1(−cτ) − s·τ²·φ2(−cτ),
//!   u(τ) = u0 + u0'·τ·φ1(−cτ) + g0·τ²·φ2(−cτ) − s·τ³·φ3(−cτ),
//!   with g0 = −a0 − σfy and s the input's slope.
//!
//! Each step is split where the branch changes: at yielding (|u − u_p| reaching u_y in an
//! elastic branch) and at unloading (u' reaching 0 in a yielding branch). The instant is
//! found on the closed-form state to [`ROOT_TOL`] of the step, after the step has been cut
//! so that the function whose root is wanted is monotone on each part (the same argument as
//! [`crate::response::within_step`]: the second derivative of u − u_p, and the first of u'
//! in a hardening branch, is a free vibration with at most one zero in a quarter of its
//! damped period; in the EPP plastic branch u'' + s/c decays exponentially, so u'' is
//! monotone).
//!
//! Peak |u| in continuous time: before the first yield the elastic within-step extremum
//! (`--peaks exact`); after it, max |u| is reached at a yielding branch's end (unloading,
//! u' = 0, or the record's end), because in the elastic range u lies within
//! [u_p − u_y, u_p + u_y] and u_p moves only while yielding, so max over history of
//! u_p + u_y is the displacement at the end of a positive excursion (and likewise for the
//! negative side). u is monotone within a yielding branch. So the peak is read exactly
//! at the ends of branches, with the samples included for good measure.

use crate::grid::Oscillator;
use crate::response::coefficients::{self, Coefficients};
use crate::response::within_step::{Quantity, Start, WithinStep, plastic_velocity_low};

use super::InelasticError;

/// Root-finding tolerance on split instants, as a fraction of the record step.
pub const ROOT_TOL: f64 = 1e-10;

/// Branch switches allowed within one record step before the step is closed as it stands:
/// a guard against cycling at an exact tangency (acceleration exactly 0 at an unloading
/// point), which real records do not reach.
const MAX_SWITCHES_PER_STEP: u32 = 64;

/// The force–deformation law (`--hysteresis`).
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Hysteresis {
    /// Elastic–perfectly-plastic (Chopra §7.1.2).
    Epp,
    /// Bilinear with kinematic hardening, post-yield stiffness `alpha`·k, 0 < alpha ≤ 1.
    Bilinear { alpha: f64 },
}

impl Hysteresis {
    /// α, the post-yield stiffness ratio (0 for EPP).
    pub fn alpha(self) -> f64 {
        match self {
            Hysteresis::Epp => 0.0,
            Hysteresis::Bilinear { alpha } => alpha,
        }
    }

    /// As `--hysteresis` takes it and `inelastic.csv` writes it: `epp`, `bilinear:0.05`.
    pub fn name(self) -> String {
        match self {
            Hysteresis::Epp => "epp".into(),
            Hysteresis::Bilinear { alpha } => format!("bilinear:{alpha}"),
        }
    }
}

impl std::fmt::Display for Hysteresis {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(&self.name())
    }
}

impl std::str::FromStr for Hysteresis {
    type Err = InelasticError;
    fn from_str(s: &str) -> Result<Self, Self::Err> {
        let t = s.trim().to_ascii_lowercase();
        if t == "epp" {
            return Ok(Hysteresis::Epp);
        }
        let bad = || InelasticError::Hysteresis(s.to_string());
        let alpha: f64 = t
            .strip_prefix("bilinear:")
            .ok_or_else(bad)?
            .trim()
            .parse()
            .map_err(|_| bad())?;
        if alpha > 0.0 && alpha <= 1.0 {
            Ok(Hysteresis::Bilinear { alpha })
        } else {
            Err(bad())
        }
    }
}

/// One yielding oscillator: unit mass, period and damping on the initial stiffness, yield
/// force per unit mass.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct System {
    pub period_s: f64,
    pub damping: f64,
    pub hysteresis: Hysteresis,
    /// fy/m, m/s² (the yield pseudo-acceleration).
    pub fy_mps2: f64,
}

impl System {
    /// The elastic system of (T, ξ): a strength no force reaches, so every step stays in
    /// the elastic branch (how f0 is computed: the same integrator, the same peak reading).
    pub fn elastic(period_s: f64, damping: f64) -> Self {
        System {
            period_s,
            damping,
            hysteresis: Hysteresis::Epp,
            fy_mps2: f64::INFINITY,
        }
    }

    /// k/m = ω², 1/s².
    pub fn k_per_kg(&self) -> f64 {
        let w = coefficients::omega(self.period_s);
        w * w
    }

    /// u_y = fy/k, m.
    pub fn uy_m(&self) -> f64 {
        self.fy_mps2 / self.k_per_kg()
    }
}

/// What one run of a yielding oscillator over a record leaves.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Response {
    /// max |u| over the record, continuous time, m.
    pub u_max_m: f64,
    /// Yielding branches entered.
    pub yield_excursions: u32,
    /// Energy dissipated by yielding per unit mass, (1 − α)fy·Σ|Δu_p|, J/kg.
    pub hysteretic_energy_jpkg: f64,
    /// u_p at the record's end (the permanent set of an EPP system at rest), m.
    pub plastic_m: f64,
    /// The state at the record's end, m and m/s.
    pub u_end_m: f64,
    pub v_end_mps: f64,
    /// Steps split at a branch change (for the bench: how often the slow path runs).
    pub splits: u64,
}

/// A branch change, as [`ExactOscillator::run_traced`] reports it.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Event {
    /// Record step k (the event lies between samples k and k + 1).
    pub step: usize,
    /// Time from sample k, s.
    pub tau_s: f64,
    /// +1 or −1: yielding in that direction starts; 0: unloading.
    pub yield_direction: i8,
    /// u − u_p (yield) or u' (unloading) of the closed-form state at tau_s, before the
    /// state is set exactly on the branch boundary: σu_y and 0 to the root's accuracy.
    pub residual_value: f64,
    /// That quantity's rate at tau_s (u' or u''), per s: the root's error in time is
    /// |residual − boundary| / |rate|.
    pub rate: f64,
}

/// One sample of the history (`Outputs per step` of issue 12).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Sample {
    pub u_m: f64,
    pub u_max_m: f64,
    pub yield_excursions: u32,
    pub hysteretic_energy_jpkg: f64,
}

/// The linear branch a system is on: elastic, or yielding in direction σ = ±1.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) enum Branch {
    Elastic,
    Yielding(f64),
}

/// The state of one system between record steps ([`ExactOscillator::advance`]), so that
/// many systems can be advanced step by step side by side (the lockstep CPU backend).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Lane {
    pub(crate) u: f64,
    pub(crate) v: f64,
    /// u_p, the plastic spring's plastic deformation.
    pub(crate) up: f64,
    pub(crate) branch: Branch,
    /// u_p at the start of the current yielding branch (for the dissipated energy).
    pub(crate) up_start: f64,
    /// What has accumulated so far (peak, excursions, energy, splits).
    pub(crate) r: Response,
}

impl Lane {
    /// From rest, elastic.
    pub(crate) const AT_REST: Lane = Lane {
        u: 0.0,
        v: 0.0,
        up: 0.0,
        branch: Branch::Elastic,
        up_start: 0.0,
        r: Response {
            u_max_m: 0.0,
            yield_excursions: 0,
            hysteretic_energy_jpkg: 0.0,
            plastic_m: 0.0,
            u_end_m: 0.0,
            v_end_mps: 0.0,
            splits: 0,
        },
    };

    /// From rest, elastic.
    pub fn at_rest() -> Self {
        Self::AT_REST
    }
}

/// The state at a time inside a step.
#[derive(Debug, Clone, Copy)]
struct State {
    u: f64,
    v: f64,
    acc: f64,
    /// u''' from the branch's equation of motion differentiated once (the input's slope
    /// s): what Newton's method needs to find a zero of u''.
    jerk: f64,
}

/// One yielding oscillator prepared for records sampled at `dt_s`: everything that does
/// not depend on the record.
#[derive(Debug, Clone)]
pub struct ExactOscillator {
    sys: System,
    dt_s: f64,
    k: f64,
    c: f64,
    alpha: f64,
    uy: f64,
    /// Elastic branch over a full step: the recurrence on w = u − (1 − α)u_p.
    elastic_c: Coefficients,
    elastic_a: [[f64; 2]; 2],
    elastic: WithinStep,
    /// ω_d of the elastic branch (0 at and above critical damping).
    elastic_wd: f64,
    /// Hardening branch (α > 0): the recurrence and within-step solution on
    /// w = u + σ(1 − α)u_y/α, stiffness αk.
    hard: Option<Hardening>,
    /// EPP plastic branch over a full step (α = 0): u1 = u0 + pu·v0 + qu·g0 − ru·s,
    /// v1 = pv·v0 + qv·g0 − rv·s.
    plastic_full: [f64; 6],
}

#[derive(Debug, Clone)]
struct Hardening {
    c: Coefficients,
    a: [[f64; 2]; 2],
    within: WithinStep,
    wd: f64,
}

/// Terms of the φ series: 20 leave < 0.5^20/20! ≈ 4e-25.
const PHI_TERMS: usize = 20;

/// 1/m! for m = 0 .. PHI_TERMS + 2, built at compile time by the same products, in the same
/// order, as (1..=m).product() (so the series is bit for bit what it was when the table
/// was a closure called in the loop, which cost a third of the inelastic run time,
/// measured with perf).
const INV_FACTORIAL: [f64; PHI_TERMS + 3] = {
    let mut t = [0.0; PHI_TERMS + 3];
    let mut m = 0;
    while m < t.len() {
        let mut f = 1.0;
        let mut i = 1;
        while i <= m {
            f *= i as f64;
            i += 1;
        }
        t[m] = 1.0 / f;
        m += 1;
    }
    t
};

/// Series terms enough for φ_j(x) to rounding at |x| below each bound: the first term left
/// out, |x|ⁿ/(n + 1)!, is below 1e-18 (relative to φ_j ≥ 1/3! there). The split searches of
/// the EPP plastic branch evaluate φ at x = −c·τ with c·τ mostly below 0.1, where 11 terms
/// do what 20 did (perf: φ was a sixth of the run).
const PHI_TERMS_BELOW: [(f64, usize); 4] = [(1e-3, 6), (1e-2, 8), (0.1, 12), (0.5, PHI_TERMS)];

/// φ1, φ2, φ3 at x ≤ 0 (module docs): a series below |x| = 1/2, else from expm1.
pub(crate) fn phis(x: f64) -> (f64, f64, f64) {
    let ax = x.abs();
    if ax < 0.5 {
        let terms = PHI_TERMS_BELOW
            .iter()
            .find(|&&(bound, _)| ax < bound)
            .map_or(PHI_TERMS, |&(_, n)| n);
        // φ_j(x) = Σ_n xⁿ/(n + j)!, by Horner.
        let (mut p1, mut p2, mut p3) = (0.0, 0.0, 0.0);
        for n in (0..terms).rev() {
            p1 = INV_FACTORIAL[n + 1] + x * p1;
            p2 = INV_FACTORIAL[n + 2] + x * p2;
            p3 = INV_FACTORIAL[n + 3] + x * p3;
        }
        (p1, p2, p3)
    } else {
        let e = x.exp_m1();
        (
            e / x,
            (e - x) / (x * x),
            (e - x - 0.5 * x * x) / (x * x * x),
        )
    }
}

fn damped_frequency(w: f64, z: f64) -> f64 {
    if z < 1.0 {
        w * (1.0 - z * z).sqrt()
    } else {
        0.0
    }
}

impl ExactOscillator {
    pub fn new(sys: System, dt_s: f64) -> Self {
        assert!(
            sys.period_s > 0.0 && dt_s > 0.0 && sys.fy_mps2 > 0.0,
            "yielding oscillator needs T > 0, dt > 0 and fy > 0 (T = {} s, dt = {dt_s} s, fy = {} m/s²)",
            sys.period_s,
            sys.fy_mps2
        );
        let w = coefficients::omega(sys.period_s);
        let osc = Oscillator {
            period_s: sys.period_s,
            damping: sys.damping,
        };
        let elastic_c = coefficients::exact(osc, dt_s);
        let alpha = sys.hysteresis.alpha();
        let c = 2.0 * sys.damping * w;
        let hard = (alpha > 0.0).then(|| {
            let sa = alpha.sqrt();
            let o = Oscillator {
                period_s: sys.period_s / sa,
                damping: sys.damping / sa,
            };
            let cc = coefficients::exact(o, dt_s);
            Hardening {
                a: cc.a(),
                c: cc,
                within: WithinStep::new(o, dt_s),
                wd: damped_frequency(w * sa, sys.damping / sa),
            }
        });
        let (p1, p2, p3) = phis(-c * dt_s);
        let h = dt_s;
        let e = (-c * h).exp();
        ExactOscillator {
            sys,
            dt_s,
            k: w * w,
            c,
            alpha,
            uy: sys.fy_mps2 / (w * w),
            elastic_a: elastic_c.a(),
            elastic_c,
            elastic: WithinStep::new(osc, dt_s),
            elastic_wd: damped_frequency(w, sys.damping),
            hard,
            plastic_full: [h * p1, h * h * p2, h * h * h * p3, e, h * p1, h * h * p2],
        }
    }

    pub fn system(&self) -> System {
        self.sys
    }

    /// What the side-by-side backend ([`super::lockstep`]) needs to take the whole steps
    /// [`Self::whole_step`] takes, on the same numbers: the elastic recurrence, the EPP
    /// plastic branch's full-step terms, and the within-step solution's rates for its
    /// extremum screen. `simple` is false where that backend must leave every step to
    /// [`Self::advance`]: a hardening branch (bilinear) or an elastic step longer than a
    /// quarter of the damped period (the screen then always answers "may peak inside").
    pub(crate) fn lane_terms(&self) -> LaneTerms {
        LaneTerms {
            a: self.elastic_a,
            b0: self.elastic_c.b0,
            b1: self.elastic_c.b1,
            uy: self.uy,
            alpha: self.alpha,
            fy: self.sys.fy_mps2,
            c: self.c,
            plastic: self.plastic_full,
            screen: self.elastic.screen_terms(),
            dt_s: self.dt_s,
            simple: self.hard.is_none() && self.elastic.pieces() == 1,
        }
    }

    /// Run over `accel_mps2` (samples at dt) from rest.
    pub fn run(&self, accel_mps2: &[f64]) -> Response {
        self.run_traced(accel_mps2, None, None)
    }

    /// [`ExactOscillator::run`], also reporting every branch change and the history at
    /// every sample (index k: the state at sample k; sample 0 is rest).
    pub fn run_traced(
        &self,
        accel_mps2: &[f64],
        mut events: Option<&mut Vec<Event>>,
        mut history: Option<&mut Vec<Sample>>,
    ) -> Response {
        let mut lane = Lane::at_rest();
        if let Some(hs) = history.as_deref_mut() {
            hs.push(Sample {
                u_m: 0.0,
                u_max_m: 0.0,
                yield_excursions: 0,
                hysteretic_energy_jpkg: 0.0,
            });
        }
        for k in 0..accel_mps2.len().saturating_sub(1) {
            self.advance(
                &mut lane,
                k,
                accel_mps2[k],
                accel_mps2[k + 1],
                events.as_deref_mut(),
            );
            if let Some(hs) = history.as_deref_mut() {
                let e = self.energy_now(lane.branch, lane.u, lane.up_start, &lane.r);
                hs.push(Sample {
                    u_m: lane.u,
                    u_max_m: lane.r.u_max_m,
                    yield_excursions: lane.r.yield_excursions,
                    hysteretic_energy_jpkg: e,
                });
            }
        }
        self.finish(lane)
    }

    /// The response once the record has ended in `lane`'s state.
    pub fn finish(&self, lane: Lane) -> Response {
        let Lane {
            u,
            v,
            mut up,
            branch,
            up_start,
            mut r,
        } = lane;
        if let Branch::Yielding(sigma) = branch {
            let up_end = u - sigma * self.uy;
            r.hysteretic_energy_jpkg +=
                (1.0 - self.alpha) * self.sys.fy_mps2 * (up_end - up_start).abs();
            up = up_end;
        }
        r.u_max_m = r.u_max_m.max(u.abs());
        r.plastic_m = up;
        r.u_end_m = u;
        r.v_end_mps = v;
        r
    }

    /// Advance `lane` over record step k (samples a0 = a[k], a1 = a[k + 1]): the whole step
    /// by its branch's recurrence where that is proved to stay in the branch, else split at
    /// every branch change (module docs). Reporting each change to `events`.
    #[inline]
    pub fn advance(
        &self,
        lane: &mut Lane,
        k: usize,
        a0: f64,
        a1: f64,
        events: Option<&mut Vec<Event>>,
    ) {
        if !self.whole_step(lane, a0, a1) {
            self.split_step(lane, k, a0, a1, events);
        }
    }

    /// The step taken whole by its branch's recurrence, where that is proved to stay in the
    /// branch (the same test, on the same arithmetic, as the start of [`Self::split_step`]);
    /// `false` leaves `lane` as it was. Kept apart from the split search so that the common
    /// case is a short function (perf: the search's set-up, hoisted into every step, cost
    /// about half the run before).
    #[inline(always)]
    pub(crate) fn whole_step(&self, lane: &mut Lane, a0: f64, a1: f64) -> bool {
        match lane.branch {
            Branch::Elastic => {
                let (uy, alpha, up, v) = (self.uy, self.alpha, lane.up, lane.v);
                let shift = (1.0 - alpha) * up;
                let w0 = lane.u - shift;
                let (w1, v1) = crate::response::reference::step(
                    &self.elastic_a,
                    &self.elastic_c,
                    (w0, v),
                    a0,
                    a1,
                );
                let g1 = w1 + shift - up;
                let level = uy - alpha * up.abs();
                if !(g1.abs() < uy && level > 0.0) {
                    return false;
                }
                let (x0, x1) = ((w0, v), (w1, v1));
                let may_peak = self
                    .elastic
                    .may_peak_inside(Quantity::Displacement, x0, x1, a0, a1);
                // Before the first yield the step also raises the peak, which reads the same
                // Hermite bound: computed once for both.
                let fresh = lane.r.yield_excursions == 0;
                let fresh_bound =
                    (fresh && may_peak).then(|| self.elastic.hermite_bound_u(x0, x1, a0, a1));
                // |w| ≤ level over the step: no extremum inside, or a bound below the level.
                // After the first yield (the peak not read in elastic steps) the cheap bound
                // first, which decides most steps (the side-by-side lanes decide by it too);
                // then the Hermite bound (after an excursion the elastic vibration's crests
                // come within a fraction of a percent of the level, where only it is tight
                // enough); then the energy/Taylor bounds.
                let inside = !may_peak
                    || (!fresh && self.elastic.cheap_bound_u(x0, x1, a0, a1) <= level)
                    || fresh_bound.unwrap_or_else(|| self.elastic.hermite_bound_u(x0, x1, a0, a1))
                        <= level
                    || !self
                        .elastic
                        .exceeds(Quantity::Displacement, w0, v, a0, a1, level);
                if !inside {
                    return false;
                }
                if fresh {
                    lane.r.u_max_m =
                        self.elastic_peak_bounded(lane.r.u_max_m, x0, x1, a0, a1, fresh_bound);
                }
                (lane.u, lane.v) = (w1 + shift, v1);
                true
            }
            Branch::Yielding(sigma) => {
                match self.yielding_full_step(sigma, (lane.u, lane.v), a0, a1) {
                    Some((u1, v1)) => {
                        (lane.u, lane.v) = (u1, v1);
                        // u is monotone while yielding: its ends bound it.
                        lane.r.u_max_m = lane.r.u_max_m.max(u1.abs());
                        true
                    }
                    None => false,
                }
            }
        }
    }

    /// A step that [`Self::whole_step`] could not take whole (it is called only then):
    /// searched for branch changes and split at each.
    #[inline(never)]
    fn split_step(
        &self,
        lane: &mut Lane,
        k: usize,
        a0: f64,
        a1: f64,
        mut events: Option<&mut Vec<Event>>,
    ) {
        let h = self.dt_s;
        let uy = self.uy;
        let alpha = self.alpha;
        let Lane {
            mut u,
            mut v,
            mut up,
            mut branch,
            mut up_start,
            mut r,
        } = *lane;
        let slope = (a1 - a0) / h;
        let mut tau = 0.0_f64;
        let mut switches = 0;
        loop {
            match branch {
                Branch::Elastic => {
                    // (At τ = 0, advance() has tried the whole step by whole_step.)
                    let prep = self.prepare(branch, up, (u, v), a0 + slope * tau, slope);
                    let start = self.start_state(&prep, (u, v));
                    let states = Evaluated::new(self, &prep, h - tau);
                    let eval = |t: f64| {
                        let s = states.recall(t);
                        [s.u - up, s.v, s.acc, s.jerk]
                    };
                    let found = first_crossing(
                        &eval,
                        [start.u - up, start.v, start.acc, start.jerk],
                        h - tau,
                        self.pieces(self.elastic_wd, h - tau),
                        true,
                        &|g: f64| g.abs() >= uy,
                        &|g: f64| g.signum() * uy,
                        ROOT_TOL * h,
                    );
                    match found {
                        Some(t) => {
                            let s = states.recall(t);
                            let g = s.u - up;
                            let sigma = g.signum();
                            if let Some(ev) = events.as_deref_mut() {
                                ev.push(Event {
                                    step: k,
                                    tau_s: tau + t,
                                    yield_direction: sigma as i8,
                                    residual_value: g,
                                    rate: s.v,
                                });
                            }
                            u = up + sigma * uy;
                            v = s.v;
                            tau += t;
                            branch = Branch::Yielding(sigma);
                            r.yield_excursions += 1;
                            r.splits += 1;
                            up_start = up;
                        }
                        None => {
                            let s = states.recall(h - tau);
                            if tau == 0.0 && r.yield_excursions == 0 {
                                // A whole elastic step before the first yield (u_p = 0).
                                r.u_max_m =
                                    self.elastic_peak(r.u_max_m, (u, v), (s.u, s.v), a0, a1);
                            }
                            (u, v) = (s.u, s.v);
                            break;
                        }
                    }
                }
                Branch::Yielding(sigma) => {
                    let prep = self.prepare(branch, up, (u, v), a0 + slope * tau, slope);
                    let start = self.start_state(&prep, (u, v));
                    let states = Evaluated::new(self, &prep, h - tau);
                    let eval = |t: f64| {
                        let s = states.recall(t);
                        [sigma * s.v, sigma * s.acc, sigma * s.jerk, 0.0]
                    };
                    let wd = self.hard.as_ref().map_or(0.0, |hd| hd.wd);
                    let found = first_crossing(
                        &eval,
                        [sigma * start.v, sigma * start.acc, sigma * start.jerk, 0.0],
                        h - tau,
                        self.pieces(wd, h - tau),
                        false,
                        &|g: f64| g <= 0.0,
                        &|_| 0.0,
                        ROOT_TOL * h,
                    );
                    match found {
                        Some(t) => {
                            let s = states.recall(t);
                            if let Some(ev) = events.as_deref_mut() {
                                ev.push(Event {
                                    step: k,
                                    tau_s: tau + t,
                                    yield_direction: 0,
                                    residual_value: s.v,
                                    rate: s.acc,
                                });
                            }
                            u = s.u;
                            v = 0.0;
                            up = u - sigma * uy;
                            r.hysteretic_energy_jpkg +=
                                (1.0 - alpha) * self.sys.fy_mps2 * (up - up_start).abs();
                            r.u_max_m = r.u_max_m.max(u.abs());
                            tau += t;
                            branch = Branch::Elastic;
                            r.splits += 1;
                        }
                        None => {
                            let s = states.recall(h - tau);
                            (u, v) = (s.u, s.v);
                            break;
                        }
                    }
                }
            }
            switches += 1;
            if switches >= MAX_SWITCHES_PER_STEP {
                let prep = self.prepare(branch, up, (u, v), a0 + slope * tau, slope);
                let s = self.state(&prep, h - tau);
                (u, v) = (s.u, s.v);
                break;
            }
        }
        if matches!(branch, Branch::Yielding(_)) {
            // u is monotone while yielding: its ends bound it.
            r.u_max_m = r.u_max_m.max(u.abs());
        }
        *lane = Lane {
            u,
            v,
            up,
            branch,
            up_start,
            r,
        };
    }

    /// The dissipated energy counting the current excursion so far.
    fn energy_now(&self, branch: Branch, u: f64, up_start: f64, r: &Response) -> f64 {
        match branch {
            Branch::Elastic => r.hysteretic_energy_jpkg,
            Branch::Yielding(sigma) => {
                let p = u - sigma * self.uy;
                r.hysteretic_energy_jpkg
                    + (1.0 - self.alpha) * self.sys.fy_mps2 * (p - up_start).abs()
            }
        }
    }

    /// The running peak |u| raised by a whole elastic step from rest's branch (u_p = 0):
    /// its end, and its inside where the screen cannot rule a higher value out.
    fn elastic_peak(&self, peak: f64, x0: (f64, f64), x1: (f64, f64), a0: f64, a1: f64) -> f64 {
        let bound = self
            .elastic
            .may_peak_inside(Quantity::Displacement, x0, x1, a0, a1)
            .then(|| self.elastic.hermite_bound_u(x0, x1, a0, a1));
        self.elastic_peak_bounded(peak, x0, x1, a0, a1, bound)
    }

    /// [`Self::elastic_peak`] given its screen: `bound`, the Hermite bound where the step
    /// may peak inside, `None` where it cannot.
    fn elastic_peak_bounded(
        &self,
        peak: f64,
        x0: (f64, f64),
        x1: (f64, f64),
        a0: f64,
        a1: f64,
        bound: Option<f64>,
    ) -> f64 {
        let mut p = peak.max(x1.0.abs());
        if bound.is_some_and(|b| b > p)
            && self
                .elastic
                .exceeds(Quantity::Displacement, x0.0, x0.1, a0, a1, p)
        {
            p = p.max(self.elastic.max_abs_u(x0.0, x0.1, a0, a1));
        }
        p
    }

    /// Pieces no longer than a quarter of the damped period ω_d (one where ω_d = 0).
    fn pieces(&self, wd: f64, len: f64) -> usize {
        if wd > 0.0 {
            ((2.0 * len * wd / std::f64::consts::PI).ceil() as usize).max(1)
        } else {
            1
        }
    }

    /// A whole step in a yielding branch by its recurrence, if it provably does not unload
    /// inside: u' keeps its sign at both ends and u'' is monotone or keeps its sign, so u'
    /// has no zero inside. `None`: the step needs the search.
    fn yielding_full_step(
        &self,
        sigma: f64,
        (u, v): (f64, f64),
        a0: f64,
        a1: f64,
    ) -> Option<(f64, f64)> {
        let (u1, v1, acc0, acc1, pieces) = match &self.hard {
            None => {
                let g0 = -a0 - sigma * self.sys.fy_mps2;
                let s = (a1 - a0) / self.dt_s;
                let p = &self.plastic_full;
                let u1 = u + p[0] * v + p[1] * g0 - p[2] * s;
                let v1 = p[3] * v + p[4] * g0 - p[5] * s;
                let (acc0, acc1) = (
                    g0 - self.c * v,
                    -a1 - sigma * self.sys.fy_mps2 - self.c * v1,
                );
                // u' may turn inside and yet keep its sign: the Hermite bound proves it
                // (within_step::plastic_velocity_low; without it three in five of the
                // steps searched here found no unloading, measured on the bench).
                let keeps_sign = sigma * v1 > 0.0
                    && (acc0 * acc1 > 0.0
                        || plastic_velocity_low(
                            sigma,
                            (v, acc0),
                            (v1, acc1),
                            self.c,
                            s,
                            self.dt_s,
                        ) > 0.0);
                return keeps_sign.then_some((u1, v1));
            }
            Some(hd) => {
                let d = -sigma * (1.0 - self.alpha) * self.uy / self.alpha;
                let (w1, v1) = crate::response::reference::step(&hd.a, &hd.c, (u - d, v), a0, a1);
                let kb = self.alpha * self.k;
                (
                    w1 + d,
                    v1,
                    -a0 - self.c * v - kb * (u - d),
                    -a1 - self.c * v1 - kb * w1,
                    hd.within.pieces(),
                )
            }
        };
        // One piece: u'' has at most one zero inside (EPP: u'' monotone; hardening: a free
        // vibration within a quarter period), so u'' keeping its sign at both ends proves u'
        // monotone, and u' keeping its sign at both ends then proves no zero inside.
        let monotone = pieces == 1 && acc0 * acc1 > 0.0;
        (sigma * v1 > 0.0 && monotone).then_some((u1, v1))
    }

    /// A branch's start (state (u0, v0), input a(t) = a0 + s·t) prepared for the many
    /// instants [`Self::state`] is asked for in one search.
    fn prepare(&self, branch: Branch, up: f64, (u0, v0): (f64, f64), a0: f64, s: f64) -> Prepared {
        let h = self.dt_s;
        let kind = match branch {
            Branch::Elastic => {
                let d = (1.0 - self.alpha) * up;
                BranchStart::Elastic {
                    start: self.elastic.start(u0 - d, v0, a0, a0 + s * h),
                    d,
                }
            }
            Branch::Yielding(sigma) => match &self.hard {
                Some(hd) => {
                    let d = -sigma * (1.0 - self.alpha) * self.uy / self.alpha;
                    BranchStart::Hardening {
                        start: hd.within.start(u0 - d, v0, a0, a0 + s * h),
                        d,
                    }
                }
                None => BranchStart::Plastic {
                    u0,
                    v0,
                    g0: -a0 - sigma * self.sys.fy_mps2,
                },
            },
        };
        Prepared { kind, a0, s }
    }

    /// The state at the prepared branch start (u0, v0) itself, from the equation of motion
    /// (what [`Self::state`] at t = 0 gives to rounding, without a closed-form evaluation).
    fn start_state(&self, p: &Prepared, (u0, v0): (f64, f64)) -> State {
        let (acc, stiffness) = match p.kind {
            BranchStart::Elastic { d, .. } => (-p.a0 - self.c * v0 - self.k * (u0 - d), self.k),
            BranchStart::Hardening { d, .. } => {
                let kb = self.alpha * self.k;
                (-p.a0 - self.c * v0 - kb * (u0 - d), kb)
            }
            BranchStart::Plastic { g0, .. } => (g0 - self.c * v0, 0.0),
        };
        State {
            u: u0,
            v: v0,
            acc,
            jerk: -p.s - self.c * acc - stiffness * v0,
        }
    }

    /// The state at time t after the prepared branch start.
    fn state(&self, p: &Prepared, t: f64) -> State {
        let a_t = p.a0 + p.s * t;
        // By reference: a series start is 25 numbers, and a copy of it per evaluation
        // showed as memmove in perf.
        match &p.kind {
            BranchStart::Elastic { start, d } => {
                let (w, v) = self.elastic.state_from(start, t);
                let acc = -a_t - self.c * v - self.k * w;
                State {
                    u: w + *d,
                    v,
                    acc,
                    jerk: -p.s - self.c * acc - self.k * v,
                }
            }
            BranchStart::Hardening { start, d } => {
                let hd = self
                    .hard
                    .as_ref()
                    .expect("a hardening branch has its solution");
                let (w, v) = hd.within.state_from(start, t);
                let acc = -a_t - self.c * v - self.alpha * self.k * w;
                State {
                    u: w + *d,
                    v,
                    acc,
                    jerk: -p.s - self.c * acc - self.alpha * self.k * v,
                }
            }
            BranchStart::Plastic { u0, v0, g0 } => {
                let (u0, v0, g0) = (*u0, *v0, *g0);
                let s = p.s;
                let x = -self.c * t;
                let (p1, p2, p3) = phis(x);
                // e^x = 1 + x·φ1(x): no exp call in the search's inner loop.
                let v = v0 * (1.0 + x * p1) + g0 * t * p1 - s * t * t * p2;
                let u = u0 + v0 * t * p1 + g0 * t * t * p2 - s * t * t * t * p3;
                let acc = g0 - s * t - self.c * v;
                State {
                    u,
                    v,
                    acc,
                    jerk: -s - self.c * acc,
                }
            }
        }
    }
}

/// [`ExactOscillator::lane_terms`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct LaneTerms {
    pub a: [[f64; 2]; 2],
    pub b0: [f64; 2],
    pub b1: [f64; 2],
    pub uy: f64,
    pub alpha: f64,
    pub fy: f64,
    pub c: f64,
    pub plastic: [f64; 6],
    pub screen: crate::response::within_step::ScreenTerms,
    pub dt_s: f64,
    pub simple: bool,
}

impl Lane {
    /// The branch as a number: 0 elastic, σ = ±1 yielding.
    pub(crate) fn sigma(&self) -> f64 {
        match self.branch {
            Branch::Elastic => 0.0,
            Branch::Yielding(s) => s,
        }
    }

    pub(crate) fn set_sigma(&mut self, sigma: f64) {
        self.branch = if sigma == 0.0 {
            Branch::Elastic
        } else {
            Branch::Yielding(sigma)
        };
    }
}

/// A split search's closed-form states ([`ExactOscillator::state`]), keeping the two the
/// step goes on from: the last instant evaluated (where a root search stops,
/// [`root_newton`]) and the branch's end of the step (where nothing is found), so that
/// neither is evaluated twice. Each evaluation is a series of up to ~20 terms or exp, sin
/// and cos; with the start taken from the equation of motion ([`ExactOscillator::
/// start_state`]) and [`root_newton`]'s Hermite first guess this leaves 5.8 evaluations a
/// split step where there were 12.2 (counted on `bench --inelastic`).
struct Evaluated<'a> {
    osc: &'a ExactOscillator,
    prep: &'a Prepared,
    len: f64,
    last: std::cell::Cell<Option<(f64, State)>>,
    end: std::cell::Cell<Option<State>>,
}

impl<'a> Evaluated<'a> {
    fn new(osc: &'a ExactOscillator, prep: &'a Prepared, len: f64) -> Self {
        Evaluated {
            osc,
            prep,
            len,
            last: std::cell::Cell::new(None),
            end: std::cell::Cell::new(None),
        }
    }

    fn at(&self, t: f64) -> State {
        let s = self.osc.state(self.prep, t);
        self.last.set(Some((t, s)));
        if t == self.len {
            self.end.set(Some(s));
        }
        s
    }

    /// The state at t, evaluated again only if t is neither of the kept instants.
    fn recall(&self, t: f64) -> State {
        match (self.last.get(), self.end.get()) {
            (Some((lt, s)), _) if lt == t => s,
            (_, Some(s)) if t == self.len => s,
            _ => self.at(t),
        }
    }
}

/// A branch's start as [`ExactOscillator::prepare`] leaves it.
#[derive(Debug, Clone, Copy)]
enum BranchStart {
    /// The elastic branch's within-step start on w = u − d, d = (1 − α)u_p.
    Elastic { start: Start, d: f64 },
    /// The hardening branch's on w = u − d, d = −σ(1 − α)u_y/α.
    Hardening { start: Start, d: f64 },
    /// The EPP plastic branch: its start and g0 = −a0 − σfy.
    Plastic { u0: f64, v0: f64, g0: f64 },
}

#[derive(Debug, Clone, Copy)]
struct Prepared {
    kind: BranchStart,
    a0: f64,
    s: f64,
}

/// The first t in (0, len] where `crossed(g(t))`, with g not crossed at 0 (or on the
/// boundary and moving away from it), to within `tol`; `level(g)` is the value a crossing
/// ending at g passed. `eval(t)` = [g, g', g'', g'''] (g''' read only with `two_level`).
/// Every zero is found by Newton's method in a bracket ([`root_newton`]) with the next
/// derivative: with g'' (a derivative of 0 made every step of the plastic branch's g'
/// search a bisection, ~33 of them to the tolerance) and with g''' for g''.
///
/// `two_level`: g'' has at most one simple zero in each of `pieces` equal pieces, so
/// cutting there leaves g' monotone, and cutting at g''s zero leaves g monotone.
/// Otherwise g' has at most one zero in each piece and that one cut leaves g monotone. On
/// a monotone part g crosses exactly when its end does.
#[allow(clippy::too_many_arguments)]
fn first_crossing(
    eval: &impl Fn(f64) -> [f64; 4],
    at0: [f64; 4],
    len: f64,
    pieces: usize,
    two_level: bool,
    crossed: &impl Fn(f64) -> bool,
    level: &impl Fn(f64) -> f64,
    tol: f64,
) -> Option<f64> {
    // The zero of g⁽ʲ⁾ between two evaluated points where it changes sign (Newton's
    // method with g⁽ʲ⁺¹⁾), and the state there.
    let zero_of = |j: usize, (ta, a): (f64, [f64; 4]), (tb, b): (f64, [f64; 4])| {
        let m = root_newton(
            &|x| {
                let e = eval(x);
                (e[j], e[j + 1])
            },
            (ta, a[j], a[j + 1]),
            (tb, b[j], b[j + 1]),
            tol,
        );
        (m, eval(m))
    };
    let mut prev = (0.0, at0);
    for i in 1..=pieces {
        let t = if i == pieces {
            len
        } else {
            len * i as f64 / pieces as f64
        };
        let end = (t, eval(t));
        let mut second = [prev; 3];
        let mut n2 = 1;
        if two_level && prev.1[2] * end.1[2] < 0.0 {
            second[n2] = zero_of(2, prev, end);
            n2 += 1;
        }
        second[n2] = end;
        n2 += 1;
        let mut cuts = [prev; 5];
        let mut n = 1;
        for w in second[..n2].windows(2) {
            let (a, b) = (w[0], w[1]);
            if a.1[1] * b.1[1] < 0.0 {
                cuts[n] = zero_of(1, a, b);
                n += 1;
            }
            cuts[n] = b;
            n += 1;
        }
        for w in cuts[..n].windows(2) {
            let (a, b) = (w[0], w[1]);
            if b.0 > a.0 && crossed(b.1[0]) {
                // g monotone on [a, b], not crossed at a (or on the boundary and leaving
                // it), crossed at b: the one level b passed is crossed once.
                let lv = level(b.1[0]);
                let (fa, fb) = (a.1[0] - lv, b.1[0] - lv);
                if fb == 0.0 {
                    return Some(b.0);
                }
                if fa == 0.0 || fa * fb > 0.0 {
                    return Some(a.0);
                }
                return Some(root_newton(
                    &|x| {
                        let e = eval(x);
                        (e[0] - lv, e[1])
                    },
                    (a.0, fa, a.1[1]),
                    (b.0, fb, b.1[1]),
                    tol,
                ));
            }
        }
        prev = end;
    }
    None
}

/// The first guess of [`root_newton`]: the zero of the cubic Hermite interpolant of f on
/// [a, b] (f and f' at both ends, which the searches have), by three Newton steps on the
/// cubic from the regula falsi point, kept in the bracket. The cubic is within
/// h⁴/384·max|f''''| of f, so the guess starts Newton's method a step or two closer to
/// the zero than regula falsi does. Returns the regula falsi point where the cubic's steps
/// fail.
fn hermite_zero((a, fa, da): (f64, f64, f64), (b, fb, db): (f64, f64, f64)) -> f64 {
    let w = b - a;
    let falsi = fa / (fa - fb);
    // On x = (t − a)/w ∈ [0, 1]: H = fa + d0·x + c2·x² + c3·x³.
    let (d0, d1) = (w * da, w * db);
    let delta = fb - fa;
    let c2 = 3.0 * delta - 2.0 * d0 - d1;
    let c3 = d0 + d1 - 2.0 * delta;
    let mut x = falsi;
    for _ in 0..3 {
        let hx = fa + x * (d0 + x * (c2 + x * c3));
        let dhx = d0 + x * (2.0 * c2 + x * 3.0 * c3);
        x = (x - hx / dhx).clamp(0.0, 1.0);
    }
    if x.is_finite() && x > 0.0 && x < 1.0 {
        a + x * w
    } else {
        a + falsi * w
    }
}

/// A zero of a monotone f in [a, b] (f(a)·f(b) < 0) to `tol`, f' known: Newton's method
/// kept inside the bracket (Press et al., Numerical Recipes, 3rd ed., §9.4, `rtsafe`): a
/// Newton step where it stays strictly inside the bracket and at least halves the step
/// before it, else bisection. It stops once a step is ≤ `tol` and returns the point it
/// last evaluated, which is within that step of the zero (its state is at hand to the
/// caller, [`Evaluated`]; the step's end would be closer, but is not evaluated). On the
/// split searches this needs 3–4 evaluations where regula falsi needed 8–12 (each a closed-
/// form state with exp, sin and cos), measured with perf as most of the inelastic run time.
fn root_newton(
    f: &impl Fn(f64) -> (f64, f64),
    (a, fa, da): (f64, f64, f64),
    (b, fb, db): (f64, f64, f64),
    tol: f64,
) -> f64 {
    // lo: the end where f < 0.
    let (mut lo, mut hi) = if fa < 0.0 { (a, b) } else { (b, a) };
    let mut x = hermite_zero((a, fa, da), (b, fb, db));
    if !(x > a.min(b) && x < a.max(b)) {
        x = 0.5 * (a + b);
    }
    let mut dx_before = (b - a).abs();
    let mut dx = dx_before;
    for _ in 0..200 {
        let (fx, dfx) = f(x);
        if fx == 0.0 {
            return x;
        }
        let evaluated = x;
        if fx < 0.0 {
            lo = x;
        } else {
            hi = x;
        }
        let newton = x - fx / dfx;
        let inside = (newton - lo) * (newton - hi) < 0.0;
        if !inside || (2.0 * fx).abs() > (dx_before * dfx).abs() {
            dx_before = dx;
            dx = 0.5 * (hi - lo);
            x = lo + dx;
        } else {
            dx_before = dx;
            dx = fx / dfx;
            x = newton;
        }
        // The point just evaluated is within the step about to be taken of the zero (to
        // first order after a Newton step; inside the bracket after a bisection), so it
        // is returned: its state is at hand ([`Evaluated`]), the next point's is not.
        if dx.abs() <= tol || (hi - lo).abs() <= tol {
            return evaluated;
        }
    }
    x
}
