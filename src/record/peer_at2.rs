//! PEER NGA strong-motion database `.AT2` files.
//!
//! Four header lines, then the values, free format (five per line in PEER's own files):
//!
//! ```text
//! PEER NGA STRONG MOTION DATABASE RECORD
//! Imperial Valley-02, 5/19/1940, El Centro Array #9, 180      <- event, station, component
//! ACCELERATION TIME SERIES IN UNITS OF G                       <- units
//! NPTS=   5372, DT=   .0100 SEC,                               <- NGA-West2 layout
//! 1991    0.0100    NPTS, DT                                   <- or the older NGA layout
//! ```

use std::path::Path;

use super::fortran::{
    claimed_count, leading_number, max_free_values, number_after, read_free_values,
};
use super::{Format, ReadError, ReadOptions, Record, RecordMeta, record_id, text_lines};
use crate::units::AccelUnit;

const HEADER_LINES: usize = 4;

/// npts and dt from header line 4, either layout.
fn parse_npts_dt(line: &str) -> Option<(f64, f64)> {
    let upper = line.to_ascii_uppercase();
    if upper.trim_start().starts_with("NPTS") {
        // NGA-West2: "NPTS=   5372, DT=   .0100 SEC,"
        let npts = number_after(line, "NPTS")?;
        let dt_pos = upper.find("DT")?;
        let dt = number_after(&line[dt_pos..], "DT")?;
        Some((npts, dt))
    } else if upper.contains("NPTS") && upper.contains("DT") {
        // Older NGA: "1991    0.0100    NPTS, DT"
        let mut toks = line.split_whitespace();
        let npts = leading_number(toks.next()?)?;
        let dt = leading_number(toks.next()?.trim_end_matches(','))?;
        Some((npts, dt))
    } else {
        None
    }
}

/// The unit after "UNITS OF" on line 3.
fn units_text(line: &str) -> Option<&str> {
    let pos = line.to_ascii_uppercase().find("UNITS OF")?;
    Some(line[pos + "UNITS OF".len()..].trim())
}

/// Line 2, "event…, station, component": the last comma field is the component, the one
/// before it the station, everything before that the event (which itself holds commas:
/// "Imperial Valley-02, 5/19/1940").
fn parse_title(line: &str) -> (Option<String>, Option<String>, Option<String>) {
    let parts: Vec<&str> = line.split(',').map(str::trim).collect();
    let nonempty = |s: &str| (!s.is_empty()).then(|| s.to_string());
    match parts.len() {
        0 | 1 => (nonempty(line.trim()), None, None),
        2 => (None, nonempty(parts[0]), nonempty(parts[1])),
        n => (
            nonempty(&parts[..n - 2].join(", ")),
            nonempty(parts[n - 2]),
            nonempty(parts[n - 1]),
        ),
    }
}

pub fn sniff(text: &str) -> bool {
    let mut lines = text_lines(text);
    let (_, _, Some(l3), Some(l4)) = (lines.next(), lines.next(), lines.next(), lines.next())
    else {
        return false;
    };
    units_text(l3).is_some() && parse_npts_dt(l4).is_some()
}

/// What line 3 says the series is, when it is a velocity or displacement companion (PEER's
/// .VT2 / .DT2 beside the .AT2) rather than acceleration.
pub fn companion(text: &str) -> Option<&'static str> {
    let l3 = text_lines(text).nth(2)?.to_ascii_uppercase();
    if l3.contains("ACCELERATION") {
        None
    } else if l3.contains("VELOCITY") {
        Some("velocity")
    } else if l3.contains("DISPLACEMENT") {
        Some("displacement")
    } else {
        None
    }
}

pub fn read(path: &Path, text: &str, _opts: &ReadOptions) -> Result<Vec<Record>, ReadError> {
    let lines = super::lines_after_header(path, text, HEADER_LINES, "PEER AT2")?;
    let l3 = lines[2];
    if !l3.to_ascii_uppercase().contains("ACCELERATION") {
        return Err(ReadError::new(
            path,
            Some(3),
            format!(
                "line 3 says '{}': this is not an acceleration series (PEER .VT2/.DT2 hold \
                 velocity/displacement); give the .AT2 file",
                l3.trim()
            ),
        ));
    }
    let unit_text = units_text(l3).ok_or_else(|| {
        ReadError::new(
            path,
            Some(3),
            "line 3 should state the units ('... IN UNITS OF G')",
        )
    })?;
    let unit: AccelUnit = unit_text.parse().map_err(|e: String| {
        ReadError::new(path, Some(3), format!("{e} (from '{}')", l3.trim()))
    })?;
    let (npts, dt) = parse_npts_dt(lines[3]).ok_or_else(|| {
        ReadError::new(
            path,
            Some(4),
            format!(
                "line 4 '{}' should give the count and time step, as 'NPTS= 5372, DT= .0100 \
                 SEC' or '1991 0.0100 NPTS, DT'",
                lines[3].trim()
            ),
        )
    })?;
    let npts = claimed_count(
        path,
        Some(4),
        npts,
        "NPTS",
        max_free_values(&lines, HEADER_LINES),
    )?;
    if dt <= 0.0 {
        return Err(ReadError::new(
            path,
            Some(4),
            format!("DT = {dt} s: the time step must be positive; fix line 4"),
        ));
    }
    let values = read_free_values(path, &lines, HEADER_LINES, Some(npts), "acceleration")?;
    let factor = unit.to_mps2();
    let (event, station, component) = parse_title(lines[1]);
    let orientation = component
        .as_deref()
        .map(super::orientation::from_component)
        .unwrap_or_default();
    Ok(vec![Record {
        id: record_id(path, None),
        source: path.to_path_buf(),
        format: Format::PeerAt2,
        component,
        dt_s: dt,
        accel_mps2: values.into_iter().map(|v| v * factor).collect(),
        meta: RecordMeta {
            event,
            station,
            stated_units: Some(unit_text.to_string()),
            stated_peak_mps2: None,
            orientation,
            location: None,
        },
    }])
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::units::G_MPS2;

    const WEST2: &str = "PEER NGA STRONG MOTION DATABASE RECORD\n\
Imperial Valley-02, 5/19/1940, El Centro Array #9, 180\n\
ACCELERATION TIME SERIES IN UNITS OF G\n\
NPTS=      7, DT=   .0100 SEC,                                             \n   \
.9984852E-03   .9991426E-03   .9997266E-03   .1000268E-02   .1000757E-02\n  \
-.1788528E-03  -.2790158E-00                                             \n";

    const OLD_NGA: &str = "PEER NGA STRONG MOTION DATABASE RECORD\n\
NORTHRIDGE, 1/17/94 12:31, RINALDI RECEIVING STA, 228                           \n\
ACCELERATION TIME HISTORY IN UNITS OF G\n\
6    0.0050    NPTS, DT\n  \
-0.731461E-02  -0.735776E-02  -0.528705E-03   0.714237E-02   0.147378E-01\n   \
0.124363E-01\n";

    fn read_str(text: &str) -> Result<Vec<Record>, ReadError> {
        read(Path::new("x/t.AT2"), text, &ReadOptions::default())
    }

    #[test]
    fn nga_west2_header_and_values() {
        assert!(sniff(WEST2));
        let r = &read_str(WEST2).unwrap()[0];
        assert_eq!(r.id, "t");
        assert_eq!(r.npts(), 7);
        assert_eq!(r.dt_s, 0.01);
        assert_eq!(r.accel_mps2[0], 0.9984852e-3 * G_MPS2);
        assert_eq!(r.accel_mps2[6], -0.2790158 * G_MPS2);
        assert_eq!(r.component.as_deref(), Some("180"));
        assert_eq!(r.meta.station.as_deref(), Some("El Centro Array #9"));
        assert_eq!(
            r.meta.event.as_deref(),
            Some("Imperial Valley-02, 5/19/1940")
        );
        assert_eq!(r.meta.stated_units.as_deref(), Some("G"));
    }

    #[test]
    fn old_nga_header_and_values() {
        assert!(sniff(OLD_NGA));
        let r = &read_str(OLD_NGA).unwrap()[0];
        assert_eq!(r.npts(), 6);
        assert_eq!(r.dt_s, 0.005);
        assert_eq!(r.accel_mps2[5], 0.124363e-1 * G_MPS2);
        assert_eq!(r.component.as_deref(), Some("228"));
        assert_eq!(r.meta.station.as_deref(), Some("RINALDI RECEIVING STA"));
        assert_eq!(r.meta.event.as_deref(), Some("NORTHRIDGE, 1/17/94 12:31"));
    }

    #[test]
    fn npts_mismatch_and_truncation_are_errors() {
        let more = WEST2.replace("NPTS=      7", "NPTS=      6");
        let e = read_str(&more).unwrap_err();
        assert_eq!(e.line, Some(6), "{e}");
        assert!(e.message.contains("announces 6"), "{e}");
        let fewer = WEST2.replace("NPTS=      7", "NPTS=      9");
        let e = read_str(&fewer).unwrap_err();
        assert!(e.message.contains("truncated"), "{e}");
        let e = read_str("PEER\nx, y, 1\nACCELERATION IN UNITS OF G\n").unwrap_err();
        assert!(e.message.contains("truncated"), "{e}");
    }

    #[test]
    fn bad_values_name_their_line() {
        let bad = WEST2.replace("-.1788528E-03", "    abcdefg  ");
        let e = read_str(&bad).unwrap_err();
        assert_eq!(e.line, Some(6));
        assert!(e.message.contains("'abcdefg' is not a number"), "{e}");
        let nan = OLD_NGA.replace("0.124363E-01", "NaN");
        let e = read_str(&nan).unwrap_err();
        assert_eq!(e.line, Some(6));
        assert!(e.message.contains("finite"), "{e}");
    }

    #[test]
    fn bad_header_values_are_errors() {
        let e = read_str(&WEST2.replace("DT=   .0100", "DT=   .0000")).unwrap_err();
        assert_eq!(e.line, Some(4));
        assert!(e.message.contains("positive"), "{e}");
        let e = read_str(&WEST2.replace("UNITS OF G", "UNITS OF FURLONGS")).unwrap_err();
        assert_eq!(e.line, Some(3));
        let vel = WEST2.replace("ACCELERATION TIME SERIES", "VELOCITY TIME SERIES");
        assert_eq!(read_str(&vel).unwrap_err().line, Some(3));
    }

    #[test]
    fn sniff_rejects_other_layouts() {
        assert!(!sniff("time,acc (g)\n0,0\n0.02,0.0063\n0.04,0.1\n"));
        assert!(!sniff("PEER NGA STRONG MOTION DATABASE RECORD\nx\n"));
    }
}
