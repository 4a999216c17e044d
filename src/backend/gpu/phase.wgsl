// Condensation on cold surfaces (Eq. 7–9), the GPU twin of `physics::phase::phase_pass` and of
// how `CpuBackend::phase` applies it, so that a condensing scene stays on the device:
//   condense  each air particle with vapour, next to a solid colder than its dew point, gives the
//             excess over the saturation humidity at that solid's temperature, `m (q - q_s(T_s))`,
//             to the coldest such neighbour (the first in list order among equals). `T_s < T_dp`
//             and `q > q_s(T_s)` are the same condition (the dew point is where `q_s(T) = q`);
//   latent    each solid that is not held at a fixed temperature takes the latent heat of what
//             condensed on it, `L_v(T_s) Δm`, summed over its neighbours in list order;
//   compact   the events in particle order (after a prefix sum of their flags), for the host.

struct Phase {
    // x: 1 if vapour condenses in this scene.
    flags: vec4<u32>,
};

@group(0) @binding(8) var<storage, read_write> thermal: array<vec4<real>>;
@group(0) @binding(9) var<storage, read_write> vapour: array<vec4<real>>;
// x: the mass condensed, y: the solid's temperature then.
@group(0) @binding(10) var<storage, read_write> event: array<vec2<real>>;
// The solid an air particle condensed on, or NONE.
@group(0) @binding(11) var<storage, read_write> event_solid: array<u32>;
// 1 where an air particle condensed (n + 1 entries; prefix-summed between the passes).
@group(0) @binding(12) var<storage, read_write> flag: array<u32>;
@group(0) @binding(13) var<storage, read_write> out_event: array<vec2<real>>;
@group(0) @binding(14) var<storage, read_write> out_index: array<vec2<u32>>;
@group(0) @binding(15) var<uniform> phase: Phase;
@group(0) @binding(16) var<storage, read_write> temperature_rw: array<real>;

const NONE: u32 = 0xffffffffu;

// exp for either precision (WGSL has no f64 exp): x = k ln 2 + r, |r| ≤ ln2/2, Taylor to r¹⁴/14!
// (below 1e-17 relative), times 2^k by squaring.
fn exp_real(x: real) -> real {
    let ln2_hi = real(0.693145751953125);
    let ln2_lo = real(1.4286068203094173e-6);
    let k = round(x / (ln2_hi + ln2_lo));
    let r = (x - k * ln2_hi) - k * ln2_lo;
    var term = real(1.0);
    var sum = real(1.0);
    for (var n = 1; n <= 14; n = n + 1) {
        term = term * r / real(n);
        sum = sum + term;
    }
    var p = real(1.0);
    var b = real(2.0);
    if (k < 0.0) {
        b = real(0.5);
    }
    var e = u32(abs(k));
    loop {
        if (e == 0u) {
            break;
        }
        if ((e & 1u) != 0u) {
            p = p * b;
        }
        b = b * b;
        e = e >> 1u;
    }
    return sum * p;
}

// Saturation specific humidity at t °C: Magnus (Bolton 1980) at 101 325 Pa, as `phase.rs`.
fn saturation_q(t: real) -> real {
    let e = real(611.2) * exp_real(real(17.67) * t / (t + real(243.5)));
    return real(0.622) * e / (real(101325.0) - real(0.378) * e);
}

@compute @workgroup_size(64)
fn condense(@builtin(global_invocation_id) gid: vec3<u32>) {
    let i = gid.x;
    if (i >= params.n) {
        return;
    }
    event_solid[i] = NONE;
    flag[i] = 0u;
    if (kind[i] != 0u || phase.flags.x == 0u || vapour[i].z <= 0.0) {
        return;
    }
    var coldest = NONE;
    for (var k = offsets[i]; k < offsets[i + 1u]; k = k + 1u) {
        let j = nbr[k];
        if (kind[j] == 1u && (coldest == NONE || thermal[j].x < thermal[coldest].x)) {
            coldest = j;
        }
    }
    if (coldest == NONE) {
        return;
    }
    let ts = thermal[coldest].x;
    let excess = vapour[i].z - mass[i] * saturation_q(ts);
    if (excess > 0.0) {
        let m = vapour[i].z - excess;
        vapour[i] = vec4<real>(m / mass[i], vapour[i].y, m, 0.0);
        event[i] = vec2<real>(excess, ts);
        event_solid[i] = coldest;
        flag[i] = 1u;
    }
}

@compute @workgroup_size(64)
fn latent(@builtin(global_invocation_id) gid: vec3<u32>) {
    let s = gid.x;
    if (s >= params.n || kind[s] != 1u || thermal[s].w == 0.0) {
        return;
    }
    let ts = thermal[s].x;
    var q = real(0.0);
    for (var k = offsets[s]; k < offsets[s + 1u]; k = k + 1u) {
        let i = nbr[k];
        if (event_solid[i] == s) {
            q = q + (real(2.501e6) - real(2370.0) * ts) * event[i].x;
        }
    }
    if (q != 0.0) {
        let t = ts + q / (mass[s] * thermal[s].y);
        thermal[s].x = t;
        temperature_rw[s] = t;
    }
}

// `flag` holds the events' exclusive prefix sum here.
@compute @workgroup_size(64)
fn compact(@builtin(global_invocation_id) gid: vec3<u32>) {
    let i = gid.x;
    if (i >= params.n || event_solid[i] == NONE) {
        return;
    }
    let k = flag[i];
    out_event[k] = event[i];
    out_index[k] = vec2<u32>(i, event_solid[i]);
}
