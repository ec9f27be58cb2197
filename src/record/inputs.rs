//! From the paths on the command line to the files a run reads, and reading one of them.
//!
//! [`expand_inputs`] walks folders (with walkdir: symlinks followed, loops detected and
//! reported once), keeps each file once however often it is reached (named twice, through a
//! symlink, or inside a named folder too: a note says so), skips hidden files and excluded
//! folders (the run's own output), sorts what it finds by name so runs are reproducible, and
//! reports a named path that is missing or unreadable as a failure without stopping the
//! others. Each [`InputFile`] says whether the user named it.
//!
//! [`read_input`] reads one expanded file: a plain file gives one [`SourceOutcome`], an
//! archive one per member (plus a failure when it is damaged). It holds no state, so a
//! run calls it from many threads at once.

use std::collections::HashMap;
use std::collections::hash_map::Entry;
use std::io::{Read, Seek, SeekFrom};
use std::path::{Path, PathBuf};

use super::archive::{self, DETECT_BYTES};
use super::{FileOutcome, ReadError, ReadOptions, read_bytes, read_open_file};

/// One file to read.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct InputFile {
    pub path: PathBuf,
    /// The user named this file (rather than a folder it was found in). A named file that is
    /// not a record is a failure; one found in a folder is counted as "not a record".
    pub named: bool,
}

/// Something worth telling the user about the expansion that is not a failure.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct InputNote {
    pub path: PathBuf,
    pub message: String,
}

impl std::fmt::Display for InputNote {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "{}: {}", self.path.display(), self.message)
    }
}

/// What [`expand_inputs`] found.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct ExpandedInputs {
    /// In command-line order; inside a folder, sorted by path.
    pub files: Vec<InputFile>,
    /// Files reached twice, symlink loops, special files skipped.
    pub notes: Vec<InputNote>,
    /// Named paths that are missing or unreadable, folders that cannot be listed.
    pub failures: Vec<ReadError>,
}

/// What one plain file or archive member is.
#[derive(Debug)]
pub struct SourceOutcome {
    /// The file's path, or `archive.zip!dir/member.AT2` for an archive member.
    pub source: PathBuf,
    /// The user named this source itself (a named plain file, or a named `.gz` of one
    /// file); archive members and files in folders are found.
    pub named: bool,
    pub outcome: FileOutcome,
}

/// Identity of a file: device and inode on Unix (hard links and symlinks included), the
/// canonical path elsewhere.
#[derive(Debug, Clone, PartialEq, Eq, Hash)]
enum FileId {
    #[cfg(unix)]
    Inode(u64, u64),
    #[cfg_attr(unix, allow(dead_code))]
    Path(PathBuf),
}

fn file_id(path: &Path, meta: &std::fs::Metadata) -> FileId {
    #[cfg(unix)]
    {
        use std::os::unix::fs::MetadataExt;
        let _ = path;
        FileId::Inode(meta.dev(), meta.ino())
    }
    #[cfg(not(unix))]
    {
        let _ = meta;
        FileId::Path(std::fs::canonicalize(path).unwrap_or_else(|_| path.to_path_buf()))
    }
}

fn hidden(name: &std::ffi::OsStr) -> bool {
    name.to_string_lossy().starts_with('.')
}

/// Files reached again by one command-line input, for one note per input.
#[derive(Default)]
struct Repeats {
    count: usize,
    first: Option<(PathBuf, PathBuf)>,
}

/// Expand the command line's paths into files. `exclude`: folders not to walk into when they
/// are found inside an input folder (the run's output folder); those that do not exist are
/// ignored. A path named here is kept even when it lies in an excluded folder.
pub fn expand_inputs(inputs: &[PathBuf], exclude: &[PathBuf]) -> ExpandedInputs {
    let excluded: Vec<FileId> = exclude
        .iter()
        .filter_map(|p| std::fs::metadata(p).ok().map(|m| file_id(p, &m)))
        .collect();
    let mut out = ExpandedInputs::default();
    let mut seen: HashMap<FileId, usize> = HashMap::new();
    let mut loops_noted: Vec<PathBuf> = Vec::new();
    for input in inputs {
        let mut repeats = Repeats::default();
        let mut add = |out: &mut ExpandedInputs, path: PathBuf, id: FileId, named: bool| match seen
            .entry(id)
        {
            Entry::Vacant(v) => {
                v.insert(out.files.len());
                out.files.push(InputFile { path, named });
            }
            Entry::Occupied(o) => {
                let kept = &mut out.files[*o.get()];
                kept.named |= named;
                repeats.count += 1;
                if repeats.first.is_none() {
                    repeats.first = Some((path, kept.path.clone()));
                }
            }
        };
        let meta = match std::fs::metadata(input) {
            Ok(m) => m,
            Err(e) => {
                out.failures.push(ReadError::new(
                    input,
                    None,
                    format!("cannot open this input: {e}"),
                ));
                continue;
            }
        };
        if meta.is_file() {
            add(&mut out, input.clone(), file_id(input, &meta), true);
        } else if meta.is_dir() {
            walk(input, &excluded, &mut out, &mut loops_noted, &mut add);
        } else {
            out.failures.push(ReadError::new(
                input,
                None,
                "not a regular file or a folder (a device, socket or pipe): give record files \
                 or folders",
            ));
        }
        match repeats.first.take() {
            Some((again, kept)) if repeats.count == 1 => out.notes.push(InputNote {
                path: again,
                message: format!(
                    "is the same file as {} (given twice, or reached through a link): read once",
                    kept.display()
                ),
            }),
            Some((again, kept)) => out.notes.push(InputNote {
                path: input.clone(),
                message: format!(
                    "{} files here were already reached through another input or link (e.g. \
                     {} is {}): each is read once",
                    repeats.count,
                    again.display(),
                    kept.display()
                ),
            }),
            None => {}
        }
    }
    out
}

fn walk(
    root: &Path,
    excluded: &[FileId],
    out: &mut ExpandedInputs,
    loops_noted: &mut Vec<PathBuf>,
    add: &mut dyn FnMut(&mut ExpandedInputs, PathBuf, FileId, bool),
) {
    let walker = walkdir::WalkDir::new(root)
        .follow_links(true)
        .sort_by_file_name()
        .into_iter()
        .filter_entry(|e| {
            if e.depth() == 0 {
                return true;
            }
            if hidden(e.file_name()) {
                return false;
            }
            !(e.file_type().is_dir()
                && !excluded.is_empty()
                && e.metadata()
                    .is_ok_and(|m| excluded.contains(&file_id(e.path(), &m))))
        });
    for entry in walker {
        match entry {
            Ok(e) => {
                let ft = e.file_type();
                if ft.is_dir() {
                    continue;
                }
                if !ft.is_file() {
                    out.notes.push(InputNote {
                        path: e.path().to_path_buf(),
                        message: "not a regular file (a device, socket or pipe): skipped".into(),
                    });
                    continue;
                }
                match e.metadata() {
                    Ok(m) => add(out, e.path().to_path_buf(), file_id(e.path(), &m), false),
                    Err(err) => out.failures.push(ReadError::new(
                        e.path(),
                        None,
                        format!("cannot read: {err}"),
                    )),
                }
            }
            Err(err) => {
                let path = err.path().unwrap_or(root).to_path_buf();
                if let Some(ancestor) = err.loop_ancestor() {
                    if !loops_noted.contains(&path) {
                        out.notes.push(InputNote {
                            message: format!(
                                "a symlink loop (it leads back to {}): not followed",
                                ancestor.display()
                            ),
                            path: path.clone(),
                        });
                        loops_noted.push(path);
                    }
                } else if err
                    .io_error()
                    .is_some_and(|e| e.kind() == std::io::ErrorKind::NotFound && err.depth() > 0)
                {
                    // A dangling symlink, or a file removed while the folder was walked.
                    out.notes.push(InputNote {
                        path,
                        message: "a link to nothing (or a file removed meanwhile): skipped".into(),
                    });
                } else {
                    let why = err
                        .io_error()
                        .map_or_else(|| err.to_string(), |e| e.to_string());
                    out.failures
                        .push(ReadError::new(&path, None, format!("cannot read: {why}")));
                }
            }
        }
    }
}

/// Read one expanded input: a plain file (one outcome) or an archive (one outcome per member
/// that is a file, plus a failure naming the archive when it is damaged), each passed to
/// `each` as soon as it is read, so an archive of thousands of records is never all in
/// memory. Archives are told by their signature, else by their name (.gz, .zip, .tar,
/// .tar.gz, .tgz).
pub fn read_input_each(input: &InputFile, opts: &ReadOptions, each: &mut dyn FnMut(SourceOutcome)) {
    let path = &input.path;
    let mut fail = |e: ReadError| {
        each(SourceOutcome {
            source: path.clone(),
            named: input.named,
            outcome: FileOutcome::Failed(e),
        })
    };
    let mut file = match std::fs::File::open(path) {
        Ok(f) => f,
        Err(e) => return fail(ReadError::new(path, None, format!("cannot read: {e}"))),
    };
    let mut head = Vec::with_capacity(DETECT_BYTES);
    if let Err(e) = (&mut file).take(DETECT_BYTES as u64).read_to_end(&mut head) {
        return fail(ReadError::new(path, None, format!("cannot read: {e}")));
    }
    match archive::detect(path, &head) {
        Some(kind) => {
            if let Err(e) = file.seek(SeekFrom::Start(0)) {
                return fail(ReadError::new(path, None, format!("cannot read: {e}")));
            }
            let reader = std::io::BufReader::new(file);
            archive::read_archive(path, kind, reader, input.named, opts, each);
        }
        None => {
            // The same handle from its start: a plain file is opened once here.
            let bytes = file
                .seek(SeekFrom::Start(0))
                .map_err(|e| ReadError::new(path, None, format!("cannot read: {e}")))
                .and_then(|_| read_open_file(path, file));
            each(SourceOutcome {
                source: path.clone(),
                named: input.named,
                outcome: match bytes {
                    Ok(bytes) => read_bytes(path, &bytes, opts),
                    Err(e) => FileOutcome::Failed(e),
                },
            });
        }
    }
}

/// [`read_input_each`], the outcomes collected.
pub fn read_input(input: &InputFile, opts: &ReadOptions) -> Vec<SourceOutcome> {
    let mut out = Vec::new();
    read_input_each(input, opts, &mut |o| out.push(o));
    out
}
