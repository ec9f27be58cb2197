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
use crate::response::within_step::{Quantity, WithinStep};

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

#[derive(Debug, Clone, Copy, PartialEq)]
enum Branch {
    Elastic,
    Yielding(f64),
}

/// The state at a time inside a step.
#[derive(Debug, Clone, Copy)]
struct State {
    u: f64,
    v: f64,
    acc: f64,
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

/// φ1, φ2, φ3 at x ≤ 0 (module docs): a series below |x| = 1/2, else from expm1.
pub(crate) fn phis(x: f64) -> (f64, f64, f64) {
    if x.abs() < 0.5 {
        // φ_j(x) = Σ_n xⁿ/(n + j)!, by Horner.
        let (mut p1, mut p2, mut p3) = (0.0, 0.0, 0.0);
        for n in (0..PHI_TERMS).rev() {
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
        let h = self.dt_s;
        let uy = self.uy;
        let alpha = self.alpha;
        let (mut u, mut v, mut up) = (0.0_f64, 0.0_f64, 0.0_f64);
        let mut branch = Branch::Elastic;
        let mut r = Response::default();
        // u_p at the start of the current yielding branch (for the dissipated energy).
        let mut up_start = 0.0;
        if let Some(hs) = history.as_deref_mut() {
            hs.push(Sample {
                u_m: 0.0,
                u_max_m: 0.0,
                yield_excursions: 0,
                hysteretic_energy_jpkg: 0.0,
            });
        }
        for k in 0..accel_mps2.len().saturating_sub(1) {
            let (a0, a1) = (accel_mps2[k], accel_mps2[k + 1]);
            let slope = (a1 - a0) / h;
            let mut tau = 0.0_f64;
            let mut switches = 0;
            loop {
                match branch {
                    Branch::Elastic => {
                        let shift = (1.0 - alpha) * up;
                        if tau == 0.0 {
                            // The whole step: the recurrence, then a proof that |u − u_p|
                            // stayed below u_y inside, or the slow search.
                            let w0 = u - shift;
                            let (w1, v1) = crate::response::reference::step(
                                &self.elastic_a,
                                &self.elastic_c,
                                (w0, v),
                                a0,
                                a1,
                            );
                            let g1 = w1 + shift - up;
                            let level = uy - alpha * up.abs();
                            let inside = g1.abs() < uy
                                && level > 0.0
                                && (!self.elastic.may_peak_inside(
                                    Quantity::Displacement,
                                    (w0, v),
                                    (w1, v1),
                                    a0,
                                    a1,
                                ) || !self.elastic.exceeds(
                                    Quantity::Displacement,
                                    w0,
                                    v,
                                    a0,
                                    a1,
                                    level,
                                ));
                            if inside {
                                if r.yield_excursions == 0 {
                                    r.u_max_m =
                                        self.elastic_peak(r.u_max_m, (w0, v), (w1, v1), a0, a1);
                                }
                                (u, v) = (w1 + shift, v1);
                                break;
                            }
                        }
                        let start = self.state(branch, up, (u, v), a0 + slope * tau, slope, 0.0);
                        let eval = |t: f64| {
                            let s = self.state(branch, up, (u, v), a0 + slope * tau, slope, t);
                            [s.u - up, s.v, s.acc]
                        };
                        let found = first_crossing(
                            &eval,
                            [start.u - up, start.v, start.acc],
                            h - tau,
                            self.pieces(self.elastic_wd, h - tau),
                            true,
                            &|g: f64| g.abs() >= uy,
                            &|g: f64| g.signum() * uy,
                            ROOT_TOL * h,
                        );
                        match found {
                            Some(t) => {
                                let s = self.state(branch, up, (u, v), a0 + slope * tau, slope, t);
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
                                let s = self.state(
                                    branch,
                                    up,
                                    (u, v),
                                    a0 + slope * tau,
                                    slope,
                                    h - tau,
                                );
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
                        if tau == 0.0
                            && let Some((u1, v1)) = self.yielding_full_step(sigma, (u, v), a0, a1)
                        {
                            (u, v) = (u1, v1);
                            break;
                        }
                        let start = self.state(branch, up, (u, v), a0 + slope * tau, slope, 0.0);
                        let eval = |t: f64| {
                            let s = self.state(branch, up, (u, v), a0 + slope * tau, slope, t);
                            [sigma * s.v, sigma * s.acc, 0.0]
                        };
                        let wd = self.hard.as_ref().map_or(0.0, |hd| hd.wd);
                        let found = first_crossing(
                            &eval,
                            [sigma * start.v, sigma * start.acc, 0.0],
                            h - tau,
                            self.pieces(wd, h - tau),
                            false,
                            &|g: f64| g <= 0.0,
                            &|_| 0.0,
                            ROOT_TOL * h,
                        );
                        match found {
                            Some(t) => {
                                let s = self.state(branch, up, (u, v), a0 + slope * tau, slope, t);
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
                                let s = self.state(
                                    branch,
                                    up,
                                    (u, v),
                                    a0 + slope * tau,
                                    slope,
                                    h - tau,
                                );
                                (u, v) = (s.u, s.v);
                                break;
                            }
                        }
                    }
                }
                switches += 1;
                if switches >= MAX_SWITCHES_PER_STEP {
                    let s = self.state(branch, up, (u, v), a0 + slope * tau, slope, h - tau);
                    (u, v) = (s.u, s.v);
                    break;
                }
            }
            if matches!(branch, Branch::Yielding(_)) {
                // u is monotone while yielding: its ends bound it.
                r.u_max_m = r.u_max_m.max(u.abs());
            }
            if let Some(hs) = history.as_deref_mut() {
                let e = self.energy_now(branch, u, up_start, &r);
                hs.push(Sample {
                    u_m: u,
                    u_max_m: r.u_max_m,
                    yield_excursions: r.yield_excursions,
                    hysteretic_energy_jpkg: e,
                });
            }
        }
        if let Branch::Yielding(sigma) = branch {
            let up_end = u - sigma * uy;
            r.hysteretic_energy_jpkg +=
                (1.0 - alpha) * self.sys.fy_mps2 * (up_end - up_start).abs();
            up = up_end;
        }
        r.u_max_m = r.u_max_m.max(u.abs());
        r.plastic_m = up;
        r.u_end_m = u;
        r.v_end_mps = v;
        r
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
        let mut p = peak.max(x1.0.abs());
        if self
            .elastic
            .may_peak_inside(Quantity::Displacement, x0, x1, a0, a1)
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
                (
                    u1,
                    v1,
                    g0 - self.c * v,
                    -a1 - sigma * self.sys.fy_mps2 - self.c * v1,
                    1,
                )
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

    /// The state at time t after a branch's start (state (u0, v0), input a(t) = a0 + s·t).
    fn state(
        &self,
        branch: Branch,
        up: f64,
        (u0, v0): (f64, f64),
        a0: f64,
        s: f64,
        t: f64,
    ) -> State {
        let h = self.dt_s;
        let a_t = a0 + s * t;
        match branch {
            Branch::Elastic => {
                let d = (1.0 - self.alpha) * up;
                let (w, v) = self.elastic.state_at(t, u0 - d, v0, a0, a0 + s * h);
                State {
                    u: w + d,
                    v,
                    acc: -a_t - self.c * v - self.k * w,
                }
            }
            Branch::Yielding(sigma) => match &self.hard {
                Some(hd) => {
                    let d = -sigma * (1.0 - self.alpha) * self.uy / self.alpha;
                    let (w, v) = hd.within.state_at(t, u0 - d, v0, a0, a0 + s * h);
                    State {
                        u: w + d,
                        v,
                        acc: -a_t - self.c * v - self.alpha * self.k * w,
                    }
                }
                None => {
                    let g0 = -a0 - sigma * self.sys.fy_mps2;
                    let (p1, p2, p3) = phis(-self.c * t);
                    let v = v0 * (-self.c * t).exp() + g0 * t * p1 - s * t * t * p2;
                    let u = u0 + v0 * t * p1 + g0 * t * t * p2 - s * t * t * t * p3;
                    State {
                        u,
                        v,
                        acc: g0 - s * t - self.c * v,
                    }
                }
            },
        }
    }
}

/// The first t in (0, len] where `crossed(g(t))`, with g not crossed at 0 (or on the
/// boundary and moving away from it), to within `tol`; `level(g)` is the value a crossing
/// ending at g passed. `eval(t)` = [g, g', g''].
///
/// `two_level`: g'' has at most one simple zero in each of `pieces` equal pieces, so
/// cutting there leaves g' monotone, and cutting at g''s zero leaves g monotone.
/// Otherwise g' has at most one zero in each piece and that one cut leaves g monotone. On
/// a monotone part g crosses exactly when its end does.
#[allow(clippy::too_many_arguments)]
fn first_crossing(
    eval: &dyn Fn(f64) -> [f64; 3],
    at0: [f64; 3],
    len: f64,
    pieces: usize,
    two_level: bool,
    crossed: &dyn Fn(f64) -> bool,
    level: &dyn Fn(f64) -> f64,
    tol: f64,
) -> Option<f64> {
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
            let m = root(&|x| eval(x)[2], prev.0, prev.1[2], end.0, end.1[2], tol);
            second[n2] = (m, eval(m));
            n2 += 1;
        }
        second[n2] = end;
        n2 += 1;
        let mut cuts = [prev; 5];
        let mut n = 1;
        for w in second[..n2].windows(2) {
            let (a, b) = (w[0], w[1]);
            if a.1[1] * b.1[1] < 0.0 {
                let m = root(&|x| eval(x)[1], a.0, a.1[1], b.0, b.1[1], tol);
                cuts[n] = (m, eval(m));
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
                return Some(root(&|x| eval(x)[0] - lv, a.0, fa, b.0, fb, tol));
            }
        }
        prev = end;
    }
    None
}

/// A zero of f in [a, b] (f(a)·f(b) < 0) to `tol`: regula falsi in its Illinois form
/// (Dowell & Jarratt 1971, BIT 11), bisecting whenever the last step failed to halve the
/// bracket, so the bracket shrinks at least as fast as bisection's every two steps.
fn root(f: &dyn Fn(f64) -> f64, mut a: f64, mut fa: f64, mut b: f64, mut fb: f64, tol: f64) -> f64 {
    let mut width_before = f64::INFINITY;
    let mut last = 0_i8;
    for _ in 0..300 {
        let width = b - a;
        if width <= tol {
            break;
        }
        let mut x = a - fa * width / (fb - fa);
        if !(x > a && x < b) || width > 0.5 * width_before {
            x = 0.5 * (a + b);
        }
        width_before = width;
        let fx = f(x);
        if fx == 0.0 {
            return x;
        }
        if (fx < 0.0) == (fa < 0.0) {
            a = x;
            fa = fx;
            if last == 1 {
                fb *= 0.5;
            }
            last = 1;
        } else {
            b = x;
            fb = fx;
            if last == 2 {
                fa *= 0.5;
            }
            last = 2;
        }
    }
    0.5 * (a + b)
}
