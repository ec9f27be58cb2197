//! Tests of the inelastic kernel that need no adapter: naga validation of both
//! precisions, and the Pod structs against naga's layout of their WGSL twins. The algorithm
//! on the mirror: src/inelastic/gpu/tests.rs; on a real adapter: tests/gpu.rs.

use super::inelastic::inelastic_shader_source;
use super::layout::{Params, Span};
use super::tests::{validate_source, wgsl_struct};
use super::*;
use crate::inelastic::gpu::layout::{InOsc, InState, InSystem, Level};

#[test]
fn inelastic_kernel_passes_naga_in_both_precisions() {
    for p in [Precision::F32, Precision::F64] {
        let (module, _) = validate_source(&inelastic_shader_source(p), p);
        let ep = &module.entry_points[0];
        assert_eq!(ep.name, "main");
        assert_eq!(ep.workgroup_size, [WORKGROUP_SIZE, 1, 1], "{p}");
    }
    // The f64 kernel really is f64: without the capability naga must reject it.
    let src = inelastic_shader_source(Precision::F64);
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

macro_rules! check_struct {
    ($module:expr, $p:expr, $wgsl:literal, $rust:ty, [$($field:ident),*]) => {{
        let (size, members) = wgsl_struct($module, $wgsl);
        assert_eq!(size as usize, std::mem::size_of::<$rust>(), "{} size of {}", $p, $wgsl);
        let want: Vec<(String, u32)> = vec![
            $((stringify!($field).to_string(), std::mem::offset_of!($rust, $field) as u32)),*
        ];
        assert_eq!(members, want, "{} members of {}", $p, $wgsl);
    }};
}

/// Every struct crossing to the kernel has its WGSL twin's size and member offsets, and
/// (so the `Pod` impls are sound) no padding: its size is the sum of its members'.
#[test]
fn inelastic_structs_match_the_wgsl_layout_with_no_padding() {
    macro_rules! both {
        ($p:expr, $f:ty) => {{
            let (module, _) = validate_source(&inelastic_shader_source($p), $p);
            let m = &module;
            check_struct!(m, $p, "Params", Params, [step0, nsteps, n_osc, row_len]);
            check_struct!(m, $p, "Span", Span, [offset, npts]);
            check_struct!(
                m,
                $p,
                "Level",
                Level<$f>,
                [
                    e_a11m1, e_a12, e_a21, e_a22m1, e_b0u, e_b0v, e_b1u, e_b1v, y_a11m1, y_a12,
                    y_a21, y_a22m1, y_b0u, y_b0v, y_b1u, y_b1v
                ]
            );
            check_struct!(
                m,
                $p,
                "Osc",
                InOsc<$f>,
                [
                    levels,
                    min_level,
                    ext_level,
                    tests,
                    dt,
                    c,
                    k,
                    kb,
                    elastic_share,
                    pad
                ]
            );
            check_struct!(
                m,
                $p,
                "System",
                InSystem<$f>,
                [record, osc, uy, hard_offset, epp_force, plastic_force]
            );
            check_struct!(
                m,
                $p,
                "State",
                InState<$f>,
                [u, v, up, up_start, u_max, energy, branch, excursions]
            );
            let f = std::mem::size_of::<$f>();
            assert_eq!(std::mem::size_of::<Level<$f>>(), 16 * f);
            assert_eq!(std::mem::size_of::<InOsc<$f>>(), 16 + 6 * f);
            assert_eq!(std::mem::size_of::<InSystem<$f>>(), 8 + 4 * f);
            assert_eq!(std::mem::size_of::<InState<$f>>(), 6 * f + 8);
        }};
    }
    both!(Precision::F32, f32);
    both!(Precision::F64, f64);
}
