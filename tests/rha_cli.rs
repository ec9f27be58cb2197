//! `quakespec rha` end to end: Chopra's five-storey frame under bundled records, a
//! one-storey structure against `compute`'s SDOF spectrum, and bad records skipped.

mod common;

use common::{num, qs, read_csv};

use std::path::{Path, PathBuf};

use predicates::prelude::*;

fn data(rel: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("data").join(rel)
}

fn col(header: &[String], name: &str) -> usize {
    header
        .iter()
        .position(|h| h == name)
        .unwrap_or_else(|| panic!("no column {name} in {header:?}"))
}

fn rel(a: f64, b: f64) -> f64 {
    (a - b).abs() / b.abs()
}

/// Chopra's frame (kip-inch units in, kip-inch units out) under El Centro and the PEER
/// folder: the files agree with one another (base shear = first storey's shear, roof =
/// fifth floor, base moment = first storey's), drifts are differences of peaks' bounds,
/// and the suite's mean and p50 are those of rha.csv's rows.
#[test]
fn chopra_frame_under_bundled_records_with_suite() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("out");
    qs().arg("rha")
        .arg(data("structures/chopra_5storey.csv"))
        .arg(data("records/csv/elcentro_chopra.csv"))
        .arg(data("records/peer_at2"))
        .arg("--suite")
        .arg("--out")
        .arg(&out)
        .assert()
        .success()
        .stdout(predicate::str::contains("chopra_5storey.csv: 5 modes"))
        .stderr(predicate::str::contains(
            "peaks read at the record's samples",
        ));
    let (h, rows) = read_csv(&out.join("rha.csv"));
    assert_eq!(
        h,
        [
            "record",
            "storey",
            "elevation_in",
            "floor_displacement_in",
            "drift_in",
            "drift_ratio",
            "storey_shear_kip",
            "overturning_moment_kip_in"
        ]
    );
    assert_eq!(rows.len(), 10 * 5, "10 records x 5 storeys");
    let (hr, recs) = read_csv(&out.join("rha_records.csv"));
    assert_eq!(
        hr,
        [
            "record",
            "dt_s",
            "npts",
            "peak_base_shear_kip",
            "peak_roof_displacement_in",
            "peak_base_overturning_moment_kip_in"
        ]
    );
    assert_eq!(recs.len(), 10);
    assert_eq!(recs[0][0], "elcentro_chopra");
    assert_eq!(recs[0][2], "1560");
    for (k, r) in recs.iter().enumerate() {
        let storeys = &rows[5 * k..5 * k + 5];
        assert!(
            storeys.iter().all(|s| s[0] == r[0]),
            "{}: rows grouped by record",
            r[0]
        );
        let roof_in = num(&storeys[4][2]);
        assert!(
            rel(roof_in, 720.0) < 1e-12,
            "roof elevation {roof_in} in, 5 x 12 ft = 720 in"
        );
        let close = |a: f64, b: f64, what: &str| {
            assert!(rel(a, b) < 1e-12, "{} {what}: {a} vs {b}", r[0]);
        };
        close(
            num(&r[3]),
            num(&storeys[0][6]),
            "base shear vs storey 1 shear",
        );
        close(num(&r[4]), num(&storeys[4][3]), "roof vs floor 5");
        close(num(&r[5]), num(&storeys[0][7]), "base moment vs storey 1");
        for s in storeys {
            // |Δj|max ≤ |uj|max + |uj−1|max, and the ratio is Δ/h with h = 144 in.
            close(num(&s[5]), num(&s[4]) / 144.0, "drift ratio");
            // A shear building's storey shear is kj Δj at every instant: k = 31.54 kip/in.
            close(num(&s[6]), 31.54 * num(&s[4]), "storey shear vs k·drift");
        }
    }
    let (hs, suite) = read_csv(&out.join("rha_suite.csv"));
    assert_eq!(suite.len(), 5);
    for name in [
        "floor_displacement_mean_in",
        "floor_displacement_geomean_in",
        "floor_displacement_sigma_ln",
        "drift_ratio_p84",
        "storey_shear_p16_kip",
        "overturning_moment_max_kip_in",
    ] {
        col(&hs, name);
    }
    for (j, srow) in suite.iter().enumerate() {
        assert_eq!(num(&srow[col(&hs, "records")]), 10.0);
        let mut shears: Vec<f64> = (0..10).map(|k| num(&rows[5 * k + j][6])).collect();
        let mean = shears.iter().sum::<f64>() / 10.0;
        close_suite(
            num(&srow[col(&hs, "storey_shear_mean_kip")]),
            mean,
            j,
            "mean",
        );
        shears.sort_by(f64::total_cmp);
        // Type-7 median of 10 values: halfway between the 5th and 6th.
        let p50 = 0.5 * (shears[4] + shears[5]);
        close_suite(num(&srow[col(&hs, "storey_shear_p50_kip")]), p50, j, "p50");
        let g = (shears.iter().map(|x| x.ln()).sum::<f64>() / 10.0).exp();
        close_suite(
            num(&srow[col(&hs, "storey_shear_geomean_kip")]),
            g,
            j,
            "geomean",
        );
    }
    let svg = std::fs::read_to_string(out.join("rha_suite.svg")).unwrap();
    assert!(svg.contains("peak storey shear (kip)") && svg.contains("geomean"));
}

fn close_suite(a: f64, b: f64, storey: usize, what: &str) {
    assert!(
        rel(a, b) < 1e-12,
        "storey {} shear {what}: rha_suite.csv {a} vs from rha.csv {b}",
        storey + 1
    );
}

/// One storey is the record's SDOF oscillator: rha's peak roof displacement equals the SD
/// `compute --peaks samples` writes for that period (both the exact recurrence at the
/// record's step, read at the samples; 1e-9 asked, rounding left).
#[test]
fn one_storey_equals_computes_spectral_displacement() {
    let dir = tempfile::tempdir().unwrap();
    let (m, k) = (2.0e5_f64, 3.0e7_f64);
    let t = std::f64::consts::TAU * (m / k).sqrt();
    let structure = dir.path().join("one.csv");
    std::fs::write(
        &structure,
        format!("storey,height_m,mass_kg,stiffness_N/m\n1,3.5,{m},{k}\n"),
    )
    .unwrap();
    let rec = data("records/csv/elcentro_chopra.csv");
    qs().arg("rha")
        .arg(&structure)
        .arg(&rec)
        .args(["--damping", "0.05", "--out"])
        .arg(dir.path().join("rha"))
        .assert()
        .success();
    qs().arg("compute")
        .arg(&rec)
        .args(["--peaks", "samples", "--plots", "none", "--damping", "0.05"])
        .arg("--periods")
        .arg(format!("{t}"))
        .arg("--out")
        .arg(dir.path().join("spectra"))
        .assert()
        .success();
    let (_, rha) = read_csv(&dir.path().join("rha/rha_records.csv"));
    let (hs, spectra) = read_csv(&dir.path().join("spectra/spectra.csv"));
    let sd = num(&spectra[0][col(&hs, "sd_m")]);
    let roof = num(&rha[0][4]);
    assert!(
        rel(roof, sd) < 1e-9,
        "T = {t} s: rha roof {roof} m vs compute SD {sd} m"
    );
    let vb = num(&rha[0][3]);
    assert!(
        rel(vb, k * sd) < 1e-9,
        "base shear {vb} N vs k·SD {} N",
        k * sd
    );
}

/// A named file that is not a record is reported and skipped, the rest written, exit
/// code 1; nothing readable at all is exit code 2.
#[test]
fn bad_records_are_reported_and_skipped() {
    let dir = tempfile::tempdir().unwrap();
    let bad = dir.path().join("notes.txt");
    std::fs::write(&bad, "these are not accelerations\n").unwrap();
    let out = dir.path().join("out");
    qs().arg("rha")
        .arg(data("structures/chopra_5storey.csv"))
        .arg(&bad)
        .arg(data("records/csv/elcentro_chopra.csv"))
        .arg("--out")
        .arg(&out)
        .assert()
        .code(1)
        .stderr(predicate::str::contains("notes.txt").and(predicate::str::contains("skipped")));
    let (_, recs) = read_csv(&out.join("rha_records.csv"));
    assert_eq!(recs.len(), 1);
    qs().arg("rha")
        .arg(data("structures/chopra_5storey.csv"))
        .arg(&bad)
        .arg("--out")
        .arg(dir.path().join("none"))
        .assert()
        .code(2)
        .stderr(predicate::str::contains("no records"));
}
