//! Which records are horizontal pairs (`--pairs auto|none|FILE`), decided as the records
//! stream past: a run reads its records in batches and cannot hold them all.
//!
//! [`Pairer::push`] is offered every record in run order. A horizontal that may still meet
//! its partner is kept (cloned) until the partner arrives; the record that completes a pair
//! returns it as a [`ReadyPair`], owning both records. [`Pairer::finish`] lists what was
//! never paired, each with the reason, for the run's summary. Nothing here is an error
//! except what the issue makes one: a pair whose components differ in dt, or whose stated
//! azimuths are not at right angles (±1°), and a `--pairs FILE` that is wrong.
//!
//! `auto` pairs the two horizontals of one station, event and sensor location, as the
//! files say (see [`auto_group`] for the rule per format); a vertical is never paired. h1 is
//! the component of smaller azimuth where both azimuths are stated, else the first in file
//! order (one file) or name order (record ids); rotation angles run from h1 towards h2. A
//! third horizontal of a station that already has a pair is left unpaired, with that reason.
//!
//! `FILE` replaces `auto`: a CSV `pair,h1,h2` names each pair by record ids or file paths
//! (see [`file`]); its h1 is h1 as written. Records it does not name stay unpaired.
//!
//! Pair ids: the common prefix of the two record ids cut back to a whole token, without
//! trailing separators ([`pair_id_stem`]), `pair_<n>` where that is empty (n counting the
//! run's pairs from 1), made unique over the run as record ids are (`~2`). A FILE's own
//! pair ids are kept.

mod file;
mod id;

pub use id::pair_id_stem;

use std::collections::HashMap;
use std::fmt;
use std::path::{Path, PathBuf};
use std::str::FromStr;

use crate::record::{Format, Orientation, Record, own_file_name};
use crate::response::pairs::PairInput;
use crate::run::ids::make_unique;

/// `--pairs auto|none|FILE`.
#[derive(Debug, Clone, PartialEq, Eq, Default)]
pub enum PairSpec {
    /// Pair what the files say are the two horizontals of one station and event.
    #[default]
    Auto,
    /// No pairs.
    None,
    /// The pairs a CSV `pair,h1,h2` names, and only those.
    File(PathBuf),
}

impl FromStr for PairSpec {
    type Err = String;
    fn from_str(s: &str) -> Result<Self, Self::Err> {
        let t = s.trim();
        match t.to_ascii_lowercase().as_str() {
            "auto" => Ok(PairSpec::Auto),
            "none" => Ok(PairSpec::None),
            "" => Err("--pairs: give auto, none, or a CSV file of pair,h1,h2".into()),
            _ => Ok(PairSpec::File(PathBuf::from(t))),
        }
    }
}

impl fmt::Display for PairSpec {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            PairSpec::Auto => f.write_str("auto"),
            PairSpec::None => f.write_str("none"),
            PairSpec::File(p) => write!(f, "{}", p.display()),
        }
    }
}

/// A record named in a message: its file and its id (which tells channels of one file apart).
#[derive(Debug, Clone, PartialEq)]
pub struct Member {
    pub id: String,
    pub source: PathBuf,
}

impl Member {
    /// Boxed: errors carry two of them, and `PairError` stays small enough to return.
    fn of(r: &Record) -> Box<Self> {
        Box::new(Member {
            id: r.id.clone(),
            source: r.source.clone(),
        })
    }
}

impl fmt::Display for Member {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{} (record {})", self.source.display(), self.id)
    }
}

fn at_line(path: &Path, line: Option<usize>) -> String {
    match line {
        Some(l) => format!("{}:{l}", path.display()),
        None => path.display().to_string(),
    }
}

/// Why a pair could not be formed, or the pairs file not read.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum PairError {
    /// The `--pairs` file cannot be read, or one of its lines is wrong.
    #[error("{}: {message}", at_line(path, *line))]
    File {
        path: PathBuf,
        line: Option<usize>,
        message: String,
    },
    /// The two components of a pair have different time steps.
    #[error(
        "pair {pair}: {h1} has dt = {h1_dt_s} s but {h2} has dt = {h2_dt_s} s; the \
         components of a pair must share one time step: resample one to the other's dt, or \
         leave them unpaired (--pairs FILE without them)"
    )]
    DtDiffers {
        pair: String,
        h1: Box<Member>,
        h1_dt_s: f64,
        h2: Box<Member>,
        h2_dt_s: f64,
    },
    /// Both azimuths are stated and are not at right angles (90° ± 1°).
    #[error(
        "pair {pair}: {h1} points at {h1_azimuth_deg}° and {h2} at {h2_azimuth_deg}°, not at \
         right angles (90° ± 1°): rotated spectra need two orthogonal horizontals; check the \
         components the headers state, or name the pair you mean in a --pairs FILE"
    )]
    NotOrthogonal {
        pair: String,
        h1: Box<Member>,
        h1_azimuth_deg: f64,
        h2: Box<Member>,
        h2_azimuth_deg: f64,
    },
    /// The pairs file names a record whose header says it is vertical.
    #[error(
        "{}: pair {pair} names {member}, whose header says it is vertical: only horizontal \
         components can be paired",
        at_line(path, Some(*line))
    )]
    Vertical {
        path: PathBuf,
        line: usize,
        pair: String,
        member: Box<Member>,
    },
    /// The pairs file names by its path a file of several channels.
    #[error(
        "{}: '{name}' is a file of several channels ({member} is one of them): name the \
         channel by its record id instead",
        at_line(path, Some(*line))
    )]
    SeveralChannels {
        path: PathBuf,
        line: usize,
        name: String,
        member: Box<Member>,
    },
}

/// A horizontal pair, both records owned, h1 first.
#[derive(Debug, Clone, PartialEq)]
pub struct ReadyPair {
    /// Unique in the run.
    pub id: String,
    pub h1: Record,
    pub h2: Record,
    /// Azimuths as the headers state them (clockwise from north, [0, 360)).
    pub h1_azimuth_deg: Option<f64>,
    pub h2_azimuth_deg: Option<f64>,
    /// What the user should know about how the pair was formed (cut to a common length,
    /// h1 chosen by file order because the azimuths are not stated, ...).
    pub notes: Vec<String>,
}

impl ReadyPair {
    /// The number of samples both components have.
    pub fn common_npts(&self) -> usize {
        self.h1.npts().min(self.h2.npts())
    }

    /// The pair as the pair backends take it: h1's dt (h2's is the same, checked), both
    /// components cut to their common length (a note says so when their lengths differ).
    pub fn input(&self) -> PairInput {
        let n = self.common_npts();
        PairInput {
            id: self.id.clone(),
            dt_s: self.h1.dt_s,
            h1_mps2: self.h1.accel_mps2[..n].to_vec(),
            h2_mps2: self.h2.accel_mps2[..n].to_vec(),
        }
    }

    /// [`ReadyPair::input`] without copying the samples.
    pub fn into_input(self) -> PairInput {
        let n = self.common_npts();
        let mut h1 = self.h1.accel_mps2;
        let mut h2 = self.h2.accel_mps2;
        h1.truncate(n);
        h2.truncate(n);
        PairInput {
            id: self.id,
            dt_s: self.h1.dt_s,
            h1_mps2: h1,
            h2_mps2: h2,
        }
    }
}

/// A record never paired, or a name in a pairs file that matched no record.
#[derive(Debug, Clone, PartialEq)]
pub struct Unpaired {
    /// The record's id; for a name in a pairs file that no record matched, the name.
    pub record_id: String,
    /// The record's source; for a name that matched no record, the pairs file.
    pub source: PathBuf,
    pub reason: String,
}

impl Unpaired {
    fn of(r: &Record, reason: String) -> Self {
        Unpaired {
            record_id: r.id.clone(),
            source: r.source.clone(),
            reason,
        }
    }
}

/// A record kept until its partner arrives, with its place in the run (file order for
/// records of one file).
#[derive(Debug, Clone)]
struct Held {
    record: Record,
    seq: u64,
}

/// `auto`'s state: per group (station, event, location), the horizontal waiting for its
/// partner, and the groups already paired (or failed), with what happened.
#[derive(Debug, Default)]
struct AutoState {
    pending: HashMap<String, Held>,
    closed: HashMap<String, String>,
}

/// One line of a pairs file, as records arrive.
#[derive(Debug)]
struct FileSlot {
    row: file::Row,
    held: [Option<Held>; 2],
    done: bool,
}

#[derive(Debug)]
struct FileState {
    path: PathBuf,
    slots: Vec<FileSlot>,
    /// Lower-cased record id -> (slot, h1 = 0 / h2 = 1).
    by_id: HashMap<String, (usize, usize)>,
    /// Canonical file path -> (slot, side).
    by_path: HashMap<PathBuf, (usize, usize)>,
    /// The name as written, matched against a record's source as it is displayed (archive
    /// members `a.zip!x.AT2`, which no file system path names).
    by_text: HashMap<String, (usize, usize)>,
}

#[derive(Debug)]
enum Mode {
    Auto(AutoState),
    None,
    File(FileState),
}

/// Decides the pairs of a run, record by record (see the module doc).
#[derive(Debug)]
pub struct Pairer {
    mode: Mode,
    seq: u64,
    /// Pair ids given, for [`make_unique`].
    ids: HashMap<String, usize>,
    n_pairs: usize,
    unpaired: Vec<Unpaired>,
}

/// The relative difference of two time steps still taken as one: headers print dt to a
/// few digits (".0100", "0.005") or give a sampling rate, so equal steps can differ in the
/// last printed digit's rounding, far below this; a real mismatch (0.01 vs 0.005) is far
/// above it.
const DT_REL_TOL: f64 = 1e-6;

/// How far from 90° two stated azimuths may be and still be a pair (issue 10: ±1°).
const ORTHOGONAL_TOL_DEG: f64 = 1.0;

impl Pairer {
    /// A pairer for `spec`; for a FILE, the file is read and checked here (errors name the
    /// file and line).
    pub fn new(spec: &PairSpec) -> Result<Self, PairError> {
        let mode = match spec {
            PairSpec::Auto => Mode::Auto(AutoState::default()),
            PairSpec::None => Mode::None,
            PairSpec::File(path) => Mode::File(file_state(path)?),
        };
        Ok(Pairer {
            mode,
            seq: 0,
            ids: HashMap::new(),
            n_pairs: 0,
            unpaired: Vec::new(),
        })
    }

    /// Offer the next record of the run. Returns the pair it completes, if any, or the error
    /// that keeps that pair from forming (dt differs, azimuths not orthogonal, a FILE naming
    /// a vertical or a multi-channel file).
    pub fn push(&mut self, record: &Record) -> Vec<Result<ReadyPair, PairError>> {
        self.seq += 1;
        let seq = self.seq;
        let held = || Held {
            record: record.clone(),
            seq,
        };
        let outcome = match &mut self.mode {
            Mode::None => return Vec::new(),
            Mode::Auto(state) => push_auto(state, record, held, &mut self.unpaired),
            Mode::File(state) => push_file(state, record, held, &mut self.unpaired),
        };
        match outcome {
            Push::Nothing => Vec::new(),
            Push::Error(e) => vec![Err(e)],
            Push::Pair(p) => {
                let PushedPair {
                    h1,
                    h2,
                    given_id,
                    notes,
                } = *p;
                vec![self.make_pair(h1, h2, given_id, notes)]
            }
        }
    }

    /// Whether record `id` is held waiting for its partner (it may still pair); false for a
    /// record that paired or that the pairer has set aside for good (vertical, a copy, not
    /// named in the pairs file).
    pub fn holds(&self, id: &str) -> bool {
        match &self.mode {
            Mode::None => false,
            Mode::Auto(state) => state.pending.values().any(|h| h.record.id == id),
            Mode::File(state) => state
                .slots
                .iter()
                .filter(|s| !s.done)
                .flat_map(|s| s.held.iter().flatten())
                .any(|h| h.record.id == id),
        }
    }

    /// What was never paired, each with its reason: records offered to [`Pairer::push`] that
    /// formed no pair (vertical, no partner read, a third horizontal of a station, not named
    /// in the FILE ...), in the order they were read, then the FILE's names that matched no
    /// record. Records of a pair that failed with an error are reported by that error only.
    /// `--pairs none` reports nothing: pairing is off.
    pub fn finish(self) -> Vec<Unpaired> {
        let mut out = self.unpaired;
        match self.mode {
            Mode::None => {}
            Mode::Auto(state) => {
                let mut waiting: Vec<Held> = state.pending.into_values().collect();
                waiting.sort_by_key(|h| h.seq);
                for h in waiting {
                    let reason = format!(
                        "no partner: no other horizontal component of {} was read",
                        describe_group(&h.record)
                    );
                    out.push(Unpaired::of(&h.record, reason));
                }
            }
            Mode::File(state) => {
                let path = state.path.display().to_string();
                for slot in state.slots.into_iter().filter(|s| !s.done) {
                    let row = &slot.row;
                    for side in 0..2 {
                        let other = &row.names[1 - side].text;
                        match &slot.held[side] {
                            Some(h) => out.push(Unpaired::of(
                                &h.record,
                                format!(
                                    "its partner '{other}', named on line {} of {path}, was \
                                     never read",
                                    row.line
                                ),
                            )),
                            None => out.push(Unpaired {
                                record_id: row.names[side].text.clone(),
                                source: state.path.clone(),
                                reason: format!(
                                    "named on line {} of {path} but no record read has this id \
                                     or file",
                                    row.line
                                ),
                            }),
                        }
                    }
                }
            }
        }
        out
    }

    /// Order, check and name a pair. `given_id`: the FILE's id for it, if any; `ordered`
    /// pairs (FILE) keep h1 as given.
    fn make_pair(
        &mut self,
        h1: Held,
        h2: Held,
        given_id: Option<String>,
        mut notes: Vec<String>,
    ) -> Result<ReadyPair, PairError> {
        let (a, b) = (&h1.record, &h2.record);
        let stem = given_id.unwrap_or_else(|| pair_id_stem(&a.id, &b.id));
        let name = if stem.is_empty() {
            format!("pair_{}", self.n_pairs + 1)
        } else {
            stem
        };
        let dt_scale = a.dt_s.abs().max(b.dt_s.abs());
        if (a.dt_s - b.dt_s).abs() > DT_REL_TOL * dt_scale {
            return Err(PairError::DtDiffers {
                pair: name,
                h1: Member::of(a),
                h1_dt_s: a.dt_s,
                h2: Member::of(b),
                h2_dt_s: b.dt_s,
            });
        }
        let (az1, az2) = (
            a.meta.orientation.azimuth_deg(),
            b.meta.orientation.azimuth_deg(),
        );
        if let (Some(x), Some(y)) = (az1, az2) {
            // 90° or 270° apart, either way round.
            let apart = (y - x).rem_euclid(180.0);
            if (apart - 90.0).abs() > ORTHOGONAL_TOL_DEG {
                return Err(PairError::NotOrthogonal {
                    pair: name,
                    h1: Member::of(a),
                    h1_azimuth_deg: x,
                    h2: Member::of(b),
                    h2_azimuth_deg: y,
                });
            }
        }
        if a.npts() != b.npts() {
            let n = a.npts().min(b.npts());
            notes.push(format!(
                "h1 {} has {} samples and h2 {} has {}: both are cut to the common {n} \
                 ({} s)",
                a.id,
                a.npts(),
                b.id,
                b.npts(),
                (n.saturating_sub(1)) as f64 * a.dt_s
            ));
        }
        self.n_pairs += 1;
        let id = make_unique(&mut self.ids, &name);
        Ok(ReadyPair {
            id,
            h1_azimuth_deg: az1,
            h2_azimuth_deg: az2,
            h1: h1.record,
            h2: h2.record,
            notes,
        })
    }
}

/// What one push did.
enum Push {
    Nothing,
    Error(PairError),
    /// Boxed: two held records are far larger than the other outcomes.
    Pair(Box<PushedPair>),
}

/// Two held records that form a pair, in h1, h2 order.
struct PushedPair {
    h1: Held,
    h2: Held,
    given_id: Option<String>,
    notes: Vec<String>,
}

fn norm(s: &str) -> String {
    s.split_whitespace()
        .collect::<Vec<_>>()
        .join(" ")
        .to_lowercase()
}

/// The record sequence number a PEER file name starts with: `RSN6_...` (NGA-West2),
/// `NGA_no_1063_...` (NGA-West1): one number per recording of one station, so the
/// components of one recording share it.
fn peer_rsn(source: &Path) -> Option<String> {
    let name = own_file_name(source)?.to_ascii_uppercase();
    let rest = name
        .strip_prefix("RSN")
        .or_else(|| name.strip_prefix("NGA_NO_"))?;
    let digits: String = rest.chars().take_while(|c| c.is_ascii_digit()).collect();
    (!digits.is_empty()).then(|| format!("rsn{digits}"))
}

/// `auto`'s group for a record: the components with one group are the horizontals of one
/// recording. `Err` is why the record cannot be paired automatically.
///
/// - PEER AT2: the RSN of the file name (else the header's event) and the header's station.
/// - SMC: the event and station (Boore's PEA2SMC keeps PEER's title among the comments).
/// - K-NET/KiK-net: station code, origin time and sensor location (KiK-net's surface
///   `.NS2/.EW2` and borehole `.NS1/.EW1` are two pairs).
/// - CSMIP V2: the file (one file holds a station's channels) and the channel's location.
/// - COSMOS V2: station, event and SEED location code.
/// - Text: never (the file says nothing of station, event or component).
pub fn auto_group(r: &Record) -> Result<String, String> {
    let m = &r.meta;
    if matches!(r.format, Format::Text1 | Format::Text2) {
        return Err(
            "a text file does not say its station, event or component: name its \
                    partner in a --pairs FILE"
                .into(),
        );
    }
    match m.orientation {
        Orientation::Vertical => {
            return Err("vertical component: only horizontal components are paired".into());
        }
        Orientation::Unknown => {
            return Err(format!(
                "the header does not say whether this component is horizontal (component \
                 '{}'): name its partner in a --pairs FILE",
                r.component.as_deref().unwrap_or("")
            ));
        }
        Orientation::Horizontal { .. } => {}
    }
    let need = |what: &str, v: &Option<String>| -> Result<String, String> {
        v.as_deref()
            .map(norm)
            .filter(|s| !s.is_empty())
            .ok_or_else(|| {
                format!("the header gives no {what}: name its partner in a --pairs FILE")
            })
    };
    let location = m.location.as_deref().map(norm).unwrap_or_default();
    Ok(match r.format {
        Format::PeerAt2 => {
            let recording = match peer_rsn(&r.source) {
                Some(rsn) => rsn,
                None => need("event (and the file name no RSN)", &m.event)?,
            };
            format!("peer|{recording}|{}", need("station", &m.station)?)
        }
        Format::Smc => format!(
            "smc|{}|{}",
            need("event", &m.event)?,
            need("station", &m.station)?
        ),
        Format::Knet => format!(
            "knet|{}|{}|{location}",
            need("station code", &m.station)?,
            need("origin time", &m.event)?
        ),
        Format::CsmipV2 => format!("csmip|{}|{location}", r.source.display()),
        Format::CosmosV2 => format!(
            "cosmos|{}|{}|{location}",
            need("station", &m.station)?,
            need("event", &m.event)?
        ),
        Format::Text1 | Format::Text2 => unreachable!("text files returned above"),
    })
}

/// The group of a record, in words, for reasons.
fn describe_group(r: &Record) -> String {
    let m = &r.meta;
    let mut s = match (&m.station, r.format) {
        (_, Format::CsmipV2) => format!("{}", r.source.display()),
        (Some(st), _) => format!("station {st}"),
        (None, _) => "this station".into(),
    };
    if r.format == Format::PeerAt2
        && let Some(rsn) = peer_rsn(&r.source)
    {
        s.push_str(&format!(", {}", rsn.to_uppercase()));
    } else if let Some(ev) = &m.event {
        s.push_str(&format!(", event {ev}"));
    }
    if let Some(loc) = &m.location {
        s.push_str(&format!(", location {loc}"));
    }
    s
}

/// Whether two records are the same component (two copies of one file, say): the same
/// stated azimuth, or, azimuths unstated, the same component text in different files.
fn same_component(a: &Record, b: &Record) -> bool {
    match (
        a.meta.orientation.azimuth_deg(),
        b.meta.orientation.azimuth_deg(),
    ) {
        (Some(x), Some(y)) => x == y,
        (None, None) => a.source != b.source && a.component == b.component,
        _ => false,
    }
}

/// h1 first: the smaller azimuth where both are stated and differ, else file order within
/// one file, else name order (ids are unique in a run, so the order is total and does not
/// depend on which record arrived first).
fn order(a: Held, b: Held) -> (Held, Held, Option<String>) {
    let (x, y) = (
        a.record.meta.orientation.azimuth_deg(),
        b.record.meta.orientation.azimuth_deg(),
    );
    if let (Some(x), Some(y)) = (x, y)
        && x != y
    {
        return if x < y { (a, b, None) } else { (b, a, None) };
    }
    let (first, second, how) = if a.record.source == b.record.source {
        let how = "in file order";
        if a.seq < b.seq {
            (a, b, how)
        } else {
            (b, a, how)
        }
    } else {
        let how = "in name order";
        let key = |h: &Held| (h.record.id.clone(), h.record.source.clone());
        if key(&a) <= key(&b) {
            (a, b, how)
        } else {
            (b, a, how)
        }
    };
    let note = format!(
        "the headers state no azimuths: h1 is {}, the first {how}",
        first.record.id
    );
    (first, second, Some(note))
}

fn push_auto(
    state: &mut AutoState,
    record: &Record,
    held: impl FnOnce() -> Held,
    unpaired: &mut Vec<Unpaired>,
) -> Push {
    let group = match auto_group(record) {
        Ok(g) => g,
        Err(reason) => {
            unpaired.push(Unpaired::of(record, reason));
            return Push::Nothing;
        }
    };
    if let Some(what) = state.closed.get(&group) {
        unpaired.push(Unpaired::of(
            record,
            format!(
                "a third horizontal component of {}: {what}",
                describe_group(record)
            ),
        ));
        return Push::Nothing;
    }
    let Some(partner) = state.pending.remove(&group) else {
        state.pending.insert(group, held());
        return Push::Nothing;
    };
    if same_component(&partner.record, record) {
        let reason = format!(
            "the same component as {} ({}), already read: two copies of one recording?",
            partner.record.id,
            partner.record.source.display()
        );
        state.pending.insert(group, partner);
        unpaired.push(Unpaired::of(record, reason));
        return Push::Nothing;
    }
    let (h1, h2, note) = order(partner, held());
    state.closed.insert(
        group,
        format!("{} and {} were paired already", h1.record.id, h2.record.id),
    );
    Push::Pair(Box::new(PushedPair {
        h1,
        h2,
        given_id: None,
        notes: note.into_iter().collect(),
    }))
}

fn file_state(path: &Path) -> Result<FileState, PairError> {
    let rows = file::read(path)?;
    let mut state = FileState {
        path: path.to_path_buf(),
        slots: Vec::with_capacity(rows.len()),
        by_id: HashMap::new(),
        by_path: HashMap::new(),
        by_text: HashMap::new(),
    };
    for (i, row) in rows.into_iter().enumerate() {
        for (side, name) in row.names.iter().enumerate() {
            match &name.path {
                Some(p) => {
                    state.by_path.insert(p.clone(), (i, side));
                }
                None => {
                    state.by_id.insert(name.text.to_lowercase(), (i, side));
                }
            }
            state.by_text.insert(name.text.clone(), (i, side));
        }
        state.slots.push(FileSlot {
            row,
            held: [None, None],
            done: false,
        });
    }
    Ok(state)
}

fn push_file(
    state: &mut FileState,
    record: &Record,
    held: impl FnOnce() -> Held,
    unpaired: &mut Vec<Unpaired>,
) -> Push {
    let by_id = state.by_id.get(&record.id.to_lowercase()).copied();
    let by_path = || {
        let text = state
            .by_text
            .get(&record.source.display().to_string())
            .copied();
        text.or_else(|| {
            if state.by_path.is_empty() {
                return None;
            }
            let canonical = std::fs::canonicalize(&record.source).ok()?;
            state.by_path.get(&canonical).copied()
        })
    };
    let (i, side, named_by_path) = match by_id {
        Some((i, side)) => (i, side, false),
        None => match by_path() {
            Some((i, side)) => (i, side, true),
            None => {
                unpaired.push(Unpaired::of(
                    record,
                    format!("not named in {}", state.path.display()),
                ));
                return Push::Nothing;
            }
        },
    };
    let slot = &mut state.slots[i];
    let pair_name = slot
        .row
        .pair
        .clone()
        .unwrap_or_else(|| format!("{} + {}", slot.row.names[0].text, slot.row.names[1].text));
    if named_by_path && record.format == Format::CsmipV2 {
        return Push::Error(PairError::SeveralChannels {
            path: state.path.clone(),
            line: slot.row.line,
            name: slot.row.names[side].text.clone(),
            member: Member::of(record),
        });
    }
    if record.meta.orientation == Orientation::Vertical {
        return Push::Error(PairError::Vertical {
            path: state.path.clone(),
            line: slot.row.line,
            pair: pair_name,
            member: Member::of(record),
        });
    }
    if slot.done || slot.held[side].is_some() {
        unpaired.push(Unpaired::of(
            record,
            format!(
                "'{}' on line {} of {} matched another record already",
                slot.row.names[side].text,
                slot.row.line,
                state.path.display()
            ),
        ));
        return Push::Nothing;
    }
    slot.held[side] = Some(held());
    if slot.held.iter().all(Option::is_some) {
        slot.done = true;
        let [a, b] = std::mem::take(&mut slot.held);
        return Push::Pair(Box::new(PushedPair {
            h1: a.expect("held"),
            h2: b.expect("held"),
            given_id: slot.row.pair.clone(),
            notes: Vec::new(),
        }));
    }
    Push::Nothing
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::record::RecordMeta;

    fn rec(id: &str, format: Format, component: &str, station: &str, event: &str) -> Record {
        Record {
            id: id.into(),
            source: format!("d/{id}.x").into(),
            format,
            component: Some(component.into()),
            dt_s: 0.01,
            accel_mps2: vec![0.0, 1.0, -1.0, 0.5],
            meta: RecordMeta {
                event: Some(event.into()),
                station: Some(station.into()),
                orientation: crate::record::orientation::from_component(component),
                ..RecordMeta::default()
            },
        }
    }

    fn smc(id: &str, component: &str) -> Record {
        rec(id, Format::Smc, component, "CARSON", "WHITTIER 1987")
    }

    fn auto() -> Pairer {
        Pairer::new(&PairSpec::Auto).unwrap()
    }

    #[test]
    fn spec_from_str() {
        assert_eq!("auto".parse::<PairSpec>(), Ok(PairSpec::Auto));
        assert_eq!(" NONE ".parse::<PairSpec>(), Ok(PairSpec::None));
        assert_eq!(
            "p.csv".parse::<PairSpec>(),
            Ok(PairSpec::File("p.csv".into()))
        );
        assert!("".parse::<PairSpec>().is_err());
        assert_eq!(PairSpec::default(), PairSpec::Auto);
    }

    #[test]
    fn none_pairs_nothing_and_reports_nothing() {
        let mut p = Pairer::new(&PairSpec::None).unwrap();
        assert!(p.push(&smc("A-CAT090", "090")).is_empty());
        assert!(p.push(&smc("A-CAT180", "180")).is_empty());
        assert!(p.finish().is_empty());
    }

    #[test]
    fn ids_are_unique_and_pair_n_where_the_prefix_is_empty() {
        let mut p = auto();
        assert!(p.push(&smc("A-CAT090", "090")).is_empty());
        let first = p.push(&smc("A-CAT180", "180")).remove(0).unwrap();
        assert_eq!(first.id, "A-CAT");
        // Another station whose ids give the same stem, and one with nothing in common.
        let other = |id: &str, c: &str| rec(id, Format::Smc, c, "OTHER", "WHITTIER 1987");
        p.push(&other("A-CAT090x", "090"));
        let second = p.push(&other("a-cat000", "000")).remove(0).unwrap();
        // "A-CAT090x" + "a-cat000": no common prefix (case differs).
        assert_eq!(second.id, "pair_2");
        let third_station = |id: &str, c: &str| rec(id, Format::Smc, c, "THIRD", "WHITTIER 1987");
        p.push(&third_station("a-cat-N", "N"));
        let third = p.push(&third_station("a-cat-E", "E")).remove(0).unwrap();
        assert_eq!(third.id, "a-cat~2", "unique regardless of case");
    }

    #[test]
    fn equal_azimuths_are_copies_not_pairs() {
        let mut p = auto();
        p.push(&smc("A-CAT090", "090"));
        let mut copy = smc("A-CAT090b", "090");
        copy.source = "e/A-CAT090.AT2.smc".into();
        assert!(p.push(&copy).is_empty());
        let pair = p.push(&smc("A-CAT180", "180")).remove(0).unwrap();
        assert_eq!(pair.h1.id, "A-CAT090");
        let un = p.finish();
        assert_eq!(un.len(), 1);
        assert_eq!(un[0].record_id, "A-CAT090b");
        assert!(un[0].reason.contains("same component"), "{}", un[0].reason);
    }

    #[test]
    fn orthogonality_tolerance_is_one_degree() {
        for (c2, ok) in [
            ("180.9", true),
            ("0.5", true),
            ("181.2", false),
            ("45", false),
        ] {
            let mut p = auto();
            p.push(&smc("A-CAT090", "090"));
            let got = p.push(&smc("A-CAT180", c2)).remove(0);
            assert_eq!(got.is_ok(), ok, "090 with {c2}: {got:?}");
        }
    }

    #[test]
    fn dt_within_rounding_is_one_dt() {
        let mut p = auto();
        p.push(&smc("A-CAT090", "090"));
        let mut b = smc("A-CAT180", "180");
        b.dt_s = 0.01 * (1.0 + 1e-9);
        assert!(p.push(&b).remove(0).is_ok());
    }

    #[test]
    fn into_input_equals_input() {
        let mut p = auto();
        p.push(&smc("A-CAT090", "090"));
        let mut b = smc("A-CAT180", "180");
        b.accel_mps2.pop();
        let pair = p.push(&b).remove(0).unwrap();
        let input = pair.input();
        assert_eq!(input.npts(), 3);
        assert_eq!(input.h1_mps2, [0.0, 1.0, -1.0]);
        assert_eq!(pair.into_input(), input);
    }
}
