//! NIED K-NET / KiK-net ASCII files (`.NS`, `.EW`, `.UD`; KiK-net `.NS1`/`.NS2`, ...).
//!
//! 17 header lines "label (18 columns) value", then raw counts, eight per line:
//!
//! ```text
//! Origin Time       2000/10/06 13:30:00
//! Mag.              7.3
//! Station Code      AICH04
//! Sampling Freq(Hz) 200Hz
//! Duration Time(s)  143
//! Dir.              N-S          (KiK-net: a channel number, 1-3 borehole, 4-6 surface)
//! Scale Factor      2000(gal)/8388608
//! Max. Acc. (gal)   5.605
//! Memo.
//! ```
//!
//! Acceleration = counts × scale (gal), then minus the record mean (the NIED convention:
//! the raw counts carry DC offsets of several gal; Max. Acc. is stated after removing it).

use std::path::Path;

use super::fortran::{leading_number, read_free_values};
use super::{
    Format, Orientation, ReadError, ReadOptions, Record, RecordMeta, record_id, text_lines,
};
use crate::units::GAL_MPS2;

const HEADER_LINES: usize = 17;
const LABEL_WIDTH: usize = 18;

/// The value of the header line whose label starts with `label`, with its 1-based line number.
fn field<'a>(lines: &[&'a str], label: &str) -> Option<(usize, &'a str)> {
    lines
        .iter()
        .take(HEADER_LINES)
        .position(|l| l.starts_with(label))
        .map(|i| (i + 1, lines[i].get(LABEL_WIDTH..).unwrap_or("").trim()))
}

pub fn sniff(text: &str) -> bool {
    let lines: Vec<&str> = text_lines(text).take(HEADER_LINES).collect();
    lines.first().is_some_and(|l| l.starts_with("Origin Time"))
        && field(&lines, "Sampling Freq(Hz)").is_some()
        && field(&lines, "Scale Factor").is_some()
}

/// KiK-net numbers its channels (1-3 borehole, 4-6 surface, each N-S, E-W, U-D); K-NET
/// writes the direction. Orientation and sensor location from either.
fn orientation_location(dir: &str) -> (Orientation, Option<String>) {
    let location = match dir {
        "1" | "2" | "3" => Some("borehole".to_string()),
        "4" | "5" | "6" => Some("surface".to_string()),
        _ => None,
    };
    let orientation = match dir {
        // NIED's nominal directions: the borehole sensors' real azimuths are published
        // apart from the files, so N-S and E-W are what the file itself says.
        "1" | "4" => Orientation::Horizontal {
            azimuth_deg: Some(0.0),
        },
        "2" | "5" => Orientation::Horizontal {
            azimuth_deg: Some(90.0),
        },
        "3" | "6" => Orientation::Vertical,
        other => super::orientation::from_component(other),
    };
    (orientation, location)
}

/// KiK-net numbers its channels; K-NET writes the direction.
fn component(dir: &str) -> String {
    match dir {
        "1" => "N-S borehole (KiK-net ch 1)".into(),
        "2" => "E-W borehole (KiK-net ch 2)".into(),
        "3" => "U-D borehole (KiK-net ch 3)".into(),
        "4" => "N-S surface (KiK-net ch 4)".into(),
        "5" => "E-W surface (KiK-net ch 5)".into(),
        "6" => "U-D surface (KiK-net ch 6)".into(),
        other => other.to_string(),
    }
}

pub fn read(path: &Path, text: &str, _opts: &ReadOptions) -> Result<Vec<Record>, ReadError> {
    let lines = super::lines_after_header(path, text, HEADER_LINES, "K-NET")?;
    let need = |label: &str| {
        field(&lines, label).ok_or_else(|| {
            ReadError::new(
                path,
                None,
                format!("the K-NET header has no '{label}' line: the header is damaged"),
            )
        })
    };

    let (freq_line, freq_text) = need("Sampling Freq(Hz)")?;
    let freq = leading_number(freq_text)
        .filter(|f| *f > 0.0)
        .ok_or_else(|| {
            ReadError::new(
                path,
                Some(freq_line),
                format!("sampling frequency '{freq_text}': it must be a positive number of Hz"),
            )
        })?;
    let dt = 1.0 / freq;

    let (scale_line, scale_text) = need("Scale Factor")?;
    let scale = parse_scale(scale_text).ok_or_else(|| {
        ReadError::new(
            path,
            Some(scale_line),
            format!(
                "scale factor '{scale_text}' should read like '2000(gal)/8388608' (gal per \
                 count = numerator / denominator)"
            ),
        )
    })?;

    let counts = read_free_values(path, &lines, HEADER_LINES, None, "acceleration counts")?;
    if let Some((dur_line, dur_text)) = field(&lines, "Duration Time(s)") {
        // The duration is printed in whole seconds: allow up to one second of rounding.
        if let Some(dur) = leading_number(dur_text) {
            let expected = dur * freq;
            if (counts.len() as f64 - expected).abs() >= freq {
                return Err(ReadError::new(
                    path,
                    Some(dur_line),
                    format!(
                        "the header says {dur} s at {freq} Hz (about {expected} samples) but \
                         the file holds {} values: the file is truncated or damaged",
                        counts.len()
                    ),
                ));
            }
        }
    }
    if counts.is_empty() {
        return Err(ReadError::new(path, None, "no data after the K-NET header"));
    }
    let gal: Vec<f64> = counts.iter().map(|c| c * scale).collect();
    let mean = gal.iter().sum::<f64>() / gal.len() as f64;
    let accel = gal.iter().map(|a| (a - mean) * GAL_MPS2).collect();

    let text_of = |label: &str| field(&lines, label).map(|(_, v)| v.to_string());
    let event = match (text_of("Origin Time"), text_of("Mag.")) {
        (Some(t), Some(m)) => Some(format!("{t} M{m}")),
        (t, _) => t,
    };
    let stated_peak_mps2 = field(&lines, "Max. Acc. (gal)")
        .and_then(|(_, v)| leading_number(v))
        .map(|v| v * GAL_MPS2);
    let dir = text_of("Dir.");
    let (orientation, location) = dir.as_deref().map(orientation_location).unwrap_or_default();
    Ok(vec![Record {
        id: record_id(path, None),
        source: path.to_path_buf(),
        format: Format::Knet,
        component: dir.map(|d| component(&d)),
        dt_s: dt,
        accel_mps2: accel,
        meta: RecordMeta {
            event,
            station: text_of("Station Code"),
            stated_units: Some(format!("counts × {scale_text}")),
            stated_peak_mps2,
            orientation,
            location,
        },
    }])
}

/// "2000(gal)/8388608" → gal per count.
fn parse_scale(s: &str) -> Option<f64> {
    let (num, den) = s.split_once('/')?;
    let num = leading_number(num)?;
    if !num.is_finite() || !s.to_ascii_lowercase().contains("(gal)") {
        return None;
    }
    let den = leading_number(den)?;
    (den != 0.0).then(|| num / den)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn sample(dir: &str, freq: &str, duration: &str, data: &str) -> String {
        format!(
            "Origin Time       2018/01/24 19:51:00\n\
             Lat.              41.0\n\
             Long.             142.5\n\
             Depth. (km)       30\n\
             Mag.              6.2\n\
             Station Code      AOM003\n\
             Station Lat.      41.4053\n\
             Station Long.     141.1691\n\
             Station Height(m) 4\n\
             Record Time       2018/01/24 19:51:38\n\
             Sampling Freq(Hz) {freq}\n\
             Duration Time(s)  {duration}\n\
             Dir.              {dir}\n\
             Scale Factor      2000(gal)/8388608\n\
             Max. Acc. (gal)   0.954\n\
             Last Correction   2018/01/24 19:51:38\n\
             Memo.             \n\
             {data}"
        )
    }

    const DATA: &str = "    1000     2000     3000     4000     5000     6000     7000     8000 \n\
                        \x20   9000    10000 \n";

    fn read_str(text: &str) -> Result<Vec<Record>, ReadError> {
        read(
            Path::new("k/AOM0031801241951.NS"),
            text,
            &ReadOptions::default(),
        )
    }

    #[test]
    fn scale_then_remove_mean() {
        let text = sample("N-S", "10Hz", "1", DATA);
        assert!(sniff(&text));
        let r = &read_str(&text).unwrap()[0];
        assert_eq!(r.id, "AOM0031801241951.NS");
        assert_eq!(r.dt_s, 0.1);
        assert_eq!(r.npts(), 10);
        // mean count 5500; value 1000 -> (1000 - 5500) * 2000/8388608 gal
        let want0 = -4500.0 * 2000.0 / 8388608.0 * 0.01;
        assert!(
            (r.accel_mps2[0] - want0).abs() < 1e-15,
            "{}",
            r.accel_mps2[0]
        );
        assert!(r.accel_mps2.iter().sum::<f64>().abs() < 1e-15);
        assert_eq!(r.component.as_deref(), Some("N-S"));
        assert_eq!(r.meta.station.as_deref(), Some("AOM003"));
        assert_eq!(r.meta.event.as_deref(), Some("2018/01/24 19:51:00 M6.2"));
        assert!((r.meta.stated_peak_mps2.unwrap() - 0.00954).abs() < 1e-15);
    }

    #[test]
    fn kiknet_channel_numbers() {
        let r = &read_str(&sample("4", "10Hz", "1", DATA)).unwrap()[0];
        assert_eq!(r.component.as_deref(), Some("N-S surface (KiK-net ch 4)"));
        assert_eq!(r.meta.orientation.azimuth_deg(), Some(0.0));
        assert_eq!(r.meta.location.as_deref(), Some("surface"));
        for (dir, orientation, location) in [
            ("2", Orientation::azimuth(90.0).unwrap(), Some("borehole")),
            ("3", Orientation::Vertical, Some("borehole")),
            ("6", Orientation::Vertical, Some("surface")),
            ("E-W", Orientation::azimuth(90.0).unwrap(), None),
            ("U-D", Orientation::Vertical, None),
        ] {
            let r = &read_str(&sample(dir, "10Hz", "1", DATA)).unwrap()[0];
            assert_eq!(r.meta.orientation, orientation, "Dir. {dir}");
            assert_eq!(r.meta.location.as_deref(), location, "Dir. {dir}");
        }
    }

    #[test]
    fn bad_input() {
        // 10 values at 10 Hz cannot be 3 s.
        let e = read_str(&sample("N-S", "10Hz", "3", DATA)).unwrap_err();
        assert_eq!(e.line, Some(12), "{e}");
        let e = read_str(&sample("N-S", "0Hz", "1", DATA)).unwrap_err();
        assert_eq!(e.line, Some(11), "{e}");
        let bad = DATA.replace("10000", "1x000");
        let e = read_str(&sample("N-S", "10Hz", "1", &bad)).unwrap_err();
        assert_eq!(e.line, Some(19), "{e}");
        let e = read_str(sample("N-S", "10Hz", "1", "")[..200].to_string().as_str()).unwrap_err();
        assert!(e.message.contains("truncated"), "{e}");
    }
}
