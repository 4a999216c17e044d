// Conduction rates, the GPU twin of `physics::heat::conduction_rate` for Eq. 10 (scheme 0) and the
// Cleary–Monaghan form (scheme 1); pairs with a solid always use Cleary–Monaghan.

// x: dT/dt, y: the Gershgorin row sum Σ_j |c_ij| (for the time-step limiter).
@group(0) @binding(7) var<storage, read_write> rate: array<vec2<real>>;
// x: temperature, y: heat capacity, z: conductivity, w: 1 if active.
@group(0) @binding(8) var<storage, read> thermal: array<vec4<real>>;

@compute @workgroup_size(64)
fn main(@builtin(global_invocation_id) gid: vec3<u32>) {
    let i = gid.x;
    if (i >= params.n) {
        return;
    }
    let ti = thermal[i];
    if (ti.w == 0.0) {
        rate[i] = vec2<real>(0.0);
        return;
    }
    var sum: real = 0.0;
    var row: real = 0.0;
    for (var k = offsets[i]; k < offsets[i + 1u]; k = k + 1u) {
        let j = nbr[k];
        let tj = thermal[j];
        let r = length(min_image(pos[i].xyz - pos[j].xyz, params));
        let dw = params.sigma * cubic_df(r / params.h) / params.h;
        let f = r * dw / (r * r + params.eta2);
        let vj = mass[j] / density[j];
        var c: real = 0.0;
        if (params.scheme == 0u && kind[i] == 0u && kind[j] == 0u) {
            let alpha = ti.z / (density[i] * ti.y);
            c = -alpha * vj * 4.0 * density[i] / (density[i] + density[j]) * f;
        } else {
            var kmean: real = 0.0;
            if (ti.z + tj.z > 0.0) {
                kmean = 4.0 * ti.z * tj.z / (ti.z + tj.z);
            }
            c = -vj * kmean * f / (density[i] * ti.y);
        }
        sum = sum + c * (tj.x - ti.x);
        row = row + abs(c);
    }
    rate[i] = vec2<real>(sum, row);
}
