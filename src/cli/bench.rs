//! `quakespec bench`: oscillator-steps per second on the fixed synthetic workload
//! (100 records × 8000 samples × 111 periods × 3 dampings unless resized), every backend
//! asked for measured side by side in one run.

use quakespec::bench::{self, Figure, ReferenceBackend, Workload};
use quakespec::response::Backend;
use quakespec::response::cpu::CpuBackend;
use quakespec::response::gpu::{self, Precision};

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
    let mut figures: Vec<(Figure, String)> = Vec::new();
    for name in args.backend.split(',').map(str::trim) {
        match name {
            "reference" => {
                let b = ReferenceBackend;
                figures.push((
                    bench::time_backend(name, &b, &records, &grid, args.repeats)?,
                    b.describe(),
                ));
            }
            "cpu" => {
                let b = CpuBackend;
                figures.push((
                    bench::time_backend(name, &b, &records, &grid, args.repeats)?,
                    b.describe(),
                ));
            }
            "gpu" => {
                let g = gpu::bench_gpu(&records, &grid, args.precision)?;
                let desc = format!(
                    "gpu (wgpu {}, {}, {}, {})",
                    g.adapter.backend, g.adapter.name, g.adapter.device_type, g.precision
                );
                println!(
                    "adapter: {} ({}, {})",
                    g.adapter.name, g.adapter.device_type, g.adapter.backend
                );
                figures.push((
                    Figure {
                        label: "gpu".into(),
                        oscillator_steps: g.oscillator_steps,
                        seconds: g.end_to_end_s,
                    },
                    format!("{desc}, upload + dispatch + readback"),
                ));
                figures.push((
                    Figure {
                        label: "gpu-disp".into(),
                        oscillator_steps: g.oscillator_steps,
                        seconds: g.dispatch_s,
                    },
                    format!("{desc}, dispatch only"),
                ));
            }
            other => anyhow::bail!("--backend '{other}': measure reference, cpu or gpu"),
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
    if let (Some(r), Some(c)) = (
        figures.iter().find(|(f, _)| f.label == "reference"),
        figures.iter().find(|(f, _)| f.label == "cpu"),
    ) {
        println!(
            "cpu / reference: {:.1}x",
            c.0.steps_per_s() / r.0.steps_per_s()
        );
    }
    Ok(Outcome::AllGood)
}
