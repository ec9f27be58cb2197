//! Inelastic spectra over records × periods × dampings: serially (the reference, one
//! thread, one oscillator at a time through [`super::spectrum::oscillator_spectra`]) or on
//! rayon's pool, where the exact-branch method runs the oscillators of a task side by side
//! ([`super::lockstep`]). Both run the same f64 integrator on the same numbers, so they
//! agree bit for bit (tested).

use rayon::prelude::*;

use super::InelasticError;
use super::lockstep::{LANES, record_spectra};
use super::spectrum::{OscillatorSpectra, SpectrumOptions, oscillator_spectra};
use crate::grid::OscillatorGrid;
use crate::record::Record;
use crate::response::Method;

/// Which way the oscillators are spread.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Parallelism {
    /// One thread, in order (the reference).
    Serial,
    /// rayon's pool: the exact-branch method side by side ([`super::lockstep`]), one task
    /// per (record, run of oscillators); Newmark one task per (record, oscillator).
    Rayon,
}

/// Every oscillator's spectra of one record, in the grid's order (periods outer,
/// dampings inner, as [`OscillatorGrid::oscillators`] walks it).
#[derive(Debug, Clone, PartialEq)]
pub struct RecordSpectra {
    pub record_id: String,
    pub oscillators: Vec<OscillatorSpectra>,
}

impl RecordSpectra {
    /// System-steps run for this record (one strength of one oscillator advanced one
    /// record step).
    pub fn system_steps(&self) -> u64 {
        self.oscillators.iter().map(|o| o.system_steps).sum()
    }
}

/// Inelastic spectra of every record at every oscillator of `grid`.
pub fn compute(
    records: &[Record],
    grid: &OscillatorGrid,
    opts: &SpectrumOptions,
    parallelism: Parallelism,
) -> Result<Vec<RecordSpectra>, InelasticError> {
    opts.validate()?;
    SpectrumOptions::check_grid(grid)?;
    let oscs: Vec<_> = grid.oscillators().collect();
    let flat: Vec<OscillatorSpectra> = match (parallelism, opts.method) {
        (Parallelism::Serial, _) | (Parallelism::Rayon, Method::NewmarkAverage) => {
            let tasks: Vec<(usize, usize)> = (0..records.len())
                .flat_map(|r| (0..oscs.len()).map(move |o| (r, o)))
                .collect();
            let run = |&(r, o): &(usize, usize)| {
                let rec = &records[r];
                oscillator_spectra(
                    oscs[o].period_s,
                    oscs[o].damping,
                    rec.dt_s,
                    &rec.accel_mps2,
                    opts,
                )
            };
            if parallelism == Parallelism::Serial {
                tasks.iter().map(run).collect()
            } else {
                // Tasks differ a lot in cost (strong yielding splits many steps): one per
                // task lets the pool balance them.
                tasks.par_iter().with_max_len(1).map(run).collect()
            }
        }
        (Parallelism::Rayon, _) => {
            // (record, a run of oscillators) per task, the oscillators side by side, as
            // many as a group's lanes: fewer would leave lanes empty in the scan's rounds.
            let per_task = LANES;
            let n_osc = oscs.len();
            let tasks: Vec<(usize, std::ops::Range<usize>)> = (0..records.len())
                .flat_map(|r| {
                    (0..n_osc)
                        .step_by(per_task)
                        .map(move |o| (r, o..(o + per_task).min(n_osc)))
                })
                .collect();
            let parts: Vec<Vec<OscillatorSpectra>> = tasks
                .par_iter()
                .with_max_len(1)
                .map(|(r, range)| {
                    let rec = &records[*r];
                    record_spectra(&oscs[range.clone()], rec.dt_s, &rec.accel_mps2, opts)
                })
                .collect();
            parts.into_iter().flatten().collect()
        }
    };
    let mut it = flat.into_iter();
    Ok(records
        .iter()
        .map(|rec| RecordSpectra {
            record_id: rec.id.clone(),
            oscillators: it.by_ref().take(oscs.len()).collect(),
        })
        .collect())
}
