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

/// `compute` on the CPU, nothing paired (the shards then split records freely), no plots
/// and at periods 0.2 and 1 s unless `extra` gives others, with the options `extra`.
fn compute(input: &Path, out: &Path, extra: &[&str]) -> assert_cmd::Command {
    let mut c = qs();
    c.args(["compute", "--backend", "cpu", "--pairs", "none"]);
    if !extra.contains(&"--plots") {
        c.args(["--plots", "none"]);
    }
    if !extra.contains(&"--periods") {
        c.args(["--periods", "0.2,1"]);
    }
    c.args(extra).arg("--out").arg(out).arg(input);
    c
}

/// `quakespec inelastic` of `input` into `out` with the options `extra`, which succeeds.
fn inelastic(input: &Path, out: &Path, extra: &[&str]) {
    qs().arg("inelastic")
        .arg(input)
        .arg("--out")
        .arg(out)
        .args(extra)
        .assert()
        .success();
}

/// `compute --shard 0/2` and `1/2` of `input` with `extra` into `work`/shard0 and shard1.
fn two_shards(input: &Path, work: &Path, extra: &[&str]) -> Vec<PathBuf> {
    (0..2)
        .map(|i| {
            let dir = work.join(format!("shard{i}"));
            compute(input, &dir, extra)
                .args(["--shard", &format!("{i}/2")])
                .assert()
                .success();
            dir
        })
        .collect()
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
    .stderr(predicate::str::contains("inelastic spectra (cpu): "));
    let alone = work.path().join("inelastic");
    inelastic(
        &input,
        &alone,
        &[&["--periods", "0.2,1"], &targets[..]].concat(),
    );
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
            r#""strength_reductions":[3.0]} in that run, null asked now"#,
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

/// With targets and plots, compute draws each record's inelastic plot as `quakespec
/// inelastic` does, to the byte (the same label from the same record, the same spectra);
/// a strength-only stage (nothing to draw) and `--plots none` draw none.
#[test]
fn compute_draws_the_inelastic_command_s_record_plots() {
    let work = tempfile::tempdir().unwrap();
    let input = inputs(
        &work.path().join("in"),
        &[(SYL090, "syl090.AT2"), (ELCENTRO, "elcentro.csv")],
    );
    let run = |out: &Path, extra: &[&str]| {
        compute(&input, out, &[&["--periods", "0.5,1"], extra].concat())
            .assert()
            .success();
    };
    let targets = ["--ductility", "1,2,4"];
    let out = work.path().join("compute");
    run(&out, &[&targets[..], &["--plots", "both"]].concat());
    let alone = work.path().join("alone");
    inelastic(
        &input,
        &alone,
        &[&["--periods", "0.5,1", "--plots", "both"], &targets[..]].concat(),
    );
    for stem in ["syl090", "elcentro"] {
        let svg = format!("plots/{stem}.inelastic.svg");
        assert_eq!(text(&out.join(&svg)), text(&alone.join(&svg)), "{svg}");
        let png = format!("plots/{stem}.inelastic.png");
        assert_eq!(
            std::fs::read(out.join(&png)).unwrap(),
            std::fs::read(alone.join(&png)).unwrap(),
            "{png}"
        );
        // compute's own plots are there beside it.
        assert!(out.join(format!("plots/{stem}.tripartite.svg")).is_file());
    }
    let count = |dir: &Path| {
        std::fs::read_dir(dir.join("plots"))
            .map(|d| {
                d.filter(|e| {
                    e.as_ref()
                        .unwrap()
                        .file_name()
                        .to_string_lossy()
                        .contains(".inelastic.")
                })
                .count()
            })
            .unwrap_or(0)
    };
    let strength_only = work.path().join("strength_only");
    run(
        &strength_only,
        &["--strength-reduction", "2", "--plots", "svg"],
    );
    assert_eq!(count(&strength_only), 0);
    let no_plots = work.path().join("no_plots");
    run(&no_plots, &[&targets[..], &["--plots", "none"]].concat());
    assert_eq!(count(&no_plots), 0);
}

/// `quakespec suite RUN/inelastic.csv` of a compute run gives the inelastic_suite.csv and
/// .svg that `quakespec inelastic` writes for the same records, to the byte: the file
/// holds f̄y and Ay/g to their round-trip digits, and records.csv beside it the records'
/// PGA and PGV for the default Tc. In inches, records.csv's PGV comes back through the
/// unit, so only a given --tc is byte for byte there. Without records.csv there is no
/// Newmark–Hall comparison (a note says so); options meant for other files are refused.
#[test]
fn suite_of_compute_s_inelastic_csv_is_the_inelastic_command_s() {
    let work = tempfile::tempdir().unwrap();
    let input = inputs(
        &work.path().join("in"),
        &[(SYL090, "syl090.AT2"), (ELCENTRO, "elcentro.csv")],
    );
    let targets = ["--periods", "0.5,1", "--ductility", "1,2,4"];
    let alone = |extra: &[&str]| {
        let out = work.path().join(format!("alone{}", extra.len()));
        inelastic(&input, &out, &[&targets[..], extra].concat());
        out
    };
    let suite = |csv: &Path, out: &str, extra: &[&str]| {
        let out = work.path().join(out);
        let a = qs()
            .arg("suite")
            .arg(csv)
            .arg("--out")
            .arg(&out)
            .args(extra)
            .assert();
        (out, a)
    };
    let same = |a: &Path, b: &Path| {
        for f in ["inelastic_suite.csv", "inelastic_suite.svg"] {
            assert_eq!(text(&a.join(f)), text(&b.join(f)), "{f}");
        }
    };
    let run_m = work.path().join("run_m");
    compute(&input, &run_m, &targets).assert().success();
    let (s, a) = suite(&run_m.join("inelastic.csv"), "suite_m", &[]);
    a.success().stdout(predicate::str::contains(
        "Newmark-Hall R-mu-T at 0.05: Tc = ",
    ));
    same(&s, &alone(&[]));

    let run_in = work.path().join("run_in");
    compute(
        &input,
        &run_in,
        &[&targets[..], &["--length-unit", "in"]].concat(),
    )
    .assert()
    .success();
    let (s, a) = suite(&run_in.join("inelastic.csv"), "suite_in", &["--tc", "0.6"]);
    a.success();
    same(&s, &alone(&["--tc", "0.6"]));
    // The default Tc through records.csv's pgv_inps: the same to rounding.
    let (s_in, a) = suite(&run_in.join("inelastic.csv"), "suite_in_default", &[]);
    a.success();
    let (h, m_rows) = read_csv(&work.path().join("suite_m/inelastic_suite.csv"));
    let (_, in_rows) = read_csv(&s_in.join("inelastic_suite.csv"));
    let tc = h.iter().position(|c| c == "newmark_hall_tc_s").unwrap();
    assert_eq!(m_rows.len(), in_rows.len());
    for (m, i) in m_rows.iter().zip(&in_rows) {
        for (k, (x, y)) in m.iter().zip(i).enumerate() {
            if k >= tc && !x.is_empty() {
                let (x, y) = (common::num(x), common::num(y));
                assert!(
                    (x - y).abs() <= 1e-12 * x.abs(),
                    "{}: {x} m run, {y} in run",
                    h[k]
                );
            } else {
                assert_eq!(x, y, "{}", h[k]);
            }
        }
    }

    // Without records.csv: no comparison, said.
    let lone = work.path().join("lone");
    std::fs::create_dir_all(&lone).unwrap();
    std::fs::copy(run_m.join("inelastic.csv"), lone.join("inelastic.csv")).unwrap();
    let (s, a) = suite(&lone.join("inelastic.csv"), "suite_lone", &[]);
    a.success()
        .stderr(predicate::str::contains("no records.csv beside"));
    let (_, rows) = read_csv(&s.join("inelastic_suite.csv"));
    assert!(rows.iter().all(|r| r[tc].is_empty()), "{rows:?}");

    for (csv, extra, needle) in [
        (
            run_m.join("inelastic.csv"),
            vec!["--measure", "rotd50"],
            "leave --measure out",
        ),
        (
            run_m.join("inelastic.csv"),
            vec!["--target", "t.csv"],
            "--target",
        ),
        (
            run_m.join("spectra.csv"),
            vec!["--tc", "0.6"],
            "--tc is the Newmark",
        ),
    ] {
        let (_, a) = suite(&csv, "refused", &extra);
        a.code(2).stderr(predicate::str::contains(needle));
    }
}

/// A folder from before `uy_<L>`/`um_<L>` (an earlier quakespec wrote uy_m, um_m in
/// metres whatever `--length-unit`) is not resumed or merged under the new header: its
/// rows would be mislabelled. Both refusals name the file, both headers and what to do.
#[test]
fn earlier_metre_columns_are_not_carried_under_another_unit() {
    let work = tempfile::tempdir().unwrap();
    let opts = ["--strength-reduction", "3", "--length-unit", "cm"];
    let input = inputs(&work.path().join("in"), &[(SYL090, "c.AT2")]);
    let make_old = |dir: &Path| {
        let path = dir.join("inelastic.csv");
        let t = text(&path);
        assert!(t.contains(",uy_cm,um_cm,"), "{t}");
        std::fs::write(&path, t.replacen(",uy_cm,um_cm,", ",uy_m,um_m,", 1)).unwrap();
    };
    let part = work.path().join("part");
    compute(&input, &part, &opts).assert().success();
    make_old(&part);
    inputs(&input, &[(ELCENTRO, "a.csv")]);
    compute(&input, &part, &opts)
        .arg("--resume")
        .assert()
        .code(2)
        .stderr(predicate::str::contains("inelastic.csv"))
        .stderr(predicate::str::contains("uy_m,um_m"))
        .stderr(predicate::str::contains("uy_cm,um_cm"))
        .stderr(predicate::str::contains(
            "compute the run again without --resume",
        ));
    let shards = two_shards(&input, work.path(), &opts);
    make_old(&shards[1]);
    qs().arg("merge")
        .args(&shards)
        .arg("--out")
        .arg(work.path().join("merged"))
        .assert()
        .code(2)
        .stderr(predicate::str::contains("shard1"))
        .stderr(predicate::str::contains("uy_m,um_m"))
        .stderr(predicate::str::contains("compute it again"));
}

/// Two shards each write their records' inelastic.csv; merged, it is the whole run's. A
/// record of zeros (no inelastic rows) sorts first, so shard 0's file lacks the record
/// run.json lists before its other one. In centimetres, so the merged header must carry
/// the shards' unit (uy_cm, um_cm).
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
    let opts = [
        "--strength-reduction",
        "1.5,4",
        "--units",
        "g",
        "--length-unit",
        "cm",
    ];
    let whole = work.path().join("whole");
    compute(&input, &whole, &opts).assert().success();
    let (header, _) = read_csv(&whole.join("inelastic.csv"));
    assert_eq!(header[8..10], ["uy_cm", "um_cm"]);
    let shards = two_shards(&input, work.path(), &opts);
    for (i, dir) in shards.iter().enumerate() {
        let (_, rows) = read_csv(&dir.join("inelastic.csv"));
        // One record each: 2 periods x 2 R.
        assert_eq!(rows.len(), 4, "shard {i}");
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

/// `compute --backend gpu` runs the inelastic stage on the inelastic kernel, on the run's
/// device at its precision: its inelastic.csv is `quakespec inelastic --backend gpu`'s to
/// the byte (one kernel, one search, one row formatter) and not the CPU's (the kernel's
/// dyadic propagators round otherwise: f̄y and μ differ in the last digits; the agreement
/// with the CPU to the search's tolerance is `inelastic_cli::gpu_backend_writes_the_cpu_spectra`'s),
/// and the summary line says where it ran. `auto` keeps the stage on the CPU
/// (`AutoBackend::inelastic_gpu`). Where this machine has no f64 adapter the GPU run must
/// fail saying so, and the test is skipped with a printed reason, unless
/// QUAKESPEC_REQUIRE_GPU=1.
#[test]
fn compute_on_the_gpu_runs_the_inelastic_kernel() {
    let work = tempfile::tempdir().unwrap();
    let input = inputs(&work.path().join("in"), &[(ELCENTRO, "elcentro.csv")]);
    let spectra = [
        "--periods",
        "0.2,1",
        "--ductility",
        "2,4",
        "--strength-reduction",
        "4",
        "--scan-points",
        "11",
    ];
    let run = |backend: &str| {
        let out = work.path().join(backend);
        let a = qs()
            .args(["compute", "--pairs", "none", "--plots", "none"])
            .args(["--backend", backend, "--precision", "f64"])
            .args(spectra)
            .arg("--out")
            .arg(&out)
            .arg(&input)
            .assert();
        (a, out.join("inelastic.csv"))
    };
    let (gpu, gpu_csv) = run("gpu");
    let o = gpu.get_output().clone();
    let err = String::from_utf8_lossy(&o.stderr).to_string();
    if !o.status.success() {
        let no_adapter = err.contains("no GPU adapter") || err.contains("lacks SHADER_F64");
        assert!(no_adapter, "compute --backend gpu failed: {err}");
        assert!(!common::gpu_required(), "QUAKESPEC_REQUIRE_GPU=1: {err}");
        eprintln!("skipped: no f64 adapter here ({err})");
        return;
    }
    assert!(err.contains("inelastic spectra (gpu f64): "), "{err}");
    let alone = work.path().join("inelastic");
    inelastic(
        &input,
        &alone,
        &[&spectra[..], &["--backend", "gpu", "--precision", "f64"]].concat(),
    );
    let got = text(&gpu_csv);
    assert_eq!(got, text(&alone.join("inelastic.csv")));
    let (cpu, cpu_csv) = run("cpu");
    cpu.success()
        .stderr(predicate::str::contains("inelastic spectra (cpu): "));
    assert_ne!(got, text(&cpu_csv), "the gpu run wrote the cpu's rows");
    // auto: no hardware adapter here, or one; either way the stage stays on the CPU.
    let (auto, auto_csv) = run("auto");
    auto.success()
        .stderr(predicate::str::contains("inelastic spectra (cpu): "));
    assert_eq!(text(&auto_csv), text(&cpu_csv));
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
