//! Behaviour of the spectra on the real sample records, on every backend.

mod common;

use quakespec::grid::{NGA_WEST2_PERIODS_S, OscillatorGrid};
use quakespec::record::ground::ground_peaks;
use quakespec::response::compare::{self, Value};
use quakespec::response::reference::ReferenceBackend;
use quakespec::response::{Backend, Method, ResponseOptions, cpu::CpuBackend};
use quakespec::spectra;

/// The fast backend against the serial reference on every sample record, NGA-West2 periods
/// plus PGA, four dampings: ≤ 1e-12 relative (they differ only by FMA rounding).
#[test]
fn fast_cpu_matches_reference_on_every_sample_record() {
    let recs = common::all_sample_records();
    assert_eq!(recs.len(), 22, "20 files, CE58667.V2 holds 3 channels");
    let mut periods = vec![0.0];
    periods.extend_from_slice(&NGA_WEST2_PERIODS_S);
    let grid = OscillatorGrid::new(periods, vec![0.0, 0.02, 0.05, 0.2]).unwrap();
    let opts = ResponseOptions::default();
    let fast = CpuBackend.compute_all(&recs, &grid, &opts).unwrap();
    let slow = ReferenceBackend.compute_all(&recs, &grid, &opts).unwrap();
    match compare::batches("fast vs reference", &recs, &grid, &fast, &slow, 1e-12) {
        Ok(worst) => eprintln!("fast vs reference, every sample record: {worst}"),
        Err(e) => panic!("{e}"),
    }
}

/// ξ = 0: the absolute acceleration is −ω²u, so SA (the backend's own running peak of
/// |2ξωu' + ω²u|) equals PSA = ω²·SD (formed from SD afterwards) at every period: the same
/// sample maximizes |u| and |ω²u|. Equal up to the rounding of one product, or the f32
/// kernel's accuracy.
#[test]
fn undamped_sa_equals_psa() {
    let rec = common::read("records/peer_at2/RSN1690_NORTH151_SYL090-hor1.AT2").remove(0);
    let grid = OscillatorGrid::new(NGA_WEST2_PERIODS_S.to_vec(), vec![0.0]).unwrap();
    for (b, peaks) in common::peaks_on_every_backend(&rec, &grid, &ResponseOptions::default()) {
        let tolerance = b.rel_tol.max(1e-12);
        let points = spectra::from_peaks(&grid, &peaks);
        let sa_psa = points.iter().enumerate().map(|(i, p)| {
            Value::new(
                grid.oscillator(i),
                "SA against PSA",
                "m/s²",
                p.sa_mps2,
                p.psa_mps2,
            )
            .within(tolerance)
        });
        if let Err(e) = compare::values(b.label, &rec.id, sa_psa) {
            panic!("{e}");
        }
    }
}

/// Short and long period limits. T → 0: a stiff oscillator follows the ground, PSA → PGA;
/// at T = dt/20 the lag is ~2ξ/ω of a step, well under 0.5 % here. T → ∞: a flexible
/// oscillator stays put while the ground moves, u → −d_g, so SD → PGD and SV → PGV, both of
/// the piecewise-linear record read at its samples, with no baseline correction, integrated
/// here independently (trapezoid for v, v·dt + (2a₀ + a₁)dt²/6 for d). At T = 1e5 s the spring
/// and damper terms (ωt)² and 2ξωt over a 30 s record are below 1e-4.
#[test]
fn period_limits_pga_pgv_pgd() {
    for file in [
        "records/peer_at2/RSN1690_NORTH151_SYL090-hor1.AT2",
        "records/csv/elcentro_chopra.csv",
    ] {
        let rec = common::read(file).remove(0);
        let pga = rec.pga_mps2();
        let (mut v, mut d, mut pgv, mut pgd) = (0.0_f64, 0.0_f64, 0.0_f64, 0.0_f64);
        for w in rec.accel_mps2.windows(2) {
            d += v * rec.dt_s + (2.0 * w[0] + w[1]) * rec.dt_s * rec.dt_s / 6.0;
            v += 0.5 * (w[0] + w[1]) * rec.dt_s;
            pgv = pgv.max(v.abs());
            pgd = pgd.max(d.abs());
        }
        // records.csv's exact PGD is read at samples too, so it must agree to rounding.
        assert!((ground_peaks(&rec.accel_mps2, rec.dt_s).1 / pgd - 1.0).abs() < 1e-12);
        let grid = OscillatorGrid::new(vec![rec.dt_s / 20.0, 1e5], vec![0.05]).unwrap();
        let opts = ResponseOptions::default();
        for (b, peaks) in common::peaks_on_every_backend(&rec, &grid, &opts) {
            let pts = spectra::from_peaks(&grid, &peaks);
            let (short, long) = (grid.oscillator(0), grid.oscillator(1));
            let values = [
                Value::new(short, "PSA against PGA", "m/s²", pts[0].psa_mps2, pga)
                    .within(5e-3 + b.rel_tol),
                Value::new(long, "SD against PGD", "m", pts[1].sd_m, pgd).within(1e-4),
                Value::new(long, "SV against PGV", "m/s", pts[1].sv_mps, pgv).within(1e-4),
            ];
            if let Err(e) = compare::values(b.label, &rec.id, values) {
                panic!("{e}");
            }
        }
    }
}

/// Sub-stepped Newmark (both variants) within 0.5 % of the exact method at 5 % damping for
/// every NGA-West2 period T ≥ 0.05 s on a real record (dt = 0.02 s, so the auto rule takes
/// 4 to 40 sub-steps a sample).
#[test]
fn newmark_substepped_within_half_percent_of_exact() {
    let rec = common::read("records/peer_at2/RSN1690_NORTH151_SYL090-hor1.AT2").remove(0);
    let periods: Vec<f64> = NGA_WEST2_PERIODS_S
        .iter()
        .copied()
        .filter(|&t| t >= 0.05)
        .collect();
    let grid = OscillatorGrid::new(periods, vec![0.05]).unwrap();
    let exact = ReferenceBackend
        .compute_one(&rec, &grid, &ResponseOptions::default())
        .unwrap();
    for method in [Method::NewmarkAverage, Method::NewmarkLinear] {
        let opts = ResponseOptions {
            method,
            ..Default::default()
        };
        let nm = CpuBackend.compute_one(&rec, &grid, &opts).unwrap();
        match compare::peaks(method.name(), &rec.id, &grid, &nm, &exact, 5e-3) {
            Ok(worst) => eprintln!("{method} vs exact for T >= 0.05 s: {worst}"),
            Err(e) => panic!("{e}"),
        }
    }
}

/// The free-vibration tail only ever raises peaks, and by percents on this record:
/// docs/NUMERICS.md reports up to +5.75 % for the 0.02 s El Centro at 2 %; on a 400-period grid
/// 0.1–20 s and a 20 s tail we measured +3.7 % at T ≈ 5.8 s and +3.6 % at T ≈ 14 s.
#[test]
fn tail_never_lowers_peaks() {
    let rec = common::read("records/csv/elcentro_chopra.csv").remove(0);
    let grid = OscillatorGrid::new(
        quakespec::grid::parse_periods("log:0.1:20:400").unwrap(),
        vec![0.02],
    )
    .unwrap();
    let plain = common::peaks_on_every_backend(&rec, &grid, &ResponseOptions::default());
    let tailed = common::peaks_on_every_backend(
        &rec,
        &grid,
        &ResponseOptions {
            tail_s: 20.0,
            ..Default::default()
        },
    );
    for ((b, plain), (_, tailed)) in plain.iter().zip(&tailed) {
        let label = b.label;
        let mut most = (0.0_f64, 0.0_f64);
        for (i, (a, b)) in plain.iter().zip(tailed).enumerate() {
            assert!(
                b.sd_m >= a.sd_m,
                "[{label}] T = {} s: tail lowered SD",
                grid.periods_s[i]
            );
            if b.sd_m / a.sd_m - 1.0 > most.1 {
                most = (grid.periods_s[i], b.sd_m / a.sd_m - 1.0);
            }
        }
        assert!(
            most.1 > 0.03 && (5.0..7.0).contains(&most.0),
            "[{label}] largest raise {:.3} % at T = {} s",
            most.1 * 100.0,
            most.0
        );
    }
}
