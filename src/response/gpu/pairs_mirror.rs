//! A plain-Rust mirror of the f32 pair kernel (shaders/pairs.wgsl): same names, same loop,
//! same operation order, same binding order, same structs and packing
//! ([`super::pairs_layout`]). It runs without any adapter, so the kernel's arithmetic and
//! its angle shortcut can be checked against f64 on every machine, and the kernel itself
//! against the mirror wherever an adapter exists.
//!
//! As for the component mirror, a GPU compiler may fuse multiply-adds that Rust does not,
//! so the kernel and the mirror agree to f32 rounding, not bit for bit.

use super::layout::BatchLimits;
use super::pairs_layout::{
    self, PairOscF32, PairParams, PairSpan, PairStateF32, SKIP_FLOOR_M, SKIP_SLACK_F32,
};
use crate::grid::OscillatorGrid;
use crate::response::pairs::{Angles, PairInput, PairPeaks, check_request, rigid_angle_peaks};
use crate::response::{PeakMode, ResponseError, ResponseOptions};

const SKIP_SLACK: f32 = SKIP_SLACK_F32;
const SKIP_FLOOR: f32 = SKIP_FLOOR_M as f32;

/// The kernel's `main` for every invocation of one dispatch: `states` and `peaks` hold the
/// state and running peaks at `params.step0` on entry and at the chunk's end on return.
/// Bindings in the shader's order (0 … 6).
pub fn dispatch(
    params: &PairParams,
    samples: &[f32],
    spans: &[PairSpan],
    oscs: &[PairOscF32],
    cos_sin: &[f32],
    states: &mut [PairStateF32],
    peaks: &mut [f32],
) {
    for i in 0..params.n_osc {
        main(i, params, samples, spans, oscs, cos_sin, states, peaks);
    }
}

/// The shader's `read_peaks`, line for line.
fn read_peaks(
    i: u32,
    u1: f32,
    u2: f32,
    min_peak: f32,
    params: &PairParams,
    cos_sin: &[f32],
    peaks: &mut [f32],
) -> f32 {
    let r2 = u1 * u1 + u2 * u2;
    let skip =
        params.shortcut != 0 && min_peak >= SKIP_FLOOR && r2 * SKIP_SLACK <= min_peak * min_peak;
    let mut m = min_peak;
    if !skip {
        for a in 0..params.n_angles {
            let j = (a * params.n_osc + i) as usize;
            let ut = (u1 * cos_sin[(2 * a) as usize] + u2 * cos_sin[(2 * a + 1) as usize]).abs();
            let mut p = peaks[j];
            if ut > p {
                p = ut;
                peaks[j] = p;
            }
            m = if a == 0 { p } else { m.min(p) };
        }
    }
    m
}

/// One invocation, line for line the shader's `main` (`i` is its flattened invocation id).
#[allow(clippy::too_many_arguments)] // the shader's bindings, one argument each
fn main(
    i: u32,
    params: &PairParams,
    samples: &[f32],
    spans: &[PairSpan],
    oscs: &[PairOscF32],
    cos_sin: &[f32],
    states: &mut [PairStateF32],
    peaks: &mut [f32],
) {
    let o = oscs[i as usize];
    let span = spans[o.pair as usize];
    let last = span.npts - 1;
    if params.step0 >= last {
        return;
    }
    let end = (params.step0 + params.nsteps).min(last);
    let ns = o.ns as f32;
    let mut s = states[i as usize];
    let at = |w: u32| samples[w as usize];
    let mut a1k = at(span.offset + 2 * params.step0);
    let mut a2k = at(span.offset + 2 * params.step0 + 1);
    for k in params.step0..end {
        let a1k1 = at(span.offset + 2 * (k + 1));
        let a2k1 = at(span.offset + 2 * (k + 1) + 1);
        let d1 = (a1k1 - a1k) / ns;
        let d2 = (a2k1 - a2k) / ns;
        let mut b1 = a1k;
        let mut b2 = a2k;
        for j in 1..=o.ns {
            let e1 = if j == o.ns { a1k1 } else { a1k + j as f32 * d1 };
            let e2 = if j == o.ns { a2k1 } else { a2k + j as f32 * d2 };
            let du1 = o.a11m1 * s.u1 + o.a12 * s.v1 + o.b0u * b1 + o.b1u * e1;
            let dv1 = o.a21 * s.u1 + o.a22m1 * s.v1 + o.b0v * b1 + o.b1v * e1;
            let du2 = o.a11m1 * s.u2 + o.a12 * s.v2 + o.b0u * b2 + o.b1u * e2;
            let dv2 = o.a21 * s.u2 + o.a22m1 * s.v2 + o.b0v * b2 + o.b1v * e2;
            s.u1 += du1;
            s.v1 += dv1;
            s.u2 += du2;
            s.v2 += dv2;
            s.min_peak = read_peaks(i, s.u1, s.u2, s.min_peak, params, cos_sin, peaks);
            b1 = e1;
            b2 = e2;
        }
        a1k = a1k1;
        a2k = a2k1;
    }
    states[i as usize] = s;
}

/// Pair peaks the way the GPU backend computes them in f32: the same checks, planning
/// into batches, chunked dispatches and scatter back to grid order. `shortcut: false`
/// evaluates every angle at every step (the plain form the shortcut must reproduce).
pub fn compute(
    pairs: &[PairInput],
    grid: &OscillatorGrid,
    opts: &ResponseOptions,
    angles: Angles,
    limits: &BatchLimits,
    steps_per_dispatch: u32,
    shortcut: bool,
) -> Result<Vec<Result<PairPeaks, ResponseError>>, ResponseError> {
    let (mut out, skip) = host_part(pairs, grid, opts, angles)?;
    let cos_sin = pairs_layout::cos_sin_table::<f32>(angles);
    let na = angles.n as usize;
    for batch in
        pairs_layout::plan::<f32>(pairs, &skip, grid, opts.tail_s, opts.peaks, angles, limits)?
    {
        let n_osc = batch.n_osc();
        let mut states = vec![PairStateF32::default(); batch.oscs.len()];
        let mut peaks = vec![0.0_f32; batch.oscs.len() * na];
        let (_, _, row_len) = limits.dispatch_shape(n_osc);
        let len = pairs_layout::chunk_len(n_osc, batch.max_ns, angles.n, steps_per_dispatch, None)?;
        for (step0, nsteps) in super::layout::chunks(batch.max_steps, len) {
            let params = PairParams {
                step0,
                nsteps,
                n_osc,
                row_len,
                n_angles: angles.n,
                shortcut: shortcut as u32,
                ..Default::default()
            };
            dispatch(
                &params,
                &batch.samples,
                &batch.spans,
                &batch.oscs,
                &cos_sin,
                &mut states,
                &mut peaks,
            );
        }
        scatter(&peaks, &batch.owners, na, &mut out);
    }
    Ok(out)
}

/// Per pair, its result so far (an error, or the rigid rows filled), and whether the
/// batches leave it out.
pub(super) type HostPart = (Vec<Result<PairPeaks, ResponseError>>, Vec<bool>);

/// What the host does before any batch, for the kernel and the mirror alike: refuses
/// what the GPU path cannot do (what every pair backend refuses, and `--peaks exact`),
/// checks each pair ([`PairInput::check`]: a failed pair gets its error, the others go on)
/// and fills the rigid oscillators (T = 0) with the peak rotated ground acceleration
/// ([`rigid_angle_peaks`], f64). Returns the results so far and which pairs to leave out
/// of the batches.
pub(super) fn host_part(
    pairs: &[PairInput],
    grid: &OscillatorGrid,
    opts: &ResponseOptions,
    angles: Angles,
) -> Result<HostPart, ResponseError> {
    check_request(opts, angles, "GPU pair")?;
    if opts.peaks == PeakMode::Exact {
        return Err(ResponseError::Unsupported(
            "the GPU backend reads peaks at the samples or at PEER's sub-steps (--peaks \
             samples or peer), not between them (--peaks exact); use the CPU backend \
             (--backend cpu) for --peaks exact"
                .into(),
        ));
    }
    let na = angles.n as usize;
    let cos_sin = angles.cos_sin();
    let has_rigid = grid.periods_s.contains(&0.0);
    let mut skip = Vec::with_capacity(pairs.len());
    let out = pairs
        .iter()
        .map(|p| {
            let checked = p.check(opts.tail_s);
            skip.push(checked.is_err());
            checked.map(|()| {
                let mut sd_m = vec![0.0; grid.len() * na];
                if has_rigid {
                    // The tail's zeros add nothing to the peaks.
                    let rigid = rigid_angle_peaks(&p.h1_mps2, &p.h2_mps2, &cos_sin);
                    for (gi, o) in grid.oscillators().enumerate() {
                        if o.period_s == 0.0 {
                            sd_m[gi * na..(gi + 1) * na].copy_from_slice(&rigid);
                        }
                    }
                }
                PairPeaks { n_angles: na, sd_m }
            })
        })
        .collect();
    Ok((out, skip))
}

/// Angle-major kernel peaks (`peaks[a·n_osc + i]`) into each owner's grid-ordered,
/// angle-minor [`PairPeaks`].
pub(super) fn scatter<R: Copy + Into<f64>>(
    peaks: &[R],
    owners: &[(usize, usize)],
    n_angles: usize,
    out: &mut [Result<PairPeaks, ResponseError>],
) {
    let n_osc = owners.len();
    for (i, &(pi, gi)) in owners.iter().enumerate() {
        if let Ok(p) = &mut out[pi] {
            for a in 0..n_angles {
                p.sd_m[gi * n_angles + a] = peaks[a * n_osc + i].into();
            }
        }
    }
}
