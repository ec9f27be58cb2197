//! EN 1998-1:2004 (Eurocode 8 part 1) §3.2.2.2, horizontal elastic response spectrum.
//!
//! - ag = γI·agR (§3.2.1(3)): design ground acceleration on type A ground from the
//!   reference value agR and the importance factor γI (§4.2.5, Table 4.3);
//! - η = √(10/(5 + ξ)) ≥ 0.55, ξ in percent (eq. 3.6);
//! - 0 ≤ T ≤ TB: Se = ag·S·[1 + T/TB·(2.5η − 1)] (eq. 3.2);
//! - TB ≤ T ≤ TC: Se = ag·S·η·2.5 (eq. 3.3);
//! - TC ≤ T ≤ TD: Se = ag·S·η·2.5·TC/T (eq. 3.4);
//! - TD ≤ T ≤ 4 s: Se = ag·S·η·2.5·TC·TD/T² (eq. 3.5);
//! - S, TB, TC, TD per ground type from Table 3.2 (Type 1) and Table 3.3 (Type 2), the
//!   values the standard recommends (a National Annex may change them).
//!
//! The standard defines Se up to T = 4 s only (§3.2.2.2(1)P); longer periods are refused
//! rather than extrapolated. Ground types S1 and S2 need special studies (§3.1.2(4)) and
//! have no table values.

use std::fmt;
use std::str::FromStr;

use super::{DesignCode, DesignError, positive};

/// Which seismicity the spectrum shape is for (§3.2.2.2(2)P): Type 1 for larger
/// (Ms > 5.5) earthquakes, Type 2 for smaller ones.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum SpectrumType {
    Type1,
    Type2,
}

impl FromStr for SpectrumType {
    type Err = DesignError;
    fn from_str(s: &str) -> Result<Self, Self::Err> {
        match s.trim() {
            "1" => Ok(SpectrumType::Type1),
            "2" => Ok(SpectrumType::Type2),
            other => Err(DesignError::Parameter(format!(
                "unknown spectrum type '{other}': EN 1998-1 §3.2.2.2 defines Type 1 and Type 2; give 1 or 2"
            ))),
        }
    }
}

/// Ground type per EN 1998-1 Table 3.1.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum GroundType {
    A,
    B,
    C,
    D,
    E,
}

impl fmt::Display for GroundType {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{self:?}")
    }
}

impl FromStr for GroundType {
    type Err = DesignError;
    fn from_str(s: &str) -> Result<Self, Self::Err> {
        match s.trim().to_ascii_uppercase().as_str() {
            "A" => Ok(GroundType::A),
            "B" => Ok(GroundType::B),
            "C" => Ok(GroundType::C),
            "D" => Ok(GroundType::D),
            "E" => Ok(GroundType::E),
            "S1" | "S2" => Err(DesignError::Parameter(format!(
                "ground type {s}: EN 1998-1 §3.1.2(4) requires special studies for S1 and S2 (no table values); give A, B, C, D or E, or use 'design file' with a site-specific spectrum"
            ))),
            other => Err(DesignError::Parameter(format!(
                "unknown ground type '{other}': EN 1998-1 Table 3.1 defines A, B, C, D, E"
            ))),
        }
    }
}

/// The parameters of one ground type and spectrum type: soil factor S and the corner
/// periods TB, TC, TD (s).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ShapeParameters {
    pub s: f64,
    pub tb_s: f64,
    pub tc_s: f64,
    pub td_s: f64,
}

/// EN 1998-1 Table 3.2 (Type 1) and Table 3.3 (Type 2), recommended values.
pub fn shape_parameters(kind: SpectrumType, ground: GroundType) -> ShapeParameters {
    use GroundType::*;
    let (s, tb_s, tc_s, td_s) = match (kind, ground) {
        // Table 3.2, Type 1.
        (SpectrumType::Type1, A) => (1.0, 0.15, 0.4, 2.0),
        (SpectrumType::Type1, B) => (1.2, 0.15, 0.5, 2.0),
        (SpectrumType::Type1, C) => (1.15, 0.20, 0.6, 2.0),
        (SpectrumType::Type1, D) => (1.35, 0.20, 0.8, 2.0),
        (SpectrumType::Type1, E) => (1.4, 0.15, 0.5, 2.0),
        // Table 3.3, Type 2.
        (SpectrumType::Type2, A) => (1.0, 0.05, 0.25, 1.2),
        (SpectrumType::Type2, B) => (1.35, 0.05, 0.25, 1.2),
        (SpectrumType::Type2, C) => (1.5, 0.10, 0.25, 1.2),
        (SpectrumType::Type2, D) => (1.8, 0.10, 0.30, 1.2),
        (SpectrumType::Type2, E) => (1.6, 0.05, 0.25, 1.2),
    };
    ShapeParameters {
        s,
        tb_s,
        tc_s,
        td_s,
    }
}

/// Damping correction factor η = √(10/(5 + ξ%)) ≥ 0.55 (eq. 3.6); η = 1 at 5 %.
pub fn eta(damping: f64) -> f64 {
    (10.0 / (5.0 + 100.0 * damping)).sqrt().max(0.55)
}

/// The longest period EN 1998-1 §3.2.2.2 defines Se for, s.
pub const MAX_PERIOD_S: f64 = 4.0;

/// The EN 1998-1 §3.2.2.2 horizontal elastic spectrum.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Eurocode8 {
    pub spectrum_type: SpectrumType,
    pub ground: GroundType,
    /// Reference peak ground acceleration on type A ground agR, g.
    pub agr_g: f64,
    /// Importance factor γI (Table 4.3 recommends 0.8, 1.0, 1.2, 1.4).
    pub importance: f64,
    /// Viscous damping ratio ξ (0.05 = 5 %).
    pub damping: f64,
    pub shape: ShapeParameters,
}

impl Eurocode8 {
    pub fn new(
        spectrum_type: SpectrumType,
        ground: GroundType,
        agr_g: f64,
        importance: f64,
        damping: f64,
    ) -> Result<Self, DesignError> {
        positive(
            "ag",
            agr_g,
            "the reference peak ground acceleration agR on type A ground, in g, e.g. 0.25",
        )?;
        positive(
            "importance factor",
            importance,
            "γI of EN 1998-1 Table 4.3, e.g. 1.0",
        )?;
        if !(damping.is_finite() && (0.0..1.0).contains(&damping)) {
            return Err(DesignError::Parameter(format!(
                "damping = {damping} is not allowed: give the viscous damping ratio, 0 <= damping < 1 (0.05 for 5 %)"
            )));
        }
        Ok(Eurocode8 {
            spectrum_type,
            ground,
            agr_g,
            importance,
            damping,
            shape: shape_parameters(spectrum_type, ground),
        })
    }

    /// ag = γI·agR, g (§3.2.1(3)).
    pub fn ag_g(&self) -> f64 {
        self.importance * self.agr_g
    }

    pub fn eta(&self) -> f64 {
        eta(self.damping)
    }
}

impl DesignCode for Eurocode8 {
    fn psa_g(&self, period_s: f64) -> f64 {
        let t = period_s;
        let ShapeParameters {
            s,
            tb_s,
            tc_s,
            td_s,
        } = self.shape;
        let (ag, eta) = (self.ag_g(), self.eta());
        if t <= tb_s {
            ag * s * (1.0 + t / tb_s * (eta * 2.5 - 1.0)) // eq. 3.2
        } else if t <= tc_s {
            ag * s * eta * 2.5 // eq. 3.3
        } else if t <= td_s {
            ag * s * eta * 2.5 * (tc_s / t) // eq. 3.4
        } else {
            ag * s * eta * 2.5 * (tc_s * td_s / (t * t)) // eq. 3.5
        }
    }

    fn label(&self) -> String {
        let k = match self.spectrum_type {
            SpectrumType::Type1 => 1,
            SpectrumType::Type2 => 2,
        };
        format!(
            "EN 1998-1 §3.2.2.2 Type {k}, ground {}, agR = {} g, γI = {}, ξ = {} %",
            self.ground,
            self.agr_g,
            self.importance,
            100.0 * self.damping
        )
    }

    fn corner_periods_s(&self) -> Vec<(&'static str, f64)> {
        vec![
            ("TB", self.shape.tb_s),
            ("TC", self.shape.tc_s),
            ("TD", self.shape.td_s),
        ]
    }

    fn max_period_s(&self) -> Option<f64> {
        Some(MAX_PERIOD_S)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn close(a: f64, b: f64) -> bool {
        (a - b).abs() <= 1e-14 * b.abs().max(1.0)
    }

    #[test]
    fn type1_ground_c_by_hand() {
        // Table 3.2, ground C: S = 1.15, TB = 0.2 s, TC = 0.6 s, TD = 2.0 s.
        // agR = 0.25 g, γI = 1.2 → ag = 0.3 g; ξ = 5 % → η = √(10/10) = 1.
        //   Se(0)   = 0.3·1.15·1 = 0.345 g (eq. 3.2 at T = 0: ag·S);
        //   Se(0.1) = 0.345·(1 + 0.5·1.5) = 0.60375 g;
        //   Se(TB..TC) = 0.3·1.15·2.5 = 0.8625 g (eq. 3.3);
        //   Se(1.2) = 0.8625·0.6/1.2 = 0.43125 g (eq. 3.4);
        //   Se(TD)  = 0.8625·0.6/2 = 0.25875 g;
        //   Se(4)   = 0.8625·0.6·2/16 = 0.0646875 g (eq. 3.5).
        let e = Eurocode8::new(SpectrumType::Type1, GroundType::C, 0.25, 1.2, 0.05).unwrap();
        assert_eq!(
            e.shape,
            ShapeParameters {
                s: 1.15,
                tb_s: 0.2,
                tc_s: 0.6,
                td_s: 2.0
            }
        );
        assert!(close(e.ag_g(), 0.3));
        for (t, want) in [
            (0.0, 0.345),
            (0.1, 0.60375),
            (0.2, 0.8625),
            (0.6, 0.8625),
            (1.2, 0.43125),
            (2.0, 0.25875),
            (4.0, 0.0646875),
        ] {
            assert!(
                close(e.psa_g(t), want),
                "Se({t}) = {} not {want}",
                e.psa_g(t)
            );
        }
    }

    #[test]
    fn type2_ground_d_with_damping_by_hand() {
        // Table 3.3, ground D: S = 1.8, TB = 0.1, TC = 0.3, TD = 1.2 s.
        // agR = 0.1 g, γI = 1; ξ = 10 % → η = √(10/15) = 0.816497
        //   plateau = 0.1·1.8·0.816497·2.5 = 0.367423 g;
        //   Se(1.2) = plateau·0.3/1.2 = 0.0918559 g; Se(2) = plateau·0.3·1.2/4.
        let e = Eurocode8::new(SpectrumType::Type2, GroundType::D, 0.1, 1.0, 0.10).unwrap();
        let eta = (10.0f64 / 15.0).sqrt();
        assert!(close(e.eta(), eta));
        let plateau = 0.1 * 1.8 * eta * 2.5;
        assert!(close(e.psa_g(0.2), plateau));
        assert!((plateau - 0.367423).abs() < 1e-6);
        assert!(close(e.psa_g(1.2), plateau * 0.25));
        assert!(close(e.psa_g(2.0), plateau * 0.3 * 1.2 / 4.0));
        assert!(close(e.psa_g(0.0), 0.18));
    }

    #[test]
    fn eta_floor_and_tables() {
        // eq. 3.6: η = 0.55 from ξ = 10/0.55² − 5 = 28.06 % up.
        assert!(close(eta(0.05), 1.0));
        assert!(close(eta(0.0), 2f64.sqrt()));
        assert_eq!(eta(0.5), 0.55);
        // Spot checks of the tables.
        use GroundType::*;
        let p = shape_parameters(SpectrumType::Type1, D);
        assert_eq!((p.s, p.tb_s, p.tc_s, p.td_s), (1.35, 0.2, 0.8, 2.0));
        let p = shape_parameters(SpectrumType::Type2, E);
        assert_eq!((p.s, p.tb_s, p.tc_s, p.td_s), (1.6, 0.05, 0.25, 1.2));
        let p = shape_parameters(SpectrumType::Type1, A);
        assert_eq!((p.s, p.tb_s, p.tc_s, p.td_s), (1.0, 0.15, 0.4, 2.0));
    }

    #[test]
    fn bad_parameters() {
        let e = "F".parse::<GroundType>().unwrap_err().to_string();
        assert!(
            e.contains("unknown ground type 'F'") && e.contains("A, B, C, D, E"),
            "{e}"
        );
        assert!(
            "s1".parse::<GroundType>()
                .unwrap_err()
                .to_string()
                .contains("special studies")
        );
        assert!("c".parse::<GroundType>().is_ok());
        assert!("3".parse::<SpectrumType>().is_err());
        assert!(Eurocode8::new(SpectrumType::Type1, GroundType::A, -0.2, 1.0, 0.05).is_err());
        assert!(Eurocode8::new(SpectrumType::Type1, GroundType::A, 0.2, 0.0, 0.05).is_err());
        assert!(Eurocode8::new(SpectrumType::Type1, GroundType::A, 0.2, 1.0, 5.0).is_err());
        // Beyond 4 s the spectrum is undefined: tabulating there is refused.
        let e = Eurocode8::new(SpectrumType::Type1, GroundType::A, 0.2, 1.0, 0.05).unwrap();
        let err = crate::design::DesignSpectrum::tabulate(&e, &[1.0, 5.0])
            .unwrap_err()
            .to_string();
        assert!(err.contains("4 s"), "{err}");
    }
}
