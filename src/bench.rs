//! The fixed synthetic workload that `quakespec bench` and the criterion benches measure,
//! so every figure in the README divides the same oscillator-steps.

use std::time::Instant;

use crate::grid::{NGA_WEST2_PERIODS_S, OscillatorGrid};
use crate::record::{Format, Record, RecordMeta};
use crate::response::{self, Backend, ResponseError, ResponseOptions};

/// The standard workload's size: 100 records × 8000 samples × 111 periods × 3 dampings.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Workload {
    pub records: usize,
    pub samples: usize,
    pub dt_s: f64,
}

impl Default for Workload {
    fn default() -> Self {
        Workload {
            records: 100,
            samples: 8000,
            dt_s: 0.01,
        }
    }
}

/// Dampings of the standard workload.
pub const BENCH_DAMPINGS: [f64; 3] = [0.02, 0.05, 0.1];

impl Workload {
    /// Deterministic broadband records: enveloped sums of incommensurate sines whose phases
    /// differ per record (content does not change the cost of the recurrence, only the
    /// count of oscillator-steps does).
    pub fn records(&self) -> Vec<Record> {
        (0..self.records)
            .map(|i| {
                let phase = i as f64 * 0.618;
                let accel_mps2 = (0..self.samples)
                    .map(|k| {
                        let t = k as f64 * self.dt_s;
                        let env = (t / 3.0).min(1.0) * (-(t / 30.0)).exp();
                        env * (2.0 * (6.3 * t + phase).sin()
                            + 1.1 * (17.9 * t + 2.0 * phase).sin()
                            + 0.5 * (47.0 * t).sin())
                    })
                    .collect();
                Record {
                    id: format!("bench{i:04}"),
                    source: "synthetic".into(),
                    format: Format::Text1,
                    component: None,
                    dt_s: self.dt_s,
                    accel_mps2,
                    meta: RecordMeta::default(),
                }
            })
            .collect()
    }

    pub fn grid(&self) -> OscillatorGrid {
        OscillatorGrid::new(NGA_WEST2_PERIODS_S.to_vec(), BENCH_DAMPINGS.to_vec())
            .expect("static grid is valid")
    }
}

/// One measured figure.
#[derive(Debug, Clone, PartialEq)]
pub struct Figure {
    pub label: String,
    pub oscillator_steps: u64,
    pub seconds: f64,
}

impl Figure {
    pub fn steps_per_s(&self) -> f64 {
        self.oscillator_steps as f64 / self.seconds
    }
}

/// Time `backend` on the records: the best of `repeats` runs (the least disturbed by
/// other load on a shared machine).
pub fn time_backend(
    label: &str,
    backend: &dyn Backend,
    records: &[Record],
    grid: &OscillatorGrid,
    repeats: usize,
) -> Result<Figure, ResponseError> {
    let opts = ResponseOptions::default();
    let steps = response::oscillator_steps(records, grid, 0.0);
    let mut best = f64::INFINITY;
    for _ in 0..repeats.max(1) {
        let t = Instant::now();
        let out = backend.compute(records, grid, &opts)?;
        best = best.min(t.elapsed().as_secs_f64());
        std::hint::black_box(out);
    }
    Ok(Figure {
        label: label.to_string(),
        oscillator_steps: steps,
        seconds: best,
    })
}

/// The serial reference as a backend, for measuring it side by side with the others.
#[derive(Debug, Clone, Default)]
pub struct ReferenceBackend;

impl Backend for ReferenceBackend {
    fn describe(&self) -> String {
        "reference (f64, serial, one thread)".into()
    }

    fn compute(
        &self,
        records: &[Record],
        grid: &OscillatorGrid,
        opts: &ResponseOptions,
    ) -> Result<Vec<Result<response::RecordPeaks, ResponseError>>, ResponseError> {
        Ok(records
            .iter()
            .map(|r| Ok(response::reference::record_peaks(r, grid, opts)))
            .collect())
    }
}
