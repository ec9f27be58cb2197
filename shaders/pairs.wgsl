// Horizontal pairs: both components' oscillators and the peak of the rotated response at
// every angle, for many (pair, period, damping) at once: one invocation per oscillator of
// the batch. The oscillator is linear, so the response to the input rotated by θ is
// u_θ = u1 cos θ + u2 sin θ (Boore 2010; src/response/pairs/mod.rs): two integrations
// serve every angle.
//
// One source serves both precisions. The host (src/response/gpu/mod.rs,
// `pair_shader_source`) replaces the placeholders before compiling:
//   - the element type: `alias F = f32;` or `alias F = f64;` (f64 needs SHADER_F64),
//   - the workgroup size, the Rust constant `WORKGROUP_SIZE` (written once),
//   - the shortcut's slack and floor, `SKIP_SLACK_*` and `SKIP_FLOOR_M` of
//     src/response/gpu/pairs_layout.rs (why they are what they are: below, `read_peaks`).
// The plain-Rust mirror of this kernel is src/response/gpu/pairs_mirror.rs: same names,
// same loop, same binding order.
//
// The recurrence is oscillator.wgsl's: the exact piecewise-linear one (Nigam & Jennings
// 1969) in increment form (the host uploads A − I, computed in f64; docs/NUMERICS.md,
// "Floating point on the GPU").

alias F = {{FLOAT}};

// Keep in sync with `PairParams` in src/response/gpu/pairs_layout.rs (32 bytes).
struct Params {
    // First record step of this chunk: the chunk advances k = step0 .. step0 + nsteps − 1.
    step0: u32,
    // Chunk length: bounds one dispatch's run time (watchdogs), as in oscillator.wgsl.
    nsteps: u32,
    // Oscillators in this batch; invocations past it return at once.
    n_osc: u32,
    // Invocations per row of the 2-D dispatch.
    row_len: u32,
    // Rotation angles; `cos_sin` holds 2·n_angles values.
    n_angles: u32,
    // 1: skip the angle loop where no angle's peak can grow (always, in production); 0:
    // evaluate every angle at every (sub-)step, the plain form the shortcut is tested against.
    shortcut: u32,
    pad0: u32,
    pad1: u32,
}

// Keep in sync with `PairSpan` in src/response/gpu/pairs_layout.rs (8 bytes).
// Where one pair's excitation lies in `samples`: h1 and h2 interleaved,
// samples[offset + 2k] = h1[k], samples[offset + 2k + 1] = h2[k], k < npts.
struct Span {
    offset: u32,
    npts: u32,
}

// Keep in sync with `PairOscF32` / `PairOscF64` in src/response/gpu/pairs_layout.rs
// (40 bytes for f32; 72 for f64, whose floats start 8-byte aligned after the two u32).
// Coefficients from coefficients::exact for the sub-step h = dt/ns, computed in f64.
struct Osc {
    pair: u32,
    // Sub-steps per record step: PEER's ns (peak_mode::peer_substeps) for `--peaks peer`,
    // 1 for `--peaks samples`.
    ns: u32,
    // A − I for the step h, row-major.
    a11m1: F,
    a12: F,
    a21: F,
    a22m1: F,
    // Multiply the input at the sub-step's start and end.
    b0u: F,
    b0v: F,
    b1u: F,
    b1v: F,
}

// Keep in sync with `PairStateF32` / `PairStateF64` in src/response/gpu/pairs_layout.rs
// (20 / 40 bytes). Carried between dispatches: both components' state at step `step0`,
// and the smallest of the angles' running peaks.
struct State {
    u1: F,
    v1: F,
    u2: F,
    v2: F,
    min_peak: F,
}

@group(0) @binding(0) var<uniform> params: Params;
@group(0) @binding(1) var<storage, read> samples: array<F>;
@group(0) @binding(2) var<storage, read> spans: array<Span>;
@group(0) @binding(3) var<storage, read> oscs: array<Osc>;
// cos θ_a, sin θ_a interleaved (computed in f64 on the host, then rounded).
@group(0) @binding(4) var<storage, read> cos_sin: array<F>;
@group(0) @binding(5) var<storage, read_write> states: array<State>;
// The running peak |u_θ| of every (angle, oscillator), angle-major: peaks[a·n_osc + i], so
// that neighbouring invocations in the angle loop touch neighbouring words.
@group(0) @binding(6) var<storage, read_write> peaks: array<F>;

const SKIP_SLACK: F = {{SKIP_SLACK}};
const SKIP_FLOOR: F = {{SKIP_FLOOR}};

// Reads every angle's peak at one (sub-)step of oscillator `i` whose components are at
// (u1, u2), and returns the new smallest peak over the angles.
//
// The shortcut (exact): |u_θ| ≤ r = sqrt(u1² + u2²) for every θ (Cauchy–Schwarz), so when
// r² ≤ min_peak² no angle's peak can grow and the loop is skipped. In rounded arithmetic
// the computed |u_θ| may exceed r by a few roundings (the products and sum of u_θ, the
// table's cos² + sin² ≤ (1 + ε)², the rounding of r² and of min_peak²): together at most a
// factor (1 + ε)^7 / (1 − ε)^3 ≈ 1 + 10ε on the squares. SKIP_SLACK = 1 + 64ε covers that,
// so a skipped step is one where the every-angle loop would have changed nothing, bit for
// bit. Below SKIP_FLOOR (2^-40 m) a square may be flushed to zero or lose its relative
// accuracy, so no step is skipped there (only the first steps from rest, for real records).
//
// No early return: Mesa's llvmpipe lowers a return inside loops into one more loop, which
// its loop limit counts (pairs_layout::SOFTWARE_LOOP_ITERATIONS).
fn read_peaks(i: u32, u1: F, u2: F, min_peak: F) -> F {
    let r2 = u1 * u1 + u2 * u2;
    let skip = params.shortcut != 0u && min_peak >= SKIP_FLOOR
        && r2 * SKIP_SLACK <= min_peak * min_peak;
    var m = min_peak;
    if !skip {
        for (var a = 0u; a < params.n_angles; a++) {
            let j = a * params.n_osc + i;
            let ut = abs(u1 * cos_sin[2u * a] + u2 * cos_sin[2u * a + 1u]);
            var p = peaks[j];
            if ut > p {
                p = ut;
                peaks[j] = p;
            }
            m = select(min(m, p), p, a == 0u);
        }
    }
    return m;
}

@compute @workgroup_size({{WORKGROUP_SIZE}})
fn main(@builtin(global_invocation_id) gid: vec3<u32>) {
    let i = gid.y * params.row_len + gid.x;
    if i >= params.n_osc {
        return;
    }
    let o = oscs[i];
    let span = spans[o.pair];
    // Steps k -> k+1 for k = 0 .. npts − 2; pairs of a batch differ in length, and a pair
    // that has ended leaves its state alone.
    let last = span.npts - 1u;
    if params.step0 >= last {
        return;
    }
    let end = min(params.step0 + params.nsteps, last);
    let ns = F(o.ns);
    var s = states[i];
    var a1k = samples[span.offset + 2u * params.step0];
    var a2k = samples[span.offset + 2u * params.step0 + 1u];
    for (var k = params.step0; k < end; k++) {
        let a1k1 = samples[span.offset + 2u * (k + 1u)];
        let a2k1 = samples[span.offset + 2u * (k + 1u) + 1u];
        // PEER's sub-steps: the input a straight line from a[k] to a[k+1]; sub-step j ends
        // at a[k] + (a[k+1] − a[k])·j/ns, the last one exactly at a[k+1].
        let d1 = (a1k1 - a1k) / ns;
        let d2 = (a2k1 - a2k) / ns;
        var b1 = a1k;
        var b2 = a2k;
        for (var j = 1u; j <= o.ns; j++) {
            let e1 = select(a1k + F(j) * d1, a1k1, j == o.ns);
            let e2 = select(a2k + F(j) * d2, a2k1, j == o.ns);
            let du1 = o.a11m1 * s.u1 + o.a12 * s.v1 + o.b0u * b1 + o.b1u * e1;
            let dv1 = o.a21 * s.u1 + o.a22m1 * s.v1 + o.b0v * b1 + o.b1v * e1;
            let du2 = o.a11m1 * s.u2 + o.a12 * s.v2 + o.b0u * b2 + o.b1u * e2;
            let dv2 = o.a21 * s.u2 + o.a22m1 * s.v2 + o.b0v * b2 + o.b1v * e2;
            s.u1 += du1;
            s.v1 += dv1;
            s.u2 += du2;
            s.v2 += dv2;
            // Peaks read at every sub-step, from rest (the reference's convention).
            s.min_peak = read_peaks(i, s.u1, s.u2, s.min_peak);
            b1 = e1;
            b2 = e2;
        }
        a1k = a1k1;
        a2k = a2k1;
    }
    states[i] = s;
}
