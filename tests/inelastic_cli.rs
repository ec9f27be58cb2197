//! `quakespec inelastic` end to end on Chopra's El Centro record, and its refusals.

mod common;

use common::{num, qs, read_csv};

use std::path::{Path, PathBuf};

use predicates::prelude::*;
use quakespec::grid::Oscillator;
use quakespec::record::{self, FileOutcome, ReadOptions};
use quakespec::response::{PeakMode, reference};

fn elcentro() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("data/records/csv/elcentro_chopra.csv")
}

/// The file's columns as issue 12 gives them; a row per target and per R; μ = 1 rows have
/// f̄y = 1 and u_m equal to the elastic reference's continuous-time peak (1e-9); R rows
/// have f̄y = 1/R; every constant-ductility row meets its target to 0.1 %, and
/// r_y·fy_norm = 1, ay_g = fy_norm·ω²·u0/g, uy_m = fy_norm·u0 hold on every row.
#[test]
fn elcentro_end_to_end() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("out");
    qs().arg("inelastic")
        .arg(elcentro())
        .args(["--out"])
        .arg(&out)
        .args(["--periods", "0.5,1", "--damping", "0.05"])
        .args(["--ductility", "1,2,4", "--strength-reduction", "0.5,4"])
        .assert()
        .success()
        .stdout(predicate::str::contains(
            "1 records x 2 oscillators, epp, exact",
        ));
    let (header, rows) = read_csv(&out.join("inelastic.csv"));
    assert_eq!(
        header,
        [
            "record",
            "hysteresis",
            "damping",
            "period_s",
            "target_ductility",
            "fy_norm",
            "r_y",
            "ay_g",
            "uy_m",
            "um_m",
            "ductility",
            "multiple_solutions",
            "strength_reduction"
        ]
    );
    assert_eq!(rows.len(), 2 * (3 + 2));
    let rec = match record::read_file(&elcentro(), &ReadOptions::default()) {
        FileOutcome::Records(mut r) => r.remove(0),
        other => panic!("{other:?}"),
    };
    for row in &rows {
        let t = num(&row[3]);
        let u0 = reference::oscillator_peaks(
            Oscillator {
                period_s: t,
                damping: 0.05,
            },
            rec.dt_s,
            &rec.accel_mps2,
            PeakMode::Exact,
        )
        .sd_m;
        let w2 = (2.0 * std::f64::consts::PI / t).powi(2);
        let fy_norm = num(&row[5]);
        assert_eq!(row[1], "epp");
        assert!((num(&row[6]) * fy_norm - 1.0).abs() < 1e-12, "{row:?}");
        assert!(
            (num(&row[7]) - fy_norm * w2 * u0 / 9.80665).abs() < 1e-9 * num(&row[7]),
            "{row:?}"
        );
        assert!((num(&row[8]) - fy_norm * u0).abs() < 1e-9 * u0, "{row:?}");
        if row[12].is_empty() {
            let target = num(&row[4]);
            assert!((num(&row[10]) / target - 1.0).abs() <= 1e-3, "{row:?}");
            if target == 1.0 {
                assert_eq!(fy_norm, 1.0, "{row:?}");
                assert!((num(&row[9]) - u0).abs() < 1e-9 * u0, "{row:?}");
            }
        } else {
            assert!((fy_norm * num(&row[12]) - 1.0).abs() < 1e-12, "{row:?}");
        }
    }
}

#[test]
fn refuses_a_ductility_below_one_and_an_unknown_hysteresis() {
    let dir = tempfile::tempdir().unwrap();
    qs().arg("inelastic")
        .arg(elcentro())
        .arg("--out")
        .arg(dir.path())
        .args(["--ductility", "0.5"])
        .assert()
        .failure()
        .stderr(predicate::str::contains("target ductility 0.5 is below 1"));
    qs().arg("inelastic")
        .arg(elcentro())
        .arg("--out")
        .arg(dir.path())
        .args(["--hysteresis", "trilinear"])
        .assert()
        .failure()
        .stderr(predicate::str::contains("unknown hysteresis 'trilinear'"));
}

/// `--backend gpu` writes the same file as the CPU to the search's tolerance: f̄y to 1e-3
/// (the bisection stops anywhere within 0.1 % of μt; docs/INELASTIC.md, "The GPU kernel").
/// Where this machine has no adapter the GPU run must fail saying so, and the comparison
/// is skipped with a printed reason, unless QUAKESPEC_REQUIRE_GPU=1.
#[test]
fn gpu_backend_writes_the_cpu_spectra() {
    let dir = tempfile::tempdir().unwrap();
    let run = |backend: &str| {
        let out = dir.path().join(backend);
        let a = qs()
            .arg("inelastic")
            .arg(elcentro())
            .args(["--out"])
            .arg(&out)
            .args([
                "--periods",
                "0.5",
                "--ductility",
                "2",
                "--scan-points",
                "11",
            ])
            .args(["--backend", backend, "--precision", "f64"])
            .assert();
        (a, out.join("inelastic.csv"))
    };
    let (cpu, cpu_csv) = run("cpu");
    cpu.success();
    let (gpu, gpu_csv) = run("gpu");
    let o = gpu.get_output().clone();
    if !o.status.success() {
        let err = String::from_utf8_lossy(&o.stderr).to_string();
        let no_adapter = err.contains("no GPU adapter") || err.contains("lacks SHADER_F64");
        assert!(no_adapter, "--backend gpu failed: {err}");
        assert!(!common::gpu_required(), "QUAKESPEC_REQUIRE_GPU=1: {err}");
        eprintln!("skipped: no f64 adapter here ({err})");
        return;
    }
    let (hc, rc) = read_csv(&cpu_csv);
    let (hg, rg) = read_csv(&gpu_csv);
    assert_eq!(hc, hg);
    let col = hc.iter().position(|h| h == "fy_norm").unwrap();
    assert_eq!(rc.len(), rg.len());
    for (c, g) in rc.iter().zip(&rg) {
        let (fc, fg) = (num(&c[col]), num(&g[col]));
        assert!(
            (fg / fc - 1.0).abs() < 1e-3,
            "row {c:?}: f̄y gpu {fg} vs cpu {fc}"
        );
    }
}

/// The GPU kernel integrates the exact branches only: Newmark on it is refused, saying
/// to use the CPU.
#[test]
fn gpu_backend_refuses_newmark() {
    let dir = tempfile::tempdir().unwrap();
    let a = qs()
        .arg("inelastic")
        .arg(elcentro())
        .args(["--out"])
        .arg(dir.path().join("o"))
        .args(["--periods", "0.5", "--ductility", "2"])
        .args(["--backend", "gpu", "--method", "newmark-average"])
        .assert()
        .failure();
    let err = String::from_utf8_lossy(&a.get_output().stderr).to_string();
    assert!(
        err.contains("--backend cpu") || err.contains("no GPU adapter"),
        "{err}"
    );
}
