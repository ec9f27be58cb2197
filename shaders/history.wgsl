// Displacement histories: the exact piecewise-linear recurrence (Nigam & Jennings 1969) of
// oscillators/shaders/oscillator.wgsl, writing u at every record sample instead of keeping
// peaks. One invocation per (record, oscillator) of the batch. Response-history modal
// analysis (`quakespec rha`) superposes these: each mode of a structure is one oscillator.
//
// One source serves both precisions; the host (src/response/gpu/mod.rs,
// `history_shader_source`) writes in the element type and the workgroup size.
// The plain-Rust mirror is src/response/gpu/history_mirror.rs: same names, same loop.
// Increment form, as oscillator.wgsl (docs/NUMERICS.md, "Floating point on the GPU").

alias F = {{FLOAT}};

// Keep in sync with `Params` in src/response/gpu/layout.rs (16 bytes): the same uniform
// as the peak kernel's.
struct Params {
    // The chunk advances k = step0 .. step0 + nsteps − 1.
    step0: u32,
    nsteps: u32,
    // Oscillators in this batch; invocations past it return at once.
    n_osc: u32,
    // Invocations per row of the 2-D dispatch.
    row_len: u32,
}

// Keep in sync with `Span` in src/response/gpu/layout.rs (8 bytes).
struct Span {
    offset: u32,
    npts: u32,
}

// Keep in sync with `HistOscF32` / `HistOscF64` in src/response/gpu/history_layout.rs
// (40 bytes for f32, 72 for f64: `out` beside `record` keeps the floats 8-byte aligned).
// Coefficients from coefficients::exact for the record's dt, computed on the host in f64.
struct Osc {
    record: u32,
    // Index in `history` of this oscillator's u at sample 0 (npts values follow).
    out: u32,
    // A − I, row-major.
    a11m1: F,
    a12: F,
    a21: F,
    a22m1: F,
    // Multiply a[k] and a[k+1].
    b0u: F,
    b0v: F,
    b1u: F,
    b1v: F,
}

// Keep in sync with `HistStateF32` / `HistStateF64` in src/response/gpu/history_layout.rs
// (8 / 16 bytes). Carried between dispatches.
struct State {
    u: F,
    v: F,
}

@group(0) @binding(0) var<uniform> params: Params;
@group(0) @binding(1) var<storage, read> samples: array<F>;
@group(0) @binding(2) var<storage, read> spans: array<Span>;
@group(0) @binding(3) var<storage, read> oscs: array<Osc>;
@group(0) @binding(4) var<storage, read_write> states: array<State>;
@group(0) @binding(5) var<storage, read_write> history: array<F>;

@compute @workgroup_size({{WORKGROUP_SIZE}})
fn main(@builtin(global_invocation_id) gid: vec3<u32>) {
    let i = gid.y * params.row_len + gid.x;
    if i >= params.n_osc {
        return;
    }
    let o = oscs[i];
    let span = spans[o.record];
    // Steps k -> k+1 for k = 0 .. npts − 2; u at sample 0 is the rest the buffer was
    // cleared to.
    let last = span.npts - 1u;
    if params.step0 >= last {
        return;
    }
    let end = min(params.step0 + params.nsteps, last);
    var s = states[i];
    var ak = samples[span.offset + params.step0];
    for (var k = params.step0; k < end; k++) {
        let ak1 = samples[span.offset + k + 1u];
        let du = o.a11m1 * s.u + o.a12 * s.v + o.b0u * ak + o.b1u * ak1;
        let dv = o.a21 * s.u + o.a22m1 * s.v + o.b0v * ak + o.b1v * ak1;
        s.u += du;
        s.v += dv;
        history[o.out + k + 1u] = s.u;
        ak = ak1;
    }
    states[i] = s;
}
