//! Inelastic spectra on the GPU (docs/INELASTIC.md, "The GPU kernel: dyadic propagators"):
//! one WGSL invocation per system (record, period, damping, strength), the strength scan of
//! every oscillator in one round of dispatches, then the bisection rounds as further ones,
//! the host updating the brackets between rounds with the same [`Search`] the CPU path
//! runs.
//!
//! - [`layout`]: the structs that cross to the GPU, the per-oscillator table of dyadic
//!   propagators (built on the host in f64), the packing of systems into batches.
//! - [`mirror`]: the kernel in plain Rust, generic over f32/f64: the algorithm's tests run
//!   on it everywhere, and the kernel is checked against it where an adapter exists.
//! - The wgpu side is [`crate::response::gpu::GpuBackend`]'s (its device, queue and
//!   limits; `src/response/gpu/inelastic.rs`), an [`InelasticRunner`] like the mirror.
//!
//! The dyadic walk. Every branch is a linear oscillator on a shifted displacement under
//! the input taken as a straight line, so its exact propagator over a piece of length
//! h_j = dt/2^j (j = 0..L) is tabled once per (oscillator, dt). The kernel walks each
//! record step as a binary tree, without a stack: position `pos` in units of dt/2^L and
//! level j; a piece is proposed, tested for a branch change (elastic: |u − u_p| ≥ u_y at
//! its end, or an extremum inside whose cubic-Hermite estimate from (u, u') at both ends
//! reaches u_y; yielding σ: σu' ≤ 0 at its end, or a minimum of σu' inside whose Hermite
//! estimate from (u', u'') reaches 0); no change: accepted, then the next piece is the
//! largest aligned one (level L − trailing zeros of pos); a change: halved, first half
//! first; a change at level L: accepted with the state set on the branch boundary (yield:
//! u − u_p = σu_y; unloading: u' = 0, u_p = u − σu_y). Pieces above `min_level` (longer
//! than a quarter period, where a max–min pair could hide between equal-signed ends) are
//! always halved. So the kernel runs ExactOscillator's branches and finds the split
//! instants to dt/2^L (L = 30 in f64: 1e-9 of the step; 20 in f32) by descent instead of
//! a root search, and needs no transcendental function.
//!
//! Peaks: |u| at every accepted piece end, and the Hermite extremum of elastic pieces whose
//! u' changes sign. The cubic Hermite interpolant errs by at most h⁴·max|u''''|/384
//! (Burden & Faires, Numerical Analysis, thm. 3.9); in free vibration u'''' = ω⁴u, so pieces
//! with an extremum are halved until (ω·h_j)⁴/384 ≤ 1e-12 (f64; 1e-7 in f32) before their
//! estimate is trusted (`ext_level`). The exact path reads the continuous-time peak, so the
//! two agree to that O(h⁴) error, not to rounding.

pub mod layout;
pub mod mirror;

use std::fmt::Debug;
use std::ops::{Add, AddAssign, Div, Mul, Neg, Sub};

use rayon::prelude::*;

use self::layout::{InPacked, InState, Job, OscTable};
use super::InelasticError;
use super::cpu::RecordSpectra;
use super::oscillator::System;
use super::spectrum::{OscillatorSpectra, Search, SpectrumOptions, StrengthPoint, elastic_peak_m};
use crate::grid::{Oscillator, OscillatorGrid};
use crate::record::Record;
use crate::response::{Method, ResponseError};

/// The kernel's element type: f32 or f64, with the operations the mirror uses.
pub trait InFloat:
    Copy
    + Debug
    + Default
    + PartialOrd
    + Send
    + Sync
    + Add<Output = Self>
    + Sub<Output = Self>
    + Mul<Output = Self>
    + Div<Output = Self>
    + Neg<Output = Self>
    + AddAssign
    + bytemuck::Pod
    + 'static
{
    const IS_F64: bool;
    const WGSL: &'static str;
    fn of(x: f64) -> Self;
    fn to_f64(self) -> f64;
    fn abs(self) -> Self;
    /// WGSL `max`.
    fn max_of(self, o: Self) -> Self;
    /// WGSL `clamp`.
    fn clamp_to(self, lo: Self, hi: Self) -> Self;
    /// The bytes of a batch's buffers (the structs are `Pod` for f32 and f64 only, which a
    /// generic bound cannot say).
    fn batch_bytes(b: &InPacked<Self>) -> BatchBytes<'_>;
    /// States read back from the kernel's buffer.
    fn states_from(bytes: &[u8]) -> Vec<InState<Self>>;
}

/// A packed batch's buffers as bytes, in the kernel's binding order.
#[derive(Debug, Clone, Copy)]
pub struct BatchBytes<'a> {
    pub samples: &'a [u8],
    pub spans: &'a [u8],
    pub oscs: &'a [u8],
    pub levels: &'a [u8],
    pub systems: &'a [u8],
}

macro_rules! in_float {
    ($t:ty, $is64:expr) => {
        impl InFloat for $t {
            const IS_F64: bool = $is64;
            const WGSL: &'static str = stringify!($t);
            fn of(x: f64) -> Self {
                x as $t
            }
            fn to_f64(self) -> f64 {
                self as f64
            }
            fn abs(self) -> Self {
                <$t>::abs(self)
            }
            fn max_of(self, o: Self) -> Self {
                <$t>::max(self, o)
            }
            fn clamp_to(self, lo: Self, hi: Self) -> Self {
                <$t>::min(<$t>::max(self, lo), hi)
            }
            fn batch_bytes(b: &InPacked<Self>) -> BatchBytes<'_> {
                BatchBytes {
                    samples: bytemuck::cast_slice(&b.samples),
                    spans: bytemuck::cast_slice(&b.spans),
                    oscs: bytemuck::cast_slice(&b.oscs),
                    levels: bytemuck::cast_slice(&b.levels),
                    systems: bytemuck::cast_slice(&b.systems),
                }
            }
            fn states_from(bytes: &[u8]) -> Vec<InState<Self>> {
                // Copy out: a mapped range need not be 8-byte aligned.
                bytemuck::pod_collect_to_vec(bytes)
            }
        }
    };
}

in_float!(f32, false);
in_float!(f64, true);

/// What one system's run leaves (the [`super::Response`] fields the spectra use).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct RunOutcome {
    pub u_max_m: f64,
    pub yield_excursions: u32,
    /// The open excursion at the record's end included.
    pub hysteretic_energy_jpkg: f64,
    /// u_p at the record's end.
    pub plastic_m: f64,
    pub u_end_m: f64,
}

impl RunOutcome {
    /// From the final state: a yielding branch still open at the record's end is closed
    /// there (as [`super::ExactOscillator::run`] closes it).
    pub fn of<F: InFloat>(s: &InState<F>, uy_m: f64, plastic_force: f64) -> Self {
        let u = s.u.to_f64();
        let mut up = s.up.to_f64();
        let mut energy = s.energy.to_f64();
        if s.branch != 0 {
            up = u - s.branch as f64 * uy_m;
            energy += plastic_force * (up - s.up_start.to_f64()).abs();
        }
        RunOutcome {
            u_max_m: s.u_max.to_f64().max(u.abs()),
            yield_excursions: s.excursions,
            hysteretic_energy_jpkg: energy,
            plastic_m: up,
            u_end_m: u,
        }
    }
}

/// The batch's states handed back to `out[job]`.
pub(crate) fn scatter<F: InFloat>(b: &InPacked<F>, states: &[InState<F>], out: &mut [RunOutcome]) {
    for ((s, sys), &job) in states.iter().zip(&b.systems).zip(&b.owners) {
        out[job] = RunOutcome::of(s, sys.uy.to_f64(), sys.plastic_force.to_f64());
    }
}

/// Runs systems over records: the GPU ([`crate::response::gpu::GpuBackend`]) or the
/// kernel's mirror ([`mirror::MirrorRunner`]).
pub trait InelasticRunner {
    type Float: InFloat;
    fn describe(&self) -> String;
    /// One round: every job from rest over its record; `tables[record][osc]` from
    /// [`layout::tables`] for `Self::Float`.
    fn run(
        &self,
        accel_mps2: &[&[f64]],
        tables: &[Vec<OscTable>],
        jobs: &[Job],
    ) -> Result<Vec<RunOutcome>, ResponseError>;
}

/// Why the GPU path stopped.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum InelasticGpuError {
    #[error(transparent)]
    Inelastic(#[from] InelasticError),
    #[error(transparent)]
    Response(#[from] ResponseError),
}

/// The checks [`super::cpu::compute`] makes, plus the method: the kernel is the exact
/// branch path only.
fn validate(grid: &OscillatorGrid, opts: &SpectrumOptions) -> Result<(), InelasticGpuError> {
    opts.validate()?;
    if opts.method != Method::Exact {
        return Err(ResponseError::Unsupported(format!(
            "the inelastic GPU kernel integrates the exact branches only, not --method {}: use --backend cpu",
            opts.method.name()
        ))
        .into());
    }
    SpectrumOptions::check_grid(grid)?;
    Ok(())
}

/// μ and u_max of a run at f̄y, as [`super::spectrum`]'s `mu_at` computes them.
fn mu_of(
    osc: Oscillator,
    opts: &SpectrumOptions,
    fy_norm: f64,
    f0: f64,
    r: &RunOutcome,
) -> (f64, f64) {
    let sys = System {
        period_s: osc.period_s,
        damping: osc.damping,
        hysteresis: opts.hysteresis,
        fy_mps2: fy_norm * f0,
    };
    (r.u_max_m / sys.uy_m(), r.u_max_m)
}

/// Inelastic spectra of every record at every oscillator of `grid`, the systems run by
/// `runner`: the same [`RecordSpectra`] as [`super::cpu::compute`], with the same search
/// ([`Search`]) and the same system-step count. f0 is the elastic reference's continuous-
/// time peak on the host, as on the CPU path.
pub fn compute_with<R: InelasticRunner>(
    runner: &R,
    records: &[Record],
    grid: &OscillatorGrid,
    opts: &SpectrumOptions,
) -> Result<Vec<RecordSpectra>, InelasticGpuError> {
    validate(grid, opts)?;
    let oscs: Vec<Oscillator> = grid.oscillators().collect();
    let n_osc = oscs.len();
    let accel: Vec<&[f64]> = records.iter().map(|r| r.accel_mps2.as_slice()).collect();
    let dts: Vec<f64> = records.iter().map(|r| r.dt_s).collect();
    // One entry per (record, oscillator), record-major as cpu::compute orders its tasks.
    let mut spectra: Vec<OscillatorSpectra> = (0..records.len() * n_osc)
        .into_par_iter()
        .map(|t| {
            let (rec, o) = (&records[t / n_osc], oscs[t % n_osc]);
            let k = crate::response::coefficients::omega(o.period_s).powi(2);
            let u0 = elastic_peak_m(o.period_s, o.damping, rec.dt_s, &rec.accel_mps2, opts);
            OscillatorSpectra {
                period_s: o.period_s,
                damping: o.damping,
                u0_m: u0,
                f0_mps2: k * u0,
                ductility: Vec::new(),
                strength: Vec::new(),
                system_steps: rec.accel_mps2.len().saturating_sub(1) as u64,
            }
        })
        .collect();
    let live = |s: &OscillatorSpectra| !(s.f0_mps2.is_nan() || s.f0_mps2 <= 0.0);
    let tables = layout::tables::<R::Float>(&dts, &oscs, opts.hysteresis);
    let steps_of = |t: usize| accel[t / n_osc].len().saturating_sub(1) as u64;
    let job = |t: usize, fy_norm: f64, f0: f64| Job {
        record: t / n_osc,
        osc: t % n_osc,
        fy_mps2: fy_norm * f0,
    };

    // Round 0: the scan of every live oscillator, and the constant-strength rows.
    let strengths = opts.scan.strengths();
    let scan_stop = opts.scan_stop_ductility();
    let scan_n = if opts.ductilities.is_empty() {
        0
    } else {
        strengths.len()
    };
    let yielding_r: Vec<f64> = opts
        .strength_reductions
        .iter()
        .copied()
        .filter(|&r| r > 1.0)
        .collect();
    let mut jobs = Vec::new();
    for (t, s) in spectra.iter().enumerate() {
        if live(s) {
            jobs.extend(strengths[..scan_n].iter().map(|&f| job(t, f, s.f0_mps2)));
            jobs.extend(yielding_r.iter().map(|&r| job(t, 1.0 / r, s.f0_mps2)));
        }
    }
    let first = runner.run(&accel, &tables, &jobs)?;
    let per = scan_n + yielding_r.len();
    let mut searches: Vec<(usize, Search)> = Vec::new();
    let mut next = 0;
    for (t, s) in spectra.iter_mut().enumerate() {
        if !live(s) {
            continue;
        }
        let runs = &first[next..next + per];
        next += per;
        s.system_steps += steps_of(t) * per as u64;
        let o = oscs[t % n_osc];
        let f0 = s.f0_mps2;
        let k = crate::response::coefficients::omega(o.period_s).powi(2);
        if scan_n > 0 {
            let mut scan: Vec<(f64, f64)> = strengths
                .iter()
                .zip(runs)
                .map(|(&f, r)| mu_of(o, opts, f, f0, r))
                .collect();
            // The whole scan ran in one dispatch; the search reads it where the CPU's
            // stops (SpectrumOptions::scan_stop_ductility), so both search the same points.
            if let Some(i) = scan.iter().position(|r| r.0 >= scan_stop) {
                scan.truncate(i + 1);
            }
            let scanned = &strengths[..scan.len()];
            for &target in &opts.ductilities {
                searches.push((t, Search::new(target, scanned, &scan, f0, k)));
            }
        }
        let mut yr = runs[scan_n..].iter();
        for &r in &opts.strength_reductions {
            let point = StrengthPoint::at(r, s.u0_m, f0, k, || {
                mu_of(o, opts, 1.0 / r, f0, yr.next().expect("one run per R > 1"))
            });
            s.strength.push(point);
        }
    }

    // Bisection rounds: one system per unfinished search per round.
    loop {
        let pending: Vec<(usize, f64)> = searches
            .iter()
            .enumerate()
            .filter_map(|(i, (_, s))| s.next_strength().map(|f| (i, f)))
            .collect();
        if pending.is_empty() {
            break;
        }
        let jobs: Vec<Job> = pending
            .iter()
            .map(|&(i, f)| {
                let t = searches[i].0;
                job(t, f, spectra[t].f0_mps2)
            })
            .collect();
        let runs = runner.run(&accel, &tables, &jobs)?;
        for (&(i, f), r) in pending.iter().zip(&runs) {
            let t = searches[i].0;
            let o = oscs[t % n_osc];
            spectra[t].system_steps += steps_of(t);
            let mu = mu_of(o, opts, f, spectra[t].f0_mps2, r);
            searches[i].1.update(mu);
        }
    }
    for (t, s) in searches {
        spectra[t].ductility.push(s.point());
    }
    let mut it = spectra.into_iter();
    Ok(records
        .iter()
        .map(|rec| RecordSpectra {
            record_id: rec.id.clone(),
            oscillators: it.by_ref().take(n_osc).collect(),
        })
        .collect())
}

#[cfg(test)]
mod tests;
