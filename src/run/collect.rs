//! All the records of a set of inputs, in memory: what commands that analyse a suite of
//! records whole (`quakespec rha`) read, with the records named, failed and skipped as
//! `compute` would (the same expansion of folders and archives, the same ids, the same
//! rule that a named file which is not a record is a failure). `compute` itself streams
//! batches instead ([`super::execute`]), as a run may hold 20,000 records.

use std::collections::HashMap;
use std::path::PathBuf;

use rayon::prelude::*;

use super::execute::{id_plan, member_name};
use super::ids::make_unique;
use crate::record::{self, FileOutcome, ReadOptions, Record};

/// What reading the inputs gave.
#[derive(Debug, Default)]
pub struct Collected {
    /// Every record, in input order (folders sorted by path, archives in member order).
    pub records: Vec<Record>,
    /// (source, message) of every input that failed: unreadable, damaged, or named on the
    /// command line but not a record.
    pub failures: Vec<(String, String)>,
    /// (source, reason) of files found in folders or archives that are not records.
    pub not_records: Vec<(String, String)>,
    /// Worth saying, not problems (a file reached twice).
    pub notes: Vec<String>,
}

/// Read every record of `inputs` (files, folders walked recursively, archives), leaving
/// out folders in `exclude` (the command's output folder). Files are read in parallel.
pub fn read_records(inputs: &[PathBuf], exclude: &[PathBuf], opts: &ReadOptions) -> Collected {
    let expanded = record::expand_inputs(inputs, exclude);
    let mut out = Collected {
        notes: expanded.notes.iter().map(|n| n.to_string()).collect(),
        failures: expanded
            .failures
            .iter()
            .map(|e| (e.path.display().to_string(), e.to_string()))
            .collect(),
        ..Collected::default()
    };
    let (is_archive, plan) = id_plan(&expanded.files);
    let read: Vec<_> = expanded
        .files
        .par_iter()
        .map(|f| record::read_input(f, opts))
        .collect();
    let mut ids_given: HashMap<String, usize> = HashMap::new();
    for (input, (file, outcomes)) in expanded.files.iter().zip(read).enumerate() {
        let mut cursor = 0;
        for so in outcomes {
            let source = so.source.to_string_lossy().into_owned();
            match so.outcome {
                FileOutcome::Records(mut rs) => {
                    // The run's ids, as compute gives them (run::ids).
                    let name = member_name(&file.path, &so.source, is_archive[input]);
                    if let Some(j) = plan.member_index(input, &name, cursor) {
                        cursor = j + 1;
                        plan.assign(input, j, &mut rs);
                    }
                    for r in &mut rs {
                        r.id = make_unique(&mut ids_given, &r.id);
                    }
                    out.records.extend(rs);
                }
                FileOutcome::NotRecord { reason } if so.named => out.failures.push((
                    source.clone(),
                    format!("{source}: {reason} (named on the command line, so this run fails)"),
                )),
                FileOutcome::NotRecord { reason } => {
                    out.not_records.push((source, reason.to_string()))
                }
                FileOutcome::Failed(e) => out.failures.push((source, e.to_string())),
            }
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The bundled csv folder gives its three records with compute's ids; a named file
    /// that is not a record is a failure, a missing path too.
    #[test]
    fn a_folder_a_non_record_and_a_missing_file() {
        let root = std::path::Path::new(env!("CARGO_MANIFEST_DIR"));
        let c = read_records(
            &[
                root.join("data/records/csv"),
                root.join("data/structures/chopra_5storey.csv"),
                root.join("no/such/file.AT2"),
            ],
            &[],
            &ReadOptions::default(),
        );
        let ids: Vec<&str> = c.records.iter().map(|r| r.id.as_str()).collect();
        assert_eq!(
            ids,
            [
                "Chi-Chi_1999_TCU068-090",
                "Kocaeli_1999_ATS-090",
                "elcentro_chopra"
            ]
        );
        assert_eq!(c.failures.len(), 2, "{:?}", c.failures);
        assert!(
            c.failures
                .iter()
                .any(|(s, _)| s.contains("chopra_5storey.csv"))
        );
        assert!(
            c.failures
                .iter()
                .any(|(s, _)| s.contains("no/such/file.AT2"))
        );
    }
}
