//! Every sample record in data/records, read through `read_file`, against the table in
//! data/records/SOURCES.md (npts, dt, PGA in g to the digits given there).

use std::path::{Path, PathBuf};

use quakespec::record::{FileOutcome, Format, ReadOptions, Record, read_file};
use quakespec::units::G_MPS2;

struct Expected {
    file: &'static str,
    format: Format,
    id: &'static str,
    npts: usize,
    dt_s: f64,
    /// PGA in g as SOURCES.md prints it, and the number of decimals printed.
    pga_g: f64,
    pga_decimals: i32,
    /// The "g" SOURCES.md divided by to print PGA in g, m/s².
    g_mps2: f64,
}

const fn e(
    file: &'static str,
    format: Format,
    id: &'static str,
    npts: usize,
    dt_s: f64,
    pga_g: f64,
) -> Expected {
    Expected {
        file,
        format,
        id,
        npts,
        dt_s,
        pga_g,
        pga_decimals: 4,
        g_mps2: G_MPS2,
    }
}

/// The SMC rows of SOURCES.md print PGA as cm/s² ÷ 981 (undoing PEA2SMC's "Data values
/// scaled by the factor 0.981E+03", i.e. the original PEER value), not ÷ 980.665: A-CAT180
/// is 58.009 cm/s² = 0.05913 "PEER g" = 0.05915 standard g, printed 0.0591. The reader is
/// right to give cm/s² → m/s²; the table's divisor is what differs.
const fn smc(file: &'static str, id: &'static str, npts: usize, dt_s: f64, pga_g: f64) -> Expected {
    let mut x = e(file, Format::Smc, id, npts, dt_s, pga_g);
    x.g_mps2 = 9.81;
    x
}

use Format::*;

/// Copied from data/records/SOURCES.md (columns: file, npts, dt (s), PGA (g)); K-NET PGA is
/// after mean removal. 20 files, 22 records: the CSMIP file holds three channels, listed in
/// file order.
const EXPECTED: [Expected; 22] = [
    e(
        "peer_at2/RSN6_IMPVALL.I_I-ELC180-hor1.AT2",
        PeerAt2,
        "RSN6_IMPVALL.I_I-ELC180-hor1",
        5372,
        0.01,
        0.2808,
    ),
    e(
        "peer_at2/RSN6_IMPVALL.I_I-ELC270-hor2.AT2",
        PeerAt2,
        "RSN6_IMPVALL.I_I-ELC270-hor2",
        5346,
        0.01,
        0.2107,
    ),
    e(
        "peer_at2/RSN753_LOMAP_CLS000-hor1.AT2",
        PeerAt2,
        "RSN753_LOMAP_CLS000-hor1",
        7997,
        0.005,
        0.6447,
    ),
    e(
        "peer_at2/RSN753_LOMAP_CLS090-hor2.AT2",
        PeerAt2,
        "RSN753_LOMAP_CLS090-hor2",
        7999,
        0.005,
        0.4828,
    ),
    e(
        "peer_at2/RSN1690_NORTH151_SYL090-hor1.AT2",
        PeerAt2,
        "RSN1690_NORTH151_SYL090-hor1",
        1000,
        0.02,
        0.0858,
    ),
    e(
        "peer_at2/RSN1690_NORTH151_SYL360-hor2.AT2",
        PeerAt2,
        "RSN1690_NORTH151_SYL360-hor2",
        1000,
        0.02,
        0.0619,
    ),
    e(
        "peer_at2/RSN8883_14383980_13849090.AT2",
        PeerAt2,
        "RSN8883_14383980_13849090",
        16396,
        0.005,
        0.0957,
    ),
    e(
        "peer_at2/RSN8883_14383980_13849360.AT2",
        PeerAt2,
        "RSN8883_14383980_13849360",
        16396,
        0.005,
        0.1598,
    ),
    e(
        "peer_at2/NGA_no_1063_RRS228.AT2",
        PeerAt2,
        "NGA_no_1063_RRS228",
        1991,
        0.01,
        0.8252,
    ),
    e(
        "csv/elcentro_chopra.csv",
        Text2,
        "elcentro_chopra",
        1560,
        0.02,
        0.3188,
    ),
    e(
        "csv/Kocaeli_1999_ATS-090.csv",
        Text2,
        "Kocaeli_1999_ATS-090",
        26780,
        0.005,
        0.1849,
    ),
    e(
        "csv/Chi-Chi_1999_TCU068-090.csv",
        Text2,
        "Chi-Chi_1999_TCU068-090",
        13102,
        0.005,
        0.5660,
    ),
    e(
        "knet/AICH040010061330.NS2",
        Knet,
        "AICH040010061330.NS2",
        28600,
        0.005,
        0.0057,
    ),
    e(
        "knet/AICH040010061330.EW2",
        Knet,
        "AICH040010061330.EW2",
        28600,
        0.005,
        0.0040,
    ),
    e(
        "knet/AOM0031801241951.NS",
        Knet,
        "AOM0031801241951.NS",
        12800,
        0.01,
        0.0177,
    ),
    e(
        "knet/AOM0031801241951.EW",
        Knet,
        "AOM0031801241951.EW",
        12800,
        0.01,
        0.0229,
    ),
    e(
        "cosmos_v2c/us1000hyfh_akbmrp_AKBMR--n.1000hyfh.BNZ.--.acc.V2c",
        CosmosV2,
        "us1000hyfh_akbmrp_AKBMR--n.1000hyfh.BNZ.--.acc",
        42000,
        0.005,
        0.0070,
    ),
    e(
        "csmip_v2/CE58667.V2",
        CsmipV2,
        "CE58667_1",
        7500,
        0.01,
        0.0276,
    ),
    e(
        "csmip_v2/CE58667.V2",
        CsmipV2,
        "CE58667_2",
        7500,
        0.01,
        0.0115,
    ),
    e(
        "csmip_v2/CE58667.V2",
        CsmipV2,
        "CE58667_3",
        7500,
        0.01,
        0.0269,
    ),
    smc("smc/A-CAT090.AT2.smc", "A-CAT090", 1646, 0.02, 0.0422),
    smc("smc/A-CAT180.AT2.smc", "A-CAT180", 1646, 0.02, 0.0591),
];

fn records_dir() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("data/records")
}

fn read(file: &str) -> Vec<Record> {
    let path = records_dir().join(file);
    match read_file(&path, &ReadOptions::default()) {
        FileOutcome::Records(r) => r,
        FileOutcome::NotRecord { reason } => panic!("{file}: {reason}"),
        FileOutcome::Failed(e) => panic!("{file}: {e}"),
    }
}

/// The sample with the largest magnitude, sign kept (headers state peaks signed).
fn signed_peak(r: &Record) -> f64 {
    r.accel_mps2
        .iter()
        .copied()
        .fold(0.0_f64, |m, a| if a.abs() > m.abs() { a } else { m })
}

#[test]
fn every_sample_record_matches_sources_md() {
    let mut checked = 0;
    for exp in EXPECTED.iter() {
        let recs = read(exp.file);
        let r = recs
            .iter()
            .find(|r| r.id == exp.id)
            .unwrap_or_else(|| panic!("{}: no record with id {}", exp.file, exp.id));
        assert_eq!(r.format, exp.format, "{}", exp.id);
        assert_eq!(r.npts(), exp.npts, "{}", exp.id);
        assert_eq!(r.dt_s, exp.dt_s, "{}", exp.id);
        let pga_g = r.pga_mps2() / exp.g_mps2;
        let tol = 0.5 * 10f64.powi(-exp.pga_decimals);
        assert!(
            (pga_g - exp.pga_g).abs() <= tol,
            "{}: PGA {pga_g} g, SOURCES.md says {}",
            exp.id,
            exp.pga_g
        );
        checked += 1;
    }
    assert_eq!(checked, 22);
}

#[test]
fn the_expected_table_covers_every_file_in_data_records() {
    let mut files: Vec<String> = Vec::new();
    for dir in std::fs::read_dir(records_dir()).unwrap() {
        let dir = dir.unwrap().path();
        if dir.is_dir() {
            for f in std::fs::read_dir(&dir).unwrap() {
                let f = f.unwrap().path();
                let rel = f.strip_prefix(records_dir()).unwrap();
                files.push(rel.to_string_lossy().replace('\\', "/"));
            }
        }
    }
    files.sort();
    let mut listed: Vec<String> = EXPECTED.iter().map(|e| e.file.to_string()).collect();
    listed.sort();
    listed.dedup();
    assert_eq!(files, listed);
}

#[test]
fn csmip_channels_are_in_file_order_with_their_stated_peaks() {
    let recs = read("csmip_v2/CE58667.V2");
    assert_eq!(recs.len(), 3);
    let ids: Vec<&str> = recs.iter().map(|r| r.id.as_str()).collect();
    assert_eq!(ids, ["CE58667_1", "CE58667_2", "CE58667_3"]);
    let comps: Vec<&str> = recs
        .iter()
        .map(|r| r.component.as_deref().unwrap())
        .collect();
    assert_eq!(comps, ["Chan 1: H1", "Chan 2: Up", "Chan 3: H2"]);
    // Header: "Peak acceleration =    27.114    cm/sec/sec" etc. (3 decimals).
    for (r, stated_gal) in recs.iter().zip([27.114, 11.244, -26.411]) {
        let stated = r.meta.stated_peak_mps2.unwrap();
        assert!((stated - stated_gal * 0.01).abs() < 1e-12, "{}", r.id);
        let parsed_gal = signed_peak(r) / 0.01;
        assert!(
            (parsed_gal - stated_gal).abs() <= 0.0005,
            "{}: {parsed_gal}",
            r.id
        );
        assert_eq!(
            r.meta.station.as_deref(),
            Some("58667 Concord - Clayton & Ellis")
        );
    }
}

#[test]
fn cosmos_stated_peak_and_dt_from_real_header_62() {
    let r = &read("cosmos_v2c/us1000hyfh_akbmrp_AKBMR--n.1000hyfh.BNZ.--.acc.V2c")[0];
    // "Max =   -6.852 cm/sec2 at   76.215 sec"
    let stated = r.meta.stated_peak_mps2.unwrap();
    assert!((stated + 0.06852).abs() < 1e-12);
    assert!(
        (signed_peak(r) / 0.01 + 6.852).abs() <= 0.0005,
        "{}",
        signed_peak(r)
    );
    // dt = real-header #62 = 5 ms; #34 (0.02) would make the record 840 s long.
    assert_eq!(r.dt_s, 0.005);
    assert!((r.duration_s() - 209.995).abs() < 1e-9);
    assert_eq!(r.component.as_deref(), Some("BNZ"));
    assert_eq!(r.meta.stated_units.as_deref(), Some("cm/sec2"));
}

#[test]
fn knet_stated_max_matches_peak_after_mean_removal() {
    // "Max. Acc. (gal)" from each header (SOURCES.md lists them), 3 decimals.
    for (file, max_gal, comp, station) in [
        (
            "knet/AICH040010061330.NS2",
            5.605,
            "N-S surface (KiK-net ch 4)",
            "AICH04",
        ),
        (
            "knet/AICH040010061330.EW2",
            3.896,
            "E-W surface (KiK-net ch 5)",
            "AICH04",
        ),
        ("knet/AOM0031801241951.NS", 17.338, "N-S", "AOM003"),
        ("knet/AOM0031801241951.EW", 22.485, "E-W", "AOM003"),
    ] {
        let r = &read(file)[0];
        assert!((r.meta.stated_peak_mps2.unwrap() - max_gal * 0.01).abs() < 1e-12);
        let pga_gal = r.pga_mps2() / 0.01;
        assert!(
            (pga_gal - max_gal).abs() <= 0.0005,
            "{file}: {pga_gal} gal vs {max_gal}"
        );
        let mean = r.accel_mps2.iter().sum::<f64>() / r.npts() as f64;
        assert!(mean.abs() < 1e-12, "{file}: mean {mean}");
        assert_eq!(r.component.as_deref(), Some(comp));
        assert_eq!(r.meta.station.as_deref(), Some(station));
    }
}

#[test]
fn smc_stated_peak_and_peer_comments() {
    for (file, pk_gal, comp) in [
        ("smc/A-CAT090.AT2.smc", 41.36, "090 (USC STATION 90040)"),
        ("smc/A-CAT180.AT2.smc", -58.01, "180 (USC STATION 90040)"),
    ] {
        let r = &read(file)[0];
        // "pk mtn = 4.136E+1": 4 significant digits.
        assert!((r.meta.stated_peak_mps2.unwrap() - pk_gal * 0.01).abs() < 1e-12);
        assert!((signed_peak(r) / 0.01 - pk_gal).abs() <= 0.005, "{file}");
        assert_eq!(r.component.as_deref(), Some(comp));
        assert_eq!(r.meta.station.as_deref(), Some("CARSON-CATSKILL AVE"));
    }
    // In standard gravity (what quakespec reports) A-CAT180 is 0.05915 g, not 0.0591.
    let r = &read("smc/A-CAT180.AT2.smc")[0];
    assert!((r.pga_mps2() / G_MPS2 - 0.05915).abs() <= 0.000005);
}

#[test]
fn peer_metadata_from_both_layouts() {
    let r = &read("peer_at2/RSN6_IMPVALL.I_I-ELC180-hor1.AT2")[0];
    assert_eq!(
        r.meta.event.as_deref(),
        Some("Imperial Valley-02, 5/19/1940")
    );
    assert_eq!(r.meta.station.as_deref(), Some("El Centro Array #9"));
    assert_eq!(r.component.as_deref(), Some("180"));
    let r = &read("peer_at2/NGA_no_1063_RRS228.AT2")[0];
    assert_eq!(r.meta.event.as_deref(), Some("NORTHRIDGE, 1/17/94 12:31"));
    assert_eq!(r.meta.station.as_deref(), Some("RINALDI RECEIVING STA"));
    assert_eq!(r.component.as_deref(), Some("228"));
}

#[test]
fn csv_units_come_from_the_header() {
    assert_eq!(
        read("csv/elcentro_chopra.csv")[0]
            .meta
            .stated_units
            .as_deref(),
        Some("g")
    );
    assert_eq!(
        read("csv/Kocaeli_1999_ATS-090.csv")[0]
            .meta
            .stated_units
            .as_deref(),
        Some("g's")
    );
}

#[test]
fn non_record_is_unrecognized_and_empty_is_failed() {
    let dir = tempfile::tempdir().unwrap();
    let notes = dir.path().join("notes.txt");
    std::fs::write(&notes, "Shopping list\neggs, 12\nmilk\n").unwrap();
    assert!(matches!(
        read_file(&notes, &ReadOptions::default()),
        FileOutcome::NotRecord { .. }
    ));
    assert!(matches!(
        read_file(&records_dir().join("SOURCES.md"), &ReadOptions::default()),
        FileOutcome::NotRecord { .. }
    ));
    let empty = dir.path().join("empty.AT2");
    std::fs::write(&empty, "").unwrap();
    match read_file(&empty, &ReadOptions::default()) {
        FileOutcome::Failed(e) => assert!(e.message.contains("empty"), "{e}"),
        other => panic!("empty file: {other:?}"),
    }
}

#[test]
fn a_truncated_real_file_fails_with_a_line_number() {
    let text =
        std::fs::read_to_string(records_dir().join("peer_at2/RSN6_IMPVALL.I_I-ELC180-hor1.AT2"))
            .unwrap();
    let cut: String = text.lines().take(500).map(|l| format!("{l}\n")).collect();
    let dir = tempfile::tempdir().unwrap();
    let p = dir.path().join("cut.AT2");
    std::fs::write(&p, cut).unwrap();
    match read_file(&p, &ReadOptions::default()) {
        FileOutcome::Failed(e) => {
            assert_eq!(e.line, Some(500), "{e}");
            assert!(e.message.contains("truncated"), "{e}");
        }
        other => panic!("{other:?}"),
    }
}

#[test]
fn exactly_one_sniffer_claims_each_sample() {
    use quakespec::record::{cosmos_v2, csmip_v2, knet, peer_at2, smc, text};
    type Sniffer = fn(&str) -> bool;
    let sniffers: [(Format, Sniffer); 7] = [
        (PeerAt2, peer_at2::sniff),
        (CosmosV2, cosmos_v2::sniff),
        (CsmipV2, csmip_v2::sniff),
        (Smc, smc::sniff),
        (Knet, knet::sniff),
        (Text2, text::sniff_two_column),
        (Text1, text::sniff_one_column),
    ];
    for exp in &EXPECTED {
        let text = std::fs::read_to_string(records_dir().join(exp.file)).unwrap();
        let claims: Vec<Format> = sniffers
            .iter()
            .filter(|(_, s)| s(&text))
            .map(|(f, _)| *f)
            .collect();
        assert_eq!(claims, [exp.format], "{}", exp.file);
    }
}

// ---- Issue 8: bytes in memory, hostile headers, what a file is, text edge cases ----

use quakespec::record::{NotRecord, read_bytes};

fn sample_bytes(file: &str) -> Vec<u8> {
    std::fs::read(records_dir().join(file)).unwrap()
}

/// Every distinct sample file, with its format.
fn sample_files() -> Vec<(&'static str, Format)> {
    let mut v: Vec<(&str, Format)> = EXPECTED.iter().map(|e| (e.file, e.format)).collect();
    v.dedup();
    v
}

fn records_of(outcome: FileOutcome, what: &str) -> Vec<Record> {
    match outcome {
        FileOutcome::Records(r) => r,
        other => panic!("{what}: {other:?}"),
    }
}

fn failed_of(outcome: FileOutcome, what: &str) -> quakespec::record::ReadError {
    match outcome {
        FileOutcome::Failed(e) => e,
        other => panic!("{what}: expected a failure, got {other:?}"),
    }
}

fn not_record_of(outcome: FileOutcome, what: &str) -> NotRecord {
    match outcome {
        FileOutcome::NotRecord { reason } => reason,
        other => panic!("{what}: expected not-a-record, got {other:?}"),
    }
}

/// Same samples, same step, same count; ids and sources aside.
fn assert_same_records(a: &[Record], b: &[Record], what: &str) {
    assert_eq!(a.len(), b.len(), "{what}");
    for (x, y) in a.iter().zip(b) {
        assert_eq!(x.dt_s, y.dt_s, "{what}");
        assert_eq!(x.accel_mps2, y.accel_mps2, "{what}: {}", x.id);
        assert_eq!(x.component, y.component, "{what}");
        assert_eq!(x.meta, y.meta, "{what}");
    }
}

fn at2(npts: &str) -> String {
    format!(
        "PEER NGA STRONG MOTION DATABASE RECORD\nX, 1/1/2000, Y, 90\n\
         ACCELERATION TIME SERIES IN UNITS OF G\nNPTS= {npts}, DT=   .0100 SEC,\n\
         \x20 .1E-02  .2E-02  .3E-02\n"
    )
}

#[test]
fn absurd_header_counts_are_line_numbered_errors_before_any_allocation() {
    // On main, 1e20 panicked (capacity overflow) and 1e11 aborted the process (800 GB asked).
    let o = ReadOptions::default();
    for npts in ["100000000000000000000", "100000000000", "1e300"] {
        let e = failed_of(
            read_bytes(Path::new("big.AT2"), at2(npts).as_bytes(), &o),
            npts,
        );
        assert_eq!(e.line, Some(4), "{npts}: {e}");
        assert!(e.message.contains("can hold at most"), "{npts}: {e}");
    }
    // A count the lines can hold goes on to the values: a plain truncation, at its line.
    let e = failed_of(read_bytes(Path::new("t.AT2"), at2("4").as_bytes(), &o), "4");
    assert!(e.message.contains("after 3 of the 4"), "{e}");
    // The same claim in each fixed-width format, in the real sample files.
    let cases: [(&str, &str, &str, usize); 3] = [
        (
            "cosmos_v2c/us1000hyfh_akbmrp_AKBMR--n.1000hyfh.BNZ.--.acc.V2c",
            "42000 acceleration pts",
            "99999999999 acceleration pts",
            0,
        ),
        (
            "csmip_v2/CE58667.V2",
            "7500 points of accel data",
            "99999999999 points of accel data",
            0,
        ),
        // SMC integer-header #17 (npts) is columns 1-10 of line 14.
        ("smc/A-CAT090.AT2.smc", "      1646", "2147483647", 14),
    ];
    for (file, from, to, line) in cases {
        let text = String::from_utf8(sample_bytes(file)).unwrap();
        let bad = if line == 0 {
            text.replacen(from, to, 1)
        } else {
            let mut lines: Vec<&str> = text.split('\n').collect();
            let fixed = lines[line - 1].replacen(from, to, 1);
            lines[line - 1] = &fixed;
            lines.join("\n")
        };
        assert_ne!(bad, text, "{file}: the substitution must apply");
        let e = failed_of(read_bytes(Path::new(file), bad.as_bytes(), &o), file);
        assert!(e.line.is_some(), "{file}: {e}");
        assert!(e.message.contains("can hold at most"), "{file}: {e}");
    }
}

#[test]
fn damaged_cosmos_sections_are_errors_not_panics() {
    let file = "cosmos_v2c/us1000hyfh_akbmrp_AKBMR--n.1000hyfh.BNZ.--.acc.V2c";
    let text = String::from_utf8(sample_bytes(file)).unwrap();
    let o = ReadOptions::default();
    // On main: a real header shorter than #62 indexed out of bounds; a huge "follow on"
    // line count overflowed `idx + 1 + lines`.
    let short = text.replacen(
        "100 Real-header values follow",
        " 20 Real-header values follow",
        1,
    );
    let e = failed_of(read_bytes(Path::new(file), short.as_bytes(), &o), "short");
    assert!(e.message.contains("#62"), "{e}");
    let huge = text.replacen(
        "Integer-header values follow on  10 lines",
        "Integer-header values follow on 18446744073709551615 lines",
        1,
    );
    assert_ne!(huge, text);
    let e = failed_of(read_bytes(Path::new(file), huge.as_bytes(), &o), "huge");
    assert!(e.message.contains("line count"), "{e}");
}

/// Every prefix and many single-number substitutions of every sample's header, read with
/// sniffing and with each format forced: never a panic (the test would fail with it).
#[test]
fn no_reader_panics_on_cut_or_damaged_samples() {
    let formats = Format::ALL;
    let numbers = [
        "0",
        "-1",
        "1e300",
        "18446744073709551616",
        "nan",
        "1e-320",
        "9",
    ];
    for (file, format) in sample_files() {
        let bytes = sample_bytes(file);
        // The header and a few data lines: where every count and layout is read.
        let head = &bytes[..bytes.len().min(6000)];
        for cut in (0..head.len()).step_by(97) {
            let part = &head[..cut];
            read_bytes(Path::new(file), part, &ReadOptions::default());
            let forced = ReadOptions {
                format: Some(format),
                ..ReadOptions::default()
            };
            read_bytes(Path::new(file), part, &forced);
        }
        let text = String::from_utf8_lossy(head).into_owned();
        let header_lines: Vec<&str> = text.split('\n').take(45).collect();
        for (i, line) in header_lines.iter().enumerate() {
            let Some(pos) = line.find(|c: char| c.is_ascii_digit()) else {
                continue;
            };
            let end = line[pos..]
                .find(|c: char| !(c.is_ascii_digit() || c == '.'))
                .map_or(line.len(), |k| pos + k);
            for n in numbers {
                let mut lines = header_lines.clone();
                let changed = format!("{}{n}{}", &line[..pos], &line[end..]);
                lines[i] = &changed;
                let damaged = lines.join("\n");
                for f in std::iter::once(None).chain(formats.iter().copied().map(Some)) {
                    let o = ReadOptions {
                        format: f,
                        dt_s: Some(0.01),
                        units: Some(quakespec::units::AccelUnit::G),
                    };
                    read_bytes(Path::new(file), damaged.as_bytes(), &o);
                }
            }
        }
    }
}

#[test]
fn cr_only_and_crlf_line_ends_read_like_lf_in_every_reader() {
    // On main a CR-only file was one line: no reader recognized it.
    for (file, _) in sample_files() {
        let bytes = sample_bytes(file);
        let text = String::from_utf8_lossy(&bytes).replace("\r\n", "\n");
        let want = records_of(
            read_bytes(Path::new(file), text.as_bytes(), &ReadOptions::default()),
            file,
        );
        for (ends, what) in [("\r", "CR"), ("\r\n", "CRLF")] {
            let other = text.replace('\n', ends);
            let got = records_of(
                read_bytes(Path::new(file), other.as_bytes(), &ReadOptions::default()),
                &format!("{file} with {what}"),
            );
            assert_same_records(&got, &want, &format!("{file} with {what} line ends"));
        }
    }
}

#[test]
fn a_utf8_bom_never_drops_or_changes_a_sample() {
    // On main the BOM made the CSV's first data line "text": the first sample vanished,
    // a wrong record with exit 0.
    let bom = b"\xEF\xBB\xBF";
    let headless = "0,0.0063\n0.02,0.0036\n0.04,-0.0011\n0.06,0.0052\n";
    for (file, _) in sample_files() {
        let bytes = sample_bytes(file);
        let with: Vec<u8> = bom.iter().chain(&bytes).copied().collect();
        let want = records_of(
            read_bytes(Path::new(file), &bytes, &ReadOptions::default()),
            file,
        );
        let got = records_of(
            read_bytes(Path::new(file), &with, &ReadOptions::default()),
            file,
        );
        assert_same_records(&got, &want, &format!("{file} with a BOM"));
    }
    // A CSV whose first line is data: the BOM sat right before the first sample.
    let o = ReadOptions {
        units: Some(quakespec::units::AccelUnit::G),
        ..ReadOptions::default()
    };
    let with: Vec<u8> = bom.iter().chain(headless.as_bytes()).copied().collect();
    let want = records_of(
        read_bytes(Path::new("h.csv"), headless.as_bytes(), &o),
        "plain",
    );
    let got = records_of(read_bytes(Path::new("h.csv"), &with, &o), "bom");
    assert_eq!(got[0].npts(), 4);
    assert_same_records(&got, &want, "headless CSV with a BOM");
}

#[test]
fn decimal_comma_csvs_read_equal_to_their_dot_version() {
    // On main `0,02;0,0063` split into four columns: "no reader recognizes this file".
    for file in ["csv/elcentro_chopra.csv", "csv/Kocaeli_1999_ATS-090.csv"] {
        let text = String::from_utf8(sample_bytes(file)).unwrap();
        let want = records_of(
            read_bytes(Path::new(file), text.as_bytes(), &ReadOptions::default()),
            file,
        );
        // The header keeps its words; data lines get decimal commas and ';' or tabs.
        for sep in [";", "\t", "; "] {
            let converted: String = text
                .split('\n')
                .map(|l| {
                    if l.starts_with(|c: char| c.is_ascii_digit() || c == '-') {
                        let (t, a) = l.split_once(',').unwrap();
                        format!("{}{sep}{}", t.replace('.', ","), a.replace('.', ","))
                    } else {
                        l.to_string()
                    }
                })
                .collect::<Vec<_>>()
                .join("\n");
            assert!(converted.contains(&format!("0,02{sep}")), "{file}");
            let got = records_of(
                read_bytes(
                    Path::new(file),
                    converted.as_bytes(),
                    &ReadOptions::default(),
                ),
                &format!("{file} with decimal commas and {sep:?}"),
            );
            assert_eq!(got[0].format, Format::Text2);
            assert_same_records(&got, &want, &format!("{file}, decimal commas, {sep:?}"));
        }
    }
    // Commas between columns and as decimals cannot be told apart: refused, saying so.
    let r = not_record_of(
        read_bytes(
            Path::new("x.csv"),
            b"time,acc\n0,02,0,0063\n0,04,0,0071\n",
            &ReadOptions::default(),
        ),
        "ambiguous",
    );
    assert!(r.to_string().contains("decimal commas"), "{r}");
}

#[test]
fn each_kind_of_non_record_gets_its_own_reason() {
    let o = ReadOptions::default();
    let baseline = Path::new("/work/baseline/out-samples");
    let spectra_head = "record,damping,period_s,sd_m,sv_mps,sa_g,psv_mps,psa_g\n\
                        x,0.05,0.1,1,2,3,4,5\n";
    let at2 = sample_bytes("peer_at2/RSN6_IMPVALL.I_I-ELC180-hor1.AT2");
    let vt2 = String::from_utf8(at2.clone()).unwrap().replacen(
        "ACCELERATION TIME SERIES IN UNITS OF G",
        "VELOCITY TIME SERIES IN UNITS OF CM/S",
        1,
    );
    let mut gz = Vec::new();
    {
        use std::io::Write;
        let mut enc = flate2::write::GzEncoder::new(&mut gz, flate2::Compression::fast());
        enc.write_all(&at2).unwrap();
        enc.finish().unwrap();
    }
    // (name, content, label, words the message must hold)
    let cases: Vec<(&str, Vec<u8>, &str, &str)> = vec![
        (
            "h.csv",
            b"time,acc (g)\n".to_vec(),
            "header-only",
            "no numeric data",
        ),
        (
            "three.csv",
            b"t,ax,ay\n0,1,2\n0.01,3,4\n0.02,5,6\n".to_vec(),
            "numeric-columns",
            "3 numeric columns",
        ),
        ("rec.AT2", gz, "compressed", "gzip"),
        (
            "junk.bin",
            vec![0, 159, 146, 150, 3, 7, 0, 1, 2, 200, 0],
            "binary",
            "binary data",
        ),
        (
            "notes.txt",
            b"Shopping list\neggs, twelve\nmilk, one\n".to_vec(),
            "prose",
            "prose",
        ),
        ("meta.txt", b"{\"npts\": 5}\n".to_vec(), "json", "JSON"),
        (
            "README",
            b"0 1\n0.01 2\n".to_vec(),
            "documentation",
            "documentation",
        ),
        ("x.VT2", at2.clone(), "companion", "velocity"),
        (
            "renamed.txt",
            vt2.into_bytes(),
            "companion",
            "the acceleration file beside it",
        ),
        (
            "PEER_SearchResults.csv",
            b"Result ID,RSN,Earthquake Name\n1,6,Imperial Valley\n".to_vec(),
            "peer-search-results",
            ".AT2 files beside it",
        ),
        (
            "s.csv",
            spectra_head.as_bytes().to_vec(),
            "quakespec-output",
            "spectra.csv",
        ),
        (
            "stations.csv",
            b"station,lat,lon\nABC,41.0,142.5\nDEF,40.1,141.9\n".to_vec(),
            "table",
            "columns station, lat, lon",
        ),
        (
            "u16.csv",
            b"\xff\xfe0\x00,\x001\x00\n\x00".to_vec(),
            "utf-16",
            "UTF-8",
        ),
    ];
    for (name, bytes, label, words) in cases {
        let r = not_record_of(read_bytes(Path::new(name), &bytes, &o), name);
        assert_eq!(r.label(), label, "{name}: {r}");
        assert!(r.to_string().contains(words), "{name}: {r}");
    }
    // quakespec's own outputs, as the baseline run wrote them.
    for (file, words) in [
        ("spectra.csv", "spectra.csv"),
        ("records.csv", "records.csv"),
        ("suite.csv", "suite.csv"),
        ("elcentro_chopra.csv", "per-record spectra"),
        ("elcentro_chopra.tripartite.csv", "tripartite"),
    ] {
        let p = baseline.join(file);
        let Ok(bytes) = std::fs::read(&p) else {
            eprintln!("skipping {}: not on this machine", p.display());
            continue;
        };
        let r = not_record_of(read_bytes(&p, &bytes, &o), file);
        assert!(r.to_string().contains(words), "{file}: {r}");
    }
}

#[test]
fn forced_format_names_still_classify_but_content_goes_to_the_reader() {
    let forced = ReadOptions {
        format: Some(Format::PeerAt2),
        ..ReadOptions::default()
    };
    // A PEER download read with --format peer-at2: its .VT2 is not a failure.
    let at2 = sample_bytes("peer_at2/RSN6_IMPVALL.I_I-ELC180-hor1.AT2");
    assert_eq!(
        not_record_of(read_bytes(Path::new("a.VT2"), &at2, &forced), "vt2").label(),
        "companion"
    );
    // Prose forced through the PEER reader is the reader's line-numbered failure.
    let e = failed_of(
        read_bytes(Path::new("n.AT2"), b"just\nsome\nwords\nhere\n", &forced),
        "prose",
    );
    assert_eq!(e.line, Some(3), "{e}");
}

#[test]
fn read_file_refuses_a_file_over_the_size_bound_before_reading_it() {
    let dir = tempfile::tempdir().unwrap();
    let p = dir.path().join("huge.AT2");
    let f = std::fs::File::create(&p).unwrap();
    // Sparse: no disk used, and read_file must not read it.
    f.set_len(quakespec::record::MAX_FILE_BYTES + 1).unwrap();
    let e = failed_of(read_file(&p, &ReadOptions::default()), "huge");
    assert!(e.message.contains("256 MiB"), "{e}");
}

#[test]
fn read_bytes_equals_read_file_on_every_sample() {
    for (file, _) in sample_files() {
        let p = records_dir().join(file);
        let a = records_of(read_file(&p, &ReadOptions::default()), file);
        let b = records_of(
            read_bytes(&p, &sample_bytes(file), &ReadOptions::default()),
            file,
        );
        assert_eq!(a, b, "{file}");
    }
}

#[test]
fn orientation_and_location_of_every_sample() {
    use quakespec::record::Orientation;
    let az = |deg: f64| Orientation::azimuth(deg).unwrap();
    let h_unknown = Orientation::Horizontal { azimuth_deg: None };
    // (file, per channel: orientation and location).
    type Case<'a> = (&'a str, Vec<(Orientation, Option<&'a str>)>);
    let cases: Vec<Case> = vec![
        (
            "peer_at2/RSN6_IMPVALL.I_I-ELC180-hor1.AT2",
            vec![(az(180.0), None)],
        ),
        (
            "peer_at2/RSN6_IMPVALL.I_I-ELC270-hor2.AT2",
            vec![(az(270.0), None)],
        ),
        (
            "peer_at2/RSN753_LOMAP_CLS000-hor1.AT2",
            vec![(az(0.0), None)],
        ),
        (
            "peer_at2/RSN753_LOMAP_CLS090-hor2.AT2",
            vec![(az(90.0), None)],
        ),
        (
            "peer_at2/RSN1690_NORTH151_SYL090-hor1.AT2",
            vec![(az(90.0), None)],
        ),
        // "360" in the header: north, 0.
        (
            "peer_at2/RSN1690_NORTH151_SYL360-hor2.AT2",
            vec![(az(0.0), None)],
        ),
        (
            "peer_at2/RSN8883_14383980_13849090.AT2",
            vec![(az(90.0), None)],
        ),
        (
            "peer_at2/RSN8883_14383980_13849360.AT2",
            vec![(az(0.0), None)],
        ),
        ("peer_at2/NGA_no_1063_RRS228.AT2", vec![(az(228.0), None)]),
        ("smc/A-CAT090.AT2.smc", vec![(az(90.0), None)]),
        ("smc/A-CAT180.AT2.smc", vec![(az(180.0), None)]),
        ("knet/AOM0031801241951.NS", vec![(az(0.0), None)]),
        ("knet/AOM0031801241951.EW", vec![(az(90.0), None)]),
        (
            "knet/AICH040010061330.NS2",
            vec![(az(0.0), Some("surface"))],
        ),
        (
            "knet/AICH040010061330.EW2",
            vec![(az(90.0), Some("surface"))],
        ),
        // Integer-header #54 is 0 (not given) there; the channel code BNZ says vertical.
        (
            "cosmos_v2c/us1000hyfh_akbmrp_AKBMR--n.1000hyfh.BNZ.--.acc.V2c",
            vec![(Orientation::Vertical, None)],
        ),
        // "Chan 1: H1", "Chan 2: Up", "Chan 3: H2": horizontals of unstated azimuth.
        (
            "csmip_v2/CE58667.V2",
            vec![
                (h_unknown, None),
                (Orientation::Vertical, None),
                (h_unknown, None),
            ],
        ),
        // Text files say nothing of the component.
        (
            "csv/elcentro_chopra.csv",
            vec![(Orientation::Unknown, None)],
        ),
        (
            "csv/Kocaeli_1999_ATS-090.csv",
            vec![(Orientation::Unknown, None)],
        ),
        (
            "csv/Chi-Chi_1999_TCU068-090.csv",
            vec![(Orientation::Unknown, None)],
        ),
    ];
    let mut covered = 0;
    for (file, want) in &cases {
        let recs = read(file);
        let got: Vec<(Orientation, Option<&str>)> = recs
            .iter()
            .map(|r| (r.meta.orientation, r.meta.location.as_deref()))
            .collect();
        assert_eq!(&got, want, "{file}");
        covered += recs.len();
    }
    assert_eq!(covered, EXPECTED.len(), "every sample record listed");
}
