//! Design studies of horizontal pairs end to end: `suite`, `scale` and `plot` on a rotd.csv
//! written with `RotdCsvWriter` from a hand-made fixture whose statistics and factors are
//! worked out by hand below, and the per-pair plots (where the curves land, checked on the
//! chart model).
//!
//! The fixture: a target of 1.0, 1.0, 0.6, 0.3 g at 0.1, 0.5, 1 and 2 s, and three pairs
//! whose RotD100 is the target times
//!
//! | pair | 0.1 s | 0.5 s | 1 s | 2 s |
//! | ---- | ----- | ----- | --- | --- |
//! | P1   | 0.5   | 0.5   | 0.5 | 0.5 |
//! | P2   | 1     | 1     | 1   | 1   |
//! | P3   | 2     | 2     | 0.5 | 2   |
//!
//! and RotD50 = 0.7, GM = 0.75, GMRotI50 = 0.72, RotD00 = 0.4 × RotD100 (a T = 0 row too,
//! outside every range). Suite mean of RotD100 / target: (0.5 + 1 + 2)/3 = 7/6 at 0.1, 0.5
//! and 2 s; (0.5 + 1 + 0.5)/3 = 2/3 at 1 s.

use std::f64::consts::{LN_2, PI};
use std::path::{Path, PathBuf};

use assert_cmd::Command;
use predicates::prelude::*;
use quakespec::design::DesignSpectrum;
use quakespec::output::pair_plot_files::PairPlotFiles;
use quakespec::output::rotd_csv::{self, RotdCsvWriter, RotdRow};
use quakespec::output::{PairFile, RunLayout, suite_csv::SUITE_COLUMNS};
use quakespec::plot::pairs::{PairLabel, pair_charts, pair_plots};
use quakespec::plot::{Axes, PlotFormat, PlotOptions};
use quakespec::scale::{PeriodRange, ScaleMethod, scale_pairs, scaled_table};
use quakespec::spectra::SpectrumPoint;
use quakespec::stats::{Measure, PairMeasure, SuiteOf, suite_statistics_of};
use quakespec::units::{G_MPS2, LengthUnit};

fn qs() -> Command {
    Command::cargo_bin("quakespec").unwrap()
}

const PERIODS: [f64; 4] = [0.1, 0.5, 1.0, 2.0];
const TARGET_G: [f64; 4] = [1.0, 1.0, 0.6, 0.3];
const PAIRS: [(&str, &str, &str, [f64; 4]); 3] = [
    ("P1", "P1-000", "P1-090", [0.5; 4]),
    ("P2", "P2-N", "P2-E", [1.0; 4]),
    ("P3", "P3_H1", "P3_H2", [2.0, 2.0, 0.5, 2.0]),
];

/// A fixture row: RotD100 = `rotd100_g`, the other measures fixed fractions of it, SD =
/// PSA/ω² (0 at T = 0).
fn row(damping: f64, period_s: f64, rotd100_g: f64) -> RotdRow {
    let psa = |k: f64| k * rotd100_g * G_MPS2;
    let sd = |k: f64| {
        if period_s > 0.0 {
            psa(k) / (2.0 * PI / period_s).powi(2)
        } else {
            0.0
        }
    };
    RotdRow {
        damping,
        period_s,
        rotd00_psa_mps2: psa(0.4),
        rotd50_psa_mps2: psa(0.7),
        rotd100_psa_mps2: psa(1.0),
        rotd100_angle_deg: 30.0,
        gmroti50_psa_mps2: psa(0.72),
        gm_psa_mps2: psa(0.75),
        rotd50_sd_m: sd(0.7),
        rotd100_sd_m: sd(1.0),
    }
}

/// A fixture pair's rows: T = 0 (PGA 0.4 g), then the four periods.
fn fixture_rows(ratio: [f64; 4]) -> Vec<RotdRow> {
    std::iter::once(row(0.05, 0.0, 0.4))
        .chain((0..4).map(|k| row(0.05, PERIODS[k], ratio[k] * TARGET_G[k])))
        .collect()
}

/// rotd.csv (SD in cm) and target.csv in `dir`.
fn write_fixture(dir: &Path) -> (PathBuf, PathBuf) {
    let rotd = dir.join("rotd.csv");
    let mut w = RotdCsvWriter::create(&rotd, LengthUnit::Cm).unwrap();
    for &(p, h1, h2, ratio) in &PAIRS {
        w.write_pair(p, h1, h2, &fixture_rows(ratio)).unwrap();
    }
    w.finish().unwrap();
    let target = dir.join("target.csv");
    let mut text = String::from("period_s,psa_g\n");
    for (t, a) in PERIODS.iter().zip(TARGET_G) {
        text.push_str(&format!("{t},{a}\n"));
    }
    std::fs::write(&target, text).unwrap();
    (rotd, target)
}

fn target() -> DesignSpectrum {
    DesignSpectrum::new("T", PERIODS.to_vec(), TARGET_G.to_vec()).unwrap()
}

/// A CSV's rows as maps column → field.
fn csv_rows(path: &Path) -> Vec<std::collections::HashMap<String, String>> {
    let mut r = csv::Reader::from_path(path).unwrap();
    let head: Vec<String> = r.headers().unwrap().iter().map(String::from).collect();
    r.records()
        .map(|rec| {
            head.iter()
                .cloned()
                .zip(rec.unwrap().iter().map(String::from))
                .collect()
        })
        .collect()
}

fn num(row: &std::collections::HashMap<String, String>, col: &str) -> f64 {
    row[col]
        .parse()
        .unwrap_or_else(|_| panic!("{col} = {:?}", row[col]))
}

fn close(what: &str, got: f64, want: f64, tol: f64) {
    assert!(
        (got - want).abs() <= tol * want.abs().max(1e-300),
        "{what}: {got} vs {want}"
    );
}

#[test]
fn asce7_on_pairs_is_one_factor_that_puts_the_rotd100_mean_at_ninety_percent() {
    let dir = tempfile::tempdir().unwrap();
    let (rotd, _) = write_fixture(dir.path());
    let pairs = rotd_csv::read(&rotd).unwrap();
    let range = PeriodRange::new(0.1, 2.0).unwrap();
    let s = scale_pairs(
        &pairs,
        PairMeasure::RotD100,
        &target(),
        range,
        ScaleMethod::Asce7,
        None,
    )
    .unwrap();
    // f = max over T of 0.9·target/mean = 0.9/(2/3) = 1.35, at 1 s.
    let sf = &s.suite[0];
    close("suite factor", sf.scale_factor, 1.35, 1e-14);
    assert_eq!(sf.controlling_period_s, 1.0);
    assert_eq!(sf.n_records, 3);
    assert!(s.records.iter().all(|r| r.scale_factor == sf.scale_factor));
    // min over the range of mean(f·RotD100)/target is exactly 0.9 (at 1 s); elsewhere
    // 1.35·7/6 = 1.575.
    let scaled = scaled_table(&pairs.spectra_of(PairMeasure::RotD100), &s);
    let ratio = |t: f64, k: usize| {
        let mean = scaled
            .rows
            .iter()
            .filter(|r| r.point.period_s == t)
            .map(|r| r.point.psa_mps2 / G_MPS2)
            .sum::<f64>()
            / 3.0;
        mean / TARGET_G[k]
    };
    let ratios: Vec<f64> = PERIODS
        .iter()
        .enumerate()
        .map(|(k, &t)| ratio(t, k))
        .collect();
    let min = ratios.iter().copied().fold(f64::MAX, f64::min);
    close("min mean/target", min, 0.9, 1e-14);
    close("mean/target at 0.5 s", ratios[1], 1.575, 1e-14);
    // On RotD50 the clause is not met: refused, saying what to give.
    let e = scale_pairs(
        &pairs,
        PairMeasure::RotD50,
        &target(),
        range,
        ScaleMethod::Asce7,
        None,
    )
    .unwrap_err()
    .to_string();
    assert!(
        e.contains("--measure rotd100") && e.contains("§16.2.3.2"),
        "{e}"
    );
    // Messages call a pair a pair.
    let e = scale_pairs(
        &pairs,
        PairMeasure::RotD100,
        &target(),
        PeriodRange::new(1.1, 1.9).unwrap(),
        ScaleMethod::Asce7,
        None,
    )
    .unwrap_err()
    .to_string();
    assert!(
        e.contains("pair 'P1' (damping 0.05) has no periods in the range"),
        "{e}"
    );
}

#[test]
fn suite_of_pairs_summarizes_the_measure_over_pairs() {
    let dir = tempfile::tempdir().unwrap();
    let (rotd, _) = write_fixture(dir.path());
    let pairs = rotd_csv::read(&rotd).unwrap();
    let of = SuiteOf::Pairs(PairMeasure::RotD50);
    let st = suite_statistics_of(&pairs.spectra_of(PairMeasure::RotD50), of).unwrap();
    // RotD50 at 0.5 s: 0.7·[0.5, 1, 2]·1 g = 0.35, 0.7, 1.4 g: mean 2.45/3, geomean 0.7
    // (0.5·1·2 = 1), sigma_ln = √((ln²2 + 0 + ln²2)/2) = ln 2, p50 = 0.7,
    // p16 = 0.35 + 0.32·0.35 (h = 2·0.16), p84 = 0.7 + 0.68·0.7 (h = 1.68).
    let at = |m: Measure, t: f64| {
        st.rows
            .iter()
            .find(|r| r.measure == m && r.period_s == t)
            .unwrap()
            .summary
    };
    let q = at(Measure::Psa, 0.5);
    assert_eq!(q.count, 3);
    close("mean", q.mean, 2.45 / 3.0, 1e-14);
    close("geomean", q.geomean.unwrap(), 0.7, 1e-14);
    close("sigma_ln", q.sigma_ln.unwrap(), LN_2, 1e-14);
    close("p16", q.p16, 0.35 * 1.32, 1e-14);
    close("p50", q.p50, 0.7, 1e-14);
    close("p84", q.p84, 0.7 * 1.68, 1e-14);
    // SD in cm: PSA/ω² with ω = 4π at 0.5 s; geomean 0.7 g → 0.7·9.80665/(16π²) m.
    let sd = at(Measure::Sd, 0.5);
    close(
        "sd geomean",
        sd.geomean.unwrap(),
        100.0 * 0.7 * G_MPS2 / (16.0 * PI * PI),
        1e-13,
    );
    // Only the measures rotd.csv has: SD and PSA at each of the 5 periods.
    assert_eq!(st.rows.len(), 5 * 2);
    // GM has no SD column of its own: PSA rows only.
    let gm = suite_statistics_of(
        &pairs.spectra_of(PairMeasure::Gm),
        SuiteOf::Pairs(PairMeasure::Gm),
    )
    .unwrap();
    assert!(gm.rows.iter().all(|r| r.measure == Measure::Psa));
    assert_eq!(gm.rows.len(), 5);
}

#[test]
fn suite_cli_on_rotd_csv_names_the_measure() {
    let dir = tempfile::tempdir().unwrap();
    let (rotd, target) = write_fixture(dir.path());
    let out = dir.path().join("suite");
    qs().arg("suite")
        .arg(&rotd)
        .arg("--out")
        .arg(&out)
        .arg("--target")
        .arg(&target)
        .assert()
        .success()
        .stdout(predicate::str::contains("3 pairs (RotD50)"));
    let rows = csv_rows(&out.join("suite.csv"));
    let header = std::fs::read_to_string(out.join("suite.csv")).unwrap();
    assert!(header.starts_with(&SUITE_COLUMNS.join(",")));
    let measures: Vec<&str> = rows.iter().take(2).map(|r| r["measure"].as_str()).collect();
    assert_eq!(measures, ["rotd50_sd_cm", "rotd50_psa_g"]);
    let r = rows
        .iter()
        .find(|r| r["measure"] == "rotd50_psa_g" && r["period_s"] == "0.5")
        .unwrap();
    close("mean", num(r, "mean"), 2.45 / 3.0, 1e-14);
    close("geomean", num(r, "geomean"), 0.7, 1e-14);
    let svg = std::fs::read_to_string(out.join("suite.svg")).unwrap();
    assert!(
        svg.contains("RotD50 PSA (g)") && svg.contains("pairs (3)"),
        "{svg}"
    );
    // --measure rotd100: the means are 1/0.7 of RotD50's.
    qs().arg("suite")
        .arg(&rotd)
        .arg("--out")
        .arg(&out)
        .args(["--measure", "rotd100"])
        .assert()
        .success();
    let rows = csv_rows(&out.join("suite.csv"));
    let r = rows
        .iter()
        .find(|r| r["measure"] == "rotd100_psa_g" && r["period_s"] == "0.5")
        .unwrap();
    close("rotd100 mean", num(r, "mean"), 3.5 / 3.0, 1e-14);
    // A measure the file does not have, and a pair measure asked of a spectra.csv.
    qs().arg("suite")
        .arg(&rotd)
        .arg("--out")
        .arg(&out)
        .args(["--measure", "psa"])
        .assert()
        .code(2)
        .stderr(predicate::str::contains(
            "rotd00, rotd50, rotd100, gmroti50 and gm",
        ));
    let spectra = dir.path().join("spectra.csv");
    let mut w = quakespec::output::SpectraCsvWriter::create(&spectra, LengthUnit::M).unwrap();
    w.write_record("r", &[SpectrumPoint::from_psa_g(1.0, 0.05, 0.3)])
        .unwrap();
    w.finish().unwrap();
    qs().arg("suite")
        .arg(&spectra)
        .arg("--out")
        .arg(&out)
        .args(["--measure", "rotd50"])
        .assert()
        .code(2)
        .stderr(predicate::str::contains("a spectra.csv offers psa"));
}

#[test]
fn scale_cli_on_pairs_lists_both_components_with_the_factor() {
    let dir = tempfile::tempdir().unwrap();
    let (rotd, target) = write_fixture(dir.path());
    let out = dir.path().join("asce7");
    qs().arg("scale")
        .arg(&rotd)
        .arg("--target")
        .arg(&target)
        .args(["--period-range", "0.1:2", "--method", "asce7"])
        .arg("--out")
        .arg(&out)
        .assert()
        .success()
        .stdout(
            predicate::str::contains("suite factor 1.350000")
                .and(predicate::str::contains("controlling period 1 s"))
                .and(predicate::str::contains("RotD100 of pairs")),
        )
        .stderr(predicate::str::contains("3 pairs at damping 0.05"));
    let rows = csv_rows(&out.join("scale_factors.csv"));
    let text = std::fs::read_to_string(out.join("scale_factors.csv")).unwrap();
    assert!(
        text.starts_with("pair,h1,h2,damping,scale_factor,misfit_ln_rms\n"),
        "{text}"
    );
    assert_eq!(rows.len(), 3);
    for &(p, h1, h2, _) in &PAIRS {
        let r = rows.iter().find(|r| r["pair"] == p).unwrap();
        assert_eq!((r["h1"].as_str(), r["h2"].as_str()), (h1, h2));
        close(p, num(r, "scale_factor"), 1.35, 1e-14);
    }
    // The scaled suite's arithmetic mean of RotD100 at 1 s: 0.9 × 0.6 g.
    let scaled = csv_rows(&out.join("scaled_suite.csv"));
    let at1 = scaled
        .iter()
        .find(|r| r["measure"] == "rotd100_psa_g" && r["period_s"] == "1")
        .unwrap();
    close("scaled mean at 1 s", num(at1, "mean"), 0.54, 1e-14);
    let svg = std::fs::read_to_string(out.join("scaled_suite.svg")).unwrap();
    assert!(svg.contains("90 % of target") && svg.contains("RotD100 PSA (g)"));

    // lsq: a factor per pair on its RotD100, ln f = mean(ln target − ln RotD100), over
    // --t1 1 = 0.2-2 s: 0.5, 1 and 2 s. P1: f = 2, P2: f = 1, both misfit 0. P3, ratios
    // 2, 0.5, 2: ln f = −(ln2 − ln2 + ln2)/3 = −ln2/3; ln(f·ratio) = 2ln2/3, −4ln2/3,
    // 2ln2/3, so misfit = √((4 + 16 + 4)/27)·ln2 = (√8/3)·ln2.
    let out = dir.path().join("lsq");
    qs().arg("scale")
        .arg(&rotd)
        .arg("--target")
        .arg(&target)
        .args(["--t1", "1", "--method", "lsq"])
        .arg("--out")
        .arg(&out)
        .assert()
        .success();
    let rows = csv_rows(&out.join("scale_factors.csv"));
    let want = [
        ("P1", 2.0, 0.0),
        ("P2", 1.0, 0.0),
        ("P3", (-LN_2 / 3.0).exp(), 8f64.sqrt() / 3.0 * LN_2),
    ];
    for (p, f, misfit) in want {
        let r = rows.iter().find(|r| r["pair"] == p).unwrap();
        close(&format!("{p} factor"), num(r, "scale_factor"), f, 1e-14);
        assert!(
            (num(r, "misfit_ln_rms") - misfit).abs() < 1e-14,
            "{p} misfit {} vs {misfit}",
            r["misfit_ln_rms"]
        );
    }
    // Ranked by misfit: P3 last.
    assert_eq!(rows[2]["pair"], "P3");
    // The clause on RotD50 is refused.
    qs().arg("scale")
        .arg(&rotd)
        .arg("--target")
        .arg(&target)
        .args(["--t1", "1", "--method", "asce7", "--measure", "rotd50"])
        .arg("--out")
        .arg(&out)
        .assert()
        .code(2)
        .stderr(predicate::str::contains("give --measure rotd100"));
}

#[test]
fn lsq_on_pairs_over_the_whole_fixture_range() {
    // Over 0.1-2 s (all four periods): the factors of the table above.
    let dir = tempfile::tempdir().unwrap();
    let (rotd, _) = write_fixture(dir.path());
    let pairs = rotd_csv::read(&rotd).unwrap();
    let s = scale_pairs(
        &pairs,
        PairMeasure::RotD100,
        &target(),
        PeriodRange::new(0.1, 2.0).unwrap(),
        ScaleMethod::Lsq,
        Some(0.05),
    )
    .unwrap();
    let get = |p: &str| s.records.iter().find(|r| r.record == p).unwrap();
    close("P1", get("P1").scale_factor, 2.0, 1e-14);
    close("P2", get("P2").scale_factor, 1.0, 1e-14);
    close("P3", get("P3").scale_factor, 0.5f64.sqrt(), 1e-14);
    close(
        "P3 misfit",
        get("P3").misfit_ln_rms,
        LN_2 * 3f64.sqrt() / 2.0,
        1e-14,
    );
    assert!(get("P1").misfit_ln_rms < 1e-14);
}

#[test]
fn plot_cli_draws_a_pair_measure() {
    let dir = tempfile::tempdir().unwrap();
    let (rotd, _) = write_fixture(dir.path());
    let out = dir.path().join("p.svg");
    qs().arg("plot")
        .arg(&rotd)
        .args([
            "--kind",
            "psa",
            "--measure",
            "rotd100",
            "--records",
            "P1,P3",
        ])
        .arg("--out")
        .arg(&out)
        .assert()
        .success()
        .stdout(predicate::str::contains("2 pair(s), 2 curve(s)"));
    let svg = std::fs::read_to_string(&out).unwrap();
    assert!(svg.contains("2 pairs from rotd.csv, RotD100"), "{svg}");
    qs().arg("plot")
        .arg(&rotd)
        .args(["--records", "nope"])
        .arg("--out")
        .arg(&out)
        .assert()
        .code(2)
        .stderr(predicate::str::contains("no pair 'nope'"));
}

/// A component's spectrum: PSA = `k` × the target shape at the fixture's periods.
fn component(k: f64, damping: f64) -> Vec<SpectrumPoint> {
    PERIODS
        .iter()
        .zip(TARGET_G)
        .map(|(&t, a)| SpectrumPoint::from_psa_g(t, damping, k * a))
        .collect()
}

fn pair_label() -> PairLabel {
    PairLabel {
        pair: "P3".into(),
        h1: "P3_H1".into(),
        h2: "P3_H2".into(),
        event: Some("Synthetic".into()),
        station: None,
    }
}

#[test]
fn pair_plot_curves_land_where_the_numbers_say() {
    let rows = fixture_rows(PAIRS[2].3);
    let h1 = component(1.6, 0.05);
    let h2 = component(1.1, 0.05);
    let opts = PlotOptions {
        format: PlotFormat::Svg,
        axes: Axes::Log,
        length_unit: LengthUnit::Cm,
    };
    let (c, tri) = pair_charts(&pair_label(), &rows, &h1, &h2, &opts);
    let labels: Vec<&str> = c
        .polylines
        .iter()
        .map(|p| p.label.as_deref().unwrap())
        .collect();
    assert_eq!(labels, ["H1 P3_H1", "H2 P3_H2", "RotD50", "RotD100"]);
    assert_eq!(
        c.subtitle.as_deref(),
        Some("H1 P3_H1 · H2 P3_H2 · Synthetic")
    );
    // RotD100 at 1 s is 0.5·0.6 = 0.3 g; RotD50 0.7 of it; H1 at 2 s 1.6·0.3 = 0.48 g. The
    // T = 0 row has no log position: 4 points each, period ascending.
    let at = |i: usize, t: f64| c.polylines[i].points.iter().find(|p| p.0 == t).unwrap().1;
    close("RotD100(1 s)", at(3, 1.0), 0.3, 1e-14);
    close("RotD50(1 s)", at(2, 1.0), 0.21, 1e-14);
    close("H1(2 s)", at(0, 2.0), 0.48, 1e-14);
    // Pixel: independent of the chart's mapping, log-linear between the axis edges.
    let frac = |v: f64, lo: f64, hi: f64| (v.log10() - lo.log10()) / (hi.log10() - lo.log10());
    let runs = c.polyline_px(3);
    let px = runs.iter().flatten().collect::<Vec<_>>()[2];
    let want = (
        c.plot.x_px + frac(1.0, c.x.min, c.x.max) * c.plot.width_px,
        c.plot.y_px + (1.0 - frac(0.3, c.y.min, c.y.max)) * c.plot.height_px,
    );
    assert!(
        (px.0 - want.0).abs() < 1e-9 && (px.1 - want.1).abs() < 1e-9,
        "{px:?} vs {want:?}"
    );
    // Components thinner than the measures, colours one per kind.
    assert!(c.polylines[0].style.width_px < c.polylines[3].style.width_px);
    let colours: std::collections::HashSet<&str> =
        c.polylines.iter().map(|p| p.style.color.as_str()).collect();
    assert_eq!(colours.len(), 4);
    // Tripartite: RotD50 PSV = ω·SD in cm/s; at 1 s, 2π·SD = 0.21 g·T/(2π).
    let psv = tri.chart.polylines[0]
        .points
        .iter()
        .find(|p| p.0 == 1.0)
        .unwrap()
        .1;
    close(
        "RotD50 PSV(1 s)",
        psv,
        100.0 * 0.21 * G_MPS2 / (2.0 * PI),
        1e-13,
    );
    assert_eq!(
        tri.chart.polylines[0].label.as_deref(),
        Some("RotD50, ξ = 5%")
    );
    assert_eq!(tri.chart.polylines[0].points.len(), 4);
    assert!(tri.chart.x.min <= 0.1 && tri.chart.x.max >= 2.0);
}

#[test]
fn pair_plots_at_two_dampings_keep_colours_and_dash_the_second() {
    let mut rows = Vec::new();
    for d in [0.05, 0.02] {
        for (&t, a) in PERIODS.iter().zip(TARGET_G) {
            rows.push(row(d, t, a));
        }
    }
    let h1: Vec<SpectrumPoint> = [component(1.0, 0.05), component(1.3, 0.02)].concat();
    let h2: Vec<SpectrumPoint> = [component(0.9, 0.05), component(1.2, 0.02)].concat();
    let opts = PlotOptions {
        format: PlotFormat::Both,
        axes: Axes::Linear,
        length_unit: LengthUnit::M,
    };
    let (c, tri) = pair_charts(&pair_label(), &rows, &h1, &h2, &opts);
    assert_eq!(c.polylines.len(), 8);
    assert_eq!(c.polylines[7].label.as_deref(), Some("RotD100, ξ = 2%"));
    assert_eq!(c.polylines[3].style.color, c.polylines[7].style.color);
    assert_eq!(c.polylines[3].style.dash, None);
    assert!(c.polylines[7].style.dash.is_some());
    // H1 at 2 %, 0.5 s: 1.3 g, from the 2 % component rows only.
    let h1_2 = &c.polylines[4].points;
    assert_eq!(h1_2.len(), 4);
    close("H1 2% (0.5 s)", h1_2[1].1, 1.3, 1e-14);
    assert_eq!(tri.chart.polylines.len(), 2);
    // Rendered and written where the layout puts pair plots.
    let plots = pair_plots(&pair_label(), &rows, &h1, &h2, &opts)
        .unwrap()
        .unwrap();
    let png = plots.rotd.png.as_ref().unwrap();
    assert!(png.starts_with(b"\x89PNG"));
    let dir = tempfile::tempdir().unwrap();
    let layout = RunLayout::new(dir.path());
    let written = PairPlotFiles(&plots).write(&layout, "P").unwrap();
    assert_eq!(written.len(), 4);
    for f in PairFile::ALL {
        assert!(written.contains(&layout.pair_file("P", f)), "{f:?}");
    }
    assert!(
        std::fs::read_to_string(dir.path().join("plots/P.rotd.svg"))
            .unwrap()
            .contains("RotD100, ξ = 2%")
    );
    let none = PlotOptions {
        format: PlotFormat::None,
        ..opts
    };
    assert!(
        pair_plots(&pair_label(), &rows, &h1, &h2, &none)
            .unwrap()
            .is_none()
    );
}
