//! Inelastic spectra over records × periods × dampings: serially (the reference, one
//! thread) or on rayon's pool, one task per (record, oscillator), each running the
//! strength scan, the bisections and the constant-strength runs of [`super::spectrum`].
//! Both run the same f64 integrators, so they agree bit for bit; the pool only spreads
//! the oscillators over the cores.

use rayon::prelude::*;

use super::InelasticError;
use super::spectrum::{OscillatorSpectra, SpectrumOptions, oscillator_spectra};
use crate::grid::OscillatorGrid;
use crate::record::Record;

/// Which way the oscillators are spread.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Parallelism {
    /// One thread, in order (the reference).
    Serial,
    /// rayon's pool, one task per (record, oscillator).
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
    for osc in grid.oscillators() {
        if osc.period_s.is_nan() || osc.period_s <= 0.0 {
            return Err(InelasticError::Period(osc.period_s));
        }
        if !(0.0..1.0).contains(&osc.damping) {
            return Err(InelasticError::Damping(osc.damping));
        }
    }
    let oscs: Vec<_> = grid.oscillators().collect();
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
    let flat: Vec<OscillatorSpectra> = match parallelism {
        Parallelism::Serial => tasks.iter().map(run).collect(),
        // Tasks differ a lot in cost (strong yielding splits many steps): one per task
        // lets the pool balance them.
        Parallelism::Rayon => tasks.par_iter().with_max_len(1).map(run).collect(),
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
