//! Shared test helpers: the sample records, and every backend labelled, so each behaviour
//! test runs on all of them.
#![allow(dead_code)]

use std::path::{Path, PathBuf};

use quakespec::bench::ReferenceBackend;
use quakespec::record::{self, FileOutcome, ReadOptions, Record};
use quakespec::response::Backend;
use quakespec::response::cpu::CpuBackend;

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
        FileOutcome::Unrecognized => panic!("{}: not recognized", p.display()),
        FileOutcome::Failed(e) => panic!("{e}"),
    }
}

/// Every sample record bundled in data/records.
pub fn all_sample_records() -> Vec<Record> {
    let files = record::collect_inputs(&[data("records")]).unwrap();
    files
        .iter()
        .flat_map(|f| match record::read_file(f, &ReadOptions::default()) {
            FileOutcome::Records(r) => r,
            FileOutcome::Unrecognized => vec![],
            FileOutcome::Failed(e) => panic!("{e}"),
        })
        .collect()
}

/// Every backend this machine can run, labelled. The GPU ones join when an adapter exists.
pub fn backends() -> Vec<(&'static str, Box<dyn Backend>)> {
    vec![
        ("reference", Box::new(ReferenceBackend) as Box<dyn Backend>),
        ("cpu", Box::new(CpuBackend)),
    ]
}
