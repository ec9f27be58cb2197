//! Units. Internally everything is SI: seconds, metres, m/s, m/s². Accelerations reported
//! "in g" use standard gravity exactly.

use std::fmt;
use std::str::FromStr;

/// Standard gravity, m/s² (exact by definition, CGPM 1901). PSA and SA are reported in g.
pub const G_MPS2: f64 = 9.806_65;

/// 1 gal = 1 cm/s².
pub const GAL_MPS2: f64 = 0.01;

/// The avoirdupois pound, kg (exact by the 1959 agreement).
pub const LB_KG: f64 = 0.453_592_37;

/// One kip (1000 lbf), N: a thousand pounds under standard gravity (exact).
pub const KIP_N: f64 = 1000.0 * LB_KG * G_MPS2;

/// One kip·s²/in, the US customary mass unit of structural analysis (a kip of force per
/// in/s² of acceleration), kg.
pub const KIP_S2_PER_IN_KG: f64 = KIP_N / 0.0254;

/// Length unit of the displacement and velocity columns (`--length-unit`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum LengthUnit {
    #[default]
    M,
    Cm,
    Mm,
    In,
    Ft,
}

impl LengthUnit {
    /// How many metres one of this unit is (inch and foot exact by the 1959 agreement).
    pub fn metres(self) -> f64 {
        match self {
            LengthUnit::M => 1.0,
            LengthUnit::Cm => 0.01,
            LengthUnit::Mm => 0.001,
            LengthUnit::In => 0.0254,
            LengthUnit::Ft => 0.3048,
        }
    }

    /// Convert a value in metres (or m/s) into this unit (or this unit per second).
    pub fn from_m(self, value_m: f64) -> f64 {
        value_m / self.metres()
    }

    /// Convert a value in this unit into metres.
    pub fn to_m(self, value: f64) -> f64 {
        value * self.metres()
    }

    /// The suffix used in column names: `sd_<suffix>`, `sv_<suffix>ps`.
    pub fn suffix(self) -> &'static str {
        match self {
            LengthUnit::M => "m",
            LengthUnit::Cm => "cm",
            LengthUnit::Mm => "mm",
            LengthUnit::In => "in",
            LengthUnit::Ft => "ft",
        }
    }
}

impl fmt::Display for LengthUnit {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.suffix())
    }
}

impl FromStr for LengthUnit {
    type Err = String;
    fn from_str(s: &str) -> Result<Self, Self::Err> {
        match s.trim().to_ascii_lowercase().as_str() {
            "m" => Ok(LengthUnit::M),
            "cm" => Ok(LengthUnit::Cm),
            "mm" => Ok(LengthUnit::Mm),
            "in" | "inch" => Ok(LengthUnit::In),
            "ft" | "foot" => Ok(LengthUnit::Ft),
            other => Err(format!(
                "unknown length unit '{other}': use one of m, cm, mm, in, ft"
            )),
        }
    }
}

/// Unit of an acceleration series as stated in a file header or by `--units`.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum AccelUnit {
    /// Multiples of standard gravity.
    G,
    /// cm/s² (gal).
    Gal,
    /// m/s².
    Mps2,
    /// mm/s².
    Mmps2,
    /// in/s².
    Inps2,
    /// ft/s².
    Ftps2,
}

impl AccelUnit {
    /// Factor that turns a value in this unit into m/s².
    pub fn to_mps2(self) -> f64 {
        match self {
            AccelUnit::G => G_MPS2,
            AccelUnit::Gal => GAL_MPS2,
            AccelUnit::Mps2 => 1.0,
            AccelUnit::Mmps2 => 0.001,
            AccelUnit::Inps2 => 0.0254,
            AccelUnit::Ftps2 => 0.3048,
        }
    }

    pub fn name(self) -> &'static str {
        match self {
            AccelUnit::G => "g",
            AccelUnit::Gal => "cm/s2",
            AccelUnit::Mps2 => "m/s2",
            AccelUnit::Mmps2 => "mm/s2",
            AccelUnit::Inps2 => "in/s2",
            AccelUnit::Ftps2 => "ft/s2",
        }
    }
}

impl fmt::Display for AccelUnit {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name())
    }
}

impl FromStr for AccelUnit {
    type Err = String;
    fn from_str(s: &str) -> Result<Self, Self::Err> {
        let t: String = s
            .trim()
            .to_ascii_lowercase()
            .chars()
            .filter(|c| !c.is_whitespace())
            .collect();
        match t.as_str() {
            "g" | "g's" | "gs" => Ok(AccelUnit::G),
            "gal" | "cm/s2" | "cm/s^2" | "cm/s/s" | "cm/sec2" | "cm/sec/sec" | "cmps2" => {
                Ok(AccelUnit::Gal)
            }
            "m/s2" | "m/s^2" | "m/s/s" | "mps2" => Ok(AccelUnit::Mps2),
            "mm/s2" | "mm/s^2" | "mmps2" => Ok(AccelUnit::Mmps2),
            "in/s2" | "in/s^2" | "inps2" => Ok(AccelUnit::Inps2),
            "ft/s2" | "ft/s^2" | "ftps2" => Ok(AccelUnit::Ftps2),
            other => Err(format!(
                "unknown acceleration unit '{other}': use one of g, gal (cm/s2), m/s2, mm/s2, in/s2, ft/s2"
            )),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn length_units_round_trip_and_parse() {
        for u in [
            LengthUnit::M,
            LengthUnit::Cm,
            LengthUnit::Mm,
            LengthUnit::In,
            LengthUnit::Ft,
        ] {
            assert_eq!(u.suffix().parse::<LengthUnit>().unwrap(), u);
            assert!((u.to_m(u.from_m(1.2345)) - 1.2345).abs() < 1e-15);
        }
        assert_eq!(LengthUnit::In.from_m(0.0254), 1.0);
        assert!("furlong".parse::<LengthUnit>().is_err());
    }

    #[test]
    fn accel_units_parse() {
        assert_eq!("G".parse::<AccelUnit>().unwrap(), AccelUnit::G);
        assert_eq!("cm/sec2".parse::<AccelUnit>().unwrap(), AccelUnit::Gal);
        assert_eq!("m/s^2".parse::<AccelUnit>().unwrap(), AccelUnit::Mps2);
        assert_eq!(AccelUnit::G.to_mps2(), 9.80665);
        assert!("parsecs".parse::<AccelUnit>().is_err());
    }
}
