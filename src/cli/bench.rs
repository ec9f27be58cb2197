//! `quakespec bench`: oscillator-steps per second on the fixed synthetic workload
//! (100 records × 8000 samples × 111 periods × 3 dampings unless resized), every backend
//! asked for measured side by side in one run. `--pairs`: pair-oscillator-steps per second
//! of the pair engine instead (`bench::PairWorkload`).

use anyhow::Context;
use quakespec::bench::{self, Figure, Workload};
use quakespec::response::cpu::CpuBackend;
use quakespec::response::gpu::{GpuBackend, Precision};
use quakespec::response::pairs::reference::PairReferenceBackend;
use quakespec::response::pairs::{Angles, PairBackend};
use quakespec::response::reference::ReferenceBackend;
use quakespec::response::{Backend, PeakMode, ResponseOptions};

use super::Outcome;

#[derive(Debug, clap::Args)]
pub struct BenchArgs {
    /// Backends to measure, comma list: reference, cpu, gpu.
    #[arg(long, default_value = "reference,cpu")]
    pub backend: String,
    /// Records in the workload (default 100; 1000 with --rha; 8 with --inelastic).
    #[arg(long)]
    pub records: Option<usize>,
    /// Samples per record.
    #[arg(long, default_value_t = 8000)]
    pub samples: usize,
    /// GPU precision: f32 or f64.
    #[arg(long, default_value = "f32")]
    pub precision: Precision,
    /// Timed runs per backend; the best is reported.
    #[arg(long, default_value_t = 3)]
    pub repeats: usize,
    /// Peak readings to time, comma list: peer, samples, exact (the GPU skips exact, which
    /// it does not have). Oscillator-steps count record steps, not sub-steps. Default:
    /// peer (the compute default); with --pairs, samples (the throughput target).
    #[arg(long)]
    pub peaks: Option<String>,
    /// Measure the pair engine (RotD): --records pairs of broadband components, in
    /// pair-oscillator-steps/s (both components of one pair, period and damping advanced
    /// one step). The reference runs on one pair in 50 (at least one): it is slow.
    #[arg(long)]
    pub pairs: bool,
    /// Rotation angles for --pairs.
    #[arg(long, default_value_t = 180)]
    pub angles: u32,
    /// Folder of the bundled records: --pairs measures its 8 horizontal pairs too (real
    /// records, where the angle update is rarer than in stationary noise); "none" skips them.
    #[arg(long, default_value = "data/records")]
    pub pair_records: std::path::PathBuf,
    /// Measure response-history analysis instead: a 20-storey shear building (all 20
    /// modes, 5 % damping) under --records broadband records (default 1000) of --samples
    /// samples, end to end and its parts (integration, superposition), on the CPU.
    #[arg(long, conflicts_with = "pairs")]
    pub rha: bool,
    /// Storeys of the --rha building.
    #[arg(long, default_value_t = 20, requires = "rha")]
    pub storeys: usize,
    /// Measure inelastic spectra instead (constant ductility 1, 1.5, 2, 4, 6, 8 by the
    /// exact-branch integrator, EPP unless --hysteresis), in system-steps/s (one strength
    /// of one oscillator advanced one record step) on --records records (default here 8)
    /// × 10 periods 0.1–5 s at 5 %: the reference (serial), cpu (rayon) and gpu (the
    /// inelastic kernel at --precision, the whole search timed) side by side.
    #[arg(long)]
    pub inelastic: bool,
    /// Hysteresis for --inelastic: epp or bilinear:ALPHA.
    #[arg(long, default_value = "epp")]
    pub hysteresis: String,
}

/// The peak readings of --peaks, or `default` where it is not given.
fn modes(args: &BenchArgs, default: &str) -> anyhow::Result<Vec<PeakMode>> {
    args.peaks
        .as_deref()
        .unwrap_or(default)
        .split(',')
        .map(|m| m.trim().parse::<PeakMode>().map_err(anyhow::Error::msg))
        .collect::<anyhow::Result<_>>()
        .context("--peaks")
}

pub fn run(args: BenchArgs) -> anyhow::Result<Outcome> {
    anyhow::ensure!(
        args.records.is_none_or(|r| r >= 1) && args.samples >= 2,
        "--records must be >= 1 and --samples >= 2"
    );
    if args.rha {
        return run_rha(&args);
    }
    if args.pairs {
        return run_pairs(&args);
    }
    if args.inelastic {
        return run_inelastic(&args);
    }
    let w = Workload {
        records: args.records.unwrap_or(100),
        samples: args.samples,
        ..Workload::default()
    };
    let records = w.records();
    let grid = w.grid();
    println!(
        "workload: {} records x {} samples x {} periods x {} dampings",
        w.records,
        w.samples,
        grid.periods_s.len(),
        grid.dampings.len()
    );
    let modes = modes(&args, "peer")?;
    let mut figures: Vec<(Figure, String)> = Vec::new();
    for name in args.backend.split(',').map(str::trim) {
        let gpu = match name {
            "gpu" => Some(GpuBackend::new(args.precision).context("--backend gpu")?),
            _ => None,
        };
        let backend: &dyn Backend = match (name, &gpu) {
            ("reference", _) => &ReferenceBackend,
            ("cpu", _) => &CpuBackend,
            (_, Some(g)) => g,
            (other, None) => {
                anyhow::bail!("--backend '{other}': measure reference, cpu or gpu")
            }
        };
        for &peaks in &modes {
            let opts = ResponseOptions {
                peaks,
                ..Default::default()
            };
            let desc = format!("{}, --peaks {peaks}", backend.describe());
            if let Some(gpu) = &gpu {
                if peaks == PeakMode::Exact {
                    println!("gpu: --peaks exact skipped (the CPU's)");
                    continue;
                }
                let g = bench::bench_gpu_with(gpu, &records, &grid, &opts, args.repeats)?;
                println!(
                    "adapter: {} ({}, {})",
                    g.adapter.name, g.adapter.device_type, g.adapter.backend
                );
                let [end_to_end, dispatch] = g.figures();
                figures.push((end_to_end, format!("{desc}, upload + dispatch + readback")));
                figures.push((dispatch, format!("{desc}, dispatch only")));
                continue;
            }
            figures.push((
                bench::time_backend_with(name, backend, &records, &grid, &opts, args.repeats)?,
                desc,
            ));
        }
    }
    for (f, desc) in &figures {
        println!(
            "{:<10} {:>10.3e} oscillator-steps/s  ({} steps in {:.4} s)  {desc}",
            f.label,
            f.steps_per_s(),
            f.oscillator_steps,
            f.seconds
        );
    }
    for (i, &peaks) in modes.iter().enumerate() {
        // Figures are pushed backend by backend, mode by mode: pick this mode's.
        let of = |label: &str| {
            figures
                .iter()
                .filter(|(f, _)| f.label == label)
                .nth(i)
                .map(|(f, _)| f.steps_per_s())
        };
        if let (Some(r), Some(c)) = (of("reference"), of("cpu")) {
            println!("cpu / reference, --peaks {peaks}: {:.1}x", c / r);
        }
    }
    Ok(Outcome::AllGood)
}

/// `quakespec bench --rha`: the response-history workload on each of --backend (cpu, gpu).
fn run_rha(args: &BenchArgs) -> anyhow::Result<Outcome> {
    use quakespec::structure::rha::{CpuHistories, HistoryBackend};
    anyhow::ensure!(args.storeys >= 1, "--storeys must be >= 1");
    let w = bench::RhaWorkload {
        storeys: args.storeys,
        records: args.records.unwrap_or(1000),
        samples: args.samples,
        ..bench::RhaWorkload::default()
    };
    let structure = w.structure();
    let t1 = quakespec::structure::Modes::solve(&structure)?.modes[0].period_s;
    let records = w.records();
    println!(
        "rha workload: {} ({} modes, T1 = {t1:.3} s, 5 % damping), {} records x {} samples at {} s",
        structure.name, w.storeys, w.records, w.samples, w.dt_s
    );
    // The CPU history path is the reference's own arithmetic: `reference` adds nothing.
    let mut gpu = None;
    for name in args.backend.split(',').map(str::trim) {
        let backend: &dyn HistoryBackend = match name {
            "cpu" => &CpuHistories,
            "gpu" => gpu.insert(GpuBackend::new(args.precision).context("--backend gpu")?),
            "reference" => continue,
            other => anyhow::bail!("--backend {other}: bench --rha runs cpu and gpu"),
        };
        let f = bench::time_rha(&structure, &records, backend, args.repeats)?;
        println!(
            "end to end {:.3} s: model {:.4} s, integration {:.3} s ({} oscillators, {:.3e} oscillator-steps/s), superposition and peaks {:.3} s  ({}, best of {})",
            f.end_to_end_s,
            f.model_s,
            f.integration_s,
            f.oscillators,
            f.oscillator_steps as f64 / f.integration_s.max(1e-9),
            f.superposition_s,
            backend.describe(),
            args.repeats.max(1)
        );
    }
    Ok(Outcome::AllGood)
}

/// `quakespec bench --pairs`: the synthetic pair workload, then the bundled real pairs.
fn run_pairs(args: &BenchArgs) -> anyhow::Result<Outcome> {
    let w = bench::PairWorkload {
        pairs: args.records.unwrap_or(100),
        samples: args.samples,
        ..bench::PairWorkload::default()
    };
    let grid = w.grid();
    let angles = Angles { n: args.angles };
    for peaks in modes(args, "samples")? {
        run_pairs_with(args, &w, &grid, angles, peaks)?;
    }
    Ok(Outcome::AllGood)
}

/// The pair workload, then the bundled real pairs, with peaks read at `peaks`.
fn run_pairs_with(
    args: &BenchArgs,
    w: &bench::PairWorkload,
    grid: &quakespec::grid::OscillatorGrid,
    angles: Angles,
    peaks: PeakMode,
) -> anyhow::Result<()> {
    println!(
        "pair workload: {} pairs x {} samples x {} periods x {} dampings, {} angles, peaks read at {}",
        w.pairs,
        w.samples,
        grid.periods_s.len(),
        grid.dampings.len(),
        angles.n,
        peaks
    );
    time_pairs(args, &w.pairs(), grid, angles, peaks, 50)?;
    if args.pair_records.as_os_str() != "none" {
        let real = bench::sample_pairs(&args.pair_records)
            .context("reading the bundled sample pairs (give --pair-records none to skip them)")?;
        println!(
            "real pairs: the {} bundled sample pairs ({} samples in all), same grid and angles",
            real.len(),
            real.iter().map(|p| p.npts()).sum::<usize>()
        );
        time_pairs(args, &real, grid, angles, peaks, real.len())?;
    }
    Ok(())
}

/// Every backend of --backend on `pairs`, side by side; the reference on one pair in
/// `reference_one_in` (at least one): it is slow.
fn time_pairs(
    args: &BenchArgs,
    pairs: &[quakespec::response::pairs::PairInput],
    grid: &quakespec::grid::OscillatorGrid,
    angles: Angles,
    peaks: PeakMode,
    reference_one_in: usize,
) -> anyhow::Result<()> {
    let mut figures: Vec<(Figure, String)> = Vec::new();
    for name in args.backend.split(',').map(str::trim) {
        let gpu;
        let (backend, subset): (&dyn PairBackend, usize) = match name {
            "reference" => (
                &PairReferenceBackend,
                pairs.len().div_ceil(reference_one_in),
            ),
            "cpu" => (&CpuBackend, pairs.len()),
            "gpu" => {
                gpu = GpuBackend::new(args.precision).context("--backend gpu")?;
                println!("adapter: {}", gpu.adapter());
                (&gpu, pairs.len())
            }
            other => {
                anyhow::bail!("--backend '{other}' with --pairs: measure reference, cpu or gpu")
            }
        };
        let f = bench::time_pair_backend(
            name,
            backend,
            &pairs[..subset],
            grid,
            peaks,
            angles,
            args.repeats,
        )?;
        figures.push((f, backend.describe()));
    }
    for (f, desc) in &figures {
        println!(
            "{:<10} {:>10.3e} pair-oscillator-steps/s  ({} steps in {:.4} s)  {desc}",
            f.label,
            f.steps_per_s(),
            f.oscillator_steps,
            f.seconds
        );
    }
    if let (Some(r), Some(c)) = (
        figures.iter().find(|(f, _)| f.label == "reference"),
        figures.iter().find(|(f, _)| f.label == "cpu"),
    ) {
        println!(
            "cpu / reference: {:.1}x",
            c.0.steps_per_s() / r.0.steps_per_s()
        );
    }
    if let (Some(c), Some(g)) = (
        figures.iter().find(|(f, _)| f.label == "cpu"),
        figures.iter().find(|(f, _)| f.label == "gpu"),
    ) {
        println!("gpu / cpu: {:.2}x", g.0.steps_per_s() / c.0.steps_per_s());
    }
    if figures.iter().any(|(f, _)| f.label == "cpu") && peaks != PeakMode::Exact {
        let opts = quakespec::response::ResponseOptions {
            peaks,
            ..Default::default()
        };
        let h = quakespec::response::pairs::cpu::hit_counts(pairs, grid, &opts, angles)?;
        let pct = |k: u64| 100.0 * k as f64 / h.lane_steps.max(1) as f64;
        println!(
            "cpu angle update at {:.2} % of {} lane-steps (outside the screen's ellipse); a peak raised at {:.2} %",
            pct(h.updates),
            h.lane_steps,
            pct(h.raises)
        );
        println!(
            "cpu screen refitted at {:.3} % of the lane-steps",
            pct(h.fits)
        );
    }
    Ok(())
}

/// `quakespec bench --inelastic`: the reference (one thread) and the rayon CPU backend on
/// the same records and oscillators; both count the system-steps their searches ran.
fn run_inelastic(args: &BenchArgs) -> anyhow::Result<Outcome> {
    use quakespec::inelastic::cpu::Parallelism;
    use quakespec::inelastic::{Hysteresis, Scan, SpectrumOptions};
    let hysteresis: Hysteresis = args.hysteresis.parse()?;
    // --records defaults to 100 for the elastic bench; the search runs ~100 strengths an
    // oscillator, so the inelastic bench takes 8 unless told otherwise.
    let n = args.records.unwrap_or(8);
    let records: Vec<_> = (0..n)
        .map(|i| bench::broadband_record(&format!("bench{i}"), args.samples, 0.01, i as u64))
        .collect();
    let grid = bench::inelastic_grid();
    let opts = SpectrumOptions {
        hysteresis,
        method: quakespec::response::Method::Exact,
        substeps: None,
        scan: Scan::default(),
        ductilities: vec![1.0, 1.5, 2.0, 4.0, 6.0, 8.0],
        strength_reductions: vec![],
    };
    println!(
        "inelastic workload: {n} records x {} samples x {} periods x 5 % damping, {hysteresis}, targets 1,1.5,2,4,6,8",
        args.samples,
        grid.periods_s.len()
    );
    let mut figures = Vec::new();
    for name in args.backend.split(',').map(str::trim) {
        let (par, desc) = match name {
            "reference" => (Parallelism::Serial, "reference (f64, serial, one thread)"),
            "cpu" => (Parallelism::Rayon, "cpu (f64, rayon)"),
            "gpu" => {
                let gpu = GpuBackend::new(args.precision).context("--backend gpu")?;
                let desc = format!(
                    "{} (dispatch rounds, upload and readback)",
                    Backend::describe(&gpu)
                );
                let f = bench::time_inelastic_gpu(&gpu, &records, &grid, &opts, args.repeats)?;
                println!(
                    "{:<10} {:>10.3e} system-steps/s  ({} steps in {:.4} s)  {desc}",
                    f.label,
                    f.steps_per_s(),
                    f.oscillator_steps,
                    f.seconds
                );
                figures.push(f);
                continue;
            }
            other => anyhow::bail!("--backend '{other}': measure reference, cpu or gpu"),
        };
        let f = bench::time_inelastic(name, &records, &grid, &opts, par, args.repeats)?;
        println!(
            "{:<10} {:>10.3e} system-steps/s  ({} steps in {:.4} s)  {desc}",
            f.label,
            f.steps_per_s(),
            f.oscillator_steps,
            f.seconds
        );
        figures.push(f);
    }
    let of = |l: &str| {
        figures
            .iter()
            .find(|f| f.label == l)
            .map(|f| f.steps_per_s())
    };
    if let (Some(r), Some(c)) = (of("reference"), of("cpu")) {
        println!("cpu / reference: {:.1}x", c / r);
    }
    if let (Some(c), Some(g)) = (of("cpu"), of("gpu")) {
        println!("gpu / cpu: {:.2}x", g / c);
    }
    Ok(Outcome::AllGood)
}
