//! Tests of the pair kernel that need no adapter: it validates under naga in both
//! precisions, its Pod structs match its WGSL layout, its plain-Rust mirror agrees with the
//! f64 pair reference (every angle at every step), the angle shortcut changes nothing, and
//! chunking and batch splits change nothing. On a real adapter: tests/gpu.rs.

use super::layout::BatchLimits;
use super::pairs_layout::{
    self, PairOscF32, PairOscF64, PairParams, PairSpan, PairStateF32, PairStateF64, SKIP_SLACK_F32,
    SKIP_SLACK_F64,
};
use super::tests::{default_limits, validate_source, wgsl_struct};
use super::*;
use crate::bench::{self, wide_grid};
use crate::grid::OscillatorGrid;
use crate::response::pairs::compare_peaks;
use crate::response::pairs::reference::PairReferenceBackend;
use crate::response::{PeakMode, ResponseOptions};

fn parse_and_validate(precision: Precision) -> naga::Module {
    validate_source(&pair_shader_source(precision), precision).0
}

#[test]
fn both_pair_kernels_pass_naga_validation() {
    for p in [Precision::F32, Precision::F64] {
        let module = parse_and_validate(p);
        let ep = &module.entry_points[0];
        assert_eq!(ep.name, "main");
        assert_eq!(ep.workgroup_size, [WORKGROUP_SIZE, 1, 1]);
    }
    let src = pair_shader_source(Precision::F64);
    let module = naga::front::wgsl::parse_str(&src).unwrap();
    assert!(
        naga::valid::Validator::new(
            naga::valid::ValidationFlags::all(),
            naga::valid::Capabilities::empty()
        )
        .validate(&module)
        .is_err(),
        "the f64 pair kernel must need FLOAT64"
    );
}

/// The value naga gives a module-scope `const` (a literal after constant evaluation).
fn const_literal(module: &naga::Module, name: &str) -> naga::Literal {
    let (_, c) = module
        .constants
        .iter()
        .find(|(_, c)| c.name.as_deref() == Some(name))
        .unwrap_or_else(|| panic!("no const {name}"));
    match module.global_expressions[c.init] {
        naga::Expression::Literal(l) => l,
        ref other => panic!("{name} is {other:?}"),
    }
}

/// The shortcut's slack and floor reach the kernel as the very values the mirror uses:
/// the literal the host writes rounds back to them in each precision.
#[test]
fn the_kernel_gets_the_mirrors_slack_and_floor() {
    let m32 = parse_and_validate(Precision::F32);
    let m64 = parse_and_validate(Precision::F64);
    assert_eq!(
        const_literal(&m32, "SKIP_SLACK"),
        naga::Literal::F32(SKIP_SLACK_F32)
    );
    assert_eq!(
        const_literal(&m64, "SKIP_SLACK"),
        naga::Literal::F64(SKIP_SLACK_F64)
    );
    assert_eq!(
        const_literal(&m32, "SKIP_FLOOR"),
        naga::Literal::F32(pairs_layout::SKIP_FLOOR_M as f32)
    );
    assert_eq!(
        const_literal(&m64, "SKIP_FLOOR"),
        naga::Literal::F64(pairs_layout::SKIP_FLOOR_M)
    );
    assert_eq!(SKIP_SLACK_F32, 1.0 + 2f32.powi(-18));
    assert_eq!(SKIP_SLACK_F64, 1.0 + 2f64.powi(-47));
}

#[test]
fn pair_pod_structs_match_the_wgsl_layout() {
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
    let m32 = parse_and_validate(Precision::F32);
    let m64 = parse_and_validate(Precision::F64);
    for m in [&m32, &m64] {
        check!(
            m,
            "Params",
            PairParams,
            [
                step0, nsteps, n_osc, row_len, n_angles, shortcut, pad0, pad1
            ]
        );
        check!(m, "Span", PairSpan, [offset, npts]);
    }
    macro_rules! osc {
        ($module:expr, $rust:ty) => {
            check!(
                $module,
                "Osc",
                $rust,
                [pair, ns, a11m1, a12, a21, a22m1, b0u, b0v, b1u, b1v]
            )
        };
    }
    osc!(&m32, PairOscF32);
    osc!(&m64, PairOscF64);
    check!(&m32, "State", PairStateF32, [u1, v1, u2, v2, min_peak]);
    check!(&m64, "State", PairStateF64, [u1, v1, u2, v2, min_peak]);
    // The figures the shader comments state.
    assert_eq!(std::mem::size_of::<PairParams>(), 32);
    assert_eq!(std::mem::size_of::<PairSpan>(), 8);
    assert_eq!(std::mem::size_of::<PairOscF32>(), 40);
    assert_eq!(std::mem::size_of::<PairOscF64>(), 72);
    assert_eq!(std::mem::size_of::<PairStateF32>(), 20);
    assert_eq!(std::mem::size_of::<PairStateF64>(), 40);
}

// ---- Pairs ---------------------------------------------------------------------------

/// [`compare_peaks`] (each angle's peak relative to the oscillator's largest over
/// angles), panicking with its message; the largest difference seen.
fn agree(
    label: &str,
    pair: &str,
    grid: &OscillatorGrid,
    got: &PairPeaks,
    want: &PairPeaks,
    tolerance: f64,
) -> f64 {
    compare_peaks(label, pair, grid, Angles::default(), got, want, tolerance)
        .unwrap_or_else(|e| panic!("{e}"))
}

/// The bundled sample pairs ([`bench::SAMPLE_PAIR_FILES`]), read by the crate's readers.
fn sample_pairs() -> Vec<PairInput> {
    let dir = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("data/records");
    bench::sample_pairs(&dir).unwrap_or_else(|e| panic!("{e}"))
}

fn mirror(
    pairs: &[PairInput],
    grid: &OscillatorGrid,
    opts: &ResponseOptions,
    limits: &BatchLimits,
    steps: u32,
    shortcut: bool,
) -> Vec<PairPeaks> {
    pairs_mirror::compute(
        pairs,
        grid,
        opts,
        Angles::default(),
        limits,
        steps,
        shortcut,
    )
    .unwrap()
    .into_iter()
    .collect::<Result<_, _>>()
    .unwrap()
}

/// PGA and periods 0.01–10 s at 5 % and 0.5 % (light damping is where f32 loses most;
/// periods below 10·dt have PEER's sub-steps).
fn pair_grid() -> OscillatorGrid {
    let mut periods = crate::grid::parse_periods("log:0.01:10:25").unwrap();
    periods.insert(0, 0.0);
    OscillatorGrid::new(periods, vec![0.005, 0.05]).unwrap()
}

/// The mirror (the f32 kernel's arithmetic) against the f64 pair reference (every angle at
/// every (sub-)step, A itself rather than the increment form), both peak modes: within
/// 2e-5 of the oscillator's largest peak, what the increment form keeps for components
/// (docs/NUMERICS.md, "Floating point on the GPU"); the rotation adds one f32 product and
/// sum (~1e-7), and PEER's sub-steps at most ns ≈ 10·dt/T more steps of the same
/// recurrence at short periods, where its error is smallest.
fn mirror_matches_the_reference_on(what: &str, pairs: &[PairInput], grid: &OscillatorGrid) {
    for peaks in [PeakMode::Samples, PeakMode::Peer] {
        let opts = ResponseOptions {
            peaks,
            ..Default::default()
        };
        let got = mirror(
            pairs,
            grid,
            &opts,
            &default_limits(),
            DEFAULT_STEPS_PER_DISPATCH,
            true,
        );
        let want = PairReferenceBackend
            .compute_pairs(pairs, grid, &opts, Angles::default())
            .unwrap();
        let label = format!("pair mirror f32 vs reference f64, {what}, --peaks {peaks}");
        let mut worst = 0.0_f64;
        for ((p, g), w) in pairs.iter().zip(&got).zip(want) {
            worst = worst.max(agree(&label, &p.id, grid, g, &w.unwrap(), 2e-5));
        }
        eprintln!("{label}: max relative difference {worst:.2e}");
    }
}

#[test]
fn pair_mirror_matches_the_reference_on_synthetic_pairs() {
    mirror_matches_the_reference_on("synthetic", &bench::mixed_pairs(), &wide_grid());
}

#[test]
fn pair_mirror_matches_the_reference_on_sample_pairs() {
    mirror_matches_the_reference_on("sample pairs", &sample_pairs(), &pair_grid());
}

/// The shortcut (skip the angle loop where r² ≤ the smallest peak²) gives the very bits
/// that evaluating every angle at every step gives, on real pairs in both modes.
#[test]
fn pair_shortcut_changes_no_bit() {
    let pairs = sample_pairs();
    let grid = pair_grid();
    for peaks in [PeakMode::Samples, PeakMode::Peer] {
        let opts = ResponseOptions {
            peaks,
            ..Default::default()
        };
        let lim = default_limits();
        let fast = mirror(&pairs, &grid, &opts, &lim, DEFAULT_STEPS_PER_DISPATCH, true);
        let every = mirror(
            &pairs,
            &grid,
            &opts,
            &lim,
            DEFAULT_STEPS_PER_DISPATCH,
            false,
        );
        for ((p, f), e) in pairs.iter().zip(&fast).zip(&every) {
            agree(
                &format!("shortcut vs every angle, --peaks {peaks}"),
                &p.id,
                &grid,
                f,
                e,
                0.0,
            );
        }
    }
}

/// Chunking only splits the loop, and small batch limits (pairs spread over batches, many
/// rows of a 2-D dispatch) only split the batch: identical bits.
#[test]
fn pair_mirror_chunks_and_batch_splits_change_nothing() {
    let grid = wide_grid();
    let pairs: Vec<PairInput> = bench::mixed_pairs()
        .into_iter()
        .map(|mut p| {
            p.h1_mps2.truncate(600);
            p.h2_mps2.truncate(600);
            p
        })
        .collect();
    let opts = ResponseOptions {
        tail_s: 1.0,
        peaks: PeakMode::Peer,
        ..Default::default()
    };
    let whole = mirror(&pairs, &grid, &opts, &default_limits(), u32::MAX, true);
    let chunked = mirror(&pairs, &grid, &opts, &default_limits(), 97, true);
    // 180 angles × 4 B: 64 oscillators' peaks per 46 KiB binding; 2 × 800 samples fit.
    let small = BatchLimits {
        max_binding_bytes: 64 * 180 * 4,
        max_workgroups_per_dim: 1,
        workgroup_size: WORKGROUP_SIZE,
    };
    let plan = pairs_layout::plan::<f32>(
        &pairs,
        &[false; 4],
        &grid,
        opts.tail_s,
        opts.peaks,
        Angles::default(),
        &small,
    )
    .unwrap();
    assert!(plan.len() > pairs.len(), "pairs spread over batches");
    assert!(plan.iter().all(|b| b.oscs.len() <= 64));
    let split = mirror(&pairs, &grid, &opts, &small, 97, true);
    assert_eq!(whole, chunked);
    assert_eq!(whole, split);
}

/// A pair (a, 0) rotates to a·cos θ, so its peak at θ is |cos θ| times a's own SD (the
/// component reference's, f64) within the f32 promise; at 90° it is zero (to rounding of
/// cos 90° in f64, 6e-17 relative).
#[test]
fn a_pair_of_one_component_and_zero_gives_that_components_spectrum_rotated() {
    let grid = pair_grid();
    let rec = bench::broadband_record("a", 3000, 0.01, 7);
    let pair = PairInput {
        id: "a0".into(),
        dt_s: rec.dt_s,
        h1_mps2: rec.accel_mps2.clone(),
        h2_mps2: vec![0.0; rec.npts()],
    };
    let opts = ResponseOptions {
        peaks: PeakMode::Samples,
        ..Default::default()
    };
    let got = &mirror(&[pair], &grid, &opts, &default_limits(), 4096, true)[0];
    let comp = crate::response::reference::ReferenceBackend
        .compute_one(&rec, &grid, &opts)
        .unwrap();
    let angles = Angles::default();
    for (gi, o) in grid.oscillators().enumerate() {
        let one = if o.period_s == 0.0 {
            comp[gi].sa_mps2
        } else {
            comp[gi].sd_m
        };
        for (a, &(c, _)) in angles.cos_sin().iter().enumerate() {
            let want = one * c.abs();
            let g = got.angles(gi)[a];
            let tol = 2e-5 * one;
            assert!(
                (g - want).abs() <= tol,
                "(a, 0) at T = {} s, damping {}, θ = {}°: {g:e} vs |cos θ|·{one:e} = {want:e}",
                o.period_s,
                o.damping,
                angles.deg(a)
            );
        }
    }
}

/// What the GPU path refuses, and says to use the CPU for; one bad pair fails alone.
#[test]
fn exact_peaks_and_newmark_are_refused_and_a_bad_pair_fails_alone() {
    let grid = pair_grid();
    let pairs = bench::mixed_pairs();
    let run = |opts: &ResponseOptions, pairs: &[PairInput]| {
        pairs_mirror::compute(
            pairs,
            &grid,
            opts,
            Angles::default(),
            &default_limits(),
            4096,
            true,
        )
    };
    let exact = ResponseOptions {
        peaks: PeakMode::Exact,
        ..Default::default()
    };
    assert!(matches!(
        run(&exact, &pairs),
        Err(ResponseError::Unsupported(m)) if m.contains("--peaks exact") && m.contains("CPU")
    ));
    let newmark = ResponseOptions {
        method: crate::response::Method::NewmarkAverage,
        ..Default::default()
    };
    assert!(matches!(
        run(&newmark, &pairs),
        Err(ResponseError::Unsupported(m)) if m.contains("newmark-average")
    ));
    let mut bad = pairs[..2].to_vec();
    bad[0].h2_mps2.pop();
    let out = run(&ResponseOptions::default(), &bad).unwrap();
    assert!(matches!(&out[0], Err(ResponseError::Unsupported(m)) if m.contains("syn-a")));
    let alone = run(&ResponseOptions::default(), &pairs[1..2]).unwrap();
    assert_eq!(out[1], alone[0], "the good pair is unaffected");
}

/// The chunks a software adapter gets stay below its loop limit: a record step costs
/// 4 + ns·(n_angles + 4) loop-header passes (2 + ns·(n_angles + 2) and a margin); past the
/// limit for one step, a clear error.
#[test]
fn software_chunks_stay_below_the_loop_limit() {
    let lim = Some(pairs_layout::SOFTWARE_LOOP_ITERATIONS);
    let len = |ns, limit| pairs_layout::chunk_len(720, ns, 180, 4096, limit);
    // 180 angles at the samples: 188 a step, (65535 − 64) / 188 = 348 steps.
    assert_eq!(len(1, lim).unwrap(), 348);
    assert_eq!(len(1, None).unwrap(), 4096);
    // PEER's 20 sub-steps (T = 0.01 s at dt = 0.02 s): 3684 a step, 17 steps.
    assert_eq!(len(20, lim).unwrap(), 17);
    // One step: 4 + ns·184 ≤ 65471 for ns ≤ 355.
    assert_eq!(len(355, lim).unwrap(), 1);
    assert!(matches!(
        len(356, lim),
        Err(ResponseError::Unsupported(m)) if m.contains("CPU backend")
    ));
}
