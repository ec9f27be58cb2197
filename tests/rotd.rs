//! RotD00/50/100 and GMRotI50 of the bundled horizontal pairs: against published values
//! (Boore's smc2psa_rot, the PEER NGA-West2 flatfile), against closed forms, and every pair
//! backend against the every-angle-every-step reference.

mod common;

use common::oracles;
use quakespec::grid::{Oscillator, OscillatorGrid};
use quakespec::response::compare::{self, Value};
use quakespec::response::pairs::reference::PairReferenceBackend;
use quakespec::response::pairs::{Angles, PairBackend, PairInput, PairPeaks, compare_peaks};
use quakespec::response::reference::oscillator_peaks;
use quakespec::response::{PeakMode, ResponseOptions};
use quakespec::spectra::rotd::{self, PairMeasures};
use quakespec::units::G_MPS2;

fn opts(peaks: PeakMode) -> ResponseOptions {
    ResponseOptions {
        peaks,
        ..Default::default()
    }
}

/// Peaks of one pair on `backend`, or the failure.
fn peaks_of(
    backend: &dyn PairBackend,
    pair: &PairInput,
    grid: &OscillatorGrid,
    opts: &ResponseOptions,
    angles: Angles,
) -> PairPeaks {
    backend
        .compute_pairs(std::slice::from_ref(pair), grid, opts, angles)
        .unwrap_or_else(|e| panic!("{}: {e}", pair.id))
        .pop()
        .unwrap()
        .unwrap_or_else(|e| panic!("{}: {e}", pair.id))
}

/// The measures of `pair` on every pair backend, labelled.
fn measures_on_every_backend(
    pair: &PairInput,
    grid: &OscillatorGrid,
    opts: &ResponseOptions,
    tmax_s: f64,
) -> Vec<(&'static str, PairMeasures)> {
    let angles = Angles::default();
    common::pair_backends()
        .into_iter()
        .map(|b| {
            let p = peaks_of(b.backend, pair, grid, opts, angles);
            (
                b.label,
                rotd::measures(pair, grid, angles, &p, tmax_s).unwrap(),
            )
        })
        .collect()
}

fn cat_pair() -> PairInput {
    common::pair_of("A-CAT", "smc/A-CAT090.AT2.smc", "smc/A-CAT180.AT2.smc")
}

/// Boore's smc2psa_rot on the CAT pair (h1 = A-CAT090, h2 = A-CAT180) at 5 %, peaks read at
/// the samples as his program reads them, his penalty up to his tmax4penalty (20 s).
///
/// RotD50 and RotD100 at every period: within 0.01 % where he printed the period exactly,
/// as the single-component test (seen: RotD50 ≤ 0.0039 %, RotD100 ≤ 0.0061 %, both at
/// 2.8 s); where he printed it rounded (0.0667 for 1/15 s, off his by up to 0.05 %, which
/// moves PSA by up to 0.3 % here) within 0.3 %. RotD100's angle and GMRotI50's angle (35°)
/// are his. PGA RotD50 and RotD100 to his 5 printed digits.
///
/// His RotD00 is not matched: smc2psa_rot rotates only a subset of the time steps (those
/// where the response is large, `npts_subset`), which can miss the step where the angle of
/// least response peaks, so his RotD00 is low, by up to 42 % here (T = 0.65 s). A subset can
/// only lower a peak: his RotD00 ≤ ours at every exact period is asserted. His GMRotI50 is
/// built from the same subset's values, so it is low where the subset misses an angle's
/// peak (24 % at T = 0.09 s): it is compared two-sided where his RotD00 agrees with ours
/// (the subset held every angle's peak at that period), one-sided (his ≤ ours) elsewhere.
/// His PGV is not compared either: his velocity of A-CAT090 differs from the exact
/// integral of the piecewise-linear record by 0.36 % (3.8014 cm/s against 3.8152), a
/// different integration, and his PGV RotD come from a subset too.
#[test]
fn boore_smc2psa_cat_pair_rotd50_rotd100_gmroti50() {
    let boore = oracles::boore_cat();
    assert!(boore.rows.len() >= 100, "{} periods", boore.rows.len());
    let grid =
        OscillatorGrid::new(boore.rows.iter().map(|r| r.period_s).collect(), vec![0.05]).unwrap();
    let pair = cat_pair();
    for (label, m) in
        measures_on_every_backend(&pair, &grid, &opts(PeakMode::Samples), boore.tmax4penalty_s)
    {
        let label = format!("[{label}] vs smc2psa_rot");
        let gal = |mps2: f64| mps2 * 100.0;
        let mut two_sided_gmroti = 0;
        let values = m.rows.iter().zip(&boore.rows).flat_map(|(r, b)| {
            let osc = Oscillator {
                period_s: r.period_s,
                damping: r.damping,
            };
            let exact = oracles::boore_period_exact(r.period_s);
            let (tol, r50, r100) = if exact {
                (1e-4, "RotD50 (exact periods)", "RotD100 (exact periods)")
            } else {
                (3e-3, "RotD50 (rounded periods)", "RotD100 (rounded periods)")
            };
            let mut v = vec![
                Value::new(osc, r50, "gal", gal(r.rotd50_psa_mps2), b.rotd50_gal).within(tol),
                Value::new(osc, r100, "gal", gal(r.rotd100_psa_mps2), b.rotd100_gal).within(tol),
            ];
            if exact {
                assert_eq!(
                    r.rotd100_angle_deg, b.rotd100_angle_deg,
                    "{label}: T = {} s: RotD100 angle",
                    r.period_s
                );
                let ours00 = gal(r.rotd00_psa_mps2);
                let ours_gmroti = gal(r.gmroti50_psa_mps2);
                assert!(
                    b.rotd00_gal <= ours00 * (1.0 + 1e-4),
                    "{label}: T = {} s: his RotD00 {} gal above ours {ours00} gal: a subset cannot raise it",
                    r.period_s,
                    b.rotd00_gal
                );
                assert!(
                    b.gmroti50_gal <= ours_gmroti * (1.0 + 1e-4),
                    "{label}: T = {} s: his GMRotI50 {} gal above ours {ours_gmroti} gal",
                    r.period_s,
                    b.gmroti50_gal
                );
                if compare::relative_difference(ours00, b.rotd00_gal) <= 1e-4 {
                    two_sided_gmroti += 1;
                    v.push(
                        Value::new(osc, "GMRotI50", "gal", ours_gmroti, b.gmroti50_gal)
                            .within(tol),
                    );
                }
            }
            v
        });
        match compare::values(&label, &pair.id, values) {
            Ok(worst) => eprintln!("{label}: {worst}; GMRotI50 at {two_sided_gmroti} periods"),
            Err(e) => panic!("{e}"),
        }
        // 62 exact periods (seen): the comparison is not vacuous.
        assert!(
            two_sided_gmroti >= 50,
            "{label}: GMRotI50 compared at {two_sided_gmroti} periods"
        );
        let s = m.summaries[0];
        assert_eq!(
            s.gmroti50_angle_deg, boore.gmroti50_angle_deg,
            "{label}: GMRotI50 angle"
        );
        let pga = [
            Value::new(
                grid.oscillator(0),
                "PGA RotD50",
                "gal",
                gal(s.pga_rotd50_mps2),
                boore.pga_rot50_gal,
            ),
            Value::new(
                grid.oscillator(0),
                "PGA RotD100",
                "gal",
                gal(s.pga_rotd100_mps2),
                boore.pga_rot100_gal,
            ),
        ]
        .map(|v| v.within(2e-5));
        match compare::values(&label, &pair.id, pga) {
            Ok(worst) => eprintln!("{label}: {worst}"),
            Err(e) => panic!("{e}"),
        }
    }
}

/// PEER NGA-West2 flatfile RotD50 of RSN8883 (h1 = ...13849360.AT2, h2 = ...13849090.AT2)
/// at 2 % and 5 %, all 111 periods, with peaks read as PEER reads them (`--peaks peer`):
/// within 0.02 % (the bound; seen: see the printed worst).
#[test]
fn peer_nga_west2_rsn8883_rotd50_within_0_02_percent() {
    let peer = oracles::peer_rsn8883();
    let pair = common::pair_of(
        "RSN8883_14383980",
        &format!("peer_at2/{}", peer.fnames[0]),
        &format!("peer_at2/{}", peer.fnames[1]),
    );
    let grid = OscillatorGrid::new(peer.periods_s.clone(), vec![0.02, 0.05]).unwrap();
    for (label, m) in measures_on_every_backend(&pair, &grid, &opts(PeakMode::Peer), 10.0) {
        let values = m.rows.iter().map(|r| {
            let want = peer.spectrum(r.damping, "rotd50");
            let i = peer
                .periods_s
                .iter()
                .position(|&t| t == r.period_s)
                .unwrap();
            Value::new(
                Oscillator {
                    period_s: r.period_s,
                    damping: r.damping,
                },
                "RotD50 against PEER's",
                "g",
                r.rotd50_psa_mps2 / G_MPS2,
                want[i],
            )
            .within(2e-4)
        });
        let label = format!("[{label}] RSN8883 RotD50");
        match compare::values(&label, &pair.id, values) {
            Ok(worst) => eprintln!("{label}: {worst}"),
            Err(e) => panic!("{e}"),
        }
    }
}

/// The grid of the closed-form and parity tests: PGA, periods where peer sub-steps (ns up
/// to 10 at dt = 0.01 s) and where it does not, light and moderate damping.
fn small_grid() -> OscillatorGrid {
    OscillatorGrid::new(
        vec![0.0, 0.01, 0.02, 0.05, 0.1, 0.3, 1.0, 3.0, 10.0],
        vec![0.02, 0.05],
    )
    .unwrap()
}

/// The measures of `pair` on `backend` with the default 180 angles.
fn measures_on(
    backend: &dyn PairBackend,
    pair: &PairInput,
    grid: &OscillatorGrid,
    opts: &ResponseOptions,
) -> PairMeasures {
    let angles = Angles::default();
    let p = peaks_of(backend, pair, grid, opts, angles);
    rotd::measures(pair, grid, angles, &p, rotd::DEFAULT_GMROTI_TMAX_S).unwrap()
}

/// Closed forms on real records, every pair backend. (a, 0): u2 = 0, the peak at θ is
/// |cos θ|·SD(a), so RotD100 = SD(a) (θ = 0), the single-component reference's spectrum
/// (an independent loop; T = 0: PGA), and RotD00 = |cos 90°|·SD(a) = 6e-17·SD(a), zero to
/// rounding. (a, a): u1 = u2, the peak at θ is |cos θ + sin θ|·SD(a), largest at 45°
/// (√2·SD(a)), and 0 to rounding at 135°. Agreement to 1e-12 of RotD100 (the cpu
/// backend's FMA rounding; the reference's (a, 0) RotD100 is bit for bit).
#[test]
fn closed_forms_one_component_and_equal_components() {
    let grid = small_grid();
    let samples = opts(PeakMode::Samples);
    for rec in [
        common::read("records/smc/A-CAT090.AT2.smc").remove(0),
        common::read("records/peer_at2/RSN6_IMPVALL.I_I-ELC180-hor1.AT2").remove(0),
    ] {
        let single: Vec<f64> = grid
            .oscillators()
            .map(|o| {
                let p = oscillator_peaks(o, rec.dt_s, &rec.accel_mps2, PeakMode::Samples);
                if o.period_s == 0.0 { p.sa_mps2 } else { p.sd_m }
            })
            .collect();
        let with_zero = PairInput {
            id: format!("{} and zero", rec.id),
            dt_s: rec.dt_s,
            h1_mps2: rec.accel_mps2.clone(),
            h2_mps2: vec![0.0; rec.npts()],
        };
        let twice = PairInput {
            id: format!("{} twice", rec.id),
            h2_mps2: rec.accel_mps2.clone(),
            ..with_zero.clone()
        };
        for b in common::pair_backends() {
            let label = format!("[{}]", b.label);
            let check = |pair: &PairInput, scale: f64, angle_deg: f64| {
                let m = measures_on(b.backend, pair, &grid, &samples);
                let values = m.rows.iter().zip(&single).flat_map(|(r, &sd)| {
                    let osc = Oscillator {
                        period_s: r.period_s,
                        damping: r.damping,
                    };
                    // The SD columns, or at T = 0 the PSA columns, which hold PGA there.
                    let (r100, r00) = if r.period_s == 0.0 {
                        (r.rotd100_psa_mps2, r.rotd00_psa_mps2)
                    } else {
                        (r.rotd100_sd_m, r.rotd00_psa_mps2 / r.rotd100_psa_mps2 * r.rotd100_sd_m)
                    };
                    assert_eq!(
                        r.rotd100_angle_deg, angle_deg,
                        "{label} {}: T = {} s: RotD100's angle",
                        pair.id, r.period_s
                    );
                    assert!(
                        r00 <= 1e-15 * r100,
                        "{label} {}: T = {} s, damping {}: RotD00 {r00:e} is not 0 beside RotD100 {r100:e}",
                        pair.id, r.period_s, r.damping
                    );
                    [Value::new(osc, "RotD100 against the component's", "m", r100, scale * sd)
                        .within(b.rel_tol.max(1e-15))]
                });
                match compare::values(&label, &pair.id, values) {
                    Ok(worst) => eprintln!("{label} {}: {worst}", pair.id),
                    Err(e) => panic!("{e}"),
                }
            };
            check(&with_zero, 1.0, 0.0);
            check(&twice, std::f64::consts::SQRT_2, 45.0);
        }
    }
}

/// Rotating the input pair by φ, a multiple of the 1° step, turns every response by φ
/// (the oscillator is linear): the set of angles is the same, so RotD00, RotD50 and RotD100
/// are unchanged, to rounding of the rotated input (1e-12 of RotD100; RotD00 is a
/// minimum of peaks that are themselves cancellations, so it is held to RotD100's scale).
/// RotD100's angle moves by −φ (mod 180°).
#[test]
fn rotating_the_input_by_a_multiple_of_the_step_leaves_rotd_unchanged() {
    let grid = small_grid();
    let pair = cat_pair();
    let samples = opts(PeakMode::Samples);
    for b in common::pair_backends() {
        let base = measures_on(b.backend, &pair, &grid, &samples);
        for phi_deg in [37.0_f64, 90.0, 135.0] {
            let (c, s) = (phi_deg.to_radians().cos(), phi_deg.to_radians().sin());
            // h1' = h1 cos φ + h2 sin φ, h2' = −h1 sin φ + h2 cos φ: then
            // u'_θ = u1' cos θ + u2' sin θ = u_{θ+φ}.
            let turned = PairInput {
                id: format!("A-CAT turned {phi_deg} deg"),
                dt_s: pair.dt_s,
                h1_mps2: pair
                    .h1_mps2
                    .iter()
                    .zip(&pair.h2_mps2)
                    .map(|(&a, &b)| a * c + b * s)
                    .collect(),
                h2_mps2: pair
                    .h1_mps2
                    .iter()
                    .zip(&pair.h2_mps2)
                    .map(|(&a, &b)| -a * s + b * c)
                    .collect(),
            };
            let m = measures_on(b.backend, &turned, &grid, &samples);
            for (r, w) in m.rows.iter().zip(&base.rows) {
                let scale = w.rotd100_psa_mps2;
                for (what, got, want) in [
                    ("RotD00", r.rotd00_psa_mps2, w.rotd00_psa_mps2),
                    ("RotD50", r.rotd50_psa_mps2, w.rotd50_psa_mps2),
                    ("RotD100", r.rotd100_psa_mps2, w.rotd100_psa_mps2),
                ] {
                    assert!(
                        (got - want).abs() <= 1e-12 * scale,
                        "[{}] {}: T = {} s, damping {}: {what} {got:e} m/s² vs {want:e} unturned",
                        b.label,
                        turned.id,
                        r.period_s,
                        r.damping
                    );
                }
                let moved = (w.rotd100_angle_deg - phi_deg).rem_euclid(180.0);
                if (r.rotd100_angle_deg - moved).abs() > 1e-9 {
                    panic!(
                        "[{}] {}: T = {} s: RotD100 at {} deg, expected {moved} deg",
                        b.label, turned.id, r.period_s, r.rotd100_angle_deg
                    );
                }
            }
        }
    }
}

/// Every pair backend against the every-angle-every-step reference, on every bundled
/// pair, in every peak mode the engine has, with a tail: each angle's peak within the
/// backend's tolerance of the oscillator's RotD100 ([`compare_peaks`]).
#[test]
fn every_backend_equals_the_reference_on_every_sample_pair() {
    let grid = small_grid();
    let angles = Angles::default();
    let all = common::sample_pairs();
    for peaks in [PeakMode::Samples, PeakMode::Peer, PeakMode::Exact] {
        // Exact's reference root-finds inside every step at every angle (~1 µs each): on
        // the two shortest pairs (1646 and 1000 samples) only.
        let pairs: Vec<PairInput> = if peaks == PeakMode::Exact {
            all.iter().filter(|p| p.npts() <= 2000).cloned().collect()
        } else {
            all.clone()
        };
        let o = ResponseOptions {
            peaks,
            tail_s: 2.0,
            ..Default::default()
        };
        let want = PairReferenceBackend
            .compute_pairs(&pairs, &grid, &o, angles)
            .unwrap();
        for b in common::pair_backends().into_iter().skip(1) {
            let got = b.backend.compute_pairs(&pairs, &grid, &o, angles).unwrap();
            let mut worst = 0.0_f64;
            for ((p, g), w) in pairs.iter().zip(got).zip(&want) {
                let label = format!("[{}] {peaks} vs the pair reference", b.label);
                worst = worst.max(
                    compare_peaks(
                        &label,
                        &p.id,
                        &grid,
                        angles,
                        &g.unwrap(),
                        w.as_ref().unwrap(),
                        b.rel_tol,
                    )
                    .unwrap_or_else(|e| panic!("{e}")),
                );
            }
            eprintln!(
                "[{}] {peaks}: {} pairs, worst {worst:.2e} of RotD100",
                b.label,
                pairs.len()
            );
        }
    }
}
