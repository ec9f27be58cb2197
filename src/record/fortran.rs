//! Fortran fixed-width and free-format number reading, shared by the readers of formats
//! written by Fortran programs (COSMOS, CSMIP, SMC) and of the free-format ones (PEER AT2,
//! K-NET): field splitting by column, edit descriptors such as `(8f10.6)`, blocks of values
//! with line-numbered errors, and "the number after this key" for header lines.

use std::fmt;
use std::path::Path;

use super::ReadError;

/// Parse a Fortran-style fixed-width field ("  .0100", "1.1365572E-02", "-5.7981615D-03").
/// Blank fields are `None`.
pub fn parse_fortran_f64(field: &str) -> Option<Result<f64, String>> {
    let t = field.trim_ascii();
    if t.is_empty() {
        return None;
    }
    // Fortran's D exponent; most files have none, so allocate only when there is one.
    let parsed = if t.bytes().any(|b| b == b'D' || b == b'd') {
        t.replace(['D', 'd'], "E").parse::<f64>()
    } else {
        t.parse::<f64>()
    };
    Some(parsed.map_err(|_| format!("'{t}' is not a number")))
}

/// Split a line into fixed-width fields of `width` characters (values can touch in
/// Fortran formats, so whitespace splitting is wrong). Trailing partial field included.
pub fn fixed_width_fields(line: &str, width: usize) -> impl Iterator<Item = &str> {
    let line = line.trim_end_matches(['\r', '\n']);
    let width = width.max(1);
    (0..line.len().div_ceil(width)).map(move |i| {
        let start = i * width;
        let end = start.saturating_add(width).min(line.len());
        // A field that cuts a (Latin-1) character in two is no number: blank, then reported.
        line.get(start..end).unwrap_or("")
    })
}

/// Parse one numeric field that sits on 1-based line `line`: it must be a number and finite.
/// `what` names the value in messages ("acceleration value", "real-header #62").
/// `what` names the value for the error message; it is only formatted on error (this runs
/// once per sample, millions of times a suite).
pub fn parse_value(
    path: &Path,
    line: usize,
    field: &str,
    what: &dyn fmt::Display,
) -> Result<f64, ReadError> {
    match parse_fortran_f64(field) {
        None => Err(ReadError::new(
            path,
            Some(line),
            format!("{what} is blank where a number was expected"),
        )),
        Some(Err(e)) => Err(ReadError::new(
            path,
            Some(line),
            format!("{what}: {e}; the line must hold numbers only"),
        )),
        Some(Ok(v)) if !v.is_finite() => Err(ReadError::new(
            path,
            Some(line),
            format!(
                "{what} is {}: every value must be a finite number",
                field.trim()
            ),
        )),
        Some(Ok(v)) => Ok(v),
    }
}

/// Layout of a Fortran edit descriptor such as `(8f10.6)`: `per_line` fields of `width`
/// characters on each full line. Both are at most [`MAX_DESCRIPTOR`].
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct FixedLayout {
    pub per_line: usize,
    pub width: usize,
}

/// The largest repeat count or field width taken from a header's format: real formats have a
/// few values of a few tens of columns per line; a larger one is a damaged header, and
/// refusing it keeps column arithmetic far from overflow.
pub const MAX_DESCRIPTOR: usize = 1000;

/// Parse the layout out of a Fortran format as record headers state it: `(8f10.6)`,
/// `Format=(1E15.6)`, `(10I8)`, `(1p5e15.7)`, `5(es14.7e1)`. `None` when there is no
/// recognizable descriptor.
pub fn parse_fortran_format(s: &str) -> Option<FixedLayout> {
    // "units=cm/sec2(04),Format=(1E15.6)": the format is what follows "Format".
    let s = match s.to_ascii_lowercase().rfind("format") {
        Some(p) => &s[p..],
        None => s,
    };
    let open = s.find('(')?;
    let close = s.rfind(')')?;
    if close <= open {
        return None;
    }
    // A repeat count can sit outside the parentheses: "5(es14.7e1)".
    let outer_repeat: String = {
        let before = s[..open].trim_end();
        let k = before
            .chars()
            .rev()
            .take_while(|c| c.is_ascii_digit())
            .count();
        before[before.len() - k..].to_string()
    };
    let inner: String = outer_repeat
        .chars()
        .chain(s[open + 1..close].chars())
        .filter(|c| !matches!(c, '(' | ')' | ' ' | ','))
        .collect::<String>()
        .to_ascii_lowercase();
    let mut rest = inner.as_str();
    // A leading scale factor ("1p") only moves the decimal point.
    if let Some(p) = rest.find('p')
        && rest[..p].chars().all(|c| c.is_ascii_digit() || c == '-')
    {
        rest = &rest[p + 1..];
    }
    let digits = |t: &str| t.chars().take_while(|c| c.is_ascii_digit()).count();
    let n = digits(rest);
    let per_line = if n == 0 { 1 } else { rest[..n].parse().ok()? };
    rest = &rest[n..];
    let letters = rest.chars().take_while(|c| c.is_ascii_alphabetic()).count();
    if letters == 0 || !matches!(rest.as_bytes()[0], b'e' | b'f' | b'i' | b'd' | b'g') {
        return None;
    }
    rest = &rest[letters..];
    let w = digits(rest);
    let width: usize = rest[..w].parse().ok()?;
    ((1..=MAX_DESCRIPTOR).contains(&per_line) && (1..=MAX_DESCRIPTOR).contains(&width))
        .then_some(FixedLayout { per_line, width })
}

/// Read `n` values written in fixed-width fields (`layout`), starting at 0-based line index
/// `start` of `lines`. Every line holds `layout.per_line` values except the block's last one,
/// which holds the rest. Fields are split by column, never by whitespace, because Fortran
/// values can touch (`1.1365572E-02-5.7981615E-03`). Returns the values and the index of the
/// first line after the block. `what` names the block in messages ("acceleration data").
pub fn read_fixed_block(
    path: &Path,
    lines: &[&str],
    start: usize,
    n: usize,
    layout: FixedLayout,
    what: &str,
) -> Result<(Vec<f64>, usize), ReadError> {
    let FixedLayout { per_line, width } = layout;
    // Never reserve more than the lines left can hold, whatever `n` a header claims.
    let mut values = Vec::with_capacity(n.min(max_fixed_values(lines, start, layout)));
    let mut idx = start;
    while values.len() < n {
        let Some(line) = lines.get(idx) else {
            return Err(ReadError::new(
                path,
                Some(lines.len().max(1)),
                format!(
                    "file ends after {} of the {n} {what} values the header announces: \
                     the file is truncated (download it again) or the header count is wrong",
                    values.len()
                ),
            ));
        };
        let line_no = idx + 1;
        if is_text_line(line) {
            return Err(ReadError::new(
                path,
                Some(line_no),
                format!(
                    "{what} stops after {} of the {n} values the header announces (this line \
                     is text): data are missing or the header count is wrong",
                    values.len()
                ),
            ));
        }
        let expected = per_line.min(n - values.len());
        let fields: Vec<&str> = fixed_width_fields(line, width).collect();
        for k in 0..expected {
            let field = fields.get(k).copied().unwrap_or("");
            if field.trim_ascii().is_empty() {
                return Err(ReadError::new(
                    path,
                    Some(line_no),
                    format!(
                        "{what}: this line holds {} value(s) where {expected} (format {per_line} \
                         per line, {width} columns each) are needed to reach the {n} values the \
                         header announces: the file is truncated or the header count is wrong",
                        fields.iter().filter(|f| !f.trim().is_empty()).count()
                    ),
                ));
            }
            let n = values.len() + 1;
            let what_k = format_args!(
                "{what}, value {n} (columns {}-{})",
                k * width + 1,
                (k + 1) * width
            );
            values.push(parse_value(path, line_no, field, &what_k)?);
        }
        if fields.iter().skip(expected).any(|f| !f.trim().is_empty()) {
            return Err(ReadError::new(
                path,
                Some(line_no),
                format!(
                    "{what}: more values than the {n} the header announces (this line should \
                     hold {expected}): the header count is wrong or the line is not in the \
                     stated format"
                ),
            ));
        }
        idx += 1;
    }
    Ok((values, idx))
}

/// A line of words rather than numbers: it holds a word of three or more letters that is not
/// NaN/Inf (Fortran exponents have one letter, E or D). Marks where a data block ends.
pub fn is_text_line(line: &str) -> bool {
    line.split(|c: char| !c.is_ascii_alphabetic())
        .filter(|w| w.len() >= 3)
        .any(|w| !matches!(w.to_ascii_lowercase().as_str(), "nan" | "inf" | "infinity"))
}

/// Read whitespace-separated values from line index `start` to the end of `lines` (blank
/// lines allowed). With `expected`, the count must match exactly: extra values are reported
/// at the line where the first one sits, missing ones as a truncated file.
pub fn read_free_values(
    path: &Path,
    lines: &[&str],
    start: usize,
    expected: Option<usize>,
    what: &str,
) -> Result<Vec<f64>, ReadError> {
    let mut values = Vec::with_capacity(expected.unwrap_or(0).min(max_free_values(lines, start)));
    for (idx, line) in lines.iter().enumerate().skip(start) {
        for tok in line.split_ascii_whitespace() {
            if let Some(n) = expected
                && values.len() == n
            {
                return Err(ReadError::new(
                    path,
                    Some(idx + 1),
                    format!(
                        "{what}: the header announces {n} values but the file has more \
                             (value {} is on this line): fix the header count or remove the \
                             extra values",
                        n + 1
                    ),
                ));
            }
            let n = values.len() + 1;
            values.push(parse_value(
                path,
                idx + 1,
                tok,
                &format_args!("{what}, value {n}"),
            )?);
        }
    }
    if let Some(n) = expected
        && values.len() < n
    {
        return Err(ReadError::new(
            path,
            Some(lines.len().max(1)),
            format!(
                "file ends after {} of the {n} {what} values the header announces: the \
                     file is truncated (download it again) or the header count is wrong",
                values.len()
            ),
        ));
    }
    Ok(values)
}

/// The number that follows `key` in `hay` (case-insensitive), skipping blanks, `=` and `:`:
/// `number_after("NPTS=   5372, DT=", "npts") == Some(5372.0)`, `"200Hz"` gives 200.
pub fn number_after(hay: &str, key: &str) -> Option<f64> {
    let pos = hay.to_ascii_lowercase().find(&key.to_ascii_lowercase())?;
    let rest = hay[pos + key.len()..].trim_start_matches([' ', '\t', '=', ':']);
    leading_number(rest)
}

/// The longest prefix of `s` that parses as a number (`".0100 SEC"` gives 0.01), finite.
///
/// One scan of Rust's float grammar (sign, digits, optional fraction, optional exponent with
/// at least one digit): linear in the prefix, where trying every shorter prefix would be
/// quadratic on a long run of digits.
pub fn leading_number(s: &str) -> Option<f64> {
    let s = s.trim_start();
    let b = s.as_bytes();
    let digits = |from: usize| b[from..].iter().take_while(|c| c.is_ascii_digit()).count();
    let mut i = usize::from(matches!(b.first(), Some(b'+' | b'-')));
    let int = digits(i);
    i += int;
    let mut frac = 0;
    if b.get(i) == Some(&b'.') {
        frac = digits(i + 1);
        if int + frac > 0 {
            i += 1 + frac;
        }
    }
    if int + frac == 0 {
        return None;
    }
    if matches!(b.get(i), Some(b'e' | b'E')) {
        let sign = usize::from(matches!(b.get(i + 1), Some(b'+' | b'-')));
        let exp = digits(i + 1 + sign);
        if exp > 0 {
            i += 1 + sign + exp;
        }
    }
    s[..i].parse::<f64>().ok().filter(|v| v.is_finite())
}

/// The most values free-format lines `lines[start..]` can hold: each takes at least one
/// character and, but for a line's last, one separator. Counts a header claims are checked
/// against it before anything is allocated.
pub fn max_free_values(lines: &[&str], start: usize) -> usize {
    lines
        .iter()
        .skip(start)
        .map(|l| l.len().div_ceil(2))
        .fold(0, usize::saturating_add)
}

/// The most values fixed-width lines `lines[start..]` can hold in `layout`.
pub fn max_fixed_values(lines: &[&str], start: usize, layout: FixedLayout) -> usize {
    lines
        .len()
        .saturating_sub(start)
        .saturating_mul(layout.per_line)
}

/// A count a header claims (`what`, on 1-based line `line`), as a usize: a whole number
/// `>= 0` and at most `max`, what the rest of the file can hold. Checked before any value is
/// read or any memory reserved, so `NPTS= 100000000000000000000` is a clear error, not an
/// overflow or an allocation failure.
pub fn claimed_count(
    path: &Path,
    line: Option<usize>,
    claimed: f64,
    what: &str,
    max: usize,
) -> Result<usize, ReadError> {
    if !(claimed.is_finite() && claimed >= 0.0 && claimed.fract() == 0.0) {
        return Err(ReadError::new(
            path,
            line,
            format!("{what} = {claimed} is not a whole number: fix the header"),
        ));
    }
    if claimed > max as f64 {
        return Err(ReadError::new(
            path,
            line,
            format!(
                "{what} = {claimed} but the rest of the file can hold at most {max} values: \
                 the header count is wrong or the file is truncated (download it again)"
            ),
        ));
    }
    Ok(claimed as usize)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn fixed_width_splits_touching_values() {
        // E14.7: a positive value has a leading blank, a negative one fills all 14 columns.
        let f: Vec<_> = fixed_width_fields(" 1.1365572E-02-5.7981615E-03", 14).collect();
        assert_eq!(f, vec![" 1.1365572E-02", "-5.7981615E-03"]);
        assert_eq!(parse_fortran_f64("  .0100").unwrap().unwrap(), 0.01);
        assert_eq!(parse_fortran_f64("1.5D+01").unwrap().unwrap(), 15.0);
        assert!(parse_fortran_f64("    ").is_none());
        assert!(parse_fortran_f64("abc").unwrap().is_err());
    }

    #[test]
    fn fortran_formats_parse() {
        let l = |per_line, width| Some(FixedLayout { per_line, width });
        assert_eq!(parse_fortran_format("(8f10.6)"), l(8, 10));
        assert_eq!(parse_fortran_format("Format= (10I8)"), l(10, 8));
        assert_eq!(
            parse_fortran_format("units=cm/sec2(04),Format=(1E15.6)"),
            l(1, 15)
        );
        assert_eq!(parse_fortran_format("(1p5e15.7)"), l(5, 15));
        assert_eq!(parse_fortran_format("5(es14.7e1)"), l(5, 14));
        assert_eq!(parse_fortran_format("(E15.6)"), l(1, 15));
        assert_eq!(parse_fortran_format("no format here"), None);
    }

    #[test]
    fn fixed_block_reads_across_lines_and_reports_lines() {
        let p = Path::new("f");
        let lines = ["header", " 1.0E+00-2.0E+00", " 3.0E+00", "next"];
        let lay = FixedLayout {
            per_line: 2,
            width: 8,
        };
        let (v, next) = read_fixed_block(p, &lines, 1, 3, lay, "data").unwrap();
        assert_eq!(v, vec![1.0, -2.0, 3.0]);
        assert_eq!(next, 3);
        // Four announced: line 3 is not the block's last line, so it must be full.
        let e = read_fixed_block(p, &lines, 1, 4, lay, "data").unwrap_err();
        assert_eq!(e.line, Some(3));
        assert!(e.message.contains("holds 1 value(s) where 2"), "{e}");
        // Three announced but the block stops after two: line 3 is text.
        let short = ["header", " 1.0E+00-2.0E+00", "next"];
        let e = read_fixed_block(p, &short, 1, 3, lay, "data").unwrap_err();
        assert_eq!(e.line, Some(3));
        assert!(e.message.contains("after 2 of the 3"), "{e}");
        // Announced 1: the rest of line 2 is extra.
        let e = read_fixed_block(p, &lines, 1, 1, lay, "data").unwrap_err();
        assert_eq!(e.line, Some(2));
        // Runs off the end of the file.
        let e = read_fixed_block(p, &lines[..3], 1, 4, lay, "data").unwrap_err();
        assert!(e.message.contains("truncated"), "{e}");
        let bad = [" 1.0E+00     NaN"];
        let e = read_fixed_block(p, &bad, 0, 2, lay, "data").unwrap_err();
        assert_eq!(e.line, Some(1));
        assert!(e.message.contains("finite"), "{e}");
    }

    #[test]
    fn free_values_count_exactly() {
        let p = Path::new("f");
        let lines = ["h", "1 2 3", "", "4"];
        assert_eq!(
            read_free_values(p, &lines, 1, Some(4), "x").unwrap(),
            vec![1.0, 2.0, 3.0, 4.0]
        );
        assert_eq!(
            read_free_values(p, &lines, 1, Some(3), "x")
                .unwrap_err()
                .line,
            Some(4)
        );
        let e = read_free_values(p, &lines, 1, Some(5), "x").unwrap_err();
        assert!(e.message.contains("truncated"), "{e}");
        assert_eq!(
            read_free_values(p, &["1 2x"], 0, None, "x")
                .unwrap_err()
                .line,
            Some(1)
        );
    }

    #[test]
    fn numbers_after_keys() {
        assert_eq!(
            number_after("NPTS=   5372, DT=   .0100 SEC,", "npts"),
            Some(5372.0)
        );
        assert_eq!(
            number_after("NPTS=   5372, DT=   .0100 SEC,", "DT"),
            Some(0.01)
        );
        assert_eq!(
            number_after("Sampling Freq(Hz) 200Hz", "Freq(Hz)"),
            Some(200.0)
        );
        assert_eq!(
            number_after("Max =   -6.852 cm/sec2", "Max ="),
            Some(-6.852)
        );
        assert_eq!(number_after("nothing", "DT"), None);
        assert!(is_text_line("End-of-data for ChanBNZ acceleration"));
        assert!(is_text_line("  7500 points of veloc data"));
        assert!(!is_text_line(" 1.0E+00  NaN  -inf"));
    }
}
