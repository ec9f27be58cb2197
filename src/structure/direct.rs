//! Direct integration of the full MDOF system M ü + C u̇ + K u = −M r üg(t), without modes:
//! the independent path that modal response-history analysis is checked against
//! ([`super::rha`]; with every mode kept the two must agree to rounding).
//!
//! Method: the exact discrete-time solution for input that is linear between samples (the
//! "triangle hold" or first-order-hold equivalent; Franklin, Powell & Workman, *Digital
//! Control of Dynamic Systems*, 3rd ed., §6.3.2). With the state x = [u; u̇],
//! ẋ = A x + b üg, A = [[0, I], [−M⁻¹K, −M⁻¹C]], b = [0; −r], and the input
//! üg(tk + s·dt) = ak + s (ak+1 − ak) for 0 ≤ s ≤ 1, the augmented generator
//!
//! G = [[A dt, b dt, 0], [0, 0, 1], [0, 0, 0]]   (state [x; a; Δa], Δa = ak+1 − ak)
//!
//! has exp(G) = [[Φ, Γ0, Γ1], [0, 1, 1], [0, 0, 1]] (Van Loan 1978, IEEE TAC 23(3),
//! "Computing integrals involving the matrix exponential", thm. 1), and
//! xk+1 = Φ xk + Γ0 ak + Γ1 (ak+1 − ak) exactly. The same construction, 2×2, gives the
//! SDOF coefficients of [`crate::response::coefficients`]; here it is nalgebra's
//! `DMatrix::exp` (Padé with scaling and squaring, Higham 2005) on the whole 2N + 2 system,
//! so nothing of the modal decomposition is used but C itself.

use nalgebra::{DMatrix, DVector};

use super::Structure;

/// The floor displacements (N × samples, column k at sample k, from rest) of `s` with
/// damping matrix `c_nspm` (N·s/m) under `accel_mps2` sampled at `dt_s`.
pub fn displacement_history(
    s: &Structure,
    c_nspm: &DMatrix<f64>,
    accel_mps2: &[f64],
    dt_s: f64,
) -> DMatrix<f64> {
    let n = s.n_dof();
    let chol = s
        .mass_kg
        .clone()
        .cholesky()
        .expect("the structure's mass matrix is positive definite (Modes::solve checks it)");
    let minv_k = chol.solve(&s.stiffness_npm);
    let minv_c = chol.solve(c_nspm);
    let size = 2 * n + 2;
    let mut g = DMatrix::<f64>::zeros(size, size);
    for i in 0..n {
        g[(i, n + i)] = dt_s;
        g[(n + i, 2 * n)] = -s.influence[i] * dt_s;
        for j in 0..n {
            g[(n + i, j)] = -minv_k[(i, j)] * dt_s;
            g[(n + i, n + j)] = -minv_c[(i, j)] * dt_s;
        }
    }
    g[(2 * n, 2 * n + 1)] = 1.0;
    let e = g.exp();
    let phi = e.view((0, 0), (2 * n, 2 * n)).into_owned();
    let gamma0 = e.view((0, 2 * n), (2 * n, 1)).column(0).into_owned();
    let gamma1 = e.view((0, 2 * n + 1), (2 * n, 1)).column(0).into_owned();
    let samples = accel_mps2.len();
    let mut u = DMatrix::<f64>::zeros(n, samples);
    let mut x = DVector::<f64>::zeros(2 * n);
    for k in 0..samples.saturating_sub(1) {
        let (ak, ak1) = (accel_mps2[k], accel_mps2[k + 1]);
        x = &phi * &x + &gamma0 * ak + &gamma1 * (ak1 - ak);
        u.column_mut(k + 1).copy_from(&x.rows(0, n));
    }
    u
}
