//! `rsa --code asce7`: the ASCE/SEI 7-16 equivalent lateral force procedure (§12.8) beside
//! the modal response-spectrum procedure (§12.9.1) scaled to it, written as `code.csv`.
//! The procedures are library code (`quakespec::structure::asce7`); here the flags become
//! its parameters.

use anyhow::{Context, bail};
use quakespec::design::DesignSpectrum;
use quakespec::output::{CodeCsv, WholeFile};
use quakespec::structure::asce7::{
    self, Asce7Params, Elf, ModalDesign, ModalElastic, PeriodSource, StructureType,
};
use quakespec::structure::rsa::Combination;
use quakespec::structure::{Modes, ReportUnits, ResponseSpectrum, StaticResponse, Structure};

/// The building codes `--code` knows.
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum Code {
    /// ASCE/SEI 7-16: ELF (§12.8) and the modal procedure's scaling (§12.9.1).
    Asce7,
}

#[derive(Debug, clap::Args)]
pub struct CodeArgs {
    /// Run a building code's procedures beside the analysis and write code.csv.
    #[arg(long, value_enum)]
    pub code: Option<Code>,
    /// SDS, the design short-period spectral acceleration, g (§11.4.5).
    #[arg(long, requires = "code")]
    pub sds: Option<f64>,
    /// SD1, the design 1-s spectral acceleration, g (§11.4.5).
    #[arg(long, requires = "code")]
    pub sd1: Option<f64>,
    /// S1, the mapped MCE_R 1-s spectral acceleration, g (Eq. 12.8-6 applies where S1 ≥ 0.6).
    #[arg(long, requires = "code")]
    pub s1: Option<f64>,
    /// TL, the long-period transition period, s (§11.4.6).
    #[arg(long, requires = "code")]
    pub tl: Option<f64>,
    /// R, the response modification coefficient (Table 12.2-1).
    #[arg(long, requires = "code")]
    pub r: Option<f64>,
    /// Cd, the deflection amplification factor (Table 12.2-1).
    #[arg(long, requires = "code")]
    pub cd: Option<f64>,
    /// Ie, the seismic importance factor (Table 1.5-2).
    #[arg(long, requires = "code", default_value_t = 1.0)]
    pub ie: f64,
    /// Ct of Table 12.8-2 (for hn in feet); with --x, overrides --structure-type.
    #[arg(long, requires = "x")]
    pub ct: Option<f64>,
    /// x of Table 12.8-2; with --ct, overrides --structure-type.
    #[arg(long, requires = "ct")]
    pub x: Option<f64>,
    /// The Table 12.8-2 row giving Ct and x: steel-mrf, concrete-mrf, eccentric-braced,
    /// other.
    #[arg(long, requires = "code")]
    pub structure_type: Option<StructureType>,
}

impl CodeArgs {
    /// The ASCE 7 parameters, every required flag present and valid.
    pub fn params(&self) -> anyhow::Result<Asce7Params> {
        let need = |v: Option<f64>, flag: &str, what: &str| {
            v.ok_or_else(|| anyhow::anyhow!("--code asce7 needs {flag} ({what})"))
        };
        let (ct, x) = match (self.ct, self.x, self.structure_type) {
            (Some(ct), Some(x), _) => (ct, x),
            (_, _, Some(t)) => t.ct_x(),
            _ => bail!(
                "--code asce7 needs the structure's Ct and x for Ta = Ct hn^x (Eq. 12.8-7): give --structure-type steel-mrf|concrete-mrf|eccentric-braced|other, or --ct and --x"
            ),
        };
        let p = Asce7Params {
            sds_g: need(self.sds, "--sds", "SDS in g, e.g. 1.0")?,
            sd1_g: need(self.sd1, "--sd1", "SD1 in g, e.g. 0.6")?,
            s1_g: need(self.s1, "--s1", "S1 in g, e.g. 0.6")?,
            tl_s: need(self.tl, "--tl", "TL in s, e.g. 8")?,
            r: need(self.r, "--r", "R, e.g. 8 for a special steel moment frame")?,
            cd: need(
                self.cd,
                "--cd",
                "Cd, e.g. 5.5 for a special steel moment frame",
            )?,
            ie: self.ie,
            ct,
            x,
        };
        p.validate()?;
        Ok(p)
    }
}

/// The §11.4.6 spectrum of `p`, tabulated at the structure's own periods so the log-log
/// interpolation of the analysis is exact at every mode (the spectrum's rising branch is
/// not a power law).
pub fn code_spectrum(p: &Asce7Params, modes: &Modes) -> anyhow::Result<ResponseSpectrum> {
    let periods: Vec<f64> = modes.modes.iter().map(|m| m.period_s).collect();
    let design = DesignSpectrum::tabulate(&p.spectrum()?, &periods)?;
    Ok(ResponseSpectrum::design(design))
}

/// The combination whose base shear is Vt: the one `--combine` names, CQC when it names
/// several (the issue's default; ASCE 7-16 §12.9.1.3 asks for CQC where modes are
/// closely spaced).
pub fn vt_combination(combinations: &[Combination]) -> Combination {
    match combinations {
        [one] => *one,
        _ => Combination::Cqc,
    }
}

/// What the code procedures give for one structure.
pub struct CodeResult {
    pub elf: Elf,
    pub modal: ModalDesign,
    pub combination: Combination,
}

/// ELF at T = min(T1, Cu Ta), and the modal procedure's design values from the elastic
/// combined response `combined` (by `combination`).
pub fn run(
    structure: &Structure,
    modes: &Modes,
    p: &Asce7Params,
    combined: &StaticResponse,
    combination: Combination,
) -> anyhow::Result<CodeResult> {
    let elf = asce7::elf(
        structure,
        p,
        PeriodSource::Computed {
            t1_s: modes.modes[0].period_s,
        },
    )?;
    let elastic = ModalElastic::from_combined(combined).ok_or_else(|| {
        asce7::Asce7Error::NotShearBuilding {
            name: structure.name.clone(),
        }
    })?;
    let modal = asce7::scale_modal(structure, &elf, &elastic)?;
    Ok(CodeResult {
        elf,
        modal,
        combination,
    })
}

/// Write code.csv; its path.
pub fn write(
    structure: &Structure,
    c: &CodeResult,
    out: &std::path::Path,
) -> anyhow::Result<std::path::PathBuf> {
    let path = out.join("code.csv");
    CodeCsv {
        structure,
        elf: &c.elf,
        modal: Some(&c.modal),
    }
    .write(&path)
    .context("writing code.csv")?;
    Ok(path)
}

/// The code lines of the summary.
pub fn summarize(structure: &Structure, c: &CodeResult) {
    let u = ReportUnits::of(structure.mass_unit);
    let e = &c.elf;
    let f = |n: f64| n / u.force_n;
    println!(
        "ASCE 7-16 ELF: Ta = {:.4} s, Cu Ta = {:.4} s, T = {:.4} s ({}), Cs = {:.5} (Eq. {}), W = {:.4} {}, V = {:.4} {}, k = {:.4}",
        e.ta_s,
        e.cu_ta_s,
        e.period_s,
        e.period_basis.describe(),
        e.cs.cs,
        e.cs.governing.clause(),
        f(e.seismic_weight_n),
        u.force,
        f(e.base_shear_n),
        u.force,
        e.k
    );
    let m = &c.modal;
    println!(
        "ASCE 7-16 modal ({}): Vt = elastic {:.4} / (R/Ie) = {:.4} {}; forces x {:.4} (§12.9.1.4.1), drifts x Cd/R x {:.4} (§12.9.1.4.2): design base shear {:.4} {}",
        c.combination.label(),
        f(m.vt_elastic_n),
        f(m.vt_n),
        u.force,
        m.force_scale,
        m.drift_scale,
        f(m.base_shear_n),
        u.force
    );
}
