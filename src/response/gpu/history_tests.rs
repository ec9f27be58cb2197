//! Tests of the history kernel that need no adapter: naga validation, the Pod/WGSL layout,
//! the mirror against the f64 recurrence, and batch planning. On a real adapter: the
//! `histories_*` trials of tests/gpu.rs.

use super::history_layout::{
    self, HistOscF32, HistOscF64, HistStateF32, HistStateF64, HistoryInput,
};
use super::layout::{BatchLimits, Params, Span};
use super::tests::{default_limits, validate_source, wgsl_struct};
use super::*;
use crate::bench::mixed_records;
use crate::grid::Oscillator;
use crate::response::coefficients;

/// The f64 recurrence in its plain form, u_{k+1} = A u_k + b0 a_k + b1 a_{k+1} with A
/// itself rather than the kernel's increment form: an independent path to the same
/// numbers.
pub(crate) fn reference_history(accel_mps2: &[f64], dt_s: f64, osc: Oscillator) -> Vec<f64> {
    let c = coefficients::exact(osc, dt_s);
    let a = c.a();
    let (mut u, mut v) = (0.0, 0.0);
    let mut out = vec![0.0; accel_mps2.len()];
    for k in 1..accel_mps2.len() {
        let (a0, a1) = (accel_mps2[k - 1], accel_mps2[k]);
        let un = a[0][0] * u + a[0][1] * v + c.b0[0] * a0 + c.b1[0] * a1;
        let vn = a[1][0] * u + a[1][1] * v + c.b0[1] * a0 + c.b1[1] * a1;
        (u, v) = (un, vn);
        out[k] = u;
    }
    out
}

/// Largest |x − y| over a history, relative to the largest |y|: the measure a response
/// history's peak cares about.
pub(crate) fn history_difference(x: &[f64], y: &[f64]) -> f64 {
    let peak = y.iter().fold(0.0f64, |m, v| m.max(v.abs()));
    let worst = x
        .iter()
        .zip(y)
        .fold(0.0f64, |m, (a, b)| m.max((a - b).abs()));
    worst / peak.max(f64::MIN_POSITIVE)
}

/// Five modes of a building-like structure and a mix of records.
pub(crate) fn modes() -> Vec<Oscillator> {
    [2.0, 0.6852, 0.4346, 0.3383, 0.2966]
        .iter()
        .zip([0.05, 0.04, 0.05, 0.07, 0.1])
        .map(|(&period_s, damping)| Oscillator { period_s, damping })
        .collect()
}

#[test]
fn history_kernel_passes_naga_and_its_structs_match() {
    for p in [Precision::F32, Precision::F64] {
        let (module, _) = validate_source(&history_shader_source(p), p);
        assert_eq!(
            module.entry_points[0].workgroup_size,
            [WORKGROUP_SIZE, 1, 1]
        );
        let check = |name: &str, size: usize, offsets: &[(&str, usize)]| {
            let (wsize, members) = wgsl_struct(&module, name);
            assert_eq!(wsize as usize, size, "{p} size of {name}");
            let want: Vec<(String, u32)> = offsets
                .iter()
                .map(|&(n, o)| (n.to_string(), o as u32))
                .collect();
            assert_eq!(members, want, "{p} members of {name}");
        };
        check(
            "Params",
            std::mem::size_of::<Params>(),
            &[
                ("step0", std::mem::offset_of!(Params, step0)),
                ("nsteps", std::mem::offset_of!(Params, nsteps)),
                ("n_osc", std::mem::offset_of!(Params, n_osc)),
                ("row_len", std::mem::offset_of!(Params, row_len)),
            ],
        );
        check(
            "Span",
            std::mem::size_of::<Span>(),
            &[
                ("offset", std::mem::offset_of!(Span, offset)),
                ("npts", std::mem::offset_of!(Span, npts)),
            ],
        );
        macro_rules! osc {
            ($t:ty, $s:ty) => {{
                check(
                    "Osc",
                    std::mem::size_of::<$t>(),
                    &[
                        ("record", std::mem::offset_of!($t, record)),
                        ("out", std::mem::offset_of!($t, out)),
                        ("a11m1", std::mem::offset_of!($t, a11m1)),
                        ("a12", std::mem::offset_of!($t, a12)),
                        ("a21", std::mem::offset_of!($t, a21)),
                        ("a22m1", std::mem::offset_of!($t, a22m1)),
                        ("b0u", std::mem::offset_of!($t, b0u)),
                        ("b0v", std::mem::offset_of!($t, b0v)),
                        ("b1u", std::mem::offset_of!($t, b1u)),
                        ("b1v", std::mem::offset_of!($t, b1v)),
                    ],
                );
                check(
                    "State",
                    std::mem::size_of::<$s>(),
                    &[
                        ("u", std::mem::offset_of!($s, u)),
                        ("v", std::mem::offset_of!($s, v)),
                    ],
                );
            }};
        }
        match p {
            Precision::F32 => osc!(HistOscF32, HistStateF32),
            Precision::F64 => osc!(HistOscF64, HistStateF64),
        }
    }
    assert_eq!(std::mem::size_of::<HistOscF32>(), 40);
    assert_eq!(std::mem::size_of::<HistOscF64>(), 72);
}

#[test]
fn mirror_matches_the_f64_recurrence() {
    // f32 in the increment form keeps a history to ~1e-6 of its peak over thousands of
    // steps (the peak kernel's SD: 2.3e-6 .. 5.7e-6, docs/NUMERICS.md); 2e-5 leaves margin
    // and still fails on a wrong coefficient or an off-by-one sample (~1e-1).
    let records = mixed_records();
    let oscs = modes();
    let inputs: Vec<HistoryInput> = records
        .iter()
        .map(|r| HistoryInput {
            accel_mps2: &r.accel_mps2,
            dt_s: r.dt_s,
            oscillators: &oscs,
        })
        .collect();
    let got = history_mirror::histories(&inputs, &default_limits(), 1000).unwrap();
    for (r, per_osc) in records.iter().zip(&got) {
        for (o, h) in oscs.iter().zip(per_osc) {
            let want = reference_history(&r.accel_mps2, r.dt_s, *o);
            assert_eq!(h.len(), want.len());
            assert_eq!(h[0], 0.0, "from rest");
            let d = history_difference(h, &want);
            assert!(
                d < 2e-5,
                "record {} T = {} s ξ = {}: mirror vs f64 history differ by {d:e} of the peak",
                r.id,
                o.period_s,
                o.damping
            );
        }
    }
}

#[test]
fn small_batches_split_records_and_change_nothing() {
    let records = mixed_records();
    let oscs = modes();
    let inputs: Vec<HistoryInput> = records
        .iter()
        .map(|r| HistoryInput {
            accel_mps2: &r.accel_mps2,
            dt_s: r.dt_s,
            oscillators: &oscs,
        })
        .collect();
    let longest = records.iter().map(|r| r.accel_mps2.len()).max().unwrap() as u64;
    // Room for the samples and two histories of the longest record.
    let small = BatchLimits {
        max_binding_bytes: 2 * longest * 4 + 64,
        ..default_limits()
    };
    let batches = history_layout::plan::<f32>(&inputs, &small).unwrap();
    // Five histories of the longest record need three such batches: it must be split.
    let longest_index = records
        .iter()
        .position(|r| r.accel_mps2.len() as u64 == longest)
        .unwrap();
    let holding = batches
        .iter()
        .filter(|b| b.owners.iter().any(|o| o.0 == longest_index))
        .count();
    assert!(
        holding >= 3,
        "the longest record spread over {holding} batches"
    );
    for b in &batches {
        assert!(b.history_len as u64 * 4 <= small.max_binding_bytes);
        assert!(b.samples.len() as u64 * 4 <= small.max_binding_bytes);
    }
    let whole = history_mirror::histories(&inputs, &default_limits(), 4096).unwrap();
    let split = history_mirror::histories(&inputs, &small, 7).unwrap();
    assert_eq!(whole, split, "split batches and 7-step chunks vs one batch");
}

#[test]
fn a_record_too_long_for_a_binding_is_refused_not_truncated() {
    let accel = vec![0.1; 1000];
    let oscs = modes();
    let inputs = [HistoryInput {
        accel_mps2: &accel,
        dt_s: 0.01,
        oscillators: &oscs,
    }];
    let tiny = BatchLimits {
        max_binding_bytes: 1000,
        ..default_limits()
    };
    let e = history_layout::plan::<f32>(&inputs, &tiny).unwrap_err();
    assert!(e.to_string().contains("1000 samples"), "{e}");
}
