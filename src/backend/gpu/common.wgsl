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
