//! The dyadic algorithm on its mirror (no adapter needed): against the exact-branch
//! reference, closed forms, and the CPU spectra; batching. The kernel against the mirror
//! on a real adapter: the `inelastic_*` trials of tests/gpu.rs. naga and the struct
//! layouts: src/response/gpu/inelastic_tests.rs.

use super::layout::{self, Job};
use super::mirror::MirrorRunner;
use super::*;
use crate::inelastic::cpu::{self, Parallelism};
use crate::inelastic::oscillator::{ExactOscillator, Hysteresis};
use crate::inelastic::spectrum::{self, Scan};
use crate::record::{FileOutcome, ReadOptions};
use crate::response::coefficients::omega;
use crate::response::gpu::DEFAULT_STEPS_PER_DISPATCH;
use crate::response::gpu::layout::BatchLimits;

fn read(path: &str) -> Record {
    let p = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join(path);
    match crate::record::read_file(&p, &ReadOptions::default()) {
        FileOutcome::Records(mut r) => r.remove(0),
        other => panic!("{}: {other:?}", p.display()),
    }
}

/// El Centro 1940 (Chopra's record, dt = 0.02 s) and the first 30 s of Chi-Chi TCU068
/// (dt = 0.005 s): a far-field record and a near-fault pulse.
fn sample_records() -> Vec<Record> {
    let elcentro = read("data/records/csv/elcentro_chopra.csv");
    let mut chichi = read("data/records/csv/Chi-Chi_1999_TCU068-090.csv");
    let n = ((30.0 / chichi.dt_s) as usize).min(chichi.accel_mps2.len());
    chichi.accel_mps2.truncate(n);
    vec![elcentro, chichi]
}

/// Limits no test workload reaches.
fn unbounded() -> BatchLimits {
    BatchLimits {
        max_binding_bytes: 1 << 40,
        max_workgroups_per_dim: 65535,
        workgroup_size: crate::response::gpu::WORKGROUP_SIZE,
    }
}

fn mirror64() -> MirrorRunner<f64> {
    MirrorRunner::new(unbounded(), DEFAULT_STEPS_PER_DISPATCH)
}

const HYSTERESES: [Hysteresis; 2] = [Hysteresis::Epp, Hysteresis::Bilinear { alpha: 0.05 }];

/// One system on the mirror.
fn mirror_run<F: InFloat>(
    runner: &MirrorRunner<F>,
    rec: &Record,
    osc: Oscillator,
    h: Hysteresis,
    fy: f64,
) -> RunOutcome {
    let tables = layout::tables::<F>(&[rec.dt_s], &[osc], h);
    let job = Job {
        record: 0,
        osc: 0,
        fy_mps2: fy,
    };
    runner
        .run(&[rec.accel_mps2.as_slice()], &tables, &[job])
        .unwrap()[0]
}

/// The dyadic walk against ExactOscillator (root search to 1e-10 of the step) on the
/// sample records, EPP and bilinear 5 %, f̄y = 1, 0.5, 0.2, 0.05. Both integrate the same
/// branches exactly; they differ by where a split lands (within dt/2^30 here, the
/// reference to 1e-10 dt), and by the peak of an elastic piece (Hermite estimate, O(h⁴)
/// with (ωh)⁴/384 ≤ 1e-12, against the exact within-step maximum before the first yield).
/// Split errors of 1e-9·dt move the state by ~1e-9 of a step's increment and the plastic
/// drift carries them to the end, so u_max agrees to 1e-8 relative (measured worst
/// 3.7e-10, printed), the excursion counts within 2 (touches: a branch reached exactly at a turning
/// point, which rounding decides either way).
#[test]
fn mirror_f64_matches_the_exact_branch_reference() {
    let mut worst = (0.0f64, String::new());
    for rec in sample_records() {
        for &t in &[0.1, 0.5, 1.0, 3.0] {
            let osc = Oscillator {
                period_s: t,
                damping: 0.05,
            };
            let k = omega(t).powi(2);
            let u0 = spectrum::elastic_peak_m(
                t,
                0.05,
                rec.dt_s,
                &rec.accel_mps2,
                &SpectrumOptions {
                    hysteresis: Hysteresis::Epp,
                    method: Method::Exact,
                    substeps: None,
                    scan: Scan::default(),
                    ductilities: vec![],
                    strength_reductions: vec![],
                },
            );
            for h in HYSTERESES {
                for &fy_norm in &[1.0, 0.5, 0.2, 0.05] {
                    let fy = fy_norm * k * u0;
                    let sys = System {
                        period_s: t,
                        damping: 0.05,
                        hysteresis: h,
                        fy_mps2: fy,
                    };
                    let want = ExactOscillator::new(sys, rec.dt_s).run(&rec.accel_mps2);
                    let got = mirror_run(&mirror64(), &rec, osc, h, fy);
                    let case = format!("{} T={t} {h} f̄y={fy_norm}", rec.id);
                    let e = (got.u_max_m - want.u_max_m).abs() / want.u_max_m;
                    let mu = (got.u_max_m / sys.uy_m(), want.u_max_m / sys.uy_m());
                    assert!(
                        e < 1e-8,
                        "{case}: μ mirror {} vs exact {} (u_max {} vs {})",
                        mu.0,
                        mu.1,
                        got.u_max_m,
                        want.u_max_m
                    );
                    assert!(
                        got.yield_excursions.abs_diff(want.yield_excursions) <= 2,
                        "{case}: excursions mirror {} vs exact {}",
                        got.yield_excursions,
                        want.yield_excursions
                    );
                    if e > worst.0 {
                        worst = (e, case);
                    }
                }
            }
        }
    }
    println!(
        "worst u_max relative difference {:.2e} at {}",
        worst.0, worst.1
    );
}

/// μ = 1 at f̄y = 1: the system touches u_y once (f0 is the continuous-time elastic peak)
/// and μ is 1 to the Hermite estimate's error (≤ 1e-12 relative by `ext_level`; 1e-9
/// allowed).
#[test]
fn unit_strength_gives_unit_ductility_on_the_mirror() {
    for rec in sample_records() {
        for h in HYSTERESES {
            let grid = OscillatorGrid::new(vec![0.1, 0.5, 2.0], vec![0.0, 0.05]).unwrap();
            let opts = SpectrumOptions {
                hysteresis: h,
                method: Method::Exact,
                substeps: None,
                scan: Scan::default(),
                ductilities: vec![1.0],
                strength_reductions: vec![],
            };
            let out = compute_with(&mirror64(), std::slice::from_ref(&rec), &grid, &opts).unwrap();
            for o in &out[0].oscillators {
                let p = o.ductility[0];
                let case = format!("{} {h} T={} ξ={}", rec.id, o.period_s, o.damping);
                assert_eq!(p.fy_norm, 1.0, "{case}: f̄y {}", p.fy_norm);
                assert!(
                    (p.ductility - 1.0).abs() < 1e-9,
                    "{case}: μ {} vs 1",
                    p.ductility
                );
            }
        }
    }
}

/// Step force −a = p0 on an undamped EPP system from rest (Chopra §7.4 form): elastic to
/// u_y, yielding to the peak μ = 1/(2(1 − p0/fy)), then elastic oscillation about the
/// permanent set u_m − u_y, the dissipated energy fy·(u_m − u_y). The split instants are
/// within dt/2^30, so the hand values hold to ~1e-9 of u_y (1e-8 allowed).
#[test]
fn step_force_on_undamped_epp_matches_the_closed_form_on_the_mirror() {
    for &(t, p_ratio, dt) in &[(0.5, 0.8, 0.01), (1.3, 0.6, 0.02)] {
        let fy: f64 = 2.0;
        let p0 = p_ratio * fy;
        let w = omega(t);
        let k = w * w;
        let uy = fy / k;
        let n = (6.0 * t / p_ratio.min(1.0 - p_ratio) / dt) as usize + 50;
        let rec = Record {
            accel_mps2: vec![-p0; n],
            dt_s: dt,
            ..read("data/records/csv/elcentro_chopra.csv")
        };
        let osc = Oscillator {
            period_s: t,
            damping: 0.0,
        };
        let r = mirror_run(&mirror64(), &rec, osc, Hysteresis::Epp, fy);
        let um = uy / (2.0 * (1.0 - p0 / fy));
        let up = um - uy;
        let case = format!("T={t} p0/fy={p_ratio}");
        assert!(
            (r.u_max_m - um).abs() < 1e-8 * uy,
            "{case}: u_m {} vs hand {um}",
            r.u_max_m
        );
        assert!(
            (r.plastic_m - up).abs() < 1e-8 * uy,
            "{case}: permanent set {} vs hand {up}",
            r.plastic_m
        );
        let t1 = (1.0 - fy / p0).acos() / w;
        let v1 = (uy * (2.0 * p0 - fy)).sqrt();
        let tm = t1 + v1 / (fy - p0);
        let t_end = (n - 1) as f64 * dt;
        let u_end = up + p0 / k + (uy - p0 / k) * (w * (t_end - tm)).cos();
        assert!(
            (r.u_end_m - u_end).abs() < 1e-8 * uy,
            "{case}: u at the end {} vs hand {u_end}",
            r.u_end_m
        );
        assert!(
            (r.hysteretic_energy_jpkg - fy * up).abs() < 1e-8 * fy * uy,
            "{case}: E_h {} vs {}",
            r.hysteretic_energy_jpkg,
            fy * up
        );
    }
}

/// The f32 mirror against the f64 one: u_max to 2e-3 relative (measured worst 4.3e-4,
/// printed). f32 carries 7 digits, a yielding system's drift sums thousands of plastic
/// increments, each rounded, and the split instants are to dt/2^16; a grazing yield (u − u_p
/// within 1e-3 of u_y) can go either way. Strong yielding (fy = 0.06 g against El Centro's
/// 0.32 g) over a long record is where it shows most.
#[test]
fn mirror_f32_tracks_the_f64_mirror() {
    let runner32 = MirrorRunner::<f32>::new(unbounded(), DEFAULT_STEPS_PER_DISPATCH);
    let mut worst = 0.0f64;
    for rec in sample_records() {
        for &t in &[0.2, 1.0] {
            let osc = Oscillator {
                period_s: t,
                damping: 0.05,
            };
            for h in HYSTERESES {
                let fy = 0.3 * 9.80665 * 0.2;
                let a = mirror_run(&mirror64(), &rec, osc, h, fy);
                let b = mirror_run(&runner32, &rec, osc, h, fy);
                let e = (a.u_max_m - b.u_max_m).abs() / a.u_max_m;
                worst = worst.max(e);
                assert!(
                    e < 2e-3,
                    "{} T={t} {h}: u_max f32 {} vs f64 {}",
                    rec.id,
                    b.u_max_m,
                    a.u_max_m
                );
            }
        }
    }
    println!("worst f32/f64 u_max relative difference {worst:.2e}");
}

/// The whole GPU driver (scan round, bisection rounds, constant strength) on the f64
/// mirror against cpu::compute: f̄y to 1e-3 relative where neither point is flagged
/// ill-conditioned. Why not tighter: the search stops anywhere within 0.1 % of μt, and
/// the two integrators' μ differ by ~1e-7 (the test above), which can end a bisection one
/// round earlier or later; f̄y then moves by at most the slope-scaled 0.1 % band.
/// Constant-strength μ to 1e-6.
#[test]
fn mirror_driver_matches_cpu_compute() {
    let records = sample_records();
    let grid = OscillatorGrid::new(vec![0.2, 1.0], vec![0.05]).unwrap();
    for h in HYSTERESES {
        let opts = SpectrumOptions {
            hysteresis: h,
            method: Method::Exact,
            substeps: None,
            scan: Scan::default(),
            ductilities: vec![1.5, 4.0],
            strength_reductions: vec![0.5, 4.0],
        };
        let want = cpu::compute(&records, &grid, &opts, Parallelism::Rayon).unwrap();
        let got = compute_with(&mirror64(), &records, &grid, &opts).unwrap();
        for (w, g) in want.iter().zip(&got) {
            assert_eq!(w.record_id, g.record_id);
            for (wo, go) in w.oscillators.iter().zip(&g.oscillators) {
                assert_eq!(wo.f0_mps2, go.f0_mps2);
                for (wp, gp) in wo.ductility.iter().zip(&go.ductility) {
                    let case = format!(
                        "{} {h} T={} ξ={} μt={}",
                        w.record_id, wo.period_s, wo.damping, wp.target_ductility
                    );
                    if wp.ill_conditioned || gp.ill_conditioned {
                        continue;
                    }
                    assert!(
                        (gp.fy_norm / wp.fy_norm - 1.0).abs() < 1e-3,
                        "{case}: f̄y mirror {} vs cpu {}",
                        gp.fy_norm,
                        wp.fy_norm
                    );
                }
                for (wp, gp) in wo.strength.iter().zip(&go.strength) {
                    assert!(
                        (gp.ductility / wp.ductility - 1.0).abs() < 1e-6,
                        "{} {h} T={} R={}: μ mirror {} vs cpu {}",
                        w.record_id,
                        wo.period_s,
                        wp.strength_reduction,
                        gp.ductility,
                        wp.ductility
                    );
                }
            }
        }
    }
}

/// Batches split by small limits run the same systems to the same bits: the packing, not
/// the algorithm, is under test.
#[test]
fn small_batches_change_nothing() {
    let records = sample_records();
    let oscs = [
        Oscillator {
            period_s: 0.3,
            damping: 0.05,
        },
        Oscillator {
            period_s: 1.5,
            damping: 0.02,
        },
    ];
    let accel: Vec<&[f64]> = records.iter().map(|r| r.accel_mps2.as_slice()).collect();
    let dts: Vec<f64> = records.iter().map(|r| r.dt_s).collect();
    let tables = layout::tables::<f64>(&dts, &oscs, Hysteresis::Epp);
    let jobs: Vec<Job> = (0..12)
        .map(|i| Job {
            record: i % 2,
            osc: (i / 2) % 2,
            fy_mps2: 0.5 + 0.1 * i as f64,
        })
        .collect();
    let whole = mirror64().run(&accel, &tables, &jobs).unwrap();
    let small = BatchLimits {
        max_binding_bytes: 8 * 7000,
        ..unbounded()
    };
    let plan = layout::plan::<f64>(&accel, &tables, &jobs, &small).unwrap();
    assert!(plan.len() >= 2, "limits force {} batches", plan.len());
    let split = MirrorRunner::<f64>::new(small, 100)
        .run(&accel, &tables, &jobs)
        .unwrap();
    assert_eq!(whole, split);
}
