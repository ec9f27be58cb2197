//! Record ids for a whole run, the same whichever shard computes a record.
//!
//! An id is the file name minus the extensions that only name the format
//! ([`record::record_id`]). Two sources can give the same name (`a/x.AT2` and `b/x.AT2`), so
//! a run makes them unique, in input order: the second is `x~2`. A shard reads only its own
//! files, yet must give `x~2` exactly as the whole run would; so the rule depends only on
//! what every shard knows, the *names* of every source in the run (every input file, and
//! every member of every archive, which archives list without decompressing their records):
//!
//! 1. Every source name gets its base id; base ids are made unique over the whole run in
//!    input order (sources sorted by path, archive members in archive order): `x`, `x~2`.
//! 2. A file with several channels (CSMIP V2) gives `<source id>_<n>`; such a channel id
//!    that meets a source id of the run, or an id already given in the same file, takes the
//!    next free `~k`. Channels depend only on their own file, so this is shard-independent
//!    too.

use std::collections::{HashMap, HashSet};
use std::path::Path;

use crate::record::{self, Record};

/// The source ids of a run, from the names of all its sources.
#[derive(Debug, Clone, Default)]
pub struct IdPlan {
    /// Unique id of each source: `[input][member]` (plain files have one member).
    source_ids: Vec<Vec<String>>,
    /// Every source id of the run, lower-cased, for the channel rule.
    all: HashSet<String>,
    /// The names the plan was built from.
    names: Vec<Vec<String>>,
}

impl IdPlan {
    /// `names[i]` lists the source names of input `i` in order: one name for a plain file
    /// (its path), the member paths inside the archive for an archive (`dir/x.AT2`, not
    /// `a.zip!dir/x.AT2`: the id comes from the member's own file name).
    pub fn new(names: Vec<Vec<String>>) -> Self {
        let mut seen = HashMap::new();
        let source_ids: Vec<Vec<String>> = names
            .iter()
            .map(|members| {
                members
                    .iter()
                    .map(|n| make_unique(&mut seen, &record::record_id(Path::new(n), None)))
                    .collect()
            })
            .collect();
        IdPlan {
            source_ids,
            // make_unique keeps every id it gave, lower-cased, as its keys.
            all: seen.into_keys().collect(),
            names,
        }
    }

    /// The unique id of source `member` of input `input`, if the plan has it.
    pub fn source_id(&self, input: usize, member: usize) -> Option<&str> {
        self.source_ids.get(input)?.get(member).map(String::as_str)
    }

    /// The index of the member of input `input` named `name`, the first at or after `from`
    /// (an archive can hold a name twice; its members come in listing order).
    pub fn member_index(&self, input: usize, name: &str, from: usize) -> Option<usize> {
        let names = self.names.get(input)?;
        (from..names.len()).find(|&j| names[j] == name)
    }

    /// Give the records read from one source their run ids. The readers name a record
    /// `<base id><channel suffix>` from the source's own name; the base is replaced by the
    /// source's unique id and the suffix kept, then the channel rule applied.
    pub fn assign(&self, input: usize, member: usize, records: &mut [Record]) {
        let Some(unique) = self.source_id(input, member) else {
            return;
        };
        let base = record::record_id(Path::new(&self.names[input][member]), None);
        let mut given: HashMap<String, usize> = HashMap::new();
        for r in records.iter_mut() {
            let suffix = r.id.strip_prefix(base.as_str()).unwrap_or("");
            if suffix.is_empty() {
                r.id = make_unique(&mut given, unique);
                continue;
            }
            let mut id = format!("{unique}{suffix}");
            let taken = |s: &str| {
                let s = s.to_lowercase();
                self.all.contains(&s) || given.contains_key(&s)
            };
            if taken(&id) {
                // Reserve the source ids so the channel steps past them.
                let mut k = 2;
                while taken(&format!("{id}~{k}")) {
                    k += 1;
                }
                id = format!("{id}~{k}");
            }
            r.id = make_unique(&mut given, &id);
        }
    }
}

/// A repeated id gets `~2`, `~3`, ... in order, never one already taken. Ids equal but for
/// case count as repeats (`A` then `a` gives `a~2`): their per-record files would meet on
/// a case-insensitive file system (macOS, Windows), where a run folder may be read.
pub(crate) fn make_unique(seen: &mut HashMap<String, usize>, id: &str) -> String {
    let key = id.to_lowercase();
    let mut n = *seen.get(&key).unwrap_or(&0);
    let out = loop {
        n += 1;
        let candidate = if n == 1 {
            id.to_string()
        } else {
            format!("{id}~{n}")
        };
        if n == 1 || !seen.contains_key(&candidate.to_lowercase()) {
            break candidate;
        }
    };
    seen.insert(key, n);
    seen.entry(out.to_lowercase()).or_insert(1);
    out
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::record::{Format, RecordMeta};

    fn rec(id: &str) -> Record {
        Record {
            id: id.into(),
            source: "s".into(),
            format: Format::CsmipV2,
            component: None,
            dt_s: 0.01,
            accel_mps2: vec![0.0, 1.0],
            meta: RecordMeta::default(),
        }
    }

    fn names(v: &[&[&str]]) -> Vec<Vec<String>> {
        v.iter()
            .map(|m| m.iter().map(|s| s.to_string()).collect())
            .collect()
    }

    #[test]
    fn repeated_names_take_suffixes_in_input_order() {
        let plan = IdPlan::new(names(&[
            &["a/x.AT2"],
            &["b/x.AT2"],
            &["x.AT2", "sub/y.AT2"],
            &["x~2.AT2"],
        ]));
        assert_eq!(plan.source_id(0, 0), Some("x"));
        assert_eq!(plan.source_id(1, 0), Some("x~2"));
        assert_eq!(plan.source_id(2, 0), Some("x~3"));
        assert_eq!(plan.source_id(2, 1), Some("y"));
        // A file really named x~2 does not take the id a repeat already has.
        assert_ne!(plan.source_id(3, 0), Some("x~2"));
        let case = IdPlan::new(names(&[&["A.AT2"], &["a.AT2"]]));
        assert_eq!(case.source_id(1, 0), Some("a~2"));
        let all: HashSet<_> = plan.source_ids.iter().flatten().collect();
        assert_eq!(all.len(), 5);
    }

    /// The rule must give a shard's records the ids the whole run gives them: assigning
    /// from a plan of all names, whatever subset of inputs is read, is per-input.
    #[test]
    fn ids_do_not_depend_on_which_inputs_are_read() {
        let plan = IdPlan::new(names(&[&["d/CE1.V2"], &["e/CE1.V2"], &["CE1_1.AT2"]]));
        let mut second = vec![rec("CE1_1"), rec("CE1_2")];
        plan.assign(1, 0, &mut second);
        assert_eq!(second[0].id, "CE1~2_1");
        assert_eq!(second[1].id, "CE1~2_2");
        // Channel 1 of the first file meets the file CE1_1.AT2: it steps past it.
        let mut first = vec![rec("CE1_1"), rec("CE1_2")];
        plan.assign(0, 0, &mut first);
        assert_eq!(first[0].id, "CE1_1~2");
        assert_eq!(first[1].id, "CE1_2");
        let mut file = vec![rec("CE1_1")];
        plan.assign(2, 0, &mut file);
        assert_eq!(file[0].id, "CE1_1");
    }
}
