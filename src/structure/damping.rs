//! Modal damping: the damping ratio of each mode, the same for every mode (`--damping ξ`)
//! or Rayleigh's (`--rayleigh ξi:i,ξj:j`), and the classical damping matrix it implies.
//!
//! Rayleigh damping is C = a0 M + a1 K, whose mode n has ξn = a0/(2ωn) + a1 ωn/2 (Chopra,
//! *Dynamics of Structures*, eq. 11.4.8); a0 and a1 are fixed by two modes' ratios
//! (eq. 11.4.9, solved here as the 2×2 system it is, so the two ratios may differ).
//! Either way the damping is classical, Φᵀ C Φ = diag(2 ξn ωn), so the modal equations
//! uncouple (§12.4) — what modal response-history and response-spectrum analysis rely on.

use nalgebra::DMatrix;

use super::{Modes, Structure};

/// How the modes are damped.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum ModalDamping {
    /// Every mode has this damping ratio (a fraction: 0.05 is 5 %).
    Uniform(f64),
    /// Rayleigh damping through two modes: (ξ, mode number counted from 1, longest period
    /// first).
    Rayleigh {
        first: (f64, usize),
        second: (f64, usize),
    },
}

impl Default for ModalDamping {
    fn default() -> Self {
        ModalDamping::Uniform(0.05)
    }
}

/// The damping could not be applied to these modes; the message says what to change.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("{0}")]
pub struct DampingError(pub String);

impl ModalDamping {
    /// Parse `--rayleigh xi_i:mode_i,xi_j:mode_j`, e.g. `0.05:1,0.05:3`.
    pub fn parse_rayleigh(spec: &str) -> Result<ModalDamping, DampingError> {
        let bad = |why: &str| {
            DampingError(format!(
                "--rayleigh {spec}: {why}; write two damping:mode pairs, e.g. 0.05:1,0.05:3"
            ))
        };
        let pairs: Vec<&str> = spec.split(',').map(str::trim).collect();
        if pairs.len() != 2 {
            return Err(bad("not two pairs"));
        }
        let mut out = [(0.0, 0usize); 2];
        for (slot, p) in out.iter_mut().zip(&pairs) {
            let (xi, mode) = p.split_once(':').ok_or_else(|| bad("a pair has no ':'"))?;
            let xi: f64 = xi
                .trim()
                .parse()
                .map_err(|_| bad("a damping ratio is not a number"))?;
            let mode: usize = mode
                .trim()
                .parse()
                .map_err(|_| bad("a mode is not a whole number"))?;
            if !(0.0..1.0).contains(&xi) {
                return Err(bad("a damping ratio is outside [0, 1) (5 % is 0.05)"));
            }
            if mode == 0 {
                return Err(bad("modes are counted from 1"));
            }
            *slot = (xi, mode);
        }
        if out[0].1 == out[1].1 {
            return Err(bad("the two modes must differ"));
        }
        Ok(ModalDamping::Rayleigh {
            first: out[0],
            second: out[1],
        })
    }

    /// Rayleigh's a0 (1/s) and a1 (s) for these modes; `None` for uniform damping.
    pub fn rayleigh_coefficients(&self, modes: &Modes) -> Result<Option<(f64, f64)>, DampingError> {
        let ModalDamping::Rayleigh { first, second } = *self else {
            return Ok(None);
        };
        let omega = |(_, n): (f64, usize)| {
            modes.modes.get(n - 1).map(|m| m.omega_rps).ok_or_else(|| {
                DampingError(format!(
                    "--rayleigh names mode {n}, but the structure has {} modes",
                    modes.modes.len()
                ))
            })
        };
        let (wi, wj) = (omega(first)?, omega(second)?);
        let (xi, xj) = (first.0, second.0);
        // [1/(2ωi) ωi/2; 1/(2ωj) ωj/2] [a0; a1] = [ξi; ξj] (Chopra eq. 11.4.9), by Cramer.
        let det = 0.25 * (wj / wi - wi / wj);
        if det.abs() < 1e-12 * (wj / wi + wi / wj) {
            return Err(DampingError(format!(
                "--rayleigh: modes {} and {} have the same frequency, so they cannot fix two coefficients; name modes of different periods",
                first.1, second.1
            )));
        }
        let a0 = (xi * wj / 2.0 - xj * wi / 2.0) / det;
        let a1 = (xj / (2.0 * wi) - xi / (2.0 * wj)) / det;
        Ok(Some((a0, a1)))
    }

    /// ξn of every mode, in mode order. Rayleigh damping may give a mode a ratio ≥ 1 or
    /// < 0 far from the two anchoring modes: refused, naming the mode.
    pub fn ratios(&self, modes: &Modes) -> Result<Vec<f64>, DampingError> {
        let ratios: Vec<f64> = match self.rayleigh_coefficients(modes)? {
            None => {
                let ModalDamping::Uniform(xi) = *self else {
                    unreachable!("only Rayleigh damping has coefficients")
                };
                if !(0.0..1.0).contains(&xi) {
                    return Err(DampingError(format!(
                        "--damping {xi}: a damping ratio is a fraction in [0, 1) (5 % is 0.05)"
                    )));
                }
                vec![xi; modes.modes.len()]
            }
            Some((a0, a1)) => modes
                .modes
                .iter()
                .map(|m| a0 / (2.0 * m.omega_rps) + a1 * m.omega_rps / 2.0)
                .collect(),
        };
        for (n, xi) in ratios.iter().enumerate() {
            if !(0.0..1.0).contains(xi) {
                return Err(DampingError(format!(
                    "Rayleigh damping gives mode {} (T = {:.4} s) ξ = {xi:.4}, outside [0, 1): anchor it on modes nearer that period",
                    n + 1,
                    modes.modes[n].period_s
                )));
            }
        }
        Ok(ratios)
    }

    /// The classical damping matrix C, N·s/m, with these modal ratios:
    /// C = M Φ diag(2 ξn ωn) Φᵀ M (Chopra eq. 11.5.5 with mass-normalized modes), which is
    /// a0 M + a1 K itself for Rayleigh damping when every mode is kept.
    pub fn matrix(&self, s: &Structure, modes: &Modes) -> Result<DMatrix<f64>, DampingError> {
        let ratios = self.ratios(modes)?;
        let phi = modes.shapes();
        let diag = DMatrix::from_fn(ratios.len(), ratios.len(), |i, j| {
            if i == j {
                2.0 * ratios[i] * modes.modes[i].omega_rps
            } else {
                0.0
            }
        });
        let m_phi = &s.mass_kg * &phi;
        Ok(&m_phi * diag * m_phi.transpose())
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::structure::MassUnit;
    use crate::structure::shear_building::shear_building;

    fn chopra_five() -> (Structure, Modes) {
        let m = 100.0 * crate::units::KIP_N / crate::units::G_MPS2;
        let k = 31.54 * crate::units::KIP_N / 0.0254;
        let s = shear_building(
            "five".into(),
            (1..=5).map(|j| j.to_string()).collect(),
            vec![3.6576; 5],
            &[m; 5],
            &[k; 5],
            MassUnit::KipS2PerIn,
        );
        let modes = Modes::solve(&s).unwrap();
        (s, modes)
    }

    #[test]
    fn rayleigh_reproduces_its_two_anchors_and_the_matrix_is_a0m_plus_a1k() {
        let (s, modes) = chopra_five();
        let d = ModalDamping::parse_rayleigh("0.05:1,0.03:4").unwrap();
        let xi = d.ratios(&modes).unwrap();
        assert!((xi[0] - 0.05).abs() < 1e-14, "mode 1 ξ {} vs 0.05", xi[0]);
        assert!((xi[3] - 0.03).abs() < 1e-14, "mode 4 ξ {} vs 0.03", xi[3]);
        let (a0, a1) = d.rayleigh_coefficients(&modes).unwrap().unwrap();
        let expected = &s.mass_kg * a0 + &s.stiffness_npm * a1;
        let c = d.matrix(&s, &modes).unwrap();
        let rel = (&c - &expected).norm() / expected.norm();
        assert!(rel < 1e-12, "C vs a0 M + a1 K: relative difference {rel:e}");
    }

    #[test]
    fn equal_ratios_match_chopra_closed_form() {
        // Chopra eq. 11.4.10: equal ξ at modes i, j gives a0 = ξ 2ωiωj/(ωi+ωj),
        // a1 = ξ 2/(ωi+ωj).
        let (_, modes) = chopra_five();
        let d = ModalDamping::parse_rayleigh("0.05:1,0.05:2").unwrap();
        let (a0, a1) = d.rayleigh_coefficients(&modes).unwrap().unwrap();
        let (wi, wj) = (modes.modes[0].omega_rps, modes.modes[1].omega_rps);
        let a0_cf = 0.05 * 2.0 * wi * wj / (wi + wj);
        let a1_cf = 0.05 * 2.0 / (wi + wj);
        assert!((a0 / a0_cf - 1.0).abs() < 1e-13, "a0 {a0} vs {a0_cf}");
        assert!((a1 / a1_cf - 1.0).abs() < 1e-13, "a1 {a1} vs {a1_cf}");
    }

    #[test]
    fn uniform_damping_diagonalizes() {
        let (s, modes) = chopra_five();
        let c = ModalDamping::Uniform(0.05).matrix(&s, &modes).unwrap();
        let phi = modes.shapes();
        let modal = phi.transpose() * c * &phi;
        for i in 0..5 {
            for j in 0..5 {
                let want = if i == j {
                    0.1 * modes.modes[i].omega_rps
                } else {
                    0.0
                };
                assert!(
                    (modal[(i, j)] - want).abs() < 1e-10 * modes.modes[4].omega_rps,
                    "ΦᵀCΦ[{i},{j}] {} vs {want}",
                    modal[(i, j)]
                );
            }
        }
    }

    #[test]
    fn bad_specs_say_what_to_write() {
        for spec in [
            "0.05:1",
            "0.05:1,0.05:1",
            "5:1,0.05:2",
            "0.05:0,0.05:2",
            "a:1,b:2",
        ] {
            let e = ModalDamping::parse_rayleigh(spec).unwrap_err();
            assert!(e.0.contains("e.g. 0.05:1,0.05:3"), "{spec}: {}", e.0);
        }
        let (_, modes) = chopra_five();
        let e = ModalDamping::parse_rayleigh("0.05:1,0.05:9")
            .unwrap()
            .ratios(&modes)
            .unwrap_err();
        assert!(e.0.contains("mode 9"), "{}", e.0);
    }
}
