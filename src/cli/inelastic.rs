//! `quakespec inelastic RECORD... --out DIR`: constant-ductility and constant-strength
//! spectra of yielding oscillators (docs/INELASTIC.md), written as DIR/inelastic.csv.
//! `compute --ductility/--strength-reduction` writes the same file as a stage of a batch
//! run (resume, shards); this command reads its records at once and writes that file
//! alone. The two share their options ([`super::inelastic_args`]).

use std::path::PathBuf;
use std::time::Instant;

use anyhow::Context;
use quakespec::grid::{self, OscillatorGrid};
use quakespec::inelastic::cpu::{self, Parallelism};
use quakespec::output::{InelasticCsv, WholeFile};
use quakespec::response::Method;
use quakespec::run::collect::read_records;

use super::Outcome;
use super::inelastic_args::InelasticOptionArgs;
use super::read_args::ReadArgs;

#[derive(Debug, clap::Args)]
pub struct InelasticArgs {
    /// Record files or directories (walked recursively).
    #[arg(required = true)]
    pub inputs: Vec<PathBuf>,
    /// Output directory (inelastic.csv is written there).
    #[arg(long)]
    pub out: PathBuf,
    /// Periods (> 0): log:MIN:MAX:COUNT, a comma list, @FILE, or nga-west2 (its 0 s, PGA,
    /// left out: a rigid system never yields).
    #[arg(long, default_value = "log:0.05:5:30", allow_hyphen_values = true)]
    pub periods: String,
    /// Damping ratios on the initial stiffness, comma list.
    #[arg(long, default_value = "0.05", allow_hyphen_values = true)]
    pub damping: String,
    #[command(flatten)]
    pub spectra: InelasticOptionArgs,
    /// exact (exact within each linear branch, the step split at yield and unloading) or
    /// newmark-average (Newton iterations, sub-stepped; peaks at the sub-steps).
    #[arg(long, default_value = "exact")]
    pub method: Method,
    /// Newmark sub-steps per record step: auto (h <= T/100 and dt/4) or a number.
    #[arg(long, default_value = "auto")]
    pub substeps: String,
    #[command(flatten)]
    pub read: ReadArgs,
}

/// `--ductility` when not given.
const DEFAULT_DUCTILITIES: &str = "1,1.5,2,4,6,8";

pub fn run(args: InelasticArgs) -> anyhow::Result<Outcome> {
    let mut periods = grid::parse_periods(&args.periods).context("--periods")?;
    if args.periods.trim().eq_ignore_ascii_case("nga-west2") {
        periods.retain(|&t| t > 0.0);
    }
    let grid = OscillatorGrid::new(
        periods,
        grid::parse_dampings(&args.damping).context("--damping")?,
    )
    .context("--periods/--damping")?;
    let substeps = match args.substeps.trim() {
        "auto" => None,
        s => Some(
            s.parse::<u32>()
                .ok()
                .filter(|&n| n >= 1)
                .with_context(|| format!("--substeps '{s}': use auto or a whole number >= 1"))?,
        ),
    };
    let opts = args
        .spectra
        .options(args.method, substeps, DEFAULT_DUCTILITIES)?;
    let hysteresis = opts.hysteresis;
    let read_opts = args.read.options()?;
    // Read as compute and rha read (the same folders, archives and unique ids).
    let collected = read_records(&args.inputs, std::slice::from_ref(&args.out), &read_opts);
    for n in &collected.notes {
        eprintln!("note: {n}");
    }
    for (_, message) in &collected.failures {
        eprintln!("error: {message}");
    }
    let failed = collected.failures.len();
    let records = collected.records;
    if records.is_empty() {
        eprintln!("no records found in the inputs: nothing computed");
        return Ok(if failed > 0 {
            Outcome::SomeFailed
        } else {
            Outcome::NothingComputed
        });
    }
    let t = Instant::now();
    let spectra = cpu::compute(&records, &grid, &opts, Parallelism::Rayon)?;
    let seconds = t.elapsed().as_secs_f64();
    let steps: u64 = spectra.iter().map(|r| r.system_steps()).sum();
    let path = args.out.join("inelastic.csv");
    InelasticCsv {
        hysteresis,
        spectra: &spectra,
    }
    .write(&path)
    .context("writing inelastic.csv")?;
    let flagged: usize = spectra
        .iter()
        .flat_map(|r| &r.oscillators)
        .flat_map(|o| &o.ductility)
        .filter(|p| p.multiple_solutions)
        .count();
    println!(
        "{} records x {} oscillators, {hysteresis}, {}: {steps} system-steps in {seconds:.2} s ({:.3e}/s); {flagged} points with several solutions (the largest strength reported)",
        records.len(),
        grid.len(),
        args.method,
        steps as f64 / seconds.max(1e-9)
    );
    println!("written to {}", path.display());
    Ok(if failed > 0 {
        Outcome::SomeFailed
    } else {
        Outcome::AllGood
    })
}
