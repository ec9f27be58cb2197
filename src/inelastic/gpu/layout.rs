//! What crosses to the GPU for inelastic spectra (shaders/inelastic.wgsl): the `#[repr(C)]`
//! structs, the per-oscillator table of dyadic propagators, and the packing of systems
//! into batches. Shared by the wgpu driver and the plain-Rust mirror ([`super::mirror`]),
//! so both run on byte-identical inputs. Every struct has a twin in the shader; the unit
//! tests check sizes and member offsets against naga's layout.
//!
//! The structs are generic over the element type (f32 or f64) and implement `Pod` for
//! those two only ([`pod_for_f32_f64`]); one definition serves both precisions, so their
//! member lists cannot drift apart.

use bytemuck::{Pod, Zeroable};

use super::InFloat;
use crate::grid::Oscillator;
use crate::inelastic::Hysteresis;
use crate::response::ResponseError;
use crate::response::coefficients::{self, Coefficients};
use crate::response::gpu::layout::{BatchLimits, Span};

/// The deepest dyadic level of the f64 kernel: split instants land within dt/2^30 ≈ 1e-9
/// of the step (issue 12 asks for 1e-9).
pub const LEVELS_F64: u32 = 30;
/// The deepest level of the f32 kernel: dt/2^16 ≈ 1.5e-5 of the step. Deeper pieces move
/// the state by less than its f32 rounding (u' · dt/2^20 is below an ulp of u at typical
/// drifts), so their increments would be lost and a walk toward a yield point could stall.
pub const LEVELS_F32: u32 = 16;

/// Branch changes one record step is budgeted for (each costs at most 3L + 3 piece tests:
/// the descent to level L, a sibling accepted per level on the way, and the climb out).
/// Four is twice what real records need at dt = T/10 (a yield and an unloading).
pub const SWITCH_ROOM: u32 = 4;

/// Relative error allowed in the cubic-Hermite estimate of an elastic extremum (module
/// docs of [`super`]): pieces with an extremum are halved until (ω·h_j)⁴/384 is below it.
pub const EXTREMUM_TOL_F64: f64 = 1e-12;
pub const EXTREMUM_TOL_F32: f64 = 1e-7;

/// Marks a generic struct `Pod` for f32 and f64.
///
/// SAFETY (of the impls the macro writes): every struct passed is `#[repr(C)]`, its
/// members are all `F`, `u32` or `i32` (Pod, any bit pattern valid), laid out with no
/// padding (u32 members come in pairs ahead of the floats and the float count keeps the
/// size a multiple of 8 for f64); `struct_sizes_have_no_padding` checks size = Σ members.
macro_rules! pod_for_f32_f64 {
    ($($t:ident),*) => {$(
        unsafe impl Zeroable for $t<f32> {}
        unsafe impl Pod for $t<f32> {}
        unsafe impl Zeroable for $t<f64> {}
        unsafe impl Pod for $t<f64> {}
    )*};
}

/// The propagators of one dyadic level j (a piece of h_j = dt/2^j), both branches, in the
/// increment form x1 = x0 + (A − I)x0 + B0·a0 + B1·a1 on a shifted displacement w (module
/// docs of [`super`]). Keep in sync with `struct Level` in shaders/inelastic.wgsl.
#[repr(C)]
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Level<F> {
    /// Elastic branch, w = u − (1 − α)u_p, input a: A − I row-major, B0, B1.
    pub e_a11m1: F,
    pub e_a12: F,
    pub e_a21: F,
    pub e_a22m1: F,
    pub e_b0u: F,
    pub e_b0v: F,
    pub e_b1u: F,
    pub e_b1v: F,
    /// Yielding branch, w = u + σ·hard_offset, input a + σ·epp_force: hardening (α > 0)
    /// the oscillator (T/√α, ξ/√α); EPP the damped free mass.
    pub y_a11m1: F,
    pub y_a12: F,
    pub y_a21: F,
    pub y_a22m1: F,
    pub y_b0u: F,
    pub y_b0v: F,
    pub y_b1u: F,
    pub y_b1v: F,
}

/// One (record step, period, damping, hysteresis): where its levels are and what every
/// strength shares. Keep in sync with `struct Osc` in shaders/inelastic.wgsl.
#[repr(C)]
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct InOsc<F> {
    /// Index in the levels buffer of level 0 (L + 1 levels follow).
    pub levels: u32,
    /// Pieces above this level are always halved: below it a piece may be longer than a
    /// quarter of the period, where an extremum pair can hide between equal-signed ends.
    pub min_level: u32,
    /// Pieces with an elastic extremum are halved down to this level before the Hermite
    /// estimate of the extremum is trusted.
    pub ext_level: u32,
    /// Piece tests one step may make; past it pieces are accepted untested.
    pub tests: u32,
    /// The record step, s.
    pub dt: F,
    /// 2ξω, 1/s.
    pub c: F,
    /// ω², 1/s² (the elastic stiffness per unit mass).
    pub k: F,
    /// αk, the yielding branch's stiffness (0 for EPP).
    pub kb: F,
    /// 1 − α: the elastic branch's w = u − (1 − α)u_p.
    pub elastic_share: F,
    /// Unused; keeps the f64 size a multiple of 8 with no padding.
    pub pad: F,
}

/// One system: an oscillator at one strength. Keep in sync with `struct System` in
/// shaders/inelastic.wgsl.
#[repr(C)]
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct InSystem<F> {
    /// Index into the batch's spans.
    pub record: u32,
    /// Index into the batch's oscillators.
    pub osc: u32,
    /// u_y = fy/k, m.
    pub uy: F,
    /// (1 − α)u_y/α for hardening (w = u + σ·hard_offset), 0 for EPP.
    pub hard_offset: F,
    /// fy for EPP (the input a + σfy), 0 for hardening.
    pub epp_force: F,
    /// (1 − α)fy: the dissipated energy per unit plastic slip, m/s².
    pub plastic_force: F,
}

/// One system's state and running results, kept between dispatches. Keep in sync with
/// `struct State` in shaders/inelastic.wgsl.
#[repr(C)]
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct InState<F> {
    pub u: F,
    pub v: F,
    /// Plastic deformation u_p, m.
    pub up: F,
    /// u_p at the start of the current yielding branch.
    pub up_start: F,
    /// max |u| so far, m.
    pub u_max: F,
    /// (1 − α)fy·Σ|Δu_p| of the closed excursions, J/kg.
    pub energy: F,
    /// 0 elastic, ±1 yielding in that direction.
    pub branch: i32,
    /// Yielding branches entered.
    pub excursions: u32,
}

pod_for_f32_f64!(Level, InOsc, InSystem, InState);

/// The deepest level L of the kernel of element type F.
pub fn levels_of<F: InFloat>() -> u32 {
    if F::IS_F64 { LEVELS_F64 } else { LEVELS_F32 }
}

fn extremum_tol<F: InFloat>() -> f64 {
    if F::IS_F64 {
        EXTREMUM_TOL_F64
    } else {
        EXTREMUM_TOL_F32
    }
}

/// One oscillator of the job list, f64, before rounding: the level table and the scalars.
#[derive(Debug, Clone)]
pub struct OscTable {
    pub levels: Vec<[f64; 16]>,
    pub min_level: u32,
    pub ext_level: u32,
    pub tests: u32,
    pub dt_s: f64,
    pub c: f64,
    pub k: f64,
    pub kb: f64,
    pub alpha: f64,
}

/// The EPP plastic branch u'' + c·u' = −(a + σfy) over a piece h, as x1 = x0 + (A − I)x0 +
/// B0·a'0 + B1·a'1 with a' = a + σfy: from the closed form of
/// [`crate::inelastic::oscillator`] (u1 = u0 + pu·v0 + qu·g0 − ru·s, v1 = pv·v0 + qv·g0 −
/// rv·s, g0 = −a'0, s = (a'1 − a'0)/h) regrouped on a'0 and a'1; pv − 1 = e^{−ch} − 1 =
/// −c·h·φ1(−ch), without cancellation.
fn plastic_level(c: f64, h: f64) -> [f64; 8] {
    let (p1, p2, p3) = crate::inelastic::oscillator::phis(-c * h);
    let (pu, qu, ru) = (h * p1, h * h * p2, h * h * h * p3);
    let (qv, rv) = (h * p1, h * h * p2);
    [
        0.0,
        pu,
        0.0,
        -c * pu,
        ru / h - qu,
        rv / h - qv,
        -ru / h,
        -rv / h,
    ]
}

fn linear_level(c: &Coefficients) -> [f64; 8] {
    let m = c.a_minus_i;
    [
        m[0][0], m[0][1], m[1][0], m[1][1], c.b0[0], c.b0[1], c.b1[0], c.b1[1],
    ]
}

/// The table of oscillator `osc` with `hysteresis` at record step `dt_s`, for a kernel of
/// deepest level `l` and extremum tolerance `tol`.
pub fn osc_table(osc: Oscillator, hysteresis: Hysteresis, dt_s: f64, l: u32, tol: f64) -> OscTable {
    let w = coefficients::omega(osc.period_s);
    let c = 2.0 * osc.damping * w;
    let alpha = hysteresis.alpha();
    let hard = (alpha > 0.0).then(|| {
        let sa = alpha.sqrt();
        Oscillator {
            period_s: osc.period_s / sa,
            damping: osc.damping / sa,
        }
    });
    let levels = (0..=l)
        .map(|j| {
            let h = dt_s / f64::from(1u32 << j);
            let e = linear_level(&coefficients::exact(osc, h));
            let y = match hard {
                Some(o) => linear_level(&coefficients::exact(o, h)),
                None => plastic_level(c, h),
            };
            let mut row = [0.0; 16];
            row[..8].copy_from_slice(&e);
            row[8..].copy_from_slice(&y);
            row
        })
        .collect();
    // ω·h_j ≤ π/2: a piece within a quarter of the undamped period (the damped one is
    // longer; the hardening branch's ω√α smaller).
    let level_for = |wh_max: f64| -> u32 {
        let mut j = 0;
        while j < l - 1 && w * dt_s / f64::from(1u32 << j) > wh_max {
            j += 1;
        }
        j
    };
    let min_level = level_for(std::f64::consts::FRAC_PI_2);
    // (ω·h_j)⁴/384 ≤ tol: the cubic Hermite error of a free vibration's extremum.
    let ext_level = level_for((384.0 * tol).powf(0.25)).max(min_level);
    let tests = (2u32 << min_level) + SWITCH_ROOM * (2 * ext_level + 3 * l + 3);
    OscTable {
        levels,
        min_level,
        ext_level,
        tests,
        dt_s,
        c,
        k: w * w,
        kb: alpha * w * w,
        alpha,
    }
}

/// One system to run: record, oscillator (indices into the caller's lists), yield force.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Job {
    pub record: usize,
    pub osc: usize,
    /// fy/m, m/s².
    pub fy_mps2: f64,
}

/// The system of `job` on `table`, rounded to F.
pub fn system<F: InFloat>(record: u32, osc: u32, table: &OscTable, fy: f64) -> InSystem<F> {
    let uy = fy / table.k;
    let a = table.alpha;
    InSystem {
        record,
        osc,
        uy: F::of(uy),
        hard_offset: F::of(if a > 0.0 { (1.0 - a) * uy / a } else { 0.0 }),
        epp_force: F::of(if a > 0.0 { 0.0 } else { fy }),
        plastic_force: F::of((1.0 - a) * fy),
    }
}

/// One batch ready to upload.
#[derive(Debug, Clone)]
pub struct InPacked<F: InFloat> {
    pub samples: Vec<F>,
    pub spans: Vec<Span>,
    pub oscs: Vec<InOsc<F>>,
    pub levels: Vec<Level<F>>,
    pub systems: Vec<InSystem<F>>,
    /// Index in the caller's job list per `systems` entry.
    pub owners: Vec<usize>,
    /// Largest number of steps of any record of the batch (npts − 1).
    pub max_steps: u32,
    /// Largest piece-test budget of the batch's oscillators.
    pub max_tests: u32,
}

impl<F: InFloat> InPacked<F> {
    fn new() -> Self {
        InPacked {
            samples: Vec::new(),
            spans: Vec::new(),
            oscs: Vec::new(),
            levels: Vec::new(),
            systems: Vec::new(),
            owners: Vec::new(),
            max_steps: 0,
            max_tests: 0,
        }
    }

    pub fn n_sys(&self) -> u32 {
        self.systems.len() as u32
    }
}

fn round_level<F: InFloat>(r: &[f64; 16]) -> Level<F> {
    let f = |i: usize| F::of(r[i]);
    Level {
        e_a11m1: f(0),
        e_a12: f(1),
        e_a21: f(2),
        e_a22m1: f(3),
        e_b0u: f(4),
        e_b0v: f(5),
        e_b1u: f(6),
        e_b1v: f(7),
        y_a11m1: f(8),
        y_a12: f(9),
        y_a21: f(10),
        y_a22m1: f(11),
        y_b0u: f(12),
        y_b0v: f(13),
        y_b1u: f(14),
        y_b1v: f(15),
    }
}

/// The (record, oscillator) tables every job needs, built once for all rounds of a
/// search: `tables[record][osc]`, for the kernel of element type F.
pub fn tables<F: InFloat>(
    dts_s: &[f64],
    oscs: &[Oscillator],
    hysteresis: Hysteresis,
) -> Vec<Vec<OscTable>> {
    use rayon::prelude::*;
    let l = levels_of::<F>();
    let tol = extremum_tol::<F>();
    dts_s
        .par_iter()
        .map(|&dt| {
            oscs.iter()
                .map(|&o| osc_table(o, hysteresis, dt, l, tol))
                .collect()
        })
        .collect()
}

/// Splits `jobs` into batches whose samples, levels and systems each fit one storage
/// binding of `limits` and whose systems fit one 2-D dispatch. Jobs of one record go
/// together where they fit (its samples and tables are uploaded once per batch).
pub fn plan<F: InFloat>(
    accel_mps2: &[&[f64]],
    tables: &[Vec<OscTable>],
    jobs: &[Job],
    limits: &BatchLimits,
) -> Result<Vec<InPacked<F>>, ResponseError> {
    let elem = std::mem::size_of::<F>() as u64;
    let level_bytes = std::mem::size_of::<Level<F>>() as u64;
    let sys_bytes = std::mem::size_of::<InSystem<F>>() as u64;
    let max_sys = limits
        .max_oscillators()
        .min(limits.max_binding_bytes / sys_bytes);
    let mut order: Vec<usize> = (0..jobs.len()).collect();
    order.sort_by_key(|&i| (jobs[i].record, jobs[i].osc));
    let mut batches = Vec::new();
    let mut cur = InPacked::<F>::new();
    // (record, osc) -> index in cur.oscs; record -> index in cur.spans.
    let mut osc_at = std::collections::HashMap::new();
    let mut span_at = std::collections::HashMap::new();
    for i in order {
        let job = jobs[i];
        let accel = accel_mps2[job.record];
        let npts = accel.len() as u64;
        let table = &tables[job.record][job.osc];
        let new_span = !span_at.contains_key(&job.record);
        let new_osc = !osc_at.contains_key(&(job.record, job.osc));
        let add_samples = if new_span { npts } else { 0 };
        let add_levels = if new_osc {
            table.levels.len() as u64
        } else {
            0
        };
        if npts * elem > limits.max_binding_bytes
            || table.levels.len() as u64 * level_bytes > limits.max_binding_bytes
        {
            return Err(ResponseError::Unsupported(format!(
                "a record of {npts} samples does not fit one GPU storage binding of {} bytes; use the CPU backend",
                limits.max_binding_bytes
            )));
        }
        let fits = (cur.samples.len() as u64 + add_samples) * elem <= limits.max_binding_bytes
            && (cur.levels.len() as u64 + add_levels) * level_bytes <= limits.max_binding_bytes
            && (cur.systems.len() as u64) < max_sys;
        if !fits {
            batches.push(std::mem::replace(&mut cur, InPacked::new()));
            osc_at.clear();
            span_at.clear();
        }
        let record = *span_at.entry(job.record).or_insert_with(|| {
            cur.spans.push(Span {
                offset: cur.samples.len() as u32,
                npts: npts as u32,
            });
            cur.samples.extend(accel.iter().map(|&a| F::of(a)));
            cur.max_steps = cur.max_steps.max(npts.saturating_sub(1) as u32);
            (cur.spans.len() - 1) as u32
        });
        let osc = *osc_at.entry((job.record, job.osc)).or_insert_with(|| {
            cur.oscs.push(InOsc {
                levels: cur.levels.len() as u32,
                min_level: table.min_level,
                ext_level: table.ext_level,
                tests: table.tests,
                dt: F::of(table.dt_s),
                c: F::of(table.c),
                k: F::of(table.k),
                kb: F::of(table.kb),
                elastic_share: F::of(1.0 - table.alpha),
                pad: F::of(0.0),
            });
            cur.levels.extend(table.levels.iter().map(round_level::<F>));
            cur.max_tests = cur.max_tests.max(table.tests);
            (cur.oscs.len() - 1) as u32
        });
        cur.systems
            .push(system::<F>(record, osc, table, job.fy_mps2));
        cur.owners.push(i);
    }
    if !cur.systems.is_empty() {
        batches.push(cur);
    }
    Ok(batches)
}

/// Record steps one dispatch may advance: `steps_per_dispatch`, or fewer where the batch is
/// wide ([`crate::response::gpu::layout::MAX_OSC_STEPS_PER_DISPATCH`], a step counted as
/// one oscillator-step: most steps are one piece), or where `loop_limit` binds: a record
/// step passes loop headers at most tests + L + 4 times (the tested pieces, then at most
/// L + 1 untested ones to close the step, the step loop and the exits).
pub fn chunk_len(
    n_sys: u32,
    max_tests: u32,
    levels: u32,
    steps_per_dispatch: u32,
    loop_limit: Option<u64>,
) -> u32 {
    let by_budget =
        (crate::response::gpu::layout::MAX_OSC_STEPS_PER_DISPATCH / n_sys.max(1) as u64).max(1);
    let mut len = (steps_per_dispatch as u64).min(by_budget);
    if let Some(limit) = loop_limit {
        let per_step = max_tests as u64 + levels as u64 + 4;
        len = len.min(limit.saturating_sub(64) / per_step);
    }
    len.max(1) as u32
}
