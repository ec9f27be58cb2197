//! `quakespec inelastic RECORD... --out DIR`: constant-ductility and constant-strength
//! spectra of yielding oscillators (docs/INELASTIC.md), written as DIR/inelastic.csv, a
//! plot per record (DIR/plots/<stem>.inelastic.svg) and, with two records or more, their
//! suite statistics beside Newmark–Hall's R–μ–T relation (DIR/inelastic_suite.csv and
//! .svg). `compute --ductility/--strength-reduction` writes the same inelastic.csv as a
//! stage of a batch run (resume, shards); this command reads its records at once and adds
//! the plots and the suite. The two share their options ([`super::inelastic_args`]).
//! `--backend gpu` runs the systems on the inelastic kernel (shaders/inelastic.wgsl; exact
//! method only).

use std::path::PathBuf;
use std::time::Instant;

use anyhow::Context;
use quakespec::grid::{self, OscillatorGrid};
use quakespec::inelastic::cpu::{self, Parallelism};
use quakespec::inelastic::history::record_histories;
use quakespec::inelastic::suite::{
    InelasticSuite, TcChoice, inelastic_suite, suite_ground_motion, tc_for,
};
use quakespec::output::image::write_image;
use quakespec::output::{
    InelasticCsv, InelasticHistoryCsv, InelasticSuiteCsv, RunLayout, WholeFile,
};
use quakespec::plot::inelastic::{inelastic_suite_svg, record_inelastic_svg};
use quakespec::plot::{Image, PlotFormat, RecordLabel};
use quakespec::response::Method;
use quakespec::response::gpu::{GpuBackend, Precision};
use quakespec::run::collect::read_records;
use quakespec::units::LengthUnit;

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
    /// Length unit of the uy_<L> and um_<L> columns: m, cm, mm, in, ft.
    #[arg(long, default_value = "m")]
    pub length_unit: LengthUnit,
    /// Plots: svg, png, both or none (a plot per record; the suite's with 2+ records).
    #[arg(long, default_value = "svg")]
    pub plots: PlotFormat,
    /// Tc (s) of the Newmark–Hall R–μ–T relation the suite is plotted beside (> 1/8 s).
    /// Default: the Tc of the Newmark–Hall elastic design spectrum (median factors, at
    /// each damping) for the suite's geometric-mean PGA and PGV.
    #[arg(long)]
    pub tc: Option<f64>,
    /// Where the yielding systems run: cpu (f64, rayon) or gpu (wgpu, shaders/inelastic.wgsl:
    /// the strength scan in one round of dispatches, the bisections in further rounds;
    /// --method exact only).
    #[arg(long, default_value = "cpu", value_parser = ["cpu", "gpu"])]
    pub backend: String,
    /// Precision of the GPU kernel: f32 (everywhere) or f64 (where the adapter has
    /// SHADER_F64).
    #[arg(long, default_value = "f32")]
    pub precision: Precision,
    /// Also write DIR/histories/<stem>.csv per record: the response history (u, running
    /// peak |u|, yield excursions, hysteretic energy at every sample) of every system the
    /// spectra report, each strength found and each R. A row per system and sample: meant
    /// for a few periods (--method exact only).
    #[arg(long)]
    pub histories: bool,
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
    if args.histories && args.method != Method::Exact {
        anyhow::bail!(
            "--histories traces the exact-branch integrator only: use --method exact (not {})",
            args.method
        );
    }
    if let Some(t) = args.tc {
        // Refused before the (slow) search, not after it.
        tc_for(TcChoice::Given(t), f64::NAN).context("--tc")?;
    }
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
    let layout = RunLayout::new(&args.out);
    let path = layout.inelastic_csv();
    InelasticCsv {
        hysteresis,
        length_unit: args.length_unit,
        spectra: &spectra,
    }
    .write(&path)
    .context("writing inelastic.csv")?;
    let mut written = vec![path];
    let has_ductility = !opts.ductilities.is_empty();
    if has_ductility && args.plots != PlotFormat::None {
        for (rec, s) in records.iter().zip(&spectra) {
            let image = Image::render(
                record_inelastic_svg(&RecordLabel::from(rec), s, hysteresis),
                args.plots,
            )?;
            written.extend(write_image(
                &image,
                layout.inelastic_record_plot(&rec.id, "svg"),
                layout.inelastic_record_plot(&rec.id, "png"),
            )?);
        }
    }
    if args.histories {
        for (rec, s) in records.iter().zip(&spectra) {
            let histories = record_histories(s, hysteresis, rec.dt_s, &rec.accel_mps2);
            let path = layout.inelastic_history_csv(&rec.id);
            InelasticHistoryCsv {
                record_id: &rec.id,
                hysteresis,
                dt_s: rec.dt_s,
                length_unit: args.length_unit,
                histories: &histories,
            }
            .write(&path)
            .with_context(|| format!("writing {}", path.display()))?;
            written.push(path);
        }
    }
    if has_ductility && records.len() >= 2 {
        let mut suite = inelastic_suite(hysteresis, &spectra);
        let choice = match args.tc {
            Some(t) => Some(TcChoice::Given(t)),
            None => suite_ground_motion(&records)
                .map(|(pga_g, pgv_mps)| TcChoice::GroundMotion { pga_g, pgv_mps }),
        };
        attach_tc(&mut suite, &grid.dampings, choice)?;
        let csv = layout.inelastic_suite_csv();
        InelasticSuiteCsv(&suite)
            .write(&csv)
            .context("writing inelastic_suite.csv")?;
        written.push(csv);
        if args.plots != PlotFormat::None {
            let image = Image::render(inelastic_suite_svg(&suite), args.plots)?;
            written.extend(write_image(
                &image,
                layout.inelastic_suite_plot("svg"),
                layout.inelastic_suite_plot("png"),
            )?);
        }
    }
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
    for p in &written {
        println!("written {}", p.display());
    }
    // An earlier run's suite and record plots that this run did not write again (fewer
    // records, no targets, another --plots) would read as this run's.
    for p in layout.inelastic_extras()? {
        if !written.contains(&p) {
            std::fs::remove_file(&p).with_context(|| format!("removing {}", p.display()))?;
            println!("removed {} (an earlier run's)", p.display());
        }
    }
    Ok(if failed > 0 {
        Outcome::SomeFailed
    } else {
        Outcome::AllGood
    })
}

/// Tc of the Newmark–Hall comparison at each of `dampings`, from `choice` (None: the
/// records are all zeros), into `suite`, each printed; a ground motion's Tc that a damping
/// cannot have is a note, a given one a usage error (`--tc`).
pub(super) fn attach_tc(
    suite: &mut InelasticSuite,
    dampings: &[f64],
    choice: Option<TcChoice>,
) -> anyhow::Result<()> {
    if let Some(TcChoice::GroundMotion { pga_g, pgv_mps }) = choice {
        println!(
            "suite median PGA {pga_g:.4} g, PGV {pgv_mps:.4} m/s (Tc of the Newmark-Hall spectrum, median factors)"
        );
    }
    for &d in dampings {
        match choice.map(|c| tc_for(c, d)) {
            Some(Ok(tc)) => {
                println!("Newmark-Hall R-mu-T at {d}: Tc = {tc:.4} s");
                suite.newmark_hall_tc_s.push((d, tc));
            }
            Some(Err(e)) if matches!(choice, Some(TcChoice::Given(_))) => {
                return Err(e).context("--tc");
            }
            Some(Err(e)) => {
                eprintln!("note: damping {d}: no Newmark-Hall R-mu-T comparison: {e}")
            }
            None => eprintln!("note: the records are all zeros: no Tc for Newmark-Hall"),
        }
    }
    Ok(())
}
