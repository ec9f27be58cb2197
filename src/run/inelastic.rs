//! The inelastic stage of a run (`compute --ductility/--strength-reduction`): each batch's
//! records, while they are in memory, through the inelastic library
//! ([`crate::inelastic::cpu::compute`], the path `quakespec inelastic` takes, on rayon's
//! pool), their rows streamed to inelastic.csv in the run's record order; the records an
//! interrupted run finished have their rows copied from its inelastic.csv, unparsed.
//!
//! The stage runs on the run's grid less period 0 (PGA): a rigid system never yields, so
//! it has no inelastic spectrum. It runs on the inelastic kernel (shaders/inelastic.wgsl, at
//! the run's precision, on the run's device) when `--backend gpu` was asked for, and on the
//! CPU otherwise ([`crate::response::AutoBackend::inelastic_gpu`] says why `auto` keeps it
//! there). With
//! target ductilities and `--plots`, each record's plot (`plots/<stem>.inelastic.svg`,
//! `.png`: Ay/g and Ry against period, as `quakespec inelastic` draws it) is rendered on
//! rayon's pool with the spectra and written with its rows.

use rayon::prelude::*;

use crate::grid::OscillatorGrid;
use crate::inelastic::cpu::{self, Parallelism, RecordSpectra};
use crate::inelastic::{InelasticError, SpectrumOptions};
use crate::output::image::write_image;
use crate::output::{InelasticCsvWriter, OutputError, RunLayout};
use crate::plot::inelastic::record_inelastic_svg;
use crate::plot::{Image, PlotFormat, RecordLabel};
use crate::record::Record;
use crate::response::gpu::GpuBackend;
use crate::response::pipeline::catch;
use crate::units::LengthUnit;

use super::rows::RecordRows;

/// The inelastic spectra of a run being written.
pub(super) struct InelasticStage {
    opts: SpectrumOptions,
    grid: OscillatorGrid,
    csv: InelasticCsvWriter,
    /// Where the records' plots go, and in which formats (none: no plots).
    layout: RunLayout,
    plots: PlotFormat,
    /// System-steps run so far (one strength of one oscillator, one record step).
    pub(super) system_steps: u64,
    /// Seconds spent computing them.
    pub(super) seconds: f64,
    /// Where they were computed ("cpu", "gpu f64"), for the summary line; empty before the
    /// first batch.
    pub(super) backend: String,
}

/// A record's inelastic spectra and, with plots, its plot rendered.
pub(super) struct Computed {
    spectra: RecordSpectra,
    image: Option<Image>,
}

/// The grid the stage runs on: `grid` without period 0. An error when no period is left.
pub fn inelastic_grid(grid: &OscillatorGrid) -> Result<OscillatorGrid, InelasticError> {
    let periods: Vec<f64> = grid
        .periods_s
        .iter()
        .copied()
        .filter(|&t| t > 0.0)
        .collect();
    OscillatorGrid::new(periods, grid.dampings.clone()).map_err(|_| InelasticError::Period(0.0))
}

impl InelasticStage {
    /// The stage for `opts` on `grid` (period 0 dropped), its options and grid checked by
    /// the library before any record is read, so that no batch fails on them.
    pub fn create(
        opts: &SpectrumOptions,
        grid: &OscillatorGrid,
        layout: &RunLayout,
        length_unit: LengthUnit,
        plots: PlotFormat,
    ) -> Result<Self, super::RunError> {
        let grid = inelastic_grid(grid)?;
        cpu::compute(&[], &grid, opts, Parallelism::Serial)?;
        Ok(InelasticStage {
            opts: opts.clone(),
            grid,
            csv: InelasticCsvWriter::create(&layout.inelastic_csv(), length_unit)?,
            layout: layout.clone(),
            // A plot draws the constant-ductility spectra: none without targets.
            plots: if opts.ductilities.is_empty() {
                PlotFormat::None
            } else {
                plots
            },
            system_steps: 0,
            seconds: 0.0,
            backend: String::new(),
        })
    }

    /// The spectra of every record of a batch, one result per record, on `gpu` where given
    /// (else the CPU). An error or a panic retries the batch record by record, so it fails
    /// only the record that causes it.
    pub fn compute(
        &mut self,
        records: &[Record],
        gpu: Option<&GpuBackend>,
    ) -> Vec<Result<Computed, String>> {
        let started = std::time::Instant::now();
        self.backend = match gpu {
            Some(g) => format!("gpu {}", g.precision()),
            None => "cpu".into(),
        };
        let results = self.compute_isolated(records, gpu);
        self.seconds += started.elapsed().as_secs_f64();
        let (hysteresis, plots) = (self.opts.hysteresis, self.plots);
        records
            .par_iter()
            .zip(results)
            .map(|(r, res)| {
                let spectra = res?;
                let image = match plots {
                    PlotFormat::None => None,
                    format => {
                        let svg = record_inelastic_svg(&RecordLabel::from(r), &spectra, hysteresis);
                        Some(Image::render(svg, format).map_err(|e| format!("its plot: {e}"))?)
                    }
                };
                Ok(Computed { spectra, image })
            })
            .collect()
    }

    fn compute_isolated(
        &self,
        records: &[Record],
        gpu: Option<&GpuBackend>,
    ) -> Vec<Result<RecordSpectra, String>> {
        let run = |rs: &[Record]| -> Result<Vec<RecordSpectra>, String> {
            match gpu {
                Some(g) => g
                    .inelastic_spectra(rs, &self.grid, &self.opts)
                    .map_err(|e| e.to_string()),
                None => cpu::compute(rs, &self.grid, &self.opts, Parallelism::Rayon)
                    .map_err(|e| e.to_string()),
            }
        };
        match catch(|| run(records)) {
            Ok(Ok(spectra)) => spectra.into_iter().map(Ok).collect(),
            _ if records.len() > 1 => records
                .iter()
                .map(|r| match catch(|| run(std::slice::from_ref(r))) {
                    Ok(Ok(mut s)) if s.len() == 1 => Ok(s.remove(0)),
                    Ok(Ok(_)) => Err("the inelastic library returned no result".into()),
                    Ok(Err(e)) => Err(e),
                    Err(p) => Err(p.to_string()),
                })
                .collect(),
            Ok(Err(e)) => vec![Err(e)],
            Err(p) => vec![Err(p.to_string())],
        }
    }

    /// Append a computed record's rows, and write its plot.
    pub fn write(&mut self, id: &str, c: &Computed) -> Result<(), OutputError> {
        self.system_steps += c.spectra.system_steps();
        self.csv.write_record(self.opts.hysteresis, &c.spectra)?;
        if let Some(image) = &c.image {
            write_image(
                image,
                self.layout.inelastic_record_plot(id, "svg"),
                self.layout.inelastic_record_plot(id, "png"),
            )?;
        }
        Ok(())
    }

    /// Append record `id`'s rows from the interrupted run's inelastic.csv, whose records
    /// come in the order `rank` gives; none when it has none there (a record of zeros: no
    /// strength is needed, so the library gives no point).
    pub fn copy(
        &mut self,
        carried: &mut RecordRows,
        id: &str,
        rank: &dyn Fn(&str) -> Option<usize>,
    ) -> Result<(), OutputError> {
        match carried.take_ranked(id, rank)? {
            Some(rows) => self.csv.write_raw(&rows),
            None => Ok(()),
        }
    }

    /// Commit inelastic.csv.
    pub fn finish(self) -> Result<(), OutputError> {
        self.csv.finish()
    }
}

/// The note a run prints when its grid holds period 0.
pub(super) const PERIOD_ZERO_NOTE: &str = "inelastic.csv leaves out period 0 (PGA): a rigid system never yields, so it has no inelastic spectrum";

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn period_zero_is_dropped_and_a_grid_of_it_alone_refused() {
        let g = OscillatorGrid::new(vec![0.0, 0.2, 1.0], vec![0.02, 0.05]).unwrap();
        let i = inelastic_grid(&g).unwrap();
        assert_eq!(i.periods_s, vec![0.2, 1.0]);
        assert_eq!(i.dampings, g.dampings);
        let only_pga = OscillatorGrid::new(vec![0.0], vec![0.05]).unwrap();
        assert_eq!(inelastic_grid(&only_pga), Err(InelasticError::Period(0.0)));
    }
}
