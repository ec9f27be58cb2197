//! The GPU backend: every (record, period, damping) oscillator of a batch integrated in
//! parallel by one WGSL compute kernel (shaders/oscillator.wgsl) through wgpu.
//!
//! - [`adapter`]: which adapter the backend opens (ranking, `QUAKESPEC_GPU_ADAPTER`).
//! - [`layout`]: the structs that cross to the GPU and the packing of a batch into them
//!   (all records of a batch in one samples buffer, a span table, an oscillator table).
//! - [`mirror`]: the f32 kernel in plain Rust, for tests on machines with no adapter.
//! - [`inelastic`]: the inelastic kernel (shaders/inelastic.wgsl) on this device, for
//!   [`crate::inelastic::gpu`].
//! - [`pairs_layout`], [`pairs_mirror`]: the same for the pair kernel (shaders/pairs.wgsl):
//!   both horizontal components' oscillators of one (pair, period, damping) per invocation
//!   and the peak of the rotated response at every angle ([`PairBackend`]).
//!
//! Per batch: the host computes every oscillator's coefficients in f64
//! ([`coefficients::exact`](crate::response::coefficients::exact)), rounds them to the
//! kernel's precision (A − I, the increment form: docs/NUMERICS.md), uploads, then
//! advances the time loop in chunks of `steps_per_dispatch` steps, one submission each, so
//! that no dispatch runs long enough to trip a desktop GPU watchdog; the state and the
//! running peaks stay in a storage buffer between chunks. Device, queue and pipeline are
//! built once per [`GpuBackend`] and reused for every batch.
//!
//! Errors the GPU raises mid-batch (validation, out of memory, internal, device lost) are
//! caught by error scopes and callbacks and come back as [`ResponseError::Gpu`], never as
//! panics: [`AutoBackend`](crate::response::select::AutoBackend) then falls back to the CPU.
//!
//! Benchmarks time this backend through its public upload / run / read API
//! ([`GpuBackend::upload`], [`GpuBackend::run_uploaded`], [`GpuBackend::read_uploaded`]);
//! they live in [`crate::bench`].

pub mod adapter;
pub mod history_layout;
pub mod history_mirror;
pub mod inelastic;
pub mod layout;
pub mod mirror;
pub mod pairs_layout;
pub mod pairs_mirror;

use std::borrow::Cow;
use std::fmt;
use std::sync::{Arc, Mutex, mpsc};
use std::time::{Duration, Instant};

pub use self::adapter::{ADAPTER_ENV, AdapterSummary, check_precision, probe_adapter};
use self::adapter::{choose_adapter, new_instance};
use self::history_layout::{HistReal, HistoryInput};
use self::layout::{BatchLimits, Packed, Params, Real};
use self::pairs_layout::{PairPacked, PairParams, PairReal};
use crate::grid::OscillatorGrid;
use crate::record::Record;
use crate::response::pairs::{Angles, PairBackend, PairInput, PairPeaks};
use crate::response::{
    Backend, PeakMode, RecordPeaks, ResponseError, ResponseOptions, oscillator_steps,
};

/// Invocations per workgroup. Defined here only: [`shader_source`] writes it into the
/// kernel. 64 is a multiple of every vendor's SIMD width (32 NVIDIA, 64 AMD, 8–32 Intel)
/// and far below the 256 invocations WebGPU guarantees.
pub const WORKGROUP_SIZE: u32 = 64;

/// Default chunk of the time loop. 4096 steps × 33 300 oscillators (100 records × the
/// 333-oscillator NGA-West2 grid) is 1.4e8 oscillator-steps a dispatch: ~15 ms at 1e10/s on
/// a modest integrated GPU, far from the 2 s Windows TDR watchdog; and one chunk covers a
/// 40 s record at 0.01 s.
pub const DEFAULT_STEPS_PER_DISPATCH: u32 = 4096;

/// The kernel's source, before specialization ([`shader_source`]).
pub const SHADER_TEMPLATE: &str = include_str!("../../../shaders/oscillator.wgsl");

/// The pair kernel's source, before specialization ([`pair_shader_source`]).
pub const PAIR_SHADER_TEMPLATE: &str = include_str!("../../../shaders/pairs.wgsl");

/// The displacement-history kernel's WGSL, with the same placeholders as the peak kernel's.
pub const HISTORY_SHADER_TEMPLATE: &str = include_str!("../../../shaders/history.wgsl");

/// Floating-point precision of the kernel.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Default)]
pub enum Precision {
    /// Everywhere; ~2e-6..6e-6 relative error against f64 (docs/NUMERICS.md, "Floating point on the GPU").
    #[default]
    F32,
    /// Where the adapter has SHADER_F64; agrees with the CPU's f64 to ~1e-13.
    F64,
}

crate::response::named_options!(Precision, "precision",
    F32 => "f32" | "single",
    F64 => "f64" | "double",
);

/// Why the GPU backend could not be set up.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum GpuError {
    #[error("no GPU adapter: {0}")]
    NoAdapter(String),
    #[error(
        "adapter '{adapter}' ({device_type}) lacks SHADER_F64, which f64 precision needs; \
         use f32 precision or the CPU backend"
    )]
    NoF64 {
        adapter: String,
        device_type: String,
    },
    #[error("adapter '{adapter}': cannot open a device: {message}")]
    RequestDevice { adapter: String, message: String },
    #[error("adapter '{adapter}': cannot build the {precision} kernel: {message}")]
    Pipeline {
        adapter: String,
        precision: Precision,
        message: String,
    },
    #[error(transparent)]
    Response(#[from] ResponseError),
}

impl From<GpuError> for ResponseError {
    fn from(e: GpuError) -> Self {
        match e {
            GpuError::Response(r) => r,
            other => ResponseError::Gpu(other.to_string()),
        }
    }
}

/// The kernel's WGSL for `precision`: the template with its element type and workgroup
/// size written in.
pub fn shader_source(precision: Precision) -> String {
    let float = match precision {
        Precision::F32 => <f32 as Real>::WGSL,
        Precision::F64 => <f64 as Real>::WGSL,
    };
    SHADER_TEMPLATE
        .replace("{{FLOAT}}", float)
        .replace("{{WORKGROUP_SIZE}}", &WORKGROUP_SIZE.to_string())
}

/// The history kernel's WGSL for `precision`: its element type and workgroup size written in.
pub fn history_shader_source(precision: Precision) -> String {
    let float = match precision {
        Precision::F32 => <f32 as Real>::WGSL,
        Precision::F64 => <f64 as Real>::WGSL,
    };
    HISTORY_SHADER_TEMPLATE
        .replace("{{FLOAT}}", float)
        .replace("{{WORKGROUP_SIZE}}", &WORKGROUP_SIZE.to_string())
}

/// The pair kernel's WGSL for `precision`: the template with its element type, workgroup
/// size and the angle shortcut's slack and floor ([`pairs_layout::SKIP_SLACK_F32`],
/// [`pairs_layout::SKIP_FLOOR_M`]) written in.
pub fn pair_shader_source(precision: Precision) -> String {
    let (float, slack) = match precision {
        Precision::F32 => (<f32 as Real>::WGSL, <f32 as PairReal>::skip_slack_wgsl()),
        Precision::F64 => (<f64 as Real>::WGSL, <f64 as PairReal>::skip_slack_wgsl()),
    };
    PAIR_SHADER_TEMPLATE
        .replace("{{FLOAT}}", float)
        .replace("{{WORKGROUP_SIZE}}", &WORKGROUP_SIZE.to_string())
        .replace("{{SKIP_SLACK}}", &slack)
        // 2^-40, exact in both precisions; `{:?}` gives the digits that round-trip.
        .replace(
            "{{SKIP_FLOOR}}",
            &format!("{:?}", pairs_layout::SKIP_FLOOR_M),
        )
}

/// Faults reported outside error scopes, shared with wgpu's callbacks.
#[derive(Debug, Default)]
struct FaultLog {
    /// Set once by the device-lost callback; a lost device stays lost.
    lost: Option<String>,
    /// Errors raised where no scope of ours was open; reported once.
    uncaptured: Vec<String>,
}

type Faults = Arc<Mutex<FaultLog>>;

/// The wgpu backend. Cheap to share (`&GpuBackend` is `Sync`); build it once.
pub struct GpuBackend {
    device: wgpu::Device,
    queue: wgpu::Queue,
    pipeline: wgpu::ComputePipeline,
    bind_layout: wgpu::BindGroupLayout,
    pair_pipeline: wgpu::ComputePipeline,
    pair_bind_layout: wgpu::BindGroupLayout,
    history_pipeline: wgpu::ComputePipeline,
    history_bind_layout: wgpu::BindGroupLayout,
    /// The inelastic kernel (shaders/inelastic.wgsl), built on first use
    /// ([`inelastic`]): an error is kept as its message.
    inelastic: std::sync::OnceLock<Result<inelastic::InelasticPipeline, String>>,
    /// Whether the pair kernel skips the angle loop where no peak can grow (always, but
    /// for the tests that check the shortcut against every angle at every step).
    pair_shortcut: bool,
    /// Loop iterations one invocation may run, where the adapter cuts loops short
    /// ([`pairs_layout::SOFTWARE_LOOP_ITERATIONS`] on software adapters).
    loop_limit: Option<u64>,
    adapter: AdapterSummary,
    precision: Precision,
    limits: BatchLimits,
    adapter_limits: BatchLimits,
    steps_per_dispatch: u32,
    faults: Faults,
}

impl fmt::Debug for GpuBackend {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.debug_struct("GpuBackend")
            .field("adapter", &self.adapter)
            .field("precision", &self.precision)
            .field("limits", &self.limits)
            .field("steps_per_dispatch", &self.steps_per_dispatch)
            .finish()
    }
}

/// One batch resident on the GPU.
struct GpuBatch {
    params: wgpu::Buffer,
    states: wgpu::Buffer,
    readback: wgpu::Buffer,
    bind_group: wgpu::BindGroup,
    n_osc: u32,
    max_steps: u32,
    max_ns: u32,
    owners: Vec<(usize, usize)>,
}

/// One batch of pairs resident on the GPU.
struct GpuPairBatch {
    params: wgpu::Buffer,
    states: wgpu::Buffer,
    peaks: wgpu::Buffer,
    readback: wgpu::Buffer,
    bind_group: wgpu::BindGroup,
    n_osc: u32,
    max_steps: u32,
    owners: Vec<(usize, usize)>,
}

/// A whole set of records uploaded once, for timing the dispatches alone
/// ([`GpuBackend::run_uploaded`]).
pub struct Uploaded {
    batches: Vec<GpuBatch>,
    rigid: Vec<RecordPeaks>,
    /// Oscillator-steps one run integrates ([`oscillator_steps`]).
    pub oscillator_steps: u64,
}

impl GpuBackend {
    /// Picks an adapter (discrete > integrated > virtual > software, or the one
    /// [`ADAPTER_ENV`] names), opens a device with the adapter's own limits and builds the
    /// kernel for `precision`.
    pub fn new(precision: Precision) -> Result<Self, GpuError> {
        let instance = new_instance();
        let adapter = choose_adapter(&instance)?;
        let summary = AdapterSummary::of(&adapter);
        check_precision(
            &summary.name,
            &summary.device_type,
            adapter.features(),
            precision,
        )?;
        let required_features = match precision {
            Precision::F32 => wgpu::Features::empty(),
            Precision::F64 => wgpu::Features::SHADER_F64,
        };
        let alimits = adapter.limits();
        let (device, queue) = pollster::block_on(adapter.request_device(&wgpu::DeviceDescriptor {
            label: Some("quakespec"),
            required_features,
            // The adapter's own limits: the default storage binding (128 MiB) is below what
            // discrete GPUs offer, and batches are sized from these.
            required_limits: alimits.clone(),
            experimental_features: wgpu::ExperimentalFeatures::disabled(),
            memory_hints: wgpu::MemoryHints::Performance,
            trace: wgpu::Trace::Off,
        }))
        .map_err(|e| GpuError::RequestDevice {
            adapter: summary.name.clone(),
            message: e.to_string(),
        })?;

        let faults: Faults = Arc::default();
        {
            let f = faults.clone();
            device.set_device_lost_callback(move |reason, msg| {
                let detail = if msg.is_empty() {
                    String::new()
                } else {
                    format!(": {msg}")
                };
                lock(&f).lost = Some(format!("device lost ({reason:?}){detail}"));
            });
            let f = faults.clone();
            // The default handler panics; an error outside our scopes must still come back
            // as a ResponseError.
            device.on_uncaptured_error(Arc::new(move |e: wgpu::Error| {
                lock(&f).uncaptured.push(e.to_string());
            }));
        }

        let limits = BatchLimits {
            max_binding_bytes: alimits
                .max_storage_buffer_binding_size
                .min(alimits.max_buffer_size),
            max_workgroups_per_dim: alimits.max_compute_workgroups_per_dimension,
            workgroup_size: WORKGROUP_SIZE,
        };
        let (pipeline, bind_layout, pair_pipeline, pair_bind_layout, history) =
            with_error_scopes(&device, || {
                let (p, l) = build_pipeline(
                    &device,
                    "oscillator kernel",
                    shader_source(precision),
                    &OSCILLATOR_BINDINGS,
                );
                let (pp, pl) = build_pipeline(
                    &device,
                    "pair kernel",
                    pair_shader_source(precision),
                    &PAIR_BINDINGS,
                );
                let h = build_pipeline(
                    &device,
                    "history kernel",
                    history_shader_source(precision),
                    &HISTORY_BINDINGS,
                );
                Ok((p, l, pp, pl, h))
            })
            .map_err(|e| GpuError::Pipeline {
                adapter: summary.name.clone(),
                precision,
                message: match e {
                    ResponseError::Gpu(m) => m,
                    other => other.to_string(),
                },
            })?;
        Ok(GpuBackend {
            device,
            queue,
            pipeline,
            bind_layout,
            pair_pipeline,
            pair_bind_layout,
            history_pipeline: history.0,
            history_bind_layout: history.1,
            inelastic: std::sync::OnceLock::new(),
            pair_shortcut: true,
            loop_limit: summary
                .is_software()
                .then_some(pairs_layout::SOFTWARE_LOOP_ITERATIONS),
            adapter: summary,
            precision,
            limits,
            adapter_limits: limits,
            steps_per_dispatch: DEFAULT_STEPS_PER_DISPATCH,
            faults,
        })
    }

    /// Steps each dispatch advances at most (≥ 1; fewer for very wide batches, see
    /// [`layout::MAX_OSC_STEPS_PER_DISPATCH`]): smaller for a slow GPU under a watchdog.
    pub fn with_steps_per_dispatch(mut self, steps: u32) -> Self {
        self.steps_per_dispatch = steps.max(1);
        self
    }

    /// Smaller batches than the adapter allows (tests use this to force splitting and 2-D
    /// dispatches); never larger than the adapter's limits.
    pub fn with_batch_limits(mut self, limits: BatchLimits) -> Self {
        let a = self.adapter_limits;
        self.limits = BatchLimits {
            max_binding_bytes: limits.max_binding_bytes.min(a.max_binding_bytes),
            max_workgroups_per_dim: limits
                .max_workgroups_per_dim
                .clamp(1, a.max_workgroups_per_dim),
            workgroup_size: WORKGROUP_SIZE,
        };
        self
    }

    /// `false`: the pair kernel evaluates every angle at every (sub-)step instead of
    /// skipping the steps where no angle's peak can grow. Only for testing that the
    /// shortcut changes nothing; it makes pairs many times slower.
    pub fn with_pair_shortcut(mut self, shortcut: bool) -> Self {
        self.pair_shortcut = shortcut;
        self
    }

    pub fn batch_limits(&self) -> BatchLimits {
        self.limits
    }

    pub fn steps_per_dispatch(&self) -> u32 {
        self.steps_per_dispatch
    }

    pub fn precision(&self) -> Precision {
        self.precision
    }

    pub fn adapter(&self) -> &AdapterSummary {
        &self.adapter
    }

    /// Destroys the device, as a driver reset would; later calls return
    /// [`ResponseError::Gpu`]. For tests of the error path.
    #[doc(hidden)]
    pub fn destroy_device(&self) {
        self.device.destroy();
    }

    /// Packs and uploads every batch of `records`; nothing is dispatched yet.
    pub fn upload(
        &self,
        records: &[Record],
        grid: &OscillatorGrid,
        opts: &ResponseOptions,
    ) -> Result<Uploaded, ResponseError> {
        super::require_exact(opts, "GPU", "; use the CPU backend")?;
        require_sampled_peaks(opts)?;
        self.checked(|| {
            let rigid = mirror::rigid_filled(records, grid, opts.tail_s);
            let batches = match self.precision {
                Precision::F32 => self.upload_all::<f32>(records, grid, opts)?,
                Precision::F64 => self.upload_all::<f64>(records, grid, opts)?,
            };
            Ok(Uploaded {
                batches,
                rigid,
                oscillator_steps: oscillator_steps(records, grid, opts.tail_s),
            })
        })
    }

    fn upload_all<R: Real>(
        &self,
        records: &[Record],
        grid: &OscillatorGrid,
        opts: &ResponseOptions,
    ) -> Result<Vec<GpuBatch>, ResponseError> {
        Ok(
            layout::plan::<R>(records, grid, opts.tail_s, opts.peaks, &self.limits)?
                .iter()
                .map(|p| self.upload_batch(p))
                .collect(),
        )
    }

    fn upload_batch<R: Real>(&self, p: &Packed<R>) -> GpuBatch {
        let samples = self.storage_with("samples", bytemuck::cast_slice(&p.samples));
        let spans = self.storage_with("spans", bytemuck::cast_slice(&p.spans));
        let oscs = self.storage_with("oscs", bytemuck::cast_slice(&p.oscs));
        let state_bytes = (p.oscs.len() * std::mem::size_of::<R::State>()) as u64;
        let states = self.device.create_buffer(&wgpu::BufferDescriptor {
            label: Some("states"),
            size: state_bytes,
            usage: wgpu::BufferUsages::STORAGE
                | wgpu::BufferUsages::COPY_SRC
                | wgpu::BufferUsages::COPY_DST,
            mapped_at_creation: false,
        });
        let readback = self.device.create_buffer(&wgpu::BufferDescriptor {
            label: Some("readback"),
            size: state_bytes,
            usage: wgpu::BufferUsages::MAP_READ | wgpu::BufferUsages::COPY_DST,
            mapped_at_creation: false,
        });
        let params = self.device.create_buffer(&wgpu::BufferDescriptor {
            label: Some("params"),
            size: std::mem::size_of::<Params>() as u64,
            usage: wgpu::BufferUsages::UNIFORM | wgpu::BufferUsages::COPY_DST,
            mapped_at_creation: false,
        });
        // Binding order: shaders/oscillator.wgsl, @group(0) @binding(0..4).
        let bind_group = self.device.create_bind_group(&wgpu::BindGroupDescriptor {
            label: Some("oscillator batch"),
            layout: &self.bind_layout,
            entries: &[&params, &samples, &spans, &oscs, &states]
                .iter()
                .enumerate()
                .map(|(i, b)| wgpu::BindGroupEntry {
                    binding: i as u32,
                    resource: b.as_entire_binding(),
                })
                .collect::<Vec<_>>(),
        });
        GpuBatch {
            params,
            states,
            readback,
            bind_group,
            n_osc: p.n_osc(),
            max_steps: p.max_steps,
            max_ns: p.max_ns,
            owners: p.owners.clone(),
        }
    }

    /// Submits one batch's chunks: clear the state, then one submission per chunk.
    fn submit_batch(&self, b: &GpuBatch) {
        let (x, y, row_len) = self.limits.dispatch_shape(b.n_osc);
        let mut first = true;
        for (step0, nsteps) in layout::chunks(
            b.max_steps,
            layout::chunk_len(b.n_osc, b.max_ns, self.steps_per_dispatch, self.loop_limit),
        ) {
            // Staged writes land before the next submission's commands, so each chunk sees
            // its own step0.
            let params = Params {
                step0,
                nsteps,
                n_osc: b.n_osc,
                row_len,
            };
            self.queue
                .write_buffer(&b.params, 0, bytemuck::bytes_of(&params));
            // From rest, also when an uploaded batch is run again.
            let clear: &[&wgpu::Buffer] = if first { &[&b.states] } else { &[] };
            self.submit_chunk("oscillators", &self.pipeline, &b.bind_group, clear, (x, y));
            first = false;
        }
    }

    /// One chunk's submission, for either kernel: clear `clear` (the first chunk of a
    /// batch), then one dispatch of `pipeline` over (x, y) workgroups. Staged writes land
    /// before the next submission's commands, so each chunk sees its own parameters.
    fn submit_chunk(
        &self,
        label: &str,
        pipeline: &wgpu::ComputePipeline,
        bind_group: &wgpu::BindGroup,
        clear: &[&wgpu::Buffer],
        (x, y): (u32, u32),
    ) {
        let mut enc = self
            .device
            .create_command_encoder(&wgpu::CommandEncoderDescriptor { label: Some(label) });
        for buffer in clear {
            enc.clear_buffer(buffer, 0, None);
        }
        {
            let mut pass = enc.begin_compute_pass(&wgpu::ComputePassDescriptor {
                label: Some(label),
                timestamp_writes: None,
            });
            pass.set_pipeline(pipeline);
            pass.set_bind_group(0, bind_group, &[]);
            pass.dispatch_workgroups(x, y, 1);
        }
        self.queue.submit([enc.finish()]);
    }

    fn wait(&self) -> Result<(), ResponseError> {
        self.device
            .poll(wgpu::PollType::wait_indefinitely())
            .map(|_| ())
            .map_err(|e| ResponseError::Gpu(format!("waiting for the GPU: {e}")))
    }

    /// Copies a batch's states back and scatters its peaks into `out`.
    fn read_batch(&self, b: &GpuBatch, out: &mut [RecordPeaks]) -> Result<(), ResponseError> {
        let mut enc = self
            .device
            .create_command_encoder(&wgpu::CommandEncoderDescriptor {
                label: Some("readback"),
            });
        enc.copy_buffer_to_buffer(&b.states, 0, &b.readback, 0, None);
        self.queue.submit([enc.finish()]);
        self.map_readback(&b.readback, |view| match self.precision {
            Precision::F32 => scatter::<f32>(view, &b.owners, out),
            Precision::F64 => scatter::<f64>(view, &b.owners, out),
        })
    }

    /// Maps `readback` (after the copy into it was submitted), hands its bytes to `f` and
    /// unmaps it; a fault or a map that does not complete is a [`ResponseError::Gpu`].
    fn map_readback(
        &self,
        readback: &wgpu::Buffer,
        f: impl FnOnce(&[u8]),
    ) -> Result<(), ResponseError> {
        let (tx, rx) = mpsc::channel();
        readback.map_async(wgpu::MapMode::Read, .., move |r| drop(tx.send(r)));
        self.wait()?;
        self.check_faults()?;
        // The wait has run every callback of finished work; a map still pending now never
        // completes (a blocking recv could hang on a wedged device).
        rx.try_recv()
            .map_err(|_| ResponseError::Gpu("the results' readback did not complete".into()))?
            .map_err(|e| ResponseError::Gpu(format!("mapping the results: {e}")))?;
        {
            let view = readback
                .get_mapped_range(..)
                .map_err(|e| ResponseError::Gpu(format!("reading the results: {e}")))?;
            f(&view);
        }
        readback.unmap();
        Ok(())
    }

    /// Dispatches every batch of `up` and waits: the dispatch-only time (no upload, no
    /// readback), for the benchmark.
    pub fn run_uploaded(&self, up: &Uploaded) -> Result<Duration, ResponseError> {
        self.checked(|| {
            let t = Instant::now();
            for b in &up.batches {
                self.submit_batch(b);
            }
            self.wait()?;
            Ok(t.elapsed())
        })
    }

    /// Peaks of an uploaded set after [`Self::run_uploaded`].
    pub fn read_uploaded(&self, up: &Uploaded) -> Result<Vec<RecordPeaks>, ResponseError> {
        self.checked(|| {
            let mut out = up.rigid.clone();
            for b in &up.batches {
                self.read_batch(b, &mut out)?;
            }
            Ok(out)
        })
    }

    /// Runs `f` inside error scopes for every error kind. Errors the scopes caught and
    /// faults the callbacks reported (device lost first: it explains the rest) become one
    /// [`ResponseError::Gpu`] that names the adapter.
    fn checked<T>(&self, f: impl FnOnce() -> Result<T, ResponseError>) -> Result<T, ResponseError> {
        self.check_faults()?;
        let r = with_error_scopes(&self.device, f);
        // A non-blocking poll lets wgpu deliver a pending device-lost callback; its own
        // result adds nothing to what the scopes and callbacks say.
        let _ = self.device.poll(wgpu::PollType::Poll);
        let faults = self.take_faults();
        match (r, faults) {
            (Ok(v), None) => Ok(v),
            (Ok(_), Some(f)) => Err(self.gpu_error(f)),
            (Err(ResponseError::Gpu(m)), None) => Err(self.gpu_error(m)),
            (Err(ResponseError::Gpu(m)), Some(f)) => Err(self.gpu_error(format!("{f}; {m}"))),
            (Err(other), _) => Err(other),
        }
    }

    fn check_faults(&self) -> Result<(), ResponseError> {
        match self.take_faults() {
            None => Ok(()),
            Some(f) => Err(self.gpu_error(f)),
        }
    }

    /// The faults so far, device loss first; uncaptured errors are reported once.
    fn take_faults(&self) -> Option<String> {
        let mut log = lock(&self.faults);
        let mut all: Vec<String> = log.lost.iter().cloned().collect();
        all.append(&mut log.uncaptured);
        (!all.is_empty()).then(|| all.join("; "))
    }

    fn gpu_error(&self, message: String) -> ResponseError {
        ResponseError::Gpu(format!("{}: {message}", self.adapter.name))
    }
}

/// The kernel reads peaks at the samples or at PEER's sub-steps; `--peaks exact` (the
/// continuous-time maximum, found by root finding inside each step) is the CPU's.
pub(crate) fn require_sampled_peaks(opts: &ResponseOptions) -> Result<(), ResponseError> {
    if opts.peaks == PeakMode::Exact {
        return Err(ResponseError::Unsupported(PEAKS_EXACT_NOT_ON_GPU.into()));
    }
    Ok(())
}

/// Why the GPU refuses `--peaks exact`, and what to do instead.
pub const PEAKS_EXACT_NOT_ON_GPU: &str = "the gpu backend reads peaks at the samples or at PEER's \
     sub-steps (--peaks samples or peer), not --peaks exact: use --backend cpu, or auto, \
     which takes the CPU for exact";

fn lock(faults: &Faults) -> std::sync::MutexGuard<'_, FaultLog> {
    // A panic while holding the lock leaves the log readable; keep reporting.
    faults.lock().unwrap_or_else(|p| p.into_inner())
}

fn scatter<R: Real>(bytes: &[u8], owners: &[(usize, usize)], out: &mut [RecordPeaks]) {
    // Copy out rather than cast in place: a mapped range need not be 8-byte aligned.
    let states: Vec<R::State> = bytemuck::pod_collect_to_vec(bytes);
    for (s, &(ri, gi)) in states.iter().zip(owners) {
        out[ri][gi] = R::peaks(s);
    }
}

/// Runs `f` with out-of-memory, validation and internal error scopes pushed, pops them
/// innermost first and reports the first error any caught.
fn with_error_scopes<T>(
    device: &wgpu::Device,
    f: impl FnOnce() -> Result<T, ResponseError>,
) -> Result<T, ResponseError> {
    let oom = device.push_error_scope(wgpu::ErrorFilter::OutOfMemory);
    let validation = device.push_error_scope(wgpu::ErrorFilter::Validation);
    let internal = device.push_error_scope(wgpu::ErrorFilter::Internal);
    let r = f();
    let errors: Vec<String> = [
        ("internal error", internal.pop()),
        ("validation error", validation.pop()),
        ("out of memory", oom.pop()),
    ]
    .into_iter()
    .filter_map(|(what, fut)| pollster::block_on(fut).map(|e| format!("{what}: {e}")))
    .collect();
    match (r, errors.is_empty()) {
        (Ok(v), true) => Ok(v),
        (Err(e), true) => Err(e),
        (_, false) => Err(ResponseError::Gpu(errors.join("; "))),
    }
}

/// How the kernel sees one binding of group 0.
#[derive(Debug, Clone, Copy)]
enum Binding {
    /// A uniform of this many bytes.
    Uniform(u64),
    Read,
    ReadWrite,
}

/// shaders/oscillator.wgsl, @group(0) @binding(0..4).
const OSCILLATOR_BINDINGS: [Binding; 5] = [
    Binding::Uniform(std::mem::size_of::<Params>() as u64),
    Binding::Read,
    Binding::Read,
    Binding::Read,
    Binding::ReadWrite,
];

/// shaders/pairs.wgsl, @group(0) @binding(0..6): params, samples, spans, oscs, cos_sin,
/// states, peaks.
const PAIR_BINDINGS: [Binding; 7] = [
    Binding::Uniform(std::mem::size_of::<PairParams>() as u64),
    Binding::Read,
    Binding::Read,
    Binding::Read,
    Binding::Read,
    Binding::ReadWrite,
    Binding::ReadWrite,
];

/// shaders/history.wgsl, @group(0) @binding(0..5): params, samples, spans, oscs, states,
/// history.
const HISTORY_BINDINGS: [Binding; 6] = [
    Binding::Uniform(std::mem::size_of::<Params>() as u64),
    Binding::Read,
    Binding::Read,
    Binding::Read,
    Binding::ReadWrite,
    Binding::ReadWrite,
];

fn build_pipeline(
    device: &wgpu::Device,
    label: &str,
    source: String,
    bindings: &[Binding],
) -> (wgpu::ComputePipeline, wgpu::BindGroupLayout) {
    let module = device.create_shader_module(wgpu::ShaderModuleDescriptor {
        label: Some(label),
        source: wgpu::ShaderSource::Wgsl(Cow::Owned(source)),
    });
    let entries: Vec<wgpu::BindGroupLayoutEntry> = bindings
        .iter()
        .enumerate()
        .map(|(i, b)| wgpu::BindGroupLayoutEntry {
            binding: i as u32,
            visibility: wgpu::ShaderStages::COMPUTE,
            ty: match *b {
                Binding::Uniform(size) => wgpu::BindingType::Buffer {
                    ty: wgpu::BufferBindingType::Uniform,
                    has_dynamic_offset: false,
                    min_binding_size: wgpu::BufferSize::new(size),
                },
                Binding::Read | Binding::ReadWrite => wgpu::BindingType::Buffer {
                    ty: wgpu::BufferBindingType::Storage {
                        read_only: matches!(b, Binding::Read),
                    },
                    has_dynamic_offset: false,
                    min_binding_size: None,
                },
            },
            count: None,
        })
        .collect();
    let bind_layout = device.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
        label: Some(label),
        entries: &entries,
    });
    let layout = device.create_pipeline_layout(&wgpu::PipelineLayoutDescriptor {
        label: Some(label),
        bind_group_layouts: &[Some(&bind_layout)],
        immediate_size: 0,
    });
    let pipeline = device.create_compute_pipeline(&wgpu::ComputePipelineDescriptor {
        label: Some(label),
        layout: Some(&layout),
        module: &module,
        entry_point: Some("main"),
        compilation_options: Default::default(),
        cache: None,
    });
    (pipeline, bind_layout)
}

impl GpuBackend {
    /// The relative displacement u(t), m, of every oscillator of every input at every
    /// sample (`[input][oscillator][sample]`, from rest: u = 0 at sample 0), by the exact
    /// recurrence at the record's own step: what `rha` superposes. Batches respect the
    /// adapter's limits; each is uploaded, run in chunks and read back before the next.
    pub fn displacement_histories(
        &self,
        inputs: &[HistoryInput],
    ) -> Result<Vec<Vec<Vec<f64>>>, ResponseError> {
        let mut out = history_layout::empty_histories(inputs);
        match self.precision {
            Precision::F32 => self.run_history_batches::<f32>(inputs, &mut out)?,
            Precision::F64 => self.run_history_batches::<f64>(inputs, &mut out)?,
        }
        Ok(out)
    }

    fn run_history_batches<R: HistReal>(
        &self,
        inputs: &[HistoryInput],
        out: &mut [Vec<Vec<f64>>],
    ) -> Result<(), ResponseError> {
        for p in history_layout::plan::<R>(inputs, &self.limits)? {
            self.checked(|| {
                let samples = self.storage_with("samples", bytemuck::cast_slice(&p.samples));
                let spans = self.storage_with("spans", bytemuck::cast_slice(&p.spans));
                let oscs = self.storage_with("oscs", bytemuck::cast_slice(&p.oscs));
                let buffer = |label, size: usize, usage| {
                    self.device.create_buffer(&wgpu::BufferDescriptor {
                        label: Some(label),
                        size: size as u64,
                        usage,
                        mapped_at_creation: false,
                    })
                };
                let rw = wgpu::BufferUsages::STORAGE
                    | wgpu::BufferUsages::COPY_SRC
                    | wgpu::BufferUsages::COPY_DST;
                let states = buffer(
                    "history states",
                    p.oscs.len() * std::mem::size_of::<R::HistState>(),
                    rw,
                );
                let history_bytes = p.history_len * std::mem::size_of::<R>();
                let history = buffer("history", history_bytes, rw);
                let readback = buffer(
                    "history readback",
                    history_bytes,
                    wgpu::BufferUsages::MAP_READ | wgpu::BufferUsages::COPY_DST,
                );
                let params = buffer(
                    "history params",
                    std::mem::size_of::<Params>(),
                    wgpu::BufferUsages::UNIFORM | wgpu::BufferUsages::COPY_DST,
                );
                // Binding order: shaders/history.wgsl, @group(0) @binding(0..5).
                let bind_group = self.device.create_bind_group(&wgpu::BindGroupDescriptor {
                    label: Some("history batch"),
                    layout: &self.history_bind_layout,
                    entries: &[&params, &samples, &spans, &oscs, &states, &history]
                        .iter()
                        .enumerate()
                        .map(|(i, b)| wgpu::BindGroupEntry {
                            binding: i as u32,
                            resource: b.as_entire_binding(),
                        })
                        .collect::<Vec<_>>(),
                });
                let (x, y, row_len) = self.limits.dispatch_shape(p.n_osc());
                let len = layout::chunk_len(p.n_osc(), 1, self.steps_per_dispatch, self.loop_limit);
                let mut first = true;
                for (step0, nsteps) in layout::chunks(p.max_steps, len) {
                    let prm = Params {
                        step0,
                        nsteps,
                        n_osc: p.n_osc(),
                        row_len,
                    };
                    self.queue
                        .write_buffer(&params, 0, bytemuck::bytes_of(&prm));
                    // Sample 0 of every history is the rest the clear leaves.
                    let clear: &[&wgpu::Buffer] = if first { &[&states, &history] } else { &[] };
                    self.submit_chunk(
                        "histories",
                        &self.history_pipeline,
                        &bind_group,
                        clear,
                        (x, y),
                    );
                    first = false;
                }
                let mut enc = self
                    .device
                    .create_command_encoder(&wgpu::CommandEncoderDescriptor {
                        label: Some("history readback"),
                    });
                enc.copy_buffer_to_buffer(&history, 0, &readback, 0, None);
                self.queue.submit([enc.finish()]);
                self.map_readback(&readback, |view| {
                    // Copy out: a mapped range need not be 8-byte aligned.
                    let values: Vec<R> = bytemuck::pod_collect_to_vec(view);
                    history_layout::scatter(&values, &p.owners, out);
                })
            })?;
        }
        Ok(())
    }
}

impl Backend for GpuBackend {
    fn describe(&self) -> String {
        format!(
            "gpu (wgpu {}, {}, {}, {})",
            self.adapter.backend, self.adapter.name, self.adapter.device_type, self.precision
        )
    }

    fn as_gpu(&self) -> Option<&GpuBackend> {
        Some(self)
    }

    fn compute(
        &self,
        records: &[Record],
        grid: &OscillatorGrid,
        opts: &ResponseOptions,
    ) -> Result<Vec<Result<RecordPeaks, ResponseError>>, ResponseError> {
        super::require_exact(opts, "GPU", "; use the CPU backend")?;
        require_sampled_peaks(opts)?;
        let mut out = mirror::rigid_filled(records, grid, opts.tail_s);
        // One GPU batch resident at a time: upload, dispatch, read back, drop.
        match self.precision {
            Precision::F32 => self.run_batches::<f32>(records, grid, opts, &mut out)?,
            Precision::F64 => self.run_batches::<f64>(records, grid, opts, &mut out)?,
        }
        Ok(out.into_iter().map(Ok).collect())
    }
}

impl GpuBackend {
    fn run_batches<R: Real>(
        &self,
        records: &[Record],
        grid: &OscillatorGrid,
        opts: &ResponseOptions,
        out: &mut [RecordPeaks],
    ) -> Result<(), ResponseError> {
        for packed in layout::plan::<R>(records, grid, opts.tail_s, opts.peaks, &self.limits)? {
            self.checked(|| {
                let b = self.upload_batch(&packed);
                self.submit_batch(&b);
                self.read_batch(&b, out)
            })?;
        }
        Ok(())
    }
}

impl GpuBackend {
    /// Creates a storage buffer holding `bytes`. create_buffer + write_buffer rather than
    /// create_buffer_init: the latter maps at creation and panics if the device is gone;
    /// this way a lost device is an error.
    fn storage_with(&self, label: &str, bytes: &[u8]) -> wgpu::Buffer {
        let buf = self.device.create_buffer(&wgpu::BufferDescriptor {
            label: Some(label),
            size: bytes.len() as u64,
            usage: wgpu::BufferUsages::STORAGE | wgpu::BufferUsages::COPY_DST,
            mapped_at_creation: false,
        });
        self.queue.write_buffer(&buf, 0, bytes);
        buf
    }

    fn upload_pair_batch<R: PairReal>(
        &self,
        p: &PairPacked<R>,
        cos_sin: &wgpu::Buffer,
        n_angles: u32,
    ) -> GpuPairBatch {
        let samples = self.storage_with("pair samples", bytemuck::cast_slice(&p.samples));
        let spans = self.storage_with("pair spans", bytemuck::cast_slice(&p.spans));
        let oscs = self.storage_with("pair oscs", bytemuck::cast_slice(&p.oscs));
        let zeroed = |label: &str, size: u64, extra: wgpu::BufferUsages| {
            self.device.create_buffer(&wgpu::BufferDescriptor {
                label: Some(label),
                size,
                usage: wgpu::BufferUsages::STORAGE | wgpu::BufferUsages::COPY_DST | extra,
                mapped_at_creation: false,
            })
        };
        let n = p.oscs.len() as u64;
        let states = zeroed(
            "pair states",
            n * std::mem::size_of::<R::PairState>() as u64,
            wgpu::BufferUsages::empty(),
        );
        let peak_bytes = n * n_angles as u64 * std::mem::size_of::<R>() as u64;
        let peaks = zeroed("pair peaks", peak_bytes, wgpu::BufferUsages::COPY_SRC);
        let readback = self.device.create_buffer(&wgpu::BufferDescriptor {
            label: Some("pair readback"),
            size: peak_bytes,
            usage: wgpu::BufferUsages::MAP_READ | wgpu::BufferUsages::COPY_DST,
            mapped_at_creation: false,
        });
        let params = self.device.create_buffer(&wgpu::BufferDescriptor {
            label: Some("pair params"),
            size: std::mem::size_of::<PairParams>() as u64,
            usage: wgpu::BufferUsages::UNIFORM | wgpu::BufferUsages::COPY_DST,
            mapped_at_creation: false,
        });
        // Binding order: shaders/pairs.wgsl, @group(0) @binding(0..6) (PAIR_BINDINGS).
        let bind_group = self.device.create_bind_group(&wgpu::BindGroupDescriptor {
            label: Some("pair batch"),
            layout: &self.pair_bind_layout,
            entries: &[&params, &samples, &spans, &oscs, cos_sin, &states, &peaks]
                .iter()
                .enumerate()
                .map(|(i, b)| wgpu::BindGroupEntry {
                    binding: i as u32,
                    resource: b.as_entire_binding(),
                })
                .collect::<Vec<_>>(),
        });
        GpuPairBatch {
            params,
            states,
            peaks,
            readback,
            bind_group,
            n_osc: p.n_osc(),
            max_steps: p.max_steps,
            owners: p.owners.clone(),
        }
    }

    /// Record steps per dispatch of a pair batch ([`pairs_layout::chunk_len`]).
    fn pair_chunk_len(&self, n_osc: u32, max_ns: u32, n_angles: u32) -> Result<u32, ResponseError> {
        pairs_layout::chunk_len(
            n_osc,
            max_ns,
            n_angles,
            self.steps_per_dispatch,
            self.loop_limit,
        )
    }

    /// Submits one pair batch's chunks of `len` steps: clear the state and the peaks (from
    /// rest), then one submission per chunk, as [`Self::submit_batch`] does for components.
    fn submit_pair_batch(&self, b: &GpuPairBatch, n_angles: u32, len: u32) {
        let (x, y, row_len) = self.limits.dispatch_shape(b.n_osc);
        let mut first = true;
        for (step0, nsteps) in layout::chunks(b.max_steps, len) {
            let params = PairParams {
                step0,
                nsteps,
                n_osc: b.n_osc,
                row_len,
                n_angles,
                shortcut: self.pair_shortcut as u32,
                ..Default::default()
            };
            self.queue
                .write_buffer(&b.params, 0, bytemuck::bytes_of(&params));
            let clear: &[&wgpu::Buffer] = if first { &[&b.states, &b.peaks] } else { &[] };
            self.submit_chunk("pairs", &self.pair_pipeline, &b.bind_group, clear, (x, y));
            first = false;
        }
    }

    /// Copies a pair batch's peaks back and scatters them into `out`.
    fn read_pair_batch<R: PairReal>(
        &self,
        b: &GpuPairBatch,
        n_angles: usize,
        out: &mut [Result<PairPeaks, ResponseError>],
    ) -> Result<(), ResponseError> {
        let mut enc = self
            .device
            .create_command_encoder(&wgpu::CommandEncoderDescriptor {
                label: Some("pair readback"),
            });
        enc.copy_buffer_to_buffer(&b.peaks, 0, &b.readback, 0, None);
        self.queue.submit([enc.finish()]);
        self.map_readback(&b.readback, |view| {
            // Copy out rather than cast in place: a mapped range need not be aligned.
            let peaks: Vec<R> = bytemuck::pod_collect_to_vec(view);
            pairs_mirror::scatter(&peaks, &b.owners, n_angles, out);
        })
    }

    fn run_pair_batches<R: PairReal>(
        &self,
        pairs: &[PairInput],
        skip: &[bool],
        grid: &OscillatorGrid,
        opts: &ResponseOptions,
        angles: Angles,
        out: &mut [Result<PairPeaks, ResponseError>],
    ) -> Result<(), ResponseError> {
        let plan = pairs_layout::plan::<R>(
            pairs,
            skip,
            grid,
            opts.tail_s,
            opts.peaks,
            angles,
            &self.limits,
        )?;
        if plan.is_empty() {
            return Ok(());
        }
        let cos_sin = self.checked(|| {
            Ok(self.storage_with(
                "cos_sin",
                bytemuck::cast_slice(&pairs_layout::cos_sin_table::<R>(angles)),
            ))
        })?;
        // One GPU batch resident at a time: upload, dispatch, read back, drop.
        for packed in plan {
            let len = self.pair_chunk_len(packed.n_osc(), packed.max_ns, angles.n)?;
            self.checked(|| {
                let b = self.upload_pair_batch(&packed, &cos_sin, angles.n);
                self.submit_pair_batch(&b, angles.n, len);
                self.read_pair_batch::<R>(&b, angles.n as usize, out)
            })?;
        }
        Ok(())
    }
}

impl PairBackend for GpuBackend {
    fn describe(&self) -> String {
        Backend::describe(self)
    }

    /// Refuses `--peaks exact` and methods other than exact ([`ResponseError::Unsupported`],
    /// saying to use the CPU); a pair that fails its checks gets its own error.
    fn compute_pairs(
        &self,
        pairs: &[PairInput],
        grid: &OscillatorGrid,
        opts: &ResponseOptions,
        angles: Angles,
    ) -> Result<Vec<Result<PairPeaks, ResponseError>>, ResponseError> {
        let (mut out, skip) = pairs_mirror::host_part(pairs, grid, opts, angles)?;
        match self.precision {
            Precision::F32 => {
                self.run_pair_batches::<f32>(pairs, &skip, grid, opts, angles, &mut out)?
            }
            Precision::F64 => {
                self.run_pair_batches::<f64>(pairs, &skip, grid, opts, angles, &mut out)?
            }
        }
        Ok(out)
    }
}

#[cfg(test)]
mod history_tests;
#[cfg(test)]
mod inelastic_tests;
#[cfg(test)]
mod pairs_tests;
#[cfg(test)]
mod tests;
