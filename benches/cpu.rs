//! Oscillator-steps per second of the serial reference and the fast CPU backend on the
//! standard synthetic workload (100 records × 8000 samples × 111 periods × 3 dampings;
//! the reference on a tenth of the records, it is slow). Throughput is in oscillator-steps.

use criterion::{Criterion, Throughput, criterion_group, criterion_main};
use quakespec::bench::Workload;
use quakespec::response::reference::ReferenceBackend;
use quakespec::response::{self, Backend, ResponseOptions, cpu::CpuBackend};

fn bench_cpu(c: &mut Criterion) {
    let full = Workload::default();
    let grid = full.grid();
    let opts = ResponseOptions::default();
    let mut group = c.benchmark_group("cpu");
    group.sample_size(10);

    let records = full.records();
    group.throughput(Throughput::Elements(response::oscillator_steps(
        &records, &grid, 0.0,
    )));
    group.bench_function("fast_100x8000x111x3", |b| {
        b.iter(|| CpuBackend.compute(&records, &grid, &opts).unwrap())
    });

    let small = Workload {
        records: 10,
        ..full
    }
    .records();
    group.throughput(Throughput::Elements(response::oscillator_steps(
        &small, &grid, 0.0,
    )));
    group.bench_function("reference_10x8000x111x3", |b| {
        b.iter(|| ReferenceBackend.compute(&small, &grid, &opts).unwrap())
    });
    group.finish();
}

criterion_group!(benches, bench_cpu);
criterion_main!(benches);
