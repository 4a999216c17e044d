// Accelerations, the GPU twin of `physics::fluid::momentum`: symmetric pressure, Morris viscosity,
// Monaghan artificial viscosity, mirrored-pressure walls, gravity and the Eq. 2 buoyancy.

struct Flow {
    gravity: vec4<real>,
    up: vec4<real>,
    viscosity: real,
    av: real,
    buoyancy: real,
    max_temperature: real,
};

@group(0) @binding(7) var<storage, read_write> acc: array<vec4<real>>;
// xyz: velocity, w: pressure.
@group(0) @binding(8) var<storage, read> vel_p: array<vec4<real>>;
@group(0) @binding(9) var<storage, read> temperature: array<real>;
@group(0) @binding(10) var<uniform> flow: Flow;

@compute @workgroup_size(64)
fn main(@builtin(global_invocation_id) gid: vec3<u32>) {
    let i = gid.x;
    if (i >= params.n) {
        return;
    }
    if (kind[i] != 0u) {
        acc[i] = vec4<real>(0.0);
        return;
    }
    let rho_i = density[i];
    let pi = vel_p[i].w / (rho_i * rho_i);
    var a = vec3<real>(0.0);
    for (var k = offsets[i]; k < offsets[i + 1u]; k = k + 1u) {
        let j = nbr[k];
        let rij = min_image(pos[i].xyz - pos[j].xyz, params);
        let r = length(rij);
        let dw = params.sigma * cubic_df(r / params.h) / params.h;
        var grad = vec3<real>(0.0);
        if (r > 0.0) {
            grad = rij * (dw / r);
        }
        let rho_j = density[j];
        if (kind[j] == 0u) {
            let pj = vel_p[j].w / (rho_j * rho_j);
            a = a - grad * (mass[j] * (pi + pj));
            let vij = vel_p[i].xyz - vel_p[j].xyz;
            if (flow.viscosity > 0.0) {
                let f = r * dw / (r * r + params.eta2);
                let coef = mass[j] * flow.viscosity * (rho_i + rho_j) / (rho_i * rho_j);
                a = a + vij * (coef * f);
            }
            if (flow.av > 0.0) {
                let vr = dot(vij, rij);
                if (vr < 0.0) {
                    let pij = -flow.av * vr / (0.5 * (rho_i + rho_j) * (r * r + params.eta2));
                    a = a - grad * (mass[j] * pij);
                }
            }
        } else {
            a = a - grad * (2.0 * params.rest_density * mass[j] / rho_j * pi);
        }
    }
    a = a + flow.gravity.xyz;
    if (flow.buoyancy != 0.0) {
        a = a + flow.up.xyz * (flow.buoyancy / (flow.max_temperature - temperature[i]));
    }
    acc[i] = vec4<real>(a, 0.0);
}
