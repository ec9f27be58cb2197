//! The GPU backend on a real adapter, one trial per (check, precision).
//!
//! A trial needs an adapter for its precision. Where this machine has none (no adapter at
//! all, or none with SHADER_F64 for f64) the trial reports itself *ignored*, saying why,
//! unless `QUAKESPEC_REQUIRE_GPU=1` (CI), where it fails. Every other error of
//! `GpuBackend::new` (a device that does not open, a kernel that does not build) fails it,
//! on every machine. libtest cannot mark a test ignored at run time, so this target runs on
//! libtest-mimic (`harness = false`); `cargo test --test gpu -- --list` lists the trials.
//!
//! What needs no adapter (kernel validation by naga, the Pod/WGSL layout, the plain-Rust
//! mirror against the reference) is in the unit tests of src/response/gpu, so a broken
//! kernel fails on a machine with no GPU too.

mod common;

use libtest_mimic::{Arguments, Completion, Failed, Trial};
use quakespec::bench::{self, Workload};
use quakespec::grid::OscillatorGrid;
use quakespec::record::Record;
use quakespec::response::cpu::CpuBackend;
use quakespec::response::gpu::layout::BatchLimits;
use quakespec::response::gpu::{GpuBackend, Precision, WORKGROUP_SIZE, mirror, pairs_mirror};
use quakespec::response::pairs::reference::PairReferenceBackend;
use quakespec::response::pairs::{Angles, PairBackend, PairInput, PairPeaks, compare_peaks};
use quakespec::response::{
    AutoBackend, Backend, Method, PeakMode, RecordPeaks, ResponseError, ResponseOptions, compare,
    oscillator_steps,
};

type Check = fn(&'static GpuBackend) -> Result<(), Failed>;

const F32: &[Precision] = &[Precision::F32];
const BOTH: &[Precision] = &[Precision::F32, Precision::F64];

const CHECKS: &[(&str, &[Precision], Check)] = &[
    (
        "histories_match_the_f64_recurrence",
        BOTH,
        histories_match_the_f64_recurrence,
    ),
    (
        "rha_on_the_gpu_matches_the_cpu",
        BOTH,
        rha_on_the_gpu_matches_the_cpu,
    ),
    ("kernel_matches_its_mirror", F32, kernel_matches_its_mirror),
    (
        "matches_the_cpu_on_synthetic_records",
        BOTH,
        matches_the_cpu_on_synthetic_records,
    ),
    (
        "matches_the_cpu_on_real_records",
        BOTH,
        matches_the_cpu_on_real_records,
    ),
    (
        "a_mixed_batch_gives_what_each_record_gives_alone",
        BOTH,
        a_mixed_batch_gives_what_each_record_gives_alone,
    ),
    (
        "chunked_time_loop_equals_unchunked",
        BOTH,
        chunked_time_loop_equals_unchunked,
    ),
    (
        "split_batches_and_2d_dispatch_equal_one_batch",
        F32,
        split_batches_and_2d_dispatch_equal_one_batch,
    ),
    (
        "dispatch_only_runs_reproduce_compute",
        F32,
        dispatch_only_runs_reproduce_compute,
    ),
    (
        "device_loss_is_an_error_not_a_panic",
        F32,
        device_loss_is_an_error_not_a_panic,
    ),
    (
        "auto_finishes_on_the_cpu_after_device_loss",
        F32,
        auto_finishes_on_the_cpu_after_device_loss,
    ),
    (
        "newmark_is_refused_not_miscomputed",
        F32,
        newmark_is_refused_not_miscomputed,
    ),
    (
        "peaks_exact_is_refused_not_miscomputed",
        BOTH,
        peaks_exact_is_refused_not_miscomputed,
    ),
    (
        "bench_gpu_times_the_workload_it_was_given",
        F32,
        bench_gpu_times_the_workload_it_was_given,
    ),
    (
        "pairs_kernel_matches_its_mirror",
        F32,
        pairs_kernel_matches_its_mirror,
    ),
    (
        "pairs_match_the_cpu_reference_on_sample_pairs",
        BOTH,
        pairs_match_the_cpu_reference_on_sample_pairs,
    ),
    (
        "pairs_match_the_cpu_reference_on_synthetic_pairs",
        BOTH,
        pairs_match_the_cpu_reference_on_synthetic_pairs,
    ),
    (
        "pairs_shortcut_changes_nothing",
        BOTH,
        pairs_shortcut_changes_nothing,
    ),
    (
        "pairs_chunks_and_split_batches_change_nothing",
        F32,
        pairs_chunks_and_split_batches_change_nothing,
    ),
    (
        "pairs_refuse_exact_peaks_and_auto_takes_the_cpu",
        F32,
        pairs_refuse_exact_peaks_and_auto_takes_the_cpu,
    ),
    (
        "auto_finishes_pairs_on_the_cpu_after_device_loss",
        F32,
        auto_finishes_pairs_on_the_cpu_after_device_loss,
    ),
    (
        "long_sub_stepped_record_matches_the_cpu",
        BOTH,
        long_sub_stepped_record_matches_the_cpu,
    ),
    (
        "inelastic_kernel_matches_its_mirror",
        BOTH,
        inelastic_kernel_matches_its_mirror,
    ),
    (
        "inelastic_spectra_match_the_cpu_reference",
        BOTH,
        inelastic_spectra_match_the_cpu_reference,
    ),
];

fn main() {
    let args = Arguments::from_args();
    let trials = CHECKS
        .iter()
        .flat_map(|&(name, precisions, check)| {
            precisions.iter().map(move |&p| {
                Trial::ignorable_test(format!("{p}::{name}"), move || on_adapter(p, check))
            })
        })
        .collect();
    libtest_mimic::run(&args, trials).exit();
}

/// Runs `check` on the shared backend of `precision`, or says why it cannot.
fn on_adapter(precision: Precision, check: Check) -> Result<Completion, Failed> {
    match common::gpu_backend(precision) {
        Ok(gpu) => check(gpu).map(|()| Completion::Completed),
        Err(e) => match common::gpu_unavailable(precision, e) {
            Ok(why) => Ok(Completion::ignored_with(why)),
            Err(why) => Err(why.into()),
        },
    }
}

/// Relative agreement each precision promises against the CPU's f64: the f32 kernel's
/// increment form keeps 2e-5 (docs/NUMERICS.md); f64 differs by rounding, 1e-11.
fn cpu_tolerance(p: Precision) -> f64 {
    match p {
        Precision::F32 => 2e-5,
        Precision::F64 => 1e-11,
    }
}

/// Records and the grid a check runs them on.
struct Case {
    recs: Vec<Record>,
    grid: OscillatorGrid,
}

impl Case {
    /// The mixed batch (dt 0.005–0.02 s, 1500–6000 samples) on the wide grid (PGA and 60
    /// periods 0.01–20 s × damping 0.005, 0.05, 0.3).
    fn mixed() -> Self {
        Case::of(bench::mixed_records())
    }

    fn of(recs: Vec<Record>) -> Self {
        Case {
            recs,
            grid: bench::wide_grid(),
        }
    }

    fn peaks(
        &self,
        backend: &dyn Backend,
        opts: &ResponseOptions,
    ) -> Result<Vec<RecordPeaks>, Failed> {
        Ok(backend.compute_all(&self.recs, &self.grid, opts)?)
    }

    /// [`compare::batches`] on this case, printing the margins (this harness does not
    /// capture output).
    fn agree(
        &self,
        label: &str,
        got: &[RecordPeaks],
        want: &[RecordPeaks],
        tolerance: f64,
    ) -> Result<(), Failed> {
        let worst = compare::batches(label, &self.recs, &self.grid, got, want, tolerance)?;
        eprintln!("{label}: {worst} (tolerance {tolerance:e})");
        Ok(())
    }
}

/// The kernel computes what its plain-Rust mirror computes, to f32 rounding (a GPU compiler
/// may fuse multiply-adds that Rust does not; 1e-6 is a few f32 ulps accumulated), with
/// peaks read at the samples and at PEER's sub-steps.
fn kernel_matches_its_mirror(gpu: &'static GpuBackend) -> Result<(), Failed> {
    let c = Case::mixed();
    for peaks in SAMPLED {
        let opts = ResponseOptions {
            tail_s: 1.0,
            peaks,
            ..Default::default()
        };
        let got = c.peaks(gpu, &opts)?;
        let want = mirror::compute(
            &c.recs,
            &c.grid,
            &opts,
            &gpu.batch_limits(),
            gpu.steps_per_dispatch(),
        )?;
        c.agree(
            &format!("kernel f32 vs mirror, --peaks {peaks}"),
            &got,
            &want,
            1e-6,
        )?;
    }
    Ok(())
}

/// The readings the kernel has.
const SAMPLED: [PeakMode; 2] = [PeakMode::Samples, PeakMode::Peer];

fn with_peaks(peaks: PeakMode) -> ResponseOptions {
    ResponseOptions {
        peaks,
        ..Default::default()
    }
}

/// The GPU against the CPU's f64 on `c`, with `opts`, within the precision's promise.
fn matches_the_cpu(
    gpu: &GpuBackend,
    what: &str,
    c: &Case,
    opts: &ResponseOptions,
) -> Result<(), Failed> {
    let p = gpu.precision();
    c.agree(
        &format!("gpu {p} vs cpu f64, {what}"),
        &c.peaks(gpu, opts)?,
        &c.peaks(&CpuBackend, opts)?,
        cpu_tolerance(p),
    )
}

fn matches_the_cpu_on_synthetic_records(gpu: &'static GpuBackend) -> Result<(), Failed> {
    let c = Case::mixed();
    for peaks in SAMPLED {
        matches_the_cpu(
            gpu,
            &format!("synthetic, --peaks {peaks}"),
            &c,
            &with_peaks(peaks),
        )?;
    }
    Ok(())
}

fn matches_the_cpu_on_real_records(gpu: &'static GpuBackend) -> Result<(), Failed> {
    let c = Case::of(common::peer_records());
    for peaks in SAMPLED {
        let what = format!("PEER records, --peaks {peaks}");
        matches_the_cpu(gpu, &what, &c, &with_peaks(peaks))?;
    }
    Ok(())
}

/// A record long enough that one chunk of the time loop (4096 steps) passes more loop
/// headers than llvmpipe allows an invocation (65535) at PEER's sub-steps: dt = 0.02 s,
/// 12 000 samples, T = 0.01 s (ns = 20, 90 112 passes a chunk). Where the chunks were not
/// cut, lavapipe ended the loops silently and the next chunk started from a wrong state
/// (SV 35 % above the CPU's at T = 0.01 s).
fn long_sub_stepped_record_matches_the_cpu(gpu: &'static GpuBackend) -> Result<(), Failed> {
    let c = Case {
        recs: vec![bench::broadband_record("long_dt002", 12_000, 0.02, 7)],
        grid: OscillatorGrid::new(vec![0.01, 0.013, 0.03, 0.2, 1.0], vec![0.05]).unwrap(),
    };
    matches_the_cpu(
        gpu,
        "12 000 samples at 0.02 s, --peaks peer",
        &c,
        &with_peaks(PeakMode::Peer),
    )
}

/// The history kernel (shaders/history.wgsl, what `rha --backend gpu` integrates modes
/// with) against the plain f64 recurrence u_{k+1} = A u_k + b0 a_k + b1 a_{k+1}: mixed
/// records, five building-like modes, and one record of 70 000 samples, past the 65 535
/// loop-header passes after which llvmpipe silently ends an invocation's loops — the
/// chunking must carry the state across. f32: 2e-5 of each history's peak (the increment
/// form keeps ~1e-6, docs/NUMERICS.md); f64: 1e-11 (rounding of a different operation
/// order only).
fn histories_match_the_f64_recurrence(gpu: &'static GpuBackend) -> Result<(), Failed> {
    use quakespec::grid::Oscillator;
    use quakespec::response::coefficients;
    use quakespec::response::gpu::history_layout::HistoryInput;
    let mut recs = bench::mixed_records();
    recs.push(bench::broadband_record("long_70000", 70_000, 0.005, 11));
    let oscs: Vec<Oscillator> = [
        (2.0, 0.05),
        (0.6852, 0.04),
        (0.4346, 0.05),
        (0.3383, 0.07),
        (0.05, 0.1),
    ]
    .iter()
    .map(|&(period_s, damping)| Oscillator { period_s, damping })
    .collect();
    let inputs: Vec<HistoryInput> = recs
        .iter()
        .map(|r| HistoryInput {
            accel_mps2: &r.accel_mps2,
            dt_s: r.dt_s,
            oscillators: &oscs,
        })
        .collect();
    let got = gpu.displacement_histories(&inputs)?;
    let tol = match gpu.precision() {
        Precision::F32 => 2e-5,
        Precision::F64 => 1e-11,
    };
    for (r, per_osc) in recs.iter().zip(&got) {
        for (o, h) in oscs.iter().zip(per_osc) {
            let c = coefficients::exact(*o, r.dt_s);
            let a = c.a();
            let (mut u, mut v, mut peak, mut worst) = (0.0f64, 0.0f64, 0.0f64, h[0].abs());
            for (k, pair) in r.accel_mps2.windows(2).enumerate() {
                let (a0, a1) = (pair[0], pair[1]);
                (u, v) = (
                    a[0][0] * u + a[0][1] * v + c.b0[0] * a0 + c.b1[0] * a1,
                    a[1][0] * u + a[1][1] * v + c.b0[1] * a0 + c.b1[1] * a1,
                );
                peak = peak.max(u.abs());
                worst = worst.max((h[k + 1] - u).abs());
            }
            let d = worst / peak;
            // NaN must fail too.
            if d.is_nan() || d > tol {
                return Err(format!(
                    "record {} T = {} s ξ = {}: GPU history differs from the f64 recurrence by {d:e} of its peak {peak:e} m (limit {tol:e})",
                    r.id, o.period_s, o.damping
                )
                .into());
            }
        }
    }
    Ok(())
}

/// `rha` with the GPU integrating the modes gives the CPU's peaks: Chopra's five-storey
/// frame (data/structures) under the mixed records, every peak of every floor and storey.
/// The superposition is linear in the histories, so the peaks keep the histories'
/// agreement: f32 5e-5 (histories 2e-5 of their peaks, summed over five modes), f64 1e-10.
fn rha_on_the_gpu_matches_the_cpu(gpu: &'static GpuBackend) -> Result<(), Failed> {
    use quakespec::structure::rha::{self, CpuHistories, RhaModel};
    use quakespec::structure::{ModalDamping, Modes, shear_building};
    let path =
        std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("data/structures/chopra_5storey.csv");
    let s = shear_building::read(&path)?;
    let modes = Modes::solve(&s)?;
    let model = RhaModel::new(&s, &modes, &ModalDamping::Uniform(0.05))?;
    let recs = bench::mixed_records();
    let (on_gpu, _) = rha::analyse(&model, &recs, gpu, 2)?;
    let (on_cpu, _) = rha::analyse(&model, &recs, &CpuHistories, 2)?;
    let tol = match gpu.precision() {
        Precision::F32 => 5e-5,
        Precision::F64 => 1e-10,
    };
    for ((r, g), c) in recs.iter().zip(&on_gpu).zip(&on_cpu) {
        let (gs, cs) = (g.storeys.as_ref().unwrap(), c.storeys.as_ref().unwrap());
        let pairs = [
            ("floor displacement", &g.displacement_m, &c.displacement_m),
            ("drift", &gs.drift_m, &cs.drift_m),
            ("storey shear", &gs.shear_n, &cs.shear_n),
            (
                "overturning moment",
                &gs.overturning_moment_nm,
                &cs.overturning_moment_nm,
            ),
        ];
        for (what, gv, cv) in pairs {
            for (j, (a, b)) in gv.iter().zip(cv.iter()).enumerate() {
                let d = (a - b).abs() / b.abs();
                if d.is_nan() || d > tol {
                    return Err(format!(
                        "record {}, storey {}: {what} gpu {a:e} vs cpu {b:e} ({d:e}, limit {tol:e})",
                        r.id,
                        j + 1
                    )
                    .into());
                }
            }
        }
    }
    Ok(())
}

/// `--peaks exact` is refused with the way out named, not computed some other way.
fn peaks_exact_is_refused_not_miscomputed(gpu: &'static GpuBackend) -> Result<(), Failed> {
    let opts = with_peaks(PeakMode::Exact);
    match gpu.compute(&bench::mixed_records(), &bench::wide_grid(), &opts) {
        Err(ResponseError::Unsupported(m))
            if m.contains("--peaks exact") && m.contains("--backend cpu") =>
        {
            Ok(())
        }
        other => Err(format!("expected --peaks exact to be refused, got {other:?}").into()),
    }
}

/// Records packed together (mixed dt, mixed lengths, a tail) give exactly what each gives
/// alone: spans and per-record coefficients are not mixed up; and the batch with a tail
/// matches the CPU's.
fn a_mixed_batch_gives_what_each_record_gives_alone(
    gpu: &'static GpuBackend,
) -> Result<(), Failed> {
    let c = Case::mixed();
    let opts = ResponseOptions {
        tail_s: 1.5,
        ..Default::default()
    };
    let together = c.peaks(gpu, &opts)?;
    let alone = c
        .recs
        .iter()
        .map(|r| gpu.compute_one(r, &c.grid, &opts))
        .collect::<Result<Vec<_>, _>>()?;
    let p = gpu.precision();
    c.agree(&format!("gpu {p} batch vs alone"), &together, &alone, 0.0)?;
    matches_the_cpu(gpu, "with a tail", &c, &opts)
}

/// Many short dispatches (state carried in the buffer between them) give what one long one
/// gives. Not bit for bit: a GPU compiler may contract multiply-adds differently in the
/// unrolled body and in the remainder of loops whose trip counts differ; 1e-7 is about one
/// f32 ulp.
fn chunked_time_loop_equals_unchunked(gpu: &'static GpuBackend) -> Result<(), Failed> {
    let p = gpu.precision();
    let c = Case::mixed();
    let opts = ResponseOptions::default();
    let whole = GpuBackend::new(p)?.with_steps_per_dispatch(u32::MAX);
    let chunked = GpuBackend::new(p)?.with_steps_per_dispatch(317);
    c.agree(
        &format!("gpu {p} chunked vs unchunked"),
        &c.peaks(&chunked, &opts)?,
        &c.peaks(&whole, &opts)?,
        1e-7,
    )
}

/// Batches split by small limits, and 2-D dispatches over many rows, give exactly what one
/// batch gives.
fn split_batches_and_2d_dispatch_equal_one_batch(gpu: &'static GpuBackend) -> Result<(), Failed> {
    let c = Case::of(
        bench::mixed_records()
            .into_iter()
            .map(|mut r| {
                r.accel_mps2.truncate(1000);
                r
            })
            .collect(),
    );
    let opts = ResponseOptions::default();
    let one = c.peaks(gpu, &opts)?;
    let small = GpuBackend::new(Precision::F32)?.with_batch_limits(BatchLimits {
        max_binding_bytes: 100 * 48,
        max_workgroups_per_dim: 1,
        workgroup_size: WORKGROUP_SIZE,
    });
    c.agree(
        "gpu f32 split batches vs one",
        &c.peaks(&small, &opts)?,
        &one,
        0.0,
    )?;
    let wide = GpuBackend::new(Precision::F32)?.with_batch_limits(BatchLimits {
        max_workgroups_per_dim: 2,
        ..gpu.batch_limits()
    });
    c.agree(
        "gpu f32 2-D dispatch vs 1-D",
        &c.peaks(&wide, &opts)?,
        &one,
        0.0,
    )
}

/// The benchmark's path (upload once, run twice, read) gives exactly what `compute` gives:
/// a re-run starts from rest.
fn dispatch_only_runs_reproduce_compute(gpu: &'static GpuBackend) -> Result<(), Failed> {
    let c = Case::mixed();
    let opts = ResponseOptions::default();
    let up = gpu.upload(&c.recs, &c.grid, &opts)?;
    gpu.run_uploaded(&up)?;
    gpu.run_uploaded(&up)?;
    let again = gpu.read_uploaded(&up)?;
    c.agree(
        "gpu f32 re-run upload vs compute",
        &again,
        &c.peaks(gpu, &opts)?,
        0.0,
    )?;
    if up.oscillator_steps != oscillator_steps(&c.recs, &c.grid, 0.0) {
        return Err(format!("uploaded {} oscillator-steps", up.oscillator_steps).into());
    }
    Ok(())
}

/// A lost device mid-session is an error from `compute` that names the adapter, never a
/// panic.
fn device_loss_is_an_error_not_a_panic(_: &'static GpuBackend) -> Result<(), Failed> {
    let gpu = GpuBackend::new(Precision::F32)?;
    gpu.destroy_device();
    match gpu.compute(
        &bench::mixed_records(),
        &bench::wide_grid(),
        &ResponseOptions::default(),
    ) {
        Err(ResponseError::Gpu(m))
            if m.contains(&gpu.adapter().name) && m.contains("device lost") =>
        {
            eprintln!("after device loss: {m}");
            Ok(())
        }
        other => Err(format!(
            "expected a GPU error naming the adapter and the lost device, got {other:?}"
        )
        .into()),
    }
}

/// `auto` on a device that is lost: the batch is the CPU's own result, the fallback is
/// reported once with the GPU's error, and the next batch goes to the CPU unasked.
fn auto_finishes_on_the_cpu_after_device_loss(_: &'static GpuBackend) -> Result<(), Failed> {
    let gpu = GpuBackend::new(Precision::F32)?;
    let adapter = gpu.adapter().name.clone();
    gpu.destroy_device();
    let auto = AutoBackend::with_fallback(gpu, "auto: test");
    let c = Case::mixed();
    let opts = ResponseOptions::default();
    let cpu = CpuBackend.compute(&c.recs, &c.grid, &opts)?;
    let first = auto.compute_batch(&c.recs, &c.grid, &opts)?;
    let Some(f) = &first.fallback else {
        return Err("no fallback reported after device loss".into());
    };
    if !matches!(&f.error, ResponseError::Gpu(m) if m.contains(&adapter) && m.contains("device lost"))
    {
        return Err(format!("fallback error: {f}").into());
    }
    eprintln!("warning: {f}");
    let second = auto.compute_batch(&c.recs, &c.grid, &opts)?;
    if first.peaks != cpu || second.peaks != cpu || second.fallback.is_some() {
        return Err("after the fallback the batches must be the CPU's, reported once".into());
    }
    if Backend::describe(&auto) != Backend::describe(&CpuBackend) {
        return Err(format!("describes itself as {}", Backend::describe(&auto)).into());
    }
    Ok(())
}

fn newmark_is_refused_not_miscomputed(gpu: &'static GpuBackend) -> Result<(), Failed> {
    let opts = ResponseOptions {
        method: Method::NewmarkAverage,
        ..Default::default()
    };
    match gpu.compute(&bench::mixed_records(), &bench::wide_grid(), &opts) {
        Err(ResponseError::Unsupported(m)) if m.contains("newmark-average") => Ok(()),
        other => Err(format!("expected newmark to be refused, got {other:?}").into()),
    }
}

/// `quakespec bench --backend gpu`: both figures count the workload's oscillator-steps
/// (2 records × 1999 steps × 333 oscillators) and name the adapter they ran on.
fn bench_gpu_times_the_workload_it_was_given(gpu: &'static GpuBackend) -> Result<(), Failed> {
    let w = Workload {
        records: 2,
        samples: 2000,
        ..Default::default()
    };
    let f = bench::bench_gpu(gpu, &w.records(), &w.grid(), 2)?;
    let [end_to_end, dispatch] = f.figures();
    eprintln!(
        "bench_gpu on {}: {:.3e} oscillator-steps/s end to end, {:.3e} dispatch only",
        f.adapter,
        end_to_end.steps_per_s(),
        dispatch.steps_per_s()
    );
    let ok = f.oscillator_steps == 2 * 1999 * 333
        && [&end_to_end, &dispatch]
            .iter()
            .all(|g| g.oscillator_steps == f.oscillator_steps)
        && (end_to_end.label.as_str(), dispatch.label.as_str()) == ("gpu", "gpu-disp")
        && f.adapter == *gpu.adapter();
    if ok {
        Ok(())
    } else {
        Err(format!("{f:?}").into())
    }
}

// ---- Horizontal pairs -------------------------------------------------------------------

/// Pairs and the grid a pair check runs them on.
struct PairCase {
    pairs: Vec<PairInput>,
    grid: OscillatorGrid,
}

impl PairCase {
    /// The sample pairs of data/records (PEER AT2, SMC, K-NET; cut to common length) on
    /// the wide grid (PGA, 60 periods 0.01–20 s, damping 0.005, 0.05, 0.3).
    fn samples() -> Self {
        PairCase {
            pairs: common::sample_pairs(),
            grid: bench::wide_grid(),
        }
    }

    /// Four broadband pairs of mixed dt and lengths, on the wide grid.
    fn mixed() -> Self {
        PairCase {
            pairs: bench::mixed_pairs(),
            grid: bench::wide_grid(),
        }
    }

    fn peaks(
        &self,
        backend: &dyn PairBackend,
        opts: &ResponseOptions,
    ) -> Result<Vec<PairPeaks>, Failed> {
        let out = backend.compute_pairs(&self.pairs, &self.grid, opts, Angles::default())?;
        Ok(out.into_iter().collect::<Result<_, _>>()?)
    }

    /// Every angle of every oscillator of every pair within `tolerance`
    /// ([`compare_peaks`]: relative to the oscillator's largest peak over angles); prints
    /// the margin.
    fn agree(
        &self,
        label: &str,
        got: &[PairPeaks],
        want: &[PairPeaks],
        tolerance: f64,
    ) -> Result<(), Failed> {
        if got.len() != self.pairs.len() || want.len() != self.pairs.len() {
            return Err(format!("{label}: {} and {} results", got.len(), want.len()).into());
        }
        let mut worst = 0.0_f64;
        for ((p, g), w) in self.pairs.iter().zip(got).zip(want) {
            let r = compare_peaks(label, &p.id, &self.grid, Angles::default(), g, w, tolerance)
                .map_err(|e| e.to_string())?;
            worst = worst.max(r);
        }
        eprintln!("{label}: max relative difference {worst:.2e} (tolerance {tolerance:e})");
        Ok(())
    }
}

fn peak_options(peaks: PeakMode) -> ResponseOptions {
    ResponseOptions {
        peaks,
        ..Default::default()
    }
}

/// The pair kernel computes what its mirror computes, to f32 rounding: 1e-6 as for the
/// component kernel (fused multiply-adds the GPU compiler may form and Rust does not).
fn pairs_kernel_matches_its_mirror(gpu: &'static GpuBackend) -> Result<(), Failed> {
    for c in [PairCase::samples(), PairCase::mixed()] {
        for peaks in [PeakMode::Samples, PeakMode::Peer] {
            let opts = ResponseOptions {
                tail_s: 1.0,
                ..peak_options(peaks)
            };
            let want = pairs_mirror::compute(
                &c.pairs,
                &c.grid,
                &opts,
                Angles::default(),
                &gpu.batch_limits(),
                gpu.steps_per_dispatch(),
                true,
            )?
            .into_iter()
            .collect::<Result<Vec<_>, _>>()?;
            c.agree(
                &format!("pair kernel f32 vs mirror, --peaks {peaks}"),
                &c.peaks(gpu, &opts)?,
                &want,
                1e-6,
            )?;
        }
    }
    Ok(())
}

/// The GPU against the CPU's f64 pair reference (every angle at every step, no shortcut),
/// within the precision's promise: f32 2e-5 (the increment form's accuracy for one
/// component, docs/NUMERICS.md; the rotation adds an f32 product and sum, ~1e-7 of the
/// oscillator's largest peak), f64 1e-11 (rounding: the increment form against the
/// reference's A, accumulated over the record's steps).
fn pairs_match_the_cpu_reference(gpu: &GpuBackend, what: &str, c: &PairCase) -> Result<(), Failed> {
    let p = gpu.precision();
    for peaks in [PeakMode::Samples, PeakMode::Peer] {
        let opts = peak_options(peaks);
        c.agree(
            &format!("gpu {p} vs cpu f64 reference, {what}, --peaks {peaks}"),
            &c.peaks(gpu, &opts)?,
            &c.peaks(&PairReferenceBackend, &opts)?,
            cpu_tolerance(p),
        )?;
    }
    Ok(())
}

fn pairs_match_the_cpu_reference_on_sample_pairs(gpu: &'static GpuBackend) -> Result<(), Failed> {
    pairs_match_the_cpu_reference(gpu, "sample pairs", &PairCase::samples())
}

fn pairs_match_the_cpu_reference_on_synthetic_pairs(
    gpu: &'static GpuBackend,
) -> Result<(), Failed> {
    pairs_match_the_cpu_reference(gpu, "synthetic pairs", &PairCase::mixed())
}

/// The kernel's shortcut (skip the angle loop where r² ≤ the smallest peak²) against the
/// same kernel evaluating every angle at every step: the same bits, since a skipped step
/// is one where no peak would change and both paths share the code that computes u_θ.
fn pairs_shortcut_changes_nothing(gpu: &'static GpuBackend) -> Result<(), Failed> {
    let p = gpu.precision();
    let every = GpuBackend::new(p)?.with_pair_shortcut(false);
    let c = PairCase::samples();
    for peaks in [PeakMode::Samples, PeakMode::Peer] {
        let opts = peak_options(peaks);
        c.agree(
            &format!("gpu {p} shortcut vs every angle, --peaks {peaks}"),
            &c.peaks(gpu, &opts)?,
            &c.peaks(&every, &opts)?,
            0.0,
        )?;
    }
    Ok(())
}

/// Many short dispatches give what one long one gives (1e-7: loops of other trip counts
/// may contract multiply-adds differently, as for components); batches split by small
/// limits and 2-D dispatches give the same bits as one batch.
fn pairs_chunks_and_split_batches_change_nothing(gpu: &'static GpuBackend) -> Result<(), Failed> {
    let mut c = PairCase::mixed();
    for p in &mut c.pairs {
        p.h1_mps2.truncate(800);
        p.h2_mps2.truncate(800);
    }
    let opts = peak_options(PeakMode::Peer);
    let one = c.peaks(gpu, &opts)?;
    let whole = GpuBackend::new(Precision::F32)?.with_steps_per_dispatch(u32::MAX);
    let chunked = GpuBackend::new(Precision::F32)?.with_steps_per_dispatch(97);
    c.agree(
        "gpu f32 pairs chunked vs unchunked",
        &c.peaks(&chunked, &opts)?,
        &c.peaks(&whole, &opts)?,
        1e-7,
    )?;
    // 64 oscillators' 180 f32 peaks per binding: pairs spread over several batches, one
    // workgroup per row.
    let small = GpuBackend::new(Precision::F32)?.with_batch_limits(BatchLimits {
        max_binding_bytes: 64 * 180 * 4,
        max_workgroups_per_dim: 1,
        workgroup_size: WORKGROUP_SIZE,
    });
    c.agree(
        "gpu f32 pairs split batches vs one",
        &c.peaks(&small, &opts)?,
        &one,
        0.0,
    )?;
    let wide = GpuBackend::new(Precision::F32)?.with_batch_limits(BatchLimits {
        max_workgroups_per_dim: 2,
        ..gpu.batch_limits()
    });
    c.agree(
        "gpu f32 pairs 2-D dispatch vs 1-D",
        &c.peaks(&wide, &opts)?,
        &one,
        0.0,
    )
}

/// `--peaks exact` is the GPU's clear refusal (use the CPU), and `auto` sends it to the
/// CPU: the CPU's own numbers, no fallback.
fn pairs_refuse_exact_peaks_and_auto_takes_the_cpu(gpu: &'static GpuBackend) -> Result<(), Failed> {
    let c = PairCase::mixed();
    let exact = peak_options(PeakMode::Exact);
    match gpu.compute_pairs(&c.pairs, &c.grid, &exact, Angles::default()) {
        Err(ResponseError::Unsupported(m)) if m.contains("--peaks exact") && m.contains("CPU") => {
            eprintln!("gpu on --peaks exact: {m}")
        }
        other => return Err(format!("expected --peaks exact to be refused, got {other:?}").into()),
    }
    let auto = AutoBackend::with_fallback(GpuBackend::new(Precision::F32)?, "auto: test");
    let got = auto.compute_pairs_batch(&c.pairs, &c.grid, &exact, Angles::default());
    let cpu = CpuBackend.compute_pairs(&c.pairs, &c.grid, &exact, Angles::default());
    match (got, cpu) {
        (Ok(g), Ok(w)) if g.fallback.is_none() && g.peaks == w => Ok(()),
        (Err(g), Err(w)) if g == w => Ok(()),
        (g, w) => Err(format!("auto gave {g:?}, the CPU {w:?}").into()),
    }
}

/// `auto` on a lost device: the pairs are the CPU's own result, the fallback reported
/// once, the next batch the CPU's unasked.
fn auto_finishes_pairs_on_the_cpu_after_device_loss(_: &'static GpuBackend) -> Result<(), Failed> {
    let gpu = GpuBackend::new(Precision::F32)?;
    let adapter = gpu.adapter().name.clone();
    gpu.destroy_device();
    let auto = AutoBackend::with_fallback(gpu, "auto: test");
    let c = PairCase::mixed();
    let opts = ResponseOptions::default();
    let cpu = CpuBackend.compute_pairs(&c.pairs, &c.grid, &opts, Angles::default())?;
    let first = auto.compute_pairs_batch(&c.pairs, &c.grid, &opts, Angles::default())?;
    let Some(f) = &first.fallback else {
        return Err("no fallback reported after device loss".into());
    };
    if !matches!(&f.error, ResponseError::Gpu(m) if m.contains(&adapter) && m.contains("device lost"))
    {
        return Err(format!("fallback error: {f}").into());
    }
    let second = auto.compute_pairs_batch(&c.pairs, &c.grid, &opts, Angles::default())?;
    if first.peaks != cpu || second.peaks != cpu || second.fallback.is_some() {
        return Err("after the fallback the pair batches must be the CPU's, reported once".into());
    }
    Ok(())
}

/// Two sample records cut short (lavapipe is slow): El Centro's first 10 s (dt 0.02 s) and
/// Chi-Chi TCU068's 20–30 s (dt 0.005 s, the pulse).
fn short_inelastic_records() -> Vec<Record> {
    let mut e = common::read("records/csv/elcentro_chopra.csv").remove(0);
    e.accel_mps2.truncate(501);
    let mut c = common::read("records/csv/Chi-Chi_1999_TCU068-090.csv").remove(0);
    c.accel_mps2 = c.accel_mps2[4000..6001].to_vec();
    vec![e, c]
}

/// The inelastic kernel runs what its mirror runs: u_max of every (record, period,
/// hysteresis, strength) system. f64 to 1e-9 relative: the same operations, but a GPU
/// compiler may fuse multiply-adds, and a branch test that rounding decides the other way
/// moves a split by one piece of dt/2^30 (the mirror against the exact path agrees to
/// 4e-10). f32 to 2e-3: there a flipped grazing yield changes the drift (the f32 mirror
/// against the f64 one, src/inelastic/gpu/tests.rs, is 4e-4 at worst).
fn inelastic_kernel_matches_its_mirror(gpu: &'static GpuBackend) -> Result<(), Failed> {
    use quakespec::grid::Oscillator;
    use quakespec::inelastic::Hysteresis;
    use quakespec::inelastic::gpu::layout::{self, Job};
    use quakespec::inelastic::gpu::mirror::MirrorRunner;
    use quakespec::inelastic::gpu::{InFloat, InelasticRunner};
    use quakespec::response::gpu::inelastic::GpuInelastic;
    fn check<F: InFloat>(gpu: &GpuBackend, tol: f64) -> Result<(), Failed> {
        let recs = short_inelastic_records();
        let oscs = [
            Oscillator {
                period_s: 0.3,
                damping: 0.05,
            },
            Oscillator {
                period_s: 1.0,
                damping: 0.02,
            },
        ];
        let accel: Vec<&[f64]> = recs.iter().map(|r| r.accel_mps2.as_slice()).collect();
        let dts: Vec<f64> = recs.iter().map(|r| r.dt_s).collect();
        let mut worst = 0.0f64;
        for h in [Hysteresis::Epp, Hysteresis::Bilinear { alpha: 0.05 }] {
            let tables = layout::tables::<F>(&dts, &oscs, h);
            let mut jobs = Vec::new();
            for record in 0..recs.len() {
                for osc in 0..oscs.len() {
                    for fy_mps2 in [0.2, 0.6, 2.0] {
                        jobs.push(Job {
                            record,
                            osc,
                            fy_mps2,
                        });
                    }
                }
            }
            let got = GpuInelastic::<F>::new(gpu).run(&accel, &tables, &jobs)?;
            let want = MirrorRunner::<F>::new(gpu.batch_limits(), gpu.steps_per_dispatch())
                .run(&accel, &tables, &jobs)?;
            for ((j, g), w) in jobs.iter().zip(&got).zip(&want) {
                let e = (g.u_max_m - w.u_max_m).abs() / w.u_max_m;
                worst = worst.max(e);
                if e.is_nan() || e > tol {
                    return Err(format!(
                        "{} T={} ξ={} {h} fy={} m/s²: u_max kernel {} vs mirror {} (tolerance {tol:e})",
                        recs[j.record].id,
                        oscs[j.osc].period_s,
                        oscs[j.osc].damping,
                        j.fy_mps2,
                        g.u_max_m,
                        w.u_max_m
                    )
                    .into());
                }
            }
        }
        eprintln!(
            "inelastic kernel {} vs mirror: worst u_max {worst:.2e} (tolerance {tol:e})",
            F::WGSL
        );
        Ok(())
    }
    match gpu.precision() {
        Precision::F32 => check::<f32>(gpu, 2e-3),
        Precision::F64 => check::<f64>(gpu, 1e-9),
    }
}

/// The GPU inelastic spectra against the CPU f64 reference (`cpu::compute`, root-found
/// splits, exact peaks), 2 short sample records × 2 periods, EPP, targets μ = 2, 4 on a
/// 21-point scan, and R = 4. f̄y to 1e-3 (f64) / 2e-2 (f32) relative where neither side
/// flags the point ill-conditioned: the search stops anywhere within 0.1 % of μt, so two
/// paths whose μ differ by ε can end one bisection apart, and yielding is a threshold, so
/// rounding near it flips a branch and moves μ by more than ε; f32's μ differ by ~4e-4
/// (above), which the slope dμ/df̄y turns into up to ~1e-2 of f̄y where μ(f̄y) is flat.
fn inelastic_spectra_match_the_cpu_reference(gpu: &'static GpuBackend) -> Result<(), Failed> {
    use quakespec::inelastic::cpu::{self, Parallelism};
    use quakespec::inelastic::{Hysteresis, Scan, SpectrumOptions};
    let recs = short_inelastic_records();
    let grid = OscillatorGrid::new(vec![0.3, 1.0], vec![0.05])?;
    let opts = SpectrumOptions {
        hysteresis: Hysteresis::Epp,
        method: quakespec::response::Method::Exact,
        substeps: None,
        scan: Scan {
            points: 21,
            floor: 0.05,
            ..Scan::default()
        },
        ductilities: vec![2.0, 4.0],
        strength_reductions: vec![4.0],
    };
    let (tol_fy, tol_mu) = match gpu.precision() {
        Precision::F32 => (2e-2, 2e-2),
        Precision::F64 => (1e-3, 1e-6),
    };
    let got = gpu.inelastic_spectra(&recs, &grid, &opts)?;
    let want = cpu::compute(&recs, &grid, &opts, Parallelism::Rayon)?;
    let (mut worst, mut worst_mu) = (0.0f64, 0.0f64);
    for (g, w) in got.iter().zip(&want) {
        for (go, wo) in g.oscillators.iter().zip(&w.oscillators) {
            for (gp, wp) in go.ductility.iter().zip(&wo.ductility) {
                if gp.ill_conditioned || wp.ill_conditioned {
                    continue;
                }
                let e = (gp.fy_norm / wp.fy_norm - 1.0).abs();
                worst = worst.max(e);
                if e.is_nan() || e > tol_fy {
                    return Err(format!(
                        "{} T={} ξ={} μt={}: f̄y gpu {} vs cpu {} (tolerance {tol_fy:e})",
                        w.record_id,
                        wo.period_s,
                        wo.damping,
                        wp.target_ductility,
                        gp.fy_norm,
                        wp.fy_norm
                    )
                    .into());
                }
            }
            for (gp, wp) in go.strength.iter().zip(&wo.strength) {
                let e = (gp.ductility / wp.ductility - 1.0).abs();
                worst_mu = worst_mu.max(e);
                if e.is_nan() || e > tol_mu {
                    return Err(format!(
                        "{} T={} ξ={} R={}: μ gpu {} vs cpu {} (tolerance {tol_mu:e})",
                        w.record_id,
                        wo.period_s,
                        wo.damping,
                        wp.strength_reduction,
                        gp.ductility,
                        wp.ductility
                    )
                    .into());
                }
            }
        }
    }
    eprintln!(
        "inelastic spectra gpu {} vs cpu: worst f̄y {worst:.2e} (tolerance {tol_fy:e}), constant-strength μ {worst_mu:.2e} (tolerance {tol_mu:e})",
        gpu.precision()
    );
    Ok(())
}
