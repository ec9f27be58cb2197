//! Spectra of many records as rows: what `plot`, `suite` and `scale` work on, whether read
//! back from a spectra.csv (`output::spectra_csv::read`) or built in memory.

use std::collections::HashMap;

use super::SpectrumPoint;
use crate::units::LengthUnit;

/// One row of a spectra table, SI units.
#[derive(Debug, Clone, PartialEq)]
pub struct SpectraRow {
    pub record: String,
    pub point: SpectrumPoint,
}

/// Rows of (record, damping, period), e.g. a spectra file read back.
#[derive(Debug, Clone, PartialEq)]
pub struct SpectraTable {
    /// The length unit its columns were (or will be) written in.
    pub length_unit: LengthUnit,
    pub rows: Vec<SpectraRow>,
}

impl SpectraTable {
    /// Record ids in order of first appearance.
    pub fn record_ids(&self) -> Vec<&str> {
        self.rows_by_record()
            .into_iter()
            .map(|(id, _)| id)
            .collect()
    }

    /// Damping ratios in order of first appearance.
    pub fn dampings(&self) -> Vec<f64> {
        super::dampings_in_order(self.rows.iter().map(|r| &r.point))
    }

    /// The row indices of each record, records in order of first appearance: one pass
    /// with a hash map, so suites of thousands of records stay linear in the rows.
    pub fn rows_by_record(&self) -> Vec<(&str, Vec<usize>)> {
        let mut at: HashMap<&str, usize> = HashMap::new();
        let mut out: Vec<(&str, Vec<usize>)> = Vec::new();
        for (i, r) in self.rows.iter().enumerate() {
            let k = *at.entry(r.record.as_str()).or_insert_with(|| {
                out.push((r.record.as_str(), Vec::new()));
                out.len() - 1
            });
            out[k].1.push(i);
        }
        out
    }

    /// Each record's points (in row order), records in order of first appearance.
    pub fn points_by_record(&self) -> Vec<(&str, Vec<SpectrumPoint>)> {
        self.rows_by_record()
            .into_iter()
            .map(|(id, idx)| (id, idx.iter().map(|&i| self.rows[i].point).collect()))
            .collect()
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::spectra::SpectrumPoint;

    fn pt(t: f64, d: f64, psa_g: f64) -> SpectrumPoint {
        SpectrumPoint::from_psa_g(t, d, psa_g)
    }

    #[test]
    fn grouping_keeps_first_appearance_order() {
        let row = |id: &str, t: f64, d: f64| SpectraRow {
            record: id.into(),
            point: pt(t, d, 0.1),
        };
        // b's rows are split by a's: they still come back together, b second.
        let t = SpectraTable {
            length_unit: LengthUnit::M,
            rows: vec![
                row("a", 0.1, 0.05),
                row("b", 0.1, 0.02),
                row("a", 0.2, 0.05),
                row("b", 0.2, 0.10),
            ],
        };
        assert_eq!(t.record_ids(), ["a", "b"]);
        assert_eq!(t.dampings(), [0.05, 0.02, 0.10]);
        let by = t.rows_by_record();
        assert_eq!(by, vec![("a", vec![0, 2]), ("b", vec![1, 3])]);
        let pts = t.points_by_record();
        assert_eq!(pts[1].1, vec![t.rows[1].point, t.rows[3].point]);
    }
}
