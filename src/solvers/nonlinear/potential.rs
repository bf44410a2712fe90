//! The total potential of the nonlinear mode on its quadrature grid
//! (docs/model.md §11.1-11.3): the shell part (Green-strain membrane,
//! bending, follower pressure) and the one-sided tread springs, with their
//! gradients and tangent products.

use super::field::{Grid as QGrid, Transform};
use super::strain::{self, NP, P, Point};
use crate::model::basis::BasisTables;
use crate::model::design::Design;
use crate::model::energy::NodeTable;
use crate::solvers::contact::Grid;

pub(super) fn gather(g: &QGrid, at: usize) -> P {
    std::array::from_fn(|i| g[i][at])
}

pub(super) fn dot(a: &[f64], b: &[f64]) -> f64 {
    a.iter().zip(b).map(|(x, y)| x * y).sum()
}

/// The shell part of the potential: Green-strain membrane, A3 bending and
/// the follower pressure, on Gauss nodes x M theta points.
pub struct Shell {
    pub t: Transform,
    pub(super) pts: Vec<Point>,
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

    pub(crate) fn gradient(&self, g: &QGrid) -> Vec<f64> {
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
    pub(crate) fn hessian_vec(&self, g: &QGrid, dx: &[f64]) -> Vec<f64> {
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
    pub(super) spring: Vec<f64>,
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
        surface: &crate::solvers::contact::TreadSurface,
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

    pub(crate) fn gradient(&self, c: &Columns) -> Vec<f64> {
        self.scatter(|at| self.spring[at] * c.delta[at].max(0.0), c)
    }

    /// Tangent of the tread term on the contact set of c: `k (g g^T + delta
    /// hess(delta))` per column, exact (the rotation of n_hat included).
    pub(crate) fn hessian_vec(&self, c: &Columns, dx: &[f64]) -> Vec<f64> {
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
    pub(crate) fn height_derivative(&self, c: &Columns) -> Vec<f64> {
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

    pub(crate) fn active_springs(&self, c: &Columns) -> f64 {
        (0..c.delta.len())
            .filter(|&at| c.delta[at] > 0.0)
            .map(|at| self.spring[at])
            .sum()
    }
}

impl Shell {
    /// Set the follower pressure (stage 1 steps it up).
    pub(crate) fn set_pressure(&mut self, p: f64) {
        self.pts.iter_mut().for_each(|pt| pt.pressure = p);
    }
}
