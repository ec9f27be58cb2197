//! Tests of the GPU backend that need no adapter, so they run (and a broken kernel fails)
//! on every machine: the kernel parses and validates under naga, the Pod structs match its
//! WGSL layout, the plain-Rust mirror of its arithmetic agrees with the f64 reference, and
//! batch planning keeps to the limits. The tests on a real adapter are tests/gpu.rs.

use super::layout::{self, BatchLimits, OscF32, OscF64, Params, Span, StateF32, StateF64};
use super::*;
use crate::bench::{broadband_record, mixed_records, wide_grid};
use crate::record::{FileOutcome, ReadOptions};
use crate::response::compare;
use crate::response::reference::ReferenceBackend;

pub(super) fn default_limits() -> BatchLimits {
    BatchLimits {
        max_binding_bytes: 128 << 20,
        max_workgroups_per_dim: 65535,
        workgroup_size: WORKGROUP_SIZE,
    }
}

// ---- No adapter needed ---------------------------------------------------------------

fn parse_and_validate(precision: Precision) -> (naga::Module, naga::valid::ModuleInfo) {
    validate_source(&shader_source(precision), precision)
}

/// Parses and validates a specialized kernel (`src`) of `precision` under naga, f64 with
/// the FLOAT64 capability only.
pub(super) fn validate_source(
    src: &str,
    precision: Precision,
) -> (naga::Module, naga::valid::ModuleInfo) {
    assert!(
        !src.contains("{{"),
        "unfilled placeholder in the {precision} kernel"
    );
    let module = naga::front::wgsl::parse_str(src)
        .unwrap_or_else(|e| panic!("{precision} kernel: {}", e.emit_to_string(src)));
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
pub(super) fn wgsl_struct(module: &naga::Module, name: &str) -> (u32, Vec<(String, u32)>) {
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
    macro_rules! osc {
        ($module:expr, $rust:ty) => {
            check!(
                $module,
                "Osc",
                $rust,
                [
                    record,
                    ns,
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
            )
        };
    }
    osc!(&m32, OscF32);
    osc!(&m64, OscF64);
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

/// The mirror (the f32 kernel's arithmetic) against the f64 reference on `recs`, peaks read
/// at the samples and at PEER's sub-steps: the increment form keeps f32 within 2e-5 on long
/// periods and light damping (docs/NUMERICS.md, "Floating point on the GPU").
fn mirror_matches_the_f64_reference_on(what: &str, recs: &[Record]) {
    let grid = wide_grid();
    for peaks in [PeakMode::Samples, PeakMode::Peer] {
        let opts = ResponseOptions {
            peaks,
            ..Default::default()
        };
        let got = mirror::compute(
            recs,
            &grid,
            &opts,
            &default_limits(),
            DEFAULT_STEPS_PER_DISPATCH,
        )
        .unwrap();
        let label = format!("mirror f32 vs reference f64, --peaks {peaks}, {what}");
        let want = ReferenceBackend.compute_all(recs, &grid, &opts).unwrap();
        match compare::batches(&label, recs, &grid, &got, &want, 2e-5) {
            Ok(worst) => eprintln!("{label}: {worst}"),
            Err(e) => panic!("{e}"),
        }
    }
}

/// `--peaks exact` is the CPU's: the mirror (as the kernel) refuses it with the message
/// naming the flag and the backends that have it.
#[test]
fn peaks_exact_is_refused_with_the_way_out() {
    let opts = ResponseOptions {
        peaks: PeakMode::Exact,
        ..Default::default()
    };
    let e = mirror::compute(
        &mixed_records(),
        &wide_grid(),
        &opts,
        &default_limits(),
        DEFAULT_STEPS_PER_DISPATCH,
    )
    .unwrap_err();
    let m = e.to_string();
    assert!(
        m.contains("--peaks exact") && m.contains("--backend cpu") && m.contains("auto"),
        "{m}"
    );
}

#[test]
fn mirror_matches_the_f64_reference_on_synthetic_records() {
    mirror_matches_the_f64_reference_on("synthetic", &mixed_records());
}

#[test]
fn mirror_matches_the_f64_reference_on_real_records() {
    mirror_matches_the_f64_reference_on("PEER records", &peer_records());
}

/// Chunking only splits the loop: the mirror gives identical bits for any chunk length,
/// and small batch limits (several batches, records spread over batches, many rows of a 2-D
/// dispatch) change nothing either.
#[test]
fn mirror_chunks_and_batch_splits_change_nothing() {
    let grid = wide_grid();
    let recs = mixed_records();
    // Peer (the default): sub-steps inside the chunks too.
    let opts = ResponseOptions {
        tail_s: 2.0,
        ..Default::default()
    };
    assert_eq!(opts.peaks, PeakMode::Peer);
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
    let grid = wide_grid(); // 61 × 3 = 183 oscillators, 180 dynamic
    let recs: Vec<Record> = (0..3)
        .map(|i| broadband_record(&format!("r{i}"), 1000, 0.01, i))
        .collect();
    let lim = BatchLimits {
        max_binding_bytes: 4096, // 85 OscF32 per batch (48 B), 1024 f32 samples
        max_workgroups_per_dim: 65535,
        workgroup_size: WORKGROUP_SIZE,
    };
    let plan = layout::plan::<f32>(&recs, &grid, 0.0, PeakMode::Peer, &lim).unwrap();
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
            // PEER's sub-steps and the sub-step's coefficients.
            let osc = grid.oscillator(owner.1);
            assert_eq!(o.ns, PeakMode::Peer.substeps(osc.period_s, 0.01));
            assert!(b.max_ns >= o.ns);
            let c = crate::response::coefficients::exact(osc, 0.01 / o.ns as f64);
            assert_eq!(o.b1u, c.b1[0] as f32);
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
    // The watchdog budget counts sub-steps: 2^20 oscillators of 16 sub-steps get 16 steps.
    assert_eq!(layout::chunk_len(1 << 20, 1, 4096, None), 256);
    assert_eq!(layout::chunk_len(1 << 20, 16, 4096, None), 16);
    // llvmpipe's loop limit: (65535 − 64) / (ns + 4) steps; at ns = 1 it does not bind.
    let lp = Some(pairs_layout::SOFTWARE_LOOP_ITERATIONS);
    assert_eq!(layout::chunk_len(333, 1, 4096, lp), 4096);
    assert_eq!(layout::chunk_len(333, 20, 4096, lp), 2727);
    assert_eq!(layout::chunk_len(333, 4096, 4096, lp), 15);
}

// ---- Real records ----------------------------------------------------------------------

/// The bundled PEER AT2 records, read by the crate's reader (a reader failure fails here).
fn peer_records() -> Vec<Record> {
    let dir = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("data/records/peer_at2");
    let files = crate::record::expand_inputs(&[dir], &[]).files;
    assert_eq!(files.len(), 9, "the 9 bundled AT2 records");
    files
        .iter()
        .map(|f| &f.path)
        .flat_map(
            |p| match crate::record::read_file(p, &ReadOptions::default()) {
                FileOutcome::Records(r) => r,
                other => panic!("{}: {other:?}", p.display()),
            },
        )
        .collect()
}
