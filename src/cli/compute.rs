//! `quakespec compute`: records in, spectra files out.
//!
//! Steps: collect the input files -> read them in batches on a reader thread (parsing the
//! next batch while the backend integrates this one) -> integrate the batch -> spectra ->
//! write `spectra.csv`, `<record>.csv`, `records.csv` (and plots) -> one summary line.

use std::collections::HashMap;
use std::io::IsTerminal;
use std::path::PathBuf;
use std::sync::mpsc;
use std::time::Instant;

use anyhow::Context;
use quakespec::grid::{self, OscillatorGrid};
use quakespec::output::{records_csv::RecordsWriter, spectra_csv};
use quakespec::plot::{self, Axes, PlotFormat, PlotOptions, RecordLabel};
use quakespec::record::{self, FileOutcome, Format, InputFile, NotRecord, ReadOptions, Record};
use quakespec::response::gpu::{self, GpuBackend, Precision};
use quakespec::response::{
    self, Backend, Method, ResponseError, ResponseOptions, Substeps, cpu::CpuBackend,
};
use quakespec::spectra;
use quakespec::units::{AccelUnit, LengthUnit};
use rayon::prelude::*;

use super::Outcome;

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
    #[arg(long, default_value = "nga-west2")]
    pub periods: String,
    /// Damping ratios, comma list (0.05 = 5 % of critical).
    #[arg(long, default_value = "0.05")]
    pub damping: String,
    /// Backend: auto (a hardware GPU when one is found, else the CPU), gpu, or cpu.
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
    /// Length unit of the SD/SV/PSV/PGV/PGD columns: m, cm, mm, in, ft.
    #[arg(long, default_value = "m")]
    pub length_unit: LengthUnit,
    /// Free-vibration tail (zero input) after the record, seconds. Default 0: peaks over the
    /// record length only (PEER's convention).
    #[arg(long, default_value_t = 0.0, allow_negative_numbers = true)]
    pub tail: f64,
    /// Skip format sniffing: peer-at2, cosmos-v2, csmip-v2, smc, knet, text2, text1.
    #[arg(long)]
    pub format: Option<Format>,
    /// Time step (s) of single-column text files.
    #[arg(long, allow_negative_numbers = true)]
    pub dt: Option<f64>,
    /// Units of text files whose header does not state them: g, gal (cm/s2), m/s2, ...
    #[arg(long)]
    pub units: Option<AccelUnit>,
    /// Per-record plots: <record>.tripartite.svg, <record>.spectra.svg, <record>.tripartite.csv.
    /// png writes PNGs instead of SVGs, both writes both, none writes no plot files.
    #[arg(long, default_value = "svg")]
    pub plots: PlotFormat,
    /// Axes of <record>.spectra.svg: log or linear.
    #[arg(long, default_value = "log")]
    pub axes: Axes,
    /// Also write suite statistics of the records computed (suite.csv, suite.svg), as
    /// `quakespec suite` would.
    #[arg(long)]
    pub suite: bool,
    /// Records per batch handed to the backend.
    /// (1024 records of 8000 samples and 333 oscillators fill an H100's 270,000 threads and
    /// take 65 MB of samples; two batches are in memory at once.)
    #[arg(long, default_value_t = 1024)]
    pub batch: usize,
}

/// What the reader thread sends: a batch of records and the files it had to skip.
struct Batch {
    records: Vec<Record>,
    failures: Vec<String>,
    unrecognized: Vec<(PathBuf, NotRecord)>,
}

pub fn run(args: ComputeArgs) -> anyhow::Result<Outcome> {
    let grid = OscillatorGrid::new(
        grid::parse_periods(&args.periods)?,
        grid::parse_dampings(&args.damping)?,
    )?;
    let opts = response_options(&args)?;
    let read_opts = ReadOptions {
        format: args.format,
        dt_s: args.dt,
        units: args.units,
    };
    if let Some(dt) = args.dt {
        anyhow::ensure!(
            dt > 0.0 && dt.is_finite(),
            "--dt {dt}: the time step must be a positive number of seconds"
        );
    }
    let (mut backend, why) = select_backend(args.backend, args.precision, args.method)?;
    let expanded = record::expand_inputs(&args.inputs, std::slice::from_ref(&args.out));
    for n in &expanded.notes {
        eprintln!("note: {n}");
    }
    for e in &expanded.failures {
        eprintln!("error: {e}");
    }
    let input_failures = expanded.failures.len();
    let files = expanded.files;
    anyhow::ensure!(!files.is_empty(), "no files found in the inputs given");
    std::fs::create_dir_all(&args.out)
        .with_context(|| format!("cannot create output directory {}", args.out.display()))?;

    let plot_opts = PlotOptions {
        format: args.plots,
        axes: args.axes,
        length_unit: args.length_unit,
    };
    let started = Instant::now();
    let progress = progress_bar(files.len() as u64);
    let batches = spawn_reader(files, read_opts, args.batch.max(1));

    let mut spectra_out =
        spectra_csv::SpectraWriter::create(&args.out.join("spectra.csv"), args.length_unit)?;
    let mut records_out = RecordsWriter::create(&args.out.join("records.csv"), args.length_unit)?;
    let mut seen_ids = HashMap::new();
    let (mut done, mut failed, mut steps) = (0_usize, input_failures, 0_u64);
    for batch in batches {
        for f in &batch.failures {
            progress.suspend(|| eprintln!("error: {f} (record skipped)"));
            failed += 1;
        }
        for (p, reason) in &batch.unrecognized {
            progress.suspend(|| eprintln!("skipped: {}: {reason}", p.display()));
        }
        let mut records = batch.records;
        for r in &mut records {
            r.id = record::make_ids_unique(&mut seen_ids, &r.id);
        }
        let results = match backend.compute(&records, &grid, &opts) {
            Err(ResponseError::Gpu(e)) if args.backend == BackendChoice::Auto => {
                // A device lost, out of memory or validation error mid-run: finish on the CPU.
                progress.suspend(|| {
                    eprintln!(
                        "warning: GPU failed ({e}); this and the remaining batches go to the CPU"
                    )
                });
                backend = Box::new(CpuBackend);
                backend.compute(&records, &grid, &opts)?
            }
            other => other?,
        };
        // Spectra, per-record files and plots are independent per record and cost more than
        // the integration on a GPU: build them in parallel, then append the tidy files in
        // record order.
        let written: Vec<(&Record, Result<String, ResponseError>)> = records
            .par_iter()
            .zip(results)
            .map(|(r, res)| -> anyhow::Result<_> {
                let Ok(peaks) = res else {
                    return Ok((r, Err(res.unwrap_err())));
                };
                let points = spectra::from_peaks(&grid, &peaks);
                let rows = spectra_csv::value_rows(&points, args.length_unit);
                spectra_csv::write_record_file_rows(
                    &args.out.join(format!("{}.csv", r.id)),
                    &rows,
                    args.length_unit,
                )?;
                plot::write_record_plots(&args.out, &RecordLabel::from(r), &points, &plot_opts)?;
                Ok((r, Ok(rows)))
            })
            .collect::<anyhow::Result<_>>()?;
        for (r, res) in written {
            match res {
                Ok(rows) => {
                    spectra_out.write_value_rows(&r.id, &rows)?;
                    records_out.write_record(r)?;
                    steps +=
                        response::oscillator_steps(std::slice::from_ref(r), &grid, opts.tail_s);
                    done += 1;
                }
                Err(e) => {
                    progress.suspend(|| {
                        eprintln!("error: {}: {e} (record skipped)", r.source.display())
                    });
                    failed += 1;
                }
            }
        }
        progress.inc((records.len() + batch.failures.len() + batch.unrecognized.len()) as u64);
    }
    spectra_out.finish()?;
    records_out.finish()?;
    progress.finish_and_clear();
    if args.suite && done > 0 {
        let table = spectra_csv::read(&args.out.join("spectra.csv"))?;
        quakespec::stats::write_suite(&table, &args.out, None)?;
    }
    let secs = started.elapsed().as_secs_f64();
    eprintln!(
        "{done} records done, {failed} failed; {steps} oscillator-steps in {secs:.3} s = {:.3e} oscillator-steps/s; backend {} ({why})",
        steps as f64 / secs.max(1e-9),
        backend.describe()
    );
    Ok(if failed > 0 {
        Outcome::SomeFailed
    } else {
        Outcome::AllGood
    })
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
    })
}

/// `--backend`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum BackendChoice {
    Auto,
    Gpu,
    Cpu,
}

/// The backend to run, and why it was chosen (for the summary line).
///
/// `auto` takes a hardware GPU (discrete over integrated over virtual) when the exact method
/// is asked for; it keeps the CPU when the only adapter is a software one (lavapipe and the
/// like run the kernel on the CPU, slower than the CPU backend itself), when there is no
/// adapter, or when the GPU cannot start. `gpu` fails with the reason instead.
fn select_backend(
    choice: BackendChoice,
    precision: Precision,
    method: Method,
) -> anyhow::Result<(Box<dyn Backend>, String)> {
    let cpu = |why: String| -> anyhow::Result<(Box<dyn Backend>, String)> {
        Ok((Box::new(CpuBackend), why))
    };
    match choice {
        BackendChoice::Cpu => cpu("asked for".into()),
        BackendChoice::Gpu => {
            anyhow::ensure!(
                method == Method::Exact,
                "--backend gpu runs the exact method only; use --backend cpu (or auto) for {method}"
            );
            let b = GpuBackend::new(precision).context("--backend gpu")?;
            Ok((Box::new(b), "asked for".into()))
        }
        BackendChoice::Auto => {
            if method != Method::Exact {
                return cpu(format!("auto: {method} runs on the CPU"));
            }
            let Some(adapter) = gpu::probe_adapter() else {
                return cpu("auto: no GPU adapter found".into());
            };
            if adapter.device_type == "Cpu" && std::env::var_os(gpu::ADAPTER_ENV).is_none() {
                return cpu(format!(
                    "auto: the only adapter, {}, is a software one, slower than the CPU backend",
                    adapter.name
                ));
            }
            match GpuBackend::new(precision) {
                Ok(b) => Ok((
                    Box::new(b),
                    format!(
                        "auto: found {} adapter {}",
                        adapter.device_type, adapter.name
                    ),
                )),
                Err(e) => cpu(format!("auto: the GPU could not start ({e})")),
            }
        }
    }
}

/// Read files on a separate thread, a batch at a time, so parsing overlaps integration and
/// at most two batches of records are in memory at once (the channel holds one).
fn spawn_reader(files: Vec<InputFile>, opts: ReadOptions, batch: usize) -> mpsc::IntoIter<Batch> {
    let (tx, rx) = mpsc::sync_channel::<Batch>(1);
    std::thread::spawn(move || {
        for chunk in files.chunks(batch) {
            // Parse the files of a batch in parallel (rayon keeps file order), so parsing keeps
            // up with a GPU that integrates a batch in milliseconds.
            let outcomes: Vec<record::SourceOutcome> = chunk
                .par_iter()
                .flat_map_iter(|f| record::read_input(f, &opts))
                .collect();
            let mut b = Batch {
                records: Vec::new(),
                failures: Vec::new(),
                unrecognized: Vec::new(),
            };
            for o in outcomes {
                match o.outcome {
                    FileOutcome::Records(rs) => b.records.extend(rs),
                    FileOutcome::NotRecord { reason } => b.unrecognized.push((o.source, reason)),
                    FileOutcome::Failed(e) => b.failures.push(e.to_string()),
                }
            }
            if tx.send(b).is_err() {
                return;
            }
        }
    });
    rx.into_iter()
}

fn progress_bar(len: u64) -> indicatif::ProgressBar {
    if std::io::stderr().is_terminal() {
        let pb = indicatif::ProgressBar::new(len);
        pb.set_style(
            indicatif::ProgressStyle::with_template(
                "{bar:40} {pos}/{len} files {elapsed_precise} eta {eta}",
            )
            .expect("static template"),
        );
        pb
    } else {
        indicatif::ProgressBar::hidden()
    }
}
