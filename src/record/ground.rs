//! Ground-motion peaks of a record: PGV and PGD.

/// Peak ground velocity and displacement of the piecewise-linear record, integrated
/// exactly (velocity is piecewise quadratic, displacement piecewise cubic; peaks read at
/// the samples and at interior extrema of velocity where a changes sign), from rest, with
/// no baseline correction. Units follow the input: m/s² and s give m/s and m.
pub fn ground_peaks(accel_mps2: &[f64], dt_s: f64) -> (f64, f64) {
    let (mut v, mut d) = (0.0_f64, 0.0_f64);
    let (mut pgv, mut pgd) = (0.0_f64, 0.0_f64);
    for w in accel_mps2.windows(2) {
        let (a0, a1) = (w[0], w[1]);
        // Interior velocity extremum where a(τ) = 0 within the step.
        if a0 * a1 < 0.0 {
            let tau = dt_s * a0 / (a0 - a1);
            let v_ext = v + a0 * tau + (a1 - a0) * tau * tau / (2.0 * dt_s);
            pgv = pgv.max(v_ext.abs());
        }
        // Exact integrals of a linear a over one step.
        d += v * dt_s + (2.0 * a0 + a1) * dt_s * dt_s / 6.0;
        v += (a0 + a1) * dt_s / 2.0;
        pgv = pgv.max(v.abs());
        pgd = pgd.max(d.abs());
    }
    (pgv, pgd)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Constant a0 from rest: v = a0 t, d = a0 t²/2 exactly for piecewise-linear input.
    #[test]
    fn ground_peaks_of_constant_acceleration() {
        let a = vec![2.0; 101];
        let (pgv, pgd) = ground_peaks(&a, 0.01);
        assert!((pgv - 2.0).abs() < 1e-13);
        assert!((pgd - 1.0).abs() < 1e-13);
    }

    /// One triangle pulse up and one down: the velocity peaks where a crosses zero, mid-step.
    #[test]
    fn velocity_peak_between_samples() {
        let a = [0.0, 1.0, -1.0, 0.0];
        let (pgv, _) = ground_peaks(&a, 1.0);
        // v after step 1 = 0.5, then a goes 1 → −1 crossing at τ = 0.5: v = 0.5 + 0.25 = 0.75.
        assert!((pgv - 0.75).abs() < 1e-15, "{pgv}");
    }
}
