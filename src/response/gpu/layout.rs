//! What crosses to the GPU: the `#[repr(C)]` structs the kernel reads and writes, and the
//! packing of a batch of records into them. Shared by the wgpu backend and its plain-Rust
//! mirror ([`super::mirror`]), so both run on byte-identical inputs.
//!
//! Every struct here has a twin in `shaders/oscillator.wgsl`; the unit tests check each
//! size and member offset against naga's layout of the shader, so a change on one side
//! alone fails `cargo test` on a machine with no GPU.

use std::borrow::Cow;
use std::collections::HashMap;

use bytemuck::{Pod, Zeroable};

use crate::grid::OscillatorGrid;
use crate::record::Record;
use crate::response::coefficients::{self, Coefficients};
use crate::response::{PeakMode, Peaks, ResponseError, excitation};

/// Per-dispatch uniform. Keep in sync with `struct Params` in shaders/oscillator.wgsl.
#[repr(C)]
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Pod, Zeroable)]
pub struct Params {
    /// First time step of the chunk.
    pub step0: u32,
    /// Steps in the chunk (at most).
    pub nsteps: u32,
    /// Oscillators in the batch.
    pub n_osc: u32,
    /// Invocations per row of the 2-D dispatch.
    pub row_len: u32,
}

/// One record's excitation in the packed samples. Keep in sync with `struct Span` in
/// shaders/oscillator.wgsl.
#[repr(C)]
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Pod, Zeroable)]
pub struct Span {
    /// Index of the record's first sample in the batch's samples buffer.
    pub offset: u32,
    /// Samples, tail included.
    pub npts: u32,
}

/// Defines the per-precision twins of `struct Osc` and `struct State` from one list of
/// members, so the f32 and f64 layouts cannot drift apart.
macro_rules! precision_structs {
    ($osc:ident, $state:ident, $f:ty) => {
        /// One oscillator's coefficients. Keep in sync with `struct Osc` in
        /// shaders/oscillator.wgsl (`ns` beside `record` keeps the floats 8-byte aligned
        /// for f64).
        #[repr(C)]
        #[derive(Debug, Clone, Copy, PartialEq, Default, Pod, Zeroable)]
        pub struct $osc {
            /// Index into the batch's spans.
            pub record: u32,
            /// Sub-steps per record step (`--peaks peer`: PEER's ns; else 1); the
            /// coefficients are those of the sub-step dt/ns.
            pub ns: u32,
            /// A − I, row-major (the increment form, docs/NUMERICS.md).
            pub a11m1: $f,
            pub a12: $f,
            pub a21: $f,
            pub a22m1: $f,
            pub b0u: $f,
            pub b0v: $f,
            pub b1u: $f,
            pub b1v: $f,
            pub two_xi_omega: $f,
            pub omega2: $f,
        }

        impl $osc {
            /// Rounds the f64 coefficients (of the sub-step dt/ns) to the kernel's
            /// precision (A − I is already accurate in f64; rounding it keeps its relative
            /// accuracy).
            pub fn new(record: u32, ns: u32, c: &Coefficients) -> Self {
                $osc {
                    record,
                    ns,
                    a11m1: c.a_minus_i[0][0] as $f,
                    a12: c.a_minus_i[0][1] as $f,
                    a21: c.a_minus_i[1][0] as $f,
                    a22m1: c.a_minus_i[1][1] as $f,
                    b0u: c.b0[0] as $f,
                    b0v: c.b0[1] as $f,
                    b1u: c.b1[0] as $f,
                    b1v: c.b1[1] as $f,
                    two_xi_omega: c.two_xi_omega as $f,
                    omega2: c.omega2 as $f,
                }
            }
        }

        /// State and running peaks of one oscillator, kept between dispatches. Keep in
        /// sync with `struct State` in shaders/oscillator.wgsl.
        #[repr(C)]
        #[derive(Debug, Clone, Copy, PartialEq, Default, Pod, Zeroable)]
        pub struct $state {
            pub u: $f,
            pub v: $f,
            pub sd: $f,
            pub sv: $f,
            pub sa: $f,
        }

        impl $state {
            pub fn peaks(&self) -> Peaks {
                Peaks {
                    sd_m: self.sd as f64,
                    sv_mps: self.sv as f64,
                    sa_mps2: self.sa as f64,
                }
            }
        }
    };
}

precision_structs!(OscF32, StateF32, f32);
precision_structs!(OscF64, StateF64, f64);

/// The element type of a kernel: ties a float type to its `Osc`/`State` structs and to the
/// text that specializes the shader.
pub trait Real: Pod + Default + std::fmt::Debug {
    type Osc: Pod + std::fmt::Debug;
    type State: Pod + Default + std::fmt::Debug;
    /// The WGSL type name substituted for `{{FLOAT}}`.
    const WGSL: &'static str;
    fn of(x: f64) -> Self;
    fn osc(record: u32, ns: u32, c: &Coefficients) -> Self::Osc;
    fn peaks(s: &Self::State) -> Peaks;
}

impl Real for f32 {
    type Osc = OscF32;
    type State = StateF32;
    const WGSL: &'static str = "f32";
    fn of(x: f64) -> Self {
        x as f32
    }
    fn osc(record: u32, ns: u32, c: &Coefficients) -> OscF32 {
        OscF32::new(record, ns, c)
    }
    fn peaks(s: &StateF32) -> Peaks {
        s.peaks()
    }
}

impl Real for f64 {
    type Osc = OscF64;
    type State = StateF64;
    const WGSL: &'static str = "f64";
    fn of(x: f64) -> Self {
        x
    }
    fn osc(record: u32, ns: u32, c: &Coefficients) -> OscF64 {
        OscF64::new(record, ns, c)
    }
    fn peaks(s: &StateF64) -> Peaks {
        s.peaks()
    }
}

/// Bounds on one batch, from the adapter's limits (or smaller, in tests).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct BatchLimits {
    /// Largest storage binding, bytes: min(max_storage_buffer_binding_size, max_buffer_size).
    pub max_binding_bytes: u64,
    /// max_compute_workgroups_per_dimension.
    pub max_workgroups_per_dim: u32,
    /// Invocations per workgroup ([`super::WORKGROUP_SIZE`]).
    pub workgroup_size: u32,
}

impl BatchLimits {
    /// Oscillators one 2-D dispatch can cover.
    pub fn max_oscillators(&self) -> u64 {
        let d = self.max_workgroups_per_dim as u64;
        d * d * self.workgroup_size as u64
    }

    /// Workgroups (x, y) and the invocations per row for `n_osc` oscillators: as wide as
    /// the limit allows, then as many rows as needed.
    pub fn dispatch_shape(&self, n_osc: u32) -> (u32, u32, u32) {
        let groups = n_osc.div_ceil(self.workgroup_size).max(1);
        let x = groups.min(self.max_workgroups_per_dim);
        let y = groups.div_ceil(x);
        (x, y, x * self.workgroup_size)
    }
}

/// One batch ready to upload: every buffer the kernel binds, and where each oscillator's
/// peaks go.
#[derive(Debug, Clone)]
pub struct Packed<R: Real> {
    pub samples: Vec<R>,
    pub spans: Vec<Span>,
    pub oscs: Vec<R::Osc>,
    /// (record index in the caller's slice, oscillator index in the grid) per `oscs` entry.
    pub owners: Vec<(usize, usize)>,
    /// Largest number of steps of any record of the batch (npts − 1).
    pub max_steps: u32,
    /// Largest sub-step count of any oscillator of the batch (sizes the dispatch chunks).
    pub max_ns: u32,
}

impl<R: Real> Packed<R> {
    fn new() -> Self {
        Packed {
            samples: Vec::new(),
            spans: Vec::new(),
            oscs: Vec::new(),
            owners: Vec::new(),
            max_steps: 0,
            max_ns: 1,
        }
    }

    pub fn n_osc(&self) -> u32 {
        self.oscs.len() as u32
    }
}

/// Per oscillator of `dynamic` (grid indices), its sub-step count under `mode` at step
/// `dt_s` and the exact coefficients for that sub-step: what both planners (components and
/// pairs) upload, built once per distinct dt.
pub(super) fn substep_coefficients(
    grid: &OscillatorGrid,
    dynamic: &[usize],
    dt_s: f64,
    mode: PeakMode,
) -> Vec<(u32, Coefficients)> {
    dynamic
        .iter()
        .map(|&i| {
            let o = grid.oscillator(i);
            let ns = mode.substeps(o.period_s, dt_s);
            (ns, coefficients::exact(o, dt_s / ns as f64))
        })
        .collect()
}

/// Splits a batch of records into GPU batches that respect `limits`, packing every record's
/// excitation (record plus `tail_s` of zeros, [`excitation`]) into one samples array per
/// batch. Rigid oscillators (T = 0) are left out: they need no integration (see
/// [`crate::response::rigid_peaks`]). A record whose oscillators do not fit one batch is
/// spread over several, each carrying its samples. Each oscillator gets its sub-step
/// count for `mode` ([`PeakMode::substeps`]; the kernel reads `samples` and `peer` only)
/// and the coefficients of its sub-step.
pub fn plan<R: Real>(
    records: &[Record],
    grid: &OscillatorGrid,
    tail_s: f64,
    mode: PeakMode,
    limits: &BatchLimits,
) -> Result<Vec<Packed<R>>, ResponseError> {
    let dynamic: Vec<usize> = (0..grid.len())
        .filter(|&i| grid.oscillator(i).period_s > 0.0)
        .collect();
    if dynamic.is_empty() {
        return Ok(Vec::new());
    }
    let elem = std::mem::size_of::<R>() as u64;
    let osc_bytes = std::mem::size_of::<R::Osc>() as u64;
    let state_bytes = std::mem::size_of::<R::State>() as u64;
    let span_bytes = std::mem::size_of::<Span>() as u64;
    let max_osc_per_batch = (limits.max_binding_bytes / osc_bytes.max(state_bytes))
        .min(limits.max_oscillators())
        .min(u32::MAX as u64)
        .max(1);
    // Records sharing a time step share coefficients (a set of records from one database
    // usually has two or three distinct steps).
    let mut by_dt: HashMap<u64, Vec<(u32, Coefficients)>> = HashMap::new();

    let mut batches = Vec::new();
    let mut cur = Packed::<R>::new();
    for (ri, record) in records.iter().enumerate() {
        let accel: Cow<'_, [f64]> = excitation(record, tail_s);
        let n = accel.len() as u64;
        let fits_alone = n * elem <= limits.max_binding_bytes && n <= u32::MAX as u64;
        if !fits_alone {
            return Err(ResponseError::Unsupported(format!(
                "record {} has {n} samples ({} bytes at this precision): more than the GPU's \
                 largest storage binding ({} bytes); use the CPU backend",
                record.id,
                n * elem,
                limits.max_binding_bytes
            )));
        }
        let coeffs = by_dt
            .entry(record.dt_s.to_bits())
            .or_insert_with(|| substep_coefficients(grid, &dynamic, record.dt_s, mode));
        let mut next = 0; // next of `dynamic` to place
        while next < dynamic.len() {
            let samples_fit = (cur.samples.len() as u64 + n) * elem <= limits.max_binding_bytes
                && cur.samples.len() as u64 + n <= u32::MAX as u64
                && (cur.spans.len() as u64 + 1) * span_bytes <= limits.max_binding_bytes;
            let room = max_osc_per_batch - cur.oscs.len() as u64;
            if !samples_fit || room == 0 {
                batches.push(std::mem::replace(&mut cur, Packed::new()));
                continue;
            }
            let take = (room as usize).min(dynamic.len() - next);
            let span = cur.spans.len() as u32;
            cur.spans.push(Span {
                offset: cur.samples.len() as u32,
                npts: n as u32,
            });
            cur.samples.extend(accel.iter().map(|&a| R::of(a)));
            cur.max_steps = cur.max_steps.max((n - 1) as u32);
            for j in next..next + take {
                let (ns, c) = &coeffs[j];
                cur.max_ns = cur.max_ns.max(*ns);
                cur.oscs.push(R::osc(span, *ns, c));
                cur.owners.push((ri, dynamic[j]));
            }
            next += take;
        }
    }
    if !cur.oscs.is_empty() {
        batches.push(cur);
    }
    Ok(batches)
}

/// Oscillator-steps one dispatch may do, whatever `steps_per_dispatch` says. A batch as
/// large as a 128 MiB binding allows (2.8 million f32 oscillators) at 4096 steps would be
/// 1.1e10 oscillator-steps, about a second on a 1e10/s integrated GPU: too close to the 2 s
/// Windows watchdog. 2^28 ≈ 2.7e8 is some 30 ms there.
pub const MAX_OSC_STEPS_PER_DISPATCH: u64 = 1 << 28;

/// Chunk length for a batch of `n_osc` oscillators of at most `max_ns` sub-steps per step:
/// `steps_per_dispatch`, or fewer steps where the batch is so wide (or so sub-stepped)
/// that [`MAX_OSC_STEPS_PER_DISPATCH`], counted in sub-steps, binds, or where `loop_limit`
/// does: on a software adapter, the loop-header passes one invocation may make
/// ([`super::pairs_layout::SOFTWARE_LOOP_ITERATIONS`]; llvmpipe silently ends the loops
/// past it). The kernel's record step passes its loop headers 2 + ns times (the step and
/// its sub-step loop with the exit), counted as ns + 4 for margin: at PEER's ns = 20
/// (T = 0.01 s, dt = 0.02 s) 4096 steps would pass 90 112 times, and the state carried into
/// the next chunk would be a step ~3000's, not step 4096's (measured: SV 35 % off).
pub fn chunk_len(n_osc: u32, max_ns: u32, steps_per_dispatch: u32, loop_limit: Option<u64>) -> u32 {
    let ns = max_ns.max(1) as u64;
    let per_step = n_osc.max(1) as u64 * ns;
    let by_budget = (MAX_OSC_STEPS_PER_DISPATCH / per_step).max(1);
    let mut len = (steps_per_dispatch as u64).min(by_budget);
    if let Some(limit) = loop_limit {
        // 64 passes spare for the chunk's own exit and what else the compiler loops over.
        len = len.min(limit.saturating_sub(64) / (ns + 4));
    }
    len.max(1) as u32
}

/// Chunks of the time loop: (step0, nsteps) pairs covering steps 0 .. max_steps, each at
/// most `steps_per_dispatch` long (so step0 + nsteps never overflows in the kernel).
pub fn chunks(max_steps: u32, steps_per_dispatch: u32) -> impl Iterator<Item = (u32, u32)> {
    let len = steps_per_dispatch.max(1);
    (0..max_steps.div_ceil(len)).map(move |c| {
        let step0 = c * len;
        (step0, len.min(max_steps - step0))
    })
}
