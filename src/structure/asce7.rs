//! ASCE/SEI 7-16 for a shear building: the equivalent lateral force (ELF) procedure of
//! §12.8 and the scaling rules §12.9.1.2 and §12.9.1.4 of the modal response spectrum
//! procedure. The design spectrum of §11.4.6 is [`crate::design::asce7::Asce7`]
//! ([`Asce7Params::spectrum`]); this module never builds a second one.
//!
//! ELF, in the order of the clauses (docs/STRUCTURES.md works them through):
//! - approximate period Ta = Ct hn^x (Eq. 12.8-7), hn the structural height in FEET and Ct,
//!   x from Table 12.8-2 ([`StructureType`]);
//! - the period used T = min(T_computed, Cu Ta) (§12.8.2), Cu from Table 12.8-1 by SD1,
//!   linear between its rows; where the computed period is shorter than Ta it is used
//!   as it is (T = T1: §12.8.2 caps the computed period, it does not raise it), or Ta
//!   itself where no period is computed ([`PeriodSource::Approximate`], which §12.8.2
//!   permits directly);
//! - Cs = SDS/(R/Ie) (Eq. 12.8-2), at most SD1/(T R/Ie) for T ≤ TL (12.8-3) or
//!   SD1 TL/(T² R/Ie) for T > TL (12.8-4), at least max(0.044 SDS Ie, 0.01) (12.8-5), and
//!   where S1 ≥ 0.6 g at least 0.5 S1/(R/Ie) (12.8-6);
//! - V = Cs W (Eq. 12.8-1), W the seismic weight, the total mass times g (§12.7.2);
//! - Fx = Cvx V, Cvx = wx hx^k / Σ wi hi^k (Eqs. 12.8-11, 12.8-12), k = 1 for T ≤ 0.5 s,
//!   2 for T ≥ 2.5 s, linear between (§12.8.3); storey shears Vx = Σ_{i ≥ x} Fi (12.8-13)
//!   and overturning moments by statics (§12.8.5);
//! - elastic displacements δxe = K⁻¹ F, the design displacements δx = Cd δxe / Ie
//!   (Eq. 12.8-15), the storey drifts Δ = δx − δx−1 and drift ratios Δ/hsx (§12.8.6).
//!
//! Not applied: the SDS cap of §12.8.1.3 for regular short buildings, and §12.8.6.2's
//! leave to compute drifts at the uncapped period; both are options a user asks for.
//!
//! The modal procedure (§12.9.1) takes the combined modal quantities of an elastic
//! response-spectrum analysis (the §11.4.6 spectrum, or the user's, unreduced) and gives
//! the design values: forces divided by R/Ie and displacements and drifts multiplied by
//! Cd/Ie (§12.9.1.2: the modal forces and drifts are computed on the spectrum divided by
//! R/Ie, then displacements and drifts are multiplied by Cd/Ie, so an elastic displacement
//! becomes elastic·Cd/R); forces then multiplied by V/Vt where Vt < V (§12.9.1.4.1, 100 %
//! in ASCE 7-16); drifts multiplied by Cs W/Vt where Vt < Cs W and Cs was set by Eq. 12.8-6
//! (§12.9.1.4.2). See [`scale_modal`].

use std::fmt;
use std::str::FromStr;

use nalgebra::DVector;

use super::{StaticResponse, Structure};
use crate::design::DesignError;
use crate::design::asce7::Asce7;
use crate::units::G_MPS2;

/// Feet in metres (exact by the 1959 agreement): Table 12.8-2's Ct is for hn in feet.
const FT_M: f64 = 0.3048;

/// A parameter that ASCE 7 cannot use, or a structure the ELF procedure cannot take.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum Asce7Error {
    #[error("{0}")]
    Parameter(String),
    #[error(
        "{name}: the ASCE 7 equivalent lateral force procedure needs floors with heights (a shear-building CSV, `storey,height_<L>,mass_<M>,stiffness_<F>/<L>`), not general matrices"
    )]
    NotShearBuilding { name: String },
    #[error(
        "{name}: {what} has {got} entries, the structure {want} storeys: give one per storey, base first"
    )]
    Length {
        name: String,
        what: &'static str,
        got: usize,
        want: usize,
    },
}

/// The structure types of ASCE 7-16 Table 12.8-2, with their Ct (for hn in ft) and x.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum StructureType {
    /// Steel moment-resisting frames: Ct = 0.028, x = 0.8.
    SteelMrf,
    /// Concrete moment-resisting frames: Ct = 0.016, x = 0.9.
    ConcreteMrf,
    /// Steel eccentrically braced frames (and buckling-restrained braced frames):
    /// Ct = 0.03, x = 0.75.
    EccentricBraced,
    /// All other structural systems: Ct = 0.02, x = 0.75.
    Other,
}

impl StructureType {
    pub const ALL: [StructureType; 4] = [
        StructureType::SteelMrf,
        StructureType::ConcreteMrf,
        StructureType::EccentricBraced,
        StructureType::Other,
    ];

    /// (Ct, x) of Table 12.8-2, Ct for hn in feet.
    pub fn ct_x(self) -> (f64, f64) {
        match self {
            StructureType::SteelMrf => (0.028, 0.8),
            StructureType::ConcreteMrf => (0.016, 0.9),
            StructureType::EccentricBraced => (0.03, 0.75),
            StructureType::Other => (0.02, 0.75),
        }
    }

    pub fn name(self) -> &'static str {
        match self {
            StructureType::SteelMrf => "steel-mrf",
            StructureType::ConcreteMrf => "concrete-mrf",
            StructureType::EccentricBraced => "eccentric-braced",
            StructureType::Other => "other",
        }
    }
}

impl fmt::Display for StructureType {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name())
    }
}

impl FromStr for StructureType {
    type Err = String;
    fn from_str(s: &str) -> Result<Self, Self::Err> {
        let t = s.trim().to_ascii_lowercase();
        StructureType::ALL
            .into_iter()
            .find(|k| k.name() == t)
            .ok_or_else(|| {
                format!(
                    "unknown structure type '{s}': use one of steel-mrf (Ct 0.028, x 0.8), concrete-mrf (0.016, 0.9), eccentric-braced (0.03, 0.75), other (0.02, 0.75) — ASCE 7-16 Table 12.8-2 — or give --ct and --x"
                )
            })
    }
}

/// The ASCE 7-16 parameters of the ELF and modal procedures. Accelerations in g.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Asce7Params {
    /// SDS, the design short-period spectral acceleration (§11.4.5), g.
    pub sds_g: f64,
    /// SD1, the design 1-s spectral acceleration (§11.4.5), g.
    pub sd1_g: f64,
    /// S1, the mapped MCER 1-s spectral acceleration (§11.4.2), g: Eq. 12.8-6 applies
    /// where S1 ≥ 0.6 g.
    pub s1_g: f64,
    /// TL, the long-period transition period (chapter 22), s.
    pub tl_s: f64,
    /// R, the response modification coefficient (Table 12.2-1).
    pub r: f64,
    /// Cd, the deflection amplification factor (Table 12.2-1).
    pub cd: f64,
    /// Ie, the seismic importance factor (Table 1.5-2).
    pub ie: f64,
    /// Ct of Table 12.8-2, for hn in feet.
    pub ct: f64,
    /// x of Table 12.8-2.
    pub x: f64,
}

impl Asce7Params {
    /// Check every parameter; the message names it and says what to give instead.
    pub fn validate(&self) -> Result<(), Asce7Error> {
        let checks: [(&str, f64, &str); 8] = [
            (
                "SDS",
                self.sds_g,
                "the design short-period spectral acceleration in g (ASCE 7-16 §11.4.5), e.g. 1.0",
            ),
            (
                "SD1",
                self.sd1_g,
                "the design 1-s spectral acceleration in g (§11.4.5), e.g. 0.6",
            ),
            (
                "TL",
                self.tl_s,
                "the long-period transition period in s (chapter 22 maps), e.g. 8",
            ),
            (
                "R",
                self.r,
                "the response modification coefficient of Table 12.2-1, e.g. 8 for a special steel moment frame",
            ),
            (
                "Cd",
                self.cd,
                "the deflection amplification factor of Table 12.2-1, e.g. 5.5 for a special steel moment frame",
            ),
            (
                "Ie",
                self.ie,
                "the seismic importance factor of Table 1.5-2: 1.0, 1.25 or 1.5",
            ),
            (
                "Ct",
                self.ct,
                "Table 12.8-2's coefficient for hn in feet, e.g. 0.028 for a steel moment frame",
            ),
            (
                "x",
                self.x,
                "Table 12.8-2's exponent, e.g. 0.8 for a steel moment frame",
            ),
        ];
        for (name, value, hint) in checks {
            if !(value.is_finite() && value > 0.0) {
                return Err(Asce7Error::Parameter(format!(
                    "{name} = {value} is not allowed: it must be a positive number ({hint})"
                )));
            }
        }
        if !(self.s1_g.is_finite() && self.s1_g >= 0.0) {
            return Err(Asce7Error::Parameter(format!(
                "S1 = {} is not allowed: it must be a number ≥ 0 (the mapped MCER 1-s spectral acceleration in g, ASCE 7-16 §11.4.2, e.g. 0.6)",
                self.s1_g
            )));
        }
        if self.x > 1.0 {
            return Err(Asce7Error::Parameter(format!(
                "x = {} is not allowed: Table 12.8-2's exponents lie between 0.75 and 0.9, and Ta = Ct hn^x needs x ≤ 1 (e.g. 0.8 for a steel moment frame)",
                self.x
            )));
        }
        Ok(())
    }

    /// The §11.4.6 design spectrum of SDS, SD1 and TL, for the modal procedure when no
    /// spectrum is given.
    pub fn spectrum(&self) -> Result<Asce7, DesignError> {
        Asce7::new(self.sds_g, self.sd1_g, self.tl_s)
    }

    /// R/Ie, the divisor of the elastic spectrum's forces (Eqs. 12.8-2 to -6, §12.9.1.2).
    pub fn r_over_ie(&self) -> f64 {
        self.r / self.ie
    }

    /// Cd/Ie, the factor from displacements under reduced forces to design ones
    /// (Eq. 12.8-15, §12.9.1.2).
    pub fn cd_over_ie(&self) -> f64 {
        self.cd / self.ie
    }
}

/// The rows of ASCE 7-16 Table 12.8-1: (SD1 in g, Cu), SD1 descending.
pub const CU_TABLE: [(f64, f64); 5] = [(0.4, 1.4), (0.3, 1.4), (0.2, 1.5), (0.15, 1.6), (0.1, 1.7)];

/// Cu of Table 12.8-1 for `sd1_g`: 1.4 at SD1 ≥ 0.4 g, 1.7 at SD1 ≤ 0.1 g, linear between
/// the table's rows.
pub fn cu(sd1_g: f64) -> f64 {
    let (first, last) = (CU_TABLE[0], CU_TABLE[CU_TABLE.len() - 1]);
    if sd1_g >= first.0 {
        return first.1;
    }
    if sd1_g <= last.0 {
        return last.1;
    }
    for w in CU_TABLE.windows(2) {
        let ((s_hi, c_hi), (s_lo, c_lo)) = (w[0], w[1]);
        if sd1_g >= s_lo {
            return c_lo + (c_hi - c_lo) * (sd1_g - s_lo) / (s_hi - s_lo);
        }
    }
    unreachable!("SD1 = {sd1_g} lies between the table's first and last rows")
}

/// Ta = Ct hn^x, s (Eq. 12.8-7), hn in metres converted to feet for Table 12.8-2's Ct.
pub fn approximate_period_s(ct: f64, x: f64, hn_m: f64) -> f64 {
    ct * (hn_m / FT_M).powf(x)
}

/// The exponent k of Eq. 12.8-12 (§12.8.3): 1 for T ≤ 0.5 s, 2 for T ≥ 2.5 s, linear
/// between.
pub fn k_exponent(period_s: f64) -> f64 {
    (1.0 + (period_s - 0.5) / 2.0).clamp(1.0, 2.0)
}

/// The equation that set Cs.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum CsClause {
    /// SDS/(R/Ie).
    Eq12_8_2,
    /// The upper limit SD1/(T R/Ie), T ≤ TL.
    Eq12_8_3,
    /// The upper limit SD1 TL/(T² R/Ie), T > TL.
    Eq12_8_4,
    /// The lower limit max(0.044 SDS Ie, 0.01).
    Eq12_8_5,
    /// The lower limit 0.5 S1/(R/Ie), S1 ≥ 0.6 g.
    Eq12_8_6,
}

impl CsClause {
    /// The equation number as ASCE prints it: `12.8-2`.
    pub fn clause(self) -> &'static str {
        match self {
            CsClause::Eq12_8_2 => "12.8-2",
            CsClause::Eq12_8_3 => "12.8-3",
            CsClause::Eq12_8_4 => "12.8-4",
            CsClause::Eq12_8_5 => "12.8-5",
            CsClause::Eq12_8_6 => "12.8-6",
        }
    }
}

/// Cs and every limit of §12.8.1.1 at one period.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SeismicCoefficient {
    /// SDS/(R/Ie), Eq. 12.8-2.
    pub cs_12_8_2: f64,
    /// The upper limit: Eq. 12.8-3 (T ≤ TL) or 12.8-4 (T > TL), as `upper_clause` says.
    pub cs_upper: f64,
    pub upper_clause: CsClause,
    /// max(0.044 SDS Ie, 0.01), Eq. 12.8-5.
    pub cs_12_8_5: f64,
    /// 0.5 S1/(R/Ie), Eq. 12.8-6, where S1 ≥ 0.6 g; `None` where it does not apply.
    pub cs_12_8_6: Option<f64>,
    /// The Cs used: Eq. 12.8-2 held between its limits.
    pub cs: f64,
    pub governing: CsClause,
}

impl SeismicCoefficient {
    /// Cs at period `period_s` (§12.8.1.1). Ties go to the earlier equation.
    pub fn new(p: &Asce7Params, period_s: f64) -> SeismicCoefficient {
        let r_ie = p.r_over_ie();
        let cs_12_8_2 = p.sds_g / r_ie;
        let (cs_upper, upper_clause) = if period_s <= p.tl_s {
            (p.sd1_g / (period_s * r_ie), CsClause::Eq12_8_3)
        } else {
            (
                p.sd1_g * p.tl_s / (period_s * period_s * r_ie),
                CsClause::Eq12_8_4,
            )
        };
        let cs_12_8_5 = (0.044 * p.sds_g * p.ie).max(0.01);
        let cs_12_8_6 = (p.s1_g >= 0.6).then(|| 0.5 * p.s1_g / r_ie);
        let (mut cs, mut governing) = (cs_12_8_2, CsClause::Eq12_8_2);
        if cs_upper < cs {
            (cs, governing) = (cs_upper, upper_clause);
        }
        if cs_12_8_5 > cs {
            (cs, governing) = (cs_12_8_5, CsClause::Eq12_8_5);
        }
        if let Some(c) = cs_12_8_6
            && c > cs
        {
            (cs, governing) = (c, CsClause::Eq12_8_6);
        }
        SeismicCoefficient {
            cs_12_8_2,
            cs_upper,
            upper_clause,
            cs_12_8_5,
            cs_12_8_6,
            cs,
            governing,
        }
    }
}

/// Where the ELF period comes from.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum PeriodSource {
    /// The structure's computed fundamental period (T1 of [`super::Modes`]), s: T =
    /// min(T1, Cu Ta).
    Computed { t1_s: f64 },
    /// Ta itself, which §12.8.2 permits in lieu of a computed period.
    Approximate,
}

/// How the period used was reached.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum PeriodBasis {
    /// T = T_computed (≤ Cu Ta).
    Computed,
    /// T = Cu Ta, the computed period being longer (§12.8.2).
    CappedAtCuTa,
    /// T = Ta (§12.8.2, no period computed).
    Approximate,
}

impl PeriodBasis {
    pub fn describe(self) -> &'static str {
        match self {
            PeriodBasis::Computed => "computed T1 (not above Cu Ta)",
            PeriodBasis::CappedAtCuTa => "Cu Ta (the computed T1 is longer)",
            PeriodBasis::Approximate => "Ta",
        }
    }
}

/// The ELF procedure's results for a shear building, SI, storey quantities base first.
#[derive(Debug, Clone, PartialEq)]
pub struct Elf {
    pub params: Asce7Params,
    /// hn, the structural height (the sum of the storey heights), m.
    pub hn_m: f64,
    /// Ta = Ct hn^x (hn in ft), s, Eq. 12.8-7.
    pub ta_s: f64,
    /// Cu, Table 12.8-1.
    pub cu: f64,
    /// Cu Ta, s, §12.8.2.
    pub cu_ta_s: f64,
    /// The computed fundamental period, s, where one was given.
    pub t_computed_s: Option<f64>,
    /// T, the period used, s (§12.8.2).
    pub period_s: f64,
    pub period_basis: PeriodBasis,
    pub cs: SeismicCoefficient,
    /// W = total mass × g, N (§12.7.2).
    pub seismic_weight_n: f64,
    /// wx, N, per floor.
    pub floor_weight_n: Vec<f64>,
    /// hx, the floors' elevations above the base, m.
    pub elevation_m: Vec<f64>,
    /// V = Cs W, N (Eq. 12.8-1).
    pub base_shear_n: f64,
    /// k of Eq. 12.8-12 (§12.8.3).
    pub k: f64,
    /// Cvx, Eq. 12.8-12.
    pub cvx: Vec<f64>,
    /// The statics of Fx = Cvx V (Eq. 12.8-11) and δxe = K⁻¹ F: forces, elastic
    /// displacements δxe, elastic drifts, storey shears Vx (Eq. 12.8-13), overturning
    /// moments (§12.8.5).
    pub elastic: StaticResponse,
    /// δx = Cd δxe / Ie, m (Eq. 12.8-15).
    pub displacement_m: Vec<f64>,
    /// Δ = δx − δx−1, m (§12.8.6).
    pub drift_m: Vec<f64>,
    /// Δ / hsx.
    pub drift_ratio: Vec<f64>,
}

impl Elf {
    /// Fx, N (Eq. 12.8-11).
    pub fn force_n(&self) -> &[f64] {
        &self.elastic.force_n
    }

    /// Vx, N (Eq. 12.8-13).
    pub fn storey_shear_n(&self) -> &[f64] {
        &self.storeys().shear_n
    }

    /// At the base of each storey, N·m (§12.8.5).
    pub fn overturning_moment_nm(&self) -> &[f64] {
        &self.storeys().overturning_moment_nm
    }

    /// δxe, m.
    pub fn elastic_displacement_m(&self) -> &[f64] {
        &self.elastic.displacement_m
    }

    fn storeys(&self) -> &super::StoreyResponse {
        self.elastic
            .storeys
            .as_ref()
            .expect("an Elf is made for a shear building only")
    }
}

/// The ELF procedure of ASCE 7-16 §12.8 for the shear building `s` (floor weights from
/// the diagonal of M, elevations from the storey heights).
pub fn elf(s: &Structure, p: &Asce7Params, period: PeriodSource) -> Result<Elf, Asce7Error> {
    p.validate()?;
    let heights = s
        .storey_heights_m
        .as_ref()
        .ok_or_else(|| Asce7Error::NotShearBuilding {
            name: s.name.clone(),
        })?;
    let elevation_m = s.elevations_m().expect("a shear building has heights");
    let hn_m: f64 = heights.iter().sum();
    let ta_s = approximate_period_s(p.ct, p.x, hn_m);
    let cu = cu(p.sd1_g);
    let cu_ta_s = cu * ta_s;
    let (t_computed_s, period_s, period_basis) = match period {
        PeriodSource::Computed { t1_s } => {
            if !(t1_s.is_finite() && t1_s > 0.0) {
                return Err(Asce7Error::Parameter(format!(
                    "the computed period T1 = {t1_s} s is not a positive number: give the structure's first-mode period"
                )));
            }
            if t1_s > cu_ta_s {
                (Some(t1_s), cu_ta_s, PeriodBasis::CappedAtCuTa)
            } else {
                (Some(t1_s), t1_s, PeriodBasis::Computed)
            }
        }
        PeriodSource::Approximate => (None, ta_s, PeriodBasis::Approximate),
    };
    let cs = SeismicCoefficient::new(p, period_s);
    // W: the floors' masses under standard gravity. A shear building's M is diagonal, so
    // wx = g Mxx and W = g rᵀ M r.
    let floor_weight_n: Vec<f64> = (0..s.n_dof()).map(|j| s.mass_kg[(j, j)] * G_MPS2).collect();
    let seismic_weight_n = s.total_mass_kg() * G_MPS2;
    let base_shear_n = cs.cs * seismic_weight_n;
    let k = k_exponent(period_s);
    let wh: Vec<f64> = floor_weight_n
        .iter()
        .zip(&elevation_m)
        .map(|(w, h)| w * h.powf(k))
        .collect();
    let sum_wh: f64 = wh.iter().sum();
    let cvx: Vec<f64> = wh.iter().map(|x| x / sum_wh).collect();
    let force = DVector::from_iterator(cvx.len(), cvx.iter().map(|c| c * base_shear_n));
    // δxe = K⁻¹ F by Cholesky (K of a shear building is symmetric positive definite).
    let delta_e = s
        .stiffness_npm
        .clone()
        .cholesky()
        .ok_or_else(|| {
            Asce7Error::Parameter(format!(
                "{}: the stiffness matrix is not positive definite, so K δ = F has no solution: every storey needs a stiffness > 0",
                s.name
            ))
        })?
        .solve(&force);
    let elastic = StaticResponse::new(s, delta_e.as_slice().to_vec(), force.as_slice().to_vec());
    let amp = p.cd_over_ie();
    let displacement_m: Vec<f64> = elastic.displacement_m.iter().map(|d| amp * d).collect();
    let st = elastic.storeys.as_ref().expect("a shear building");
    let drift_m: Vec<f64> = st.drift_m.iter().map(|d| amp * d).collect();
    let drift_ratio = drift_m.iter().zip(heights).map(|(d, h)| d / h).collect();
    Ok(Elf {
        params: *p,
        hn_m,
        ta_s,
        cu,
        cu_ta_s,
        t_computed_s,
        period_s,
        period_basis,
        cs,
        seismic_weight_n,
        floor_weight_n,
        elevation_m,
        base_shear_n,
        k,
        cvx,
        elastic,
        displacement_m,
        drift_m,
        drift_ratio,
    })
}

/// The combined quantities of an ELASTIC modal response-spectrum analysis (the spectrum
/// not divided by R/Ie), SI, one entry per storey from the base up: what `rsa` gives for
/// the combination chosen (CQC by default). Drifts are combined mode by mode, not taken
/// from combined displacements.
#[derive(Debug, Clone, PartialEq)]
pub struct ModalElastic {
    /// The combined base shear, N.
    pub base_shear_n: f64,
    pub floor_force_n: Vec<f64>,
    pub storey_shear_n: Vec<f64>,
    pub overturning_moment_nm: Vec<f64>,
    pub displacement_m: Vec<f64>,
    pub drift_m: Vec<f64>,
}

impl ModalElastic {
    /// The quantities of a combined elastic response (each quantity combined by itself,
    /// as a response-spectrum analysis gives them in a [`StaticResponse`]); `None` for a
    /// structure without storeys.
    pub fn from_combined(r: &StaticResponse) -> Option<ModalElastic> {
        let st = r.storeys.as_ref()?;
        Some(ModalElastic {
            base_shear_n: r.base_shear_n,
            floor_force_n: r.force_n.clone(),
            storey_shear_n: st.shear_n.clone(),
            overturning_moment_nm: st.overturning_moment_nm.clone(),
            displacement_m: r.displacement_m.clone(),
            drift_m: st.drift_m.clone(),
        })
    }
}

/// The modal procedure's design quantities (§12.9.1), SI, and the factors that made them.
#[derive(Debug, Clone, PartialEq)]
pub struct ModalDesign {
    /// The elastic combined base shear, N (the input's).
    pub vt_elastic_n: f64,
    /// Vt = elastic / (R/Ie), N (§12.9.1.2): the modal base shear §12.9.1.4 compares.
    pub vt_n: f64,
    /// V/Vt where Vt < V, else 1 (§12.9.1.4.1).
    pub force_scale: f64,
    /// Cs W / Vt where Vt < Cs W and Cs came from Eq. 12.8-6, else 1 (§12.9.1.4.2).
    pub drift_scale: f64,
    /// Vt × force_scale, N.
    pub base_shear_n: f64,
    /// Design floor forces, storey shears and overturning moments: elastic / (R/Ie) ×
    /// force_scale.
    pub floor_force_n: Vec<f64>,
    pub storey_shear_n: Vec<f64>,
    pub overturning_moment_nm: Vec<f64>,
    /// Elastic / (R/Ie) × Cd/Ie = elastic × Cd/R, m (§12.9.1.2; §12.9.1.4.2 scales drifts,
    /// not displacements).
    pub displacement_m: Vec<f64>,
    /// Elastic × Cd/R × drift_scale, m.
    pub drift_m: Vec<f64>,
    /// drift_m / hsx.
    pub drift_ratio: Vec<f64>,
}

/// The design values of the modal procedure (ASCE 7-16 §12.9.1.2, §12.9.1.4) from the
/// elastic combined quantities `modal` of `s` and its ELF result `elf` (whose V is at the
/// period T of §12.8.2, capped at Cu Ta as §12.9.1.4.1 asks).
pub fn scale_modal(
    s: &Structure,
    elf: &Elf,
    modal: &ModalElastic,
) -> Result<ModalDesign, Asce7Error> {
    let heights = s
        .storey_heights_m
        .as_ref()
        .ok_or_else(|| Asce7Error::NotShearBuilding {
            name: s.name.clone(),
        })?;
    let n = heights.len();
    for (what, v) in [
        ("the modal floor forces", &modal.floor_force_n),
        ("the modal storey shears", &modal.storey_shear_n),
        (
            "the modal overturning moments",
            &modal.overturning_moment_nm,
        ),
        ("the modal displacements", &modal.displacement_m),
        ("the modal drifts", &modal.drift_m),
    ] {
        if v.len() != n {
            return Err(Asce7Error::Length {
                name: s.name.clone(),
                what,
                got: v.len(),
                want: n,
            });
        }
    }
    if !(modal.base_shear_n.is_finite() && modal.base_shear_n > 0.0) {
        return Err(Asce7Error::Parameter(format!(
            "{}: the modal base shear is {} N: it must be positive to be scaled to the ELF base shear (§12.9.1.4)",
            s.name, modal.base_shear_n
        )));
    }
    let p = &elf.params;
    let force_factor = 1.0 / p.r_over_ie();
    let vt_n = modal.base_shear_n * force_factor;
    let v_n = elf.base_shear_n;
    let force_scale = if vt_n < v_n { v_n / vt_n } else { 1.0 };
    // §12.9.1.4.2: Cs W is the ELF V itself (Eq. 12.8-1).
    let cs_w_n = elf.cs.cs * elf.seismic_weight_n;
    let drift_scale = if elf.cs.governing == CsClause::Eq12_8_6 && vt_n < cs_w_n {
        cs_w_n / vt_n
    } else {
        1.0
    };
    let forces =
        |v: &[f64]| -> Vec<f64> { v.iter().map(|x| x * force_factor * force_scale).collect() };
    let displacement_factor = force_factor * p.cd_over_ie();
    let drift_m: Vec<f64> = modal
        .drift_m
        .iter()
        .map(|d| d * displacement_factor * drift_scale)
        .collect();
    Ok(ModalDesign {
        vt_elastic_n: modal.base_shear_n,
        vt_n,
        force_scale,
        drift_scale,
        base_shear_n: vt_n * force_scale,
        floor_force_n: forces(&modal.floor_force_n),
        storey_shear_n: forces(&modal.storey_shear_n),
        overturning_moment_nm: forces(&modal.overturning_moment_nm),
        displacement_m: modal
            .displacement_m
            .iter()
            .map(|d| d * displacement_factor)
            .collect(),
        drift_ratio: drift_m.iter().zip(heights).map(|(d, h)| d / h).collect(),
        drift_m,
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::structure::MassUnit;
    use crate::structure::shear_building::shear_building;

    fn close(a: f64, b: f64, tol: f64, what: &str) {
        assert!(
            (a - b).abs() <= tol * b.abs().max(1e-300),
            "{what}: {a} vs {b} (relative tolerance {tol})"
        );
    }

    /// SDS = 1.0, SD1 = 0.6, S1 = 0.6, TL = 8, R = 8, Cd = 5.5, Ie = 1, steel MRF.
    fn params() -> Asce7Params {
        let (ct, x) = StructureType::SteelMrf.ct_x();
        Asce7Params {
            sds_g: 1.0,
            sd1_g: 0.6,
            s1_g: 0.6,
            tl_s: 8.0,
            r: 8.0,
            cd: 5.5,
            ie: 1.0,
            ct,
            x,
        }
    }

    /// Three storeys of 4 m, floors of 2e5 kg (the roof 1e5 kg), stiffnesses 3e8, 2e8,
    /// 1e8 N/m, base up.
    fn three() -> Structure {
        shear_building(
            "three".into(),
            vec!["1".into(), "2".into(), "3".into()],
            vec![4.0, 4.0, 4.0],
            &[2e5, 2e5, 1e5],
            &[3e8, 2e8, 1e8],
            MassUnit::Kg,
        )
    }

    #[test]
    fn cu_is_table_12_8_1_linear_between_rows() {
        for (sd1, want) in [
            (0.8, 1.4),
            (0.4, 1.4),
            (0.35, 1.4),
            (0.3, 1.4),
            (0.25, 1.45),
            (0.2, 1.5),
            (0.175, 1.55),
            (0.15, 1.6),
            (0.125, 1.65),
            (0.1, 1.7),
            (0.05, 1.7),
        ] {
            close(cu(sd1), want, 1e-14, &format!("Cu(SD1 = {sd1})"));
        }
    }

    #[test]
    fn k_is_one_to_two_linear_in_period() {
        for (t, want) in [
            (0.1, 1.0),
            (0.5, 1.0),
            (1.0, 1.25),
            (1.5, 1.5),
            (2.0, 1.75),
            (2.5, 2.0),
            (4.0, 2.0),
        ] {
            close(k_exponent(t), want, 1e-15, &format!("k(T = {t})"));
        }
    }

    #[test]
    fn approximate_period_converts_metres_to_feet() {
        // 60 ft = 18.288 m: Ta = 0.028·60^0.8.
        close(
            approximate_period_s(0.028, 0.8, 18.288),
            0.028 * 60f64.powf(0.8),
            1e-14,
            "Ta of 60 ft",
        );
    }

    /// Each equation of §12.8.1.1 made to govern in turn, against its closed form.
    #[test]
    fn each_cs_limit_governs_in_turn() {
        let base = params();
        // 12.8-2: T below TS = 0.6 s: SD1/(T R) = 0.6/(0.3·8) = 0.25 > SDS/R = 0.125.
        let c = SeismicCoefficient::new(&base, 0.3);
        assert_eq!(c.governing, CsClause::Eq12_8_2, "{c:?}");
        close(c.cs, 1.0 / 8.0, 1e-15, "Cs by 12.8-2");
        // 12.8-3: T = 1 s ≤ TL: 0.6/(1·8) = 0.075, above 0.044 and 0.5·0.6/8 = 0.0375.
        let c = SeismicCoefficient::new(&base, 1.0);
        assert_eq!(c.governing, CsClause::Eq12_8_3, "{c:?}");
        close(c.cs, 0.075, 1e-15, "Cs by 12.8-3");
        close(c.cs_12_8_6.unwrap(), 0.0375, 1e-15, "12.8-6 at S1 = 0.6");
        // 12.8-4: TL = 1 s, T = 1.5 s: 0.6·1/(1.5²·8) = 0.0333…, with SDS = 0.5 so that
        // 12.8-5 is 0.022, and S1 = 0.5 (< 0.6: no 12.8-6).
        let p = Asce7Params {
            tl_s: 1.0,
            sds_g: 0.5,
            s1_g: 0.5,
            ..base
        };
        let c = SeismicCoefficient::new(&p, 1.5);
        assert_eq!(c.governing, CsClause::Eq12_8_4, "{c:?}");
        assert_eq!(c.upper_clause, CsClause::Eq12_8_4);
        assert!(c.cs_12_8_6.is_none(), "S1 = 0.5 < 0.6: {c:?}");
        close(c.cs, 0.6 / (1.5 * 1.5 * 8.0), 1e-15, "Cs by 12.8-4");
        // 12.8-5: SD1 = 0.2, S1 = 0.3, T = 3 s: 0.2/(3·8) = 0.00833 < 0.044·1.0·1.25.
        let p = Asce7Params {
            sd1_g: 0.2,
            s1_g: 0.3,
            ie: 1.25,
            ..base
        };
        let c = SeismicCoefficient::new(&p, 3.0);
        assert_eq!(c.governing, CsClause::Eq12_8_5, "{c:?}");
        close(c.cs, 0.044 * 1.25, 1e-15, "Cs by 12.8-5");
        // 12.8-5's floor 0.01: SDS = 0.1 (0.044·0.1 = 0.0044), SD1 = 0.05, T = 4 s.
        let p = Asce7Params {
            sds_g: 0.1,
            sd1_g: 0.05,
            s1_g: 0.05,
            ..base
        };
        let c = SeismicCoefficient::new(&p, 4.0);
        assert_eq!(c.governing, CsClause::Eq12_8_5, "{c:?}");
        close(c.cs, 0.01, 1e-15, "Cs at 12.8-5's floor 0.01");
        // 12.8-6: S1 = 0.9, T = 3 s: 0.6/(3·8) = 0.025, 0.044, 0.5·0.9/8 = 0.05625.
        let p = Asce7Params { s1_g: 0.9, ..base };
        let c = SeismicCoefficient::new(&p, 3.0);
        assert_eq!(c.governing, CsClause::Eq12_8_6, "{c:?}");
        close(c.cs, 0.05625, 1e-15, "Cs by 12.8-6");
        close(c.cs_upper, 0.025, 1e-15, "the 12.8-3 limit at 3 s");
        close(c.cs_12_8_5, 0.044, 1e-15, "the 12.8-5 limit");
    }

    #[test]
    fn elf_statics_hold() {
        let s = three();
        let p = params();
        // Ta = 0.028·(12 m = 39.37 ft)^0.8 = 0.529 s, Cu Ta = 0.740 s: T1 = 0.6 s is used.
        let t1_s = 0.6;
        let e = elf(&s, &p, PeriodSource::Computed { t1_s }).unwrap();
        assert_eq!(e.period_basis, PeriodBasis::Computed);
        close(e.period_s, 0.6, 1e-15, "T = T1 below Cu Ta");
        close(e.hn_m, 12.0, 1e-15, "hn");
        // W = 5e5 kg · g; V = Cs W with Cs = min(1/8, 0.6/(0.6·8)) = 0.125.
        close(e.seismic_weight_n, 5e5 * G_MPS2, 1e-15, "W");
        close(e.base_shear_n, 0.125 * 5e5 * G_MPS2, 1e-14, "V");
        let sum_f: f64 = e.force_n().iter().sum();
        close(sum_f, e.base_shear_n, 1e-14, "Σ Fx = V");
        close(e.storey_shear_n()[0], e.base_shear_n, 1e-14, "V1 = V");
        close(e.k, 1.05, 1e-14, "k at 0.6 s");
        // Cvx by hand: w h^k with w = 2, 2, 1 (×1e5 kg g), h = 4, 8, 12.
        let wh = [
            2.0 * 4f64.powf(1.05),
            2.0 * 8f64.powf(1.05),
            12f64.powf(1.05),
        ];
        let sum: f64 = wh.iter().sum();
        for (j, w) in wh.iter().enumerate() {
            close(e.cvx[j], w / sum, 1e-14, &format!("Cvx {j}"));
        }
        // K δxe = F, and the storey drifts are Vx / kx in a shear building.
        let k_delta = &s.stiffness_npm * DVector::from_column_slice(e.elastic_displacement_m());
        for j in 0..3 {
            close(
                k_delta[j],
                e.force_n()[j],
                1e-12,
                &format!("(K δxe)_{j} = F"),
            );
        }
        let kx = [3e8, 2e8, 1e8];
        let mut below = 0.0;
        for (j, kj) in kx.iter().enumerate() {
            let de = e.storey_shear_n()[j] / kj;
            close(
                e.drift_m[j],
                5.5 * de,
                1e-12,
                &format!("Δ = Cd Vx/kx, storey {j}"),
            );
            close(
                e.displacement_m[j],
                5.5 * (below + de),
                1e-12,
                &format!("δx = Cd δxe, floor {j}"),
            );
            close(e.drift_ratio[j], e.drift_m[j] / 4.0, 1e-15, "drift ratio");
            below += de;
        }
    }

    #[test]
    fn period_is_capped_at_cu_ta_or_taken_as_ta() {
        let s = three();
        let p = params();
        let ta = approximate_period_s(0.028, 0.8, 12.0);
        let e = elf(&s, &p, PeriodSource::Computed { t1_s: 5.0 }).unwrap();
        assert_eq!(e.period_basis, PeriodBasis::CappedAtCuTa);
        close(e.period_s, 1.4 * ta, 1e-15, "T = Cu Ta");
        let e = elf(&s, &p, PeriodSource::Approximate).unwrap();
        assert_eq!(e.period_basis, PeriodBasis::Approximate);
        close(e.period_s, ta, 1e-15, "T = Ta");
        assert!(e.t_computed_s.is_none());
    }

    fn modal_of(e: &Elf, vt_elastic_n: f64) -> ModalElastic {
        // Storey quantities shaped like the ELF ones, scaled to the base shear asked for.
        let f = vt_elastic_n / e.base_shear_n;
        ModalElastic {
            base_shear_n: vt_elastic_n,
            floor_force_n: e.force_n().iter().map(|x| x * f).collect(),
            storey_shear_n: e.storey_shear_n().iter().map(|x| x * f).collect(),
            overturning_moment_nm: e.overturning_moment_nm().iter().map(|x| x * f).collect(),
            displacement_m: e.elastic_displacement_m().iter().map(|x| x * f).collect(),
            drift_m: e
                .elastic
                .storeys
                .as_ref()
                .unwrap()
                .drift_m
                .iter()
                .map(|x| x * f)
                .collect(),
        }
    }

    #[test]
    fn modal_forces_are_scaled_up_to_v_only_where_vt_is_below() {
        let s = three();
        let p = params();
        let e = elf(&s, &p, PeriodSource::Computed { t1_s: 0.6 }).unwrap();
        let v = e.base_shear_n;
        // Elastic Vt = 4 V: design Vt = 4 V/8 = V/2 < V, scaled by 2 to exactly V.
        let m = modal_of(&e, 4.0 * v);
        let d = scale_modal(&s, &e, &m).unwrap();
        close(d.vt_n, 0.5 * v, 1e-15, "Vt = elastic/(R/Ie)");
        close(d.force_scale, 2.0, 1e-14, "V/Vt");
        close(d.base_shear_n, v, 1e-14, "scaled base shear = V");
        close(d.storey_shear_n[0], v, 1e-14, "scaled V1 = V");
        assert_eq!(d.drift_scale, 1.0, "12.8-3 governs: no drift scaling");
        // Displacements and drifts: elastic × Cd/R = 5.5/8, force scaling not applied.
        for j in 0..3 {
            close(
                d.displacement_m[j],
                m.displacement_m[j] * 5.5 / 8.0,
                1e-15,
                "δ modal",
            );
            close(d.drift_m[j], m.drift_m[j] * 5.5 / 8.0, 1e-15, "Δ modal");
            close(
                d.drift_ratio[j],
                d.drift_m[j] / 4.0,
                1e-15,
                "drift ratio modal",
            );
        }
        // Elastic Vt = 10 V: design Vt = 1.25 V ≥ V: nothing scaled.
        let m = modal_of(&e, 10.0 * v);
        let d = scale_modal(&s, &e, &m).unwrap();
        assert_eq!(d.force_scale, 1.0);
        close(d.base_shear_n, 1.25 * v, 1e-14, "unscaled Vt");
        close(
            d.storey_shear_n[1],
            m.storey_shear_n[1] / 8.0,
            1e-15,
            "unscaled V2",
        );
        // Ie = 1.5 enters as R/Ie: the design Vt is 4 V·1.5/8 = 0.75 V (V at Ie = 1.5).
        let p15 = Asce7Params { ie: 1.5, ..p };
        let e15 = elf(&s, &p15, PeriodSource::Computed { t1_s: 0.6 }).unwrap();
        let d = scale_modal(&s, &e15, &modal_of(&e15, 4.0 * e15.base_shear_n)).unwrap();
        close(
            d.vt_n,
            4.0 * e15.base_shear_n * 1.5 / 8.0,
            1e-15,
            "Vt with Ie = 1.5",
        );
        close(d.force_scale, 8.0 / 6.0, 1e-14, "V/Vt with Ie = 1.5");
    }

    #[test]
    fn modal_quantities_come_from_a_combined_static_response() {
        let s = three();
        let r = StaticResponse::of_displacements(&s, &DVector::from_vec(vec![0.01, 0.03, 0.04]));
        let m = ModalElastic::from_combined(&r).unwrap();
        let st = r.storeys.as_ref().unwrap();
        assert_eq!(m.base_shear_n, r.base_shear_n);
        assert_eq!(m.floor_force_n, r.force_n);
        assert_eq!(m.storey_shear_n, st.shear_n);
        assert_eq!(m.overturning_moment_nm, st.overturning_moment_nm);
        assert_eq!(m.displacement_m, r.displacement_m);
        assert_eq!(m.drift_m, st.drift_m);
        let mut g = s.clone();
        g.storey_heights_m = None;
        let r = StaticResponse::of_displacements(&g, &DVector::from_vec(vec![0.01, 0.03, 0.04]));
        assert!(ModalElastic::from_combined(&r).is_none());
    }

    #[test]
    fn modal_drifts_are_scaled_only_where_12_8_6_governs() {
        let s = three();
        // S1 = 0.9 and a long period: Cs by 12.8-6 (see each_cs_limit_governs_in_turn).
        let p = Asce7Params {
            s1_g: 0.9,
            ..params()
        };
        let e = elf(&s, &p, PeriodSource::Approximate).unwrap();
        let p_long = Asce7Params { ct: 0.2, ..p }; // Ta ≈ 3.7 s
        let e_long = elf(&s, &p_long, PeriodSource::Approximate).unwrap();
        assert_eq!(e_long.cs.governing, CsClause::Eq12_8_6, "{:?}", e_long.cs);
        let v = e_long.base_shear_n;
        let m = modal_of(&e_long, 4.0 * v); // design Vt = V/2
        let d = scale_modal(&s, &e_long, &m).unwrap();
        close(d.drift_scale, 2.0, 1e-14, "Cs W / Vt under 12.8-6");
        for j in 0..3 {
            close(
                d.drift_m[j],
                m.drift_m[j] * 5.5 / 8.0 * 2.0,
                1e-14,
                "scaled drift",
            );
            // Displacements are not drifts: §12.9.1.4.2 leaves them.
            close(
                d.displacement_m[j],
                m.displacement_m[j] * 5.5 / 8.0,
                1e-15,
                "δ",
            );
        }
        // Vt ≥ Cs W under 12.8-6: no drift scaling.
        let d = scale_modal(&s, &e_long, &modal_of(&e_long, 9.0 * v)).unwrap();
        assert_eq!(d.drift_scale, 1.0);
        // Not 12.8-6 (the short-period case governs by 12.8-2 or -3): no drift scaling.
        assert_ne!(e.cs.governing, CsClause::Eq12_8_6);
        let d = scale_modal(&s, &e, &modal_of(&e, 2.0 * e.base_shear_n)).unwrap();
        assert_eq!(d.drift_scale, 1.0);
        close(d.force_scale, 4.0, 1e-14, "forces still scaled");
    }

    #[test]
    fn bad_inputs_say_what_to_change() {
        let p = Asce7Params { r: 0.0, ..params() };
        let e = p.validate().unwrap_err().to_string();
        assert!(e.contains("R = 0") && e.contains("Table 12.2-1"), "{e}");
        let e = Asce7Params {
            s1_g: -0.1,
            ..params()
        }
        .validate()
        .unwrap_err()
        .to_string();
        assert!(e.contains("S1 = -0.1"), "{e}");
        let e = Asce7Params { x: 1.2, ..params() }
            .validate()
            .unwrap_err()
            .to_string();
        assert!(e.contains("x = 1.2"), "{e}");
        assert!(
            Asce7Params {
                ct: f64::NAN,
                ..params()
            }
            .validate()
            .is_err()
        );
        let e = "steel".parse::<StructureType>().unwrap_err();
        assert!(e.contains("steel-mrf") && e.contains("--ct"), "{e}");
        assert_eq!(
            "Concrete-MRF".parse::<StructureType>().unwrap(),
            StructureType::ConcreteMrf
        );
        let mut g = three();
        g.storey_heights_m = None;
        let e = elf(&g, &params(), PeriodSource::Approximate).unwrap_err();
        assert!(matches!(e, Asce7Error::NotShearBuilding { .. }), "{e}");
        let s = three();
        let el = elf(&s, &params(), PeriodSource::Approximate).unwrap();
        let mut m = modal_of(&el, el.base_shear_n);
        m.drift_m.pop();
        let e = scale_modal(&s, &el, &m).unwrap_err().to_string();
        assert!(
            e.contains("modal drifts has 2 entries") && e.contains("3 storeys"),
            "{e}"
        );
        let e = elf(&s, &params(), PeriodSource::Computed { t1_s: -1.0 }).unwrap_err();
        assert!(e.to_string().contains("T1 = -1"), "{e}");
    }
}
