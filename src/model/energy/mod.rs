//! Shell energy (docs/model.md §6.1-6.3) as harmonic stiffness blocks: the one
//! assembly seam of the solver.
//!
//! Inputs: the design-independent [`BasisTables`] and the per-design
//! [`NodeTable`] (midline and laminate at the Gauss nodes, plus the prestress
//! of stage 1). Output: [`HarmonicMatrices`], from which the block of any
//! harmonic k is `pi * sum_j k^j P_j` (k >= 1) or `2 pi P0_cos` (k = 0). The
//! strain amplitudes are polynomials of degree <= 2 in k (A4), so the nine
//! k-independent products `B_a^T C B_b` fold into five matrices `P_{a+b}`.
//! A batched (GPU) backend replaces [`assemble`] with the same inputs and
//! outputs.

use crate::model::basis::BasisTables;
use crate::model::geometry::MidlinePoint;
use crate::model::kinematics::{self, Fields};
use crate::model::laminate::Laminate;
use crate::numeric::solve::lanes::{self, LANES, Lane};
use crate::numeric::solve::{col, col_mut};
use faer::linalg::matmul::matmul;
use faer::{Accum, Mat, MatRef, Par};

/// Generalized quantities whose quadratic form is the energy density.
/// Indices 0..COS multiply cos(k theta), COS..NQ multiply sin(k theta).
pub(crate) const NQ: usize = 14;
const COS: usize = 8;
mod q {
    // cos class
    pub(crate) const EPS_S: usize = 0;
    pub(crate) const EPS_TH: usize = 1;
    pub(crate) const KAP_S: usize = 2;
    pub(crate) const KAP_TH: usize = 3;
    pub(crate) const PSI_S: usize = 4;
    pub const U: usize = 5;
    pub const W: usize = 6;
    pub(crate) const W_S: usize = 7;
    // sin class
    pub(crate) const GAM: usize = 8;
    pub(crate) const KAP_STH2: usize = 9;
    pub(crate) const PSI_TH: usize = 10;
    pub(crate) const OMEGA: usize = 11;
    pub const V: usize = 12;
    /// w_theta / rho
    pub(crate) const W_TH: usize = 13;
}

/// Per-design tables at the Gauss nodes of the half meridian.
#[derive(Clone, Debug)]
pub struct NodeTable {
    pub half_length: f64,
    pub points: Vec<MidlinePoint>,
    pub laminates: Vec<Laminate>,
}

/// Which energy terms enter the matrices.
#[derive(Clone, Copy, Debug)]
pub struct EnergyTerms<'a> {
    /// Membrane forces (N0_s, N0_th) of the inflated state at each node:
    /// the initial-stress energy U_sigma (A5.2).
    pub prestress: Option<&'a [[f64; 2]]>,
    /// Pressure of the second-order pressure work -p V2 (A5.3); 0 for none.
    pub pressure_v2: f64,
}

/// The harmonic blocks in k-polynomial form; dofs ordered u_1..u_N,
/// w_1..w_N, v_1..v_N (so that the k = 0 block, which has no v, is the
/// leading 2N x 2N corner).
#[derive(Clone, Debug)]
pub struct HarmonicMatrices {
    pub terms: usize,
    /// Cos-class part of P0: the k = 0 block is `2 pi` times its (u, w) rows.
    pub p0_cos: Mat<f64>,
    /// P_j, j = 0..=4 (both classes).
    pub p: [Mat<f64>; 5],
}

impl HarmonicMatrices {
    /// Stiffness block of harmonic k >= 1 (3N x 3N): `pi sum_j k^j P_j`,
    /// one pass down each column.
    pub fn block(&self, k: usize) -> Mat<f64> {
        assert!(k >= 1, "use block0 for k = 0");
        let f = k_powers(k);
        let (n, nd) = (self.terms, self.p[0].nrows());
        let powers = block_powers;
        let mut out = Mat::<f64>::zeros(nd, nd);
        for j in 0..nd {
            let o = col_mut(&mut out, j);
            for gr in 0..3 {
                let rows = gr * n..(gr + 1) * n;
                let src = |a: usize| &col(&self.p[a], j)[rows.clone()];
                let dst = &mut o[rows.clone()];
                // one pass per block, its two or three powers together
                match *powers(gr, j / n) {
                    [a] => dst.iter_mut().zip(src(a)).for_each(|(v, &x)| *v = f[a] * x),
                    [a, b] => {
                        let (fa, fb) = (f[a], f[b]);
                        for ((v, &x), &y) in dst.iter_mut().zip(src(a)).zip(src(b)) {
                            *v = fa * x + fb * y;
                        }
                    }
                    [a, b, c] => {
                        let (fa, fb, fc) = (f[a], f[b], f[c]);
                        for (((v, &x), &y), &z) in
                            dst.iter_mut().zip(src(a)).zip(src(b)).zip(src(c))
                        {
                            *v = fa * x + fb * y + fc * z;
                        }
                    }
                    _ => unreachable!("one to three powers per block"),
                }
            }
        }
        out
    }

    /// The lower triangles of the blocks of harmonics `ks` (k >= 1, at
    /// most [`lanes::LANES`]), packed for [`lanes::cholesky`] (lane l holds
    /// k = ks[l]; lanes past the end hold the identity). Each entry is
    /// [`Self::block`]'s, to the bit.
    pub(crate) fn block_lanes(&self, ks: &[usize]) -> Vec<Lane> {
        assert!(ks.len() <= LANES && ks.iter().all(|&k| k >= 1));
        // the powers pi k^a of each lane, a = 0..=4
        let per_lane: Vec<[f64; 5]> = ks.iter().map(|&k| k_powers(k)).collect();
        let f: [Lane; 5] =
            std::array::from_fn(|a| std::array::from_fn(|l| per_lane.get(l).map_or(0.0, |p| p[a])));
        let (n, nd) = (self.terms, self.p[0].nrows());
        // every entry of the lower triangle is written below
        let mut out = lanes::take(lanes::tri(nd));
        for j in 0..nd {
            let p: [&[f64]; 5] = std::array::from_fn(|a| col(&self.p[a], j));
            // the lower triangle's rows of column j, one dof group at a time
            for gr in j / n..3 {
                let rows = (gr * n).max(j)..(gr + 1) * n;
                let powers = block_powers(gr, j / n);
                let (mut fs, mut src) = ([[0.0; LANES]; 3], [&[][..]; 3]);
                for (t, &a) in powers.iter().enumerate() {
                    (fs[t], src[t]) = (f[a], p[a]);
                }
                let m = powers.len();
                lanes::set_column(&mut out, j, rows, &fs[..m], &src[..m]);
            }
            out[lanes::tri(j) + j][ks.len()..].fill(1.0);
        }
        out
    }

    /// The k = 0 block over (u, w) dofs (2N x 2N).
    pub fn block0(&self) -> Mat<f64> {
        let n = self.terms;
        self.p0_cos.submatrix(0, 0, 2 * n, 2 * n) * faer::Scale(2.0 * std::f64::consts::PI)
    }
}

/// `pi k^a`, a = 0..=4: the factors of `P_a` in the block of harmonic k.
fn k_powers(k: usize) -> [f64; 5] {
    let (pi, kf) = (std::f64::consts::PI, k as f64);
    [pi, pi * kf, pi * kf * kf, pi * kf.powi(3), pi * kf.powi(4)]
}

/// The powers of k present in the block of dof groups (row, column) (U, W,
/// V = 0, 1, 2) of a harmonic block: the products of `assemble_in` fill no
/// others (A3 with the parities of A4), so the rest are exact zeros.
fn block_powers(gr: usize, gc: usize) -> &'static [usize] {
    match (gr.max(gc), gr.min(gc)) {
        (1, 1) => &[0, 2, 4],
        (2, 0) => &[1],
        (2, 1) => &[1, 3],
        _ => &[0, 2],
    }
}

/// Dof groups in order: u, w, v (each N terms).
pub const U: usize = 0;
pub const W: usize = 1;
pub const V: usize = 2;

/// Basis fields of dof j (0..3N) at node qn, derivatives in s.
pub(crate) fn dof_fields(b: &BasisTables, qn: usize, j: usize, l: f64) -> Fields {
    let n = b.terms;
    let (grp, m) = (j / n, j % n);
    let i = qn * n + m;
    match grp {
        U => Fields {
            u: b.u[i],
            u_s: b.u_x[i] / l,
            ..Fields::default()
        },
        W => Fields {
            w: b.w[i],
            w_s: b.w_x[i] / l,
            w_ss: b.w_xx[i] / (l * l),
            ..Fields::default()
        },
        _ => Fields {
            v: b.v[i],
            v_s: b.v_x[i] / l,
            ..Fields::default()
        },
    }
}

/// The generalized quantities of harmonic k for given fields (the tests'
/// direct form of [`generalized_with`]).
#[cfg(test)]
fn generalized(k: f64, g: &MidlinePoint, f: &Fields) -> [f64; NQ] {
    generalized_with(k, g, g.phi.sin_cos(), f)
}

/// The generalized quantities of harmonic k for given fields, with
/// `(sin(phi), cos(phi))` of the point given
/// ([`kinematics::strains_with`]).
pub(crate) fn generalized_with(k: f64, g: &MidlinePoint, sc: (f64, f64), f: &Fields) -> [f64; NQ] {
    let s = kinematics::strains_with(k, g, sc, f);
    let mut out = [0.0; NQ];
    out[q::EPS_S] = s.eps_s;
    out[q::EPS_TH] = s.eps_th;
    out[q::KAP_S] = s.kap_s;
    out[q::KAP_TH] = s.kap_th;
    out[q::PSI_S] = s.psi_s;
    out[q::U] = f.u;
    out[q::W] = f.w;
    out[q::W_S] = f.w_s;
    out[q::GAM] = s.gam;
    out[q::KAP_STH2] = s.kap_sth2;
    out[q::PSI_TH] = s.psi_th;
    out[q::OMEGA] = s.omega;
    out[q::V] = f.v;
    out[q::W_TH] = -k * f.w / g.rho;
    out
}

/// Nonzero entries `(i, j, C_ij)` of an energy density matrix.
#[cfg(test)]
type Density = Vec<(usize, usize, f64)>;

/// The energy density matrix C at a node (density = 1/2 g^T C g), as its
/// nonzero entries (i, j, C_ij), both triangles: the term-by-term form of
/// A5.1-A5.3, against which the test checks the assembly's closed form
/// ([`NodeDensity`]).
#[cfg(test)]
fn density(lam: &Laminate, g: &MidlinePoint, n0: Option<[f64; 2]>, p: f64) -> Density {
    let mut c: Vec<(usize, usize, f64)> = Vec::with_capacity(32);
    let mut sym = |i: usize, j: usize, v: f64| {
        c.push((i, j, v));
        if i != j {
            c.push((j, i, v));
        }
    };
    // U_e: membrane and bending, orthotropic (A5.1)
    sym(q::EPS_S, q::EPS_S, lam.a.ss);
    sym(q::EPS_S, q::EPS_TH, lam.a.st);
    sym(q::EPS_TH, q::EPS_TH, lam.a.tt);
    sym(q::GAM, q::GAM, lam.a.shear);
    sym(q::KAP_S, q::KAP_S, lam.d.ss);
    sym(q::KAP_S, q::KAP_TH, lam.d.st);
    sym(q::KAP_TH, q::KAP_TH, lam.d.tt);
    sym(q::KAP_STH2, q::KAP_STH2, lam.d.shear);
    // U_sigma: the full initial-stress form (A5.2)
    if let Some([ns, nt]) = n0 {
        sym(q::EPS_S, q::EPS_S, ns);
        sym(q::PSI_S, q::PSI_S, ns);
        sym(q::EPS_TH, q::EPS_TH, nt);
        sym(q::PSI_TH, q::PSI_TH, nt);
        sym(q::GAM, q::GAM, 0.25 * (ns + nt));
        sym(q::OMEGA, q::OMEGA, ns + nt);
        sym(q::GAM, q::OMEGA, 0.5 * (ns - nt));
    }
    // -p V2: second-order pressure work (A5.3)
    if p != 0.0 {
        sym(q::W, q::W, -p * (g.k1 + g.k2()));
        sym(q::U, q::U, -p * g.k1);
        sym(q::V, q::V, -p * g.k2());
        sym(q::U, q::W_S, p);
        sym(q::V, q::W_TH, p);
    }
    c
}

/// The same density matrix as [`density`] in closed form, weight folded in:
/// C couples only small groups of quantities (membrane normal, shear and
/// rotation, curvatures, the pressure-work pairs), so `w C g` is a few
/// products in registers; a loop over the entry list paid a store-to-load
/// chain on the accumulator per entry, the largest cost of an assembly.
#[derive(Clone, Copy, Debug)]
struct NodeDensity {
    ss: f64,
    st: f64,
    tt: f64,
    gg: f64,
    go: f64,
    oo: f64,
    kss: f64,
    kst: f64,
    ktt: f64,
    kx: f64,
    psi_s: f64,
    psi_th: f64,
    uu: f64,
    ww: f64,
    vv: f64,
    pw: f64,
}

impl NodeDensity {
    /// `w C` at a node ([`density`]: U_e, U_sigma with prestress `n0`, -p V2).
    fn new(w: f64, lam: &Laminate, g: &MidlinePoint, n0: Option<[f64; 2]>, p: f64) -> Self {
        let [ns, nt] = n0.unwrap_or([0.0, 0.0]);
        let (a, d) = (&lam.a, &lam.d);
        NodeDensity {
            ss: w * (a.ss + ns),
            st: w * a.st,
            tt: w * (a.tt + nt),
            gg: w * (a.shear + 0.25 * (ns + nt)),
            go: w * 0.5 * (ns - nt),
            oo: w * (ns + nt),
            kss: w * d.ss,
            kst: w * d.st,
            ktt: w * d.tt,
            kx: w * d.shear,
            psi_s: w * ns,
            psi_th: w * nt,
            uu: -w * p * g.k1,
            ww: -w * p * (g.k1 + g.k2()),
            vv: -w * p * g.k2(),
            pw: w * p,
        }
    }

    /// `w C g` on the cos-class quantities (`g`, `out`: the COS of them in
    /// order, EPS_S .. W_S).
    #[inline]
    fn apply_cos(&self, g: &[f64], o: &mut [f64]) {
        let (eps_s, eps_th, kap_s, kap_th, psi_s) = (
            g[q::EPS_S],
            g[q::EPS_TH],
            g[q::KAP_S],
            g[q::KAP_TH],
            g[q::PSI_S],
        );
        let (u, w, w_s) = (g[q::U], g[q::W], g[q::W_S]);
        o[q::EPS_S] = self.ss * eps_s + self.st * eps_th;
        o[q::EPS_TH] = self.st * eps_s + self.tt * eps_th;
        o[q::KAP_S] = self.kss * kap_s + self.kst * kap_th;
        o[q::KAP_TH] = self.kst * kap_s + self.ktt * kap_th;
        o[q::PSI_S] = self.psi_s * psi_s;
        o[q::U] = self.uu * u + self.pw * w_s;
        o[q::W] = self.ww * w;
        o[q::W_S] = self.pw * u;
    }

    /// `w C g` on the sin-class quantities (the NQ - COS of them, GAM .. W_TH).
    #[inline]
    fn apply_sin(&self, g: &[f64], o: &mut [f64]) {
        let at = |i: usize| i - COS;
        let (gam, kx, psi_th, omega) = (
            g[at(q::GAM)],
            g[at(q::KAP_STH2)],
            g[at(q::PSI_TH)],
            g[at(q::OMEGA)],
        );
        let (v, w_th) = (g[at(q::V)], g[at(q::W_TH)]);
        o[at(q::GAM)] = self.gg * gam + self.go * omega;
        o[at(q::KAP_STH2)] = self.kx * kx;
        o[at(q::PSI_TH)] = self.psi_th * psi_th;
        o[at(q::OMEGA)] = self.go * gam + self.oo * omega;
        o[at(q::V)] = self.vv * v + self.pw * w_th;
        o[at(q::W_TH)] = self.pw * v;
    }
}

/// Which harmonics the matrices are needed for.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Scope {
    /// k = 0 only (inflation): just the cos class at k^0.
    Axisymmetric,
    /// Every harmonic.
    All,
}

/// Assemble the harmonic matrices of one design (CPU reference backend).
pub fn assemble(
    b: &BasisTables,
    t: &NodeTable,
    terms: &EnergyTerms,
    scope: Scope,
) -> HarmonicMatrices {
    let len = 3 * NQ * b.points() * 3 * b.terms;
    SCRATCH.with_borrow_mut(|s| {
        // every entry that the products read is written, so the buffers are
        // only grown, never cleared
        for buf in [&mut s.g, &mut s.cg] {
            if buf.len() < len {
                buf.resize(len, 0.0);
            }
        }
        // the axisymmetric scope reads only the k^0 part of G: an inflation
        // fills that alone (a fifth of the work), and the loading of the same
        // design completes it (a batch runs every design's inflation before
        // any loading, so the thread's G is another design's by then)
        let powers = if scope == Scope::All { 3 } else { 1 };
        let key = GKey::of(b, t);
        if s.key.as_ref() != Some(&key) || s.powers < powers {
            fill_g(b, t, &mut s.g, powers);
            s.key = Some(key);
            s.powers = powers;
        }
        assemble_in(b, t, terms, scope, &s.g, &mut s.cg)
    })
}

/// What G depends on: the basis and the midline at the nodes, never the
/// laminate, the prestress or the pressure. Designs of a sweep that differ
/// only in those (ply count, cords, rubber, inflation on one crown angle)
/// share it.
#[derive(PartialEq)]
struct GKey {
    terms: usize,
    xi: Vec<u64>,
    half_length: u64,
    points: Vec<[u64; 6]>,
}

impl GKey {
    fn of(b: &BasisTables, t: &NodeTable) -> GKey {
        GKey {
            terms: b.terms,
            xi: b.xi.iter().map(|x| x.to_bits()).collect(),
            half_length: t.half_length.to_bits(),
            points: t.points.iter().map(point_bits).collect(),
        }
    }
}

/// The bits of a node's midline point (everything the assembly reads of it).
fn point_bits(p: &MidlinePoint) -> [u64; 6] {
    [p.s, p.rho, p.z, p.phi, p.k1, p.dk1].map(f64::to_bits)
}

impl NodeTable {
    /// Whether `other` assembles exactly like this table: the same half
    /// length, midline points and laminate stiffnesses, bit for bit.
    pub(crate) fn same_as(&self, other: &NodeTable) -> bool {
        let stiffness = |l: &Laminate| {
            [
                l.a.ss, l.a.st, l.a.tt, l.a.shear, l.d.ss, l.d.st, l.d.tt, l.d.shear,
            ]
            .map(f64::to_bits)
        };
        std::ptr::eq(self, other)
            || (self.half_length.to_bits() == other.half_length.to_bits()
                && self.points.len() == other.points.len()
                && self.laminates.len() == other.laminates.len()
                && self
                    .points
                    .iter()
                    .zip(&other.points)
                    .all(|(p, q)| point_bits(p) == point_bits(q))
                && self
                    .laminates
                    .iter()
                    .zip(&other.laminates)
                    .all(|(p, q)| stiffness(p) == stiffness(q)))
    }
}

/// Per-thread assembly buffers (about 1.5 MB at the defaults) kept for the
/// next design: allocating them per design cost a fresh mapping, page faults
/// and a memset each time. G is kept with its key and rebuilt only when the
/// midline or the basis changes (the strain evaluations that fill it were the
/// largest part of an assembly).
struct Scratch {
    g: Vec<f64>,
    cg: Vec<f64>,
    key: Option<GKey>,
    /// The powers of k of G filled for `key` (1: k^0 only, or 3).
    powers: usize,
}

thread_local! {
    static SCRATCH: std::cell::RefCell<Scratch> = const {
        std::cell::RefCell::new(Scratch {
            g: Vec::new(),
            cg: Vec::new(),
            key: None,
            powers: 0,
        })
    };
}

/// G, the generalized quantities of every dof at every node, for the first
/// `powers` (1 or 3) of the three powers of k: column-major (rows x 3N) per
/// power, power a's columns from `a * rows * 3N`. `g(k) = g0 + k g1 + k^2 g2` is recovered exactly from
/// k = 0 and +-1 (A4: degree <= 2 in k).
fn fill_g(b: &BasisTables, t: &NodeTable, g_all: &mut [f64], powers: usize) {
    let (n, nq, l) = (b.terms, b.points(), t.half_length);
    let (nd, rows) = (3 * n, NQ * nq);
    // The generalized quantities are linear in the fields and quadratic in
    // k: at each node, those of the seven unit fields (u, u_s, w, w_s, w_ss,
    // v, v_s) as coefficients of k^0, k^1, k^2 (from k = 0, 1, -1); a dof's
    // column is then two or three of them scaled by its basis values, instead
    // of three strain evaluations per dof and node.
    let unit = |c: usize| {
        let mut f = Fields::default();
        *[
            &mut f.u,
            &mut f.u_s,
            &mut f.w,
            &mut f.w_s,
            &mut f.w_ss,
            &mut f.v,
            &mut f.v_s,
        ][c] = 1.0;
        f
    };
    let ops: Vec<[[[f64; NQ]; 3]; 7]> = t
        .points
        .iter()
        .map(|pt| {
            let sc = pt.phi.sin_cos();
            std::array::from_fn(|c| {
                let f = unit(c);
                let g0 = generalized_with(0.0, pt, sc, &f);
                let gp = generalized_with(1.0, pt, sc, &f);
                let gm = generalized_with(-1.0, pt, sc, &f);
                [
                    g0,
                    std::array::from_fn(|i| 0.5 * (gp[i] - gm[i])),
                    std::array::from_fn(|i| 0.5 * (gp[i] + gm[i]) - g0[i]),
                ]
            })
        })
        .collect();
    let (g0s, rest) = g_all.split_at_mut(rows * nd);
    let (g1s, g2s) = rest.split_at_mut(rows * nd);
    let mut gs = [g0s, g1s, g2s];
    // dof-major, nodes inner: each column is written in order (node-major
    // strode across all columns of the buffers, a cache and TLB miss per write)
    // k^0 alone is read at the (u, w) columns only (the v ones pair with
    // the sin class or with k^1: see `assemble_in`)
    let cols = if powers == 1 { 2 * n } else { nd };
    for j in 0..cols {
        for (qn, op) in ops.iter().enumerate() {
            let f = dof_fields(b, qn, j, l);
            // the unit fields of the dof's group and its basis values (a
            // third zero for the two-field groups)
            let (c, v) = match j / n {
                U => ([0, 1, 1], [f.u, f.u_s, 0.0]),
                W => ([2, 3, 4], [f.w, f.w_s, f.w_ss]),
                _ => ([5, 6, 6], [f.v, f.v_s, 0.0]),
            };
            // the node's rows in column j: all cos rows (COS per node),
            // then all sin rows
            let cos0 = j * rows + qn * COS;
            let sin0 = j * rows + COS * nq + qn * (NQ - COS);
            for (p, g) in gs.iter_mut().enumerate().take(powers) {
                let (x0, x1, x2) = (&op[c[0]][p], &op[c[1]][p], &op[c[2]][p]);
                let q: [f64; NQ] =
                    std::array::from_fn(|i| v[0] * x0[i] + v[1] * x1[i] + v[2] * x2[i]);
                g[cos0..cos0 + COS].copy_from_slice(&q[..COS]);
                g[sin0..sin0 + NQ - COS].copy_from_slice(&q[COS..]);
            }
        }
    }
}

/// [`assemble`] from G ([`fill_g`]) with scratch space for C G (the same
/// layout).
fn assemble_in(
    b: &BasisTables,
    t: &NodeTable,
    terms: &EnergyTerms,
    scope: Scope,
    g_all: &[f64],
    cg_all: &mut [f64],
) -> HarmonicMatrices {
    let powers = if scope == Scope::All { 3 } else { 1 };
    let n = b.terms;
    let nd = 3 * n;
    let nq = b.points();
    let l = t.half_length;
    let rows = NQ * nq;
    let g: Vec<&[f64]> = g_all.chunks(rows * nd).take(powers).collect();
    let mut cg: Vec<&mut [f64]> = cg_all.chunks_mut(rows * nd).take(powers).collect();
    // per node: the energy density times the quadrature weight
    let nodes: Vec<NodeDensity> = (0..nq)
        .map(|qn| {
            let pt = &t.points[qn];
            // both halves of the meridian: factor 2; ds = L dxi; area rho ds dtheta
            let wq = 2.0 * b.weight[qn] * l * pt.rho;
            let n0 = terms.prestress.map(|n0| n0[qn]);
            NodeDensity::new(wq, &t.laminates[qn], pt, n0, terms.pressure_v2)
        })
        .collect();
    // Each class and power of k touches only some dof groups (A3 with the
    // parities of A4): cos rows: k^0 (u, w), k^1 v, k^2 w; sin rows: k^0 v,
    // k^1 (u, w). Multiplying only those column blocks costs ~6x less than
    // dense products, and C G is needed on those blocks only.
    let (uw, w, v) = (0..2 * n, n..2 * n, 2 * n..3 * n);
    let cos_rows = 0..COS * nq;
    let sin_rows = COS * nq..rows;
    let cols = |class_cos: bool, a: usize| -> Option<std::ops::Range<usize>> {
        match (class_cos, a) {
            (true, 0) | (false, 1) => Some(uw.clone()),
            (true, 1) | (false, 0) => Some(v.clone()),
            (true, 2) => Some(w.clone()),
            _ => None,
        }
    };
    let classes = if scope == Scope::All {
        vec![(true, cos_rows), (false, sin_rows)]
    } else {
        vec![(true, cos_rows)]
    };
    // C G on those blocks: C does not couple the classes, and each class's
    // quantities at a node are contiguous rows of G (COS, then NQ - COS)
    for a in 0..powers {
        for (class_cos, r) in &classes {
            let Some(js) = cols(*class_cos, a) else {
                continue;
            };
            let width = if *class_cos { COS } else { NQ - COS };
            for j in js {
                let (col, ccol) = (
                    &g[a][j * rows + r.start..],
                    &mut cg[a][j * rows + r.start..],
                );
                for (qn, c) in nodes.iter().enumerate() {
                    let at = qn * width;
                    let (src, dst) = (&col[at..at + width], &mut ccol[at..at + width]);
                    if *class_cos {
                        c.apply_cos(src, dst);
                    } else {
                        c.apply_sin(src, dst);
                    }
                }
            }
        }
    }
    let mut p: [Mat<f64>; 5] = std::array::from_fn(|_| Mat::zeros(nd, nd));
    let mut p0_cos = Mat::<f64>::zeros(nd, nd);
    for (class_cos, r) in classes {
        #[allow(clippy::needless_range_loop)] // a, bb are powers of k, not just indices
        for a in 0..powers {
            for bb in a..powers {
                let (Some(ca), Some(cb)) = (cols(class_cos, a), cols(class_cos, bb)) else {
                    continue;
                };
                let mut x = Mat::<f64>::zeros(ca.len(), cb.len());
                let ga = MatRef::from_column_major_slice(g[a], rows, nd);
                let cgb = MatRef::from_column_major_slice(&*cg[bb], rows, nd);
                matmul(
                    &mut x,
                    Accum::Replace,
                    ga.submatrix(r.start, ca.start, r.len(), ca.len())
                        .transpose(),
                    cgb.submatrix(r.start, cb.start, r.len(), cb.len()),
                    1.0,
                    Par::Seq,
                );
                crate::numeric::simd::settle();
                let j = a + bb;
                for (ii, gi) in ca.clone().enumerate() {
                    for (jj, gj) in cb.clone().enumerate() {
                        let val = x[(ii, jj)];
                        p[j][(gi, gj)] += val;
                        if a != bb {
                            p[j][(gj, gi)] += val;
                        }
                        if class_cos && j == 0 {
                            p0_cos[(gi, gj)] += val;
                        }
                    }
                }
            }
        }
    }
    HarmonicMatrices {
        terms: n,
        p0_cos,
        p,
    }
}

#[cfg(test)]
mod tests;
