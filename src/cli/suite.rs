//! `quakespec suite SPECTRA_CSV --out DIR [--target TARGET_CSV]`: statistics of a suite
//! of records' spectra (suite.csv) and their plot (suite.svg).

use std::path::PathBuf;

use quakespec::design::target;
use quakespec::output::{RunLayout, SuiteCsv, SvgFile, WholeFile, spectra_csv};
use quakespec::plot::{SuiteCurves, suite_svg};
use quakespec::stats;

use super::Outcome;

#[derive(Debug, clap::Args)]
pub struct SuiteArgs {
    /// A spectra.csv written by `compute`.
    pub spectra_csv: PathBuf,
    /// Output directory (suite.csv, suite.svg).
    #[arg(long)]
    pub out: PathBuf,
    /// A target spectrum (period_s,psa_g, as `design` writes) to draw with the suite.
    #[arg(long)]
    pub target: Option<PathBuf>,
}

pub fn run(args: SuiteArgs) -> anyhow::Result<Outcome> {
    let table = spectra_csv::read(&args.spectra_csv)?;
    let target = args.target.as_deref().map(target::read).transpose()?;
    let stats = stats::suite_statistics(&table)?;
    let curves = SuiteCurves::from_table(&table);
    let layout = RunLayout::new(&args.out);
    let written = [layout.suite_csv(), layout.suite_svg()];
    SuiteCsv(&stats).write(&written[0])?;
    SvgFile(&suite_svg(&curves, &stats, "Suite", target.as_ref())).write(&written[1])?;
    println!(
        "{} records, {} damping ratio(s): wrote {}",
        curves.n_records(),
        stats.dampings().len(),
        super::path_list(&written)
    );
    Ok(Outcome::AllGood)
}
