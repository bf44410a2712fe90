// Unilateral contact of the tread with the plane on each design's first
// grid (docs/model.md §8.4), over the cell compliance C that compliance.wgsl
// left on the device: the GPU twin of contact::active_set. The active set A
// (the cells in compression) is iterated to consistency:
//   A = {p : hx_p > 0}; then, until A repeats:
//     solve (K_t^-1 + C)_AA F_A = hx_A (dense Cholesky, the rows of A in
//     cell order), F = 0 off A; A' = {p : hx_p - (C F)_p > 0};
// and at the set that settled, dF/dH = sum (K_t^-1 + C)_AA^-1 1.
//
// One dispatch is one iteration of every design not yet settled (one
// workgroup each); the host records a bounded number of them, and a design
// still unsettled after the last is finished on the CPU. So no invocation
// loops for long: Mesa's llvmpipe silently ends every loop of an invocation
// after 65,535 iterations in all, and a whole solve in one dispatch passed
// that at about 100 active cells. The serial steps are spread over the
// workgroup too (the diagonal's sum a tree, the substitutions a column at a
// time).
//
// Storage per design d (np cells): c: np x np (symmetric) at d np^2;
// kin: hx (np) then 1/k (np) at 2 d np; a: the factor's scratch, m x m
// row-major at d np^2; vecs: F, C F, and the two solves' vectors (hx_A,
// ones), np each, at 4 d np; idx: the active cells' list (np) and the
// membership flags (np) at 2 d np; res: iterations, state (0 settled,
// 1 iterating, 2 a pivot not > 0; 0 iterations: not started), dF/dH and a
// pad, at 4 d (cleared by the host before the first pass).

struct KParams {
    designs: u32,
    // cells per design
    np: u32,
    pad0: u32,
    pad1: u32,
}

@group(0) @binding(0) var<uniform> kp: KParams;
@group(0) @binding(1) var<storage, read> c: array<f64>;
@group(0) @binding(2) var<storage, read> kin: array<f64>;
@group(0) @binding(3) var<storage, read_write> a: array<f64>;
@group(0) @binding(4) var<storage, read_write> vecs: array<f64>;
@group(0) @binding(5) var<storage, read_write> idx: array<u32>;
@group(0) @binding(6) var<storage, read_write> res: array<f64>;

const WG: u32 = 64u;

var<workgroup> wg_m: u32;
var<workgroup> wg_go: u32;
var<workgroup> wg_changes: atomic<u32>;
var<workgroup> wg_settled: u32;
var<workgroup> wg_bad: u32;
var<workgroup> wg_sum: array<f64, 64>;

@compute @workgroup_size(64)
fn contact(@builtin(workgroup_id) wid: vec3<u32>, @builtin(num_workgroups) nwg: vec3<u32>, @builtin(local_invocation_index) lid: u32) {
    let d = wid.x + wid.y * nwg.x;
    if d >= kp.designs {
        return;
    }
    let np = kp.np;
    let hx = 2u * d * np;
    let inv_k = hx + np;
    let list = 2u * d * np;
    let member = list + np;
    let f = 4u * d * np;
    let cf = f + np;
    let v = f + 2u * np;
    let w = f + 3u * np;
    let cb = d * np * np;
    let r0 = 4u * d;
    // a design that settled (or failed) in an earlier pass is done
    if lid == 0u {
        wg_go = select(0u, 1u, res[r0] == 0.0lf || res[r0 + 1u] == 1.0lf);
        wg_bad = 0u;
    }
    if workgroupUniformLoad(&wg_go) == 0u {
        return;
    }
    if res[r0] == 0.0lf {
        for (var p = lid; p < np; p += WG) {
            idx[member + p] = select(0u, 1u, kin[hx + p] > 0.0lf);
        }
    }
    storageBarrier();
    let it = u32(res[r0]) + 1u;
    // the active list, in cell order
    if lid == 0u {
        var m = 0u;
        for (var p = 0u; p < np; p++) {
            if idx[member + p] == 1u {
                idx[list + m] = p;
                m++;
            }
        }
        wg_m = m;
        atomicStore(&wg_changes, 0u);
    }
    storageBarrier();
    let m = workgroupUniformLoad(&wg_m);
    // (K_t^-1 + C)_AA, its lower triangle, and the two right-hand sides
    for (var e = lid; e < m * m; e += WG) {
        let r = e / m;
        let q = e % m;
        if q <= r {
            let pr = idx[list + r];
            var x = c[cb + idx[list + q] * np + pr];
            if q == r {
                x += kin[inv_k + pr];
            }
            a[cb + r * m + q] = x;
        }
    }
    for (var r = lid; r < m; r += WG) {
        vecs[v + r] = kin[hx + idx[list + r]];
        vecs[w + r] = 1.0lf;
    }
    storageBarrier();
    // left-looking Cholesky, a column at a time; the diagonal's sum a tree
    for (var j = 0u; j < m; j++) {
        let rj = cb + j * m;
        var part = 0.0lf;
        for (var q = lid; q < j; q += WG) {
            part += a[rj + q] * a[rj + q];
        }
        wg_sum[lid] = part;
        workgroupBarrier();
        for (var s = WG / 2u; s > 0u; s >>= 1u) {
            if lid < s {
                wg_sum[lid] += wg_sum[lid + s];
            }
            workgroupBarrier();
        }
        if lid == 0u {
            var dj = a[rj + j] - wg_sum[0];
            if !(dj > 0.0lf) {
                wg_bad = 1u;
                dj = 1.0lf;
            }
            a[rj + j] = sqrt(dj);
        }
        storageBarrier();
        let inv = 1.0lf / a[rj + j];
        for (var i = j + 1u + lid; i < m; i += WG) {
            let ri = cb + i * m;
            var s = a[ri + j];
            for (var q = 0u; q < j; q++) {
                s -= a[ri + q] * a[rj + q];
            }
            a[ri + j] = s * inv;
        }
        storageBarrier();
    }
    // L y = b, then L^T x = y, a column at a time, both right-hand sides
    for (var j = 0u; j < m; j++) {
        let lj = a[cb + j * m + j];
        let yv = vecs[v + j] / lj;
        let yw = vecs[w + j] / lj;
        storageBarrier();
        if lid == 0u {
            vecs[v + j] = yv;
            vecs[w + j] = yw;
        }
        for (var i = j + 1u + lid; i < m; i += WG) {
            let l = a[cb + i * m + j];
            vecs[v + i] -= l * yv;
            vecs[w + i] -= l * yw;
        }
        storageBarrier();
    }
    for (var jj = 0u; jj < m; jj++) {
        let j = m - 1u - jj;
        let lj = a[cb + j * m + j];
        let xv = vecs[v + j] / lj;
        let xw = vecs[w + j] / lj;
        storageBarrier();
        if lid == 0u {
            vecs[v + j] = xv;
            vecs[w + j] = xw;
        }
        for (var i = lid; i < j; i += WG) {
            let l = a[cb + j * m + i];
            vecs[v + i] -= l * xv;
            vecs[w + i] -= l * xw;
        }
        storageBarrier();
    }
    // F on every cell, then C F and the next set
    for (var p = lid; p < np; p += WG) {
        vecs[f + p] = 0.0lf;
    }
    storageBarrier();
    for (var r = lid; r < m; r += WG) {
        vecs[f + idx[list + r]] = vecs[v + r];
    }
    storageBarrier();
    for (var p = lid; p < np; p += WG) {
        var s = 0.0lf;
        for (var r = 0u; r < m; r++) {
            let q = idx[list + r];
            s += c[cb + q * np + p] * vecs[f + q];
        }
        vecs[cf + p] = s;
        let next = select(0u, 1u, kin[hx + p] - s > 0.0lf);
        if next != idx[member + p] {
            atomicAdd(&wg_changes, 1u);
        }
    }
    storageBarrier();
    workgroupBarrier();
    // an empty set ends the iterations as it is, as on the CPU
    if lid == 0u {
        wg_settled = select(0u, 1u, atomicLoad(&wg_changes) == 0u || m == 0u);
    }
    let settled = workgroupUniformLoad(&wg_settled);
    let bad = workgroupUniformLoad(&wg_bad);
    if settled == 0u && bad == 0u {
        for (var p = lid; p < np; p += WG) {
            idx[member + p] = select(0u, 1u, kin[hx + p] - vecs[cf + p] > 0.0lf);
        }
    }
    if lid == 0u {
        var stiffness = 0.0lf;
        if settled == 1u && bad == 0u {
            for (var r = 0u; r < m; r++) {
                stiffness += vecs[w + r];
            }
        }
        res[r0] = f64(it);
        res[r0 + 1u] = select(select(1.0lf, 0.0lf, settled == 1u), 2.0lf, bad == 1u);
        res[r0 + 2u] = stiffness;
        res[r0 + 3u] = 0.0lf;
    }
}
