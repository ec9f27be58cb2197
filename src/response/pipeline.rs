//! Streaming a suite through a backend: read the next batch while this one integrates, and
//! never let one input sink the others.
//!
//! - [`ReadAhead`] reads items (files) on a background thread a batch at a time, the items
//!   of a batch in parallel (rayon, results in item order), at most one batch ahead, so a
//!   20,000-file suite never has more than two batches in memory. A batch closes at a count
//!   or at a total weight (file bytes), so a folder of huge files cannot fill memory either.
//!   A panic while reading one item becomes that item's [`Panicked`] result: the batch goes
//!   on.
//! - [`compute_isolated`] runs a batch on a backend; if the backend panics, the records are
//!   run one at a time so the panic is pinned to its record, which fails alone.

use std::panic::{AssertUnwindSafe, catch_unwind};
use std::sync::mpsc;
use std::thread::JoinHandle;

use rayon::prelude::*;

use super::pairs::{Angles, PairBackend, PairInput, PairPeaks};
use super::{Backend, RecordPeaks, ResponseError, ResponseOptions};
use crate::grid::OscillatorGrid;
use crate::record::Record;
use crate::run::interrupt::Interrupt;

/// What a panic said, for the failure message (a panic is a bug in quakespec: the message
/// asks for a report).
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Panicked(pub String);

impl std::fmt::Display for Panicked {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(
            f,
            "internal error ({}): this is a bug in quakespec, please report it with this file",
            self.0
        )
    }
}

fn panic_message(p: Box<dyn std::any::Any + Send>) -> Panicked {
    let msg = p
        .downcast_ref::<&str>()
        .map(|s| s.to_string())
        .or_else(|| p.downcast_ref::<String>().cloned())
        .unwrap_or_else(|| "panic".into());
    Panicked(msg)
}

/// Run `f`, turning a panic into [`Panicked`].
pub fn catch<T>(f: impl FnOnce() -> T) -> Result<T, Panicked> {
    catch_unwind(AssertUnwindSafe(f)).map_err(panic_message)
}

/// Where a batch closes.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct BatchBounds {
    /// Items per batch.
    pub items: usize,
    /// Total weight per batch (file bytes); a single heavier item is a batch alone.
    pub weight: u64,
}

/// Split `weights` into consecutive batches within `bounds`: index ranges.
pub fn plan_batches(weights: &[u64], bounds: BatchBounds) -> Vec<std::ops::Range<usize>> {
    let items = bounds.items.max(1);
    let mut out = Vec::new();
    let (mut start, mut w) = (0, 0_u64);
    for (i, &wi) in weights.iter().enumerate() {
        if i > start && (i - start == items || w.saturating_add(wi) > bounds.weight) {
            out.push(start..i);
            start = i;
            w = 0;
        }
        w = w.saturating_add(wi);
    }
    if start < weights.len() {
        out.push(start..weights.len());
    }
    out
}

/// One batch read: each result's item index and what reading gave. An item may give
/// several results (an archive gives one per member) or none.
pub type ReadBatch<T> = Vec<(usize, Result<T, Panicked>)>;

/// Batches read on a background thread, one ahead of the consumer.
pub struct ReadAhead<T> {
    rx: Option<mpsc::Receiver<ReadBatch<T>>>,
    thread: Option<JoinHandle<()>>,
}

impl<T: Send + 'static> ReadAhead<T> {
    /// Read `items` in the batches `plan_batches(weights, bounds)` gives. `read(item, emit)`
    /// passes each result of an item to `emit`, in order. The items of a batch are read in
    /// parallel; an item alone in its batch (heavier than `bounds.weight`: give an archive
    /// the weight `u64::MAX`) is read as a stream, its results sent on in batches of
    /// `bounds.items` results or `bounds.weight` of `weight_of(result)`, so an archive of
    /// 20,000 records is never all in memory. Reading stops early once `stop` is raised
    /// (what is being read is dropped).
    pub fn start<I, F, W>(
        items: Vec<I>,
        weights: &[u64],
        bounds: BatchBounds,
        stop: Interrupt,
        read: F,
        weight_of: W,
    ) -> Self
    where
        I: Sync + Send + 'static,
        F: Fn(&I, &mut dyn FnMut(T)) + Sync + Send + 'static,
        W: Fn(&T) -> u64 + Send + 'static,
    {
        let ranges = plan_batches(weights, bounds);
        let (tx, rx) = mpsc::sync_channel::<ReadBatch<T>>(1);
        let thread = std::thread::spawn(move || {
            for range in ranges {
                if stop.raised() {
                    return;
                }
                if range.len() == 1 {
                    if !stream_one(
                        &items[range.start],
                        range.start,
                        &read,
                        &weight_of,
                        bounds,
                        &stop,
                        &tx,
                    ) {
                        return;
                    }
                    continue;
                }
                let batch: ReadBatch<T> = items[range.clone()]
                    .par_iter()
                    .zip(range)
                    .flat_map_iter(|(item, i)| {
                        let mut got = Vec::new();
                        let res = catch(|| read(item, &mut |t| got.push(t)));
                        got.into_iter()
                            .map(Ok)
                            .chain(res.err().map(Err))
                            .map(move |r| (i, r))
                    })
                    .collect();
                if stop.raised() || tx.send(batch).is_err() {
                    return;
                }
            }
        });
        ReadAhead {
            rx: Some(rx),
            thread: Some(thread),
        }
    }
}

/// Read one item as a stream, sending its results on in bounded batches. `false` when the
/// reading should stop (interrupted, or the consumer hung up).
fn stream_one<I, T, F, W>(
    item: &I,
    i: usize,
    read: &F,
    weight_of: &W,
    bounds: BatchBounds,
    stop: &Interrupt,
    tx: &mpsc::SyncSender<ReadBatch<T>>,
) -> bool
where
    F: Fn(&I, &mut dyn FnMut(T)),
    W: Fn(&T) -> u64,
{
    let mut batch: ReadBatch<T> = Vec::new();
    let mut weight = 0_u64;
    let mut open = true;
    let res = catch(|| {
        read(item, &mut |t| {
            if !open {
                return;
            }
            weight = weight.saturating_add(weight_of(&t));
            batch.push((i, Ok(t)));
            if batch.len() >= bounds.items.max(1) || weight >= bounds.weight {
                weight = 0;
                open = !stop.raised() && tx.send(std::mem::take(&mut batch)).is_ok();
            }
        })
    });
    if let Err(p) = res {
        batch.push((i, Err(p)));
    }
    open && !stop.raised() && (batch.is_empty() || tx.send(batch).is_ok())
}

impl<T> Iterator for ReadAhead<T> {
    type Item = ReadBatch<T>;
    fn next(&mut self) -> Option<Self::Item> {
        self.rx.as_ref()?.recv().ok()
    }
}

impl<T> Drop for ReadAhead<T> {
    fn drop(&mut self) {
        // Hang up first so a reader blocked on a full channel returns, then wait for it:
        // the process must not exit while it still has files open.
        drop(self.rx.take());
        if let Some(t) = self.thread.take() {
            let _ = t.join();
        }
    }
}

/// Peaks for a batch, one result per record. A panic inside the backend is retried record
/// by record so it fails only the record that causes it (reported as
/// [`ResponseError::Internal`]); a batch-wide error (a GPU failure) is returned as is.
pub fn compute_isolated(
    backend: &dyn Backend,
    records: &[Record],
    grid: &OscillatorGrid,
    opts: &ResponseOptions,
) -> Result<Vec<Result<RecordPeaks, ResponseError>>, ResponseError> {
    match catch(|| backend.compute(records, grid, opts)) {
        Ok(r) => r,
        Err(_) if records.len() > 1 => Ok(records
            .iter()
            .map(|r| {
                catch(|| backend.compute_one(r, grid, opts))
                    .unwrap_or_else(|p| Err(ResponseError::Internal(p.to_string())))
            })
            .collect()),
        Err(p) => Ok(vec![Err(ResponseError::Internal(p.to_string()))]),
    }
}

/// [`compute_isolated`] for horizontal pairs: a panic retries the batch pair by pair, so it
/// fails only the pair that causes it.
pub fn compute_pairs_isolated(
    backend: &dyn PairBackend,
    pairs: &[PairInput],
    grid: &OscillatorGrid,
    opts: &ResponseOptions,
    angles: Angles,
) -> Result<Vec<Result<PairPeaks, ResponseError>>, ResponseError> {
    match catch(|| backend.compute_pairs(pairs, grid, opts, angles)) {
        Ok(r) => r,
        Err(_) if pairs.len() > 1 => Ok(pairs
            .iter()
            .map(|p| {
                catch(|| backend.compute_pairs(std::slice::from_ref(p), grid, opts, angles))
                    .unwrap_or_else(|e| Err(ResponseError::Internal(e.to_string())))
                    .and_then(|mut v| {
                        v.pop().unwrap_or_else(|| {
                            Err(ResponseError::Internal("backend returned no result".into()))
                        })
                    })
            })
            .collect()),
        Err(p) => Ok(vec![Err(ResponseError::Internal(p.to_string()))]),
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::record::{Format, RecordMeta};
    use crate::response::Peaks;

    #[test]
    fn batches_close_at_a_count_or_a_weight() {
        let b = |items, weight| BatchBounds { items, weight };
        assert_eq!(plan_batches(&[1; 5], b(2, 100)), vec![0..2, 2..4, 4..5]);
        assert_eq!(plan_batches(&[4, 4, 4, 1], b(10, 8)), vec![0..2, 2..4]);
        // One item heavier than the bound is a batch of its own, never an empty batch.
        assert_eq!(plan_batches(&[1, 50, 1], b(10, 8)), vec![0..1, 1..2, 2..3]);
        assert!(plan_batches(&[], b(10, 8)).is_empty());
    }

    #[test]
    fn a_panicking_item_fails_alone_and_order_is_kept() {
        let items: Vec<u32> = (0..25).collect();
        let weights = vec![1; items.len()];
        let bounds = BatchBounds {
            items: 4,
            weight: u64::MAX,
        };
        let got: Vec<(usize, Result<u32, Panicked>)> = ReadAhead::start(
            items,
            &weights,
            bounds,
            Interrupt::none(),
            |&i, emit| {
                if i == 7 {
                    panic!("bad item {i}");
                }
                emit(i * 10)
            },
            |_| 1,
        )
        .flatten()
        .collect();
        assert_eq!(got.len(), 25);
        for (k, (i, r)) in got.iter().enumerate() {
            assert_eq!(*i, k);
            match r {
                Ok(v) => assert_eq!(*v, k as u32 * 10),
                Err(p) => {
                    assert_eq!(k, 7);
                    assert_eq!(p.0, "bad item 7");
                }
            }
        }
    }

    #[test]
    fn a_raised_interrupt_stops_reading() {
        let stop = Interrupt::none();
        let items: Vec<u32> = (0..1000).collect();
        let weights = vec![1; items.len()];
        let bounds = BatchBounds {
            items: 10,
            weight: u64::MAX,
        };
        let mut ahead = ReadAhead::start(
            items,
            &weights,
            bounds,
            stop.clone(),
            |&i, emit| emit(i),
            |_| 1,
        );
        assert_eq!(ahead.next().unwrap().len(), 10);
        stop.raise(2);
        // At most the batch already queued and the one being read arrive.
        assert!(ahead.by_ref().count() <= 2);
    }

    /// An item heavier than the bound (an archive) is read as a stream: its results arrive
    /// in batches of the bound, and a panic part way keeps what came before.
    #[test]
    fn a_heavy_item_streams_in_bounded_batches() {
        let items = vec![3_u32, 25, 4];
        let weights = vec![1, u64::MAX, 1];
        let bounds = BatchBounds {
            items: 10,
            weight: 1000,
        };
        let batches: Vec<ReadBatch<u32>> = ReadAhead::start(
            items,
            &weights,
            bounds,
            Interrupt::none(),
            |&n, emit| {
                for k in 0..n {
                    if k == 22 {
                        panic!("member 22 is broken");
                    }
                    emit(k)
                }
            },
            |_| 1,
        )
        .collect();
        let sizes: Vec<usize> = batches.iter().map(Vec::len).collect();
        // [3] alone before the heavy item, 22 results of it in 10 + 10 + (2 + the panic),
        // then [4].
        assert_eq!(sizes, vec![3, 10, 10, 3, 4]);
        let heavy: Vec<&(usize, Result<u32, Panicked>)> =
            batches.iter().flatten().filter(|(i, _)| *i == 1).collect();
        assert_eq!(heavy.len(), 23);
        assert!(matches!(&heavy[22].1, Err(p) if p.0.contains("member 22")));
        assert_eq!(heavy[21].1, Ok(21));
    }

    struct PanicsOn(&'static str);
    impl Backend for PanicsOn {
        fn describe(&self) -> String {
            "test".into()
        }
        fn compute(
            &self,
            records: &[Record],
            grid: &OscillatorGrid,
            _: &ResponseOptions,
        ) -> Result<Vec<Result<RecordPeaks, ResponseError>>, ResponseError> {
            assert!(records.iter().all(|r| r.id != self.0), "boom");
            Ok(records
                .iter()
                .map(|r| {
                    Ok(vec![
                        Peaks {
                            sd_m: r.accel_mps2[1],
                            ..Peaks::default()
                        };
                        grid.len()
                    ])
                })
                .collect())
        }
    }

    #[test]
    fn a_backend_panic_fails_only_its_record() {
        let rec = |id: &str, a: f64| Record {
            id: id.into(),
            source: id.into(),
            format: Format::Text2,
            component: None,
            dt_s: 0.01,
            accel_mps2: vec![0.0, a],
            meta: RecordMeta::default(),
        };
        let recs = vec![rec("a", 1.0), rec("bad", 2.0), rec("c", 3.0)];
        let grid = OscillatorGrid::new(vec![1.0], vec![0.05]).unwrap();
        let out = compute_isolated(&PanicsOn("bad"), &recs, &grid, &Default::default()).unwrap();
        assert_eq!(out[0].as_ref().unwrap()[0].sd_m, 1.0);
        assert!(matches!(&out[1], Err(ResponseError::Internal(m)) if m.contains("boom")));
        assert_eq!(out[2].as_ref().unwrap()[0].sd_m, 3.0);
    }
}
