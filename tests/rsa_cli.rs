//! `quakespec rsa` end to end: Chopra's five-storey frame (data/structures/) on a flat
//! design spectrum against the closed forms of its effective masses (read from `modal`'s
//! modes.csv, an independent path), a record's spectrum picked by id and damping from a
//! spectra.csv, suite.csv and rotd.csv inputs, general matrices with equal frequencies,
//! and the refusals.

mod common;

use common::{qs, read_csv};

use std::path::{Path, PathBuf};

use predicates::prelude::*;

fn chopra() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("data/structures/chopra_5storey.csv")
}

/// g in in/s² (g = 9.80665 m/s²).
const G_INPS2: f64 = 9.80665 / 0.0254;

/// Column `name` of a table, as numbers.
fn column(table: &(Vec<String>, Vec<Vec<String>>), name: &str) -> Vec<f64> {
    let k = table
        .0
        .iter()
        .position(|c| c == name)
        .unwrap_or_else(|| panic!("no column {name} in {:?}", table.0));
    table
        .1
        .iter()
        .map(|r| {
            r[k].parse()
                .unwrap_or_else(|_| panic!("{name}: '{}' is not a number", r[k]))
        })
        .collect()
}

fn rel(a: f64, b: f64) -> f64 {
    (a - b).abs() / b.abs()
}

/// A flat design spectrum, PSA = `a_g` over 0.01–10 s.
fn flat_design(dir: &Path, a_g: f64) -> PathBuf {
    let p = dir.join("flat.csv");
    std::fs::write(&p, format!("period_s,psa_g\n0.01,{a_g}\n10,{a_g}\n")).unwrap();
    p
}

#[test]
fn chopra_frame_on_a_flat_spectrum_matches_its_effective_masses() {
    let dir = tempfile::tempdir().unwrap();
    let a_g = 0.5;
    let spectrum = flat_design(dir.path(), a_g);
    let out = dir.path().join("rsa");
    qs().arg("rsa")
        .arg(chopra())
        .arg("--spectrum")
        .arg(&spectrum)
        .arg("--out")
        .arg(&out)
        .assert()
        .success()
        .stdout(predicate::str::contains("chopra_5storey.csv: 5 of 5 modes"))
        .stdout(predicate::str::contains("flat.csv (design spectrum, 5 %)"))
        .stdout(predicate::str::contains(
            "note: a design spectrum is defined at 5 % damping",
        ));
    let modal = dir.path().join("modal");
    qs().arg("modal")
        .arg(chopra())
        .arg("--out")
        .arg(&modal)
        .assert()
        .success();
    let modes = read_csv(&modal.join("modes.csv"));
    let masses = column(&modes, "effective_mass_kip_s2/in");
    let a = a_g * G_INPS2;

    // Per mode: Vbn = Mn*·A.
    let per_mode = read_csv(&out.join("rsa_modes.csv"));
    assert_eq!(per_mode.1.len(), 25, "5 modes × 5 storeys");
    let vb_mode = column(&per_mode, "base_shear_kip");
    let mode_no = column(&per_mode, "mode");
    let mut worst: f64 = 0.0;
    for (k, (&n, &vb)) in mode_no.iter().zip(&vb_mode).enumerate() {
        let want = masses[n as usize - 1] * a;
        let e = rel(vb, want);
        worst = worst.max(e);
        assert!(
            e < 1e-12,
            "row {k}, mode {n}: Vb {vb} kip vs Mn*·A {want} kip ({e:e})"
        );
    }
    // The storey-1 shear of each mode is its base shear.
    let shear = column(&per_mode, "storey_shear_kip");
    for k in (0..25).step_by(5) {
        assert!(
            rel(shear[k], vb_mode[k]) < 1e-12,
            "row {k}: V1 {} vs Vb {}",
            shear[k],
            vb_mode[k]
        );
    }

    // Combined: Vb,SRSS = A·√Σ Mn*², Vb,ABS = A·Σ Mn* = A·(5 floors of 100 kip/g) = 250 kip.
    let table = read_csv(&out.join("rsa.csv"));
    assert_eq!(table.0[..2], ["storey", "elevation_in"]);
    assert!(table.0.contains(&"storey_shear_srss_kip".to_string()));
    assert!(
        table
            .0
            .contains(&"overturning_moment_cqc_kip_in".to_string())
    );
    assert!(table.0.contains(&"drift_ratio_abs".to_string()));
    let srss = column(&table, "storey_shear_srss_kip")[0];
    let want = a * masses.iter().map(|m| m * m).sum::<f64>().sqrt();
    let e = rel(srss, want);
    assert!(
        e < 1e-12,
        "Vb,SRSS {srss} kip vs A√ΣMn*² {want} kip ({e:e})"
    );
    let abs = column(&table, "storey_shear_abs_kip")[0];
    assert!(rel(abs, 250.0) < 1e-12, "Vb,ABS {abs} kip vs 250 kip");
    let cqc = column(&table, "storey_shear_cqc_kip")[0];
    assert!(
        abs >= cqc && cqc > 0.9 * srss,
        "ABS {abs} ≥ CQC {cqc} ~ SRSS {srss}"
    );
    let elevation = column(&table, "elevation_in");
    assert!(
        rel(elevation[4], 720.0) < 1e-14,
        "roof at 5 × 12 ft = 720 in: {}",
        elevation[4]
    );
    println!("worst per-mode base shear error {worst:e}, SRSS {e:e}");

    let svg = std::fs::read_to_string(out.join("rsa_profile.svg")).unwrap();
    assert!(svg.contains("Storey shear") && svg.contains("elevation (in)") && svg.contains("CQC"));
}

/// A spectra.csv of two records at two dampings, PSA = c/T with c per record and damping:
/// a straight line on log axes, so the modes' PSA is c/Tn exactly (to rounding).
fn power_law_spectra(dir: &Path) -> PathBuf {
    let mut text = String::from("record,damping,period_s,sd_m,sv_mps,sa_g,psv_mps,psa_g\n");
    for (id, c) in [("a", 1.0), ("b", 2.0)] {
        for (d, f) in [(0.05, 0.3), (0.02, 0.4)] {
            for t in [0.0, 0.05, 0.2, 1.0, 4.0] {
                let psa = if t > 0.0 { c * f / t } else { c * f };
                text += &format!("{id},{d},{t},0,0,0,0,{psa}\n");
            }
        }
    }
    let p = dir.join("spectra.csv");
    std::fs::write(&p, text).unwrap();
    p
}

#[test]
fn a_record_is_read_at_the_modes_damping_and_interpolated_log_log() {
    let dir = tempfile::tempdir().unwrap();
    let spectra = power_law_spectra(dir.path());
    let out = dir.path().join("rsa");
    qs().args([
        "rsa",
        "--damping",
        "0.02",
        "--record",
        "b",
        "--combine",
        "cqc",
        "--modes",
        "auto",
    ])
    .arg(chopra())
    .arg("--spectrum")
    .arg(&spectra)
    .arg("--out")
    .arg(&out)
    .assert()
    .success()
    .stdout(predicate::str::contains(
        "2 of 5 modes (cumulative mass ratio 0.9667)",
    ))
    .stdout(predicate::str::contains("spectrum: spectra.csv, record b"));
    let per_mode = read_csv(&out.join("rsa_modes.csv"));
    let (t, psa, sd) = (
        column(&per_mode, "period_s"),
        column(&per_mode, "psa_g"),
        column(&per_mode, "sd_in"),
    );
    assert_eq!(t.len(), 10, "auto keeps 2 modes (96.7 % of the mass)");
    for k in 0..t.len() {
        let want = 2.0 * 0.4 / t[k];
        assert!(
            rel(psa[k], want) < 1e-13,
            "T {}: PSA {} vs {want}",
            t[k],
            psa[k]
        );
        // Dn = PSA·g/ωn².
        let w = std::f64::consts::TAU / t[k];
        let d = want * G_INPS2 / (w * w);
        assert!(
            rel(sd[k], d) < 1e-12,
            "T {}: SD {} in vs {d} in",
            t[k],
            sd[k]
        );
    }
    let table = read_csv(&out.join("rsa.csv"));
    assert_eq!(
        table.0,
        [
            "storey",
            "elevation_in",
            "displacement_cqc_in",
            "drift_cqc_in",
            "drift_ratio_cqc",
            "force_cqc_kip",
            "storey_shear_cqc_kip",
            "overturning_moment_cqc_kip_in"
        ]
    );
}

#[test]
fn suite_and_rotd_files_give_their_statistic_or_measure() {
    let dir = tempfile::tempdir().unwrap();
    let suite = dir.path().join("suite.csv");
    let mut text =
        String::from("damping,period_s,measure,count,mean,geomean,sigma_ln,min,p16,p50,p84,max\n");
    for t in [0.1, 1.0, 3.0] {
        text += &format!(
            "0.05,{t},psa_g,3,1,1,0.1,0.1,0.2,{},{},2\n",
            0.3 / t,
            0.6 / t
        );
    }
    std::fs::write(&suite, text).unwrap();
    let out = dir.path().join("s");
    qs().arg("rsa")
        .arg(chopra())
        .args(["--record", "p84", "--modes", "1", "--spectrum"])
        .arg(&suite)
        .arg("--out")
        .arg(&out)
        .assert()
        .success()
        .stdout(predicate::str::contains(
            "spectrum: suite.csv, p84 of psa_g",
        ));
    let per_mode = read_csv(&out.join("rsa_modes.csv"));
    let (t, psa) = (
        column(&per_mode, "period_s")[0],
        column(&per_mode, "psa_g")[0],
    );
    assert!(
        rel(psa, 0.6 / t) < 1e-13,
        "p84 at T1 {t}: {psa} vs {}",
        0.6 / t
    );

    let rotd = dir.path().join("rotd.csv");
    let mut text = String::from(
        "pair,h1,h2,damping,period_s,rotd00_psa_g,rotd50_psa_g,rotd100_psa_g,rotd100_angle_deg,gmroti50_psa_g,gm_psa_g,rotd50_sd_m,rotd100_sd_m\n",
    );
    for t in [0.1, 1.0, 3.0] {
        text += &format!(
            "P,x,y,0.05,{t},{},{},{},0,0.1,0.1,0,0\n",
            0.1 / t,
            0.2 / t,
            0.4 / t
        );
    }
    std::fs::write(&rotd, text).unwrap();
    for (measure, c) in [(None, 0.2), (Some("rotd100"), 0.4)] {
        let mut cmd = qs();
        cmd.arg("rsa")
            .arg(chopra())
            .args(["--modes", "1", "--spectrum"])
            .arg(&rotd);
        if let Some(m) = measure {
            cmd.args(["--measure", m]);
        }
        cmd.arg("--out").arg(&out).assert().success();
        let per_mode = read_csv(&out.join("rsa_modes.csv"));
        let (t, psa) = (
            column(&per_mode, "period_s")[0],
            column(&per_mode, "psa_g")[0],
        );
        assert!(
            rel(psa, c / t) < 1e-13,
            "{measure:?} at T1 {t}: {psa} vs {}",
            c / t
        );
    }
}

/// K = k M with M full: every mode has ω² = k, ρ = 1 for every pair, and the CQC
/// displacement is |D r| whatever basis the solver picked (Σ Γn φn = r).
#[test]
fn general_matrices_of_equal_frequencies_combine_by_cqc_as_the_sum() {
    let dir = tempfile::tempdir().unwrap();
    let m = [[2.0, 0.5, 0.2], [0.5, 3.0, 0.4], [0.2, 0.4, 1.5]];
    let k_over_m = 400.0;
    let r = [1.0, 2.0, -0.5];
    let matrix = |scale: f64| {
        let mut s = String::from("a,b,c\n");
        for row in m {
            s += &row.map(|x| (x * 1e4 * scale).to_string()).join(",");
            s += "\n";
        }
        s
    };
    let (mp, kp, rp) = (
        dir.path().join("m.csv"),
        dir.path().join("k.csv"),
        dir.path().join("r.csv"),
    );
    std::fs::write(&mp, matrix(1.0)).unwrap();
    std::fs::write(&kp, matrix(k_over_m)).unwrap();
    std::fs::write(&rp, format!("r\n{}\n{}\n{}\n", r[0], r[1], r[2])).unwrap();
    let spectrum = flat_design(dir.path(), 0.3);
    let out = dir.path().join("rsa");
    qs().arg("rsa")
        .arg("--mass")
        .arg(&mp)
        .arg("--stiffness")
        .arg(&kp)
        .arg("--influence")
        .arg(&rp)
        .arg("--spectrum")
        .arg(&spectrum)
        .arg("--out")
        .arg(&out)
        .assert()
        .success();
    let d = 0.3 * 9.80665 / k_over_m;
    let table = read_csv(&out.join("rsa.csv"));
    assert_eq!(
        table.0[..4],
        [
            "dof",
            "displacement_srss_m",
            "displacement_cqc_m",
            "displacement_abs_m"
        ]
    );
    let cqc = column(&table, "displacement_cqc_m");
    for j in 0..3 {
        let want = (d * r[j]).abs();
        assert!(
            (cqc[j] - want).abs() < 1e-12 * d,
            "dof {j}: CQC {} m vs |D r| {want} m",
            cqc[j]
        );
    }
    let per_mode = read_csv(&out.join("rsa_modes.csv"));
    assert_eq!(per_mode.0[8..], ["dof", "displacement_m", "force_N"]);
}

#[test]
fn refusals_name_what_to_change() {
    let dir = tempfile::tempdir().unwrap();
    let spectra = power_law_spectra(dir.path());
    let run = |args: &[&str], spectrum: &Path, what: &str| {
        qs().arg("rsa")
            .arg(chopra())
            .args(args)
            .arg("--spectrum")
            .arg(spectrum)
            .arg("--out")
            .arg(dir.path().join("out"))
            .assert()
            .code(2)
            .stderr(predicate::str::contains(what));
    };
    run(
        &["--record", "zz"],
        &spectra,
        "no record 'zz'; the file holds 2 records: 'a', 'b'",
    );
    run(
        &[],
        &spectra,
        "holds 2 records: name one with --record ('a', 'b')",
    );
    run(
        &["--record", "a", "--damping", "0.03"],
        &spectra,
        "has curves at damping 0.05, 0.02 only, but mode 1 has ξ = 0.03",
    );
    run(
        &["--record", "a", "--modes", "6"],
        &spectra,
        "--modes 6: the structure has 5 modes",
    );
    run(
        &["--record", "a", "--combine", "max"],
        &spectra,
        "unknown combination 'max'",
    );
    // A spectrum from 0.5 s: mode 3 (0.4347 s) and beyond are outside it.
    let narrow = dir.path().join("narrow.csv");
    std::fs::write(&narrow, "period_s,psa_g\n0.5,1\n3,0.2\n").unwrap();
    run(&[], &narrow, "mode 3 (T = 0.434");
    run(
        &[],
        &narrow,
        "is outside the periods of narrow.csv (design spectrum, 5 %) (0.5–3 s)",
    );
    qs().arg("rsa")
        .arg(chopra())
        .args(["--modes", "2", "--spectrum"])
        .arg(&narrow)
        .arg("--out")
        .arg(dir.path().join("out"))
        .assert()
        .success();
}

/// code.csv as (quantity → value, clause).
fn code_rows(path: &Path) -> std::collections::HashMap<String, (f64, String)> {
    let (header, rows) = read_csv(path);
    assert_eq!(header, ["quantity", "value", "unit", "clause"]);
    rows.into_iter()
        .map(|r| (r[0].clone(), (r[1].parse().unwrap(), r[3].clone())))
        .collect()
}

#[test]
fn code_asce7_runs_elf_beside_the_modal_procedure_scaled_to_it() {
    // Chopra's frame (5 × 12 ft, 100 kip a floor) with SDS 1.0, SD1 0.6, S1 0.6, TL 8,
    // R 8, Cd 5.5, Ie 1, steel moment frame. By hand, ASCE/SEI 7-16: Ta = 0.028·60^0.8 s
    // (Eq. 12.8-7, Table 12.8-2), Cu = 1.4 (Table 12.8-1, SD1 ≥ 0.4), T = min(T1 = 2.0 s,
    // Cu·Ta) = Cu·Ta (§12.8.2); Cs = SD1/(T·R/Ie) (Eq. 12.8-3, below SDS/(R/Ie) = 0.125,
    // above 0.044 and 0.5·S1/(R/Ie) = 0.0375); V = Cs·W, W = 500 kip (Eq. 12.8-1).
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("code");
    let args = [
        "--code",
        "asce7",
        "--sds",
        "1.0",
        "--sd1",
        "0.6",
        "--s1",
        "0.6",
        "--tl",
        "8",
        "--r",
        "8",
        "--cd",
        "5.5",
        "--ie",
        "1",
        "--structure-type",
        "steel-mrf",
    ];
    qs().arg("rsa")
        .arg(chopra())
        .args(args)
        .arg("--out")
        .arg(&out)
        .assert()
        .success()
        .stdout(predicate::str::contains("(Eq. 12.8-3)"));
    let code = code_rows(&out.join("code.csv"));
    let ta_s = 0.028 * 60f64.powf(0.8);
    let t_s = 1.4 * ta_s;
    let cs = 0.6 / (t_s * 8.0);
    let v_kip = cs * 500.0;
    for (q, want) in [("Ta", ta_s), ("T", t_s), ("Cs", cs), ("V", v_kip)] {
        let got = code[q].0;
        assert!(
            rel(got, want) < 1e-9,
            "{q}: code.csv {got} vs by hand {want}"
        );
    }
    assert_eq!(code["Cs"].1, "12.8-3", "governing clause");
    // The modal side: Vt is the elastic CQC base shear of rsa.csv divided by R/Ie
    // (§12.9.1.2); below V, so every force is scaled by V/Vt and the design base shear is V
    // (§12.9.1.4.1); Cs did not come from Eq. 12.8-6, so drifts are not scaled further.
    let rsa = read_csv(&out.join("rsa.csv"));
    let elastic_kip = column(&rsa, "storey_shear_cqc_kip")[0];
    let vt_kip = elastic_kip / 8.0;
    assert!(vt_kip < v_kip, "the case scales: Vt {vt_kip} vs V {v_kip}");
    let checks = [
        ("modal_Vt_elastic", elastic_kip),
        ("modal_Vt", vt_kip),
        ("modal_force_scale", v_kip / vt_kip),
        ("modal_V", v_kip),
        ("modal_drift_scale", 1.0),
    ];
    for (q, want) in checks {
        let got = code[q].0;
        assert!(rel(got, want) < 1e-9, "{q}: code.csv {got} vs {want}");
    }
    // Modal drifts are the elastic CQC drifts × Cd/R (§12.9.1.2: ÷ R/Ie, × Cd/Ie).
    let drift = column(&rsa, "drift_cqc_in");
    for (j, d) in drift.iter().enumerate() {
        let got = code[&format!("modal_drift_{}", j + 1)].0;
        let want = d * 5.5 / 8.0;
        assert!(
            rel(got, want) < 1e-9,
            "storey {}: drift {got} vs {want}",
            j + 1
        );
    }
    // Without Ct and x there is no Ta: refused, saying what to give.
    qs().arg("rsa")
        .arg(chopra())
        .args(&args[..16])
        .arg("--out")
        .arg(dir.path().join("none"))
        .assert()
        .code(2)
        .stderr(predicate::str::contains("--structure-type"));
}
