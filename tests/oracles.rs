//! Published spectra, computed by other people's programs from records bundled in
//! data/records, against every backend (data/oracles/README.md states units and sources).

mod common;

use quakespec::grid::OscillatorGrid;
use quakespec::response::compare::{self, Value};
use quakespec::response::{PeakMode, ResponseOptions};
use quakespec::spectra;
use quakespec::units::G_MPS2;

/// PEER NGA-West2 flatfile PSA (g) for RSN8883 at 5 %: h1 = ...13849360.AT2,
/// h2 = ...13849090.AT2. With `--peaks peer` (PEER's sub-steps, the default) quakespec reads
/// peaks where PEER's processing does, so every one of the 111 periods must agree to
/// 0.02 %, on every backend (the f32 kernel's 2e-5 included). With `--peaks samples` the
/// short periods miss by up to ~2 %, which the test also checks, so it cannot pass by a
/// tolerance too loose to tell the readings apart.
#[test]
fn peer_nga_west2_rsn8883_psa_at_every_period_within_0_02_percent() {
    let text = std::fs::read_to_string(common::data("oracles/peer_nga_west2_RSN8883_RSN8884.json"))
        .unwrap();
    let json: serde_json::Value = serde_json::from_str(&text).unwrap();
    let entry = json
        .as_array()
        .unwrap()
        .iter()
        .find(|e| {
            e["rsn"].as_u64() == Some(8883)
                || e["fnames"][0].as_str().unwrap().starts_with("RSN8883")
        })
        .expect("RSN8883 entry");
    let periods: Vec<f64> = entry["period"]
        .as_array()
        .unwrap()
        .iter()
        .map(|p| p.as_f64().unwrap())
        .collect();
    let spectra_5 = entry["spectra"]
        .as_array()
        .unwrap()
        .iter()
        .find(|s| s["damping"].as_f64() == Some(0.05))
        .unwrap();
    let grid = OscillatorGrid::new(periods.clone(), vec![0.05]).unwrap();
    for (component, file_index) in [("h1", 0), ("h2", 1)] {
        let fname = entry["fnames"][file_index].as_str().unwrap();
        let rec = common::read(&format!("records/peer_at2/{fname}")).remove(0);
        let expected: Vec<f64> = spectra_5[component]
            .as_array()
            .unwrap()
            .iter()
            .map(|v| v.as_f64().unwrap())
            .collect();
        assert_eq!(
            expected.len(),
            periods.len(),
            "{component}: a PSA per period"
        );
        let peer = ResponseOptions {
            peaks: PeakMode::Peer,
            ..Default::default()
        };
        for (b, peaks) in common::peaks_on_every_backend(&rec, &grid, &peer) {
            let values = spectra::from_peaks(&grid, &peaks)
                .into_iter()
                .zip(&expected)
                .enumerate()
                .map(|(i, (p, &want))| {
                    let osc = grid.oscillator(i);
                    Value::new(osc, "PSA against PEER's", "g", p.psa_mps2 / G_MPS2, want)
                        .within(2e-4)
                });
            let label = format!("[{}] RSN8883 {component}, --peaks peer", b.label);
            match compare::values(&label, &rec.id, values) {
                Ok(worst) => eprintln!("{label}, all 111 periods: {worst}"),
                Err(e) => panic!("{e}"),
            }
        }
        // Read at the samples, the short periods are off by far more than the tolerance.
        let samples = ResponseOptions {
            peaks: PeakMode::Samples,
            ..Default::default()
        };
        let (_, at_samples) = common::peaks_on_every_backend(&rec, &grid, &samples).remove(0);
        let worst = spectra::from_peaks(&grid, &at_samples)
            .iter()
            .zip(&expected)
            .map(|(p, &want)| (p.psa_mps2 / G_MPS2 / want - 1.0).abs())
            .fold(0.0, f64::max);
        eprintln!(
            "RSN8883 {component}, --peaks samples: worst {:.3} %",
            worst * 100.0
        );
        assert!(
            worst > 5e-3,
            "{component}: samples within {worst:e} of PEER's"
        );
    }
}

/// Boore's smc2psa_rot (exact piecewise-linear integration, peaks read at the samples, so
/// `--peaks samples`) for the CAT pair at 5 %: PSA and SA within 0.3 % at every period, and
/// within 0.01 % where the printed period is exact.
#[test]
fn boore_smc2psa_cat_pair_psa_and_sa_within_0_3_percent() {
    let rows = common::oracles::boore_cat().rows;
    assert!(rows.len() >= 100, "{} periods", rows.len());
    let grid = OscillatorGrid::new(rows.iter().map(|r| r.period_s).collect(), vec![0.05]).unwrap();
    for (c, file) in [
        "records/smc/A-CAT090.AT2.smc",
        "records/smc/A-CAT180.AT2.smc",
    ]
    .iter()
    .enumerate()
    {
        let rec = common::read(file).remove(0);
        // Boore's smc2psa_rot reads peaks at the samples.
        let samples = ResponseOptions {
            peaks: PeakMode::Samples,
            ..Default::default()
        };
        for (b, peaks) in common::peaks_on_every_backend(&rec, &grid, &samples) {
            let pts = spectra::from_peaks(&grid, &peaks);
            let values = pts.iter().zip(&rows).enumerate().flat_map(|(i, (p, row))| {
                // Periods printed with at most 3 decimals are exact; others are rounded
                // reciprocals (0.0667 for 1/15 s), off the period Boore used by up to 0.05 %,
                // which moves PSA by up to ~0.3 % on this record. The exact ones must agree to
                // 0.01 % (seen: up to 0.0061 %, at T = 1.7 s); the rest to the 0.3 %.
                let exact_period = common::oracles::boore_period_exact(p.period_s);
                let (tolerance, psa, sa) = if exact_period {
                    (1e-4, "PSA (exact periods)", "SA (exact periods)")
                } else {
                    (3e-3, "PSA (rounded periods)", "SA (rounded periods)")
                };
                [
                    (psa, p.psa_mps2 * 100.0, row.psa_gal[c]),
                    (sa, p.sa_mps2 * 100.0, row.aa_gal[c]),
                ]
                .map(|(quantity, got, want)| {
                    Value::new(grid.oscillator(i), quantity, "gal", got, want).within(tolerance)
                })
            });
            let label = format!("[{}] vs Boore", b.label);
            match compare::values(&label, &rec.id, values) {
                Ok(worst) => eprintln!("{label}: {}: {worst}", rec.id),
                Err(e) => panic!("{e}"),
            }
        }
    }
}
