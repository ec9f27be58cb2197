//! `quakespec compute`: records in, spectra files out.
//!
//! Steps: collect the input files -> read them in batches on a reader thread (parsing the
//! next batch while the backend integrates this one) -> integrate the batch -> spectra ->
//! write `spectra.csv`, `records/<stem>.csv`, `records.csv` (and plots under `plots/`)
//! -> one summary line.

use std::collections::HashMap;
use std::io::IsTerminal;
use std::path::PathBuf;
use std::sync::mpsc;
use std::time::Instant;

use anyhow::Context;
use quakespec::grid::{self, OscillatorGrid};
use quakespec::output::{
    RecordCsv, RecordFile, RecordPlotFiles, RecordsCsvWriter, RunLayout, SpectraCsvWriter,
    SpectrumRows, SuiteCsv, SvgFile, TripartiteCsv, WholeFile,
};
use quakespec::plot::{self, Axes, PlotFormat, PlotOptions, RecordLabel, SuiteCurves};
use quakespec::record::{self, FileOutcome, Format, ReadOptions, Record};
use quakespec::response::gpu::Precision;
use quakespec::response::{
    self, AutoBackend, Backend, BackendChoice, Method, ResponseError, ResponseOptions, Substeps,
};
use quakespec::spectra;
use quakespec::stats::SuiteAccumulator;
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
    #[arg(long, default_value = "nga-west2", allow_hyphen_values = true)]
    pub periods: String,
    /// Damping ratios, comma list (0.05 = 5 % of critical).
    #[arg(long, default_value = "0.05", allow_hyphen_values = true)]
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
    unrecognized: Vec<PathBuf>,
}

pub fn run(args: ComputeArgs) -> anyhow::Result<Outcome> {
    let grid = OscillatorGrid::new(
        grid::parse_periods(&args.periods).context("--periods")?,
        grid::parse_dampings(&args.damping).context("--damping")?,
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
    let backend = AutoBackend::select(args.backend, args.precision, args.method)
        .with_context(|| format!("--backend {}", args.backend))?;
    let files: Vec<PathBuf> = record::expand_inputs(&args.inputs, std::slice::from_ref(&args.out))
        .files
        .into_iter()
        .map(|f| f.path)
        .collect();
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

    let layout = RunLayout::new(&args.out);
    let mut spectra_out = SpectraCsvWriter::create(&layout.spectra_csv(), args.length_unit)?;
    let mut records_out = RecordsCsvWriter::create(&layout.records_csv(), args.length_unit)?;
    let mut suite = args
        .suite
        .then(|| (SuiteAccumulator::new(args.length_unit), SuiteCurves::new()));
    let mut seen_ids = HashMap::new();
    let (mut done, mut failed, mut steps) = (0_usize, 0_usize, 0_u64);
    for batch in batches {
        for f in &batch.failures {
            progress.suspend(|| eprintln!("error: {f} (record skipped)"));
            failed += 1;
        }
        for p in &batch.unrecognized {
            progress.suspend(|| {
                eprintln!(
                    "skipped: {}: no reader recognizes this file (use --format to force one)",
                    p.display()
                )
            });
        }
        let mut records = batch.records;
        for r in &mut records {
            r.id = record::make_ids_unique(&mut seen_ids, &r.id);
        }
        let computed = backend.compute_batch(&records, &grid, &opts)?;
        if let Some(f) = &computed.fallback {
            progress.suspend(|| eprintln!("warning: {f}"));
        }
        let results = computed.peaks;
        // Spectra, per-record files and plots are independent per record and cost more than
        // the integration on a GPU: build them in parallel, then append the tidy files in
        // record order.
        type Done = (SpectrumRows, Option<Vec<spectra::SpectrumPoint>>);
        let written: Vec<(&Record, Result<Done, ResponseError>)> = records
            .par_iter()
            .zip(results)
            .map(|(r, res)| -> anyhow::Result<_> {
                let Ok(peaks) = res else {
                    return Ok((r, Err(res.unwrap_err())));
                };
                let points = spectra::from_peaks(&grid, &peaks);
                let rows = SpectrumRows::new(&points, args.length_unit);
                RecordCsv(&rows).write(&layout.record_file(&r.id, RecordFile::SpectraCsv))?;
                if let Some(plots) = plot::record_plots(&RecordLabel::from(r), &points, &plot_opts)?
                {
                    let tripartite = TripartiteCsv {
                        points: &points,
                        unit: args.length_unit,
                    };
                    RecordPlotFiles {
                        plots: &plots,
                        tripartite,
                    }
                    .write(&layout, &r.id)?;
                }
                Ok((r, Ok((rows, args.suite.then_some(points)))))
            })
            .collect::<anyhow::Result<_>>()?;
        for (r, res) in written {
            match res {
                Ok((rows, points)) => {
                    spectra_out.write_rows(&r.id, &rows)?;
                    if let (Some((acc, curves)), Some(points)) = (&mut suite, points) {
                        acc.add_record(&r.id, &points)?;
                        curves.add_record(&points);
                    }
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
    if let Some((acc, curves)) = suite
        && done > 0
    {
        let stats = acc.finish()?;
        SuiteCsv(&stats).write(&layout.suite_csv())?;
        SvgFile(&plot::suite_svg(&curves, &stats, "Suite", None)).write(&layout.suite_svg())?;
    }
    let secs = started.elapsed().as_secs_f64();
    eprintln!(
        "{done} records done, {failed} failed; {steps} oscillator-steps in {secs:.3} s = {:.3e} oscillator-steps/s; backend {} ({})",
        steps as f64 / secs.max(1e-9),
        backend.describe(),
        backend.reason()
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

/// Read files on a separate thread, a batch at a time, so parsing overlaps integration and
/// at most two batches of records are in memory at once (the channel holds one).
fn spawn_reader(files: Vec<PathBuf>, opts: ReadOptions, batch: usize) -> mpsc::IntoIter<Batch> {
    let (tx, rx) = mpsc::sync_channel::<Batch>(1);
    std::thread::spawn(move || {
        for chunk in files.chunks(batch) {
            // Parse the files of a batch in parallel (rayon keeps file order), so parsing keeps
            // up with a GPU that integrates a batch in milliseconds.
            let outcomes: Vec<(&PathBuf, FileOutcome)> = chunk
                .par_iter()
                .map(|p| (p, record::read_file(p, &opts)))
                .collect();
            let mut b = Batch {
                records: Vec::new(),
                failures: Vec::new(),
                unrecognized: Vec::new(),
            };
            for (path, outcome) in outcomes {
                match outcome {
                    FileOutcome::Records(rs) => b.records.extend(rs),
                    FileOutcome::NotRecord { .. } => b.unrecognized.push(path.clone()),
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
