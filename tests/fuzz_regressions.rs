//! Inputs the fuzzer (fuzz/) found crashing, hanging or allocating past a bound, replayed the
//! way their target fed them. Each lives in tests/fuzz_regressions/<target>/ as the fuzzer
//! wrote it; a new one is added by copying fuzz/artifacts/<target>/<file> there.

use std::path::{Path, PathBuf};

use quakespec::record::archive::read_archive_bytes;
use quakespec::record::{FileOutcome, Format, ReadOptions, read_bytes};
use quakespec::units::AccelUnit;

fn dir() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/fuzz_regressions")
}

/// What fuzz/fuzz_targets/<target>.rs does with `data`.
fn replay(target: &str, data: &[u8]) -> Vec<FileOutcome> {
    let forced = |format| ReadOptions {
        format: Some(format),
        dt_s: Some(0.01),
        units: Some(AccelUnit::G),
    };
    let one = |o| vec![read_bytes(Path::new("fuzz.rec"), data, &o)];
    match target {
        "peer_at2" => one(forced(Format::PeerAt2)),
        "cosmos_v2" => one(forced(Format::CosmosV2)),
        "csmip_v2" => one(forced(Format::CsmipV2)),
        "smc" => one(forced(Format::Smc)),
        "knet" => one(forced(Format::Knet)),
        "text2" => one(forced(Format::Text2)),
        "text1" => one(forced(Format::Text1)),
        "sniff" => one(ReadOptions::default()),
        "archive" => {
            let Some((&pick, bytes)) = data.split_first() else {
                return vec![];
            };
            let name = ["fuzz.zip", "fuzz.tar", "fuzz.tar.gz", "fuzz.AT2.gz"][pick as usize % 4];
            read_archive_bytes(Path::new(name), bytes, &ReadOptions::default())
                .unwrap_or_default()
                .into_iter()
                .map(|o| o.outcome)
                .collect()
        }
        other => panic!("no fuzz target '{other}'"),
    }
}

fn input(target: &str, file: &str) -> Vec<u8> {
    std::fs::read(dir().join(target).join(file)).unwrap()
}

fn failure(outcomes: Vec<FileOutcome>) -> quakespec::record::ReadError {
    match outcomes.into_iter().next() {
        Some(FileOutcome::Failed(e)) => e,
        other => panic!("expected a failure, got {other:?}"),
    }
}

/// Every stored input, through its target: returns (a panic fails the test).
#[test]
fn every_stored_fuzz_input_replays_without_a_panic() {
    let mut n = 0;
    for target in std::fs::read_dir(dir()).unwrap() {
        let target = target.unwrap();
        let name = target.file_name().to_string_lossy().into_owned();
        for f in std::fs::read_dir(target.path()).unwrap() {
            let data = std::fs::read(f.unwrap().path()).unwrap();
            replay(&name, &data);
            n += 1;
        }
    }
    assert!(n >= 1);
}

#[test]
fn cosmos_text_line_count_past_the_end_is_a_truncation_not_an_overflow() {
    // "(Format v01.20 with 1322...2 text lines)": the count saturated to usize::MAX and the
    // section's line number overflowed (idx + 1).
    let e = failure(replay(
        "cosmos_v2",
        &input(
            "cosmos_v2",
            "crash-1b41004c07926a3c374f0a0f46a1204df6dc11ca",
        ),
    ));
    assert!(e.message.contains("file ends before"), "{e}");
}
