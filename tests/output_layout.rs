//! Issue 8, class 5, end to end: records whose ids are the names of the run's own files,
//! or of each other's (`X.tripartite` beside `X`), or unsafe, or too long for a file
//! name, all get files of their own, and the run-level files stay the run's.

use std::collections::{BTreeMap, HashSet};
use std::path::Path;

use assert_cmd::Command;
use quakespec::output::{RecordFile, RunLayout, spectra_csv};

fn sample() -> std::path::PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("data/records/csv/elcentro_chopra.csv")
}

#[test]
fn hostile_record_ids_cannot_overwrite_run_files_or_each_other() {
    let input = tempfile::tempdir().unwrap();
    let long = "x".repeat(245); // 249 characters with ".csv"
    let ids = [
        "spectra",
        "records",
        "suite",
        "plots",
        "X",
        "X.tripartite",
        "X.spectra",
        "a,b",
        "say \"hi\"",
        "two\nlines",
        "CON",
        "A",
        "a",
        "x~0123456789abcdef",
        "naïve 東京",
        &long,
    ];
    for id in ids {
        std::fs::copy(sample(), input.path().join(format!("{id}.csv"))).unwrap();
    }
    let out = tempfile::tempdir().unwrap();
    Command::cargo_bin("quakespec")
        .unwrap()
        .env("XDG_RUNTIME_DIR", std::env::temp_dir())
        .args([
            "compute",
            "--backend",
            "cpu",
            "--periods",
            "0,0.1,1",
            "--suite",
        ])
        .arg("--out")
        .arg(out.path())
        .arg(input.path())
        .assert()
        .success();

    // The run-level files are the run's: spectra.csv has every record, ids intact.
    let layout = RunLayout::new(out.path());
    let table = spectra_csv::read(&layout.spectra_csv()).unwrap();
    let got: HashSet<&str> = table.record_ids().into_iter().collect();
    // Ids are unique regardless of case (their files would meet on macOS and Windows):
    // `a.csv` comes after `A.csv` in the folder's order, so it is `a~2`.
    let ids = ids.map(|id| if id == "a" { "a~2" } else { id });
    let want: HashSet<&str> = ids.into_iter().collect();
    assert_eq!(got, want);
    let first = |p: &Path| {
        std::fs::read_to_string(p)
            .unwrap()
            .lines()
            .next()
            .unwrap()
            .to_string()
    };
    assert!(first(&layout.records_csv()).starts_with("record,source,format,"));
    assert!(first(&layout.suite_csv()).starts_with("damping,period_s,measure,count,"));

    // Each record's file holds that record's rows: no record wrote over another's.
    let spectra = std::fs::read_to_string(layout.spectra_csv()).unwrap();
    let mut rows: BTreeMap<String, Vec<String>> = BTreeMap::new();
    let mut r = csv::ReaderBuilder::new().from_reader(spectra.as_bytes());
    for rec in r.records() {
        let rec = rec.unwrap();
        let fields: Vec<&str> = rec.iter().skip(1).collect();
        rows.entry(rec[0].to_string())
            .or_default()
            .push(fields.join(","));
    }
    for id in ids {
        let per = std::fs::read_to_string(layout.record_file(id, RecordFile::SpectraCsv)).unwrap();
        let per: Vec<&str> = per.lines().skip(1).collect();
        assert_eq!(per, rows[id], "{id:?}");
        for f in [
            RecordFile::TripartiteSvg,
            RecordFile::SpectraSvg,
            RecordFile::TripartiteCsv,
        ] {
            let p = layout.record_file(id, f);
            assert!(p.is_file(), "{id:?}: {}", p.display());
            if f == RecordFile::TripartiteSvg {
                // The plot is titled with its own record's id.
                let svg = std::fs::read_to_string(&p).unwrap();
                let title = quakespec::plot::chart::esc(id);
                assert!(
                    id.contains('\n') || svg.contains(&format!(">{title}</text>")),
                    "{id:?}"
                );
            }
        }
    }
    // Exactly one file per record and kind, nothing else in the folders.
    let count = |d: std::path::PathBuf| std::fs::read_dir(d).unwrap().count();
    assert_eq!(count(layout.records_dir()), ids.len());
    assert_eq!(count(layout.plots_dir()), 3 * ids.len());
    let mut top: Vec<String> = std::fs::read_dir(out.path())
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    top.sort();
    assert_eq!(
        top,
        [
            "pairs.csv",
            "plots",
            "problems.csv",
            "records",
            "records.csv",
            "rotd.csv",
            "run.json",
            "spectra.csv",
            "suite.csv",
            "suite.svg"
        ]
    );
    // One-channel text files are never paired (--pairs auto): the pair tables are written,
    // a header and no rows, so a run's set of files does not depend on what it found.
    for f in ["pairs.csv", "rotd.csv"] {
        let text = std::fs::read_to_string(out.path().join(f)).unwrap();
        assert_eq!(text.lines().count(), 1, "{f}: {text}");
        assert!(text.starts_with("pair,h1,h2,damping,"), "{f}: {text}");
    }
}
