//! `compute --ductility/--strength-reduction`: the inelastic stage of a batch run (issue
//! 12). Its rows are the library's, so they must equal `quakespec inelastic`'s to the byte
//! on the same inputs; a resumed run and merged shards must write what one whole run
//! writes.

mod common;

use std::path::{Path, PathBuf};

use common::{qs, read_csv};
use predicates::prelude::*;

const SYL090: &str = "records/peer_at2/RSN1690_NORTH151_SYL090-hor1.AT2";
const ELCENTRO: &str = "records/csv/elcentro_chopra.csv";

fn text(path: &Path) -> String {
    std::fs::read_to_string(path).unwrap_or_else(|e| panic!("{}: {e}", path.display()))
}

/// A folder holding copies of the sample `files` under the names given.
fn inputs(dir: &Path, files: &[(&str, &str)]) -> PathBuf {
    std::fs::create_dir_all(dir).unwrap();
    for (sample, name) in files {
        std::fs::copy(common::data(sample), dir.join(name)).unwrap();
    }
    dir.to_path_buf()
}

/// `compute` on the CPU, no plots, nothing paired (the shards then split records freely),
/// at periods 0.2 and 1 s unless `extra` gives others, with the options `extra`.
fn compute(input: &Path, out: &Path, extra: &[&str]) -> assert_cmd::Command {
    let mut c = qs();
    c.args([
        "compute",
        "--backend",
        "cpu",
        "--plots",
        "none",
        "--pairs",
        "none",
    ]);
    if !extra.contains(&"--periods") {
        c.args(["--periods", "0.2,1"]);
    }
    c.args(extra).arg("--out").arg(out).arg(input);
    c
}

/// compute's inelastic.csv is `quakespec inelastic`'s on the same records and periods, to
/// the byte (both go through `inelastic::cpu::compute` and one row formatter); period 0
/// is in spectra.csv but left out of inelastic.csv, with a note.
#[test]
fn compute_writes_the_inelastic_commands_rows_without_period_zero() {
    let work = tempfile::tempdir().unwrap();
    let input = inputs(
        &work.path().join("in"),
        &[(SYL090, "syl090.AT2"), (ELCENTRO, "elcentro.csv")],
    );
    let targets = ["--ductility", "1,2,4", "--strength-reduction", "2"];
    let out = work.path().join("compute");
    compute(
        &input,
        &out,
        &[&targets[..], &["--periods", "0,0.2,1"]].concat(),
    )
    .assert()
    .success()
    .stderr(predicate::str::contains(
        "inelastic.csv leaves out period 0 (PGA)",
    ))
    .stderr(predicate::str::contains("inelastic spectra: "));
    let alone = work.path().join("inelastic");
    qs().arg("inelastic")
        .arg(&input)
        .arg("--out")
        .arg(&alone)
        .args(["--periods", "0.2,1"])
        .args(targets)
        .assert()
        .success();
    let got = text(&out.join("inelastic.csv"));
    assert_eq!(got, text(&alone.join("inelastic.csv")));

    let (header, rows) = read_csv(&out.join("inelastic.csv"));
    // 2 records x 2 periods x (3 targets + 1 R).
    assert_eq!(rows.len(), 2 * 2 * 4, "{got}");
    let period = header.iter().position(|h| h == "period_s").unwrap();
    assert!(rows.iter().all(|r| r[period] != "0"), "{got}");
    let (sh, srows) = read_csv(&out.join("spectra.csv"));
    let sp = sh.iter().position(|h| h == "period_s").unwrap();
    assert_eq!(srows.iter().filter(|r| r[sp] == "0").count(), 2);
}

/// A run that finished part of the inputs, resumed over all of them, writes the whole
/// run's inelastic.csv: the finished records' rows copied (put after the new record's, in
/// input order), the new one's computed. One finished record is all zeros, so it has no
/// inelastic rows (nothing yields) and the record after it must still be found. Resuming
/// with other inelastic options, or without the stage, is refused naming them.
#[test]
fn resume_carries_finished_rows_and_refuses_changed_options() {
    let work = tempfile::tempdir().unwrap();
    let opts = [
        "--ductility",
        "2,4",
        "--strength-reduction",
        "3",
        "--hysteresis",
        "bilinear:0.05",
        "--units",
        "g",
    ];
    let input = inputs(&work.path().join("in"), &[(SYL090, "c.AT2")]);
    let zeros: String = (0..200)
        .map(|i| format!("{},0\n", i as f64 * 0.01))
        .collect();
    std::fs::write(input.join("b_zeros.csv"), format!("time,acc\n{zeros}")).unwrap();
    let part = work.path().join("part");
    compute(&input, &part, &opts).assert().success();
    // The record sorted first arrives after the first run.
    inputs(&input, &[(ELCENTRO, "a.csv")]);

    for (changed, needle) in [
        (
            vec![
                "--ductility",
                "2",
                "--hysteresis",
                "bilinear:0.05",
                "--units",
                "g",
            ],
            r#"inelastic: {"ductilities":[2.0,4.0],"#,
        ),
        (
            vec!["--units", "g"],
            r#""strength_reductions":[3.0]} here, null there"#,
        ),
    ] {
        compute(&input, &part, &changed)
            .arg("--resume")
            .assert()
            .code(2)
            .stderr(predicate::str::contains(needle));
    }
    compute(&input, &part, &opts)
        .arg("--resume")
        .assert()
        .success()
        .stderr(predicate::str::contains(
            "(1 computed, 2 carried over from the interrupted run)",
        ));

    let whole = work.path().join("whole");
    compute(&input, &whole, &opts).assert().success();
    let want = text(&whole.join("inelastic.csv"));
    assert_eq!(text(&part.join("inelastic.csv")), want);
    let (_, rows) = read_csv(&whole.join("inelastic.csv"));
    assert_eq!(rows.len(), 2 * 2 * 3, "{want}");
    assert!(!want.contains("b_zeros"), "{want}");
    assert_eq!(
        std::fs::read_dir(whole.join("records")).unwrap().count(),
        3,
        "every record has its spectra"
    );
    assert!(rows.iter().all(|r| r[1] == "bilinear:0.05"), "{want}");
}

/// Two shards each write their records' inelastic.csv; merged, it is the whole run's. A
/// record of zeros (no inelastic rows) sorts first, so shard 0's file lacks the record
/// run.json lists before its other one.
#[test]
fn merged_shards_give_the_whole_runs_inelastic_csv() {
    let work = tempfile::tempdir().unwrap();
    let input = inputs(
        &work.path().join("in"),
        &[(SYL090, "syl090.AT2"), (ELCENTRO, "elcentro.csv")],
    );
    let zeros: String = (0..200)
        .map(|i| format!("{},0\n", i as f64 * 0.01))
        .collect();
    std::fs::write(input.join("a_zeros.csv"), format!("time,acc\n{zeros}")).unwrap();
    let opts = ["--strength-reduction", "1.5,4", "--units", "g"];
    let whole = work.path().join("whole");
    compute(&input, &whole, &opts).assert().success();
    let mut shards = Vec::new();
    for i in 0..2 {
        let dir = work.path().join(format!("shard{i}"));
        compute(&input, &dir, &opts)
            .args(["--shard", &format!("{i}/2")])
            .assert()
            .success();
        let (_, rows) = read_csv(&dir.join("inelastic.csv"));
        // One record each: 2 periods x 2 R.
        assert_eq!(rows.len(), 4, "shard {i}");
        shards.push(dir);
    }
    let merged = work.path().join("merged");
    qs().arg("merge")
        .args(&shards)
        .arg("--out")
        .arg(&merged)
        .assert()
        .success();
    assert_eq!(
        text(&merged.join("inelastic.csv")),
        text(&whole.join("inelastic.csv"))
    );
}

/// Refused before any work, naming what to change: newmark-linear (no inelastic
/// integrator), inelastic tuning without a target list, a grid of period 0 alone, a target
/// below 1, target lists that are empty.
#[test]
fn options_without_an_inelastic_meaning_are_refused() {
    let work = tempfile::tempdir().unwrap();
    let input = inputs(&work.path().join("in"), &[(SYL090, "syl090.AT2")]);
    let out = work.path().join("out");
    for (args, needle) in [
        (
            vec!["--method", "newmark-linear", "--ductility", "2"],
            "--method newmark-linear has no inelastic integrator",
        ),
        (
            vec!["--hysteresis", "epp", "--scan-points", "20"],
            "--hysteresis, --scan-points only tune the inelastic spectra",
        ),
        (
            vec!["--periods", "0", "--ductility", "2"],
            "needs periods > 0",
        ),
        (
            vec!["--ductility", "0.5"],
            "target ductility 0.5 is below 1",
        ),
        (vec!["--ductility", ""], "give no target"),
    ] {
        compute(&input, &out, &args)
            .assert()
            .code(2)
            .stderr(predicate::str::contains(needle));
    }
    assert!(!out.exists(), "a refused run wrote {}", out.display());
}

/// Stopped by SIGTERM after its first batch, a run's inelastic.csv holds the records its
/// spectra.csv holds; resumed, the run writes what the uninterrupted one does, to the
/// byte. Newmark at 100 sub-steps a step (about 1 s a record in a test build) and a batch
/// a file keep the run going long after the first record is written.
#[cfg(unix)]
#[test]
fn sigterm_then_resume_gives_the_uninterrupted_inelastic_csv() {
    use std::time::{Duration, Instant};
    let work = tempfile::tempdir().unwrap();
    let n = 6;
    let names: Vec<String> = (0..n).map(|i| format!("R{i}.AT2")).collect();
    let files: Vec<(&str, &str)> = names.iter().map(|m| (SYL090, m.as_str())).collect();
    let input = inputs(&work.path().join("in"), &files);
    let opts = [
        "--method",
        "newmark-average",
        "--substeps",
        "100",
        "--batch",
        "1",
        "--ductility",
        "2,4",
        "--strength-reduction",
        "2",
    ];
    let whole = work.path().join("whole");
    compute(&input, &whole, &opts).assert().success();

    let part = work.path().join("part");
    let child = std::process::Command::new(assert_cmd::cargo::cargo_bin("quakespec"))
        .args(compute(&input, &part, &opts).get_args())
        .stderr(std::process::Stdio::piped())
        .spawn()
        .unwrap();
    let started = Instant::now();
    while std::fs::read_dir(part.join("records"))
        .map(|d| d.count())
        .unwrap_or(0)
        == 0
    {
        assert!(
            started.elapsed() < Duration::from_secs(60),
            "no record written"
        );
        std::thread::sleep(Duration::from_millis(10));
    }
    let kill = format!("kill -TERM {}", child.id());
    assert!(
        std::process::Command::new("sh")
            .args(["-c", &kill])
            .status()
            .unwrap()
            .success()
    );
    let output = child.wait_with_output().unwrap();
    let stderr = String::from_utf8_lossy(&output.stderr);
    assert_eq!(output.status.code(), Some(143), "{stderr}");
    let ids = |file: &str| -> Vec<String> {
        let (_, rows) = read_csv(&part.join(file));
        let mut v: Vec<String> = rows.into_iter().map(|r| r[0].clone()).collect();
        v.dedup();
        v
    };
    let done = ids("spectra.csv");
    assert!(!done.is_empty() && done.len() < n, "{} records", done.len());
    assert_eq!(ids("inelastic.csv"), done);

    compute(&input, &part, &opts)
        .arg("--resume")
        .assert()
        .success()
        .stderr(predicate::str::contains(format!(
            "{} carried over",
            done.len()
        )));
    assert_eq!(
        text(&part.join("inelastic.csv")),
        text(&whole.join("inelastic.csv"))
    );
}
