//! Oscillator-steps per second of the serial reference and the fast CPU backend on the
//! standard synthetic workload (100 records × 8000 samples × 111 periods × 3 dampings;
//! the reference on a tenth of the records, it is slow). Throughput is in oscillator-steps.

use criterion::{Criterion, Throughput, criterion_group, criterion_main};
use quakespec::bench::{PairWorkload, Workload};
use quakespec::response::pairs::reference::PairReferenceBackend;
use quakespec::response::pairs::{self, Angles, PairBackend};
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

/// Pair-oscillator-steps per second of the pair engine, 180 angles, peaks at the samples
/// (the target: ≥ 1e9 on the 2-core machine): the fast backend on the default pair
/// workload (20 pairs × 8000 samples × 111 periods × 3 dampings) and the 8 bundled real
/// pairs ([`quakespec::bench::sample_pairs`]), the reference on one pair of each.
fn bench_pairs(c: &mut Criterion) {
    let w = PairWorkload::default();
    let grid = w.grid();
    let angles = Angles::default();
    let opts = ResponseOptions {
        peaks: response::PeakMode::Samples,
        ..Default::default()
    };
    let mut group = c.benchmark_group("pairs");
    group.sample_size(10);
    let all = w.pairs();
    group.throughput(Throughput::Elements(pairs::pair_oscillator_steps(
        &all, &grid, 0.0,
    )));
    group.bench_function("fast_20x8000x111x3_180_angles", |b| {
        b.iter(|| {
            CpuBackend
                .compute_pairs(&all, &grid, &opts, angles)
                .unwrap()
        })
    });
    let one = &all[..1];
    group.throughput(Throughput::Elements(pairs::pair_oscillator_steps(
        one, &grid, 0.0,
    )));
    group.bench_function("reference_1x8000x111x3_180_angles", |b| {
        b.iter(|| {
            PairReferenceBackend
                .compute_pairs(one, &grid, &opts, angles)
                .unwrap()
        })
    });
    // The 8 bundled real pairs: a strong-motion phase, after which peaks rarely grow.
    let real = quakespec::bench::sample_pairs(
        &std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("data/records"),
    )
    .unwrap();
    group.throughput(Throughput::Elements(pairs::pair_oscillator_steps(
        &real, &grid, 0.0,
    )));
    group.bench_function("fast_8_sample_pairs_111x3_180_angles", |b| {
        b.iter(|| {
            CpuBackend
                .compute_pairs(&real, &grid, &opts, angles)
                .unwrap()
        })
    });
    let one = &real[..1];
    group.throughput(Throughput::Elements(pairs::pair_oscillator_steps(
        one, &grid, 0.0,
    )));
    group.bench_function("reference_1_sample_pair_111x3_180_angles", |b| {
        b.iter(|| {
            PairReferenceBackend
                .compute_pairs(one, &grid, &opts, angles)
                .unwrap()
        })
    });
    group.finish();
}

criterion_group!(benches, bench_cpu, bench_pairs);
criterion_main!(benches);
