// Eq. 11, the ambient substitution, the GPU twin of the ambient part of
// `physics::heat::conduction_rate`: each air particle within one support of the high region's
// boundary gains `c̄ g (T_env - T)` and `c̄ g` in its Gershgorin row, `c̄ = k̄ / (ρ c)`,
// `g = -2 Σ_y V F(|x - y|)` over the low region's ideal lattice points `y` (binned into the particle
// grid's cells once, on the host). Runs after the heat pass, adding to its output.

struct Ambient {
    t_env: real,
    conductivity: real,
    volume: real,
    _pad: real,
    high_min: vec4<real>,
    high_max: vec4<real>,
};

@group(0) @binding(7) var<storage, read_write> rate: array<vec2<real>>;
// x: temperature, y: heat capacity (`heat.wgsl`'s layout).
@group(0) @binding(8) var<storage, read> thermal: array<vec4<real>>;
@group(0) @binding(9) var<uniform> ambient: Ambient;
// The layer's points, relative to the domain, in cell order; each cell's run starts at
// `layer_start[cell]`.
@group(0) @binding(10) var<storage, read> layer_pos: array<vec4<real>>;
@group(0) @binding(11) var<storage, read> layer_start: array<u32>;
@group(0) @binding(12) var<uniform> grid: Grid;

@compute @workgroup_size(64)
fn main(@builtin(global_invocation_id) gid: vec3<u32>) {
    let i = gid.x;
    if (i >= params.n || kind[i] != 0u || thermal[i].w == 0.0) {
        return;
    }
    let x = pos[i].xyz;
    let s = 2.0 * params.h;
    // Layer points lie outside the high region: a particle deeper inside than 2h has none.
    let dim = params.periodic.w;
    var depth = s;
    for (var k = 0u; k < dim; k = k + 1u) {
        depth = min(depth, min(x[k] - ambient.high_min[k], ambient.high_max[k] - x[k]));
    }
    if (depth >= s) {
        return;
    }
    let c = grid_coords(x, grid);
    var g: real = 0.0;
    for (var s2k = -1; s2k <= 1; s2k = s2k + 1) {
        for (var s1k = -1; s1k <= 1; s1k = s1k + 1) {
            for (var s0k = -1; s0k <= 1; s0k = s0k + 1) {
                var cell = vec3<i32>(0, 0, 0);
                if (!grid_step(c, vec3<i32>(s0k, s1k, s2k), grid, &cell)) {
                    continue;
                }
                let lc = grid_linear(cell, grid);
                for (var a = layer_start[lc]; a < layer_start[lc + 1u]; a = a + 1u) {
                    // Plain distance, as the CPU: the layer is not periodic.
                    let r = length(x - layer_pos[a].xyz);
                    if (r < s) {
                        let dw = params.sigma * cubic_df(r / params.h) / params.h;
                        g = g - 2.0 * ambient.volume * r * dw / (r * r + params.eta2);
                    }
                }
            }
        }
    }
    if (g > 0.0) {
        let c_bar = ambient.conductivity / (density[i] * thermal[i].y);
        let t = thermal[i].x;
        rate[i] = rate[i] + vec2<real>(c_bar * g * (ambient.t_env - t), c_bar * g);
    }
}
