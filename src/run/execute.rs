//! A compute run, from the command line's paths to a consistent output folder.
//!
//! Steps: expand the inputs (folders walked, archives listed) -> the record ids of the whole
//! run ([`IdPlan`]) -> this shard's inputs -> what an interrupted run already finished
//! (`--resume`) -> read ahead in batches ([`ReadAhead`]) -> integrate each batch
//! ([`compute_isolated`]) -> per-record files and plots in parallel, then the tidy files in
//! input order; the pair stage ([`super::pairs`]) and the inelastic stage
//! ([`super::inelastic`]) on the same batch -> run.json.
//!
//! Every input ends up counted once: computed, carried over from the interrupted run,
//! failed (reported, listed in problems.csv, exit code 1) or not a record (found in a
//! folder or archive and plainly not an acceleration record: counted, listed). A panic
//! while reading or integrating one input fails that input alone.

use std::collections::{HashMap, HashSet};
use std::path::{Path, PathBuf};
use std::time::Instant;

use rayon::prelude::*;

use super::ids::{IdPlan, make_unique};
use super::inelastic::{InelasticStage, PERIOD_ZERO_NOTE};
use super::interrupt::Interrupt;
use super::manifest::{
    InelasticSettings, Manifest, Settings, Status, Written, WrittenPair, digest_paths,
};
use super::pairs::{PairStage, PairsConfig, PairsReport};
use super::rows::RecordRows;
use super::shard::{self, Shard};
use super::suite::{SuiteBuilder, SuiteOutputError};
use crate::grid::OscillatorGrid;
use crate::inelastic::{InelasticError, SpectrumOptions};
use crate::output::inelastic_csv;
use crate::output::{
    OutputError, ProblemStatus, ProblemsCsvWriter, RecordCsv, RecordFile, RecordPlotFiles,
    RecordsCsvWriter, RunJson, RunLayout, SpectraCsvWriter, SpectrumRows, TripartiteCsv, WholeFile,
};
use crate::plot::{self, PlotError, PlotOptions, RecordLabel};
use crate::record::{self, FileOutcome, InputFile, ReadOptions, Record, SourceOutcome, archive};
use crate::response::pipeline::{BatchBounds, ReadAhead, compute_isolated};
use crate::response::{
    self, AutoBackend, Backend, ResponseError, ResponseOptions, Substeps, check_excitation,
};
use crate::spectra::{self, SpectrumPoint};
use crate::units::LengthUnit;

/// Everything a run is asked to do.
#[derive(Debug, Clone)]
pub struct RunConfig {
    /// Files, folders and archives, as given.
    pub inputs: Vec<PathBuf>,
    pub out: PathBuf,
    pub grid: OscillatorGrid,
    pub response: ResponseOptions,
    pub read: ReadOptions,
    pub length_unit: LengthUnit,
    pub plots: PlotOptions,
    pub suite: bool,
    /// Horizontal pairs (`--pairs`, `--angles`, `--gmroti-tmax`).
    pub pairs: PairsConfig,
    /// The inelastic stage (`--ductility`, `--strength-reduction`): its method and
    /// sub-steps are `response`'s.
    pub inelastic: Option<SpectrumOptions>,
    pub shard: Shard,
    /// Continue the run in `out`, skipping the records it finished.
    pub resume: bool,
    pub batch: BatchBounds,
}

impl RunConfig {
    /// The inelastic stage's options, when it has a target to compute (options with
    /// neither a target μ nor an R would write no row).
    pub fn inelastic_stage(&self) -> Option<&SpectrumOptions> {
        self.inelastic
            .as_ref()
            .filter(|o| !(o.ductilities.is_empty() && o.strength_reductions.is_empty()))
    }

    /// The options that decide what the run writes (run.json), as names.
    pub fn settings(&self) -> Settings {
        Settings {
            inputs: self
                .inputs
                .iter()
                .map(|p| p.display().to_string())
                .collect(),
            periods_s: self.grid.periods_s.clone(),
            dampings: self.grid.dampings.clone(),
            method: self.response.method.name().into(),
            substeps: match self.response.substeps {
                Substeps::Auto => "auto".into(),
                Substeps::Fixed(n) => n.to_string(),
            },
            peaks: self.response.peaks.name().into(),
            tail_s: self.response.tail_s,
            length_unit: self.length_unit.to_string(),
            format: self.read.format.map(|f| f.name().to_string()),
            dt_s: self.read.dt_s,
            units: self.read.units.map(|u| u.name().to_string()),
            plots: self.plots.format.to_string(),
            axes: self.plots.axes.to_string(),
            suite: self.suite,
            pairs: self.pairs.spec.to_string(),
            angles: self.pairs.angles.n,
            gmroti_tmax_s: self.pairs.gmroti_tmax_s,
            inelastic: self.inelastic_stage().map(|o| InelasticSettings {
                hysteresis: o.hysteresis.name(),
                ductilities: o.ductilities.clone(),
                strength_reductions: o.strength_reductions.clone(),
                scan_points: o.scan.points,
                scan_floor: o.scan.floor,
                scan_stop: o.scan.stop_factor.to_string(),
            }),
        }
    }
}

/// What happened, as it happens (the command line prints these).
#[derive(Debug, Clone, Copy)]
pub enum RunEvent<'a> {
    /// An input could not be read or computed; it is skipped.
    Failed { source: &'a str, message: &'a str },
    /// A file in a folder or archive that is not an acceleration record.
    NotRecord { source: &'a str, reason: &'a str },
    /// Worth saying, not a problem (a file reached twice, a resumed run).
    Note(&'a str),
    /// The GPU failed and the run went on on the CPU.
    Warning(&'a str),
    /// Inputs of this shard handled so far.
    Progress { done: usize, total: usize },
}

/// How a run ended.
#[derive(Debug, Clone, PartialEq)]
pub struct RunReport {
    /// Records computed by this run.
    pub computed: usize,
    /// Records carried over from the interrupted run (`--resume`).
    pub carried_over: usize,
    /// Inputs that failed (files, archive members, records).
    pub failed: usize,
    /// Files found in folders or archives that are not records.
    pub not_records: usize,
    /// Inputs of this shard.
    pub inputs: usize,
    pub oscillator_steps: u64,
    pub seconds: f64,
    pub backend: String,
    pub backend_reason: String,
    /// The signal that stopped the run, if one did.
    pub interrupted: Option<i32>,
    /// Horizontal pairs computed, carried over, failed, and the records left unpaired.
    pub pairs: PairsReport,
    /// System-steps of the inelastic stage (one strength of one oscillator, one record
    /// step); 0 without it.
    pub inelastic_system_steps: u64,
    /// Seconds the inelastic stage computed for (part of `seconds`).
    pub inelastic_seconds: f64,
    /// Where the inelastic stage ran ("cpu", "gpu f64"); empty when it computed nothing.
    pub inelastic_backend: String,
}

impl RunReport {
    /// Records in the output folder.
    pub fn records(&self) -> usize {
        self.computed + self.carried_over
    }
}

/// A run that could not be carried out (as opposed to records that failed, which a run
/// counts and goes on).
#[derive(Debug, thiserror::Error)]
pub enum RunError {
    #[error(transparent)]
    Output(#[from] OutputError),
    #[error(transparent)]
    Suite(#[from] SuiteOutputError),
    #[error(transparent)]
    Plot(#[from] PlotError),
    #[error("--pairs: {0}")]
    Pairs(crate::pairs::PairError),
    #[error("--ductility/--strength-reduction: {0}")]
    Inelastic(#[from] InelasticError),
    #[error(
        "--resume: the run in {dir} was made with other options ({}): give the same options, or run without --resume to start again",
        .differences.join("; ")
    )]
    ResumeMismatch {
        dir: PathBuf,
        differences: Vec<String>,
    },
}

/// A source to read, or a plain file the interrupted run finished (not read again).
enum Got {
    Source(SourceOutcome),
    Finished,
}

/// One place in the output order.
enum Slot {
    /// Rows to copy from the interrupted run.
    Copy {
        input: usize,
        source: String,
        ids: Vec<String>,
    },
    /// Record `index` of the batch, computed now.
    Compute { input: usize, index: usize },
}

/// What an interrupted run finished: its sources whose every record is written (and has
/// its file), with their ids in order, and its tidy files to copy them from; on a pairing
/// run, also its pairs whose both sources are carried over, by the input they were written
/// at, and rotd.csv and pairs.csv to copy them from; on an inelastic run, inelastic.csv.
struct Carried {
    sources: HashMap<String, Vec<String>>,
    spectra: RecordRows,
    records: RecordRows,
    pairs: HashMap<usize, Vec<WrittenPair>>,
    pair_rows: Option<(RecordRows, RecordRows)>,
    /// inelastic.csv's rows, on a run with the inelastic stage, and each record's place in
    /// the interrupted run's order (a record may have no rows there).
    inelastic_rows: Option<(RecordRows, HashMap<String, usize>)>,
}

/// Run `cfg` on `backend`, stopping cleanly when `interrupt` is raised. `on` hears of
/// every failure, non-record, note and batch as it happens.
pub fn execute(
    cfg: &RunConfig,
    backend: &AutoBackend,
    interrupt: &Interrupt,
    on: &mut dyn FnMut(RunEvent<'_>),
) -> Result<RunReport, RunError> {
    let started = Instant::now();
    let layout = RunLayout::new(&cfg.out);
    std::fs::create_dir_all(&cfg.out).map_err(|e| OutputError::io(&cfg.out, e))?;
    let settings = cfg.settings();

    let expanded = record::expand_inputs(&cfg.inputs, std::slice::from_ref(&cfg.out));
    let (is_archive, plan) = id_plan(&expanded.files);
    let digest = digest_paths(
        expanded
            .files
            .iter()
            .map(|f| f.path.to_str().unwrap_or("\u{fffd}")),
    );

    let previous = RunJson::read(&layout.run_json())?;
    let mut carried = carried_over(cfg, &layout, &settings, previous, on)?;
    // Suite files are written when a run completes; an earlier run's must not outlive a
    // run that is interrupted or does not ask for them.
    for f in [layout.suite_csv(), layout.suite_svg()] {
        remove_if_there(&f)?;
    }
    // Nor an earlier run's pairs outlive a run that pairs nothing, or its inelastic
    // spectra a run without them.
    if !cfg.pairs.enabled() {
        for f in [layout.rotd_csv(), layout.pairs_csv()] {
            remove_if_there(&f)?;
        }
    }
    if cfg.inelastic_stage().is_none() {
        remove_if_there(&layout.inelastic_csv())?;
    }

    let mut manifest = Manifest {
        quakespec: env!("CARGO_PKG_VERSION").into(),
        status: Status::Running,
        settings,
        shard: cfg.shard,
        run_inputs: expanded.files.len(),
        run_digest: digest,
        backend: backend.describe(),
        written: Vec::new(),
        pairs: Vec::new(),
        failed_sources: Vec::new(),
    };
    RunJson(&manifest).write(&layout.run_json())?;

    let mut out = Outputs {
        spectra: SpectraCsvWriter::create(&layout.spectra_csv(), cfg.length_unit)?,
        records: RecordsCsvWriter::create(&layout.records_csv(), cfg.length_unit)?,
        problems: ProblemsCsvWriter::create(&layout.problems_csv())?,
        suite: cfg.suite.then(|| SuiteBuilder::new(cfg.length_unit)),
        pairs: if cfg.pairs.enabled() {
            Some(PairStage::create(&cfg.pairs, &layout, cfg.length_unit)?)
        } else {
            None
        },
        inelastic: match cfg.inelastic_stage() {
            Some(opts) => Some(InelasticStage::create(
                opts,
                &cfg.grid,
                &layout,
                cfg.length_unit,
                cfg.plots.format,
            )?),
            None => None,
        },
        report: RunReport {
            computed: 0,
            carried_over: 0,
            failed: 0,
            not_records: 0,
            inputs: 0,
            oscillator_steps: 0,
            seconds: 0.0,
            backend: String::new(),
            backend_reason: String::new(),
            interrupted: None,
            pairs: PairsReport::default(),
            inelastic_system_steps: 0,
            inelastic_seconds: 0.0,
            inelastic_backend: String::new(),
        },
        failed_sources: Vec::new(),
        written: Vec::new(),
    };

    // Expansion problems belong to the whole run: shard 0 reports them, so a merge counts
    // each once.
    if cfg.shard.index == 0 {
        for e in &expanded.failures {
            out.fail(&e.path.display().to_string(), &e.to_string(), on)?;
        }
        for n in &expanded.notes {
            on(RunEvent::Note(&n.to_string()));
        }
    }
    if cfg.inelastic_stage().is_some() && cfg.grid.periods_s.contains(&0.0) {
        on(RunEvent::Note(PERIOD_ZERO_NOTE));
    }

    // A pairing run deals out groups of inputs, so partner files share a shard.
    let deal: Vec<usize> = if cfg.pairs.enabled() {
        shard::groups(
            &expanded
                .files
                .iter()
                .map(|f| f.path.as_path())
                .collect::<Vec<_>>(),
        )
    } else {
        (0..expanded.files.len()).collect()
    };
    let items: Vec<(usize, InputFile, bool)> = expanded
        .files
        .into_iter()
        .enumerate()
        .filter(|(k, _)| cfg.shard.includes(deal[*k]))
        .map(|(k, f)| {
            let finished = !is_archive[k]
                && carried
                    .as_ref()
                    .is_some_and(|c| c.sources.contains_key(f.path.to_string_lossy().as_ref()));
            (k, f, finished)
        })
        .collect();
    out.report.inputs = items.len();
    // An archive is read alone, as a stream (its weight beyond any bound).
    let weights: Vec<u64> = items
        .iter()
        .map(|(k, f, _)| {
            if is_archive[*k] {
                u64::MAX
            } else {
                std::fs::metadata(&f.path).map_or(0, |m| m.len())
            }
        })
        .collect();
    let read_opts = cfg.read.clone();
    let item_inputs: Vec<(usize, bool)> =
        items.iter().map(|(k, _, _)| (*k, is_archive[*k])).collect();
    let item_paths: Vec<PathBuf> = items.iter().map(|(_, f, _)| f.path.clone()).collect();
    let batches = ReadAhead::start(
        items,
        &weights,
        cfg.batch,
        interrupt.clone(),
        move |(_, input, finished): &(usize, InputFile, bool), emit: &mut dyn FnMut(Got)| {
            if *finished {
                emit(Got::Finished);
            } else {
                record::read_input_each(input, &read_opts, &mut |s| emit(Got::Source(s)));
            }
        },
        |g: &Got| match g {
            Got::Source(SourceOutcome {
                outcome: FileOutcome::Records(rs),
                ..
            }) => rs.iter().map(|r| r.npts() as u64 * 8).sum(),
            _ => 0,
        },
    );

    let mut member_cursor: HashMap<usize, usize> = HashMap::new();
    let mut ids_given: HashMap<String, usize> = HashMap::new();
    let mut seen_items: HashSet<usize> = HashSet::new();
    let mut warned = false;
    for batch in batches {
        let mut slots = Vec::new();
        let mut records: Vec<Record> = Vec::new();
        for (i, got) in batch {
            seen_items.insert(i);
            let (input, is_archive) = item_inputs[i];
            let path = &item_paths[i];
            let so = match got {
                Err(p) => {
                    out.fail(&path.display().to_string(), &p.to_string(), on)?;
                    continue;
                }
                Ok(Got::Finished) => {
                    let source = path.to_string_lossy().into_owned();
                    let ids = carried
                        .as_ref()
                        .and_then(|c| c.sources.get(&source))
                        .cloned()
                        .unwrap_or_default();
                    slots.push(Slot::Copy { input, source, ids });
                    continue;
                }
                Ok(Got::Source(so)) => so,
            };
            let source = so.source.to_string_lossy().into_owned();
            match so.outcome {
                FileOutcome::Records(mut rs) => {
                    let name = member_name(path, &so.source, is_archive);
                    let from = member_cursor.get(&input).copied().unwrap_or(0);
                    // Not listed (a damaged archive lists less than it reads): the reader's
                    // id, made unique below.
                    if let Some(j) = plan.member_index(input, &name, from) {
                        member_cursor.insert(input, j + 1);
                        plan.assign(input, j, &mut rs);
                    }
                    // A last guard: the plan already gives unique ids, but a damaged archive
                    // can read members it did not list.
                    for r in &mut rs {
                        r.id = make_unique(&mut ids_given, &r.id);
                    }
                    let carried_ids = carried.as_ref().and_then(|c| c.sources.get(&source));
                    if let Some(ids) = carried_ids
                        && ids.iter().eq(rs.iter().map(|r| &r.id))
                    {
                        slots.push(Slot::Copy {
                            input,
                            source,
                            ids: ids.clone(),
                        });
                        continue;
                    }
                    for r in rs {
                        match check_excitation(&r, cfg.response.tail_s) {
                            Ok(()) => {
                                slots.push(Slot::Compute {
                                    input,
                                    index: records.len(),
                                });
                                records.push(r);
                            }
                            Err(e) => out.fail(&source, &format!("{}: {e}", r.id), on)?,
                        }
                    }
                }
                FileOutcome::NotRecord { reason } => {
                    let reason = reason.to_string();
                    if so.named {
                        // The user named it: not computing it is a failure.
                        out.fail(
                            &source,
                            &format!(
                                "{source}: {reason} (named on the command line, so this run fails)"
                            ),
                            on,
                        )?;
                    } else {
                        out.not_record(&source, &reason, on)?;
                    }
                }
                FileOutcome::Failed(e) => out.fail(&source, &e.to_string(), on)?,
            }
        }

        let results = match compute_isolated(backend, &records, &cfg.grid, &cfg.response) {
            Ok(r) => r,
            Err(e) => records.iter().map(|_| Err(e.clone())).collect(),
        };
        if !warned && let Some(f) = backend.fallback() {
            warned = true;
            on(RunEvent::Warning(&f.to_string()));
        }
        let finished = record_files(cfg, &layout, &records, results)?;
        let mut finished: Vec<Option<Finished>> = finished.into_iter().map(Some).collect();
        // The batch's records are in memory: the inelastic stage runs on them now.
        let mut inelastic: Vec<Option<_>> = match &mut out.inelastic {
            Some(stage) => stage
                .compute(&records, backend.inelastic_gpu())
                .into_iter()
                .map(Some)
                .collect(),
            None => Vec::new(),
        };
        for slot in slots {
            match slot {
                Slot::Copy { input, source, ids } => {
                    let c = carried
                        .as_mut()
                        .expect("a copy slot comes from a resumed run");
                    out.copy(c, input, &source, &ids, cfg.length_unit)?;
                    if let Some(ps) = &mut out.pairs {
                        for p in c.pairs.remove(&input).unwrap_or_default() {
                            ps.carry(p);
                        }
                    }
                }
                Slot::Compute { input, index } => {
                    let r = &records[index];
                    match finished[index].take().expect("each record written once") {
                        Ok((rows, points)) => {
                            out.write(input, r, &rows, points.as_deref())?;
                            if let Some(res) = inelastic.get_mut(index).and_then(Option::take) {
                                out.write_inelastic(r, res, on)?;
                            }
                            if let Some(ps) = &mut out.pairs {
                                for f in ps.offer(r, input, points.as_deref()) {
                                    out.fail(&f.source, &f.message, on)?;
                                }
                            }
                            out.report.oscillator_steps += response::oscillator_steps(
                                std::slice::from_ref(r),
                                &cfg.grid,
                                cfg.response.tail_s,
                            );
                        }
                        Err(e) => {
                            let source = r.source.display().to_string();
                            out.fail(&source, &format!("{source} (record {}): {e}", r.id), on)?
                        }
                    }
                }
            }
        }
        if let Some(ps) = &mut out.pairs {
            let failures = ps.write_batch(
                backend,
                &cfg.grid,
                &cfg.response,
                &cfg.pairs,
                &layout,
                &cfg.plots,
                &mut out.records,
                carried.as_mut().and_then(|c| c.pair_rows.as_mut()),
            )?;
            for f in failures {
                out.fail(&f.source, &f.message, on)?;
            }
        }
        on(RunEvent::Progress {
            done: seen_items.len(),
            total: out.report.inputs,
        });
        if interrupt.raised() {
            break;
        }
    }

    // What the interrupted run failed on, or found not to be a record, was read again
    // above, so problems.csv is this run's own.
    let interrupted = interrupt.signal();
    let mut report = out.finish(&layout, interrupted, &mut manifest, on)?;
    manifest.status = if interrupted.is_some() {
        Status::Interrupted
    } else {
        Status::Complete
    };
    manifest.backend = backend.describe();
    RunJson(&manifest).write(&layout.run_json())?;
    report.seconds = started.elapsed().as_secs_f64();
    report.backend = backend.describe();
    report.backend_reason = backend.reason();
    report.interrupted = interrupted;
    Ok(report)
}

/// Which inputs are archives, and the id plan of all of them (an archive's members by
/// name, any other file by its path), listed in parallel: what `compute` and
/// [`super::collect`] both name records by.
pub(crate) fn id_plan(files: &[record::InputFile]) -> (Vec<bool>, IdPlan) {
    let listed: Vec<Option<Vec<String>>> = files
        .par_iter()
        .map(|f| archive::list_members(&f.path))
        .collect();
    let is_archive: Vec<bool> = listed.iter().map(Option::is_some).collect();
    let plan = IdPlan::new(
        listed
            .into_iter()
            .zip(files)
            .map(|(n, f)| n.unwrap_or_else(|| vec![f.path.to_string_lossy().into_owned()]))
            .collect(),
    );
    (is_archive, plan)
}

/// A source's name in the id plan: a plain file's path, an archive member's path inside
/// the archive, a `.gz` of one file's own file name.
pub(crate) fn member_name(input: &Path, source: &Path, is_archive: bool) -> String {
    let (i, s) = (input.to_string_lossy(), source.to_string_lossy());
    if s == i {
        if is_archive {
            // A .gz of one file: listed by its own name.
            return input
                .file_name()
                .map(|n| n.to_string_lossy().into_owned())
                .unwrap_or_default();
        }
        return s.into_owned();
    }
    s.strip_prefix(i.as_ref())
        .and_then(|m| m.strip_prefix('!'))
        .unwrap_or(&s)
        .to_string()
}

/// A record whose files are written: its rows for the tidy file, and its points for the
/// suite (when asked for).
type Finished = Result<(SpectrumRows, Option<Vec<SpectrumPoint>>), ResponseError>;

/// Spectra, per-record files and plots of a batch, in parallel (they cost more than the
/// integration on a GPU).
fn record_files(
    cfg: &RunConfig,
    layout: &RunLayout,
    records: &[Record],
    results: Vec<Result<response::RecordPeaks, ResponseError>>,
) -> Result<Vec<Finished>, RunError> {
    records
        .par_iter()
        .zip(results)
        .map(|(r, res)| -> Result<Finished, RunError> {
            let peaks = match res {
                Ok(p) => p,
                Err(e) => return Ok(Err(e)),
            };
            let points = spectra::from_peaks(&cfg.grid, &peaks);
            let rows = SpectrumRows::new(&points, cfg.length_unit);
            // The suite adds every record's points; the pair plots need both components'.
            let keep = cfg.suite
                || (cfg.pairs.enabled() && (cfg.plots.format.svg() || cfg.plots.format.png()));
            RecordCsv(&rows).write(&layout.record_file(&r.id, RecordFile::SpectraCsv))?;
            if let Some(plots) = plot::record_plots(&RecordLabel::from(r), &points, &cfg.plots)? {
                let tripartite = TripartiteCsv {
                    points: &points,
                    unit: cfg.length_unit,
                };
                RecordPlotFiles {
                    plots: &plots,
                    tripartite,
                }
                .write(layout, &r.id)?;
            }
            Ok(Ok((rows, keep.then_some(points))))
        })
        .collect()
}

/// The tidy files being written and the counts so far.
struct Outputs {
    spectra: SpectraCsvWriter,
    records: RecordsCsvWriter,
    problems: ProblemsCsvWriter,
    suite: Option<SuiteBuilder>,
    pairs: Option<PairStage>,
    inelastic: Option<InelasticStage>,
    report: RunReport,
    failed_sources: Vec<String>,
    written: Vec<Written>,
}

impl Outputs {
    fn fail(
        &mut self,
        source: &str,
        message: &str,
        on: &mut dyn FnMut(RunEvent<'_>),
    ) -> Result<(), RunError> {
        on(RunEvent::Failed { source, message });
        self.problems
            .write(source, ProblemStatus::Failed, message)?;
        // Repeats (several records of one file) are dropped in `finish`.
        self.failed_sources.push(source.to_string());
        self.report.failed += 1;
        Ok(())
    }

    fn not_record(
        &mut self,
        source: &str,
        reason: &str,
        on: &mut dyn FnMut(RunEvent<'_>),
    ) -> Result<(), RunError> {
        on(RunEvent::NotRecord { source, reason });
        self.problems
            .write(source, ProblemStatus::NotARecord, reason)?;
        self.report.not_records += 1;
        Ok(())
    }

    fn write(
        &mut self,
        input: usize,
        r: &Record,
        rows: &SpectrumRows,
        points: Option<&[SpectrumPoint]>,
    ) -> Result<(), RunError> {
        self.spectra.write_rows(&r.id, rows)?;
        self.records.write_record(r)?;
        if let (Some(s), Some(p)) = (&mut self.suite, points) {
            s.add(&r.id, p).map_err(SuiteOutputError::from)?;
        }
        self.written.push(Written {
            input,
            source: r.source.display().to_string(),
            id: r.id.clone(),
            waiting: false,
        });
        self.report.computed += 1;
        Ok(())
    }

    /// A computed record's inelastic spectra, or their failure (the record's elastic files
    /// stand; its source is retried by `--resume`).
    fn write_inelastic(
        &mut self,
        r: &Record,
        result: Result<super::inelastic::Computed, String>,
        on: &mut dyn FnMut(RunEvent<'_>),
    ) -> Result<(), RunError> {
        let Some(stage) = &mut self.inelastic else {
            return Ok(());
        };
        match result {
            Ok(c) => Ok(stage.write(&r.id, &c)?),
            Err(message) => {
                let source = r.source.display().to_string();
                self.fail(
                    &source,
                    &format!("{source} (record {}): inelastic spectra: {message}", r.id),
                    on,
                )
            }
        }
    }

    /// Copy a finished source's records from the interrupted run, unchanged.
    fn copy(
        &mut self,
        c: &mut Carried,
        input: usize,
        source: &str,
        ids: &[String],
        unit: LengthUnit,
    ) -> Result<(), RunError> {
        for id in ids {
            let rows = c.spectra.take(id)?;
            self.spectra.write_raw(&rows)?;
            self.records.write_raw(&c.records.take(id)?)?;
            if let (Some(stage), Some((rows, rank))) = (&mut self.inelastic, &mut c.inelastic_rows)
            {
                stage.copy(rows, id, &|id: &str| rank.get(id).copied())?;
            }
            if let Some(s) = &mut self.suite {
                s.add_raw(Path::new("spectra.csv"), id, &rows, unit)?;
            }
            self.written.push(Written {
                input,
                source: source.to_string(),
                id: id.clone(),
                waiting: false,
            });
            self.report.carried_over += 1;
        }
        Ok(())
    }

    /// Commit the tidy files (and the suite, unless interrupted); what was written and
    /// what failed go into `manifest`.
    fn finish(
        mut self,
        layout: &RunLayout,
        interrupted: Option<i32>,
        manifest: &mut Manifest,
        on: &mut dyn FnMut(RunEvent<'_>),
    ) -> Result<RunReport, RunError> {
        if let Some(ps) = self.pairs {
            for w in &mut self.written {
                w.waiting = ps.holds(&w.id);
            }
            let (written, report) = ps.finish()?;
            manifest.pairs = written;
            if !report.unpaired.is_empty() {
                on(RunEvent::Note(&unpaired_note(&report)));
            }
            // Each failed pair was counted in `failed` by `fail` already.
            self.report.pairs = report;
        }
        self.spectra.finish()?;
        self.records.finish()?;
        self.problems.finish()?;
        if let Some(stage) = self.inelastic {
            self.report.inelastic_system_steps = stage.system_steps;
            self.report.inelastic_seconds = stage.seconds;
            self.report.inelastic_backend = stage.backend.clone();
            stage.finish()?;
        }
        if let Some(s) = self.suite {
            if interrupted.is_some() {
                on(RunEvent::Note(
                    "suite statistics not written: the run was interrupted (--resume finishes it and writes them)",
                ));
            } else {
                s.write(layout)?;
            }
        }
        let mut seen = HashSet::new();
        self.failed_sources.retain(|s| seen.insert(s.clone()));
        manifest.written = self.written;
        manifest.failed_sources = self.failed_sources;
        Ok(self.report)
    }
}

/// What the run in `layout`'s folder finished, when resuming it; clears an earlier run's
/// per-record files when starting again.
fn carried_over(
    cfg: &RunConfig,
    layout: &RunLayout,
    settings: &Settings,
    previous: Option<Manifest>,
    on: &mut dyn FnMut(RunEvent<'_>),
) -> Result<Option<Carried>, RunError> {
    let dir = layout.root();
    let Some(prev) = previous else {
        if cfg.resume {
            on(RunEvent::Note(&format!(
                "--resume: {} holds no run yet; starting one",
                dir.display()
            )));
        }
        return Ok(None);
    };
    if !cfg.resume || prev.status == Status::Running {
        if cfg.resume {
            on(RunEvent::Note(&format!(
                "--resume: the run in {} did not stop cleanly (killed?), so its outputs are not \
                 known to be whole; starting it again",
                dir.display()
            )));
        }
        // The earlier run's per-record files would mix with this run's.
        for d in [layout.records_dir(), layout.plots_dir()] {
            remove_if_there(&d)?;
        }
        return Ok(None);
    }
    // Whose value is whose, in the words of the refusal ("the run in DIR was made with
    // other options (…)").
    let whose = ("in that run", "asked now");
    let mut differences = prev.settings.differences(settings, whose);
    if prev.shard != cfg.shard {
        differences.push(format!(
            "shard: {} {}, {} {}",
            prev.shard, whose.0, cfg.shard, whose.1
        ));
    }
    if !differences.is_empty() {
        return Err(RunError::ResumeMismatch {
            dir: dir.to_path_buf(),
            differences,
        });
    }
    let failed: HashSet<&str> = prev.failed_sources.iter().map(String::as_str).collect();
    let mut sources: HashMap<String, Vec<String>> = HashMap::new();
    let mut incomplete: HashSet<String> = HashSet::new();
    for w in &prev.written {
        let whole = RecordFile::ALL
            .iter()
            .filter(|f| wanted(**f, &cfg.plots))
            .all(|f| layout.record_file(&w.id, *f).is_file());
        if !whole || failed.contains(w.source.as_str()) {
            incomplete.insert(w.source.clone());
        }
        sources
            .entry(w.source.clone())
            .or_default()
            .push(w.id.clone());
    }
    sources.retain(|s, _| !incomplete.contains(s));
    let mut pairs: HashMap<usize, Vec<WrittenPair>> = HashMap::new();
    let mut pair_rows = None;
    if cfg.pairs.enabled() {
        // A record still waiting for its partner may pair with one not read yet, so its
        // source is read again; and a pair is carried only with both its sources, so drop
        // sources until every record of a carried source is settled: in a carried pair, or
        // set aside for good.
        let source_of: HashMap<&str, &str> = prev
            .written
            .iter()
            .map(|w| (w.id.as_str(), w.source.as_str()))
            .collect();
        // Records set aside for good (verticals, copies, single components) need no partner.
        let waiting: HashSet<&str> = prev
            .written
            .iter()
            .filter(|w| w.waiting)
            .map(|w| w.id.as_str())
            .collect();
        let in_pairs: HashSet<&str> = prev
            .pairs
            .iter()
            .flat_map(|p| [p.h1.as_str(), p.h2.as_str()])
            .collect();
        loop {
            let kept = |id: &str| source_of.get(id).is_some_and(|s| sources.contains_key(*s));
            let paired: HashSet<&str> = prev
                .pairs
                .iter()
                .filter(|p| kept(&p.h1) && kept(&p.h2))
                .flat_map(|p| [p.h1.as_str(), p.h2.as_str()])
                .collect();
            let settled =
                |id: &str| paired.contains(id) || (!in_pairs.contains(id) && !waiting.contains(id));
            let before = sources.len();
            sources.retain(|_, ids| ids.iter().all(|id| settled(id)));
            if sources.len() == before {
                break;
            }
        }
        let kept = |id: &str| source_of.get(id).is_some_and(|s| sources.contains_key(*s));
        for p in prev.pairs.iter().filter(|p| kept(&p.h1) && kept(&p.h2)) {
            pairs.entry(p.input).or_default().push(p.clone());
        }
        pair_rows = Some(super::pairs::open_carried(layout)?);
    }
    let n: usize = sources.values().map(Vec::len).sum();
    on(RunEvent::Note(&format!(
        "--resume: {n} records of the run in {} are finished and carried over",
        dir.display()
    )));
    Ok(Some(Carried {
        sources,
        spectra: RecordRows::open(&layout.spectra_csv())?,
        records: RecordRows::open(&layout.records_csv())?,
        pairs,
        pair_rows,
        inelastic_rows: match cfg.inelastic_stage() {
            Some(_) => Some((
                {
                    let rows = RecordRows::open(&layout.inelastic_csv())?;
                    // Before `uy_<L>`/`um_<L>` the columns were metres whatever the unit.
                    rows.expect_header(
                        &inelastic_csv::columns(cfg.length_unit),
                        "it was written by an earlier quakespec; compute the run again without --resume",
                    )?;
                    rows
                },
                prev.written
                    .iter()
                    .enumerate()
                    .map(|(k, w)| (w.id.clone(), k))
                    .collect(),
            )),
            None => None,
        },
    }))
}

/// Remove a file or folder of an earlier run; nothing when it is not there.
fn remove_if_there(path: &Path) -> Result<(), OutputError> {
    let r = if path.is_dir() {
        std::fs::remove_dir_all(path)
    } else {
        std::fs::remove_file(path)
    };
    match r {
        Err(e) if e.kind() != std::io::ErrorKind::NotFound => Err(OutputError::io(path, e)),
        _ => Ok(()),
    }
}

/// The records left unpaired, for the summary: how many, and the first few with the reason.
fn unpaired_note(r: &PairsReport) -> String {
    const SHOWN: usize = 10;
    let mut s = format!("{} records not paired:", r.unpaired.len());
    for u in r.unpaired.iter().take(SHOWN) {
        s.push_str(&format!(
            "\n  {} ({}): {}",
            u.record_id,
            u.source.display(),
            u.reason
        ));
    }
    if r.unpaired.len() > SHOWN {
        s.push_str(&format!("\n  and {} more", r.unpaired.len() - SHOWN));
    }
    s
}

/// Whether a run with these plot options writes a record's `file`.
fn wanted(file: RecordFile, plots: &PlotOptions) -> bool {
    match file {
        RecordFile::SpectraCsv => true,
        RecordFile::TripartiteCsv => plots.format.svg() || plots.format.png(),
        RecordFile::TripartiteSvg | RecordFile::SpectraSvg => plots.format.svg(),
        RecordFile::TripartitePng | RecordFile::SpectraPng => plots.format.png(),
    }
}
