//! Tests of the GPU backend. Those that need an adapter take it from [`gpu_or_skip`]: with
//! none they print why and pass, unless `QUAKESPEC_REQUIRE_GPU=1` (CI), where a missing
//! adapter fails them, so CI cannot pass by skipping.

use std::path::Path;
use std::sync::OnceLock;

use super::layout::{self, BatchLimits, OscF32, OscF64, Params, Span, StateF32, StateF64};
use super::*;
use crate::record::{FileOutcome, Format, ReadOptions, RecordMeta};
use crate::response::cpu::CpuBackend;
use crate::response::{Peaks, reference};

/// A deterministic broadband acceleration record, m/s²: white noise (a fixed-seed
/// xorshift) smoothed by a two-pole low-pass near 10 Hz, under a build-up/decay envelope
/// (Saragoni–Hart shape), scaled to a PGA of about 0.3 g. Energy over 0.05–20 s periods, so
/// every oscillator of the NGA-West2 grid responds.
fn synthetic_record(id: &str, npts: usize, dt_s: f64, seed: u64) -> Record {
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

/// The shared backend for `precision`, or `None` (after saying why) when this machine has
/// no suitable adapter and `QUAKESPEC_REQUIRE_GPU` is not `1`.
pub(crate) fn gpu_or_skip(precision: Precision) -> Option<&'static GpuBackend> {
    static F32: OnceLock<Result<GpuBackend, GpuError>> = OnceLock::new();
    static F64: OnceLock<Result<GpuBackend, GpuError>> = OnceLock::new();
    let cell = match precision {
        Precision::F32 => &F32,
        Precision::F64 => &F64,
    };
    match cell.get_or_init(|| GpuBackend::new(precision)) {
        Ok(b) => Some(b),
        Err(e @ (GpuError::NoAdapter(_) | GpuError::NoF64 { .. })) => {
            if std::env::var("QUAKESPEC_REQUIRE_GPU").as_deref() == Ok("1") {
                panic!(
                    "QUAKESPEC_REQUIRE_GPU=1 but the {precision} GPU backend is unavailable: {e}"
                );
            }
            eprintln!("skipping: {precision} GPU backend unavailable: {e}");
            None
        }
        Err(e) => panic!("the {precision} GPU backend failed to start: {e}"),
    }
}

/// Max relative differences (SD, SV, SA) of `got` from `want` over one record's grid;
/// panics naming the record, period, damping and both values past `tol`.
fn compare(
    what: &str,
    record: &str,
    grid: &OscillatorGrid,
    got: &[Peaks],
    want: &[Peaks],
    tol: f64,
) -> [f64; 3] {
    assert_eq!(got.len(), want.len(), "{what}: {record}: lengths differ");
    let mut worst = [0.0_f64; 3];
    for (i, (g, w)) in got.iter().zip(want).enumerate() {
        let o = grid.oscillator(i);
        for (q, (name, gv, wv)) in [
            ("SD", g.sd_m, w.sd_m),
            ("SV", g.sv_mps, w.sv_mps),
            ("SA", g.sa_mps2, w.sa_mps2),
        ]
        .into_iter()
        .enumerate()
        {
            let rel = if gv == wv {
                0.0
            } else {
                (gv - wv).abs() / wv.abs().max(f64::MIN_POSITIVE)
            };
            assert!(
                rel <= tol,
                "{what}: record {record}, T = {} s, damping {}: {name} {gv:e} vs {wv:e} \
                 (relative {rel:.3e} > {tol:e})",
                o.period_s,
                o.damping
            );
            worst[q] = worst[q].max(rel);
        }
    }
    worst
}

fn compare_all(
    what: &str,
    records: &[Record],
    grid: &OscillatorGrid,
    got: &[RecordPeaks],
    want: &[RecordPeaks],
    tol: f64,
) -> [f64; 3] {
    assert_eq!(got.len(), records.len(), "{what}: one result per record");
    let mut worst = [0.0_f64; 3];
    for ((r, g), w) in records.iter().zip(got).zip(want) {
        let e = compare(what, &r.id, grid, g, w, tol);
        for q in 0..3 {
            worst[q] = worst[q].max(e[q]);
        }
    }
    // Printed so `cargo test -- --nocapture` shows the margins, not just pass/fail.
    eprintln!(
        "{what}: max relative error SD {:.2e}, SV {:.2e}, SA {:.2e} (tolerance {tol:e})",
        worst[0], worst[1], worst[2]
    );
    worst
}

fn ok_peaks(r: Vec<Result<RecordPeaks, ResponseError>>) -> Vec<RecordPeaks> {
    r.into_iter().map(|p| p.expect("record peaks")).collect()
}

/// 60 periods log-spaced 0.01–20 s, damping 0.005, 0.05, 0.3, and PGA (T = 0).
fn test_grid() -> OscillatorGrid {
    let mut periods = crate::grid::parse_periods("log:0.01:20:60").unwrap();
    periods.insert(0, 0.0);
    OscillatorGrid::new(periods, vec![0.005, 0.05, 0.3]).unwrap()
}

/// Broadband records of mixed time steps and lengths.
fn synthetic_set() -> Vec<Record> {
    vec![
        synthetic_record("syn-a", 4000, 0.01, 1),
        synthetic_record("syn-b", 6000, 0.005, 2),
        synthetic_record("syn-c", 1500, 0.02, 3),
        synthetic_record("syn-d", 3000, 0.01, 4),
    ]
}

fn reference_peaks(
    records: &[Record],
    grid: &OscillatorGrid,
    opts: &ResponseOptions,
) -> Vec<RecordPeaks> {
    records
        .iter()
        .map(|r| reference::record_peaks(r, grid, opts))
        .collect()
}

fn default_limits() -> BatchLimits {
    BatchLimits {
        max_binding_bytes: 128 << 20,
        max_workgroups_per_dim: 65535,
        workgroup_size: WORKGROUP_SIZE,
    }
}

// ---- No adapter needed ---------------------------------------------------------------

fn parse_and_validate(precision: Precision) -> (naga::Module, naga::valid::ModuleInfo) {
    let src = shader_source(precision);
    assert!(
        !src.contains("{{"),
        "unfilled placeholder in the {precision} kernel"
    );
    let module = naga::front::wgsl::parse_str(&src)
        .unwrap_or_else(|e| panic!("{precision} kernel: {}", e.emit_to_string(&src)));
    let caps = match precision {
        Precision::F32 => naga::valid::Capabilities::empty(),
        Precision::F64 => naga::valid::Capabilities::FLOAT64,
    };
    let info = naga::valid::Validator::new(naga::valid::ValidationFlags::all(), caps)
        .validate(&module)
        .unwrap_or_else(|e| panic!("{precision} kernel fails validation: {e:?}"));
    (module, info)
}

#[test]
fn both_kernels_pass_naga_validation() {
    for p in [Precision::F32, Precision::F64] {
        let (module, _) = parse_and_validate(p);
        let ep = &module.entry_points[0];
        assert_eq!(ep.name, "main");
        assert_eq!(
            ep.workgroup_size,
            [WORKGROUP_SIZE, 1, 1],
            "workgroup size injected"
        );
    }
    // The f64 kernel really is f64: without the capability naga must reject it.
    let src = shader_source(Precision::F64);
    let module = naga::front::wgsl::parse_str(&src).unwrap();
    assert!(
        naga::valid::Validator::new(
            naga::valid::ValidationFlags::all(),
            naga::valid::Capabilities::empty()
        )
        .validate(&module)
        .is_err()
    );
}

/// Size and member offsets of a WGSL struct, as naga lays it out for storage buffers.
fn wgsl_struct(module: &naga::Module, name: &str) -> (u32, Vec<(String, u32)>) {
    let mut layouter = naga::proc::Layouter::default();
    layouter.update(module.to_ctx()).unwrap();
    let (h, ty) = module
        .types
        .iter()
        .find(|(_, t)| t.name.as_deref() == Some(name))
        .unwrap_or_else(|| panic!("no struct {name} in the kernel"));
    let naga::TypeInner::Struct { members, span } = &ty.inner else {
        panic!("{name} is not a struct")
    };
    assert_eq!(*span, layouter[h].size);
    (
        *span,
        members
            .iter()
            .map(|m| (m.name.clone().unwrap(), m.offset))
            .collect(),
    )
}

#[test]
fn pod_structs_match_the_wgsl_layout() {
    macro_rules! check {
        ($module:expr, $wgsl:literal, $rust:ty, [$($field:ident),*]) => {{
            let (size, members) = wgsl_struct($module, $wgsl);
            assert_eq!(size as usize, std::mem::size_of::<$rust>(), "size of {}", $wgsl);
            let rust: Vec<(String, u32)> = vec![
                $((stringify!($field).to_string(), std::mem::offset_of!($rust, $field) as u32)),*
            ];
            assert_eq!(members, rust, "members of {}", $wgsl);
        }};
    }
    let (m32, _) = parse_and_validate(Precision::F32);
    let (m64, _) = parse_and_validate(Precision::F64);
    for m in [&m32, &m64] {
        check!(m, "Params", Params, [step0, nsteps, n_osc, row_len]);
        check!(m, "Span", Span, [offset, npts]);
    }
    let osc_fields = |m| {
        let (_, members) = wgsl_struct(m, "Osc");
        members.len()
    };
    assert_eq!(osc_fields(&m32), 12);
    check!(
        &m32,
        "Osc",
        OscF32,
        [
            record,
            pad,
            a11m1,
            a12,
            a21,
            a22m1,
            b0u,
            b0v,
            b1u,
            b1v,
            two_xi_omega,
            omega2
        ]
    );
    check!(
        &m64,
        "Osc",
        OscF64,
        [
            record,
            pad,
            a11m1,
            a12,
            a21,
            a22m1,
            b0u,
            b0v,
            b1u,
            b1v,
            two_xi_omega,
            omega2
        ]
    );
    check!(&m32, "State", StateF32, [u, v, sd, sv, sa]);
    check!(&m64, "State", StateF64, [u, v, sd, sv, sa]);
    // The figures the shader comments state.
    assert_eq!(std::mem::size_of::<Params>(), 16);
    assert_eq!(std::mem::size_of::<Span>(), 8);
    assert_eq!(std::mem::size_of::<OscF32>(), 48);
    assert_eq!(std::mem::size_of::<OscF64>(), 88);
    assert_eq!(std::mem::size_of::<StateF32>(), 20);
    assert_eq!(std::mem::size_of::<StateF64>(), 40);
}

#[test]
fn f64_on_an_adapter_without_shader_f64_names_the_adapter() {
    let e = check_precision(
        "Fake iGPU 9000",
        "IntegratedGpu",
        wgpu::Features::empty(),
        Precision::F64,
    )
    .unwrap_err();
    assert!(matches!(e, GpuError::NoF64 { .. }));
    let msg = e.to_string();
    assert!(
        msg.contains("Fake iGPU 9000") && msg.contains("SHADER_F64"),
        "{msg}"
    );
    // And through the backend's error type, as `auto` sees it.
    let r: ResponseError = e.into();
    assert!(
        matches!(&r, ResponseError::Gpu(m) if m.contains("Fake iGPU 9000")),
        "{r}"
    );
    assert!(check_precision("x", "Cpu", wgpu::Features::empty(), Precision::F32).is_ok());
    assert!(check_precision("x", "Cpu", wgpu::Features::SHADER_F64, Precision::F64).is_ok());
}

/// The mirror (the f32 kernel's arithmetic) against the f64 reference: the increment form
/// keeps f32 within 2e-5 on long periods and light damping (numerics.md).
#[test]
fn mirror_matches_the_f64_reference() {
    let grid = test_grid();
    let recs = synthetic_set();
    let opts = ResponseOptions::default();
    let got = mirror::compute(
        &recs,
        &grid,
        &opts,
        &default_limits(),
        DEFAULT_STEPS_PER_DISPATCH,
    )
    .unwrap();
    compare_all(
        "mirror f32 vs reference f64",
        &recs,
        &grid,
        &got,
        &reference_peaks(&recs, &grid, &opts),
        2e-5,
    );
}

/// Chunking only splits the loop: the mirror gives identical bits for any chunk length,
/// and small batch limits (several batches, records spread over batches, many rows of a 2-D
/// dispatch) change nothing either.
#[test]
fn mirror_chunks_and_batch_splits_change_nothing() {
    let grid = test_grid();
    let recs = synthetic_set();
    let opts = ResponseOptions {
        tail_s: 2.0,
        ..Default::default()
    };
    let whole = mirror::compute(&recs, &grid, &opts, &default_limits(), u32::MAX).unwrap();
    let chunked = mirror::compute(&recs, &grid, &opts, &default_limits(), 333).unwrap();
    let small = BatchLimits {
        max_binding_bytes: 100 * 48, // 100 oscillators, 1200 f32 samples
        max_workgroups_per_dim: 2,
        workgroup_size: WORKGROUP_SIZE,
    };
    // Records longer than 1200 samples do not fit these limits: an error, not a crash.
    assert!(matches!(
        mirror::compute(&recs, &grid, &opts, &small, 500),
        Err(ResponseError::Unsupported(m)) if m.contains("syn-a")
    ));
    let short: Vec<Record> = recs
        .iter()
        .map(|r| {
            let mut r = r.clone();
            r.accel_mps2.truncate(700); // + 400 tail samples at 0.005 s
            r
        })
        .collect();
    let short_whole = mirror::compute(&short, &grid, &opts, &default_limits(), u32::MAX).unwrap();
    let short_split = mirror::compute(&short, &grid, &opts, &small, 500).unwrap();
    assert_eq!(whole, chunked);
    assert_eq!(short_whole, short_split);
}

#[test]
fn planning_respects_the_limits() {
    let grid = test_grid(); // 61 × 3 = 183 oscillators, 180 dynamic
    let recs: Vec<Record> = (0..3)
        .map(|i| synthetic_record(&format!("r{i}"), 1000, 0.01, i))
        .collect();
    let lim = BatchLimits {
        max_binding_bytes: 4096, // 85 OscF32 per batch (48 B), 1024 f32 samples
        max_workgroups_per_dim: 65535,
        workgroup_size: WORKGROUP_SIZE,
    };
    let plan = layout::plan::<f32>(&recs, &grid, 0.0, &lim).unwrap();
    let mut seen = std::collections::HashSet::new();
    for b in &plan {
        assert!((b.oscs.len() * 48) as u64 <= lim.max_binding_bytes);
        assert!((b.samples.len() * 4) as u64 <= lim.max_binding_bytes);
        assert_eq!(
            b.spans.len(),
            1,
            "one 1000-sample record fills a batch's samples"
        );
        for (o, &owner) in b.oscs.iter().zip(&b.owners) {
            assert_eq!(o.record, 0);
            assert!(seen.insert(owner), "oscillator {owner:?} placed twice");
        }
    }
    assert_eq!(seen.len(), 3 * 180, "every dynamic oscillator placed once");
    // 2-D dispatch shape: rows of at most max_workgroups_per_dim workgroups.
    let lim2 = BatchLimits {
        max_workgroups_per_dim: 3,
        ..lim
    };
    assert_eq!(lim2.dispatch_shape(1), (1, 1, WORKGROUP_SIZE));
    assert_eq!(
        lim2.dispatch_shape(7 * WORKGROUP_SIZE + 1),
        (3, 3, 3 * WORKGROUP_SIZE)
    );
    assert_eq!(
        layout::chunks(10, 4).collect::<Vec<_>>(),
        vec![(0, 4), (4, 4), (8, 2)]
    );
    assert_eq!(
        layout::chunks(10, u32::MAX).collect::<Vec<_>>(),
        vec![(0, 10)]
    );
}

// ---- Real records ----------------------------------------------------------------------

/// The bundled PEER AT2 records, in m/s². Read by the crate's reader when it exists on this
/// branch; until then by the minimal NGA-West2/NGA header parse below, so the GPU is tested
/// on real records either way.
fn peer_records() -> Vec<Record> {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("data/records/peer_at2");
    let mut paths: Vec<_> = std::fs::read_dir(&dir)
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|e| e.eq_ignore_ascii_case("at2")))
        .collect();
    paths.sort();
    assert!(
        paths.len() >= 5,
        "bundled AT2 records missing from {}",
        dir.display()
    );
    paths
        .iter()
        .map(
            |p| match crate::record::read_file(p, &ReadOptions::default()) {
                FileOutcome::Records(mut r) => r.remove(0),
                _ => minimal_at2(p),
            },
        )
        .collect()
}

fn minimal_at2(path: &Path) -> Record {
    let text = std::fs::read_to_string(path).unwrap();
    let lines: Vec<&str> = text.lines().collect();
    assert!(
        lines[2].to_ascii_uppercase().contains("UNITS OF G"),
        "{}",
        path.display()
    );
    let h = lines[3].to_ascii_uppercase();
    let (npts, dt): (usize, f64) = if let Some(rest) = h.strip_prefix("NPTS=") {
        // NGA-West2: "NPTS=   5372, DT=   .0100 SEC,"
        let (n, d) = rest.split_once(',').unwrap();
        let d = d.trim().trim_start_matches("DT=").trim();
        (
            n.trim().parse().unwrap(),
            d.split_whitespace().next().unwrap().parse().unwrap(),
        )
    } else {
        // NGA: "1991    0.0100    NPTS, DT"
        let mut w = h.split_whitespace();
        (
            w.next().unwrap().parse().unwrap(),
            w.next().unwrap().parse().unwrap(),
        )
    };
    let accel: Vec<f64> = lines[4..]
        .iter()
        .flat_map(|l| l.split_whitespace())
        .map(|v| v.parse::<f64>().unwrap() * 9.80665)
        .collect();
    assert_eq!(accel.len(), npts, "{}", path.display());
    Record {
        id: crate::record::record_id(path, None),
        source: path.to_path_buf(),
        format: Format::PeerAt2,
        component: None,
        dt_s: dt,
        accel_mps2: accel,
        meta: RecordMeta::default(),
    }
}

#[test]
fn mirror_matches_the_f64_reference_on_real_records() {
    let grid = test_grid();
    let recs = peer_records();
    let opts = ResponseOptions::default();
    let got = mirror::compute(
        &recs,
        &grid,
        &opts,
        &default_limits(),
        DEFAULT_STEPS_PER_DISPATCH,
    )
    .unwrap();
    compare_all(
        "mirror f32 vs reference f64, PEER records",
        &recs,
        &grid,
        &got,
        &reference_peaks(&recs, &grid, &opts),
        2e-5,
    );
}

// ---- On an adapter -----------------------------------------------------------------------

#[test]
fn kernel_f32_matches_its_mirror() {
    let Some(gpu) = gpu_or_skip(Precision::F32) else {
        return;
    };
    let grid = test_grid();
    let recs = synthetic_set();
    let opts = ResponseOptions {
        tail_s: 1.0,
        ..Default::default()
    };
    let got = ok_peaks(gpu.compute(&recs, &grid, &opts).unwrap());
    let want = mirror::compute(
        &recs,
        &grid,
        &opts,
        &gpu.batch_limits(),
        gpu.steps_per_dispatch(),
    )
    .unwrap();
    compare_all("kernel f32 vs mirror", &recs, &grid, &got, &want, 1e-6);
}

/// Each GPU precision against the CPU f64 backend on `recs`, within its tolerance.
fn assert_gpu_matches_cpu(what: &str, recs: &[Record]) {
    let grid = test_grid();
    let opts = ResponseOptions::default();
    let cpu = ok_peaks(CpuBackend.compute(recs, &grid, &opts).unwrap());
    for (p, tol) in [(Precision::F32, 2e-5), (Precision::F64, 1e-11)] {
        let Some(gpu) = gpu_or_skip(p) else { continue };
        let got = ok_peaks(gpu.compute(recs, &grid, &opts).unwrap());
        compare_all(
            &format!("gpu {p} vs cpu f64, {what}"),
            recs,
            &grid,
            &got,
            &cpu,
            tol,
        );
    }
}

#[test]
fn gpu_matches_the_cpu_on_synthetic_records() {
    assert_gpu_matches_cpu("synthetic", &synthetic_set());
}

#[test]
fn gpu_matches_the_cpu_on_real_records() {
    assert_gpu_matches_cpu("PEER records", &peer_records());
}

/// Records packed together (mixed dt, mixed lengths, a tail) give what each gives alone:
/// spans and per-record coefficients are not mixed up.
#[test]
fn a_mixed_batch_gives_what_each_record_gives_alone() {
    let grid = test_grid();
    let recs = synthetic_set();
    let opts = ResponseOptions {
        tail_s: 1.5,
        ..Default::default()
    };
    for p in [Precision::F32, Precision::F64] {
        let Some(gpu) = gpu_or_skip(p) else { continue };
        let together = ok_peaks(gpu.compute(&recs, &grid, &opts).unwrap());
        let alone: Vec<RecordPeaks> = recs
            .iter()
            .map(|r| {
                ok_peaks(gpu.compute(std::slice::from_ref(r), &grid, &opts).unwrap()).remove(0)
            })
            .collect();
        compare_all(
            &format!("gpu {p} batch vs alone"),
            &recs,
            &grid,
            &together,
            &alone,
            0.0,
        );
        let cpu = ok_peaks(CpuBackend.compute(&recs, &grid, &opts).unwrap());
        let tol = if p == Precision::F32 { 2e-5 } else { 1e-11 };
        compare_all(
            &format!("gpu {p} with tail vs cpu"),
            &recs,
            &grid,
            &together,
            &cpu,
            tol,
        );
    }
}

/// Many short dispatches (state carried in the buffer) give what one long one gives.
#[test]
fn chunked_time_loop_equals_unchunked() {
    let grid = test_grid();
    let recs = synthetic_set();
    let opts = ResponseOptions::default();
    for p in [Precision::F32, Precision::F64] {
        if gpu_or_skip(p).is_none() {
            continue;
        }
        let whole = GpuBackend::new(p)
            .unwrap()
            .with_steps_per_dispatch(u32::MAX);
        let chunked = GpuBackend::new(p).unwrap().with_steps_per_dispatch(317);
        let a = ok_peaks(whole.compute(&recs, &grid, &opts).unwrap());
        let b = ok_peaks(chunked.compute(&recs, &grid, &opts).unwrap());
        compare_all(
            &format!("gpu {p} chunked vs unchunked"),
            &recs,
            &grid,
            &b,
            &a,
            1e-7,
        );
    }
}

/// Batches split by small limits, and 2-D dispatches over many rows, give what one batch
/// gives.
#[test]
fn split_batches_and_2d_dispatch_equal_one_batch() {
    let Some(gpu) = gpu_or_skip(Precision::F32) else {
        return;
    };
    let grid = test_grid();
    let recs: Vec<Record> = synthetic_set()
        .into_iter()
        .map(|mut r| {
            r.accel_mps2.truncate(1000);
            r
        })
        .collect();
    let opts = ResponseOptions::default();
    let one = ok_peaks(gpu.compute(&recs, &grid, &opts).unwrap());
    let small = GpuBackend::new(Precision::F32)
        .unwrap()
        .with_batch_limits(BatchLimits {
            max_binding_bytes: 100 * 48,
            max_workgroups_per_dim: 1,
            workgroup_size: WORKGROUP_SIZE,
        });
    let split = ok_peaks(small.compute(&recs, &grid, &opts).unwrap());
    compare_all(
        "gpu f32 split batches vs one",
        &recs,
        &grid,
        &split,
        &one,
        0.0,
    );
    let wide = GpuBackend::new(Precision::F32)
        .unwrap()
        .with_batch_limits(BatchLimits {
            max_workgroups_per_dim: 2,
            ..gpu.batch_limits()
        });
    let rows = ok_peaks(wide.compute(&recs, &grid, &opts).unwrap());
    compare_all(
        "gpu f32 2-D dispatch vs 1-D",
        &recs,
        &grid,
        &rows,
        &one,
        0.0,
    );
}

#[test]
fn dispatch_only_runs_reproduce_compute() {
    let Some(gpu) = gpu_or_skip(Precision::F32) else {
        return;
    };
    let grid = test_grid();
    let recs = synthetic_set();
    let opts = ResponseOptions::default();
    let up = gpu.upload(&recs, &grid, &opts).unwrap();
    gpu.run_uploaded(&up).unwrap();
    gpu.run_uploaded(&up).unwrap(); // runs again from rest
    let again = gpu.read_uploaded(&up).unwrap();
    let direct = ok_peaks(gpu.compute(&recs, &grid, &opts).unwrap());
    compare_all(
        "gpu f32 re-run upload vs compute",
        &recs,
        &grid,
        &again,
        &direct,
        0.0,
    );
    assert_eq!(up.oscillator_steps, oscillator_steps(&recs, &grid, 0.0));
}

/// A lost device mid-session is an error from `compute`, never a panic.
#[test]
fn device_loss_is_an_error_not_a_panic() {
    if gpu_or_skip(Precision::F32).is_none() {
        return;
    }
    let gpu = GpuBackend::new(Precision::F32).unwrap();
    let grid = test_grid();
    let recs = synthetic_set();
    gpu.destroy_device();
    match gpu.compute(&recs, &grid, &ResponseOptions::default()) {
        Err(ResponseError::Gpu(m)) => {
            eprintln!("after device loss: {m}");
            assert!(m.contains(&gpu.adapter().name), "names the adapter: {m}");
            assert!(m.contains("device lost"), "says the device is lost: {m}");
        }
        other => panic!("expected a GPU error after device loss, got {other:?}"),
    }
}

#[test]
fn newmark_is_refused_not_miscomputed() {
    let Some(gpu) = gpu_or_skip(Precision::F32) else {
        return;
    };
    let opts = ResponseOptions {
        method: Method::NewmarkAverage,
        ..Default::default()
    };
    assert!(matches!(
        gpu.compute(&synthetic_set(), &test_grid(), &opts),
        Err(ResponseError::Unsupported(_))
    ));
    assert!(gpu.describe().contains(&gpu.adapter().name) && gpu.describe().contains("f32"));
}

/// The CLI's `quakespec bench --backend gpu` entry point: both rates positive and finite on
/// a small workload, counted with the library's oscillator-steps.
#[test]
fn bench_gpu_reports_both_rates() {
    if gpu_or_skip(Precision::F32).is_none() {
        return;
    }
    let w = crate::bench::Workload {
        records: 2,
        samples: 2000,
        ..Default::default()
    };
    let (records, grid) = (w.records(), w.grid());
    let f = bench_gpu(&records, &grid, Precision::F32).unwrap();
    assert_eq!(f.oscillator_steps, 2 * 1999 * 333);
    for rate in [f.end_to_end_steps_per_s, f.dispatch_steps_per_s] {
        assert!(rate.is_finite() && rate > 0.0, "{f:?}");
    }
    assert!(f.dispatch_s <= f.end_to_end_s * 5.0, "{f:?}");
    eprintln!(
        "bench_gpu on {}: {:.3e} oscillator-steps/s end to end, {:.3e} dispatch only",
        f.adapter, f.end_to_end_steps_per_s, f.dispatch_steps_per_s
    );
}
