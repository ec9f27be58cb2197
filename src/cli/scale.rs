//! `quakespec scale SPECTRA_CSV --target TARGET_CSV (--period-range A:B | --t1 T)
//! --method lsq|asce7 --out DIR [--measure M]`: scale factors (scale_factors.csv), the
//! scaled suite's statistics (scaled_suite.csv) and its plot against the target
//! (scaled_suite.svg), of records (spectra.csv) or of horizontal pairs (rotd.csv: a
//! factor scales both components of a pair).

use std::path::PathBuf;

use quakespec::design::target;
use quakespec::output::pair_scale_factors_csv::PairScaleFactorsCsv;
use quakespec::output::{RunLayout, ScaleFactorsCsv, SuiteCsv, SvgFile, WholeFile};
use quakespec::plot::{SuiteCurves, scaled_suite_svg};
use quakespec::scale::{self, ASCE7_16_MIN_RECORDS, PeriodRange, ScaleMethod};
use quakespec::stats::{self, PairMeasure, SuiteOf};

use super::Outcome;

#[derive(Debug, clap::Args)]
pub struct ScaleArgs {
    /// A spectra.csv or a rotd.csv written by `compute` (told apart by the header).
    pub spectra_csv: PathBuf,
    /// Target spectrum, period_s,psa_g (as `design` writes).
    #[arg(long)]
    pub target: PathBuf,
    /// Period range A:B in s over which to match.
    #[arg(
        long,
        allow_hyphen_values = true,
        required_unless_present = "t1",
        conflicts_with = "t1"
    )]
    pub period_range: Option<String>,
    /// Fundamental period T1 in s: match over 0.2·T1 to 2.0·T1 (ASCE 7-16 §16.2.3.1).
    #[arg(long, allow_negative_numbers = true)]
    pub t1: Option<f64>,
    /// lsq: a factor per record (least squares in ln PSA); asce7: one suite factor so the
    /// suite mean is >= 90 % of the target over the range (ASCE 7-16 §16.2.3.2).
    #[arg(long)]
    pub method: ScaleMethod,
    /// Scale only this damping ratio's spectra (default: every damping in the file).
    #[arg(long, allow_negative_numbers = true)]
    pub damping: Option<f64>,
    /// Output directory.
    #[arg(long)]
    pub out: PathBuf,
    /// The spectra matched: psa for a spectra.csv (the default); for a rotd.csv rotd100
    /// (the default, and the one ASCE 7-16 §16.2.3.2 bounds), or with lsq rotd00, rotd50,
    /// gmroti50 or gm.
    #[arg(long)]
    pub measure: Option<String>,
}

pub fn run(args: ScaleArgs) -> anyhow::Result<Outcome> {
    let range = match (&args.period_range, args.t1) {
        (Some(spec), _) => PeriodRange::parse(spec)?,
        (None, Some(t1)) => PeriodRange::from_t1(t1)?,
        (None, None) => anyhow::bail!("give --period-range A:B or --t1 T"),
    };
    let input = super::input::read(
        &args.spectra_csv,
        args.measure.as_deref(),
        PairMeasure::RotD100,
    )?;
    let target = target::read(&args.target)?;
    let scaling = match (&input.pairs, input.of) {
        (Some(pairs), SuiteOf::Pairs(m)) => {
            scale::scale_pairs(pairs, m, &target, range, args.method, args.damping)?
        }
        _ => scale::scale(&input.table, &target, range, args.method, args.damping)?,
    };
    let scaled = scale::scaled_table(&input.table, &scaling);
    let scaled_stats = stats::suite_statistics_of(&scaled, input.of)?;
    let svg = scaled_suite_svg(
        &SuiteCurves::from_table(&scaled),
        &scaled_stats,
        &target,
        &scaling,
    );
    let layout = RunLayout::new(&args.out);
    let written = [
        layout.scale_factors_csv(),
        layout.scaled_suite_csv(),
        layout.scaled_suite_svg(),
    ];
    match &input.pairs {
        Some(pairs) => PairScaleFactorsCsv {
            scaling: &scaling,
            pairs,
        }
        .write(&written[0])?,
        None => ScaleFactorsCsv(&scaling).write(&written[0])?,
    }
    SuiteCsv(&scaled_stats).write(&written[1])?;
    SvgFile(&svg).write(&written[2])?;
    let members = input.of.members();
    let what = match input.of {
        SuiteOf::Records => String::new(),
        SuiteOf::Pairs(m) => format!(" {} of pairs", m.label()),
    };
    println!(
        "matched{what} over {}-{} s to {}",
        range.min_s, range.max_s, target.label
    );
    for s in &scaling.suite {
        println!(
            "damping {}: suite factor {:.6} (ASCE 7-16 §16.2.3.2: suite mean >= 90 % of the target; controlling period {} s)",
            s.damping, s.scale_factor, s.controlling_period_s
        );
        if s.n_records < ASCE7_16_MIN_RECORDS {
            eprintln!(
                "warning: {} {members} at damping {}: ASCE 7-16 §16.2.2 asks for at least {ASCE7_16_MIN_RECORDS}",
                s.n_records, s.damping
            );
        }
    }
    if let (Some(best), Some(worst)) = (scaling.records.first(), scaling.records.last()) {
        println!(
            "{} {members} scaled: best {} (factor {:.4}, misfit {:.4}), worst {} (factor {:.4}, misfit {:.4})",
            scaling.records.len(),
            best.record,
            best.scale_factor,
            best.misfit_ln_rms,
            worst.record,
            worst.scale_factor,
            worst.misfit_ln_rms
        );
    }
    println!("wrote {}", super::path_list(&written));
    Ok(Outcome::AllGood)
}
