//! Yielding oscillators and inelastic spectra (issue 12) against closed forms, the elastic
//! reference, and the Newmark–Newton path.

mod common;

use quakespec::grid::{Oscillator, OscillatorGrid};
use quakespec::inelastic::cpu::{self, Parallelism};
use quakespec::inelastic::newmark::NewmarkOscillator;
use quakespec::inelastic::oscillator::{Event, ExactOscillator, Hysteresis, System};
use quakespec::inelastic::spectrum::{self, Scan, SpectrumOptions};
use quakespec::record::Record;
use quakespec::response::coefficients::omega;
use quakespec::response::{Method, PeakMode, reference};

fn elcentro() -> Record {
    common::read("records/csv/elcentro_chopra.csv").remove(0)
}

fn opts(method: Method, hysteresis: Hysteresis) -> SpectrumOptions {
    SpectrumOptions {
        hysteresis,
        method,
        substeps: None,
        scan: Scan::default(),
        ductilities: vec![1.0, 1.5, 2.0, 4.0, 6.0, 8.0],
        strength_reductions: vec![0.5, 2.0, 4.0, 8.0],
    }
}

fn rel(a: f64, b: f64) -> f64 {
    (a - b).abs() / b.abs()
}

fn elastic_peak(rec: &Record, period_s: f64, damping: f64) -> f64 {
    reference::oscillator_peaks(
        Oscillator { period_s, damping },
        rec.dt_s,
        &rec.accel_mps2,
        PeakMode::Exact,
    )
    .sd_m
}

/// μ = 1 is f̄y = 1 by the normalization (f0 = k·u0 with u0 the continuous-time elastic
/// peak, module docs of `spectrum`): the search must return f̄y = 1 exactly, the elastic
/// peak as u_m (the response of a system that touches u_y once and never yields further
/// is the elastic one), to 1e-9 of the reference at `--peaks exact`, and μ = 1 to 1e-9.
#[test]
fn unit_ductility_is_the_elastic_system() {
    let rec = elcentro();
    for hyst in [Hysteresis::Epp, Hysteresis::Bilinear { alpha: 0.1 }] {
        for &t in &[0.05, 0.2, 0.5, 1.0, 3.0, 10.0] {
            for &z in &[0.0, 0.05, 0.2] {
                let mut o = opts(Method::Exact, hyst);
                o.ductilities = vec![1.0];
                o.strength_reductions = vec![];
                let s = spectrum::oscillator_spectra(t, z, rec.dt_s, &rec.accel_mps2, &o);
                let u0 = elastic_peak(&rec, t, z);
                let p = s.ductility[0];
                assert_eq!(p.fy_norm, 1.0, "{hyst} T={t} z={z}: f̄y {}", p.fy_norm);
                assert!(
                    rel(p.um_m, u0) < 1e-9,
                    "{hyst} T={t} z={z}: u_m {} vs elastic reference {u0}",
                    p.um_m
                );
                assert!(
                    (p.ductility - 1.0).abs() < 1e-9,
                    "{hyst} T={t} z={z}: μ {}",
                    p.ductility
                );
            }
        }
    }
}

/// A strength above f0 never yields, and the response is the elastic one (u_max equal to
/// the reference's continuous-time peak to 1e-9); a strength 1e-6 below f0 yields: the
/// yield check and the elastic peak read the same continuous motion.
#[test]
fn strength_above_f0_never_yields() {
    let rec = elcentro();
    for &t in &[0.05, 0.3, 1.0, 4.0] {
        for &z in &[0.0, 0.05] {
            let u0 = elastic_peak(&rec, t, z);
            let f0 = omega(t).powi(2) * u0;
            let run = |fy: f64| {
                ExactOscillator::new(
                    System {
                        period_s: t,
                        damping: z,
                        hysteresis: Hysteresis::Epp,
                        fy_mps2: fy,
                    },
                    rec.dt_s,
                )
                .run(&rec.accel_mps2)
            };
            let above = run(f0 * (1.0 + 1e-9));
            assert_eq!(above.yield_excursions, 0, "T={t} z={z}: yielded above f0");
            assert!(
                rel(above.u_max_m, u0) < 1e-9,
                "T={t} z={z}: u_max {} vs elastic {u0}",
                above.u_max_m
            );
            let below = run(f0 * (1.0 - 1e-6));
            assert!(
                below.yield_excursions >= 1,
                "T={t} z={z}: did not yield 1e-6 below f0"
            );
        }
    }
}

/// A step force p0 (ground acceleration −p0 from t = 0, held: a rectangular pulse longer
/// than the response) on an undamped EPP system with fy/2 < p0 < fy (Chopra, Dynamics of
/// Structures, §7.? problem set on pulses; Biggs 1964, Introduction to Structural Dynamics,
/// §2.6). By hand:
/// - elastic: u = (p0/k)(1 − cos ωt) reaches u_y = fy/k at cos ωt1 = 1 − fy/p0, with
///   u'(t1)² = (p0/ω)² sin² ωt1 = u_y (2p0 − fy);
/// - plastic: u'' = p0 − fy < 0, so u' reaches 0 after u'(t1)/(fy − p0), at
///   u_m = u_y + u'(t1)²/(2(fy − p0)), i.e. μ = u_m/u_y = 1/(2(1 − p0/fy));
/// - then elastic about the new rest position: u_p = u_m − u_y and
///   u(t) = u_p + p0/k + (u_y − p0/k) cos ω(t − t_m), whose least force 2p0 − fy > −fy
///   never yields back. So the permanent set is u_p = u_y (μ − 1) and the motion is known
///   at every later instant.
///   Piecewise-linear input represents the held step exactly, so the integrator must meet
///   these to rounding (1e-9).
#[test]
fn step_force_on_undamped_epp_matches_closed_form() {
    for &(t, p_ratio, dt) in &[(0.5, 0.8, 0.01), (1.3, 0.6, 0.02), (0.07, 0.95, 0.005)] {
        let fy: f64 = 2.0;
        let p0 = p_ratio * fy;
        let w = omega(t);
        let k = w * w;
        let uy = fy / k;
        let n = (6.0 * t / p_ratio.min(1.0 - p_ratio) / dt) as usize + 50;
        let accel = vec![-p0; n];
        let sys = System {
            period_s: t,
            damping: 0.0,
            hysteresis: Hysteresis::Epp,
            fy_mps2: fy,
        };
        let r = ExactOscillator::new(sys, dt).run(&accel);
        let mu = 1.0 / (2.0 * (1.0 - p0 / fy));
        let um = mu * uy;
        assert!(
            rel(r.u_max_m, um) < 1e-9,
            "T={t} p0/fy={p_ratio}: u_m {} vs closed form {um}",
            r.u_max_m
        );
        // Undamped, the rebound returns to u − u_p = u_y exactly each cycle (a tangency):
        // rounding may count zero-length excursions there, whose flow the permanent set and
        // the energy below would show.
        assert!(r.yield_excursions >= 1, "T={t} p0/fy={p_ratio}");
        let up = um - uy;
        assert!(
            (r.plastic_m - up).abs() < 1e-9 * uy,
            "T={t} p0/fy={p_ratio}: permanent set {} vs hand {up}",
            r.plastic_m
        );
        // Time of the peak and the motion at the record's end.
        let t1 = (1.0 - fy / p0).acos() / w;
        let v1 = (uy * (2.0 * p0 - fy)).sqrt();
        let tm = t1 + v1 / (fy - p0);
        let t_end = (n - 1) as f64 * dt;
        let u_end = up + p0 / k + (uy - p0 / k) * (w * (t_end - tm)).cos();
        assert!(
            (r.u_end_m - u_end).abs() < 1e-9 * uy,
            "T={t} p0/fy={p_ratio}: u at the end {} vs hand {u_end}",
            r.u_end_m
        );
        // Dissipated: fy times the plastic flow.
        assert!(
            rel(r.hysteretic_energy_jpkg, fy * up) < 1e-9,
            "T={t}: E_h {} vs {}",
            r.hysteretic_energy_jpkg,
            fy * up
        );
    }
}

/// Rigid-plastic limit (Newmark 1965, Géotechnique 15(2), the sliding block): as k → ∞
/// (u_y → 0) an undamped EPP system under p(t) = −a_g = A(1 − t/td) for t ≤ td, A = 1.5 fy,
/// slides with u'' = p − fy from t = 0 until u' = 0: u'(t) = (A − fy)t − A t²/(2td), zero at
/// t_s = 2td(A − fy)/A = 2td/3, and u_max = (A − fy)t_s²/2 − A t_s³/(6td) = fy·td²/27.
///
/// The finite system first deforms elastically under the suddenly applied A: it reaches
/// u_y at θ1 = ωt1 = acos(1 − fy/A) = acos(1/3) with u' = (A/ω) sin θ1, where the block
/// has (A − fy)t1: a surplus Δv = (fy/ω)(1.5 sin θ1 − 0.5 θ1) = 0.799 fy/ω that both then
/// lose at the same rate, so the slide lasts Δv/|u''(t_s)| longer and goes
/// Δu ≈ Δv·t_s further: to first order u_max/u_rigid − 1 = e1 = 12Δv/(fy t_s) ∝ 1/(ω t_s),
/// which vanishes as T → 0. The test asks for e1 to 5 % (second-order terms are ~e1) at
/// T = 0.01 s (e1 = 7.6 %) and T = 0.001 s (0.76 %).
#[test]
fn rigid_plastic_limit_is_the_sliding_block() {
    let (fy, td, dt) = (3.0_f64, 0.3_f64, 0.001_f64);
    let a = 1.5 * fy;
    let n_pulse = (td / dt).round() as usize;
    let mut accel: Vec<f64> = (0..=n_pulse)
        .map(|i| -a * (1.0 - i as f64 / n_pulse as f64))
        .collect();
    accel.resize(n_pulse + 400, 0.0);
    let rigid = fy * td * td / 27.0;
    let t_s = 2.0 * td / 3.0;
    let theta1 = (1.0_f64 / 3.0).acos();
    for &t in &[0.01, 0.001] {
        let w = omega(t);
        let r = ExactOscillator::new(
            System {
                period_s: t,
                damping: 0.0,
                hysteresis: Hysteresis::Epp,
                fy_mps2: fy,
            },
            dt,
        )
        .run(&accel);
        let dv = fy / w * (1.5 * theta1.sin() - 0.5 * theta1);
        let e1 = 12.0 * dv / (fy * t_s);
        let e = r.u_max_m / rigid - 1.0;
        assert!(
            (e - e1).abs() < 0.05 * e1,
            "T={t}: u_max {} vs sliding block {rigid}: excess {e:e}, first-order {e1:e}",
            r.u_max_m
        );
    }
}

/// Bilinear with α = 1 is the elastic system (both springs' sum is k·u whatever u_p does):
/// its peak equals the elastic reference's continuous-time peak to 1e-9 at a strength
/// that "yields" a hundred times over.
#[test]
fn bilinear_alpha_one_is_elastic() {
    let rec = elcentro();
    for &t in &[0.1, 0.5, 2.0] {
        for &z in &[0.0, 0.05] {
            let u0 = elastic_peak(&rec, t, z);
            let f0 = omega(t).powi(2) * u0;
            let r = ExactOscillator::new(
                System {
                    period_s: t,
                    damping: z,
                    hysteresis: Hysteresis::Bilinear { alpha: 1.0 },
                    fy_mps2: 0.05 * f0,
                },
                rec.dt_s,
            )
            .run(&rec.accel_mps2);
            assert!(
                r.yield_excursions > 5,
                "T={t}: {} excursions",
                r.yield_excursions
            );
            assert!(
                rel(r.u_max_m, u0) < 1e-9,
                "T={t} z={z}: u_max {} vs elastic {u0}",
                r.u_max_m
            );
        }
    }
}

/// Every split instant lies within 1e-9 of the step of the true one: the closed-form
/// value at the instant differs from the branch boundary (σu_y for a yield, u' = 0 for an
/// unloading) by less than 1e-9·dt times its rate there (plus rounding of the value).
#[test]
fn split_instants_within_1e_9_of_the_step() {
    let rec = elcentro();
    let mut checked = 0;
    for hyst in [
        Hysteresis::Epp,
        Hysteresis::Bilinear { alpha: 0.05 },
        Hysteresis::Bilinear { alpha: 0.001 },
    ] {
        for &t in &[0.03, 0.2, 1.0, 5.0] {
            for &z in &[0.0, 0.05] {
                let u0 = elastic_peak(&rec, t, z);
                let k = omega(t).powi(2);
                let fy = 0.2 * k * u0;
                let uy = fy / k;
                let osc = ExactOscillator::new(
                    System {
                        period_s: t,
                        damping: z,
                        hysteresis: hyst,
                        fy_mps2: fy,
                    },
                    rec.dt_s,
                );
                let mut events: Vec<Event> = Vec::new();
                osc.run_traced(&rec.accel_mps2, Some(&mut events), None);
                assert!(!events.is_empty(), "{hyst} T={t}: no events");
                for e in &events {
                    let (boundary, scale) = if e.yield_direction != 0 {
                        (e.yield_direction as f64 * uy, uy)
                    } else {
                        (0.0, e.rate.abs() * rec.dt_s)
                    };
                    let allowed = 1e-9 * rec.dt_s * e.rate.abs() + 1e-13 * scale;
                    assert!(
                        (e.residual_value - boundary).abs() <= allowed,
                        "{hyst} T={t} z={z} step {}: value {} vs boundary {boundary} (rate {}, allowed {allowed:e})",
                        e.step,
                        e.residual_value,
                        e.rate
                    );
                    assert!((0.0..=rec.dt_s * (1.0 + 1e-12)).contains(&e.tau_s));
                    checked += 1;
                }
            }
        }
    }
    assert!(checked > 1000, "only {checked} events");
}

/// The exact-branch and Newmark–Newton paths agree to 0.5 % in f̄y at 5 % damping for
/// T ≥ 0.1 s on every sample record, except points flagged ill-conditioned (a local
/// maximum of μ above the solution within 2 % of the target) or with several solutions:
/// there a small difference in μ moves the largest-strength solution far. Newmark's own
/// error (period elongation ≈ (ωh)²/12 at h ≤ T/100, the yield overshoot within a
/// sub-step) is well below 0.5 %, so agreement is expected elsewhere. The flagged points
/// are counted and printed.
#[test]
fn exact_and_newmark_agree_on_strength() {
    let records = common::all_sample_records();
    let grid = OscillatorGrid::new(vec![0.1, 0.2, 0.5, 1.0, 2.0, 4.0], vec![0.05]).unwrap();
    let mut o = opts(Method::Exact, Hysteresis::Epp);
    o.strength_reductions = vec![];
    let exact = cpu::compute(&records, &grid, &o, Parallelism::Rayon).unwrap();
    o.method = Method::NewmarkAverage;
    let newmark = cpu::compute(&records, &grid, &o, Parallelism::Rayon).unwrap();
    let (mut compared, mut flagged, mut worst) = (0, 0, 0.0_f64);
    for (re, rn) in exact.iter().zip(&newmark) {
        for (oe, on) in re.oscillators.iter().zip(&rn.oscillators) {
            for (pe, pn) in oe.ductility.iter().zip(&on.ductility) {
                if pe.fy_norm.is_nan() || pn.fy_norm.is_nan() {
                    continue;
                }
                let flag = pe.ill_conditioned
                    || pn.ill_conditioned
                    || pe.multiple_solutions
                    || pn.multiple_solutions;
                let d = rel(pn.fy_norm, pe.fy_norm);
                if flag {
                    flagged += 1;
                    continue;
                }
                compared += 1;
                worst = worst.max(d);
                assert!(
                    d < 5e-3,
                    "{} T={} μ={}: f̄y newmark {} vs exact {} (rel {d:e})",
                    re.record_id,
                    oe.period_s,
                    pe.target_ductility,
                    pn.fy_norm,
                    pe.fy_norm
                );
            }
        }
    }
    eprintln!("exact vs newmark: {compared} points compared, worst {worst:e}; {flagged} flagged");
    assert!(compared > 100, "only {compared} compared");
}

/// The Newmark path with a strength above f0 reads the elastic Newmark response; with the
/// step force of `step_force_on_undamped_epp_matches_closed_form` it meets the closed-form
/// ductility 1/(2(1 − p0/fy)) to its discretization error (h = T/400 here: 1e-4).
#[test]
fn newmark_step_force_ductility() {
    let (t, fy, dt) = (0.5_f64, 2.0_f64, 0.01_f64);
    let p0 = 0.8 * fy;
    let accel = vec![-p0; 300];
    let sys = System {
        period_s: t,
        damping: 0.0,
        hysteresis: Hysteresis::Epp,
        fy_mps2: fy,
    };
    let r = NewmarkOscillator::new(sys, dt, Some(8)).run(&accel);
    let mu = r.u_max_m / sys.uy_m();
    let expected = 1.0 / (2.0 * (1.0 - p0 / fy));
    assert!(rel(mu, expected) < 1e-4, "μ {mu} vs {expected}");
}

/// The serial and the pool run the same f64 code: identical results.
#[test]
fn serial_and_rayon_agree_exactly() {
    let rec = elcentro();
    let grid = OscillatorGrid::new(vec![0.2, 1.0], vec![0.02, 0.05]).unwrap();
    let o = opts(Method::Exact, Hysteresis::Bilinear { alpha: 0.05 });
    let a = cpu::compute(std::slice::from_ref(&rec), &grid, &o, Parallelism::Serial).unwrap();
    let b = cpu::compute(std::slice::from_ref(&rec), &grid, &o, Parallelism::Rayon).unwrap();
    assert_eq!(a, b);
    // Constant-strength rows: R ≤ 1 is elastic (μ = R); R > 1 yields (μ > 1).
    for osc in &a[0].oscillators {
        for p in &osc.strength {
            if p.strength_reduction <= 1.0 {
                assert!(rel(p.ductility, p.strength_reduction) < 1e-12, "{p:?}");
            } else {
                assert!(p.ductility > 1.0, "{p:?}");
            }
        }
        for p in &osc.ductility {
            assert!(
                (p.ductility / p.target_ductility - 1.0).abs() <= 1e-3 || p.fy_norm.is_nan(),
                "{p:?}"
            );
        }
    }
}

/// The side-by-side backend (`lockstep`, what `Parallelism::Rayon` runs for the exact
/// method) takes the whole steps the reference takes, on the same numbers, and leaves the
/// rest to the reference's own step: every spectrum point and every system's response must
/// be bit for bit the serial reference's, on records of both sampling intervals here
/// (dt = 0.02 s, where T = 0.05 s spans more than a quarter period per step and every
/// step goes to the reference, and dt = 0.005 s), both hysteresis laws and three dampings.
#[test]
fn side_by_side_equals_the_reference_bit_for_bit() {
    use quakespec::inelastic::lockstep;
    let recs = [
        elcentro(),
        common::read("records/peer_at2/RSN1690_NORTH151_SYL090-hor1.AT2").remove(0),
    ];
    let grid = OscillatorGrid::new(vec![0.05, 0.1, 0.3, 1.0, 3.0], vec![0.0, 0.05, 0.2]).unwrap();
    for hyst in [Hysteresis::Epp, Hysteresis::Bilinear { alpha: 0.05 }] {
        let o = opts(Method::Exact, hyst);
        let a = cpu::compute(&recs, &grid, &o, Parallelism::Serial).unwrap();
        let b = cpu::compute(&recs, &grid, &o, Parallelism::Rayon).unwrap();
        for (ra, rb) in a.iter().zip(&b) {
            for (sa, sb) in ra.oscillators.iter().zip(&rb.oscillators) {
                assert_eq!(
                    sa, sb,
                    "{hyst} record {} T={} s damping {}: serial {sa:?} vs side by side {sb:?}",
                    ra.record_id, sa.period_s, sa.damping
                );
            }
        }
        // Responses of systems of mixed periods, dampings and strengths in one group.
        for rec in &recs {
            let systems: Vec<ExactOscillator> = grid
                .oscillators()
                .zip([1.3, 0.9, 0.5, 0.2, 0.05].iter().cycle())
                .map(|(osc, &f)| {
                    let u0 = elastic_peak(rec, osc.period_s, osc.damping);
                    let fy = f * omega(osc.period_s).powi(2) * u0;
                    ExactOscillator::new(
                        System {
                            period_s: osc.period_s,
                            damping: osc.damping,
                            hysteresis: hyst,
                            fy_mps2: fy,
                        },
                        rec.dt_s,
                    )
                })
                .collect();
            let side = lockstep::run_side_by_side(&systems, &rec.accel_mps2);
            for (s, r) in systems.iter().zip(side) {
                let alone = s.run(&rec.accel_mps2);
                assert_eq!(
                    alone,
                    r,
                    "{hyst} {} {:?}: alone vs side by side",
                    rec.id,
                    s.system()
                );
            }
        }
    }
}
