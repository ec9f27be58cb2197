//! Behaviour of the spectra on the real sample records, on every backend.

mod common;

use quakespec::grid::Oscillator;
use quakespec::grid::{NGA_WEST2_PERIODS_S, OscillatorGrid};
use quakespec::record::ground::ground_peaks;
use quakespec::response::compare::{self, Value};
use quakespec::response::reference::ReferenceBackend;
use quakespec::response::reference::{interpolate, oscillator_peaks};
use quakespec::response::{Backend, Method, PeakMode, ResponseOptions, cpu::CpuBackend};
use quakespec::spectra;

/// The fast backend against the serial reference on every sample record, NGA-West2 periods
/// plus PGA, four dampings, every reading: ≤ 1e-12 relative (they differ only by FMA
/// rounding; for `exact`, the fast path searches inside a step only where it can turn and
/// a bound allows a new peak, the reference inside every step). The reference's `exact`
/// searches every step of every oscillator, minutes over the full grid, so `exact` runs on
/// a grid of 12 periods across the bands (every sub-step regime) and two dampings.
#[test]
fn fast_cpu_matches_reference_on_every_sample_record() {
    let recs = common::all_sample_records();
    assert_eq!(recs.len(), 22, "20 files, CE58667.V2 holds 3 channels");
    let mut periods = vec![0.0];
    periods.extend_from_slice(&NGA_WEST2_PERIODS_S);
    let full = OscillatorGrid::new(periods, vec![0.0, 0.02, 0.05, 0.2]).unwrap();
    let reduced = OscillatorGrid::new(
        vec![
            0.0, 0.01, 0.02, 0.03, 0.05, 0.08, 0.1, 0.2, 0.5, 1.0, 3.0, 10.0, 20.0,
        ],
        vec![0.0, 0.05],
    )
    .unwrap();
    for peaks in [PeakMode::Samples, PeakMode::Peer, PeakMode::Exact] {
        let grid = if peaks == PeakMode::Exact {
            &reduced
        } else {
            &full
        };
        let opts = ResponseOptions {
            peaks,
            ..Default::default()
        };
        let fast = CpuBackend.compute_all(&recs, grid, &opts).unwrap();
        let slow = ReferenceBackend.compute_all(&recs, grid, &opts).unwrap();
        let label = format!("fast vs reference, --peaks {peaks}");
        match compare::batches(&label, &recs, grid, &fast, &slow, 1e-12) {
            Ok(worst) => eprintln!("{label}, every sample record: {worst}"),
            Err(e) => panic!("{e}"),
        }
    }
}

/// On every sample record, every NGA-West2 period and four dampings, for SD, SV and SA:
/// exact ≥ peer ≥ samples. Each reads the same exact motion at a superset of the instants
/// the next reads (the continuum ⊇ PEER's sub-steps ⊇ the samples), so this must hold up to
/// rounding: peer integrates with the sub-step's coefficients, samples with the step's, and
/// their roundings part by up to 1.2e-12 over a record (K-NET AICH04 NS2, T = 0.025 s,
/// undamped, where both read the same sample), so 1e-10. Prints how far apart the readings
/// are, by period band.
#[test]
fn exact_peaks_are_never_below_peer_or_samples() {
    let recs = common::all_sample_records();
    let grid =
        OscillatorGrid::new(NGA_WEST2_PERIODS_S.to_vec(), vec![0.0, 0.02, 0.05, 0.2]).unwrap();
    let read = |peaks| {
        let opts = ResponseOptions {
            peaks,
            ..Default::default()
        };
        CpuBackend.compute_all(&recs, &grid, &opts).unwrap()
    };
    let [samples, peer, exact] = [PeakMode::Samples, PeakMode::Peer, PeakMode::Exact].map(read);
    // Largest relative raise of PSA (= ω²·SD) from samples to peer and peer to exact, per band.
    let bands = [(0.0, 0.05), (0.05, 0.1), (0.1, 0.5), (0.5, 100.0)];
    let mut raise = [[(0.0_f64, "", 0.0_f64, 0.0_f64); 2]; 4];
    for (r, rec) in recs.iter().enumerate() {
        for i in 0..grid.len() {
            let o = grid.oscillator(i);
            let (s, p, e) = (samples[r][i], peer[r][i], exact[r][i]);
            for (q, s, p, e) in [
                ("SD", s.sd_m, p.sd_m, e.sd_m),
                ("SV", s.sv_mps, p.sv_mps, e.sv_mps),
                ("SA", s.sa_mps2, p.sa_mps2, e.sa_mps2),
            ] {
                let slack = 1e-10 * e;
                assert!(
                    e >= p - slack && p >= s - slack,
                    "{}: T = {} s, damping {}: {q} exact {e:e}, peer {p:e}, samples {s:e}",
                    rec.id,
                    o.period_s,
                    o.damping
                );
            }
            if o.damping == 0.05 {
                let b = bands
                    .iter()
                    .position(|&(lo, hi)| o.period_s >= lo && o.period_s < hi)
                    .unwrap();
                for (k, r) in [p.sd_m / s.sd_m - 1.0, e.sd_m / p.sd_m - 1.0]
                    .into_iter()
                    .enumerate()
                {
                    if r > raise[b][k].0 {
                        raise[b][k] = (r, rec.id.as_str(), o.period_s, rec.dt_s);
                    }
                }
            }
        }
    }
    for (b, &(lo, hi)) in bands.iter().enumerate() {
        let [(r0, id0, t0, dt0), (r1, id1, t1, dt1)] = raise[b];
        eprintln!(
            "5 %, T in [{lo}, {hi}) s: PSA samples -> peer up to +{:.3} % ({id0}, T = {t0} s, dt = {dt0} s), peer -> exact up to +{:.3} % ({id1}, T = {t1} s, dt = {dt1} s)",
            r0 * 100.0,
            r1 * 100.0
        );
    }
}

/// `exact` against a brute reading: the record resampled linearly to n sub-steps a step and
/// read at every one, n ≥ 1000 and fine enough that the brute reading's own shortfall,
/// ≤ ½(πδ/T)² for sub-step δ (a crest sampled δ/2 off), stays below 5e-7. They agree to
/// 1e-6, the brute one never above (it reads a subset of the same motion).
#[test]
fn exact_agrees_with_a_brute_dense_reading() {
    let recs = [
        common::read("records/peer_at2/RSN1690_NORTH151_SYL090-hor1.AT2").remove(0),
        common::read("records/csv/elcentro_chopra.csv").remove(0),
    ];
    for rec in &recs {
        for &t in &[0.01, 0.02, 0.05, 0.1, 0.3, 1.0, 3.0] {
            for &z in &[0.02, 0.05] {
                let osc = Oscillator {
                    period_s: t,
                    damping: z,
                };
                let exact = oscillator_peaks(osc, rec.dt_s, &rec.accel_mps2, PeakMode::Exact);
                let n = ((std::f64::consts::PI * rec.dt_s / t / 1e-3).ceil() as u32).max(1000);
                let fine: Vec<f64> = rec
                    .accel_mps2
                    .windows(2)
                    .flat_map(|w| (0..n).map(move |j| interpolate(w[0], w[1], j, n)))
                    .chain(rec.accel_mps2.last().copied())
                    .collect();
                let brute = oscillator_peaks(osc, rec.dt_s / n as f64, &fine, PeakMode::Samples);
                for (q, e, b) in [
                    ("SD", exact.sd_m, brute.sd_m),
                    ("SV", exact.sv_mps, brute.sv_mps),
                    ("SA", exact.sa_mps2, brute.sa_mps2),
                ] {
                    let rel = (e - b) / e;
                    assert!(
                        (-1e-12..=1e-6).contains(&rel),
                        "{}: T = {t} s, damping {z}: {q} exact {e:e} vs brute ({n} sub-steps) {b:e} (rel {rel:e})",
                        rec.id
                    );
                }
            }
        }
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
