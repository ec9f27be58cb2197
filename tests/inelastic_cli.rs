//! `quakespec inelastic` end to end on Chopra's El Centro record, and its refusals.

mod common;

use common::{data, num, qs, read, read_csv};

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
    // A plot per record, Ay/g and Ry panels, a curve per target μ (all reached here: one
    // unbroken polyline each); one record makes no suite.
    let svg = std::fs::read_to_string(out.join("plots/elcentro_chopra.inelastic.svg")).unwrap();
    quakespec::plot::png::parse_svg(&svg).unwrap();
    assert!(
        rows.iter().all(|r| !r[5].is_empty()),
        "every target reached"
    );
    assert_eq!(svg.matches("<polyline").count(), 2 * 3, "2 panels x 3 μ");
    assert!(!out.join("inelastic_suite.csv").exists());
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

/// `--length-unit` names the two displacement columns (uy_<L>, um_<L>) and converts them
/// by the unit's exact length in metres (inch and foot by the 1959 agreement); every other
/// column is the metre run's to the byte.
#[test]
fn length_unit_names_and_converts_the_displacement_columns() {
    let dir = tempfile::tempdir().unwrap();
    let run = |unit: &str| {
        let out = dir.path().join(unit);
        qs().arg("inelastic")
            .arg(elcentro())
            .args(["--out"])
            .arg(&out)
            .args(["--periods", "0.5,1", "--ductility", "1,4"])
            .args(["--strength-reduction", "2", "--plots", "none"])
            .args(["--length-unit", unit])
            .assert()
            .success();
        read_csv(&out.join("inelastic.csv"))
    };
    let (header_m, rows_m) = run("m");
    for (unit, metres) in [("cm", 0.01), ("mm", 0.001), ("in", 0.0254), ("ft", 0.3048)] {
        let (header, rows) = run(unit);
        assert_eq!(header[8], format!("uy_{unit}"));
        assert_eq!(header[9], format!("um_{unit}"));
        assert_eq!(header[..8], header_m[..8]);
        assert_eq!(header[10..], header_m[10..]);
        assert_eq!(rows.len(), rows_m.len());
        for (r, m) in rows.iter().zip(&rows_m) {
            assert_eq!(r[..8], m[..8], "{unit}");
            assert_eq!(r[10..], m[10..], "{unit}");
            for c in [8, 9] {
                let (got, want_m) = (num(&r[c]), num(&m[c]));
                assert!(
                    (got * metres - want_m).abs() <= 1e-14 * want_m,
                    "{unit} {}: {got} {unit} against {want_m} m",
                    header[c]
                );
            }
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

/// Two short sample records (El Centro as Chopra gives it, 31 s, and PEER RSN1690, 20 s).
fn two_records() -> [PathBuf; 2] {
    [
        elcentro(),
        data("records/peer_at2/RSN1690_NORTH151_SYL090-hor1.AT2"),
    ]
}

/// A rerun into the same folder leaves none of the earlier run's suite or record plots
/// that it did not write again (fewer records, then another `--plots`), and touches no
/// other command's plot in `plots/`.
#[test]
fn rerun_removes_the_earlier_runs_suite_and_plots() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("out");
    let run = |records: &[PathBuf], plots: &str| {
        qs().arg("inelastic")
            .args(records)
            .arg("--out")
            .arg(&out)
            .args(["--periods", "0.5,1", "--ductility", "2", "--tc", "0.6"])
            .args(["--plots", plots])
            .assert()
            .success()
    };
    let [a, b] = two_records();
    let plot = |stem: &str, ext: &str| out.join(format!("plots/{stem}.inelastic.{ext}"));
    let (sa, sb) = ("elcentro_chopra", "RSN1690_NORTH151_SYL090-hor1");
    run(&[a.clone(), b], "svg");
    for p in [
        out.join("inelastic_suite.csv"),
        out.join("inelastic_suite.svg"),
        plot(sa, "svg"),
        plot(sb, "svg"),
    ] {
        assert!(p.is_file(), "{}", p.display());
    }
    let other = out.join("plots/elcentro_chopra.tripartite.svg");
    std::fs::write(&other, "<svg/>").unwrap();
    run(std::slice::from_ref(&a), "svg")
        .stdout(predicate::str::contains("removed").and(predicate::str::contains(sb)));
    assert!(!out.join("inelastic_suite.csv").exists());
    assert!(!out.join("inelastic_suite.svg").exists());
    assert!(!plot(sb, "svg").exists());
    assert!(plot(sa, "svg").is_file());
    run(std::slice::from_ref(&a), "png");
    assert!(!plot(sa, "svg").exists());
    assert!(plot(sa, "png").is_file());
    assert_eq!(std::fs::read_to_string(&other).unwrap(), "<svg/>");
    let (_, rows) = read_csv(&out.join("inelastic.csv"));
    assert_eq!(rows.len(), 2, "one record x 2 periods x 1 target");
}

/// With two records: a plot each, inelastic_suite.csv whose statistics are those of the
/// per-record Ry and Ay/g in inelastic.csv (geomean = exp(mean ln), σ_ln with n − 1,
/// type-7 p16/p84, recomputed here from the CSV's round-trip digits: to 1e-12 relative,
/// the difference being summation order), the Newmark–Hall R–μ–T relation at the given
/// Tc = 0.6 s by hand, and the suite plot with a median and a relation curve per μ.
#[test]
fn suite_of_two_records_beside_newmark_hall() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("out");
    qs().arg("inelastic")
        .args(two_records())
        .arg("--out")
        .arg(&out)
        .args(["--periods", "0.5,1", "--ductility", "1,2,4", "--tc", "0.6"])
        .assert()
        .success()
        .stdout(predicate::str::contains("Tc = 0.6000 s"));
    let (_, per_record) = read_csv(&out.join("inelastic.csv"));
    assert_eq!(per_record.len(), 2 * 2 * 3);
    assert!(
        per_record.iter().all(|r| !r[5].is_empty()),
        "every target reached"
    );
    for stem in ["elcentro_chopra", "RSN1690_NORTH151_SYL090-hor1"] {
        let svg = std::fs::read_to_string(out.join(format!("plots/{stem}.inelastic.svg")))
            .unwrap_or_else(|e| panic!("{stem}: {e}"));
        quakespec::plot::png::parse_svg(&svg).unwrap();
        assert_eq!(
            svg.matches("<polyline").count(),
            2 * 3,
            "{stem}: 2 panels x 3 μ"
        );
    }
    let svg = std::fs::read_to_string(out.join("inelastic_suite.svg")).unwrap();
    quakespec::plot::png::parse_svg(&svg).unwrap();
    assert_eq!(
        svg.matches("<polyline").count(),
        2 * 3,
        "median and relation x 3 μ"
    );

    let (header, rows) = read_csv(&out.join("inelastic_suite.csv"));
    assert_eq!(
        header,
        quakespec::output::inelastic_suite_csv::INELASTIC_SUITE_COLUMNS
    );
    assert_eq!(rows.len(), 2 * 3 * 2, "periods x μ x (r_y, ay_g)");
    let col = |name: &str| header.iter().position(|h| h == name).unwrap();
    let close = |what: String, got: f64, want: f64| {
        assert!(
            (got - want).abs() <= 1e-12 * want.abs(),
            "{what}: suite {got}, from inelastic.csv {want}"
        );
    };
    // (period, μ) → Newmark–Hall Ry at Tc = 0.6 s: μ = 2 at 0.5 s is on the plateau √3
    // (Tc' = 0.6·√3/2 = 0.520 s); μ = 4 at 0.5 s on the line 4·0.5/0.6 (Tc' = 0.397 s);
    // at 1 s > Tc, μ.
    let relation = |t: f64, mu: f64| match (t, mu) {
        (_, 1.0) => 1.0,
        (0.5, 2.0) => 3.0_f64.sqrt(),
        (0.5, 4.0) => 4.0 * 0.5 / 0.6,
        (1.0, m) => m,
        other => panic!("{other:?}"),
    };
    for row in &rows {
        let (t, mu, measure) = (num(&row[2]), num(&row[3]), row[4].as_str());
        let what = |s: &str| format!("T = {t} s, μ = {mu}, {measure} {s}");
        assert_eq!((row[0].as_str(), num(&row[1])), ("epp", 0.05));
        assert_eq!(
            (row[col("records")].as_str(), row[col("reached")].as_str()),
            ("2", "2")
        );
        let k = match measure {
            "r_y" => 6,
            "ay_g" => 7,
            other => panic!("measure {other}"),
        };
        let mut v: Vec<f64> = per_record
            .iter()
            .filter(|r| num(&r[3]) == t && num(&r[4]) == mu)
            .map(|r| num(&r[k]))
            .collect();
        assert_eq!(v.len(), 2, "{}", what("records"));
        v.sort_by(f64::total_cmp);
        let ln: Vec<f64> = v.iter().map(|x| x.ln()).collect();
        close(
            what("geomean"),
            num(&row[col("geomean")]),
            ((ln[0] + ln[1]) / 2.0).exp(),
        );
        let sigma = num(&row[col("sigma_ln")]);
        let want_sigma = (ln[1] - ln[0]).abs() / 2.0_f64.sqrt();
        assert!(
            (sigma - want_sigma).abs() <= 1e-12,
            "{}: {sigma} vs {want_sigma}",
            what("σ_ln")
        );
        close(
            what("p16"),
            num(&row[col("p16")]),
            v[0] + 0.16 * (v[1] - v[0]),
        );
        close(
            what("p84"),
            num(&row[col("p84")]),
            v[0] + 0.84 * (v[1] - v[0]),
        );
        close(what("mean"), num(&row[col("mean")]), (v[0] + v[1]) / 2.0);
        if measure == "r_y" {
            assert_eq!(num(&row[col("newmark_hall_tc_s")]), 0.6);
            close(
                what("Newmark-Hall"),
                num(&row[col("newmark_hall_r_y")]),
                relation(t, mu),
            );
        } else {
            assert!(row[col("newmark_hall_r_y")].is_empty());
        }
    }
}

/// Without --tc, Tc is the Newmark–Hall spectrum's (median factors at 5 %) for the
/// records' geometric-mean PGA and PGV, recomputed here from the records:
/// 2π·αV·PGV/(αA·PGA), αA = 3.21 − 0.68 ln 5, αV = 2.31 − 0.41 ln 5 (Chopra Table 6.9.1).
/// --plots none writes no plot.
#[test]
fn default_tc_is_the_suites_newmark_hall_corner() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("out");
    qs().arg("inelastic")
        .args(two_records())
        .arg("--out")
        .arg(&out)
        .args(["--periods", "1", "--ductility", "2", "--plots", "none"])
        .assert()
        .success();
    let recs: Vec<_> = [
        "records/csv/elcentro_chopra.csv",
        "records/peer_at2/RSN1690_NORTH151_SYL090-hor1.AT2",
    ]
    .iter()
    .flat_map(|p| read(p))
    .collect();
    let geomean = |v: Vec<f64>| (v.iter().map(|x| x.ln()).sum::<f64>() / v.len() as f64).exp();
    let pga = geomean(recs.iter().map(|r| r.pga_mps2()).collect());
    let pgv = geomean(
        recs.iter()
            .map(|r| quakespec::record::ground::ground_peaks(&r.accel_mps2, r.dt_s).0)
            .collect(),
    );
    let l5 = 5.0_f64.ln();
    let tc = 2.0 * std::f64::consts::PI * (2.31 - 0.41 * l5) * pgv / ((3.21 - 0.68 * l5) * pga);
    let (header, rows) = read_csv(&out.join("inelastic_suite.csv"));
    let k = header
        .iter()
        .position(|h| h == "newmark_hall_tc_s")
        .unwrap();
    let got = num(&rows[0][k]);
    assert!((got - tc).abs() <= 1e-12 * tc, "Tc {got} vs {tc} by hand");
    assert!(!out.join("plots").exists() && !out.join("inelastic_suite.svg").exists());
}

#[test]
fn refuses_a_tc_below_tb_before_computing() {
    let dir = tempfile::tempdir().unwrap();
    qs().arg("inelastic")
        .args(two_records())
        .arg("--out")
        .arg(dir.path())
        .args(["--tc", "0.1"])
        .assert()
        .failure()
        .stderr(predicate::str::contains("--tc 0.1"));
    assert!(!dir.path().join("inelastic.csv").exists());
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

/// `--histories` writes, per record, the history of every system the spectra report: a
/// row per sample from rest (time k·dt, the record's npts rows), the running peak never
/// below |u| and ending on inelastic.csv's um (the same integrator on the same strength:
/// to the printed digit), excursions and dissipated energy never decreasing, and none of
/// either before the first yield. A rerun without it removes the earlier histories; with
/// Newmark it is refused (only the exact-branch integrator is traced).
#[test]
fn histories_trace_the_reported_systems() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("o");
    let spectra = [
        "--periods",
        "0.5",
        "--ductility",
        "2",
        "--strength-reduction",
        "4",
    ];
    qs().arg("inelastic")
        .arg(elcentro())
        .arg("--out")
        .arg(&out)
        .args(spectra)
        .args(["--plots", "none", "--histories"])
        .assert()
        .success();
    let rec = match record::read_file(&elcentro(), &ReadOptions::default()) {
        FileOutcome::Records(mut r) => r.remove(0),
        other => panic!("elcentro: {other:?}"),
    };
    let (h, rows) = read_csv(&out.join("histories/elcentro_chopra.csv"));
    let col = |name: &str| h.iter().position(|c| c == name).unwrap();
    let (ct, cr, ctime, cu, cmax, cexc, cen) = (
        col("target_ductility"),
        col("strength_reduction"),
        col("time_s"),
        col("u_m"),
        col("u_max_m"),
        col("yield_excursions"),
        col("hysteretic_energy_jpkg"),
    );
    let (ih, irows) = read_csv(&out.join("inelastic.csv"));
    let icol = |name: &str| ih.iter().position(|c| c == name).unwrap();
    assert_eq!(irows.len(), 2);
    for irow in &irows {
        let (t, r) = (
            &irow[icol("target_ductility")],
            &irow[icol("strength_reduction")],
        );
        let sys: Vec<&Vec<String>> = rows.iter().filter(|x| &x[ct] == t && &x[cr] == r).collect();
        let label = format!("system target {t:?} R {r:?}");
        assert_eq!(sys.len(), rec.npts(), "{label}: a row per sample");
        for (k, x) in sys.iter().enumerate() {
            let time = num(&x[ctime]);
            assert!(
                (time - k as f64 * rec.dt_s).abs() < 1e-9,
                "{label}: row {k} at {time} s"
            );
            assert!(
                num(&x[cmax]) >= num(&x[cu]).abs(),
                "{label}: row {k}: peak below |u|"
            );
        }
        assert_eq!(
            [num(&sys[0][cu]), num(&sys[0][cmax])],
            [0.0, 0.0],
            "{label}: from rest"
        );
        for w in sys.windows(2) {
            assert!(
                num(&w[1][cmax]) >= num(&w[0][cmax]),
                "{label}: the peak fell"
            );
            assert!(
                num(&w[1][cexc]) >= num(&w[0][cexc]),
                "{label}: excursions fell"
            );
            assert!(num(&w[1][cen]) >= num(&w[0][cen]), "{label}: energy fell");
            if num(&w[1][cexc]) == 0.0 {
                assert_eq!(num(&w[1][cen]), 0.0, "{label}: energy before any yield");
            }
        }
        let last = sys.last().unwrap();
        assert_eq!(
            last[cmax],
            irow[icol("um_m")],
            "{label}: final peak vs inelastic.csv"
        );
        assert!(num(&last[cexc]) > 0.0, "{label}: this system yields");
    }
    // A rerun without --histories leaves no earlier history behind.
    qs().arg("inelastic")
        .arg(elcentro())
        .arg("--out")
        .arg(&out)
        .args(spectra)
        .args(["--plots", "none"])
        .assert()
        .success()
        .stdout(predicate::str::contains("removed"));
    assert!(!out.join("histories/elcentro_chopra.csv").exists());
    qs().arg("inelastic")
        .arg(elcentro())
        .arg("--out")
        .arg(dir.path().join("n"))
        .args(spectra)
        .args(["--histories", "--method", "newmark-average"])
        .assert()
        .code(2)
        .stderr(predicate::str::contains(
            "--histories traces the exact-branch integrator only",
        ));
}
