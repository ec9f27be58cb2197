//! Benchmarks: the fixed synthetic workload that `quakespec bench` and the criterion benches
//! measure, so every figure in the README divides the same oscillator-steps, and the
//! timing of each backend on it ([`time_backend`] for any backend, [`bench_gpu`] for the
//! GPU's upload + dispatch + readback and dispatch-only figures).

use std::time::{Duration, Instant};

use rayon::prelude::*;

use crate::grid::{NGA_WEST2_PERIODS_S, OscillatorGrid};
use crate::record::{Format, Record, RecordMeta};
use crate::response::gpu::{AdapterSummary, GpuBackend, Precision};
use crate::response::pairs::{self, Angles, PairBackend, PairInput};
use crate::response::{self, Backend, PeakMode, ResponseError, ResponseOptions};

/// The standard workload's size: 100 records × 8000 samples × 111 periods × 3 dampings.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Workload {
    pub records: usize,
    pub samples: usize,
    pub dt_s: f64,
}

impl Default for Workload {
    fn default() -> Self {
        Workload {
            records: 100,
            samples: 8000,
            dt_s: 0.01,
        }
    }
}

/// Dampings of the standard workload.
pub const BENCH_DAMPINGS: [f64; 3] = [0.02, 0.05, 0.1];

impl Workload {
    /// Deterministic broadband records: enveloped sums of incommensurate sines whose phases
    /// differ per record (content does not change the cost of the recurrence, only the
    /// count of oscillator-steps does).
    pub fn records(&self) -> Vec<Record> {
        (0..self.records)
            .map(|i| {
                let phase = i as f64 * 0.618;
                let accel_mps2 = (0..self.samples)
                    .map(|k| {
                        let t = k as f64 * self.dt_s;
                        let env = (t / 3.0).min(1.0) * (-(t / 30.0)).exp();
                        env * (2.0 * (6.3 * t + phase).sin()
                            + 1.1 * (17.9 * t + 2.0 * phase).sin()
                            + 0.5 * (47.0 * t).sin())
                    })
                    .collect();
                Record {
                    id: format!("bench{i:04}"),
                    source: "synthetic".into(),
                    format: Format::Text1,
                    component: None,
                    dt_s: self.dt_s,
                    accel_mps2,
                    meta: RecordMeta::default(),
                }
            })
            .collect()
    }

    pub fn grid(&self) -> OscillatorGrid {
        OscillatorGrid::new(NGA_WEST2_PERIODS_S.to_vec(), BENCH_DAMPINGS.to_vec())
            .expect("static grid is valid")
    }
}

/// A deterministic broadband acceleration record, m/s²: white noise (a fixed-seed
/// xorshift) smoothed by a two-pole low-pass near 10 Hz, under a build-up/decay envelope
/// (Saragoni–Hart shape), scaled to a PGA of about 0.3 g. Energy over 0.05–20 s periods, so
/// every oscillator of the NGA-West2 grid responds. The GPU tests use it where the content
/// matters (f32 accuracy); [`Workload`] where only the count of oscillator-steps does.
pub fn broadband_record(id: &str, npts: usize, dt_s: f64, seed: u64) -> Record {
    let mut x = seed.wrapping_mul(0x9E37_79B9_7F4A_7C15) | 1;
    let mut noise = move || {
        x ^= x << 13;
        x ^= x >> 7;
        x ^= x << 17;
        (x >> 11) as f64 / (1u64 << 53) as f64 * 2.0 - 1.0
    };
    // Two cascaded one-pole low-passes at fc = 10 Hz (coefficient exp(−2π fc dt)).
    let p = (-2.0 * std::f64::consts::PI * 10.0 * dt_s).exp();
    let (mut y1, mut y2) = (0.0, 0.0);
    let duration = npts as f64 * dt_s;
    let mut accel: Vec<f64> = (0..npts)
        .map(|k| {
            y1 = p * y1 + (1.0 - p) * noise();
            y2 = p * y2 + (1.0 - p) * y1;
            let t = k as f64 * dt_s / duration; // 0..1
            let env = (t / 0.15).powi(2) * (-(t - 0.15).max(0.0) / 0.3).exp();
            env.min(1.0) * y2
        })
        .collect();
    let pga = accel.iter().fold(0.0_f64, |m, a| m.max(a.abs()));
    let scale = if pga > 0.0 {
        0.3 * crate::units::G_MPS2 / pga
    } else {
        0.0
    };
    accel.iter_mut().for_each(|a| *a *= scale);
    Record {
        id: id.to_string(),
        source: "synthetic".into(),
        format: Format::Text1,
        component: None,
        dt_s,
        accel_mps2: accel,
        meta: RecordMeta::default(),
    }
}

/// Four broadband records of mixed time steps (0.005–0.02 s) and lengths (1500–6000
/// samples): one GPU batch then holds spans of different lengths and per-record
/// coefficients, which is what its packing must keep apart.
pub fn mixed_records() -> Vec<Record> {
    vec![
        broadband_record("syn-a", 4000, 0.01, 1),
        broadband_record("syn-b", 6000, 0.005, 2),
        broadband_record("syn-c", 1500, 0.02, 3),
        broadband_record("syn-d", 3000, 0.01, 4),
    ]
}

/// PGA (T = 0) and 60 periods log-spaced 0.01–20 s, at damping 0.005, 0.05 and 0.3: light
/// damping and long periods are where f32 loses most, T = 0 is the host's rigid path.
pub fn wide_grid() -> OscillatorGrid {
    let mut periods = crate::grid::parse_periods("log:0.01:20:60").expect("static spec");
    periods.insert(0, 0.0);
    OscillatorGrid::new(periods, vec![0.005, 0.05, 0.3]).expect("static grid is valid")
}

/// The pair workload of `quakespec bench --pairs`: pairs of [`broadband_record`]s (two
/// seeds per pair, so the components are independent and the motion turns through every
/// direction, as recorded pairs do), 8000 samples at 0.01 s, on the standard grid
/// (111 periods × 3 dampings). Unlike the single-component workload the content matters
/// here: the angle loop runs only at the steps where some angle's peak can grow, and how
/// often that is depends on the motion.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PairWorkload {
    pub pairs: usize,
    pub samples: usize,
    pub dt_s: f64,
}

impl Default for PairWorkload {
    fn default() -> Self {
        PairWorkload {
            pairs: 20,
            samples: 8000,
            dt_s: 0.01,
        }
    }
}

impl PairWorkload {
    pub fn pairs(&self) -> Vec<PairInput> {
        (0..self.pairs)
            .map(|i| {
                let id = format!("benchpair{i:04}");
                let seed = 2 * i as u64 + 1;
                PairInput {
                    dt_s: self.dt_s,
                    h1_mps2: broadband_record(&id, self.samples, self.dt_s, seed).accel_mps2,
                    h2_mps2: broadband_record(&id, self.samples, self.dt_s, seed + 1).accel_mps2,
                    id,
                }
            })
            .collect()
    }

    pub fn grid(&self) -> OscillatorGrid {
        Workload::default().grid()
    }
}

/// The bundled horizontal pairs of data/records, by file (h1 first, as the files name
/// them); `None` as h2 marks a multi-channel file whose two horizontal channels (those whose
/// component is not "Up") form the pair. The same pairs as the integration tests'
/// `sample_pairs`.
pub const SAMPLE_PAIR_FILES: [(&str, &str, Option<&str>); 8] = [
    (
        "A-CAT",
        "smc/A-CAT090.AT2.smc",
        Some("smc/A-CAT180.AT2.smc"),
    ),
    (
        "RSN8883_14383980",
        "peer_at2/RSN8883_14383980_13849360.AT2",
        Some("peer_at2/RSN8883_14383980_13849090.AT2"),
    ),
    (
        "RSN1690_NORTH151_SYL",
        "peer_at2/RSN1690_NORTH151_SYL090-hor1.AT2",
        Some("peer_at2/RSN1690_NORTH151_SYL360-hor2.AT2"),
    ),
    (
        "RSN6_IMPVALL.I_I-ELC",
        "peer_at2/RSN6_IMPVALL.I_I-ELC180-hor1.AT2",
        Some("peer_at2/RSN6_IMPVALL.I_I-ELC270-hor2.AT2"),
    ),
    (
        "RSN753_LOMAP_CLS",
        "peer_at2/RSN753_LOMAP_CLS000-hor1.AT2",
        Some("peer_at2/RSN753_LOMAP_CLS090-hor2.AT2"),
    ),
    (
        "AOM0031801241951",
        "knet/AOM0031801241951.NS",
        Some("knet/AOM0031801241951.EW"),
    ),
    (
        "AICH040010061330",
        "knet/AICH040010061330.NS2",
        Some("knet/AICH040010061330.EW2"),
    ),
    ("CE58667", "csmip_v2/CE58667.V2", None),
];

/// Four broadband pairs of mixed time steps and lengths, h1 the records of
/// [`mixed_records`] and h2 independent noise of the same kind: one GPU batch then holds
/// pairs of different lengths and per-pair coefficients, which its packing must keep apart.
pub fn mixed_pairs() -> Vec<PairInput> {
    mixed_records()
        .into_iter()
        .zip(10..)
        .map(|(h1, seed)| PairInput {
            h2_mps2: broadband_record(&h1.id, h1.npts(), h1.dt_s, seed).accel_mps2,
            id: h1.id,
            dt_s: h1.dt_s,
            h1_mps2: h1.accel_mps2,
        })
        .collect()
}

/// Why the bundled sample pairs could not be read for a benchmark.
#[derive(Debug, thiserror::Error)]
pub enum SamplePairsError {
    #[error(
        "{path}: {reason}: give --pair-records the folder holding the bundled records (data/records of the source tree)"
    )]
    Unreadable { path: String, reason: String },
    #[error("{path}: {found} horizontal channels where the sample pair {pair} needs 2")]
    Channels {
        path: String,
        pair: String,
        found: usize,
    },
    #[error("pair {pair}: h1 at dt = {dt1_s} s and h2 at {dt2_s} s: one time step is needed")]
    TimeStep {
        pair: String,
        dt1_s: f64,
        dt2_s: f64,
    },
}

/// The real-record pair workload: [`SAMPLE_PAIR_FILES`] read from `records_dir` by the
/// library's readers, each pair cut to its common length. Real records have a strong-motion
/// phase, so after it the angles' peaks rarely grow: unlike [`PairWorkload`]'s stationary
/// noise, the skip of the angle update applies at most steps.
pub fn sample_pairs(records_dir: &std::path::Path) -> Result<Vec<PairInput>, SamplePairsError> {
    use crate::record::{FileOutcome, ReadOptions, read_file};
    let read = |rel: &str| {
        let path = records_dir.join(rel);
        let unreadable = |reason: String| SamplePairsError::Unreadable {
            path: path.display().to_string(),
            reason,
        };
        match read_file(&path, &ReadOptions::default()) {
            FileOutcome::Records(r) => Ok(r),
            FileOutcome::NotRecord { reason } => Err(unreadable(reason.to_string())),
            FileOutcome::Failed(e) => Err(unreadable(e.to_string())),
        }
    };
    SAMPLE_PAIR_FILES
        .iter()
        .map(|&(pair, f1, f2)| {
            let (a, b) = match f2 {
                Some(f2) => (read(f1)?.remove(0), read(f2)?.remove(0)),
                None => {
                    let mut h: Vec<Record> = read(f1)?
                        .into_iter()
                        .filter(|r| !r.component.as_deref().unwrap_or("").contains("Up"))
                        .collect();
                    if h.len() != 2 {
                        return Err(SamplePairsError::Channels {
                            path: records_dir.join(f1).display().to_string(),
                            pair: pair.into(),
                            found: h.len(),
                        });
                    }
                    let b = h.pop().expect("two channels");
                    (h.pop().expect("two channels"), b)
                }
            };
            if a.dt_s != b.dt_s {
                return Err(SamplePairsError::TimeStep {
                    pair: pair.into(),
                    dt1_s: a.dt_s,
                    dt2_s: b.dt_s,
                });
            }
            let n = a.npts().min(b.npts());
            Ok(PairInput {
                id: pair.into(),
                dt_s: a.dt_s,
                h1_mps2: a.accel_mps2[..n].to_vec(),
                h2_mps2: b.accel_mps2[..n].to_vec(),
            })
        })
        .collect()
}

/// Time the pair `backend` on `pairs` (exact method, no tail, peaks read as `peaks` says):
/// the best of `repeats` runs. Its figure counts pair-oscillator-steps
/// ([`pairs::pair_oscillator_steps`]).
pub fn time_pair_backend(
    label: &str,
    backend: &dyn PairBackend,
    pairs: &[PairInput],
    grid: &OscillatorGrid,
    peaks: PeakMode,
    angles: Angles,
    repeats: usize,
) -> Result<Figure, ResponseError> {
    let opts = ResponseOptions {
        peaks,
        ..ResponseOptions::default()
    };
    let best = best_of(repeats, || {
        let t = Instant::now();
        for r in std::hint::black_box(backend.compute_pairs(pairs, grid, &opts, angles)?) {
            r?;
        }
        Ok(t.elapsed())
    })?;
    Ok(Figure {
        label: label.to_string(),
        oscillator_steps: pairs::pair_oscillator_steps(pairs, grid, opts.tail_s),
        seconds: best.as_secs_f64(),
    })
}

/// One measured figure.
#[derive(Debug, Clone, PartialEq)]
pub struct Figure {
    pub label: String,
    pub oscillator_steps: u64,
    pub seconds: f64,
}

impl Figure {
    pub fn steps_per_s(&self) -> f64 {
        self.oscillator_steps as f64 / self.seconds
    }
}

/// Time `backend` on the records (exact method, no tail): the best of `repeats` runs (the
/// least disturbed by other load on a shared machine).
pub fn time_backend(
    label: &str,
    backend: &dyn Backend,
    records: &[Record],
    grid: &OscillatorGrid,
    repeats: usize,
) -> Result<Figure, ResponseError> {
    time_backend_with(
        label,
        backend,
        records,
        grid,
        &ResponseOptions::default(),
        repeats,
    )
}

/// [`time_backend`] with `opts` (another `--peaks`, say). The oscillator-steps counted
/// are the record's steps, whatever sub-steps the reading takes, so the modes' figures
/// compare their cost for the same spectrum.
pub fn time_backend_with(
    label: &str,
    backend: &dyn Backend,
    records: &[Record],
    grid: &OscillatorGrid,
    opts: &ResponseOptions,
    repeats: usize,
) -> Result<Figure, ResponseError> {
    let opts = *opts;
    let best = best_of(repeats, || {
        let t = Instant::now();
        std::hint::black_box(backend.compute(records, grid, &opts)?);
        Ok(t.elapsed())
    })?;
    Ok(Figure {
        label: label.to_string(),
        oscillator_steps: response::oscillator_steps(records, grid, opts.tail_s),
        seconds: best.as_secs_f64(),
    })
}

/// The shortest of `repeats` (at least one) timed runs.
fn best_of(
    repeats: usize,
    mut run: impl FnMut() -> Result<Duration, ResponseError>,
) -> Result<Duration, ResponseError> {
    let mut best = Duration::MAX;
    for _ in 0..repeats.max(1) {
        best = best.min(run()?);
    }
    Ok(best)
}

/// What `quakespec bench --backend gpu` prints.
#[derive(Debug, Clone, PartialEq)]
pub struct GpuBenchFigures {
    pub adapter: AdapterSummary,
    pub precision: Precision,
    pub oscillator_steps: u64,
    /// Best time of upload + dispatch + readback (the backend's `compute`), s.
    pub end_to_end_s: f64,
    /// Best time of the dispatches alone (data already on the GPU, results left there), s.
    pub dispatch_s: f64,
}

impl GpuBenchFigures {
    /// The two figures, labelled "gpu" (upload + dispatch + readback) and "gpu-disp"
    /// (dispatch only).
    pub fn figures(&self) -> [Figure; 2] {
        [("gpu", self.end_to_end_s), ("gpu-disp", self.dispatch_s)].map(|(label, seconds)| Figure {
            label: label.into(),
            oscillator_steps: self.oscillator_steps,
            seconds,
        })
    }
}

/// Times `gpu` on `records` × `grid` (exact method, no tail), after one warm-up run of each
/// (driver-side pipeline compilation, page-in): the best of `repeats` runs of (a) upload +
/// dispatch + readback and (b) the dispatches alone, on one upload.
pub fn bench_gpu(
    gpu: &GpuBackend,
    records: &[Record],
    grid: &OscillatorGrid,
    repeats: usize,
) -> Result<GpuBenchFigures, ResponseError> {
    bench_gpu_with(gpu, records, grid, &ResponseOptions::default(), repeats)
}

/// [`bench_gpu`] with `opts` (`--peaks samples` or `peer`).
pub fn bench_gpu_with(
    gpu: &GpuBackend,
    records: &[Record],
    grid: &OscillatorGrid,
    opts: &ResponseOptions,
    repeats: usize,
) -> Result<GpuBenchFigures, ResponseError> {
    let opts = *opts;
    std::hint::black_box(gpu.compute(records, grid, &opts)?);
    let end_to_end = time_backend_with("gpu", gpu, records, grid, &opts, repeats)?;
    let uploaded = gpu.upload(records, grid, &opts)?;
    gpu.run_uploaded(&uploaded)?;
    let dispatch = best_of(repeats, || gpu.run_uploaded(&uploaded))?;
    Ok(GpuBenchFigures {
        adapter: gpu.adapter().clone(),
        precision: gpu.precision(),
        oscillator_steps: uploaded.oscillator_steps,
        end_to_end_s: end_to_end.seconds,
        dispatch_s: dispatch.as_secs_f64(),
    })
}

/// The `quakespec bench --rha` workload: a 20-storey shear building (every mode kept) under
/// 1,000 broadband records of 8,000 samples at 0.01 s ([`broadband_record`], a seed each),
/// one batch of 20,000 modal oscillators plus the superposition.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RhaWorkload {
    pub storeys: usize,
    pub records: usize,
    pub samples: usize,
    pub dt_s: f64,
}

impl Default for RhaWorkload {
    fn default() -> Self {
        RhaWorkload {
            storeys: 20,
            records: 1000,
            samples: 8000,
            dt_s: 0.01,
        }
    }
}

impl RhaWorkload {
    /// A lightly tapered shear building: 3.5 m storeys (4.5 m at the base), floor masses
    /// 6e5 kg tapering linearly to 80 % at the roof, storey stiffnesses 1.2e9 N/m tapering
    /// to 50 %; T1 ≈ 2.2 s for 20 storeys.
    pub fn structure(&self) -> crate::structure::Structure {
        let n = self.storeys;
        let taper = |j: usize, top: f64| {
            if n == 1 {
                1.0
            } else {
                1.0 - (1.0 - top) * j as f64 / (n - 1) as f64
            }
        };
        let masses: Vec<f64> = (0..n).map(|j| 6.0e5 * taper(j, 0.8)).collect();
        let stiffnesses: Vec<f64> = (0..n).map(|j| 1.2e9 * taper(j, 0.5)).collect();
        let heights = (0..n).map(|j| if j == 0 { 4.5 } else { 3.5 }).collect();
        crate::structure::shear_building::shear_building(
            format!("bench {n}-storey shear building"),
            (1..=n).map(|j| j.to_string()).collect(),
            heights,
            &masses,
            &stiffnesses,
            crate::structure::MassUnit::Kg,
        )
    }

    pub fn records(&self) -> Vec<Record> {
        (0..self.records)
            .into_par_iter()
            .map(|i| broadband_record(&format!("rha{i:04}"), self.samples, self.dt_s, i as u64 + 1))
            .collect()
    }
}

/// What `quakespec bench --rha` measures, seconds (the best of the repeats for each).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RhaFigures {
    /// Modes, damping ratios and the superposition map (once per structure).
    pub model_s: f64,
    /// The analysis end to end: the model, then the histories and their superposition.
    pub end_to_end_s: f64,
    pub integration_s: f64,
    pub superposition_s: f64,
    /// Modal oscillators integrated (records × modes) and their steps.
    pub oscillators: usize,
    pub oscillator_steps: u64,
}

/// Time the response-history analysis of `structure` under `records` on `backend`, with
/// 5 % damping in every mode, end to end and its parts; the best of `repeats`.
pub fn time_rha(
    structure: &crate::structure::Structure,
    records: &[Record],
    backend: &dyn crate::structure::rha::HistoryBackend,
    repeats: usize,
) -> Result<RhaFigures, crate::structure::rha::RhaError> {
    use crate::structure::rha::{self, RhaModel};
    use crate::structure::{ModalDamping, Modes};
    let mut best: Option<RhaFigures> = None;
    for _ in 0..repeats.max(1) {
        let started = Instant::now();
        let modes = Modes::solve(structure)?;
        let model = RhaModel::new(structure, &modes, &ModalDamping::Uniform(0.05))?;
        let model_s = started.elapsed().as_secs_f64();
        let (peaks, t) = rha::analyse(&model, records, backend, rha::DEFAULT_BATCH)?;
        std::hint::black_box(peaks);
        let f = RhaFigures {
            model_s,
            end_to_end_s: started.elapsed().as_secs_f64(),
            integration_s: t.integration_s,
            superposition_s: t.superposition_s,
            oscillators: records.len() * model.oscillators.len(),
            oscillator_steps: records
                .iter()
                .map(|r| (r.npts() as u64 - 1) * model.oscillators.len() as u64)
                .sum(),
        };
        if best.is_none_or(|b| f.end_to_end_s < b.end_to_end_s) {
            best = Some(f);
        }
    }
    Ok(best.expect("at least one run"))
}

/// The inelastic bench's oscillators: 10 periods log-spaced 0.1–5 s at 5 % damping (the
/// strength search, not the grid, is what multiplies the work: ~100 strengths each).
pub fn inelastic_grid() -> OscillatorGrid {
    let periods = (0..10).map(|i| 0.1 * 50f64.powf(i as f64 / 9.0)).collect();
    OscillatorGrid::new(periods, vec![0.05]).expect("valid inelastic bench grid")
}

/// Time the inelastic spectra of `records` (best of `repeats`), in system-steps (one
/// strength of one oscillator advanced one record step, counted by the search itself).
pub fn time_inelastic(
    label: &str,
    records: &[Record],
    grid: &OscillatorGrid,
    opts: &crate::inelastic::SpectrumOptions,
    parallelism: crate::inelastic::cpu::Parallelism,
    repeats: usize,
) -> Result<Figure, crate::inelastic::InelasticError> {
    let mut best = Duration::MAX;
    let mut steps = 0;
    for _ in 0..repeats.max(1) {
        let t = Instant::now();
        let out = crate::inelastic::cpu::compute(records, grid, opts, parallelism)?;
        best = best.min(t.elapsed());
        steps = out.iter().map(|r| r.system_steps()).sum();
        std::hint::black_box(out);
    }
    Ok(Figure {
        label: label.to_string(),
        oscillator_steps: steps,
        seconds: best.as_secs_f64(),
    })
}

/// [`time_inelastic`] on the GPU kernel: the whole search (f0 on the host, the scan round,
/// the bisection rounds, each with its upload and readback), best of `repeats`.
pub fn time_inelastic_gpu(
    gpu: &crate::response::gpu::GpuBackend,
    records: &[Record],
    grid: &OscillatorGrid,
    opts: &crate::inelastic::SpectrumOptions,
    repeats: usize,
) -> Result<Figure, crate::inelastic::gpu::InelasticGpuError> {
    let mut best = Duration::MAX;
    let mut steps = 0;
    for _ in 0..repeats.max(1) {
        let t = Instant::now();
        let out = gpu.inelastic_spectra(records, grid, opts)?;
        best = best.min(t.elapsed());
        steps = out.iter().map(|r| r.system_steps()).sum();
        std::hint::black_box(out);
    }
    Ok(Figure {
        label: "gpu".to_string(),
        oscillator_steps: steps,
        seconds: best.as_secs_f64(),
    })
}
