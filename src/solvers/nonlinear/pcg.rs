//! The inner solves of the nonlinear Newton steps (docs/model.md §11.4):
//! preconditioned CG with the linearised model's tangent as preconditioner,
//! and the line search on the potential.

use super::potential::dot;
use super::potential::{Columns, Tread};
use crate::model::design::ModelError;
use crate::solvers::contact::Grid;
use crate::solvers::contact::compliance::Compliance;
use faer::linalg::solvers::Llt;
use faer::prelude::*;
use faer::{Mat, Side};

/// The linearised model's tangent with the tread springs of a contact set,
/// inverted exactly: per-harmonic Cholesky solves plus a Woodbury correction
/// over the active cells.
pub(crate) struct Preconditioner<'a> {
    comp: &'a Compliance,
    n: usize,
    /// theta factors of the grid's theta stations.
    tf: &'a [(Vec<f64>, Vec<f64>)],
    active: Vec<(usize, usize)>,
    small: Option<Llt<f64>>,
}

impl<'a> Preconditioner<'a> {
    /// `c`: the compliance over all cells ([`crate::solvers::contact::cell_compliance`]).
    pub fn new(
        comp: &'a Compliance,
        grid: &'a Grid,
        c: &Mat<f64>,
        tread: &Tread,
        cols: &Columns,
    ) -> Result<Preconditioner<'a>, ModelError> {
        let (ns, nt) = (grid.ns(), grid.nt());
        let mt = nt + 2;
        let mut active = vec![];
        for i in 1..=ns {
            for j in 1..=nt {
                if cols.delta[i * mt + j] > 0.0 {
                    active.push((i, j));
                }
            }
        }
        let small = if active.is_empty() {
            None
        } else {
            let idx: Vec<usize> = active.iter().map(|&(i, j)| (i - 1) * nt + j - 1).collect();
            let m = Mat::from_fn(active.len(), active.len(), |a, b| {
                let v = c[(idx[a], idx[b])];
                if a == b {
                    let (i, j) = active[a];
                    v + 1.0 / tread.spring[i * mt + j]
                } else {
                    v
                }
            });
            Some(
                m.llt(Side::Lower)
                    .map_err(|_| ModelError::NotPositiveDefinite { stage: "contact" })?,
            )
        };
        Ok(Preconditioner {
            comp,
            n: comp.terms,
            tf: &grid.tf,
            active,
            small,
        })
    }

    /// K0^-1 r, harmonic by harmonic.
    fn carcass(&self, r: &[f64]) -> Vec<f64> {
        self.comp.solve_blocks(r)
    }

    /// Downward displacement (linear) of the active cells for coefficients
    /// z: station dot products first, then the theta factors.
    fn to_cells(&self, z: &[f64]) -> Vec<f64> {
        let (n, ms, nk) = (self.n, self.comp.ms, self.comp.harmonics + 1);
        let load = &self.comp.load;
        let mut da = vec![0.0; ms * nk];
        let mut db = vec![0.0; ms * nk];
        for i in 0..ms {
            let (a, b) = (load.col(i), load.col(ms + i));
            for k in 0..nk {
                let zk = &z[3 * n * k..3 * n * (k + 1)];
                let (mut sa, mut sb) = (0.0, 0.0);
                for r in 0..3 * n {
                    sa += a[r] * zk[r];
                    sb += b[r] * zk[r];
                }
                da[i * nk + k] = sa;
                db[i * nk + k] = sb;
            }
        }
        self.active
            .iter()
            .map(|&(i, j)| {
                let (tc, ts) = (&self.tf[j].0, &self.tf[j].1);
                (0..nk)
                    .map(|k| tc[k] * da[i * nk + k] + ts[k] * db[i * nk + k])
                    .sum()
            })
            .collect()
    }

    /// The adjoint of [`Self::to_cells`].
    fn cells_adjoint(&self, y: &[f64], len: usize) -> Vec<f64> {
        let (n, ms, nk) = (self.n, self.comp.ms, self.comp.harmonics + 1);
        let load = &self.comp.load;
        let mut wa = vec![0.0; ms * nk];
        let mut wb = vec![0.0; ms * nk];
        for (&(i, j), &yv) in self.active.iter().zip(y) {
            for k in 0..nk {
                wa[i * nk + k] += yv * self.tf[j].0[k];
                wb[i * nk + k] += yv * self.tf[j].1[k];
            }
        }
        let mut out = vec![0.0; len];
        for i in 0..ms {
            let (a, b) = (load.col(i), load.col(ms + i));
            for k in 0..nk {
                let (fa, fb) = (wa[i * nk + k], wb[i * nk + k]);
                if fa == 0.0 && fb == 0.0 {
                    continue;
                }
                let o = &mut out[3 * n * k..3 * n * (k + 1)];
                for r in 0..3 * n {
                    o[r] += fa * a[r] + fb * b[r];
                }
            }
        }
        out
    }

    pub(crate) fn apply(&self, r: &[f64]) -> Vec<f64> {
        let mut z = self.carcass(r);
        if let Some(small) = &self.small {
            let t = self.to_cells(&z);
            let rhs = Mat::from_fn(t.len(), 1, |a, _| t[a]);
            let y = small.solve(&rhs);
            let yv: Vec<f64> = (0..t.len()).map(|a| y[(a, 0)]).collect();
            let corr = self.carcass(&self.cells_adjoint(&yv, r.len()));
            z.iter_mut().zip(&corr).for_each(|(a, b)| *a -= b);
        }
        let n = self.n;
        z[2 * n..3 * n].iter_mut().for_each(|v| *v = 0.0);
        z
    }
}

/// Preconditioned CG on A x = b (x0 = 0), stopped at relative
/// preconditioned residual `eta` or at negative curvature (then the last
/// iterate, or the preconditioned residual if none, is returned).
pub(crate) fn pcg(
    a: impl Fn(&[f64]) -> Vec<f64>,
    m: impl Fn(&[f64]) -> Vec<f64>,
    b: &[f64],
    eta: f64,
    max: usize,
) -> (Vec<f64>, usize) {
    let mut x = vec![0.0; b.len()];
    let mut r = b.to_vec();
    let mut z = m(&r);
    let mut rz = dot(&r, &z);
    let rz0 = rz;
    let mut pv = z.clone();
    for it in 1..=max {
        if rz <= eta * eta * rz0 {
            return (x, it - 1);
        }
        let ap = a(&pv);
        let curv = dot(&pv, &ap);
        if curv <= 0.0 {
            if it == 1 {
                return (z, it);
            }
            return (x, it);
        }
        let alpha = rz / curv;
        for i in 0..x.len() {
            x[i] += alpha * pv[i];
            r[i] -= alpha * ap[i];
        }
        z = m(&r);
        let rz_new = dot(&r, &z);
        let beta = rz_new / rz;
        rz = rz_new;
        for i in 0..x.len() {
            pv[i] = z[i] + beta * pv[i];
        }
    }
    (x, max)
}

/// Line search on the potential along dx (Armijo, halving); once the
/// decrement is at round-off the full step is taken.
pub(super) fn line_search(
    x: &[f64],
    dx: &[f64],
    slope: f64,
    pi0: f64,
    scale: f64,
    energy: impl Fn(&[f64]) -> f64,
) -> Vec<f64> {
    let mut alpha = 1.0;
    let mut xt: Vec<f64> = x.iter().zip(dx).map(|(a, b)| a + b).collect();
    if -slope < 1e-12 * scale {
        return xt;
    }
    for _ in 0..30 {
        let pit = energy(&xt);
        if pit <= pi0 + 1e-4 * alpha * slope {
            break;
        }
        alpha *= 0.5;
        xt = x.iter().zip(dx).map(|(a, b)| a + alpha * b).collect();
    }
    xt
}
