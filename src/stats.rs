//! Suite statistics: what a set of records' spectra look like together, per damping ratio
//! and period. Computed here and returned; `output::SuiteCsv` writes them and
//! `plot::studies` draws them.
//!
//! Definitions (the ones users ask about, fixed here and tested below):
//! - mean: arithmetic mean of the n values.
//! - geomean: exp(mean of ln x) — the median of a lognormal suite.
//! - sigma_ln: the *sample* standard deviation of ln x, with n − 1 in the denominator
//!   (unbiased variance), so it is empty for a single record.
//! - p16, p50, p84: Hyndman & Fan (1996) type 7 percentiles — linear interpolation between
//!   order statistics at h = (n − 1)·p (0-based), numpy's and R's default. For a lognormal
//!   suite p16/p84 approach geomean·exp(∓sigma_ln).
//! - min, max over the records.
//! - geomean and sigma_ln need ln x: where any value is ≤ 0 (SD and PSV at T = 0 are 0 by
//!   definition) those two fields are written empty; the other statistics are still given.

use std::collections::HashMap;

use crate::response::coefficients::omega;
use crate::spectra::rotd::RotdRow;
use crate::spectra::{SpectraTable, SpectrumPoint};
use crate::units::{G_MPS2, LengthUnit};

/// Statistics of one set of values.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Summary {
    pub count: usize,
    pub mean: f64,
    /// exp(mean ln x); `None` where a value is ≤ 0.
    pub geomean: Option<f64>,
    /// Sample (n − 1) standard deviation of ln x; `None` where a value is ≤ 0 or n < 2.
    pub sigma_ln: Option<f64>,
    pub min: f64,
    pub p16: f64,
    pub p50: f64,
    pub p84: f64,
    pub max: f64,
}

/// Percentile `p` (0..=1) of values sorted ascending: Hyndman & Fan (1996) type 7,
/// x[⌊h⌋] + (h − ⌊h⌋)(x[⌊h⌋+1] − x[⌊h⌋]) with h = (n − 1)·p.
///
/// Panics on an empty slice (callers summarize non-empty groups only).
pub fn percentile_type7(sorted: &[f64], p: f64) -> f64 {
    assert!(!sorted.is_empty(), "percentile of no values");
    let h = (sorted.len() - 1) as f64 * p.clamp(0.0, 1.0);
    let lo = h.floor() as usize;
    let hi = (lo + 1).min(sorted.len() - 1);
    sorted[lo] + (h - lo as f64) * (sorted[hi] - sorted[lo])
}

/// Summarize values (any order). `None` for no values.
pub fn summarize(values: &[f64]) -> Option<Summary> {
    if values.is_empty() {
        return None;
    }
    let n = values.len();
    let mut sorted = values.to_vec();
    sorted.sort_by(f64::total_cmp);
    let mean = values.iter().sum::<f64>() / n as f64;
    let (geomean, sigma_ln) = if values.iter().all(|&x| x > 0.0) {
        let ln: Vec<f64> = values.iter().map(|x| x.ln()).collect();
        let mean_ln = ln.iter().sum::<f64>() / n as f64;
        let sigma = (n >= 2).then(|| {
            let ss: f64 = ln.iter().map(|l| (l - mean_ln).powi(2)).sum();
            (ss / (n - 1) as f64).sqrt()
        });
        (Some(mean_ln.exp()), sigma)
    } else {
        (None, None)
    };
    Some(Summary {
        count: n,
        mean,
        geomean,
        sigma_ln,
        min: sorted[0],
        p16: percentile_type7(&sorted, 0.16),
        p50: percentile_type7(&sorted, 0.50),
        p84: percentile_type7(&sorted, 0.84),
        max: sorted[n - 1],
    })
}

/// The spectral ordinates summarized, in `spectra.csv` column order.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Measure {
    Sd,
    Sa,
    Psv,
    Psa,
}

impl Measure {
    pub const ALL: [Measure; 4] = [Measure::Sd, Measure::Sa, Measure::Psv, Measure::Psa];

    /// The `spectra.csv` column name, e.g. `psa_g`, `sd_cm`.
    pub fn column(self, unit: LengthUnit) -> String {
        match self {
            Measure::Sd => format!("sd_{}", unit.suffix()),
            Measure::Sa => "sa_g".into(),
            Measure::Psv => format!("psv_{}ps", unit.suffix()),
            Measure::Psa => "psa_g".into(),
        }
    }

    /// The value as `spectra.csv` writes it (g for accelerations, `unit` for lengths).
    pub fn value(self, p: &SpectrumPoint, unit: LengthUnit) -> f64 {
        match self {
            Measure::Sd => unit.from_m(p.sd_m),
            Measure::Sa => p.sa_mps2 / G_MPS2,
            Measure::Psv => unit.from_m(p.psv_mps),
            Measure::Psa => p.psa_mps2 / G_MPS2,
        }
    }

    /// The value from SD and SA alone, as [`crate::spectra::SpectrumPoint::from_peaks`]
    /// builds PSV = ω·SD and PSA = ω²·SD (the same operations in the same order, so for
    /// computed spectra this is the value `spectra.csv` prints, to the bit); at T = 0,
    /// PSV = 0 and PSA = SA (PGA).
    pub fn from_sd_sa(self, period_s: f64, sd_m: f64, sa_mps2: f64, unit: LengthUnit) -> f64 {
        match self {
            Measure::Sd => unit.from_m(sd_m),
            Measure::Sa => sa_mps2 / G_MPS2,
            Measure::Psv if period_s == 0.0 => 0.0,
            Measure::Psv => unit.from_m(omega(period_s) * sd_m),
            Measure::Psa if period_s == 0.0 => sa_mps2 / G_MPS2,
            Measure::Psa => {
                let w = omega(period_s);
                w * w * sd_m / G_MPS2
            }
        }
    }
}

/// An orientation-independent measure of a horizontal pair, as `rotd.csv` gives it
/// (`--measure`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum PairMeasure {
    /// The minimum over rotation angles (Boore 2010).
    RotD00,
    /// The median over rotation angles (Boore 2010): what NGA-West2 and its GMPEs use.
    RotD50,
    /// The maximum over rotation angles: ASCE/SEI 7-16's maximum-direction spectrum.
    RotD100,
    /// GMRotI50 (Boore, Watson-Lamprey & Abrahamson 2006).
    GmRotI50,
    /// The geometric mean of the as-recorded components.
    Gm,
}

impl PairMeasure {
    pub const ALL: [PairMeasure; 5] = [
        PairMeasure::RotD00,
        PairMeasure::RotD50,
        PairMeasure::RotD100,
        PairMeasure::GmRotI50,
        PairMeasure::Gm,
    ];

    /// The name in `--measure` and in rotd.csv's columns: `rotd50`, `gmroti50`, `gm`.
    pub fn name(self) -> &'static str {
        match self {
            PairMeasure::RotD00 => "rotd00",
            PairMeasure::RotD50 => "rotd50",
            PairMeasure::RotD100 => "rotd100",
            PairMeasure::GmRotI50 => "gmroti50",
            PairMeasure::Gm => "gm",
        }
    }

    /// As engineers write it: RotD50, GMRotI50.
    pub fn label(self) -> &'static str {
        match self {
            PairMeasure::RotD00 => "RotD00",
            PairMeasure::RotD50 => "RotD50",
            PairMeasure::RotD100 => "RotD100",
            PairMeasure::GmRotI50 => "GMRotI50",
            PairMeasure::Gm => "GM",
        }
    }

    /// Whether rotd.csv has an SD column of its own for this measure.
    pub fn has_sd_column(self) -> bool {
        matches!(self, PairMeasure::RotD50 | PairMeasure::RotD100)
    }

    /// This measure's PSA in `row` (m/s²).
    pub fn psa_mps2(self, row: &RotdRow) -> f64 {
        match self {
            PairMeasure::RotD00 => row.rotd00_psa_mps2,
            PairMeasure::RotD50 => row.rotd50_psa_mps2,
            PairMeasure::RotD100 => row.rotd100_psa_mps2,
            PairMeasure::GmRotI50 => row.gmroti50_psa_mps2,
            PairMeasure::Gm => row.gm_psa_mps2,
        }
    }

    /// This measure's SD in `row` (m): the row's own for RotD50 and RotD100, else PSA/ω²
    /// (for each measure PSA = ω²·SD holds by definition: RotDnn and GMRotI50 are
    /// percentiles or geometric means of peak displacements, times ω², and the geometric
    /// mean of the components' PSA is ω² times that of their SD). 0 at T = 0, where PSA is
    /// the peak ground acceleration.
    pub fn sd_m(self, row: &RotdRow) -> f64 {
        match self {
            PairMeasure::RotD50 => row.rotd50_sd_m,
            PairMeasure::RotD100 => row.rotd100_sd_m,
            _ if row.period_s > 0.0 => {
                let w = omega(row.period_s);
                self.psa_mps2(row) / (w * w)
            }
            _ => 0.0,
        }
    }
}

impl std::fmt::Display for PairMeasure {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.name())
    }
}

impl std::str::FromStr for PairMeasure {
    type Err = String;
    fn from_str(s: &str) -> Result<Self, Self::Err> {
        let s = s.trim().to_ascii_lowercase();
        PairMeasure::ALL
            .into_iter()
            .find(|m| m.name() == s)
            .ok_or_else(|| {
                format!(
                    "unknown pair measure '{s}': rotd.csv offers rotd00, rotd50, rotd100, gmroti50 and gm"
                )
            })
    }
}

/// What a suite summarizes: records' own spectra (spectra.csv), or one measure of
/// horizontal pairs (rotd.csv), each pair counted once.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum SuiteOf {
    #[default]
    Records,
    Pairs(PairMeasure),
}

impl SuiteOf {
    /// What one member of the suite is called: "record", "pair".
    pub fn member(self) -> &'static str {
        match self {
            SuiteOf::Records => "record",
            SuiteOf::Pairs(_) => "pair",
        }
    }

    /// What the members of the suite are called: "records", "pairs".
    pub fn members(self) -> &'static str {
        match self {
            SuiteOf::Records => "records",
            SuiteOf::Pairs(_) => "pairs",
        }
    }

    /// The `suite.csv` `measure` of `m`: the column of the file summarized (`psa_g`,
    /// `sd_cm`; for pairs `rotd50_psa_g`, `rotd50_sd_cm`).
    pub fn column(self, m: Measure, unit: LengthUnit) -> String {
        match self {
            SuiteOf::Records => m.column(unit),
            SuiteOf::Pairs(p) => format!("{}_{}", p.name(), m.column(unit)),
        }
    }

    /// The measures a suite of this kind has rows for: every spectra.csv column for
    /// records; for pairs, PSA and, where rotd.csv has it, SD (SA and PSV are not in
    /// rotd.csv).
    pub fn measures(self) -> &'static [Measure] {
        match self {
            SuiteOf::Records => &Measure::ALL,
            SuiteOf::Pairs(p) if p.has_sd_column() => &[Measure::Sd, Measure::Psa],
            SuiteOf::Pairs(_) => &[Measure::Psa],
        }
    }
}

/// One row of `suite.csv`.
#[derive(Debug, Clone, PartialEq)]
pub struct SuiteRow {
    pub damping: f64,
    pub period_s: f64,
    pub measure: Measure,
    pub summary: Summary,
}

/// The statistics of a suite, in the table's length unit.
#[derive(Debug, Clone, PartialEq)]
pub struct SuiteStats {
    pub length_unit: LengthUnit,
    /// Records or a measure of pairs (names the `measure` column).
    pub of: SuiteOf,
    /// Damping in order of first appearance, then period ascending, then measure.
    pub rows: Vec<SuiteRow>,
}

impl SuiteStats {
    /// The rows of one damping and measure, period ascending.
    pub fn series(&self, damping: f64, measure: Measure) -> Vec<&SuiteRow> {
        self.rows
            .iter()
            .filter(|r| r.damping == damping && r.measure == measure)
            .collect()
    }

    /// The damping ratios, in row order.
    pub fn dampings(&self) -> Vec<f64> {
        let mut v: Vec<f64> = Vec::new();
        for r in &self.rows {
            if !v.contains(&r.damping) {
                v.push(r.damping);
            }
        }
        v
    }
}

/// Why suite statistics could not be made.
#[derive(Debug, thiserror::Error)]
pub enum SuiteError {
    #[error("the spectra file has no rows: nothing to summarize")]
    Empty,
    #[error(
        "record '{record}' has two rows for damping {damping}, period {period_s} s: each record may appear once per damping and period (are two files' rows concatenated?)"
    )]
    Duplicate {
        record: String,
        damping: f64,
        period_s: f64,
    },
    #[error(
        "record '{record}', damping {damping}, period {period_s} s: {column} is {value}, not a finite number >= 0"
    )]
    BadValue {
        record: String,
        damping: f64,
        period_s: f64,
        column: String,
        value: f64,
    },
    #[error(
        "record '{record}', damping {damping}, period {period_s} s: {column} is {value}, but SD gives {expected} ({column} must be {relation}); these are not quakespec spectra, or were edited"
    )]
    Inconsistent {
        record: String,
        damping: f64,
        period_s: f64,
        column: String,
        value: f64,
        expected: f64,
        relation: &'static str,
    },
}

/// Values a chunk of a [`Chunked`] store holds at the most (512 KB).
const CHUNK_MAX: usize = 1 << 16;
/// The first chunk's size; each next one doubles up to [`CHUNK_MAX`].
const CHUNK_MIN: usize = 1 << 10;

/// An append-only f64 store in chunks allocated at their final size, so it never holds
/// more than one partly filled chunk (≤ 512 KB) beyond its values, and never copies them
/// to grow (a `Vec` doubling would peak at three times the values).
#[derive(Debug, Default)]
struct Chunked {
    chunks: Vec<Vec<f64>>,
    len: usize,
}

impl Chunked {
    fn push(&mut self, x: f64) {
        match self.chunks.last_mut() {
            Some(c) if c.len() < c.capacity() => c.push(x),
            _ => {
                let size = self
                    .chunks
                    .last()
                    .map_or(CHUNK_MIN, |c| (2 * c.capacity()).min(CHUNK_MAX));
                let mut c = Vec::with_capacity(size);
                c.push(x);
                self.chunks.push(c);
            }
        }
        self.len += 1;
    }

    /// The values at `first`, `first + stride`, ... in order.
    fn strided(&self, first: usize, stride: usize) -> impl Iterator<Item = f64> + '_ {
        let (mut chunk, mut base, mut i) = (0, 0, first);
        std::iter::from_fn(move || {
            if i >= self.len {
                return None;
            }
            while i >= base + self.chunks[chunk].len() {
                base += self.chunks[chunk].len();
                chunk += 1;
            }
            let v = self.chunks[chunk][i - base];
            i += stride;
            Some(v)
        })
    }

    fn heap_bytes(&self) -> usize {
        self.chunks.iter().map(|c| c.capacity()).sum::<usize>() * 8
            + self.chunks.capacity() * std::mem::size_of::<Vec<f64>>()
    }
}

/// The records that share one sequence of (damping, period) points: their SD and SA
/// record after record, point after point.
#[derive(Debug)]
struct Grid {
    /// Group index of each point.
    groups: Vec<usize>,
    /// Per record, per point: sd_m, sa_mps2.
    values: Chunked,
}

/// Suite statistics accumulated a record at a time, as a run's batches finish, so a
/// suite never needs its spectra file read back.
///
/// It keeps SD (m) and SA (m/s²) of every record at every (damping, period) as f64 and
/// nothing else per value (no ids): PSV and PSA are SD times ω or ω² (a constant of the
/// period), so [`finish`](Self::finish) derives them exactly as the spectra were built.
/// Memory: 16 bytes per record per (damping, period), plus at most one partly filled
/// chunk (≤ 512 KB) per distinct period grid, plus the grid's key tables (a constant of
/// the grid); `finish` then holds one (damping, period)'s values at a time (two arrays of
/// 8 bytes per record) to sort them. Records are not remembered by id: give each once
/// (a record's points given twice in one call are refused; [`suite_statistics`] groups a
/// table's rows by record first, so a record appearing twice in a file is refused).
#[derive(Debug)]
pub struct SuiteAccumulator {
    length_unit: LengthUnit,
    /// Damping ratios in order of first appearance.
    dampings: Vec<f64>,
    /// (damping, period) of each group.
    keys: Vec<(f64, f64)>,
    group_of: HashMap<(u64, u64), usize>,
    grids: Vec<Grid>,
    /// The record a group last had a point of (duplicate check), by group.
    last_seen: Vec<usize>,
    n_records: usize,
    scratch: Vec<usize>,
}

impl SuiteAccumulator {
    /// Statistics will be in `length_unit` (SD, PSV) and g (SA, PSA).
    pub fn new(length_unit: LengthUnit) -> Self {
        SuiteAccumulator {
            length_unit,
            dampings: Vec::new(),
            keys: Vec::new(),
            group_of: HashMap::new(),
            grids: Vec::new(),
            last_seen: Vec::new(),
            n_records: 0,
            scratch: Vec::new(),
        }
    }

    /// How many records have been added.
    pub fn n_records(&self) -> usize {
        self.n_records
    }

    /// Add one record's spectra (any order, any periods and dampings). Refuses values that
    /// are not finite and >= 0, and a (damping, period) given twice; on an error the
    /// record is not added.
    pub fn add_record(&mut self, id: &str, points: &[SpectrumPoint]) -> Result<(), SuiteError> {
        let unit = self.length_unit;
        let bad = |p: &SpectrumPoint, column: String, value: f64| SuiteError::BadValue {
            record: id.to_string(),
            damping: p.damping,
            period_s: p.period_s,
            column,
            value,
        };
        let stamp = self.n_records + 1;
        let mut groups = std::mem::take(&mut self.scratch);
        groups.clear();
        for p in points {
            for (column, v) in [
                ("damping".to_string(), p.damping),
                ("period_s".to_string(), p.period_s),
                (Measure::Sd.column(unit), unit.from_m(p.sd_m)),
                (Measure::Sa.column(unit), p.sa_mps2 / G_MPS2),
            ] {
                if !(v.is_finite() && v >= 0.0) {
                    self.forget(groups);
                    return Err(bad(p, column, v));
                }
            }
            let g = self.group(p.damping, p.period_s);
            if self.last_seen[g] == stamp {
                self.forget(groups);
                return Err(SuiteError::Duplicate {
                    record: id.to_string(),
                    damping: p.damping,
                    period_s: p.period_s,
                });
            }
            self.last_seen[g] = stamp;
            groups.push(g);
        }
        if points.is_empty() {
            self.scratch = groups;
            return Ok(());
        }
        // Records of one run share a grid: try the last grid used first.
        let k = match self.grids.iter().rposition(|grid| grid.groups == groups) {
            Some(k) => k,
            None => {
                self.grids.push(Grid {
                    groups: groups.clone(),
                    values: Chunked::default(),
                });
                self.grids.len() - 1
            }
        };
        let values = &mut self.grids[k].values;
        for p in points {
            values.push(p.sd_m);
            values.push(p.sa_mps2);
        }
        self.scratch = groups;
        self.n_records = stamp;
        Ok(())
    }

    /// Undo the duplicate-check marks of a record refused part way (the next record gets
    /// the same mark).
    fn forget(&mut self, groups: Vec<usize>) {
        for &g in &groups {
            self.last_seen[g] = 0;
        }
        self.scratch = groups;
    }

    fn group(&mut self, damping: f64, period_s: f64) -> usize {
        let key = (damping.to_bits(), period_s.to_bits());
        if let Some(&g) = self.group_of.get(&key) {
            return g;
        }
        if !self.dampings.contains(&damping) {
            self.dampings.push(damping);
        }
        self.keys.push((damping, period_s));
        self.last_seen.push(0);
        self.group_of.insert(key, self.keys.len() - 1);
        self.keys.len() - 1
    }

    /// Bytes of heap the stored values take (for the memory bound; tests).
    pub fn value_bytes(&self) -> usize {
        self.grids.iter().map(|g| g.values.heap_bytes()).sum()
    }

    /// The statistics per damping (order of first appearance), period (ascending) and
    /// measure. A period that only some records have is summarized over those (its
    /// `count` says how many).
    pub fn finish(self) -> Result<SuiteStats, SuiteError> {
        if self.n_records == 0 {
            return Err(SuiteError::Empty);
        }
        let unit = self.length_unit;
        let mut order: Vec<usize> = (0..self.keys.len()).collect();
        let di = |d: f64| self.dampings.iter().position(|&x| x == d);
        order.sort_by(|&a, &b| {
            let ((da, ta), (db, tb)) = (self.keys[a], self.keys[b]);
            di(da).cmp(&di(db)).then(ta.total_cmp(&tb))
        });
        // Where each group sits in each grid's points.
        let at: Vec<Vec<Option<usize>>> = self
            .grids
            .iter()
            .map(|grid| {
                let mut v = vec![None; self.keys.len()];
                for (j, &g) in grid.groups.iter().enumerate() {
                    v[g] = Some(j);
                }
                v
            })
            .collect();
        let mut rows = Vec::with_capacity(order.len() * Measure::ALL.len());
        let (mut sd, mut sa) = (Vec::new(), Vec::new());
        for g in order {
            let (damping, period_s) = self.keys[g];
            sd.clear();
            sa.clear();
            for (grid, at) in self.grids.iter().zip(&at) {
                if let Some(j) = at[g] {
                    let stride = 2 * grid.groups.len();
                    sd.extend(grid.values.strided(2 * j, stride));
                    sa.extend(grid.values.strided(2 * j + 1, stride));
                }
            }
            if sd.is_empty() {
                continue;
            }
            for m in Measure::ALL {
                let values: Vec<f64> = sd
                    .iter()
                    .zip(&sa)
                    .map(|(&d, &a)| m.from_sd_sa(period_s, d, a, unit))
                    .collect();
                let summary = summarize(&values).expect("a group has at least one value");
                rows.push(SuiteRow {
                    damping,
                    period_s,
                    measure: m,
                    summary,
                });
            }
        }
        Ok(SuiteStats {
            length_unit: unit,
            of: SuiteOf::Records,
            rows,
        })
    }
}

/// Statistics over the records of `table`, per damping, period and measure, on the same
/// [`SuiteAccumulator`] a run feeds as it goes: the rows are grouped by record and each
/// record added once. Every value must be finite and >= 0, and PSV and PSA must be SD
/// times ω and ω² (as quakespec writes them: the statistics derive them from SD).
pub fn suite_statistics(table: &SpectraTable) -> Result<SuiteStats, SuiteError> {
    if table.rows.is_empty() {
        return Err(SuiteError::Empty);
    }
    let unit = table.length_unit;
    for r in &table.rows {
        let p = &r.point;
        for m in Measure::ALL {
            let v = m.value(p, unit);
            if !(v.is_finite() && v >= 0.0) {
                return Err(SuiteError::BadValue {
                    record: r.record.clone(),
                    damping: p.damping,
                    period_s: p.period_s,
                    column: m.column(unit),
                    value: v,
                });
            }
        }
        for (m, relation) in [(Measure::Psv, "ω·SD"), (Measure::Psa, "ω²·SD")] {
            let (v, want) = (
                m.value(p, unit),
                m.from_sd_sa(p.period_s, p.sd_m, p.sa_mps2, unit),
            );
            // Unit conversions on the way to the file and back cost a few ulps at most.
            if (v - want).abs() > 1e-9 * v.abs().max(want.abs()) {
                return Err(SuiteError::Inconsistent {
                    record: r.record.clone(),
                    damping: p.damping,
                    period_s: p.period_s,
                    column: m.column(unit),
                    value: v,
                    expected: want,
                    relation: if p.period_s == 0.0 {
                        "0 and SA at T = 0"
                    } else {
                        relation
                    },
                });
            }
        }
    }
    let mut acc = SuiteAccumulator::new(unit);
    for (id, idx) in table.rows_by_record() {
        let points: Vec<SpectrumPoint> = idx.iter().map(|&i| table.rows[i].point).collect();
        acc.add_record(id, &points)?;
    }
    let mut stats = acc.finish()?;
    // Damping in the file's order of first appearance (records first seen later may
    // bring a damping earlier rows had); the sort is stable, so periods and measures
    // keep their order.
    let dampings = table.dampings();
    stats
        .rows
        .sort_by_key(|r| dampings.iter().position(|&d| d == r.damping));
    Ok(stats)
}

/// [`suite_statistics`] of a table holding `of`'s spectra: for pairs, a table of one
/// measure, a "record" per pair (`output::rotd_csv::RotdTable::spectra_of`), summarized
/// the same way, with the rows of the measures rotd.csv has ([`SuiteOf::measures`]).
pub fn suite_statistics_of(table: &SpectraTable, of: SuiteOf) -> Result<SuiteStats, SuiteError> {
    let mut stats = suite_statistics(table)?;
    let keep = of.measures();
    stats.rows.retain(|r| keep.contains(&r.measure));
    stats.of = of;
    Ok(stats)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::spectra::SpectraRow;

    fn close(a: f64, b: f64, tol: f64) -> bool {
        (a - b).abs() <= tol * b.abs().max(1.0)
    }

    #[test]
    fn type7_percentiles_match_numpy() {
        // numpy.percentile([1, 2, 3, 4, 5], [16, 50, 84]) = [1.64, 3.0, 4.36]:
        // h = 4·0.16 = 0.64 → 1 + 0.64·(2 − 1); h = 4·0.84 = 3.36 → 4 + 0.36·(5 − 4).
        let s = summarize(&[5.0, 1.0, 4.0, 2.0, 3.0]).unwrap();
        assert!(close(s.p16, 1.64, 1e-15), "{}", s.p16);
        assert_eq!(s.p50, 3.0);
        assert!(close(s.p84, 4.36, 1e-15), "{}", s.p84);
        // Even count: numpy.percentile([10, 20, 30, 40], 50) = 25 (h = 1.5).
        assert_eq!(percentile_type7(&[10.0, 20.0, 30.0, 40.0], 0.5), 25.0);
        // Ends are the order statistics themselves; one value is every percentile.
        assert_eq!(percentile_type7(&[1.0, 9.0], 0.0), 1.0);
        assert_eq!(percentile_type7(&[1.0, 9.0], 1.0), 9.0);
        assert_eq!(percentile_type7(&[7.0], 0.84), 7.0);
    }

    #[test]
    fn lognormal_style_suite_has_known_geomean_and_sigma() {
        // Values g·e^{-s}, g, g·e^{+s}: mean ln = ln g, so geomean = g exactly (to
        // rounding); sample variance of ln = (s² + 0 + s²)/(3 − 1) = s², so sigma_ln = s.
        let (g, s) = (0.4_f64, 0.6_f64);
        let v = [g * (-s).exp(), g, g * s.exp()];
        let q = summarize(&v).unwrap();
        assert!(close(q.geomean.unwrap(), g, 1e-14));
        assert!(close(q.sigma_ln.unwrap(), s, 1e-14));
        // Arithmetic mean = g·(1 + 2 cosh s)/3 > geomean.
        assert!(close(q.mean, g * (1.0 + 2.0 * s.cosh()) / 3.0, 1e-14));
        assert_eq!(q.min, v[0]);
        assert_eq!(q.max, v[2]);
        assert_eq!(q.p50, g);
        assert_eq!(q.count, 3);
    }

    #[test]
    fn zero_values_leave_ln_statistics_empty() {
        let q = summarize(&[0.0, 1.0, 2.0]).unwrap();
        assert_eq!(q.geomean, None);
        assert_eq!(q.sigma_ln, None);
        assert_eq!(q.mean, 1.0);
        let one = summarize(&[2.0]).unwrap();
        assert_eq!(one.geomean, Some(2.0));
        assert_eq!(one.sigma_ln, None, "n − 1 = 0: sample sigma undefined");
        assert!(summarize(&[]).is_none());
    }

    fn point(t: f64, d: f64, psa_g: f64) -> SpectrumPoint {
        SpectrumPoint::from_psa_g(t, d, psa_g)
    }

    fn table(records: &[(&str, Vec<SpectrumPoint>)]) -> SpectraTable {
        SpectraTable {
            length_unit: LengthUnit::Cm,
            rows: records
                .iter()
                .flat_map(|(id, pts)| {
                    pts.iter().map(|p| SpectraRow {
                        record: id.to_string(),
                        point: *p,
                    })
                })
                .collect(),
        }
    }

    #[test]
    fn suite_statistics_group_by_damping_and_period() {
        // Three records at periods 0 (PGA), 0.5 and 1.0 s, two dampings; PSA at 1.0 s,
        // 5 %, is 0.1, 0.2, 0.4: geomean = (0.1·0.2·0.4)^(1/3) = 0.2, sigma_ln = ln 2
        // (ln values ln0.2 − ln2, ln0.2, ln0.2 + ln2).
        let rec = |k: f64| {
            let mut v = Vec::new();
            for d in [0.05, 0.02] {
                for t in [1.0, 0.0, 0.5] {
                    v.push(point(t, d, k * if t == 1.0 { 1.0 } else { 2.0 }));
                }
            }
            v
        };
        let t = table(&[("a", rec(0.1)), ("b", rec(0.2)), ("c", rec(0.4))]);
        let s = suite_statistics(&t).unwrap();
        assert_eq!(s.rows.len(), 2 * 3 * 4);
        // Damping in file order (0.05 first), periods ascending.
        assert_eq!(s.rows[0].damping, 0.05);
        assert_eq!(s.rows[0].period_s, 0.0);
        assert_eq!(s.rows[4].period_s, 0.5);
        let psa = s.series(0.05, Measure::Psa);
        let at1 = psa.iter().find(|r| r.period_s == 1.0).unwrap().summary;
        assert!(close(at1.geomean.unwrap(), 0.2, 1e-14));
        assert!(close(at1.sigma_ln.unwrap(), 2f64.ln(), 1e-13));
        assert_eq!(at1.count, 3);
        // SD at T = 0 is 0: ln statistics empty in the CSV.
        let sd0 = s.series(0.05, Measure::Sd)[0];
        assert_eq!(sd0.period_s, 0.0);
        assert_eq!(sd0.summary.geomean, None);
        assert_eq!(sd0.summary.count, 3);
        assert_eq!(sd0.summary.mean, 0.0);
    }

    #[test]
    fn duplicate_rows_and_bad_values_are_refused() {
        let p = point(1.0, 0.05, 0.3);
        let t = table(&[("a", vec![p]), ("a", vec![p])]);
        let e = suite_statistics(&t).unwrap_err().to_string();
        assert!(e.contains("'a'") && e.contains("two rows"), "{e}");
        let mut bad = p;
        bad.psa_mps2 = f64::NAN;
        let e = suite_statistics(&table(&[("x", vec![bad])]))
            .unwrap_err()
            .to_string();
        assert!(e.contains("psa_g") && e.contains("'x'"), "{e}");
        assert!(matches!(
            suite_statistics(&table(&[])),
            Err(SuiteError::Empty)
        ));
    }

    /// The summary of `measure` at 5 % and `period_s`.
    fn at(s: &SuiteStats, measure: Measure, period_s: f64) -> Summary {
        s.series(0.05, measure)
            .into_iter()
            .find(|r| r.period_s == period_s)
            .unwrap()
            .summary
    }

    /// A synthetic record: a decaying sine sweep, different per `k`.
    fn record(k: usize) -> crate::record::Record {
        let dt_s = 0.01;
        let accel_mps2 = (0..1500)
            .map(|i| {
                let t = i as f64 * dt_s;
                let f = 0.5 + 0.3 * k as f64 + 2.0 * t / 15.0;
                (1.0 + k as f64) * (-0.2 * t).exp() * (2.0 * std::f64::consts::PI * f * t).sin()
            })
            .collect();
        crate::record::Record {
            id: format!("r{k}"),
            source: format!("r{k}.csv").into(),
            format: crate::record::Format::Text2,
            component: None,
            dt_s,
            accel_mps2,
            meta: crate::record::RecordMeta::default(),
        }
    }

    /// Computed spectra fed to the accumulator as a run does, against `suite` on the
    /// spectra.csv written from them and read back: equal to 1e-12 (relative), in metres
    /// and in inches. In metres the file round-trips SD exactly, so PSV and PSA are
    /// rebuilt from the same bits and only SA, PSA (g → m/s² → g on reading) can move, by
    /// an ulp; 1e-12 leaves room for that and nothing else.
    #[test]
    fn accumulator_on_computed_spectra_equals_suite_on_the_written_file() {
        use crate::grid::OscillatorGrid;
        use crate::response::{Method, ResponseOptions, Substeps, reference};
        let grid =
            OscillatorGrid::new(vec![0.0, 0.05, 0.1, 0.3, 1.0, 3.0], vec![0.02, 0.05]).unwrap();
        let opts = ResponseOptions {
            method: Method::Exact,
            tail_s: 0.0,
            substeps: Substeps::Auto,
            peaks: crate::response::PeakMode::Samples,
        };
        let records: Vec<_> = (0..7).map(record).collect();
        let spectra: Vec<Vec<SpectrumPoint>> = records
            .iter()
            .map(|r| crate::spectra::from_peaks(&grid, &reference::record_peaks(r, &grid, &opts)))
            .collect();
        for unit in [LengthUnit::M, LengthUnit::In] {
            let mut acc = SuiteAccumulator::new(unit);
            for (r, pts) in records.iter().zip(&spectra) {
                acc.add_record(&r.id, pts).unwrap();
            }
            let direct = acc.finish().unwrap();
            let dir = tempfile::tempdir().unwrap();
            let path = dir.path().join("spectra.csv");
            let mut w = crate::output::SpectraCsvWriter::create(&path, unit).unwrap();
            for (r, pts) in records.iter().zip(&spectra) {
                w.write_record(&r.id, pts).unwrap();
            }
            w.finish().unwrap();
            let table = crate::output::spectra_csv::read(&path).unwrap();
            let via_file = suite_statistics(&table).unwrap();
            assert_eq!(direct.rows.len(), 2 * 6 * 4);
            assert_eq!(direct.rows.len(), via_file.rows.len());
            let near = |a: f64, b: f64| (a - b).abs() <= 1e-12 * a.abs().max(b.abs());
            for (a, b) in direct.rows.iter().zip(&via_file.rows) {
                assert_eq!(
                    (a.damping, a.period_s, a.measure),
                    (b.damping, b.period_s, b.measure)
                );
                let (x, y) = (&a.summary, &b.summary);
                assert_eq!(x.count, 7);
                assert_eq!(x.count, y.count);
                for (u, v) in [
                    (x.mean, y.mean),
                    (x.min, y.min),
                    (x.p16, y.p16),
                    (x.p50, y.p50),
                    (x.p84, y.p84),
                    (x.max, y.max),
                ] {
                    assert!(near(u, v), "{unit} {a:?}: {u} vs {v}");
                }
                assert_eq!(x.geomean.is_some(), y.geomean.is_some());
                if let (Some(u), Some(v)) = (x.geomean, y.geomean) {
                    assert!(near(u, v), "{a:?}");
                }
                if let (Some(u), Some(v)) = (x.sigma_ln, y.sigma_ln) {
                    // σ_ln is a difference of logs: absolute, not relative, rounding.
                    assert!((u - v).abs() <= 1e-12, "{a:?}: {u} vs {v}");
                }
            }
            // PSA at 1 s, 5 %: the mean of the records' own PSA, in g.
            let psa = at(&direct, Measure::Psa, 1.0);
            let k = grid
                .oscillators()
                .position(|o| o.period_s == 1.0 && o.damping == 0.05)
                .unwrap();
            let mean = spectra.iter().map(|s| s[k].psa_mps2 / G_MPS2).sum::<f64>() / 7.0;
            assert!(near(psa.mean, mean), "{} vs {mean}", psa.mean);
        }
    }

    #[test]
    fn records_on_other_grids_and_memory_bound() {
        // 3000 records of 40 points, one of them on a grid without T = 2 s: counts say so,
        // and the values take 16 bytes a point plus less than one chunk per grid.
        let mut acc = SuiteAccumulator::new(LengthUnit::M);
        let periods: Vec<f64> = (1..=40).map(|i| i as f64 * 0.05).collect();
        for k in 0..3000 {
            let pts: Vec<SpectrumPoint> = periods
                .iter()
                .filter(|&&t| k != 7 || t != 2.0)
                .map(|&t| point(t, 0.05, 0.1 + k as f64 * 1e-4))
                .collect();
            acc.add_record(&format!("r{k}"), &pts).unwrap();
        }
        let values = 3000 * 40 * 2 - 2;
        let bound = values * 8 + 2 * (CHUNK_MAX * 8 + 1024);
        assert!(
            acc.value_bytes() <= bound,
            "{} > {bound}",
            acc.value_bytes()
        );
        assert!(acc.value_bytes() >= values * 8);
        let s = acc.finish().unwrap();
        assert_eq!(at(&s, Measure::Sa, 2.0).count, 2999);
        assert_eq!(at(&s, Measure::Sa, 1.0).count, 3000);
        // SA of record k is 0.1 + k·1e-4 g: the mean over k = 0..2999 is 0.1 + 0.14995.
        let sa1 = at(&s, Measure::Sa, 1.0);
        assert!(close(sa1.mean, 0.1 + 1499.5e-4, 1e-13), "{}", sa1.mean);
        assert!(close(sa1.max, 0.1 + 2999e-4, 1e-15));
    }

    #[test]
    fn a_refused_record_leaves_no_trace() {
        let mut acc = SuiteAccumulator::new(LengthUnit::M);
        let a = point(1.0, 0.05, 0.3);
        let b = point(2.0, 0.05, 0.3);
        let e = acc.add_record("twice", &[a, b, a]).unwrap_err().to_string();
        assert!(e.contains("'twice'") && e.contains("two rows"), "{e}");
        // The next record may have the same points: the marks of the refused one are gone.
        acc.add_record("ok", &[a, b]).unwrap();
        let mut nan = b;
        nan.sd_m = f64::NAN;
        let e = acc.add_record("nan", &[a, nan]).unwrap_err().to_string();
        assert!(e.contains("sd_m") && e.contains("'nan'"), "{e}");
        let s = acc.finish().unwrap();
        assert!(s.rows.iter().all(|r| r.summary.count == 1));
        assert!(matches!(
            SuiteAccumulator::new(LengthUnit::M).finish(),
            Err(SuiteError::Empty)
        ));
    }

    #[test]
    fn pair_measures_parse_and_name_rotd_csv_columns() {
        assert_eq!(" RotD100 ".parse::<PairMeasure>(), Ok(PairMeasure::RotD100));
        assert_eq!("GMRotI50".parse::<PairMeasure>(), Ok(PairMeasure::GmRotI50));
        let e = "rotd84".parse::<PairMeasure>().unwrap_err();
        assert!(e.contains("'rotd84'") && e.contains("gmroti50"), "{e}");
        for m in PairMeasure::ALL {
            assert_eq!(m.name().parse::<PairMeasure>(), Ok(m));
        }
        // Every column a suite of pairs names is one of rotd.csv's.
        let cols = crate::output::rotd_csv::columns(LengthUnit::Ft);
        for m in PairMeasure::ALL {
            let of = SuiteOf::Pairs(m);
            for &q in of.measures() {
                let c = of.column(q, LengthUnit::Ft);
                assert!(cols.contains(&c), "{m}: {c}");
            }
        }
        assert_eq!(SuiteOf::Records.measures(), Measure::ALL);
    }

    #[test]
    fn pseudo_spectra_that_do_not_follow_sd_are_refused() {
        let mut p = point(1.0, 0.05, 0.3);
        p.psa_mps2 *= 1.01;
        let e = suite_statistics(&table(&[("edited", vec![p])]))
            .unwrap_err()
            .to_string();
        assert!(
            e.contains("psa_g") && e.contains("'edited'") && e.contains("ω²·SD"),
            "{e}"
        );
    }
}
