//! ASCE/SEI 7-16 §11.4.6 "Design Response Spectrum" (identical in form to ASCE 7-10
//! §11.4.5): the two-parameter spectrum built from SDS, SD1 and the long-period transition
//! period TL.
//!
//! - T0 = 0.2·SD1/SDS, TS = SD1/SDS (§11.4.6 definitions);
//! - T < T0: Sa = SDS·(0.4 + 0.6·T/T0) (eq. 11.4-5);
//! - T0 ≤ T ≤ TS: Sa = SDS;
//! - TS < T ≤ TL: Sa = SD1/T (eq. 11.4-6);
//! - T > TL: Sa = SD1·TL/T² (eq. 11.4-7).
//!
//! ASCE 7-22 replaced this by a multi-period spectrum (its §11.4.5.2 and §21.2); that one
//! is not implemented here — use `design file` with the USGS multi-period values for it.

use super::{DesignCode, DesignError, positive};

/// The ASCE 7-16 §11.4.6 spectrum. Accelerations in g, periods in s. The spectrum is for
/// 5 % damping (the code's only level; §11.4.6 gives no damping correction).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Asce7 {
    pub sds_g: f64,
    pub sd1_g: f64,
    pub tl_s: f64,
}

impl Asce7 {
    pub fn new(sds_g: f64, sd1_g: f64, tl_s: f64) -> Result<Self, DesignError> {
        positive(
            "SDS",
            sds_g,
            "the design short-period spectral acceleration in g, e.g. 1.0",
        )?;
        positive(
            "SD1",
            sd1_g,
            "the design 1-second spectral acceleration in g, e.g. 0.6",
        )?;
        positive(
            "TL",
            tl_s,
            "the long-period transition period in s, from the TL maps of ASCE 7-16 chapter 22, e.g. 8",
        )?;
        let a = Asce7 { sds_g, sd1_g, tl_s };
        if tl_s <= a.ts_s() {
            return Err(DesignError::Parameter(format!(
                "TL = {tl_s} s is not longer than TS = SD1/SDS = {} s: the §11.4.6 spectrum needs TL > TS (check SDS, SD1 and TL)",
                a.ts_s()
            )));
        }
        Ok(a)
    }

    /// T0 = 0.2·SD1/SDS, s (§11.4.6).
    pub fn t0_s(&self) -> f64 {
        0.2 * self.sd1_g / self.sds_g
    }

    /// TS = SD1/SDS, s (§11.4.6).
    pub fn ts_s(&self) -> f64 {
        self.sd1_g / self.sds_g
    }
}

impl DesignCode for Asce7 {
    fn psa_g(&self, period_s: f64) -> f64 {
        let t = period_s;
        if t < self.t0_s() {
            self.sds_g * (0.4 + 0.6 * t / self.t0_s()) // eq. 11.4-5
        } else if t <= self.ts_s() {
            self.sds_g // plateau, §11.4.6 item 2
        } else if t <= self.tl_s {
            self.sd1_g / t // eq. 11.4-6
        } else {
            self.sd1_g * self.tl_s / (t * t) // eq. 11.4-7
        }
    }

    fn label(&self) -> String {
        format!(
            "ASCE 7-16 §11.4.6, SDS = {} g, SD1 = {} g, TL = {} s",
            self.sds_g, self.sd1_g, self.tl_s
        )
    }

    fn corner_periods_s(&self) -> Vec<(&'static str, f64)> {
        vec![("T0", self.t0_s()), ("TS", self.ts_s()), ("TL", self.tl_s)]
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn close(a: f64, b: f64) -> bool {
        (a - b).abs() <= 1e-14 * b.abs().max(1.0)
    }

    #[test]
    fn corner_values_by_hand() {
        // SDS = 1.0 g, SD1 = 0.6 g, TL = 8 s:
        //   T0 = 0.2·0.6/1.0 = 0.12 s, TS = 0.6/1.0 = 0.6 s;
        //   Sa(0)    = 1.0·(0.4 + 0) = 0.4 g;
        //   Sa(0.06) = 1.0·(0.4 + 0.6·0.06/0.12) = 0.7 g (half way up the ramp);
        //   Sa(T0) = Sa(TS) = SDS = 1.0 g;
        //   Sa(1.0)  = 0.6/1.0 = 0.6 g;
        //   Sa(TL)   = 0.6/8 = 0.075 g, continuous with 0.6·8/8² = 0.075 g;
        //   Sa(10)   = 0.6·8/10² = 0.048 g.
        let a = Asce7::new(1.0, 0.6, 8.0).unwrap();
        assert!(close(a.t0_s(), 0.12));
        assert!(close(a.ts_s(), 0.6));
        for (t, want) in [
            (0.0, 0.4),
            (0.06, 0.7),
            (0.12, 1.0),
            (0.3, 1.0),
            (0.6, 1.0),
            (1.0, 0.6),
            (2.0, 0.3),
            (8.0, 0.075),
            (10.0, 0.048),
        ] {
            assert!(
                close(a.psa_g(t), want),
                "Sa({t}) = {} not {want}",
                a.psa_g(t)
            );
        }
        // Continuity at the corners (a coding slip in a branch shows here).
        for (_, tc) in a.corner_periods_s() {
            let (lo, hi) = (a.psa_g(tc * (1.0 - 1e-12)), a.psa_g(tc * (1.0 + 1e-12)));
            assert!((lo - hi).abs() < 1e-9, "jump at {tc}: {lo} vs {hi}");
        }
    }

    #[test]
    fn bad_parameters_say_what_to_change() {
        let e = Asce7::new(-1.0, 0.6, 8.0).unwrap_err().to_string();
        assert!(e.contains("SDS = -1") && e.contains("positive"), "{e}");
        assert!(Asce7::new(1.0, 0.0, 8.0).is_err());
        assert!(Asce7::new(1.0, 0.6, f64::NAN).is_err());
        let e = Asce7::new(1.0, 0.6, 0.5).unwrap_err().to_string();
        assert!(e.contains("TL") && e.contains("TS"), "{e}");
    }
}
