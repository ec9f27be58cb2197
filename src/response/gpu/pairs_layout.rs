//! What crosses to the GPU for horizontal pairs: the `#[repr(C)]` structs the pair kernel
//! (shaders/pairs.wgsl) reads and writes, and the packing of a batch of pairs into them.
//! Shared by the wgpu backend and its plain-Rust mirror ([`super::pairs_mirror`]), so both
//! run on byte-identical inputs.
//!
//! Every struct here has a twin in shaders/pairs.wgsl; the unit tests check each size and
//! member offset against naga's layout of the shader.

use std::collections::HashMap;

use bytemuck::{Pod, Zeroable};

use super::layout::{BatchLimits, MAX_OSC_STEPS_PER_DISPATCH, Real, substep_coefficients};
use crate::grid::OscillatorGrid;
use crate::response::coefficients::Coefficients;
use crate::response::pairs::{Angles, PairInput};
use crate::response::{PeakMode, ResponseError, tail_samples};

/// Per-dispatch uniform. Keep in sync with `struct Params` in shaders/pairs.wgsl.
#[repr(C)]
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Pod, Zeroable)]
pub struct PairParams {
    /// First record step of the chunk.
    pub step0: u32,
    /// Record steps in the chunk (at most).
    pub nsteps: u32,
    /// Oscillators in the batch.
    pub n_osc: u32,
    /// Invocations per row of the 2-D dispatch.
    pub row_len: u32,
    /// Rotation angles.
    pub n_angles: u32,
    /// 1: skip the angle loop where no peak can grow; 0: every angle at every step.
    pub shortcut: u32,
    pub pad0: u32,
    pub pad1: u32,
}

/// One pair's excitation in the packed samples: h1 and h2 interleaved from `offset`.
/// Keep in sync with `struct Span` in shaders/pairs.wgsl.
#[repr(C)]
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Pod, Zeroable)]
pub struct PairSpan {
    /// Index of h1's first sample in the batch's samples buffer.
    pub offset: u32,
    /// Samples per component, tail included.
    pub npts: u32,
}

/// `SKIP_SLACK` of shaders/pairs.wgsl in f32: 1 + 64ε (ε = 2^-24, the unit roundoff),
/// above the ≈ 1 + 10ε that the roundings of r², min_peak² and u_θ can add (see
/// `read_peaks` there). A power-of-two sum, exact in f32.
pub const SKIP_SLACK_F32: f32 = 1.0 + 64.0 / (1u64 << 24) as f32;
/// The same in f64: 1 + 64·2^-53.
pub const SKIP_SLACK_F64: f64 = 1.0 + 64.0 / (1u64 << 53) as f64;
/// `SKIP_FLOOR` of shaders/pairs.wgsl: below a smallest peak of 2^-40 m (9.1e-13 m) no
/// step is skipped, so squares that flush to zero or lose relative accuracy never skip one.
pub const SKIP_FLOOR_M: f64 = 1.0 / (1u64 << 40) as f64;

/// Defines the per-precision twins of `struct Osc` and `struct State` from one list of
/// members, so the f32 and f64 layouts cannot drift apart.
macro_rules! pair_structs {
    ($osc:ident, $state:ident, $f:ty) => {
        /// One oscillator of a pair: its coefficients for the sub-step h = dt/ns. Keep in
        /// sync with `struct Osc` in shaders/pairs.wgsl.
        #[repr(C)]
        #[derive(Debug, Clone, Copy, PartialEq, Default, Pod, Zeroable)]
        pub struct $osc {
            /// Index into the batch's spans.
            pub pair: u32,
            /// Sub-steps per record step.
            pub ns: u32,
            /// A − I for h, row-major (the increment form, docs/NUMERICS.md).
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
            /// Rounds the f64 coefficients (for the sub-step) to the kernel's precision.
            pub fn new(pair: u32, ns: u32, c: &Coefficients) -> Self {
                $osc {
                    pair,
                    ns,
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

        /// Both components' state and the smallest running peak over angles, kept between
        /// dispatches. Keep in sync with `struct State` in shaders/pairs.wgsl.
        #[repr(C)]
        #[derive(Debug, Clone, Copy, PartialEq, Default, Pod, Zeroable)]
        pub struct $state {
            pub u1: $f,
            pub v1: $f,
            pub u2: $f,
            pub v2: $f,
            pub min_peak: $f,
        }
    };
}

pair_structs!(PairOscF32, PairStateF32, f32);
pair_structs!(PairOscF64, PairStateF64, f64);

/// The pair kernel's types for a precision (on top of [`Real`], the component kernel's).
pub trait PairReal: Real + Into<f64> {
    type PairOsc: Pod + std::fmt::Debug;
    type PairState: Pod + Default + std::fmt::Debug;
    /// `{{SKIP_SLACK}}` as a WGSL literal that rounds to the slack in this precision.
    fn skip_slack_wgsl() -> String;
    fn pair_osc(pair: u32, ns: u32, c: &Coefficients) -> Self::PairOsc;
}

impl PairReal for f32 {
    type PairOsc = PairOscF32;
    type PairState = PairStateF32;
    fn skip_slack_wgsl() -> String {
        // Shortest round-trip digits: parsed as an abstract float and rounded to f32 they
        // give SKIP_SLACK_F32 back (checked in the tests).
        format!("{SKIP_SLACK_F32:?}")
    }
    fn pair_osc(pair: u32, ns: u32, c: &Coefficients) -> PairOscF32 {
        PairOscF32::new(pair, ns, c)
    }
}

impl PairReal for f64 {
    type PairOsc = PairOscF64;
    type PairState = PairStateF64;
    fn skip_slack_wgsl() -> String {
        format!("{SKIP_SLACK_F64:?}")
    }
    fn pair_osc(pair: u32, ns: u32, c: &Coefficients) -> PairOscF64 {
        PairOscF64::new(pair, ns, c)
    }
}

/// One batch of pairs ready to upload: every buffer the pair kernel binds (the state and
/// peaks buffers start zeroed: from rest), and where each oscillator's peaks go.
#[derive(Debug, Clone)]
pub struct PairPacked<R: PairReal> {
    pub samples: Vec<R>,
    pub spans: Vec<PairSpan>,
    pub oscs: Vec<R::PairOsc>,
    /// (pair index in the caller's slice, oscillator index in the grid) per `oscs` entry.
    pub owners: Vec<(usize, usize)>,
    /// Largest number of record steps of any pair of the batch (npts − 1).
    pub max_steps: u32,
    /// Largest sub-step count of any oscillator of the batch.
    pub max_ns: u32,
}

impl<R: PairReal> PairPacked<R> {
    fn new() -> Self {
        PairPacked {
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

/// cos θ_a, sin θ_a interleaved, computed in f64 and rounded: binding 4 of the kernel.
pub fn cos_sin_table<R: PairReal>(angles: Angles) -> Vec<R> {
    angles
        .cos_sin()
        .into_iter()
        .flat_map(|(c, s)| [R::of(c), R::of(s)])
        .collect()
}

/// Samples per component the kernel integrates over: the pair, then the tail's zeros.
pub fn excitation_len(pair: &PairInput, tail_s: f64) -> usize {
    pair.npts() + tail_samples(pair.dt_s, tail_s)
}

/// Splits the pairs into GPU batches that respect `limits`, packing both components of
/// every pair (interleaved, then the zero tail) into one samples array per batch. Left out:
/// rigid oscillators (T = 0, computed on the host), pairs `skip` marks (those that failed
/// [`check_pair`]) and pairs of fewer than two samples (no step: their peaks stay zero). A
/// pair whose oscillators do not fit one batch is spread over several, each carrying its
/// samples.
pub fn plan<R: PairReal>(
    pairs: &[PairInput],
    skip: &[bool],
    grid: &OscillatorGrid,
    tail_s: f64,
    peaks: PeakMode,
    angles: Angles,
    limits: &BatchLimits,
) -> Result<Vec<PairPacked<R>>, ResponseError> {
    let dynamic: Vec<usize> = (0..grid.len())
        .filter(|&i| grid.oscillator(i).period_s > 0.0)
        .collect();
    if dynamic.is_empty() {
        return Ok(Vec::new());
    }
    let elem = std::mem::size_of::<R>() as u64;
    let n_angles = angles.n as u64;
    let table_bytes = 2 * n_angles * elem;
    if n_angles == 0 || table_bytes > limits.max_binding_bytes {
        return Err(ResponseError::Unsupported(format!(
            "{} rotation angles: the GPU needs 1 to {} (its largest storage binding is {} \
             bytes); give fewer --angles or use the CPU backend",
            angles.n,
            limits.max_binding_bytes / (2 * elem),
            limits.max_binding_bytes
        )));
    }
    let osc_bytes = std::mem::size_of::<R::PairOsc>() as u64;
    let state_bytes = std::mem::size_of::<R::PairState>() as u64;
    let span_bytes = std::mem::size_of::<PairSpan>() as u64;
    // Every buffer within one binding; the peaks index a·n_osc + i within u32.
    let max_osc_per_batch = (limits.max_binding_bytes / osc_bytes.max(state_bytes))
        .min(limits.max_binding_bytes / (n_angles * elem))
        .min(u32::MAX as u64 / n_angles)
        .min(limits.max_oscillators())
        .max(1);
    // Pairs sharing a time step share coefficients and sub-step counts.
    let mut by_dt: HashMap<u64, Vec<(u32, Coefficients)>> = HashMap::new();

    let mut batches = Vec::new();
    let mut cur = PairPacked::<R>::new();
    for (pi, pair) in pairs.iter().enumerate() {
        if skip[pi] || pair.npts() < 2 {
            continue;
        }
        let n = excitation_len(pair, tail_s) as u64;
        let words = 2 * n;
        if words * elem > limits.max_binding_bytes || words > u32::MAX as u64 {
            return Err(ResponseError::Unsupported(format!(
                "pair {} has 2 × {n} samples ({} bytes at this precision): more than the \
                 GPU's largest storage binding ({} bytes); use the CPU backend",
                pair.id,
                words * elem,
                limits.max_binding_bytes
            )));
        }
        let coeffs = by_dt
            .entry(pair.dt_s.to_bits())
            .or_insert_with(|| substep_coefficients(grid, &dynamic, pair.dt_s, peaks));
        let mut next = 0; // next of `dynamic` to place
        while next < dynamic.len() {
            let samples_fit = (cur.samples.len() as u64 + words) * elem <= limits.max_binding_bytes
                && cur.samples.len() as u64 + words <= u32::MAX as u64
                && (cur.spans.len() as u64 + 1) * span_bytes <= limits.max_binding_bytes;
            let room = max_osc_per_batch - cur.oscs.len() as u64;
            if !samples_fit || room == 0 {
                batches.push(std::mem::replace(&mut cur, PairPacked::new()));
                continue;
            }
            let take = (room as usize).min(dynamic.len() - next);
            let span = cur.spans.len() as u32;
            cur.spans.push(PairSpan {
                offset: cur.samples.len() as u32,
                npts: n as u32,
            });
            let h1 = pair.h1_mps2.iter().chain(std::iter::repeat(&0.0));
            let h2 = pair.h2_mps2.iter().chain(std::iter::repeat(&0.0));
            for (&a1, &a2) in h1.zip(h2).take(n as usize) {
                cur.samples.push(R::of(a1));
                cur.samples.push(R::of(a2));
            }
            cur.max_steps = cur.max_steps.max((n - 1) as u32);
            for j in next..next + take {
                let (ns, c) = &coeffs[j];
                cur.oscs.push(R::pair_osc(span, *ns, c));
                cur.owners.push((pi, dynamic[j]));
                cur.max_ns = cur.max_ns.max(*ns);
            }
            next += take;
        }
    }
    if !cur.oscs.is_empty() {
        batches.push(cur);
    }
    Ok(batches)
}

/// Loop iterations Mesa's llvmpipe/lavapipe lets one shader invocation run, all its loops
/// together, before it silently ends them (`LP_MAX_TGSI_LOOP_ITERATIONS`, gallivm's
/// lp_bld_limits.h: "Maximum iterations before loop termination, shared between every loop
/// in a TGSI shader"). It counts every pass through a loop's header, the one that exits
/// included, and the loops the compiler adds (a `return` inside loops becomes one more):
/// the pair kernel's record step costs 2 + ns·(n_angles + 2) of them (the step and its
/// sub-step loop's exit; per sub-step, the sub-step and the angle loop with its exit), so
/// at 180 angles one invocation ends its loops after 356 record steps (seen on lavapipe:
/// right to 355 steps, wrong from 357; with an early return in `read_peaks`, from 355). On
/// a software adapter the chunks are cut to stay below it ([`chunk_len`]), counting
/// 4 + ns·(n_angles + 4) a step for margin. Hardware GPUs have no such limit.
pub const SOFTWARE_LOOP_ITERATIONS: u64 = 65_535;

/// Loop-header passes [`chunk_len`] leaves unused below a loop limit.
const LOOP_SPARE: u64 = 64;

/// Record steps one dispatch of a pair batch may advance: `steps_per_dispatch`, or fewer
/// where [`MAX_OSC_STEPS_PER_DISPATCH`] binds (a pair oscillator's record step costs two
/// oscillators' sub-steps, `max_ns` of them; the angle loop, rare after the first peaks,
/// is not counted), or where `loop_limit` binds: a record step passes loop headers
/// 2 + max_ns·(n_angles + 2) times, counted as 4 + max_ns·(n_angles + 4) for margin
/// ([`SOFTWARE_LOOP_ITERATIONS`]). An error when not even one step fits the loop limit.
pub fn chunk_len(
    n_osc: u32,
    max_ns: u32,
    n_angles: u32,
    steps_per_dispatch: u32,
    loop_limit: Option<u64>,
) -> Result<u32, ResponseError> {
    let ns = max_ns.max(1) as u64;
    let work = (n_osc.max(1) as u64) * 2 * ns;
    let by_budget = (MAX_OSC_STEPS_PER_DISPATCH / work).max(1);
    let mut len = (steps_per_dispatch as u64).min(by_budget).max(1);
    if let Some(limit) = loop_limit {
        let per_step = 4 + ns * (n_angles as u64 + 4);
        // Spare for the chunk loop's own exit and whatever else the compiler loops over.
        let by_loops = limit.saturating_sub(LOOP_SPARE) / per_step;
        if by_loops == 0 {
            return Err(ResponseError::Unsupported(format!(
                "{max_ns} sub-steps per record step × {n_angles} angles need {per_step} loop iterations per step, more than this software adapter runs in one shader invocation ({limit}); use the CPU backend, fewer --angles or --peaks samples"
            )));
        }
        len = len.min(by_loops);
    }
    Ok(len as u32)
}
