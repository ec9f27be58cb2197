//! `quakespec suite SPECTRA_CSV --out DIR [--target TARGET_CSV]`: statistics of a suite
//! of records' spectra (suite.csv) and their plot (suite.svg).

use std::path::PathBuf;

use quakespec::design::target;
use quakespec::output::spectra_csv;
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
    let written = stats::write_suite(&table, &args.out, target.as_ref())?;
    println!(
        "{} records, {} damping ratio(s): wrote {}",
        stats::rows_by_record(&table).len(),
        table.dampings().len(),
        super::path_list(&written)
    );
    Ok(Outcome::AllGood)
}
