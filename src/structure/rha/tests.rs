//! Response-history analysis against independent paths: the SDOF reference for one storey,
//! the direct integration of the full system for several, and the textbook's Σ Γn φn Dn.

use super::*;
use crate::record::{FileOutcome, ReadOptions};
use crate::response::PeakMode;
use crate::response::reference::oscillator_peaks;
use crate::structure::MassUnit;
use crate::structure::direct::displacement_history;
use crate::structure::shear_building::shear_building;

/// The bundled El Centro 1940 N-S, Chopra's 0.02 s digitization (1560 samples).
fn elcentro() -> Record {
    let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("data/records/csv/elcentro_chopra.csv");
    match crate::record::read_file(&path, &ReadOptions::default()) {
        FileOutcome::Records(mut r) => r.remove(0),
        other => panic!("{}: {other:?}", path.display()),
    }
}

fn building(masses_kg: &[f64], stiffnesses_npm: &[f64], heights_m: &[f64]) -> Structure {
    shear_building(
        "test".into(),
        (1..=masses_kg.len()).map(|j| j.to_string()).collect(),
        heights_m.to_vec(),
        masses_kg,
        stiffnesses_npm,
        MassUnit::Kg,
    )
}

/// An irregular five-storey building: a soft, tall first storey, a heavy third floor,
/// stiffness tapering up. T1 ≈ 0.9 s.
fn irregular_five() -> Structure {
    building(
        &[3.0e5, 2.6e5, 4.1e5, 2.2e5, 1.5e5],
        &[1.4e8, 2.9e8, 2.4e8, 1.9e8, 1.1e8],
        &[5.0, 3.5, 3.5, 3.2, 3.2],
    )
}

fn rel(a: f64, b: f64) -> f64 {
    (a - b).abs() / b.abs()
}

/// One storey is one SDOF oscillator: Γ φ = 1, so the roof displacement is D itself, the
/// reference's own recurrence at the same step; peaks read at the samples agree to
/// rounding (1e-9 asked; the recurrence's arithmetic is the same, what is left is the
/// rounding of Γ·φ = √m · (1/√m), measured 3e-16), and the base shear is k times it.
#[test]
fn one_storey_equals_the_records_sdof_response() {
    let records = [
        elcentro(),
        crate::bench::broadband_record("bb", 3000, 0.005, 7),
    ];
    let mut worst: f64 = 0.0;
    for rec in &records {
        for &(m, k, xi) in &[
            (2.0e5, 8.0e7, 0.05),
            (5.0e4, 3.0e8, 0.02),
            (1.0e6, 1.0e7, 0.1),
        ] {
            let s = building(&[m], &[k], &[3.0]);
            let modes = Modes::solve(&s).unwrap();
            let model = RhaModel::new(&s, &modes, &ModalDamping::Uniform(xi)).unwrap();
            let (peaks, _) = analyse(&model, std::slice::from_ref(rec), &CpuHistories, 4).unwrap();
            let osc = model.oscillators[0];
            let sdof = oscillator_peaks(osc, rec.dt_s, &rec.accel_mps2, PeakMode::Samples);
            let got = peaks[0].roof_displacement_m();
            let e = rel(got, sdof.sd_m);
            worst = worst.max(e);
            assert!(
                e < 1e-9,
                "{} T = {} s ξ = {xi}: RHA roof {got:e} m vs SDOF SD {:e} m",
                rec.id,
                osc.period_s,
                sdof.sd_m
            );
            let vb = peaks[0].base_shear_n;
            assert!(
                rel(vb, k * sdof.sd_m) < 1e-9,
                "{} T = {} s: base shear {vb:e} N vs k·SD {:e} N",
                rec.id,
                osc.period_s,
                k * sdof.sd_m
            );
        }
    }
    eprintln!("one storey vs SDOF reference: worst relative difference {worst:e}");
}

/// The peaks of every quantity, from a displacement history (N × samples), by the statics
/// of each sample ([`StaticResponse::of_displacements`]) — not the superposition's map.
fn peaks_of_history(s: &Structure, u: &DMatrix<f64>) -> RhaPeaks {
    let n = s.n_dof();
    let mut p = RhaPeaks {
        displacement_m: vec![0.0; n],
        storeys: Some(StoreyPeaks {
            drift_m: vec![0.0; n],
            drift_ratio: vec![0.0; n],
            shear_n: vec![0.0; n],
            overturning_moment_nm: vec![0.0; n],
        }),
        base_shear_n: 0.0,
    };
    let max = |a: &mut [f64], b: &[f64]| {
        a.iter_mut().zip(b).for_each(|(a, b)| *a = a.max(b.abs()));
    };
    for k in 0..u.ncols() {
        let st = StaticResponse::of_displacements(s, &u.column(k).into_owned());
        max(&mut p.displacement_m, &st.displacement_m);
        let (ps, ss) = (p.storeys.as_mut().unwrap(), st.storeys.as_ref().unwrap());
        max(&mut ps.drift_m, &ss.drift_m);
        max(&mut ps.drift_ratio, &ss.drift_ratio);
        max(&mut ps.shear_n, &ss.shear_n);
        max(&mut ps.overturning_moment_nm, &ss.overturning_moment_nm);
        p.base_shear_n = p.base_shear_n.max(st.base_shear_n.abs());
    }
    p
}

/// The largest relative difference of every peak of `a` from `b`, with what it is.
fn worst_difference(a: &RhaPeaks, b: &RhaPeaks) -> (f64, String) {
    let mut worst = (0.0, String::new());
    let mut check = |what: &str, x: &[f64], y: &[f64]| {
        for (j, (x, y)) in x.iter().zip(y).enumerate() {
            let e = rel(*x, *y);
            if e > worst.0 {
                worst = (e, format!("{what} {} ({x:e} vs {y:e})", j + 1));
            }
        }
    };
    check("floor displacement", &a.displacement_m, &b.displacement_m);
    let (sa, sb) = (a.storeys.as_ref().unwrap(), b.storeys.as_ref().unwrap());
    check("drift", &sa.drift_m, &sb.drift_m);
    check("drift ratio", &sa.drift_ratio, &sb.drift_ratio);
    check("storey shear", &sa.shear_n, &sb.shear_n);
    check(
        "overturning moment",
        &sa.overturning_moment_nm,
        &sb.overturning_moment_nm,
    );
    check("base shear", &[a.base_shear_n], &[b.base_shear_n]);
    worst
}

/// With every mode kept, modal superposition is the exact solution of the full system
/// (classical damping uncouples it exactly), and so is the direct first-order-hold
/// integration: the two agree to rounding. 1e-6 asked; what is left is the rounding of the
/// eigenvectors and of the 12×12 matrix exponential over 1560 steps (measured ~1e-12).
#[test]
fn all_modes_equal_the_direct_integration_of_the_full_system() {
    let rec = elcentro();
    let s = irregular_five();
    let modes = Modes::solve(&s).unwrap();
    let mut worst_all: f64 = 0.0;
    for damping in [
        ModalDamping::Uniform(0.05),
        ModalDamping::parse_rayleigh("0.05:1,0.03:4").unwrap(),
    ] {
        let model = RhaModel::new(&s, &modes, &damping).unwrap();
        let (peaks, _) = analyse(&model, std::slice::from_ref(&rec), &CpuHistories, 1).unwrap();
        let c = damping.matrix(&s, &modes).unwrap();
        let u = displacement_history(&s, &c, &rec.accel_mps2, rec.dt_s);
        let direct = peaks_of_history(&s, &u);
        let (worst, what) = worst_difference(&peaks[0], &direct);
        worst_all = worst_all.max(worst);
        assert!(
            worst < 1e-6,
            "{damping:?}: modal vs direct, worst {what}: relative {worst:e}"
        );
    }
    eprintln!("modal (all modes) vs direct MDOF: worst relative difference {worst_all:e}");
}

/// The same comparison is sharp: keep only the first two modes and the peaks move far
/// beyond the tolerance (the higher modes carry ~10 % of this building's mass).
#[test]
fn the_direct_check_fails_when_modes_are_dropped() {
    let rec = elcentro();
    let s = irregular_five();
    let all = Modes::solve(&s).unwrap();
    let two = Modes {
        modes: all.modes[..2].to_vec(),
        total_mass_kg: all.total_mass_kg,
    };
    let damping = ModalDamping::Uniform(0.05);
    let model = RhaModel::new(&s, &two, &damping).unwrap();
    let (peaks, _) = analyse(&model, std::slice::from_ref(&rec), &CpuHistories, 1).unwrap();
    let c = damping.matrix(&s, &all).unwrap();
    let direct = peaks_of_history(&s, &displacement_history(&s, &c, &rec.accel_mps2, rec.dt_s));
    let (worst, what) = worst_difference(&peaks[0], &direct);
    assert!(
        worst > 1e-3,
        "two of five modes: worst {what}: relative {worst:e}"
    );
}

/// The map L applied to D equals the textbook's u = Σ Γn φn Dn, and the block-wise peaks
/// equal the peaks of the whole product (blocks of 512 samples over a 1560-sample record).
#[test]
fn the_map_is_the_textbook_superposition() {
    let rec = elcentro();
    let s = irregular_five();
    let modes = Modes::solve(&s).unwrap();
    let model = RhaModel::new(&s, &modes, &ModalDamping::Uniform(0.05)).unwrap();
    let d = modal_histories(&rec.accel_mps2, rec.dt_s, &model.oscillators);
    let r = model.histories(&d);
    let u = floor_displacements(&modes, &d);
    let rows = model.rows();
    let e = (r.rows(rows.displacement().start, s.n_dof()) - &u).amax() / u.amax();
    assert!(e < 1e-13, "L D vs Σ Γn φn Dn: {e:e}");
    let peaks = model.peaks(&d);
    for (j, &p) in peaks.displacement_m.iter().enumerate() {
        let whole = r.row(j).amax();
        assert_eq!(p, whole, "floor {}: block peak {p} vs whole {whole}", j + 1);
    }
    assert_eq!(peaks.base_shear_n, r.row(rows.base_shear()).amax());
}

/// The suite's statistics are those of the records' peaks, storey by storey: two records,
/// one the other doubled, give mean 1.5 x, geomean √2 x, median 1.5 x.
#[test]
fn suite_statistics_per_storey() {
    let rec = elcentro();
    let mut doubled = rec.clone();
    doubled.accel_mps2.iter_mut().for_each(|a| *a *= 2.0);
    let s = irregular_five();
    let modes = Modes::solve(&s).unwrap();
    let model = RhaModel::new(&s, &modes, &ModalDamping::Uniform(0.05)).unwrap();
    let (peaks, _) = analyse(&model, &[rec, doubled], &CpuHistories, 8).unwrap();
    let suite = RhaSuite::of(&peaks).unwrap();
    assert_eq!(suite.records, 2);
    let shear = suite.shear_n.as_ref().unwrap();
    for j in 0..5 {
        let x = peaks[0].storeys.as_ref().unwrap().shear_n[j];
        let st = &shear.per_storey[j];
        assert!(
            rel(st.mean, 1.5 * x) < 1e-12,
            "storey {}: mean {} vs {}",
            j + 1,
            st.mean,
            1.5 * x
        );
        let g = st.geomean.unwrap();
        assert!(
            rel(g, 2f64.sqrt() * x) < 1e-12,
            "storey {}: geomean {g} vs {}",
            j + 1,
            2f64.sqrt() * x
        );
        assert!(
            rel(st.p50, 1.5 * x) < 1e-12,
            "storey {}: p50 {}",
            j + 1,
            st.p50
        );
    }
    assert!(rel(suite.base_shear_n.max, 2.0 * peaks[0].base_shear_n) < 1e-12);
}
