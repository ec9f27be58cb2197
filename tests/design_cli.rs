//! The design-study commands end to end: `design`, `suite` and `scale` on a spectra.csv
//! written with `SpectraCsvWriter` from synthetic points (no `compute` involved).

use std::path::Path;

use assert_cmd::Command;
use predicates::prelude::*;
use quakespec::output::SpectraCsvWriter;
use quakespec::spectra::SpectrumPoint;
use quakespec::units::LengthUnit;

fn qs() -> Command {
    Command::cargo_bin("quakespec").unwrap()
}

const PERIODS: [f64; 7] = [0.0, 0.1, 0.2, 0.5, 1.0, 2.0, 4.0];

/// ASCE 7-16 §11.4.6 with SDS = 1, SD1 = 0.6, TL = 8 (hand values in the asce7 tests).
fn asce7_psa_g(t: f64) -> f64 {
    let (sds, sd1, tl) = (1.0, 0.6, 8.0);
    let (t0, ts) = (0.2 * sd1 / sds, sd1 / sds);
    if t < t0 {
        sds * (0.4 + 0.6 * t / t0)
    } else if t <= ts {
        sds
    } else if t <= tl {
        sd1 / t
    } else {
        sd1 * tl / (t * t)
    }
}

fn point(period_s: f64, psa_g: f64) -> SpectrumPoint {
    SpectrumPoint::from_psa_g(period_s, 0.05, psa_g)
}

/// Records at a constant fraction of the target: "half" (0.5), "double" (2.0) and
/// "wobbly" (0.8 or 1.25 alternating, so its least-squares misfit is ln 1.25 > 0).
fn write_spectra(dir: &Path) -> std::path::PathBuf {
    let p = dir.join("spectra.csv");
    let mut w = SpectraCsvWriter::create(&p, LengthUnit::Cm).unwrap();
    for (id, shape) in [("wobbly", None), ("half", Some(0.5)), ("double", Some(2.0))] {
        let pts: Vec<SpectrumPoint> = PERIODS
            .iter()
            .enumerate()
            .map(|(i, &t)| {
                let k = shape.unwrap_or(if i % 2 == 0 { 0.8 } else { 1.25 });
                point(t, k * asce7_psa_g(t))
            })
            .collect();
        w.write_record(id, &pts).unwrap();
    }
    w.finish().unwrap();
    p
}

/// (period_s, psa_g) rows of a target file.
fn read_target(path: &Path) -> Vec<(f64, f64)> {
    std::fs::read_to_string(path)
        .unwrap()
        .lines()
        .skip(1)
        .map(|l| {
            let (a, b) = l.split_once(',').unwrap();
            (a.parse().unwrap(), b.parse().unwrap())
        })
        .collect()
}

/// The target file at `path` holds exactly `want`'s (period, PSA g) rows, PSA to 1e-12.
fn assert_target(path: &Path, want: &[(f64, f64)]) {
    let rows = read_target(path);
    assert_eq!(rows.len(), want.len(), "{rows:?}");
    for (&(t, a), &(wt, wa)) in rows.iter().zip(want) {
        assert_eq!(t, wt);
        assert!((a - wa).abs() < 1e-12, "PSA({t}) = {a} not {wa}");
    }
}

/// `quakespec scale SPECTRA --target TARGET --out OUT`, the method and range to add.
fn scale(spectra: &Path, target: &Path, out: &Path) -> Command {
    let mut c = qs();
    c.arg("scale")
        .arg(spectra)
        .arg("--target")
        .arg(target)
        .arg("--out")
        .arg(out);
    c
}

fn write_target(dir: &Path) -> std::path::PathBuf {
    let t = dir.join("target.csv");
    qs().args([
        "design", "asce7", "--sds", "1.0", "--sd1", "0.6", "--tl", "8",
    ])
    .arg("--out")
    .arg(&t)
    .args(["--periods", "0,0.1,0.2,0.5,1,2,4,10"])
    .assert()
    .success();
    t
}

#[test]
fn design_asce7_writes_the_corner_values() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("asce7.csv");
    qs().args([
        "design", "asce7", "--sds", "1.0", "--sd1", "0.6", "--tl", "8",
    ])
    .arg("--out")
    .arg(&out)
    .args(["--periods", "0,0.12,0.6,1,8,10"])
    .assert()
    .success()
    .stdout(
        predicate::str::contains("T0 = 0.1200 s").and(predicate::str::contains("TS = 0.6000 s")),
    );
    // T0 = 0.12, TS = 0.6: Sa(0) = 0.4, Sa(T0) = Sa(TS) = 1, Sa(1) = 0.6, Sa(TL) = 0.075,
    // Sa(10) = 0.6·8/100 = 0.048.
    assert!(
        std::fs::read_to_string(&out)
            .unwrap()
            .starts_with("period_s,psa_g\n")
    );
    // The tripartite SVG beside it.
    let svg = std::fs::read_to_string(out.with_extension("svg")).unwrap();
    assert!(svg.contains("<svg") && svg.contains("ASCE 7-16"));
    assert_target(
        &out,
        &[
            (0.0, 0.4),
            (0.12, 1.0),
            (0.6, 1.0),
            (1.0, 0.6),
            (8.0, 0.075),
            (10.0, 0.048),
        ],
    );
}

#[test]
fn design_eurocode8_and_newmark_hall_and_file() {
    let dir = tempfile::tempdir().unwrap();
    let ec8 = dir.path().join("ec8.csv");
    qs().args([
        "design",
        "eurocode8",
        "--type",
        "1",
        "--ground",
        "C",
        "--ag",
        "0.25",
    ])
    .args([
        "--importance",
        "1.2",
        "--damping",
        "0.05",
        "--periods",
        "0,0.2,0.6,2,4",
    ])
    .arg("--out")
    .arg(&ec8)
    .assert()
    .success();
    // ag = 1.2·0.25 = 0.3 g, S = 1.15: 0.345 at 0, plateau 0.8625, 0.25875 at TD, 0.0646875 at 4 s.
    assert_target(
        &ec8,
        &[
            (0.0, 0.345),
            (0.2, 0.8625),
            (0.6, 0.8625),
            (2.0, 0.25875),
            (4.0, 0.0646875),
        ],
    );
    let nh = dir.path().join("nh.csv");
    qs().args([
        "design",
        "newmark-hall",
        "--pga",
        "1.0",
        "--percentile",
        "84",
        "--periods",
        "0.4",
    ])
    .arg("--out")
    .arg(&nh)
    .assert()
    .success()
    .stdout(predicate::str::contains("Tc = 0.6644 s"));
    // On the constant-acceleration branch PSA = αA·PGA = 4.38 − 1.04 ln 5 = 2.70618 g.
    assert_target(&nh, &[(0.4, 4.38 - 1.04 * 5f64.ln())]);
    // `file`: read, resample log-log, write.
    let f = dir.path().join("f.csv");
    qs().args(["design", "file"])
        .arg(&ec8)
        .args(["--periods", "0.6,2"])
        .arg("--out")
        .arg(&f)
        .assert()
        .success();
    assert_eq!(std::fs::read_to_string(&f).unwrap().lines().count(), 3);
}

#[test]
fn suite_writes_suite_csv_with_the_header() {
    let dir = tempfile::tempdir().unwrap();
    let spectra = write_spectra(dir.path());
    let target = write_target(dir.path());
    let out = dir.path().join("suite");
    qs().arg("suite")
        .arg(&spectra)
        .arg("--out")
        .arg(&out)
        .arg("--target")
        .arg(&target)
        .assert()
        .success()
        .stdout(predicate::str::contains("3 records"));
    let text = std::fs::read_to_string(out.join("suite.csv")).unwrap();
    let mut lines = text.lines();
    assert_eq!(
        lines.next().unwrap(),
        "damping,period_s,measure,count,mean,geomean,sigma_ln,min,p16,p50,p84,max"
    );
    // 7 periods × 4 measures; at T = 0 SD is 0 → geomean and sigma_ln empty.
    assert_eq!(text.lines().count(), 1 + 7 * 4);
    assert!(lines.next().unwrap().starts_with("0.05,0,sd_cm,3,0,,,"));
    // PSA at 1 s: 0.5·0.6, 1.25·0.6 (index 4 is even → 0.8) ... geomean of 0.3, 0.48, 1.2.
    let row = text
        .lines()
        .find(|l| l.starts_with("0.05,1,psa_g,"))
        .unwrap();
    let f: Vec<&str> = row.split(',').collect();
    let gm: f64 = f[5].parse().unwrap();
    let want = (0.3f64 * 0.48 * 1.2).cbrt();
    assert!((gm - want).abs() < 1e-12, "{gm} vs {want}");
    assert!(out.join("suite.svg").exists());
}

#[test]
fn scale_ranks_by_misfit_and_recovers_known_factors() {
    let dir = tempfile::tempdir().unwrap();
    let spectra = write_spectra(dir.path());
    let target = write_target(dir.path());
    let out = dir.path().join("scaled");
    scale(&spectra, &target, &out)
        .args(["--period-range", "0.1:2", "--method", "lsq"])
        .assert()
        .success();
    let text = std::fs::read_to_string(out.join("scale_factors.csv")).unwrap();
    let rows: Vec<Vec<String>> = text
        .lines()
        .skip(1)
        .map(|l| l.split(',').map(String::from).collect())
        .collect();
    assert!(text.starts_with("record,damping,scale_factor,misfit_ln_rms\n"));
    assert_eq!(rows.len(), 3);
    // "double" and "half" match to rounding (misfit ~1e-16, so their order is a tie);
    // "wobbly" last.
    let mut first_two = [rows[0][0].as_str(), rows[1][0].as_str()];
    first_two.sort_unstable();
    assert_eq!(first_two, ["double", "half"]);
    assert_eq!(rows[2][0], "wobbly");
    let by_id = |id: &str| rows.iter().find(|r| r[0] == id).unwrap();
    let f = |r: &Vec<String>, k: usize| r[k].parse::<f64>().unwrap();
    assert!((f(by_id("double"), 2) - 0.5).abs() < 1e-12);
    assert!((f(by_id("half"), 2) - 2.0).abs() < 1e-12);
    assert!(f(by_id("half"), 3) < 1e-12);
    assert!(f(&rows[2], 3) > 0.1);
    let misfits: Vec<f64> = rows.iter().map(|r| f(r, 3)).collect();
    assert!(misfits.windows(2).all(|w| w[0] <= w[1]));
    assert!(out.join("scaled_suite.csv").exists() && out.join("scaled_suite.svg").exists());

    // ASCE 7: one factor, and fewer than 11 records is warned about.
    let out7 = dir.path().join("asce7");
    scale(&spectra, &target, &out7)
        .args(["--t1", "1.0", "--method", "asce7"])
        .assert()
        .success()
        .stdout(predicate::str::contains("suite factor"))
        .stderr(predicate::str::contains("at least 11"));
    let text = std::fs::read_to_string(out7.join("scale_factors.csv")).unwrap();
    let factors: Vec<&str> = text
        .lines()
        .skip(1)
        .map(|l| l.split(',').nth(2).unwrap())
        .collect();
    assert!(factors.windows(2).all(|w| w[0] == w[1]), "{factors:?}");
}

#[test]
fn bad_parameters_exit_2_with_clear_messages() {
    let dir = tempfile::tempdir().unwrap();
    let o = dir.path().join("x.csv");
    let refused = |args: &[&str], needle: &str| {
        qs().arg("design")
            .args(args)
            .arg("--out")
            .arg(&o)
            .assert()
            .code(2)
            .stderr(predicate::str::contains(needle));
    };
    refused(
        &["asce7", "--sds", "-1", "--sd1", "0.6", "--tl", "8"],
        "SDS = -1",
    );
    refused(
        &["asce7", "--sds", "-1", "--sd1", "0.6", "--tl", "8"],
        "positive",
    );
    let ec8 = ["eurocode8", "--type", "1", "--ag", "0.2", "--ground"];
    refused(&[&ec8[..], &["F"]].concat(), "unknown ground type 'F'");
    refused(&[&ec8[..], &["B", "--periods", "1,6"]].concat(), "4 s");
    refused(
        &["newmark-hall", "--pga", "0.5", "--percentile", "70"],
        "50 or 84",
    );
    assert!(
        !o.exists(),
        "no file is written when the parameters are bad"
    );

    let spectra = write_spectra(dir.path());
    let target = write_target(dir.path());
    let run = |extra: &[&str]| {
        scale(&spectra, &target, &dir.path().join("s"))
            .args(extra)
            .assert()
    };
    run(&["--period-range", "2:1", "--method", "lsq"])
        .code(2)
        .stderr(predicate::str::contains("empty or invalid"));
    run(&["--period-range", "1.1:1.9", "--method", "lsq"])
        .code(2)
        .stderr(predicate::str::contains("no periods in the range"));
    run(&["--period-range", "0.05:2", "--method", "lsq"])
        .code(2)
        .stderr(predicate::str::contains("not extrapolated"));
    run(&["--period-range", "0.1:2", "--method", "median"])
        .code(2)
        .stderr(predicate::str::contains("unknown scaling method"));
    run(&["--method", "lsq"]).code(2); // neither --period-range nor --t1: clap usage error

    let bad_target = dir.path().join("bad.csv");
    std::fs::write(&bad_target, "period_s,psa_g\n0.1,1\n0.2,-3\n").unwrap();
    qs().arg("suite")
        .arg(&spectra)
        .arg("--out")
        .arg(dir.path().join("s2"))
        .arg("--target")
        .arg(&bad_target)
        .assert()
        .code(2)
        .stderr(predicate::str::contains("bad.csv:3:"));
}
