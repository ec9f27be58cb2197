//! `quakespec compute` end to end through the binary.

mod common;

use assert_cmd::Command;
use predicates::prelude::*;

fn quakespec() -> Command {
    Command::cargo_bin("quakespec").unwrap()
}

fn lines(path: &std::path::Path) -> Vec<String> {
    std::fs::read_to_string(path)
        .unwrap()
        .lines()
        .map(String::from)
        .collect()
}

#[test]
fn compute_all_sample_records_writes_every_output() {
    let out = tempfile::tempdir().unwrap();
    quakespec()
        .args([
            "compute",
            "--backend",
            "cpu",
            "--damping",
            "0.02,0.05",
            "--suite",
            "--out",
        ])
        .arg(out.path())
        .arg(common::data("records"))
        .assert()
        .success()
        .stderr(
            predicate::str::contains("22 records done, 0 failed")
                .and(predicate::str::contains("oscillator-steps/s")),
        );
    let spectra = lines(&out.path().join("spectra.csv"));
    assert_eq!(
        spectra[0],
        "record,damping,period_s,sd_m,sv_mps,sa_g,psv_mps,psa_g"
    );
    assert_eq!(spectra.len(), 1 + 22 * 2 * 111);
    let records = lines(&out.path().join("records.csv"));
    assert_eq!(
        records[0],
        "record,source,format,component,pair,npts,dt_s,duration_s,pga_g,pgv_mps,pgd_m"
    );
    assert_eq!(records.len(), 23);
    let elc = records
        .iter()
        .find(|l| l.starts_with("RSN6_IMPVALL.I_I-ELC180-hor1,"))
        .unwrap();
    let f: Vec<&str> = elc.split(',').collect();
    assert_eq!(f[4], "RSN6_IMPVALL.I_I-ELC", "the pair column");
    assert_eq!(f[5], "5372");
    assert_eq!(f[6], "0.01");
    assert!(
        (f[8].parse::<f64>().unwrap() - 0.2808).abs() < 5e-5,
        "{elc}"
    );
    // SOURCES.md: PGV 30.93 cm/s by trapezoid integration without baseline correction.
    assert!(
        (f[9].parse::<f64>().unwrap() - 0.3093).abs() < 5e-4,
        "{elc}"
    );
    let per = lines(&out.path().join("records/CE58667_2.csv"));
    assert_eq!(per[0], "damping,period_s,sd_m,sv_mps,sa_g,psv_mps,psa_g");
    assert_eq!(per.len(), 1 + 2 * 111);
    // Default --plots svg: the tripartite and PSA plots and the tripartite coordinates.
    for ext in ["tripartite.svg", "spectra.svg", "tripartite.csv"] {
        assert!(
            out.path().join(format!("plots/CE58667_2.{ext}")).is_file(),
            "{ext}"
        );
    }
    let tri = lines(&out.path().join("plots/CE58667_2.tripartite.csv"));
    assert_eq!(tri[0], "period_s,frequency_hz,damping,psv_mps,sd_m,psa_g");
    // --suite: statistics over the 22 records.
    let suite = lines(&out.path().join("suite.csv"));
    assert_eq!(
        suite[0],
        "damping,period_s,measure,count,mean,geomean,sigma_ln,min,p16,p50,p84,max"
    );
    assert!(
        suite[1..].iter().all(|l| l.split(',').nth(3) == Some("22")),
        "{}",
        suite[1]
    );
    assert!(out.path().join("suite.svg").is_file());
    // No temporary files left behind.
    for e in std::fs::read_dir(out.path()).unwrap() {
        let name = e.unwrap().file_name().to_string_lossy().into_owned();
        assert!(!name.ends_with(".tmp"), "{name}");
    }
}

/// `--length-unit in` scales the length columns by 1/0.0254 and renames them; g columns stay.
#[test]
fn length_unit_inches() {
    let (m, inch) = (tempfile::tempdir().unwrap(), tempfile::tempdir().unwrap());
    let rec = common::data("records/peer_at2/RSN1690_NORTH151_SYL090-hor1.AT2");
    for (dir, unit) in [(&m, "m"), (&inch, "in")] {
        quakespec()
            .args([
                "compute",
                "--periods",
                "0.1,1,3",
                "--length-unit",
                unit,
                "--out",
            ])
            .arg(dir.path())
            .arg(&rec)
            .assert()
            .success();
    }
    let a = lines(&m.path().join("spectra.csv"));
    let b = lines(&inch.path().join("spectra.csv"));
    assert_eq!(
        b[0],
        "record,damping,period_s,sd_in,sv_inps,sa_g,psv_inps,psa_g"
    );
    for (la, lb) in a[1..].iter().zip(&b[1..]) {
        let fa: Vec<f64> = la.split(',').skip(1).map(|x| x.parse().unwrap()).collect();
        let fb: Vec<f64> = lb.split(',').skip(1).map(|x| x.parse().unwrap()).collect();
        for k in [2, 3, 5] {
            assert!((fb[k] * 0.0254 / fa[k] - 1.0).abs() < 1e-14, "{la} / {lb}");
        }
        assert_eq!(fa[4], fb[4]);
        assert_eq!(fa[6], fb[6]);
    }
}

/// A batch with one good record, one truncated record and one unreadable file: the good one is
/// written, the bad one is reported with file and line, and the exit code is 1.
#[test]
fn bad_record_is_reported_and_skipped_with_exit_1() {
    let input = tempfile::tempdir().unwrap();
    let good = common::data("records/peer_at2/RSN1690_NORTH151_SYL090-hor1.AT2");
    std::fs::copy(&good, input.path().join("good.AT2")).unwrap();
    let text = std::fs::read_to_string(&good).unwrap();
    // Truncate: keep the header and 10 data lines of 200.
    let truncated: Vec<&str> = text.lines().take(14).collect();
    std::fs::write(input.path().join("truncated.AT2"), truncated.join("\n")).unwrap();
    let mut bad_value: Vec<String> = text.lines().map(String::from).collect();
    bad_value[20] = "  .1234E-02  abc  .1E-02  .1E-02  .1E-02".into();
    std::fs::write(input.path().join("nonnumeric.AT2"), bad_value.join("\n")).unwrap();
    std::fs::write(input.path().join("notes.bin"), [0u8, 159, 146, 150, 7, 7]).unwrap();
    let out = tempfile::tempdir().unwrap();
    quakespec()
        .args(["compute", "--periods", "0.2,1", "--out"])
        .arg(out.path())
        .arg(input.path())
        .assert()
        .code(1)
        .stderr(
            predicate::str::contains("truncated.AT2")
                .and(predicate::str::contains("nonnumeric.AT2:21"))
                .and(predicate::str::contains("not a record: "))
                .and(predicate::str::contains(
                    "1 records done, 2 failed, 1 not records",
                )),
        );
    let spectra = lines(&out.path().join("spectra.csv"));
    assert_eq!(spectra.len(), 1 + 2);
    assert!(spectra[1].starts_with("good,"));
}

#[test]
fn usage_errors_exit_2() {
    let out = tempfile::tempdir().unwrap();
    let rec = common::data("records/peer_at2/RSN1690_NORTH151_SYL090-hor1.AT2");
    for (args, needle) in [
        (vec!["--periods", "0.1,-1"], "period -1"),
        (vec!["--damping", "abc"], "damping"),
        (vec!["--periods", "log:1:0.1:5"], "MIN < MAX"),
        (vec!["--method", "euler"], "euler"),
        (vec!["--tail", "-3"], "--tail"),
        (vec!["--dt", "0"], "--dt"),
    ] {
        quakespec()
            .arg("compute")
            .args(&args)
            .arg("--out")
            .arg(out.path())
            .arg(&rec)
            .assert()
            .code(2)
            .stderr(predicate::str::contains(needle));
    }
    quakespec().arg("compute").assert().code(2);
    // Nothing was written by the failed runs.
    assert_eq!(std::fs::read_dir(out.path()).unwrap().count(), 0);
}

/// A re-run into the same folder replaces spectra.csv whole.
#[test]
fn rerun_replaces_outputs() {
    let out = tempfile::tempdir().unwrap();
    let rec = common::data("records/peer_at2/RSN1690_NORTH151_SYL090-hor1.AT2");
    quakespec()
        .args(["compute", "--periods", "0.1,0.2,0.3", "--out"])
        .arg(out.path())
        .arg(&rec)
        .assert()
        .success();
    assert_eq!(lines(&out.path().join("spectra.csv")).len(), 4);
    quakespec()
        .args(["compute", "--periods", "0.5", "--out"])
        .arg(out.path())
        .arg(&rec)
        .assert()
        .success();
    assert_eq!(lines(&out.path().join("spectra.csv")).len(), 2);
}

/// Newmark through the CLI: a fixed sub-step count past the linear-acceleration stability
/// limit is refused per record (exit 1, message says why); auto works. Read at the samples:
/// `--peaks peer` raises Newmark's sub-steps to a multiple of PEER's ns (10 at T = 0.02 s,
/// dt = 0.02 s), which would make one sub-step stable.
#[test]
fn newmark_linear_stability_is_enforced() {
    let out = tempfile::tempdir().unwrap();
    let rec = common::data("records/peer_at2/RSN1690_NORTH151_SYL090-hor1.AT2");
    quakespec()
        .args([
            "compute",
            "--method",
            "newmark-linear",
            "--peaks",
            "samples",
            "--substeps",
            "1",
            "--periods",
            "0.02,1",
            "--out",
        ])
        .arg(out.path())
        .arg(&rec)
        .assert()
        .code(1)
        .stderr(predicate::str::contains("unstable"));
    quakespec()
        .args([
            "compute",
            "--method",
            "newmark-linear",
            "--periods",
            "0.02,1",
            "--out",
        ])
        .arg(out.path())
        .arg(&rec)
        .assert()
        .success();
}

/// `--backend gpu` through the CLI: the same files, the same layout, values within the f32
/// kernel's 2e-5 of the CPU's. Skips (printing why) where no adapter exists, unless
/// QUAKESPEC_REQUIRE_GPU=1.
#[test]
fn gpu_backend_end_to_end_matches_cpu_layout() {
    if common::gpu(quakespec::response::gpu::Precision::F32).is_none() {
        return;
    }
    let (cpu, gpu) = (tempfile::tempdir().unwrap(), tempfile::tempdir().unwrap());
    let input = common::data("records/peer_at2");
    for (dir, backend) in [(&cpu, "cpu"), (&gpu, "gpu")] {
        quakespec()
            .args([
                "compute",
                "--backend",
                backend,
                "--damping",
                "0.02,0.05",
                "--out",
            ])
            .arg(dir.path())
            .arg(&input)
            .assert()
            .success()
            .stderr(predicate::str::contains(format!("backend {backend}")));
    }
    let names = |d: &tempfile::TempDir| {
        let mut v: Vec<String> = std::fs::read_dir(d.path())
            .unwrap()
            .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
            .collect();
        v.sort();
        v
    };
    assert_eq!(names(&cpu), names(&gpu));
    let (a, b) = (
        lines(&cpu.path().join("spectra.csv")),
        lines(&gpu.path().join("spectra.csv")),
    );
    assert_eq!(a.len(), b.len());
    assert_eq!(a[0], b[0]);
    for (la, lb) in a[1..].iter().zip(&b[1..]) {
        let fa: Vec<&str> = la.split(',').collect();
        let fb: Vec<&str> = lb.split(',').collect();
        assert_eq!(fa[..3], fb[..3]);
        for k in 3..8 {
            let (x, y): (f64, f64) = (fa[k].parse().unwrap(), fb[k].parse().unwrap());
            assert!(
                (x - y).abs() <= 2e-5 * x.abs(),
                "{} T = {} s, damping {}: column {k} cpu {x} vs gpu {y}",
                fa[0],
                fa[2],
                fa[1]
            );
        }
    }
    assert_eq!(
        lines(&cpu.path().join("records.csv")),
        lines(&gpu.path().join("records.csv"))
    );
}

/// `auto` never picks a software adapter over the CPU backend and says why.
#[test]
fn auto_backend_says_why() {
    let out = tempfile::tempdir().unwrap();
    let assert = quakespec()
        .args(["compute", "--periods", "0.5", "--out"])
        .arg(out.path())
        .arg(common::data(
            "records/peer_at2/RSN1690_NORTH151_SYL090-hor1.AT2",
        ))
        .assert()
        .success();
    let stderr = String::from_utf8(assert.get_output().stderr.clone()).unwrap();
    assert!(stderr.contains("(auto: "), "{stderr}");
    if let Ok(a) = quakespec::response::gpu::probe_adapter()
        && a.device_type == "Cpu"
    {
        assert!(
            stderr.contains("backend cpu") && stderr.contains("software"),
            "{stderr}"
        );
    }
}

/// `--peaks`: the summary line names the reading; run.json records it; `--resume` with
/// another reading is refused naming it; `--backend gpu --peaks exact` is refused before any
/// work, naming the way out. The readings differ where the issue says (T < 10·dt) and
/// agree from T ≥ 10·dt on (ns = 1 there), in spectra.csv itself.
#[test]
fn peaks_option_is_stated_recorded_and_checked() {
    let rec = common::data("records/peer_at2/RSN1690_NORTH151_SYL090-hor1.AT2");
    let run = |peaks: &str, dir: &std::path::Path| {
        quakespec()
            .args([
                "compute",
                "--backend",
                "cpu",
                "--periods",
                "0.03,0.5",
                "--plots",
                "none",
                "--peaks",
                peaks,
                "--out",
            ])
            .arg(dir)
            .arg(&rec)
            .assert()
    };
    let mut psa = Vec::new();
    for (peaks, words) in [
        ("samples", "peaks read: samples"),
        ("peer", "peaks read: peer"),
        ("exact", "peaks read: exact"),
    ] {
        let out = tempfile::tempdir().unwrap();
        run(peaks, out.path())
            .success()
            .stderr(predicate::str::contains(words));
        let json = std::fs::read_to_string(out.path().join("run.json")).unwrap();
        assert!(json.contains(&format!("\"peaks\": \"{peaks}\"")), "{json}");
        let rows = lines(&out.path().join("spectra.csv"));
        let col = |row: &str| row.split(',').nth(7).unwrap().parse::<f64>().unwrap();
        psa.push((col(&rows[1]), col(&rows[2])));
        if peaks == "exact" {
            // Resuming under another reading is refused, naming it.
            quakespec()
                .args(["compute", "--backend", "cpu", "--periods", "0.03,0.5"])
                .args(["--plots", "none", "--resume", "--out"])
                .arg(out.path())
                .arg(&rec)
                .assert()
                .failure()
                .stderr(predicate::str::contains("peaks"));
        }
    }
    // T = 0.03 s at dt = 0.02 s: exact > peer > samples; T = 0.5 s ≥ 10·dt: peer = samples.
    let [(s03, s05), (p03, p05), (e03, e05)] = [psa[0], psa[1], psa[2]];
    assert!(e03 > p03 && p03 > s03, "T = 0.03 s: {s03} {p03} {e03}");
    assert_eq!(s05, p05, "T = 0.5 s");
    assert!(e05 >= p05);
    let out = tempfile::tempdir().unwrap();
    quakespec()
        .args(["compute", "--backend", "gpu", "--peaks", "exact", "--out"])
        .arg(out.path())
        .arg(&rec)
        .assert()
        .failure()
        .stderr(
            predicate::str::contains("--peaks exact")
                .and(predicate::str::contains("--backend cpu")),
        );
}
