//! A plain-Rust mirror of the history kernel (shaders/history.wgsl): same names, same
//! loop, same operation order, same structs and packing ([`super::history_layout`]). Keep
//! in sync with the kernel line for line. It needs no adapter, so the kernel's arithmetic
//! is checked against the f64 recurrence on every machine, and the kernel against it
//! wherever an adapter exists (to f32 rounding: a GPU compiler may fuse multiply-adds).

use super::history_layout::{self, HistOscF32, HistStateF32, HistoryInput};
use super::layout::{self, BatchLimits, Params, Span};
use crate::response::ResponseError;

/// The kernel's `main` for every invocation of one dispatch. Bindings in the shader's
/// order.
pub fn dispatch(
    params: &Params,
    samples: &[f32],
    spans: &[Span],
    oscs: &[HistOscF32],
    states: &mut [HistStateF32],
    history: &mut [f32],
) {
    for i in 0..params.n_osc as usize {
        main(i, params, samples, spans, oscs, states, history);
    }
}

/// One invocation, line for line the shader's `main`.
fn main(
    i: usize,
    params: &Params,
    samples: &[f32],
    spans: &[Span],
    oscs: &[HistOscF32],
    states: &mut [HistStateF32],
    history: &mut [f32],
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
    for k in params.step0..end {
        let ak1 = samples[(span.offset + k + 1) as usize];
        let du = o.a11m1 * s.u + o.a12 * s.v + o.b0u * ak + o.b1u * ak1;
        let dv = o.a21 * s.u + o.a22m1 * s.v + o.b0v * ak + o.b1v * ak1;
        s.u += du;
        s.v += dv;
        history[(o.out + k + 1) as usize] = s.u;
        ak = ak1;
    }
    states[i] = s;
}

/// Histories the way the GPU backend computes them in f32: the same batches, the same
/// chunked dispatches, the same scatter; `[input][oscillator][sample]`, m.
pub fn histories(
    inputs: &[HistoryInput],
    limits: &BatchLimits,
    steps_per_dispatch: u32,
) -> Result<Vec<Vec<Vec<f64>>>, ResponseError> {
    let mut out = history_layout::empty_histories(inputs);
    for batch in history_layout::plan::<f32>(inputs, limits)? {
        let mut states = vec![HistStateF32::default(); batch.oscs.len()];
        let mut history = vec![0.0f32; batch.history_len];
        let (_, _, row_len) = limits.dispatch_shape(batch.n_osc());
        for (step0, nsteps) in layout::chunks(
            batch.max_steps,
            layout::chunk_len(batch.n_osc(), 1, steps_per_dispatch, None),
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
                &mut history,
            );
        }
        history_layout::scatter(&history, &batch.owners, &mut out);
    }
    Ok(out)
}
