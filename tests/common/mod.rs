//! Shared test helpers: the sample records, and every backend labelled, so each behaviour
//! test runs on all of them.
#![allow(dead_code)]

pub mod oracles;

use std::path::{Path, PathBuf};

use std::sync::OnceLock;

use quakespec::grid::OscillatorGrid;
use quakespec::record::{self, FileOutcome, ReadOptions, Record};
use quakespec::response::cpu::CpuBackend;
use quakespec::response::gpu::{GpuBackend, GpuError, Precision};
use quakespec::response::pairs::reference::PairReferenceBackend;
use quakespec::response::pairs::{PairBackend, PairInput};
use quakespec::response::reference::ReferenceBackend;
use quakespec::response::{Backend, PeakMode, RecordPeaks, ResponseOptions};

/// The quakespec binary, for CLI tests.
pub fn qs() -> assert_cmd::Command {
    assert_cmd::Command::cargo_bin("quakespec").unwrap()
}

/// A CSV's header and rows, read with the csv crate.
pub fn read_csv(path: &Path) -> (Vec<String>, Vec<Vec<String>>) {
    let mut r = csv::Reader::from_path(path).unwrap();
    let header = r.headers().unwrap().iter().map(String::from).collect();
    let rows = r
        .records()
        .map(|rec| rec.unwrap().iter().map(String::from).collect())
        .collect();
    (header, rows)
}

/// A CSV field as a number; panics naming it.
pub fn num(s: &str) -> f64 {
    s.parse()
        .unwrap_or_else(|_| panic!("'{s}' is not a number"))
}

pub fn data(path: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("data")
        .join(path)
}

/// The records of one file, `None` if no reader recognizes it; panics with the reader's
/// message if it fails.
fn read_path(p: &Path) -> Option<Vec<Record>> {
    match record::read_file(p, &ReadOptions::default()) {
        FileOutcome::Records(r) => Some(r),
        FileOutcome::NotRecord { .. } => None,
        FileOutcome::Failed(e) => panic!("{e}"),
    }
}

/// Read a bundled sample file; panics with the reader's message if it fails.
pub fn read(path: &str) -> Vec<Record> {
    let p = data(path);
    read_path(&p).unwrap_or_else(|| panic!("{}: not recognized", p.display()))
}

/// Every record of the files under `dir` (relative to data/), files no reader recognizes
/// (READMEs) left out.
fn records_under(dir: &str) -> Vec<Record> {
    record::expand_inputs(&[data(dir)], &[])
        .files
        .iter()
        .filter_map(|f| read_path(&f.path))
        .flatten()
        .collect()
}

/// Every sample record bundled in data/records.
pub fn all_sample_records() -> Vec<Record> {
    records_under("records")
}

/// The bundled PEER AT2 records (data/records/peer_at2), read by the crate's reader: a
/// reader regression fails the tests that use them.
pub fn peer_records() -> Vec<Record> {
    let recs = records_under("records/peer_at2");
    assert_eq!(recs.len(), 9, "the 9 bundled AT2 records");
    recs
}

/// A backend under test, with the relative accuracy against f64 that it promises: the
/// f64 CPU paths agree with the reference to rounding; the f32 GPU kernel to 2e-5 (its
/// increment form, docs/NUMERICS.md); the f64 kernel to 1e-11.
pub struct TestBackend {
    pub label: &'static str,
    pub backend: &'static dyn Backend,
    pub rel_tol: f64,
}

/// The GPU backend of `precision`, built once per test binary, or why not.
pub fn gpu_backend(precision: Precision) -> &'static Result<GpuBackend, GpuError> {
    static F32: OnceLock<Result<GpuBackend, GpuError>> = OnceLock::new();
    static F64: OnceLock<Result<GpuBackend, GpuError>> = OnceLock::new();
    let cell = match precision {
        Precision::F32 => &F32,
        Precision::F64 => &F64,
    };
    cell.get_or_init(|| GpuBackend::new(precision))
}

/// The one reason a GPU test may skip: this machine has no adapter for the precision (none
/// at all, or none with SHADER_F64 for f64). A device that does not open or a kernel that
/// does not build is a failure, on every machine.
pub fn no_adapter(e: &GpuError) -> bool {
    matches!(e, GpuError::NoAdapter(_) | GpuError::NoF64 { .. })
}

/// `QUAKESPEC_REQUIRE_GPU=1` (CI): a missing adapter fails the GPU tests, so CI cannot pass
/// by skipping them.
pub fn gpu_required() -> bool {
    std::env::var("QUAKESPEC_REQUIRE_GPU").as_deref() == Ok("1")
}

/// Why a GPU test cannot run here: `Ok(why)` when it may skip (no adapter, and not
/// required), `Err(why)` when it must fail.
pub fn gpu_unavailable(precision: Precision, e: &GpuError) -> Result<String, String> {
    if !no_adapter(e) {
        Err(format!("the {precision} GPU backend failed to start: {e}"))
    } else if gpu_required() {
        Err(format!(
            "QUAKESPEC_REQUIRE_GPU=1 but there is no adapter for the {precision} GPU backend: {e}"
        ))
    } else {
        Ok(format!("no adapter for the {precision} GPU backend: {e}"))
    }
}

/// The GPU backend of `precision` for a test that also runs without it: `None` (after saying
/// why) when this machine has no adapter for it; a panic for any other error, and for no
/// adapter under `QUAKESPEC_REQUIRE_GPU=1`.
pub fn gpu(precision: Precision) -> Option<&'static GpuBackend> {
    match gpu_backend(precision) {
        Ok(b) => Some(b),
        Err(e) => match gpu_unavailable(precision, e) {
            Ok(why) => {
                eprintln!("skipping the {precision} GPU backend: {why}");
                None
            }
            Err(why) => panic!("{why}"),
        },
    }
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

/// One record's peaks on every backend of [`backends`] that reads peaks as `opts` asks,
/// each with its backend: the GPU backends are left out for `--peaks exact`, which they
/// refuse (tests/gpu.rs checks that they do).
pub fn peaks_on_every_backend(
    record: &Record,
    grid: &OscillatorGrid,
    opts: &ResponseOptions,
) -> Vec<(TestBackend, RecordPeaks)> {
    backends()
        .into_iter()
        .filter(|b| !(opts.peaks == PeakMode::Exact && b.label.starts_with("gpu")))
        .map(|b| {
            let peaks = b
                .backend
                .compute_one(record, grid, opts)
                .unwrap_or_else(|e| panic!("[{}] {}: {e}", b.label, record.id));
            (b, peaks)
        })
        .collect()
}

/// A pair backend under test, with the agreement with the pair reference it promises
/// (relative to each oscillator's largest peak over angles, `pairs::compare_peaks`).
pub struct TestPairBackend {
    pub label: &'static str,
    pub backend: &'static dyn PairBackend,
    pub rel_tol: f64,
}

/// Every pair backend this machine can run: the reference and the fast CPU backend agree to
/// rounding (FMA's single roundings, ~1e-14 seen).
pub fn pair_backends() -> Vec<TestPairBackend> {
    vec![
        TestPairBackend {
            label: "pair reference",
            backend: &PairReferenceBackend,
            rel_tol: 0.0,
        },
        TestPairBackend {
            label: "cpu",
            backend: &CpuBackend,
            rel_tol: 1e-12,
        },
    ]
}

/// A pair of two bundled one-component files (relative to data/records), cut to their
/// common length; `id` names it.
pub fn pair_of(id: &str, h1: &str, h2: &str) -> PairInput {
    let a = read(&format!("records/{h1}")).remove(0);
    let b = read(&format!("records/{h2}")).remove(0);
    pair_from(id, &a, &b)
}

fn pair_from(id: &str, a: &Record, b: &Record) -> PairInput {
    assert_eq!(a.dt_s, b.dt_s, "{id}: one time step");
    let n = a.npts().min(b.npts());
    PairInput {
        id: id.into(),
        dt_s: a.dt_s,
        h1_mps2: a.accel_mps2[..n].to_vec(),
        h2_mps2: b.accel_mps2[..n].to_vec(),
    }
}

/// Every horizontal pair among the bundled records (by hand: pairing them is another
/// module's job): h1 first as the files name it.
pub fn sample_pairs() -> Vec<PairInput> {
    let mut v = vec![
        pair_of("A-CAT", "smc/A-CAT090.AT2.smc", "smc/A-CAT180.AT2.smc"),
        pair_of(
            "RSN8883_14383980",
            "peer_at2/RSN8883_14383980_13849360.AT2",
            "peer_at2/RSN8883_14383980_13849090.AT2",
        ),
        pair_of(
            "RSN1690_NORTH151_SYL",
            "peer_at2/RSN1690_NORTH151_SYL090-hor1.AT2",
            "peer_at2/RSN1690_NORTH151_SYL360-hor2.AT2",
        ),
        pair_of(
            "RSN6_IMPVALL.I_I-ELC",
            "peer_at2/RSN6_IMPVALL.I_I-ELC180-hor1.AT2",
            "peer_at2/RSN6_IMPVALL.I_I-ELC270-hor2.AT2",
        ),
        pair_of(
            "RSN753_LOMAP_CLS",
            "peer_at2/RSN753_LOMAP_CLS000-hor1.AT2",
            "peer_at2/RSN753_LOMAP_CLS090-hor2.AT2",
        ),
        pair_of(
            "AOM0031801241951",
            "knet/AOM0031801241951.NS",
            "knet/AOM0031801241951.EW",
        ),
        pair_of(
            "AICH040010061330",
            "knet/AICH040010061330.NS2",
            "knet/AICH040010061330.EW2",
        ),
    ];
    let csmip = read("records/csmip_v2/CE58667.V2");
    let horizontal: Vec<&Record> = csmip
        .iter()
        .filter(|r| !r.component.as_deref().unwrap_or("").contains("Up"))
        .collect();
    assert_eq!(horizontal.len(), 2, "CE58667: two horizontal channels");
    v.push(pair_from("CE58667", horizontal[0], horizontal[1]));
    v
}
