//! `quakespec merge`: shard folders joined into what one unsharded run would have written.
//!
//! spectra.csv and records.csv come out byte for byte as the unsharded run writes them: the
//! shards' rows are taken back unparsed ([`super::rows`]) and interleaved in the whole
//! run's input order, which each shard's run.json records (every record's input index).
//! problems.csv is joined in shard order. Per-record files and plots are moved in (last,
//! after the tidy files are committed, so a merge that fails part way can run again).
//! Suite statistics, when the run asked for them, are recomputed from the merged rows, as
//! percentiles need every record's value. rotd.csv and pairs.csv, when the run paired
//! records, are interleaved the same way (a pair's components are always in one shard);
//! and inelastic.csv, when the run computed inelastic spectra, in the records' order (a
//! record whose inelastic spectra failed, or a record of zeros, has no rows there).

use std::collections::HashSet;
use std::path::{Path, PathBuf};

use super::manifest::{Manifest, Status, WrittenPair};
use super::rows::RecordRows;
use super::shard::Shard;
use super::suite::{SuiteBuilder, SuiteOutputError};
use crate::output::inelastic_csv;
use crate::output::pairs_csv::PairsCsvWriter;
use crate::output::rotd_csv::RotdCsvWriter;
use crate::output::{
    InelasticCsvWriter, OutputError, ProblemsCsvWriter, RecordsCsvWriter, RunJson, RunLayout,
    SpectraCsvWriter, WholeFile,
};
use crate::units::LengthUnit;

/// Why shard folders could not be merged.
#[derive(Debug, thiserror::Error)]
pub enum MergeError {
    #[error("{0}: no run.json: not a folder written by `quakespec compute --shard`")]
    NotARun(PathBuf),
    #[error(
        "{dir}: shard {shard} has not finished (run.json says {status}): resume it with the same command and --resume, then merge"
    )]
    Unfinished {
        dir: PathBuf,
        shard: Shard,
        status: String,
    },
    #[error("{dir} is not a shard of the same run as {first}: {why}")]
    OtherRun {
        dir: PathBuf,
        first: PathBuf,
        why: String,
    },
    #[error("shard {index}/{count} is given twice: {a} and {b}")]
    Repeated {
        index: usize,
        count: usize,
        a: PathBuf,
        b: PathBuf,
    },
    #[error("shards missing: {missing} of {count} (give every shard folder of the run)")]
    Missing { missing: String, count: usize },
    #[error("the output folder {0} is one of the shards: give another --out")]
    OutIsAShard(PathBuf),
    #[error("record id '{0}' comes from two shards: these folders were not written by one run")]
    DuplicateId(String),
    #[error(
        "pair id '{0}' comes from two shards (each shard makes its pairs' ids unique only among its own): rerun the shards with a --pairs FILE that names the pairs"
    )]
    DuplicatePair(String),
    #[error("{path}: cannot move into {to}: {source}")]
    Move {
        path: PathBuf,
        to: PathBuf,
        source: std::io::Error,
    },
    #[error(transparent)]
    Output(#[from] OutputError),
    #[error(transparent)]
    Suite(#[from] SuiteOutputError),
}

/// What was merged.
#[derive(Debug, Clone, PartialEq)]
pub struct MergeReport {
    pub shards: usize,
    pub records: usize,
    pub failed_sources: usize,
    pub moved_files: usize,
}

/// Merge the shard folders `dirs` into `out`.
pub fn merge(dirs: &[PathBuf], out: &Path) -> Result<MergeReport, MergeError> {
    let shards = read_shards(dirs, out)?;
    let first = &shards[0].1;
    let layout = RunLayout::new(out);
    let unit: LengthUnit = first.settings.length_unit.parse().unwrap_or(LengthUnit::M);

    // The whole run's order: by input index, and in a shard's own order within an input
    // (an input's records all sit in one shard).
    let mut order: Vec<(usize, usize, usize)> = Vec::new(); // (input, shard, position)
    for (s, (_, m)) in shards.iter().enumerate() {
        order.extend(m.written.iter().enumerate().map(|(p, w)| (w.input, s, p)));
    }
    order.sort_unstable();
    let mut ids = HashSet::new();
    for &(_, s, p) in &order {
        let id = &shards[s].1.written[p].id;
        if !ids.insert(id.as_str()) {
            return Err(MergeError::DuplicateId(id.clone()));
        }
    }

    std::fs::create_dir_all(out).map_err(|e| OutputError::io(out, e))?;
    let mut spectra_in = Vec::new();
    let mut records_in = Vec::new();
    for (dir, _) in &shards {
        let l = RunLayout::new(dir);
        spectra_in.push(RecordRows::open(&l.spectra_csv())?);
        records_in.push(RecordRows::open(&l.records_csv())?);
    }
    let mut spectra_out = SpectraCsvWriter::create(&layout.spectra_csv(), unit)?;
    let mut records_out = RecordsCsvWriter::create(&layout.records_csv(), unit)?;
    // The suite from the merged rows as they pass, not from spectra.csv read back.
    let mut suite = first.settings.suite.then(|| SuiteBuilder::new(unit));
    let mut written = Vec::with_capacity(order.len());
    for &(_, s, p) in &order {
        let w = &shards[s].1.written[p];
        let rows = spectra_in[s].take(&w.id)?;
        spectra_out.write_raw(&rows)?;
        if let Some(suite) = &mut suite {
            let from = RunLayout::new(&shards[s].0).spectra_csv();
            suite.add_raw(&from, &w.id, &rows, unit)?;
        }
        records_out.write_raw(&records_in[s].take(&w.id)?)?;
        written.push(w.clone());
    }
    spectra_out.finish()?;
    records_out.finish()?;
    merge_inelastic(&shards, &layout, &order, unit)?;
    let pairs = merge_pairs(&shards, &layout, unit)?;
    if let Some(suite) = suite {
        suite.write(&layout)?;
    }

    let mut problems = ProblemsCsvWriter::create(&layout.problems_csv())?;
    for (dir, _) in &shards {
        let mut rows = RecordRows::open(&RunLayout::new(dir).problems_csv())?;
        while let Some((_, rs)) = rows.next_record()? {
            problems.write_raw(&rs)?;
        }
    }
    problems.finish()?;

    let mut backends: Vec<String> = Vec::new();
    for (_, m) in &shards {
        if !backends.contains(&m.backend) {
            backends.push(m.backend.clone());
        }
    }
    let merged = Manifest {
        quakespec: env!("CARGO_PKG_VERSION").into(),
        status: Status::Complete,
        settings: first.settings.clone(),
        shard: Shard::WHOLE,
        run_inputs: first.run_inputs,
        run_digest: first.run_digest.clone(),
        backend: backends.join("; "),
        written,
        pairs,
        failed_sources: shards
            .iter()
            .flat_map(|(_, m)| m.failed_sources.iter().cloned())
            .collect(),
    };
    let mut moved_files = 0;
    for (dir, _) in &shards {
        let l = RunLayout::new(dir);
        for (from, to) in [
            (l.records_dir(), layout.records_dir()),
            (l.plots_dir(), layout.plots_dir()),
        ] {
            moved_files += move_files(&from, &to)?;
        }
    }
    RunJson(&merged).write(&layout.run_json())?;
    Ok(MergeReport {
        shards: shards.len(),
        records: merged.written.len(),
        failed_sources: merged.failed_sources.len(),
        moved_files,
    })
}

/// inelastic.csv of a run with the inelastic stage: each record's rows taken from its
/// shard's file in the whole run's record `order` ((input, shard, position in the shard's
/// `written`)). A shard's file holds its written records' rows in that order, less those
/// whose inelastic spectra failed or that have none (a record of zeros), which are passed
/// over. Nothing for a run without the
/// stage.
fn merge_inelastic(
    shards: &[(PathBuf, Manifest)],
    layout: &RunLayout,
    order: &[(usize, usize, usize)],
    unit: LengthUnit,
) -> Result<(), MergeError> {
    if shards[0].1.settings.inelastic.is_none() {
        return Ok(());
    }
    let mut rows_in = Vec::new();
    for (dir, _) in shards {
        let rows = RecordRows::open(&RunLayout::new(dir).inelastic_csv())?;
        // Before `uy_<L>`/`um_<L>` the columns were metres whatever the unit.
        rows.expect_header(
            &inelastic_csv::columns(unit),
            "the shard was written by an earlier quakespec; compute it again",
        )?;
        rows_in.push(rows);
    }
    let mut out = InelasticCsvWriter::create(&layout.inelastic_csv(), unit)?;
    for &(_, s, p) in order {
        if let Some(rows) = rows_in[s].take_if_next(&shards[s].1.written[p].id)? {
            out.write_raw(&rows)?;
        }
    }
    // Every row must have found its record: rows left over mean the file and run.json
    // disagree (the folder was changed after the run).
    for (s, rows) in rows_in.iter_mut().enumerate() {
        if let Some((id, _)) = rows.next_record()? {
            return Err(MergeError::Output(OutputError::Parse {
                path: RunLayout::new(&shards[s].0).inelastic_csv(),
                line: 0,
                message: format!(
                    "record '{id}' has inelastic rows out of run.json's order or is not in \
                     it: the folder was changed after the run; compute this shard again"
                ),
            }));
        }
    }
    out.finish()?;
    Ok(())
}

/// rotd.csv and pairs.csv of a pairing run: the shards' pair rows interleaved in the whole
/// run's order (by the input each pair was completed at, then in a shard's own order), as
/// the unsharded run writes them. Nothing for a run that did not pair.
fn merge_pairs(
    shards: &[(PathBuf, Manifest)],
    layout: &RunLayout,
    unit: LengthUnit,
) -> Result<Vec<WrittenPair>, MergeError> {
    if shards[0].1.settings.pairs == "none" {
        return Ok(Vec::new());
    }
    let mut order: Vec<(usize, usize, usize)> = Vec::new();
    for (s, (_, m)) in shards.iter().enumerate() {
        order.extend(m.pairs.iter().enumerate().map(|(p, w)| (w.input, s, p)));
    }
    order.sort_unstable();
    let mut ids = HashSet::new();
    let mut rotd_in = Vec::new();
    let mut pairs_in = Vec::new();
    for (dir, _) in shards {
        let l = RunLayout::new(dir);
        rotd_in.push(RecordRows::open(&l.rotd_csv())?);
        pairs_in.push(RecordRows::open(&l.pairs_csv())?);
    }
    let mut rotd_out = RotdCsvWriter::create(&layout.rotd_csv(), unit)?;
    let mut pairs_out = PairsCsvWriter::create(&layout.pairs_csv(), unit)?;
    let mut written = Vec::with_capacity(order.len());
    for &(_, s, p) in &order {
        let w = &shards[s].1.pairs[p];
        if !ids.insert(w.id.as_str()) {
            return Err(MergeError::DuplicatePair(w.id.clone()));
        }
        rotd_out.write_raw(&rotd_in[s].take(&w.id)?)?;
        pairs_out.write_raw(&pairs_in[s].take(&w.id)?)?;
        written.push(w.clone());
    }
    rotd_out.finish()?;
    pairs_out.finish()?;
    Ok(written)
}

/// The shards' manifests, checked to be every shard of one finished run, in shard order.
fn read_shards(dirs: &[PathBuf], out: &Path) -> Result<Vec<(PathBuf, Manifest)>, MergeError> {
    let same_dir = |a: &Path, b: &Path| match (a.canonicalize(), b.canonicalize()) {
        (Ok(a), Ok(b)) => a == b,
        _ => false,
    };
    let mut shards: Vec<(PathBuf, Manifest)> = Vec::new();
    for dir in dirs {
        if same_dir(dir, out) {
            return Err(MergeError::OutIsAShard(out.to_path_buf()));
        }
        let m = RunJson::read(&RunLayout::new(dir).run_json())?
            .ok_or_else(|| MergeError::NotARun(dir.clone()))?;
        if m.status != Status::Complete {
            return Err(MergeError::Unfinished {
                dir: dir.clone(),
                shard: m.shard,
                status: format!("{:?}", m.status).to_lowercase(),
            });
        }
        if let Some((first_dir, first)) = shards.first() {
            let other = |why: String| MergeError::OtherRun {
                dir: dir.clone(),
                first: first_dir.clone(),
                why,
            };
            let diff = m
                .settings
                .differences(&first.settings, ("in this shard", "in the first"));
            if !diff.is_empty() {
                return Err(other(format!("options differ ({})", diff.join("; "))));
            }
            if m.shard.count != first.shard.count {
                return Err(other(format!(
                    "it is one of {} shards, not {}",
                    m.shard.count, first.shard.count
                )));
            }
            if (m.run_inputs, &m.run_digest) != (first.run_inputs, &first.run_digest) {
                return Err(other(format!(
                    "its inputs differ ({} files, digest {}, against {} files, digest {})",
                    m.run_inputs, m.run_digest, first.run_inputs, first.run_digest
                )));
            }
        }
        if let Some((d, _)) = shards.iter().find(|(_, s)| s.shard.index == m.shard.index) {
            return Err(MergeError::Repeated {
                index: m.shard.index,
                count: m.shard.count,
                a: d.clone(),
                b: dir.clone(),
            });
        }
        shards.push((dir.clone(), m));
    }
    let Some(count) = shards.first().map(|(_, m)| m.shard.count) else {
        return Err(MergeError::Missing {
            missing: "all".into(),
            count: 0,
        });
    };
    let missing: Vec<String> = (0..count)
        .filter(|i| !shards.iter().any(|(_, m)| m.shard.index == *i))
        .map(|i| format!("{i}/{count}"))
        .collect();
    if !missing.is_empty() {
        return Err(MergeError::Missing {
            missing: missing.join(", "),
            count,
        });
    }
    shards.sort_by_key(|(_, m)| m.shard.index);
    Ok(shards)
}

/// Move every file of folder `from` into `to` (renamed; copied where the two are on
/// different file systems). A missing `from` moves nothing: a merge run again after its
/// files moved.
fn move_files(from: &Path, to: &Path) -> Result<usize, MergeError> {
    let Ok(entries) = std::fs::read_dir(from) else {
        return Ok(0);
    };
    std::fs::create_dir_all(to).map_err(|e| OutputError::io(to, e))?;
    let mut n = 0;
    for e in entries {
        let e = e.map_err(|e| OutputError::io(from, e))?;
        let (src, dst) = (e.path(), to.join(e.file_name()));
        let moved = std::fs::rename(&src, &dst)
            .or_else(|_| std::fs::copy(&src, &dst).and_then(|_| std::fs::remove_file(&src)));
        moved.map_err(|source| MergeError::Move {
            path: src.clone(),
            to: to.to_path_buf(),
            source,
        })?;
        n += 1;
    }
    let _ = std::fs::remove_dir(from);
    Ok(n)
}
