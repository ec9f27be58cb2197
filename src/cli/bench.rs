//! `quakespec bench`: oscillator-steps per second on the fixed synthetic workload
//! (100 records × 8000 samples × 111 periods × 3 dampings unless resized), every backend
//! asked for measured side by side in one run.

use anyhow::Context;
use quakespec::bench::{self, Figure, Workload};
use quakespec::response::cpu::CpuBackend;
use quakespec::response::gpu::{GpuBackend, Precision};
use quakespec::response::reference::ReferenceBackend;
use quakespec::response::{Backend, PeakMode, ResponseOptions};

use super::Outcome;

#[derive(Debug, clap::Args)]
pub struct BenchArgs {
    /// Backends to measure, comma list: reference, cpu, gpu.
    #[arg(long, default_value = "reference,cpu")]
    pub backend: String,
    /// Records in the workload.
    #[arg(long, default_value_t = 100)]
    pub records: usize,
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
    /// it does not have). Oscillator-steps count record steps, not sub-steps.
    #[arg(long, default_value = "peer")]
    pub peaks: String,
}

pub fn run(args: BenchArgs) -> anyhow::Result<Outcome> {
    anyhow::ensure!(
        args.records >= 1 && args.samples >= 2,
        "--records must be >= 1 and --samples >= 2"
    );
    let w = Workload {
        records: args.records,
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
    let modes: Vec<PeakMode> = args
        .peaks
        .split(',')
        .map(|m| m.parse::<PeakMode>().map_err(anyhow::Error::msg))
        .collect::<anyhow::Result<_>>()
        .context("--peaks")?;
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
