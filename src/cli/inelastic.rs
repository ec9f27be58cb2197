//! `quakespec inelastic RECORD... --out DIR`: constant-ductility and constant-strength
//! spectra of yielding oscillators (docs/INELASTIC.md), written as DIR/inelastic.csv. A
//! subcommand of its own rather than options of `compute`: compute's batching, resume and
//! GPU selection are built around the elastic backends. `--backend gpu` runs the systems on
//! the inelastic kernel (shaders/inelastic.wgsl; exact method only).

use std::path::PathBuf;
use std::time::Instant;

use anyhow::Context;
use quakespec::grid::{self, OscillatorGrid};
use quakespec::inelastic::cpu::{self, Parallelism};
use quakespec::inelastic::{Hysteresis, Scan, SpectrumOptions};
use quakespec::output::{InelasticCsv, WholeFile};
use quakespec::response::Method;
use quakespec::response::gpu::{GpuBackend, Precision};
use quakespec::run::collect::read_records;

use super::Outcome;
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
    /// Target ductilities μ >= 1 of the constant-ductility rows, comma list ("" for none).
    #[arg(long, default_value = "1,1.5,2,4,6,8")]
    pub ductility: String,
    /// Strength reduction factors R = f0/fy of the constant-strength rows, comma list.
    #[arg(long, default_value = "")]
    pub strength_reduction: String,
    /// epp (elastic-perfectly-plastic) or bilinear:ALPHA (kinematic hardening, post-yield
    /// stiffness ALPHA·k).
    #[arg(long, default_value = "epp")]
    pub hysteresis: String,
    /// exact (exact within each linear branch, the step split at yield and unloading) or
    /// newmark-average (Newton iterations, sub-stepped; peaks at the sub-steps).
    #[arg(long, default_value = "exact")]
    pub method: Method,
    /// Newmark sub-steps per record step: auto (h <= T/100 and dt/4) or a number.
    #[arg(long, default_value = "auto")]
    pub substeps: String,
    /// Points of the strength scan, log-spaced from f̄y = 1 down to --scan-floor.
    #[arg(long, default_value_t = 61)]
    pub scan_points: usize,
    /// The weakest f̄y the scan reaches (R = 1/floor).
    #[arg(long, default_value_t = 0.01)]
    pub scan_floor: f64,
    /// Where the yielding systems run: cpu (f64, rayon) or gpu (wgpu, shaders/inelastic.wgsl:
    /// the strength scan in one round of dispatches, the bisections in further rounds;
    /// --method exact only).
    #[arg(long, default_value = "cpu", value_parser = ["cpu", "gpu"])]
    pub backend: String,
    /// Precision of the GPU kernel: f32 (everywhere) or f64 (where the adapter has
    /// SHADER_F64).
    #[arg(long, default_value = "f32")]
    pub precision: Precision,
    #[command(flatten)]
    pub read: ReadArgs,
}

/// A comma list of numbers ("" is none).
fn numbers(spec: &str, flag: &str) -> anyhow::Result<Vec<f64>> {
    spec.split(',')
        .map(str::trim)
        .filter(|s| !s.is_empty())
        .map(|s| {
            s.parse::<f64>()
                .with_context(|| format!("{flag}: '{s}' is not a number"))
        })
        .collect()
}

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
    let hysteresis: Hysteresis = args.hysteresis.parse().context("--hysteresis")?;
    let substeps = match args.substeps.trim() {
        "auto" => None,
        s => Some(
            s.parse::<u32>()
                .ok()
                .filter(|&n| n >= 1)
                .with_context(|| format!("--substeps '{s}': use auto or a whole number >= 1"))?,
        ),
    };
    anyhow::ensure!(
        args.scan_points >= 2 && args.scan_floor > 0.0 && args.scan_floor < 1.0,
        "--scan-points must be >= 2 and --scan-floor between 0 and 1 (e.g. 0.01)"
    );
    let opts = SpectrumOptions {
        hysteresis,
        method: args.method,
        substeps,
        scan: Scan {
            points: args.scan_points,
            floor: args.scan_floor,
        },
        ductilities: numbers(&args.ductility, "--ductility")?,
        strength_reductions: numbers(&args.strength_reduction, "--strength-reduction")?,
    };
    opts.validate()?;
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
    let gpu = match args.backend.as_str() {
        "gpu" => Some(GpuBackend::new(args.precision).context("--backend gpu")?),
        _ => None,
    };
    let t = Instant::now();
    let spectra = match &gpu {
        Some(g) => g.inelastic_spectra(&records, &grid, &opts)?,
        None => cpu::compute(&records, &grid, &opts, Parallelism::Rayon)?,
    };
    let backend = match &gpu {
        Some(g) => format!("gpu {}", g.precision()),
        None => "cpu".to_string(),
    };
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
        "{} records x {} oscillators, {hysteresis}, {}, {backend}: {steps} system-steps in {seconds:.2} s ({:.3e}/s); {flagged} points with several solutions (the largest strength reported)",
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
