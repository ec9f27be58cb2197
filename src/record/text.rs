//! Plain text and CSV: two columns (time, acceleration) or a single column of acceleration.
//!
//! Header lines (anything before the first all-numeric line) and comment lines (`#`, `%`,
//! `!`) may state the units, e.g. `time,acc (g)` or `# Time (s),Acceleration (g's)`;
//! otherwise `--units` must. Fields are separated by commas, semicolons, tabs or blanks.
//! Decimal commas, as European spreadsheets write them (`0,02;0,0063`), are read too: see
//! [`Style`]. Two-column files must have a uniform time step; single-column files need `--dt`.

use std::borrow::Cow;
use std::path::Path;

use super::fortran::{parse_fortran_f64, parse_value};
use super::{Format, ReadError, ReadOptions, Record, RecordMeta, record_id, text_lines};
use crate::units::AccelUnit;

/// Sniffing allows at most this many header lines before the numbers start: record formats
/// with long headers (SMC: 11 text lines, COSMOS: 13, K-NET: 17) never pass for text.
const MAX_SNIFF_HEADER: usize = 10;
/// Numeric lines a sniffer inspects.
const SNIFF_LINES: usize = 50;

/// A comment line: `#`, `%` or `!` first (also how `classify` skips them).
pub(super) fn is_comment(line: &str) -> bool {
    matches!(line.trim_start().chars().next(), Some('#' | '%' | '!'))
}

/// How a file writes its numbers.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Style {
    /// Decimal points; fields separated by commas, semicolons, tabs or blanks.
    Dot,
    /// Decimal commas (`0,0063`); fields separated by semicolons, tabs or blanks. Chosen when
    /// a data line reads as numbers with a comma between digits, separated by `;` or blanks
    /// (`0,02;0,0063`, `0,02<TAB>0,0063`), and no data line has a decimal point. A lone
    /// `0,1` per line stays a two-column CSV of integers.
    DecimalComma,
}

/// Data lines a style decision looks at.
const STYLE_LINES: usize = 50;

/// `[+-]digits,digits[exponent]`: a number written with a decimal comma.
fn is_decimal_comma_number(f: &str) -> bool {
    let Some((int, frac)) = f.split_once(',') else {
        return false;
    };
    let int = int.strip_prefix(['+', '-']).unwrap_or(int);
    !int.is_empty()
        && int.bytes().all(|b| b.is_ascii_digit())
        && frac.as_bytes().first().is_some_and(u8::is_ascii_digit)
        && parse_fortran_f64(&f.replacen(',', ".", 1)).is_some_and(|r| r.is_ok())
}

/// The [`Style`] of `text`, from its first [`STYLE_LINES`] data-looking lines.
pub fn style(text: &str) -> Style {
    let mut comma_votes = 0;
    let mut looked = 0;
    for line in text_lines(text) {
        if looked == STYLE_LINES {
            break;
        }
        if line.trim().is_empty() || is_comment(line) || !line.bytes().any(|b| b.is_ascii_digit()) {
            continue;
        }
        let dot = fields(line, Style::Dot);
        if is_numeric(&dot) {
            looked += 1;
            if dot.iter().any(|f| f.contains('.')) {
                return Style::Dot;
            }
        }
        let fs: Vec<&str> = split(line, Style::DecimalComma).collect();
        let numbers = fs
            .iter()
            .all(|f| is_decimal_comma_number(f) || parse_fortran_f64(f).is_some_and(|r| r.is_ok()));
        if numbers && fs.iter().any(|f| f.contains(',')) && (line.contains(';') || fs.len() >= 2) {
            comma_votes += 1;
            looked += usize::from(!is_numeric(&dot));
        }
    }
    if comma_votes > 0 {
        Style::DecimalComma
    } else {
        Style::Dot
    }
}

fn split(line: &str, style: Style) -> impl Iterator<Item = &str> {
    line.split(move |c: char| c == ';' || c.is_whitespace() || (c == ',' && style == Style::Dot))
        .filter(|f| !f.is_empty())
}

/// The fields of a line, decimal commas made points.
fn fields(line: &str, style: Style) -> Vec<Cow<'_, str>> {
    split(line, style)
        .map(|f| {
            if style == Style::DecimalComma && f.contains(',') {
                Cow::Owned(f.replacen(',', ".", 1))
            } else {
                Cow::Borrowed(f)
            }
        })
        .collect()
}

/// The numbers of a line in `style`, when every field is one (for [`super::classify`]).
pub fn numeric_fields(line: &str, style: Style) -> Option<Vec<f64>> {
    fields(line, style)
        .iter()
        .map(|f| parse_fortran_f64(f).and_then(Result::ok))
        .collect::<Option<Vec<f64>>>()
        .filter(|v| !v.is_empty())
}

/// All fields are numbers (NaN counts: the reader reports it with its line).
fn is_numeric(fs: &[Cow<'_, str>]) -> bool {
    !fs.is_empty()
        && fs
            .iter()
            .all(|f| parse_fortran_f64(f).is_some_and(|r| r.is_ok()))
}

/// The file has `ncols` numeric columns after at most [`MAX_SNIFF_HEADER`] header lines,
/// on every inspected line; with two columns the first (time) increases.
fn sniff_columns(text: &str, ncols: usize) -> bool {
    let style = style(text);
    let mut header = 0;
    let mut seen = 0;
    let mut last_time = f64::NEG_INFINITY;
    for line in text_lines(text) {
        if line.trim().is_empty() || is_comment(line) {
            continue;
        }
        let fs = fields(line, style);
        if !is_numeric(&fs) {
            if seen > 0 {
                return false;
            }
            header += 1;
            if header > MAX_SNIFF_HEADER {
                return false;
            }
            continue;
        }
        if fs.len() != ncols {
            return false;
        }
        if ncols == 2 {
            let t = parse_fortran_f64(&fs[0])
                .and_then(Result::ok)
                .unwrap_or(f64::NAN);
            if t.is_nan() || t <= last_time {
                return false;
            }
            last_time = t;
        }
        seen += 1;
        if seen == SNIFF_LINES {
            break;
        }
    }
    seen >= 2
}

pub fn sniff_two_column(text: &str) -> bool {
    sniff_columns(text, 2)
}

pub fn sniff_one_column(text: &str) -> bool {
    sniff_columns(text, 1)
}

/// Numeric rows with their 1-based line numbers (decimal commas made points), and the
/// header/comment lines.
struct Table<'a> {
    rows: Vec<(usize, Vec<Cow<'a, str>>)>,
    header: Vec<&'a str>,
}

fn table<'a>(path: &Path, text: &'a str, ncols: usize, what: &str) -> Result<Table<'a>, ReadError> {
    let style = style(text);
    let mut rows = Vec::new();
    let mut header = Vec::new();
    for (i, line) in text_lines(text).enumerate() {
        if line.trim().is_empty() {
            continue;
        }
        if is_comment(line) {
            header.push(line);
            continue;
        }
        let fs = fields(line, style);
        if rows.is_empty() && !is_numeric(&fs) {
            header.push(line);
            continue;
        }
        if fs.len() != ncols {
            return Err(ReadError::new(
                path,
                Some(i + 1),
                format!(
                    "expected {ncols} column(s) ({what}) but this line has {}: every data line \
                     must have the same columns",
                    fs.len()
                ),
            ));
        }
        rows.push((i + 1, fs));
    }
    if rows.is_empty() {
        return Err(ReadError::new(path, None, "no numeric data lines found"));
    }
    Ok(Table { rows, header })
}

/// Units the header states: in parentheses or brackets (`acc (g)`, `[cm/s2]`) or after
/// `units=`, `units:` or `units of`. An error when it states two different ones.
fn header_units(path: &Path, header: &[&str]) -> Result<Option<(AccelUnit, String)>, ReadError> {
    let mut found: Option<(AccelUnit, String)> = None;
    for line in header {
        let mut candidates: Vec<String> = Vec::new();
        let mut rest = *line;
        while let Some(open) = rest.find(['(', '[']) {
            let close_ch = if rest.as_bytes()[open] == b'(' {
                ')'
            } else {
                ']'
            };
            let Some(len) = rest[open + 1..].find(close_ch) else {
                break;
            };
            candidates.push(rest[open + 1..open + 1 + len].to_string());
            rest = &rest[open + 1 + len + 1..];
        }
        let lower = line.to_ascii_lowercase();
        for key in ["units=", "units:", "units of", "unit="] {
            if let Some(p) = lower.find(key)
                && let Some(tok) = line[p + key.len()..]
                    .split(|c: char| c.is_whitespace() || c == ',' || c == ';')
                    .find(|t| !t.is_empty())
            {
                candidates.push(tok.to_string());
            }
        }
        for c in candidates {
            if let Ok(u) = c.parse::<AccelUnit>() {
                match &found {
                    Some((prev, prev_text)) if *prev != u => {
                        return Err(ReadError::new(
                            path,
                            None,
                            format!(
                                "the header states two acceleration units, '{prev_text}' and \
                                 '{c}': fix the header or remove the wrong one"
                            ),
                        ));
                    }
                    Some(_) => {}
                    None => found = Some((u, c)),
                }
            }
        }
    }
    Ok(found)
}

fn units(
    path: &Path,
    header: &[&str],
    opts: &ReadOptions,
) -> Result<(AccelUnit, Option<String>), ReadError> {
    if let Some((u, t)) = header_units(path, header)? {
        return Ok((u, Some(t)));
    }
    opts.units.map(|u| (u, None)).ok_or_else(|| {
        ReadError::new(
            path,
            None,
            "the file does not state its acceleration units: pass --units (g, gal, m/s2, ...)",
        )
    })
}

/// Half a unit of the last printed digit of `field`; fixed-notation fields count at least
/// `min_decimals` decimals (writers drop trailing zeros: "0.01" in a column of "0.005").
fn half_unit(field: &str, min_decimals: usize) -> f64 {
    let f = field.trim().to_ascii_lowercase();
    let (mant, exp) = match f.split_once(['e', 'd']) {
        Some((m, e)) => (m, e.parse::<i32>().unwrap_or(0)),
        None => (f.as_str(), 0),
    };
    let mut dec = mant.split_once('.').map_or(0, |(_, d)| d.len());
    if !f.contains(['e', 'd']) {
        dec = dec.max(min_decimals);
    }
    // Saturating: an exponent such as e-2147483648 is a (zero) number, not an overflow.
    0.5 * 10f64.powi(exp.saturating_sub(dec.min(MAX_DECIMALS) as i32))
}

/// Printed decimals beyond this say nothing more about an f64 time (17 significant digits).
const MAX_DECIMALS: usize = 30;

fn fixed_decimals(field: &str) -> Option<usize> {
    let f = field.trim();
    (!f.contains(['e', 'E', 'd', 'D'])).then(|| f.split_once('.').map_or(0, |(_, d)| d.len()))
}

/// Check the time column is uniform and return its step.
///
/// The reference step is `(t_last − t_0)/(n − 1)`. Each step may differ from it by the
/// printing resolution (just under two half-units of the last printed digit: both ends can be
/// rounded) plus 1e-6·dt. A step off by more than half the median step (a gap, a repeated or
/// decreasing time) is reported first, at its own line.
fn uniform_dt(path: &Path, times: &[(usize, f64, &str)]) -> Result<f64, ReadError> {
    let n = times.len();
    let decimals = times
        .iter()
        .filter_map(|(_, _, f)| fixed_decimals(f))
        .max()
        .unwrap_or(0)
        .min(MAX_DECIMALS);
    let mut steps: Vec<f64> = times.windows(2).map(|w| w[1].1 - w[0].1).collect();
    for (w, s) in times.windows(2).zip(&steps) {
        if *s <= 0.0 {
            return Err(ReadError::new(
                path,
                Some(w[1].0),
                format!(
                    "time {} does not increase after {} (line {}): the first column must be \
                     increasing time in seconds",
                    w[1].2, w[0].2, w[0].0
                ),
            ));
        }
    }
    let dt = (times[n - 1].1 - times[0].1) / (n - 1) as f64;
    let sorted = {
        steps.sort_by(f64::total_cmp);
        steps[steps.len() / 2]
    };
    let t_max = times[n - 1].1.abs().max(times[0].1.abs());
    for pass in [0, 1] {
        for w in times.windows(2) {
            let s = w[1].1 - w[0].1;
            let (reference, tol) = if pass == 0 {
                (sorted, 0.5 * sorted)
            } else {
                let res = half_unit(w[0].2, decimals) + half_unit(w[1].2, decimals);
                (dt, 0.999 * res + 1e-6 * dt + 1e-12 * t_max)
            };
            if (s - reference).abs() > tol {
                return Err(ReadError::new(
                    path,
                    Some(w[1].0),
                    format!(
                        "the time step is not uniform here: {} to {} is {s} s where the record's \
                         step is {reference} s; resample the record to a constant step (or give \
                         a single column with --dt)",
                        w[0].2, w[1].2
                    ),
                ));
            }
        }
    }
    // Give the printed step exactly when it is one ("0.005", not 0.005000000000000001).
    let snapped: f64 = format!("{dt:.decimals$}").parse().unwrap_or(dt);
    Ok(if (snapped - dt).abs() <= 1e-9 * dt {
        snapped
    } else {
        dt
    })
}

pub fn read_two_column(
    path: &Path,
    text: &str,
    opts: &ReadOptions,
) -> Result<Vec<Record>, ReadError> {
    let t = table(path, text, 2, "time, acceleration")?;
    let (unit, stated) = units(path, &t.header, opts)?;
    let mut times = Vec::with_capacity(t.rows.len());
    let mut accel = Vec::with_capacity(t.rows.len());
    for (line, fs) in &t.rows {
        times.push((*line, parse_value(path, *line, &fs[0], &"time")?, &*fs[0]));
        accel.push(parse_value(path, *line, &fs[1], &"acceleration")? * unit.to_mps2());
    }
    if times.len() < 2 {
        return Err(ReadError::new(
            path,
            None,
            "only one data line: a record needs at least 2 samples",
        ));
    }
    let dt = uniform_dt(path, &times)?;
    Ok(vec![record(path, Format::Text2, dt, accel, stated)])
}

pub fn read_one_column(
    path: &Path,
    text: &str,
    opts: &ReadOptions,
) -> Result<Vec<Record>, ReadError> {
    let t = table(path, text, 1, "acceleration")?;
    let units = units(path, &t.header, opts);
    let dt = match (opts.dt_s, &units) {
        (Some(dt), _) => dt,
        (None, Ok(_)) => {
            return Err(ReadError::new(
                path,
                None,
                "a single-column file gives no time step: pass --dt <seconds>",
            ));
        }
        (None, Err(_)) => {
            return Err(ReadError::new(
                path,
                None,
                "a single-column file gives no time step and no units: pass --dt <seconds> \
                 and --units (g, gal, m/s2, ...)",
            ));
        }
    };
    let (unit, stated) = units?;
    if !(dt.is_finite() && dt > 0.0) {
        return Err(ReadError::new(
            path,
            None,
            format!("--dt {dt}: the time step must be a positive number of seconds"),
        ));
    }
    let accel = t
        .rows
        .iter()
        .map(|(line, fs)| Ok(parse_value(path, *line, &fs[0], &"acceleration")? * unit.to_mps2()))
        .collect::<Result<Vec<f64>, ReadError>>()?;
    Ok(vec![record(path, Format::Text1, dt, accel, stated)])
}

fn record(path: &Path, format: Format, dt: f64, accel: Vec<f64>, stated: Option<String>) -> Record {
    Record {
        id: record_id(path, None),
        source: path.to_path_buf(),
        format,
        component: None,
        dt_s: dt,
        accel_mps2: accel,
        meta: RecordMeta {
            stated_units: stated,
            ..RecordMeta::default()
        },
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::units::G_MPS2;

    fn opts(units: Option<AccelUnit>, dt: Option<f64>) -> ReadOptions {
        ReadOptions {
            units,
            dt_s: dt,
            ..ReadOptions::default()
        }
    }

    fn two(text: &str, o: &ReadOptions) -> Result<Vec<Record>, ReadError> {
        read_two_column(Path::new("r/x.csv"), text, o)
    }

    #[test]
    fn csv_with_units_in_header() {
        let text = "# Time Series: somewhere\n# Time (s),Acceleration (g's)\n0.0,-6.6E-4\n0.005,1e-3\n0.01,0.5\n0.015,-0.25\n";
        assert!(sniff_two_column(text));
        assert!(!sniff_one_column(text));
        let r = &two(text, &ReadOptions::default()).unwrap()[0];
        assert_eq!(r.id, "x");
        assert_eq!(r.format, Format::Text2);
        assert_eq!(r.dt_s, 0.005);
        assert_eq!(
            r.accel_mps2,
            vec![
                -6.6e-4 * G_MPS2,
                1e-3 * G_MPS2,
                0.5 * G_MPS2,
                -0.25 * G_MPS2
            ]
        );
        assert_eq!(r.meta.stated_units.as_deref(), Some("g's"));
    }

    #[test]
    fn whitespace_columns_and_unit_spellings() {
        let text = "t [s]   a [cm/s2]\n 0.00  1.0\n 0.02  2.0\n 0.04  -3.0\n";
        let r = &two(text, &ReadOptions::default()).unwrap()[0];
        assert_eq!(r.dt_s, 0.02);
        assert_eq!(r.accel_mps2, vec![0.01, 0.02, -0.03]);
        let text = "time acc units=gal\n0 1\n0.5 2\n";
        assert_eq!(
            two(text, &ReadOptions::default()).unwrap()[0].accel_mps2[1],
            0.02
        );
    }

    #[test]
    fn units_fall_back_to_option_or_error() {
        let text = "0,1\n0.01,2\n0.02,3\n";
        let r = &two(text, &opts(Some(AccelUnit::Mps2), None)).unwrap()[0];
        assert_eq!(r.accel_mps2, vec![1.0, 2.0, 3.0]);
        assert_eq!(r.dt_s, 0.01);
        let e = two(text, &ReadOptions::default()).unwrap_err();
        assert!(e.message.contains("--units"), "{e}");
        let e = two("t (s), a (g), b (gal)\n0,1\n1,2\n", &ReadOptions::default()).unwrap_err();
        assert!(e.message.contains("two acceleration units"), "{e}");
    }

    #[test]
    fn non_uniform_time_names_the_line() {
        let o = opts(Some(AccelUnit::G), None);
        // A missing sample on line 5.
        let e = two("time,acc\n0,1\n0.01,1\n0.02,1\n0.04,1\n0.05,1\n", &o).unwrap_err();
        assert_eq!(e.line, Some(5), "{e}");
        // A small jitter, beyond the printing resolution (4 decimals), on line 4.
        let e = two(
            "0.0000,1\n0.0100,1\n0.0200,1\n0.0302,1\n0.0400,1\n0.0500,1\n",
            &o,
        )
        .unwrap_err();
        assert_eq!(e.line, Some(4), "{e}");
        // Time going backwards.
        let e = two("0,1\n0.01,1\n0.005,1\n", &o).unwrap_err();
        assert_eq!(e.line, Some(3), "{e}");
        assert!(e.message.contains("increase"), "{e}");
    }

    #[test]
    fn rounded_time_of_an_uneven_step_is_uniform() {
        // dt = 1/3 s printed with 3 decimals: steps 0.333 / 0.334 are rounding, not jitter.
        let text: String = (0..30)
            .map(|i| format!("{:.3},1\n", i as f64 / 3.0))
            .collect();
        let r = &two(&text, &opts(Some(AccelUnit::G), None)).unwrap()[0];
        assert!((r.dt_s - 1.0 / 3.0).abs() < 1e-4, "{}", r.dt_s);
    }

    #[test]
    fn bad_values_name_their_line() {
        let o = opts(Some(AccelUnit::G), None);
        let e = two("time,acc\n0,1\n0.01,NaN\n0.02,1\n", &o).unwrap_err();
        assert_eq!(e.line, Some(3), "{e}");
        assert!(e.message.contains("finite"), "{e}");
        let e = two("time,acc\n0,1\n0.01,1\n0.02,1x\n", &o).unwrap_err();
        assert_eq!(e.line, Some(4), "{e}");
        let e = two("time,acc\n0,1\n0.01,1,7\n", &o).unwrap_err();
        assert_eq!(e.line, Some(3), "{e}");
        assert!(e.message.contains("has 3"), "{e}");
    }

    #[test]
    fn single_column_needs_dt_and_units() {
        let text = "acceleration\n0.1\n-0.2\n0.3\n";
        assert!(sniff_one_column(text));
        assert!(!sniff_two_column(text));
        let p = Path::new("s.txt");
        let r = &read_one_column(p, text, &opts(Some(AccelUnit::G), Some(0.01))).unwrap()[0];
        assert_eq!(r.format, Format::Text1);
        assert_eq!(r.dt_s, 0.01);
        assert_eq!(
            r.accel_mps2,
            vec![0.1 * G_MPS2, -0.2 * G_MPS2, 0.3 * G_MPS2]
        );
        let e = read_one_column(p, text, &opts(Some(AccelUnit::G), None)).unwrap_err();
        assert!(
            e.message.contains("--dt") && !e.message.contains("--units"),
            "{e}"
        );
        let e = read_one_column(p, text, &opts(None, Some(0.01))).unwrap_err();
        assert!(
            e.message.contains("--units") && !e.message.contains("--dt"),
            "{e}"
        );
        let e = read_one_column(p, text, &opts(None, None)).unwrap_err();
        assert!(
            e.message.contains("--units") && e.message.contains("--dt"),
            "{e}"
        );
        let e = read_one_column(p, text, &opts(Some(AccelUnit::G), Some(0.0))).unwrap_err();
        assert!(e.message.contains("positive"), "{e}");
        let e =
            read_one_column(p, "0.1\ninf\n", &opts(Some(AccelUnit::G), Some(0.01))).unwrap_err();
        assert_eq!(e.line, Some(2), "{e}");
    }

    #[test]
    fn sniffers_refuse_record_formats_and_prose() {
        let peer = "PEER NGA STRONG MOTION DATABASE RECORD\nX, 1/1/2000, Y, 90\nACCELERATION TIME SERIES IN UNITS OF G\nNPTS=      6, DT=   .0100 SEC,\n  .1E-02  .2E-02  .3E-02  .4E-02  .5E-02\n  .6E-02\n";
        assert!(!sniff_two_column(peer) && !sniff_one_column(peer));
        let knet =
            "    1000     2000     3000     4000     5000     6000     7000     8000\n".repeat(3);
        assert!(!sniff_two_column(&knet) && !sniff_one_column(&knet));
        let prose = "This is a README.\nIt has words, and 2 numbers 3.\n";
        assert!(!sniff_two_column(prose) && !sniff_one_column(prose));
        let many_headers = "h\n".repeat(11) + "0,1\n0.01,2\n0.02,3\n";
        assert!(!sniff_two_column(&many_headers));
    }
}
