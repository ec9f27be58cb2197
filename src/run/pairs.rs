//! The horizontal pairs of a run: records offered as they are computed, pairs formed as
//! their second component arrives ([`Pairer`]), integrated a batch at a time on the pair
//! backend, their measures written to rotd.csv and pairs.csv in the order the pairs
//! completed, and their plots beside the records'.

use std::collections::HashMap;

use rayon::prelude::*;

use super::manifest::WrittenPair;
use super::rows::RecordRows;
use crate::grid::OscillatorGrid;
use crate::output::pair_plot_files::PairPlotFiles;
use crate::output::pairs_csv::PairsCsvWriter;
use crate::output::rotd_csv::RotdCsvWriter;
use crate::output::{OutputError, RecordsCsvWriter, RunLayout};
use crate::pairs::{PairError, PairSpec, Pairer, ReadyPair, Unpaired};
use crate::plot::PlotOptions;
use crate::plot::pairs::{PairLabel, pair_plots};
use crate::record::{Orientation, Record};
use crate::response::pairs::{Angles, PairBackend, PairInput, PairPeaks, pair_oscillator_steps};
use crate::response::pipeline::compute_pairs_isolated;
use crate::response::{ResponseError, ResponseOptions};
use crate::spectra::SpectrumPoint;
use crate::spectra::rotd::{self, PairMeasures};
use crate::units::LengthUnit;

use super::RunError;

/// `--pairs`, `--angles`, `--gmroti-tmax`.
#[derive(Debug, Clone, PartialEq)]
pub struct PairsConfig {
    pub spec: PairSpec,
    pub angles: Angles,
    pub gmroti_tmax_s: f64,
}

impl Default for PairsConfig {
    fn default() -> Self {
        PairsConfig {
            spec: PairSpec::Auto,
            angles: Angles::default(),
            gmroti_tmax_s: 10.0,
        }
    }
}

impl PairsConfig {
    /// Whether the run pairs records at all.
    pub fn enabled(&self) -> bool {
        self.spec != PairSpec::None
    }
}

/// A place in rotd.csv's order: a pair this run computes, or one carried over.
pub(super) enum PairSlot {
    /// Boxed: a pair holds both records, far more than a carried pair's ids.
    Computed {
        pair: Box<ReadyPair>,
        input: usize,
    },
    Carried(WrittenPair),
}

/// What a run did with pairs, for the summary.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct PairsReport {
    /// Pairs computed by this run.
    pub computed: usize,
    /// Pairs carried over from the interrupted run.
    pub carried_over: usize,
    /// Pairs that could not be formed or computed (in problems.csv).
    pub failed: usize,
    /// Records never paired, with the reason.
    pub unpaired: Vec<Unpaired>,
    /// Pair-oscillator-steps integrated (both components of one oscillator, one step).
    pub pair_oscillator_steps: u64,
}

/// The pairs being formed and written.
pub(super) struct PairStage {
    pairer: Pairer,
    rotd: RotdCsvWriter,
    pairs: PairsCsvWriter,
    /// Whether the pairs come from a pairs file (which can name records of unknown
    /// orientation).
    named_pairs: bool,
    /// Component spectra of records waiting for their partner (for the pair plots).
    points: HashMap<String, Vec<SpectrumPoint>>,
    /// This batch's pairs in completion order.
    slots: Vec<PairSlot>,
    pub(super) written: Vec<WrittenPair>,
    pub(super) report: PairsReport,
}

/// A pair that could not be formed or computed: its message (both files named) and the
/// source problems.csv files it under.
pub(super) struct PairFailure {
    pub source: String,
    pub message: String,
}

impl PairStage {
    pub fn create(
        cfg: &PairsConfig,
        layout: &RunLayout,
        unit: LengthUnit,
    ) -> Result<Self, RunError> {
        let pairer = Pairer::new(&cfg.spec).map_err(RunError::Pairs)?;
        Ok(PairStage {
            pairer,
            named_pairs: matches!(cfg.spec, PairSpec::File(_)),
            rotd: RotdCsvWriter::create(&layout.rotd_csv(), unit)?,
            pairs: PairsCsvWriter::create(&layout.pairs_csv(), unit)?,
            points: HashMap::new(),
            slots: Vec::new(),
            written: Vec::new(),
            report: PairsReport::default(),
        })
    }

    /// Offer record `r` of input `input`, computed with spectrum `points`; pairs it
    /// completes join this batch. Returns the pairs that could not be formed.
    pub fn offer(
        &mut self,
        r: &Record,
        input: usize,
        points: Option<&[SpectrumPoint]>,
    ) -> Vec<PairFailure> {
        let mut failures = Vec::new();
        // Kept while the record may still find its partner: `auto` pairs horizontals only;
        // a pairs file can name a record of unknown orientation too.
        let may_pair = match r.meta.orientation {
            Orientation::Horizontal { .. } => true,
            Orientation::Unknown => self.named_pairs,
            Orientation::Vertical => false,
        };
        if let Some(p) = points
            && may_pair
        {
            self.points.insert(r.id.clone(), p.to_vec());
        }
        for res in self.pairer.push(r) {
            match res {
                Ok(pair) => self.slots.push(PairSlot::Computed {
                    pair: Box::new(pair),
                    input,
                }),
                Err(e) => failures.push(failure(&e, r)),
            }
        }
        failures
    }

    /// Whether record `id` still waits for its partner ([`Pairer::holds`]).
    pub fn holds(&self, id: &str) -> bool {
        self.pairer.holds(id)
    }

    /// A pair the interrupted run finished, at this point of the order.
    pub fn carry(&mut self, p: WrittenPair) {
        self.slots.push(PairSlot::Carried(p));
    }

    /// Integrate this batch's pairs, write their rows (carried ones copied) in completion
    /// order, and their plots; name each pair in records.csv.
    #[allow(clippy::too_many_arguments)]
    pub fn write_batch(
        &mut self,
        backend: &dyn PairBackend,
        grid: &OscillatorGrid,
        response: &ResponseOptions,
        cfg: &PairsConfig,
        layout: &RunLayout,
        plots: &PlotOptions,
        records: &mut RecordsCsvWriter,
        carried: Option<&mut (RecordRows, RecordRows)>,
    ) -> Result<Vec<PairFailure>, RunError> {
        let slots = std::mem::take(&mut self.slots);
        let computed: Vec<&ReadyPair> = slots
            .iter()
            .filter_map(|s| match s {
                PairSlot::Computed { pair, .. } => Some(pair.as_ref()),
                PairSlot::Carried(_) => None,
            })
            .collect();
        let inputs: Vec<_> = computed.iter().map(|p| p.input()).collect();
        let peaks: Vec<Result<PairPeaks, ResponseError>> = if inputs.is_empty() {
            Vec::new()
        } else {
            match compute_pairs_isolated(backend, &inputs, grid, response, cfg.angles) {
                Ok(r) => r,
                Err(e) => inputs.iter().map(|_| Err(e.clone())).collect(),
            }
        };
        let points = &self.points;
        let measure_and_plot = |input: &PairInput,
                                peaks: Result<PairPeaks, ResponseError>,
                                pair: &ReadyPair|
         -> Result<PairMeasures, String> {
            let peaks = peaks.map_err(|e| e.to_string())?;
            let m = rotd::measures(input, grid, cfg.angles, &peaks, cfg.gmroti_tmax_s)
                .map_err(|e| e.to_string())?;
            let (Some(p1), Some(p2)) = (points.get(&pair.h1.id), points.get(&pair.h2.id)) else {
                return Ok(m);
            };
            let label = PairLabel {
                pair: pair.id.clone(),
                h1: pair.h1.id.clone(),
                h2: pair.h2.id.clone(),
                event: pair.h1.meta.event.clone(),
                station: pair.h1.meta.station.clone(),
            };
            if let Some(images) =
                pair_plots(&label, &m.rows, p1, p2, plots).map_err(|e| e.to_string())?
            {
                PairPlotFiles(&images)
                    .write(layout, &pair.id)
                    .map_err(|e| e.to_string())?;
            }
            Ok(m)
        };
        // Measures and plots in parallel; rows written in order below.
        let done: Vec<(Result<PairMeasures, String>, u64)> = inputs
            .par_iter()
            .zip(peaks)
            .zip(&computed)
            .map(|((input, peaks), pair)| {
                let steps =
                    pair_oscillator_steps(std::slice::from_ref(input), grid, response.tail_s);
                (measure_and_plot(input, peaks, pair), steps)
            })
            .collect();

        let mut failures = Vec::new();
        let mut done = done.into_iter();
        let mut carried = carried;
        for slot in slots {
            match slot {
                PairSlot::Computed { pair, input } => {
                    let (result, steps) = done.next().expect("a result per computed pair");
                    for id in [&pair.h1.id, &pair.h2.id] {
                        self.points.remove(id);
                    }
                    match result {
                        Ok(m) => {
                            let (id, h1, h2) = (&pair.id, &pair.h1.id, &pair.h2.id);
                            self.rotd.write_pair(id, h1, h2, &m.rows)?;
                            self.pairs.write_pair(id, h1, h2, &m.summaries)?;
                            records.set_pair(&pair.h1.id, &pair.id);
                            records.set_pair(&pair.h2.id, &pair.id);
                            self.report.computed += 1;
                            self.report.pair_oscillator_steps += steps;
                            self.written.push(WrittenPair {
                                id: pair.id.clone(),
                                h1: pair.h1.id.clone(),
                                h2: pair.h2.id.clone(),
                                input,
                            });
                        }
                        Err(message) => failures.push(PairFailure {
                            source: pair.h1.source.display().to_string(),
                            message: format!(
                                "pair {} ({} and {}): {message}",
                                pair.id,
                                pair.h1.source.display(),
                                pair.h2.source.display()
                            ),
                        }),
                    }
                }
                PairSlot::Carried(p) => {
                    let (rotd_in, pairs_in) = carried
                        .as_deref_mut()
                        .expect("a carried pair comes from a resumed run");
                    self.rotd.write_raw(&rotd_in.take(&p.id)?)?;
                    self.pairs.write_raw(&pairs_in.take(&p.id)?)?;
                    self.report.carried_over += 1;
                    self.written.push(p);
                }
            }
        }
        self.report.failed += failures.len();
        Ok(failures)
    }

    /// Commit rotd.csv and pairs.csv; the records never paired go into the report.
    pub fn finish(mut self) -> Result<(Vec<WrittenPair>, PairsReport), OutputError> {
        self.points.clear();
        self.rotd.finish()?;
        self.pairs.finish()?;
        self.report.unpaired = self.pairer.finish();
        Ok((self.written, self.report))
    }
}

fn failure(e: &PairError, r: &Record) -> PairFailure {
    PairFailure {
        source: r.source.display().to_string(),
        message: e.to_string(),
    }
}

/// The rows of the interrupted run's rotd.csv and pairs.csv, to copy carried pairs from.
pub(super) fn open_carried(layout: &RunLayout) -> Result<(RecordRows, RecordRows), OutputError> {
    Ok((
        RecordRows::open(&layout.rotd_csv())?,
        RecordRows::open(&layout.pairs_csv())?,
    ))
}
