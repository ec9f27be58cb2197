//! Horizontal pairs end to end through the binary: which records pair, what rotd.csv,
//! pairs.csv and records.csv say, and PEER's published RotD50 read back from the file.

mod common;

use std::collections::HashMap;
use std::path::Path;

use assert_cmd::Command;
use predicates::prelude::*;

fn quakespec() -> Command {
    Command::cargo_bin("quakespec").unwrap()
}

/// A CSV file as maps from column name to value, one per row.
fn table(path: &Path) -> Vec<HashMap<String, String>> {
    let mut r = csv::Reader::from_path(path).unwrap();
    let header: Vec<String> = r.headers().unwrap().iter().map(String::from).collect();
    r.records()
        .map(|row| {
            let row = row.unwrap();
            header
                .iter()
                .cloned()
                .zip(row.iter().map(String::from))
                .collect()
        })
        .collect()
}

/// The sample records hold eight horizontal pairs; every other record (verticals, single
/// components, text files) stays unpaired, which is not an error.
#[test]
fn sample_records_form_their_eight_pairs() {
    let out = tempfile::tempdir().unwrap();
    quakespec()
        .args(["compute", "--backend", "cpu", "--plots", "none", "--out"])
        .arg(out.path())
        .arg(common::data("records"))
        .assert()
        .success()
        .stderr(predicate::str::contains("22 records done, 0 failed").and(
            predicate::str::contains("; 8 pairs (0 failed, 6 records unpaired)"),
        ));
    let rotd = table(&out.path().join("rotd.csv"));
    assert_eq!(rotd.len(), 8 * 111, "a row per pair and period");
    let mut pairs: Vec<(String, String, String)> = table(&out.path().join("pairs.csv"))
        .into_iter()
        .map(|r| (r["pair"].clone(), r["h1"].clone(), r["h2"].clone()))
        .collect();
    pairs.sort();
    let ids: Vec<&str> = pairs.iter().map(|p| p.0.as_str()).collect();
    for want in [
        "A-CAT",
        "RSN1690_NORTH151_SYL",
        "RSN6_IMPVALL.I_I-ELC",
        "RSN753_LOMAP_CLS",
        "RSN8883_14383980",
    ] {
        assert!(ids.contains(&want), "pair {want} in {ids:?}");
    }
    // h1 is the component of smaller azimuth: 090 before 180 (tests/pairs.rs checks each
    // format's rule).
    let cat = pairs.iter().find(|p| p.0 == "A-CAT").unwrap();
    assert!(
        cat.1.starts_with("A-CAT090") && cat.2.starts_with("A-CAT180"),
        "{cat:?}"
    );
    // records.csv names the pair of each of the 16 paired records, and no other.
    let records = table(&out.path().join("records.csv"));
    let paired: Vec<_> = records.iter().filter(|r| !r["pair"].is_empty()).collect();
    assert_eq!(paired.len(), 16);
    for (pair, h1, h2) in &pairs {
        for id in [h1, h2] {
            let r = records.iter().find(|r| &r["record"] == id).unwrap();
            assert_eq!(&r["pair"], pair, "{id}");
        }
    }
}

/// PEER's NGA-West2 flatfile RotD50 of RSN8883 at 5 %, read back from rotd.csv as written
/// (six significant digits): within 0.02 % at all 111 periods with the default `--peaks
/// peer` (data/oracles/README.md).
#[test]
fn rotd_csv_holds_peers_rotd50_for_rsn8883() {
    let json: serde_json::Value = serde_json::from_str(
        &std::fs::read_to_string(common::data("oracles/peer_nga_west2_RSN8883_RSN8884.json"))
            .unwrap(),
    )
    .unwrap();
    let entry = json
        .as_array()
        .unwrap()
        .iter()
        .find(|e| e["rsn"].as_u64() == Some(8883))
        .unwrap();
    let periods: Vec<f64> = entry["period"]
        .as_array()
        .unwrap()
        .iter()
        .map(|p| p.as_f64().unwrap())
        .collect();
    let want: Vec<f64> = entry["spectra"]
        .as_array()
        .unwrap()
        .iter()
        .find(|s| s["damping"].as_f64() == Some(0.05))
        .unwrap()["rotd50"]
        .as_array()
        .unwrap()
        .iter()
        .map(|v| v.as_f64().unwrap())
        .collect();
    let out = tempfile::tempdir().unwrap();
    let dir = common::data("records/peer_at2");
    quakespec()
        .args(["compute", "--backend", "cpu", "--plots", "none", "--out"])
        .arg(out.path())
        .arg(dir.join("RSN8883_14383980_13849360.AT2"))
        .arg(dir.join("RSN8883_14383980_13849090.AT2"))
        .assert()
        .success();
    let rotd = table(&out.path().join("rotd.csv"));
    assert_eq!(rotd.len(), 111);
    let mut worst = (0.0_f64, 0.0);
    for ((row, &t), &w) in rotd.iter().zip(&periods).zip(&want) {
        let period: f64 = row["period_s"].parse().unwrap();
        assert!((period - t).abs() < 1e-9, "period {period} vs {t}");
        let got: f64 = row["rotd50_psa_g"].parse().unwrap();
        let rel = (got - w).abs() / w;
        assert!(
            rel <= 2e-4,
            "RSN8883_14383980 damping 0.05 T = {t} s: RotD50 {got} g vs PEER's {w} g ({:.4} %)",
            rel * 100.0
        );
        if rel > worst.0 {
            worst = (rel, t);
        }
    }
    eprintln!(
        "rotd.csv vs PEER RotD50: worst {:.4} % at T = {} s",
        worst.0 * 100.0,
        worst.1
    );
}

/// A pairs file names the pairs, by file path or by record id, and replaces `auto`;
/// `--pairs none` writes no rotd.csv.
#[test]
fn a_pairs_file_replaces_auto_and_none_pairs_nothing() {
    let dir = common::data("records/peer_at2");
    let work = tempfile::tempdir().unwrap();
    let file = work.path().join("pairs.csv");
    std::fs::write(
        &file,
        format!(
            "pair,h1,h2\nmine,{},RSN6_IMPVALL.I_I-ELC270-hor2\n",
            dir.join("RSN6_IMPVALL.I_I-ELC180-hor1.AT2").display()
        ),
    )
    .unwrap();
    let out = work.path().join("out");
    quakespec()
        .args(["compute", "--backend", "cpu", "--plots", "none", "--pairs"])
        .arg(&file)
        .arg("--out")
        .arg(&out)
        .arg(&dir)
        .assert()
        .success()
        .stderr(predicate::str::contains("; 1 pairs (0 failed"));
    let pairs = table(&out.join("pairs.csv"));
    assert_eq!(pairs.len(), 1);
    assert_eq!(pairs[0]["pair"], "mine");
    assert_eq!(pairs[0]["h1"], "RSN6_IMPVALL.I_I-ELC180-hor1");

    quakespec()
        .args([
            "compute",
            "--backend",
            "cpu",
            "--plots",
            "none",
            "--pairs",
            "none",
        ])
        .arg("--out")
        .arg(&out)
        .arg(&dir)
        .assert()
        .success();
    assert!(!out.join("rotd.csv").exists() && !out.join("pairs.csv").exists());
}

#[test]
fn an_odd_angle_count_is_refused_before_any_work() {
    let out = tempfile::tempdir().unwrap();
    quakespec()
        .args(["compute", "--angles", "179", "--out"])
        .arg(out.path())
        .arg(common::data("records/smc"))
        .assert()
        .code(2)
        .stderr(predicate::str::contains(
            "--angles 179: give an even number",
        ));
    assert!(!out.path().join("spectra.csv").exists());
}
