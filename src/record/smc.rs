//! USGS SMC format (the strong-motion CD-ROM format; also what Boore's PEA2SMC writes).
//!
//! Fixed layout, as written by Boore's `SMCWrite`:
//!
//! ```text
//! lines  1-11  text header; line 1 "<type code> <type>", e.g. "2 CORRECTED ACCELEROGRAM",
//!              line 7 columns 34-50 "pk mtn = 4.136E+1" (peak of the data, data units)
//! lines 12-17  48 integers, 8I10 (null -32768): #16 = number of comment lines, #17 = npts,
//!              #47 = 8 when the data are written in high precision
//! lines 18-27  50 reals, 5E15.7 (null 1.7E+38): #2 = samples per second
//! comments     int #16 lines starting with "|"
//! data         npts values in cm/s², 5E14.7 (high precision) or 8E10.4; values can touch
//! ```

use std::path::Path;

use super::fortran::{
    FixedLayout, claimed_count, fixed_width_fields, max_fixed_values, number_after,
    read_fixed_block,
};
use super::{Format, ReadError, ReadOptions, Record, RecordMeta, record_id, text_lines};
use crate::units::AccelUnit;

const TEXT_LINES: usize = 11;
const INT_LAYOUT: FixedLayout = FixedLayout {
    per_line: 8,
    width: 10,
};
const INT_COUNT: usize = 48;
const REAL_LAYOUT: FixedLayout = FixedLayout {
    per_line: 5,
    width: 15,
};
const REAL_COUNT: usize = 50;
const INT_NULL: f64 = -32768.0;
/// Real-header null: 1.7E+38 (written 0.1700000E+39).
const REAL_NULL_MIN: f64 = 1.0e38;
const HIGH_PRECISION: FixedLayout = FixedLayout {
    per_line: 5,
    width: 14,
};
const LOW_PRECISION: FixedLayout = FixedLayout {
    per_line: 8,
    width: 10,
};

/// Lines 12-17 are 48 integers in 8I10: nothing else looks like that there.
pub fn sniff(text: &str) -> bool {
    let lines: Vec<&str> = text_lines(text).skip(TEXT_LINES).take(6).collect();
    lines.len() == 6
        && lines.iter().all(|l| {
            let l = l.trim_end();
            l.len() == 80 && fixed_width_fields(l, 10).all(|f| f.trim().parse::<i64>().is_ok())
        })
}

/// What line 1's type code says the file holds when it is a velocity or displacement
/// companion (SMC types 3-5) rather than acceleration.
pub fn companion(text: &str) -> Option<&'static str> {
    let first = text_lines(text).next()?;
    let upper = first.to_ascii_uppercase();
    match first.trim_start().chars().next() {
        Some('3'..='5') if upper.contains("VELOCITY") => Some("velocity"),
        Some('3'..='5') if upper.contains("DISPLACEMENT") => Some("displacement"),
        Some('3'..='5') => Some("response"),
        _ => None,
    }
}

pub fn read(path: &Path, text: &str, _opts: &ReadOptions) -> Result<Vec<Record>, ReadError> {
    let lines: Vec<&str> = text_lines(text).collect();
    let type_line = lines.first().copied().unwrap_or("");
    let type_code = type_line.trim_start().chars().next();
    if matches!(type_code, Some('3'..='5')) {
        return Err(ReadError::new(
            path,
            Some(1),
            format!(
                "this SMC file holds '{}', not acceleration: give the accelerogram file",
                type_line.trim()
            ),
        ));
    }
    let (ints, after_ints) = read_fixed_block(
        path,
        &lines,
        TEXT_LINES,
        INT_COUNT,
        INT_LAYOUT,
        "integer header",
    )?;
    let (reals, after_reals) = read_fixed_block(
        path,
        &lines,
        after_ints,
        REAL_COUNT,
        REAL_LAYOUT,
        "real header",
    )?;
    let int_line = |k: usize| Some(TEXT_LINES + (k - 1) / INT_LAYOUT.per_line + 1);
    let real_line = |k: usize| Some(after_ints + (k - 1) / REAL_LAYOUT.per_line + 1);

    let count = |k: usize, what: &str, max: usize| -> Result<usize, ReadError> {
        let v = ints[k - 1];
        if v == INT_NULL || v < 0.0 || v.fract() != 0.0 {
            Err(ReadError::new(
                path,
                int_line(k),
                format!("integer-header #{k} ({what}) is {v}: it must be a count"),
            ))
        } else {
            claimed_count(
                path,
                int_line(k),
                v,
                &format!("integer-header #{k} ({what})"),
                max,
            )
        }
    };
    let ncomments = count(
        16,
        "number of comment lines",
        lines.len().saturating_sub(after_reals),
    )?;
    let sps = reals[1];
    if sps >= REAL_NULL_MIN {
        return Err(ReadError::new(
            path,
            real_line(2),
            "real-header #2 (samples per second) is the null 1.7E+38: the file does not give \
             its sampling rate",
        ));
    }
    if sps <= 0.0 {
        return Err(ReadError::new(
            path,
            real_line(2),
            format!("real-header #2 (samples per second) is {sps}: it must be positive"),
        ));
    }
    let dt = 1.0 / sps;

    let comments_end = after_reals + ncomments;
    let layout = if ints[46] == 8.0 {
        HIGH_PRECISION
    } else {
        LOW_PRECISION
    };
    let npts = count(
        17,
        "number of samples",
        max_fixed_values(&lines, comments_end, layout),
    )?;
    if let Some((k, l)) = lines
        .iter()
        .enumerate()
        .take(comments_end.min(lines.len()))
        .skip(after_reals)
        .find(|(_, l)| !l.starts_with('|'))
    {
        return Err(ReadError::new(
            path,
            Some(k + 1),
            format!(
                "integer-header #16 announces {ncomments} comment lines (each starting with \
                 '|') but this line is '{}': the header count is wrong",
                l.trim()
            ),
        ));
    }
    let (values, after) = read_fixed_block(
        path,
        &lines,
        comments_end,
        npts,
        layout,
        "acceleration data",
    )?;
    if let Some(k) = (after..lines.len()).find(|&k| !lines[k].trim().is_empty()) {
        return Err(ReadError::new(
            path,
            Some(k + 1),
            format!(
                "data continue after the {npts} values integer-header #17 announces: the \
                 header count is wrong"
            ),
        ));
    }

    // PEA2SMC keeps the PEER header as comments: "|PEER NGA ...", then event/station/comp.
    let comments = &lines[after_reals..comments_end];
    let (event, station, component) = comments
        .iter()
        .position(|l| l.contains("PEER NGA STRONG MOTION DATABASE RECORD"))
        .and_then(|p| comments.get(p + 1))
        .map(|l| peer_title(l.trim_start_matches('|')))
        .unwrap_or_default();
    let orientation = component
        .as_deref()
        .map(super::orientation::from_component)
        .unwrap_or_default();
    let gal = AccelUnit::Gal.to_mps2();
    let stated_peak_mps2 = lines
        .get(6)
        .and_then(|l| number_after(l, "pk mtn"))
        .map(|v| v * gal);
    Ok(vec![Record {
        id: record_id(path, None),
        source: path.to_path_buf(),
        format: Format::Smc,
        component,
        dt_s: dt,
        accel_mps2: values.into_iter().map(|v| v * gal).collect(),
        meta: RecordMeta {
            event,
            station,
            stated_units: Some("cm/s2 (SMC convention)".into()),
            stated_peak_mps2,
            orientation,
            location: None,
        },
    }])
}

/// "WHITTIER 10/01/87 14:42, CARSON-CATSKILL AVE, 090 (USC STATION 90040)".
fn peer_title(line: &str) -> (Option<String>, Option<String>, Option<String>) {
    let parts: Vec<&str> = line.split(',').map(str::trim).collect();
    let s = |t: &str| (!t.is_empty()).then(|| t.to_string());
    match parts.as_slice() {
        [.., ev, st, comp] => (s(ev), s(st), s(comp)),
        _ => (s(line.trim()), None, None),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A small SMC file: `npts` values at 50 sps, high precision, one comment line.
    fn sample(npts: &str, sps: &str, data: &str) -> String {
        let mut s = String::from("2 CORRECTED ACCELEROGRAM\n");
        for i in 2..=11 {
            if i == 7 {
                s.push_str("*                                pk mtn =-5.801E+1\n");
            } else {
                s.push_str("*\n");
            }
        }
        let mut ints = vec!["-32768".to_string(); 48];
        ints[15] = "1".into();
        ints[16] = npts.into();
        ints[46] = "8".into();
        for c in ints.chunks(8) {
            s.extend(c.iter().map(|v| format!("{v:>10}")));
            s.push('\n');
        }
        let mut reals = vec!["0.1700000E+39".to_string(); 50];
        reals[1] = sps.into();
        for c in reals.chunks(5) {
            s.extend(c.iter().map(|v| format!("{v:>15}")));
            s.push('\n');
        }
        s.push_str("| a comment\n");
        s + data
    }

    const DATA: &str = " 1.1365572E-02-5.8009180E+01 3.3413449E-03 2.4960367E-02 3.6126503E-03\n\
                        -3.6089223E-02\n";

    fn read_str(text: &str) -> Result<Vec<Record>, ReadError> {
        read(Path::new("A-X.AT2.smc"), text, &ReadOptions::default())
    }

    #[test]
    fn header_and_touching_values() {
        let text = sample("6", "0.5000000E+02", DATA);
        assert!(sniff(&text));
        let r = &read_str(&text).unwrap()[0];
        assert_eq!(r.id, "A-X");
        assert_eq!(r.dt_s, 0.02);
        assert_eq!(r.npts(), 6);
        assert!((r.accel_mps2[0] - 1.1365572e-4).abs() < 1e-18);
        assert!((r.accel_mps2[1] + 0.58009180).abs() < 1e-15);
        assert!((r.accel_mps2[5] + 3.6089223e-4).abs() < 1e-18);
        assert!((r.meta.stated_peak_mps2.unwrap() + 0.5801).abs() < 1e-15);
    }

    #[test]
    fn npts_mismatch_truncation_and_nulls() {
        let e = read_str(&sample("5", "0.5000000E+02", DATA)).unwrap_err();
        assert_eq!(e.line, Some(30), "{e}");
        let e = read_str(&sample("9", "0.5000000E+02", DATA)).unwrap_err();
        assert!(e.message.contains("truncated"), "{e}");
        let e = read_str(&sample("-32768", "0.5000000E+02", DATA)).unwrap_err();
        assert_eq!(e.line, Some(14), "{e}");
        assert!(e.message.contains("#17"), "{e}");
        let e = read_str(&sample("6", "0.1700000E+39", DATA)).unwrap_err();
        assert_eq!(e.line, Some(18), "{e}");
        let e = read_str(&sample("6", "0.0000000E+00", DATA)).unwrap_err();
        assert!(e.message.contains("positive"), "{e}");
    }

    #[test]
    fn bad_value_names_line_and_columns() {
        let bad = DATA.replace("3.3413449E-03", "3.34134x9E-03");
        let e = read_str(&sample("6", "0.5000000E+02", &bad)).unwrap_err();
        assert_eq!(e.line, Some(29), "{e}");
        assert!(e.message.contains("columns 29-42"), "{e}");
        let inf = DATA.replace("-3.6089223E-02", "           inf");
        let e = read_str(&sample("6", "0.5000000E+02", &inf)).unwrap_err();
        assert_eq!(e.line, Some(30), "{e}");
        assert!(e.message.contains("finite"), "{e}");
    }

    #[test]
    fn velocity_files_are_refused() {
        let text = sample("6", "0.5000000E+02", DATA).replacen(
            "2 CORRECTED ACCELEROGRAM",
            "3 VELOCITY",
            1,
        );
        assert_eq!(read_str(&text).unwrap_err().line, Some(1));
    }
}
