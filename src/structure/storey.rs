//! The static quantities a displacement vector implies: what response-spectrum analysis
//! (per mode, then combined), response-history analysis (at every instant) and the
//! equivalent lateral force procedure report.
//!
//! For displacements u of every degree of freedom the equivalent static forces are
//! f = K u (Chopra, *Dynamics of Structures*, §13.1.3: for mode n, fn(t) = K φn Γn Dn(t)
//! = sn An(t), sn = Γn M φn, since K φn = ωn² M φn). For a shear building, floors base to
//! roof, the storey quantities follow by statics (Chopra §13.2.4):
//! - storey drift Δj = uj − uj−1 (u0 = 0, the ground), drift ratio Δj / hj;
//! - storey shear Vj = Σ_{i ≥ j} fi, the base shear Vb = V1;
//! - overturning moment at the base of storey j, Mj = Σ_{i ≥ j} fi (zi − zj−1), z the
//!   floor elevations (z0 = 0), the base overturning moment Mb = M1.
//!
//! General matrices need not be floors: they get displacements, forces and the base shear
//! rᵀ f (the force the structure puts on its base along the ground motion) only.

use nalgebra::DVector;

use super::{MassUnit, Structure};

/// The static response to one displacement vector, SI.
#[derive(Debug, Clone, PartialEq)]
pub struct StaticResponse {
    /// u, m, one per degree of freedom.
    pub displacement_m: Vec<f64>,
    /// f = K u, N, one per degree of freedom.
    pub force_n: Vec<f64>,
    /// rᵀ f, N.
    pub base_shear_n: f64,
    /// The storey quantities, for a shear building.
    pub storeys: Option<StoreyResponse>,
}

/// A shear building's storey quantities, SI, one entry per storey from the base up.
#[derive(Debug, Clone, PartialEq)]
pub struct StoreyResponse {
    pub drift_m: Vec<f64>,
    /// Δj / hj, dimensionless.
    pub drift_ratio: Vec<f64>,
    pub shear_n: Vec<f64>,
    /// At the base of each storey, N·m.
    pub overturning_moment_nm: Vec<f64>,
}

impl StaticResponse {
    /// The response of `s` displaced by `u_m`.
    pub fn of_displacements(s: &Structure, u_m: &DVector<f64>) -> StaticResponse {
        let f = &s.stiffness_npm * u_m;
        StaticResponse::new(s, u_m.as_slice().to_vec(), f.as_slice().to_vec())
    }

    /// The response of `s` to the floor forces `f_n` in static equilibrium with `u_m`
    /// (the caller's, e.g. the ELF forces and K⁻¹ f).
    pub fn new(s: &Structure, displacement_m: Vec<f64>, force_n: Vec<f64>) -> StaticResponse {
        let base_shear_n = s.influence.iter().zip(&force_n).map(|(r, f)| r * f).sum();
        let storeys = s.storey_heights_m.as_ref().map(|heights| {
            let z = s.elevations_m().expect("a shear building has heights");
            let n = heights.len();
            let mut drift_m = Vec::with_capacity(n);
            let mut drift_ratio = Vec::with_capacity(n);
            let mut shear_n = vec![0.0; n];
            let mut overturning_moment_nm = vec![0.0; n];
            for j in 0..n {
                let below = if j == 0 { 0.0 } else { displacement_m[j - 1] };
                drift_m.push(displacement_m[j] - below);
                drift_ratio.push(drift_m[j] / heights[j]);
                let z_base = if j == 0 { 0.0 } else { z[j - 1] };
                for i in j..n {
                    shear_n[j] += force_n[i];
                    overturning_moment_nm[j] += force_n[i] * (z[i] - z_base);
                }
            }
            StoreyResponse {
                drift_m,
                drift_ratio,
                shear_n,
                overturning_moment_nm,
            }
        });
        StaticResponse {
            displacement_m,
            force_n,
            base_shear_n,
            storeys,
        }
    }
}

/// The units results are reported in, following the input: SI (m, N, N·m) for SI masses,
/// kip-inch-second (in, kip, kip·in) for US ones. Column names end in [`Self::length`],
/// [`Self::force`], [`Self::moment`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ReportUnits {
    pub length: &'static str,
    /// Metres in one length unit.
    pub length_m: f64,
    pub force: &'static str,
    /// Newtons in one force unit.
    pub force_n: f64,
    pub moment: &'static str,
}

impl ReportUnits {
    pub fn of(unit: MassUnit) -> ReportUnits {
        match unit {
            MassUnit::Kg => ReportUnits {
                length: "m",
                length_m: 1.0,
                force: "N",
                force_n: 1.0,
                moment: "N_m",
            },
            MassUnit::KipS2PerIn => ReportUnits {
                length: "in",
                length_m: 0.0254,
                force: "kip",
                force_n: crate::units::KIP_N,
                moment: "kip_in",
            },
        }
    }

    /// A moment in N·m in this system's unit.
    pub fn moment_from_nm(&self, nm: f64) -> f64 {
        nm / (self.force_n * self.length_m)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::structure::shear_building::shear_building;

    /// Three storeys, heights 3, 4, 5 m, stiffness 1e6, 2e6, 3e6 N/m (bottom up).
    fn three() -> Structure {
        shear_building(
            "three".into(),
            vec!["1".into(), "2".into(), "3".into()],
            vec![3.0, 4.0, 5.0],
            &[1.0, 1.0, 1.0],
            &[1e6, 2e6, 3e6],
            MassUnit::Kg,
        )
    }

    #[test]
    fn statics_by_hand() {
        // Floors displaced 0.01, 0.03, 0.04 m: drifts 0.01, 0.02, 0.01; storey shears are
        // k·drift = 1e4, 4e4, 3e4 N, so floor forces f3 = 3e4, f2 = 1e4, f1 = -3e4 N.
        let s = three();
        let r = StaticResponse::of_displacements(&s, &DVector::from_vec(vec![0.01, 0.03, 0.04]));
        let st = r.storeys.as_ref().unwrap();
        let close = |a: f64, b: f64, what: &str| {
            assert!(
                (a - b).abs() <= 1e-9 * b.abs().max(1.0),
                "{what}: {a} vs {b}"
            );
        };
        for (j, want) in [1e4, 4e4, 3e4].iter().enumerate() {
            close(st.shear_n[j], *want, &format!("shear {j}"));
        }
        for (j, want) in [-3e4, 1e4, 3e4].iter().enumerate() {
            close(r.force_n[j], *want, &format!("force {j}"));
        }
        for (j, want) in [0.01 / 3.0, 0.02 / 4.0, 0.01 / 5.0].iter().enumerate() {
            close(st.drift_ratio[j], *want, &format!("drift ratio {j}"));
        }
        close(r.base_shear_n, 1e4, "base shear");
        // Elevations 3, 7, 12 m. M at the base of storey 3 (z = 7): 3e4·5; of storey 2
        // (z = 3): 1e4·4 + 3e4·9; at the base: −3e4·3 + 1e4·7 + 3e4·12.
        close(st.overturning_moment_nm[2], 1.5e5, "moment 3");
        close(st.overturning_moment_nm[1], 3.1e5, "moment 2");
        close(st.overturning_moment_nm[0], 3.4e5, "moment 1");
    }
}
