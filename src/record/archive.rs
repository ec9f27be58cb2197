//! Compressed downloads read directly: `.gz` (one file), `.zip`, `.tar`, `.tar.gz`/`.tgz`.
//!
//! PEER delivers zip archives, NIED tar.gz, people gzip single AT2 files. Each member that is
//! a file becomes a source named `archive.zip!dir/member.AT2` and is read by
//! [`read_bytes`](super::read_bytes) like a file found in a folder; a `.gz` of one file keeps
//! the archive's own path as its source (`X.AT2.gz`, whose id is X.AT2's). Directories,
//! links, hidden members and macOS's `__MACOSX/` resource forks are skipped. A member that
//! decompresses past [`MAX_FILE_BYTES`] (a zip bomb, or no record) is refused with the bound
//! stated, and the whole archive past [`MAX_ARCHIVE_BYTES`]. A damaged or truncated archive is
//! a failure naming it; the members read before the damage stay good.

use std::ffi::OsString;
use std::io::{self, Cursor, Read, Seek, SeekFrom};
use std::path::{Path, PathBuf};

use flate2::read::MultiGzDecoder;

use super::inputs::SourceOutcome;
use super::{FileOutcome, MAX_FILE_BYTES, ReadError, ReadOptions, read_bytes};

/// The most one archive may decompress to, all members together: 16 GiB. Bounds the time an
/// archive can take (an archive whose members overlap can list the same compressed bytes
/// thousands of times); NIED's and PEER's largest downloads are a few GB.
pub const MAX_ARCHIVE_BYTES: u64 = 16 << 30;

/// Kinds of archive.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ArchiveKind {
    /// One gzip-compressed file (`X.AT2.gz`).
    Gzip,
    Zip,
    Tar,
    /// A gzip-compressed tar (`.tar.gz`, `.tgz`).
    TarGz,
}

/// Bytes [`detect`] needs from the start of a file (a tar header is 512).
pub const DETECT_BYTES: usize = 512;

/// The archive kind of a file from its first bytes (at least [`DETECT_BYTES`] when the file
/// has them), else from its name; `None` for a plain file. A gzip is a tar.gz when its name
/// says so; a gzip named otherwise whose content is a tar is found by [`read_archive`].
pub fn detect(name: &Path, head: &[u8]) -> Option<ArchiveKind> {
    let lower = name
        .file_name()
        .map(|n| n.to_string_lossy().to_ascii_lowercase())
        .unwrap_or_default();
    let tar_gz_name = lower.ends_with(".tar.gz") || lower.ends_with(".tgz");
    if head.starts_with(b"\x1f\x8b") {
        return Some(if tar_gz_name {
            ArchiveKind::TarGz
        } else {
            ArchiveKind::Gzip
        });
    }
    if head.starts_with(b"PK\x03\x04") || head.starts_with(b"PK\x05\x06") {
        // Office documents are zips too, but they are classified by name, never opened.
        let office = [".xlsx", ".xlsm", ".ods", ".docx", ".odt", ".numbers"];
        return (!office.iter().any(|e| lower.ends_with(e))).then_some(ArchiveKind::Zip);
    }
    if head.get(257..262) == Some(b"ustar") {
        return Some(ArchiveKind::Tar);
    }
    // Named as an archive but without its signature: damaged; the reader says so.
    if tar_gz_name {
        Some(ArchiveKind::TarGz)
    } else if lower.ends_with(".gz") {
        Some(ArchiveKind::Gzip)
    } else if lower.ends_with(".zip") {
        Some(ArchiveKind::Zip)
    } else if lower.ends_with(".tar") {
        Some(ArchiveKind::Tar)
    } else {
        None
    }
}

/// `archive!member`, the source name of an archive member.
pub fn member_source(archive: &Path, member: &str) -> PathBuf {
    let mut s = OsString::from(archive.as_os_str());
    s.push("!");
    s.push(member);
    PathBuf::from(s)
}

/// Members skipped without a word: hidden files and folders, macOS resource forks.
fn skipped(member: &str) -> bool {
    let mut parts = member.split('/').filter(|p| !p.is_empty() && *p != ".");
    let first = parts.clone().next();
    first == Some("__MACOSX") || parts.any(|p| p.starts_with('.'))
}

/// Reads an archive's members into [`SourceOutcome`]s, one at a time, keeping the total
/// decompressed size.
struct Walker<'a> {
    archive: &'a Path,
    named: bool,
    opts: &'a ReadOptions,
    total: u64,
    each: &'a mut dyn FnMut(SourceOutcome),
    /// Listing only ([`list_members`]): the names of the members that would be read, and
    /// nothing read or passed to `each`.
    names: Option<Vec<String>>,
}

impl Walker<'_> {
    fn damaged(&mut self, after: Option<&str>, what: &dyn std::fmt::Display) {
        let at = match after {
            Some(m) => format!("damaged or truncated after member '{m}'"),
            None => "damaged or truncated".into(),
        };
        let e = ReadError::new(
            self.archive,
            None,
            format!(
                "archive {at} ({what}): download it again; members read before the damage \
                 are kept"
            ),
        );
        (self.each)(SourceOutcome {
            source: self.archive.to_path_buf(),
            named: self.named,
            outcome: FileOutcome::Failed(e),
        });
    }

    fn failed(&mut self, source: PathBuf, message: String) {
        let e = ReadError::new(&source, None, message);
        (self.each)(SourceOutcome {
            source,
            named: false,
            outcome: FileOutcome::Failed(e),
        });
    }

    /// Reads one member's content from `r`, bounded. `Err` is damage to the archive (the
    /// member could not be decompressed); a member over the bound is that member's failure.
    fn member(
        &mut self,
        name: &str,
        source: PathBuf,
        named: bool,
        claimed: Option<u64>,
        r: &mut dyn Read,
    ) -> io::Result<Continue> {
        if let Some(names) = &mut self.names {
            names.push(name.to_string());
            return Ok(Continue::Yes);
        }
        if let Some(n) = claimed
            && n > MAX_FILE_BYTES
        {
            self.failed(source, too_big_member(name, Some(n)));
            return Ok(Continue::Yes);
        }
        let mut bytes = Vec::with_capacity(claimed.unwrap_or(0).min(1 << 20) as usize);
        r.take(MAX_FILE_BYTES + 1).read_to_end(&mut bytes)?;
        // A reader that stops short of the size the header gives has hit the archive's end.
        if let Some(n) = claimed
            && (bytes.len() as u64) < n
        {
            return Err(io::Error::new(
                io::ErrorKind::UnexpectedEof,
                format!("it ends after {} of its {n} bytes", bytes.len()),
            ));
        }
        self.total = self.total.saturating_add(bytes.len() as u64);
        if self.total > MAX_ARCHIVE_BYTES {
            let e = ReadError::new(
                self.archive,
                None,
                format!(
                    "archive decompresses to more than {} GiB, quakespec's bound on one \
                     archive (a zip bomb?); stopped at member '{name}': extract it and give \
                     the folder",
                    MAX_ARCHIVE_BYTES >> 30
                ),
            );
            (self.each)(SourceOutcome {
                source: self.archive.to_path_buf(),
                named: self.named,
                outcome: FileOutcome::Failed(e),
            });
            return Ok(Continue::No);
        }
        if bytes.len() as u64 > MAX_FILE_BYTES {
            self.failed(source, too_big_member(name, None));
            return Ok(Continue::Yes);
        }
        // A gzipped file inside a tar or zip (NIED's `.NS.gz`): one level, bounded alike.
        if bytes.starts_with(b"\x1f\x8b") && name.to_ascii_lowercase().ends_with(".gz") {
            let mut plain = Vec::new();
            match MultiGzDecoder::new(&bytes[..])
                .take(MAX_FILE_BYTES + 1)
                .read_to_end(&mut plain)
            {
                Ok(_) if plain.len() as u64 > MAX_FILE_BYTES => {
                    self.failed(source, too_big_member(name, None));
                }
                Ok(_) => self.emit(source, named, &plain),
                Err(e) => self.failed(
                    source,
                    format!("member '{name}' is a damaged gzip file ({e})"),
                ),
            }
            return Ok(Continue::Yes);
        }
        self.emit(source, named, &bytes);
        Ok(Continue::Yes)
    }

    /// A member of a stream read in order (a tar, or a zip read by its local headers):
    /// read it; damage ends the archive, reported after `last`, the member before. `false`
    /// when reading the archive must stop.
    fn streamed_member(
        &mut self,
        name: &str,
        claimed: Option<u64>,
        r: &mut dyn Read,
        last: Option<&str>,
    ) -> bool {
        let source = member_source(self.archive, name);
        match self.member(name, source, false, claimed, r) {
            Ok(Continue::Yes) => true,
            Ok(Continue::No) => false,
            Err(e) => {
                self.damaged(last, &format_args!("in member '{name}': {e}"));
                false
            }
        }
    }

    fn emit(&mut self, source: PathBuf, named: bool, bytes: &[u8]) {
        let full = source.to_string_lossy();
        let member = full
            .get(self.archive.as_os_str().len() + 1..)
            .filter(|_| self.archive.as_os_str() != source.as_os_str())
            .unwrap_or("");
        let member_name = member.rsplit('/').next().unwrap_or(member);
        let outcome = if !member.is_empty()
            && super::own_file_name(&source).as_deref() != Some(member_name)
        {
            // An archive named without an archive extension ("download"): a top-level
            // member's source "download!x.AT2" does not show where the member's own name
            // starts, so it is read under a stand-in that does, then given its source back.
            let mut stand_in = OsString::from(self.archive.as_os_str());
            stand_in.push(".zip");
            let stand_in = member_source(Path::new(&stand_in), member);
            match read_bytes(&stand_in, bytes, self.opts) {
                FileOutcome::Records(mut rs) => {
                    rs.iter_mut().for_each(|r| r.source = source.clone());
                    FileOutcome::Records(rs)
                }
                FileOutcome::Failed(mut e) => {
                    e.path = source.clone();
                    FileOutcome::Failed(e)
                }
                other => other,
            }
        } else {
            read_bytes(&source, bytes, self.opts)
        };
        (self.each)(SourceOutcome {
            source,
            named,
            outcome,
        });
    }
}

enum Continue {
    Yes,
    No,
}

fn too_big_member(name: &str, claimed: Option<u64>) -> String {
    let size = match claimed {
        Some(n) => format!("says it holds {n} bytes"),
        None => "decompresses to more".into(),
    };
    format!(
        "member '{name}' {size}, more than the {} MiB quakespec reads as one record file: no \
         record is that large (a zip bomb?)",
        MAX_FILE_BYTES >> 20
    )
}

/// Read every member of the archive `archive` (of `kind`, content from `reader`), passing
/// each member's outcome, and a failure for damage, to `each` as it is read. `named` says
/// whether the user named the archive: a `.gz` of one file is that file, named alike; members
/// of a zip or tar are found, as in a folder.
pub fn read_archive<R: Read + Seek>(
    archive: &Path,
    kind: ArchiveKind,
    reader: R,
    named: bool,
    opts: &ReadOptions,
    each: &mut dyn FnMut(SourceOutcome),
) {
    let mut w = Walker {
        archive,
        named,
        opts,
        total: 0,
        each,
        names: None,
    };
    walk(&mut w, kind, reader);
}

fn walk<R: Read + Seek>(w: &mut Walker<'_>, kind: ArchiveKind, reader: R) {
    match kind {
        ArchiveKind::Zip => read_zip(w, reader),
        ArchiveKind::Tar => read_tar(w, reader),
        ArchiveKind::Gzip | ArchiveKind::TarGz => read_gzip(w, kind, reader),
    }
}

/// The names of the members [`read_archive`] would read from the file at `path`, in the
/// order it reads them (`dir/x.AT2`; for a `.gz` of one file, the file's own name), without
/// reading them as records; `None` when the file is not an archive. A zip lists from its
/// central directory; a tar must be read through (its headers sit between the members). A
/// damaged archive lists the members before the damage (reading it reports the damage).
/// A run's record ids depend on every source's name ([`crate::run::ids`]), which is what
/// this is for.
pub fn list_members(path: &Path) -> Option<Vec<String>> {
    let mut file = std::fs::File::open(path).ok()?;
    let mut head = Vec::with_capacity(DETECT_BYTES);
    (&mut file)
        .take(DETECT_BYTES as u64)
        .read_to_end(&mut head)
        .ok()?;
    let kind = detect(path, &head)?;
    use std::io::Seek as _;
    file.seek(io::SeekFrom::Start(0)).ok()?;
    let opts = ReadOptions::default();
    let mut w = Walker {
        archive: path,
        named: false,
        opts: &opts,
        total: 0,
        each: &mut |_| {},
        names: Some(Vec::new()),
    };
    walk(&mut w, kind, io::BufReader::new(file));
    w.names
}

/// [`read_archive`] of an archive in memory, outcomes collected (the fuzz target's way in).
pub fn read_archive_bytes(
    archive: &Path,
    bytes: &[u8],
    opts: &ReadOptions,
) -> Option<Vec<SourceOutcome>> {
    let kind = detect(archive, bytes)?;
    let mut out = Vec::new();
    read_archive(archive, kind, Cursor::new(bytes), true, opts, &mut |o| {
        out.push(o)
    });
    Some(out)
}

fn read_gzip<R: Read>(w: &mut Walker<'_>, kind: ArchiveKind, reader: R) {
    let mut gz = MultiGzDecoder::new(reader);
    // The first block tells a tar inside (a .tgz named otherwise) from one compressed file.
    let mut head = Vec::with_capacity(DETECT_BYTES);
    if let Err(e) = (&mut gz).take(DETECT_BYTES as u64).read_to_end(&mut head) {
        w.damaged(None, &e);
        return;
    }
    let rest = Cursor::new(head).chain(gz);
    let is_tar = |h: &[u8]| h.get(257..262) == Some(b"ustar");
    if kind == ArchiveKind::TarGz || is_tar(rest.get_ref().0.get_ref()) {
        read_tar_stream(w, rest);
        return;
    }
    let name = w
        .archive
        .file_name()
        .map(|n| n.to_string_lossy().into_owned())
        .unwrap_or_default();
    let source = w.archive.to_path_buf();
    let named = w.named;
    let mut rest = rest;
    if let Err(e) = w.member(&name, source, named, None, &mut rest) {
        w.damaged(None, &e);
    }
}

fn read_tar<R: Read>(w: &mut Walker<'_>, reader: R) {
    read_tar_stream(w, reader);
}

fn read_tar_stream<R: Read>(w: &mut Walker<'_>, reader: R) {
    let mut tar = tar::Archive::new(reader);
    let entries = match tar.entries() {
        Ok(e) => e,
        Err(e) => {
            w.damaged(None, &e);
            return;
        }
    };
    let mut last: Option<String> = None;
    for entry in entries {
        let mut entry = match entry {
            Ok(e) => e,
            Err(e) => {
                w.damaged(last.as_deref(), &e);
                return;
            }
        };
        let name = String::from_utf8_lossy(&entry.path_bytes()).replace('\\', "/");
        let kind = entry.header().entry_type();
        // Regular files only: directories, links, devices and pax/GNU headers are skipped.
        if !(kind.is_file() || kind == tar::EntryType::Continuous) || skipped(&name) {
            last = Some(name);
            continue;
        }
        let claimed = entry.header().size().ok();
        if !w.streamed_member(&name, claimed, &mut entry, last.as_deref()) {
            return;
        }
        last = Some(name);
    }
}

fn read_zip<R: Read + Seek>(w: &mut Walker<'_>, mut reader: R) {
    let mut zip = match zip::ZipArchive::new(&mut reader) {
        Ok(z) => z,
        Err(central) => {
            // No readable central directory (a truncated download): read the local headers
            // from the start, as far as they go.
            stream_after_central_error(w, &mut reader, central);
            return;
        }
    };
    for i in 0..zip.len() {
        let e = match zip.by_index(i) {
            Ok(mut file) => {
                let name = file
                    .name()
                    .map(|n| n.replace('\\', "/"))
                    .unwrap_or_else(|_| String::from_utf8_lossy(file.name_raw()).into_owned());
                if !file.is_file() || skipped(&name) {
                    continue;
                }
                let source = member_source(w.archive, &name);
                let claimed = Some(file.size());
                match w.member(&name, source.clone(), false, claimed, &mut file) {
                    Ok(Continue::Yes) => {}
                    Ok(Continue::No) => return,
                    // The central directory is whole, so one damaged member spoils only itself.
                    Err(e) => w.failed(
                        source,
                        format!(
                            "member '{name}' of this archive is damaged ({e}): download the \
                             archive again"
                        ),
                    ),
                }
                continue;
            }
            Err(e) => e,
        };
        let name = match zip.name_for_index(i) {
            Some(Ok(n)) => n.replace('\\', "/"),
            _ => format!("#{}", i + 1),
        };
        if !skipped(&name) {
            let source = member_source(w.archive, &name);
            w.failed(source, zip_member_error(&name, &e));
        }
    }
}

/// After the central directory failed: stream the local entries from the start; the
/// failure comes last, after the members that could be read.
fn stream_after_central_error<R: Read + Seek>(
    w: &mut Walker<'_>,
    reader: &mut R,
    central: zip::result::ZipError,
) {
    let mut last: Option<String> = None;
    if reader.seek(SeekFrom::Start(0)).is_err() {
        w.damaged(None, &central);
        return;
    }
    loop {
        match zip::read::read_zipfile_from_stream(reader) {
            Ok(Some(mut file)) => {
                let name = file
                    .name()
                    .map(|n| n.replace('\\', "/"))
                    .unwrap_or_else(|_| String::from_utf8_lossy(file.name_raw()).into_owned());
                if !file.is_file() || skipped(&name) {
                    drain(&mut file);
                    last = Some(name);
                    continue;
                }
                let claimed = Some(file.size()).filter(|&n| n > 0);
                if !w.streamed_member(&name, claimed, &mut file, last.as_deref()) {
                    return;
                }
                last = Some(name);
            }
            // The local entries end where the central directory starts: only that is lost.
            Ok(None) => {
                w.damaged(last.as_deref(), &central);
                return;
            }
            Err(e) => {
                let what = if last.is_none() {
                    format!("{central}; {e}")
                } else {
                    e.to_string()
                };
                w.damaged(last.as_deref(), &what);
                return;
            }
        }
    }
}

/// Skip the rest of a skipped member's data in a stream.
fn drain(r: &mut dyn Read) {
    let _ = io::copy(&mut r.take(MAX_FILE_BYTES), &mut io::sink());
}

fn zip_member_error(name: &str, e: &zip::result::ZipError) -> String {
    use zip::result::ZipError;
    match e {
        ZipError::UnsupportedArchive(m) if *m == ZipError::PASSWORD_REQUIRED => format!(
            "member '{name}' is encrypted: quakespec cannot read it; extract it with its password"
        ),
        ZipError::CompressionMethodNotSupported(m) => format!(
            "member '{name}' is compressed with zip method {m}, which quakespec does not read \
             (it reads stored and deflate): extract it, or re-zip with deflate"
        ),
        other => format!(
            "member '{name}' cannot be read ({other}): the archive is damaged; download it \
             again"
        ),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn kinds_from_signatures_then_names() {
        let p = Path::new;
        assert_eq!(
            detect(p("x.AT2.gz"), b"\x1f\x8b\x08"),
            Some(ArchiveKind::Gzip)
        );
        assert_eq!(
            detect(p("a.tgz"), b"\x1f\x8b\x08"),
            Some(ArchiveKind::TarGz)
        );
        assert_eq!(
            detect(p("a.TAR.GZ"), b"\x1f\x8b\x08"),
            Some(ArchiveKind::TarGz)
        );
        assert_eq!(detect(p("download"), b"PK\x03\x04"), Some(ArchiveKind::Zip));
        assert_eq!(detect(p("book.xlsx"), b"PK\x03\x04"), None);
        let mut tar = vec![0u8; 512];
        tar[257..262].copy_from_slice(b"ustar");
        assert_eq!(detect(p("noext"), &tar), Some(ArchiveKind::Tar));
        // A name without the signature: damaged, and the reader says so.
        assert_eq!(detect(p("cut.zip"), b"garbage"), Some(ArchiveKind::Zip));
        assert_eq!(detect(p("x.AT2"), b"PEER NGA"), None);
    }

    #[test]
    fn member_names() {
        assert_eq!(
            member_source(Path::new("d/a.zip"), "x/y.AT2"),
            PathBuf::from("d/a.zip!x/y.AT2")
        );
        assert!(skipped("__MACOSX/x/._y.AT2"));
        assert!(skipped("x/.hidden/y.AT2"));
        assert!(skipped(".DS_Store"));
        assert!(!skipped("./x/y.AT2"));
        assert!(!skipped("x/y.AT2"));
    }
}
