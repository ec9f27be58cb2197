//! `quakespec modal` end to end on Chopra's five-storey shear frame (data/structures/), and
//! its refusals of bad input.

mod common;

use common::{num, qs, read_csv};

use std::path::{Path, PathBuf};

use predicates::prelude::*;

fn sample(name: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("data/structures")
        .join(name)
}

/// Chopra, *Dynamics of Structures*, the five-storey frame (ch. 13): periods and
/// effective modal masses as printed.
const CHOPRA_PERIODS_S: [f64; 5] = [2.000, 0.6852, 0.4346, 0.3383, 0.2966];
const CHOPRA_MASS_PERCENT: [f64; 5] = [87.95, 8.72, 2.42, 0.75, 0.16];

#[test]
fn chopra_five_storey_frame_end_to_end() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("out");
    qs().arg("modal")
        .arg(sample("chopra_5storey.csv"))
        .arg("--out")
        .arg(&out)
        .assert()
        .success()
        .stdout(predicate::str::contains(
            "chopra_5storey.csv: 5 degrees of freedom",
        ));

    let (header, rows) = read_csv(&out.join("modes.csv"));
    assert_eq!(
        header,
        [
            "mode",
            "period_s",
            "frequency_hz",
            "participation_factor",
            "effective_mass_kip_s2/in",
            "effective_mass_ratio",
            "cumulative_mass_ratio"
        ]
    );
    assert_eq!(rows.len(), 5);
    let t1 = num(&rows[0][1]);
    // The frame is tuned to 2 s with g ≈ 386 in/s²; with 9.80665 m/s² it is 2.0004 s.
    assert!((t1 / 2.0 - 1.0).abs() < 5e-4, "T1 = {t1} s, Chopra 2.000 s");
    assert!(
        (t1 - 2.0004).abs() < 0.5e-4,
        "T1 = {t1} s, 2.0004 s expected"
    );
    // m per floor in kip·s²/in: 100 kip over g in in/s².
    let m_floor = 100.0 / (9.806_65 / 0.0254);
    let mut cumulative = 0.0;
    for (n, row) in rows.iter().enumerate() {
        assert_eq!(row[0], (n + 1).to_string());
        let (t, f, gamma, mass, ratio, cum) = (
            num(&row[1]),
            num(&row[2]),
            num(&row[3]),
            num(&row[4]),
            num(&row[5]),
            num(&row[6]),
        );
        // Tn/T1 scaled by Chopra's T1 = 2.000 s, to his printed digits (±half the last).
        let scaled = CHOPRA_PERIODS_S[0] * t / t1;
        assert!(
            (scaled - CHOPRA_PERIODS_S[n]).abs() <= 0.5e-4,
            "mode {}: 2.000·Tn/T1 = {scaled:.6} s, Chopra {} s",
            n + 1,
            CHOPRA_PERIODS_S[n]
        );
        let percent = 100.0 * ratio;
        assert!(
            (percent - CHOPRA_MASS_PERCENT[n]).abs() <= 0.005,
            "mode {}: effective mass {percent:.5} %, Chopra {} %",
            n + 1,
            CHOPRA_MASS_PERCENT[n]
        );
        assert!((f * t - 1.0).abs() < 1e-14, "f·T = {}", f * t);
        // Mn* = Γn² (mass-normalized modes), in kip·s²/in, of the total 5 m.
        assert!((gamma * gamma - mass).abs() < 1e-12 * mass);
        assert!((mass / (5.0 * m_floor) - ratio).abs() < 1e-12);
        cumulative += ratio;
        assert!((cum - cumulative).abs() < 1e-14);
    }
    assert!((cumulative - 1.0).abs() < 1e-12, "Σ ratios = {cumulative}");

    // The uniform shear building's modes in closed form: φ_jn ∝ sin(j(2n-1)π/(2N+1)).
    let (header, rows) = read_csv(&out.join("mode_shapes.csv"));
    let mut want = vec!["storey".to_string(), "elevation_m".to_string()];
    want.extend((1..=5).map(|n| format!("phi_{n}")));
    want.extend((1..=5).map(|n| format!("phi_{n}_roof")));
    assert_eq!(header, want);
    assert_eq!(rows.len(), 5);
    let shape = |j: usize, n: usize| ((j * (2 * n - 1)) as f64 * std::f64::consts::PI / 11.0).sin();
    for n in 1..=5 {
        let mut modal_mass = 0.0;
        for (j, row) in rows.iter().enumerate() {
            let storey = j + 1;
            assert_eq!(row[0], storey.to_string());
            let z = num(&row[1]);
            assert!(
                (z - 3.6576 * storey as f64).abs() < 1e-12,
                "elevation {z} m"
            );
            let phi = num(&row[1 + n]);
            let roof = num(&row[6 + n]);
            let closed = shape(storey, n) / shape(5, n);
            assert!(
                (roof - closed).abs() < 1e-10,
                "mode {n}, storey {storey}: φ/φ_roof = {roof}, closed form {closed}"
            );
            modal_mass += m_floor * phi * phi;
        }
        assert!(
            (modal_mass - 1.0).abs() < 1e-12,
            "mode {n}: φᵀMφ = {modal_mass} (kip·s²/in units)"
        );
        assert_eq!(num(&rows[4][6 + n]), 1.0);
    }
    let svg = std::fs::read_to_string(out.join("mode_shapes.svg")).unwrap();
    assert!(
        svg.starts_with("<svg") || svg.starts_with("<?xml"),
        "{}",
        &svg[..40]
    );
    for n in 1..=5 {
        assert!(
            svg.contains(&format!("mode {n}, T = ")),
            "mode {n} in the legend"
        );
    }
}

#[test]
fn bad_structures_exit_2_naming_file_and_line() {
    let dir = tempfile::tempdir().unwrap();
    let bad = dir.path().join("bad.csv");
    std::fs::write(
        &bad,
        "storey,height_m,mass_kg,stiffness_N/m\n1,3,1000,1e6\n2,3,1000,0\n",
    )
    .unwrap();
    let out = dir.path().join("out");
    qs().arg("modal")
        .arg(&bad)
        .arg("--out")
        .arg(&out)
        .assert()
        .code(2)
        .stderr(predicate::str::contains(
            "bad.csv:3: storey 2: stiffness_N/m 0 must be a positive number",
        ));
    assert!(!out.exists(), "nothing written for a bad structure");

    std::fs::write(
        &bad,
        "storey,height_m,mass_kg,stiffness_N/in\n1,3,1000,1e6\n",
    )
    .unwrap();
    qs().arg("modal")
        .arg(&bad)
        .arg("--out")
        .arg(&out)
        .assert()
        .code(2)
        .stderr(predicate::str::contains(
            "bad.csv:1: column 4 is 'stiffness_N/in': use stiffness_N/m or stiffness_kN/m or stiffness_kip/in",
        ));

    qs().arg("modal")
        .arg(dir.path().join("missing.csv"))
        .arg("--out")
        .arg(&out)
        .assert()
        .code(2)
        .stderr(predicate::str::contains("missing.csv"));
}

/// The general-matrix form: Chopra's frame as M and K in SI, the same periods as the
/// shear-building CSV (two readers, one eigen solver) to 1e-12.
#[test]
fn general_matrices_match_the_shear_building() {
    let dir = tempfile::tempdir().unwrap();
    let (m, k) = (45_359.237, 31.54 * 4_448.221_615_260_5 / 0.0254);
    let mut mass = String::from("f1,f2,f3,f4,f5\n");
    let mut stiff = mass.clone();
    for i in 0..5_usize {
        let row_m: Vec<String> = (0..5)
            .map(|j| if i == j { m.to_string() } else { "0".into() })
            .collect();
        let row_k: Vec<String> = (0..5)
            .map(|j| {
                let v = match i.abs_diff(j) {
                    0 if i < 4 => 2.0 * k,
                    0 => k,
                    1 => -k,
                    _ => 0.0,
                };
                v.to_string()
            })
            .collect();
        mass += &(row_m.join(",") + "\n");
        stiff += &(row_k.join(",") + "\n");
    }
    let (mp, kp) = (dir.path().join("M.csv"), dir.path().join("K.csv"));
    std::fs::write(&mp, mass).unwrap();
    std::fs::write(&kp, stiff).unwrap();
    let (general, storeys) = (dir.path().join("g"), dir.path().join("s"));
    qs().arg("modal")
        .arg("--mass")
        .arg(&mp)
        .arg("--stiffness")
        .arg(&kp)
        .arg("--out")
        .arg(&general)
        .assert()
        .success();
    qs().arg("modal")
        .arg(sample("chopra_5storey.csv"))
        .arg("--out")
        .arg(&storeys)
        .assert()
        .success();
    let (hg, rg) = read_csv(&general.join("modes.csv"));
    let (_, rs) = read_csv(&storeys.join("modes.csv"));
    assert_eq!(hg[4], "effective_mass_kg");
    for (g, s) in rg.iter().zip(&rs) {
        let (tg, ts) = (num(&g[1]), num(&s[1]));
        assert!(
            (tg - ts).abs() < 1e-12 * ts,
            "mode {}: {tg} s against {ts} s",
            g[0]
        );
        let (eg, es) = (num(&g[5]), num(&s[5]));
        assert!(
            (eg - es).abs() < 1e-12,
            "mode {}: ratio {eg} against {es}",
            g[0]
        );
    }
    let (header, rows) = read_csv(&general.join("mode_shapes.csv"));
    assert_eq!(&header[..2], ["dof", "phi_1"]);
    assert_eq!(rows[0][0], "f1");

    // Both forms at once is a usage error.
    qs().arg("modal")
        .arg(sample("chopra_5storey.csv"))
        .arg("--mass")
        .arg(&mp)
        .arg("--stiffness")
        .arg(&kp)
        .arg("--out")
        .arg(&general)
        .assert()
        .code(2);
}
