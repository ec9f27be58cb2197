//! Batch runs that can be trusted unattended (issue 8): each class of trouble seen on
//! folders nobody had looked at, with cases made for it, through the binary. Every test
//! here failed on the main of 2026-12-15 (the first line of each says how).

mod common;

use std::io::Write;
use std::path::{Path, PathBuf};
use std::process::Stdio;
use std::time::{Duration, Instant};

use assert_cmd::Command;
use predicates::prelude::*;

const SYL090: &str = "records/peer_at2/RSN1690_NORTH151_SYL090-hor1.AT2";
const SYL360: &str = "records/peer_at2/RSN1690_NORTH151_SYL360-hor2.AT2";
const CSV: &str = "records/csv/elcentro_chopra.csv";
const V2: &str = "records/csmip_v2/CE58667.V2";

fn quakespec() -> Command {
    Command::cargo_bin("quakespec").unwrap()
}

fn text(path: &Path) -> String {
    std::fs::read_to_string(path).unwrap_or_else(|e| panic!("{}: {e}", path.display()))
}

fn data_rows(path: &Path) -> usize {
    text(path).lines().count() - 1
}

fn copy(sample: &str, dir: &Path, name: &str) -> PathBuf {
    let p = dir.join(name);
    std::fs::copy(common::data(sample), &p).unwrap();
    p
}

/// Temporary files a run leaves anywhere under `dir`.
fn temporaries(dir: &Path) -> Vec<PathBuf> {
    let mut out = Vec::new();
    let mut stack = vec![dir.to_path_buf()];
    while let Some(d) = stack.pop() {
        for e in std::fs::read_dir(&d).unwrap() {
            let p = e.unwrap().path();
            if p.is_dir() {
                stack.push(p);
            } else if p.to_string_lossy().ends_with(".tmp") {
                out.push(p);
            }
        }
    }
    out
}

/// The ids in a run's records.csv, in order.
fn ids(out: &Path) -> Vec<String> {
    let mut r = csv::Reader::from_path(out.join("records.csv")).unwrap();
    r.records().map(|r| r.unwrap()[0].to_string()).collect()
}

fn column(out: &Path, file: &str, col: usize) -> Vec<String> {
    let mut r = csv::Reader::from_path(out.join(file)).unwrap();
    r.records().map(|r| r.unwrap()[col].to_string()).collect()
}

fn compute(out: &Path) -> Command {
    let mut c = quakespec();
    c.args([
        "compute",
        "--backend",
        "cpu",
        "--periods",
        "0.1,0.5,2",
        "--plots",
        "none",
    ])
    .arg("--out")
    .arg(out);
    c
}

// ---- 1. A crash inside one record loses nothing else -----------------------------------

/// Main panicked in the reader thread: the batch's good records vanished, exit 0.
#[test]
fn an_absurd_npts_fails_its_file_alone_and_the_batch_goes_on() {
    let input = tempfile::tempdir().unwrap();
    copy(SYL090, input.path(), "good.AT2");
    let at2 = text(&common::data(SYL090));
    for (name, npts) in [
        ("huge.AT2", "100000000000000000000"),
        ("big.AT2", "100000000000"),
    ] {
        let bad = at2.replacen("NPTS=   1000", &format!("NPTS= {npts}"), 1);
        std::fs::write(input.path().join(name), bad).unwrap();
    }
    let out = tempfile::tempdir().unwrap();
    compute(out.path())
        .arg(input.path())
        .assert()
        .code(1)
        .stderr(
            predicate::str::contains("huge.AT2:4:")
                .and(predicate::str::contains("big.AT2:4:"))
                .and(predicate::str::contains("1 records done, 2 failed")),
        );
    assert_eq!(ids(out.path()), ["good"]);
    assert_eq!(data_rows(&out.path().join("spectra.csv")), 3);
    assert_eq!(column(out.path(), "problems.csv", 1), ["failed", "failed"]);
    assert!(temporaries(out.path()).is_empty());
}

/// Main aborted on the allocation and left `.quakespec-*.tmp` files.
#[test]
fn an_absurd_tail_fails_each_record_and_leaves_no_temporaries() {
    let out = tempfile::tempdir().unwrap();
    compute(out.path())
        .args(["--tail", "1e12"])
        .arg(common::data(SYL090))
        .assert()
        .code(1)
        .stderr(predicate::str::contains("give a shorter --tail"));
    assert!(temporaries(out.path()).is_empty());
    assert_eq!(data_rows(&out.path().join("spectra.csv")), 0);
}

// ---- 2. What is not a record is counted, and a run that computes nothing says so ------

/// Main said "skipped" for each and exited 0.
#[test]
fn named_files_that_are_not_records_fail_and_the_others_are_computed() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let good = copy(SYL090, d, "good.AT2");
    let named: Vec<(PathBuf, &str)> = [
        ("junk.bin", &[0u8, 159, 146, 150, 7, 7, 0, 1][..]),
        (
            "notes.txt",
            b"These are the records of the 1994 survey, see below.\n",
        ),
        ("header.csv", b"time_s,accel_g\n"),
        (
            "three.csv",
            b"t,a,b\n0,0.1,0.2\n0.01,0.2,0.3\n0.02,0.1,0.1\n",
        ),
    ]
    .iter()
    .map(|(n, c)| {
        std::fs::write(d.join(n), c).unwrap();
        (d.join(n), *n)
    })
    .collect();
    let out = tempfile::tempdir().unwrap();
    let mut cmd = compute(out.path());
    cmd.arg(&good).arg(d.join("missing.AT2"));
    for (p, _) in &named {
        cmd.arg(p);
    }
    let assert = cmd.assert().code(1);
    let stderr = String::from_utf8_lossy(&assert.get_output().stderr).into_owned();
    for (_, n) in &named {
        assert!(stderr.contains(n), "{n} not reported:\n{stderr}");
    }
    assert!(stderr.contains("missing.AT2"), "{stderr}");
    assert!(stderr.contains("1 records done, 5 failed"), "{stderr}");
    assert_eq!(ids(out.path()), ["good"]);
}

/// Main: "0 records done, 0 failed", exit 0.
#[test]
fn a_folder_with_nothing_readable_computes_nothing_and_exits_2() {
    let dir = tempfile::tempdir().unwrap();
    std::fs::write(dir.path().join("README.md"), "# my records\n").unwrap();
    copy(SYL090, dir.path(), "RSN1690_NORTH151_SYL090-hor1.VT2");
    std::fs::write(
        dir.path().join("RSN1690_SearchResults.csv"),
        "Result ID,Record Sequence Number,Scale Factor\n1,1690,1.0\n",
    )
    .unwrap();
    let out = tempfile::tempdir().unwrap();
    compute(out.path())
        .arg(dir.path())
        .assert()
        .code(2)
        .stderr(predicate::str::contains(
            "0 records done, 0 failed, 3 not records",
        ));
    assert_eq!(column(out.path(), "problems.csv", 1), ["not_a_record"; 3]);
}

/// Main skipped PEER's companions with a "skipped:" line each and counted nothing.
#[test]
fn peer_companions_and_documentation_in_a_folder_are_counted_not_failed() {
    let dir = tempfile::tempdir().unwrap();
    copy(SYL090, dir.path(), "RSN1690_NORTH151_SYL090-hor1.AT2");
    copy(SYL090, dir.path(), "RSN1690_NORTH151_SYL090-hor1.VT2");
    copy(SYL090, dir.path(), "RSN1690_NORTH151_SYL090-hor1.DT2");
    std::fs::write(dir.path().join("readme.txt"), "PEER NGA-West2 download\n").unwrap();
    let out = tempfile::tempdir().unwrap();
    compute(out.path())
        .arg(dir.path())
        .assert()
        .success()
        .stderr(predicate::str::contains(
            "1 records done, 0 failed, 3 not records",
        ));
}

/// Main read its own spectra.csv back as a record on the second run into a folder inside
/// the input folder.
#[test]
fn the_output_folder_inside_an_input_folder_is_not_read() {
    let dir = tempfile::tempdir().unwrap();
    copy(SYL090, dir.path(), "a.AT2");
    let out = dir.path().join("out");
    for _ in 0..2 {
        quakespec()
            .args([
                "compute",
                "--backend",
                "cpu",
                "--periods",
                "0.1,1",
                "--suite",
                "--out",
            ])
            .arg(&out)
            .arg(dir.path())
            .assert()
            .success()
            .stderr(predicate::str::contains(
                "1 records done, 0 failed, 0 not records",
            ));
    }
}

// ---- 3. Compressed downloads ------------------------------------------------------------

fn zip(members: &[(&str, Vec<u8>)]) -> Vec<u8> {
    let mut w = zip::ZipWriter::new(std::io::Cursor::new(Vec::new()));
    for (name, content) in members {
        let opts = zip::write::SimpleFileOptions::default()
            .compression_method(zip::CompressionMethod::Deflated);
        w.start_file(*name, opts).unwrap();
        w.write_all(content).unwrap();
    }
    w.finish().unwrap().into_inner()
}

fn gzip(content: &[u8]) -> Vec<u8> {
    let mut e = flate2::write::GzEncoder::new(Vec::new(), flate2::Compression::fast());
    e.write_all(content).unwrap();
    e.finish().unwrap()
}

fn tar_gz(members: &[(&str, Vec<u8>)]) -> Vec<u8> {
    let mut b = tar::Builder::new(Vec::new());
    for (name, content) in members {
        let mut h = tar::Header::new_gnu();
        h.set_size(content.len() as u64);
        h.set_mode(0o644);
        h.set_cksum();
        b.append_data(&mut h, name, &content[..]).unwrap();
    }
    gzip(&b.into_inner().unwrap())
}

/// Main skipped .zip and .gz in folders and called them unrecognized when named.
#[test]
fn zip_tar_gz_and_gz_downloads_are_read_as_they_come() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let at2 = std::fs::read(common::data(SYL090)).unwrap();
    let at2b = std::fs::read(common::data(SYL360)).unwrap();
    let v2 = std::fs::read(common::data(V2)).unwrap();
    std::fs::write(
        d.join("peer.zip"),
        zip(&[
            ("RSN1690/RSN1690_NORTH151_SYL090-hor1.AT2", at2.clone()),
            ("RSN1690/RSN1690_NORTH151_SYL360-hor2.AT2", at2b),
            ("RSN1690/RSN1690_NORTH151_SYL090-hor1.VT2", at2.clone()),
            (
                "RSN1690/_SearchResults.csv",
                b"Result ID,RSN\n1,1690\n".to_vec(),
            ),
        ]),
    )
    .unwrap();
    std::fs::write(d.join("nied.tar.gz"), tar_gz(&[("CE58667.V2", v2)])).unwrap();
    std::fs::write(d.join("SYL.AT2.gz"), gzip(&at2)).unwrap();
    let out = tempfile::tempdir().unwrap();
    compute(out.path())
        .arg(d)
        .assert()
        .success()
        .stderr(predicate::str::contains(
            "6 records done, 0 failed, 2 not records",
        ));
    assert_eq!(
        ids(out.path()),
        [
            "SYL",
            "CE58667_1",
            "CE58667_2",
            "CE58667_3",
            "RSN1690_NORTH151_SYL090-hor1",
            "RSN1690_NORTH151_SYL360-hor2"
        ]
    );
    let sources = column(out.path(), "records.csv", 1);
    let zip_source = d.join("peer.zip!RSN1690/RSN1690_NORTH151_SYL090-hor1.AT2");
    assert_eq!(sources[4], zip_source.display().to_string());
    // A member's spectra are the plain file's, to the byte.
    let plain = tempfile::tempdir().unwrap();
    compute(plain.path())
        .arg(common::data(SYL090))
        .assert()
        .success();
    assert_eq!(
        text(&out.path().join("records/RSN1690_NORTH151_SYL090-hor1.csv")),
        text(
            &plain
                .path()
                .join("records/RSN1690_NORTH151_SYL090-hor1.csv")
        )
    );
    assert_eq!(
        text(&out.path().join("records/SYL.csv")),
        text(
            &plain
                .path()
                .join("records/RSN1690_NORTH151_SYL090-hor1.csv")
        )
    );
}

#[test]
fn a_truncated_archive_fails_naming_it_and_keeps_what_came_before() {
    let dir = tempfile::tempdir().unwrap();
    let at2 = std::fs::read(common::data(SYL090)).unwrap();
    let whole = tar_gz(&[("a.AT2", at2.clone()), ("b.AT2", at2)]);
    let cut = &whole[..whole.len() * 3 / 4];
    let p = dir.path().join("cut.tar.gz");
    std::fs::write(&p, cut).unwrap();
    let out = tempfile::tempdir().unwrap();
    compute(out.path())
        .arg(&p)
        .assert()
        .code(1)
        .stderr(predicate::str::contains("cut.tar.gz").and(predicate::str::contains("truncated")));
    assert_eq!(ids(out.path()), ["a"]);
}

// ---- 4. Text as spreadsheets and old Macs write it -------------------------------------

/// Main dropped the first sample after a BOM (a wrong record, exit 0) and did not see CR
/// line ends; decimal commas were not read.
#[test]
fn bom_cr_and_decimal_comma_csvs_give_the_spectra_of_the_plain_file() {
    let dir = tempfile::tempdir().unwrap();
    let plain = text(&common::data(CSV));
    let decimal_comma: String = plain
        .lines()
        .map(|l| {
            if l.starts_with(|c: char| c.is_ascii_digit() || c == '-') {
                l.replace(',', ";").replace('.', ",")
            } else {
                l.replace(',', ";")
            }
        })
        .map(|l| l + "\r\n")
        .collect();
    let variants = [
        ("bom.csv", format!("\u{feff}{plain}")),
        ("cr.csv", plain.replace('\n', "\r")),
        ("comma.csv", decimal_comma),
    ];
    for (name, content) in &variants {
        std::fs::write(dir.path().join(name), content).unwrap();
    }
    std::fs::write(dir.path().join("plain.csv"), &plain).unwrap();
    let out = tempfile::tempdir().unwrap();
    compute(out.path())
        .arg(dir.path())
        .assert()
        .success()
        .stderr(predicate::str::contains("4 records done, 0 failed"));
    let want = text(&out.path().join("records/plain.csv"));
    for (name, _) in &variants {
        let id = name.trim_end_matches(".csv");
        assert_eq!(
            text(&out.path().join(format!("records/{id}.csv"))),
            want,
            "{name}"
        );
    }
}

// ---- 5. Outputs that cannot overwrite each other ----------------------------------------

/// Main followed the loop 41 times and computed one record 41 times.
#[cfg(unix)]
#[test]
fn a_symlink_loop_and_a_file_given_twice_compute_each_record_once() {
    let dir = tempfile::tempdir().unwrap();
    let sub = dir.path().join("sub");
    std::fs::create_dir(&sub).unwrap();
    let rec = copy(SYL090, &sub, "x.AT2");
    std::os::unix::fs::symlink(dir.path(), sub.join("loop")).unwrap();
    let out = tempfile::tempdir().unwrap();
    compute(out.path())
        .arg(dir.path())
        .arg(&rec)
        .assert()
        .success()
        .stderr(
            predicate::str::contains("1 records done")
                .and(predicate::str::contains("note: "))
                .and(predicate::str::contains("loop")),
        );
    assert_eq!(ids(out.path()), ["x"]);
}

/// Ids equal but for case would share files on macOS and Windows: the second is told apart.
#[test]
fn ids_equal_but_for_case_get_files_of_their_own() {
    let dir = tempfile::tempdir().unwrap();
    copy(SYL090, dir.path(), "A.AT2");
    copy(SYL360, dir.path(), "a.AT2");
    let out = tempfile::tempdir().unwrap();
    compute(out.path()).arg(dir.path()).assert().success();
    assert_eq!(ids(out.path()), ["A", "a~2"]);
    assert!(out.path().join("records/a~2.csv").is_file());
}

// ---- 6. Interrupted runs, and --resume --------------------------------------------------

/// A suite slow enough to interrupt: copies of a record, integrated by Newmark (sub-stepped,
/// ~100x the exact method's cost) over the NGA-West2 periods.
fn slow_suite(dir: &Path, n: usize) {
    for i in 0..n {
        copy(SYL090, dir, &format!("R{i:03}.AT2"));
    }
}

fn slow_compute(out: &Path) -> Command {
    let mut c = quakespec();
    c.args([
        "compute",
        "--backend",
        "cpu",
        "--method",
        "newmark-average",
        "--batch",
        "2",
        "--suite",
        // Copies of one component: nothing to pair, and every finished record is carried
        // over (a pairing run reads again a record still waiting for its partner).
        "--pairs",
        "none",
        "--out",
    ])
    .arg(out);
    c
}

/// Main left `.quakespec-*.tmp` files and no spectra.csv though hundreds of per-record
/// files were done; it had no --resume.
#[cfg(unix)]
#[test]
fn sigterm_mid_run_leaves_consistent_outputs_and_resume_finishes_the_run() {
    let input = tempfile::tempdir().unwrap();
    slow_suite(input.path(), 40);
    let full = tempfile::tempdir().unwrap();
    slow_compute(full.path())
        .arg(input.path())
        .assert()
        .success();

    let part = tempfile::tempdir().unwrap();
    let child = std::process::Command::new(assert_cmd::cargo::cargo_bin("quakespec"))
        .args(slow_compute(part.path()).get_args())
        .arg(input.path())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    // Signal once the first batch is written, long before the 20th.
    let started = Instant::now();
    while std::fs::read_dir(part.path().join("records"))
        .map(|d| d.count())
        .unwrap_or(0)
        == 0
    {
        assert!(
            started.elapsed() < Duration::from_secs(60),
            "no record written"
        );
        std::thread::sleep(Duration::from_millis(20));
    }
    let pid = child.id().to_string();
    // The shell's own kill: no procps needed on a bare CI image.
    assert!(
        std::process::Command::new("sh")
            .args(["-c", &format!("kill -TERM {pid}")])
            .status()
            .unwrap()
            .success()
    );
    let output = child.wait_with_output().unwrap();
    let stderr = String::from_utf8_lossy(&output.stderr);
    assert_eq!(output.status.code(), Some(143), "{stderr}");
    assert!(stderr.contains("interrupted by SIGTERM"), "{stderr}");
    // Consistent: the same records in spectra.csv, records.csv and records/; no temporaries;
    // no suite of part of the records.
    let done = ids(part.path());
    assert!(
        !done.is_empty() && done.len() < 40,
        "{} records",
        done.len()
    );
    let spectra_ids: std::collections::BTreeSet<String> =
        column(part.path(), "spectra.csv", 0).into_iter().collect();
    assert_eq!(spectra_ids, done.iter().cloned().collect());
    assert_eq!(
        std::fs::read_dir(part.path().join("records"))
            .unwrap()
            .count(),
        done.len()
    );
    assert!(temporaries(part.path()).is_empty());
    assert!(!part.path().join("suite.csv").exists());
    assert!(text(&part.path().join("run.json")).contains("\"status\": \"interrupted\""));

    // Other options: refused, naming them, nothing touched.
    slow_compute(part.path())
        .args(["--damping", "0.02", "--resume"])
        .arg(input.path())
        .assert()
        .code(2)
        .stderr(predicate::str::contains("dampings"));
    // Resumed: the finished records are carried over, the outputs are the uninterrupted
    // run's to the byte.
    slow_compute(part.path())
        .arg("--resume")
        .arg(input.path())
        .assert()
        .success()
        .stderr(predicate::str::contains(format!(
            "{} carried over",
            done.len()
        )));
    for f in ["spectra.csv", "records.csv", "suite.csv", "problems.csv"] {
        assert_eq!(
            text(&part.path().join(f)),
            text(&full.path().join(f)),
            "{f}"
        );
    }
    assert_eq!(
        std::fs::read_dir(part.path().join("plots"))
            .unwrap()
            .count(),
        std::fs::read_dir(full.path().join("plots"))
            .unwrap()
            .count()
    );
}

// ---- 7. The command line ----------------------------------------------------------------

/// Main: "unexpected argument '-0'", never naming --damping; repeats were accepted, then
/// broke --suite after the work was done.
#[test]
fn values_with_a_minus_and_repeats_are_refused_naming_the_option_before_any_work() {
    let out = tempfile::tempdir().unwrap();
    let rec = common::data(SYL090);
    for (args, needle) in [
        (["--damping", "-0.05"], "--damping: damping ratio -0.05"),
        (["--periods", "-1,0.5"], "--periods: period -1 s"),
        (["--periods", "0.1,0.2,0.10"], "period 0.1 s is given twice"),
        (
            ["--damping", "0.05,0.02,0.05"],
            "damping ratio 0.05 is given twice",
        ),
    ] {
        quakespec()
            .arg("compute")
            .args(args)
            .arg("--out")
            .arg(out.path())
            .arg(&rec)
            .assert()
            .code(2)
            .stderr(predicate::str::contains(needle));
    }
    assert_eq!(std::fs::read_dir(out.path()).unwrap().count(), 0);
}

// ---- Shards -----------------------------------------------------------------------------

/// `compute` of the bundled records into `out`, with `extra` options.
fn compute_samples(out: &Path, extra: &[&str]) {
    quakespec()
        .args(["compute", "--backend", "cpu", "--suite", "--out"])
        .arg(out)
        .args(extra)
        .arg(common::data("records"))
        .assert()
        .success();
}

fn run_shards(out: &Path, n: usize) -> Vec<PathBuf> {
    (0..n)
        .map(|i| {
            let dir = out.join(format!("shard{i}"));
            let shard = format!("{i}/{n}");
            compute_samples(&dir, &["--damping", "0.02,0.05", "--shard", &shard]);
            dir
        })
        .collect()
}

/// Files under `dir` with their content, relative names sorted.
fn tree(dir: &Path) -> Vec<(String, Vec<u8>)> {
    let mut v: Vec<(String, Vec<u8>)> = std::fs::read_dir(dir)
        .unwrap()
        .map(|e| {
            let p = e.unwrap().path();
            (
                p.file_name().unwrap().to_string_lossy().into_owned(),
                std::fs::read(&p).unwrap(),
            )
        })
        .collect();
    v.sort();
    v
}

#[test]
fn three_shards_merged_equal_the_unsharded_run() {
    let work = tempfile::tempdir().unwrap();
    let whole = work.path().join("whole");
    compute_samples(&whole, &["--damping", "0.02,0.05"]);
    let shards = run_shards(work.path(), 3);
    // Every shard holds part of the records, ids as the whole run gives them.
    let mut all: Vec<String> = shards.iter().flat_map(|s| ids(s)).collect();
    all.sort();
    let mut want = ids(&whole);
    want.sort();
    assert_eq!(all, want);
    let merged = work.path().join("merged");
    quakespec()
        .arg("merge")
        .args(&shards)
        .arg("--out")
        .arg(&merged)
        .assert()
        .success()
        .stderr(predicate::str::contains("merged 3 shards"));
    for f in ["spectra.csv", "records.csv", "suite.csv", "problems.csv"] {
        assert_eq!(text(&merged.join(f)), text(&whole.join(f)), "{f}");
    }
    assert_eq!(tree(&merged.join("records")), tree(&whole.join("records")));
    assert_eq!(tree(&merged.join("plots")), tree(&whole.join("plots")));
}

#[test]
fn merge_refuses_folders_that_are_not_every_shard_of_one_run() {
    let work = tempfile::tempdir().unwrap();
    let shards = run_shards(work.path(), 2);
    let out = work.path().join("m");
    let refuse = |dirs: &[&Path], needle: &str| {
        quakespec()
            .arg("merge")
            .args(dirs)
            .arg("--out")
            .arg(&out)
            .assert()
            .code(2)
            .stderr(predicate::str::contains(needle));
    };
    refuse(&[&shards[0]], "shards missing: 1/2");
    refuse(&[&shards[0], &shards[0]], "given twice");
    refuse(&[&shards[0], work.path()], "no run.json");
    // A shard of a run with other options.
    let other = work.path().join("other");
    compute_samples(&other, &["--damping", "0.1", "--shard", "1/2"]);
    refuse(&[&shards[0], &other], "options differ (dampings");
    // A shard that did not finish.
    let run_json = shards[1].join("run.json");
    let j = text(&run_json).replace("\"status\": \"complete\"", "\"status\": \"interrupted\"");
    std::fs::write(&run_json, j).unwrap();
    refuse(&[&shards[0], &shards[1]], "has not finished");
    assert!(!out.join("spectra.csv").exists());
}
