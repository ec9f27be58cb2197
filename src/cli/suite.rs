//! `quakespec suite SPECTRA_CSV --out DIR [--target TARGET_CSV] [--measure M]`: statistics
//! of a suite of records' spectra (spectra.csv) or of pairs' measures (rotd.csv), in
//! suite.csv, and their plot, suite.svg. Given a run's inelastic.csv instead (`compute
//! --ductility`, any number of batches, shards merged), the statistics of its
//! constant-ductility spectra beside Newmark–Hall's R–μ–T relation, in
//! inelastic_suite.csv and .svg, as `quakespec inelastic` writes them.

use std::path::{Path, PathBuf};

use anyhow::{Context, bail};
use quakespec::design::target;
use quakespec::inelastic::suite::{TcChoice, inelastic_suite_of_table, suite_ground_motion_of};
use quakespec::output::{InelasticSuiteCsv, RunLayout, SuiteCsv, SvgFile, WholeFile};
use quakespec::output::{inelastic_csv, records_csv};
use quakespec::plot::inelastic::inelastic_suite_svg;
use quakespec::plot::{SuiteCurves, suite_svg};
use quakespec::stats::{self, PairMeasure, SuiteOf};

use super::Outcome;

#[derive(Debug, clap::Args)]
pub struct SuiteArgs {
    /// A spectra.csv, a rotd.csv or an inelastic.csv written by `compute` (told apart by
    /// the header).
    pub spectra_csv: PathBuf,
    /// Output directory (suite.csv, suite.svg; for an inelastic.csv, inelastic_suite.csv
    /// and inelastic_suite.svg).
    #[arg(long)]
    pub out: PathBuf,
    /// A target spectrum (period_s,psa_g, as `design` writes) to draw with the suite.
    #[arg(long)]
    pub target: Option<PathBuf>,
    /// What to summarize: psa for a spectra.csv (the default; suite.csv has every
    /// column); for a rotd.csv one of rotd00, rotd50 (the default), rotd100, gmroti50, gm.
    #[arg(long)]
    pub measure: Option<String>,
    /// For an inelastic.csv: Tc (s) of the Newmark–Hall R–μ–T relation its suite is drawn
    /// beside (> 1/8 s). Default: the Tc of the Newmark–Hall elastic design spectrum
    /// (median factors, at each damping) for the geometric-mean PGA and PGV of the
    /// records.csv beside it (none without one).
    #[arg(long)]
    pub tc: Option<f64>,
}

pub fn run(args: SuiteArgs) -> anyhow::Result<Outcome> {
    if inelastic_csv::is_inelastic_csv(&args.spectra_csv)? {
        return run_inelastic(&args);
    }
    if args.tc.is_some() {
        bail!(
            "{}: --tc is the Newmark–Hall corner for an inelastic.csv's suite; this is a spectra.csv or rotd.csv",
            args.spectra_csv.display()
        );
    }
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

/// The suite of an inelastic.csv's constant-ductility spectra.
fn run_inelastic(args: &SuiteArgs) -> anyhow::Result<Outcome> {
    let path = &args.spectra_csv;
    if args.target.is_some() {
        bail!(
            "{}: --target: a target PSA spectrum goes with a spectra.csv or rotd.csv; an inelastic.csv's suite is drawn beside the Newmark–Hall R–μ–T relation (--tc)",
            path.display()
        );
    }
    if let Some(m) = &args.measure {
        bail!(
            "{}: --measure {m}: an inelastic.csv's suite summarizes both r_y and ay_g (a row each in inelastic_suite.csv); leave --measure out",
            path.display()
        );
    }
    let table = inelastic_csv::read(path)?;
    let mut suite = inelastic_suite_of_table(&table);
    if suite.rows.is_empty() {
        bail!(
            "{}: no constant-ductility rows (a run with --ductility writes them): nothing to summarize",
            path.display()
        );
    }
    let dampings = suite.dampings();
    match args.tc {
        Some(t) => super::inelastic::attach_tc(&mut suite, &dampings, Some(TcChoice::Given(t)))?,
        None => match records_ground_motion(path)? {
            Some(choice) => super::inelastic::attach_tc(&mut suite, &dampings, choice)?,
            None => eprintln!(
                "note: no records.csv beside {}: no Newmark-Hall comparison (give --tc SECONDS)",
                path.display()
            ),
        },
    }
    let layout = RunLayout::new(&args.out);
    let written = [
        layout.inelastic_suite_csv(),
        layout.inelastic_suite_plot("svg"),
    ];
    InelasticSuiteCsv(&suite).write(&written[0])?;
    SvgFile(&inelastic_suite_svg(&suite)).write(&written[1])?;
    println!(
        "{} records, {}, {} damping ratio(s), {} target ductilities: wrote {}",
        suite.records,
        suite.hysteresis,
        dampings.len(),
        suite.targets().len(),
        super::path_list(&written)
    );
    Ok(Outcome::AllGood)
}

/// The Tc choice from the records.csv beside `inelastic_csv` (its records' geometric-mean
/// PGA and PGV; `Some(None)` where they are all zeros), `None` where there is none.
fn records_ground_motion(inelastic_csv: &Path) -> anyhow::Result<Option<Option<TcChoice>>> {
    let path = inelastic_csv.with_file_name("records.csv");
    if !path.is_file() {
        return Ok(None);
    }
    let peaks = records_csv::read_peaks(&path).with_context(|| {
        format!(
            "reading the records' PGA and PGV for the Newmark-Hall Tc (or give --tc): {}",
            path.display()
        )
    })?;
    let (pga, pgv): (Vec<f64>, Vec<f64>) = peaks.iter().map(|p| (p.pga_g, p.pgv_mps)).unzip();
    Ok(Some(suite_ground_motion_of(&pga, &pgv).map(
        |(pga_g, pgv_mps)| TcChoice::GroundMotion { pga_g, pgv_mps },
    )))
}
