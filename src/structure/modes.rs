//! Natural modes: the generalized symmetric eigenproblem K φ = ω² M φ (Chopra, *Dynamics
//! of Structures*, §10.2), and per mode the quantities of an earthquake analysis (§13.2).
//!
//! Method: M is factored by Cholesky, M = L Lᵀ; with ψ = Lᵀ φ the problem becomes the
//! standard symmetric one A ψ = ω² ψ, A = L⁻¹ K L⁻ᵀ, solved by nalgebra's `SymmetricEigen`
//! (orthonormal ψ). Then φ = L⁻ᵀ ψ is mass-normalized, φᵀ M φ = ψᵀ ψ = I (§10.6), and
//! φᵀ K φ = Ω², the diagonal of ω² (§10.4). Both are exact identities, so what the tests
//! measure of them is rounding only.
//!
//! Modes are sorted by period, longest first, and each sign is fixed so the roof (the last
//! degree of freedom) moves positively, or, where the roof does not move in that mode, the
//! first largest component is positive: outputs are the same from run to run and machine
//! to machine.
//!
//! Participation (§13.2, with the mass-normalized φn, so Mn = φnᵀ M φn = 1):
//! Lnʰ = φnᵀ M r and Γn = Lnʰ / Mn = φnᵀ M r; the effective modal mass Mn* = Γn Lnʰ = Γn²,
//! and Σn Mn* = rᵀ M r, the total mass (because Φ Φᵀ = M⁻¹).

use nalgebra::{DMatrix, DVector, SymmetricEigen};

use super::{Structure, StructureError};

/// One natural mode of a [`Structure`], SI.
#[derive(Debug, Clone, PartialEq)]
pub struct Mode {
    /// Natural circular frequency ωn, rad/s.
    pub omega_rps: f64,
    /// Tn = 2π/ωn, s.
    pub period_s: f64,
    /// fn = ωn/2π, Hz.
    pub frequency_hz: f64,
    /// φn, mass-normalized (φnᵀ M φn = 1), 1/√kg, one entry per degree of freedom.
    pub phi: DVector<f64>,
    /// Γn = φnᵀ M r, √kg (the mass-normalized φn makes Mn = 1).
    pub participation_factor: f64,
    /// Mn* = Γn², kg.
    pub effective_mass_kg: f64,
    /// Mn* / rᵀ M r, a fraction (0–1).
    pub effective_mass_ratio: f64,
    /// Σ of the ratios of this mode and the longer-period ones.
    pub cumulative_mass_ratio: f64,
}

impl Mode {
    /// φn scaled to 1 at the roof (the last degree of freedom): the shape as textbooks
    /// tabulate it. Infinite or NaN where the roof does not move in this mode.
    pub fn phi_roof(&self) -> DVector<f64> {
        let roof = self.phi[self.phi.len() - 1];
        &self.phi / roof
    }
}

/// All the modes of a structure, longest period first.
#[derive(Debug, Clone, PartialEq)]
pub struct Modes {
    pub modes: Vec<Mode>,
    /// rᵀ M r, kg.
    pub total_mass_kg: f64,
}

impl Modes {
    /// Solve K φ = ω² M φ for every mode of `s`. M must be positive definite and K positive
    /// definite (a structure restrained against rigid-body motion).
    pub fn solve(s: &Structure) -> Result<Modes, StructureError> {
        let n = s.n_dof();
        let err = |message: String| StructureError::Eigen {
            name: s.name.clone(),
            message,
        };
        let chol = s.mass_kg.clone().cholesky().ok_or_else(|| {
            err("the mass matrix is not positive definite: every degree of freedom needs a mass > 0".into())
        })?;
        let l = chol.l();
        // A = L⁻¹ K L⁻ᵀ = L⁻¹ (L⁻¹ K)ᵀ, K being symmetric.
        let linv_k = l
            .solve_lower_triangular(&s.stiffness_npm)
            .expect("a Cholesky factor has a nonzero diagonal");
        let a = l
            .solve_lower_triangular(&linv_k.transpose())
            .expect("a Cholesky factor has a nonzero diagonal");
        // Symmetric to the last bit, as SymmetricEigen reads only one triangle.
        let a = (&a + a.transpose()) * 0.5;
        let eig = SymmetricEigen::new(a);
        let mut order: Vec<usize> = (0..n).collect();
        order.sort_by(|&i, &j| eig.eigenvalues[i].total_cmp(&eig.eigenvalues[j]));
        let total_mass_kg = s.total_mass_kg();
        let m_r = &s.mass_kg * &s.influence;
        let mut modes = Vec::with_capacity(n);
        let mut cumulative = 0.0;
        // A rigid-body mode's ω² = 0 comes out as rounding, ~1e-16 of the largest, either
        // sign: below 1e-12 of the largest (a period 10⁶ times the shortest) is taken as 0.
        let largest = eig.eigenvalues.max();
        for (k, &i) in order.iter().enumerate() {
            let omega2 = eig.eigenvalues[i];
            if omega2.is_nan() || omega2 <= 1e-12 * largest {
                return Err(err(format!(
                    "mode {} has ω² = {omega2} rad²/s², not > 0: the stiffness matrix is singular or not positive definite (is the structure restrained against rigid-body motion?)",
                    k + 1
                )));
            }
            let psi = eig.eigenvectors.column(i).into_owned();
            let mut phi = l
                .tr_solve_lower_triangular(&psi)
                .expect("a Cholesky factor has a nonzero diagonal");
            if sign_of(&phi) < 0.0 {
                phi.neg_mut();
            }
            let omega_rps = omega2.sqrt();
            let participation_factor = phi.dot(&m_r);
            let effective_mass_kg = participation_factor * participation_factor;
            let effective_mass_ratio = effective_mass_kg / total_mass_kg;
            cumulative += effective_mass_ratio;
            modes.push(Mode {
                omega_rps,
                period_s: std::f64::consts::TAU / omega_rps,
                frequency_hz: omega_rps / std::f64::consts::TAU,
                phi,
                participation_factor,
                effective_mass_kg,
                effective_mass_ratio,
                cumulative_mass_ratio: cumulative,
            });
        }
        Ok(Modes {
            modes,
            total_mass_kg,
        })
    }

    /// Φ, one mass-normalized mode per column, longest period first.
    pub fn shapes(&self) -> DMatrix<f64> {
        let cols: Vec<DVector<f64>> = self.modes.iter().map(|m| m.phi.clone()).collect();
        DMatrix::from_columns(&cols)
    }

    /// ω², rad²/s², in mode order.
    pub fn omega2(&self) -> DVector<f64> {
        DVector::from_iterator(
            self.modes.len(),
            self.modes.iter().map(|m| m.omega_rps.powi(2)),
        )
    }
}

/// The sign that makes the roof component positive, or, where the roof's is negligible
/// (a node of the mode), the first largest component.
fn sign_of(phi: &DVector<f64>) -> f64 {
    let largest = phi.amax();
    let roof = phi[phi.len() - 1];
    if roof.abs() > 1e-9 * largest {
        return roof.signum();
    }
    let first = phi
        .iter()
        .find(|v| v.abs() >= largest * (1.0 - 1e-12))
        .copied()
        .unwrap_or(1.0);
    first.signum()
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::structure::MassUnit;
    use crate::structure::shear_building::shear_building;
    use crate::units::{KIP_N, LB_KG};

    fn building(masses_kg: &[f64], stiffnesses_npm: &[f64]) -> Structure {
        let n = masses_kg.len();
        shear_building(
            "test".into(),
            (1..=n).map(|j| j.to_string()).collect(),
            vec![3.0; n],
            masses_kg,
            stiffnesses_npm,
            MassUnit::Kg,
        )
    }

    /// Largest |a_ij - b_ij| over the largest |b_ij|.
    fn relative_difference(a: &DMatrix<f64>, b: &DMatrix<f64>) -> f64 {
        (a - b).amax() / b.amax()
    }

    /// φᵀMφ = I and φᵀKφ = Ω² to 1e-10 (they are identities of the method: what is left is
    /// rounding, ~1e-15 times the condition of M), and the effective masses sum to the
    /// total mass to 1e-12 (ΦΦᵀ = M⁻¹).
    fn check_orthogonality(s: &Structure, modes: &Modes) {
        let phi = modes.shapes();
        let n = s.n_dof();
        let mass = phi.transpose() * &s.mass_kg * &phi;
        let stiffness = phi.transpose() * &s.stiffness_npm * &phi;
        let e_m = relative_difference(&mass, &DMatrix::identity(n, n));
        let e_k = relative_difference(&stiffness, &DMatrix::from_diagonal(&modes.omega2()));
        assert!(e_m < 1e-10, "{}: φᵀMφ - I = {e_m:e}", s.name);
        assert!(e_k < 1e-10, "{}: φᵀKφ - Ω² = {e_k:e}", s.name);
        let sum: f64 = modes.modes.iter().map(|m| m.effective_mass_ratio).sum();
        assert!((sum - 1.0).abs() < 1e-12, "{}: Σ ratios = {sum}", s.name);
        let last = modes.modes.last().unwrap().cumulative_mass_ratio;
        assert!(
            (last - 1.0).abs() < 1e-12,
            "{}: cumulative = {last}",
            s.name
        );
        for w in modes.modes.windows(2) {
            assert!(
                w[0].period_s > w[1].period_s,
                "periods sorted, longest first"
            );
        }
        for m in &modes.modes {
            assert!(m.phi[n - 1] > 0.0, "roof component positive");
        }
    }

    #[test]
    fn one_storey_is_an_sdof_oscillator() {
        let (m, k) = (2.5e5, 4.0e7);
        let s = building(&[m], &[k]);
        let modes = Modes::solve(&s).unwrap();
        let t = std::f64::consts::TAU * (m / k).sqrt();
        let got = modes.modes[0].period_s;
        assert!((got - t).abs() < 1e-14 * t, "T = {got} s, 2π√(m/k) = {t} s");
        assert!((modes.modes[0].effective_mass_kg - m).abs() < 1e-9 * m);
        assert!((modes.modes[0].participation_factor - m.sqrt()).abs() < 1e-12 * m.sqrt());
        assert_eq!(modes.modes[0].phi_roof()[0], 1.0);
        check_orthogonality(&s, &modes);
    }

    /// Two storeys, unequal: det(K - λM) = 0 is
    /// m1 m2 λ² - (m1 k2 + m2 (k1 + k2)) λ + k1 k2 = 0, and the second row of
    /// (K - λM) φ = 0 gives φ1/φ2 = (k2 - λ m2)/k2.
    #[test]
    fn two_storeys_match_the_characteristic_equation() {
        let (m1, m2, k1, k2) = (2.0e5, 1.5e5, 3.0e8, 2.0e8);
        let s = building(&[m1, m2], &[k1, k2]);
        let modes = Modes::solve(&s).unwrap();
        let (a, b, c) = (m1 * m2, -(m1 * k2 + m2 * (k1 + k2)), k1 * k2);
        let root = (b * b - 4.0 * a * c).sqrt();
        let lambdas = [(-b - root) / (2.0 * a), (-b + root) / (2.0 * a)];
        for (mode, lambda) in modes.modes.iter().zip(lambdas) {
            let t = std::f64::consts::TAU / lambda.sqrt();
            assert!(
                (mode.period_s - t).abs() < 1e-12 * t,
                "T = {} s, closed form {t} s",
                mode.period_s
            );
            let ratio = (k2 - lambda * m2) / k2;
            let got = mode.phi_roof()[0];
            assert!(
                (got - ratio).abs() < 1e-10,
                "φ1/φ2 = {got}, closed form {ratio}"
            );
            // Γ = φᵀ M r with φ mass-normalized: by hand from the roof-normalized shape.
            let (p1, p2) = (ratio, 1.0);
            let gamma_roof = (m1 * p1 + m2 * p2) / (m1 * p1 * p1 + m2 * p2 * p2);
            let eff = gamma_roof * (m1 * p1 + m2 * p2);
            assert!(
                (mode.effective_mass_kg - eff).abs() < 1e-10 * (m1 + m2),
                "Mn* = {} kg, by hand {eff} kg",
                mode.effective_mass_kg
            );
        }
        check_orthogonality(&s, &modes);
    }

    /// Chopra's five-storey frame built in code (the CLI test reads the bundled CSV):
    /// m = 100 kip/g, k = 31.54 kip/in.
    #[test]
    fn chopra_five_storey_frame() {
        let m = 100.0 * 1000.0 * LB_KG;
        let k = 31.54 * KIP_N / 0.0254;
        let s = building(&[m; 5], &[k; 5]);
        let modes = Modes::solve(&s).unwrap();
        let t1 = modes.modes[0].period_s;
        assert!((t1 / 2.0004 - 1.0).abs() < 5e-4 / 2.0, "T1 = {t1} s");
        check_orthogonality(&s, &modes);
    }

    /// A taller irregular building, for rounding in the orthogonality checks.
    #[test]
    fn irregular_twelve_storeys_are_orthogonal() {
        let masses: Vec<f64> = (0..12)
            .map(|j| 1.0e5 * (1.0 + 0.37 * ((j * 7) % 5) as f64))
            .collect();
        let stiff: Vec<f64> = (0..12).map(|j| 2.0e8 * (3.0 - 0.2 * j as f64)).collect();
        let s = building(&masses, &stiff);
        check_orthogonality(&s, &Modes::solve(&s).unwrap());
    }

    #[test]
    fn a_singular_stiffness_is_refused() {
        let mut s = building(&[1.0e5, 1.0e5], &[1.0e8, 1.0e8]);
        s.stiffness_npm = DMatrix::from_row_slice(2, 2, &[1.0e8, -1.0e8, -1.0e8, 1.0e8]);
        let e = Modes::solve(&s).unwrap_err().to_string();
        assert!(e.contains("test: mode 1") && e.contains("singular"), "{e}");
        s.mass_kg[(0, 0)] = 0.0;
        let e = Modes::solve(&s).unwrap_err().to_string();
        assert!(e.contains("mass matrix is not positive definite"), "{e}");
    }
}
