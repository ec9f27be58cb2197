//! Modal response-spectrum analysis (Chopra, *Dynamics of Structures*, §13.7 and ch. 13's
//! modal expansion §13.1–13.2).
//!
//! Per mode n, from the spectrum's pseudo-acceleration An = PSA(Tn)·g at the mode's own
//! damping ratio: the peak modal coordinate Dn = An/ωn² (Chopra eq. 13.7.2), the floor
//! displacements un = Γn φn Dn (eq. 13.1.8 at the peak), and everything else from un by
//! statics ([`StaticResponse::of_displacements`]: forces K un = Γn M φn An, drifts,
//! storey shears, overturning moments, base shear).
//!
//! Each quantity is then combined over the modes by itself (SRSS, CQC or ABS): the
//! combined drift of a storey is the combination of the modes' drifts of that storey, never
//! the difference of two combined displacements (peaks of different modes do not occur
//! together, and differencing combined floor values loses their signs; Chopra §13.7.1).
//! The combined "response" is therefore a set of peak estimates, one per quantity, not a
//! displaced shape in equilibrium.
//!
//! - SRSS: r ≈ √Σ rn² (Rosenblueth 1951; Chopra eq. 13.7.3), for well-separated modes.
//! - CQC: r ≈ √(Σi Σn ρin ri rn) (Der Kiureghian 1981; Chopra eq. 13.7.4), with the
//!   correlation coefficient of two modes of damping ξi, ξn and frequency ratio
//!   β = ωi/ωn (Der Kiureghian 1981, "Structural response to stationary excitation",
//!   J. Eng. Mech. Div. ASCE 107(EM6); Chopra eq. 13.7.10 in its general form):
//!   ρin = 8 √(ξi ξn) (ξi + β ξn) β^{3/2} / ((1 − β²)² + 4 ξi ξn β (1 + β²) + 4 (ξi² + ξn²) β²).
//!   It is symmetric in (i, n) and 1 for i = n; for equal frequencies it is
//!   2√(ξi ξn)/(ξi + ξn), 1 when the dampings are equal (then CQC is |Σ rn|).
//! - ABS: r ≤ Σ |rn| (Chopra eq. 13.7.1), the upper bound.

use nalgebra::{DMatrix, DVector};

use super::spectrum::{ResponseSpectrum, SpectrumCurves};
use super::{Modes, StaticResponse, StoreyResponse, Structure};
use crate::units::G_MPS2;

/// A modal combination rule.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Combination {
    Srss,
    Cqc,
    Abs,
}

impl Combination {
    pub const ALL: [Combination; 3] = [Combination::Srss, Combination::Cqc, Combination::Abs];

    /// The name in `--combine` and in column names: `srss`, `cqc`, `abs`.
    pub fn name(self) -> &'static str {
        match self {
            Combination::Srss => "srss",
            Combination::Cqc => "cqc",
            Combination::Abs => "abs",
        }
    }

    /// As engineers write it: SRSS, CQC, ABS.
    pub fn label(self) -> &'static str {
        match self {
            Combination::Srss => "SRSS",
            Combination::Cqc => "CQC",
            Combination::Abs => "ABS",
        }
    }
}

impl std::str::FromStr for Combination {
    type Err = String;
    fn from_str(s: &str) -> Result<Self, Self::Err> {
        let s = s.trim().to_ascii_lowercase();
        Combination::ALL
            .into_iter()
            .find(|c| c.name() == s)
            .ok_or_else(|| format!("unknown combination '{s}': write srss, cqc, abs or all"))
    }
}

/// Which modes are combined.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum ModeSelection {
    /// Every mode of the structure (100 % of the mass, ASCE/SEI 7-16 §12.9.1.1's rule).
    #[default]
    All,
    /// The first N (longest periods).
    First(usize),
    /// The fewest modes whose cumulative effective mass ratio reaches
    /// [`AUTO_MASS_RATIO`]: the exception of ASCE/SEI 7-16 §12.9.1.1.
    Auto,
}

/// The cumulative effective mass ratio `ModeSelection::Auto` reaches (ASCE/SEI 7-16
/// §12.9.1.1, exception: "at least 90 % of the actual mass in each orthogonal direction").
pub const AUTO_MASS_RATIO: f64 = 0.90;

impl std::str::FromStr for ModeSelection {
    type Err = String;
    fn from_str(s: &str) -> Result<Self, Self::Err> {
        let s = s.trim();
        match s.to_ascii_lowercase().as_str() {
            "auto" => Ok(ModeSelection::Auto),
            "all" => Ok(ModeSelection::All),
            _ => match s.parse::<usize>() {
                Ok(n) if n > 0 => Ok(ModeSelection::First(n)),
                _ => Err(format!(
                    "--modes {s}: write a number of modes (≥ 1), auto (enough for 90 % of the mass) or all"
                )),
            },
        }
    }
}

/// A response-spectrum analysis could not be run; the message says what to change.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum RsaError {
    #[error(
        "--modes {asked}: the structure has {available} modes; give at most {available}, or auto"
    )]
    TooManyModes { asked: usize, available: usize },
    #[error(
        "mode {mode} (T = {period_s:.6} s) is outside the periods of {spectrum} ({lo_s}–{hi_s} s): spectra are not extrapolated; give a spectrum on a wider period grid, or fewer modes (--modes)"
    )]
    PeriodOutOfRange {
        mode: usize,
        period_s: f64,
        spectrum: String,
        lo_s: f64,
        hi_s: f64,
    },
    #[error(
        "{spectrum} has curves at damping {have} only, but {missing}: quakespec does not interpolate spectra between dampings; compute the spectrum at those dampings (compute --damping), or give every mode a damping the file has (--damping)"
    )]
    MissingDamping {
        spectrum: String,
        /// The file's damping ratios, listed.
        have: String,
        /// The modes that need another, listed: "mode 2 has ξ = 0.0437".
        missing: String,
    },
    /// A suite's spectrum could not be formed (a record with no response at a period).
    #[error("the suite's spectrum: {0}")]
    Suite(String),
}

/// One mode's contribution to the response, SI.
#[derive(Debug, Clone, PartialEq)]
pub struct ModalResponse {
    /// Counted from 1, longest period first.
    pub mode: usize,
    pub period_s: f64,
    pub omega_rps: f64,
    /// ξn, the fraction it was analysed at (and that its PSA was read at, unless the
    /// spectrum is a design spectrum).
    pub damping: f64,
    /// PSA(Tn), g.
    pub psa_g: f64,
    /// Dn = PSA(Tn)·g/ωn², m: the peak of the modal coordinate's SDOF system.
    pub sd_m: f64,
    /// Γn, √kg (mass-normalized φn).
    pub participation_factor: f64,
    pub effective_mass_ratio: f64,
    /// The response to un = Γn φn Dn.
    pub response: StaticResponse,
}

/// The result of a response-spectrum analysis, SI: every kept mode's response and the
/// three combinations of them (each quantity combined by itself).
#[derive(Debug, Clone, PartialEq)]
pub struct Rsa {
    /// What the spectrum was ([`ResponseSpectrum::label`]).
    pub spectrum: String,
    /// Whether it was a design spectrum (its 5 % PSA used for every mode's damping).
    pub design_spectrum: bool,
    /// The modes kept, in order.
    pub modes: Vec<ModalResponse>,
    /// The cumulative effective mass ratio of the modes kept.
    pub mass_ratio: f64,
    /// ρin of the kept modes (Der Kiureghian 1981), symmetric, 1 on the diagonal.
    pub correlation: DMatrix<f64>,
    pub srss: StaticResponse,
    pub cqc: StaticResponse,
    pub abs: StaticResponse,
}

impl Rsa {
    /// The combined response by rule `c`.
    pub fn combined(&self, c: Combination) -> &StaticResponse {
        match c {
            Combination::Srss => &self.srss,
            Combination::Cqc => &self.cqc,
            Combination::Abs => &self.abs,
        }
    }
}

/// ρin for modes of damping `xi_i`, `xi_n` and frequency ratio `beta` = ωi/ωn (Der
/// Kiureghian 1981; see the module's documentation). Two undamped modes of equal
/// frequency (0/0) are fully correlated, the limit for equal dampings → 0.
pub fn correlation_coefficient(xi_i: f64, xi_n: f64, beta: f64) -> f64 {
    let num = 8.0 * (xi_i * xi_n).sqrt() * (xi_i + beta * xi_n) * beta.powf(1.5);
    let den = (1.0 - beta * beta).powi(2)
        + 4.0 * xi_i * xi_n * beta * (1.0 + beta * beta)
        + 4.0 * (xi_i * xi_i + xi_n * xi_n) * beta * beta;
    if den == 0.0 { 1.0 } else { num / den }
}

/// ρ for every pair of `modes` (ω, ξ).
fn correlation_matrix(omega_xi: &[(f64, f64)]) -> DMatrix<f64> {
    let n = omega_xi.len();
    DMatrix::from_fn(n, n, |i, j| {
        if i == j {
            1.0
        } else {
            let ((wi, xi), (wj, xj)) = (omega_xi[i], omega_xi[j]);
            correlation_coefficient(xi, xj, wi / wj)
        }
    })
}

/// Combine one quantity's modal values `r` by rule `c` (`rho` for CQC).
pub fn combine(r: &[f64], c: Combination, rho: &DMatrix<f64>) -> f64 {
    match c {
        Combination::Srss => r.iter().map(|x| x * x).sum::<f64>().sqrt(),
        Combination::Abs => r.iter().map(|x| x.abs()).sum(),
        Combination::Cqc => {
            let v = DVector::from_column_slice(r);
            // ρ is positive semi-definite (a correlation matrix), so rᵀρr ≥ 0 but for
            // rounding, which is clipped.
            v.dot(&(rho * &v)).max(0.0).sqrt()
        }
    }
}

/// Every field of the modal responses combined by `c`, entry by entry.
fn combine_responses(
    modal: &[&StaticResponse],
    c: Combination,
    rho: &DMatrix<f64>,
) -> StaticResponse {
    let each = |get: &dyn Fn(&StaticResponse) -> &[f64]| -> Vec<f64> {
        let len = get(modal[0]).len();
        (0..len)
            .map(|j| {
                let r: Vec<f64> = modal.iter().map(|m| get(m)[j]).collect();
                combine(&r, c, rho)
            })
            .collect()
    };
    let base: Vec<f64> = modal.iter().map(|m| m.base_shear_n).collect();
    let storeys = modal[0].storeys.as_ref().map(|_| {
        let st = |m: &StaticResponse| {
            m.storeys
                .clone()
                .expect("every mode of a shear building has storeys")
        };
        let all: Vec<StoreyResponse> = modal.iter().map(|m| st(m)).collect();
        let field = |get: &dyn Fn(&StoreyResponse) -> &[f64]| -> Vec<f64> {
            let len = get(&all[0]).len();
            (0..len)
                .map(|j| {
                    let r: Vec<f64> = all.iter().map(|s| get(s)[j]).collect();
                    combine(&r, c, rho)
                })
                .collect()
        };
        StoreyResponse {
            drift_m: field(&|s| &s.drift_m),
            drift_ratio: field(&|s| &s.drift_ratio),
            shear_n: field(&|s| &s.shear_n),
            overturning_moment_nm: field(&|s| &s.overturning_moment_nm),
        }
    });
    StaticResponse {
        displacement_m: each(&|m| &m.displacement_m),
        force_n: each(&|m| &m.force_n),
        base_shear_n: combine(&base, c, rho),
        storeys,
    }
}

/// Every quantity of `r` times `factor` (a code's scaling of a combined or modal response,
/// e.g. ASCE/SEI 7-16 §12.9.1.4: forces to the ELF base shear, drifts by Cd/Ie).
pub fn scaled(r: &StaticResponse, factor: f64) -> StaticResponse {
    let times = |v: &[f64]| v.iter().map(|x| x * factor).collect::<Vec<f64>>();
    StaticResponse {
        displacement_m: times(&r.displacement_m),
        force_n: times(&r.force_n),
        base_shear_n: r.base_shear_n * factor,
        storeys: r.storeys.as_ref().map(|s| StoreyResponse {
            drift_m: times(&s.drift_m),
            drift_ratio: times(&s.drift_ratio),
            shear_n: times(&s.shear_n),
            overturning_moment_nm: times(&s.overturning_moment_nm),
        }),
    }
}

/// How many modes `selection` keeps of `modes`.
pub fn modes_kept(modes: &Modes, selection: ModeSelection) -> Result<usize, RsaError> {
    let available = modes.modes.len();
    match selection {
        ModeSelection::All => Ok(available),
        ModeSelection::First(n) if n > available => Err(RsaError::TooManyModes {
            asked: n,
            available,
        }),
        ModeSelection::First(n) => Ok(n),
        // 1e-12: a cumulative ratio that reaches 0.90 exactly but for rounding counts.
        ModeSelection::Auto => Ok(modes
            .modes
            .iter()
            .position(|m| m.cumulative_mass_ratio >= AUTO_MASS_RATIO - 1e-12)
            .map_or(available, |k| k + 1)),
    }
}

/// The response-spectrum analysis of `s` (its `modes`, with damping ratios `damping`, one
/// per mode as [`super::ModalDamping::ratios`] gives them) on `spectrum`, keeping the
/// modes `selection` names.
///
/// Panics if `damping` has not one ratio per mode.
pub fn analyse(
    s: &Structure,
    modes: &Modes,
    damping: &[f64],
    spectrum: &ResponseSpectrum,
    selection: ModeSelection,
) -> Result<Rsa, RsaError> {
    assert_eq!(
        damping.len(),
        modes.modes.len(),
        "one damping ratio per mode"
    );
    let kept = modes_kept(modes, selection)?;
    // Every mode's curve first, so one message lists every missing damping.
    let missing: Vec<String> = (0..kept)
        .filter(|&n| spectrum.curve(damping[n]).is_none())
        .map(|n| format!("mode {} has ξ = {}", n + 1, damping[n]))
        .collect();
    if !missing.is_empty() {
        let have = spectrum
            .dampings()
            .unwrap_or_default()
            .iter()
            .map(f64::to_string)
            .collect::<Vec<_>>()
            .join(", ");
        return Err(RsaError::MissingDamping {
            spectrum: spectrum.label.clone(),
            have,
            missing: missing.join(", "),
        });
    }
    let mut out = Vec::with_capacity(kept);
    for (n, mode) in modes.modes.iter().take(kept).enumerate() {
        let curve = spectrum.curve(damping[n]).expect("checked above");
        let t = mode.period_s;
        let (lo_s, hi_s) = curve.positive_span_s().unwrap_or((f64::NAN, f64::NAN));
        let psa_g = match curve.psa_g_at(t) {
            Ok(a) if lo_s <= t && t <= hi_s => a,
            _ => {
                return Err(RsaError::PeriodOutOfRange {
                    mode: n + 1,
                    period_s: t,
                    spectrum: spectrum.label.clone(),
                    lo_s,
                    hi_s,
                });
            }
        };
        let sd_m = psa_g * G_MPS2 / (mode.omega_rps * mode.omega_rps);
        let u = &mode.phi * (mode.participation_factor * sd_m);
        out.push(ModalResponse {
            mode: n + 1,
            period_s: t,
            omega_rps: mode.omega_rps,
            damping: damping[n],
            psa_g,
            sd_m,
            participation_factor: mode.participation_factor,
            effective_mass_ratio: mode.effective_mass_ratio,
            response: StaticResponse::of_displacements(s, &u),
        });
    }
    let omega_xi: Vec<(f64, f64)> = out.iter().map(|m| (m.omega_rps, m.damping)).collect();
    let correlation = correlation_matrix(&omega_xi);
    let modal: Vec<&StaticResponse> = out.iter().map(|m| &m.response).collect();
    let [srss, cqc, abs] = Combination::ALL.map(|c| combine_responses(&modal, c, &correlation));
    Ok(Rsa {
        spectrum: spectrum.label.clone(),
        design_spectrum: matches!(spectrum.curves, SpectrumCurves::Design(_)),
        mass_ratio: modes.modes[kept - 1].cumulative_mass_ratio,
        modes: out,
        correlation,
        srss,
        cqc,
        abs,
    })
}

/// The geometric-mean (median of a lognormal suite) PSA spectrum of `records` at every
/// period of `modes` and every damping ratio in `damping`, from each record's own elastic
/// response read at its samples (`--peaks samples`, as `rha` reads the superposed
/// response): the spectrum whose RSA `rha --suite` draws beside the suite's profiles.
/// Panics on an empty `records` or a zero-period mode (modes are never rigid).
pub fn suite_spectrum(
    records: &[crate::record::Record],
    modes: &Modes,
    damping: &[f64],
) -> Result<ResponseSpectrum, RsaError> {
    use crate::design::DesignSpectrum;
    use crate::grid::Oscillator;
    use crate::response::PeakMode;
    use crate::response::reference::oscillator_peaks;
    assert!(!records.is_empty(), "a suite has records");
    let mut periods_s: Vec<f64> = modes.modes.iter().map(|m| m.period_s).collect();
    periods_s.sort_by(f64::total_cmp);
    periods_s.dedup();
    let mut dampings: Vec<f64> = damping.to_vec();
    dampings.sort_by(f64::total_cmp);
    dampings.dedup();
    let mut curves = Vec::with_capacity(dampings.len());
    for &xi in &dampings {
        let psa_g: Vec<f64> = periods_s
            .iter()
            .map(|&period_s| {
                let osc = Oscillator {
                    period_s,
                    damping: xi,
                };
                let w = std::f64::consts::TAU / period_s;
                let mean_ln = records
                    .iter()
                    .map(|r| {
                        let sd_m =
                            oscillator_peaks(osc, r.dt_s, &r.accel_mps2, PeakMode::Samples).sd_m;
                        (w * w * sd_m / G_MPS2).ln()
                    })
                    .sum::<f64>()
                    / records.len() as f64;
                mean_ln.exp()
            })
            .collect();
        let curve = DesignSpectrum::new("suite geomean", periods_s.clone(), psa_g)
            .map_err(|e| RsaError::Suite(e.to_string()))?;
        curves.push((xi, curve));
    }
    Ok(ResponseSpectrum {
        label: format!("geometric mean of {} records' spectra", records.len()),
        curves: SpectrumCurves::ByDamping(curves),
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::design::{DesignSpectrum, asce7::Asce7};
    use crate::grid::NGA_WEST2_PERIODS_S;
    use crate::structure::MassUnit;
    use crate::structure::shear_building::shear_building;
    use crate::units::KIP_N;

    /// A spectrum with one curve per damping in `dampings`, PSA(T) = `psa(T)` g on a grid
    /// of `n` periods log-spaced over 0.01–20 s.
    fn spectrum(dampings: &[f64], psa: impl Fn(f64) -> f64) -> ResponseSpectrum {
        let n = 40;
        let t: Vec<f64> = (0..n)
            .map(|k| 0.01 * (2000.0_f64).powf(k as f64 / (n - 1) as f64))
            .collect();
        let a: Vec<f64> = t.iter().map(|&x| psa(x)).collect();
        let curve = DesignSpectrum::new("test", t, a).unwrap();
        ResponseSpectrum {
            label: "test spectrum".into(),
            curves: SpectrumCurves::ByDamping(
                dampings.iter().map(|&d| (d, curve.clone())).collect(),
            ),
        }
    }

    fn chopra_five() -> (Structure, Modes) {
        let m = 100.0 * KIP_N / G_MPS2;
        let k = 31.54 * KIP_N / 0.0254;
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

    fn rel(a: f64, b: f64) -> f64 {
        (a - b).abs() / b.abs()
    }

    #[test]
    fn one_storey_is_an_sdof_oscillator() {
        let (m, k) = (2.5e5, 4.0e7);
        let s = shear_building(
            "one".into(),
            vec!["1".into()],
            vec![3.5],
            &[m],
            &[k],
            MassUnit::Kg,
        );
        let modes = Modes::solve(&s).unwrap();
        let sp = spectrum(&[0.05], |t| 0.8 * t.powf(-0.4));
        let r = analyse(&s, &modes, &[0.05], &sp, ModeSelection::All).unwrap();
        let mode = &r.modes[0];
        let psa_g = mode.psa_g;
        let omega2 = k / m;
        let sd = psa_g * G_MPS2 / omega2;
        for c in Combination::ALL {
            let x = r.combined(c);
            let st = x.storeys.as_ref().unwrap();
            let checks = [
                ("base shear = m·PSA·g", x.base_shear_n, m * psa_g * G_MPS2),
                ("displacement = SD", x.displacement_m[0], sd),
                ("storey shear = m·PSA·g", st.shear_n[0], m * psa_g * G_MPS2),
                ("drift ratio = SD/h", st.drift_ratio[0], sd / 3.5),
                (
                    "base moment = m·PSA·g·h",
                    st.overturning_moment_nm[0],
                    m * psa_g * G_MPS2 * 3.5,
                ),
            ];
            for (what, got, want) in checks {
                let e = rel(got, want);
                assert!(
                    e < 1e-14,
                    "{} {what}: {got} vs {want}, relative {e:e}",
                    c.label()
                );
            }
        }
        assert_eq!(r.mass_ratio, 1.0);
    }

    /// All three modes share one frequency (K = k M, M not diagonal): ρ = 1 for every pair,
    /// so CQC is |Σ rn|, and Σn Γn φn = r (Φ Φᵀ M = I) makes the combined displacement
    /// D·r and the base shear k·D·rᵀMr, whichever basis the eigen solver picked for the
    /// degenerate modes.
    #[test]
    fn modes_of_equal_frequency_combine_by_cqc_as_their_sum() {
        let m =
            DMatrix::from_row_slice(3, 3, &[2.0, 0.5, 0.2, 0.5, 3.0, 0.4, 0.2, 0.4, 1.5]) * 1.0e4;
        let k_over_m = 400.0;
        let r = DVector::from_vec(vec![1.0, 2.0, -0.5]);
        let s = Structure {
            name: "degenerate".into(),
            dof_labels: vec!["a".into(), "b".into(), "c".into()],
            storey_heights_m: None,
            mass_kg: m.clone(),
            stiffness_npm: &m * k_over_m,
            influence: r.clone(),
            mass_unit: MassUnit::Kg,
        };
        let modes = Modes::solve(&s).unwrap();
        let sp = spectrum(&[0.05], |t| 0.3 + 0.1 * t);
        let res = analyse(&s, &modes, &[0.05; 3], &sp, ModeSelection::All).unwrap();
        let d = res.modes[0].sd_m;
        for i in 0..3 {
            for j in 0..3 {
                let rho = res.correlation[(i, j)];
                assert!((rho - 1.0).abs() < 1e-12, "ρ{i}{j} = {rho}");
            }
        }
        let mut worst: f64 = 0.0;
        for j in 0..3 {
            let want = (d * r[j]).abs();
            let got = res.cqc.displacement_m[j];
            worst = worst.max((got - want).abs() / d);
            let f_want = (k_over_m * d * (&m * &r)[j]).abs();
            let e = (res.cqc.force_n[j] - f_want).abs() / (k_over_m * d * m.amax());
            assert!(
                e < 1e-12,
                "dof {j}: CQC force {} vs {f_want}",
                res.cqc.force_n[j]
            );
        }
        assert!(worst < 1e-12, "CQC displacement vs |D r|: {worst:e} of D");
        let vb = k_over_m * d * r.dot(&(&m * &r));
        let e = rel(res.cqc.base_shear_n, vb);
        assert!(
            e < 1e-12,
            "CQC base shear {} vs k D rᵀMr {vb}: {e:e}",
            res.cqc.base_shear_n
        );
        // SRSS does not see the correlation: it misses the sum.
        assert!(
            rel(res.srss.base_shear_n, vb) > 0.05,
            "SRSS {} vs {vb}",
            res.srss.base_shear_n
        );
    }

    #[test]
    fn correlation_coefficient_closed_forms() {
        // Equal damping, equal frequency: 1; equal frequency, ξ 0.02 and 0.08: 2√(ξiξn)/(ξi+ξn) = 0.8.
        assert!((correlation_coefficient(0.05, 0.05, 1.0) - 1.0).abs() < 1e-15);
        assert!((correlation_coefficient(0.02, 0.08, 1.0) - 0.8).abs() < 1e-15);
        assert_eq!(correlation_coefficient(0.0, 0.0, 1.0), 1.0);
        assert_eq!(correlation_coefficient(0.0, 0.0, 0.5), 0.0);
        // Equal damping ξ: Chopra eq. 13.7.10's special form
        // 8ξ²(1 + β)β^{3/2} / ((1 − β²)² + 4ξ²β(1 + β)²).
        for (xi, beta) in [(0.05, 0.3426), (0.02, 0.9), (0.1, 0.5)] {
            let special = 8.0 * xi * xi * (1.0 + beta) * f64::powf(beta, 1.5)
                / ((1.0 - beta * beta).powi(2) + 4.0 * xi * xi * beta * (1.0 + beta).powi(2));
            let got = correlation_coefficient(xi, xi, beta);
            assert!(
                rel(got, special) < 1e-14,
                "ξ {xi} β {beta}: {got} vs {special}"
            );
        }
        // Symmetric in (i, n) with unequal dampings.
        let (a, b) = (
            correlation_coefficient(0.02, 0.07, 0.6),
            correlation_coefficient(0.07, 0.02, 1.0 / 0.6),
        );
        assert!(rel(a, b) < 1e-14, "ρin {a} vs ρni {b}");
    }

    /// With ρin ~ ξ² for well-separated modes, CQC − SRSS shrinks as ξ²: a tenth of the
    /// damping, a hundredth of the difference.
    #[test]
    fn cqc_tends_to_srss_as_damping_vanishes() {
        let (s, modes) = chopra_five();
        let mut diffs = Vec::new();
        for xi in [0.05, 0.01, 0.001, 0.0001] {
            let sp = spectrum(&[xi], |_| 0.5);
            let r = analyse(&s, &modes, &[xi; 5], &sp, ModeSelection::All).unwrap();
            let roof = 4;
            let d = rel(r.cqc.base_shear_n, r.srss.base_shear_n)
                .max(rel(r.cqc.displacement_m[roof], r.srss.displacement_m[roof]));
            diffs.push((xi, d));
        }
        for w in diffs.windows(2) {
            let ((x0, d0), (x1, d1)) = (w[0], w[1]);
            assert!(
                d1 < d0,
                "|CQC − SRSS| at ξ {x1}: {d1:e}, not below ξ {x0}'s {d0:e}"
            );
            let ratio = d1 / d0;
            let want = (x1 / x0).powi(2);
            assert!(
                (ratio / want - 1.0).abs() < 0.25,
                "ξ {x0} → {x1}: difference ×{ratio:e}, ξ² ×{want:e}"
            );
        }
        assert!(diffs[3].1 < 1e-8, "at ξ = 1e-4: {:e}", diffs[3].1);
    }

    #[test]
    fn abs_bounds_cqc_and_srss_which_bound_each_mode() {
        let (s, modes) = chopra_five();
        let code = Asce7::new(1.0, 0.6, 8.0).unwrap();
        let d = DesignSpectrum::tabulate(&code, &NGA_WEST2_PERIODS_S).unwrap();
        let sp = ResponseSpectrum::design(d);
        let r = analyse(&s, &modes, &[0.05; 5], &sp, ModeSelection::All).unwrap();
        assert!(r.design_spectrum);
        let fields = |x: &StaticResponse| {
            let st = x.storeys.as_ref().unwrap();
            [
                x.displacement_m.clone(),
                x.force_n.clone(),
                vec![x.base_shear_n],
                st.drift_m.clone(),
                st.drift_ratio.clone(),
                st.shear_n.clone(),
                st.overturning_moment_nm.clone(),
            ]
        };
        let (srss, cqc, abs) = (fields(&r.srss), fields(&r.cqc), fields(&r.abs));
        let modal: Vec<_> = r.modes.iter().map(|m| fields(&m.response)).collect();
        for q in 0..srss.len() {
            for j in 0..srss[q].len() {
                let largest = modal.iter().map(|m| m[q][j].abs()).fold(0.0, f64::max);
                let eps = 1e-12 * abs[q][j];
                assert!(
                    abs[q][j] + eps >= cqc[q][j],
                    "quantity {q}[{j}]: ABS {} < CQC {}",
                    abs[q][j],
                    cqc[q][j]
                );
                assert!(
                    abs[q][j] + eps >= srss[q][j],
                    "quantity {q}[{j}]: ABS {} < SRSS {}",
                    abs[q][j],
                    srss[q][j]
                );
                assert!(
                    srss[q][j] + eps >= largest,
                    "quantity {q}[{j}]: SRSS {} < max mode {largest}",
                    srss[q][j]
                );
                assert!(cqc[q][j] >= 0.0);
            }
        }
        // ABS is the sum of the modes' magnitudes, exactly as written.
        let sum: f64 = r.modes.iter().map(|m| m.response.base_shear_n.abs()).sum();
        assert!(rel(r.abs.base_shear_n, sum) < 1e-15);
    }

    /// Vbn = Γn ωn² rᵀ M φn Dn = Mn* An: on a flat spectrum (An = A for every mode) the SRSS
    /// base shear is A·√Σ Mn*², and ABS A·Σ Mn* = A·(total mass).
    #[test]
    fn chopra_frame_on_a_flat_spectrum_matches_the_effective_masses() {
        let (s, modes) = chopra_five();
        let a_g = 0.5;
        let sp = spectrum(&[0.05], |_| a_g);
        let r = analyse(&s, &modes, &[0.05; 5], &sp, ModeSelection::All).unwrap();
        let a = a_g * G_MPS2;
        let masses: Vec<f64> = modes.modes.iter().map(|m| m.effective_mass_kg).collect();
        for (m, mass) in r.modes.iter().zip(&masses) {
            let e = rel(m.response.base_shear_n, mass * a);
            assert!(
                e < 1e-12,
                "mode {}: Vb {} vs Mn*·A {}: {e:e}",
                m.mode,
                m.response.base_shear_n,
                mass * a
            );
        }
        let srss = a * masses.iter().map(|x| x * x).sum::<f64>().sqrt();
        let e = rel(r.srss.base_shear_n, srss);
        assert!(
            e < 1e-12,
            "Vb,SRSS {} vs A√ΣMn*² {srss}: {e:e}",
            r.srss.base_shear_n
        );
        let e = rel(r.abs.base_shear_n, a * modes.total_mass_kg);
        assert!(
            e < 1e-12,
            "Vb,ABS {} vs A·M {}: {e:e}",
            r.abs.base_shear_n,
            a * modes.total_mass_kg
        );
    }

    #[test]
    fn power_law_spectra_are_interpolated_exactly() {
        let (s, modes) = chopra_five();
        let psa = |t: f64| 0.3 * t.powf(-1.2);
        let t = vec![0.05, 0.3, 1.0, 3.0];
        let a = t.iter().map(|&x| psa(x)).collect();
        let sp = ResponseSpectrum {
            label: "power law".into(),
            curves: SpectrumCurves::ByDamping(vec![(
                0.05,
                DesignSpectrum::new("p", t, a).unwrap(),
            )]),
        };
        let r = analyse(&s, &modes, &[0.05; 5], &sp, ModeSelection::All).unwrap();
        for m in &r.modes {
            let e = rel(m.psa_g, psa(m.period_s));
            assert!(
                e < 1e-14,
                "mode {} T {}: {} vs {}: {e:e}",
                m.mode,
                m.period_s,
                m.psa_g,
                psa(m.period_s)
            );
        }
    }

    #[test]
    fn mode_selection_and_its_refusals() {
        let (s, modes) = chopra_five();
        // Chopra's masses: 87.95 %, then 96.67 %: auto keeps two.
        assert_eq!(modes_kept(&modes, ModeSelection::Auto), Ok(2));
        assert_eq!(modes_kept(&modes, ModeSelection::All), Ok(5));
        assert_eq!("3".parse(), Ok(ModeSelection::First(3)));
        assert_eq!("AUTO".parse(), Ok(ModeSelection::Auto));
        assert!("0".parse::<ModeSelection>().is_err());
        let sp = spectrum(&[0.05], |_| 0.5);
        let e = analyse(&s, &modes, &[0.05; 5], &sp, ModeSelection::First(6)).unwrap_err();
        assert_eq!(
            e.to_string(),
            "--modes 6: the structure has 5 modes; give at most 5, or auto"
        );
        let two = analyse(&s, &modes, &[0.05; 5], &sp, ModeSelection::Auto).unwrap();
        assert_eq!(two.modes.len(), 2);
        assert!((two.mass_ratio - modes.modes[1].cumulative_mass_ratio).abs() == 0.0);

        // A spectrum that stops at 0.4 s leaves modes 4 and 5 (0.338 s, 0.297 s) out.
        let t = vec![0.4, 1.0, 3.0];
        let narrow = ResponseSpectrum {
            label: "narrow.csv".into(),
            curves: SpectrumCurves::ByDamping(vec![(
                0.05,
                DesignSpectrum::new("n", t, vec![1.0; 3]).unwrap(),
            )]),
        };
        let e = analyse(&s, &modes, &[0.05; 5], &narrow, ModeSelection::All)
            .unwrap_err()
            .to_string();
        assert!(e.starts_with("mode 4 (T = 0.338"), "{e}");
        assert!(e.contains("narrow.csv (0.4–3 s)"), "{e}");
        assert!(analyse(&s, &modes, &[0.05; 5], &narrow, ModeSelection::First(3)).is_ok());

        // Rayleigh ratios the file lacks: every mode named, the file's dampings listed.
        let two_dampings = spectrum(&[0.02, 0.05], |_| 0.5);
        let xi = [0.05, 0.03, 0.05, 0.04, 0.02];
        let e = analyse(&s, &modes, &xi, &two_dampings, ModeSelection::All)
            .unwrap_err()
            .to_string();
        assert!(
            e.contains("damping 0.02, 0.05 only, but mode 2 has ξ = 0.03, mode 4 has ξ = 0.04"),
            "{e}"
        );
        assert!(analyse(&s, &modes, &xi, &two_dampings, ModeSelection::First(1)).is_ok());
    }

    #[test]
    fn scaling_scales_every_quantity() {
        let (s, modes) = chopra_five();
        let sp = spectrum(&[0.05], |_| 0.5);
        let r = analyse(&s, &modes, &[0.05; 5], &sp, ModeSelection::All).unwrap();
        let x = scaled(&r.cqc, 2.5);
        assert_eq!(x.base_shear_n, 2.5 * r.cqc.base_shear_n);
        assert_eq!(
            x.storeys.unwrap().drift_m[3],
            2.5 * r.cqc.storeys.as_ref().unwrap().drift_m[3]
        );
    }

    #[test]
    fn a_one_storey_suite_rsa_equals_the_geomean_of_its_history_peaks() {
        // One storey is one SDOF oscillator: its RSA base shear is m·PSA·g, and the suite
        // spectrum is the geomean of the records' m ω² SD at samples, so it must equal the
        // geomean of rha's peak base shears, an independent path (modal histories and
        // superposition, structure::rha).
        use crate::structure::rha::{self, CpuHistories, RhaModel, RhaSuite};
        use crate::structure::{ModalDamping, shear_building::shear_building};
        let s = shear_building(
            "one".into(),
            vec!["1".into()],
            vec![3.0],
            &[2.0e5],
            &[5.0e7],
            MassUnit::Kg,
        );
        let modes = Modes::solve(&s).unwrap();
        let records = crate::bench::mixed_records();
        let spectrum = suite_spectrum(&records, &modes, &[0.05]).unwrap();
        let r = analyse(&s, &modes, &[0.05], &spectrum, ModeSelection::All).unwrap();
        let model = RhaModel::new(&s, &modes, &ModalDamping::Uniform(0.05)).unwrap();
        let (peaks, _) = rha::analyse(&model, &records, &CpuHistories, 4).unwrap();
        let suite = RhaSuite::of(&peaks).unwrap();
        let want = suite.base_shear_n.geomean.unwrap();
        for c in Combination::ALL {
            let got = r.combined(c).base_shear_n;
            assert!(
                (got / want - 1.0).abs() < 1e-12,
                "{}: RSA of the suite spectrum {got} N vs geomean of rha peaks {want} N",
                c.label()
            );
        }
    }
}
