//! COSMOS strong-motion format, Volume 2 (corrected acceleration, `.V2c`).
//!
//! Layout (COSMOS v01.20), each section announced by a line that gives its size and format:
//!
//! ```text
//! Corrected acceleration    (Format v01.20 with 13 text lines)     <- N text lines in all
//! ... (text header: event on line 2, station on line 5, "Max = -6.852 cm/sec2 at ..." )
//!  100 Integer-header values follow on  10 lines, Format= (10I8)
//!  100 Real-header values follow on  20 lines, Format= (5F15.6)
//!    6 Comment line(s) follow, each starting with a "|":
//!    42000 acceleration pts, approx  210 secs, units=cm/sec2(04),Format=(1E15.6)
//! ... values ...
//! End-of-data for ChanBNZ acceleration
//! ```
//!
//! The sample interval is real-header value #62, in milliseconds. Real-header #34 is
//! something else (0.02 in the sample file): using it would be wrong by a factor of 4.

use std::path::Path;

use super::fortran::{
    FixedLayout, claimed_count, fixed_width_fields, is_text_line, leading_number, max_fixed_values,
    number_after, parse_fortran_format, read_fixed_block,
};
use super::orientation::from_component;
use super::{
    Format, Orientation, ReadError, ReadOptions, Record, RecordMeta, record_id, text_lines,
};
use crate::units::AccelUnit;

/// 1-based index of the sample interval (ms) in the real header.
const REAL_DT_MS: usize = 62;

fn text_line_count(line1: &str) -> Option<usize> {
    let lower = line1.to_ascii_lowercase();
    if !lower.contains("(format v") {
        return None;
    }
    let with = lower.find(" with ")?;
    let n = leading_number(&lower[with + 6..])?;
    (lower[with..].contains("text line") && n >= 1.0 && n.fract() == 0.0).then_some(n as usize)
}

pub fn sniff(text: &str) -> bool {
    let mut lines = text_lines(text);
    let Some(n) = lines.next().and_then(text_line_count) else {
        return false;
    };
    lines.nth(n - 1).is_some_and(|l| {
        l.to_ascii_lowercase()
            .contains("integer-header values follow")
    })
}

/// A section announcement "  100 Real-header values follow on  20 lines, Format= (5F15.6)".
struct Section {
    count: usize,
    lines: usize,
    layout: Option<FixedLayout>,
}

/// The file ends before line index `idx`, where the header's counts put the `what` line.
fn ends_before(path: &Path, lines: &[&str], idx: usize, what: &str) -> Result<(), ReadError> {
    if idx < lines.len() {
        return Ok(());
    }
    Err(ReadError::new(
        path,
        Some(lines.len().max(1)),
        format!(
            "the file ends before the {what} line, where the header's line counts put it (line \
             {}): the file is truncated or a count is wrong",
            idx.saturating_add(1)
        ),
    ))
}

fn section(path: &Path, lines: &[&str], idx: usize, marker: &str) -> Result<Section, ReadError> {
    ends_before(path, lines, idx, &format!("'{marker}'"))?;
    let line = lines[idx];
    let lower = line.to_ascii_lowercase();
    let err = |msg: String| ReadError::new(path, Some(idx + 1), msg);
    if !lower.contains(marker) {
        return Err(err(format!(
            "expected the '{marker}' line of a COSMOS header here, found '{}': the header is \
             damaged or its line counts are wrong",
            line.trim()
        )));
    }
    let claimed = leading_number(line)
        .ok_or_else(|| err(format!("'{}' should start with a count", line.trim())))?;
    // No section can be longer than the rest of the file: a larger count is a damaged header.
    let layout = parse_fortran_format(line);
    let rest = lines.len().saturating_sub(idx + 1);
    let max = layout.map_or(rest, |l| max_fixed_values(lines, idx + 1, l));
    let count = claimed_count(path, Some(idx + 1), claimed, marker, max)?;
    let nlines = match number_after(&lower, "follow on") {
        Some(v) => claimed_count(path, Some(idx + 1), v, "its line count", rest)?,
        None => count,
    };
    Ok(Section {
        count,
        lines: nlines,
        layout,
    })
}

pub fn read(path: &Path, text: &str, _opts: &ReadOptions) -> Result<Vec<Record>, ReadError> {
    let lines: Vec<&str> = text_lines(text).collect();
    let ntext = lines.first().and_then(|l| text_line_count(l)).ok_or_else(|| {
        ReadError::new(
            path,
            Some(1),
            "line 1 should read like 'Corrected acceleration (Format v01.20 with 13 text lines)'",
        )
    })?;

    // Integer header: only #54, the orientation, is read (leniently: a damaged value there
    // leaves the orientation unknown, it does not fail the record).
    let mut idx = ntext;
    let ints = section(path, &lines, idx, "integer-header values follow")?;
    let orientation_code = ints
        .layout
        .and_then(|l| int_value(&lines, idx + 1, l, INT_ORIENTATION));
    idx = idx.saturating_add(1).saturating_add(ints.lines);

    let reals = section(path, &lines, idx, "real-header values follow")?;
    let layout = reals.layout.ok_or_else(|| {
        ReadError::new(
            path,
            Some(idx + 1),
            "the real-header line should give its Format=(...)",
        )
    })?;
    if reals.count < REAL_DT_MS {
        return Err(ReadError::new(
            path,
            Some(idx + 1),
            format!(
                "the real header has {} values: COSMOS gives the sample interval as value \
                 #{REAL_DT_MS}, so it needs at least {REAL_DT_MS}",
                reals.count
            ),
        ));
    }
    let (real, next) = read_fixed_block(path, &lines, idx + 1, reals.count, layout, "real header")?;
    idx = next;

    let comments = section(path, &lines, idx, "comment line")?;
    idx = idx.saturating_add(1).saturating_add(comments.count);

    // The data block of acceleration (a V2 file may also carry velocity/displacement blocks).
    let head_idx = idx;
    ends_before(
        path,
        &lines,
        head_idx,
        "acceleration data ('... acceleration pts ...')",
    )?;
    let head = lines[head_idx];
    let head_lower = head.to_ascii_lowercase();
    let err = |msg: String| ReadError::new(path, Some(head_idx + 1), msg);
    if !head_lower.contains("acceleration pts") {
        return Err(err(format!(
            "expected the acceleration data line ('42000 acceleration pts, ..., units=cm/sec2, \
             Format=(1E15.6)') here, found '{}': give a COSMOS file of acceleration (V1/V2)",
            head.trim()
        )));
    }
    let claimed = leading_number(head)
        .ok_or_else(|| err("the data line should start with the number of points".into()))?;
    let units_pos = head_lower
        .find("units=")
        .ok_or_else(|| err("the data line should state 'units=...'".into()))?;
    let unit_text: String = head[units_pos + 6..]
        .chars()
        .take_while(|c| !matches!(c, '(' | ',' | ' '))
        .collect();
    let unit: AccelUnit = unit_text
        .parse()
        .map_err(|e: String| err(format!("{e} (from '{}')", head.trim())))?;
    let data_layout = parse_fortran_format(&head[units_pos..])
        .ok_or_else(|| err("the data line should give the values' Format=(...)".into()))?;
    let npts = claimed_count(
        path,
        Some(head_idx + 1),
        claimed,
        "the number of acceleration points",
        max_fixed_values(&lines, head_idx + 1, data_layout),
    )?;

    let dt_ms = real[REAL_DT_MS - 1];
    let null = real_null(&lines[..ntext.min(lines.len())]);
    if null == Some(dt_ms) {
        return Err(ReadError::new(
            path,
            None,
            format!(
                "real-header #{REAL_DT_MS} (sample interval, ms) is the 'unknown' value {dt_ms}: \
                 the file does not give its time step"
            ),
        ));
    }
    if dt_ms <= 0.0 {
        return Err(ReadError::new(
            path,
            None,
            format!(
                "real-header #{REAL_DT_MS} (sample interval) is {dt_ms} ms: it must be positive"
            ),
        ));
    }
    let dt = dt_ms / 1000.0;
    if let Some(secs) = number_after(&head_lower, "approx") {
        // "approx 210 secs": rounded, but a wrong dt (e.g. real-header #34) is far off.
        let span = npts as f64 * dt;
        if (span - secs).abs() > (0.05 * secs).max(2.0) {
            return Err(err(format!(
                "{npts} points at dt = {dt} s (real-header #{REAL_DT_MS}) span {span} s but \
                 this line says approx {secs} s: the header is inconsistent"
            )));
        }
    }

    let (values, after) = read_fixed_block(
        path,
        &lines,
        head_idx + 1,
        npts,
        data_layout,
        "acceleration data",
    )?;
    if let Some(l) = lines.get(after)
        && !is_text_line(l)
        && leading_number(l).is_some()
    {
        return Err(ReadError::new(
            path,
            Some(after + 1),
            format!(
                "numbers continue after the {npts} acceleration values the data line \
                     announces: the count on line {} is wrong",
                head_idx + 1
            ),
        ));
    }

    let factor = unit.to_mps2();
    let header = &lines[..idx.min(lines.len())];
    let component = component(header);
    let orientation = orientation_code
        .and_then(orientation_from_code)
        .or_else(|| component.as_deref().map(from_component))
        .unwrap_or_default();
    Ok(vec![Record {
        id: record_id(path, None),
        source: path.to_path_buf(),
        format: Format::CosmosV2,
        component,
        dt_s: dt,
        accel_mps2: values.into_iter().map(|v| v * factor).collect(),
        meta: RecordMeta {
            event: lines.get(1).map(|l| {
                let t = l.trim();
                t.strip_prefix("Record of ").unwrap_or(t).to_string()
            }),
            station: lines
                .get(4)
                .filter(|l| l.starts_with("Statn"))
                .map(|l| collapse(l.trim_start_matches("Statn No:"))),
            stated_units: Some(unit_text),
            stated_peak_mps2: stated_peak(&lines[..ntext.min(lines.len())]),
            orientation,
            location: location(header),
        },
    }])
}

/// 1-based index of the sensor orientation in the integer header.
const INT_ORIENTATION: usize = 54;

/// Integer-header value `k` (1-based) of the block starting at line index `start`, if it is
/// there and a number.
fn int_value(lines: &[&str], start: usize, layout: FixedLayout, k: usize) -> Option<i64> {
    let per_line = layout.per_line.max(1);
    let line = lines.get(start.checked_add((k - 1) / per_line)?)?;
    let field = fixed_width_fields(line, layout.width).nth((k - 1) % per_line)?;
    field.trim().parse().ok()
}

/// Integer-header #54, the orientation code of COSMOS v1.20 (table 2): 1-360 the azimuth
/// clockwise from true north; 400 up, 401 down, 402 vertical; 500/501 radial/transverse,
/// 600/601 longitudinal/tangential (to a structure), 700/701 H1/H2 of unknown azimuth.
/// `None` for anything else (0 included, which files write for "not given": the sample
/// AK.BMR BNZ file, a vertical, has 0 there), so the channel code is read instead.
fn orientation_from_code(code: i64) -> Option<Orientation> {
    match code {
        1..=360 => Orientation::azimuth(code as f64),
        400..=402 => Some(Orientation::Vertical),
        500 | 501 | 600 | 601 | 700 | 701 => Some(Orientation::Horizontal { azimuth_deg: None }),
        _ => None,
    }
}

/// The location code of the `<SCNL>STA.CHA.NET.LOC` comment ("--" is SEED's blank), else
/// the text after "Location:" on the "Sta Chan" line.
fn location(header: &[&str]) -> Option<String> {
    header
        .iter()
        .find_map(|l| {
            let pos = l.find("<SCNL>")?;
            let scnl = l[pos + 6..].split_whitespace().next()?;
            let loc = scnl.split('.').nth(3)?;
            Some((!loc.is_empty() && loc != "--").then(|| loc.to_string()))
        })
        .unwrap_or_else(|| {
            let l = header.iter().find(|l| l.starts_with("Sta Chan"))?;
            let t = l[l.find("Location:")? + "Location:".len()..].trim();
            (!t.is_empty()).then(|| collapse(t))
        })
}

fn collapse(s: &str) -> String {
    s.split_whitespace().collect::<Vec<_>>().join(" ")
}

/// Real-header null from "Values used when parameter or data value is unknown/unspecified:
/// -999, -999.00" (second number).
fn real_null(text_header: &[&str]) -> Option<f64> {
    let line = text_header
        .iter()
        .find(|l| l.contains("unknown/unspecified"))?;
    let after = &line[line.find(':')? + 1..];
    after.split(',').nth(1).and_then(leading_number)
}

/// "Max =   -6.852 cm/sec2 at   76.215 sec" on the "Processed:" line.
fn stated_peak(text_header: &[&str]) -> Option<f64> {
    text_header.iter().find_map(|l| {
        let pos = l.find("Max =")?;
        let rest = l[pos + 5..].trim_start();
        let value = leading_number(rest)?;
        let unit = rest.split_whitespace().nth(1)?.parse::<AccelUnit>().ok()?;
        Some(value * unit.to_mps2())
    })
}

/// Channel code from the `<SCNL>BMR.BNZ.AK.--` comment, else the "Sta Chan" text line.
fn component(header: &[&str]) -> Option<String> {
    header
        .iter()
        .find_map(|l| {
            let pos = l.find("<SCNL>")?;
            let scnl = l[pos + 6..].split_whitespace().next()?;
            scnl.split('.').nth(1).map(str::to_string)
        })
        .or_else(|| {
            let l = header.iter().find(|l| l.starts_with("Sta Chan"))?;
            let t = l["Sta Chan".len()..].split('(').next()?.trim();
            (!t.is_empty()).then(|| collapse(t))
        })
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A cut-down COSMOS V2: 4 text lines, 4 integers, 65 reals (dt at #62), 1 comment.
    fn sample(npts: usize, dt_ms: &str, data: &str) -> String {
        let mut reals = vec!["-999.000000".to_string(); 65];
        reals[33] = "0.020000".into(); // #34: NOT the sample interval
        reals[REAL_DT_MS - 1] = dt_ms.into();
        let real_lines: Vec<String> = reals
            .chunks(5)
            .map(|c| c.iter().map(|v| format!("{v:>15}")).collect())
            .collect();
        format!(
            "Corrected acceleration    (Format v01.20 with 4 text lines)\n\
             Record of Test Earthquake of Fri Nov 30, 2018 17:29 UTC\n\
             Values used when parameter or data value is unknown/unspecified:   -999, -999.00\n\
             Processed:2019-03-03 05:46:55 GMT, UNKN, Max =   -2.500 cm/sec2 at   76.215 sec\n\
             \x20  4 Integer-header values follow on  1 lines, Format= (10I8)\n\
             \x20      2       1       4     120\n\
             \x20 65 Real-header values follow on 13 lines, Format= (5F15.6)\n\
             {}\n\
             \x20  1 Comment line(s) follow, each starting with a \"|\":\n\
             |<SCNL>BMR.BNZ.AK.--    <AUTH> 2019/02/01 21:38:15.000\n\
             \x20 {npts} acceleration pts, approx  0 secs, units=cm/sec2(04),Format=(3E12.4)\n\
             {data}\
             End-of-data for ChanBNZ acceleration\n",
            real_lines.join("\n")
        )
    }

    const DATA: &str = "  1.0000E+00-2.5000E+00  3.0000E-01\n -1.0000E-01\n";

    fn read_str(text: &str) -> Result<Vec<Record>, ReadError> {
        read(Path::new("a.V2c"), text, &ReadOptions::default())
    }

    #[test]
    fn dt_from_real_header_62_and_touching_values() {
        let text = sample(4, "5.000000", DATA);
        assert!(sniff(&text));
        let r = &read_str(&text).unwrap()[0];
        assert_eq!(r.id, "a");
        assert_eq!(r.dt_s, 0.005);
        let want = [0.01, -0.025, 0.003, -0.001];
        assert_eq!(r.npts(), 4);
        for (g, w) in r.accel_mps2.iter().zip(want) {
            assert!((g - w).abs() < 1e-15, "{:?}", r.accel_mps2);
        }
        assert!((r.meta.stated_peak_mps2.unwrap() + 0.025).abs() < 1e-15);
        assert_eq!(r.meta.stated_units.as_deref(), Some("cm/sec2"));
        assert_eq!(r.component.as_deref(), Some("BNZ"));
        assert_eq!(
            r.meta.event.as_deref(),
            Some("Test Earthquake of Fri Nov 30, 2018 17:29 UTC")
        );
    }

    #[test]
    fn orientation_from_integer_header_54_else_the_channel_code() {
        // The 4-integer sample has no #54: the SCNL channel BNZ says vertical.
        let r = &read_str(&sample(4, "5.0", DATA)).unwrap()[0];
        assert_eq!(r.meta.orientation, Orientation::Vertical);
        assert_eq!(r.meta.location, None);
        let h = Orientation::Horizontal { azimuth_deg: None };
        for (code, channel, want) in [
            ("360", "HNZ", Orientation::azimuth(0.0).unwrap()),
            ("90", "HNZ", Orientation::azimuth(90.0).unwrap()),
            ("135", "HN1", Orientation::azimuth(135.0).unwrap()),
            ("400", "HNE", Orientation::Vertical),
            ("700", "HNZ", h),
            ("0", "HNE", Orientation::azimuth(90.0).unwrap()),
            ("-999", "HN2", h),
            ("0", "HNZ", Orientation::Vertical),
        ] {
            let mut ints = vec!["-999".to_string(); 60];
            ints[53] = code.into();
            let int_lines: Vec<String> = ints
                .chunks(10)
                .map(|c| c.iter().map(|v| format!("{v:>8}")).collect())
                .collect();
            let text = sample(4, "5.0", DATA)
                .replace(
                    "  4 Integer-header values follow on  1 lines, Format= (10I8)\n\
                     \x20      2       1       4     120",
                    &format!(
                        " 60 Integer-header values follow on  6 lines, Format= (10I8)\n{}",
                        int_lines.join("\n")
                    ),
                )
                .replace("BMR.BNZ.AK.--", &format!("BMR.{channel}.AK.10"));
            let r = &read_str(&text).unwrap()[0];
            assert_eq!(r.meta.orientation, want, "#54 = {code}, channel {channel}");
            assert_eq!(r.meta.location.as_deref(), Some("10"));
        }
    }

    #[test]
    fn count_and_truncation_errors() {
        let e = read_str(&sample(3, "5.0", DATA)).unwrap_err();
        assert_eq!(e.line, Some(25), "{e}");
        assert!(e.message.contains("numbers continue after the 3"), "{e}");
        let e = read_str(&sample(2, "5.0", DATA)).unwrap_err();
        assert_eq!(e.line, Some(24), "{e}");
        assert!(e.message.contains("more values than the 2"), "{e}");
        let text = sample(4, "5.0", "  1.0000E+00-2.5000E+00  3.0000E-01\n");
        let e = read_str(&text).unwrap_err();
        assert_eq!(e.line, Some(25), "{e}");
        assert!(e.message.contains("after 3 of the 4"), "{e}");
        let e = read_str(&sample(7, "5.0", DATA)).unwrap_err();
        assert!(e.message.contains("truncated"), "{e}");
    }

    #[test]
    fn bad_dt_and_values() {
        let e = read_str(&sample(4, "-999.000000", DATA)).unwrap_err();
        assert!(
            e.message.contains("#62") && e.message.contains("unknown"),
            "{e}"
        );
        let e = read_str(&sample(4, "0.0", DATA)).unwrap_err();
        assert!(e.message.contains("positive"), "{e}");
        let nan = sample(
            4,
            "5.0",
            "  1.0000E+00         NaN  3.0000E-01\n -1.0000E-01\n",
        );
        let e = read_str(&nan).unwrap_err();
        assert_eq!(e.line, Some(24), "{e}");
        assert!(e.message.contains("finite"), "{e}");
    }
}
