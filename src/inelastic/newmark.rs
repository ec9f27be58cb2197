//! Newmark average acceleration (γ = 1/2, β = 1/4) with Newton–Raphson iterations for the
//! yielding oscillator, as the textbook does it (Chopra, Dynamics of Structures, 5th ed.,
//! §5.7, Table 5.7.2), sub-stepped: the record is interpolated linearly to n sub-steps
//! per sample (n = [`crate::response::newmark::auto_substeps`] unless given: h ≤ T/100 and
//! h ≤ dt/4, the elastic Newmark path's rule) and peaks are read at the sub-steps.
//!
//! Per unit mass, with p = −a_g, Table 5.7.2's constants are a1 = 4/h² + 2c/h,
//! a2 = 4/h + c, a3 = 1, k̂_T = k_T + a1, and at each step
//! p̂_{i+1} = p_{i+1} + a1·u_i + a2·u'_i + a3·u''_i; then Newton on
//! R(u) = p̂ − fs(u) − a1·u with the tangent k_T of the state determination (k elastic,
//! αk yielding) until |Δu| ≤ [`NEWTON_TOL`]·u_y. The force–deformation law and its
//! return mapping are those of [`super::oscillator`] (a spring αk in parallel with an EPP
//! spring (1 − α)k, yield force (1 − α)fy).

use super::oscillator::{Response, System};
use crate::response::coefficients::omega;

/// Newton stops when the correction is below this fraction of u_y.
pub const NEWTON_TOL: f64 = 1e-12;

/// Newton iterations allowed per sub-step (a piecewise-linear fs converges in a few).
const NEWTON_MAX: u32 = 50;

/// A yielding oscillator integrated by Newmark average acceleration with `substeps`
/// sub-steps per record step.
#[derive(Debug, Clone, Copy)]
pub struct NewmarkOscillator {
    sys: System,
    dt_s: f64,
    substeps: u32,
}

impl NewmarkOscillator {
    pub fn new(sys: System, dt_s: f64, substeps: Option<u32>) -> Self {
        let n = substeps
            .unwrap_or_else(|| crate::response::newmark::auto_substeps(dt_s, sys.period_s))
            .max(1);
        NewmarkOscillator {
            sys,
            dt_s,
            substeps: n,
        }
    }

    pub fn substeps(&self) -> u32 {
        self.substeps
    }

    /// Run over `accel_mps2` from rest; peaks read at every sub-step.
    pub fn run(&self, accel_mps2: &[f64]) -> Response {
        let w = omega(self.sys.period_s);
        let k = w * w;
        let c = 2.0 * self.sys.damping * w;
        let alpha = self.sys.hysteresis.alpha();
        let fy = self.sys.fy_mps2;
        let uy = fy / k;
        let n = self.substeps;
        let h = self.dt_s / n as f64;
        let a1 = 4.0 / (h * h) + 2.0 * c / h;
        let a2 = 4.0 / h + c;
        let a3 = 1.0;
        // State determination: (fs, k_T, u_p trial, yielding direction or 0).
        let determine = |u: f64, up: f64| -> (f64, f64, f64, f64) {
            let e = u - up;
            if e.abs() > uy {
                let sigma = e.signum();
                (
                    alpha * k * u + sigma * (1.0 - alpha) * fy,
                    alpha * k,
                    u - sigma * uy,
                    sigma,
                )
            } else {
                (alpha * k * u + (1.0 - alpha) * k * e, k, up, 0.0)
            }
        };
        let mut r = Response::default();
        let (mut u, mut v) = (0.0_f64, 0.0_f64);
        let mut acc = -accel_mps2.first().copied().unwrap_or(0.0);
        let mut up = 0.0_f64;
        let mut yielding = 0.0_f64;
        for kk in 0..accel_mps2.len().saturating_sub(1) {
            let (ak, ak1) = (accel_mps2[kk], accel_mps2[kk + 1]);
            for j in 1..=n {
                let ag = crate::response::reference::interpolate(ak, ak1, j, n);
                let p_hat = -ag + a1 * u + a2 * v + a3 * acc;
                let mut un = u;
                let mut det = determine(un, up);
                for _ in 0..NEWTON_MAX {
                    let res = p_hat - det.0 - a1 * un;
                    let du = res / (det.1 + a1);
                    un += du;
                    det = determine(un, up);
                    if du.abs() <= NEWTON_TOL * uy {
                        break;
                    }
                }
                let (_, _, up_new, dir) = det;
                if dir != 0.0 && dir != yielding {
                    r.yield_excursions += 1;
                }
                yielding = dir;
                r.hysteretic_energy_jpkg += (1.0 - alpha) * fy * (up_new - up).abs();
                up = up_new;
                let du = un - u;
                let vn = 2.0 * du / h - v;
                acc = 4.0 * du / (h * h) - 4.0 * v / h - acc;
                u = un;
                v = vn;
                r.u_max_m = r.u_max_m.max(u.abs());
            }
        }
        r.plastic_m = up;
        r.u_end_m = u;
        r.v_end_mps = v;
        r
    }
}
