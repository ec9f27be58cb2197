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
//! running peaks no angle's peak can change. Each lane keeps m² and compares r² with it;
//! the angle update runs for the lanes above it only, and there scans only the chunks of
//! angles whose own bound says they can grow ([`raise_angles`]).
//!
//! Cost, measured on `bench::PairWorkload` (independent broadband components, 180
//! angles, samples): r exceeds m at 26.5 % of the lane-steps, a peak really grows at 13 %,
//! and a hit scans 6 of the 23 chunks. The angle update dominates (97 % of the time), so
//! this backend is ~5–7× the reference, not the 1e9 pair-oscillator-steps/s: that
//! needs a tighter first test (an inscribed ellipse of the peaks' hull instead of their
//! inscribed circle) and an update that finds the one arc of angles a step raises
//! without testing every chunk.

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

/// Angles are processed in chunks of this many consecutive ones (one AVX-512 register of
/// f64, two AVX2): the angle table is padded to a multiple of it by repeating angle 0 (as
/// 180°, the same line), whose peak is then held twice (harmless: a repeated value changes
/// neither a maximum nor a minimum).
const ANGLE_CHUNK: usize = 8;

/// The most chunks of angles the fast backend takes: 1024 angles (a step of 0.18°); more
/// go to the reference ([`CpuBackend`] refuses them).
const MAX_CHUNKS: usize = 128;

/// cos θ and sin θ of every angle, padded to a multiple of [`ANGLE_CHUNK`]; and per chunk
/// its centre θc and a bound on how far its angles are from it: every θ of chunk k is
/// within δ_k of θc_k (mod 180°).
struct AngleTable {
    n: usize,
    cos: Vec<f64>,
    sin: Vec<f64>,
    /// cos θc and sin θc per chunk.
    centre_cos: Vec<f64>,
    centre_sin: Vec<f64>,
    /// sin δ per chunk (1 when δ ≥ 90°), raised by a few roundings' worth so the bound of
    /// [`raise_angles`] holds for computed values too.
    spread: Vec<f64>,
}

impl AngleTable {
    fn new(angles: Angles) -> Self {
        let cs = angles.cos_sin();
        let n = cs.len();
        let padded = n.div_ceil(ANGLE_CHUNK) * ANGLE_CHUNK;
        let at = |i: usize| cs[if i < n { i } else { 0 }];
        let deg = |i: usize| if i < n { angles.deg(i) } else { 180.0 };
        let (mut centre_cos, mut centre_sin, mut spread) = (vec![], vec![], vec![]);
        for k in 0..padded / ANGLE_CHUNK {
            let lo = deg(k * ANGLE_CHUNK);
            let hi = deg(k * ANGLE_CHUNK + ANGLE_CHUNK - 1);
            let centre = ((lo + hi) / 2.0).to_radians();
            let half = ((hi - lo) / 2.0).to_radians();
            centre_cos.push(centre.cos());
            centre_sin.push(centre.sin());
            spread.push(if half >= std::f64::consts::FRAC_PI_2 {
                1.0
            } else {
                half.sin() + 1e-12
            });
        }
        AngleTable {
            n,
            cos: (0..padded).map(|i| at(i).0).collect(),
            sin: (0..padded).map(|i| at(i).1).collect(),
            centre_cos,
            centre_sin,
            spread,
        }
    }

    fn padded(&self) -> usize {
        self.cos.len()
    }

    fn chunks(&self) -> usize {
        self.centre_cos.len()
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

/// Lane `l`'s angle update at a step where r exceeds its smallest peak: every angle's peak
/// raised to |x cos θ + y sin θ| where larger; `chunk_min` holds the lane's smallest peak
/// per chunk and is kept; returns the new smallest peak over all angles.
///
/// A chunk is scanned only where its angles can grow. With p = u·e(θc) and
/// q = u·e(θc + 90°), u_θ = p cos(θ − θc) + q sin(θ − θc), so for |θ − θc| ≤ δ,
/// |u_θ| ≤ |p| + |q| sin δ: where that is at most the chunk's smallest peak, no peak of the
/// chunk changes (exact, like the test on r). The angles a step raises form one arc (the
/// directions that separate u from the hull of the past ±states, whose support function
/// the peaks are), so a step scans one or two chunks, not all.
#[inline(always)]
fn raise_angles<const FMA: bool>(
    peaks: &mut [f64],
    chunk_min: &mut [f64],
    t: &AngleTable,
    x: f64,
    y: f64,
) -> f64 {
    // The chunks' bounds first, in a loop of its own that vectorizes across chunks.
    let nc = t.chunks();
    let mut grows = [false; MAX_CHUNKS];
    for k in 0..nc {
        let p = madd::<FMA>(x, t.centre_cos[k], y * t.centre_sin[k]).abs();
        let q = madd::<FMA>(y, t.centre_cos[k], -(x * t.centre_sin[k])).abs();
        let bound = madd::<FMA>(q, t.spread[k], p * (1.0 + 1e-12));
        grows[k] = bound > chunk_min[k];
    }
    let mut smallest = f64::INFINITY;
    for k in 0..nc {
        if grows[k] {
            let at = k * ANGLE_CHUNK;
            let (p, c, s) = (
                &mut peaks[at..at + ANGLE_CHUNK],
                &t.cos[at..at + ANGLE_CHUNK],
                &t.sin[at..at + ANGLE_CHUNK],
            );
            let mut m = f64::INFINITY;
            for q in 0..ANGLE_CHUNK {
                let val = madd::<FMA>(x, c[q], y * s[q]).abs();
                // Selects, not f64::max/min: their NaN rules block vectorization.
                let np = if val > p[q] { val } else { p[q] };
                p[q] = np;
                m = if np < m { np } else { m };
            }
            chunk_min[k] = m;
        }
        smallest = if chunk_min[k] < smallest {
            chunk_min[k]
        } else {
            smallest
        };
    }
    smallest
}

/// The time loop over one block: per lane, the peaks at every (padded) angle,
/// `out[l * padded + angle]`.
///
/// Per lane and component the arithmetic is the single-component backend's recurrence
/// (the input terms formed off the u, v dependency chain, multiply-adds fused where the CPU
/// has FMA), so the states equal the reference's to rounding.
#[inline(always)]
fn run_block_generic<const FMA: bool>(
    b: &PairBlock,
    h1: &[f64],
    h2: &[f64],
    t: &AngleTable,
) -> Vec<f64> {
    let np = t.padded();
    let mut peaks = vec![0.0_f64; LANES * np];
    let (mut u1, mut v1) = ([0.0_f64; LANES], [0.0_f64; LANES]);
    let (mut u2, mut v2) = ([0.0_f64; LANES], [0.0_f64; LANES]);
    // Per lane, the square of the smallest running peak over angles, and the smallest per
    // chunk of angles.
    let mut min2 = [0.0_f64; LANES];
    let nc = t.chunks();
    let mut chunk_min = vec![0.0_f64; LANES * nc];
    let ns = b.ns;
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
            let mut any = false;
            for l in 0..LANES {
                any |= r2[l] > min2[l];
            }
            if any {
                for l in 0..LANES {
                    if r2[l] > min2[l] {
                        let m = raise_angles::<FMA>(
                            &mut peaks[l * np..(l + 1) * np],
                            &mut chunk_min[l * nc..(l + 1) * nc],
                            t,
                            u1[l],
                            u2[l],
                        );
                        min2[l] = m * m;
                    }
                }
            }
        }
    }
    peaks
}

#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx512f,fma")]
fn run_block_avx512(b: &PairBlock, h1: &[f64], h2: &[f64], t: &AngleTable) -> Vec<f64> {
    run_block_generic::<true>(b, h1, h2, t)
}

#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2,fma")]
fn run_block_avx2(b: &PairBlock, h1: &[f64], h2: &[f64], t: &AngleTable) -> Vec<f64> {
    run_block_generic::<true>(b, h1, h2, t)
}

fn run_block(b: &PairBlock, h1: &[f64], h2: &[f64], t: &AngleTable) -> Vec<f64> {
    #[cfg(target_arch = "x86_64")]
    {
        let fma = std::arch::is_x86_feature_detected!("fma");
        if fma && std::arch::is_x86_feature_detected!("avx512f") {
            // SAFETY: the CPU has AVX-512F and FMA (checked just above).
            return unsafe { run_block_avx512(b, h1, h2, t) };
        }
        if fma && std::arch::is_x86_feature_detected!("avx2") {
            // SAFETY: the CPU has AVX2 and FMA (checked just above).
            return unsafe { run_block_avx2(b, h1, h2, t) };
        }
    }
    run_block_generic::<false>(b, h1, h2, t)
}

/// A pair's excitation and the blocks of its time step; or why it cannot be computed.
type Prepared<'a> = Result<(Cow<'a, [f64]>, Cow<'a, [f64]>, Arc<Vec<PairBlock>>), ResponseError>;

/// Pair peaks for a batch (exact method; `samples` and `peer`): rayon over every
/// (pair, block), so a batch of one pair still uses every thread.
fn pair_batch(
    pairs: &[PairInput],
    grid: &OscillatorGrid,
    opts: &ResponseOptions,
    angles: Angles,
) -> Vec<Result<PairPeaks, ResponseError>> {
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
    let results: Vec<(usize, usize, Vec<f64>)> = tasks
        .par_iter()
        .map(|&(pi, bi)| {
            let Ok((h1, h2, bs)) = &prepared[pi] else {
                unreachable!("tasks are made for prepared pairs only")
            };
            (pi, bi, run_block(&bs[bi], h1, h2, &table))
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
    let np = table.padded();
    for (pi, bi, peaks) in results {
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
    out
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
        if angles.n as usize > MAX_CHUNKS * ANGLE_CHUNK {
            return Err(ResponseError::Unsupported(format!(
                "--angles {}: the cpu pair backend takes at most {} angles: give fewer",
                angles.n,
                MAX_CHUNKS * ANGLE_CHUNK
            )));
        }
        if opts.peaks == PeakMode::Exact {
            return Ok(exact_batch(pairs, grid, opts, angles));
        }
        Ok(pair_batch(pairs, grid, opts, angles))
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
