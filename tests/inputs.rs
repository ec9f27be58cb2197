//! From command-line paths to sources (issue 8, classes 2, 3 and 5): archives read directly,
//! folders walked once each, every file read once, failures that do not stop the others.

use std::io::Write;
use std::path::{Path, PathBuf};

use quakespec::record::{
    self, FileOutcome, InputFile, ReadOptions, Record, SourceOutcome, expand_inputs, read_input,
};

fn data(file: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("data/records")
        .join(file)
}

fn bytes(file: &str) -> Vec<u8> {
    std::fs::read(data(file)).unwrap()
}

const AT2: &str = "peer_at2/RSN1690_NORTH151_SYL090-hor1.AT2";
const AT2_B: &str = "peer_at2/RSN1690_NORTH151_SYL360-hor2.AT2";
const CSV: &str = "csv/elcentro_chopra.csv";
const V2: &str = "csmip_v2/CE58667.V2";

fn plain(file: &str) -> Vec<Record> {
    match record::read_file(&data(file), &ReadOptions::default()) {
        FileOutcome::Records(r) => r,
        other => panic!("{file}: {other:?}"),
    }
}

fn input(path: &Path, named: bool) -> InputFile {
    InputFile {
        path: path.to_path_buf(),
        named,
    }
}

/// (source, named, label) per outcome: "records:<ids>", the NotRecord label, or "failed".
fn summary(outcomes: &[SourceOutcome]) -> Vec<(String, bool, String)> {
    outcomes
        .iter()
        .map(|o| {
            let what = match &o.outcome {
                FileOutcome::Records(r) => {
                    let ids: Vec<&str> = r.iter().map(|r| r.id.as_str()).collect();
                    format!("records:{}", ids.join(","))
                }
                FileOutcome::NotRecord { reason } => reason.label().to_string(),
                FileOutcome::Failed(_) => "failed".into(),
            };
            (o.source.to_string_lossy().into_owned(), o.named, what)
        })
        .collect()
}

fn records(o: &SourceOutcome) -> &[Record] {
    match &o.outcome {
        FileOutcome::Records(r) => r,
        other => panic!("{}: {other:?}", o.source.display()),
    }
}

fn failure(o: &SourceOutcome) -> &record::ReadError {
    match &o.outcome {
        FileOutcome::Failed(e) => e,
        other => panic!("{}: expected a failure, got {other:?}", o.source.display()),
    }
}

fn same_samples(a: &[Record], b: &[Record]) {
    assert_eq!(a.len(), b.len());
    for (x, y) in a.iter().zip(b) {
        assert_eq!(x.id, y.id);
        assert_eq!(x.dt_s, y.dt_s);
        assert_eq!(x.accel_mps2, y.accel_mps2, "{}", x.id);
    }
}

fn gzip(content: &[u8]) -> Vec<u8> {
    let mut enc = flate2::write::GzEncoder::new(Vec::new(), flate2::Compression::fast());
    enc.write_all(content).unwrap();
    enc.finish().unwrap()
}

/// A zip of (member name, content); a name ending in '/' is a directory.
fn zip(members: &[(&str, &[u8])]) -> Vec<u8> {
    let mut w = zip::ZipWriter::new(std::io::Cursor::new(Vec::new()));
    let opts = zip::write::SimpleFileOptions::default()
        .compression_method(zip::CompressionMethod::Deflated);
    for (name, content) in members {
        if name.ends_with('/') {
            w.add_directory(*name, opts).unwrap();
        } else {
            w.start_file(*name, opts).unwrap();
            w.write_all(content).unwrap();
        }
    }
    w.finish().unwrap().into_inner()
}

fn tar(members: &[(&str, &[u8])]) -> Vec<u8> {
    let mut b = tar::Builder::new(Vec::new());
    for (name, content) in members {
        let mut h = tar::Header::new_gnu();
        if name.ends_with('/') {
            h.set_entry_type(tar::EntryType::Directory);
            h.set_size(0);
            h.set_mode(0o755);
            h.set_cksum();
            b.append_data(&mut h, name, std::io::empty()).unwrap();
        } else {
            h.set_size(content.len() as u64);
            h.set_mode(0o644);
            h.set_cksum();
            b.append_data(&mut h, name, *content).unwrap();
        }
    }
    b.into_inner().unwrap()
}

/// The members every archive test packs: two records, a companion, documentation, a
/// directory, a hidden file and a macOS resource fork.
fn download(at2: &[u8], at2_b: &[u8], csv: &[u8]) -> Vec<(&'static str, Vec<u8>)> {
    vec![
        ("RSN1690/", vec![]),
        ("RSN1690/RSN1690_NORTH151_SYL090-hor1.AT2", at2.to_vec()),
        ("RSN1690/RSN1690_NORTH151_SYL360-hor2.AT2", at2_b.to_vec()),
        ("RSN1690/RSN1690_NORTH151_SYL090-hor1.VT2", at2.to_vec()),
        ("RSN1690/.hidden.AT2", at2.to_vec()),
        (
            "__MACOSX/RSN1690/._RSN1690_NORTH151_SYL090-hor1.AT2",
            b"\x00\x05junk".to_vec(),
        ),
        ("readme.txt", b"PEER download\n".to_vec()),
        ("elcentro_chopra.csv", csv.to_vec()),
    ]
}

fn expected_download(archive: &str) -> Vec<(String, bool, String)> {
    [
        (
            "RSN1690/RSN1690_NORTH151_SYL090-hor1.AT2",
            "records:RSN1690_NORTH151_SYL090-hor1",
        ),
        (
            "RSN1690/RSN1690_NORTH151_SYL360-hor2.AT2",
            "records:RSN1690_NORTH151_SYL360-hor2",
        ),
        ("RSN1690/RSN1690_NORTH151_SYL090-hor1.VT2", "companion"),
        ("readme.txt", "documentation"),
        ("elcentro_chopra.csv", "records:elcentro_chopra"),
    ]
    .iter()
    .map(|(m, w)| (format!("{archive}!{m}"), false, w.to_string()))
    .collect()
}

fn members<'a>(v: &'a [(&'static str, Vec<u8>)]) -> Vec<(&'static str, &'a [u8])> {
    v.iter().map(|(n, c)| (*n, c.as_slice())).collect()
}

#[test]
fn zip_tar_and_tar_gz_members_are_sources_named_archive_bang_member() {
    // On main, .zip and .gz inputs were skipped in folders and "unrecognized" when named.
    let dir = tempfile::tempdir().unwrap();
    let m = download(&bytes(AT2), &bytes(AT2_B), &bytes(CSV));
    let m = members(&m);
    let tar_bytes = tar(&m);
    for (name, content) in [
        ("peer.zip", zip(&m)),
        ("nied.tar", tar_bytes.clone()),
        ("nied.tar.gz", gzip(&tar_bytes)),
        ("nied.tgz", gzip(&tar_bytes)),
        // A tar.gz named otherwise is told by its content.
        ("download", gzip(&tar_bytes)),
    ] {
        let p = dir.path().join(name);
        std::fs::write(&p, content).unwrap();
        let out = read_input(&input(&p, true), &ReadOptions::default());
        assert_eq!(
            summary(&out),
            expected_download(&p.to_string_lossy()),
            "{name}"
        );
        // Member records equal the plain files', and their source is archive!member.
        same_samples(records(&out[0]), &plain(AT2));
        same_samples(records(&out[4]), &plain(CSV));
        assert_eq!(records(&out[0])[0].source, out[0].source);
    }
}

/// A run's ids depend on every source's name, which it lists before reading: the listing
/// must name exactly the members reading gives, in the same order, for every kind.
#[test]
fn listing_an_archive_names_the_members_reading_gives() {
    let dir = tempfile::tempdir().unwrap();
    let m = download(&bytes(AT2), &bytes(AT2_B), &bytes(CSV));
    let m = members(&m);
    let tar_bytes = tar(&m);
    let want: Vec<String> = expected_download("")
        .into_iter()
        .map(|(s, _, _)| s.trim_start_matches('!').to_string())
        .collect();
    for (name, content) in [
        ("peer.zip", zip(&m)),
        ("nied.tar", tar_bytes.clone()),
        ("nied.tgz", gzip(&tar_bytes)),
        ("download", gzip(&tar_bytes)),
    ] {
        let p = dir.path().join(name);
        std::fs::write(&p, content).unwrap();
        assert_eq!(
            record::archive::list_members(&p),
            Some(want.clone()),
            "{name}"
        );
    }
    let gz = dir.path().join("RSN1690_NORTH151_SYL090-hor1.AT2.gz");
    std::fs::write(&gz, gzip(&bytes(AT2))).unwrap();
    assert_eq!(
        record::archive::list_members(&gz),
        Some(vec!["RSN1690_NORTH151_SYL090-hor1.AT2.gz".to_string()])
    );
    assert_eq!(record::archive::list_members(&data(AT2)), None);
}

#[test]
fn a_gz_of_one_file_is_that_file_with_its_id() {
    let dir = tempfile::tempdir().unwrap();
    for (file, name) in [
        (AT2, "RSN1690_NORTH151_SYL090-hor1.AT2.gz"),
        (V2, "CE58667.V2.gz"),
    ] {
        let p = dir.path().join(name);
        std::fs::write(&p, gzip(&bytes(file))).unwrap();
        for named in [true, false] {
            let out = read_input(&input(&p, named), &ReadOptions::default());
            assert_eq!(out.len(), 1, "{name}");
            assert_eq!(out[0].source, p);
            assert_eq!(out[0].named, named);
            same_samples(records(&out[0]), &plain(file));
            assert_eq!(
                record::record_id(&p, None),
                record::record_id(&data(file), None)
            );
        }
    }
}

#[test]
fn gzipped_members_inside_a_tar_are_read_too() {
    let dir = tempfile::tempdir().unwrap();
    let gz = gzip(&bytes(AT2));
    let p = dir.path().join("knt.tar.gz");
    std::fs::write(&p, gzip(&tar(&[("x/SYL090.AT2.gz", &gz)]))).unwrap();
    let out = read_input(&input(&p, true), &ReadOptions::default());
    assert_eq!(out.len(), 1);
    let r = records(&out[0]);
    assert_eq!(r[0].id, "SYL090");
    assert_eq!(r[0].accel_mps2, plain(AT2)[0].accel_mps2);
}

#[test]
fn a_truncated_archive_fails_naming_it_and_keeps_the_members_before() {
    let dir = tempfile::tempdir().unwrap();
    let at2 = bytes(AT2);
    let at2_b = bytes(AT2_B);
    let m: Vec<(&str, &[u8])> = vec![
        ("a/one.AT2", &at2),
        ("a/two.AT2", &at2_b),
        ("a/three.AT2", &at2),
    ];
    // tar.gz cut inside the third member; zip cut inside its central directory (the
    // local entries are read from the start); tar cut inside the second member's data.
    let tgz = gzip(&tar(&m));
    let zipped = zip(&m);
    let tarred = tar(&m);
    for (name, content, good) in [
        ("cut.tar.gz", tgz[..tgz.len() * 5 / 6].to_vec(), 2),
        ("cut.zip", zipped[..zipped.len() - 30].to_vec(), 3),
        (
            "cut.tar",
            tarred[..512 + at2.len() + 512 + 1000].to_vec(),
            1,
        ),
    ] {
        let p = dir.path().join(name);
        std::fs::write(&p, &content).unwrap();
        let out = read_input(&input(&p, false), &ReadOptions::default());
        assert_eq!(out.len(), good + 1, "{name}: {:?}", summary(&out));
        for o in &out[..good] {
            let file = if o.source.to_string_lossy().ends_with("two.AT2") {
                AT2_B
            } else {
                AT2
            };
            assert_eq!(records(o)[0].accel_mps2, plain(file)[0].accel_mps2);
        }
        let last = out.last().unwrap();
        assert_eq!(last.source, p, "{name}");
        let e = failure(last);
        assert_eq!(e.path, p);
        assert!(e.message.contains("damaged or truncated"), "{name}: {e}");
    }
    // Not an archive at all, though named like one.
    let p = dir.path().join("fake.zip");
    std::fs::write(&p, b"this is not a zip").unwrap();
    let out = read_input(&input(&p, true), &ReadOptions::default());
    assert_eq!(out.len(), 1);
    assert!(failure(&out[0]).message.contains("damaged"), "{:?}", out[0]);
}

#[test]
fn a_corrupt_zip_member_fails_alone() {
    let dir = tempfile::tempdir().unwrap();
    let at2 = bytes(AT2);
    let mut z = zip(&[("one.AT2", &at2), ("two.AT2", &at2)]);
    // Flip bytes in the middle of the first member's compressed data: its CRC fails.
    let mid = 30 + "one.AT2".len() + 2000;
    for b in &mut z[mid..mid + 16] {
        *b ^= 0x5a;
    }
    let p = dir.path().join("bad.zip");
    std::fs::write(&p, z).unwrap();
    let out = read_input(&input(&p, true), &ReadOptions::default());
    let s = summary(&out);
    assert_eq!(s.len(), 2, "{s:?}");
    assert_eq!(s[0].2, "failed", "{s:?}");
    assert!(s[0].0.ends_with("bad.zip!one.AT2"));
    assert_eq!(s[1].2, "records:two");
}

#[test]
fn a_zip_or_gzip_bomb_is_refused_with_the_bound_stated() {
    let dir = tempfile::tempdir().unwrap();
    let zeros = vec![b'0'; (record::MAX_FILE_BYTES + 1024) as usize];
    let p = dir.path().join("bomb.zip");
    std::fs::write(&p, zip(&[("big.csv", &zeros), ("ok.AT2", &bytes(AT2))])).unwrap();
    let out = read_input(&input(&p, true), &ReadOptions::default());
    assert_eq!(out.len(), 2);
    assert!(failure(&out[0]).message.contains("256 MiB"), "{:?}", out[0]);
    assert_eq!(records(&out[1])[0].id, "ok");
    let p = dir.path().join("bomb.csv.gz");
    std::fs::write(&p, gzip(&zeros)).unwrap();
    drop(zeros);
    let out = read_input(&input(&p, true), &ReadOptions::default());
    assert_eq!(out.len(), 1);
    assert!(failure(&out[0]).message.contains("256 MiB"), "{:?}", out[0]);
}

fn write(path: &Path, content: &[u8]) {
    std::fs::create_dir_all(path.parent().unwrap()).unwrap();
    std::fs::write(path, content).unwrap();
}

fn rel(root: &Path, files: &[InputFile]) -> Vec<(String, bool)> {
    files
        .iter()
        .map(|f| {
            let p = f.path.strip_prefix(root).unwrap_or(&f.path);
            (p.to_string_lossy().into_owned(), f.named)
        })
        .collect()
}

#[cfg(unix)]
#[test]
fn a_symlink_loop_is_reported_once_and_each_record_read_once() {
    // On main, a loop back to the folder computed its one record 41 times.
    let dir = tempfile::tempdir().unwrap();
    let root = dir.path().join("d");
    write(&root.join("sub/x.AT2"), &bytes(AT2));
    std::os::unix::fs::symlink(&root, root.join("sub/loop")).unwrap();
    std::os::unix::fs::symlink(root.join("sub/x.AT2"), root.join("alias.AT2")).unwrap();
    let e = expand_inputs(std::slice::from_ref(&root), &[]);
    assert_eq!(rel(&root, &e.files), [("alias.AT2".to_string(), false)]);
    let loops: Vec<_> = e
        .notes
        .iter()
        .filter(|n| n.message.contains("symlink loop"))
        .collect();
    assert_eq!(loops.len(), 1, "{:?}", e.notes);
    assert_eq!(loops[0].path, root.join("sub/loop"));
    assert!(
        e.notes.iter().any(|n| n.message.contains("read once")),
        "{:?}",
        e.notes
    );
    assert!(e.failures.is_empty(), "{:?}", e.failures);
}

#[test]
fn the_same_file_reached_twice_is_kept_once_named_if_named_anywhere() {
    let dir = tempfile::tempdir().unwrap();
    let root = dir.path().join("d");
    write(&root.join("b.AT2"), &bytes(AT2));
    write(&root.join("a.AT2"), &bytes(AT2_B));
    let b = root.join("b.AT2");
    // The folder, then a file in it, then that file again.
    let e = expand_inputs(&[root.clone(), b.clone(), b.clone()], &[]);
    assert_eq!(
        rel(&root, &e.files),
        [("a.AT2".to_string(), false), ("b.AT2".to_string(), true)]
    );
    assert_eq!(e.notes.len(), 2, "{:?}", e.notes);
    assert!(e.notes.iter().all(|n| n.message.contains("read once")));
    // A folder given twice: one note for the whole folder, not one per file.
    let e = expand_inputs(&[root.clone(), root.clone()], &[]);
    assert_eq!(e.files.len(), 2);
    assert_eq!(e.notes.len(), 1, "{:?}", e.notes);
    assert!(e.notes[0].message.contains("2 files"), "{}", e.notes[0]);
}

#[test]
fn hidden_files_are_skipped_paths_sorted_and_the_output_folder_excluded() {
    let dir = tempfile::tempdir().unwrap();
    let root = dir.path().join("d");
    for f in [
        "z/b.AT2",
        "a.AT2",
        "z/a.AT2",
        ".git/x.AT2",
        "z/.x.AT2",
        "out/spectra.csv",
    ] {
        write(&root.join(f), b"x");
    }
    let e = expand_inputs(std::slice::from_ref(&root), &[root.join("out")]);
    let got: Vec<String> = rel(&root, &e.files).into_iter().map(|(p, _)| p).collect();
    assert_eq!(got, ["a.AT2", "z/a.AT2", "z/b.AT2"]);
    // Named explicitly, an excluded or hidden file is read.
    let named = root.join("out/spectra.csv");
    let hidden = root.join("z/.x.AT2");
    let e = expand_inputs(&[named.clone(), hidden.clone()], &[root.join("out")]);
    assert_eq!(e.files, [input(&named, true), input(&hidden, true)]);
}

#[test]
fn a_missing_named_path_fails_without_stopping_the_others() {
    let dir = tempfile::tempdir().unwrap();
    let good = dir.path().join("x.AT2");
    write(&good, &bytes(AT2));
    let missing = dir.path().join("nope.AT2");
    let e = expand_inputs(&[missing.clone(), good.clone()], &[]);
    assert_eq!(e.files, [input(&good, true)]);
    assert_eq!(e.failures.len(), 1);
    assert_eq!(e.failures[0].path, missing);
    assert!(
        e.failures[0].message.contains("cannot open"),
        "{}",
        e.failures[0]
    );
    // Reading a file that vanished after the expansion is that file's failure.
    std::fs::remove_file(&good).unwrap();
    let out = read_input(&input(&good, true), &ReadOptions::default());
    assert_eq!(out.len(), 1);
    assert!(failure(&out[0]).message.contains("cannot read"));
}

#[cfg(unix)]
#[test]
fn a_named_pipe_is_refused_not_read_forever() {
    let dir = tempfile::tempdir().unwrap();
    let fifo = dir.path().join("pipe.AT2");
    let status = std::process::Command::new("mkfifo").arg(&fifo).status();
    if !status.is_ok_and(|s| s.success()) {
        eprintln!("skipping: mkfifo unavailable");
        return;
    }
    let e = expand_inputs(std::slice::from_ref(&fifo), &[]);
    assert!(e.files.is_empty());
    assert!(e.failures[0].message.contains("pipe"), "{}", e.failures[0]);
    let e = expand_inputs(&[dir.path().to_path_buf()], &[]);
    assert!(e.files.is_empty());
    assert!(
        e.notes[0].message.contains("not a regular file"),
        "{}",
        e.notes[0]
    );
}

#[test]
fn read_input_from_many_threads_equals_reading_in_turn() {
    use rayon::prelude::*;
    let dir = tempfile::tempdir().unwrap();
    let m = download(&bytes(AT2), &bytes(AT2_B), &bytes(CSV));
    std::fs::write(dir.path().join("peer.zip"), zip(&members(&m))).unwrap();
    let e = expand_inputs(&[data(""), dir.path().to_path_buf()], &[]);
    let seq: Vec<_> = e
        .files
        .iter()
        .flat_map(|f| summary(&read_input(f, &ReadOptions::default())))
        .collect();
    let par: Vec<_> = e
        .files
        .par_iter()
        .flat_map_iter(|f| summary(&read_input(f, &ReadOptions::default())))
        .collect();
    assert_eq!(seq, par);
    // 20 sample files (22 records) and SOURCES.md, then the zip's 5 sources.
    assert_eq!(seq.len(), 21 + 5);
    let records: usize = seq
        .iter()
        .filter(|(_, _, w)| w.starts_with("records:"))
        .map(|(_, _, w)| w.matches(',').count() + 1)
        .sum();
    assert_eq!(records, 22 + 3);
}
