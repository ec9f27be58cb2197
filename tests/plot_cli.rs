//! `quakespec plot` end to end on a spectra.csv written here from synthetic points (not
//! by `compute`: the plot command must work from any spectra file written before).

use std::f64::consts::PI;
use std::path::Path;

use assert_cmd::Command;
use predicates::prelude::*;
use quakespec::output::SpectraCsvWriter;
use quakespec::spectra::SpectrumPoint;
use quakespec::units::{G_MPS2, LengthUnit};

fn points(scale: f64) -> Vec<SpectrumPoint> {
    [0.02, 0.05]
        .iter()
        .flat_map(|&damping| {
            (0..=40).map(move |i| {
                let period_s = 0.02 * 10f64.powf(i as f64 * 2.7 / 40.0);
                let psv_mps = scale * (0.05 / damping) * period_s / (0.3 + period_s * period_s);
                let psa_g = psv_mps * 2.0 * PI / period_s / G_MPS2;
                SpectrumPoint::from_psa_g(period_s, damping, psa_g)
            })
        })
        .collect()
}

fn write_spectra(dir: &Path) -> std::path::PathBuf {
    let csv = dir.join("spectra.csv");
    let mut w = SpectraCsvWriter::create(&csv, LengthUnit::In).unwrap();
    w.write_record("RSN1_H1", &points(1.0)).unwrap();
    w.write_record("RSN1_H2", &points(0.7)).unwrap();
    w.write_record("other", &points(0.2)).unwrap();
    w.finish().unwrap();
    csv
}

fn quakespec() -> Command {
    Command::cargo_bin("quakespec").unwrap()
}

#[test]
fn plots_every_record_by_default_next_to_the_file() {
    let dir = tempfile::tempdir().unwrap();
    let csv = write_spectra(dir.path());
    quakespec().arg("plot").arg(&csv).assert().success();
    let out = dir.path().join("plot.tripartite.svg");
    let svg = std::fs::read_to_string(&out).unwrap();
    quakespec::plot::png::parse_svg(&svg).expect("valid SVG");
    for id in ["RSN1_H1", "RSN1_H2", "other"] {
        assert!(
            svg.contains(&format!(">{id}, ξ = 5%</text>")),
            "{id} not in legend"
        );
    }
    // The file's length unit (inches) labels the axes and the SD diagonals.
    assert!(svg.contains("PSV (in/s)"));
    assert!(svg.contains(" in</text>"));
    assert_eq!(svg.matches("<polyline").count(), 6);
}

#[test]
fn selected_records_other_kinds_and_png() {
    let dir = tempfile::tempdir().unwrap();
    let csv = write_spectra(dir.path());
    let out = dir.path().join("sub/psa.svg");
    quakespec()
        .args(["plot", "--records", "RSN1_H2,other", "--kind", "psa"])
        .args(["--axes", "linear", "--out"])
        .arg(&out)
        .arg(&csv)
        .assert()
        .success();
    let svg = std::fs::read_to_string(&out).unwrap();
    quakespec::plot::png::parse_svg(&svg).unwrap();
    assert!(svg.contains(">other, ξ = 2%</text>"));
    assert!(!svg.contains("RSN1_H1"));
    assert_eq!(svg.matches("<polyline").count(), 4);

    quakespec()
        .args(["plot", "--kind", "sd", "--format", "png"])
        .arg(&csv)
        .assert()
        .success();
    let png = std::fs::read(dir.path().join("plot.sd.png")).unwrap();
    let mut reader = ::png::Decoder::new(std::io::Cursor::new(png))
        .read_info()
        .unwrap();
    let mut buf = vec![0; reader.output_buffer_size()];
    let info = reader.next_frame(&mut buf).unwrap();
    assert!(info.width > 1000 && info.height > 800);
    assert!(buf[..info.buffer_size()].iter().any(|&b| b < 128));
}

#[test]
fn unknown_record_is_a_usage_error_naming_it() {
    let dir = tempfile::tempdir().unwrap();
    let csv = write_spectra(dir.path());
    quakespec()
        .args(["plot", "--records", "RSN1_H1,nope"])
        .arg(&csv)
        .assert()
        .code(2)
        .stderr(predicate::str::contains("'nope'").and(predicate::str::contains("RSN1_H1")));
    assert!(!dir.path().join("plot.tripartite.svg").exists());
    quakespec()
        .args(["plot", "--kind", "spaghetti"])
        .arg(&csv)
        .assert()
        .code(2);
    quakespec()
        .arg("plot")
        .arg(dir.path().join("missing.csv"))
        .assert()
        .code(2)
        .stderr(predicate::str::contains("missing.csv"));
}

/// Issue 8, class 7: an id with a comma is named by giving `--records` once per id; the
/// comma list still works for ids without commas, and the two combine.
#[test]
fn records_option_names_ids_with_commas() {
    let dir = tempfile::tempdir().unwrap();
    let csv = dir.path().join("spectra.csv");
    let mut w = SpectraCsvWriter::create(&csv, LengthUnit::M).unwrap();
    for (id, k) in [("RSN1,H1", 1.0), ("RSN1", 0.7), ("H1", 0.5), ("other", 0.2)] {
        w.write_record(id, &points(k)).unwrap();
    }
    w.finish().unwrap();
    let out = dir.path().join("p.svg");
    quakespec()
        .args(["plot", "--records", "RSN1,H1", "--records", "other,H1"])
        .arg("--out")
        .arg(&out)
        .arg(&csv)
        .assert()
        .success()
        .stdout(predicate::str::contains("3 record(s)"));
    let svg = std::fs::read_to_string(&out).unwrap();
    // "RSN1,H1" is an id of the file: taken whole, not as RSN1 and H1.
    assert!(svg.contains(">RSN1,H1, ξ = 5%</text>"));
    assert!(!svg.contains(">RSN1, ξ = 5%</text>"));
    assert!(svg.contains(">other, ξ = 5%</text>") && svg.contains(">H1, ξ = 5%</text>"));
    assert_eq!(svg.matches("<polyline").count(), 6);
}
