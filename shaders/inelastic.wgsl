// Inelastic spectra: one invocation per system (a yielding oscillator at one strength: record,
// period, damping, hysteresis, fy), run over its record from rest (docs/INELASTIC.md, "The GPU
// kernel: dyadic propagators").
//
// Each branch of the force–deformation law is a linear oscillator on a shifted displacement w
// (elastic: w = u − (1 − α)u_p; yielding σ: w = u + σ·hard_offset, input a + σ·epp_force), and
// the host has tabled, per oscillator, its exact propagators over pieces of h_j = dt/2^j for
// j = 0..L, the input a straight line over the piece. A record step is walked as a dyadic tree
// without a stack: `pos` in units of dt/2^L, level `j`. A piece that shows a branch change is
// halved; one at level L is accepted with the state set on the branch boundary. So the kernel
// runs the branches ExactOscillator runs, finding the split instants to dt/2^L by descent
// rather than root search, and needs no transcendental function (WGSL has none for f64).
//
// One source serves both precisions; the host (src/response/gpu/inelastic.rs,
// `inelastic_shader_source`) writes in the element type, L and the workgroup size. The
// plain-Rust mirror is src/inelastic/gpu/mirror.rs: same names, same loop, same order.

alias F = {{FLOAT}};

// The deepest level: pieces of dt/2^L.
const L: u32 = {{LEVELS}}u;

// Keep in sync with `Params` in src/response/gpu/layout.rs (16 bytes).
struct Params {
    step0: u32,
    nsteps: u32,
    // Systems in this batch; invocations past it return at once.
    n_osc: u32,
    row_len: u32,
}

// Keep in sync with `Span` in src/response/gpu/layout.rs (8 bytes).
struct Span {
    offset: u32,
    npts: u32,
}

// Keep in sync with `Level` in src/inelastic/gpu/layout.rs (16 floats). Increment form:
// w1 = w0 + (A − I)·[w0, v0] + B0·a0 + B1·a1 over one piece of level j.
struct Level {
    e_a11m1: F,
    e_a12: F,
    e_a21: F,
    e_a22m1: F,
    e_b0u: F,
    e_b0v: F,
    e_b1u: F,
    e_b1v: F,
    y_a11m1: F,
    y_a12: F,
    y_a21: F,
    y_a22m1: F,
    y_b0u: F,
    y_b0v: F,
    y_b1u: F,
    y_b1v: F,
}

// Keep in sync with `InOsc` in src/inelastic/gpu/layout.rs (4 u32 + 6 floats).
struct Osc {
    levels: u32,
    min_level: u32,
    ext_level: u32,
    tests: u32,
    dt: F,
    c: F,
    k: F,
    kb: F,
    elastic_share: F,
    pad: F,
}

// Keep in sync with `InSystem` in src/inelastic/gpu/layout.rs (2 u32 + 4 floats).
struct System {
    record: u32,
    osc: u32,
    uy: F,
    hard_offset: F,
    epp_force: F,
    plastic_force: F,
}

// Keep in sync with `InState` in src/inelastic/gpu/layout.rs (6 floats + i32 + u32).
struct State {
    u: F,
    v: F,
    up: F,
    up_start: F,
    u_max: F,
    energy: F,
    branch: i32,
    excursions: u32,
}

@group(0) @binding(0) var<uniform> params: Params;
@group(0) @binding(1) var<storage, read> samples: array<F>;
@group(0) @binding(2) var<storage, read> spans: array<Span>;
@group(0) @binding(3) var<storage, read> oscs: array<Osc>;
@group(0) @binding(4) var<storage, read> levels: array<Level>;
@group(0) @binding(5) var<storage, read> systems: array<System>;
@group(0) @binding(6) var<storage, read_write> states: array<State>;

// The extremum of the cubic Hermite interpolant of y on [0, h] from (y0, y0') and (y1, y1').
// kind 1: one critical point inside (y' changes sign), value its estimate: the linear root
// of y' then one Newton step on the quadratic p'. kind 2: two critical points inside (y'
// keeps its sign at both ends but not between). kind 0: none.
struct Extreme {
    kind: u32,
    value: F,
}

fn cubic_extreme(y0: F, d0: F, y1: F, d1: F, h: F) -> Extreme {
    // p(τ) = y0 + d0·τ + c2·τ² + c3·τ³.
    let m = (y1 - y0) / h;
    let c2 = (F(3.0) * m - F(2.0) * d0 - d1) / h;
    let c3 = (d0 + d1 - F(2.0) * m) / (h * h);
    if d0 * d1 < F(0.0) {
        var t = h * d0 / (d0 - d1);
        let pp = F(2.0) * c2 + F(6.0) * c3 * t;
        if pp != F(0.0) {
            t = t - (d0 + t * (F(2.0) * c2 + F(3.0) * c3 * t)) / pp;
        }
        t = clamp(t, F(0.0), h);
        return Extreme(1u, y0 + t * (d0 + t * (c2 + t * c3)));
    }
    if c3 != F(0.0) {
        let tv = -c2 / (F(3.0) * c3);
        if tv > F(0.0) && tv < h && (d0 + tv * (F(2.0) * c2 + F(3.0) * c3 * tv)) * d0 < F(0.0) {
            return Extreme(2u, y0 + tv * (d0 + tv * (c2 + tv * c3)));
        }
    }
    return Extreme(0u, F(0.0));
}

@compute @workgroup_size({{WORKGROUP_SIZE}})
fn main(@builtin(global_invocation_id) gid: vec3<u32>) {
    let i = gid.y * params.row_len + gid.x;
    if i >= params.n_osc {
        return;
    }
    let sy = systems[i];
    let o = oscs[sy.osc];
    let span = spans[sy.record];
    let last = span.npts - 1u;
    if params.step0 >= last {
        return;
    }
    let end = min(params.step0 + params.nsteps, last);
    // Positions per record step, and the piece length per position (exact: powers of 2).
    let full = 1u << L;
    let inv_full = F(1.0) / F(full);
    var s = states[i];
    var a0 = samples[span.offset + params.step0];
    for (var k = params.step0; k < end; k++) {
        let a1 = samples[span.offset + k + 1u];
        let da = a1 - a0;
        var pos = 0u;
        var j = 0u;
        var tests = 0u;
        // The input at the current piece's start.
        var a_start = a0;
        loop {
            if pos >= full {
                break;
            }
            let width = full >> j;
            let at_end = pos + width;
            var a_end = a1;
            if at_end < full {
                a_end = a0 + da * (F(at_end) * inv_full);
            }
            let h = o.dt * (F(width) * inv_full);
            let lv = levels[o.levels + j];
            let testing = tests < o.tests;
            tests += 1u;
            var refine = testing && j < o.min_level;
            var change = false;
            var sigma = 0;
            var u1 = s.u;
            var v1 = s.v;
            var ex = Extreme(0u, F(0.0));
            if s.branch == 0 {
                let w0 = s.u - o.elastic_share * s.up;
                u1 = s.u + (lv.e_a11m1 * w0 + lv.e_a12 * s.v + lv.e_b0u * a_start + lv.e_b1u * a_end);
                v1 = s.v + (lv.e_a21 * w0 + lv.e_a22m1 * s.v + lv.e_b0v * a_start + lv.e_b1v * a_end);
                ex = cubic_extreme(s.u, s.v, u1, v1, h);
                let g1 = u1 - s.up;
                if testing && !refine {
                    if abs(g1) >= sy.uy && g1 * v1 > F(0.0) {
                        change = true;
                        sigma = select(-1, 1, g1 > F(0.0));
                    } else if ex.kind == 1u {
                        let ge = ex.value - s.up;
                        if abs(ge) >= sy.uy {
                            change = true;
                            sigma = select(-1, 1, ge > F(0.0));
                        } else if j < o.ext_level {
                            refine = true;
                        }
                    } else if ex.kind == 2u && j < o.ext_level {
                        refine = true;
                    }
                }
            } else {
                let sg = F(s.branch);
                let w0 = s.u + sg * sy.hard_offset;
                let ag0 = a_start + sg * sy.epp_force;
                let ag1 = a_end + sg * sy.epp_force;
                let dw = lv.y_a11m1 * w0 + lv.y_a12 * s.v + lv.y_b0u * ag0 + lv.y_b1u * ag1;
                u1 = s.u + dw;
                v1 = s.v + (lv.y_a21 * w0 + lv.y_a22m1 * s.v + lv.y_b0v * ag0 + lv.y_b1v * ag1);
                let acc0 = -ag0 - o.c * s.v - o.kb * w0;
                let acc1 = -ag1 - o.c * v1 - o.kb * (w0 + dw);
                let exv = cubic_extreme(sg * s.v, sg * acc0, sg * v1, sg * acc1, h);
                if testing && !refine {
                    if sg * v1 <= F(0.0) || (exv.kind == 1u && exv.value <= F(0.0)) {
                        change = true;
                    } else if exv.kind == 2u && j < o.ext_level {
                        refine = true;
                    }
                }
            }
            if (change || refine) && j < L {
                // Try the first half.
                j += 1u;
                continue;
            }
            // Accept the piece.
            s.u = u1;
            s.v = v1;
            s.u_max = max(s.u_max, abs(u1));
            if s.branch == 0 {
                if ex.kind == 1u {
                    s.u_max = max(s.u_max, abs(ex.value));
                }
                if change {
                    // Yield at the piece's end, set on the boundary u − u_p = σu_y.
                    s.u = s.up + F(sigma) * sy.uy;
                    s.branch = sigma;
                    s.excursions += 1u;
                    s.up_start = s.up;
                }
            } else if change {
                // Unload at the piece's end: u' = 0 and the plastic slip is kept.
                let sg = F(s.branch);
                s.v = F(0.0);
                s.up = s.u - sg * sy.uy;
                s.energy += sy.plastic_force * abs(s.up - s.up_start);
                s.branch = 0;
            }
            a_start = a_end;
            pos = at_end;
            // The next piece is the largest aligned one: level L − (trailing zeros of pos).
            j = L - min(countTrailingZeros(pos), L);
        }
        a0 = a1;
    }
    states[i] = s;
}
