// The compliance over the cells of one contact grid per design, formed from
// the s-blocks that factor.wgsl left on the device (docs/model.md §8.3): the
// GPU twin of Compliance::cells, in its form. Only C comes back; the
// s-blocks it is made of never cross the bus for it.
//
// The grid has ns s-cells (stations i = 1..=ns of the factor stage's
// ms = ns + 2) and nt uniform angles theta_m = (m + 1/2) dtheta; C is
// np x np, np = ns nt, cell (i, m) at index (i - 1) nt + m. Its entry
// between cells (i, m) and (i2, n) is sum_k t_m^T D_ii2,k t_n with the theta
// factors cos(theta) cos(k theta), sin(theta) sin(k theta); on a uniform grid
// the products of cos(k theta_m) and cos(k theta_n) (and the sines) are half
// sums of cos(k d dtheta), sin(k d dtheta) at d = m - n and m + n + 1, so
// each station pair needs four harmonic sums at 2 nt values of d:
//   sums:  one thread per (design, pair i <= i2, sum, d):
//          R = 1/2 sum_k S_k cos(k d dtheta) for S = aa, bb, and
//          1/2 sum_k S_k sin(k d dtheta) for S = ab, ba;
//   cells: one thread per (design, entry): the entry from eight of them.
// Both threads of a mirror pair compute the entry of the lower cell index
// first, the same sums in the same order: C is symmetric to the bit.
//
// Storage: sb as factor.wgsl writes it (2ms x 2ms row-major per (design,
// harmonic)); trig per design: cos(k d dtheta) [d * nk + k], then
// sin(k d dtheta) [2 nt nk + d * nk + k] for d < 2 nt, then cos(theta_m)
// [4 nt nk + m] and sin(theta_m) [4 nt nk + nt + m] (tabulated by the host:
// Vulkan has no f64 cosine); rs per design: pairs x 4 x 2nt; c per design
// np x np column-major.

struct CParams {
    designs: u32,
    // harmonics + 1
    nk: u32,
    // s-stations of the s-blocks (the cells' ns plus the two observers)
    ms: u32,
    // theta cells
    nt: u32,
}

@group(0) @binding(0) var<uniform> cp: CParams;
@group(0) @binding(1) var<storage, read> sb: array<f64>;
@group(0) @binding(2) var<storage, read> trig: array<f64>;
@group(0) @binding(3) var<storage, read_write> rs: array<f64>;
@group(0) @binding(4) var<storage, read_write> c: array<f64>;

const WG: u32 = 64u;

fn linear_id(gid: vec3<u32>, nwg: vec3<u32>) -> u32 {
    return gid.x + gid.y * nwg.x * WG;
}

fn pairs() -> u32 {
    let ns = cp.ms - 2u;
    return ns * (ns + 1u) / 2u;
}

// The index of pair (i, i2), 1 <= i <= i2 <= ns, in the order i-major.
fn pair_index(i: u32, i2: u32) -> u32 {
    let ns = cp.ms - 2u;
    // the pairs of the rows before i: sum over rows r < i of (ns - r + 1)
    return (i - 1u) * (2u * ns + 2u - i) / 2u + i2 - i;
}

// The trig tables of design d: word offsets.
fn trig_base(d: u32) -> u32 {
    return d * (4u * cp.nt * cp.nk + 2u * cp.nt);
}

@compute @workgroup_size(64)
fn sums(@builtin(global_invocation_id) gid: vec3<u32>, @builtin(num_workgroups) nwg: vec3<u32>) {
    let nd = 2u * cp.nt;
    let per = pairs() * 4u * nd;
    let id = linear_id(gid, nwg);
    if id >= cp.designs * per {
        return;
    }
    let d = id / per;
    let e = id % per;
    let p = e / (4u * nd);
    let q = (e / nd) % 4u;
    let dd = e % nd;
    // the pair from its index: the row i whose run holds p
    let ns = cp.ms - 2u;
    var i = 1u;
    while pair_index(i, ns) < p {
        i++;
    }
    let i2 = i + p - pair_index(i, i);
    let w = 2u * cp.ms;
    // aa, bb against cos; ab, ba against sin
    var row = i;
    var col = i2;
    if q == 1u || q == 3u {
        row = cp.ms + i;
    }
    if q == 1u || q == 2u {
        col = cp.ms + i2;
    }
    var t = trig_base(d) + dd * cp.nk;
    if q >= 2u {
        t += nd * cp.nk;
    }
    var acc = 0.0lf;
    for (var k = 0u; k < cp.nk; k++) {
        acc += trig[t + k] * sb[(d * cp.nk + k) * w * w + row * w + col];
    }
    rs[id] = 0.5lf * acc;
}

@compute @workgroup_size(64)
fn cells(@builtin(global_invocation_id) gid: vec3<u32>, @builtin(num_workgroups) nwg: vec3<u32>) {
    let id = linear_id(gid, nwg);
    let np = (cp.ms - 2u) * cp.nt;
    if id >= cp.designs * np * np {
        return;
    }
    let d = id / (np * np);
    let e = id % (np * np);
    let lo = min(e / np, e % np);
    let hi = max(e / np, e % np);
    let m = lo % cp.nt;
    let n = hi % cp.nt;
    let nd = 2u * cp.nt;
    let r = (d * pairs() + pair_index(lo / cp.nt + 1u, hi / cp.nt + 1u)) * 4u * nd;
    // d = m - n: cos sums even in d, sin sums odd
    let dm = max(m, n) - min(m, n);
    let sign = select(1.0lf, -1.0lf, n > m);
    let dp = m + n + 1u;
    let ad = rs[r + dm];
    let bd = rs[r + nd + dm];
    let abd = sign * rs[r + 2u * nd + dm];
    let bad = sign * rs[r + 3u * nd + dm];
    let ah = rs[r + dp];
    let bh = rs[r + nd + dp];
    let abh = rs[r + 2u * nd + dp];
    let bah = rs[r + 3u * nd + dp];
    let t = trig_base(d) + 4u * cp.nt * cp.nk;
    let cm = trig[t + m];
    let sm = trig[t + cp.nt + m];
    let cn = trig[t + n];
    let sn = trig[t + cp.nt + n];
    c[id] = cm * (cn * (ad + ah) + sn * (abh - abd)) + sm * (sn * (bd - bh) + cn * (bah + bad));
}
