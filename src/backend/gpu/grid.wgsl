// Neighbour search on the device, the twin of `neighbor/grid.rs` (Green 2008): cell keys, a
// counting sort by cell that is stable in particle index, prefix sums, cell ranges, and the CSR
// neighbour list. Nothing depends on how the device schedules threads:
//   keys       cell of each particle, and the count of each cell (atomic adds commute);
//   scan_*     exclusive prefix sum of the counts: cell_start (three passes, any length);
//   scatter    each particle into a free slot of its cell's range (slots taken in any order);
//   sort_cells each cell's range sorted by particle index: the order of a stable counting sort;
//   gather     positions in that order;
//   count      neighbours of each particle, then scan_* again: the list's offsets;
//   fill       the neighbours, in the CPU grid's order (cells by axis 2, 1, 0, then index).

struct Scan {
    count: u32,
    blocks: u32,
    _pad0: u32,
    _pad1: u32,
};

@group(0) @binding(7) var<uniform> grid: Grid;
@group(0) @binding(8) var<storage, read_write> cell_of: array<u32>;
@group(0) @binding(9) var<storage, read_write> cell_count: array<atomic<u32>>;
@group(0) @binding(10) var<storage, read> cell_start: array<u32>;
@group(0) @binding(11) var<storage, read_write> sorted: array<u32>;
@group(0) @binding(12) var<storage, read_write> nbr_count: array<u32>;
@group(0) @binding(13) var<storage, read_write> nbr_out: array<u32>;
@group(0) @binding(14) var<storage, read_write> totals: array<u32>;
@group(0) @binding(15) var<uniform> scan: Scan;
@group(0) @binding(16) var<storage, read_write> scan_data: array<u32>;
// Positions in cell order: the candidates of a cell are one contiguous run, as on the CPU.
@group(0) @binding(17) var<storage, read_write> sorted_pos: array<vec4<real>>;

fn coords(p: vec3<real>) -> vec3<i32> {
    return grid_coords(p, grid);
}

fn linear(c: vec3<i32>) -> u32 {
    return grid_linear(c, grid);
}

@compute @workgroup_size(64)
fn keys(@builtin(global_invocation_id) gid: vec3<u32>) {
    let i = gid.x;
    if (i >= params.n) {
        return;
    }
    let c = linear(coords(pos[i].xyz));
    cell_of[i] = c;
    atomicAdd(&cell_count[c], 1u);
}

var<workgroup> tile: array<u32, 256>;

// Inclusive Hillis–Steele scan of `tile` (all 256 threads call it).
fn scan_tile(l: u32) {
    for (var off = 1u; off < 256u; off = off * 2u) {
        var t = 0u;
        if (l >= off) {
            t = tile[l - off];
        }
        workgroupBarrier();
        tile[l] = tile[l] + t;
        workgroupBarrier();
    }
}

// Exclusive scan of each block of 256 values of `scan_data`; block sums into `totals`.
@compute @workgroup_size(256)
fn scan_blocks(
    @builtin(global_invocation_id) gid: vec3<u32>,
    @builtin(local_invocation_id) lid: vec3<u32>,
    @builtin(workgroup_id) wid: vec3<u32>,
) {
    let i = gid.x;
    let l = lid.x;
    var v = 0u;
    if (i < scan.count) {
        v = scan_data[i];
    }
    tile[l] = v;
    workgroupBarrier();
    scan_tile(l);
    if (i < scan.count) {
        scan_data[i] = tile[l] - v;
    }
    if (l == 255u) {
        totals[wid.x] = tile[255];
    }
}

// Exclusive scan of the `scan.blocks` block sums, by one workgroup, 256 at a time with a carry.
@compute @workgroup_size(256)
fn scan_totals(@builtin(local_invocation_id) lid: vec3<u32>) {
    let l = lid.x;
    var carry = 0u;
    for (var base = 0u; base < scan.blocks; base = base + 256u) {
        let i = base + l;
        var v = 0u;
        if (i < scan.blocks) {
            v = totals[i];
        }
        tile[l] = v;
        workgroupBarrier();
        scan_tile(l);
        if (i < scan.blocks) {
            totals[i] = tile[l] - v + carry;
        }
        let chunk = tile[255];
        workgroupBarrier();
        carry = carry + chunk;
    }
}

// Adds each block's offset: `scan_data` is now the exclusive prefix sum of the input.
@compute @workgroup_size(256)
fn scan_add(
    @builtin(global_invocation_id) gid: vec3<u32>,
    @builtin(workgroup_id) wid: vec3<u32>,
) {
    let i = gid.x;
    if (i < scan.count) {
        scan_data[i] = scan_data[i] + totals[wid.x];
    }
}

// `cell_count` holds a copy of `cell_start` here: each particle takes the next slot of its cell.
@compute @workgroup_size(64)
fn scatter(@builtin(global_invocation_id) gid: vec3<u32>) {
    let i = gid.x;
    if (i >= params.n) {
        return;
    }
    let slot = atomicAdd(&cell_count[cell_of[i]], 1u);
    sorted[slot] = i;
}

// Insertion sort of each cell's range by particle index (cells hold tens of particles).
@compute @workgroup_size(64)
fn sort_cells(@builtin(global_invocation_id) gid: vec3<u32>) {
    let c = gid.x;
    if (c >= grid.cells.w) {
        return;
    }
    let lo = cell_start[c];
    let hi = cell_start[c + 1u];
    for (var a = lo + 1u; a < hi; a = a + 1u) {
        let v = sorted[a];
        var b = a;
        while (b > lo && sorted[b - 1u] > v) {
            sorted[b] = sorted[b - 1u];
            b = b - 1u;
        }
        sorted[b] = v;
    }
}

@compute @workgroup_size(64)
fn gather(@builtin(global_invocation_id) gid: vec3<u32>) {
    let a = gid.x;
    if (a >= params.n) {
        return;
    }
    sorted_pos[a] = pos[sorted[a]];
}

// Visits the neighbours of particle `i` in the CPU grid's order; writes them from `start` when
// `write` is set; returns how many there are.
fn visit(i: u32, write: bool, start: u32) -> u32 {
    let xi = pos[i].xyz;
    let c = coords(xi);
    let s2 = 4.0 * params.h * params.h;
    var found = 0u;
    for (var s2k = -1; s2k <= 1; s2k = s2k + 1) {
        for (var s1k = -1; s1k <= 1; s1k = s1k + 1) {
            for (var s0k = -1; s0k <= 1; s0k = s0k + 1) {
                // On a periodic axis of two cells the steps -1 and +1 reach the same cell; it is
                // visited once (the minimum image picks the near copy).
                var cell = vec3<i32>(0, 0, 0);
                if (!grid_step(c, vec3<i32>(s0k, s1k, s2k), grid, &cell)) {
                    continue;
                }
                let lc = linear(cell);
                for (var a = cell_start[lc]; a < cell_start[lc + 1u]; a = a + 1u) {
                    let d = min_image(xi - sorted_pos[a].xyz, params);
                    let j = sorted[a];
                    if (dot(d, d) < s2 && j != i) {
                        if (write) {
                            nbr_out[start + found] = j;
                        }
                        found = found + 1u;
                    }
                }
            }
        }
    }
    return found;
}

@compute @workgroup_size(64)
fn count(@builtin(global_invocation_id) gid: vec3<u32>) {
    let i = gid.x;
    if (i >= params.n) {
        return;
    }
    nbr_count[i] = visit(i, false, 0u);
}

// `nbr_count` holds the offsets here.
@compute @workgroup_size(64)
fn fill(@builtin(global_invocation_id) gid: vec3<u32>) {
    let i = gid.x;
    if (i >= params.n) {
        return;
    }
    visit(i, true, nbr_count[i]);
}
