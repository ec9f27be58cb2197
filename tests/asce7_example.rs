//! The README's hand-worked ASCE 7-16 ELF example ("ASCE 7 equivalent lateral force: a
//! hand-worked example"), number by number: every value printed in its two tables is read
//! from README.md and must be what the library gives AND what an independent step-by-step
//! evaluation of the code's formulas gives, both rounded to the digits printed. A number
//! added to those tables without a check here fails the test, as does a changed one.

use std::collections::HashMap;
use std::path::Path;

use quakespec::structure::Modes;
use quakespec::structure::asce7::{Asce7Params, CsClause, PeriodBasis, PeriodSource, elf};
use quakespec::structure::shear_building;

const HEADING: &str = "## ASCE 7 equivalent lateral force: a hand-worked example";
/// Standard gravity in in/s² (9.80665 m/s² / 0.0254 m), for the frame's floor masses.
const G_INPS2: f64 = 9.80665 / 0.0254;
/// One kip, N: 1000 lb (0.45359237 kg) under standard gravity.
const KIP_N: f64 = 453.592_37 * 9.806_65;

/// The example's two tables as README.md prints them: the step rows (key → value cell)
/// and the floor rows (one map of column header → cell per floor).
struct Printed {
    steps: Vec<(String, String)>,
    floors: Vec<HashMap<String, String>>,
}

fn readme_example() -> Printed {
    let readme = std::fs::read_to_string(Path::new(env!("CARGO_MANIFEST_DIR")).join("README.md"))
        .expect("README.md is readable");
    let start = readme
        .find(HEADING)
        .unwrap_or_else(|| panic!("README.md has no section '{HEADING}'"));
    let body = &readme[start + HEADING.len()..];
    let body = &body[..body.find("\n## ").unwrap_or(body.len())];
    let mut tables: Vec<Vec<Vec<String>>> = Vec::new();
    let mut in_table = false;
    for line in body.lines() {
        let line = line.trim();
        if line.starts_with('|') {
            if !in_table {
                tables.push(Vec::new());
                in_table = true;
            }
            let cells: Vec<String> = line
                .trim_matches('|')
                .split('|')
                .map(|c| c.trim().to_string())
                .collect();
            if !cells.iter().all(|c| c.chars().all(|ch| ch == '-')) {
                tables.last_mut().unwrap().push(cells);
            }
        } else {
            in_table = false;
        }
    }
    assert_eq!(
        tables.len(),
        2,
        "the example has a step table and a floor table"
    );
    let steps = tables[0][1..]
        .iter()
        .map(|r| {
            assert_eq!(r.len(), 4, "step row {r:?}");
            (r[0].clone(), r[3].clone())
        })
        .collect();
    let header = &tables[1][0];
    let floors = tables[1][1..]
        .iter()
        .map(|r| header.iter().cloned().zip(r.iter().cloned()).collect())
        .collect();
    Printed { steps, floors }
}

/// `value` rounded to the decimals `printed` shows must read as `printed`.
fn check(what: &str, printed: &str, value: f64) {
    let decimals = printed.split_once('.').map_or(0, |(_, d)| d.len());
    let rounded = format!("{value:.decimals$}");
    assert_eq!(
        rounded, printed,
        "{what}: README prints {printed}, computed {value} rounds to {rounded}"
    );
}

/// A value cell `number unit`: the number as printed, and the unit.
fn split_cell(cell: &str) -> (&str, &str) {
    cell.split_once(' ').unwrap_or((cell, ""))
}

/// The example by hand, in kip, ft, in and s, straight from the formulas (ASCE 7-16
/// §12.8; the uniform shear building's first period in closed form), none of it through
/// the library.
struct Hand {
    values: HashMap<&'static str, f64>,
    wh: Vec<f64>,
    cvx: Vec<f64>,
    fx: Vec<f64>,
    vx: Vec<f64>,
    drift_in: Vec<f64>,
    drift_ratio: Vec<f64>,
}

fn by_hand() -> Hand {
    let (n, w_kip, h_ft, k_kpi) = (5usize, 100.0, 12.0, 31.54);
    let (sds, sd1, s1, tl, r, cd, ie, ct, x) = (1.0, 0.6, 0.6, 8.0, 8.0, 5.5, 1.0, 0.028, 0.8);
    let hn = n as f64 * h_ft;
    let ta = ct * f64::powf(hn, x);
    let cu = 1.4; // SD1 ≥ 0.4
    let cu_ta = cu * ta;
    // A uniform N-storey shear building (m, k per floor, fixed base, free roof) has
    // ω_j = 2 √(k/m) sin((2j − 1) π / (2 (2N + 1))) (the fixed–free chain).
    let m = w_kip / G_INPS2;
    let omega1 =
        2.0 * (k_kpi / m).sqrt() * (std::f64::consts::PI / (2.0 * (2.0 * n as f64 + 1.0))).sin();
    let t1 = std::f64::consts::TAU / omega1;
    let t = t1.min(cu_ta);
    let cs2 = sds / (r / ie);
    assert!(t <= tl);
    let cs3 = sd1 / (t * r / ie);
    let cs5 = f64::max(0.044 * sds * ie, 0.01);
    let cs6 = 0.5 * s1 / (r / ie);
    let cs = cs2.min(cs3).max(cs5).max(cs6);
    let weight = n as f64 * w_kip;
    let v = cs * weight;
    let k = 1.0 + (t - 0.5) / 2.0;
    let hx: Vec<f64> = (1..=n).map(|j| j as f64 * h_ft).collect();
    let wh: Vec<f64> = hx.iter().map(|h| w_kip * h.powf(k)).collect();
    let sum_wh: f64 = wh.iter().sum();
    let cvx: Vec<f64> = wh.iter().map(|a| a / sum_wh).collect();
    let fx: Vec<f64> = cvx.iter().map(|c| c * v).collect();
    let vx: Vec<f64> = (0..n).map(|j| fx[j..].iter().sum()).collect();
    let drift_in: Vec<f64> = vx.iter().map(|s| cd * (s / k_kpi) / ie).collect();
    let drift_ratio = drift_in.iter().map(|d| d / (h_ft * 12.0)).collect();
    let mb: f64 = fx.iter().zip(&hx).map(|(f, h)| f * h).sum();
    let values = HashMap::from([
        ("hn", hn),
        ("Ta", ta),
        ("Cu", cu),
        ("Cu Ta", cu_ta),
        ("T1", t1),
        ("T", t),
        ("Cs 12.8-2", cs2),
        ("Cs max", cs3),
        ("Cs min", cs5),
        ("Cs min S1", cs6),
        ("Cs", cs),
        ("W", weight),
        ("V", v),
        ("k", k),
        ("Σ wi hi^k", sum_wh),
        ("Mb", mb),
    ]);
    Hand {
        values,
        wh,
        cvx,
        fx,
        vx,
        drift_in,
        drift_ratio,
    }
}

#[test]
fn readme_elf_example_is_reproduced_to_its_printed_digits() {
    let printed = readme_example();
    let hand = by_hand();
    let s = shear_building::read(
        &Path::new(env!("CARGO_MANIFEST_DIR")).join("data/structures/chopra_5storey.csv"),
    )
    .unwrap();
    let t1_s = Modes::solve(&s).unwrap().modes[0].period_s;
    let p = Asce7Params {
        sds_g: 1.0,
        sd1_g: 0.6,
        s1_g: 0.6,
        tl_s: 8.0,
        r: 8.0,
        cd: 5.5,
        ie: 1.0,
        ct: 0.028,
        x: 0.8,
    };
    let e = elf(&s, &p, PeriodSource::Computed { t1_s }).unwrap();
    assert_eq!(e.period_basis, PeriodBasis::CappedAtCuTa);
    assert_eq!(e.cs.governing, CsClause::Eq12_8_3, "{:?}", e.cs);
    assert_eq!(e.cs.upper_clause, CsClause::Eq12_8_3);
    let kip = |n: f64| n / KIP_N;
    let ft = |m: f64| m / 0.3048;
    let roof_wh = kip(e.floor_weight_n[4]) * ft(e.elevation_m[4]).powf(e.k);
    let library: HashMap<&str, (f64, &str)> = HashMap::from([
        ("hn", (ft(e.hn_m), "ft")),
        ("Ta", (e.ta_s, "s")),
        ("Cu", (e.cu, "")),
        ("Cu Ta", (e.cu_ta_s, "s")),
        ("T1", (t1_s, "s")),
        ("T", (e.period_s, "s")),
        ("Cs 12.8-2", (e.cs.cs_12_8_2, "")),
        ("Cs max", (e.cs.cs_upper, "")),
        ("Cs min", (e.cs.cs_12_8_5, "")),
        ("Cs min S1", (e.cs.cs_12_8_6.expect("S1 = 0.6 g"), "")),
        ("Cs", (e.cs.cs, "")),
        ("W", (kip(e.seismic_weight_n), "kip")),
        ("V", (kip(e.base_shear_n), "kip")),
        ("k", (e.k, "")),
        ("Σ wi hi^k", (roof_wh / e.cvx[4], "kip·ft^k")),
        ("Mb", (kip(ft(e.overturning_moment_nm()[0])), "kip·ft")),
    ]);
    let mut seen = 0;
    for (key, cell) in &printed.steps {
        let (number, unit) = split_cell(cell);
        let (lib, want_unit) = library
            .get(key.as_str())
            .unwrap_or_else(|| panic!("README step '{key}' ({cell}) has no check here"));
        assert_eq!(unit, *want_unit, "unit of '{key}'");
        let h = hand.values[key.as_str()];
        check(&format!("{key} (library)"), number, *lib);
        check(&format!("{key} (by hand)"), number, h);
        // The library works in SI and converts back: it agrees with the hand values to
        // rounding (1e-12 allows the unit conversions' last bits many times over).
        assert!(
            (lib - h).abs() <= 1e-12 * h.abs(),
            "{key}: library {lib} vs by hand {h}"
        );
        seen += 1;
    }
    assert_eq!(seen, library.len(), "every step is printed in the README");
    assert_eq!(printed.floors.len(), 5, "five floors");
    let st = e.elastic.storeys.as_ref().unwrap();
    for (j, row) in printed.floors.iter().enumerate() {
        let columns: [(&str, f64, f64); 8] = [
            ("floor", (j + 1) as f64, (j + 1) as f64),
            ("hx (ft)", ft(e.elevation_m[j]), 12.0 * (j + 1) as f64),
            (
                "wx hx^k",
                kip(e.floor_weight_n[j]) * ft(e.elevation_m[j]).powf(e.k),
                hand.wh[j],
            ),
            ("Cvx", e.cvx[j], hand.cvx[j]),
            ("Fx (kip)", kip(e.force_n()[j]), hand.fx[j]),
            ("Vx (kip)", kip(st.shear_n[j]), hand.vx[j]),
            ("Δ (in)", e.drift_m[j] / 0.0254, hand.drift_in[j]),
            ("Δ/hsx", e.drift_ratio[j], hand.drift_ratio[j]),
        ];
        assert_eq!(row.len(), columns.len(), "floor row {row:?}");
        for (col, lib, h) in columns {
            let cell = row
                .get(col)
                .unwrap_or_else(|| panic!("README floor table has no column '{col}': {row:?}"));
            check(&format!("floor {} {col} (library)", j + 1), cell, lib);
            check(&format!("floor {} {col} (by hand)", j + 1), cell, h);
            assert!(
                (lib - h).abs() <= 1e-12 * h.abs(),
                "floor {} {col}: library {lib} vs by hand {h}",
                j + 1
            );
        }
    }
}
