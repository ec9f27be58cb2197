//! The fast CPU pair backend: both components of [`LANES`] oscillators advanced together,
//! and the angle loop run only at the steps where some angle's peak can grow.
//!
//! Work is split into (pair, block of oscillators) tasks that rayon spreads over the
//! threads, as the single-component backend does ([`crate::response::cpu`]). A block's
//! oscillators share the sub-step count ns (peer mode), so one time loop serves them.
//! `--peaks exact` runs a scalar loop per (pair, oscillator) instead, screened by
//! `within_step`'s bounds ([`exact_oscillator`]).
//!
//! The skip is exact, not an approximation (issue 10): |u_θ| = |u1 cos θ + u2 sin θ| ≤
//! r = √(u1² + u2²) by Cauchy–Schwarz, so at a step where r ≤ m = min over angles of the
//! running peaks no angle's peak can change. Each lane keeps m² (lowered by 1e-12 against
//! the squares' roundings) and the block compares r² with it in one vector compare into a
//! bit mask; only the lanes above it take the angle update, and there every angle is
//! evaluated with the same expression as the reference ([`raise_all`], branch-free and
//! vectorized across angles), so the peaks are the reference's by construction.
//!
//! Cost, measured on `bench::PairWorkload` (independent broadband components, 180 angles,
//! samples): r exceeds m at 26 % of the lane-steps and a peak really grows at 13 %; on the
//! 8 bundled real pairs 21 % and 8.6 %. The update (23 vectors of 8 angles) dominates. A
//! walk from the angle nearest φ = atan2(u2, u1), outward until r |cos(θ − φ)| cannot beat
//! the smallest peak, was tried and measured slower (54 angles evaluated per update, scalar
//! and branchy): the smallest peak is far below most angles' peaks, so the walk rarely
//! stops early. What would pay: a tighter first test than the inscribed circle (an
//! inscribed ellipse of the peaks' polygon, valid for as long as one likes since peaks
//! only grow), and chunk bounds max(|u_θa|, |u_θb|) at a chunk's ends (valid where φ is
//! not inside the chunk) to update only the chunks that can grow.

use std::borrow::Cow;
use std::collections::HashMap;
use std::sync::Arc;

use rayon::prelude::*;

use super::{
    Angles, PairBackend, PairInput, PairPeaks, check_request, rigid_angle_peaks, substep_accel,
};
use crate::grid::OscillatorGrid;
use crate::response::cpu::{CpuBackend, LANES, madd, simd_level};
use crate::response::{PeakMode, ResponseError, ResponseOptions, coefficients};

/// Angles are updated in chunks of this many consecutive ones (one AVX-512 register of
/// f64, two AVX2).
const ANGLE_CHUNK: usize = 8;

/// The most angles the fast backend takes: 1024 (a step of 0.18°); more go to the
/// reference ([`CpuBackend`] refuses them).
const MAX_ANGLES: usize = 1024;

/// cos θ_i and sin θ_i of every angle, padded with zeros to a multiple of [`ANGLE_CHUNK`]:
/// a padding angle's value is 0 and its peak is kept at +∞, so it changes no peak and no
/// minimum.
struct AngleTable {
    n: usize,
    pcos: Vec<f64>,
    psin: Vec<f64>,
}

impl AngleTable {
    fn new(angles: Angles) -> Self {
        let cs = angles.cos_sin();
        let padded = cs.len().div_ceil(ANGLE_CHUNK) * ANGLE_CHUNK;
        AngleTable {
            n: cs.len(),
            pcos: (0..padded)
                .map(|i| cs.get(i).map_or(0.0, |p| p.0))
                .collect(),
            psin: (0..padded)
                .map(|i| cs.get(i).map_or(0.0, |p| p.1))
                .collect(),
        }
    }
}

/// One block of oscillators' coefficients (for the sub-step h = dt/ns), structure of arrays.
#[derive(Clone)]
struct PairBlock {
    ns: u32,
    a11: [f64; LANES],
    a12: [f64; LANES],
    a21: [f64; LANES],
    a22: [f64; LANES],
    b0u: [f64; LANES],
    b0v: [f64; LANES],
    b1u: [f64; LANES],
    b1v: [f64; LANES],
    /// Grid indices of the lanes; `None` for padding lanes (all coefficients 0: their
    /// state stays 0 and never passes the skip test).
    index: [Option<usize>; LANES],
}

/// Blocks for every oscillator of the grid with T > 0 at step `dt_s`, grouped by their
/// sub-step count under `peaks` (in grid order within a group).
fn blocks(grid: &OscillatorGrid, dt_s: f64, peaks: PeakMode) -> Vec<PairBlock> {
    let mut by_ns: Vec<(u32, Vec<usize>)> = Vec::new();
    for i in 0..grid.len() {
        let osc = grid.oscillator(i);
        if osc.period_s == 0.0 {
            continue;
        }
        let ns = peaks.substeps(osc.period_s, dt_s);
        match by_ns.iter_mut().find(|(n, _)| *n == ns) {
            Some((_, v)) => v.push(i),
            None => by_ns.push((ns, vec![i])),
        }
    }
    let mut out = Vec::new();
    for (ns, members) in by_ns {
        for chunk in members.chunks(LANES) {
            let mut b = PairBlock {
                ns,
                a11: [0.0; LANES],
                a12: [0.0; LANES],
                a21: [0.0; LANES],
                a22: [0.0; LANES],
                b0u: [0.0; LANES],
                b0v: [0.0; LANES],
                b1u: [0.0; LANES],
                b1v: [0.0; LANES],
                index: [None; LANES],
            };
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
                b.index[l] = Some(i);
            }
            out.push(b);
        }
    }
    out
}

/// Every angle's peak raised to |x cos θ + y sin θ| where larger (`peaks` padded as
/// [`AngleTable::pcos`]), in chunks of [`ANGLE_CHUNK`] angles that vectorize: returns the
/// new smallest peak and whether any peak grew (the latter computed only where `COUNT`).
#[inline(always)]
fn raise_all<const FMA: bool, const COUNT: bool>(
    peaks: &mut [f64],
    t: &AngleTable,
    x: f64,
    y: f64,
) -> (f64, bool) {
    const C: usize = ANGLE_CHUNK;
    let mut m = [f64::INFINITY; C];
    let mut grew = [false; C];
    // Fixed-size chunks (array references): the form LLVM turns into one vector
    // instruction per operation; over slices it stays scalar.
    for k in 0..peaks.len() / C {
        let p: &mut [f64; C] = (&mut peaks[k * C..k * C + C]).try_into().expect("a chunk");
        let c: &[f64; C] = t.pcos[k * C..k * C + C].try_into().expect("a chunk");
        let s: &[f64; C] = t.psin[k * C..k * C + C].try_into().expect("a chunk");
        let mut v = [0.0_f64; C];
        for q in 0..C {
            v[q] = madd::<FMA>(x, c[q], y * s[q]).abs();
        }
        if COUNT {
            for q in 0..C {
                grew[q] |= v[q] > p[q];
            }
        }
        // Selects, not f64::max/min: their NaN rules block vectorization.
        for q in 0..C {
            p[q] = if v[q] > p[q] { v[q] } else { p[q] };
        }
        for q in 0..C {
            m[q] = if p[q] < m[q] { p[q] } else { m[q] };
        }
    }
    let least = m
        .iter()
        .fold(f64::INFINITY, |a, &b| if b < a { b } else { a });
    (least, grew.iter().any(|&g| g))
}

/// Lane-steps of a block's time loop, and how many of them took the angle update (r above
/// the smallest peak) and really raised a peak: what makes a workload's cost.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct HitCounts {
    pub lane_steps: u64,
    pub updates: u64,
    pub raises: u64,
}

impl std::ops::AddAssign for HitCounts {
    fn add_assign(&mut self, o: Self) {
        self.lane_steps += o.lane_steps;
        self.updates += o.updates;
        self.raises += o.raises;
    }
}

/// The time loop over one block: per lane, the peaks at every angle, `out[l * n + angle]`,
/// and the block's [`HitCounts`].
///
/// Per lane and component the arithmetic is the single-component backend's recurrence
/// (the input terms formed off the u, v dependency chain, multiply-adds fused where the CPU
/// has FMA), so the states equal the reference's to rounding. The lanes' test of r against
/// their smallest peak is one compare across the block into a bit mask (no branch per
/// lane, whose outcome is random at a quarter of the lane-steps); only the lanes above it
/// take the angle update.
#[inline(always)]
fn run_block_generic<const FMA: bool, const COUNT: bool>(
    b: &PairBlock,
    h1: &[f64],
    h2: &[f64],
    t: &AngleTable,
) -> (Vec<f64>, HitCounts) {
    let n = t.n;
    let np = t.pcos.len();
    let mut peaks = vec![0.0_f64; LANES * np];
    for l in 0..LANES {
        peaks[l * np + n..(l + 1) * np].fill(f64::INFINITY);
    }
    let (mut u1, mut v1) = ([0.0_f64; LANES], [0.0_f64; LANES]);
    let (mut u2, mut v2) = ([0.0_f64; LANES], [0.0_f64; LANES]);
    // Per lane, the square of the smallest running peak over angles, lowered by 1e-12 so
    // that r² > min2 holds wherever r exceeds that peak despite the squares' roundings.
    let mut min2 = [0.0_f64; LANES];
    let ns = b.ns;
    let mut counts = HitCounts::default();
    for k in 0..h1.len().saturating_sub(1) {
        for j in 0..ns {
            let p0 = substep_accel(h1[k], h1[k + 1], j, ns);
            let p1 = substep_accel(h1[k], h1[k + 1], j + 1, ns);
            let q0 = substep_accel(h2[k], h2[k + 1], j, ns);
            let q1 = substep_accel(h2[k], h2[k + 1], j + 1, ns);
            let mut r2 = [0.0_f64; LANES];
            for l in 0..LANES {
                let lu1 = madd::<FMA>(b.b0u[l], p0, b.b1u[l] * p1);
                let lv1 = madd::<FMA>(b.b0v[l], p0, b.b1v[l] * p1);
                let lu2 = madd::<FMA>(b.b0u[l], q0, b.b1u[l] * q1);
                let lv2 = madd::<FMA>(b.b0v[l], q0, b.b1v[l] * q1);
                let nu1 = madd::<FMA>(b.a11[l], u1[l], madd::<FMA>(b.a12[l], v1[l], lu1));
                let nv1 = madd::<FMA>(b.a21[l], u1[l], madd::<FMA>(b.a22[l], v1[l], lv1));
                let nu2 = madd::<FMA>(b.a11[l], u2[l], madd::<FMA>(b.a12[l], v2[l], lu2));
                let nv2 = madd::<FMA>(b.a21[l], u2[l], madd::<FMA>(b.a22[l], v2[l], lv2));
                u1[l] = nu1;
                v1[l] = nv1;
                u2[l] = nu2;
                v2[l] = nv2;
                r2[l] = madd::<FMA>(nu1, nu1, nu2 * nu2);
            }
            let mut mask = 0_u32;
            for l in 0..LANES {
                mask |= ((r2[l] > min2[l]) as u32) << l;
            }
            if COUNT {
                counts.updates += mask.count_ones() as u64;
            }
            while mask != 0 {
                let l = mask.trailing_zeros() as usize;
                mask &= mask - 1;
                let (m, raised) =
                    raise_all::<FMA, COUNT>(&mut peaks[l * np..(l + 1) * np], t, u1[l], u2[l]);
                if COUNT {
                    counts.raises += raised as u64;
                }
                min2[l] = (m * m) * (1.0 - 1e-12);
            }
        }
    }
    let live = b.index.iter().filter(|i| i.is_some()).count() as u64;
    counts.lane_steps = live * h1.len().saturating_sub(1) as u64 * ns as u64;
    (peaks, counts)
}

#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx512f,fma")]
fn run_block_avx512<const COUNT: bool>(
    b: &PairBlock,
    h1: &[f64],
    h2: &[f64],
    t: &AngleTable,
) -> (Vec<f64>, HitCounts) {
    run_block_generic::<true, COUNT>(b, h1, h2, t)
}

#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2,fma")]
fn run_block_avx2<const COUNT: bool>(
    b: &PairBlock,
    h1: &[f64],
    h2: &[f64],
    t: &AngleTable,
) -> (Vec<f64>, HitCounts) {
    run_block_generic::<true, COUNT>(b, h1, h2, t)
}

fn run_block<const COUNT: bool>(
    b: &PairBlock,
    h1: &[f64],
    h2: &[f64],
    t: &AngleTable,
) -> (Vec<f64>, HitCounts) {
    #[cfg(target_arch = "x86_64")]
    {
        let fma = std::arch::is_x86_feature_detected!("fma");
        if fma && std::arch::is_x86_feature_detected!("avx512f") {
            // SAFETY: the CPU has AVX-512F and FMA (checked just above).
            return unsafe { run_block_avx512::<COUNT>(b, h1, h2, t) };
        }
        if fma && std::arch::is_x86_feature_detected!("avx2") {
            // SAFETY: the CPU has AVX2 and FMA (checked just above).
            return unsafe { run_block_avx2::<COUNT>(b, h1, h2, t) };
        }
    }
    run_block_generic::<false, COUNT>(b, h1, h2, t)
}

/// A pair's excitation and the blocks of its time step; or why it cannot be computed.
type Prepared<'a> = Result<(Cow<'a, [f64]>, Cow<'a, [f64]>, Arc<Vec<PairBlock>>), ResponseError>;

/// Pair peaks for a batch (exact method; `samples` and `peer`): rayon over every
/// (pair, block), so a batch of one pair still uses every thread. With the batch's
/// [`HitCounts`], summed.
fn pair_batch(
    pairs: &[PairInput],
    grid: &OscillatorGrid,
    opts: &ResponseOptions,
    angles: Angles,
    count: bool,
) -> (Vec<Result<PairPeaks, ResponseError>>, HitCounts) {
    let table = AngleTable::new(angles);
    let n = table.n;
    // Coefficients depend on dt only: build each distinct dt's blocks once.
    let mut by_dt: HashMap<u64, Arc<Vec<PairBlock>>> = HashMap::new();
    for p in pairs {
        if p.check(opts.tail_s).is_ok() {
            by_dt
                .entry(p.dt_s.to_bits())
                .or_insert_with(|| Arc::new(blocks(grid, p.dt_s, opts.peaks)));
        }
    }
    let prepared: Vec<Prepared<'_>> = pairs
        .par_iter()
        .map(|p| {
            p.check(opts.tail_s)?;
            let (h1, h2) = p.excitation(opts.tail_s);
            Ok((h1, h2, by_dt[&p.dt_s.to_bits()].clone()))
        })
        .collect();
    let tasks: Vec<(usize, usize)> = prepared
        .iter()
        .enumerate()
        .filter_map(|(pi, p)| p.as_ref().ok().map(|(_, _, bs)| (pi, bs.len())))
        .flat_map(|(pi, nb)| (0..nb).map(move |bi| (pi, bi)))
        .collect();
    let results: Vec<(usize, usize, (Vec<f64>, HitCounts))> = tasks
        .par_iter()
        .map(|&(pi, bi)| {
            let Ok((h1, h2, bs)) = &prepared[pi] else {
                unreachable!("tasks are made for prepared pairs only")
            };
            let out = if count {
                run_block::<true>(&bs[bi], h1, h2, &table)
            } else {
                run_block::<false>(&bs[bi], h1, h2, &table)
            };
            (pi, bi, out)
        })
        .collect();
    let has_rigid = grid.periods_s.contains(&0.0);
    let mut out: Vec<Result<PairPeaks, ResponseError>> = prepared
        .par_iter()
        .map(|p| {
            let (h1, h2, _) = p.as_ref().map_err(Clone::clone)?;
            let mut sd_m = vec![0.0; grid.len() * n];
            if has_rigid {
                // The same for every damping: computed once.
                let rigid = rigid_angle_peaks(h1, h2, &angles.cos_sin());
                for i in 0..grid.len() {
                    if grid.oscillator(i).period_s == 0.0 {
                        sd_m[i * n..(i + 1) * n].copy_from_slice(&rigid);
                    }
                }
            }
            Ok(PairPeaks { n_angles: n, sd_m })
        })
        .collect();
    let np = table.pcos.len();
    let mut counts = HitCounts::default();
    for (pi, bi, (peaks, c)) in results {
        counts += c;
        let Ok((_, _, bs)) = &prepared[pi] else {
            unreachable!("results are for prepared pairs only")
        };
        let Ok(dest) = &mut out[pi] else {
            unreachable!("prepared pairs have peaks")
        };
        for (l, index) in bs[bi].index.iter().enumerate() {
            if let Some(i) = *index {
                dest.sd_m[i * n..(i + 1) * n].copy_from_slice(&peaks[l * np..l * np + n]);
            }
        }
    }
    (out, counts)
}

/// How often the fast backend's angle update runs on `pairs` (`samples` or `peer`; the
/// pairs' peaks computed and dropped): for `quakespec bench --pairs`, which reports it
/// beside the speed, since the update's frequency is what a workload's cost depends on.
pub fn hit_counts(
    pairs: &[PairInput],
    grid: &OscillatorGrid,
    opts: &ResponseOptions,
    angles: Angles,
) -> Result<HitCounts, ResponseError> {
    check_request(opts, angles, "cpu pair")?;
    if opts.peaks == PeakMode::Exact {
        return Err(ResponseError::Unsupported(
            "hit counts are kept for --peaks samples and peer only".into(),
        ));
    }
    if angles.n as usize > MAX_ANGLES {
        return Err(too_many_angles(angles));
    }
    Ok(pair_batch(pairs, grid, opts, angles, true).1)
}

fn too_many_angles(angles: Angles) -> ResponseError {
    ResponseError::Unsupported(format!(
        "--angles {}: the cpu pair backend takes at most {} angles: give fewer",
        angles.n, MAX_ANGLES
    ))
}

/// `--peaks exact` for one oscillator: the reference's recurrence (so the states are the
/// reference's, bit for bit), and per step two exact screens before any root finding
/// (`within_step`'s bounds, never below the true maxima): a step whose bound on
/// max √(u1² + u2²) is at most the smallest peak over angles is skipped whole; otherwise
/// an angle whose own bound on max |u_θ| is at most its peak is. The maxima computed are
/// the reference's own calls, so the peaks equal the reference's.
fn exact_oscillator(
    osc: crate::grid::Oscillator,
    dt_s: f64,
    h1: &[f64],
    h2: &[f64],
    cos_sin: &[(f64, f64)],
) -> Vec<f64> {
    use crate::response::reference::step;
    use crate::response::within_step::{Quantity, WithinStep};
    let ws = WithinStep::new(osc, dt_s);
    let c = coefficients::exact(osc, dt_s);
    let a = c.a();
    let (mut x1, mut x2) = ((0.0_f64, 0.0_f64), (0.0_f64, 0.0_f64));
    let mut out = vec![0.0_f64; cos_sin.len()];
    let mut smallest = 0.0_f64;
    for k in 0..h1.len().saturating_sub(1) {
        let radius = ws.bound_radius_u(
            [x1.0, x2.0],
            [x1.1, x2.1],
            [h1[k], h2[k]],
            [h1[k + 1], h2[k + 1]],
        );
        if radius > smallest {
            for (p, &(cos, sin)) in out.iter_mut().zip(cos_sin) {
                let (u0, v0) = (x1.0 * cos + x2.0 * sin, x1.1 * cos + x2.1 * sin);
                let (a0, a1) = (h1[k] * cos + h2[k] * sin, h1[k + 1] * cos + h2[k + 1] * sin);
                if ws.bound_abs(Quantity::Displacement, u0, v0, a0, a1) > *p {
                    *p = p.max(ws.max_abs_u(u0, v0, a0, a1));
                }
            }
            smallest = out.iter().fold(f64::INFINITY, |m, &p| m.min(p));
        }
        x1 = step(&a, &c, x1, h1[k], h1[k + 1]);
        x2 = step(&a, &c, x2, h2[k], h2[k + 1]);
    }
    out
}

/// Pair peaks for a batch under `--peaks exact`: rayon over every (pair, oscillator).
fn exact_batch(
    pairs: &[PairInput],
    grid: &OscillatorGrid,
    opts: &ResponseOptions,
    angles: Angles,
) -> Vec<Result<PairPeaks, ResponseError>> {
    let cos_sin = angles.cos_sin();
    let n = cos_sin.len();
    pairs
        .par_iter()
        .map(|p| {
            p.check(opts.tail_s)?;
            let (h1, h2) = p.excitation(opts.tail_s);
            let rigid = rigid_angle_peaks(&h1, &h2, &cos_sin);
            let per_osc: Vec<Vec<f64>> = (0..grid.len())
                .into_par_iter()
                .map(|i| {
                    let osc = grid.oscillator(i);
                    if osc.period_s == 0.0 {
                        rigid.clone()
                    } else {
                        exact_oscillator(osc, p.dt_s, &h1, &h2, &cos_sin)
                    }
                })
                .collect();
            Ok(PairPeaks {
                n_angles: n,
                sd_m: per_osc.concat(),
            })
        })
        .collect()
}

impl PairBackend for CpuBackend {
    fn describe(&self) -> String {
        format!(
            "cpu pairs (f64, {} threads, {}, {} oscillators per block, angles updated only where a peak can grow)",
            rayon::current_num_threads(),
            simd_level(),
            LANES
        )
    }

    fn compute_pairs(
        &self,
        pairs: &[PairInput],
        grid: &OscillatorGrid,
        opts: &ResponseOptions,
        angles: Angles,
    ) -> Result<Vec<Result<PairPeaks, ResponseError>>, ResponseError> {
        check_request(opts, angles, "cpu pair")?;
        if angles.n as usize > MAX_ANGLES {
            return Err(too_many_angles(angles));
        }
        if opts.peaks == PeakMode::Exact {
            return Ok(exact_batch(pairs, grid, opts, angles));
        }
        Ok(pair_batch(pairs, grid, opts, angles, false).0)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::bench::broadband_record;
    use crate::response::pairs::compare_peaks;
    use crate::response::pairs::reference::PairReferenceBackend;

    fn synthetic_pairs() -> Vec<PairInput> {
        let mk = |id: &str, n: usize, dt: f64, s: u64| PairInput {
            id: id.into(),
            dt_s: dt,
            h1_mps2: broadband_record(id, n, dt, s).accel_mps2,
            h2_mps2: broadband_record(id, n, dt, s + 100).accel_mps2,
        };
        let a = mk("a", 2000, 0.005, 1);
        // (a, a): polarized at 45°, RotD00 = 0, so the skip never applies (its worst case).
        let same = PairInput {
            id: "same".into(),
            h2_mps2: a.h1_mps2.clone(),
            ..a.clone()
        };
        vec![a, mk("b", 900, 0.02, 2), same]
    }

    /// Every angle of every oscillator equals the every-angle-every-step reference to 1e-12
    /// of its largest peak over angles ([`compare_peaks`]; FMA rounds each state update and each rotation once instead of twice; the
    /// recurrence is stable, so the differences stay ~1e-14), in samples and peer, with a
    /// tail, rigid oscillators, padding lanes and an odd angle count (padding angles); and in
    /// exact, where the screens must never skip a step or angle that raises a peak.
    #[test]
    fn fast_equals_reference_on_synthetic_pairs() {
        let grid = OscillatorGrid::new(
            vec![0.0, 0.01, 0.022, 0.05, 0.1, 0.3, 1.0, 2.5, 7.0, 20.0],
            vec![0.0, 0.05, 0.3],
        )
        .unwrap();
        let pairs = synthetic_pairs();
        for peaks in [PeakMode::Samples, PeakMode::Peer, PeakMode::Exact] {
            // Exact's reference finds the maximum inside every step at every angle (root
            // finding, ~1 µs each): the odd angle count alone keeps the test short.
            let counts: &[u32] = if peaks == PeakMode::Exact {
                &[37]
            } else {
                &[180, 37]
            };
            for angles in counts.iter().map(|&n| Angles { n }) {
                let opts = ResponseOptions {
                    tail_s: 1.0,
                    peaks,
                    ..Default::default()
                };
                let fast = CpuBackend
                    .compute_pairs(&pairs, &grid, &opts, angles)
                    .unwrap();
                let slow = PairReferenceBackend
                    .compute_pairs(&pairs, &grid, &opts, angles)
                    .unwrap();
                for ((p, f), s) in pairs.iter().zip(fast).zip(slow) {
                    let label = format!("fast vs reference, {peaks}, {} angles", angles.n);
                    let worst = compare_peaks(
                        &label,
                        &p.id,
                        &grid,
                        angles,
                        &f.unwrap(),
                        &s.unwrap(),
                        1e-12,
                    )
                    .unwrap_or_else(|e| panic!("{e}"));
                    eprintln!("{label}, pair {}: worst {worst:.2e}", p.id);
                }
            }
        }
    }

    /// The hit counts `quakespec bench --pairs` prints: one lane-step per (pair, T > 0
    /// oscillator, sub-step), so samples counts the pair-oscillator-steps of the grid less
    /// its rigid oscillators and peer more; no raise without an update.
    #[test]
    fn hit_counts_count_lane_steps() {
        let grid = OscillatorGrid::new(vec![0.0, 0.01, 0.1, 1.0], vec![0.05, 0.2]).unwrap();
        let flexible = OscillatorGrid::new(vec![0.01, 0.1, 1.0], vec![0.05, 0.2]).unwrap();
        let pairs = synthetic_pairs();
        let angles = Angles::default();
        let at = |peaks| ResponseOptions {
            peaks,
            ..Default::default()
        };
        let s = hit_counts(&pairs, &grid, &at(PeakMode::Samples), angles).unwrap();
        assert_eq!(
            s.lane_steps,
            super::super::pair_oscillator_steps(&pairs, &flexible, 0.0)
        );
        assert!(s.raises <= s.updates && s.updates <= s.lane_steps, "{s:?}");
        let p = hit_counts(&pairs, &grid, &at(PeakMode::Peer), angles).unwrap();
        assert!(p.lane_steps > s.lane_steps, "{p:?} vs {s:?}");
        assert!(p.raises <= p.updates && p.updates <= p.lane_steps, "{p:?}");
    }

    /// A pair that cannot be computed fails alone; the batch's others are computed.
    #[test]
    fn one_bad_pair_fails_alone() {
        let grid = OscillatorGrid::new(vec![0.0, 0.5], vec![0.05]).unwrap();
        let mut pairs = synthetic_pairs();
        pairs[1].h2_mps2.pop();
        let out = CpuBackend
            .compute_pairs(
                &pairs,
                &grid,
                &ResponseOptions::default(),
                Angles::default(),
            )
            .unwrap();
        assert!(out[0].is_ok() && out[2].is_ok());
        let e = out[1].as_ref().unwrap_err().to_string();
        assert!(e.contains("pair b: h1 has 900 samples and h2 899"), "{e}");
    }
}
