//! RotD00/50/100 and GMRotI50 of the bundled horizontal pairs: against published values
//! (Boore's smc2psa_rot, the PEER NGA-West2 flatfile), against closed forms, and every pair
//! backend against the every-angle-every-step reference.

mod common;

use common::oracles;
use quakespec::grid::{Oscillator, OscillatorGrid};
use quakespec::response::compare::{self, Value};
use quakespec::response::pairs::{Angles, PairBackend, PairInput, PairPeaks};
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
        // 59 of the 73 exact periods (seen): the comparison is not vacuous.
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
