//! The fast CPU backend: the exact recurrence over many oscillators at once.
//!
//! Work is split into (record, block of [`LANES`] oscillators) tasks that rayon spreads
//! over the threads. Inside a task the time loop advances all lanes of the block per
//! sample: the lanes are independent, laid out as structure of arrays, so the compiler
//! turns the lane loop into SIMD (AVX-512/AVX2 where the CPU has them, chosen at run
//! time). The arithmetic per lane is the reference's recurrence with the multiply-adds
//! fused where the CPU has FMA, so results equal the reference's to rounding.
//!
//! Where peaks are read (`--peaks`): `samples` and `peer` share the block loop. For `peer`
//! the lanes of a block share PEER's sub-step count ns (periods differ in ns, so the
//! oscillators are grouped by it before they are cut into blocks), the coefficients are
//! those of the sub-step dt/ns, and the loop over sub-steps runs inside the loop over
//! samples, the input interpolated as the reference does ([`reference::interpolate`]).
//! `exact` runs one oscillator at a time: the recurrence, and at each step two cheap tests,
//! whether f can turn inside the step at all ([`WithinStep::may_peak_inside`]) and whether
//! a bound of |f| over it passes the running peak ([`WithinStep::exceeds`]); only steps
//! that pass both get the root finding of [`WithinStep::extremum`].

use std::borrow::Cow;
use std::collections::HashMap;
use std::sync::Arc;

use rayon::prelude::*;

use super::coefficients;
use super::newmark;
use super::reference;
use super::within_step::{Quantity, WithinStep};
use super::{
    Backend, Method, PeakMode, Peaks, RecordPeaks, ResponseError, ResponseOptions, excitation,
    rigid_peaks,
};
use crate::grid::{Oscillator, OscillatorGrid};
use crate::record::Record;

/// Oscillators advanced together in the inner loop: 16 f64 = two AVX-512 or four AVX2
/// registers per quantity; measured faster than 8 (more independent chains hide latency).
pub const LANES: usize = 16;

/// Lanes a pass of the block loop holds with AVX2 ([`run_block_generic`]): 8, two
/// registers per quantity. Measured on an AMD EPYC (Zen 2, AVX2 only), medians of five
/// alternating `bench --backend cpu --repeats 2 --peaks samples,peer` runs, one pass of 16
/// → two of 8: 1.68e9 → 2.01e9 oscillator-steps/s with `samples`, 7.4e8 → 9.7e8 with
/// `peer`. (The pair backend keeps 16: its angle update, not the recurrence, sets its
/// pace, and 8-lane blocks there measured slower.)
const AVX2_PASS: usize = 8;

/// One block of oscillators' coefficients, structure of arrays (the pair backend,
/// `pairs::cpu`, integrates its two components with the same blocks).
#[derive(Clone)]
pub(crate) struct Block {
    pub(crate) a11: [f64; LANES],
    pub(crate) a12: [f64; LANES],
    pub(crate) a21: [f64; LANES],
    pub(crate) a22: [f64; LANES],
    pub(crate) b0u: [f64; LANES],
    pub(crate) b0v: [f64; LANES],
    pub(crate) b1u: [f64; LANES],
    pub(crate) b1v: [f64; LANES],
    pub(crate) two_xi_omega: [f64; LANES],
    pub(crate) omega2: [f64; LANES],
    /// Sub-steps per sample, shared by every lane (1 for `samples`, PEER's ns for `peer`).
    pub(crate) ns: u32,
    /// Grid indices of the lanes; `None` for padding lanes.
    pub(crate) index: [Option<usize>; LANES],
}

impl Block {
    fn empty() -> Self {
        Block {
            a11: [0.0; LANES],
            a12: [0.0; LANES],
            a21: [0.0; LANES],
            a22: [0.0; LANES],
            b0u: [0.0; LANES],
            b0v: [0.0; LANES],
            b1u: [0.0; LANES],
            b1v: [0.0; LANES],
            two_xi_omega: [0.0; LANES],
            omega2: [0.0; LANES],
            ns: 1,
            index: [None; LANES],
        }
    }
}

/// Blocks for every oscillator of the grid with T > 0, at step `dt_s`, peaks read as
/// `mode` says (`samples` or `peer`): oscillators of one sub-step count share blocks.
pub(crate) fn blocks(grid: &OscillatorGrid, dt_s: f64, mode: PeakMode) -> Vec<Block> {
    let mut by_ns: Vec<(u32, Vec<usize>)> = Vec::new();
    for i in 0..grid.len() {
        let o = grid.oscillator(i);
        if o.period_s > 0.0 {
            let ns = mode.substeps(o.period_s, dt_s);
            match by_ns.iter_mut().find(|(n, _)| *n == ns) {
                Some((_, v)) => v.push(i),
                None => by_ns.push((ns, vec![i])),
            }
        }
    }
    by_ns
        .iter()
        .flat_map(|(ns, ids)| ids.chunks(LANES).map(move |c| (*ns, c)))
        .map(|(ns, chunk)| {
            let mut b = Block::empty();
            b.ns = ns;
            for (l, &i) in chunk.iter().enumerate() {
                let c = coefficients::exact(grid.oscillator(i), dt_s / ns as f64);
                let a = c.a();
                b.a11[l] = a[0][0];
                b.a12[l] = a[0][1];
                b.a21[l] = a[1][0];
                b.a22[l] = a[1][1];
                b.b0u[l] = c.b0[0];
                b.b0v[l] = c.b0[1];
                b.b1u[l] = c.b1[0];
                b.b1v[l] = c.b1[1];
                b.two_xi_omega[l] = c.two_xi_omega;
                b.omega2[l] = c.omega2;
                b.index[l] = Some(i);
            }
            b
        })
        .collect()
}

#[inline(always)]
fn max_abs(m: f64, x: f64) -> f64 {
    let a = x.abs();
    // A select, not f64::max: max's NaN rules block vectorization; values here are finite.
    if a > m { a } else { m }
}

/// a·b + c, fused into one rounding where the CPU has FMA (`FMA = true` is only
/// instantiated inside `target_feature(enable = "fma")` functions; elsewhere `mul_add`
/// would call a slow software fma).
#[inline(always)]
pub(crate) fn madd<const FMA: bool>(a: f64, b: f64, c: f64) -> f64 {
    if FMA { a.mul_add(b, c) } else { a * b + c }
}

/// The time loop over one block, in passes of W lanes (all 16 at once with AVX-512; two
/// passes of 8 with AVX2, whose 16 registers cannot hold 16 lanes' state and coefficients:
/// spilled to the stack, the loop ran at half the speed, measured on an AMD Zen 2).
/// Returns the lanes' (sd, sv, sa).
///
/// Per lane the arithmetic is the reference's recurrence; the input terms B0·a[k] + B1·a[k+1]
/// are formed first, off the u, v dependency chain, so each step's chain is two fused
/// multiply-adds. With FMA the result differs from the reference by rounding only
/// (tested ≤ 1e-12 relative on every sample record).
#[inline(always)]
fn run_block_generic<const FMA: bool, const W: usize>(
    b: &Block,
    accel: &[f64],
) -> [[f64; LANES]; 3] {
    let mut out = [[0.0_f64; LANES]; 3];
    for base in (0..LANES).step_by(W) {
        // A pass of padding lanes alone has nothing to compute (their peaks stay 0).
        if b.index[base..base + W].iter().all(Option::is_none) {
            continue;
        }
        let peaks = run_lanes::<FMA, W>(b, base, accel);
        for (o, p) in out.iter_mut().zip(peaks) {
            o[base..base + W].copy_from_slice(&p);
        }
    }
    out
}

/// Lanes `base .. base + W` of a block through the record: [`run_block_generic`]'s pass.
#[inline(always)]
fn run_lanes<const FMA: bool, const W: usize>(
    b: &Block,
    base: usize,
    accel: &[f64],
) -> [[f64; W]; 3] {
    // The pass's coefficients as arrays of W (the form that stays in vector registers).
    let lanes = |c: &[f64; LANES]| -> [f64; W] {
        c[base..base + W]
            .try_into()
            .expect("a pass lies inside the block")
    };
    let (a11, a12, a21, a22) = (lanes(&b.a11), lanes(&b.a12), lanes(&b.a21), lanes(&b.a22));
    let (b0u, b0v, b1u, b1v) = (lanes(&b.b0u), lanes(&b.b0v), lanes(&b.b1u), lanes(&b.b1v));
    let (two_xi_omega, omega2) = (lanes(&b.two_xi_omega), lanes(&b.omega2));
    let mut u = [0.0_f64; W];
    let mut v = [0.0_f64; W];
    let mut sd = [0.0_f64; W];
    let mut sv = [0.0_f64; W];
    let mut sa = [0.0_f64; W];
    let mut advance = |ak: f64, ak1: f64| {
        for l in 0..W {
            let load_u = madd::<FMA>(b0u[l], ak, b1u[l] * ak1);
            let load_v = madd::<FMA>(b0v[l], ak, b1v[l] * ak1);
            let u_next = madd::<FMA>(a11[l], u[l], madd::<FMA>(a12[l], v[l], load_u));
            let v_next = madd::<FMA>(a21[l], u[l], madd::<FMA>(a22[l], v[l], load_v));
            u[l] = u_next;
            v[l] = v_next;
            // Absolute acceleration −(2ξω u' + ω² u); only its magnitude is kept.
            let at = madd::<FMA>(two_xi_omega[l], v_next, omega2[l] * u_next);
            sd[l] = max_abs(sd[l], u_next);
            sv[l] = max_abs(sv[l], v_next);
            sa[l] = max_abs(sa[l], at);
        }
    };
    if b.ns == 1 {
        for w in accel.windows(2) {
            advance(w[0], w[1]);
        }
    } else {
        let ns = b.ns;
        for w in accel.windows(2) {
            // Sub-steps of the line from w[0] to w[1], the input at each formed as the
            // reference forms it, so both see the same numbers.
            let mut a0 = w[0];
            for j in 1..=ns {
                let a1 = reference::interpolate(w[0], w[1], j, ns);
                advance(a0, a1);
                a0 = a1;
            }
        }
    }
    [sd, sv, sa]
}

/// `--peaks exact` for one oscillator: the recurrence over the samples, its state read at
/// each, and inside a step only where f can turn inside it and the step's bound passes
/// the running peak, or `floor` where that is higher: a lower bound of the result (the
/// peaks read at the samples, which the continuous maximum cannot be below), so that only
/// the crests that can decide the result are searched. Equal to the reference's (which
/// searches every step) to rounding: a step skipped holds no value above the result.
pub fn exact_oscillator_peaks(osc: Oscillator, dt_s: f64, accel: &[f64], floor: Peaks) -> Peaks {
    if osc.period_s == 0.0 {
        return rigid_peaks(accel);
    }
    let c = coefficients::exact(osc, dt_s);
    let a = c.a();
    let within = WithinStep::new(osc, dt_s);
    let (mut u, mut v) = (0.0_f64, 0.0_f64);
    let mut peak = [0.0_f64; 3];
    let floor = [floor.sd_m, floor.sv_mps, floor.sa_mps2];
    for w in accel.windows(2) {
        let (ak, ak1) = (w[0], w[1]);
        let (u1, v1) = (
            a[0][0] * u + a[0][1] * v + c.b0[0] * ak + c.b1[0] * ak1,
            a[1][0] * u + a[1][1] * v + c.b0[1] * ak + c.b1[1] * ak1,
        );
        let at = c.two_xi_omega * v1 + c.omega2 * u1;
        peak[0] = peak[0].max(u1.abs());
        peak[1] = peak[1].max(v1.abs());
        peak[2] = peak[2].max(at.abs());
        // Inside the step only where f can turn there (a sign test on the ends' f' and
        // f'') and a bound of |f| over the step passes the running peak.
        for ((q, p), fl) in Quantity::ALL.into_iter().zip(peak.iter_mut()).zip(floor) {
            if within.may_peak_inside(q, (u, v), (u1, v1), ak, ak1)
                && within.exceeds(q, u, v, ak, ak1, p.max(fl))
            {
                *p = p.max(within.extremum(q, u, v, ak, ak1).value.abs());
            }
        }
        (u, v) = (u1, v1);
    }
    Peaks {
        sd_m: peak[0],
        sv_mps: peak[1],
        sa_mps2: peak[2],
    }
}

#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx512f,fma")]
fn run_block_avx512(b: &Block, accel: &[f64]) -> [[f64; LANES]; 3] {
    run_block_generic::<true, LANES>(b, accel)
}

#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2,fma")]
fn run_block_avx2(b: &Block, accel: &[f64]) -> [[f64; LANES]; 3] {
    run_block_generic::<true, AVX2_PASS>(b, accel)
}

/// The instruction set the block loop runs with on this CPU.
pub fn simd_level() -> &'static str {
    #[cfg(target_arch = "x86_64")]
    {
        if std::arch::is_x86_feature_detected!("avx512f")
            && std::arch::is_x86_feature_detected!("fma")
        {
            return "avx512+fma";
        }
        if std::arch::is_x86_feature_detected!("avx2") && std::arch::is_x86_feature_detected!("fma")
        {
            return "avx2+fma";
        }
    }
    "baseline"
}

fn run_block(b: &Block, accel: &[f64]) -> [[f64; LANES]; 3] {
    #[cfg(target_arch = "x86_64")]
    {
        let fma = std::arch::is_x86_feature_detected!("fma");
        if fma && std::arch::is_x86_feature_detected!("avx512f") {
            // SAFETY: the CPU has AVX-512F and FMA (checked just above).
            return unsafe { run_block_avx512(b, accel) };
        }
        if fma && std::arch::is_x86_feature_detected!("avx2") {
            // SAFETY: the CPU has AVX2 and FMA (checked just above).
            return unsafe { run_block_avx2(b, accel) };
        }
    }
    run_block_generic::<false, LANES>(b, accel)
}

/// A record's excitation and the coefficient blocks of its time step.
type Prepared<'a> = (Cow<'a, [f64]>, Arc<Vec<Block>>);

/// The fast CPU backend.
#[derive(Debug, Clone, Default)]
pub struct CpuBackend;

impl CpuBackend {
    /// Exact-method peaks for a batch: rayon over all (record, block) pairs, so a batch of
    /// one long record still uses every thread.
    fn exact_batch(
        &self,
        records: &[Record],
        grid: &OscillatorGrid,
        tail_s: f64,
        mode: PeakMode,
    ) -> Vec<RecordPeaks> {
        if mode == PeakMode::Exact {
            return self.continuous_batch(records, grid, tail_s);
        }
        // Coefficients depend on dt only: suites mostly share a handful of time steps, so
        // build each distinct dt's blocks once (1000 records at one dt: 5 % of run time saved).
        let mut by_dt: HashMap<u64, Arc<Vec<Block>>> = HashMap::new();
        for r in records {
            by_dt
                .entry(r.dt_s.to_bits())
                .or_insert_with(|| Arc::new(blocks(grid, r.dt_s, mode)));
        }
        let prepared: Vec<Prepared<'_>> = records
            .par_iter()
            .map(|r| (excitation(r, tail_s), by_dt[&r.dt_s.to_bits()].clone()))
            .collect();
        let tasks: Vec<(usize, usize)> = prepared
            .iter()
            .enumerate()
            .flat_map(|(ri, (_, bs))| (0..bs.len()).map(move |bi| (ri, bi)))
            .collect();
        let results: Vec<(usize, usize, [[f64; LANES]; 3])> = tasks
            .par_iter()
            .map(|&(ri, bi)| {
                let (accel, bs) = &prepared[ri];
                (ri, bi, run_block(&bs[bi], accel))
            })
            .collect();
        let mut out: Vec<RecordPeaks> = prepared
            .iter()
            .map(|(accel, _)| {
                // Rigid oscillators (T = 0) first; the blocks fill the rest.
                let rigid = rigid_peaks(accel);
                (0..grid.len())
                    .map(|i| {
                        if grid.oscillator(i).period_s == 0.0 {
                            rigid
                        } else {
                            Peaks::default()
                        }
                    })
                    .collect()
            })
            .collect();
        for (ri, bi, [sd, sv, sa]) in results {
            let b = &prepared[ri].1[bi];
            for l in 0..LANES {
                if let Some(i) = b.index[l] {
                    out[ri][i] = Peaks {
                        sd_m: sd[l],
                        sv_mps: sv[l],
                        sa_mps2: sa[l],
                    };
                }
            }
        }
        out
    }

    /// `--peaks exact`: the peaks at the samples first (the block loop, cheap), then rayon
    /// over all (record, oscillator) pairs, one oscillator at a time, the sample peaks as
    /// the floor below which no step is searched ([`exact_oscillator_peaks`]).
    fn continuous_batch(
        &self,
        records: &[Record],
        grid: &OscillatorGrid,
        tail_s: f64,
    ) -> Vec<RecordPeaks> {
        let at_samples = self.exact_batch(records, grid, tail_s, PeakMode::Samples);
        let accel: Vec<Cow<'_, [f64]>> =
            records.par_iter().map(|r| excitation(r, tail_s)).collect();
        let tasks: Vec<(usize, usize)> = (0..records.len())
            .flat_map(|ri| (0..grid.len()).map(move |i| (ri, i)))
            .collect();
        let peaks: Vec<Peaks> = tasks
            .par_iter()
            .map(|&(ri, i)| {
                let osc = grid.oscillator(i);
                exact_oscillator_peaks(osc, records[ri].dt_s, &accel[ri], at_samples[ri][i])
            })
            .collect();
        peaks
            .chunks(grid.len().max(1))
            .map(|c| c.to_vec())
            .collect()
    }
}

impl Backend for CpuBackend {
    fn describe(&self) -> String {
        // The pass width run_block picks: 8 lanes a pass with AVX2 alone, else the block.
        let pass = if simd_level() == "avx2+fma" {
            AVX2_PASS
        } else {
            LANES
        };
        format!(
            "cpu (f64, {} threads, {}, {} oscillators per block, {pass} a pass)",
            rayon::current_num_threads(),
            simd_level(),
            LANES
        )
    }

    fn compute(
        &self,
        records: &[Record],
        grid: &OscillatorGrid,
        opts: &ResponseOptions,
    ) -> Result<Vec<Result<RecordPeaks, ResponseError>>, ResponseError> {
        match opts.method {
            Method::Exact => Ok(self
                .exact_batch(records, grid, opts.tail_s, opts.peaks)
                .into_iter()
                .map(Ok)
                .collect()),
            Method::NewmarkAverage | Method::NewmarkLinear => Ok(records
                .par_iter()
                .map(|r| newmark::record_peaks(r, grid, opts))
                .collect()),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::bench::broadband_record;
    use crate::response::compare;
    use crate::response::reference::ReferenceBackend;

    /// Padding lanes, the rigid oscillator and a grid not a multiple of LANES (24 dynamic
    /// oscillators: one full block and a padded one; under `peer` the short periods split
    /// into blocks of their own sub-step counts, 1 to 20): every oscillator equals the
    /// reference's to 1e-12 relative in every mode (FMA changes the rounding of each step by
    /// half an ulp; the recurrence is stable, so those errors stay ~1e-14; `exact` skips
    /// steps by a bound, the reference searches every step).
    #[test]
    fn fast_equals_reference_on_synthetic_records() {
        let grid = OscillatorGrid::new(
            vec![0.0, 0.01, 0.012, 0.05, 0.1, 0.3, 1.0, 2.5, 7.0, 20.0],
            vec![0.0, 0.05, 0.3, 2.0],
        )
        .unwrap();
        let recs = vec![
            broadband_record("a", 3000, 0.005, 1),
            broadband_record("b", 1200, 0.02, 2),
        ];
        for peaks in [PeakMode::Samples, PeakMode::Peer, PeakMode::Exact] {
            let opts = ResponseOptions {
                tail_s: 1.0,
                peaks,
                ..Default::default()
            };
            let fast = CpuBackend.compute_all(&recs, &grid, &opts).unwrap();
            let slow = ReferenceBackend.compute_all(&recs, &grid, &opts).unwrap();
            let label = format!("fast vs reference, --peaks {peaks}");
            match compare::batches(&label, &recs, &grid, &fast, &slow, 1e-12) {
                Ok(worst) => eprintln!("{label}: {worst}"),
                Err(e) => panic!("{e}"),
            }
        }
    }

    /// Blocks share a sub-step count: under `peer` at dt = 0.01 s, T = 0.01 s (ns = 10),
    /// 0.02 s (5) and 0.5 s (1) land in three blocks, each with its own ns and the
    /// coefficients of dt/ns.
    #[test]
    fn peer_blocks_group_by_substeps() {
        let grid = OscillatorGrid::new(vec![0.01, 0.5, 0.02], vec![0.05]).unwrap();
        let bs = blocks(&grid, 0.01, PeakMode::Peer);
        let got: Vec<(u32, Vec<usize>)> = bs
            .iter()
            .map(|b| (b.ns, b.index.iter().flatten().copied().collect()))
            .collect();
        assert_eq!(got, vec![(10, vec![0]), (1, vec![1]), (5, vec![2])]);
        let c = coefficients::exact(grid.oscillator(2), 0.01 / 5.0);
        assert_eq!(bs[2].b1u[0], c.b1[0]);
        assert!(
            blocks(&grid, 0.01, PeakMode::Samples)
                .iter()
                .all(|b| b.ns == 1)
        );
    }
}
