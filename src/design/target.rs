//! The target file: `period_s,psa_g`, one row per period, periods strictly ascending, PSA
//! in g and > 0. `design` writes it; `suite --target` and `scale --target` read it, so
//! any user target (a site-specific or a multi-period spectrum) works the same way.

use std::path::Path;

use super::{DesignError, DesignSpectrum};
use crate::output::spectra_csv::split_csv_line;
use crate::output::{OutputError, atomic, fmt_f64};

/// The header line of a target file.
pub const TARGET_HEADER: &str = "period_s,psa_g";

/// The file's text.
pub fn target_csv(spectrum: &DesignSpectrum) -> String {
    let mut s = String::from(TARGET_HEADER);
    s.push('\n');
    for (t, a) in spectrum.periods_s.iter().zip(&spectrum.psa_g) {
        s.push_str(&format!("{},{}\n", fmt_f64(*t), fmt_f64(*a)));
    }
    s
}

/// Write a target file (atomically: whole or not at all).
pub fn write(path: &Path, spectrum: &DesignSpectrum) -> Result<(), DesignError> {
    Ok(atomic::write(path, target_csv(spectrum).as_bytes())?)
}

/// Read a target file; errors name the file, the line and what is wrong with it. The label
/// is the file name.
pub fn read(path: &Path) -> Result<DesignSpectrum, DesignError> {
    let text = std::fs::read_to_string(path).map_err(|e| OutputError::io(path, e))?;
    let err = |line: usize, message: String| DesignError::Target {
        path: path.to_path_buf(),
        line,
        message,
    };
    let mut lines = text
        .lines()
        .enumerate()
        .map(|(i, l)| (i + 1, l.trim_end_matches('\r')))
        .filter(|(_, l)| !l.trim().is_empty());
    let (n, header) = lines.next().ok_or_else(|| {
        err(
            1,
            format!("file is empty: expected the header '{TARGET_HEADER}'"),
        )
    })?;
    let cols: Vec<String> = split_csv_line(header)
        .iter()
        .map(|c| c.trim().to_string())
        .collect();
    if cols != ["period_s", "psa_g"] {
        return Err(err(
            n,
            format!("header is '{header}', expected '{TARGET_HEADER}' (periods in s, PSA in g)"),
        ));
    }
    let (mut periods_s, mut psa_g) = (Vec::new(), Vec::new());
    for (n, line) in lines {
        let f = split_csv_line(line);
        if f.len() != 2 {
            return Err(err(
                n,
                format!("{} fields, expected 2 (period_s,psa_g)", f.len()),
            ));
        }
        let num = |s: &str, what: &str| -> Result<f64, DesignError> {
            s.trim()
                .parse::<f64>()
                .ok()
                .filter(|x| x.is_finite())
                .ok_or_else(|| err(n, format!("{what} '{}' is not a finite number", s.trim())))
        };
        let t = num(&f[0], "period_s")?;
        let a = num(&f[1], "psa_g")?;
        if t < 0.0 {
            return Err(err(n, format!("period {t} s is negative")));
        }
        if let Some(&prev) = periods_s.last()
            && t <= prev
        {
            return Err(err(
                n,
                format!(
                    "period {t} s does not increase on {prev} s: sort the rows by period and drop duplicates"
                ),
            ));
        }
        if a <= 0.0 {
            return Err(err(
                n,
                format!(
                    "psa_g {a} at {t} s: target ordinates must be > 0 (they are interpolated in log)"
                ),
            ));
        }
        periods_s.push(t);
        psa_g.push(a);
    }
    if periods_s.iter().filter(|&&t| t > 0.0).count() < 2 {
        return Err(err(
            n,
            "fewer than two periods > 0: a target needs at least two to interpolate between".into(),
        ));
    }
    let label = path
        .file_name()
        .map(|s| s.to_string_lossy().into_owned())
        .unwrap_or_else(|| "target".into());
    DesignSpectrum::new(label, periods_s, psa_g)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn round_trip_and_errors_name_the_line() {
        let dir = tempfile::tempdir().unwrap();
        let p = dir.path().join("t.csv");
        let s = DesignSpectrum::new("x", vec![0.0, 0.1, 1.0 / 3.0], vec![0.4, 1.0, 0.7]).unwrap();
        write(&p, &s).unwrap();
        let back = read(&p).unwrap();
        assert_eq!(back.periods_s, s.periods_s);
        assert_eq!(back.psa_g, s.psa_g);
        assert_eq!(back.label, "t.csv");

        let cases = [
            ("", ":1:", "empty"),
            ("period,sa\n", ":1:", "expected 'period_s,psa_g'"),
            ("period_s,psa_g\n0.1,1\n0.2\n", ":3:", "2 (period_s,psa_g)"),
            ("period_s,psa_g\n0.1,1\n0.2,x\n", ":3:", "psa_g 'x'"),
            ("period_s,psa_g\n0.2,1\n0.1,1\n", ":3:", "does not increase"),
            ("period_s,psa_g\n0.1,1\n0.2,0\n", ":3:", "> 0"),
            ("period_s,psa_g\n-0.1,1\n", ":2:", "negative"),
            ("period_s,psa_g\n0,1\n0.1,1\n", "", "fewer than two"),
        ];
        for (text, line, what) in cases {
            std::fs::write(&p, text).unwrap();
            let e = read(&p).unwrap_err().to_string();
            assert!(
                e.contains("t.csv") && e.contains(line) && e.contains(what),
                "{text:?}: {e}"
            );
        }
        // CRLF and blank lines are fine.
        std::fs::write(&p, "period_s,psa_g\r\n\r\n0.1,1\r\n1,0.5\r\n").unwrap();
        assert_eq!(read(&p).unwrap().psa_g, vec![1.0, 0.5]);
    }
}
