// Summation density, the GPU twin of `physics::fluid::summation_density` (cubic spline kernel).

@group(0) @binding(7) var<storage, read_write> density_out: array<real>;

@compute @workgroup_size(64)
fn main(@builtin(global_invocation_id) gid: vec3<u32>) {
    let i = gid.x;
    if (i >= params.n) {
        return;
    }
    if (kind[i] != 0u) {
        density_out[i] = density[i];
        return;
    }
    var sum = mass[i] * params.sigma;
    for (var k = offsets[i]; k < offsets[i + 1u]; k = k + 1u) {
        let j = nbr[k];
        let r = length(min_image(pos[i].xyz - pos[j].xyz, params));
        var m = mass[j];
        if (kind[j] != 0u) {
            m = params.rest_density * mass[j] / density[j];
        }
        sum = sum + m * params.sigma * cubic_f(r / params.h);
    }
    density_out[i] = sum;
}
