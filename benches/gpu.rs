//! GPU throughput on the standard workload: 100 synthetic records × 8000 samples × the 111
//! NGA-West2 periods × damping 0.02, 0.05, 0.1, in oscillator-steps/s, for
//! (a) upload + dispatch + readback (`compute`) and (b) the dispatches alone.
//!
//! On a software adapter (lavapipe, device type Cpu) the record count drops to 25 so a run
//! takes seconds; `QUAKESPEC_BENCH_RECORDS=N` sets it either way. With no adapter the
//! benchmark says so and measures nothing.

use std::time::Duration;

use criterion::{Criterion, Throughput, criterion_group, criterion_main};
use quakespec::bench::Workload;
use quakespec::response::gpu::{GpuBackend, Precision};
use quakespec::response::{Backend, ResponseOptions, oscillator_steps};

fn gpu(c: &mut Criterion) {
    for precision in [Precision::F32, Precision::F64] {
        let backend = match GpuBackend::new(precision) {
            Ok(b) => b,
            Err(e) => {
                eprintln!("gpu {precision}: not measured: {e}");
                continue;
            }
        };
        let n_records = std::env::var("QUAKESPEC_BENCH_RECORDS")
            .ok()
            .and_then(|v| v.parse().ok())
            .unwrap_or(if backend.adapter().is_software() {
                25
            } else {
                100
            });
        // The same workload as `quakespec bench` and benches/cpu.rs (src/bench.rs).
        let w = Workload {
            records: n_records,
            ..Workload::default()
        };
        let (records, grid) = (w.records(), w.grid());
        let opts = ResponseOptions::default();
        let steps = oscillator_steps(&records, &grid, opts.tail_s);
        eprintln!(
            "gpu {precision} on {}: {n_records} records x 8000 samples x {} oscillators = {steps} oscillator-steps",
            backend.adapter(),
            grid.len()
        );

        let mut group = c.benchmark_group(format!("gpu_{precision}"));
        group.throughput(Throughput::Elements(steps));
        group.sample_size(10);
        group.warm_up_time(Duration::from_secs(1));
        group.measurement_time(Duration::from_secs(5));
        group.bench_function("upload_dispatch_readback", |b| {
            b.iter(|| {
                backend
                    .compute(&records, &grid, &opts)
                    .expect("gpu compute")
            })
        });
        let uploaded = backend.upload(&records, &grid, &opts).expect("upload");
        group.bench_function("dispatch_only", |b| {
            b.iter_custom(|iters| {
                (0..iters)
                    .map(|_| backend.run_uploaded(&uploaded).expect("dispatch"))
                    .sum()
            })
        });
        group.finish();
    }
}

criterion_group!(benches, gpu);
criterion_main!(benches);
