//! A plain-Rust mirror of the inelastic kernel (shaders/inelastic.wgsl): same names, same
//! loop, same operation order, same structs and packing ([`super::layout`]). Keep in sync
//! with the kernel line for line. It needs no adapter, so the dyadic algorithm is checked
//! against [`crate::inelastic::ExactOscillator`] on every machine, and the kernel against
//! it wherever an adapter exists (to rounding: a GPU compiler may fuse multiply-adds).

use super::layout::{self, InOsc, InPacked, InState, InSystem, Job, Level, OscTable};
use super::{InFloat, InelasticRunner, RunOutcome};
use crate::response::ResponseError;
use crate::response::gpu::layout::{BatchLimits, Params, Span, chunks};

/// `struct Extreme` of the kernel.
#[derive(Debug, Clone, Copy)]
struct Extreme<F> {
    kind: u32,
    value: F,
}

/// The kernel's `cubic_extreme`.
fn cubic_extreme<F: InFloat>(y0: F, d0: F, y1: F, d1: F, h: F) -> Extreme<F> {
    let (zero, two, three, six) = (F::of(0.0), F::of(2.0), F::of(3.0), F::of(6.0));
    let m = (y1 - y0) / h;
    let c2 = (three * m - two * d0 - d1) / h;
    let c3 = (d0 + d1 - two * m) / (h * h);
    if d0 * d1 < zero {
        let mut t = h * d0 / (d0 - d1);
        let pp = two * c2 + six * c3 * t;
        if pp != zero {
            t = t - (d0 + t * (two * c2 + three * c3 * t)) / pp;
        }
        t = t.clamp_to(zero, h);
        return Extreme {
            kind: 1,
            value: y0 + t * (d0 + t * (c2 + t * c3)),
        };
    }
    if c3 != zero {
        let tv = -c2 / (three * c3);
        if tv > zero && tv < h && (d0 + tv * (two * c2 + three * c3 * tv)) * d0 < zero {
            return Extreme {
                kind: 2,
                value: y0 + tv * (d0 + tv * (c2 + tv * c3)),
            };
        }
    }
    Extreme {
        kind: 0,
        value: zero,
    }
}

/// The kernel's `main` for every invocation of one dispatch. Bindings in the shader's
/// order.
#[allow(clippy::too_many_arguments)]
pub fn dispatch<F: InFloat>(
    l: u32,
    params: &Params,
    samples: &[F],
    spans: &[Span],
    oscs: &[InOsc<F>],
    levels: &[Level<F>],
    systems: &[InSystem<F>],
    states: &mut [InState<F>],
) {
    for (i, st) in states.iter_mut().enumerate().take(params.n_osc as usize) {
        *st = main(l, i, params, samples, spans, oscs, levels, systems, *st);
    }
}

/// One invocation, line for line the shader's `main` (`l` is its constant L).
#[allow(clippy::too_many_arguments)]
fn main<F: InFloat>(
    l: u32,
    i: usize,
    params: &Params,
    samples: &[F],
    spans: &[Span],
    oscs: &[InOsc<F>],
    levels: &[Level<F>],
    systems: &[InSystem<F>],
    state: InState<F>,
) -> InState<F> {
    let zero = F::of(0.0);
    let sy = systems[i];
    let o = oscs[sy.osc as usize];
    let span = spans[sy.record as usize];
    let last = span.npts - 1;
    if params.step0 >= last {
        return state;
    }
    let end = (params.step0 + params.nsteps).min(last);
    let full = 1u32 << l;
    let inv_full = F::of(1.0) / F::of(full as f64);
    let mut s = state;
    let mut a0 = samples[(span.offset + params.step0) as usize];
    for k in params.step0..end {
        let a1 = samples[(span.offset + k + 1) as usize];
        let da = a1 - a0;
        let mut pos = 0u32;
        let mut j = 0u32;
        let mut tests = 0u32;
        let mut a_start = a0;
        loop {
            if pos >= full {
                break;
            }
            let width = full >> j;
            let at_end = pos + width;
            let mut a_end = a1;
            if at_end < full {
                a_end = a0 + da * (F::of(at_end as f64) * inv_full);
            }
            let h = o.dt * (F::of(width as f64) * inv_full);
            let lv = levels[(o.levels + j) as usize];
            let testing = tests < o.tests;
            tests += 1;
            let mut refine = testing && j < o.min_level;
            let mut change = false;
            let mut sigma = 0i32;
            let u1;
            let v1;
            let mut ex = Extreme {
                kind: 0,
                value: zero,
            };
            if s.branch == 0 {
                let w0 = s.u - o.elastic_share * s.up;
                u1 = s.u
                    + (lv.e_a11m1 * w0 + lv.e_a12 * s.v + lv.e_b0u * a_start + lv.e_b1u * a_end);
                v1 = s.v
                    + (lv.e_a21 * w0 + lv.e_a22m1 * s.v + lv.e_b0v * a_start + lv.e_b1v * a_end);
                ex = cubic_extreme(s.u, s.v, u1, v1, h);
                let g1 = u1 - s.up;
                if testing && !refine {
                    if g1.abs() >= sy.uy && g1 * v1 > zero {
                        change = true;
                        sigma = if g1 > zero { 1 } else { -1 };
                    } else if ex.kind == 1 {
                        let ge = ex.value - s.up;
                        if ge.abs() >= sy.uy {
                            change = true;
                            sigma = if ge > zero { 1 } else { -1 };
                        } else if j < o.ext_level {
                            refine = true;
                        }
                    } else if ex.kind == 2 && j < o.ext_level {
                        refine = true;
                    }
                }
            } else {
                let sg = F::of(s.branch as f64);
                let w0 = s.u + sg * sy.hard_offset;
                let ag0 = a_start + sg * sy.epp_force;
                let ag1 = a_end + sg * sy.epp_force;
                let dw = lv.y_a11m1 * w0 + lv.y_a12 * s.v + lv.y_b0u * ag0 + lv.y_b1u * ag1;
                u1 = s.u + dw;
                v1 = s.v + (lv.y_a21 * w0 + lv.y_a22m1 * s.v + lv.y_b0v * ag0 + lv.y_b1v * ag1);
                let acc0 = -ag0 - o.c * s.v - o.kb * w0;
                let acc1 = -ag1 - o.c * v1 - o.kb * (w0 + dw);
                let exv = cubic_extreme(sg * s.v, sg * acc0, sg * v1, sg * acc1, h);
                if testing && !refine {
                    if sg * v1 <= zero || (exv.kind == 1 && exv.value <= zero) {
                        change = true;
                    } else if exv.kind == 2 && j < o.ext_level {
                        refine = true;
                    }
                }
            }
            if (change || refine) && j < l {
                j += 1;
                continue;
            }
            s.u = u1;
            s.v = v1;
            s.u_max = s.u_max.max_of(u1.abs());
            if s.branch == 0 {
                if ex.kind == 1 {
                    s.u_max = s.u_max.max_of(ex.value.abs());
                }
                if change {
                    s.u = s.up + F::of(sigma as f64) * sy.uy;
                    s.branch = sigma;
                    s.excursions += 1;
                    s.up_start = s.up;
                }
            } else if change {
                let sg = F::of(s.branch as f64);
                s.v = zero;
                s.up = s.u - sg * sy.uy;
                s.energy += sy.plastic_force * (s.up - s.up_start).abs();
                s.branch = 0;
            }
            a_start = a_end;
            pos = at_end;
            j = l - pos.trailing_zeros().min(l);
        }
        a0 = a1;
    }
    s
}

/// Runs a packed batch the way the GPU driver does: the same chunks (no loop limit: the
/// mirror has none), the same dispatches, from rest.
pub fn run_batch<F: InFloat>(b: &InPacked<F>, steps_per_dispatch: u32) -> Vec<InState<F>> {
    let l = layout::levels_of::<F>();
    let mut states = vec![InState::<F>::default(); b.systems.len()];
    let len = layout::chunk_len(b.n_sys(), b.max_tests, l, steps_per_dispatch, None);
    for (step0, nsteps) in chunks(b.max_steps, len) {
        let params = Params {
            step0,
            nsteps,
            n_osc: b.n_sys(),
            row_len: b.n_sys(),
        };
        dispatch(
            l,
            &params,
            &b.samples,
            &b.spans,
            &b.oscs,
            &b.levels,
            &b.systems,
            &mut states,
        );
    }
    states
}

/// The mirror as an [`InelasticRunner`]: the kernel's arithmetic in F on the CPU, one
/// thread, for tests on machines with no adapter.
#[derive(Debug, Clone, Copy)]
pub struct MirrorRunner<F> {
    pub limits: BatchLimits,
    pub steps_per_dispatch: u32,
    _f: std::marker::PhantomData<F>,
}

impl<F> MirrorRunner<F> {
    pub fn new(limits: BatchLimits, steps_per_dispatch: u32) -> Self {
        MirrorRunner {
            limits,
            steps_per_dispatch,
            _f: std::marker::PhantomData,
        }
    }
}

impl<F: InFloat> InelasticRunner for MirrorRunner<F> {
    type Float = F;
    fn describe(&self) -> String {
        format!("mirror of the inelastic kernel ({}, CPU)", F::WGSL)
    }
    fn run(
        &self,
        accel_mps2: &[&[f64]],
        tables: &[Vec<OscTable>],
        jobs: &[Job],
    ) -> Result<Vec<RunOutcome>, ResponseError> {
        let mut out = vec![RunOutcome::default(); jobs.len()];
        for b in layout::plan::<F>(accel_mps2, tables, jobs, &self.limits)? {
            let states = run_batch(&b, self.steps_per_dispatch);
            super::scatter(&b, &states, &mut out);
        }
        Ok(out)
    }
}
