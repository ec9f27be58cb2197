//! Constant-ductility and constant-strength spectra of one oscillator under one record
//! (Chopra, Dynamics of Structures, 5th ed., §7.5; the iteration on strength of Mahin &
//! Lin 1983, "Construction of inelastic response spectra for single-degree-of-freedom
//! systems", UCB/EERC-83/17).
//!
//! Normalization: f0 = k·u0, u0 the elastic system's peak |u| read as the integrator reads
//! the inelastic one (continuous time on the exact path, `--peaks exact`; at the sub-steps
//! on the Newmark path), and f̄y = fy/f0. At f̄y = 1 the system reaches u_y exactly once
//! and μ = 1; above it, it never yields.
//!
//! Constant ductility (the strength search): μ(f̄y) = u_max/u_y on the scan grid
//! f̄y_i = floor^(i/(n−1)), i = 0 … n−1 ([`Scan`]: by default 61 points log-spaced from 1
//! down to 0.01, a ratio of 0.926 between neighbours, stopped at the first point whose μ
//! is at least 4 times the largest target, `Scan::stop_factor`), shared by every target. For a
//! target μt the crossings are the neighbours with μ on either side of μt; the one with the
//! largest strength is refined by bisection on log f̄y, keeping μ ≥ μt at the weaker end
//! and μ < μt at the stronger, until μ is within [`DUCTILITY_TOL`] of μt (or the bracket
//! is below 1e-12 relative: μ(f̄y) can jump, and the strength nearest the jump from above
//! is then reported with the μ it achieves). More than one crossing in the points scanned
//! sets `multiple_solutions`. A point is `ill_conditioned` when a local maximum of μ on the
//! scan above the solution's bracket comes within [`NEAR_MISS`] of μt: there a small error
//! in μ (another integrator, rounding) could make it a crossing and move the largest-
//! strength solution far.
//!
//! Constant strength: fy = f0/R, and μ and u_max are reported; R ≤ 1 never yields and
//! gives μ = R.

use super::InelasticError;
use super::newmark::NewmarkOscillator;
use super::oscillator::{ExactOscillator, Hysteresis, Response, System};
use crate::response::Method;

/// |μ/μt − 1| at which the strength search stops (0.1 %).
pub const DUCTILITY_TOL: f64 = 1e-3;

/// A local maximum of μ within this fraction below μt, above the solution, flags the
/// point as ill-conditioned.
pub const NEAR_MISS: f64 = 0.02;

/// Bisection rounds allowed (the bracket ratio 0.926 reaches 1e-12 in 37).
const MAX_BISECTIONS: u32 = 60;

/// The coarse scan of normalized strengths.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Scan {
    /// Points, 1 = f̄y = 1 first.
    pub points: usize,
    /// The weakest f̄y scanned (R = 1/floor).
    pub floor: f64,
    /// The scan stops at the first strength whose μ is at least this many times the
    /// largest target (infinity: always down to the floor). Every target's largest-strength
    /// bracket lies above that point, so the solutions do not change; what the stop gives
    /// up is looking for further crossings far below, where μ would have to fall back from
    /// `stop_factor` times the target to the target as the strength falls further. The
    /// weak strengths it skips are the expensive ones (μ in the hundreds, a branch change
    /// every few steps).
    pub stop_factor: f64,
}

impl Default for Scan {
    fn default() -> Self {
        Scan {
            points: 61,
            floor: 0.01,
            stop_factor: 4.0,
        }
    }
}

impl Scan {
    /// The scanned f̄y, strongest first.
    pub fn strengths(&self) -> Vec<f64> {
        let n = self.points.max(2);
        (0..n)
            .map(|i| {
                if i == 0 {
                    1.0
                } else {
                    self.floor.powf(i as f64 / (n - 1) as f64)
                }
            })
            .collect()
    }
}

/// What a spectrum point is computed with.
#[derive(Debug, Clone, PartialEq)]
pub struct SpectrumOptions {
    pub hysteresis: Hysteresis,
    /// [`Method::Exact`] (the exact-branch integrator) or [`Method::NewmarkAverage`].
    pub method: Method,
    /// Newmark sub-steps per record step (None: the auto rule).
    pub substeps: Option<u32>,
    pub scan: Scan,
    /// Target ductilities (≥ 1), constant-ductility rows.
    pub ductilities: Vec<f64>,
    /// Strength reduction factors R > 0, constant-strength rows.
    pub strength_reductions: Vec<f64>,
}

impl SpectrumOptions {
    /// The μ at which the strength scan stops ([`Scan::stop_factor`] times the largest
    /// target): every driver (reference, side by side, GPU) reads its scan up to the first
    /// point at or above it.
    pub fn scan_stop_ductility(&self) -> f64 {
        let top = self.ductilities.iter().fold(1.0_f64, |m, &d| m.max(d));
        self.scan.stop_factor * top
    }

    /// Periods > 0 and dampings in [0, 1) for every oscillator of `grid`, as the
    /// integrators need them.
    pub fn check_grid(grid: &crate::grid::OscillatorGrid) -> Result<(), InelasticError> {
        for osc in grid.oscillators() {
            if osc.period_s.is_nan() || osc.period_s <= 0.0 {
                return Err(InelasticError::Period(osc.period_s));
            }
            if !(0.0..1.0).contains(&osc.damping) {
                return Err(InelasticError::Damping(osc.damping));
            }
        }
        Ok(())
    }

    /// The options checked: targets ≥ 1, R > 0, a method with an inelastic integrator.
    pub fn validate(&self) -> Result<(), InelasticError> {
        for &m in &self.ductilities {
            if !(m >= 1.0 && m.is_finite()) {
                return Err(InelasticError::Ductility(m));
            }
        }
        for &r in &self.strength_reductions {
            if !(r > 0.0 && r.is_finite()) {
                return Err(InelasticError::StrengthReduction(r));
            }
        }
        match self.method {
            Method::Exact | Method::NewmarkAverage => Ok(()),
            m => Err(InelasticError::Method(m.name().to_string())),
        }
    }
}

/// A constant-ductility point.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct DuctilityPoint {
    pub target_ductility: f64,
    /// f̄y = fy/f0; NaN where μt is not reached above the scan's floor.
    pub fy_norm: f64,
    /// fy/m, m/s².
    pub fy_mps2: f64,
    pub uy_m: f64,
    pub um_m: f64,
    /// μ achieved at fy_norm.
    pub ductility: f64,
    pub multiple_solutions: bool,
    pub ill_conditioned: bool,
}

/// A constant-strength point.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct StrengthPoint {
    pub strength_reduction: f64,
    pub fy_norm: f64,
    pub fy_mps2: f64,
    pub uy_m: f64,
    pub um_m: f64,
    pub ductility: f64,
}

impl StrengthPoint {
    /// The constant-strength point of R (f̄y = 1/R) for an oscillator of elastic peak u0
    /// (m), f0 = k·u0 (m/s²) and k (1/s²); `yielded` gives (μ, u_max) of the system at
    /// fy = f0/R and is called only where R > 1: R ≤ 1 never yields (f̄y ≥ 1), and its
    /// response is the elastic one.
    pub fn at(r: f64, u0: f64, f0: f64, k: f64, yielded: impl FnOnce() -> (f64, f64)) -> Self {
        let fy_norm = 1.0 / r;
        let (mu, um) = if r <= 1.0 {
            (u0 * k / (fy_norm * f0), u0)
        } else {
            yielded()
        };
        StrengthPoint {
            strength_reduction: r,
            fy_norm,
            fy_mps2: fy_norm * f0,
            uy_m: fy_norm * f0 / k,
            um_m: um,
            ductility: mu,
        }
    }
}

/// Both spectra of one oscillator under one record.
#[derive(Debug, Clone, PartialEq)]
pub struct OscillatorSpectra {
    pub period_s: f64,
    pub damping: f64,
    /// The elastic peak displacement u0, m, and f0 = k·u0 per unit mass, m/s².
    pub u0_m: f64,
    pub f0_mps2: f64,
    pub ductility: Vec<DuctilityPoint>,
    pub strength: Vec<StrengthPoint>,
    /// System-steps run: record steps × strengths simulated.
    pub system_steps: u64,
}

/// One run of a yielding oscillator, by the method asked for.
fn simulate(sys: System, dt_s: f64, accel_mps2: &[f64], opts: &SpectrumOptions) -> Response {
    match opts.method {
        Method::NewmarkAverage => NewmarkOscillator::new(sys, dt_s, opts.substeps).run(accel_mps2),
        _ => ExactOscillator::new(sys, dt_s).run(accel_mps2),
    }
}

/// The elastic peak |u| as the method reads it (module docs).
pub fn elastic_peak_m(
    period_s: f64,
    damping: f64,
    dt_s: f64,
    accel_mps2: &[f64],
    opts: &SpectrumOptions,
) -> f64 {
    match opts.method {
        Method::NewmarkAverage => {
            NewmarkOscillator::new(System::elastic(period_s, damping), dt_s, opts.substeps)
                .run(accel_mps2)
                .u_max_m
        }
        _ => {
            // The exact-branch integrator itself with a strength no force reaches: every
            // step is a whole elastic step and its peak is read by the same within-step
            // solution (`--peaks exact`) as the yielding runs read theirs before the first
            // yield, so f̄y = 1 reaches u_y exactly once. (The reference spectra's
            // `oscillator_peaks` gives the same peak to rounding but also reads the velocity
            // and acceleration peaks: perf put a fifth of the run there.)
            ExactOscillator::new(System::elastic(period_s, damping), dt_s)
                .run(accel_mps2)
                .u_max_m
        }
    }
}

/// Both spectra of oscillator (T, ξ) under `accel_mps2` sampled at `dt_s`.
/// `opts` must have passed [`SpectrumOptions::validate`].
pub fn oscillator_spectra(
    period_s: f64,
    damping: f64,
    dt_s: f64,
    accel_mps2: &[f64],
    opts: &SpectrumOptions,
) -> OscillatorSpectra {
    let k = crate::response::coefficients::omega(period_s).powi(2);
    let u0 = elastic_peak_m(period_s, damping, dt_s, accel_mps2, opts);
    let f0 = k * u0;
    let steps = accel_mps2.len().saturating_sub(1) as u64;
    let mut system_steps = steps;
    let mut out = OscillatorSpectra {
        period_s,
        damping,
        u0_m: u0,
        f0_mps2: f0,
        ductility: Vec::new(),
        strength: Vec::new(),
        system_steps: 0,
    };
    if f0.is_nan() || f0 <= 0.0 {
        // A record of zeros: nothing yields and no strength is needed.
        out.system_steps = system_steps;
        return out;
    }
    // μ and u_max at f̄y.
    let mut mu_at = |fy_norm: f64| -> (f64, f64) {
        let sys = System {
            period_s,
            damping,
            hysteresis: opts.hysteresis,
            fy_mps2: fy_norm * f0,
        };
        let r = simulate(sys, dt_s, accel_mps2, opts);
        system_steps += steps;
        (r.u_max_m / sys.uy_m(), r.u_max_m)
    };
    if !opts.ductilities.is_empty() {
        let strengths = opts.scan.strengths();
        let stop = opts.scan_stop_ductility();
        let mut scan: Vec<(f64, f64)> = Vec::with_capacity(strengths.len());
        for &f in &strengths {
            let r = mu_at(f);
            scan.push(r);
            if r.0 >= stop {
                break;
            }
        }
        let strengths = &strengths[..scan.len()];
        for &target in &opts.ductilities {
            out.ductility
                .push(search(target, strengths, &scan, f0, k, &mut mu_at));
        }
    }
    for &r in &opts.strength_reductions {
        out.strength
            .push(StrengthPoint::at(r, u0, f0, k, || mu_at(1.0 / r)));
    }
    out.system_steps = system_steps;
    out
}

/// The largest-strength solution of μ(f̄y) = target from the scan (module docs): the
/// [`Search`] driven to its end by `mu_at`.
fn search(
    target: f64,
    strengths: &[f64],
    scan: &[(f64, f64)],
    f0: f64,
    k: f64,
    mu_at: &mut dyn FnMut(f64) -> (f64, f64),
) -> DuctilityPoint {
    let mut s = Search::new(target, strengths, scan, f0, k);
    while let Some(fy_norm) = s.next_strength() {
        let r = mu_at(fy_norm);
        s.update(r);
    }
    s.point()
}

/// The strength search of one (oscillator, target) as a state machine of rounds: the CPU
/// path drives it with a closure ([`oscillator_spectra`]), the GPU path one dispatch a
/// round for every search at once ([`super::gpu::compute_with`]). Both ask for the same
/// strengths in the same order, so given the same μ they end on the same point.
#[derive(Debug, Clone, PartialEq)]
pub struct Search {
    target: f64,
    f0: f64,
    k: f64,
    multiple: bool,
    ill: bool,
    state: SearchState,
}

#[derive(Debug, Clone, PartialEq)]
enum SearchState {
    Done(DuctilityPoint),
    /// μ(lo) ≥ target > μ(hi), lo < hi; `rounds` bisections made.
    Bisect {
        lo: f64,
        hi: f64,
        at_lo: (f64, f64),
        at_hi: (f64, f64),
        rounds: u32,
    },
}

impl Search {
    /// The search for `target` from the scan (`scan[i]` = (μ, u_max) at `strengths[i]`):
    /// done at once where a scan point is on the target or none reaches it.
    pub fn new(target: f64, strengths: &[f64], scan: &[(f64, f64)], f0: f64, k: f64) -> Self {
        let mut s = Search {
            target,
            f0,
            k,
            multiple: false,
            ill: false,
            state: SearchState::Done(DuctilityPoint {
                target_ductility: target,
                fy_norm: f64::NAN,
                fy_mps2: f64::NAN,
                uy_m: f64::NAN,
                um_m: f64::NAN,
                ductility: f64::NAN,
                multiple_solutions: false,
                ill_conditioned: false,
            }),
        };
        // Crossings: neighbours with μ on either side of the target (or on it).
        let crossings = scan
            .windows(2)
            .filter(|w| s.above(w[0].0) != s.above(w[1].0))
            .count();
        s.multiple = crossings > 1;
        // The strongest scan point on the target, or the first bracket going down.
        let first = (0..scan.len()).find(|&i| s.close(scan[i].0) || s.above(scan[i].0));
        let Some(i) = first else {
            s.state = SearchState::Done(s.point_at(f64::NAN, (f64::NAN, f64::NAN)));
            return s;
        };
        s.ill = (1..i).any(|j| {
            let mu = scan[j].0;
            mu >= (1.0 - NEAR_MISS) * target && mu >= scan[j - 1].0 && mu >= scan[j + 1].0
        });
        s.state = if s.close(scan[i].0) || i == 0 {
            SearchState::Done(s.point_at(strengths[i], scan[i]))
        } else {
            SearchState::Bisect {
                lo: strengths[i],
                hi: strengths[i - 1],
                at_lo: scan[i],
                at_hi: scan[i - 1],
                rounds: 0,
            }
        };
        s
    }

    fn close(&self, mu: f64) -> bool {
        (mu / self.target - 1.0).abs() <= DUCTILITY_TOL
    }

    fn above(&self, mu: f64) -> bool {
        mu >= self.target
    }

    fn point_at(&self, fy_norm: f64, (mu, um): (f64, f64)) -> DuctilityPoint {
        DuctilityPoint {
            target_ductility: self.target,
            fy_norm,
            fy_mps2: fy_norm * self.f0,
            uy_m: fy_norm * self.f0 / self.k,
            um_m: um,
            ductility: mu,
            multiple_solutions: self.multiple,
            ill_conditioned: self.ill,
        }
    }

    /// The f̄y whose (μ, u_max) the next [`Search::update`] wants; None once done.
    pub fn next_strength(&self) -> Option<f64> {
        match self.state {
            SearchState::Done(_) => None,
            SearchState::Bisect { lo, hi, rounds, .. } => {
                (rounds < MAX_BISECTIONS && hi / lo - 1.0 > 1e-12).then(|| (lo * hi).sqrt())
            }
        }
    }

    /// Takes (μ, u_max) at [`Search::next_strength`]'s f̄y.
    pub fn update(&mut self, r: (f64, f64)) {
        let SearchState::Bisect {
            lo,
            hi,
            at_lo,
            at_hi,
            rounds,
        } = self.state
        else {
            return;
        };
        let mid = (lo * hi).sqrt();
        self.state = if self.close(r.0) {
            SearchState::Done(self.point_at(mid, r))
        } else if self.above(r.0) {
            SearchState::Bisect {
                lo: mid,
                hi,
                at_lo: r,
                at_hi,
                rounds: rounds + 1,
            }
        } else {
            SearchState::Bisect {
                lo,
                hi: mid,
                at_lo,
                at_hi: r,
                rounds: rounds + 1,
            }
        };
    }

    /// The point: the one found, or, where the bracket closed on a jump in μ(f̄y), the end
    /// whose μ is nearer the target.
    pub fn point(&self) -> DuctilityPoint {
        match self.state {
            SearchState::Done(p) => p,
            SearchState::Bisect {
                lo,
                hi,
                at_lo,
                at_hi,
                ..
            } => {
                if (at_hi.0 - self.target).abs() <= (at_lo.0 - self.target).abs() {
                    self.point_at(hi, at_hi)
                } else {
                    self.point_at(lo, at_lo)
                }
            }
        }
    }
}
