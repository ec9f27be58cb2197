//! `quakespec compute`: records in, spectra files out. The steps are the library's
//! ([`quakespec::run::execute`]); here the options become a run, its events become lines on
//! stderr, and its report the summary line and the exit code.

use std::io::IsTerminal;
use std::path::PathBuf;

use anyhow::Context;
use quakespec::grid::{self, OscillatorGrid};
use quakespec::inelastic::SpectrumOptions;
use quakespec::inelastic::cpu::Parallelism;
use quakespec::pairs::PairSpec;
use quakespec::plot::{Axes, PlotFormat, PlotOptions};
use quakespec::response::gpu::Precision;
use quakespec::response::pairs::Angles;
use quakespec::response::pipeline::BatchBounds;
use quakespec::response::{
    AutoBackend, BackendChoice, Method, PeakMode, ResponseOptions, Substeps,
};
use quakespec::run::interrupt::{self, Interrupt};
use quakespec::run::pairs::PairsConfig;
use quakespec::run::shard::Shard;
use quakespec::run::{self, RunConfig, RunEvent, RunReport};
use quakespec::units::LengthUnit;

use super::Outcome;
use super::inelastic_args::InelasticOptionArgs;
use super::read_args::ReadArgs;

#[derive(Debug, clap::Args)]
pub struct ComputeArgs {
    /// Record files or directories (walked recursively).
    #[arg(required = true)]
    pub inputs: Vec<PathBuf>,
    /// Output directory.
    #[arg(long)]
    pub out: PathBuf,
    /// Periods: nga-west2 (111 periods, 0.01-20 s), log:MIN:MAX:COUNT, a comma list, or @FILE.
    /// Period 0 means PGA.
    #[arg(long, default_value = "nga-west2", allow_hyphen_values = true)]
    pub periods: String,
    /// Damping ratios, comma list (0.05 = 5 % of critical).
    #[arg(long, default_value = "0.05", allow_hyphen_values = true)]
    pub damping: String,
    /// Backend: auto (a hardware GPU when one is found, else the CPU), gpu, or cpu. The
    /// inelastic spectra (--ductility, --strength-reduction) run on the GPU with gpu only.
    #[arg(long, default_value = "auto")]
    pub backend: BackendChoice,
    /// GPU arithmetic: f32 (increment form, ~1e-5 of f64) or f64 (needs SHADER_F64).
    #[arg(long, default_value = "f32")]
    pub precision: Precision,
    /// Integration method: exact, newmark-average, newmark-linear.
    #[arg(long, default_value = "exact")]
    pub method: Method,
    /// Newmark sub-steps per record step: auto (at least 100 per oscillator period and 4 per sample) or a number.
    #[arg(long, default_value = "auto")]
    pub substeps: String,
    /// Where peaks are read: peer (PEER NGA-West2's sub-steps, ns = floor(10 dt/T - 0.01) + 1
    /// per step: the flatfiles' values), samples (at the record's samples only), or exact
    /// (the continuous-time maximum inside each step; CPU only).
    #[arg(long, default_value = "peer")]
    pub peaks: PeakMode,
    /// Length unit of the SD/SV/PSV/PGV/PGD columns: m, cm, mm, in, ft.
    #[arg(long, default_value = "m")]
    pub length_unit: LengthUnit,
    /// Free-vibration tail (zero input) after the record, seconds. Default 0: peaks over the
    /// record length only (PEER's convention).
    #[arg(long, default_value_t = 0.0, allow_negative_numbers = true)]
    pub tail: f64,
    #[command(flatten)]
    pub read: ReadArgs,
    /// Per-record plots in plots/: <record>.tripartite.svg, <record>.spectra.svg,
    /// <record>.tripartite.csv. png writes PNGs instead of SVGs, both writes both, none writes
    /// no plot files.
    #[arg(long, default_value = "svg")]
    pub plots: PlotFormat,
    /// Axes of <record>.spectra.svg: log or linear.
    #[arg(long, default_value = "log")]
    pub axes: Axes,
    /// Also write suite statistics of the records computed (suite.csv, suite.svg), as
    /// `quakespec suite` would.
    #[arg(long)]
    pub suite: bool,
    /// Horizontal pairs for RotD00/50/100 and GMRotI50 (rotd.csv, pairs.csv): auto (the two
    /// horizontals of one station and event, as the files say), none, or a CSV file
    /// `pair,h1,h2` naming record ids or file paths.
    #[arg(long, default_value = "auto")]
    pub pairs: PairSpec,
    /// Rotation angles over 180° for the pairs' RotD measures (180: 0..179° at 1°); even,
    /// so that GMRotI50 finds every angle's partner 90° away.
    #[arg(long, default_value_t = 180)]
    pub angles: u32,
    /// GMRotI50's penalty is taken over the periods up to this, s (Boore et al. 2006: 10 s).
    #[arg(long, default_value_t = 10.0)]
    pub gmroti_tmax: f64,
    /// Inelastic spectra (inelastic.csv) of every record, as `quakespec inelastic` writes
    /// them, when --ductility or --strength-reduction is given: on the CPU, at the periods
    /// above but 0, with --method exact or newmark-average (and --substeps).
    #[command(flatten)]
    pub inelastic: InelasticOptionArgs,
    /// Files per batch handed to the backend (a batch also closes at 256 MiB of files).
    /// (1024 records of 8000 samples and 333 oscillators fill an H100's 270,000 threads and
    /// take 65 MB of samples; two batches are in memory at once.)
    #[arg(long, default_value_t = 1024)]
    pub batch: usize,
    /// Compute only shard I of N (0 <= I < N): input k when k mod N = I, for job arrays
    /// (I = SLURM_ARRAY_TASK_ID). Join the shards' folders with `quakespec merge`.
    #[arg(long)]
    pub shard: Option<Shard>,
    /// Continue the run in --out that was interrupted: records it finished are carried
    /// over, not recomputed; refused when the options differ. Starts afresh when --out holds
    /// no run.
    #[arg(long)]
    pub resume: bool,
}

/// Bytes of files per batch: with two batches in memory and f64 samples about as large as
/// their text, a few hundred MB whatever the files.
const BATCH_BYTES: u64 = 256 << 20;

/// The most rotation angles `--angles` takes (0.05° steps).
const MAX_ANGLES: u32 = 3600;

/// Not-a-record lines printed before the rest are only counted (problems.csv lists all).
const NOT_RECORD_LINES: usize = 20;

pub fn run(args: ComputeArgs) -> anyhow::Result<Outcome> {
    let cfg = config(&args)?;
    let backend = AutoBackend::select(args.backend, args.precision, args.method, args.peaks)
        .with_context(|| format!("--backend {}", args.backend))?;
    let interrupt = Interrupt::install().context("cannot install the Ctrl-C handler")?;
    let progress = progress_bar();
    let mut not_records = 0;
    let report = run::execute(&cfg, &backend, &interrupt, &mut |e| match e {
        RunEvent::Failed { message, .. } => {
            progress.suspend(|| eprintln!("error: {message} (skipped)"))
        }
        RunEvent::NotRecord { source, reason } => {
            not_records += 1;
            if not_records <= NOT_RECORD_LINES {
                progress.suspend(|| eprintln!("not a record: {source}: {reason}"));
            } else if not_records == NOT_RECORD_LINES + 1 {
                progress
                    .suspend(|| eprintln!("not a record: more files; problems.csv lists them all"));
            }
        }
        RunEvent::Note(n) => progress.suspend(|| eprintln!("note: {n}")),
        RunEvent::Warning(w) => progress.suspend(|| eprintln!("warning: {w}")),
        RunEvent::Progress { done, total } => {
            progress.set_length(total as u64);
            progress.set_position(done as u64);
        }
    })
    .with_context(|| format!("compute --out {}", args.out.display()))?;
    progress.finish_and_clear();
    eprintln!("{}", summary(&report, args.peaks));
    Ok(outcome(&report, cfg.shard.count))
}

/// The options, checked, as a run.
fn config(args: &ComputeArgs) -> anyhow::Result<RunConfig> {
    let grid = OscillatorGrid::new(
        grid::parse_periods(&args.periods).context("--periods")?,
        grid::parse_dampings(&args.damping).context("--damping")?,
    )?;
    anyhow::ensure!(args.batch >= 1, "--batch 0: give at least 1 file per batch");
    anyhow::ensure!(
        args.angles >= 2 && args.angles.is_multiple_of(2) && args.angles <= MAX_ANGLES,
        "--angles {}: give an even number of rotation angles from 2 to {MAX_ANGLES} (180 is 1° steps)",
        args.angles
    );
    anyhow::ensure!(
        args.gmroti_tmax.is_finite() && args.gmroti_tmax > 0.0,
        "--gmroti-tmax {}: give the longest period of GMRotI50's penalty in seconds, > 0 (default 10)",
        args.gmroti_tmax
    );
    let response = response_options(args)?;
    Ok(RunConfig {
        inelastic: inelastic_options(args, &response, &grid)?,
        inputs: args.inputs.clone(),
        out: args.out.clone(),
        grid,
        response,
        read: args.read.options()?,
        length_unit: args.length_unit,
        plots: PlotOptions {
            format: args.plots,
            axes: args.axes,
            length_unit: args.length_unit,
        },
        suite: args.suite,
        pairs: PairsConfig {
            spec: args.pairs.clone(),
            angles: Angles { n: args.angles },
            gmroti_tmax_s: args.gmroti_tmax,
        },
        shard: args.shard.unwrap_or(Shard::WHOLE),
        resume: args.resume,
        batch: BatchBounds {
            items: args.batch,
            weight: BATCH_BYTES,
        },
    })
}

/// The inelastic stage's options, when a target list is given; its other options given
/// without one are refused rather than ignored.
fn inelastic_options(
    args: &ComputeArgs,
    response: &ResponseOptions,
    grid: &OscillatorGrid,
) -> anyhow::Result<Option<SpectrumOptions>> {
    let a = &args.inelastic;
    if !a.targets_given() {
        let stray = a.tuning_given();
        anyhow::ensure!(
            stray.is_empty(),
            "{} only tune the inelastic spectra: give --ductility or --strength-reduction too",
            stray.join(", ")
        );
        return Ok(None);
    }
    anyhow::ensure!(
        args.method != Method::NewmarkLinear,
        "--method newmark-linear has no inelastic integrator (the yielding oscillator is \
         integrated exactly within each linear branch, or by Newmark's average acceleration \
         with Newton iterations): give --method exact or newmark-average with --ductility \
         or --strength-reduction"
    );
    let substeps = match response.substeps {
        Substeps::Auto => None,
        Substeps::Fixed(n) => Some(n),
    };
    let opts = a.options(args.method, substeps, "")?;
    anyhow::ensure!(
        !(opts.ductilities.is_empty() && opts.strength_reductions.is_empty()),
        "--ductility/--strength-reduction give no target: give at least one (e.g. --ductility 2,4), or neither for no inelastic spectra"
    );
    let grid = quakespec::run::inelastic::inelastic_grid(grid).context("--periods")?;
    // The library's own checks of the grid (dampings in [0, 1)), before any work.
    quakespec::inelastic::cpu::compute(&[], &grid, &opts, Parallelism::Serial)
        .context("--damping")?;
    Ok(Some(opts))
}

/// The closing line: what was done, how fast, on what, and where peaks were read.
fn summary(r: &RunReport, peaks: PeakMode) -> String {
    let carried = if r.carried_over > 0 {
        format!(
            " ({} computed, {} carried over from the interrupted run)",
            r.computed, r.carried_over
        )
    } else {
        String::new()
    };
    let stopped = match r.interrupted {
        Some(sig) => format!(
            "interrupted by {}: the records above are written, the rest are not (finish with --resume); ",
            interrupt::signal_name(sig)
        ),
        None => String::new(),
    };
    let p = &r.pairs;
    let pairs = if p.computed + p.carried_over + p.failed + p.unpaired.len() > 0 {
        format!(
            "; {} pairs ({} failed, {} records unpaired)",
            p.computed + p.carried_over,
            p.failed,
            p.unpaired.len()
        )
    } else {
        String::new()
    };
    let inelastic = if r.inelastic_system_steps > 0 {
        format!(
            "; inelastic spectra ({}): {} system-steps in {:.3} s = {:.3e}/s",
            r.inelastic_backend,
            r.inelastic_system_steps,
            r.inelastic_seconds,
            r.inelastic_system_steps as f64 / r.inelastic_seconds.max(1e-9)
        )
    } else {
        String::new()
    };
    format!(
        "{stopped}{} records done{carried}, {} failed, {} not records{pairs}{inelastic}; {} oscillator-steps in {:.3} s = {:.3e} oscillator-steps/s; peaks read: {}; backend {} ({})",
        r.records(),
        r.failed,
        r.not_records,
        r.oscillator_steps,
        r.seconds,
        r.oscillator_steps as f64 / r.seconds.max(1e-9),
        peaks_read(peaks),
        r.backend,
        r.backend_reason
    )
}

/// Exit codes: 130/143 interrupted, 1 some inputs failed, 2 no record computed (nothing in
/// the inputs was a record), 0 all good.
/// (A shard can hold no record of the run's: its outputs are still complete.)
fn outcome(r: &RunReport, shard_count: usize) -> Outcome {
    if let Some(sig) = r.interrupted {
        Outcome::Interrupted(interrupt::exit_code(sig))
    } else if r.failed > 0 {
        Outcome::SomeFailed
    } else if r.records() == 0 && shard_count == 1 {
        eprintln!("error: no records in the inputs given");
        Outcome::NothingComputed
    } else {
        Outcome::AllGood
    }
}

fn response_options(args: &ComputeArgs) -> anyhow::Result<ResponseOptions> {
    anyhow::ensure!(
        args.tail.is_finite() && args.tail >= 0.0,
        "--tail {}: give the free-vibration tail in seconds, >= 0",
        args.tail
    );
    let substeps = match args.substeps.trim() {
        "auto" => Substeps::Auto,
        n => Substeps::Fixed(
            n.parse::<u32>()
                .ok()
                .filter(|&n| n >= 1)
                .with_context(|| format!("--substeps '{n}': give auto or a whole number >= 1"))?,
        ),
    };
    Ok(ResponseOptions {
        method: args.method,
        tail_s: args.tail,
        substeps,
        peaks: args.peaks,
    })
}

/// The summary line's words for where peaks were read.
fn peaks_read(peaks: PeakMode) -> &'static str {
    match peaks {
        PeakMode::Peer => "peer (PEER NGA-West2's sub-steps)",
        PeakMode::Samples => "samples (at the record's samples)",
        PeakMode::Exact => "exact (continuous-time maximum)",
    }
}

fn progress_bar() -> indicatif::ProgressBar {
    if std::io::stderr().is_terminal() {
        let pb = indicatif::ProgressBar::new(0);
        pb.set_style(
            indicatif::ProgressStyle::with_template(
                "{bar:40} {pos}/{len} inputs {elapsed_precise} eta {eta}",
            )
            .expect("static template"),
        );
        pb
    } else {
        indicatif::ProgressBar::hidden()
    }
}
