//! Which backend runs: `auto`, `gpu` or `cpu`, and the GPU → CPU fallback of `auto`.
//!
//! [`AutoBackend::select`] makes the choice once, with a reason for the summary line;
//! [`AutoBackend::compute_batch`] is then called batch after batch. Under `auto`, a GPU
//! error mid-run (device lost, out of memory, validation: [`ResponseError::Gpu`]) sends that
//! batch and every later one to the CPU backend, and the batch that fell back says so in
//! [`Computed::fallback`], for the caller to print; the library prints nothing.
//!
//! `auto` takes the adapter the GPU backend would open (discrete over integrated over
//! virtual: [`gpu::adapter`]) when the exact method is asked for with peaks read at the
//! samples or PEER's sub-steps, and the CPU otherwise (Newmark, `--peaks exact`):
//! when there is no adapter, when the GPU cannot start, and when the only adapter is a
//! software one (lavapipe and the like run the kernel on the CPU, ~7× slower than the CPU
//! backend itself; README, Benchmarks), unless [`gpu::ADAPTER_ENV`] names an adapter:
//! then that adapter is taken, software or not.
//!
//! Horizontal pairs ([`PairBackend`]) follow the same choice and the same fallback
//! ([`AutoBackend::compute_pairs_batch`]); `--peaks exact`, which the GPU does not read,
//! goes to the CPU under `auto` and is the GPU's error under `gpu`.

use std::fmt;
use std::sync::OnceLock;

use super::cpu::CpuBackend;
use super::gpu::{self, AdapterSummary, GpuBackend, GpuError, Precision};
use super::pairs::{Angles, PairBackend, PairInput, PairPeaks};
use super::{Backend, Method, PeakMode, RecordPeaks, ResponseError, ResponseOptions};
use crate::grid::OscillatorGrid;
use crate::record::Record;

/// Which backend to run (`--backend`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Default)]
pub enum BackendChoice {
    /// A hardware GPU when one is found and the method is exact, else the CPU; a GPU failure
    /// mid-run moves the rest of the run to the CPU.
    #[default]
    Auto,
    /// The GPU backend, or an error saying why not.
    Gpu,
    /// The CPU backend.
    Cpu,
}

super::named_options!(BackendChoice, "backend",
    Auto => "auto",
    Gpu => "gpu",
    Cpu => "cpu",
);

/// Why the backend asked for cannot run.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum SelectError {
    #[error(
        "the gpu backend integrates the exact method only, not {method}; choose the cpu \
         (or auto) backend for {method}"
    )]
    MethodNotOnGpu { method: Method },
    #[error("{}", gpu::PEAKS_EXACT_NOT_ON_GPU)]
    PeaksNotOnGpu,
    #[error(transparent)]
    Gpu(#[from] GpuError),
}

/// A batch's peaks, and whether this batch is the one that moved the run to the CPU: of
/// records ([`RecordPeaks`], the default) or of pairs ([`PairPeaks`]).
#[derive(Debug, Clone, PartialEq)]
pub struct Computed<P = RecordPeaks> {
    /// One result per record or pair, in order (as [`Backend::compute`] and
    /// [`PairBackend::compute_pairs`] return them).
    pub peaks: Vec<Result<P, ResponseError>>,
    /// Set on the one batch whose GPU run failed and was recomputed on the CPU.
    pub fallback: Option<Fallback>,
}

/// The GPU failed and the run goes on on the CPU: what failed and why.
#[derive(Debug, Clone, PartialEq)]
pub struct Fallback {
    /// The failed backend's [`Backend::describe`].
    pub from: String,
    /// Its error (a [`ResponseError::Gpu`]).
    pub error: ResponseError,
}

impl fmt::Display for Fallback {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(
            f,
            "{} failed ({}); this and the remaining batches go to the CPU",
            self.from, self.error
        )
    }
}

/// What [`AutoBackend`] runs: a backend of records and of pairs (the GPU's and the CPU's
/// are both).
pub trait Engine: Backend + PairBackend {}

impl<T: Backend + PairBackend> Engine for T {}

/// The backend chosen by [`BackendChoice`], with the reason, and for `auto` the fallback to
/// the CPU. Cheap to share across threads (`&AutoBackend` is `Sync`).
pub struct AutoBackend {
    /// The backend chosen: the GPU's, or the CPU's when that was chosen.
    primary: Box<dyn Engine>,
    /// Whether a GPU error moves the run to the CPU (`auto`) or is returned (`gpu`).
    falls_back: bool,
    reason: String,
    /// Set once, by the first batch whose primary run failed with a GPU error.
    fallback: OnceLock<Fallback>,
}

impl fmt::Debug for AutoBackend {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.debug_struct("AutoBackend")
            .field("primary", &Backend::describe(&*self.primary))
            .field("falls_back", &self.falls_back)
            .field("reason", &self.reason)
            .field("fallback", &self.fallback.get())
            .finish()
    }
}

impl AutoBackend {
    /// Chooses the backend for `choice` (see the module docs for `auto`'s rules): `gpu`
    /// fails with the reason when the GPU cannot run `method` or read `peaks` there, or
    /// cannot start; `auto` and `cpu` always give a backend.
    pub fn select(
        choice: BackendChoice,
        precision: Precision,
        method: Method,
        peaks: PeakMode,
    ) -> Result<Self, SelectError> {
        match choice {
            BackendChoice::Cpu => Ok(Self::cpu("asked for")),
            BackendChoice::Gpu => {
                if method != Method::Exact {
                    return Err(SelectError::MethodNotOnGpu { method });
                }
                if peaks == PeakMode::Exact {
                    return Err(SelectError::PeaksNotOnGpu);
                }
                Ok(AutoBackend {
                    primary: Box::new(GpuBackend::new(precision)?),
                    falls_back: false,
                    reason: "asked for".into(),
                    fallback: OnceLock::new(),
                })
            }
            BackendChoice::Auto => {
                let forced = std::env::var_os(gpu::ADAPTER_ENV).is_some();
                let adapter = match auto_adapter(method, peaks, gpu::probe_adapter(), forced) {
                    Ok(a) => a,
                    Err(why) => return Ok(Self::cpu(format!("auto: {why}"))),
                };
                Ok(match GpuBackend::new(precision) {
                    Ok(b) => Self::with_fallback(
                        b,
                        format!(
                            "auto: found {} adapter {}",
                            adapter.device_type, adapter.name
                        ),
                    ),
                    Err(e) => Self::cpu(format!("auto: the GPU could not start ({e})")),
                })
            }
        }
    }

    /// `primary` with `auto`'s fallback: a [`ResponseError::Gpu`] from it sends that batch
    /// and every later one to the CPU backend. For a GPU backend set up by hand
    /// ([`GpuBackend::with_steps_per_dispatch`], say).
    pub fn with_fallback(primary: impl Engine + 'static, reason: impl Into<String>) -> Self {
        AutoBackend {
            primary: Box::new(primary),
            falls_back: true,
            reason: reason.into(),
            fallback: OnceLock::new(),
        }
    }

    fn cpu(reason: impl Into<String>) -> Self {
        AutoBackend {
            primary: Box::new(CpuBackend),
            falls_back: false,
            reason: reason.into(),
            fallback: OnceLock::new(),
        }
    }

    /// Why this backend runs, for the summary line ("asked for", "auto: found DiscreteGpu
    /// adapter ...", "auto: no GPU adapter: ..."), and, once the run has fallen back, that
    /// it did.
    pub fn reason(&self) -> String {
        match self.fallback.get() {
            None => self.reason.clone(),
            Some(f) => format!("{}; then the GPU failed: {}", self.reason, f.error),
        }
    }

    /// The GPU backend for the inelastic stage of `compute`: the chosen one when `gpu` was
    /// asked for, None under `auto` and `cpu`. `auto` keeps that stage on the CPU: the
    /// kernel's speed on a hardware GPU is not measured yet, and its f32 strengths agree
    /// with the CPU's exact f64 ones to 2e-2, not to the 1e-3 of the search
    /// (docs/INELASTIC.md, "The GPU kernel"), so the GPU there is the user's choice.
    pub fn inelastic_gpu(&self) -> Option<&GpuBackend> {
        if self.falls_back {
            None
        } else {
            self.primary.as_gpu()
        }
    }

    /// The fallback, once it has happened (it happens at most once).
    pub fn fallback(&self) -> Option<&Fallback> {
        self.fallback.get()
    }

    /// Peaks for a batch, on the chosen backend or, after a GPU error under `auto`, on the
    /// CPU; [`Computed::fallback`] is set on the batch where that happened.
    pub fn compute_batch(
        &self,
        records: &[Record],
        grid: &OscillatorGrid,
        opts: &ResponseOptions,
    ) -> Result<Computed, ResponseError> {
        self.run(
            false,
            || self.primary.compute(records, grid, opts),
            || CpuBackend.compute(records, grid, opts),
        )
    }

    /// Pair peaks for a batch of pairs, with the same choice and fallback as
    /// [`Self::compute_batch`]; under `auto`, `--peaks exact` goes to the CPU (the GPU reads
    /// peaks at the samples or PEER's sub-steps only).
    pub fn compute_pairs_batch(
        &self,
        pairs: &[PairInput],
        grid: &OscillatorGrid,
        opts: &ResponseOptions,
        angles: Angles,
    ) -> Result<Computed<PairPeaks>, ResponseError> {
        self.run(
            self.falls_back && opts.peaks == PeakMode::Exact,
            || self.primary.compute_pairs(pairs, grid, opts, angles),
            || CpuBackend.compute_pairs(pairs, grid, opts, angles),
        )
    }

    /// The primary's result, or the CPU's when `to_cpu`, after a fallback, or when the
    /// primary fails with a GPU error under `auto` (which starts the fallback).
    fn run<P>(
        &self,
        to_cpu: bool,
        primary: impl FnOnce() -> Result<Vec<Result<P, ResponseError>>, ResponseError>,
        cpu: impl FnOnce() -> Result<Vec<Result<P, ResponseError>>, ResponseError>,
    ) -> Result<Computed<P>, ResponseError> {
        if !to_cpu && self.fallback.get().is_none() {
            match primary() {
                Err(error @ ResponseError::Gpu(_)) if self.falls_back => {
                    let new = Fallback {
                        from: Backend::describe(&*self.primary),
                        error,
                    };
                    // Another thread's batch may have failed first; then that one reports.
                    let fallback = self.fallback.set(new.clone()).is_ok().then_some(new);
                    return Ok(Computed {
                        peaks: cpu()?,
                        fallback,
                    });
                }
                other => {
                    return other.map(|peaks| Computed {
                        peaks,
                        fallback: None,
                    });
                }
            }
        }
        Ok(Computed {
            peaks: cpu()?,
            fallback: None,
        })
    }
}

impl Backend for AutoBackend {
    /// The backend now running: the chosen one's description, or the CPU's after a fallback.
    fn describe(&self) -> String {
        match self.fallback.get() {
            None => Backend::describe(&*self.primary),
            Some(_) => Backend::describe(&CpuBackend),
        }
    }

    /// [`AutoBackend::compute_batch`] without the fallback report ([`AutoBackend::fallback`]
    /// still tells).
    fn compute(
        &self,
        records: &[Record],
        grid: &OscillatorGrid,
        opts: &ResponseOptions,
    ) -> Result<Vec<Result<RecordPeaks, ResponseError>>, ResponseError> {
        self.compute_batch(records, grid, opts).map(|c| c.peaks)
    }
}

impl PairBackend for AutoBackend {
    /// The pair backend now running: the chosen one's, or the CPU's after a fallback.
    fn describe(&self) -> String {
        match self.fallback.get() {
            None => PairBackend::describe(&*self.primary),
            Some(_) => PairBackend::describe(&CpuBackend),
        }
    }

    /// [`AutoBackend::compute_pairs_batch`] without the fallback report.
    fn compute_pairs(
        &self,
        pairs: &[PairInput],
        grid: &OscillatorGrid,
        opts: &ResponseOptions,
        angles: Angles,
    ) -> Result<Vec<Result<PairPeaks, ResponseError>>, ResponseError> {
        self.compute_pairs_batch(pairs, grid, opts, angles)
            .map(|c| c.peaks)
    }
}

/// `auto`'s rule on what the probe found: the adapter to open, or why the CPU runs instead.
fn auto_adapter(
    method: Method,
    peaks: PeakMode,
    probed: Result<AdapterSummary, GpuError>,
    adapter_named: bool,
) -> Result<AdapterSummary, String> {
    if method != Method::Exact {
        return Err(format!("{method} runs on the CPU"));
    }
    if peaks == PeakMode::Exact {
        return Err("--peaks exact runs on the CPU".into());
    }
    let adapter = probed.map_err(|e| e.to_string())?;
    if adapter.is_software() && !adapter_named {
        return Err(format!(
            "the only adapter, {}, is a software one, slower than the CPU backend",
            adapter.name
        ));
    }
    Ok(adapter)
}

#[cfg(test)]
mod tests {
    use std::sync::Arc;
    use std::sync::atomic::{AtomicUsize, Ordering};

    use super::*;
    use crate::bench::Workload;

    fn adapter(device_type: &str) -> AdapterSummary {
        AdapterSummary {
            name: "Test Adapter 1".into(),
            device_type: device_type.into(),
            backend: "vulkan".into(),
            has_f64: true,
        }
    }

    #[test]
    fn choice_parses_and_prints_its_name() {
        for c in [BackendChoice::Auto, BackendChoice::Gpu, BackendChoice::Cpu] {
            assert_eq!(c.name().parse::<BackendChoice>(), Ok(c));
            assert_eq!(c.to_string(), c.name());
        }
        assert_eq!(" GPU ".parse::<BackendChoice>(), Ok(BackendChoice::Gpu));
        let e = "cuda".parse::<BackendChoice>().unwrap_err();
        assert!(
            e.contains("'cuda'") && e.contains("auto, gpu or cpu"),
            "{e}"
        );
    }

    #[test]
    fn auto_takes_a_hardware_gpu_for_the_exact_method() {
        for t in ["DiscreteGpu", "IntegratedGpu", "VirtualGpu"] {
            assert_eq!(
                auto_adapter(Method::Exact, PeakMode::Peer, Ok(adapter(t)), false),
                Ok(adapter(t))
            );
        }
    }

    #[test]
    fn auto_keeps_the_cpu_for_newmark_no_adapter_and_a_software_adapter() {
        for m in [Method::NewmarkAverage, Method::NewmarkLinear] {
            let why =
                auto_adapter(m, PeakMode::Peer, Ok(adapter("DiscreteGpu")), false).unwrap_err();
            assert_eq!(why, format!("{m} runs on the CPU"));
        }
        // The continuous-time maximum is the CPU's, however good the GPU.
        let why = auto_adapter(
            Method::Exact,
            PeakMode::Exact,
            Ok(adapter("DiscreteGpu")),
            true,
        )
        .unwrap_err();
        assert_eq!(why, "--peaks exact runs on the CPU");
        for peaks in [PeakMode::Samples, PeakMode::Peer] {
            assert!(auto_adapter(Method::Exact, peaks, Ok(adapter("DiscreteGpu")), false).is_ok());
        }
        let none = GpuError::NoAdapter("wgpu found none".into());
        assert_eq!(
            auto_adapter(Method::Exact, PeakMode::Peer, Err(none), false),
            Err("no GPU adapter: wgpu found none".into())
        );
        let why =
            auto_adapter(Method::Exact, PeakMode::Peer, Ok(adapter("Cpu")), false).unwrap_err();
        assert!(
            why.contains("Test Adapter 1") && why.contains("software"),
            "{why}"
        );
        // Named by QUAKESPEC_GPU_ADAPTER, a software adapter is taken.
        assert_eq!(
            auto_adapter(Method::Exact, PeakMode::Peer, Ok(adapter("Cpu")), true),
            Ok(adapter("Cpu"))
        );
    }

    #[test]
    fn gpu_refuses_newmark_and_exact_peaks_before_looking_for_an_adapter() {
        let e = AutoBackend::select(
            BackendChoice::Gpu,
            Precision::F32,
            Method::NewmarkLinear,
            PeakMode::Peer,
        )
        .unwrap_err();
        assert_eq!(
            e,
            SelectError::MethodNotOnGpu {
                method: Method::NewmarkLinear
            }
        );
        assert!(e.to_string().contains("newmark-linear"), "{e}");
        let e = AutoBackend::select(
            BackendChoice::Gpu,
            Precision::F32,
            Method::Exact,
            PeakMode::Exact,
        )
        .unwrap_err();
        assert_eq!(e, SelectError::PeaksNotOnGpu);
        let m = e.to_string();
        assert!(
            m.contains("--peaks exact") && m.contains("--backend cpu"),
            "{m}"
        );
        // auto with exact peaks: the CPU, whatever adapter there is.
        let auto = AutoBackend::select(
            BackendChoice::Auto,
            Precision::F32,
            Method::Exact,
            PeakMode::Exact,
        )
        .unwrap();
        assert_eq!(Backend::describe(&auto), Backend::describe(&CpuBackend));
        assert!(auto.reason().contains("--peaks exact"), "{}", auto.reason());
        let cpu = AutoBackend::select(
            BackendChoice::Cpu,
            Precision::F32,
            Method::Exact,
            PeakMode::Exact,
        )
        .unwrap();
        assert_eq!(cpu.reason(), "asked for");
        assert_eq!(Backend::describe(&cpu), Backend::describe(&CpuBackend));
    }

    /// A backend whose every call fails as a lost GPU would, counting its calls.
    #[derive(Default)]
    struct LostGpu {
        calls: Arc<AtomicUsize>,
    }

    impl Backend for LostGpu {
        fn describe(&self) -> String {
            "lost gpu".into()
        }
        fn compute(
            &self,
            _: &[Record],
            _: &OscillatorGrid,
            _: &ResponseOptions,
        ) -> Result<Vec<Result<RecordPeaks, ResponseError>>, ResponseError> {
            self.calls.fetch_add(1, Ordering::SeqCst);
            Err(ResponseError::Gpu("device lost (Unknown)".into()))
        }
    }

    impl PairBackend for LostGpu {
        fn describe(&self) -> String {
            "lost gpu".into()
        }
        fn compute_pairs(
            &self,
            _: &[PairInput],
            _: &OscillatorGrid,
            _: &ResponseOptions,
            _: Angles,
        ) -> Result<Vec<Result<PairPeaks, ResponseError>>, ResponseError> {
            self.calls.fetch_add(1, Ordering::SeqCst);
            Err(ResponseError::Gpu("device lost (Unknown)".into()))
        }
    }

    fn small_workload() -> (Vec<Record>, OscillatorGrid) {
        let w = Workload {
            records: 2,
            samples: 400,
            ..Workload::default()
        };
        (w.records(), w.grid())
    }

    /// The first batch's GPU error is reported once, that batch and the next are the CPU's
    /// own results, and the GPU is not asked again.
    #[test]
    fn a_gpu_error_moves_this_and_later_batches_to_the_cpu_and_is_reported_once() {
        let (records, grid) = small_workload();
        let opts = ResponseOptions::default();
        let gpu = LostGpu::default();
        let calls = gpu.calls.clone();
        let auto = AutoBackend::with_fallback(gpu, "auto: test");
        assert_eq!(Backend::describe(&auto), "lost gpu");
        let cpu = CpuBackend.compute(&records, &grid, &opts).unwrap();
        let first = auto.compute_batch(&records, &grid, &opts).unwrap();
        let f = first
            .fallback
            .expect("the first batch reports the fallback");
        assert_eq!(f.from, "lost gpu");
        assert_eq!(f.error, ResponseError::Gpu("device lost (Unknown)".into()));
        assert_eq!(
            f.to_string(),
            "lost gpu failed (GPU: device lost (Unknown)); this and the remaining batches go \
             to the CPU"
        );
        assert_eq!(first.peaks, cpu);
        let second = auto.compute_batch(&records, &grid, &opts).unwrap();
        assert_eq!(second.fallback, None, "reported once");
        assert_eq!(second.peaks, cpu);
        assert_eq!(
            calls.load(Ordering::SeqCst),
            1,
            "the GPU is not asked again"
        );
        assert_eq!(auto.fallback(), Some(&f));
        assert_eq!(Backend::describe(&auto), Backend::describe(&CpuBackend));
        assert_eq!(
            auto.reason(),
            "auto: test; then the GPU failed: GPU: device lost (Unknown)"
        );
    }

    /// `--backend gpu` asked for the GPU: its error is the caller's, not a silent CPU run.
    #[test]
    fn without_fallback_a_gpu_error_is_returned() {
        let (records, grid) = small_workload();
        let asked = AutoBackend {
            primary: Box::new(LostGpu::default()),
            falls_back: false,
            reason: "asked for".into(),
            fallback: OnceLock::new(),
        };
        assert_eq!(
            asked.compute_batch(&records, &grid, &ResponseOptions::default()),
            Err(ResponseError::Gpu("device lost (Unknown)".into()))
        );
        assert_eq!(asked.fallback(), None);
    }

    fn small_pairs() -> Vec<PairInput> {
        crate::bench::PairWorkload {
            pairs: 2,
            samples: 400,
            ..Default::default()
        }
        .pairs()
    }

    /// Pairs fall back as records do: the batch is the CPU's own result, reported once, and
    /// the GPU is not asked again (for pairs or records).
    #[test]
    fn a_gpu_error_on_pairs_moves_the_run_to_the_cpu() {
        let (records, grid) = small_workload();
        let pairs = small_pairs();
        let opts = ResponseOptions::default();
        let gpu = LostGpu::default();
        let calls = gpu.calls.clone();
        let auto = AutoBackend::with_fallback(gpu, "auto: test");
        assert_eq!(PairBackend::describe(&auto), "lost gpu");
        let angles = Angles::default();
        let cpu = CpuBackend
            .compute_pairs(&pairs, &grid, &opts, angles)
            .unwrap();
        let first = auto
            .compute_pairs_batch(&pairs, &grid, &opts, angles)
            .unwrap();
        assert_eq!(
            first.fallback.map(|f| f.error),
            Some(ResponseError::Gpu("device lost (Unknown)".into()))
        );
        assert_eq!(first.peaks, cpu);
        let second = auto
            .compute_pairs_batch(&pairs, &grid, &opts, angles)
            .unwrap();
        assert_eq!((second.fallback, second.peaks), (None, cpu));
        let recs = auto.compute_batch(&records, &grid, &opts).unwrap();
        assert_eq!(recs.fallback, None);
        assert_eq!(
            calls.load(Ordering::SeqCst),
            1,
            "the GPU is not asked again"
        );
        assert_eq!(
            PairBackend::describe(&auto),
            PairBackend::describe(&CpuBackend)
        );
    }

    /// `--peaks exact` for pairs under `auto` goes to the CPU without asking the GPU, and
    /// is no fallback; under `gpu` the GPU's answer is returned.
    #[test]
    fn exact_pair_peaks_go_to_the_cpu_under_auto() {
        // Few oscillators: the CPU's exact in-step maxima are slow.
        let grid = OscillatorGrid::new(vec![0.0, 0.2, 1.0], vec![0.05]).unwrap();
        let pairs = small_pairs();
        let exact = ResponseOptions {
            peaks: PeakMode::Exact,
            ..Default::default()
        };
        let gpu = LostGpu::default();
        let calls = gpu.calls.clone();
        let auto = AutoBackend::with_fallback(gpu, "auto: test");
        let got = auto.compute_pairs_batch(&pairs, &grid, &exact, Angles::default());
        let cpu = CpuBackend.compute_pairs(&pairs, &grid, &exact, Angles::default());
        assert_eq!(got.map(|c| (c.fallback, c.peaks)), cpu.map(|p| (None, p)));
        assert_eq!(calls.load(Ordering::SeqCst), 0, "the GPU is not asked");
        let asked = AutoBackend {
            primary: Box::new(LostGpu::default()),
            falls_back: false,
            reason: "asked for".into(),
            fallback: OnceLock::new(),
        };
        assert_eq!(
            asked.compute_pairs_batch(&pairs, &grid, &exact, Angles::default()),
            Err(ResponseError::Gpu("device lost (Unknown)".into()))
        );
    }

    /// A backend that refuses everything as unsupported, as a GPU refuses a method.
    struct Refuses;

    impl Backend for Refuses {
        fn describe(&self) -> String {
            "refuses".into()
        }
        fn compute(
            &self,
            _: &[Record],
            _: &OscillatorGrid,
            _: &ResponseOptions,
        ) -> Result<Vec<Result<RecordPeaks, ResponseError>>, ResponseError> {
            Err(ResponseError::Unsupported("not this method".into()))
        }
    }

    impl PairBackend for Refuses {
        fn describe(&self) -> String {
            "refuses".into()
        }
        fn compute_pairs(
            &self,
            _: &[PairInput],
            _: &OscillatorGrid,
            _: &ResponseOptions,
            _: Angles,
        ) -> Result<Vec<Result<PairPeaks, ResponseError>>, ResponseError> {
            Err(ResponseError::Unsupported("not this method".into()))
        }
    }

    /// Errors that are not the GPU's (a method the backend refuses) are never a reason to
    /// fall back: the CPU would hide a caller's mistake.
    #[test]
    fn only_gpu_errors_fall_back() {
        let (records, grid) = small_workload();
        let auto = AutoBackend::with_fallback(Refuses, "t");
        let opts = ResponseOptions::default();
        let refused = || ResponseError::Unsupported("not this method".into());
        assert_eq!(auto.compute_batch(&records, &grid, &opts), Err(refused()));
        assert_eq!(
            auto.compute_pairs_batch(&small_pairs(), &grid, &opts, Angles::default()),
            Err(refused())
        );
        assert_eq!(auto.fallback(), None);
    }
}
