//! The fast CPU pair backend: both components of [`LANES`] oscillators advanced together,
//! and the angle loop run only at the steps where some angle's peak can grow.
//!
//! Work is split into (pair, block of oscillators) tasks that rayon spreads over the
//! threads, as the single-component backend does ([`crate::response::cpu`]). A block's
//! oscillators share the sub-step count ns (peer mode), so one time loop serves them.
//! `--peaks exact` runs a scalar loop per (pair, oscillator) instead, screened by
//! `within_step`'s bounds ([`exact_oscillator`]).
//!
//! The skip is exact, not an approximation (issue 10): a step can raise the peak at angle
//! θ_i only if |u1 cos θ_i + u2 sin θ_i| exceeds that angle's running peak P_i, i.e. only
//! if (u1, u2) lies outside the polygon {|u·e_i| ≤ P_i for every i}. Each lane keeps an
//! ellipse inscribed in that polygon ([`Screen`]: one quadratic form, evaluated across the
//! block into a bit mask) and skips every step inside it; peaks only grow, so the ellipse
//! stays inscribed and is refitted only when it let through a step that raised nothing.
//! The lanes let through take the angle update, where every angle is evaluated with the
//! reference's expression ([`raise_all`], branch-free and vectorized across angles), so the
//! peaks equal those of evaluating every angle at every step bit for bit (tested).
//!
//! Cost, measured on `bench::PairWorkload` (independent broadband components, 180 angles,
//! samples) and on the 8 bundled real pairs: a peak really grows at 13.3 % and 8.6 % of the
//! lane-steps. The first screen, the circle of radius min P_i (r above the smallest peak),
//! let through 26 % and 21.5 %; the ellipse 19.7 % and 14.1 %, with refits at 0.75 % and
//! 0.45 % (1.05–1.2x faster end to end, measured side by side). What was tried and
//! measured slower: a walk from the angle nearest φ = atan2(u2, u1) outward (54 angles a
//! walk: the smallest peak is far below most angles'); chunk bounds from the chunks' end
//! angles, or from where uuᵀ − A is positive (the ellipse's arc), to update only chunks that
//! can grow: 6 and 12 of 23 chunks still qualify on average, and the per-chunk bookkeeping
//! costs more than the vector update saves. The updates that remain are real growth, early
//! in the records, over wide arcs of angles.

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
// The component backend's blocks (grouped by sub-step count, coefficients for h = dt/ns):
// both components of a lane share one oscillator's coefficients; padding lanes have all
// coefficients 0, so their state stays 0 and never passes the skip test.
use crate::response::cpu::{Block as PairBlock, blocks};

/// Angles are updated in chunks of this many consecutive ones (one AVX-512 register of
/// f64, two AVX2).
const ANGLE_CHUNK: usize = 8;

/// The most angles the fast backend takes: 1024 (a step of 0.18°); more go to the
/// reference ([`CpuBackend`] refuses them).
const MAX_ANGLES: usize = 1024;

/// Chunk `k` of [`ANGLE_CHUNK`] values of `v`, as an array reference: the form LLVM turns
/// into one vector instruction per operation (over slices the loops stay scalar).
#[inline(always)]
fn chunk(v: &[f64], k: usize) -> &[f64; ANGLE_CHUNK] {
    v[k * ANGLE_CHUNK..(k + 1) * ANGLE_CHUNK]
        .try_into()
        .expect("a whole chunk")
}

/// cos θ_i and sin θ_i of every angle, padded with zeros to a multiple of [`ANGLE_CHUNK`]:
/// a padding angle's value is 0 and its peak is kept at +∞, so it changes no peak and no
/// minimum. With cos 2θ_i, sin 2θ_i and a weight (1, 0 for padding) for [`Screen::fit`].
struct AngleTable {
    n: usize,
    pcos: Vec<f64>,
    psin: Vec<f64>,
    cos2: Vec<f64>,
    sin2: Vec<f64>,
    weight: Vec<f64>,
}

impl AngleTable {
    fn new(angles: Angles) -> Self {
        let cs = angles.cos_sin();
        let padded = cs.len().div_ceil(ANGLE_CHUNK) * ANGLE_CHUNK;
        let pad = |f: &dyn Fn(f64, f64) -> f64| -> Vec<f64> {
            (0..padded)
                .map(|i| cs.get(i).map_or(0.0, |&(c, s)| f(c, s)))
                .collect()
        };
        AngleTable {
            n: cs.len(),
            pcos: pad(&|c, _| c),
            psin: pad(&|_, s| s),
            // Double angles from the single ones (cos 2θ = c² − s², sin 2θ = 2cs): exact to
            // rounding, which the screen's margin covers.
            cos2: pad(&|c, s| c * c - s * s),
            sin2: pad(&|c, s| 2.0 * c * s),
            weight: pad(&|_, _| 1.0),
        }
    }
}

/// The per-lane test that decides whether a step can raise any angle's peak: the state
/// (x, y) = (u1, u2) can only if it lies outside an ellipse inscribed in the polygon
/// {|x cos θ_i + y sin θ_i| ≤ P_i for every angle i} that the running peaks P_i bound.
/// Inside, every |u_θi| ≤ P_i, so skipping the step is exact; since peaks only grow, an
/// ellipse once inscribed stays inscribed, and is refitted only now and then.
///
/// The test is `g11 x² + 2 g12 x y + g22 y² > lim`. The circle of radius min P_i (the
/// first screen of issue 10, r > the smallest peak) is the case g = I; on real pairs r
/// exceeds it at ~21 % of the lane-steps while a peak grows at ~9 %, because the polygon is
/// far from round (RotD00 well below RotD100): an ellipse of its shape lets through little
/// more than the steps that raise a peak.
#[derive(Clone, Copy)]
struct Screen {
    g11: f64,
    g12: f64,
    g22: f64,
    lim: f64,
}

/// Relative margin of the screen against rounding: the quadratic form (condition number ≤
/// 99, see [`Screen::fit`]) and the fit are evaluated to ~1e-13, the projections |u_θ| to
/// ~1e-16 of r; a point passed as inside is inside by 1e-9 and so below every P_i once
/// rounded (P_i ≥ 1e-4 max P, else the circle is used, whose margin is relative to P_i).
const SCREEN_MARGIN: f64 = 1e-9;

impl Screen {
    /// Passes every nonzero state: the start, where every peak is 0.
    const OPEN: Screen = Screen {
        g11: 1.0,
        g12: 0.0,
        g22: 1.0,
        lim: 0.0,
    };

    /// Whether (x, y) may raise a peak (outside the ellipse).
    #[inline(always)]
    fn outside<const FMA: bool>(&self, x: f64, y: f64) -> bool {
        let q = madd::<FMA>(
            self.g11,
            x * x,
            madd::<FMA>(2.0 * self.g12, x * y, self.g22 * (y * y)),
        );
        q > self.lim
    }

    /// The ellipse for the peaks `p` (padded as [`AngleTable::pcos`]): its shape A0 from the
    /// least-squares fit of P² by c0 + ca cos 2θ + cb sin 2θ (= e_θᵀ A0 e_θ with
    /// A0 = [[c0 + ca, cb], [cb, c0 − ca]]; the anisotropy capped so that A0's eigenvalues
    /// c0 ± √(ca² + cb²) differ at most 99-fold), scaled by s = min_i P_i² / e_iᵀ A0 e_i so
    /// that the support √(e_iᵀ sA0 e_i) of E = {uᵀ (sA0)⁻¹ u ≤ 1} is at most P_i at every
    /// angle: then |u·e_i| ≤ √(e_iᵀ sA0 e_i) ≤ P_i for u in E (Cauchy–Schwarz in the A
    /// metric). The inscribed circle of radius min P_i where it is larger (or the peaks too
    /// uneven for the margin, min P < 1e-4 max P).
    #[inline(always)] // into the callers' target features (AVX-512 / AVX2 + FMA)
    fn fit(p: &[f64], t: &AngleTable) -> Screen {
        const C: usize = ANGLE_CHUNK;
        let (mut pmin, mut pmax) = ([f64::INFINITY; C], [0.0_f64; C]);
        for k in 0..p.len() / C {
            let pk = chunk(p, k);
            let w = chunk(&t.weight, k);
            for q in 0..C {
                let v = if w[q] > 0.0 { pk[q] } else { 0.0 };
                pmax[q] = if v > pmax[q] { v } else { pmax[q] };
                pmin[q] = if pk[q] < pmin[q] { pk[q] } else { pmin[q] };
            }
        }
        let pmin = pmin.iter().fold(f64::INFINITY, |a, &b| a.min(b));
        let pmax = pmax.iter().fold(0.0_f64, |a, &b| a.max(b));
        let circle = Screen {
            lim: pmin * pmin * (1.0 - SCREEN_MARGIN),
            ..Screen::OPEN
        };
        // Written so that NaN (never expected) falls to the circle as well.
        let even_enough = pmin > 1e-4 * pmax;
        if !even_enough {
            return circle;
        }
        // Normalized by max P: the sums stay O(1) whatever the record's scale.
        let inv = 1.0 / pmax;
        let (mut s0, mut sc, mut ss) = ([0.0_f64; C], [0.0_f64; C], [0.0_f64; C]);
        for k in 0..p.len() / C {
            let pk = chunk(p, k);
            let w = chunk(&t.weight, k);
            let c2 = chunk(&t.cos2, k);
            let s2 = chunk(&t.sin2, k);
            for q in 0..C {
                let v = if w[q] > 0.0 { pk[q] * inv } else { 0.0 };
                let v2 = v * v;
                s0[q] += v2;
                sc[q] += v2 * c2[q];
                ss[q] += v2 * s2[q];
            }
        }
        let n = t.n as f64;
        let c0 = s0.iter().sum::<f64>() / n;
        let (mut ca, mut cb) = (
            2.0 * sc.iter().sum::<f64>() / n,
            2.0 * ss.iter().sum::<f64>() / n,
        );
        let r = (ca * ca + cb * cb).sqrt();
        if r > 0.98 * c0 {
            ca *= 0.98 * c0 / r;
            cb *= 0.98 * c0 / r;
        }
        let mut scale = [f64::INFINITY; C];
        for k in 0..p.len() / C {
            let pk = chunk(p, k);
            let w = chunk(&t.weight, k);
            let c2 = chunk(&t.cos2, k);
            let s2 = chunk(&t.sin2, k);
            // In f32: its division is several times cheaper than f64's, and the fit's
            // cost is what limits how often it pays to refit. The quotient is within 3e-7
            // (two conversions and one division, 6e-8 each; both operands normalized to
            // O(1), P_i ≥ 1e-4 max P, D_i ≥ c0/99), so s·(1 − 1e-6) stays below the true
            // minimum.
            for q in 0..C {
                let v = pk[q] * inv;
                let d = c0 + ca * c2[q] + cb * s2[q];
                let ratio = ((v * v) as f32 / d as f32) as f64;
                let ratio = if w[q] > 0.0 { ratio } else { f64::INFINITY };
                scale[q] = if ratio < scale[q] { ratio } else { scale[q] };
            }
        }
        let s = scale.iter().fold(f64::INFINITY, |a, &b| a.min(b)) * (1.0 - 1e-6);
        let det0 = c0 * c0 - ca * ca - cb * cb;
        // Areas π·s·√det0·max P² and π·min P²: keep the larger screen.
        let ellipse_larger = s * det0.sqrt() * pmax * pmax > pmin * pmin;
        if !ellipse_larger {
            return circle;
        }
        // uᵀ (s·max P²·A0)⁻¹ u ≤ 1  ⇔  uᵀ adj(A0) u ≤ s·det0·max P².
        Screen {
            g11: c0 - ca,
            g12: -cb,
            g22: c0 + ca,
            lim: s * det0 * pmax * pmax * (1.0 - SCREEN_MARGIN),
        }
    }
}

/// Every angle's peak raised to |x cos θ + y sin θ| where larger (`peaks` padded as
/// [`AngleTable::pcos`]), in chunks of [`ANGLE_CHUNK`] angles that vectorize: returns
/// whether any peak grew.
#[inline(always)]
fn raise_all<const FMA: bool>(peaks: &mut [f64], t: &AngleTable, x: f64, y: f64) -> bool {
    const C: usize = ANGLE_CHUNK;
    let mut grew = [false; C];
    // Fixed-size chunks (array references): the form LLVM turns into one vector
    // instruction per operation; over slices it stays scalar.
    for k in 0..peaks.len() / C {
        let p: &mut [f64; C] = (&mut peaks[k * C..k * C + C]).try_into().expect("a chunk");
        let c = chunk(&t.pcos, k);
        let s = chunk(&t.psin, k);
        let mut v = [0.0_f64; C];
        for q in 0..C {
            v[q] = madd::<FMA>(x, c[q], y * s[q]).abs();
        }
        for q in 0..C {
            grew[q] |= v[q] > p[q];
        }
        // f64::max, not the select `if v > p { v } else { p }`: LLVM turns a select whose
        // other arm is the stored value itself into a masked store (vmaskmovpd), which
        // AMD's Zen 2 runs many times slower than a plain store (perf put 60 % of the pair
        // run on it on this project's AVX2 machine); max is a vector max, a NaN check and a
        // blend, stored whole. The same value: v and p are ≥ +0 (absolute values, +∞ for
        // padding; never −0), and where v is NaN both keep p.
        for q in 0..C {
            p[q] = v[q].max(p[q]);
        }
    }
    grew.iter().any(|&g| g)
}

/// Lane-steps of a block's time loop, how many of them took the angle update (outside
/// the lane's [`Screen`]), really raised a peak, and refitted the screen: what makes a
/// workload's cost.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct HitCounts {
    pub lane_steps: u64,
    pub updates: u64,
    pub raises: u64,
    /// Refits of the screen ([`Screen::fit`]).
    pub fits: u64,
}

impl std::ops::AddAssign for HitCounts {
    fn add_assign(&mut self, o: Self) {
        self.lane_steps += o.lane_steps;
        self.updates += o.updates;
        self.raises += o.raises;
        self.fits += o.fits;
    }
}

/// The time loop over one block: per lane, the peaks at every angle, `out[l * n + angle]`,
/// and the block's [`HitCounts`].
///
/// Per lane and component the arithmetic is the single-component backend's recurrence
/// (the input terms formed off the u, v dependency chain, multiply-adds fused where the CPU
/// has FMA), so the states equal the reference's to rounding. The lanes' screens are
/// evaluated across the block into a bit mask (no branch per lane, whose outcome is random
/// at a seventh of the lane-steps); only the lanes outside theirs take the angle update.
/// `every_step` updates every lane at every step instead: the evaluation the screen must
/// equal, bit for bit (tested).
#[inline(always)]
fn run_block_generic<const FMA: bool, const COUNT: bool>(
    b: &PairBlock,
    h1: &[f64],
    h2: &[f64],
    t: &AngleTable,
    every_step: bool,
) -> (Vec<f64>, HitCounts) {
    let n = t.n;
    let np = t.pcos.len();
    let mut peaks = vec![0.0_f64; LANES * np];
    for l in 0..LANES {
        peaks[l * np + n..(l + 1) * np].fill(f64::INFINITY);
    }
    let (mut u1, mut v1) = ([0.0_f64; LANES], [0.0_f64; LANES]);
    let (mut u2, mut v2) = ([0.0_f64; LANES], [0.0_f64; LANES]);
    // Per lane, the screen ([`Screen`]) and the updates since it was fitted.
    let mut screen = [Screen::OPEN; LANES];
    let mut raised_since_fit = [false; LANES];
    let ns = b.ns;
    let mut counts = HitCounts::default();
    for k in 0..h1.len().saturating_sub(1) {
        for j in 0..ns {
            let p0 = substep_accel(h1[k], h1[k + 1], j, ns);
            let p1 = substep_accel(h1[k], h1[k + 1], j + 1, ns);
            let q0 = substep_accel(h2[k], h2[k + 1], j, ns);
            let q1 = substep_accel(h2[k], h2[k + 1], j + 1, ns);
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
            }
            let mut mask = 0_u32;
            for l in 0..LANES {
                mask |= (screen[l].outside::<FMA>(u1[l], u2[l]) as u32) << l;
            }
            if every_step {
                mask = (1 << LANES) - 1;
            }
            if COUNT {
                counts.updates += mask.count_ones() as u64;
            }
            while mask != 0 {
                let l = mask.trailing_zeros() as usize;
                mask &= mask - 1;
                let lane = &mut peaks[l * np..(l + 1) * np];
                let raised = raise_all::<FMA>(lane, t, u1[l], u2[l]);
                if COUNT {
                    counts.raises += raised as u64;
                }
                if raised {
                    raised_since_fit[l] = true;
                } else if raised_since_fit[l] {
                    // A step let through that raised nothing: the ellipse lags the
                    // polygon, which has grown since the fit. Refit (a fit costs about
                    // two updates); where the polygon has not grown, a refit would give
                    // the same ellipse.
                    screen[l] = Screen::fit(lane, t);
                    raised_since_fit[l] = false;
                    if COUNT {
                        counts.fits += 1;
                    }
                }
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
    every_step: bool,
) -> (Vec<f64>, HitCounts) {
    run_block_generic::<true, COUNT>(b, h1, h2, t, every_step)
}

#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2,fma")]
fn run_block_avx2<const COUNT: bool>(
    b: &PairBlock,
    h1: &[f64],
    h2: &[f64],
    t: &AngleTable,
    every_step: bool,
) -> (Vec<f64>, HitCounts) {
    run_block_generic::<true, COUNT>(b, h1, h2, t, every_step)
}

fn run_block<const COUNT: bool>(
    b: &PairBlock,
    h1: &[f64],
    h2: &[f64],
    t: &AngleTable,
    every_step: bool,
) -> (Vec<f64>, HitCounts) {
    #[cfg(target_arch = "x86_64")]
    {
        let fma = std::arch::is_x86_feature_detected!("fma");
        if fma && std::arch::is_x86_feature_detected!("avx512f") {
            // SAFETY: the CPU has AVX-512F and FMA (checked just above).
            return unsafe { run_block_avx512::<COUNT>(b, h1, h2, t, every_step) };
        }
        if fma && std::arch::is_x86_feature_detected!("avx2") {
            // SAFETY: the CPU has AVX2 and FMA (checked just above).
            return unsafe { run_block_avx2::<COUNT>(b, h1, h2, t, every_step) };
        }
    }
    run_block_generic::<false, COUNT>(b, h1, h2, t, every_step)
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
                run_block::<true>(&bs[bi], h1, h2, &table, false)
            } else {
                run_block::<false>(&bs[bi], h1, h2, &table, false)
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

    /// The screen skips only what cannot change a peak: the peaks equal, bit for bit, those
    /// of updating every angle at every step (the same arithmetic, no skip), on every block
    /// of broadband pairs, the (a, a) pair whose polygon is a segment (the circle's case) and
    /// a pair of one component and zero, in samples and peer, at 180 and 37 angles.
    #[test]
    fn screen_changes_no_peak_bit_for_bit() {
        let grid = OscillatorGrid::new(
            vec![0.01, 0.022, 0.05, 0.1, 0.3, 1.0, 2.5, 7.0, 20.0],
            vec![0.0, 0.05, 0.3],
        )
        .unwrap();
        let mut pairs = synthetic_pairs();
        pairs.push(PairInput {
            id: "zero".into(),
            h2_mps2: vec![0.0; pairs[1].h1_mps2.len()],
            ..pairs[1].clone()
        });
        let mut skipped = 0_u64;
        for peaks in [PeakMode::Samples, PeakMode::Peer] {
            for n in [180, 37] {
                let t = AngleTable::new(Angles { n });
                for p in &pairs {
                    for (bi, b) in blocks(&grid, p.dt_s, peaks).iter().enumerate() {
                        let (screened, c) = run_block::<true>(b, &p.h1_mps2, &p.h2_mps2, &t, false);
                        let (every, _) = run_block::<true>(b, &p.h1_mps2, &p.h2_mps2, &t, true);
                        skipped += c.lane_steps - c.updates;
                        for (i, (a, e)) in screened.iter().zip(&every).enumerate() {
                            assert!(
                                a.to_bits() == e.to_bits(),
                                "pair {}, {peaks}, {n} angles, block {bi}, lane {}, angle {}: screened {a:e}, every step {e:e}",
                                p.id,
                                i / t.pcos.len(),
                                i % t.pcos.len()
                            );
                        }
                    }
                }
            }
        }
        // The comparison means something only where steps were skipped.
        assert!(skipped > 100_000, "{skipped} lane-steps skipped");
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
