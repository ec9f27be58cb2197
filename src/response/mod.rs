//! Peak oscillator responses: the integrators and the backends that run them.
//!
//! - [`coefficients`]: the exact recurrence's coefficients, one place for every backend.
//! - [`reference`]: slow, serial, obviously correct f64 (the root of trust).
//! - [`cpu`]: the fast CPU backend (rayon across records and oscillators, many oscillators
//!   per inner loop so the compiler vectorizes across them).
//! - [`gpu`]: the wgpu backend (one WGSL kernel, f32 or f64) and its plain-Rust mirror.
//! - [`newmark`]: the textbook's Newmark methods, sub-stepped.
//! - [`select`]: which backend runs (`auto`, `gpu`, `cpu`), and `auto`'s fallback from the
//!   GPU to the CPU mid-run.
//! - [`compare`]: whether two sets of peaks agree within a tolerance, and where not.
//! - [`within_step`]: the exact motion inside a step and its continuous-time extrema
//!   (`--peaks exact`).

/// `name()`, `Display` and a trimmed, case-insensitive `FromStr` for an enum of options,
/// from one list: a variant's first name is the one printed, any others are accepted too.
/// The parse error names the value given and lists the choices.
macro_rules! named_options {
    ($ty:ident, $what:literal, $($variant:ident => $name:literal $(| $alias:literal)*),+ $(,)?) => {
        impl $ty {
            pub fn name(self) -> &'static str {
                match self {
                    $($ty::$variant => $name),+
                }
            }
        }

        impl std::fmt::Display for $ty {
            fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
                f.write_str(self.name())
            }
        }

        impl std::str::FromStr for $ty {
            type Err = String;
            fn from_str(s: &str) -> Result<Self, Self::Err> {
                match s.trim().to_ascii_lowercase().as_str() {
                    $($name $(| $alias)* => Ok($ty::$variant),)+
                    other => Err(format!(
                        "unknown {} '{other}': use {}",
                        $what,
                        $crate::response::one_of(&[$($name),+])
                    )),
                }
            }
        }
    };
}
pub(crate) use named_options;

/// "a", "a or b", "a, b or c".
pub(crate) fn one_of(names: &[&str]) -> String {
    match names {
        [] => String::new(),
        [one] => one.to_string(),
        [init @ .., last] => format!("{} or {last}", init.join(", ")),
    }
}

pub mod coefficients;
pub mod compare;
pub mod cpu;
pub mod gpu;
pub mod newmark;
pub mod pairs;
pub mod peak_mode;
pub mod pipeline;
pub mod reference;
pub mod select;
pub mod within_step;

pub use peak_mode::PeakMode;
pub use select::{AutoBackend, BackendChoice, Computed, Fallback, SelectError};

use crate::grid::OscillatorGrid;
use crate::record::Record;

/// Peaks of one oscillator over the record (and the tail, if asked for).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Peaks {
    /// max |u|, relative displacement, m.
    pub sd_m: f64,
    /// max |u'|, relative velocity, m/s.
    pub sv_mps: f64,
    /// max |u'' + a_g|, absolute acceleration, m/s².
    pub sa_mps2: f64,
}

/// Integration method (`--method`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Method {
    /// Exact piecewise-linear recurrence (Nigam & Jennings 1969).
    #[default]
    Exact,
    /// Newmark average acceleration (γ = 1/2, β = 1/4), unconditionally stable.
    NewmarkAverage,
    /// Newmark linear acceleration (γ = 1/2, β = 1/6), stable for h/T < √3/π ≈ 0.551.
    NewmarkLinear,
}

named_options!(Method, "method",
    Exact => "exact",
    NewmarkAverage => "newmark-average",
    NewmarkLinear => "newmark-linear",
);

/// Sub-steps per record step for the Newmark methods (`--substeps`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Substeps {
    /// [`newmark::auto_substeps`]: h ≤ T/100 and h ≤ dt/4.
    #[default]
    Auto,
    Fixed(u32),
}

/// How to integrate: everything that changes results besides the grid.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct ResponseOptions {
    pub method: Method,
    /// Free-vibration tail (zero input) appended after the record, s. 0: none (PEER's
    /// convention: peaks over the record length only).
    pub tail_s: f64,
    pub substeps: Substeps,
    /// Where peaks are read ([`PeakMode`]).
    pub peaks: PeakMode,
}

/// Errors a backend can raise for a whole batch or one record.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum ResponseError {
    #[error("{0}")]
    Unsupported(String),
    #[error("{0}")]
    Unstable(String),
    #[error("GPU: {0}")]
    Gpu(String),
    /// A panic caught while computing one record (a bug, reported as that record's failure).
    #[error("{0}")]
    Internal(String),
}

/// Peaks of every oscillator of the grid for one record, in grid order
/// ([`OscillatorGrid::oscillator`]).
pub type RecordPeaks = Vec<Peaks>;

/// A way to compute peaks for a batch of records.
pub trait Backend: Send + Sync {
    /// Short name with details, for the summary line (e.g. "cpu (rayon, 2 threads, avx512)").
    fn describe(&self) -> String;

    /// Peaks for every record of the batch, in order; one `Result` per record so one bad
    /// record (an unstable Newmark step, say) does not sink the batch.
    fn compute(
        &self,
        records: &[Record],
        grid: &OscillatorGrid,
        opts: &ResponseOptions,
    ) -> Result<Vec<Result<RecordPeaks, ResponseError>>, ResponseError>;

    /// Peaks for every record of the batch, or the first error: the batch's, else the first
    /// failed record's (for callers that have no use for the peaks of a partial batch).
    fn compute_all(
        &self,
        records: &[Record],
        grid: &OscillatorGrid,
        opts: &ResponseOptions,
    ) -> Result<Vec<RecordPeaks>, ResponseError> {
        self.compute(records, grid, opts)?.into_iter().collect()
    }

    /// The GPU backend this is, for the stages that run kernels of their own on the same
    /// device (the inelastic stage of `compute`, [`AutoBackend::inelastic_gpu`]): the device,
    /// queue and pipelines are built once a run. None for every other backend.
    fn as_gpu(&self) -> Option<&gpu::GpuBackend> {
        None
    }

    /// Peaks for a single record: a batch of one, its error folded in.
    fn compute_one(
        &self,
        record: &Record,
        grid: &OscillatorGrid,
        opts: &ResponseOptions,
    ) -> Result<RecordPeaks, ResponseError> {
        let mut out = self.compute(std::slice::from_ref(record), grid, opts)?;
        out.pop().unwrap_or_else(|| {
            Err(ResponseError::Unsupported(
                "backend returned no result".into(),
            ))
        })
    }
}

/// The ground acceleration the oscillators see: the record, then `tail_s` of zeros (the
/// first tail segment ramps linearly from the last sample to zero, as the piecewise-linear
/// convention implies).
pub fn excitation(record: &Record, tail_s: f64) -> std::borrow::Cow<'_, [f64]> {
    excitation_of(&record.accel_mps2, record.dt_s, tail_s)
}

/// [`excitation`] of samples `accel_mps2` at step `dt_s` (the pair engine's components).
pub fn excitation_of(accel_mps2: &[f64], dt_s: f64, tail_s: f64) -> std::borrow::Cow<'_, [f64]> {
    let n_tail = tail_samples(dt_s, tail_s);
    if n_tail == 0 {
        std::borrow::Cow::Borrowed(accel_mps2)
    } else {
        let mut v = Vec::with_capacity(accel_mps2.len() + n_tail);
        v.extend_from_slice(accel_mps2);
        v.resize(accel_mps2.len() + n_tail, 0.0);
        std::borrow::Cow::Owned(v)
    }
}

/// The most samples (record plus tail) one record is integrated over: 2^27, 134 million,
/// a day and a half at 1 kHz, 1 GiB as f64. Far beyond any strong-motion record; it keeps
/// a `--tail` typo (1e12 s) from asking for terabytes.
pub const MAX_EXCITATION_SAMPLES: usize = 1 << 27;

/// The backends that integrate the exact method only (the reference, the GPU) refuse any
/// other with this message; `advice` follows it.
pub(crate) fn require_exact(
    opts: &ResponseOptions,
    backend: &str,
    advice: &str,
) -> Result<(), ResponseError> {
    if opts.method != Method::Exact {
        return Err(ResponseError::Unsupported(format!(
            "the {backend} backend integrates the exact method only, not {}{advice}",
            opts.method
        )));
    }
    Ok(())
}

/// Refuse a record whose samples and tail exceed [`MAX_EXCITATION_SAMPLES`], before anything
/// is allocated for it.
pub fn check_excitation(record: &Record, tail_s: f64) -> Result<(), ResponseError> {
    let total = record
        .npts()
        .saturating_add(tail_samples(record.dt_s, tail_s));
    if total > MAX_EXCITATION_SAMPLES {
        return Err(ResponseError::Unsupported(format!(
            "{} samples plus a {tail_s} s tail at dt = {} s make {total} samples, more than the {MAX_EXCITATION_SAMPLES} quakespec integrates per record: give a shorter --tail",
            record.npts(),
            record.dt_s
        )));
    }
    Ok(())
}

/// Number of zero samples a tail of `tail_s` adds at step `dt_s` (rounded up; saturates for
/// absurd tails, which [`check_excitation`] refuses).
pub fn tail_samples(dt_s: f64, tail_s: f64) -> usize {
    if tail_s > 0.0 {
        (tail_s / dt_s - 1e-9).ceil() as usize
    } else {
        0
    }
}

/// A rigid oscillator (T = 0) moves with the ground: SD = SV = 0, SA = PGA.
pub fn rigid_peaks(accel_mps2: &[f64]) -> Peaks {
    Peaks {
        sd_m: 0.0,
        sv_mps: 0.0,
        sa_mps2: accel_mps2.iter().fold(0.0, |m: f64, a| m.max(a.abs())),
    }
}

/// Oscillator-steps a batch costs: Σ over records of (npts − 1 + tail) × oscillators.
/// This is the figure the throughput numbers divide by.
pub fn oscillator_steps(records: &[Record], grid: &OscillatorGrid, tail_s: f64) -> u64 {
    records
        .iter()
        .map(|r| {
            let steps = (r.npts() - 1 + tail_samples(r.dt_s, tail_s)) as u64;
            steps * grid.len() as u64
        })
        .sum()
}
