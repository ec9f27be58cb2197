//! Orientation-independent measures of a horizontal pair from its peaks over rotation
//! angles ([`PairPeaks`]): RotD00/50/100 (Boore 2010, BSSA 100(4)), GMRotI50 (Boore,
//! Watson-Lamprey & Abrahamson 2006, BSSA 96(4)), the geometric mean of the as-recorded
//! components, and PGA and PGV RotD50/RotD100. Every backend's peaks go through the same
//! code here. SI units throughout; the writers convert to g and length units.

use crate::grid::OscillatorGrid;
use crate::record::ground::ground_peaks;
use crate::response::coefficients::omega;
use crate::response::pairs::{Angles, PairInput, PairPeaks, rigid_angle_peaks};
use crate::stats::percentile_type7;

/// `--gmroti-tmax`: GMRotI50's penalty is summed over the periods up to this, s.
pub const DEFAULT_GMROTI_TMAX_S: f64 = 10.0;

/// What stops the measures of one pair.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum RotdError {
    #[error(
        "GMRotI50 and the geometric mean need both θ and θ + 90° among the rotation angles: give an even --angles (got {0})"
    )]
    OddAngles(u32),
    #[error(
        "pair {pair}: {got} peaks where the grid ({oscillators} oscillators) and {angles} angles make {want}"
    )]
    PeaksShape {
        pair: String,
        got: usize,
        want: usize,
        oscillators: usize,
        angles: u32,
    },
    #[error("--gmroti-tmax {0} s: give a positive number of seconds (default 10)")]
    BadTmax(f64),
}

/// One (damping, period) of a pair. PSA = ω²·SD; at T = 0 the PSA columns hold PGA (the
/// limit of ω²·SD as T → 0) and the SD columns 0.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RotdRow {
    pub damping: f64,
    pub period_s: f64,
    pub rotd00_psa_mps2: f64,
    pub rotd50_psa_mps2: f64,
    pub rotd100_psa_mps2: f64,
    /// The angle (from h1 towards h2) at which RotD100 occurs; the smallest of equal ones.
    pub rotd100_angle_deg: f64,
    /// At the pair and damping's one GMRotI50 angle ([`PairSummary::gmroti50_angle_deg`]).
    pub gmroti50_psa_mps2: f64,
    /// Geometric mean of the as-recorded components (angles 0 and 90°).
    pub gm_psa_mps2: f64,
    pub rotd50_sd_m: f64,
    pub rotd100_sd_m: f64,
}

/// One damping of a pair: GMRotI50's angle, and the ground motion's RotD measures (the same
/// at every damping; repeated so each row stands alone).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PairSummary {
    pub damping: f64,
    /// The angle θ in [0°, 90°) minimizing Boore et al. (2006)'s penalty.
    pub gmroti50_angle_deg: f64,
    pub pga_rotd50_mps2: f64,
    pub pga_rotd100_mps2: f64,
    pub pgv_rotd50_mps: f64,
    pub pgv_rotd100_mps: f64,
}

/// Every measure of one pair: rows in grid order (damping-major, period-minor), one
/// summary per damping in the grid's order.
#[derive(Debug, Clone, PartialEq)]
pub struct PairMeasures {
    pub rows: Vec<RotdRow>,
    pub summaries: Vec<PairSummary>,
}

/// RotD00, RotD50 and RotD100 of values over angles: percentiles 0, 50 and 100 by linear
/// interpolation between order statistics (Hyndman & Fan 1996 type 7, numpy's default,
/// as Boore's programs), and the index of the first largest value.
pub fn rotd_percentiles(values: &[f64]) -> ([f64; 3], usize) {
    let mut sorted = values.to_vec();
    sorted.sort_by(f64::total_cmp);
    let at_max = values
        .iter()
        .enumerate()
        .fold(0, |best, (i, &v)| if v > values[best] { i } else { best });
    (
        [0.0, 0.5, 1.0].map(|p| percentile_type7(&sorted, p)),
        at_max,
    )
}

/// Boore et al. (2006) GMRotI50 for one damping. `per_period[t]` holds one period's peaks
/// over the n angles (n even); `in_penalty[t]` says whether that period counts in the
/// penalty. For θ_i, i < n/2, GM_i(T) = √(peak(θ_i)·peak(θ_i + 90°)) (eq. 1's geometric
/// mean of the rotated pair); GMRotD50(T) = median over i of GM_i(T) (eq. 2); the penalty
/// Σ_T (GM_i(T)/GMRotD50(T) − 1)² over the penalty periods (eq. 3, without its constant
/// 1/N, which does not move the minimum; periods where GMRotD50 = 0 add nothing). Returns
/// the index i* minimizing it (the smallest of equal ones) and GM_i*(T) at every period.
pub fn gmroti50(per_period: &[&[f64]], in_penalty: &[bool]) -> (usize, Vec<f64>) {
    let half = per_period.first().map_or(0, |v| v.len() / 2);
    let gm = |v: &[f64], i: usize| (v[i] * v[i + half]).sqrt();
    let mut penalty = vec![0.0_f64; half];
    for (v, _) in per_period.iter().zip(in_penalty).filter(|(_, p)| **p) {
        let mut gms: Vec<f64> = (0..half).map(|i| gm(v, i)).collect();
        let each = gms.clone();
        gms.sort_by(f64::total_cmp);
        let median = percentile_type7(&gms, 0.5);
        if median > 0.0 {
            for (p, g) in penalty.iter_mut().zip(each) {
                *p += (g / median - 1.0).powi(2);
            }
        }
    }
    let best = (0..half).fold(0, |b, i| if penalty[i] < penalty[b] { i } else { b });
    (best, per_period.iter().map(|v| gm(v, best)).collect())
}

/// Every measure of `pair` from its `peaks` over `grid` and `angles`, with GMRotI50's
/// penalty over the periods 0 < T ≤ `gmroti_tmax_s` (over PGA, T = 0, if the grid has no
/// such period). PGV per angle is the peak of the rotated input's velocity, integrated as
/// records.csv integrates it ([`ground_peaks`]); PGA per angle from the samples, as the
/// T = 0 peaks are. Both over the record itself (a tail of zeros changes neither).
pub fn measures(
    pair: &PairInput,
    grid: &OscillatorGrid,
    angles: Angles,
    peaks: &PairPeaks,
    gmroti_tmax_s: f64,
) -> Result<PairMeasures, RotdError> {
    let n = angles.n as usize;
    if n == 0 || !n.is_multiple_of(2) {
        return Err(RotdError::OddAngles(angles.n));
    }
    if !(gmroti_tmax_s.is_finite() && gmroti_tmax_s > 0.0) {
        return Err(RotdError::BadTmax(gmroti_tmax_s));
    }
    if peaks.n_angles != n || peaks.sd_m.len() != grid.len() * n {
        return Err(RotdError::PeaksShape {
            pair: pair.id.clone(),
            got: peaks.sd_m.len(),
            want: grid.len() * n,
            oscillators: grid.len(),
            angles: angles.n,
        });
    }
    let cos_sin = angles.cos_sin();
    let pga = rigid_angle_peaks(&pair.h1_mps2, &pair.h2_mps2, &cos_sin);
    let pgv: Vec<f64> = cos_sin
        .iter()
        .map(|&(c, s)| {
            let rotated: Vec<f64> = pair
                .h1_mps2
                .iter()
                .zip(&pair.h2_mps2)
                .map(|(&a1, &a2)| a1 * c + a2 * s)
                .collect();
            ground_peaks(&rotated, pair.dt_s).0
        })
        .collect();
    let ([_, pga50, pga100], _) = rotd_percentiles(&pga);
    let ([_, pgv50, pgv100], _) = rotd_percentiles(&pgv);

    let np = grid.periods_s.len();
    let dynamic_in_penalty = grid
        .periods_s
        .iter()
        .any(|&t| t > 0.0 && t <= gmroti_tmax_s);
    let in_penalty: Vec<bool> = grid
        .periods_s
        .iter()
        .map(|&t| {
            if dynamic_in_penalty {
                t > 0.0 && t <= gmroti_tmax_s
            } else {
                t == 0.0
            }
        })
        .collect();
    let mut rows = Vec::with_capacity(grid.len());
    let mut summaries = Vec::with_capacity(grid.dampings.len());
    for (d, &damping) in grid.dampings.iter().enumerate() {
        let per_period: Vec<&[f64]> = (0..np).map(|p| peaks.angles(d * np + p)).collect();
        let (gmroti_index, gmroti) = gmroti50(&per_period, &in_penalty);
        summaries.push(PairSummary {
            damping,
            gmroti50_angle_deg: angles.deg(gmroti_index),
            pga_rotd50_mps2: pga50,
            pga_rotd100_mps2: pga100,
            pgv_rotd50_mps: pgv50,
            pgv_rotd100_mps: pgv100,
        });
        for (p, &period_s) in grid.periods_s.iter().enumerate() {
            let v = per_period[p];
            let ([r00, r50, r100], at_max) = rotd_percentiles(v);
            let gm = (v[0] * v[n / 2]).sqrt();
            // T = 0 holds accelerations already; otherwise PSA = ω²·SD.
            let (to_psa, sd) = if period_s == 0.0 {
                (1.0, 0.0)
            } else {
                (omega(period_s).powi(2), 1.0)
            };
            rows.push(RotdRow {
                damping,
                period_s,
                rotd00_psa_mps2: to_psa * r00,
                rotd50_psa_mps2: to_psa * r50,
                rotd100_psa_mps2: to_psa * r100,
                rotd100_angle_deg: angles.deg(at_max),
                gmroti50_psa_mps2: to_psa * gmroti[p],
                gm_psa_mps2: to_psa * gm,
                rotd50_sd_m: sd * r50,
                rotd100_sd_m: sd * r100,
            });
        }
    }
    Ok(PairMeasures { rows, summaries })
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Hand values: numpy.percentile(v, [0, 50, 100]) for v = [3, 1, 4, 1, 5, 9, 2, 6]
    /// is [1, 3.5, 9] (sorted 1 1 2 3 4 5 6 9, h = 3.5 between 3 and 4); the max is at
    /// index 5. An odd count takes the middle one; ties give the first index.
    #[test]
    fn percentiles_by_hand() {
        let (p, at) = rotd_percentiles(&[3.0, 1.0, 4.0, 1.0, 5.0, 9.0, 2.0, 6.0]);
        assert_eq!(p, [1.0, 3.5, 9.0]);
        assert_eq!(at, 5);
        let (p, at) = rotd_percentiles(&[2.0, 7.0, 7.0, 0.5, 1.0]);
        assert_eq!(p, [0.5, 2.0, 7.0]);
        assert_eq!(at, 1);
        // Two values: the median is their mean.
        assert_eq!(rotd_percentiles(&[4.0, 2.0]).0, [2.0, 3.0, 4.0]);
    }

    /// Peaks built so the answer is known, with 6 angles (θ_i pairs with θ_{i+3}):
    /// period A gives GM = (1, 2, 4), median 2; period B GM = (3, 2, 1), median 2. The
    /// penalties: θ_0 (1/2 − 1)² + (3/2 − 1)² = 0.5, θ_1 0, θ_2 1 + 0.25: θ_1 wins, and its
    /// GM is GMRotI50 at both periods.
    #[test]
    fn gmroti50_picks_the_angle_closest_to_the_median_at_every_period() {
        let a = [1.0, 2.0, 4.0, 1.0, 2.0, 4.0];
        let b = [3.0, 2.0, 1.0, 3.0, 2.0, 1.0];
        let (i, gm) = gmroti50(&[&a, &b], &[true, true]);
        assert_eq!(i, 1);
        assert_eq!(gm, vec![2.0, 2.0]);
        // Period B alone counted: GM = (3, 2, 1), median 2, θ_1 still exact.
        assert_eq!(gmroti50(&[&a, &b], &[false, true]).0, 1);
        // Only a period where GM = (4, 1, 2) counts (median 2): θ_2 is exact there, and
        // GMRotI50 elsewhere is GM at θ_2 (4 at period A).
        let c = [4.0, 1.0, 2.0, 4.0, 1.0, 2.0];
        assert_eq!(gmroti50(&[&a, &c], &[false, true]), (2, vec![4.0, 2.0]));
    }

    fn pair(h1: Vec<f64>, h2: Vec<f64>) -> PairInput {
        PairInput {
            id: "p".into(),
            dt_s: 0.01,
            h1_mps2: h1,
            h2_mps2: h2,
        }
    }

    #[test]
    fn refuses_odd_angles_bad_tmax_and_wrong_shapes() {
        let grid = OscillatorGrid::new(vec![0.0, 1.0], vec![0.05]).unwrap();
        let p = pair(vec![1.0, 0.0], vec![0.0, 1.0]);
        let peaks = |n: usize| PairPeaks {
            n_angles: n,
            sd_m: vec![1.0; 2 * n],
        };
        let e = measures(&p, &grid, Angles { n: 5 }, &peaks(5), 10.0).unwrap_err();
        assert!(
            e.to_string().contains("give an even --angles (got 5)"),
            "{e}"
        );
        let e = measures(&p, &grid, Angles { n: 4 }, &peaks(4), 0.0).unwrap_err();
        assert_eq!(e, RotdError::BadTmax(0.0));
        let e = measures(&p, &grid, Angles { n: 4 }, &peaks(2), 10.0).unwrap_err();
        assert!(matches!(e, RotdError::PeaksShape { want: 8, .. }), "{e}");
    }

    /// PGA and PGV of a pair with one pulse polarized at 30° from h1: PGA(θ) =
    /// |cos(θ − 30°)|, so RotD100 = 1 at 30°. Over 0..179° at 1° the offsets from 30° are,
    /// folded, 0°, 90° and ±1° … ±89°: sorted, |cos| is cos 90°, cos 89° twice, …, so the
    /// 90th and 91st values are both cos 45° and RotD50 = cos 45°.
    #[test]
    fn pga_and_pgv_rotd_of_a_polarized_pulse() {
        let (c, s) = (30f64.to_radians().cos(), 30f64.to_radians().sin());
        let shape = [0.0, 1.0, 0.0, -1.0, 0.0];
        let p = pair(
            shape.iter().map(|x| x * c).collect(),
            shape.iter().map(|x| x * s).collect(),
        );
        let grid = OscillatorGrid::new(vec![0.0], vec![0.05]).unwrap();
        let angles = Angles::default();
        let peaks = PairPeaks {
            n_angles: 180,
            sd_m: rigid_angle_peaks(&p.h1_mps2, &p.h2_mps2, &angles.cos_sin()),
        };
        let m = measures(&p, &grid, angles, &peaks, 10.0).unwrap();
        let sum = m.summaries[0];
        assert!((sum.pga_rotd100_mps2 - 1.0).abs() < 1e-15, "{sum:?}");
        assert_eq!(m.rows[0].rotd100_angle_deg, 30.0);
        let want50 = 45f64.to_radians().cos();
        assert!((sum.pga_rotd50_mps2 - want50).abs() < 1e-14, "{sum:?}");
        // Velocity: the positive lobe of a (a triangle 1 m/s² high, 0.02 s wide) is
        // 0.01 m/s, reached at the sample where a turns negative; times |cos(θ − 30°)|.
        assert!((sum.pgv_rotd100_mps - 0.01).abs() < 1e-16, "{sum:?}");
        assert!(
            (sum.pgv_rotd50_mps - 0.01 * want50).abs() < 1e-16,
            "{sum:?}"
        );
        assert_eq!(m.rows[0].rotd50_sd_m, 0.0);
        assert_eq!(m.rows[0].rotd100_psa_mps2, sum.pga_rotd100_mps2);
    }
}
