// The harmonic blocks of a batch of designs, factored where they were
// assembled (docs/model.md §8.3): the GPU twin of Compliance::new. It reads
// the product matrices assemble.wgsl left in its output buffer, so the
// stage-2 matrices never cross the bus; what comes back is what the
// compliance keeps: the factors L_k, z_k = L_k^-1 [alpha beta] and the
// s-blocks S_k = z_k^T z_k.
//
// Four entry points, dispatched in order over the same bindings:
//   blocks:  one thread per (design, harmonic, packed entry): K_0 = 2 pi P0
//            on the (u, w) dofs, K_k = pi sum_a k^a P_a for k >= 1, summed
//            straight from the products (the CPU's scatter, per entry).
//   factor:  one workgroup per (design, harmonic): left-looking Cholesky in
//            place, a column at a time, the rows below the diagonal shared
//            among the threads; a pivot that is not > 0 (NaN included) sets
//            the block's flag and goes on with 1, as the CPU's lanes do.
//   forward: one thread per (design, harmonic, load column): z = L^-1 b.
//   dots:    one thread per (design, harmonic, column pair): S = z^T z.
//
// Storage per (design, harmonic) slot h = d * nk + k, nd = 3N (2N for k = 0):
//   blk: packed lower triangle by rows, entry (i, j) at h * tri(3N) + tri(i) + j
//        (k = 0: rows < 2N, the rest 0);
//   z:   3N x 2ms column-major at h * 6 N ms (k = 0: rows < 2N, columns < ms,
//        the rest 0);
//   sb:  2ms x 2ms row-major at h * 4 ms^2 (k = 0: the alpha-alpha block);
//   bad: one flag per slot.
// load: per design 3N x 2ms column-major, the [alpha beta] of the stations.

struct FParams {
    designs: u32,
    terms: u32,
    // harmonics + 1
    nk: u32,
    // s-stations
    ms: u32,
}

@group(0) @binding(0) var<uniform> fp: FParams;
@group(0) @binding(1) var<storage, read> prod: array<f64>;
@group(0) @binding(2) var<storage, read> load: array<f64>;
@group(0) @binding(3) var<storage, read_write> blk: array<f64>;
@group(0) @binding(4) var<storage, read_write> z: array<f64>;
@group(0) @binding(5) var<storage, read_write> sb: array<f64>;
@group(0) @binding(6) var<storage, read_write> bad: array<u32>;

const WG: u32 = 64u;
const PI: f64 = 3.141592653589793lf;

fn linear_id(gid: vec3<u32>, nwg: vec3<u32>) -> u32 {
    return gid.x + gid.y * nwg.x * WG;
}

fn tri(i: u32) -> u32 {
    return i * (i + 1u) / 2u;
}

// The product entry of class cos (4N x 4N at 0) or sin (3N x 3N at 16 N^2)
// between extended columns ei (power a) and ej (power b): assemble.wgsl
// writes only the entries whose row power is not above the column's.
fn product(d: u32, cos: bool, ei: u32, a: u32, ej: u32, b: u32) -> f64 {
    let n = fp.terms;
    let base = d * 25u * n * n + select(16u * n * n, 0u, cos);
    let width = select(3u * n, 4u * n, cos);
    if a <= b {
        return prod[base + ei * width + ej];
    }
    return prod[base + ej * width + ei];
}

// The extended columns of dof r in a class, with their powers of k: at most
// two (a w dof of the cos class has k^0 and k^2). Returns the count.
fn extended(cos: bool, r: u32, e: ptr<function, array<u32, 2>>, p: ptr<function, array<u32, 2>>) -> u32 {
    let n = fp.terms;
    let group = r / n;
    if cos {
        if group == 2u {
            (*e)[0] = r;
            (*p)[0] = 1u;
            return 1u;
        }
        (*e)[0] = r;
        (*p)[0] = 0u;
        if group == 1u {
            (*e)[1] = 2u * n + r;
            (*p)[1] = 2u;
            return 2u;
        }
        return 1u;
    }
    (*e)[0] = r;
    (*p)[0] = select(1u, 0u, group == 2u);
    return 1u;
}

fn k_power(k: f64, a: u32) -> f64 {
    var f = 1.0lf;
    for (var i = 0u; i < a; i++) {
        f *= k;
    }
    return f;
}

@compute @workgroup_size(64)
fn blocks(@builtin(global_invocation_id) gid: vec3<u32>, @builtin(num_workgroups) nwg: vec3<u32>) {
    let n = fp.terms;
    let per = tri(3u * n);
    let id = linear_id(gid, nwg);
    if id >= fp.designs * fp.nk * per {
        return;
    }
    let h = id / per;
    let e = id % per;
    let d = h / fp.nk;
    let k = h % fp.nk;
    // entry e -> (r, c), c <= r: the row from a float guess, then exact
    var r = u32((sqrt(f32(8u * e + 1u)) - 1.0) / 2.0);
    while tri(r + 1u) <= e {
        r++;
    }
    while tri(r) > e {
        r--;
    }
    let c = e - tri(r);
    if k == 0u {
        // the v rows are not part of the k = 0 block: zeros, never stale
        var v = 0.0lf;
        if r < 2u * n {
            v = 2.0lf * PI * product(d, true, r, 0u, c, 0u);
        }
        blk[h * per + e] = v;
        return;
    }
    let kf = f64(k);
    var acc = 0.0lf;
    for (var cl = 0u; cl < 2u; cl++) {
        let cos = cl == 0u;
        var er: array<u32, 2>;
        var pr: array<u32, 2>;
        var ec: array<u32, 2>;
        var pc: array<u32, 2>;
        let nr = extended(cos, r, &er, &pr);
        let nc = extended(cos, c, &ec, &pc);
        for (var i = 0u; i < nr; i++) {
            for (var j = 0u; j < nc; j++) {
                acc += k_power(kf, pr[i] + pc[j]) * product(d, cos, er[i], pr[i], ec[j], pc[j]);
            }
        }
    }
    blk[h * per + e] = PI * acc;
}

@compute @workgroup_size(64)
fn factor(@builtin(workgroup_id) wid: vec3<u32>, @builtin(num_workgroups) nwg: vec3<u32>, @builtin(local_invocation_index) lid: u32) {
    // one workgroup per slot: every branch below is uniform in it
    let h = wid.x + wid.y * nwg.x;
    if h >= fp.designs * fp.nk {
        return;
    }
    let n = fp.terms;
    let nd = select(3u * n, 2u * n, h % fp.nk == 0u);
    let base = h * tri(3u * n);
    if lid == 0u {
        bad[h] = 0u;
    }
    for (var j = 0u; j < nd; j++) {
        let rj = base + tri(j);
        if lid == 0u {
            var dj = blk[rj + j];
            for (var p = 0u; p < j; p++) {
                dj -= blk[rj + p] * blk[rj + p];
            }
            if !(dj > 0.0lf) {
                bad[h] = 1u;
                dj = 1.0lf;
            }
            blk[rj + j] = sqrt(dj);
        }
        storageBarrier();
        let inv = 1.0lf / blk[rj + j];
        for (var i = j + 1u + lid; i < nd; i += WG) {
            let ri = base + tri(i);
            var s = blk[ri + j];
            for (var p = 0u; p < j; p++) {
                s -= blk[ri + p] * blk[rj + p];
            }
            blk[ri + j] = s * inv;
        }
        storageBarrier();
    }
}

@compute @workgroup_size(64)
fn forward(@builtin(global_invocation_id) gid: vec3<u32>, @builtin(num_workgroups) nwg: vec3<u32>) {
    let n = fp.terms;
    let cols = 2u * fp.ms;
    let id = linear_id(gid, nwg);
    if id >= fp.designs * fp.nk * cols {
        return;
    }
    let h = id / cols;
    let c = id % cols;
    let d = h / fp.nk;
    let k0 = h % fp.nk == 0u;
    let zc = (h * cols + c) * 3u * n;
    // k = 0 has no beta columns and no v rows: zeros there, never stale
    var nd = 3u * n;
    if k0 {
        nd = select(0u, 2u * n, c < fp.ms);
    }
    for (var i = nd; i < 3u * n; i++) {
        z[zc + i] = 0.0lf;
    }
    let base = h * tri(3u * n);
    let bc = (d * cols + c) * 3u * n;
    for (var i = 0u; i < nd; i++) {
        let ri = base + tri(i);
        var s = load[bc + i];
        for (var p = 0u; p < i; p++) {
            s -= blk[ri + p] * z[zc + p];
        }
        z[zc + i] = s / blk[ri + i];
    }
}

@compute @workgroup_size(64)
fn dots(@builtin(global_invocation_id) gid: vec3<u32>, @builtin(num_workgroups) nwg: vec3<u32>) {
    let n = fp.terms;
    let cols = 2u * fp.ms;
    let id = linear_id(gid, nwg);
    if id >= fp.designs * fp.nk * cols * cols {
        return;
    }
    let h = id / (cols * cols);
    let e = id % (cols * cols);
    let c1 = e / cols;
    let c2 = e % cols;
    let k0 = h % fp.nk == 0u;
    var acc = 0.0lf;
    if !k0 || (c1 < fp.ms && c2 < fp.ms) {
        let nd = select(3u * n, 2u * n, k0);
        let z1 = (h * cols + c1) * 3u * n;
        let z2 = (h * cols + c2) * 3u * n;
        for (var r = 0u; r < nd; r++) {
            acc += z[z1 + r] * z[z2 + r];
        }
    }
    sb[h * cols * cols + e] = acc;
}
