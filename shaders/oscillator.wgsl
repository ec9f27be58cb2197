// The exact piecewise-linear recurrence (Nigam & Jennings 1969) for many oscillators at
// once: one invocation per (record, period, damping) oscillator of the batch.
//
// One source serves both precisions. The host (src/response/gpu/mod.rs, `shader_source`)
// replaces the two placeholders before compiling:
//   - the element type: `alias F = f32;` or `alias F = f64;` (f64 needs SHADER_F64),
//   - the workgroup size, a Rust constant (`WORKGROUP_SIZE`) so it is written once.
// The plain-Rust mirror of this kernel is src/response/gpu/mirror.rs: same names, same loop.
//
// Increment form (docs/NUMERICS.md, "Floating point on the GPU"): the host uploads
// A − I, computed accurately in f64, and the kernel accumulates u += du, v += dv. With A
// itself in f32, long periods at small dt lose the oscillator's frequency and damping to
// rounding (3.3e-5 .. 3.4e-4 relative error of SD, against 2.3e-6 .. 5.7e-6 this way).

alias F = {{FLOAT}};

// Keep in sync with `Params` in src/response/gpu/layout.rs (16 bytes).
struct Params {
    // First time step of this chunk: the chunk advances k = step0 .. step0 + nsteps − 1.
    step0: u32,
    // Chunk length (the host's `steps_per_dispatch`): bounds one dispatch's run time so
    // that no dispatch trips a desktop GPU watchdog.
    nsteps: u32,
    // Oscillators in this batch; invocations past it return at once.
    n_osc: u32,
    // Invocations per row of the 2-D dispatch (x workgroups × workgroup size): a batch can
    // hold more workgroups than max_compute_workgroups_per_dimension.
    row_len: u32,
}

// Keep in sync with `Span` in src/response/gpu/layout.rs (8 bytes).
// Where one record's excitation (record, then the zero tail) lies in `samples`.
struct Span {
    offset: u32,
    npts: u32,
}

// Keep in sync with `OscF32` / `OscF64` in src/response/gpu/layout.rs
// (48 bytes for f32; 88 for f64, whose members need 8-byte alignment: `ns` beside
// `record` keeps them so). Coefficients from coefficients::exact for the sub-step dt/ns,
// computed on the host in f64.
struct Osc {
    record: u32,
    // Sub-steps per record step: PEER's ns under `--peaks peer`, else 1
    // (src/response/peak_mode.rs).
    ns: u32,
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
    // a_t = −(2ξω u' + ω² u).
    two_xi_omega: F,
    omega2: F,
}

// Keep in sync with `StateF32` / `StateF64` in src/response/gpu/layout.rs (20 / 40 bytes).
// Carried between dispatches: the state at step `step0` and the running peaks.
struct State {
    u: F,
    v: F,
    sd: F,
    sv: F,
    sa: F,
}

@group(0) @binding(0) var<uniform> params: Params;
@group(0) @binding(1) var<storage, read> samples: array<F>;
@group(0) @binding(2) var<storage, read> spans: array<Span>;
@group(0) @binding(3) var<storage, read> oscs: array<Osc>;
@group(0) @binding(4) var<storage, read_write> states: array<State>;

@compute @workgroup_size({{WORKGROUP_SIZE}})
fn main(@builtin(global_invocation_id) gid: vec3<u32>) {
    let i = gid.y * params.row_len + gid.x;
    if i >= params.n_osc {
        return;
    }
    let o = oscs[i];
    let span = spans[o.record];
    // Steps k -> k+1 for k = 0 .. npts − 2; records of a batch differ in length, and a
    // record that has ended leaves its state alone.
    let last = span.npts - 1u;
    if params.step0 >= last {
        return;
    }
    let end = min(params.step0 + params.nsteps, last);
    var s = states[i];
    var ak = samples[span.offset + params.step0];
    let inv_ns = F(1.0) / F(o.ns);
    for (var k = params.step0; k < end; k++) {
        let ak1 = samples[span.offset + k + 1u];
        // The step's ns sub-steps, the input on the line from ak to ak1 (exactly ak1 at
        // the last); peaks read at every sub-step, from rest (the reference's convention).
        var a0 = ak;
        for (var j = 1u; j <= o.ns; j++) {
            let a1 = select(ak + (ak1 - ak) * (F(j) * inv_ns), ak1, j == o.ns);
            let du = o.a11m1 * s.u + o.a12 * s.v + o.b0u * a0 + o.b1u * a1;
            let dv = o.a21 * s.u + o.a22m1 * s.v + o.b0v * a0 + o.b1v * a1;
            s.u += du;
            s.v += dv;
            let at = -(o.two_xi_omega * s.v + o.omega2 * s.u);
            s.sd = max(s.sd, abs(s.u));
            s.sv = max(s.sv, abs(s.v));
            s.sa = max(s.sa, abs(at));
            a0 = a1;
        }
        ak = ak1;
    }
    states[i] = s;
}
