//! The inelastic kernel (shaders/inelastic.wgsl) on [`GpuBackend`]'s device: its pipeline,
//! built on first use (so the elastic paths do not pay its compile), and the
//! [`InelasticRunner`] that uploads a round's batches, runs them in chunks of record steps
//! and reads the states back. The algorithm, the structs and the driver are
//! [`crate::inelastic::gpu`]'s.

use std::marker::PhantomData;

use super::{Binding, GpuBackend, Precision, WORKGROUP_SIZE, build_pipeline, with_error_scopes};
use crate::grid::OscillatorGrid;
use crate::inelastic::cpu::RecordSpectra;
use crate::inelastic::gpu::layout::{self, InPacked, InState, Job, OscTable};
use crate::inelastic::gpu::{
    InFloat, InelasticGpuError, InelasticRunner, RunOutcome, compute_with, scatter,
};
use crate::inelastic::spectrum::SpectrumOptions;
use crate::record::Record;
use crate::response::ResponseError;
use crate::response::gpu::layout::{Params, chunks};

/// The inelastic kernel's source, before specialization.
pub const INELASTIC_SHADER_TEMPLATE: &str = include_str!("../../../shaders/inelastic.wgsl");

/// shaders/inelastic.wgsl, @group(0) @binding(0..6): params, samples, spans, oscs, levels,
/// systems, states.
pub(super) const INELASTIC_BINDINGS: [Binding; 7] = [
    Binding::Uniform(std::mem::size_of::<Params>() as u64),
    Binding::Read,
    Binding::Read,
    Binding::Read,
    Binding::Read,
    Binding::Read,
    Binding::ReadWrite,
];

/// The inelastic kernel's WGSL for `precision`: element type, deepest level L
/// ([`layout::LEVELS_F32`], [`layout::LEVELS_F64`]) and workgroup size written in.
pub fn inelastic_shader_source(precision: Precision) -> String {
    let (float, levels) = match precision {
        Precision::F32 => (<f32 as InFloat>::WGSL, layout::LEVELS_F32),
        Precision::F64 => (<f64 as InFloat>::WGSL, layout::LEVELS_F64),
    };
    INELASTIC_SHADER_TEMPLATE
        .replace("{{FLOAT}}", float)
        .replace("{{LEVELS}}", &levels.to_string())
        .replace("{{WORKGROUP_SIZE}}", &WORKGROUP_SIZE.to_string())
}

/// The pipeline and its bind-group layout, once per backend.
pub(super) type InelasticPipeline = (wgpu::ComputePipeline, wgpu::BindGroupLayout);

impl GpuBackend {
    fn inelastic_pipeline(&self) -> Result<&InelasticPipeline, ResponseError> {
        self.inelastic
            .get_or_init(|| {
                with_error_scopes(&self.device, || {
                    Ok(build_pipeline(
                        &self.device,
                        "inelastic kernel",
                        inelastic_shader_source(self.precision),
                        &INELASTIC_BINDINGS,
                    ))
                })
                .map_err(|e| e.to_string())
            })
            .as_ref()
            .map_err(|m| self.gpu_error(format!("building the inelastic kernel: {m}")))
    }

    /// Inelastic spectra on this backend's device at its precision: the same
    /// [`RecordSpectra`] as [`crate::inelastic::cpu::compute`] (exact-branch method only).
    pub fn inelastic_spectra(
        &self,
        records: &[Record],
        grid: &OscillatorGrid,
        opts: &SpectrumOptions,
    ) -> Result<Vec<RecordSpectra>, InelasticGpuError> {
        match self.precision {
            Precision::F32 => compute_with(&GpuInelastic::<f32>::new(self), records, grid, opts),
            Precision::F64 => compute_with(&GpuInelastic::<f64>::new(self), records, grid, opts),
        }
    }

    /// One batch: upload, chunks of record steps (from rest), readback.
    fn run_inelastic_batch<F: InFloat>(
        &self,
        b: &InPacked<F>,
    ) -> Result<Vec<InState<F>>, ResponseError> {
        let (pipeline, bind_layout) = self.inelastic_pipeline()?;
        self.checked(|| {
            let bytes = F::batch_bytes(b);
            let samples = self.storage_with("inelastic samples", bytes.samples);
            let spans = self.storage_with("inelastic spans", bytes.spans);
            let oscs = self.storage_with("inelastic oscs", bytes.oscs);
            let levels = self.storage_with("inelastic levels", bytes.levels);
            let systems = self.storage_with("inelastic systems", bytes.systems);
            let state_bytes = (b.systems.len() * std::mem::size_of::<InState<F>>()) as u64;
            let buffer = |label, size: u64, usage| {
                self.device.create_buffer(&wgpu::BufferDescriptor {
                    label: Some(label),
                    size,
                    usage,
                    mapped_at_creation: false,
                })
            };
            let states = buffer(
                "inelastic states",
                state_bytes,
                wgpu::BufferUsages::STORAGE
                    | wgpu::BufferUsages::COPY_SRC
                    | wgpu::BufferUsages::COPY_DST,
            );
            let readback = buffer(
                "inelastic readback",
                state_bytes,
                wgpu::BufferUsages::MAP_READ | wgpu::BufferUsages::COPY_DST,
            );
            let params = buffer(
                "inelastic params",
                std::mem::size_of::<Params>() as u64,
                wgpu::BufferUsages::UNIFORM | wgpu::BufferUsages::COPY_DST,
            );
            // Binding order: shaders/inelastic.wgsl, @group(0) @binding(0..6).
            let bind_group = self.device.create_bind_group(&wgpu::BindGroupDescriptor {
                label: Some("inelastic batch"),
                layout: bind_layout,
                entries: &[&params, &samples, &spans, &oscs, &levels, &systems, &states]
                    .iter()
                    .enumerate()
                    .map(|(i, buf)| wgpu::BindGroupEntry {
                        binding: i as u32,
                        resource: buf.as_entire_binding(),
                    })
                    .collect::<Vec<_>>(),
            });
            let (x, y, row_len) = self.limits.dispatch_shape(b.n_sys());
            let len = layout::chunk_len(
                b.n_sys(),
                b.max_tests,
                layout::levels_of::<F>(),
                self.steps_per_dispatch,
                self.loop_limit,
            );
            let mut first = true;
            for (step0, nsteps) in chunks(b.max_steps, len) {
                let prm = Params {
                    step0,
                    nsteps,
                    n_osc: b.n_sys(),
                    row_len,
                };
                self.queue
                    .write_buffer(&params, 0, bytemuck::bytes_of(&prm));
                // From rest: the cleared state is u = v = u_p = 0, elastic.
                let clear: &[&wgpu::Buffer] = if first { &[&states] } else { &[] };
                self.submit_chunk("inelastic", pipeline, &bind_group, clear, (x, y));
                first = false;
            }
            let mut enc = self
                .device
                .create_command_encoder(&wgpu::CommandEncoderDescriptor {
                    label: Some("inelastic readback"),
                });
            enc.copy_buffer_to_buffer(&states, 0, &readback, 0, None);
            self.queue.submit([enc.finish()]);
            let mut out = Vec::new();
            self.map_readback(&readback, |view| out = F::states_from(view))?;
            Ok(out)
        })
    }
}

/// [`GpuBackend`] as the inelastic driver's runner, at element type F (the backend's
/// precision).
pub struct GpuInelastic<'a, F> {
    gpu: &'a GpuBackend,
    _f: PhantomData<F>,
}

impl<'a, F> GpuInelastic<'a, F> {
    pub fn new(gpu: &'a GpuBackend) -> Self {
        GpuInelastic {
            gpu,
            _f: PhantomData,
        }
    }
}

impl<F: InFloat> InelasticRunner for GpuInelastic<'_, F> {
    type Float = F;

    fn describe(&self) -> String {
        let a = &self.gpu.adapter;
        format!(
            "gpu (wgpu {}, {}, {}, {})",
            a.backend,
            a.name,
            a.device_type,
            F::WGSL
        )
    }

    fn run(
        &self,
        accel_mps2: &[&[f64]],
        tables: &[Vec<OscTable>],
        jobs: &[Job],
    ) -> Result<Vec<RunOutcome>, ResponseError> {
        if F::IS_F64 != (self.gpu.precision == Precision::F64) {
            return Err(ResponseError::Gpu(format!(
                "the inelastic runner is {} but the backend was built for {}",
                F::WGSL,
                self.gpu.precision
            )));
        }
        let mut out = vec![RunOutcome::default(); jobs.len()];
        for b in layout::plan::<F>(accel_mps2, tables, jobs, &self.gpu.limits)? {
            let states = self.gpu.run_inelastic_batch(&b)?;
            scatter(&b, &states, &mut out);
        }
        Ok(out)
    }
}
