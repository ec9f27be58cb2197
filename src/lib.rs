//! quakespec: earthquake response spectra for many ground-motion records at once.
//!
//! The stages, as data flows: [`record`] (files -> validated `Record` in SI units) ->
//! [`grid`] (periods x damping ratios) -> [`response`] (peak oscillator responses, on a
//! backend) -> [`spectra`] (SD, SV, SA, PSV, PSA) -> [`output`] (files), [`plot`]; then
//! [`stats`] (suite statistics), [`design`] (code design spectra) and [`scale`]. [`pairs`]
//! decides which records are horizontal pairs, for rotated spectra. [`structure`] reads
//! structures and finds their modes.

pub mod bench;
pub mod design;
pub mod grid;
pub mod inelastic;
pub mod output;
pub mod pairs;
pub mod plot;
pub mod record;
pub mod response;
pub mod run;
pub mod scale;
pub mod spectra;
pub mod stats;
pub mod structure;
pub mod units;
