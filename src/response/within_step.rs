//! The exact motion inside one step, and its continuous-time extrema (`--peaks exact`).
//!
//! Over a step of length h the input is the straight line a(τ) = a0 + s·τ, s = (a1 − a0)/h,
//! 0 ≤ τ ≤ h, and the oscillator obeys u'' + 2ξω u' + ω² u = −a(τ) from the state (u0, v0).
//! Its solution is a particular part that follows the line plus a free vibration
//! (Nigam & Jennings 1969, BSSA 59(2), eq. 9–12; Chopra, Dynamics of Structures, 5th ed.,
//! §5.2 and eq. 2.2.4, 2.2.5, 2.2.9, 2.2.13 for the three free-vibration forms):
//!
//! u(τ) = P + Q·τ + y(τ),   Q = −s/ω²,   P = −a0/ω² + 2ξ s/ω³,
//!
//! where y solves y'' + 2ξω y' + ω² y = 0 from y(0) = u0 − P, y'(0) = v0 − Q, so
//! (y, y')(τ) = Φ(τ)·(y0, y0') with
//!
//! Φ(τ) = e^{−ξωτ} [[C + ξω S, S], [−ω² S, C − ξω S]],
//!
//! and, with q = ω²(1 − ξ²): C = cos(√q τ), S = sin(√q τ)/√q below critical damping
//! (Chopra eq. 2.2.4); C = 1, S = τ at ξ = 1 (eq. 2.2.9); C = cosh(√−q τ),
//! S = sinh(√−q τ)/√−q above it (eq. 2.2.13). Near ξ = 1 (|q|τ² < 1/4) C and S come from
//! their Taylor series in qτ², which is one formula for all three and has no cancellation;
//! above critical damping e^{−ξωτ}cosh and e^{−ξωτ}sinh are formed from the two decaying
//! exponentials e^{r1 τ}, e^{r2 τ} (r1,2 = −ξω ± ω√(ξ²−1)), which cannot overflow.
//!
//! Every quantity read here is f = c_u·u + c_v·u' for fixed (c_u, c_v): u is (1, 0), u' is
//! (0, 1), and the absolute acceleration's magnitude |u'' + a| = |2ξω u' + ω² u| is (ω², 2ξω).
//! Then f = z + (linear in τ), z = c_u y + c_v y' a free vibration itself, so
//! f' = z' + c_u Q and f'' = z''. The maximum of |f| over the step is at an end or at a zero
//! of f' inside. To find every zero of f' without sampling:
//!
//! - Zeros of a free vibration (not identically zero) are simple and, below critical
//!   damping, exactly π/ω_d apart (the solution is e^{−ξωτ}·R cos(ω_d τ − φ)); at and above
//!   critical damping there is at most one. The step is cut into pieces no longer than
//!   π/(2ω_d) = T_d/4 (one piece for ξ ≥ 1), so f'' = z'' has at most one zero in each
//!   piece, and it has one exactly when f'' changes sign over the piece.
//! - Where f'' changes sign, its zero is found (bracketed Newton) and the piece cut there:
//!   f' is then monotone on each part, so it has a zero in a part exactly when it changes
//!   sign over it, and that zero is found the same way.
//!
//! The root finder is Newton's method kept inside a shrinking bracket, bisecting whenever a
//! Newton step would leave the bracket or shrinks it too slowly (Press et al., Numerical
//! Recipes, 3rd ed., §9.4, `rtsafe`). f' = 0 at the extremum, so an error δτ in its time
//! moves the value by only ½ f''·δτ².
//!
//! Accuracy: f is formed as z + P-terms, which cancel when ω·h is small (long periods): the
//! rounding error is ~1e-16·|P|, about 1e-13 of SD at T = 20 s and dt = 0.005 s on
//! strong-motion records (docs/NUMERICS.md, "Where peaks are read"); the tests hold every
//! extremum to 1e-9 of a dense reading of the recurrence.
//!
//! Screening bounds ([`WithinStep::bound_abs`], [`WithinStep::bound_radius_u`]): cheap upper
//! bounds on max |f| over a step, so a caller can skip the root finding on steps that cannot
//! raise a running peak. Two bounds, the smaller taken:
//!
//! - Energy: a free vibration's E = ω² z² + z'² never grows (dE/dτ = −4ξω z'² ≤ 0), so
//!   |z(τ)| ≤ √E(0)/ω and |f| ≤ max|linear part| + √E(0)/ω. Tight at short periods.
//! - Taylor: f's cubic Taylor polynomial at τ = 0, maximised exactly, plus the remainder
//!   h⁴/24·max|f''''|; f'''' = c_u u'''' + c_v u⁽⁵⁾ is a free vibration (the input's second
//!   derivative is zero inside the step), bounded by its own energy. Tight at long periods,
//!   and free of the P cancellation (the derivatives at 0 come from the equation of motion).
//!
//! A third bound, for callers that have the state at both ends (the recurrence's):
//!
//! - Hermite: the cubic H that matches u and u' at both ends, maximised exactly, plus
//!   the interpolation remainder: u(τ) − H(τ) = u''''(η)/4!·τ²(τ − h)² (Burden & Faires,
//!   Numerical Analysis, 9th ed., Theorem 3.9), so |u − H| ≤ h⁴/384·max|u''''|, with
//!   max|u''''| bounded by its energy as in the Taylor bound. 16 times tighter a remainder
//!   than Taylor's h⁴/24, and exact at both ends: what the yielding oscillator's screens use
//!   ([`hermite_bound_u`], [`hermite_range`]), where the running peak sits within a
//!   fraction of a percent of the yield level after each excursion.
//!
//! The functions are linear in (u0, v0, a0, a1): for a pair of components, the rotated
//! response u_θ = u1 cos θ + u2 sin θ is the response to the rotated input from the rotated
//! state, so the same calls serve every rotation angle.

use crate::grid::Oscillator;
use crate::response::Peaks;
use crate::response::coefficients::omega;

/// A quantity whose continuous-time peak is read.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Quantity {
    /// u, relative displacement (SD).
    Displacement,
    /// u', relative velocity (SV).
    Velocity,
    /// u'' + a_g = −(2ξω u' + ω² u), absolute acceleration (SA). Its extrema are read on
    /// 2ξω u' + ω² u, which has the same magnitude.
    AbsAcceleration,
}

impl Quantity {
    pub const ALL: [Quantity; 3] = [
        Quantity::Displacement,
        Quantity::Velocity,
        Quantity::AbsAcceleration,
    ];
}

/// The extremum of |f| over a step: where it is and f's value there (signed; for
/// [`Quantity::AbsAcceleration`] the value of 2ξω u' + ω² u, minus the absolute acceleration).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Extremum {
    /// Time from the step's start, s (0 ≤ tau_s ≤ h).
    pub tau_s: f64,
    pub value: f64,
}

/// One oscillator at one step length h: everything that does not depend on the state or
/// the input, computed once (per oscillator and h), then shared by every step.
#[derive(Debug, Clone)]
pub struct WithinStep {
    h_s: f64,
    inv_h_s: f64,
    omega2: f64,
    inv_omega2: f64,
    /// 1/ω, for [`cheap_bound_u`] (kept: its callers run it every step).
    inv_omega: f64,
    xi_omega: f64,
    two_xi_omega: f64,
    /// ω²(1 − ξ²).
    q: f64,
    /// √q below critical damping, √−q above it, 0 at it.
    root_q: f64,
    /// The decay rates above critical damping: r1 = −ξω + √−q (slow), r2 = −ξω − √−q.
    r1: f64,
    r2: f64,
    /// Φ at the piece boundaries τ_i = i·h/n, i = 0 … n (see the module docs).
    phi_at: Vec<[[f64; 2]; 2]>,
    /// Whether f is summed from its Taylor series (ρh ≤ 1) rather than the closed form.
    series: bool,
    /// Terms of that series [`WithinStep::state_from`] sums: the first left out,
    /// (ρh)ⁿ/n!, below 1e-19 of the state's scale (22 at ρh = 1, 10 at ρh = 0.06). The
    /// yielding oscillator's split searches evaluate it in their inner loop, a chain of
    /// dependent multiply-adds per term.
    state_terms: usize,
}

/// Taylor series of C and S/τ for |qτ²| < 1/4: 12 terms leave < 0.25^12/24! ≈ 1e-31.
const CS_SERIES_LIMIT: f64 = 0.25;
const CS_SERIES_TERMS: usize = 12;

/// Terms of f's own Taylor series over the step, used where ρh ≤ 1 (ρ the largest decay or
/// oscillation rate, module docs): f⁽ⁿ⁾ grows as ρⁿ, so the terms fall as (ρh)ⁿ/n! and
/// 22 of them leave < 1/22! ≈ 9e-22 of f's scale, for f and its first three derivatives.
const SERIES_TERMS: usize = 22;
const SERIES_DERIVATIVES: usize = SERIES_TERMS + 3;

/// 1/n for n = 0 … SERIES_TERMS (0 unused): the Horner sums multiply instead of dividing.
const INV_N: [f64; SERIES_TERMS + 1] = {
    let mut t = [0.0; SERIES_TERMS + 1];
    let mut n = 1;
    while n <= SERIES_TERMS {
        t[n] = 1.0 / n as f64;
        n += 1;
    }
    t
};

/// f over one step: a free vibration plus a line (closed form), or f's Taylor series
/// about the step's start (where ω·h is small and the closed form's P cancels).
#[derive(Debug, Clone, Copy)]
enum Form {
    Closed { z0: (f64, f64), l0: f64, l1: f64 },
    Series([f64; SERIES_DERIVATIVES]),
}

/// [`WithinStep::screen_terms`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct ScreenTerms {
    pub two_xi_omega: f64,
    pub omega2: f64,
    pub inv_omega2: f64,
    pub inv_omega: f64,
    pub h_s: f64,
    pub inv_h_s: f64,
    pub margin: f64,
}

/// A step's start prepared for [`WithinStep::state_from`]: u's derivatives at 0 for the
/// series form, or the free vibration's start and the particular solution P + Q·τ.
#[derive(Debug, Clone, Copy)]
pub enum Start {
    Series([f64; SERIES_DERIVATIVES]),
    Closed { y0: (f64, f64), p: f64, q: f64 },
}

/// f = c_u·u + c_v·u', and its derivatives at the step's start.
#[derive(Debug, Clone, Copy)]
struct Target {
    cu: f64,
    cv: f64,
}

impl WithinStep {
    /// `osc.period_s` > 0, 0 ≤ damping (the grid allows < 10), `h_s` > 0.
    pub fn new(osc: Oscillator, h_s: f64) -> Self {
        assert!(
            osc.period_s > 0.0 && h_s > 0.0 && osc.damping >= 0.0,
            "within-step solution needs T > 0, h > 0 and damping >= 0 (T = {} s, h = {h_s} s, damping {})",
            osc.period_s,
            osc.damping
        );
        let w = omega(osc.period_s);
        let z = osc.damping;
        let q = w * w * (1.0 - z * z);
        let root_q = q.abs().sqrt();
        let (r1, r2) = if q < 0.0 {
            // r1·r2 = ω²: the slow root from the fast one, without cancellation.
            let r2 = -z * w - root_q;
            (w * w / r2, r2)
        } else {
            (0.0, 0.0)
        };
        let mut me = WithinStep {
            h_s,
            inv_h_s: 1.0 / h_s,
            omega2: w * w,
            inv_omega2: 1.0 / (w * w),
            inv_omega: (1.0 / (w * w)).sqrt(),
            xi_omega: z * w,
            two_xi_omega: 2.0 * z * w,
            q,
            root_q,
            r1,
            r2,
            phi_at: Vec::new(),
            series: false,
            state_terms: SERIES_TERMS,
        };
        // ρ: |eigenvalue| of the oscillator's generator, ω below critical damping and the
        // fast decay rate above it.
        let rho = if q < 0.0 { -r2 } else { w };
        me.series = rho * h_s <= 1.0;
        if me.series {
            let x = rho * h_s;
            let mut term = 1.0_f64;
            me.state_terms = (1..=SERIES_TERMS)
                .find(|&n| {
                    term *= x / n as f64;
                    term < 1e-19
                })
                .unwrap_or(SERIES_TERMS)
                .max(2);
        }
        // Pieces no longer than π/(2ω_d): at most one zero of a free vibration in each.
        let n = if q > 0.0 {
            ((2.0 * h_s * root_q / std::f64::consts::PI).ceil() as usize).max(1)
        } else {
            1
        };
        me.phi_at = (0..=n)
            .map(|i| {
                if i == n {
                    me.phi(h_s)
                } else {
                    me.phi(h_s * i as f64 / n as f64)
                }
            })
            .collect();
        me
    }

    /// The step length h, s.
    pub fn h_s(&self) -> f64 {
        self.h_s
    }

    /// Pieces the step is cut into (each at most a quarter of the damped period).
    pub fn pieces(&self) -> usize {
        self.phi_at.len() - 1
    }

    /// What the displacement screens [`WithinStep::may_peak_inside`] and the energy bound
    /// of [`WithinStep::exceeds`] compute with, for a copy of them that runs many
    /// oscillators side by side on the same numbers (the inelastic lockstep backend).
    pub(crate) fn screen_terms(&self) -> ScreenTerms {
        ScreenTerms {
            two_xi_omega: self.two_xi_omega,
            omega2: self.omega2,
            inv_omega2: self.inv_omega2,
            inv_omega: self.inv_omega,
            h_s: self.h_s,
            inv_h_s: self.inv_h_s,
            margin: MARGIN,
        }
    }

    /// e^{−ξωτ}·C(τ) and e^{−ξωτ}·S(τ) (module docs).
    fn ec_es(&self, tau: f64) -> (f64, f64) {
        let x = self.q * tau * tau;
        if x.abs() < CS_SERIES_LIMIT {
            let e = (-self.xi_omega * tau).exp();
            let (mut c, mut s) = (1.0, 1.0);
            let (mut tc, mut ts) = (1.0, 1.0);
            for k in 1..=CS_SERIES_TERMS {
                let k2 = (2 * k) as f64;
                tc *= -x / ((k2 - 1.0) * k2);
                ts *= -x / (k2 * (k2 + 1.0));
                c += tc;
                s += ts;
            }
            (e * c, e * s * tau)
        } else if self.q > 0.0 {
            let e = (-self.xi_omega * tau).exp();
            let (sn, cs) = (self.root_q * tau).sin_cos();
            (e * cs, e * sn / self.root_q)
        } else {
            let p = (self.r1 * tau).exp();
            let m = (self.r2 * tau).exp();
            (0.5 * (p + m), (p - m) / (2.0 * self.root_q))
        }
    }

    /// Φ(τ), the free vibration's state transition over τ.
    fn phi(&self, tau: f64) -> [[f64; 2]; 2] {
        let (ec, es) = self.ec_es(tau);
        [
            [ec + self.xi_omega * es, es],
            [-self.omega2 * es, ec - self.xi_omega * es],
        ]
    }

    fn apply(m: &[[f64; 2]; 2], (z, zp): (f64, f64)) -> (f64, f64) {
        (m[0][0] * z + m[0][1] * zp, m[1][0] * z + m[1][1] * zp)
    }

    fn target(&self, q: Quantity) -> Target {
        match q {
            Quantity::Displacement => Target { cu: 1.0, cv: 0.0 },
            Quantity::Velocity => Target { cu: 0.0, cv: 1.0 },
            Quantity::AbsAcceleration => Target {
                cu: self.omega2,
                cv: self.two_xi_omega,
            },
        }
    }

    /// The state (u, u') at τ inside the step from (u0, v0) under the line a0 → a1.
    pub fn state_at(&self, tau_s: f64, u0: f64, v0: f64, a0: f64, a1: f64) -> (f64, f64) {
        self.state_from(&self.start(u0, v0, a0, a1), tau_s)
    }

    /// What [`WithinStep::state_at`] needs of a step's start, computed once for the many
    /// instants a root search evaluates (the series form's 25 derivatives were a tenth of
    /// the inelastic run when recomputed at every instant, measured with perf).
    pub fn start(&self, u0: f64, v0: f64, a0: f64, a1: f64) -> Start {
        if self.series {
            let Form::Series(d) = self.form(Target { cu: 1.0, cv: 0.0 }, u0, v0, a0, a1) else {
                unreachable!("series form")
            };
            return Start::Series(d);
        }
        let s = (a1 - a0) * self.inv_h_s;
        let (p, q) = self.particular(a0, s);
        Start::Closed {
            y0: (u0 - p, v0 - q),
            p,
            q,
        }
    }

    /// The state (u, u') at τ from a prepared [`Start`]: the same arithmetic as
    /// [`WithinStep::state_at`].
    pub fn state_from(&self, start: &Start, tau_s: f64) -> (f64, f64) {
        match start {
            Start::Series(d) => {
                // f and f' only, by the Horner sums of `eval`.
                let (mut u, mut v) = (0.0, 0.0);
                for n in (0..self.state_terms).rev() {
                    let x = tau_s * INV_N[n + 1];
                    u = d[n] + u * x;
                    v = d[n + 1] + v * x;
                }
                (u, v)
            }
            Start::Closed { y0, p, q } => {
                let (y, yp) = Self::apply(&self.phi(tau_s), *y0);
                (y + p + q * tau_s, yp + q)
            }
        }
    }

    /// P and Q of the particular solution P + Q·τ (module docs).
    fn particular(&self, a0: f64, s: f64) -> (f64, f64) {
        let q = -s * self.inv_omega2;
        let p = -(a0 + self.two_xi_omega * q) * self.inv_omega2;
        (p, q)
    }

    /// For target f: the free vibration z's initial state, and f's linear part as
    /// (value at 0, slope), so f(τ) = z(τ) + lin0 + lin1·τ.
    fn split(&self, t: Target, u0: f64, v0: f64, a0: f64, a1: f64) -> ((f64, f64), (f64, f64)) {
        let s = (a1 - a0) * self.inv_h_s;
        let (p, q) = self.particular(a0, s);
        let y0 = u0 - p;
        let y0p = v0 - q;
        // y'' at 0 from the equation of motion (u'' = y''), without P's cancellation.
        let y0pp = -self.two_xi_omega * v0 - self.omega2 * u0 - a0;
        let z0 = t.cu * y0 + t.cv * y0p;
        let z0p = t.cu * y0p + t.cv * y0pp;
        ((z0, z0p), (t.cu * p + t.cv * q, t.cu * q))
    }

    /// f over the step in the form that is accurate for this oscillator and step.
    fn form(&self, t: Target, u0: f64, v0: f64, a0: f64, a1: f64) -> Form {
        if self.series {
            Form::Series(self.derivatives(t, u0, v0, a0, a1))
        } else {
            let (z0, (l0, l1)) = self.split(t, u0, v0, a0, a1);
            Form::Closed { z0, l0, l1 }
        }
    }

    /// f, f', f'', f''' at τ; `phi` is Φ(τ) where it is at hand (a piece boundary).
    fn eval(&self, form: &Form, tau: f64, phi: Option<&[[f64; 2]; 2]>) -> [f64; 4] {
        let (c, k) = (self.two_xi_omega, self.omega2);
        match form {
            Form::Closed { z0, l0, l1 } => {
                let (z, zp) = match phi {
                    Some(m) => Self::apply(m, *z0),
                    None => Self::apply(&self.phi(tau), *z0),
                };
                let zpp = -c * zp - k * z;
                [z + l0 + l1 * tau, zp + l1, zpp, -c * zpp - k * zp]
            }
            Form::Series(d) => std::array::from_fn(|j| {
                // f⁽ʲ⁾(τ) = Σ_n f⁽ⁿ⁺ʲ⁾(0) τⁿ/n!, by Horner from the last term.
                let mut acc = 0.0;
                for n in (0..SERIES_TERMS).rev() {
                    acc = d[n + j] + acc * (tau * INV_N[n + 1]);
                }
                acc
            }),
        }
    }

    /// The extremum of |f| over the step, the ends included: f(0) from (u0, v0) directly,
    /// f(h) and any zero of f' inside from the exact solution.
    pub fn extremum(&self, quantity: Quantity, u0: f64, v0: f64, a0: f64, a1: f64) -> Extremum {
        let t = self.target(quantity);
        let form = self.form(t, u0, v0, a0, a1);
        let mut best = Extremum {
            tau_s: 0.0,
            value: t.cu * u0 + t.cv * v0,
        };
        let mut consider = |tau: f64, value: f64| {
            if value.abs() > best.value.abs() {
                best = Extremum { tau_s: tau, value };
            }
        };
        let n = self.pieces();
        let tau_i = |i: usize| {
            if i == n {
                self.h_s
            } else {
                self.h_s * i as f64 / n as f64
            }
        };
        let mut da = self.eval(&form, 0.0, Some(&self.phi_at[0]));
        for i in 0..n {
            let (ta, tb) = (tau_i(i), tau_i(i + 1));
            let db = self.eval(&form, tb, Some(&self.phi_at[i + 1]));
            // Cut where f'' changes sign, so f' is monotone on each part.
            let mut cuts = [(ta, da), (tb, db), (tb, db)];
            let mut parts = 1;
            if da[2] * db[2] < 0.0 {
                let tc = self.root(&form, 2, ta, tb, da[2], db[2]);
                cuts = [(ta, da), (tc, self.eval(&form, tc, None)), (tb, db)];
                parts = 2;
            }
            for k in 0..parts {
                let (t0, d0) = cuts[k];
                let (t1, d1) = cuts[k + 1];
                if d0[1] * d1[1] <= 0.0 && !(d0[1] == 0.0 && d1[1] == 0.0) {
                    let tr = self.root(&form, 1, t0, t1, d0[1], d1[1]);
                    consider(tr, self.eval(&form, tr, None)[0]);
                }
            }
            da = db;
        }
        consider(self.h_s, da[0]);
        best
    }

    /// τ in [lo, hi] where f⁽ʲ⁾(τ) = 0 (j = 1 or 2), given its values at the ends of
    /// opposite signs (or one zero): Newton inside the bracket (Numerical Recipes `rtsafe`).
    fn root(&self, form: &Form, j: usize, mut lo: f64, mut hi: f64, glo: f64, ghi: f64) -> f64 {
        if glo == 0.0 {
            return lo;
        }
        if ghi == 0.0 {
            return hi;
        }
        // Orient so that g(lo) < 0 < g(hi).
        if glo > 0.0 {
            std::mem::swap(&mut lo, &mut hi);
        }
        let tol = 1e-15 * self.h_s;
        let mut t = 0.5 * (lo + hi);
        let mut dx_old = (hi - lo).abs();
        let mut dx = dx_old;
        for _ in 0..200 {
            let d = self.eval(form, t, None);
            let (gv, gd) = (d[j], d[j + 1]);
            if gv == 0.0 {
                return t;
            }
            if gv < 0.0 {
                lo = t;
            } else {
                hi = t;
            }
            let newton_leaves = ((t - hi) * gd - gv) * ((t - lo) * gd - gv) > 0.0;
            let too_slow = (2.0 * gv).abs() > (dx_old * gd).abs();
            dx_old = dx;
            if newton_leaves || too_slow || gd == 0.0 {
                dx = 0.5 * (hi - lo);
                t = lo + dx;
            } else {
                dx = gv / gd;
                t -= dx;
            }
            if dx.abs() <= tol || (hi - lo).abs() <= tol {
                break;
            }
        }
        t
    }

    /// max |u| over the step (SD's reading).
    pub fn max_abs_u(&self, u0: f64, v0: f64, a0: f64, a1: f64) -> f64 {
        self.extremum(Quantity::Displacement, u0, v0, a0, a1)
            .value
            .abs()
    }

    /// max |u'| over the step (SV's reading).
    pub fn max_abs_v(&self, u0: f64, v0: f64, a0: f64, a1: f64) -> f64 {
        self.extremum(Quantity::Velocity, u0, v0, a0, a1)
            .value
            .abs()
    }

    /// max |u'' + a_g| = max |2ξω u' + ω² u| over the step (SA's reading).
    pub fn max_abs_at(&self, u0: f64, v0: f64, a0: f64, a1: f64) -> f64 {
        self.extremum(Quantity::AbsAcceleration, u0, v0, a0, a1)
            .value
            .abs()
    }

    /// All three maxima over the step.
    pub fn max_abs(&self, u0: f64, v0: f64, a0: f64, a1: f64) -> Peaks {
        Peaks {
            sd_m: self.max_abs_u(u0, v0, a0, a1),
            sv_mps: self.max_abs_v(u0, v0, a0, a1),
            sa_mps2: self.max_abs_at(u0, v0, a0, a1),
        }
    }

    /// An upper bound on max |f| over the step, never below it (module docs: the smaller
    /// of the energy and the Taylor bound, raised by a rounding margin). Costs a few dozen
    /// flops and one square root per bound; no transcendental function.
    pub fn bound_abs(&self, quantity: Quantity, u0: f64, v0: f64, a0: f64, a1: f64) -> f64 {
        let t = self.target(quantity);
        let energy = self.energy_bound(t, u0, v0, a0, a1);
        let taylor = self.taylor_bound(t, u0, v0, a0, a1);
        energy.min(taylor)
    }

    /// [`hermite_bound_u`] with this oscillator's rates: an upper bound on max |u| over the
    /// step from (u0, v0) under the input a0 → a1, given the state (u1, v1) the recurrence
    /// reaches at its end.
    pub fn hermite_bound_u(&self, x0: (f64, f64), x1: (f64, f64), a0: f64, a1: f64) -> f64 {
        hermite_bound_u(&self.screen_terms(), x0, x1, a0, a1)
    }

    /// [`cheap_bound_u`] with this oscillator's rates (the same arguments).
    pub fn cheap_bound_u(&self, x0: (f64, f64), x1: (f64, f64), a0: f64, a1: f64) -> f64 {
        cheap_bound_u(&self.screen_terms(), x0, x1, a0, a1)
    }

    /// Whether |f| can have an extremum strictly inside the step, from the states at both
    /// ends (the recurrence's, which the caller has): `false` is a proof that max |f| over
    /// the step is at an end. Where the step holds one piece (h ≤ T_d/4, module docs), f''
    /// has at most one zero in it, simple, so f'' keeping its sign at both ends means f' is
    /// monotone, and f' keeping its sign too means f' has no zero inside. Ten flops; where
    /// the step holds more pieces it answers `true`.
    pub fn may_peak_inside(
        &self,
        quantity: Quantity,
        (u0, v0): (f64, f64),
        (u1, v1): (f64, f64),
        a0: f64,
        a1: f64,
    ) -> bool {
        if self.pieces() > 1 {
            return true;
        }
        let t = self.target(quantity);
        let (c, k) = (self.two_xi_omega, self.omega2);
        let s = (a1 - a0) * self.inv_h_s;
        // u'' and u''' from the equation of motion and its derivative.
        let ends = |u: f64, v: f64, a: f64| {
            let acc = -c * v - k * u - a;
            let jerk = -c * acc - k * v - s;
            (t.cu * v + t.cv * acc, t.cu * acc + t.cv * jerk)
        };
        let (d1a, d2a) = ends(u0, v0, a0);
        let (d1b, d2b) = ends(u1, v1, a1);
        d1a * d1b <= 0.0 || d2a * d2b <= 0.0
    }

    /// Whether max |f| over the step could exceed `level`: [`WithinStep::bound_abs`] >
    /// `level`, the cheaper energy bound tried first. `false` is a proof that it does not.
    pub fn exceeds(
        &self,
        quantity: Quantity,
        u0: f64,
        v0: f64,
        a0: f64,
        a1: f64,
        level: f64,
    ) -> bool {
        let t = self.target(quantity);
        self.energy_bound(t, u0, v0, a0, a1) > level && self.taylor_bound(t, u0, v0, a0, a1) > level
    }

    /// Energy bound: max|linear part| + √(z0² + z0'²/ω²), and the size of the terms
    /// (for the rounding margin).
    fn energy_bound(&self, t: Target, u0: f64, v0: f64, a0: f64, a1: f64) -> f64 {
        let ((z0, z0p), (l0, l1)) = self.split(t, u0, v0, a0, a1);
        let lin = l0.abs().max((l0 + l1 * self.h_s).abs());
        let free = (z0 * z0 + z0p * z0p * self.inv_omega2).sqrt();
        // Rounding: z0 and the linear part are differences of terms as large as |P|.
        let scale = lin + free + t.cu.abs() * u0.abs() + t.cv.abs() * v0.abs();
        lin + free + MARGIN * scale
    }

    /// f and its derivatives at τ = 0, from the equation of motion (no P).
    fn derivatives<const N: usize>(
        &self,
        t: Target,
        u0: f64,
        v0: f64,
        a0: f64,
        a1: f64,
    ) -> [f64; N] {
        let s = (a1 - a0) * self.inv_h_s;
        let (c, k) = (self.two_xi_omega, self.omega2);
        // u⁽ⁿ⁾ at 0: u'' = −c u' − k u − a0, u''' = −c u'' − k u' − s, then homogeneous
        // (the input's second derivative is zero inside the step). f⁽ⁿ⁾ = c_u u⁽ⁿ⁾ + c_v u⁽ⁿ⁺¹⁾.
        let mut out = [0.0_f64; N];
        let (mut prev2, mut prev1) = (0.0, 0.0);
        for n in 0..=N {
            let un = match n {
                0 => u0,
                1 => v0,
                2 => -c * v0 - k * u0 - a0,
                3 => -c * prev1 - k * prev2 - s,
                _ => -c * prev1 - k * prev2,
            };
            if n < N {
                out[n] += t.cu * un;
            }
            if n > 0 {
                out[n - 1] += t.cv * un;
            }
            (prev2, prev1) = (prev1, un);
        }
        out
    }

    /// Taylor bound: max over [0, h] of the cubic f0 + f1 τ + f2 τ²/2 + f3 τ³/6 (ends and
    /// the zeros of its derivative), plus h⁴/24·max|f''''| with max|f''''| bounded by
    /// f''''s energy.
    fn taylor_bound(&self, t: Target, u0: f64, v0: f64, a0: f64, a1: f64) -> f64 {
        let f: [f64; 6] = self.derivatives(t, u0, v0, a0, a1);
        let h = self.h_s;
        let cubic = |x: f64| f[0] + x * (f[1] + x * (f[2] / 2.0 + x * f[3] / 6.0));
        let mut m = f[0].abs().max(cubic(h).abs());
        // Derivative f1 + f2 x + (f3/2) x² = 0.
        let (qa, qb, qc) = (0.5 * f[3], f[2], f[1]);
        let mut check = |x: f64| {
            if x > 0.0 && x < h {
                m = m.max(cubic(x).abs());
            }
        };
        if qa == 0.0 {
            if qb != 0.0 {
                check(-qc / qb);
            }
        } else {
            let disc = qb * qb - 4.0 * qa * qc;
            if disc >= 0.0 {
                let r = disc.sqrt();
                // Citardauq form for the second root: no cancellation.
                let x1 = (-qb - qb.signum() * r) / (2.0 * qa);
                check(x1);
                if x1 != 0.0 {
                    check(qc / (qa * x1));
                }
            }
        }
        let f4_max = (f[4] * f[4] + f[5] * f[5] * self.inv_omega2).sqrt();
        let rem = h * h * h * h / 24.0 * f4_max;
        let scale = f
            .iter()
            .take(4)
            .enumerate()
            .fold(0.0, |acc, (n, &fi)| acc + fi.abs() * h.powi(n as i32));
        m + rem + MARGIN * scale
    }

    /// An upper bound on max √(u1² + u2²) over the step for two components under one
    /// oscillator (a horizontal pair), never below it: the smallest of
    /// - the per-component bounds' hypotenuse,
    /// - the pair's energy bound |p(τ)| + √(E1 + E2)/ω (p the particular parts, whose
    ///   norm, convex in τ, is largest at an end),
    /// - the first-order Taylor bound max(|u(0)|, |u(0) + h·u'(0)|) + h²/2·max|u''| (a norm
    ///   of a line is largest at an end), max|u''| bounded the same way one order up.
    ///
    /// |u1 cos θ + u2 sin θ| ≤ this at every angle θ; for one angle,
    /// [`WithinStep::bound_abs`] of the rotated state and input is tighter.
    pub fn bound_radius_u(&self, u0: [f64; 2], v0: [f64; 2], a0: [f64; 2], a1: [f64; 2]) -> f64 {
        let t = self.target(Quantity::Displacement);
        let b = |i: usize| self.bound_abs(Quantity::Displacement, u0[i], v0[i], a0[i], a1[i]);
        let hyp = b(0).hypot(b(1));
        let mut e = 0.0;
        let (mut p0, mut p1) = ([0.0; 2], [0.0; 2]);
        let mut scale = 0.0;
        for i in 0..2 {
            let ((z0, z0p), (l0, l1)) = self.split(t, u0[i], v0[i], a0[i], a1[i]);
            e += z0 * z0 + z0p * z0p * self.inv_omega2;
            p0[i] = l0;
            p1[i] = l0 + l1 * self.h_s;
            scale += l0.abs() + p1[i].abs() + u0[i].abs();
        }
        let lin = p0[0].hypot(p0[1]).max(p1[0].hypot(p1[1]));
        let energy = lin + e.sqrt() + MARGIN * (scale + e.sqrt());
        let h = self.h_s;
        // max|u''| ≤ max(|u''(0)|, |u''(0) + h u'''(0)|) + h²/2·max|u''''| (Taylor again;
        // u'''' a free vibration of both components, bounded by their summed energy).
        let d: [[f64; 6]; 2] =
            std::array::from_fn(|i| self.derivatives(t, u0[i], v0[i], a0[i], a1[i]));
        let e4 = (0..2).fold(0.0, |e, i| {
            e + d[i][4] * d[i][4] + d[i][5] * d[i][5] * self.inv_omega2
        });
        let b2 = d[0][2]
            .hypot(d[1][2])
            .max((d[0][2] + h * d[0][3]).hypot(d[1][2] + h * d[1][3]))
            + 0.5 * h * h * e4.sqrt();
        let ends = u0[0]
            .hypot(u0[1])
            .max((u0[0] + h * v0[0]).hypot(u0[1] + h * v0[1]));
        let rem = 0.5 * h * h * b2;
        let taylor = ends + rem + MARGIN * (ends + rem + h * v0[0].hypot(v0[1]));
        hyp.min(energy).min(taylor)
    }
}

/// u'', u''', u'''' and u⁽⁵⁾ at a step's start from the equation of motion (the input a0 →
/// a1 linear over the step), for the bounds the side-by-side backend shares with the
/// reference.
#[inline(always)]
fn start_derivatives(t: &ScreenTerms, (u0, v0): (f64, f64), a0: f64, a1: f64) -> [f64; 4] {
    let (c, k) = (t.two_xi_omega, t.omega2);
    let s = (a1 - a0) * t.inv_h_s;
    let u2 = -c * v0 - k * u0 - a0;
    let u3 = -c * u2 - k * v0 - s;
    let u4 = -c * u3 - k * u2;
    let u5 = -c * u4 - k * u3;
    [u2, u3, u4, u5]
}

/// The range (min, max) over τ ∈ [0, h] of the cubic Hermite interpolant H with H(0) = f0,
/// H'(0) = d0, H(h) = f1, H'(h) = d1: its ends and the zeros of H' inside, found from the
/// quadratic H' = 0 (Press et al., Numerical Recipes, 3rd ed., eq. 5.6.4–5.6.5, which has
/// no cancellation). Branch-free, so that a loop over many systems vectorizes: a root
/// outside [0, h], or a "root" of a quadratic with no real one (the discriminant clamped
/// at 0), is clamped into [0, h], where H's value lies within the range anyway.
#[inline(always)]
pub(crate) fn hermite_range(f0: f64, d0: f64, f1: f64, d1: f64, h: f64) -> (f64, f64) {
    // On x = τ/h ∈ [0, 1]: H = f0 + D0·x + c2·x² + c3·x³.
    let (dd0, dd1) = (h * d0, h * d1);
    let delta = f1 - f0;
    let c2 = 3.0 * delta - 2.0 * dd0 - dd1;
    let c3 = dd0 + dd1 - 2.0 * delta;
    // H'(x) = qc + qb·x + qa·x².
    let (qa, qb, qc) = (3.0 * c3, 2.0 * c2, dd0);
    let disc = (qb * qb - 4.0 * qa * qc).max(0.0);
    let q = -0.5 * (qb + disc.sqrt().copysign(qb));
    let x1 = if qa != 0.0 { q / qa } else { 0.0 };
    let x2 = if q != 0.0 { qc / q } else { 0.0 };
    let at = |x: f64| {
        let x = x.clamp(0.0, 1.0);
        f0 + x * (dd0 + x * (c2 + x * c3))
    };
    let (h1, h2) = (at(x1), at(x2));
    (f0.min(f1).min(h1).min(h2), f0.max(f1).max(h1).max(h2))
}

/// An upper bound on max |u| over a step from its state at both ends, never below it
/// (module docs, the Hermite bound): |H| maximised exactly, plus h⁴/384·max|u''''|, plus a
/// rounding margin. `t` holds the oscillator's rates; (u1, v1) is the state the recurrence
/// gives at the step's end. Shared, operation for operation, by
/// [`WithinStep::hermite_bound_u`] and the inelastic side-by-side backend, whose lanes
/// must decide exactly as the reference does.
#[inline(always)]
pub(crate) fn hermite_bound_u(
    t: &ScreenTerms,
    (u0, v0): (f64, f64),
    (u1, v1): (f64, f64),
    a0: f64,
    a1: f64,
) -> f64 {
    let h = t.h_s;
    // u'''' is a free vibration inside the step (the input's second derivative is zero),
    // so its energy bounds it.
    let [_, _, u4, u5] = start_derivatives(t, (u0, v0), a0, a1);
    let u4_max = (u4 * u4 + u5 * u5 * t.inv_omega2).sqrt();
    let rem = h * h * h * h / 384.0 * u4_max;
    let (lo, hi) = hermite_range(u0, v0, u1, v1, h);
    let scale = u0.abs() + u1.abs() + h * (v0.abs() + v1.abs()) + rem;
    (-lo).max(hi) + rem + t.margin * scale
}

/// A cheap upper bound on max |u| over a step from its state at both ends, never below it,
/// with no square root or division (module docs): where u' keeps its sign through the step
/// (proved from the chord of u' at both ends less max|u'''|·h²/8, the interpolation
/// error of a chord), u is monotone and its ends bound it; elsewhere Taylor's
/// |u0| + |u0'|·h + max|u''|·h²/2. Inside a step the input's second derivative is zero, so
/// u'' and u''' are damped free vibrations and each is bounded by its energy,
/// |x| ≤ √(x0² + x0'²/ω²) ≤ |x0| + |x0'|/ω. Looser than [`hermite_bound_u`] where a crest
/// is inside, but enough for most steps: the inelastic side-by-side backend computes the
/// Hermite bound (two square roots and two divisions, most of its vector step's time)
/// only where this one is above the level. Shared, operation for operation, by
/// [`WithinStep::cheap_bound_u`] and that backend.
#[inline(always)]
pub(crate) fn cheap_bound_u(
    t: &ScreenTerms,
    (u0, v0): (f64, f64),
    (u1, v1): (f64, f64),
    a0: f64,
    a1: f64,
) -> f64 {
    let h = t.h_s;
    let [u2, u3, u4, _] = start_derivatives(t, (u0, v0), a0, a1);
    let acc_max = u2.abs() + u3.abs() * t.inv_omega;
    let jerk_max = u3.abs() + u4.abs() * t.inv_omega;
    let sag = jerk_max * h * h * 0.125;
    let keeps_sign =
        v0 * v1 > 0.0 && v0.abs().min(v1.abs()) > sag + t.margin * (v0.abs() + v1.abs() + sag);
    let ends = u0.abs().max(u1.abs());
    let taylor = u0.abs() + v0.abs() * h + 0.5 * acc_max * h * h;
    let bound = if keeps_sign { ends } else { taylor };
    bound + t.margin * (ends + taylor)
}

/// A lower bound on σu' over a step of the EPP plastic branch (u'' + c·u' = −a(τ) − σfy,
/// module docs of [`crate::inelastic`]'s oscillator) from its state at both ends: the
/// Hermite interpolant of σu' (ends σu', σu''), minus the remainder h⁴/384·max|u⁽⁵⁾|. There
/// u'' + s/c decays as e^{−cτ}, so u''' = −(c·u''(0) + s)·e^{−cτ} and
/// |u⁽⁵⁾| = c²·|u'''| ≤ c²·|c·u''(0) + s|. Positive is a proof that u' keeps the sign σ
/// through the step (no unloading inside).
#[inline(always)]
pub(crate) fn plastic_velocity_low(
    sigma: f64,
    (v0, acc0): (f64, f64),
    (v1, acc1): (f64, f64),
    c: f64,
    slope: f64,
    h: f64,
) -> f64 {
    let rem = h * h * h * h / 384.0 * (c * c * (c * acc0 + slope).abs());
    let (lo, _) = hermite_range(sigma * v0, sigma * acc0, sigma * v1, sigma * acc1, h);
    let scale = v0.abs() + v1.abs() + h * (acc0.abs() + acc1.abs()) + rem;
    lo - rem - MARGIN * scale
}

/// Relative rounding margin the bounds are raised by (many times f64's ε; the bounds are
/// for skipping work, so a loose margin costs nothing measurable).
const MARGIN: f64 = 1e-12;

#[cfg(test)]
mod tests {
    use super::*;
    use crate::response::coefficients;
    use std::f64::consts::PI;

    fn osc(period_s: f64, damping: f64) -> Oscillator {
        Oscillator { period_s, damping }
    }

    fn rel(got: f64, want: f64) -> f64 {
        (got - want).abs() / want.abs()
    }

    /// A constant input a0 from rest (Chopra eq. 4.3.3, p0/k = −a0/ω²):
    /// u = −(a0/ω²)(1 − e^{−ξωt}(cos ω_d t + ξ/√(1−ξ²) sin ω_d t)), whose peak
    /// (a0/ω²)(1 + e^{−πξ/√(1−ξ²)}) is at t = π/ω_d; u' = −(a0/ω_d) e^{−ξωt} sin ω_d t peaks
    /// at ω_d t = arccos ξ at (a0/ω)·exp(−ξ arccos ξ/√(1−ξ²)); the absolute acceleration
    /// a0(1 − e^{−ξωt}(cos ω_d t − ξ/√(1−ξ²) sin ω_d t)) at tan ω_d t = 2ξ√(1−ξ²)/(2ξ² − 1).
    /// The step is placed so each peak falls inside it, away from its ends.
    #[test]
    fn step_input_peaks_at_their_closed_form_times() {
        for &z in &[0.0, 0.02, 0.05, 0.3, 0.7] {
            let (t, a0) = (0.37, 1.7);
            let w = omega(t);
            let sq = (1.0_f64 - z * z).sqrt();
            let wd = w * sq;
            let e = |time: f64| (-z * w * time).exp();
            let u = |time: f64| {
                -(a0 / (w * w)) * (1.0 - e(time) * ((wd * time).cos() + z / sq * (wd * time).sin()))
            };
            let v = |time: f64| -(a0 / wd) * e(time) * (wd * time).sin();
            let t_u = PI / wd;
            let t_v = z.acos() / wd;
            let t_a = (2.0 * z * sq).atan2(2.0 * z * z - 1.0) / wd;
            let cases = [
                (
                    Quantity::Displacement,
                    t_u,
                    a0 / (w * w) * (1.0 + (-PI * z / sq).exp()),
                ),
                (Quantity::Velocity, t_v, a0 / w * (-z * z.acos() / sq).exp()),
                (
                    Quantity::AbsAcceleration,
                    t_a,
                    (a0 * (1.0 - e(t_a) * ((wd * t_a).cos() - z / sq * (wd * t_a).sin()))).abs(),
                ),
            ];
            for (q, t_peak, want) in cases {
                // A step of h = 0.3 T starting 0.4 h before the peak.
                let h = 0.3 * t;
                let start = t_peak - 0.4 * h;
                let ws = WithinStep::new(osc(t, z), h);
                let ex = ws.extremum(q, u(start), v(start), a0, a0);
                assert!(
                    rel(ex.value.abs(), want) < 1e-12,
                    "{q:?} z={z}: {} vs closed form {want} (rel {:e})",
                    ex.value.abs(),
                    rel(ex.value.abs(), want)
                );
                assert!(
                    (ex.tau_s - 0.4 * h).abs() < 1e-6 * t,
                    "{q:?} z={z}: peak at {} s into the step, closed form {} s",
                    ex.tau_s,
                    0.4 * h
                );
            }
        }
    }

    /// Free vibration, undamped (harmonic): from (u0, v0) the crest is √(u0² + (v0/ω)²)
    /// (Chopra eq. 2.1.5), the velocity's ω times that, the absolute acceleration's ω²
    /// times it; a step of a quarter period starting just after a zero of u holds each.
    /// Critically damped from (0, v0): u = v0 t e^{−ωt}, peak v0/(eω) at t = 1/ω
    /// (eq. 2.2.9). Overdamped (ξ = 3) from (0, v0): u = v0 (e^{r1 t} − e^{r2 t})/(r1 − r2),
    /// peak at t = ln(r2/r1)/(r1 − r2) (eq. 2.2.13).
    #[test]
    fn free_vibration_crests() {
        let (t, a) = (0.8, 0.03);
        let w = omega(t);
        // u = a sin(ω(τ + τ0)) from τ0 = 0.05 T: crest at τ = 0.2 T.
        let ph = 2.0 * PI * 0.05;
        let (u0, v0) = (a * ph.sin(), a * w * ph.cos());
        let ws = WithinStep::new(osc(t, 0.0), 0.3 * t);
        let ex = ws.extremum(Quantity::Displacement, u0, v0, 0.0, 0.0);
        assert!(rel(ex.value, a) < 1e-13, "{} vs {a}", ex.value);
        assert!((ex.tau_s - 0.2 * t).abs() < 1e-9);
        // u' = aω cos(ω(τ + τ0)): its crest −aω at τ = 0.45 T; a step of 0.5 T holds it.
        let ws = WithinStep::new(osc(t, 0.0), 0.5 * t);
        let ex = ws.extremum(Quantity::Velocity, u0, v0, 0.0, 0.0);
        assert!(rel(ex.value, -a * w) < 1e-13, "{} vs {}", ex.value, -a * w);
        assert!((ex.tau_s - 0.45 * t).abs() < 1e-9);
        let ex = ws.extremum(Quantity::AbsAcceleration, u0, v0, 0.0, 0.0);
        assert!(rel(ex.value.abs(), a * w * w) < 1e-13);

        let (t, v0) = (0.5, 0.2);
        let w = omega(t);
        let ws = WithinStep::new(osc(t, 1.0), 2.0 / w);
        let ex = ws.extremum(Quantity::Displacement, 0.0, v0, 0.0, 0.0);
        let want = v0 / (std::f64::consts::E * w);
        assert!(
            rel(ex.value, want) < 1e-13,
            "critical: {} vs {want}",
            ex.value
        );
        assert!((ex.tau_s - 1.0 / w).abs() < 1e-9);

        let z: f64 = 3.0;
        let r1 = -z * w + w * (z * z - 1.0).sqrt();
        let r2 = -z * w - w * (z * z - 1.0).sqrt();
        let t_peak = (r2 / r1).ln() / (r1 - r2);
        let want = v0 * ((r1 * t_peak).exp() - (r2 * t_peak).exp()) / (r1 - r2);
        let ws = WithinStep::new(osc(t, z), 3.0 * t_peak);
        let ex = ws.extremum(Quantity::Displacement, 0.0, v0, 0.0, 0.0);
        assert!(
            rel(ex.value, want) < 1e-12,
            "overdamped: {} vs {want}",
            ex.value
        );
        assert!((ex.tau_s - t_peak).abs() < 1e-9);
    }

    /// The state at τ = h is the recurrence's x[k+1] (coefficients::exact, an independent
    /// derivation by the matrix exponential), for every damping regime.
    #[test]
    fn state_at_the_step_end_is_the_recurrence() {
        for &(t, h) in &[(0.5, 0.01), (0.01, 0.02), (20.0, 0.005), (0.1, 0.1)] {
            for &z in &[0.0, 0.05, 0.9999, 1.0, 1.0001, 2.0, 9.9] {
                let c = coefficients::exact(osc(t, z), h);
                let a = c.a();
                let (u0, v0, a0, a1) = (0.013, -0.4, 1.3, -2.1);
                let want_u = a[0][0] * u0 + a[0][1] * v0 + c.b0[0] * a0 + c.b1[0] * a1;
                let want_v = a[1][0] * u0 + a[1][1] * v0 + c.b0[1] * a0 + c.b1[1] * a1;
                let (u, v) = WithinStep::new(osc(t, z), h).state_at(h, u0, v0, a0, a1);
                let su = want_u.abs() + (a0.abs() + a1.abs()) * h * h;
                let sv = want_v.abs() + (a0.abs() + a1.abs()) * h;
                assert!(
                    (u - want_u).abs() < 1e-11 * su,
                    "T={t} h={h} z={z}: u {u} vs {want_u}"
                );
                assert!(
                    (v - want_v).abs() < 1e-11 * sv,
                    "T={t} h={h} z={z}: v {v} vs {want_v}"
                );
            }
        }
    }

    /// A tiny deterministic generator (xorshift64*), for reproducible states and inputs.
    struct Rng(u64);
    impl Rng {
        fn next(&mut self) -> f64 {
            self.0 ^= self.0 >> 12;
            self.0 ^= self.0 << 25;
            self.0 ^= self.0 >> 27;
            let x = self.0.wrapping_mul(0x2545_f491_4f6c_dd1d);
            (x >> 11) as f64 / (1u64 << 53) as f64 * 2.0 - 1.0
        }
    }

    /// The independent path: the exact recurrence over `n` equal sub-steps of the step, the
    /// input interpolated linearly, |f| read at every sub-step.
    fn dense(o: Oscillator, h: f64, n: usize, x0: (f64, f64), a0: f64, a1: f64) -> Peaks {
        let c = coefficients::exact(o, h / n as f64);
        let a = c.a();
        let (mut u, mut v) = x0;
        let read = |u: f64, v: f64, p: &mut Peaks| {
            p.sd_m = p.sd_m.max(u.abs());
            p.sv_mps = p.sv_mps.max(v.abs());
            p.sa_mps2 = p.sa_mps2.max((c.two_xi_omega * v + c.omega2 * u).abs());
        };
        let mut p = Peaks::default();
        read(u, v, &mut p);
        for j in 0..n {
            let ak = a0 + (a1 - a0) * (j as f64 / n as f64);
            let ak1 = a0 + (a1 - a0) * ((j + 1) as f64 / n as f64);
            (u, v) = (
                a[0][0] * u + a[0][1] * v + c.b0[0] * ak + c.b1[0] * ak1,
                a[1][0] * u + a[1][1] * v + c.b0[1] * ak + c.b1[1] * ak1,
            );
            read(u, v, &mut p);
        }
        p
    }

    /// Against dense sub-sampling of the recurrence, for every damping regime and periods
    /// from a third of the step to 2000 steps: the continuous maximum is never below the
    /// dense one and within 1e-9 of it. The dense reading falls short of the true maximum
    /// M by at most ½·max|f''|·(δ/2)² for sub-step δ; δ is chosen so that this is below
    /// 3e-10·M, from upper bounds of |f''| (the screening bounds of u, u' and the equation of
    /// motion) and a lower bound of M (the larger end). Cases that would need more than 4e6
    /// sub-steps (a maximum tiny against the input's scale) are left out, and counted.
    /// Also: the screening bounds are never below the maximum.
    #[test]
    fn agrees_with_dense_sub_sampling_and_bounds_hold() {
        let h = 0.01;
        let mut rng = Rng(0x9e37_79b9_7f4a_7c15);
        let mut interior = [0usize; 3];
        let mut cases = 0;
        let mut skipped = 0;
        let mut worst = 0.0_f64;
        for &t_over_h in &[0.3, 1.0, 3.7, 10.0, 100.0, 2000.0] {
            for &z in &[0.0, 0.05, 0.5, 0.999, 1.0, 1.001, 3.0, 9.9] {
                let o = osc(t_over_h * h, z);
                let w = omega(o.period_s);
                let ws = WithinStep::new(o, h);
                for _ in 0..12 {
                    // States of the size the input drives: u ~ a/ω², v ~ a/ω.
                    let amp = 1.0 / (w * w);
                    let (u0, v0) = (rng.next() * amp, rng.next() * amp * w);
                    let (a0, a1) = (rng.next(), rng.next());
                    let got = ws.max_abs(u0, v0, a0, a1);
                    let ends = {
                        let (u1, v1) = ws.state_at(h, u0, v0, a0, a1);
                        let at = |u: f64, v: f64| (c_at(&ws, u, v)).abs();
                        [
                            u0.abs().max(u1.abs()),
                            v0.abs().max(v1.abs()),
                            at(u0, v0).max(at(u1, v1)),
                        ]
                    };
                    // Upper bounds of |u|, |u'|, |u''|, |u'''| over the step, hence of each f''.
                    let (c2, k2) = (ws.two_xi_omega, ws.omega2);
                    let bu = ws.bound_abs(Quantity::Displacement, u0, v0, a0, a1);
                    let bv = ws.bound_abs(Quantity::Velocity, u0, v0, a0, a1);
                    let b2 = c2 * bv + k2 * bu + a0.abs().max(a1.abs());
                    let b3 = c2 * b2 + k2 * bv + ((a1 - a0) / h).abs();
                    let f2 = [b2, b3, k2 * b2 + c2 * b3];
                    let n = (0..3)
                        .map(|k| (h / 2.0 * (f2[k] / (2.0 * 3e-10 * ends[k])).sqrt()).ceil())
                        .fold(200.0, f64::max);
                    if n > 4e6 {
                        skipped += 1;
                        continue;
                    }
                    let n = n as usize;
                    let want = dense(o, h, n, (u0, v0), a0, a1);
                    for (k, (q, g, wv)) in [
                        (Quantity::Displacement, got.sd_m, want.sd_m),
                        (Quantity::Velocity, got.sv_mps, want.sv_mps),
                        (Quantity::AbsAcceleration, got.sa_mps2, want.sa_mps2),
                    ]
                    .into_iter()
                    .enumerate()
                    {
                        let r = (g - wv) / wv;
                        worst = worst.max(r.abs());
                        assert!(
                            r > -1e-9 && r < 1e-9,
                            "T={} z={z} {q:?}: continuous {g:e} vs dense ({n} sub-steps) {wv:e} (rel {r:e})",
                            o.period_s
                        );
                        if wv > ends[k] * (1.0 + 1e-6) {
                            interior[k] += 1;
                        }
                        let b = ws.bound_abs(q, u0, v0, a0, a1);
                        assert!(
                            b >= g,
                            "T={} z={z} {q:?}: bound {b:e} below max {g:e}",
                            o.period_s
                        );
                    }
                    cases += 1;
                }
            }
        }
        eprintln!("{cases} cases, {skipped} skipped, worst relative difference {worst:e}");
        assert!(skipped * 10 < cases, "{skipped} cases skipped, {cases} run");
        // The test must see maxima inside steps, not only at their ends.
        for (k, &n) in interior.iter().enumerate() {
            assert!(
                n > cases / 10,
                "quantity {k}: {n} of {cases} cases peak inside the step"
            );
        }
    }

    /// The Hermite bound against the exact continuous maximum ([`WithinStep::max_abs_u`],
    /// itself held to dense sub-sampling above), in every damping regime: never below it.
    /// And tight where the step is short against the period (ωh ≤ 0.63) below critical
    /// damping: within 2 % of the state's scale a/ω² on these harsh inputs (the input may
    /// cross its whole range within the step, so u'''' and the remainder h⁴/384·max|u''''|
    /// are large), and at least ten times tighter than the energy/Taylor bound on the same
    /// cases (measured 0.86 % against 17 %). Heavily overdamped, u''''s energy bound is as
    /// loose as the Taylor bound's.
    #[test]
    fn hermite_bound_holds_and_is_tight() {
        let (mut worst_tight, mut worst_other) = (0.0_f64, 0.0_f64);
        for_random_steps(0x2545_f491_4f6c_dd1d, |st| {
            let (ws, (u0, v0), (a0, a1), max) = (st.ws, st.x0, st.a, st.max);
            let b = ws.hermite_bound_u(st.x0, st.x1, a0, a1);
            assert!(
                b >= max,
                "T={} z={}: Hermite bound {b:e} below the maximum {max:e}",
                st.period_s,
                st.damping
            );
            if st.t_over_h >= 10.0 && st.damping < 1.0 {
                worst_tight = worst_tight.max((b - max) / st.amp);
                let other = ws.bound_abs(Quantity::Displacement, u0, v0, a0, a1);
                worst_other = worst_other.max((other - max) / st.amp);
            }
        });
        eprintln!("Hermite bound at most {worst_tight:e} above; energy/Taylor {worst_other:e}");
        assert!(
            worst_tight < 0.02,
            "Hermite bound {worst_tight:e} above the maximum"
        );
        assert!(
            worst_other > 10.0 * worst_tight,
            "energy/Taylor {worst_other:e}"
        );
    }

    /// One random step of [`for_random_steps`]: the oscillator, its start, input and end
    /// (the closed form's), and the exact maximum of |u| over it.
    struct RandomStep<'a> {
        t_over_h: f64,
        period_s: f64,
        damping: f64,
        ws: &'a WithinStep,
        amp: f64,
        x0: (f64, f64),
        x1: (f64, f64),
        a: (f64, f64),
        max: f64,
    }

    /// 40 random steps (h = 0.01 s, states and inputs of the oscillator's own scale) for
    /// each of 6 period/step ratios × 8 dampings, over-critical included: what the
    /// within-step bounds are checked on.
    fn for_random_steps(seed: u64, mut check: impl FnMut(RandomStep)) {
        let h = 0.01;
        let mut rng = Rng(seed);
        for &t_over_h in &[0.3, 1.0, 3.7, 10.0, 100.0, 2000.0] {
            for &z in &[0.0, 0.05, 0.5, 0.999, 1.0, 1.001, 3.0, 9.9] {
                let o = osc(t_over_h * h, z);
                let w = omega(o.period_s);
                let ws = WithinStep::new(o, h);
                for _ in 0..40 {
                    let amp = 1.0 / (w * w);
                    let (u0, v0) = (rng.next() * amp, rng.next() * amp * w);
                    let (a0, a1) = (rng.next(), rng.next());
                    check(RandomStep {
                        t_over_h,
                        period_s: o.period_s,
                        damping: z,
                        ws: &ws,
                        amp,
                        x0: (u0, v0),
                        x1: ws.state_at(h, u0, v0, a0, a1),
                        a: (a0, a1),
                        max: ws.max_abs_u(u0, v0, a0, a1),
                    });
                }
            }
        }
    }

    /// [`cheap_bound_u`] is never below the exact within-step maximum, over the same
    /// period/step ratios and dampings as the Hermite bound (over-critical included), and
    /// where u' provably keeps its sign it is the larger end to the rounding margin: the
    /// case that lets the side-by-side backend skip the Hermite bound (asserted to occur,
    /// else the test would not exercise it).
    #[test]
    fn cheap_bound_holds() {
        let (mut at_ends, mut total) = (0, 0);
        for_random_steps(0x1234_5678_9abc_def1, |st| {
            let b = st.ws.cheap_bound_u(st.x0, st.x1, st.a.0, st.a.1);
            let max = st.max;
            assert!(
                b >= max,
                "T={} z={}: cheap bound {b:e} below the maximum {max:e}",
                st.period_s,
                st.damping
            );
            total += 1;
            if b <= max * (1.0 + 1e-9) {
                at_ends += 1;
            }
        });
        eprintln!("cheap bound at the larger end in {at_ends} of {total} steps");
        assert!(at_ends > total / 10, "{at_ends} of {total}");
    }

    /// [`plastic_velocity_low`] against the EPP plastic branch's closed form sampled densely
    /// (u' = v0·e^{−cτ} + g0·τ·φ1(−cτ) − s·τ²·φ2(−cτ), summed here by its own series): never
    /// above the minimum of σu', and below it by at most twice the remainder h⁴/384·max|u⁽⁵⁾|
    /// (H is within one remainder of u', and the bound subtracts another) plus what the
    /// sampling misses.
    #[test]
    fn plastic_velocity_low_holds() {
        let h = 0.01;
        let mut rng = Rng(0x9e37_79b9_7f4a_7c15);
        let mut worst = 0.0_f64;
        for &c in &[0.0, 0.1, 1.0, 10.0] {
            for _ in 0..200 {
                let sigma = if rng.next() > 0.0 { 1.0 } else { -1.0 };
                let (v0, a0, a1, fy) = (rng.next() * 0.05, rng.next(), rng.next(), 0.5);
                let s = (a1 - a0) / h;
                let g0 = -a0 - sigma * fy;
                // u'(τ) by its Taylor series: u'' = g0 − s·τ − c·u', so u''' = −s − c·u''
                // and u'⁽ⁿ⁺¹⁾ = −c·u'⁽ⁿ⁾ beyond.
                let vel = |t: f64| {
                    let (mut dn, mut sum, mut tn) = (v0, v0, 1.0);
                    for n in 1..60 {
                        dn = match n {
                            1 => g0 - c * v0,
                            2 => -s - c * dn,
                            _ => -c * dn,
                        };
                        tn *= t / n as f64;
                        sum += dn * tn;
                    }
                    sum
                };
                let acc = |t: f64, v: f64| g0 - s * t - c * v;
                let v1 = vel(h);
                let low =
                    plastic_velocity_low(sigma, (v0, acc(0.0, v0)), (v1, acc(h, v1)), c, s, h);
                let min = (0..=2000)
                    .map(|i| sigma * vel(h * i as f64 / 2000.0))
                    .fold(f64::INFINITY, f64::min);
                assert!(low <= min, "c={c}: bound {low:e} above the minimum {min:e}");
                let rem = h.powi(4) / 384.0 * c * c * (c * acc(0.0, v0) + s).abs();
                // Plus what 2000 samples miss of a minimum inside: ½·max|u'''|·(h/4000)².
                let sampling = 0.5 * (c * acc(0.0, v0) + s).abs() * (h / 4000.0).powi(2);
                let slack = 2.0 * rem + sampling + 1e-12 * (v0.abs() + v1.abs() + h * 2.0);
                worst = worst.max((min - low) / slack);
            }
        }
        eprintln!("plastic velocity bound below the minimum by at most {worst:e} of its slack");
        assert!(
            worst <= 1.0,
            "plastic velocity bound {worst:e} of its slack below the minimum"
        );
    }

    fn c_at(ws: &WithinStep, u: f64, v: f64) -> f64 {
        ws.two_xi_omega * v + ws.omega2 * u
    }

    /// The pair's radius bound is never below the dense maximum of √(u1² + u2²), and is
    /// close to it where the step is short against the period: its slack is the Taylor
    /// remainder h²/2·|u''|, of order (ωh)²/2 of the input's static response a/ω²
    /// (8e-5 at T = 500 h).
    #[test]
    fn radius_bound_holds_and_is_tight_at_long_periods() {
        let h = 0.01;
        let mut rng = Rng(7);
        for &t_over_h in &[0.5, 2.0, 10.0, 50.0, 500.0] {
            for &z in &[0.0, 0.05, 0.2, 1.0, 4.0] {
                let o = osc(t_over_h * h, z);
                let w = omega(o.period_s);
                let ws = WithinStep::new(o, h);
                let c = coefficients::exact(o, h / 2000.0);
                let a = c.a();
                for _ in 0..8 {
                    let amp = 1.0 / (w * w);
                    let u0 = [rng.next() * amp, rng.next() * amp];
                    let v0 = [rng.next() * amp * w, rng.next() * amp * w];
                    let a0 = [rng.next(), rng.next()];
                    let a1 = [rng.next(), rng.next()];
                    let mut x = [(u0[0], v0[0]), (u0[1], v0[1])];
                    let mut rmax = u0[0].hypot(u0[1]);
                    for j in 0..2000 {
                        for i in 0..2 {
                            let ak = a0[i] + (a1[i] - a0[i]) * (j as f64 / 2000.0);
                            let ak1 = a0[i] + (a1[i] - a0[i]) * ((j + 1) as f64 / 2000.0);
                            let (u, v) = x[i];
                            x[i] = (
                                a[0][0] * u + a[0][1] * v + c.b0[0] * ak + c.b1[0] * ak1,
                                a[1][0] * u + a[1][1] * v + c.b0[1] * ak + c.b1[1] * ak1,
                            );
                        }
                        rmax = rmax.max(x[0].0.hypot(x[1].0));
                    }
                    let b = ws.bound_radius_u(u0, v0, a0, a1);
                    assert!(
                        b >= rmax,
                        "T={} z={z}: bound {b:e} below {rmax:e}",
                        o.period_s
                    );
                    if t_over_h >= 500.0 {
                        assert!(
                            b <= rmax * 1.005,
                            "T={} z={z}: bound {b:e} vs {rmax:e}",
                            o.period_s
                        );
                    }
                }
            }
        }
    }

    /// Piece count: a quarter damped period at most, one piece at and above critical damping.
    #[test]
    fn pieces_are_at_most_a_quarter_damped_period() {
        let h = 0.02;
        assert_eq!(WithinStep::new(osc(1.0, 0.05), h).pieces(), 1);
        // ω_d h = 2π·0.02/0.01·√(1 − 0.0025) = 12.55 → ⌈2·12.55/π⌉ = 8.
        assert_eq!(WithinStep::new(osc(0.01, 0.05), h).pieces(), 8);
        assert_eq!(WithinStep::new(osc(0.001, 1.0), h).pieces(), 1);
        assert_eq!(WithinStep::new(osc(0.001, 5.0), h).pieces(), 1);
    }
}
