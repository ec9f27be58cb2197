//! CSMIP/DMG Volume-2 files (California Strong Motion Instrumentation Program; not COSMOS).
//!
//! One file holds several channels, one after the other, each ending with a `/&` line:
//!
//! ```text
//! Corrected accelerogram   58667-L2866-14236.52       Chan  1:  H1         from
//! ... text header (25 lines): "Rcrd of <date>", station on line 7, "Chan  1:  H1",
//!     "Peak acceleration =    27.114    cm/sec/sec  at   32.570   sec." ...
//! ... integer header, real header ...
//!   7500 points of accel data equally spaced at  .010 sec, in cm/sec2. (8f10.6)
//! ... acceleration, fixed width: values can touch ...
//!   7500 points of veloc data equally spaced at  .010 sec, in cm/sec.  (8f10.7)
//! ... velocity, then displacement blocks (skipped) ...
//! /&  ----------  End of data for channel  1  ----------
//! ```
//!
//! Each channel gives one [`Record`], id `<file>_<n>` with n its 1-based place in the file.

use std::path::Path;

use super::fortran::{
    claimed_count, is_text_line, leading_number, max_fixed_values, number_after,
    parse_fortran_format, read_fixed_block,
};
use super::orientation::from_component;
use super::{
    Format, Orientation, ReadError, ReadOptions, Record, RecordMeta, record_id, text_lines,
};
use crate::units::AccelUnit;

const ACCEL_MARKER: &str = "points of accel data";

pub fn sniff(text: &str) -> bool {
    let first = text_lines(text).next().unwrap_or("").to_ascii_lowercase();
    (first.starts_with("corrected accelerogram") || first.starts_with("processed accelerogram"))
        && text.contains(ACCEL_MARKER)
}

pub fn read(path: &Path, text: &str, _opts: &ReadOptions) -> Result<Vec<Record>, ReadError> {
    let lines: Vec<&str> = text_lines(text).collect();
    let mut records = Vec::new();
    let mut chan_start = 0;
    let mut idx = 0;
    while idx < lines.len() {
        let line = lines[idx];
        if line.starts_with("/&") {
            chan_start = idx + 1;
        } else if line.contains(ACCEL_MARKER) {
            let n = records.len() + 1;
            let (record, after) = read_channel(path, &lines, chan_start, idx, n)?;
            records.push(record);
            idx = after;
            continue;
        }
        idx += 1;
    }
    if records.is_empty() {
        return Err(ReadError::new(
            path,
            None,
            format!(
                "no acceleration block ('... {ACCEL_MARKER} equally spaced at ... sec, in \
                 cm/sec2. (8f10.6)') in this CSMIP V2 file"
            ),
        ));
    }
    Ok(records)
}

/// One channel: header lines `start..head`, data announced on line index `head`.
fn read_channel(
    path: &Path,
    lines: &[&str],
    start: usize,
    head: usize,
    n: usize,
) -> Result<(Record, usize), ReadError> {
    let line = lines[head];
    let err = |msg: String| ReadError::new(path, Some(head + 1), msg);
    let claimed = leading_number(line).ok_or_else(|| {
        err(format!(
            "'{}' should start with the number of points",
            line.trim()
        ))
    })?;
    let dt = number_after(line, "spaced at")
        .ok_or_else(|| err("the accel data line should say 'equally spaced at <dt> sec'".into()))?;
    if dt <= 0.0 {
        return Err(err(format!("time step {dt} s: it must be positive")));
    }
    let unit_text: String = line
        .find(", in ")
        .map(|p| line[p + 5..].split_whitespace().next().unwrap_or(""))
        .unwrap_or("")
        .trim_end_matches(['.', ','])
        .to_string();
    let unit: AccelUnit = unit_text.parse().map_err(|e: String| {
        err(format!(
            "{e} (from '{}'): the line should say 'in cm/sec2'",
            line.trim()
        ))
    })?;
    let layout = parse_fortran_format(line).ok_or_else(|| {
        err("the accel data line should end with its format, e.g. (8f10.6)".into())
    })?;
    let npts = claimed_count(
        path,
        Some(head + 1),
        claimed,
        "the number of accel points",
        max_fixed_values(lines, head + 1, layout),
    )?;
    let (values, after) =
        read_fixed_block(path, lines, head + 1, npts, layout, "acceleration data")?;
    if let Some(next) = lines.get(after)
        && !is_text_line(next)
        && leading_number(next).is_some()
    {
        return Err(ReadError::new(
            path,
            Some(after + 1),
            format!(
                "numbers continue after the {npts} acceleration values that line {} \
                     announces: its count is wrong",
                head + 1
            ),
        ));
    }

    let header = &lines[start.min(head)..head];
    let component = header
        .iter()
        .find(|l| l.starts_with("Chan"))
        .map(|l| collapse(l));
    let (orientation, location) = component
        .as_deref()
        .map(orientation_location)
        .unwrap_or_default();
    let station = header.get(6).map(|l| {
        let name = l.split("  ").next().unwrap_or("").trim();
        match header.iter().find_map(|l| l.strip_prefix("Station No.")) {
            Some(no) => format!("{} {name}", no.split_whitespace().next().unwrap_or("")),
            None => name.to_string(),
        }
    });
    let event = header.iter().find_map(|l| {
        let rest = l.strip_prefix("Rcrd of ")?;
        Some(rest.split("  ").next().unwrap_or("").trim().to_string())
    });
    let stated_peak_mps2 = header.iter().find_map(|l| {
        let rest = l.strip_prefix("Peak acceleration")?;
        let value = number_after(rest, "=")?;
        let unit = rest.split_whitespace().nth(2)?.parse::<AccelUnit>().ok()?;
        Some(value * unit.to_mps2())
    });
    let factor = unit.to_mps2();
    let record = Record {
        id: record_id(path, Some(n)),
        source: path.to_path_buf(),
        format: Format::CsmipV2,
        component,
        dt_s: dt,
        accel_mps2: values.into_iter().map(|v| v * factor).collect(),
        meta: RecordMeta {
            event,
            station,
            stated_units: Some(unit_text),
            stated_peak_mps2,
            orientation,
            location,
        },
    };
    Ok((record, after))
}

/// The orientation of "Chan 1: 360 Deg" / "Chan 2: Up" / "Chan 1: H1", and what else the
/// line says, taken as the sensor's location in a structure ("Chan 5: Roof 90 Deg"). An
/// azimuth followed by "Deg" is the orientation wherever it stands (a floor number is not);
/// otherwise the first word that names one.
fn orientation_location(chan: &str) -> (Orientation, Option<String>) {
    let after = chan.split_once(':').map_or("", |(_, rest)| rest);
    let tokens: Vec<&str> = after
        .split(|c: char| c.is_whitespace() || c == ',' || c == ':')
        .filter(|t| !t.is_empty())
        .collect();
    let is_deg = |t: &str| ["DEG", "DEG.", "DEGREES"].contains(&t.to_ascii_uppercase().as_str());
    let found = (0..tokens.len())
        .find(|&i| tokens.get(i + 1).is_some_and(|t| is_deg(t)))
        .or_else(|| (0..tokens.len()).find(|&i| from_component(tokens[i]) != Orientation::Unknown));
    let Some(i) = found else {
        return (Orientation::Unknown, None);
    };
    let orientation = from_component(tokens[i]);
    let used = if tokens.get(i + 1).is_some_and(|t| is_deg(t)) {
        i..i + 2
    } else {
        i..i + 1
    };
    let rest: Vec<&str> = (0..tokens.len())
        .filter(|k| !used.contains(k))
        .map(|k| tokens[k])
        .collect();
    (orientation, (!rest.is_empty()).then(|| rest.join(" ")))
}

fn collapse(s: &str) -> String {
    s.split_whitespace().collect::<Vec<_>>().join(" ")
}

#[cfg(test)]
mod tests {
    use super::*;

    fn channel(n: usize, comp: &str, peak: &str, npts: usize, data: &str) -> String {
        format!(
            "Corrected accelerogram   58667-L2866-14236.52       Chan  {n}:  {comp}         from   \r\n\
             Uncorrected Accelerogram Data             Processed: 08/24/14, CGS  667bv052    \r\n\
             Rcrd of Sun Aug 24, 2014 03:20:33.0 PDT               (Avol1 v0.8, 5/14 CSMIP)  \r\n\
             CSMIP Preliminary Processing            (Origin:  To be determined)             \r\n\
             58667-L2866-14236.52                 Start time:  8/24/14, 10:20:33.0 UTC (GPS) \r\n\
             Station No. 58667   37.973N, 122.038W    Etna    s/n 2866  (3 Chns of  3 at Sta)\r\n\
             Concord - Clayton & Ellis                 CGS   Data: Acceleration              \r\n\
             Chan  {n}:  {comp}                                                                    \r\n\
             Peak acceleration =   {peak}    cm/sec/sec  at   32.570   sec.                 \r\n\
             \x20 {npts} points of accel data equally spaced at  .010 sec, in cm/sec2. (4f10.6)    \r\n\
             {data}\
             \x20    2 points of veloc data equally spaced at  .010 sec, in cm/sec.  (8f10.7)    \r\n\
             \x20-.0014181 -.0014305\r\n\
             /&  ----------  End of data for channel  {n}  ----------\r\n"
        )
    }

    fn assert_close(got: &[f64], want: &[f64]) {
        assert_eq!(got.len(), want.len(), "{got:?} vs {want:?}");
        for (g, w) in got.iter().zip(want) {
            assert!((g - w).abs() <= 1e-14 * w.abs(), "{got:?} vs {want:?}");
        }
    }

    fn read_str(text: &str) -> Result<Vec<Record>, ReadError> {
        read(Path::new("d/CE1.V2"), text, &ReadOptions::default())
    }

    #[test]
    fn channels_in_order_with_touching_values() {
        let text = channel(
            1,
            "H1",
            "-26.411",
            5,
            "-26.411000  -.001228-12.500000  1.250000\r\n  -.001258\r\n",
        ) + &channel(2, "Up", "1.25", 2, "  1.250000  -.5\r\n");
        assert!(sniff(&text));
        let recs = read_str(&text).unwrap();
        assert_eq!(recs.len(), 2);
        assert_eq!(recs[0].id, "CE1_1");
        assert_eq!(recs[1].id, "CE1_2");
        assert_eq!(recs[0].dt_s, 0.01);
        assert_close(
            &recs[0].accel_mps2,
            &[-0.26411, -0.00001228, -0.125, 0.0125, -0.00001258],
        );
        assert_close(&recs[1].accel_mps2, &[0.0125, -0.005]);
        assert_eq!(recs[0].component.as_deref(), Some("Chan 1: H1"));
        assert_eq!(recs[1].component.as_deref(), Some("Chan 2: Up"));
        assert_close(&[recs[0].meta.stated_peak_mps2.unwrap()], &[-0.26411]);
        assert_eq!(
            recs[0].meta.station.as_deref(),
            Some("58667 Concord - Clayton & Ellis")
        );
        assert_eq!(
            recs[0].meta.event.as_deref(),
            Some("Sun Aug 24, 2014 03:20:33.0 PDT")
        );
    }

    #[test]
    fn wrong_count_and_bad_values() {
        // Announces 3 but the line holds 4: line 11 is the first data line.
        let text = channel(
            1,
            "H1",
            "1.0",
            3,
            "  1.000000  2.000000  3.000000  4.000000\r\n",
        );
        let e = read_str(&text).unwrap_err();
        assert_eq!(e.line, Some(11), "{e}");
        // Announces 6, block has 4 then the velocity header.
        let text = channel(
            1,
            "H1",
            "1.0",
            6,
            "  1.000000  2.000000  3.000000  4.000000\r\n",
        );
        let e = read_str(&text).unwrap_err();
        assert_eq!(e.line, Some(12), "{e}");
        assert!(e.message.contains("after 4 of the 6"), "{e}");
        let text = channel(1, "H1", "1.0", 2, "  1.000000  x.000000\r\n");
        let e = read_str(&text).unwrap_err();
        assert_eq!(e.line, Some(11), "{e}");
        assert!(e.message.contains("columns 11-20"), "{e}");
    }

    #[test]
    fn channel_orientation_and_location() {
        let h = Orientation::Horizontal { azimuth_deg: None };
        for (line, orientation, location) in [
            ("Chan 1: H1", h, None),
            ("Chan 2: Up", Orientation::Vertical, None),
            ("Chan 1: 360 Deg", Orientation::azimuth(0.0).unwrap(), None),
            ("Chan 3: 90 Deg", Orientation::azimuth(90.0).unwrap(), None),
            (
                "Chan 5: Roof, 270 Deg",
                Orientation::azimuth(270.0).unwrap(),
                Some("Roof"),
            ),
            (
                "Chan 7: Level 2 180 Deg",
                Orientation::azimuth(180.0).unwrap(),
                Some("Level 2"),
            ),
            ("Chan 9: Roof Up", Orientation::Vertical, Some("Roof")),
            ("Chan 4:", Orientation::Unknown, None),
        ] {
            assert_eq!(
                orientation_location(line),
                (orientation, location.map(str::to_string)),
                "{line}"
            );
        }
    }

    #[test]
    fn zero_dt_is_an_error() {
        let text =
            channel(1, "H1", "1.0", 1, "  1.000000\r\n").replace("at  .010 sec", "at  .000 sec");
        let e = read_str(&text).unwrap_err();
        assert_eq!(e.line, Some(10));
        assert!(e.message.contains("positive"), "{e}");
    }
}
