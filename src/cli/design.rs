//! `quakespec design KIND ... --out FILE`: a code design spectrum (or a user target) on a
//! period grid, written as the `period_s,psa_g` target file `suite` and `scale` read, and
//! drawn on tripartite paper beside it (`FILE` with the extension `.svg`).

use std::path::PathBuf;

use anyhow::Context;
use quakespec::design::eurocode8::{self, Eurocode8, GroundType, SpectrumType};
use quakespec::design::newmark_hall::{NewmarkHall, Percentile};
use quakespec::design::{DesignCode, DesignSpectrum, asce7::Asce7, target};
use quakespec::grid::{self, NGA_WEST2_PERIODS_S};
use quakespec::output::{SvgFile, TargetCsv, WholeFile};
use quakespec::plot::design_svg;
use quakespec::units::LengthUnit;

use super::Outcome;

#[derive(Debug, clap::Args)]
pub struct DesignArgs {
    #[command(subcommand)]
    pub kind: DesignKind,
}

/// Where to write and on which periods.
#[derive(Debug, clap::Args)]
pub struct OutArgs {
    /// Output CSV (period_s,psa_g).
    #[arg(long)]
    pub out: PathBuf,
    /// Periods: nga-west2, log:MIN:MAX:COUNT, a comma list, or @FILE. Default: 0 (PGA) and
    /// the 111 NGA-West2 periods (0.01-20 s; for eurocode8 those up to 4 s). For `file`,
    /// the target's own periods.
    #[arg(long)]
    pub periods: Option<String>,
    /// Length unit of the tripartite SVG's PSV and SD (and of newmark-hall's --pgv, --pgd):
    /// m, cm, mm, in, ft.
    #[arg(long, default_value = "m")]
    pub length_unit: LengthUnit,
}

#[derive(Debug, clap::Subcommand)]
pub enum DesignKind {
    /// ASCE 7-16 §11.4.6 design response spectrum (two-parameter; not ASCE 7-22's
    /// multi-period spectrum).
    Asce7 {
        /// SDS, design short-period spectral acceleration, g.
        #[arg(long, allow_negative_numbers = true)]
        sds: f64,
        /// SD1, design 1-s spectral acceleration, g.
        #[arg(long, allow_negative_numbers = true)]
        sd1: f64,
        /// TL, long-period transition period, s.
        #[arg(long, allow_negative_numbers = true)]
        tl: f64,
        #[command(flatten)]
        out: OutArgs,
    },
    /// EN 1998-1:2004 §3.2.2.2 horizontal elastic response spectrum.
    Eurocode8 {
        /// Spectrum type: 1 (Table 3.2, Ms > 5.5) or 2 (Table 3.3).
        #[arg(long = "type")]
        spectrum_type: SpectrumType,
        /// Ground type A, B, C, D or E (Table 3.1).
        #[arg(long)]
        ground: GroundType,
        /// agR, reference peak ground acceleration on type A ground, g.
        #[arg(long, allow_negative_numbers = true)]
        ag: f64,
        /// Importance factor γI (ag = γI·agR; Table 4.3: 0.8, 1.0, 1.2, 1.4).
        #[arg(long, default_value_t = 1.0, allow_negative_numbers = true)]
        importance: f64,
        /// Viscous damping ratio (0.05 = 5 %); η = √(10/(5+ξ%)) ≥ 0.55 (eq. 3.6).
        #[arg(long, default_value_t = 0.05, allow_negative_numbers = true)]
        damping: f64,
        #[command(flatten)]
        out: OutArgs,
    },
    /// Newmark & Hall (1982) elastic design spectrum (Chopra §6.9).
    NewmarkHall {
        /// Peak ground acceleration, g.
        #[arg(long, allow_negative_numbers = true)]
        pga: f64,
        /// Peak ground velocity, --length-unit per s. Default: 48 in/s per g of PGA (firm ground).
        #[arg(long, allow_negative_numbers = true)]
        pgv: Option<f64>,
        /// Peak ground displacement, --length-unit. Default: 6·PGV²/PGA (firm ground).
        #[arg(long, allow_negative_numbers = true)]
        pgd: Option<f64>,
        /// Damping ratio (0.05 = 5 %), 0 < damping <= 0.2.
        #[arg(long, default_value_t = 0.05, allow_negative_numbers = true)]
        damping: f64,
        /// Percentile of the amplification factors: 50 (median) or 84 (84.1th).
        #[arg(long, default_value = "84")]
        percentile: Percentile,
        #[command(flatten)]
        out: OutArgs,
    },
    /// A user target: read, check, optionally resample (log-log) onto --periods, write.
    File {
        /// Target CSV with columns period_s,psa_g.
        target_csv: PathBuf,
        #[command(flatten)]
        out: OutArgs,
    },
}

/// 0 (PGA) followed by the NGA-West2 periods up to `max_s`.
fn default_periods(max_s: f64) -> Vec<f64> {
    std::iter::once(0.0)
        .chain(NGA_WEST2_PERIODS_S.iter().copied().filter(|&t| t <= max_s))
        .collect()
}

fn periods(out: &OutArgs, max_s: f64) -> anyhow::Result<Vec<f64>> {
    Ok(match &out.periods {
        Some(spec) => grid::parse_periods(spec)?,
        None => default_periods(max_s),
    })
}

pub fn run(args: DesignArgs) -> anyhow::Result<Outcome> {
    let (spectrum, corners, out) = match args.kind {
        DesignKind::Asce7 { sds, sd1, tl, out } => {
            let code = Asce7::new(sds, sd1, tl)?;
            tabulate(&code, out, f64::INFINITY)?
        }
        DesignKind::Eurocode8 {
            spectrum_type,
            ground,
            ag,
            importance,
            damping,
            out,
        } => {
            let code = Eurocode8::new(spectrum_type, ground, ag, importance, damping)?;
            tabulate(&code, out, eurocode8::MAX_PERIOD_S)?
        }
        DesignKind::NewmarkHall {
            pga,
            pgv,
            pgd,
            damping,
            percentile,
            out,
        } => {
            let unit = out.length_unit;
            let code = NewmarkHall::new(
                pga,
                pgv.map(|v| unit.to_m(v)),
                pgd.map(|d| unit.to_m(d)),
                damping,
                percentile,
            )?;
            tabulate(&code, out, f64::INFINITY)?
        }
        DesignKind::File { target_csv, out } => {
            let t = target::read(&target_csv)?;
            let t = match &out.periods {
                Some(spec) => t
                    .resample(&grid::parse_periods(spec)?)
                    .with_context(|| format!("resampling {}", target_csv.display()))?,
                None => t,
            };
            (t, Vec::new(), out)
        }
    };
    TargetCsv {
        periods_s: &spectrum.periods_s,
        psa_g: &spectrum.psa_g,
    }
    .write(&out.out)?;
    // The tripartite SVG beside the CSV: FILE with the extension .svg.
    let svg_path = out.out.with_extension("svg");
    SvgFile(&design_svg(&spectrum, out.length_unit)).write(&svg_path)?;
    let written = [out.out.clone(), svg_path];
    println!("{}", spectrum.label);
    if !corners.is_empty() {
        let c: Vec<String> = corners
            .iter()
            .map(|(n, t)| format!("{n} = {t:.4} s"))
            .collect();
        println!("corner periods: {}", c.join(", "));
    }
    let (lo, hi) = (
        spectrum.periods_s[0],
        spectrum.periods_s[spectrum.periods_s.len() - 1],
    );
    println!(
        "{} periods, {lo}-{hi} s, written to {}",
        spectrum.periods_s.len(),
        super::path_list(&written)
    );
    Ok(Outcome::AllGood)
}

type Tabulated = (DesignSpectrum, Vec<(&'static str, f64)>, OutArgs);

fn tabulate(code: &dyn DesignCode, out: OutArgs, max_s: f64) -> anyhow::Result<Tabulated> {
    let t = periods(&out, max_s)?;
    let spectrum = DesignSpectrum::tabulate(code, &t)?;
    Ok((spectrum, code.corner_periods_s(), out))
}
