//! Newton solves of the geometrically nonlinear mode (MODEL.md A10).
//!
//! Stage 1: Newton at k = 0 with a dense 2N tangent, pressure in steps.
//! Stage 2: the plane raised in steps; at each step a semismooth Newton
//! iteration on the total potential (the tread term is a one-sided
//! quadratic, so the contact set is the set of columns with delta > 0 at the
//! current iterate), the tangent applied matrix-free and inverted by
//! preconditioned CG. The preconditioner is the linearised model's tangent
//! at the nonlinear inflated state with the current contact set: its
//! per-harmonic Cholesky factors plus the tread springs through the
//! compliance matrix C = G^T K0^-1 G (Woodbury), all of which the linear
//! mode computes anyway.

use super::field::{Grid as QGrid, Transform};
use super::strain::{self, NP, P, Point};
use crate::basis::BasisTables;
use crate::contact::compliance::Compliance;
use crate::contact::{Contact, Grid};
use crate::design::{Design, ModelError};
use crate::energy::NodeTable;
use crate::inflation::Inflation;
use faer::linalg::solvers::Llt;
use faer::prelude::*;
use faer::{Mat, Side};
use serde::Serialize;

/// Newton iterations per step before giving up.
pub const MAX_NEWTON: usize = 30;
/// CG iterations per Newton step before giving up on the step's accuracy.
pub const MAX_KRYLOV: usize = 400;
/// Smallest relative CG tolerance (inexact Newton forcing term).
const ETA: f64 = 1e-6;
/// Converged when the Newton decrement r . M^-1 r is below this fraction of
/// the pressure work of inflation (about 1e-10 relative in the displacement).
const DECREMENT: f64 = 1e-20;

/// Convergence report of a nonlinear solve (JSON object `nonlinear`).
#[allow(non_snake_case)]
#[derive(Clone, Debug, Default, Serialize)]
pub struct Convergence {
    pub steps: usize,
    pub newton_iterations: usize,
    pub krylov_iterations: usize,
    /// Largest entry of the final gradient of the potential (generalised
    /// forces, N).
    pub final_residual_N: f64,
    /// Final Newton decrement r . M^-1 r (J).
    pub final_decrement_J: f64,
    /// The decrement's tolerance (J).
    pub tolerance_J: f64,
}

fn gather(g: &QGrid, at: usize) -> P {
    std::array::from_fn(|i| g[i][at])
}

fn dot(a: &[f64], b: &[f64]) -> f64 {
    a.iter().zip(b).map(|(x, y)| x * y).sum()
}

/// The shell part of the potential: Green-strain membrane, A3 bending and
/// the follower pressure, on Gauss nodes x M theta points.
pub struct Shell {
    pub t: Transform,
    pts: Vec<Point>,
    /// Quadrature weight of every grid point.
    weight: Vec<f64>,
}

impl Shell {
    /// On the design's Gauss nodes with `thetas` points on the half circle
    /// (midpoints; exact for the degree-4 polynomial when thetas >= 2K + 1).
    pub fn new(
        basis: &BasisTables,
        nodes: &NodeTable,
        pressure: f64,
        harmonics: usize,
        thetas: usize,
        n0: Option<&[[f64; 2]]>,
    ) -> Shell {
        let theta: Vec<f64> = (0..thetas)
            .map(|j| (j as f64 + 0.5) * std::f64::consts::PI / thetas as f64)
            .collect();
        let l = nodes.half_length;
        let t = Transform::new(basis, &nodes.points, l, harmonics, &theta);
        let pts = nodes
            .points
            .iter()
            .zip(&nodes.laminates)
            .enumerate()
            .map(|(q, (g, lam))| Point {
                a: lam.a,
                d: lam.d,
                k1: g.k1,
                k2: g.k2(),
                pressure,
                n0: n0.map_or([0.0; 2], |n| n[q]),
            })
            .collect();
        // both halves of the meridian, ds = L dxi, area rho ds dtheta, and
        // 2 pi / (2M) per theta point of the full circle, twice (mirror)
        let dth = 2.0 * std::f64::consts::PI / thetas as f64;
        let mut weight = vec![0.0; nodes.points.len() * thetas];
        for (q, g) in nodes.points.iter().enumerate() {
            for j in 0..thetas {
                weight[q * thetas + j] = 2.0 * basis.weight[q] * l * g.rho * dth;
            }
        }
        Shell { t, pts, weight }
    }

    fn point(&self, at: usize) -> &Point {
        &self.pts[at / self.t.thetas]
    }

    pub fn energy(&self, g: &QGrid) -> f64 {
        (0..self.weight.len())
            .map(|at| self.weight[at] * self.point(at).energy(&gather(g, at)))
            .sum()
    }

    pub fn gradient(&self, g: &QGrid) -> Vec<f64> {
        let mut out = vec![vec![0.0; self.weight.len()]; NP];
        for at in 0..self.weight.len() {
            let d = self.point(at).gradient(&gather(g, at));
            for i in 0..NP {
                out[i][at] = self.weight[at] * d[i];
            }
        }
        self.t.adjoint(&out)
    }

    /// Hessian at the grid state g applied to the coefficient vector dx.
    pub fn hessian_vec(&self, g: &QGrid, dx: &[f64]) -> Vec<f64> {
        let dg = self.t.forward(dx);
        let mut out = vec![vec![0.0; self.weight.len()]; NP];
        for at in 0..self.weight.len() {
            let h = self.point(at).hessian_vec(&gather(g, at), &gather(&dg, at));
            for i in 0..NP {
                out[i][at] = self.weight[at] * h[i];
            }
        }
        self.t.adjoint(&out)
    }

    /// Enclosed volume (up to a constant) of the state g.
    pub fn volume(&self, g: &QGrid) -> f64 {
        (0..self.weight.len())
            .map(|at| self.weight[at] * self.point(at).volume(&gather(g, at)))
            .sum()
    }

    /// Membrane forces per unit deformed length (N_s, N_th) at Gauss node q,
    /// k = 0 state g: the Cauchy resultants `S lambda_s / lambda_th`.
    pub fn membrane_true(&self, g: &QGrid, q: usize) -> [f64; 2] {
        let at = q * self.t.thetas;
        let x = gather(g, at);
        let s = self.pts[q].membrane(&x);
        let e = strain::green(&x);
        let (ls, lt) = ((1.0 + 2.0 * e[0]).sqrt(), (1.0 + 2.0 * e[1]).sqrt());
        [s[0] * ls / lt, s[1] * lt / ls]
    }
}

/// The tread columns of a contact grid, at the deformed surface (A10).
pub struct Tread {
    pub t: Transform,
    ms: usize,
    mt: usize,
    thickness: Vec<f64>,
    /// Undeformed carcass point's downward coordinate, rho cos(theta).
    base: Vec<f64>,
    down: Vec<[f64; 3]>,
    /// Spring of every cell (four mirrors), 0 on the observation lines.
    spring: Vec<f64>,
    /// Downward coordinate of the inflated tread point at the crown (R0).
    pub r0: f64,
}

/// The column state of every grid point: compression and its gradient.
pub struct Columns {
    pub delta: Vec<f64>,
    grad: Vec<P>,
    state: Vec<P>,
}

impl Tread {
    pub fn new(
        d: &Design,
        grid: &Grid,
        surface: &crate::contact::TreadSurface,
        x0: &[f64],
    ) -> Tread {
        let n = d.tire.model.meridional_terms;
        let l = d.midline.half_length;
        let ms = grid.stations.len();
        let mt = grid.theta.len();
        let xi: Vec<f64> = grid
            .stations
            .iter()
            .map(|st| (st.s / l).clamp(0.0, 1.0))
            .collect();
        let b = BasisTables::at(n, xi.clone(), vec![1.0; ms]);
        let points: Vec<_> = xi.iter().map(|x| d.midline.point(x * l)).collect();
        let t = Transform::new(&b, &points, l, d.tire.model.harmonics, &grid.theta);
        let mut base = vec![0.0; ms * mt];
        let mut down = vec![[0.0; 3]; ms * mt];
        let mut spring = vec![0.0; ms * mt];
        for i in 0..ms {
            let (sp, cp) = points[i].phi.sin_cos();
            for j in 0..mt {
                let (st, ct) = grid.theta[j].sin_cos();
                base[i * mt + j] = points[i].rho * ct;
                down[i * mt + j] = [-sp * ct, -st, cp * ct];
                if (1..ms - 1).contains(&i) && (1..mt - 1).contains(&j) {
                    spring[i * mt + j] = grid.spring(surface, i, j);
                }
            }
        }
        let thickness = grid.stations.iter().map(|st| st.q).collect();
        let mut me = Tread {
            t,
            ms,
            mt,
            thickness,
            base,
            down,
            spring,
            r0: 0.0,
        };
        // R0 from the inflated state, H = 0: delta = drop - (R0 - 0)
        let c = me.columns(x0, 0.0);
        me.r0 = c.delta[0];
        me
    }

    /// Column compression at every grid point for the plane raised by h.
    pub fn columns(&self, x: &[f64], h: f64) -> Columns {
        let g = self.t.forward(x);
        let mut delta = vec![0.0; self.ms * self.mt];
        let mut grad = vec![[0.0; NP]; self.ms * self.mt];
        let mut state = vec![[0.0; NP]; self.ms * self.mt];
        for i in 0..self.ms {
            for j in 0..self.mt {
                let at = i * self.mt + j;
                state[at] = gather(&g, at);
                let (v, gr) = strain::tread_drop(&state[at], self.thickness[i], self.down[at]);
                delta[at] = self.base[at] + v - (self.r0 - h);
                grad[at] = gr;
            }
        }
        Columns { delta, grad, state }
    }

    pub fn energy(&self, c: &Columns) -> f64 {
        c.delta
            .iter()
            .zip(&self.spring)
            .map(|(d, k)| 0.5 * k * d.max(0.0).powi(2))
            .sum()
    }

    pub fn load(&self, c: &Columns) -> f64 {
        c.delta
            .iter()
            .zip(&self.spring)
            .map(|(d, k)| k * d.max(0.0))
            .sum()
    }

    fn scatter(&self, f: impl Fn(usize) -> f64, c: &Columns) -> Vec<f64> {
        let np = self.ms * self.mt;
        let mut out = vec![vec![0.0; np]; NP];
        for at in 0..np {
            let s = f(at);
            if s != 0.0 {
                for i in 0..NP {
                    out[i][at] = s * c.grad[at][i];
                }
            }
        }
        self.t.adjoint(&out)
    }

    pub fn gradient(&self, c: &Columns) -> Vec<f64> {
        self.scatter(|at| self.spring[at] * c.delta[at].max(0.0), c)
    }

    /// Tangent of the tread term on the contact set of c: `k (g g^T + delta
    /// hess(delta))` per column, exact (the rotation of n_hat included).
    pub fn hessian_vec(&self, c: &Columns, dx: &[f64]) -> Vec<f64> {
        let dg = self.t.forward(dx);
        let np = self.ms * self.mt;
        let mut out = vec![vec![0.0; np]; NP];
        for at in 0..np {
            if c.delta[at] <= 0.0 || self.spring[at] == 0.0 {
                continue;
            }
            let d = gather(&dg, at);
            let k = self.spring[at];
            let s = k * (0..NP).map(|i| c.grad[at][i] * d[i]).sum::<f64>();
            let i_st = at / self.mt;
            let h2 = strain::tread_drop_hessian_vec(
                &c.state[at],
                self.thickness[i_st],
                self.down[at],
                &d,
            );
            for i in 0..NP {
                out[i][at] = s * c.grad[at][i] + k * c.delta[at] * h2[i];
            }
        }
        self.t.adjoint(&out)
    }

    /// Sum of k grad(delta) over the contact set: d(residual)/dH.
    pub fn height_derivative(&self, c: &Columns) -> Vec<f64> {
        self.scatter(
            |at| {
                if c.delta[at] > 0.0 {
                    self.spring[at]
                } else {
                    0.0
                }
            },
            c,
        )
    }

    pub fn active_springs(&self, c: &Columns) -> f64 {
        (0..c.delta.len())
            .filter(|&at| c.delta[at] > 0.0)
            .map(|at| self.spring[at])
            .sum()
    }
}

/// The linearised model's tangent with the tread springs of a contact set,
/// inverted exactly: per-harmonic Cholesky solves plus a Woodbury correction
/// over the active cells.
pub struct Preconditioner<'a> {
    comp: &'a Compliance,
    n: usize,
    /// theta factors of the grid's theta stations.
    tf: &'a [(Vec<f64>, Vec<f64>)],
    active: Vec<(usize, usize)>,
    small: Option<Llt<f64>>,
}

impl<'a> Preconditioner<'a> {
    /// `c`: the compliance over all cells ([`crate::contact::cell_compliance`]).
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

    pub fn apply(&self, r: &[f64]) -> Vec<f64> {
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
pub fn pcg(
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

impl Shell {
    /// Set the follower pressure (stage 1 steps it up).
    pub fn set_pressure(&mut self, p: f64) {
        self.pts.iter_mut().for_each(|pt| pt.pressure = p);
    }
}

/// Line search on the potential along dx (Armijo, halving); once the
/// decrement is at round-off the full step is taken.
fn line_search(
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

/// The nonlinear inflated state: coefficients (3N, k = 0), the second
/// Piola-Kirchhoff membrane forces at the Gauss nodes, and the report.
pub struct Inflated {
    pub x: Vec<f64>,
    pub inflation: Inflation,
    pub convergence: Convergence,
    /// Pressure work scale p |V| (J), the decrement's reference.
    pub energy_scale: f64,
}

/// Pressure steps of stage 1.
pub const INFLATION_STEPS: usize = 4;

/// Stage 1 (A10): Newton at k = 0, the dense 2N tangent from exact
/// tangent-vector products.
pub fn inflate(d: &Design, basis: &BasisTables) -> Result<Inflated, ModelError> {
    let n = basis.terms;
    let p = d.tire.pressure;
    let mut shell = Shell::new(basis, &d.nodes, p, 0, 1, None);
    let mut x = vec![0.0; 3 * n];
    let mut conv = Convergence {
        steps: INFLATION_STEPS,
        ..Convergence::default()
    };
    // the linear inflation's pressure work sets the decrement's scale
    let lin = crate::inflation::inflate(d, basis)?;
    let mut xl = vec![0.0; 3 * n];
    xl[..n].copy_from_slice(&lin.u);
    xl[n..2 * n].copy_from_slice(&lin.w);
    let scale = (p * shell.volume(&shell.t.forward(&xl)))
        .abs()
        .max(f64::MIN_POSITIVE);
    let tol = DECREMENT * scale;
    conv.tolerance_J = tol;
    for step in 1..=INFLATION_STEPS {
        shell.set_pressure(p * step as f64 / INFLATION_STEPS as f64);
        let mut done = false;
        for _ in 0..MAX_NEWTON {
            let g = shell.t.forward(&x);
            let r = shell.gradient(&g);
            let k = Mat::from_fn(2 * n, 2 * n, |_, _| 0.0);
            let mut k = k;
            for j in 0..2 * n {
                let mut e = vec![0.0; 3 * n];
                e[j] = 1.0;
                let col = shell.hessian_vec(&g, &e);
                for i in 0..2 * n {
                    k[(i, j)] = col[i];
                }
            }
            let rhs = Mat::from_fn(2 * n, 1, |i, _| -r[i]);
            let sol = k
                .llt(Side::Lower)
                .map_err(|_| ModelError::NotPositiveDefinite {
                    stage: "nonlinear inflation",
                })?
                .solve(&rhs);
            crate::simd::settle();
            let mut dx = vec![0.0; 3 * n];
            for i in 0..2 * n {
                dx[i] = sol[(i, 0)];
            }
            let slope = dot(&r, &dx);
            conv.newton_iterations += 1;
            conv.final_decrement_J = -slope;
            conv.final_residual_N = r.iter().fold(0.0, |m, v| m.max(v.abs()));
            if -slope <= tol {
                done = true;
                break;
            }
            let pi0 = shell.energy(&g);
            x = line_search(&x, &dx, slope, pi0, scale, |xt| {
                shell.energy(&shell.t.forward(xt))
            });
        }
        if !done {
            return Err(ModelError::NotConverged(format!(
                "inflation, pressure step {step} of {INFLATION_STEPS}: {}",
                serde_json::to_string(&conv).unwrap_or_default()
            )));
        }
    }
    let g = shell.t.forward(&x);
    let n0 = (0..basis.points())
        .map(|q| {
            let s = shell.pts[q].membrane(&gather(&g, q));
            [s[0], s[1]]
        })
        .collect();
    Ok(Inflated {
        inflation: Inflation {
            pressure: p,
            u: x[..n].to_vec(),
            w: x[n..2 * n].to_vec(),
            n0,
        },
        x,
        convergence: conv,
        energy_scale: scale,
    })
}

/// Stage 2 of the nonlinear mode for one design.
pub struct NonlinearSolver<'a> {
    /// The linearised model about the nonlinear inflated state: tread
    /// surface and stations, grids, and the preconditioner's factors.
    pub linear: crate::loading::LoadSolver<'a>,
    pub shell: Shell,
    /// Inflated state, all harmonics (only k = 0 nonzero).
    pub x0: Vec<f64>,
    pub stage1: Convergence,
    pub energy_scale: f64,
    pub steps: usize,
}

/// A solved nonlinear state on one grid.
pub struct Solved {
    pub contact: Contact,
    /// Coefficients of the total displacement (inflation included).
    pub x: Vec<f64>,
    pub convergence: Convergence,
}

/// The stage-2 tangent (shell plus tread on the contact set of `cols`) at
/// the grid state `sg`, applied to v.
fn tangent_vec(shell: &Shell, sg: &QGrid, tread: &Tread, cols: &Columns, v: &[f64]) -> Vec<f64> {
    let mut hv = shell.hessian_vec(sg, v);
    hv.iter_mut()
        .zip(tread.hessian_vec(cols, v))
        .for_each(|(a, b)| *a += b);
    hv
}

impl<'a> NonlinearSolver<'a> {
    pub fn new(design: &'a Design, basis: &BasisTables) -> Result<NonlinearSolver<'a>, ModelError> {
        Self::inflated(design, basis, inflate(design, basis)?)
    }

    /// From the nonlinear inflated state: the linearised model about it
    /// (assembly, factors, compliance) and the shell grid.
    pub fn inflated(
        design: &'a Design,
        basis: &BasisTables,
        inf: Inflated,
    ) -> Result<NonlinearSolver<'a>, ModelError> {
        let m = crate::energy::assemble(
            basis,
            &design.nodes,
            &crate::loading::stage2_terms(design, &inf.inflation),
            crate::energy::Scope::All,
        );
        let linear = crate::loading::LoadSolver::with_matrices(design, inf.inflation.clone(), &m)?;
        let model = &design.tire.model;
        let shell = Shell::new(
            basis,
            &design.nodes,
            design.tire.pressure,
            model.harmonics,
            model.theta_points,
            None,
        );
        let n = model.meridional_terms;
        let mut x0 = vec![0.0; shell.t.dofs()];
        x0[..2 * n].copy_from_slice(&inf.x[..2 * n]);
        Ok(NonlinearSolver {
            linear,
            shell,
            x0,
            stage1: inf.convergence,
            energy_scale: inf.energy_scale,
            steps: model.load_steps,
        })
    }

    fn potential(&self, tread: &Tread, x: &[f64], h: f64) -> f64 {
        self.shell.energy(&self.shell.t.forward(x)) + tread.energy(&tread.columns(x, h))
    }

    /// Newton iteration at deflection h from x (updated in place).
    fn newton(
        &self,
        x: &mut Vec<f64>,
        h: f64,
        tread: &Tread,
        grid: &Grid,
        c: &Mat<f64>,
        conv: &mut Convergence,
    ) -> Result<(), ModelError> {
        let tol = DECREMENT * self.energy_scale;
        conv.tolerance_J = tol;
        for _ in 0..MAX_NEWTON {
            let sg = self.shell.t.forward(x);
            let cols = tread.columns(x, h);
            let mut r = self.shell.gradient(&sg);
            r.iter_mut()
                .zip(tread.gradient(&cols))
                .for_each(|(a, b)| *a += b);
            let pre = Preconditioner::new(&self.linear.compliance, grid, c, tread, &cols)?;
            let z = pre.apply(&r);
            let nu2 = dot(&r, &z);
            conv.final_decrement_J = nu2;
            conv.final_residual_N = r.iter().fold(0.0, |m, v| m.max(v.abs()));
            if nu2 <= tol {
                return Ok(());
            }
            conv.newton_iterations += 1;
            let b: Vec<f64> = r.iter().map(|v| -v).collect();
            let (dx, kit) = pcg(
                |v| tangent_vec(&self.shell, &sg, tread, &cols, v),
                |v| pre.apply(v),
                &b,
                // forcing term ~ the residual's size (superlinear Newton,
                // loose CG far from the solution)
                (nu2 / self.energy_scale).sqrt().clamp(ETA, 1e-2),
                MAX_KRYLOV,
            );
            conv.krylov_iterations += kit;
            let pi0 = self.shell.energy(&sg) + tread.energy(&cols);
            *x = line_search(x, &dx, dot(&r, &dx), pi0, self.energy_scale, |xt| {
                self.potential(tread, xt, h)
            });
        }
        Err(ModelError::NotConverged(format!(
            "deflection {h:.5} m: {}",
            serde_json::to_string(&conv).unwrap_or_default()
        )))
    }

    /// Solve on a given grid, the plane raised from `start` (a converged
    /// state and its deflection; the inflated tire if none) to h in `steps`
    /// equal steps.
    pub fn solve_grid(
        &self,
        grid: &Grid,
        start: Option<(&[f64], f64)>,
        h: f64,
        steps: usize,
    ) -> Result<Solved, ModelError> {
        self.solve_grid_with(grid, start, h, steps, true)
    }

    /// [`Self::solve_grid`], the stiffness (one more CG solve) optional.
    pub fn solve_grid_with(
        &self,
        grid: &Grid,
        start: Option<(&[f64], f64)>,
        h: f64,
        steps: usize,
        stiffness: bool,
    ) -> Result<Solved, ModelError> {
        let d = self.linear.design;
        let tread = Tread::new(d, grid, &self.linear.surface, &self.x0);
        let c = crate::contact::cell_compliance(&self.linear.compliance, grid);
        let (mut x, h_from) = match start {
            Some((x, hf)) => (x.to_vec(), hf),
            None => (self.x0.clone(), 0.0),
        };
        let mut conv = Convergence {
            steps,
            ..Convergence::default()
        };
        // predictor: the linear model's increment for the first step from
        // the inflated state, then the secant through the last two states.
        // A step whose Newton iteration fails is halved (at most 4 times).
        let mut prev: Option<(Vec<f64>, f64)> = None;
        let mut targets: Vec<f64> = (1..=steps)
            .rev()
            .map(|s| h_from + (h - h_from) * s as f64 / steps as f64)
            .collect();
        let (mut h_last, mut halvings) = (h_from, 0);
        conv.steps = 0;
        while let Some(hs) = targets.pop() {
            let last = x.clone();
            match &prev {
                Some((p, hp)) => {
                    let f = (hs - h_last) / (h_last - hp);
                    x.iter_mut().zip(p).for_each(|(a, b)| *a += f * (*a - b));
                }
                None if start.is_none() => {
                    if let Ok(lc) = self.linear.solve_on(hs, self.linear.grid_deflection(h)) {
                        let inc = self.linear.coefficients(&lc);
                        for (xk, ik) in x.chunks_mut(inc[0].len()).zip(&inc) {
                            xk.iter_mut().zip(ik).for_each(|(a, b)| *a += b);
                        }
                    }
                }
                None => {}
            }
            match self.newton(&mut x, hs, &tread, grid, &c, &mut conv) {
                Ok(()) => {
                    conv.steps += 1;
                    prev = Some((last, h_last));
                    h_last = hs;
                }
                Err(ModelError::NotConverged(_)) if halvings < 4 => {
                    halvings += 1;
                    x = last;
                    targets.push(hs);
                    targets.push(0.5 * (h_last + hs));
                }
                Err(e) => return Err(e),
            }
        }
        let cols = tread.columns(&x, h);
        let sg = self.shell.t.forward(&x);
        // dF/dH = sum_A k - b . H^-1 b with b = d(residual)/dH: the exact
        // tangent at the converged contact set (A10: the tangent includes
        // the rotation of n_hat)
        let stiffness = if stiffness {
            let b = tread.height_derivative(&cols);
            let pre = Preconditioner::new(&self.linear.compliance, grid, &c, &tread, &cols)?;
            let (y, kit) = pcg(
                |v| tangent_vec(&self.shell, &sg, &tread, &cols, v),
                |v| pre.apply(v),
                &b,
                1e-6,
                MAX_KRYLOV,
            );
            conv.krylov_iterations += kit;
            tread.active_springs(&cols) - dot(&b, &y)
        } else {
            0.0
        };
        let (ns, nt) = (grid.ns(), grid.nt());
        let mt = nt + 2;
        let mut forces = vec![];
        for i in 1..=ns {
            for j in 1..=nt {
                let at = i * mt + j;
                forces.push((i, j, tread.spring[at] * cols.delta[at].max(0.0)));
            }
        }
        let energy = self.shell.energy(&sg) + tread.energy(&cols)
            - self.shell.energy(&self.shell.t.forward(&self.x0));
        Ok(Solved {
            contact: Contact {
                grid: grid.clone(),
                forces,
                height: h,
                load: tread.load(&cols),
                delta: cols.delta,
                energy,
                stiffness,
                iterations: conv.newton_iterations,
            },
            x,
            convergence: conv,
        })
    }

    fn check_deflection(&self, h: f64) -> Result<(), ModelError> {
        let h_max = self.linear.max_deflection();
        let h_min = self.linear.min_deflection();
        if h.is_nan() || h < h_min || h > h_max {
            return Err(ModelError::Contact(format!(
                "deflection {h:.4e} m must lie in [{h_min:.3e}, {h_max:.4}] m (1e-6 of the tread \
                 radius to half the section height)"
            )));
        }
        Ok(())
    }

    /// The grid of the linear mode for deflection h, widened until the
    /// patch stays off its edge.
    pub fn at_deflection(&self, h: f64) -> Result<Solved, ModelError> {
        self.check_deflection(h)?;
        let hg = self.linear.grid_deflection(h);
        let mut factor = 1.25;
        for _ in 0..6 {
            let grid = self.linear.grid(self.linear.theta_rigid(hg, factor));
            let s = self.solve_grid(&grid, None, h, self.steps)?;
            if !reaches_edge(&s.contact) {
                return Ok(s);
            }
            factor *= 1.5;
        }
        Err(ModelError::Contact(
            "the contact patch keeps reaching the edge of the tread grid".into(),
        ))
    }

    /// Load control: the deflection with `int p dA = F`, Newton on H with
    /// the exact stiffness inside a bracket, each solve continued from the
    /// last on one grid (sized from the first answer), to 1e-9.
    pub fn at_load(&self, load: f64) -> Result<Solved, ModelError> {
        if load.is_nan() || load <= 0.0 {
            return Err(ModelError::Contact(format!(
                "load {load} N must be positive"
            )));
        }
        let h_max = self.linear.max_deflection();
        // the tangent model is stiffer: its deflection is a lower start
        let h_lin = self.linear.at_load(load)?.height;
        let mut h = (1.15 * h_lin).min(0.9 * h_max);
        let mut factor = 1.25;
        'regrid: for _ in 0..6 {
            // one grid for the whole search, sized a little beyond the start
            let hg = self.linear.grid_deflection(1.1 * h);
            let grid = self.linear.grid(self.linear.theta_rigid(hg, factor));
            let mut s = self.solve_grid(&grid, None, h, self.steps)?;
            let (mut lo, mut hi) = (0.0, h_max);
            let mut total = s.convergence.clone();
            for _ in 0..crate::contact::MAX_ITERATIONS {
                if reaches_edge(&s.contact) {
                    factor *= 1.5;
                    continue 'regrid;
                }
                if (s.contact.load / load - 1.0).abs() < 1e-9 {
                    total.final_decrement_J = s.convergence.final_decrement_J;
                    total.final_residual_N = s.convergence.final_residual_N;
                    s.convergence = total;
                    return Ok(s);
                }
                if s.contact.load < load {
                    lo = h;
                } else {
                    hi = h;
                }
                let newton = h + (load - s.contact.load) / s.contact.stiffness;
                h = if newton > lo && newton < hi && s.contact.stiffness > 0.0 {
                    newton
                } else {
                    0.5 * (lo + hi)
                };
                if hi - lo < 1e-12 * h_max {
                    break;
                }
                s = self.solve_grid(&grid, Some((&s.x, s.contact.height)), h, 1)?;
                total.newton_iterations += s.convergence.newton_iterations;
                total.krylov_iterations += s.convergence.krylov_iterations;
                total.steps += 1;
            }
            if s.contact.load < load && h > 0.99 * h_max {
                return Err(ModelError::Contact(format!(
                    "load {load:.1} N needs more than half the section height of deflection \
                     ({h_max:.4} m)"
                )));
            }
            return Err(ModelError::Contact(format!(
                "load {load:.1} N: the deflection search did not converge"
            )));
        }
        Err(ModelError::Contact(
            "the contact patch keeps reaching the edge of the tread grid".into(),
        ))
    }

    /// Ritz coefficients of the loading increment, one vector (3N) per harmonic.
    pub fn increment(&self, x: &[f64]) -> Vec<Vec<f64>> {
        let n3 = 3 * self.linear.design.tire.model.meridional_terms;
        x.chunks(n3)
            .zip(self.x0.chunks(n3))
            .map(|(a, b)| a.iter().zip(b).map(|(p, q)| p - q).collect())
            .collect()
    }
}

fn reaches_edge(c: &Contact) -> bool {
    let nt = c.grid.nt();
    c.forces.iter().any(|x| x.1 == nt && x.2 > 0.0)
}

/// The nonlinear state of stage 1 at arc length 0 <= s <= L: Green strains,
/// curvature changes and the membrane forces per unit deformed length.
pub struct StationState {
    pub green: [f64; 3],
    pub kappa: [f64; 2],
    pub membrane: [f64; 2],
}

/// The stage-1 state at s (coefficients x: 3N, k = 0).
pub fn station_state(d: &Design, x: &[f64], s: f64) -> Result<StationState, ModelError> {
    let n = d.tire.model.meridional_terms;
    let l = d.midline.half_length;
    let xi = (s / l).clamp(0.0, 1.0);
    let b = BasisTables::at(n, vec![xi], vec![1.0]);
    let g = d.midline.point(xi * l);
    let t = Transform::new(&b, &[g], l, 0, &[0.0]);
    let q = gather(&t.forward(x), 0);
    let lam = d.laminate_at(xi * l)?;
    let pt = Point {
        a: lam.a,
        d: lam.d,
        k1: g.k1,
        k2: g.k2(),
        pressure: 0.0,
        n0: [0.0; 2],
    };
    let e = strain::green(&q);
    let sv = pt.membrane(&q);
    let (ls, lt) = ((1.0 + 2.0 * e[0]).sqrt(), (1.0 + 2.0 * e[1]).sqrt());
    Ok(StationState {
        green: e,
        kappa: [q[super::strain::p::KAP_S], q[super::strain::p::KAP_TH]],
        membrane: [sv[0] * ls / lt, sv[1] * lt / ls],
    })
}

/// The `inflate` report of the nonlinear mode: displacements as the linear
/// report gives them (they are exact), membrane forces and cord tensions
/// from the Green strains (forces per unit deformed length).
pub fn inflation_report(
    d: &Design,
    inf: &Inflated,
) -> Result<crate::inflation::InflationReport, ModelError> {
    use crate::laminate::Laminate;
    let mut r = crate::inflation::InflationReport::new(d, &inf.inflation)?;
    let plies = &d.tire.plies;
    let cords = |s: f64, st: &StationState| -> Result<(f64, f64), ModelError> {
        let lam = d.laminate_at(s)?;
        let f: Vec<f64> = (0..plies.count)
            .map(|k| {
                let (z, sign) = Laminate::ply_position(k, plies);
                let e = [
                    st.green[0] + z * st.kappa[0],
                    st.green[1] + z * st.kappa[1],
                    0.0,
                ];
                lam.cord_force(e, sign, plies.gauge)
            })
            .collect();
        Ok((
            f.iter().sum::<f64>() / f.len() as f64,
            f.iter().copied().fold(f64::NEG_INFINITY, f64::max),
        ))
    };
    let l = d.midline.half_length;
    let crown = station_state(d, &inf.x, 0.0)?;
    let bead = station_state(d, &inf.x, l)?;
    let (mean, max) = cords(0.0, &crown)?;
    let f = &mut r.figures;
    f.crown_N_s_N_per_m = crown.membrane[0];
    f.crown_N_theta_N_per_m = crown.membrane[1];
    f.bead_N_s_N_per_m = bead.membrane[0];
    let bp = d.midline.point(l);
    f.bead_tension_N = bead.membrane[0] * bp.phi.sin() * bp.rho;
    f.crown_cord_tension_N = mean;
    f.crown_cord_tension_max_N = max;
    for i in 0..r.profile.s_m.len() {
        let s = r.profile.s_m[i];
        let st = station_state(d, &inf.x, s)?;
        r.profile.N_s_N_per_m[i] = st.membrane[0];
        r.profile.N_theta_N_per_m[i] = st.membrane[1];
        r.profile.cord_tension_N[i] = cords(s, &st)?.0;
    }
    r.kinematics = "nonlinear";
    r.nonlinear = Some(inf.convergence.clone());
    Ok(r)
}

impl NonlinearSolver<'_> {
    /// The A7 report of a nonlinear state (the same figures and meaning as
    /// the linear mode's; displacements are the exact ones).
    pub fn report(&self, s: &Solved) -> Result<crate::loading::LoadReport, ModelError> {
        let mut r = self.linear.report_with(&s.contact, &self.increment(&s.x))?;
        r.kinematics = "nonlinear";
        let mut c = s.convergence.clone();
        c.steps += self.stage1.steps;
        c.newton_iterations += self.stage1.newton_iterations;
        r.nonlinear = Some(c);
        Ok(r)
    }
}
