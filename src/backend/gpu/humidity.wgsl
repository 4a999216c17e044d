// Vapour transport, the GPU twin of `physics::humidity::vapour_rate` for the Brookshaw form
// (scheme 0) and Eq. 12 with the cubic spline's ∇²W (scheme 1): dm_v/dt per air particle.

// x: dm_v/dt, y: the Gershgorin row sum of dq/dt.
@group(0) @binding(7) var<storage, read_write> rate: array<vec2<real>>;
// x: specific humidity q = m_v/m, y: vapour diffusivity D (same for all), z: vapour mass m_v (which
// the integration advances, so that Σ m_v is kept as on the CPU), w: unused.
@group(0) @binding(8) var<storage, read> vapour: array<vec4<real>>;

fn cubic_d2f(q: real) -> real {
    if (q < 1.0) {
        return -3.0 + 4.5 * q;
    }
    if (q < 2.0) {
        return 1.5 * (2.0 - q);
    }
    return 0.0;
}

@compute @workgroup_size(64)
fn main(@builtin(global_invocation_id) gid: vec3<u32>) {
    let i = gid.x;
    if (i >= params.n) {
        return;
    }
    if (kind[i] != 0u) {
        rate[i] = vec2<real>(0.0);
        return;
    }
    let qi = vapour[i].x;
    let d = vapour[i].y;
    let dim = real(params.periodic.w);
    var sum: real = 0.0;
    var row: real = 0.0;
    for (var k = offsets[i]; k < offsets[i + 1u]; k = k + 1u) {
        let j = nbr[k];
        if (kind[j] != 0u) {
            continue;
        }
        let r = length(min_image(pos[i].xyz - pos[j].xyz, params));
        let q = r / params.h;
        var l: real = 0.0;
        if (params.scheme == 0u) {
            let dw = params.sigma * cubic_df(q) / params.h;
            l = -2.0 * r * dw / (r * r + params.eta2);
        } else if (r > 0.0) {
            l = params.sigma * (cubic_d2f(q) + (dim - 1.0) * cubic_df(q) / q) / (params.h * params.h);
        }
        let rho_bar = 2.0 * density[i] * density[j] / (density[i] + density[j]);
        let c = d * (mass[j] / density[j]) * l * rho_bar / density[i];
        sum = sum + mass[i] * c * (vapour[j].x - qi);
        row = row + abs(c);
    }
    rate[i] = vec2<real>(sum, row);
}
