//! What crosses to the GPU for displacement histories (shaders/history.wgsl): the
//! `#[repr(C)]` structs and the packing of records and their oscillators into batches.
//! Shared by the wgpu backend and its plain-Rust mirror ([`super::history_mirror`]), so
//! both run on byte-identical inputs. Every struct has a twin in the shader; the unit tests
//! check sizes and member offsets against naga's layout.

use bytemuck::{Pod, Zeroable};

use super::layout::{BatchLimits, Span};
use crate::grid::Oscillator;
use crate::response::ResponseError;
use crate::response::coefficients::{self, Coefficients};

/// One record's excitation and the oscillators whose displacement histories are wanted
/// (for `rha`: the structure's modes at their periods and damping ratios).
#[derive(Debug, Clone, Copy)]
pub struct HistoryInput<'a> {
    pub accel_mps2: &'a [f64],
    pub dt_s: f64,
    pub oscillators: &'a [Oscillator],
}

macro_rules! history_structs {
    ($osc:ident, $state:ident, $f:ty) => {
        /// One oscillator's coefficients and where its history goes. Keep in sync with
        /// `struct Osc` in shaders/history.wgsl.
        #[repr(C)]
        #[derive(Debug, Clone, Copy, PartialEq, Default, Pod, Zeroable)]
        pub struct $osc {
            /// Index into the batch's spans.
            pub record: u32,
            /// Index in the history buffer of u at sample 0.
            pub out: u32,
            /// A − I, row-major (the increment form, docs/NUMERICS.md).
            pub a11m1: $f,
            pub a12: $f,
            pub a21: $f,
            pub a22m1: $f,
            pub b0u: $f,
            pub b0v: $f,
            pub b1u: $f,
            pub b1v: $f,
        }

        impl $osc {
            /// Rounds the f64 coefficients of the record's step to the kernel's precision.
            pub fn new(record: u32, out: u32, c: &Coefficients) -> Self {
                $osc {
                    record,
                    out,
                    a11m1: c.a_minus_i[0][0] as $f,
                    a12: c.a_minus_i[0][1] as $f,
                    a21: c.a_minus_i[1][0] as $f,
                    a22m1: c.a_minus_i[1][1] as $f,
                    b0u: c.b0[0] as $f,
                    b0v: c.b0[1] as $f,
                    b1u: c.b1[0] as $f,
                    b1v: c.b1[1] as $f,
                }
            }
        }

        /// One oscillator's state, kept between dispatches. Keep in sync with
        /// `struct State` in shaders/history.wgsl.
        #[repr(C)]
        #[derive(Debug, Clone, Copy, PartialEq, Default, Pod, Zeroable)]
        pub struct $state {
            pub u: $f,
            pub v: $f,
        }
    };
}

history_structs!(HistOscF32, HistStateF32, f32);
history_structs!(HistOscF64, HistStateF64, f64);

/// Ties a float type to its history structs.
pub trait HistReal: super::layout::Real + Into<f64> {
    type HistOsc: Pod + std::fmt::Debug;
    type HistState: Pod + Default + std::fmt::Debug;
    fn hist_osc(record: u32, out: u32, c: &Coefficients) -> Self::HistOsc;
}

impl HistReal for f32 {
    type HistOsc = HistOscF32;
    type HistState = HistStateF32;
    fn hist_osc(record: u32, out: u32, c: &Coefficients) -> HistOscF32 {
        HistOscF32::new(record, out, c)
    }
}

impl HistReal for f64 {
    type HistOsc = HistOscF64;
    type HistState = HistStateF64;
    fn hist_osc(record: u32, out: u32, c: &Coefficients) -> HistOscF64 {
        HistOscF64::new(record, out, c)
    }
}

/// One batch ready to upload, and where each history goes back.
#[derive(Debug, Clone)]
pub struct HistPacked<R: HistReal> {
    pub samples: Vec<R>,
    pub spans: Vec<Span>,
    pub oscs: Vec<R::HistOsc>,
    /// Elements of the history buffer (Σ npts over the batch's oscillators).
    pub history_len: usize,
    /// (input index, oscillator index, first history element, npts) per `oscs` entry.
    pub owners: Vec<(usize, usize, usize, usize)>,
    /// Largest number of steps of any record of the batch (npts − 1).
    pub max_steps: u32,
}

impl<R: HistReal> HistPacked<R> {
    fn new() -> Self {
        HistPacked {
            samples: Vec::new(),
            spans: Vec::new(),
            oscs: Vec::new(),
            history_len: 0,
            owners: Vec::new(),
            max_steps: 0,
        }
    }

    pub fn n_osc(&self) -> u32 {
        self.oscs.len() as u32
    }

    pub fn is_empty(&self) -> bool {
        self.oscs.is_empty()
    }
}

/// Splits `inputs` into batches that keep every binding (samples, oscillators, history)
/// within `limits` and the oscillator count within one 2-D dispatch. A record whose
/// histories do not fit one batch is spread over several, each carrying its samples.
/// Coefficients are built once per (record dt, oscillator).
pub fn plan<R: HistReal>(
    inputs: &[HistoryInput],
    limits: &BatchLimits,
) -> Result<Vec<HistPacked<R>>, ResponseError> {
    let elem = std::mem::size_of::<R>() as u64;
    let osc_bytes = std::mem::size_of::<R::HistOsc>() as u64;
    // Indices into the history buffer are u32 in the kernel.
    let max_history = (limits.max_binding_bytes / elem).min(u32::MAX as u64);
    let max_osc = limits
        .max_oscillators()
        .min(limits.max_binding_bytes / osc_bytes);
    let mut batches = Vec::new();
    let mut cur = HistPacked::<R>::new();
    for (ri, input) in inputs.iter().enumerate() {
        let npts = input.accel_mps2.len();
        if npts < 2 || input.oscillators.is_empty() {
            continue;
        }
        let npts64 = npts as u64;
        if npts64 * elem > limits.max_binding_bytes || npts64 > max_history {
            return Err(ResponseError::Unsupported(format!(
                "a record of {npts} samples does not fit one GPU storage binding of {} bytes; use the CPU backend",
                limits.max_binding_bytes
            )));
        }
        let mut span: Option<u32> = None;
        for (oi, &osc) in input.oscillators.iter().enumerate() {
            let fits = (cur.history_len as u64 + npts64) <= max_history
                && (cur.oscs.len() as u64) < max_osc
                && (cur.samples.len() as u64 + if span.is_some() { 0 } else { npts64 }) * elem
                    <= limits.max_binding_bytes;
            if !fits {
                batches.push(std::mem::replace(&mut cur, HistPacked::new()));
                span = None;
            }
            let record = *span.get_or_insert_with(|| {
                cur.spans.push(Span {
                    offset: cur.samples.len() as u32,
                    npts: npts as u32,
                });
                cur.samples
                    .extend(input.accel_mps2.iter().map(|&a| R::of(a)));
                cur.max_steps = cur.max_steps.max(npts as u32 - 1);
                (cur.spans.len() - 1) as u32
            });
            let c = coefficients::exact(osc, input.dt_s);
            cur.oscs
                .push(R::hist_osc(record, cur.history_len as u32, &c));
            cur.owners.push((ri, oi, cur.history_len, npts));
            cur.history_len += npts;
        }
    }
    if !cur.is_empty() {
        batches.push(cur);
    }
    Ok(batches)
}

/// The histories of a batch's history buffer, handed to `out[input][oscillator]`.
pub fn scatter<R: HistReal>(
    history: &[R],
    owners: &[(usize, usize, usize, usize)],
    out: &mut [Vec<Vec<f64>>],
) {
    for &(ri, oi, first, npts) in owners {
        out[ri][oi] = history[first..first + npts]
            .iter()
            .map(|&x| x.into())
            .collect();
    }
}

/// Empty histories shaped like `inputs`, for the batches to fill: a record of fewer than
/// two samples keeps zeros (it has no step).
pub fn empty_histories(inputs: &[HistoryInput]) -> Vec<Vec<Vec<f64>>> {
    inputs
        .iter()
        .map(|i| vec![vec![0.0; i.accel_mps2.len()]; i.oscillators.len()])
        .collect()
}
