//! The pair reference: serial f64, one oscillator at a time, and at every (sub)step the
//! rotated response |u1 cos θ + u2 sin θ| evaluated at every angle. No shortcut of any kind:
//! everything faster is tested against it, and it is tested against closed forms and the
//! single-component reference ([`crate::response::reference`]).

use super::{Angles, PairBackend, PairInput, PairPeaks, check_request, rigid_angle_peaks};
use crate::grid::{Oscillator, OscillatorGrid};
use crate::response::coefficients;
use crate::response::reference::step;
use crate::response::within_step::WithinStep;
use crate::response::{PeakMode, ResponseError, ResponseOptions};

/// Peak |u_θ| (m) at every angle of one oscillator, both components from rest, by the exact
/// recurrence, read where `peaks` says:
/// - samples: after every record step;
/// - peer: each record step split into [`crate::response::PeakMode::substeps`] steps
///   h = dt/ns of the linearly interpolated input ([`super::substep_accel`]), the
///   coefficients those of step h, read after every sub-step;
/// - exact: inside every step too: per angle, the continuous-time max of |u_θ| over the
///   step ([`WithinStep::max_abs_u`] of the rotated state and input: the oscillator is
///   linear, so u_θ is the response to the rotated input from the rotated state).
///
/// `cos_sin` from [`Angles::cos_sin`]. `osc.period_s` must be > 0.
pub fn oscillator_angle_peaks(
    osc: Oscillator,
    dt_s: f64,
    h1_mps2: &[f64],
    h2_mps2: &[f64],
    peaks: PeakMode,
    cos_sin: &[(f64, f64)],
) -> Result<Vec<f64>, ResponseError> {
    debug_assert!(osc.period_s > 0.0);
    if peaks == PeakMode::Exact {
        return Ok(exact_angle_peaks(osc, dt_s, h1_mps2, h2_mps2, cos_sin));
    }
    let ns = peaks.substeps(osc.period_s, dt_s);
    let c = coefficients::exact(osc, dt_s / ns as f64);
    let a = c.a();
    let (mut x1, mut x2) = ((0.0_f64, 0.0_f64), (0.0_f64, 0.0_f64));
    let mut out = vec![0.0_f64; cos_sin.len()];
    for k in 0..h1_mps2.len().saturating_sub(1) {
        for j in 0..ns {
            let sub = |h: &[f64], j: u32| super::substep_accel(h[k], h[k + 1], j, ns);
            x1 = step(&a, &c, x1, sub(h1_mps2, j), sub(h1_mps2, j + 1));
            x2 = step(&a, &c, x2, sub(h2_mps2, j), sub(h2_mps2, j + 1));
            for (p, &(cos, sin)) in out.iter_mut().zip(cos_sin) {
                *p = p.max((x1.0 * cos + x2.0 * sin).abs());
            }
        }
    }
    Ok(out)
}

/// [`oscillator_angle_peaks`] for `--peaks exact`: every angle at every step, inside the
/// step.
fn exact_angle_peaks(
    osc: Oscillator,
    dt_s: f64,
    h1_mps2: &[f64],
    h2_mps2: &[f64],
    cos_sin: &[(f64, f64)],
) -> Vec<f64> {
    let ws = WithinStep::new(osc, dt_s);
    let c = coefficients::exact(osc, dt_s);
    let a = c.a();
    let (mut x1, mut x2) = ((0.0_f64, 0.0_f64), (0.0_f64, 0.0_f64));
    let mut out = vec![0.0_f64; cos_sin.len()];
    for k in 0..h1_mps2.len().saturating_sub(1) {
        for (p, &(cos, sin)) in out.iter_mut().zip(cos_sin) {
            let m = ws.max_abs_u(
                x1.0 * cos + x2.0 * sin,
                x1.1 * cos + x2.1 * sin,
                h1_mps2[k] * cos + h2_mps2[k] * sin,
                h1_mps2[k + 1] * cos + h2_mps2[k + 1] * sin,
            );
            *p = p.max(m);
        }
        x1 = step(&a, &c, x1, h1_mps2[k], h1_mps2[k + 1]);
        x2 = step(&a, &c, x2, h2_mps2[k], h2_mps2[k + 1]);
    }
    out
}

/// Peaks of every oscillator of the grid at every angle for one pair (exact method).
pub fn pair_peaks(
    pair: &PairInput,
    grid: &OscillatorGrid,
    opts: &ResponseOptions,
    angles: Angles,
) -> Result<PairPeaks, ResponseError> {
    check_request(opts, angles, "pair reference")?;
    pair.check(opts.tail_s)?;
    let (h1, h2) = pair.excitation(opts.tail_s);
    let cos_sin = angles.cos_sin();
    let mut sd_m = Vec::with_capacity(grid.len() * cos_sin.len());
    for osc in grid.oscillators() {
        if osc.period_s == 0.0 {
            sd_m.extend(rigid_angle_peaks(&h1, &h2, &cos_sin));
        } else {
            sd_m.extend(oscillator_angle_peaks(
                osc, pair.dt_s, &h1, &h2, opts.peaks, &cos_sin,
            )?);
        }
    }
    Ok(PairPeaks {
        n_angles: cos_sin.len(),
        sd_m,
    })
}

/// The pair reference as a backend: to bench it beside the others and to run the behaviour
/// tests on it as on every backend.
#[derive(Debug, Clone, Copy, Default)]
pub struct PairReferenceBackend;

impl PairBackend for PairReferenceBackend {
    fn describe(&self) -> String {
        "pair reference (f64, serial, one thread, every angle at every step)".into()
    }

    fn compute_pairs(
        &self,
        pairs: &[PairInput],
        grid: &OscillatorGrid,
        opts: &ResponseOptions,
        angles: Angles,
    ) -> Result<Vec<Result<PairPeaks, ResponseError>>, ResponseError> {
        check_request(opts, angles, "pair reference")?;
        Ok(pairs
            .iter()
            .map(|p| pair_peaks(p, grid, opts, angles))
            .collect())
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::bench::broadband_record;
    use crate::response::Method;
    use crate::response::reference::oscillator_peaks;

    fn pair(id: &str, h1: Vec<f64>, h2: Vec<f64>, dt_s: f64) -> PairInput {
        PairInput {
            id: id.into(),
            dt_s,
            h1_mps2: h1,
            h2_mps2: h2,
        }
    }

    fn samples() -> ResponseOptions {
        ResponseOptions {
            peaks: PeakMode::Samples,
            ..Default::default()
        }
    }

    /// (a, 0): u2 = 0, so |u_θ| = |cos θ|·|u1| and the peak at θ is |cos θ|·SD(a), SD(a) from
    /// the single-component reference (an independent loop), bit for bit.
    #[test]
    fn one_component_and_zero_scales_by_cos() {
        let a = broadband_record("a", 1500, 0.01, 3).accel_mps2;
        let grid = OscillatorGrid::new(vec![0.0, 0.05, 0.4, 2.0], vec![0.05]).unwrap();
        let angles = Angles { n: 12 };
        let p = pair_peaks(
            &pair("a0", a.clone(), vec![0.0; a.len()], 0.01),
            &grid,
            &samples(),
            angles,
        )
        .unwrap();
        for (i, osc) in grid.oscillators().enumerate() {
            let single = oscillator_peaks(osc, 0.01, &a, PeakMode::Samples);
            let sd = if osc.period_s == 0.0 {
                single.sa_mps2
            } else {
                single.sd_m
            };
            assert_eq!(p.angles(i)[0], sd, "T = {} s at 0 degrees", osc.period_s);
            // fl(|u1|·|cos θ|) at every step, and rounding is monotonic: the peak is
            // fl(SD·|cos θ|) exactly.
            for (k, &(c, _)) in angles.cos_sin().iter().enumerate() {
                assert_eq!(
                    p.angles(i)[k],
                    c.abs() * sd,
                    "T = {} s, {} deg: the peak against |cos θ|·SD",
                    osc.period_s,
                    angles.deg(k)
                );
            }
        }
    }

    /// Peer with ns = 1 everywhere (T ≥ 10·dt) is reading at the samples, bit for bit; below
    /// 10·dt it reads between them too, so never less than samples does (to rounding: the
    /// sub-steps reach the samples' states by a different sequence of roundings).
    #[test]
    fn peer_reads_at_least_what_samples_reads() {
        let r = broadband_record("b", 800, 0.01, 5).accel_mps2;
        let q = broadband_record("c", 800, 0.01, 6).accel_mps2;
        let cs = Angles { n: 18 }.cos_sin();
        for (t, same) in [(0.1, true), (2.0, true), (0.02, false), (0.05, false)] {
            let osc = Oscillator {
                period_s: t,
                damping: 0.05,
            };
            let s = oscillator_angle_peaks(osc, 0.01, &r, &q, PeakMode::Samples, &cs).unwrap();
            let p = oscillator_angle_peaks(osc, 0.01, &r, &q, PeakMode::Peer, &cs).unwrap();
            if same {
                assert_eq!(s, p, "T = {t} s: ns = 1");
            } else {
                assert!(
                    s.iter().zip(&p).all(|(s, p)| *p >= s * (1.0 - 1e-13)),
                    "T = {t} s"
                );
                assert!(s != p, "T = {t} s: sub-steps must read between samples");
            }
        }
    }

    /// Sub-stepping with the step-h coefficients is the same recurrence on the linearly
    /// interpolated input: integrating that input, resampled at dt/ns, at step dt/ns must
    /// give the peer reading (to rounding of the interpolation).
    #[test]
    fn peer_is_the_recurrence_on_the_resampled_input() {
        let (dt, t) = (0.01, 0.03);
        let osc = Oscillator {
            period_s: t,
            damping: 0.05,
        };
        let ns = PeakMode::Peer.substeps(t, dt);
        assert_eq!(ns, 4);
        let a = broadband_record("d", 600, dt, 7).accel_mps2;
        let fine: Vec<f64> = (0..(a.len() - 1) * ns as usize + 1)
            .map(|i| {
                let (k, j) = (i / ns as usize, (i % ns as usize) as u32);
                if k + 1 < a.len() {
                    crate::response::pairs::substep_accel(a[k], a[k + 1], j, ns)
                } else {
                    a[k]
                }
            })
            .collect();
        let single = oscillator_peaks(osc, dt / ns as f64, &fine, PeakMode::Samples).sd_m;
        let zero = vec![0.0; a.len()];
        let cs = Angles { n: 4 }.cos_sin();
        let p = oscillator_angle_peaks(osc, dt, &a, &zero, PeakMode::Peer, &cs).unwrap();
        assert_eq!(p[0], single);
    }

    /// Exact reads inside the steps: never below what the samples read (to rounding), and
    /// above it where the steps are coarse; for (a, 0) the angle-0 peak is the
    /// single-component continuous-time SD (the within-step maximum on the same states).
    #[test]
    fn exact_reads_at_least_the_samples() {
        let r = broadband_record("g", 600, 0.01, 11).accel_mps2;
        let q = broadband_record("h", 600, 0.01, 12).accel_mps2;
        let cs = Angles { n: 12 }.cos_sin();
        for t in [0.03, 0.2, 3.0] {
            let osc = Oscillator {
                period_s: t,
                damping: 0.05,
            };
            let s = oscillator_angle_peaks(osc, 0.01, &r, &q, PeakMode::Samples, &cs).unwrap();
            let e = oscillator_angle_peaks(osc, 0.01, &r, &q, PeakMode::Exact, &cs).unwrap();
            assert!(
                s.iter().zip(&e).all(|(s, e)| *e >= s * (1.0 - 1e-12)),
                "T = {t} s: {s:?} vs {e:?}"
            );
            if t == 0.03 {
                assert!(
                    s.iter().zip(&e).any(|(s, e)| e > s),
                    "T = {t} s: dt/T = 1/3"
                );
            }
        }
    }

    #[test]
    fn refuses_newmark_and_no_angles_and_uneven_components() {
        let grid = OscillatorGrid::new(vec![0.5], vec![0.05]).unwrap();
        let p = pair("p", vec![0.0; 10], vec![0.0; 10], 0.01);
        let newmark = ResponseOptions {
            method: Method::NewmarkAverage,
            ..samples()
        };
        let e = PairReferenceBackend
            .compute_pairs(std::slice::from_ref(&p), &grid, &newmark, Angles::default())
            .unwrap_err();
        assert!(e.to_string().contains("exact method only"), "{e}");
        let e = pair_peaks(&p, &grid, &samples(), Angles { n: 0 }).unwrap_err();
        assert!(e.to_string().contains("--angles"), "{e}");
        let uneven = pair("q", vec![0.0; 10], vec![0.0; 9], 0.01);
        let e = pair_peaks(&uneven, &grid, &samples(), Angles::default()).unwrap_err();
        assert!(
            e.to_string().contains("pair q: h1 has 10 samples and h2 9"),
            "{e}"
        );
    }

    /// The tail is integrated: free vibration after the record can only raise the peaks.
    #[test]
    fn tail_counts() {
        let a = broadband_record("e", 400, 0.01, 8).accel_mps2;
        let b = broadband_record("f", 400, 0.01, 9).accel_mps2;
        let grid = OscillatorGrid::new(vec![5.0], vec![0.02]).unwrap();
        let p = pair("t", a, b, 0.01);
        let without = pair_peaks(&p, &grid, &samples(), Angles { n: 8 }).unwrap();
        let with = pair_peaks(
            &p,
            &grid,
            &ResponseOptions {
                tail_s: 10.0,
                ..samples()
            },
            Angles { n: 8 },
        )
        .unwrap();
        assert!(with.sd_m.iter().zip(&without.sd_m).all(|(w, o)| w >= o));
        assert!(
            with.sd_m != without.sd_m,
            "a 5 s oscillator rings on after 4 s"
        );
    }
}
