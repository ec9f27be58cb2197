//! The oscillator grid: the periods and damping ratios every record is integrated for.

use std::path::Path;

/// The 111 periods (s) of the PEER NGA-West2 flatfile, 0.01 to 20 s (Ancheta et al. 2014,
/// PEER report 2013/03, table of PSA periods); the same list as the PEER oracle in
/// data/oracles/peer_nga_west2_RSN8883_RSN8884.json, which a unit test checks.
pub const NGA_WEST2_PERIODS_S: [f64; 111] = [
    0.01, 0.02, 0.022, 0.025, 0.029, 0.03, 0.032, 0.035, 0.036, 0.04, 0.042, 0.044, 0.045, 0.046,
    0.048, 0.05, 0.055, 0.06, 0.065, 0.067, 0.07, 0.075, 0.08, 0.085, 0.09, 0.095, 0.1, 0.11, 0.12,
    0.13, 0.133, 0.14, 0.15, 0.16, 0.17, 0.18, 0.19, 0.2, 0.22, 0.24, 0.25, 0.26, 0.28, 0.29, 0.3,
    0.32, 0.34, 0.35, 0.36, 0.38, 0.4, 0.42, 0.44, 0.45, 0.46, 0.48, 0.5, 0.55, 0.6, 0.65, 0.667,
    0.7, 0.75, 0.8, 0.85, 0.9, 0.95, 1.0, 1.1, 1.2, 1.3, 1.4, 1.5, 1.6, 1.7, 1.8, 1.9, 2.0, 2.2,
    2.4, 2.5, 2.6, 2.8, 3.0, 3.2, 3.4, 3.5, 3.6, 3.8, 4.0, 4.2, 4.4, 4.6, 4.8, 5.0, 5.5, 6.0, 6.5,
    7.0, 7.5, 8.0, 8.5, 9.0, 9.5, 10.0, 11.0, 12.0, 13.0, 14.0, 15.0, 20.0,
];

/// The most periods a `log:` spec or a period file may give: far beyond any spectrum an
/// engineer plots (the NGA-West2 grid has 111), and it keeps a typo such as
/// `log:0.01:10:1e9` from asking for gigabytes before any record is read.
pub const MAX_PERIODS: usize = 100_000;

/// A bad `--periods` or `--damping` value.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("{0}")]
pub struct GridError(pub String);

/// Periods x damping ratios. Period 0 stands for PGA (a rigid oscillator).
#[derive(Debug, Clone, PartialEq)]
pub struct OscillatorGrid {
    pub periods_s: Vec<f64>,
    pub dampings: Vec<f64>,
}

/// One oscillator of the grid, in the order oscillators are laid out everywhere:
/// damping-major, period-minor (`index = d * n_periods + p`).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Oscillator {
    pub period_s: f64,
    pub damping: f64,
}

impl OscillatorGrid {
    pub fn new(periods_s: Vec<f64>, dampings: Vec<f64>) -> Result<Self, GridError> {
        if periods_s.is_empty() {
            return Err(GridError("no periods given".into()));
        }
        if dampings.is_empty() {
            return Err(GridError("no damping ratios given".into()));
        }
        // Library users build grids directly: the same rules as the parsers.
        let periods_s = check_unique(periods_s, "period", "s", None)?;
        let dampings = check_unique(dampings, "damping ratio", "", None)?;
        for &t in &periods_s {
            if !t.is_finite() || t < 0.0 {
                return Err(GridError(format!(
                    "period {t} s is not allowed: periods must be finite and >= 0 (0 means PGA)"
                )));
            }
        }
        for &z in &dampings {
            if !z.is_finite() || !(0.0..10.0).contains(&z) {
                return Err(GridError(format!(
                    "damping ratio {z} is out of range: give ratios of critical, 0 <= damping < 10 (e.g. 0.05 for 5 %)"
                )));
            }
        }
        Ok(OscillatorGrid {
            periods_s,
            dampings,
        })
    }

    pub fn len(&self) -> usize {
        self.periods_s.len() * self.dampings.len()
    }

    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    pub fn oscillator(&self, index: usize) -> Oscillator {
        let np = self.periods_s.len();
        Oscillator {
            period_s: self.periods_s[index % np],
            damping: self.dampings[index / np],
        }
    }

    pub fn oscillators(&self) -> impl Iterator<Item = Oscillator> + '_ {
        (0..self.len()).map(|i| self.oscillator(i))
    }
}

/// Parse `--periods`: `nga-west2`, `log:MIN:MAX:COUNT` (both ends included), a comma list,
/// or `@FILE` (one period a line; blank lines and `#` comments ignored).
pub fn parse_periods(spec: &str) -> Result<Vec<f64>, GridError> {
    let spec = spec.trim();
    if spec.eq_ignore_ascii_case("nga-west2") {
        return Ok(NGA_WEST2_PERIODS_S.to_vec());
    }
    if let Some(rest) = spec.strip_prefix("log:") {
        let parts: Vec<&str> = rest.split(':').collect();
        if parts.len() != 3 {
            return Err(GridError(format!(
                "'{spec}': expected log:MIN:MAX:COUNT, e.g. log:0.01:10:100"
            )));
        }
        let min = parse_number(parts[0], "MIN")?;
        let max = parse_number(parts[1], "MAX")?;
        let count: usize = parts[2].trim().parse().map_err(|_| {
            GridError(format!(
                "'{spec}': COUNT '{}' is not a whole number",
                parts[2]
            ))
        })?;
        if !(min > 0.0 && max > min) || count < 2 {
            return Err(GridError(format!(
                "'{spec}': need 0 < MIN < MAX and COUNT >= 2"
            )));
        }
        if count > MAX_PERIODS {
            return Err(GridError(format!(
                "'{spec}': COUNT {count} is more than the {MAX_PERIODS} periods a grid may have"
            )));
        }
        let (lmin, lmax) = (min.ln(), max.ln());
        let mut v: Vec<f64> = (0..count)
            .map(|i| (lmin + (lmax - lmin) * i as f64 / (count - 1) as f64).exp())
            .collect();
        // Both ends exactly as given, not as exp(ln(x)) rounds them.
        v[0] = min;
        v[count - 1] = max;
        // MIN and MAX so close that neighbours round to the same f64.
        return check_unique(v, "period", "s", None);
    }
    if let Some(file) = spec.strip_prefix('@') {
        return read_period_file(Path::new(file));
    }
    let v = spec
        .split(',')
        .map(|s| parse_number(s, "period"))
        .collect::<Result<Vec<_>, _>>()?;
    check_periods(v, None)
}

fn read_period_file(path: &Path) -> Result<Vec<f64>, GridError> {
    let bytes = std::fs::read(path)
        .map_err(|e| GridError(format!("@{}: cannot read: {e}", path.display())))?;
    parse_period_list(
        &String::from_utf8_lossy(&bytes),
        &path.display().to_string(),
    )
}

/// The periods of a period file's text (one a line; blank lines and `#` comments ignored;
/// `\n`, `\r\n` or `\r` line ends; a UTF-8 BOM ignored). `name` labels messages
/// (`NAME:LINE: ...`).
pub fn parse_period_list(text: &str, name: &str) -> Result<Vec<f64>, GridError> {
    let text = text.strip_prefix('\u{feff}').unwrap_or(text);
    let mut v = Vec::new();
    for (i, line) in crate::record::text_lines(text).enumerate() {
        let t = line.split('#').next().unwrap_or("").trim();
        if t.is_empty() {
            continue;
        }
        let p: f64 = t.parse().map_err(|_| {
            GridError(format!(
                "{name}:{}: '{t}' is not a period in seconds",
                i + 1
            ))
        })?;
        v.push(p);
        if v.len() > MAX_PERIODS {
            return Err(GridError(format!(
                "{name}:{}: more than the {MAX_PERIODS} periods a grid may have",
                i + 1
            )));
        }
    }
    if v.is_empty() {
        return Err(GridError(format!("{name}: no periods in file")));
    }
    check_periods(v, Some(name))
}

fn check_periods(v: Vec<f64>, source: Option<&str>) -> Result<Vec<f64>, GridError> {
    if let Some(&bad) = v.iter().find(|t| !t.is_finite() || **t < 0.0) {
        return Err(GridError(format!(
            "{}period {bad} s is not allowed: periods must be >= 0 (0 means PGA)",
            prefix(source)
        )));
    }
    check_unique(v, "period", "s", source)
}

/// `"NAME: "` for messages about values read from a file, nothing for a command-line list
/// (the caller names the option).
fn prefix(source: Option<&str>) -> String {
    source.map(|s| format!("{s}: ")).unwrap_or_default()
}

/// Refuse a value given twice: every period and damping ratio names one column of results,
/// so a repeat would write two rows that `suite` cannot tell apart. `source` names the file
/// the values came from, if any.
fn check_unique(
    v: Vec<f64>,
    kind: &str,
    unit: &str,
    source: Option<&str>,
) -> Result<Vec<f64>, GridError> {
    let mut order: Vec<usize> = (0..v.len()).collect();
    order.sort_by(|&a, &b| v[a].total_cmp(&v[b]).then(a.cmp(&b)));
    if let Some(w) = order.windows(2).find(|w| v[w[0]] == v[w[1]]) {
        let unit = if unit.is_empty() {
            String::new()
        } else {
            format!(" {unit}")
        };
        return Err(GridError(format!(
            "{}{kind} {}{unit} is given twice (values {} and {} of the list): give each {kind} once",
            prefix(source),
            v[w[0]],
            w[0] + 1,
            w[1] + 1
        )));
    }
    Ok(v)
}

fn parse_number(s: &str, what: &str) -> Result<f64, GridError> {
    s.trim()
        .parse::<f64>()
        .map_err(|_| GridError(format!("{what} '{}' is not a number", s.trim())))
}

/// Parse `--damping`: a comma list of ratios of critical damping (0.05 = 5 %).
pub fn parse_dampings(spec: &str) -> Result<Vec<f64>, GridError> {
    let v = spec
        .split(',')
        .map(|s| parse_number(s, "damping ratio"))
        .collect::<Result<Vec<_>, _>>()?;
    for &z in &v {
        if !(0.0..10.0).contains(&z) {
            return Err(GridError(format!(
                "damping ratio {z} is out of range: give ratios of critical, 0 <= damping < 10 (e.g. 0.05 for 5 %)"
            )));
        }
    }
    check_unique(v, "damping ratio", "", None)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn nga_west2_periods_match_the_peer_oracle() {
        let text = include_str!("../data/oracles/peer_nga_west2_RSN8883_RSN8884.json");
        let start = text.find("\"period\"").unwrap();
        let open = start + text[start..].find('[').unwrap();
        let close = open + text[open..].find(']').unwrap();
        let periods: Vec<f64> = text[open + 1..close]
            .split(',')
            .map(|s| s.trim().parse().unwrap())
            .collect();
        assert_eq!(periods, NGA_WEST2_PERIODS_S.to_vec());
    }

    #[test]
    fn period_specs() {
        assert_eq!(parse_periods("nga-west2").unwrap().len(), 111);
        let l = parse_periods("log:0.01:10:4").unwrap();
        assert_eq!(l[0], 0.01);
        assert_eq!(l[3], 10.0);
        assert!((l[1] - 0.1).abs() < 1e-15 && (l[2] - 1.0).abs() < 1e-14);
        assert_eq!(parse_periods("0, 0.2,1").unwrap(), vec![0.0, 0.2, 1.0]);
        assert!(parse_periods("0.1,-1").is_err());
        assert!(parse_periods("0.1,abc").is_err());
        assert!(parse_periods("log:1:0.1:5").is_err());
        assert!(parse_periods("log:0.1:1").is_err());
        let e = parse_periods("log:0.01:10:1000000000000").unwrap_err();
        assert!(e.0.contains("100000 periods"), "{e}");
    }

    #[test]
    fn repeated_values_are_refused_naming_them() {
        let e = parse_periods("0.1,0.5,0.10").unwrap_err();
        assert!(
            e.0.contains("period 0.1 s is given twice (values 1 and 3"),
            "{e}"
        );
        let e = parse_dampings("0.05,0.02,0.050").unwrap_err();
        assert!(e.0.contains("damping ratio 0.05 is given twice"), "{e}");
        assert!(OscillatorGrid::new(vec![1.0, 1.0], vec![0.05]).is_err());
        // Distinct values that print alike are distinct.
        assert_eq!(parse_periods("0.1,0.1000000000000001").unwrap().len(), 2);
        assert!(parse_period_list("0.2\n0.2\n", "f").is_err());
    }

    #[test]
    fn period_lists_take_any_line_ending_and_a_bom() {
        let want = vec![0.1, 0.2, 0.3];
        for text in [
            "0.1\n0.2\n0.3\n",
            "0.1\r\n0.2\r\n0.3",
            "0.1\r0.2\r0.3\r",
            "\u{feff}0.1\n0.2\n0.3",
        ] {
            assert_eq!(parse_period_list(text, "f").unwrap(), want, "{text:?}");
        }
        // Line numbers count a CRLF once and a lone CR once.
        let e = parse_period_list("0.1\r\n0.2\r\nx\r\n", "f").unwrap_err();
        assert!(e.0.contains("f:3:"), "{e}");
        let e = parse_period_list("0.1\r0.2\rx", "f").unwrap_err();
        assert!(e.0.contains("f:3:"), "{e}");
    }

    #[test]
    fn period_file_errors_name_the_line() {
        let dir = tempfile::tempdir().unwrap();
        let p = dir.path().join("p.txt");
        std::fs::write(&p, "# periods\n0.1\n\n0.2\nxyz\n").unwrap();
        let e = parse_periods(&format!("@{}", p.display())).unwrap_err();
        assert!(e.0.contains(":5:"), "{e}");
        std::fs::write(&p, "0.1\n0.2 # two\n").unwrap();
        assert_eq!(
            parse_periods(&format!("@{}", p.display())).unwrap(),
            vec![0.1, 0.2]
        );
    }

    #[test]
    fn damping_specs_and_layout() {
        assert_eq!(parse_dampings("0.02,0.05").unwrap(), vec![0.02, 0.05]);
        assert!(parse_dampings("-0.1").is_err());
        assert!(parse_dampings("0.05,x").is_err());
        let g = OscillatorGrid::new(vec![0.1, 0.2, 0.3], vec![0.02, 0.05]).unwrap();
        assert_eq!(g.len(), 6);
        assert_eq!(
            g.oscillator(4),
            Oscillator {
                period_s: 0.2,
                damping: 0.05
            }
        );
    }
}
