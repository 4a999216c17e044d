// Accelerations, the GPU twin of `physics::fluid::momentum`: symmetric pressure, Morris viscosity,
// Monaghan artificial viscosity, walls as fixed fluid particles (symmetric pressure, no-slip
// viscosity), gravity (in full or in the Boussinesq form) and the Eq. 2 buoyancy.

@group(0) @binding(7) var<storage, read_write> acc: array<vec4<real>>;
// xyz: velocity, w: pressure.
@group(0) @binding(8) var<storage, read> vel_p: array<vec4<real>>;
@group(0) @binding(9) var<storage, read> temperature: array<real>;
// x: ρ_w, y: ρ_b, z: p_b of wall particles (`density.wgsl`'s `walls`).
@group(0) @binding(11) var<storage, read> wall: array<vec4<real>>;
// xyz: the walls' no-slip velocity.
@group(0) @binding(12) var<storage, read> wall_vel: array<vec4<real>>;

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
        let air = kind[j] == 0u;
        var m_j = mass[j];
        var rho_j = density[j];
        var p_j = vel_p[j].w;
        var v_j = vel_p[j].xyz;
        if (!air) {
            m_j = wall[j].x * flow.lattice_volume;
            rho_j = wall[j].y;
            p_j = wall[j].z;
            v_j = wall_vel[j].xyz;
        }
        let pj = p_j / (rho_j * rho_j);
        a = a - grad * (m_j * (pi + pj));
        let vij = vel_p[i].xyz - v_j;
        if (flow.viscosity > 0.0 && (air || flow.flags.z != 0u)) {
            let f = r * dw / (r * r + params.eta2);
            let coef = m_j * flow.viscosity * (rho_i + rho_j) / (rho_i * rho_j);
            a = a + vij * (coef * f);
        }
        if (flow.av > 0.0 && air) {
            let vr = dot(vij, rij);
            if (vr < 0.0) {
                let pij = -flow.av * vr / (0.5 * (rho_i + rho_j) * (r * r + params.eta2));
                a = a - grad * (m_j * pij);
            }
        }
    }
    a = a + flow_body(temperature[i]);
    acc[i] = vec4<real>(a, 0.0);
}
