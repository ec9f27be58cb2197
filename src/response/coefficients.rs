//! Coefficients of the exact piecewise-linear recurrence, shared by every backend.
//!
//! Per unit mass the base-excited oscillator is u'' + 2ξω u' + ω² u = −a_g(t). With the
//! record taken as straight lines between samples, the state x = [u, u'] advances exactly
//! (Nigam & Jennings 1969, BSSA 59(2), eq. 13–15):
//!
//! x[k+1] = A x[k] + B0 a[k] + B1 a[k+1].
//!
//! We compute A, B0 and B1 for every ξ ≥ 0 from one matrix exponential (Van Loan 1978,
//! IEEE TAC 23(3), "Computing integrals involving the matrix exponential", thm. 1):
//! with M = [[0, 1], [−ω², −2ξω]], N = [0, −1]ᵀ and the augmented generator
//!
//! C = dt·[[M, N, 0], [0, 0, 1/dt], [0, 0, 0]]   (4×4; state [u, u', a, Δa]),
//!
//! exp(C) = [[A, F, G], [0, 1, 1], [0, 0, 1]], where F multiplies a[k] and G the slope
//! term Δa = a[k+1] − a[k]; so B0 = F − G and B1 = G.
//!
//! We never form exp(C) itself but D = exp(C) − I, by a Taylor series of expm1 on C/2^s and
//! the squaring rule (I + D)² − I = 2D + D², which keeps A − I accurate to relative
//! rounding when A is within 1e-6 of the identity (long periods, small dt). The textbook
//! closed forms lose about 1e-7 there by cancellation (docs/NUMERICS.md, "The exact recurrence"), and the f32
//! GPU kernel needs A − I itself (the increment form).

use crate::grid::Oscillator;

/// Recurrence coefficients of one oscillator at one time step, f64.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Coefficients {
    /// A − I, row-major: [[a11m1, a12], [a21, a22m1]].
    pub a_minus_i: [[f64; 2]; 2],
    /// Multiplies a[k] (m/s² → [m, m/s]).
    pub b0: [f64; 2],
    /// Multiplies a[k+1].
    pub b1: [f64; 2],
    /// ω², 1/s², for the absolute acceleration a_t = −(2ξω u' + ω² u).
    pub omega2: f64,
    /// 2ξω, 1/s.
    pub two_xi_omega: f64,
}

impl Coefficients {
    /// A itself (adds the identity back; exact in f64 to rounding of the diagonal).
    pub fn a(&self) -> [[f64; 2]; 2] {
        let m = self.a_minus_i;
        [[m[0][0] + 1.0, m[0][1]], [m[1][0], m[1][1] + 1.0]]
    }
}

/// ω = 2π/T, rad/s.
pub fn omega(period_s: f64) -> f64 {
    2.0 * std::f64::consts::PI / period_s
}

/// Coefficients for oscillator `osc` and time step `dt_s`. `osc.period_s` must be > 0
/// (period 0 is PGA and needs no integration).
pub fn exact(osc: Oscillator, dt_s: f64) -> Coefficients {
    debug_assert!(osc.period_s > 0.0 && dt_s > 0.0);
    let w = omega(osc.period_s);
    let z = osc.damping;
    // Generator C (see module docs), times dt.
    let mut c = [[0.0_f64; 4]; 4];
    c[0][1] = dt_s;
    c[1][0] = -w * w * dt_s;
    c[1][1] = -2.0 * z * w * dt_s;
    c[1][2] = -dt_s;
    c[2][3] = 1.0;
    let d = expm1_4(&c);
    let g = [d[0][3], d[1][3]];
    let f = [d[0][2], d[1][2]];
    Coefficients {
        a_minus_i: [[d[0][0], d[0][1]], [d[1][0], d[1][1]]],
        b0: [f[0] - g[0], f[1] - g[1]],
        b1: g,
        omega2: w * w,
        two_xi_omega: 2.0 * z * w,
    }
}

type M4 = [[f64; 4]; 4];

fn matmul(a: &M4, b: &M4) -> M4 {
    let mut r = [[0.0; 4]; 4];
    for i in 0..4 {
        for j in 0..4 {
            let mut s = 0.0;
            for k in 0..4 {
                s += a[i][k] * b[k][j];
            }
            r[i][j] = s;
        }
    }
    r
}

/// exp(C) − I for a 4×4 matrix: scaling so that ‖C/2^s‖∞ ≤ 1/2, a 20-term Taylor series of
/// expm1 (truncation below 0.5^21/21! ≈ 1e-26), then s squarings D ← 2D + D².
fn expm1_4(c: &M4) -> M4 {
    let norm = c
        .iter()
        .map(|row| row.iter().map(|x| x.abs()).sum::<f64>())
        .fold(0.0, f64::max);
    let mut s = 0_i32;
    while norm / 2f64.powi(s) > 0.5 {
        s += 1;
    }
    let scale = 2f64.powi(-s);
    let mut x = *c;
    for row in x.iter_mut() {
        for v in row.iter_mut() {
            *v *= scale;
        }
    }
    // Horner form of X (I + X/2 (I + X/3 (... (I + X/20)))): fewer roundings than summing
    // powers, and every term is built from X so D stays relative-accurate near zero.
    let mut acc: M4 = [[0.0; 4]; 4];
    for k in (2..=20).rev() {
        // acc ← I + X·acc / k
        let p = matmul(&x, &acc);
        for i in 0..4 {
            for j in 0..4 {
                acc[i][j] = p[i][j] / k as f64 + if i == j { 1.0 } else { 0.0 };
            }
        }
    }
    let mut d = matmul(&x, &acc);
    for _ in 0..s {
        let d2 = matmul(&d, &d);
        for i in 0..4 {
            for j in 0..4 {
                d[i][j] = 2.0 * d[i][j] + d2[i][j];
            }
        }
    }
    d
}

/// The textbook closed form for 0 ≤ ξ < 1 (Nigam & Jennings 1969, eq. 15; as printed in
/// Chopra, Dynamics of Structures, 5th ed., Table 5.2.1, for u'' + 2ξωu' + ω²u = p/m with
/// p/m = −a_g). Kept as an independent check of [`exact`]; it loses digits for small ω·dt.
pub fn closed_form(osc: Oscillator, dt_s: f64) -> Coefficients {
    let w = omega(osc.period_s);
    let z = osc.damping;
    assert!(
        (0.0..1.0).contains(&z),
        "closed form needs 0 <= damping < 1"
    );
    let h = dt_s;
    let wd = w * (1.0 - z * z).sqrt();
    let e = (-z * w * h).exp();
    let (s, c) = (wd * h).sin_cos();
    let zr = z / (1.0 - z * z).sqrt();
    // Chopra Table 5.2.1 (u_{i+1} = A u_i + B u'_i + C p_i + D p_{i+1}, k = ω², m = 1).
    let a = e * (zr * s + c);
    let b = e * (s / wd);
    let k = w * w;
    let cc = (1.0 / k)
        * (2.0 * z / (w * h)
            + e * (((1.0 - 2.0 * z * z) / (wd * h) - zr) * s - (1.0 + 2.0 * z / (w * h)) * c));
    let dd = (1.0 / k)
        * (1.0 - 2.0 * z / (w * h)
            + e * ((2.0 * z * z - 1.0) / (wd * h) * s + 2.0 * z / (w * h) * c));
    let a2 = -e * (w / (1.0 - z * z).sqrt() * s);
    let b2 = e * (c - zr * s);
    let c2 = (1.0 / k) * (-1.0 / h + e * ((w / (1.0 - z * z).sqrt() + zr / h) * s + c / h));
    let d2 = (1.0 / (k * h)) * (1.0 - e * (zr * s + c));
    // p = −a_g: the load coefficients change sign.
    Coefficients {
        a_minus_i: [[a - 1.0, b], [a2, b2 - 1.0]],
        b0: [-cc, -c2],
        b1: [-dd, -d2],
        omega2: k,
        two_xi_omega: 2.0 * z * w,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn osc(t: f64, z: f64) -> Oscillator {
        Oscillator {
            period_s: t,
            damping: z,
        }
    }

    fn rel(a: f64, b: f64) -> f64 {
        (a - b).abs() / b.abs().max(1e-300)
    }

    /// The matrix exponential and the textbook closed form are independent derivations;
    /// where ω·dt is not small (no cancellation in the closed form) they agree to ~1e-12.
    #[test]
    fn matrix_exponential_matches_closed_form() {
        for &(t, dt) in &[
            (0.05, 0.01),
            (0.5, 0.01),
            (1.0, 0.02),
            (0.2, 0.005),
            (0.02, 0.02),
        ] {
            for &z in &[0.0, 0.02, 0.05, 0.3, 0.9] {
                let a = exact(osc(t, z), dt);
                let b = closed_form(osc(t, z), dt);
                let (aa, ba) = (a.a(), b.a());
                for i in 0..2 {
                    for j in 0..2 {
                        assert!(
                            (aa[i][j] - ba[i][j]).abs() <= 1e-12 * (1.0 + ba[i][j].abs()),
                            "T={t} dt={dt} z={z} A[{i}][{j}] {} vs {}",
                            aa[i][j],
                            ba[i][j]
                        );
                    }
                    // Load terms relative to the component's scale: at ωh = 2π an undamped
                    // B0 velocity term is 0 in exact arithmetic and ~1e-18 in either form.
                    // Natural scales: dt² for the displacement row, dt for the velocity row.
                    let natural = if i == 0 { dt * dt } else { dt };
                    let scale = b.b0[i].abs().max(b.b1[i].abs()).max(natural * 1e-6);
                    assert!(
                        (a.b0[i] - b.b0[i]).abs() < 1e-9 * scale,
                        "T={t} z={z} b0[{i}] {} vs {}",
                        a.b0[i],
                        b.b0[i]
                    );
                    assert!(
                        (a.b1[i] - b.b1[i]).abs() < 1e-9 * scale,
                        "T={t} z={z} b1[{i}] {} vs {}",
                        a.b1[i],
                        b.b1[i]
                    );
                }
            }
        }
    }

    /// Undamped, the exact A is a rotation: A = [[cos ωh, sin ωh/ω], [−ω sin ωh, cos ωh]].
    /// Its A − I must be accurate even when ωh is tiny (T = 20 s, dt = 0.001 s), where
    /// 1 − cos ωh ≈ 5e-8 would lose half its digits if computed by subtraction.
    #[test]
    fn a_minus_identity_is_relatively_accurate_for_long_periods() {
        let (t, dt) = (20.0, 0.001);
        let w = omega(t);
        let c = exact(osc(t, 0.0), dt);
        let half = (w * dt / 2.0).sin();
        let one_minus_cos = 2.0 * half * half; // exact identity, no cancellation
        assert!(
            rel(c.a_minus_i[0][0], -one_minus_cos) < 1e-12,
            "{} vs {}",
            c.a_minus_i[0][0],
            -one_minus_cos
        );
        assert!(rel(c.a_minus_i[1][1], -one_minus_cos) < 1e-12);
        assert!(rel(c.a_minus_i[0][1], (w * dt).sin() / w) < 1e-13);
        assert!(rel(c.a_minus_i[1][0], -w * (w * dt).sin()) < 1e-13);
    }

    /// Overdamped and critically damped oscillators (ξ ≥ 1): at ξ = 1, A has the closed form
    /// e^{−ωh} [[1 + ωh, h], [−ω²h, 1 − ωh]].
    #[test]
    fn critical_damping_closed_form() {
        let (t, dt) = (0.7, 0.01);
        let w = omega(t);
        let c = exact(osc(t, 1.0), dt);
        let e = (-w * dt).exp();
        let a = c.a();
        assert!(rel(a[0][0], e * (1.0 + w * dt)) < 1e-13);
        assert!(rel(a[0][1], e * dt) < 1e-13);
        assert!(rel(a[1][0], -e * w * w * dt) < 1e-13);
        assert!(rel(a[1][1], e * (1.0 - w * dt)) < 1e-13);
    }

    /// A constant acceleration a0 held over a step from rest: u(h) = −a0/ω²·(1 − e^{−ξωh}(cos ω_d h
    /// + ξ/√(1−ξ²) sin ω_d h)), Chopra eq. 4.3.3 with p0/k = −a0/ω². B0 + B1 is that response per unit a0.
    #[test]
    fn step_response_over_one_step() {
        let (t, z, dt): (f64, f64, f64) = (0.4, 0.05, 0.02);
        let w = omega(t);
        let wd = w * (1.0 - z * z).sqrt();
        let c = exact(osc(t, z), dt);
        let u = -(1.0 / (w * w))
            * (1.0
                - (-z * w * dt).exp()
                    * ((wd * dt).cos() + z / (1.0 - z * z).sqrt() * (wd * dt).sin()));
        assert!(
            rel(c.b0[0] + c.b1[0], u) < 1e-12,
            "{} vs {u}",
            c.b0[0] + c.b1[0]
        );
    }
}
