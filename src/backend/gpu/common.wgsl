// Shared by the GPU kernels (prepended to each shader, after `alias real = f32;` or `f64`): the cubic spline of `kernel/cubic_spline.rs`
// (q = r/h, support 2h; `sigma` is its normalisation) and the minimum image on periodic axes.

struct Params {
    n: u32,
    scheme: u32,
    h: real,
    sigma: real,
    extent: vec4<real>,
    // xyz: periodic axes; w: the dimension.
    periodic: vec4<u32>,
    rest_density: real,
    eta2: real,
    _pad0: real,
    _pad1: real,
};

// The cells of the uniform grid (`GridShape`); xyz: cells along each axis, w: the number of cells.
struct Grid {
    cells: vec4<u32>,
    width: vec4<real>,
};

// Integer cell coordinates of a position relative to the domain, as `UniformGrid::coords`: wrapped
// on periodic axes, clamped to the border cell on open ones.
fn grid_coords(p: vec3<real>, g: Grid) -> vec3<i32> {
    var c = vec3<i32>(0, 0, 0);
    for (var k = 0u; k < 3u; k = k + 1u) {
        let n = i32(g.cells[k]);
        let t = i32(clamp(floor(p[k] / g.width[k]), -1.0e9, 1.0e9));
        if (params.periodic[k] != 0u) {
            c[k] = min(((t % n) + n) % n, n - 1);
        } else {
            c[k] = clamp(t, 0, n - 1);
        }
    }
    return c;
}

fn grid_linear(c: vec3<i32>, g: Grid) -> u32 {
    return u32(c.x) + g.cells.x * (u32(c.y) + g.cells.y * u32(c.z));
}

// The cell `c + step` (wrapped on periodic axes); false where it is off an open axis, or where it
// repeats the cell of step -1 on a periodic axis of two cells.
fn grid_step(c: vec3<i32>, step: vec3<i32>, g: Grid, out: ptr<function, vec3<i32>>) -> bool {
    for (var k = 0u; k < 3u; k = k + 1u) {
        let n = i32(g.cells[k]);
        var v = c[k] + step[k];
        if (params.periodic[k] != 0u) {
            if (n == 2 && step[k] == 1) {
                return false;
            }
            v = ((v % n) + n) % n;
        } else if (v < 0 || v >= n) {
            return false;
        }
        (*out)[k] = v;
    }
    return true;
}

// The bindings every pass shares: parameters, particles (positions relative to the domain's
// minimum corner), and the CSR neighbour list. Binding 7 is each pass's output, 8 and up its extras.
@group(0) @binding(0) var<uniform> params: Params;
@group(0) @binding(1) var<storage, read> pos: array<vec4<real>>;
@group(0) @binding(2) var<storage, read> mass: array<real>;
@group(0) @binding(3) var<storage, read> kind: array<u32>;
@group(0) @binding(4) var<storage, read> density: array<real>;
@group(0) @binding(5) var<storage, read> offsets: array<u32>;
@group(0) @binding(6) var<storage, read> nbr: array<u32>;

fn cubic_f(q: real) -> real {
    if (q < 1.0) {
        return 1.0 - 1.5 * q * q + 0.75 * q * q * q;
    }
    if (q < 2.0) {
        let s = 2.0 - q;
        return 0.25 * s * s * s;
    }
    return 0.0;
}

fn cubic_df(q: real) -> real {
    if (q < 1.0) {
        return -3.0 * q + 2.25 * q * q;
    }
    if (q < 2.0) {
        let s = 2.0 - q;
        return -0.75 * s * s;
    }
    return 0.0;
}

fn min_image(d: vec3<real>, p: Params) -> vec3<real> {
    var out = d;
    for (var k = 0u; k < 3u; k = k + 1u) {
        if (p.periodic[k] != 0u) {
            let l = p.extent[k];
            if (out[k] > 0.5 * l) {
                out[k] = out[k] - l;
            } else if (out[k] < -0.5 * l) {
                out[k] = out[k] + l;
            }
        }
    }
    return out;
}
