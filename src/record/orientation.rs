//! Which way a component points, from what the file calls it: what pairing needs to know
//! (horizontal or vertical, and the azimuth where the file gives one).
//!
//! Files name components in many ways: PEER and SMC write the azimuth ("180", "090", "360"),
//! older PEER names prefix it with the station code ("ELC270"), CSMIP V2 writes
//! "Chan 1: 360 Deg" or "Chan 2: Up", K-NET "N-S"/"E-W"/"U-D", SEED channel codes "HNE",
//! "BNZ", "HN1", compass bearings "S00E", "N45W". [`from_component`] reads them all, in one
//! place, so every reader means the same thing by an orientation.

/// The orientation of one component.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub enum Orientation {
    /// The file does not say (or says something this reader cannot tell apart).
    #[default]
    Unknown,
    /// Up, down or vertical of unstated sense: never paired.
    Vertical,
    /// Horizontal, with its azimuth where the file gives one: degrees clockwise from north,
    /// in [0, 360) (360 is north, 0).
    Horizontal { azimuth_deg: Option<f64> },
}

impl Orientation {
    pub fn is_horizontal(self) -> bool {
        matches!(self, Orientation::Horizontal { .. })
    }

    /// The azimuth of a horizontal component, where known.
    pub fn azimuth_deg(self) -> Option<f64> {
        match self {
            Orientation::Horizontal { azimuth_deg } => azimuth_deg,
            _ => None,
        }
    }

    /// A horizontal component at `deg` clockwise from north (any real value, wrapped to
    /// [0, 360)); `None` for a value that is not finite.
    pub fn azimuth(deg: f64) -> Option<Orientation> {
        deg.is_finite().then(|| Orientation::Horizontal {
            azimuth_deg: Some(wrap_deg(deg)),
        })
    }
}

/// `deg` wrapped to [0, 360): 360 ≡ 0, −90 ≡ 270.
pub fn wrap_deg(deg: f64) -> f64 {
    let w = deg.rem_euclid(360.0);
    // rem_euclid can round up to exactly 360.0 for a tiny negative input.
    if w >= 360.0 { 0.0 } else { w }
}

const HORIZONTAL: Orientation = Orientation::Horizontal { azimuth_deg: None };

fn at(deg: f64) -> Orientation {
    Orientation::Horizontal {
        azimuth_deg: Some(wrap_deg(deg)),
    }
}

/// Words that name a vertical component.
const VERTICAL_WORDS: [&str; 12] = [
    "UP", "DOWN", "DWN", "DN", "UD", "U-D", "V", "VER", "VERT", "VERTICAL", "Z", "UP-DOWN",
];

/// Words that name a horizontal component of unstated azimuth: CSMIP/COSMOS H1/H2,
/// longitudinal/transverse/radial (relative to a structure or the event).
const HORIZONTAL_WORDS: [&str; 14] = [
    "H1",
    "H2",
    "HOR1",
    "HOR2",
    "L",
    "T",
    "LONG",
    "TRAN",
    "TRANS",
    "RAD",
    "RADL",
    "TANG",
    "R",
    "HORIZONTAL",
];

/// The orientation a component string states.
///
/// Accepted (case-insensitive; a parenthesised remark and a leading "Chan n:" are ignored,
/// as is a trailing "Deg"): an azimuth in degrees, alone or after a station code ("180",
/// "ELC270", "360 Deg": 0 to 360, 360 ≡ 0); N, E, S, W, N-S, E-W (and NS, EW, NS2, EW1
/// ...); compass bearings N45E, S00E, N10W; SEED channel codes whose last letter is the
/// orientation (HNZ vertical, HNN north, HNE east, HN1/HN2 horizontal of unstated azimuth);
/// Up, Down, UD, U-D, Vert, V, Z (vertical); H1, H2, L, T, Long, Tran, Radl, Tang
/// (horizontal, azimuth unstated); "<code>-UP" as PEER names its verticals. Anything else
/// is [`Orientation::Unknown`].
pub fn from_component(text: &str) -> Orientation {
    let upper = text.to_ascii_uppercase();
    let s = upper.split('(').next().unwrap_or("").trim();
    let s = strip_chan_prefix(s);
    let mut tokens = s
        .split(|c: char| c.is_whitespace() || c == ',' || c == ':')
        .filter(|t| !t.is_empty());
    let Some(first) = tokens.next() else {
        return Orientation::Unknown;
    };
    let first = first
        .strip_suffix("DEG")
        .filter(|t| !t.is_empty())
        .unwrap_or(first);
    token_orientation(first)
}

/// "CHAN 1: H1" -> "H1"; anything else as it is.
fn strip_chan_prefix(s: &str) -> &str {
    let Some(rest) = s.strip_prefix("CHAN") else {
        return s;
    };
    let rest = rest.trim_start_matches(|c: char| c == '.' || c.is_whitespace());
    let rest = rest.trim_start_matches(|c: char| c.is_ascii_digit());
    rest.trim_start().strip_prefix(':').unwrap_or(rest).trim()
}

fn token_orientation(t: &str) -> Orientation {
    if VERTICAL_WORDS.contains(&t) {
        return Orientation::Vertical;
    }
    if HORIZONTAL_WORDS.contains(&t) {
        return HORIZONTAL;
    }
    if let Some(o) = direction(t) {
        return o;
    }
    // K-NET/KiK-net extension style: NS1, EW2, UD1 (the digit numbers the sensor).
    if let Some(o) = t
        .strip_suffix(|c: char| c.is_ascii_digit())
        .filter(|p| ["NS", "EW", "UD"].contains(p))
        .map(token_orientation)
    {
        return o;
    }
    if let Some(o) = bearing(t) {
        return o;
    }
    if let Some(o) = seed_code(t) {
        return o;
    }
    if let Some(o) = trailing_azimuth(t) {
        return o;
    }
    // PEER names verticals "<station>-UP" / "<station>-DWN"; "ELC-V".
    if let Some((_, last)) = t.rsplit_once('-')
        && VERTICAL_WORDS.contains(&last)
    {
        return Orientation::Vertical;
    }
    Orientation::Unknown
}

fn direction(t: &str) -> Option<Orientation> {
    Some(match t {
        "N" | "NS" | "N-S" | "NORTH" => at(0.0),
        "E" | "EW" | "E-W" | "EAST" => at(90.0),
        "S" | "SOUTH" => at(180.0),
        "W" | "WEST" => at(270.0),
        _ => return None,
    })
}

/// Compass bearing "N45E", "S00E", "N10.5W": from N or S, the angle towards E or W.
fn bearing(t: &str) -> Option<Orientation> {
    let from = t.chars().next()?;
    let to = t.chars().last()?;
    if !matches!(from, 'N' | 'S') || !matches!(to, 'E' | 'W') || t.len() < 3 {
        return None;
    }
    let angle: f64 = t[1..t.len() - 1].parse().ok()?;
    if !(0.0..=90.0).contains(&angle) {
        return None;
    }
    Some(match (from, to) {
        ('N', 'E') => at(angle),
        ('N', _) => at(360.0 - angle),
        ('S', 'E') => at(180.0 - angle),
        _ => at(180.0 + angle),
    })
}

/// SEED channel code: band letter, instrument letter (N accelerometer, H/L seismometer,
/// G gravimeter), orientation letter (SEED manual, appendix A).
fn seed_code(t: &str) -> Option<Orientation> {
    let b = t.as_bytes();
    if b.len() != 3 || !b[0].is_ascii_uppercase() || !b"NHLG".contains(&b[1]) {
        return None;
    }
    Some(match b[2] {
        b'Z' => Orientation::Vertical,
        b'N' => at(0.0),
        b'E' => at(90.0),
        // 1 and 2 are horizontal in practice (SEED: "orthogonal, nontraditional"); 3 is
        // usually the vertical but SEED does not promise it.
        b'1' | b'2' => HORIZONTAL,
        b'3' => Orientation::Unknown,
        _ => return None,
    })
}

/// An azimuth in degrees at the end of the token, after letters only: "180", "090",
/// "ELC270", "I-ELC180", "22.5". Values above 360 are not azimuths.
fn trailing_azimuth(t: &str) -> Option<Orientation> {
    let start = t
        .char_indices()
        .rev()
        .take_while(|(_, c)| c.is_ascii_digit() || *c == '.')
        .last()
        .map(|(i, _)| i)?;
    let (prefix, number) = t.split_at(start);
    if !prefix
        .chars()
        .all(|c| c.is_ascii_alphabetic() || c == '-' || c == '_')
    {
        return None;
    }
    let deg: f64 = number.parse().ok()?;
    (0.0..=360.0).contains(&deg).then(|| at(deg))
}

#[cfg(test)]
mod tests {
    use super::*;

    fn az(text: &str) -> Option<f64> {
        match from_component(text) {
            Orientation::Horizontal { azimuth_deg } => azimuth_deg,
            o => panic!("'{text}': {o:?}, expected horizontal"),
        }
    }

    #[test]
    fn azimuths_in_degrees() {
        for (text, want) in [
            ("180", 180.0),
            ("090", 90.0),
            ("0", 0.0),
            ("360", 0.0),
            ("228", 228.0),
            ("ELC270", 270.0),
            ("I-ELC180", 180.0),
            ("Chan 1: 360 Deg", 0.0),
            ("Chan  3:  90 Deg", 90.0),
            ("Chan 2: 22.5 deg", 22.5),
            ("090 (USC STATION 90040)", 90.0),
            ("45DEG", 45.0),
        ] {
            assert_eq!(az(text), Some(want), "'{text}'");
        }
    }

    #[test]
    fn directions_and_bearings() {
        for (text, want) in [
            ("N", 0.0),
            ("E", 90.0),
            ("S", 180.0),
            ("W", 270.0),
            ("N-S", 0.0),
            ("E-W", 90.0),
            ("NS2", 0.0),
            ("EW1", 90.0),
            ("N-S surface (KiK-net ch 4)", 0.0),
            ("E-W borehole (KiK-net ch 2)", 90.0),
            ("N45E", 45.0),
            ("N10W", 350.0),
            ("S00E", 180.0),
            ("S30E", 150.0),
            ("S45W", 225.0),
            ("HNE", 90.0),
            ("HNN", 0.0),
            ("BNN", 0.0),
        ] {
            assert_eq!(az(text), Some(want), "'{text}'");
        }
    }

    #[test]
    fn horizontal_of_unstated_azimuth() {
        for text in ["Chan 1: H1", "Chan 3: H2", "HN1", "BN2", "L", "Tran", "h2"] {
            assert_eq!(az(text), None, "'{text}'");
        }
    }

    #[test]
    fn verticals() {
        for text in [
            "UP",
            "Chan 2: Up",
            "DWN",
            "Down",
            "U-D",
            "U-D surface (KiK-net ch 6)",
            "UD1",
            "HNZ",
            "BNZ",
            "V",
            "ELC-UP",
            "Vertical",
        ] {
            assert_eq!(from_component(text), Orientation::Vertical, "'{text}'");
        }
    }

    #[test]
    fn unknown_is_unknown() {
        for text in ["", "Other", "?", "400", "12345", "ch-1x", "HN3", "Chan 1:"] {
            assert_eq!(from_component(text), Orientation::Unknown, "'{text}'");
        }
    }

    #[test]
    fn wrapping() {
        assert_eq!(wrap_deg(360.0), 0.0);
        assert_eq!(wrap_deg(-90.0), 270.0);
        assert_eq!(wrap_deg(-1e-20), 0.0);
        assert_eq!(wrap_deg(725.0), 5.0);
        assert_eq!(Orientation::azimuth(f64::NAN), None);
    }
}
