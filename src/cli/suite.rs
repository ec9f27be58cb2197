//! `quakespec suite SPECTRA_CSV --out DIR [--target TARGET_CSV] [--measure M]`: statistics
//! of a suite of records' spectra (spectra.csv) or of pairs' measures (rotd.csv), in
//! suite.csv, and their plot, suite.svg.

use std::path::PathBuf;

use quakespec::design::target;
use quakespec::output::{RunLayout, SuiteCsv, SvgFile, WholeFile};
use quakespec::plot::{SuiteCurves, suite_svg};
use quakespec::stats::{self, PairMeasure, SuiteOf};

use super::Outcome;

#[derive(Debug, clap::Args)]
pub struct SuiteArgs {
    /// A spectra.csv or a rotd.csv written by `compute` (told apart by the header).
    pub spectra_csv: PathBuf,
    /// Output directory (suite.csv, suite.svg).
    #[arg(long)]
    pub out: PathBuf,
    /// A target spectrum (period_s,psa_g, as `design` writes) to draw with the suite.
    #[arg(long)]
    pub target: Option<PathBuf>,
    /// What to summarize: psa for a spectra.csv (the default; suite.csv has every
    /// column); for a rotd.csv one of rotd00, rotd50 (the default), rotd100, gmroti50, gm.
    #[arg(long)]
    pub measure: Option<String>,
}

pub fn run(args: SuiteArgs) -> anyhow::Result<Outcome> {
    let input = super::input::read(
        &args.spectra_csv,
        args.measure.as_deref(),
        PairMeasure::RotD50,
    )?;
    let target = args.target.as_deref().map(target::read).transpose()?;
    let stats = stats::suite_statistics_of(&input.table, input.of)?;
    let curves = SuiteCurves::from_table(&input.table);
    let layout = RunLayout::new(&args.out);
    let written = [layout.suite_csv(), layout.suite_svg()];
    let title = match input.of {
        SuiteOf::Records => "Suite".to_string(),
        SuiteOf::Pairs(m) => format!("Suite of pairs, {}", m.label()),
    };
    SuiteCsv(&stats).write(&written[0])?;
    SvgFile(&suite_svg(&curves, &stats, &title, target.as_ref())).write(&written[1])?;
    let what = match input.of {
        SuiteOf::Records => String::new(),
        SuiteOf::Pairs(m) => format!(" ({})", m.label()),
    };
    println!(
        "{} {}{what}, {} damping ratio(s): wrote {}",
        curves.n_records(),
        input.of.members(),
        stats.dampings().len(),
        super::path_list(&written)
    );
    Ok(Outcome::AllGood)
}
