//! A plain-Rust mirror of the f32 kernel (shaders/oscillator.wgsl): same names, same loop,
//! same operation order, same structs and packing ([`super::layout`]). Keep in sync with
//! the kernel line for line. It runs without any
//! adapter, so the kernel's arithmetic can be checked against the f64 reference on every
//! machine, and the kernel itself against the mirror wherever an adapter exists.
//!
//! Rust does not contract `a * b + c` into fused multiply-adds; a GPU compiler may, so the
//! kernel and the mirror agree to f32 rounding, not bit for bit (docs/NUMERICS.md, "Floating point on the GPU").

use super::layout::{self, BatchLimits, OscF32, Params, Span, StateF32};
use crate::grid::OscillatorGrid;
use crate::record::Record;
use crate::response::{RecordPeaks, ResponseError, ResponseOptions, excitation, rigid_peaks};

/// The kernel's `main` for every invocation of one dispatch: `states` holds the state at
/// `params.step0` on entry and at the chunk's end on return. Bindings in the shader's order.
pub fn dispatch(
    params: &Params,
    samples: &[f32],
    spans: &[Span],
    oscs: &[OscF32],
    states: &mut [StateF32],
) {
    for i in 0..params.n_osc as usize {
        main(i, params, samples, spans, oscs, states);
    }
}

/// One invocation, line for line the shader's `main` (`i` is its flattened invocation id).
fn main(
    i: usize,
    params: &Params,
    samples: &[f32],
    spans: &[Span],
    oscs: &[OscF32],
    states: &mut [StateF32],
) {
    let o = oscs[i];
    let span = spans[o.record as usize];
    let last = span.npts - 1;
    if params.step0 >= last {
        return;
    }
    let end = (params.step0 + params.nsteps).min(last);
    let mut s = states[i];
    let mut ak = samples[(span.offset + params.step0) as usize];
    let inv_ns = 1.0 / o.ns as f32;
    for k in params.step0..end {
        let ak1 = samples[(span.offset + k + 1) as usize];
        let mut a0 = ak;
        for j in 1..=o.ns {
            let a1 = if j == o.ns {
                ak1
            } else {
                ak + (ak1 - ak) * (j as f32 * inv_ns)
            };
            let du = o.a11m1 * s.u + o.a12 * s.v + o.b0u * a0 + o.b1u * a1;
            let dv = o.a21 * s.u + o.a22m1 * s.v + o.b0v * a0 + o.b1v * a1;
            s.u += du;
            s.v += dv;
            let at = -(o.two_xi_omega * s.v + o.omega2 * s.u);
            s.sd = s.sd.max(s.u.abs());
            s.sv = s.sv.max(s.v.abs());
            s.sa = s.sa.max(at.abs());
            a0 = a1;
        }
        ak = ak1;
    }
    states[i] = s;
}

/// Peaks for a batch the way the GPU backend computes them in f32: the same planning into
/// batches, the same chunked dispatches, the same scatter back to grid order.
pub fn compute(
    records: &[Record],
    grid: &OscillatorGrid,
    opts: &ResponseOptions,
    limits: &BatchLimits,
    steps_per_dispatch: u32,
) -> Result<Vec<RecordPeaks>, ResponseError> {
    super::require_sampled_peaks(opts)?;
    let mut out = rigid_filled(records, grid, opts.tail_s);
    for batch in layout::plan::<f32>(records, grid, opts.tail_s, opts.peaks, limits)? {
        let mut states = vec![StateF32::default(); batch.oscs.len()];
        let (_, _, row_len) = limits.dispatch_shape(batch.n_osc());
        for (step0, nsteps) in layout::chunks(
            batch.max_steps,
            layout::chunk_len(batch.n_osc(), batch.max_ns, steps_per_dispatch, None),
        ) {
            let params = Params {
                step0,
                nsteps,
                n_osc: batch.n_osc(),
                row_len,
            };
            dispatch(
                &params,
                &batch.samples,
                &batch.spans,
                &batch.oscs,
                &mut states,
            );
        }
        for (s, &(ri, gi)) in states.iter().zip(&batch.owners) {
            out[ri][gi] = s.peaks();
        }
    }
    Ok(out)
}

/// Per record, grid-ordered peaks with the rigid oscillators (T = 0, PGA) already filled in
/// on the host and the others zero, for the batches to overwrite.
pub(super) fn rigid_filled(
    records: &[Record],
    grid: &OscillatorGrid,
    tail_s: f64,
) -> Vec<RecordPeaks> {
    records
        .iter()
        .map(|r| {
            let rigid = rigid_peaks(&excitation(r, tail_s));
            grid.oscillators()
                .map(|o| {
                    if o.period_s == 0.0 {
                        rigid
                    } else {
                        Default::default()
                    }
                })
                .collect()
        })
        .collect()
}
