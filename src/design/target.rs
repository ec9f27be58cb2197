//! The target file: `period_s,psa_g`, one row per period, periods strictly ascending, PSA
//! in g and > 0. `design` writes it (`output::TargetCsv`); `suite --target` and
//! `scale --target` read it here, so any user target (a site-specific or a multi-period
//! spectrum) works the same way.

use std::io::Read;
use std::path::Path;

use super::{DesignError, DesignSpectrum};
use crate::output::csv_read::CsvTableReader;
use crate::output::target_csv::TARGET_COLUMNS;

/// Read a target file; errors name the file, the line and what is wrong with it. A UTF-8
/// BOM before the header is accepted. The label is the file name.
pub fn read(path: &Path) -> Result<DesignSpectrum, DesignError> {
    read_table(CsvTableReader::open(path, &expected())?)
}

/// [`read`] on bytes from `reader` (in memory, a stream): `name` stands for the file in
/// messages and gives the label.
pub fn read_from(name: &Path, reader: impl Read) -> Result<DesignSpectrum, DesignError> {
    read_table(CsvTableReader::from_reader(name, reader, &expected())?)
}

/// What a target file's first line should be, for the message when there is none.
fn expected() -> String {
    format!("the header '{}'", TARGET_COLUMNS.join(","))
}

fn read_table(mut r: CsvTableReader<impl Read>) -> Result<DesignSpectrum, DesignError> {
    r.expect_header(&TARGET_COLUMNS, " (periods in s, PSA in g)")?;
    let (mut periods_s, mut psa_g) = (Vec::new(), Vec::new());
    while let Some(row) = r.next_row()? {
        row.expect_columns()?;
        let (t, a) = (row.number(0)?, row.number(1)?);
        for (what, v) in [("period_s", t), ("psa_g", a)] {
            if !v.is_finite() {
                return Err(row
                    .error(format!("{what} {v} is not a finite number"))
                    .into());
            }
        }
        if t < 0.0 {
            return Err(row.error(format!("period {t} s is negative")).into());
        }
        if let Some(&prev) = periods_s.last()
            && t <= prev
        {
            return Err(row
                .error(format!(
                    "period {t} s does not increase on {prev} s: sort the rows by period and drop duplicates"
                ))
                .into());
        }
        if a <= 0.0 {
            return Err(row
                .error(format!(
                    "psa_g {a} at {t} s: target ordinates must be > 0 (they are interpolated in log)"
                ))
                .into());
        }
        periods_s.push(t);
        psa_g.push(a);
    }
    if periods_s.iter().filter(|&&t| t > 0.0).count() < 2 {
        return Err(r
            .header_error(
                "fewer than two periods > 0: a target needs at least two to interpolate between"
                    .into(),
            )
            .into());
    }
    let label = r
        .path()
        .file_name()
        .map(|s| s.to_string_lossy().into_owned())
        .unwrap_or_else(|| "target".into());
    DesignSpectrum::new(label, periods_s, psa_g)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::output::{TargetCsv, WholeFile};

    #[test]
    fn round_trip_and_errors_name_the_line() {
        let dir = tempfile::tempdir().unwrap();
        let p = dir.path().join("t.csv");
        let s = DesignSpectrum::new("x", vec![0.0, 0.1, 1.0 / 3.0], vec![0.4, 1.0, 0.7]).unwrap();
        TargetCsv {
            periods_s: &s.periods_s,
            psa_g: &s.psa_g,
        }
        .write(&p)
        .unwrap();
        assert_eq!(
            std::fs::read_to_string(&p).unwrap(),
            "period_s,psa_g\n0,0.4\n0.1,1\n0.3333333333333333,0.7\n"
        );
        let back = read(&p).unwrap();
        assert_eq!(back.periods_s, s.periods_s);
        assert_eq!(back.psa_g, s.psa_g);
        assert_eq!(back.label, "t.csv");
        let text = std::fs::read(&p).unwrap();
        assert_eq!(read_from(&p, &text[..]).unwrap(), back);

        let cases = [
            ("", ":1:", "empty"),
            ("period,sa\n", ":1:", "expected 'period_s,psa_g'"),
            (
                "period_s,psa_g\n0.1,1\n0.2\n",
                ":3:",
                "1 fields, expected 2 (period_s,psa_g)",
            ),
            ("period_s,psa_g\n0.1,1\n0.2,x\n", ":3:", "psa_g 'x'"),
            (
                "period_s,psa_g\n0.1,1\n0.2,inf\n",
                ":3:",
                "psa_g inf is not a finite",
            ),
            ("period_s,psa_g\n0.2,1\n0.1,1\n", ":3:", "does not increase"),
            ("period_s,psa_g\n0.1,1\n0.2,0\n", ":3:", "> 0"),
            ("period_s,psa_g\n-0.1,1\n", ":2:", "negative"),
            ("period_s,psa_g\n0,1\n0.1,1\n", ":1:", "fewer than two"),
            // A header with an invisible character: the message shows it.
            (
                "period_s,psa_g\u{a0}x\n0.1,1\n",
                ":1:",
                "column 2 is 'psa_g\\u{a0}x', not 'psa_g'",
            ),
        ];
        for (text, line, what) in cases {
            std::fs::write(&p, text).unwrap();
            let e = read(&p).unwrap_err().to_string();
            assert!(
                e.contains("t.csv") && e.contains(line) && e.contains(what),
                "{text:?}: {e}"
            );
            // The same bytes in memory, named as the file: the same message.
            let from_bytes = read_from(&p, text.as_bytes()).unwrap_err().to_string();
            assert_eq!(from_bytes, e);
        }
        // CRLF, blank lines, spaces around fields and a BOM are fine.
        std::fs::write(&p, "\u{feff}period_s, psa_g\r\n\r\n0.1, 1\r\n1,0.5\r\n").unwrap();
        assert_eq!(read(&p).unwrap().psa_g, vec![1.0, 0.5]);
    }
}
