// Shell matrices of a batch of designs (docs/model.md §4-6): the GPU twin of
// energy::assemble. f64 throughout; no transcendental function is used
// (Vulkan has none for f64): sin/cos of the normal angle, the basis tables
// and the quadrature weights come tabulated from the CPU.
//
// Two entry points, dispatched one after the other over the same bindings:
//   integrands: one thread per (design, node, dof). Evaluates the 14
//     generalized quantities at k = 0, +1, -1, recovers the k-powers g0, g1,
//     g2 exactly as the CPU does, and stores, per class, the vectors the
//     products need (G) and the density applied to them (CG = wq C G).
//   products: one thread per (design, matrix entry). Sums G_i . CG_j over the
//     nodes and the rows of the class.
//
// Extended columns (per design and node; N = terms):
//   cos class (8 rows): e in [0, 2N): u, w dofs at k^0; [2N, 3N): v at k^1;
//     [3N, 4N): w at k^2.
//   sin class (6 rows): e in [0, 2N): u, w at k^1; [2N, 3N): v at k^0.
// These are exactly the column blocks energy::assemble multiplies.
// Scratch per (design, node): G (50 N values) then CG (50 N): cos column e
// at 8 e, sin column e at 32 N + 6 e.
// Output per design: the cos matrix (4N x 4N) then the sin one (3N x 3N),
// row-major; only entries with power(i) <= power(j) are written (the CPU
// side mirrors the rest), and only the k^0 (u, w) cos block for the
// axisymmetric scope.

struct Params {
    designs: u32,
    nq: u32,
    terms: u32,
    _pad: u32,
}

// Basis functions of one term at one node (BasisTables, xi-derivatives).
struct BasisRow {
    u: f64,
    u_x: f64,
    v: f64,
    v_x: f64,
    w: f64,
    w_x: f64,
    w_xx: f64,
    _pad: f64,
}

struct DesignHead {
    half_length: f64,
    pressure_v2: f64,
    // 0: axisymmetric (k = 0 only), 1: every harmonic
    scope: u32,
    _pad: u32,
}

// One Gauss node of one design: midline, tabulated trig, weight, laminate
// stiffness and prestress (0 when absent: adding zero changes no sum).
struct NodeRow {
    rho: f64,
    sin_phi: f64,
    cos_phi: f64,
    k1: f64,
    dk1: f64,
    // 2 weight L rho
    wq: f64,
    a_ss: f64,
    a_st: f64,
    a_tt: f64,
    a_shear: f64,
    d_ss: f64,
    d_st: f64,
    d_tt: f64,
    d_shear: f64,
    n0_s: f64,
    n0_th: f64,
}

struct Fields {
    u: f64,
    u_s: f64,
    v: f64,
    v_s: f64,
    w: f64,
    w_s: f64,
    w_ss: f64,
}

@group(0) @binding(0) var<uniform> params: Params;
@group(0) @binding(1) var<storage, read> basis: array<BasisRow>;
@group(0) @binding(2) var<storage, read> heads: array<DesignHead>;
@group(0) @binding(3) var<storage, read> nodes: array<NodeRow>;
@group(0) @binding(4) var<storage, read_write> scratch: array<f64>;
@group(0) @binding(5) var<storage, read_write> outm: array<f64>;

const WG: u32 = 64u;

fn linear_id(gid: vec3<u32>, nwg: vec3<u32>) -> u32 {
    return gid.x + gid.y * nwg.x * WG;
}

// Generalized quantities of harmonic k (energy::generalized with
// kinematics::strains, operation for operation). Order: eps_s, eps_th,
// kap_s, kap_th, psi_s, u, w, w_s | gam, kap_sth2, psi_th, omega, v, w_th.
fn generalized(k: f64, g: NodeRow, f: Fields) -> array<f64, 14> {
    let sp = g.sin_phi;
    let cp = g.cos_phi;
    let r = g.rho;
    let k2 = cp / r;
    let eps_s = f.u_s + f.w * g.k1;
    let eps_th = (k * f.v - f.u * sp + f.w * cp) / r;
    let gam = -k * f.u / r + f.v_s + f.v * sp / r;
    let psi_s = -f.w_s + f.u * g.k1;
    let psi_th = (k * f.w + f.v * cp) / r;
    let omega = 0.5lf * (f.v_s - f.v * sp / r + k * f.u / r);
    let kap_s = -f.w_ss + f.u_s * g.k1 + f.u * g.dk1;
    let kap_th = (k * psi_th - psi_s * sp) / r;
    let dpsi_th = (k * f.w_s + f.v_s * cp - f.v * sp * g.k1) / r + psi_th * sp / r;
    let kap_sth2 = dpsi_th + psi_th * sp / r - k * psi_s / r + (k2 - g.k1) * omega;
    return array<f64, 14>(
        eps_s, eps_th, kap_s, kap_th, psi_s, f.u, f.w, f.w_s,
        gam, kap_sth2, psi_th, omega, f.v, -k * f.w / g.rho,
    );
}

// wq C g over the cos rows (energy::density, accumulated in its entry order).
fn density_cos(g: NodeRow, p: f64, x: array<f64, 14>) -> array<f64, 8> {
    let wq = g.wq;
    let ns = g.n0_s;
    let nt = g.n0_th;
    let k2 = g.cos_phi / g.rho;
    var c: array<f64, 8>;
    c[0] = wq * g.a_ss * x[0] + wq * g.a_st * x[1] + wq * ns * x[0];
    c[1] = wq * g.a_st * x[0] + wq * g.a_tt * x[1] + wq * nt * x[1];
    c[2] = wq * g.d_ss * x[2] + wq * g.d_st * x[3];
    c[3] = wq * g.d_st * x[2] + wq * g.d_tt * x[3];
    c[4] = wq * ns * x[4];
    c[5] = wq * (-p * g.k1) * x[5] + wq * p * x[7];
    c[6] = wq * (-p * (g.k1 + k2)) * x[6];
    c[7] = wq * p * x[5];
    return c;
}

// wq C g over the sin rows.
fn density_sin(g: NodeRow, p: f64, x: array<f64, 14>) -> array<f64, 6> {
    let wq = g.wq;
    let ns = g.n0_s;
    let nt = g.n0_th;
    let k2 = g.cos_phi / g.rho;
    var c: array<f64, 6>;
    c[0] = wq * g.a_shear * x[8] + wq * (0.25lf * (ns + nt)) * x[8] + wq * (0.5lf * (ns - nt)) * x[11];
    c[1] = wq * g.d_shear * x[9];
    c[2] = wq * nt * x[10];
    c[3] = wq * (ns + nt) * x[11] + wq * (0.5lf * (ns - nt)) * x[8];
    c[4] = wq * (-p * k2) * x[12] + wq * p * x[13];
    c[5] = wq * p * x[12];
    return c;
}

fn store_cos(base: u32, half: u32, col: u32, g: NodeRow, p: f64, xv: array<f64, 14>) {
    var x = xv;
    var c = density_cos(g, p, xv);
    for (var r = 0u; r < 8u; r++) {
        scratch[base + col * 8u + r] = x[r];
        scratch[base + half + col * 8u + r] = c[r];
    }
}

fn store_sin(base: u32, half: u32, col: u32, g: NodeRow, p: f64, xv: array<f64, 14>) {
    var x = xv;
    var c = density_sin(g, p, xv);
    let off = 32u * params.terms + col * 6u;
    for (var r = 0u; r < 6u; r++) {
        scratch[base + off + r] = x[8u + r];
        scratch[base + half + off + r] = c[r];
    }
}

@compute @workgroup_size(64)
fn integrands(@builtin(global_invocation_id) gid: vec3<u32>, @builtin(num_workgroups) nwg: vec3<u32>) {
    let n = params.terms;
    let nq = params.nq;
    let nd = 3u * n;
    let id = linear_id(gid, nwg);
    if id >= params.designs * nq * nd {
        return;
    }
    let d = id / (nq * nd);
    let q = (id / nd) % nq;
    let j = id % nd;
    let head = heads[d];
    let all = head.scope != 0u;
    if !all && j >= 2u * n {
        return;
    }
    let node = nodes[d * nq + q];
    let b = basis[q * n + j % n];
    let grp = j / n;
    let l = head.half_length;
    var f = Fields(0.0lf, 0.0lf, 0.0lf, 0.0lf, 0.0lf, 0.0lf, 0.0lf);
    if grp == 0u {
        f.u = b.u;
        f.u_s = b.u_x / l;
    } else if grp == 1u {
        f.w = b.w;
        f.w_s = b.w_x / l;
        f.w_ss = b.w_xx / (l * l);
    } else {
        f.v = b.v;
        f.v_s = b.v_x / l;
    }
    let p = head.pressure_v2;
    let half = 50u * n;
    let base = (d * nq + q) * 2u * half;
    let g0 = generalized(0.0lf, node, f);
    if !all {
        store_cos(base, half, j, node, p, g0);
        return;
    }
    var gp = generalized(1.0lf, node, f);
    var gm = generalized(-1.0lf, node, f);
    var g0v = g0;
    // g(k) = g0 + k g1 + k^2 g2, recovered exactly from k = 0, +-1
    var g1: array<f64, 14>;
    var g2: array<f64, 14>;
    for (var i = 0u; i < 14u; i++) {
        g1[i] = 0.5lf * (gp[i] - gm[i]);
        g2[i] = 0.5lf * (gp[i] + gm[i]) - g0v[i];
    }
    if grp == 2u {
        store_cos(base, half, j, node, p, g1);
        store_sin(base, half, j, node, p, g0);
    } else {
        store_cos(base, half, j, node, p, g0);
        store_sin(base, half, j, node, p, g1);
        if grp == 1u {
            store_cos(base, half, 3u * n + (j - n), node, p, g2);
        }
    }
}

// Power of k of an extended column.
fn power_cos(e: u32, n: u32) -> u32 {
    return select(select(2u, 1u, e < 3u * n), 0u, e < 2u * n);
}

fn power_sin(e: u32, n: u32) -> u32 {
    return select(0u, 1u, e < 2u * n);
}

@compute @workgroup_size(64)
fn products(@builtin(global_invocation_id) gid: vec3<u32>, @builtin(num_workgroups) nwg: vec3<u32>) {
    let n = params.terms;
    let nq = params.nq;
    let per = 25u * n * n;
    let id = linear_id(gid, nwg);
    if id >= params.designs * per {
        return;
    }
    let d = id / per;
    let e = id % per;
    let all = heads[d].scope != 0u;
    let half = 50u * n;
    var acc = 0.0lf;
    if e < 16u * n * n {
        let i = e / (4u * n);
        let j = e % (4u * n);
        if power_cos(i, n) > power_cos(j, n) || (!all && (i >= 2u * n || j >= 2u * n)) {
            return;
        }
        for (var q = 0u; q < nq; q++) {
            let base = (d * nq + q) * 2u * half;
            for (var r = 0u; r < 8u; r++) {
                acc += scratch[base + i * 8u + r] * scratch[base + half + j * 8u + r];
            }
        }
    } else {
        if !all {
            return;
        }
        let s = e - 16u * n * n;
        let i = s / (3u * n);
        let j = s % (3u * n);
        if power_sin(i, n) > power_sin(j, n) {
            return;
        }
        let off = 32u * n;
        for (var q = 0u; q < nq; q++) {
            let base = (d * nq + q) * 2u * half + off;
            for (var r = 0u; r < 6u; r++) {
                acc += scratch[base + i * 6u + r] * scratch[base + half + j * 6u + r];
            }
        }
    }
    outm[d * per + e] = acc;
}
