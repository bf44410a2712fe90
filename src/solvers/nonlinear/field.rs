//! Coefficients -> pointwise quantities on a grid of s-stations x theta
//! points, and the adjoint (docs/model.md §11.2).
//!
//! Per station and harmonic the quantities are `J(k) f` with f the seven
//! basis fields (u, u_s, v, v_s, w, w_s, w_ss) and J a polynomial of degree 2
//! in k (A4), tabulated once from [`kinematics::strains`]; then one cosine or
//! sine sum over the harmonics per theta point. Both steps are separable, so
//! a transform costs O(stations (N + M) K), and its adjoint the same.

use super::strain::{COS, NP, P, p};
use crate::model::basis::BasisTables;
use crate::model::geometry::MidlinePoint;
use crate::model::kinematics::{self, Fields};
use faer::linalg::matmul::matmul;
use faer::{Accum, MatMut, MatRef, Par};

const NF: usize = 7;

/// The quantities of harmonic k for fields f (kinematics of A3, plus chi).
pub(crate) fn quantities(k: f64, g: &MidlinePoint, f: &Fields) -> P {
    let s = kinematics::strains(k, g, f);
    let mut q = [0.0; NP];
    q[p::EPS_S] = s.eps_s;
    q[p::EPS_TH] = s.eps_th;
    q[p::PSI_S] = s.psi_s;
    q[p::KAP_S] = s.kap_s;
    q[p::KAP_TH] = s.kap_th;
    q[p::U] = f.u;
    q[p::W] = f.w;
    q[p::PSI_TH] = s.psi_th;
    // gam = chi_s + chi_th, omega = (chi_s - chi_th) / 2
    q[p::CHI_S] = 0.5 * s.gam + s.omega;
    q[p::CHI_TH] = 0.5 * s.gam - s.omega;
    q[p::KAP_STH2] = s.kap_sth2;
    q[p::V] = f.v;
    q
}

fn unit_field(i: usize) -> Fields {
    let mut f = Fields::default();
    match i {
        0 => f.u = 1.0,
        1 => f.u_s = 1.0,
        2 => f.v = 1.0,
        3 => f.v_s = 1.0,
        4 => f.w = 1.0,
        5 => f.w_s = 1.0,
        _ => f.w_ss = 1.0,
    }
    f
}

/// A grid of stations (with their basis values) and theta points.
#[derive(Clone, Debug)]
pub struct Transform {
    pub terms: usize,
    /// K + 1
    pub nk: usize,
    pub stations: usize,
    pub thetas: usize,
    /// Half meridian length (basis derivatives are in xi = s / L).
    pub l: f64,
    basis: BasisTables,
    /// `[station][power][quantity][field]`
    j: Vec<[[[f64; NF]; NP]; 3]>,
    /// cos(k theta_j) and sin(k theta_j), `[k * thetas + j]`.
    cos: Vec<f64>,
    sin: Vec<f64>,
}

/// Quantities on a grid, `[quantity][station * thetas + j]`.
pub type Grid = Vec<Vec<f64>>;

impl Transform {
    /// `points[i]` is the midline at `basis.xi[i] * l`.
    pub fn new(
        basis: &BasisTables,
        points: &[MidlinePoint],
        l: f64,
        harmonics: usize,
        theta: &[f64],
    ) -> Transform {
        let nk = harmonics + 1;
        let j = points
            .iter()
            .map(|g| {
                let mut out = [[[0.0; NF]; NP]; 3];
                for fi in 0..NF {
                    let f = unit_field(fi);
                    let (q0, qp, qm) = (
                        quantities(0.0, g, &f),
                        quantities(1.0, g, &f),
                        quantities(-1.0, g, &f),
                    );
                    for i in 0..NP {
                        out[0][i][fi] = q0[i];
                        out[1][i][fi] = 0.5 * (qp[i] - qm[i]);
                        out[2][i][fi] = 0.5 * (qp[i] + qm[i]) - q0[i];
                    }
                }
                out
            })
            .collect();
        let m = theta.len();
        let mut cos = vec![0.0; nk * m];
        let mut sin = vec![0.0; nk * m];
        for (jt, &t) in theta.iter().enumerate() {
            let (c, s) = crate::model::basis::harmonic_trig(t, nk);
            for k in 0..nk {
                cos[k * m + jt] = c[k];
                sin[k * m + jt] = s[k];
            }
        }
        Transform {
            terms: basis.terms,
            nk,
            stations: points.len(),
            thetas: m,
            l,
            basis: basis.clone(),
            j,
            cos,
            sin,
        }
    }

    /// Length of a coefficient vector: 3N per harmonic, (u, w, v) order
    /// (the v part of k = 0 is unused).
    pub(crate) fn dofs(&self) -> usize {
        3 * self.terms * self.nk
    }

    fn trig(&self, i: usize) -> &[f64] {
        if i < COS { &self.cos } else { &self.sin }
    }

    /// The quantities on the grid for coefficients x.
    pub(crate) fn forward(&self, x: &[f64]) -> Grid {
        let (n, nk, ns, m) = (self.terms, self.nk, self.stations, self.thetas);
        let b = &self.basis;
        let l = self.l;
        // amplitudes [quantity][station * nk + k]
        let mut amp = vec![vec![0.0; ns * nk]; NP];
        for q in 0..ns {
            let r = q * n..q * n + n;
            let jq = &self.j[q];
            for k in 0..nk {
                let c = &x[3 * n * k..3 * n * (k + 1)];
                let (cu, cw, cv) = (&c[..n], &c[n..2 * n], &c[2 * n..]);
                let dot = |a: &[f64], t: &[f64]| a.iter().zip(t).map(|(a, b)| a * b).sum::<f64>();
                let f = [
                    dot(cu, &b.u[r.clone()]),
                    dot(cu, &b.u_x[r.clone()]) / l,
                    dot(cv, &b.v[r.clone()]),
                    dot(cv, &b.v_x[r.clone()]) / l,
                    dot(cw, &b.w[r.clone()]),
                    dot(cw, &b.w_x[r.clone()]) / l,
                    dot(cw, &b.w_xx[r.clone()]) / (l * l),
                ];
                let kf = k as f64;
                for (i, a) in amp.iter_mut().enumerate() {
                    let mut v = 0.0;
                    for fi in 0..NF {
                        v += (jq[0][i][fi] + kf * (jq[1][i][fi] + kf * jq[2][i][fi])) * f[fi];
                    }
                    a[q * nk + k] = v;
                }
            }
        }
        // out_i (m x ns, column-major) = T (m x nk) amp_i (nk x ns)
        let mut out = vec![vec![0.0; ns * m]; NP];
        for (i, o) in out.iter_mut().enumerate() {
            let t = MatRef::from_column_major_slice(self.trig(i), m, nk);
            let a = MatRef::from_column_major_slice(&amp[i], nk, ns);
            let mut dst = MatMut::from_column_major_slice_mut(o, m, ns);
            matmul(&mut dst, Accum::Replace, t, a, 1.0, Par::Seq);
        }
        crate::numeric::simd::settle();
        out
    }

    /// The adjoint of [`Transform::forward`]: coefficient gradient from the
    /// gradient with respect to the grid quantities.
    pub(crate) fn adjoint(&self, g: &Grid) -> Vec<f64> {
        let (n, nk, ns, m) = (self.terms, self.nk, self.stations, self.thetas);
        let b = &self.basis;
        let l = self.l;
        // amp_i (nk x ns) = T^T (nk x m) g_i (m x ns)
        let mut amp = vec![vec![0.0; ns * nk]; NP];
        for (i, a) in amp.iter_mut().enumerate() {
            let t = MatRef::from_column_major_slice(self.trig(i), m, nk);
            let gi = MatRef::from_column_major_slice(&g[i], m, ns);
            let mut dst = MatMut::from_column_major_slice_mut(a, nk, ns);
            matmul(&mut dst, Accum::Replace, t.transpose(), gi, 1.0, Par::Seq);
        }
        crate::numeric::simd::settle();
        let mut x = vec![0.0; self.dofs()];
        for q in 0..ns {
            let jq = &self.j[q];
            for k in 0..nk {
                let kf = k as f64;
                let mut f = [0.0; NF];
                for (i, a) in amp.iter().enumerate() {
                    let av = a[q * nk + k];
                    if av == 0.0 {
                        continue;
                    }
                    for fi in 0..NF {
                        f[fi] += (jq[0][i][fi] + kf * (jq[1][i][fi] + kf * jq[2][i][fi])) * av;
                    }
                }
                let c = &mut x[3 * n * k..3 * n * (k + 1)];
                for jn in 0..n {
                    let r = q * n + jn;
                    c[jn] += b.u[r] * f[0] + b.u_x[r] / l * f[1];
                    c[n + jn] += b.w[r] * f[4] + b.w_x[r] / l * f[5] + b.w_xx[r] / (l * l) * f[6];
                    c[2 * n + jn] += b.v[r] * f[2] + b.v_x[r] / l * f[3];
                }
            }
        }
        // k = 0 has no v
        x[2 * n..3 * n].iter_mut().for_each(|v| *v = 0.0);
        x
    }
}
