//! Shared test helpers: the sample records, and every backend labelled, so each behaviour
//! test runs on all of them.
#![allow(dead_code)]

use std::path::{Path, PathBuf};

use quakespec::bench::ReferenceBackend;
use quakespec::record::{self, FileOutcome, ReadOptions, Record};
use quakespec::response::Backend;
use quakespec::response::cpu::CpuBackend;
use quakespec::response::gpu::{GpuBackend, Precision};
use std::sync::OnceLock;

pub fn data(path: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("data")
        .join(path)
}

/// Read a bundled sample file; panics with the reader's message if it fails.
pub fn read(path: &str) -> Vec<Record> {
    let p = data(path);
    match record::read_file(&p, &ReadOptions::default()) {
        FileOutcome::Records(r) => r,
        FileOutcome::NotRecord { reason } => panic!("{}: {reason}", p.display()),
        FileOutcome::Failed(e) => panic!("{e}"),
    }
}

/// Every sample record bundled in data/records.
pub fn all_sample_records() -> Vec<Record> {
    let files = record::expand_inputs(&[data("records")], &[]).files;
    files
        .iter()
        .flat_map(
            |f| match record::read_file(&f.path, &ReadOptions::default()) {
                FileOutcome::Records(r) => r,
                FileOutcome::NotRecord { .. } => vec![],
                FileOutcome::Failed(e) => panic!("{e}"),
            },
        )
        .collect()
}

/// A backend under test, with the relative accuracy against f64 that it promises: the
/// f64 CPU paths agree with the reference to rounding; the f32 GPU kernel to 2e-5 (its
/// increment form, numerics.md); the f64 kernel to 1e-11.
pub struct TestBackend {
    pub label: &'static str,
    pub backend: &'static dyn Backend,
    pub rel_tol: f64,
}

/// The GPU backend of `precision`, built once per test binary; `None` (after saying why) when
/// this machine has no adapter for it, unless `QUAKESPEC_REQUIRE_GPU=1` (CI): then a missing
/// adapter fails the test, so CI cannot pass by skipping.
pub fn gpu(precision: Precision) -> Option<&'static GpuBackend> {
    static F32: OnceLock<Option<GpuBackend>> = OnceLock::new();
    static F64: OnceLock<Option<GpuBackend>> = OnceLock::new();
    let cell = match precision {
        Precision::F32 => &F32,
        Precision::F64 => &F64,
    };
    cell.get_or_init(|| match GpuBackend::new(precision) {
        Ok(b) => Some(b),
        Err(e) => {
            if std::env::var("QUAKESPEC_REQUIRE_GPU").as_deref() == Ok("1") {
                panic!(
                    "QUAKESPEC_REQUIRE_GPU=1 but the {precision} GPU backend is unavailable: {e}"
                );
            }
            eprintln!("skipping the {precision} GPU backend: {e}");
            None
        }
    })
    .as_ref()
}

/// Every backend this machine can run, labelled: each behaviour test runs on all of them.
pub fn backends() -> Vec<TestBackend> {
    static REFERENCE: ReferenceBackend = ReferenceBackend;
    static CPU: CpuBackend = CpuBackend;
    let mut v = vec![
        TestBackend {
            label: "reference",
            backend: &REFERENCE,
            rel_tol: 1e-12,
        },
        TestBackend {
            label: "cpu",
            backend: &CPU,
            rel_tol: 1e-12,
        },
    ];
    if let Some(g) = gpu(Precision::F32) {
        v.push(TestBackend {
            label: "gpu-f32",
            backend: g,
            rel_tol: 2e-5,
        });
    }
    if let Some(g) = gpu(Precision::F64) {
        v.push(TestBackend {
            label: "gpu-f64",
            backend: g,
            rel_tol: 1e-11,
        });
    }
    v
}
