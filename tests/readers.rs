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
