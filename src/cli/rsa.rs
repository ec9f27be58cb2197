//! `quakespec rsa STRUCTURE --spectrum FILE [--record ID] [--measure M] [--damping ξ |
//! --rayleigh ...] [--combine ...] [--modes N|auto|all] --out DIR`: the modal
//! response-spectrum analysis of a structure, written as `rsa_modes.csv`, `rsa.csv` and
//! `rsa_profile.svg` in DIR, with a summary on stdout.
//!
//! The analysis is [`analyse`] (structure, modes, damping, spectrum, `Rsa`), the writing
//! [`write`]: a code procedure (ASCE/SEI 7-16 §12.9.1) takes the first's result, scales
//! it and writes its own files beside the second's.

use std::path::PathBuf;

use anyhow::Context;
use quakespec::output::{RsaCsv, RsaModesCsv, SvgFile, WholeFile};
use quakespec::plot::rsa::rsa_profile_svg;
use quakespec::structure::rsa::{self, Combination, ModeSelection, Rsa};
use quakespec::structure::{
    ModalDamping, Modes, ReportUnits, ResponseSpectrum, SpectrumChoice, Structure,
};

use super::Outcome;
use super::rsa_code::{self, Code, CodeArgs};
use super::structure_input::{DampingArgs, StructureInput};

#[derive(Debug, clap::Args)]
pub struct RsaArgs {
    #[command(flatten)]
    pub input: StructureInput,
    #[command(flatten)]
    pub damping: DampingArgs,
    /// The spectrum, told apart by its header: a design spectrum (period_s,psa_g, as
    /// `quakespec design` writes; used at its own 5 % damping), a spectra.csv, a rotd.csv
    /// or a suite.csv (curves taken at each mode's own damping, which the file must have).
    /// Optional with `--code asce7`, which then uses the §11.4.6 spectrum of its SDS, SD1
    /// and TL.
    #[arg(long, required_unless_present = "code")]
    pub spectrum: Option<PathBuf>,
    /// Which spectrum of the file: the record id (spectra.csv; optional when it holds
    /// one), the pair id (rotd.csv), or the statistic (suite.csv: mean, geomean, min, p16,
    /// p50, p84, max).
    #[arg(long)]
    pub record: Option<String>,
    /// The pair measure of a rotd.csv: rotd00, rotd50 (the default), rotd100, gmroti50, gm.
    #[arg(long)]
    pub measure: Option<String>,
    /// Modal combinations written: srss, cqc, abs, a comma list of them, or all.
    #[arg(long, default_value = "all", value_parser = parse_combinations)]
    pub combine: Combinations,
    /// Modes combined: a number N (the first N), auto (the fewest reaching 90 % of the
    /// mass, the exception of ASCE/SEI 7-16 §12.9.1.1) or all.
    #[arg(long, default_value = "all")]
    pub modes: ModeSelection,
    #[command(flatten)]
    pub code: CodeArgs,
    /// Output folder (created if missing).
    #[arg(long)]
    pub out: PathBuf,
}

/// The combinations asked for, in the order given, each once.
#[derive(Debug, Clone, PartialEq)]
pub struct Combinations(pub Vec<Combination>);

fn parse_combinations(s: &str) -> Result<Combinations, String> {
    if s.trim().eq_ignore_ascii_case("all") {
        return Ok(Combinations(Combination::ALL.to_vec()));
    }
    let mut out = Vec::new();
    for part in s.split(',') {
        let c: Combination = part.parse()?;
        if !out.contains(&c) {
            out.push(c);
        }
    }
    Ok(Combinations(out))
}

/// What [`analyse`] gives: the structure, its modes, their damping and the analysis.
pub struct Analysis {
    pub structure: Structure,
    pub modes: Modes,
    pub damping: ModalDamping,
    pub spectrum: ResponseSpectrum,
    pub rsa: Rsa,
}

/// Read the structure and the spectrum, solve the modes and run the analysis.
pub fn analyse(args: &RsaArgs) -> anyhow::Result<Analysis> {
    let structure = args.input.read()?;
    let modes = Modes::solve(&structure)?;
    let damping = args.damping.damping()?;
    let ratios = damping.ratios(&modes)?;
    let choice = SpectrumChoice {
        record: args.record.clone(),
        measure: args.measure.clone(),
    };
    let spectrum = match (&args.spectrum, args.code.code) {
        (Some(path), _) => ResponseSpectrum::read(path, &choice)?,
        (None, Some(Code::Asce7)) => rsa_code::code_spectrum(&args.code.params()?, &modes)?,
        (None, None) => unreachable!("clap requires --spectrum or --code"),
    };
    let rsa = rsa::analyse(&structure, &modes, &ratios, &spectrum, args.modes)?;
    Ok(Analysis {
        structure,
        modes,
        damping,
        spectrum,
        rsa,
    })
}

/// Write `rsa_modes.csv`, `rsa.csv` and `rsa_profile.svg` in `out`; the paths written.
pub fn write(
    a: &Analysis,
    combinations: &[Combination],
    out: &std::path::Path,
) -> anyhow::Result<Vec<PathBuf>> {
    let paths = [
        out.join("rsa_modes.csv"),
        out.join("rsa.csv"),
        out.join("rsa_profile.svg"),
    ];
    RsaModesCsv {
        structure: &a.structure,
        rsa: &a.rsa,
    }
    .write(&paths[0])
    .context("writing rsa_modes.csv")?;
    RsaCsv {
        structure: &a.structure,
        rsa: &a.rsa,
        combinations,
    }
    .write(&paths[1])
    .context("writing rsa.csv")?;
    SvgFile(&rsa_profile_svg(&a.structure, &a.rsa, combinations))
        .write(&paths[2])
        .context("writing rsa_profile.svg")?;
    Ok(paths.to_vec())
}

pub fn run(args: RsaArgs) -> anyhow::Result<Outcome> {
    // The code's parameters are checked before any work.
    let params = args.code.code.map(|_| args.code.params()).transpose()?;
    let a = analyse(&args)?;
    let combinations = &args.combine.0;
    let code = match &params {
        Some(p) => {
            let c = rsa_code::vt_combination(combinations);
            Some(rsa_code::run(
                &a.structure,
                &a.modes,
                p,
                a.rsa.combined(c),
                c,
            )?)
        }
        None => None,
    };
    let mut written = write(&a, combinations, &args.out)?;
    if let Some(c) = &code {
        written.push(rsa_code::write(&a.structure, c, &args.out)?);
    }
    summarize(&a, combinations);
    if let Some(c) = &code {
        rsa_code::summarize(&a.structure, c);
    }
    println!("written to {}", super::path_list(&written));
    Ok(Outcome::AllGood)
}

/// The summary on stdout: the modes kept, the spectrum, each mode's spectral values and
/// base shear, and per combination the base shear and the roof displacement.
fn summarize(a: &Analysis, combinations: &[Combination]) {
    let s = &a.structure;
    let u = ReportUnits::of(s.mass_unit);
    let rsa = &a.rsa;
    let damping = match a.damping {
        ModalDamping::Uniform(xi) => format!("damping {xi} in every mode"),
        ModalDamping::Rayleigh { first, second } => format!(
            "Rayleigh damping through mode {} (ξ = {}) and mode {} (ξ = {})",
            first.1, first.0, second.1, second.0
        ),
    };
    println!(
        "{}: {} of {} modes (cumulative mass ratio {:.4}), {damping}",
        s.name,
        rsa.modes.len(),
        a.modes.modes.len(),
        rsa.mass_ratio
    );
    println!("spectrum: {}", a.spectrum.label);
    if rsa.design_spectrum {
        println!(
            "note: a design spectrum is defined at 5 % damping; its PSA is used as given for every mode, and the modes' damping enters only the CQC correlation"
        );
    }
    let (l, f) = (u.length, u.force);
    println!(
        "mode  period_s  damping    psa_g  {:>12}  {:>14}",
        format!("sd_{l}"),
        format!("base_shear_{f}")
    );
    for m in &rsa.modes {
        println!(
            "{:>4}  {:>8.4}  {:>7.4}  {:>7.4}  {:>12.6}  {:>14.6}",
            m.mode,
            m.period_s,
            m.damping,
            m.psa_g,
            m.sd_m / u.length_m,
            m.response.base_shear_n / u.force_n
        );
    }
    println!(
        "combination  {:>14}  {:>22}",
        format!("base_shear_{f}"),
        format!("roof_displacement_{l}")
    );
    for &c in combinations {
        let r = rsa.combined(c);
        println!(
            "{:<11}  {:>14.6}  {:>22.6}",
            c.label(),
            r.base_shear_n / u.force_n,
            r.displacement_m[r.displacement_m.len() - 1] / u.length_m
        );
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn combinations_parse_as_a_list_or_all() {
        assert_eq!(
            parse_combinations("all").unwrap().0,
            Combination::ALL.to_vec()
        );
        assert_eq!(
            parse_combinations("cqc, SRSS,cqc").unwrap().0,
            vec![Combination::Cqc, Combination::Srss]
        );
        let e = parse_combinations("srss,max").unwrap_err();
        assert!(e.contains("unknown combination 'max'"), "{e}");
    }
}
