//! `--pairs FILE`: a CSV `pair,h1,h2` naming the pairs by record id or by file path.

use std::collections::HashMap;
use std::path::{Path, PathBuf};

use super::PairError;

/// One name in the file: a record id, or the path of a one-channel file.
#[derive(Debug, Clone)]
pub(super) struct Name {
    /// As written.
    pub text: String,
    /// The file it names, canonical, when it names an existing file (relative to the
    /// current folder, else to the pairs file's folder).
    pub path: Option<PathBuf>,
}

/// One line of the file.
#[derive(Debug, Clone)]
pub(super) struct Row {
    /// 1-based line in the file.
    pub line: usize,
    /// The pair id the file gives; `None` where the column is empty (the id is then made
    /// from the record ids, as for `auto`).
    pub pair: Option<String>,
    pub names: [Name; 2],
}

fn err(path: &Path, line: Option<usize>, message: impl Into<String>) -> PairError {
    PairError::File {
        path: path.to_path_buf(),
        line,
        message: message.into(),
    }
}

/// A name with a folder separator cannot be a record id (ids are file names): it must name
/// a file. Archive members (`a.zip!x.AT2`) are matched by the text itself.
fn must_be_a_path(text: &str) -> bool {
    (text.contains('/') || text.contains('\\')) && !text.contains('!')
}

fn resolve(text: &str, dir: &Path) -> Option<PathBuf> {
    let as_given = Path::new(text);
    let candidates = [as_given.to_path_buf(), dir.join(as_given)];
    candidates
        .iter()
        .filter(|p| p.is_file())
        .find_map(|p| std::fs::canonicalize(p).ok())
}

/// Read and check the pairs file: the header `pair,h1,h2`, then one pair a line, each with
/// two different names, no pair id twice, no record in two pairs. Blank lines and lines
/// starting with `#` are skipped.
pub(super) fn read(path: &Path) -> Result<Vec<Row>, PairError> {
    let bytes = std::fs::read(path)
        .map_err(|e| err(path, None, format!("cannot read the pairs file: {e}")))?;
    let dir = path.parent().unwrap_or(Path::new("."));
    let mut reader = csv::ReaderBuilder::new()
        .has_headers(false)
        .flexible(true)
        .trim(csv::Trim::All)
        .comment(Some(b'#'))
        .from_reader(bytes.as_slice());
    let bytes = bytes.as_slice();
    let mut rows = Vec::new();
    let mut header_seen = false;
    // Lower-cased pair ids and names already used, with their line.
    let mut pair_lines: HashMap<String, usize> = HashMap::new();
    let mut name_lines: HashMap<String, usize> = HashMap::new();
    // The line a record starts on. csv's own line count leaves out the comment and blank
    // lines it skips, and its byte position is where it began skipping them: so from that
    // position, step over blank and comment lines to the record's own.
    let lines: Vec<&[u8]> = bytes.split(|&b| b == b'\n').collect();
    let skipped = |l: &[u8]| {
        let t = l.trim_ascii();
        t.is_empty() || t.starts_with(b"#")
    };
    let line_at = |p: &csv::Position| {
        let end = (p.byte() as usize).min(bytes.len());
        let mut line = memchr::memchr_iter(b'\n', &bytes[..end]).count() + 1;
        while line < lines.len() && skipped(lines[line - 1]) {
            line += 1;
        }
        line
    };
    for result in reader.records() {
        let record = result.map_err(|e| {
            let line = e.position().map(line_at);
            err(path, line, format!("not readable as CSV: {e}"))
        })?;
        let line = record.position().map_or(0, line_at);
        if record.iter().all(str::is_empty) {
            continue;
        }
        if !header_seen {
            let fields: Vec<String> = record.iter().map(str::to_ascii_lowercase).collect();
            if fields != ["pair", "h1", "h2"] {
                return Err(err(
                    path,
                    Some(line),
                    format!(
                        "the first line should be the header 'pair,h1,h2', not '{}'",
                        record.iter().collect::<Vec<_>>().join(",")
                    ),
                ));
            }
            header_seen = true;
            continue;
        }
        if record.len() != 3 {
            return Err(err(
                path,
                Some(line),
                format!(
                    "{} field(s): each line is pair,h1,h2 (the pair's id, which may be \
                     empty, then two record ids or file paths)",
                    record.len()
                ),
            ));
        }
        let pair = (!record[0].is_empty()).then(|| record[0].to_string());
        if let Some(p) = &pair
            && let Some(first) = pair_lines.insert(p.to_lowercase(), line)
        {
            return Err(err(
                path,
                Some(line),
                format!("pair id '{p}' is already given on line {first}: give each pair its own"),
            ));
        }
        let mut names = Vec::with_capacity(2);
        for (col, text) in [("h1", &record[1]), ("h2", &record[2])] {
            if text.is_empty() {
                return Err(err(
                    path,
                    Some(line),
                    format!("{col} is empty: name a record by its id or its file's path"),
                ));
            }
            let resolved = resolve(text, dir);
            if resolved.is_none() && must_be_a_path(text) {
                return Err(err(
                    path,
                    Some(line),
                    format!(
                        "{col} '{text}' is not a file (looked for from the current folder \
                         and from {}'s folder), and a name with a folder is no record id",
                        path.display()
                    ),
                ));
            }
            names.push(Name {
                text: text.to_string(),
                path: resolved,
            });
        }
        let key = |n: &Name| match &n.path {
            Some(p) => format!("path:{}", p.display()),
            None => format!("id:{}", n.text.to_lowercase()),
        };
        if key(&names[0]) == key(&names[1]) {
            return Err(err(
                path,
                Some(line),
                format!(
                    "h1 and h2 both name '{}': a pair is two different records",
                    names[0].text
                ),
            ));
        }
        for n in &names {
            if let Some(first) = name_lines.insert(key(n), line) {
                return Err(err(
                    path,
                    Some(line),
                    format!(
                        "'{}' is already in the pair on line {first}: a record belongs to one \
                         pair at most",
                        n.text
                    ),
                ));
            }
        }
        let [a, b]: [Name; 2] = names.try_into().expect("two names");
        rows.push(Row {
            line,
            pair,
            names: [a, b],
        });
    }
    if !header_seen {
        return Err(err(
            path,
            None,
            "the pairs file is empty: give the header 'pair,h1,h2' and a line per pair",
        ));
    }
    Ok(rows)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn write(dir: &Path, text: &str) -> PathBuf {
        let p = dir.join("pairs.csv");
        std::fs::write(&p, text).unwrap();
        p
    }

    fn file_error(r: Result<Vec<Row>, PairError>) -> (Option<usize>, String) {
        match r {
            Err(PairError::File { line, message, .. }) => (line, message),
            other => panic!("expected a file error, got {other:?}"),
        }
    }

    #[test]
    fn ids_paths_comments_and_blank_pair_ids() {
        let dir = tempfile::tempdir().unwrap();
        std::fs::write(dir.path().join("a.AT2"), "x").unwrap();
        let p = write(
            dir.path(),
            "Pair,H1,H2\n# a comment\n\nP1, X_1 ,X_3\n,a.AT2,Y\n",
        );
        let rows = read(&p).unwrap();
        assert_eq!(rows.len(), 2);
        assert_eq!(rows[0].line, 4);
        assert_eq!(rows[0].pair.as_deref(), Some("P1"));
        assert_eq!(rows[0].names[0].text, "X_1");
        assert!(rows[0].names[0].path.is_none());
        assert_eq!(rows[1].pair, None);
        // Found relative to the pairs file's folder.
        assert_eq!(
            rows[1].names[0].path.as_deref(),
            Some(
                std::fs::canonicalize(dir.path().join("a.AT2"))
                    .unwrap()
                    .as_path()
            )
        );
    }

    #[test]
    fn errors_name_the_line() {
        let dir = tempfile::tempdir().unwrap();
        for (text, line, needle) in [
            ("a,b,c\nP,X,Y\n", Some(1), "header"),
            ("pair,h1,h2\nP,X\n", Some(2), "2 field(s)"),
            ("pair,h1,h2\nP,X,\n", Some(2), "h2 is empty"),
            ("pair,h1,h2\nP,X,x\n", Some(2), "both name"),
            (
                "pair,h1,h2\nP,X,Y\np,Z,W\n",
                Some(3),
                "already given on line 2",
            ),
            (
                "pair,h1,h2\nP,X,Y\nQ,Z,Y\n",
                Some(3),
                "already in the pair on line 2",
            ),
            ("pair,h1,h2\nP,no/such.AT2,Y\n", Some(2), "not a file"),
            ("", None, "empty"),
            ("# only a comment\n", None, "empty"),
        ] {
            let (got_line, message) = file_error(read(&write(dir.path(), text)));
            assert_eq!(got_line, line, "{text:?}: {message}");
            assert!(message.contains(needle), "{text:?}: {message}");
        }
        let (line, message) = file_error(read(&dir.path().join("missing.csv")));
        assert_eq!(line, None);
        assert!(message.contains("cannot read"), "{message}");
    }
}
