//! Newton solves of the geometrically nonlinear mode (docs/model.md §11).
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

use super::field::Grid as QGrid;
use crate::model::basis::BasisTables;
use crate::model::design::{Design, ModelError};
use crate::solvers::contact::{Contact, Grid};
use crate::solvers::inflation::{Convergence, Inflation};
use faer::prelude::*;
use faer::{Mat, Side};

use super::pcg::{Preconditioner, line_search, pcg};
use super::potential::{Columns, Shell, Tread, dot, gather};

/// Newton iterations per step before giving up.
pub(crate) const MAX_NEWTON: usize = 30;
/// CG iterations per Newton step before giving up on the step's accuracy.
pub(crate) const MAX_KRYLOV: usize = 400;
/// Smallest relative CG tolerance (inexact Newton forcing term).
const ETA: f64 = 1e-6;
/// Converged when the Newton decrement r . M^-1 r is below this fraction of
/// the pressure work of inflation (about 1e-10 relative in the displacement).
const DECREMENT: f64 = 1e-20;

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
pub(crate) const INFLATION_STEPS: usize = 4;

/// Stage 1 (A10): Newton at k = 0, the dense 2N tangent from exact
/// tangent-vector products.
pub fn inflate(d: &Design, basis: &BasisTables) -> Result<Inflated, ModelError> {
    inflate_from(d, basis, &crate::solvers::inflation::inflate(d, basis)?)
}

/// [`inflate`] given the design's linear inflation `lin`, whose pressure
/// work sets the decrement's scale (a sweep passes the one its batch solved).
pub(crate) fn inflate_from(
    d: &Design,
    basis: &BasisTables,
    lin: &Inflation,
) -> Result<Inflated, ModelError> {
    let n = basis.terms;
    let p = d.tire.pressure;
    let mut shell = Shell::new(basis, &d.nodes, p, 0, 1, None);
    let mut x = vec![0.0; 3 * n];
    let mut conv = Convergence {
        steps: INFLATION_STEPS,
        ..Convergence::default()
    };
    // the linear inflation's pressure work sets the decrement's scale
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
            crate::numeric::simd::settle();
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
    pub linear: crate::solvers::loading::LoadSolver<'a>,
    pub shell: Shell,
    /// Inflated state, all harmonics (only k = 0 nonzero).
    pub x0: Vec<f64>,
    pub stage1: Convergence,
    pub energy_scale: f64,
    pub steps: usize,
    /// The most Newton iterations a load step may take before it is halved
    /// ([`MAX_NEWTON`]; a test lowers it to exercise the halving).
    pub newton_limit: usize,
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
        let m = crate::model::energy::assemble(
            basis,
            &design.nodes,
            &crate::solvers::loading::stage2_terms(design, &inf.inflation),
            crate::model::energy::Scope::All,
        );
        Self::with_matrices(design, basis, inf, &m)
    }

    /// From the nonlinear inflated state and the stage-2 matrices about it
    /// ([`crate::solvers::loading::stage2_terms`] of `inf.inflation`): a
    /// sweep's batch assembles them on its backend.
    pub(crate) fn with_matrices(
        design: &'a Design,
        basis: &BasisTables,
        inf: Inflated,
        m: &crate::model::energy::HarmonicMatrices,
    ) -> Result<NonlinearSolver<'a>, ModelError> {
        let linear =
            crate::solvers::loading::LoadSolver::with_matrices(design, inf.inflation.clone(), m)?;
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
            newton_limit: MAX_NEWTON,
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
        for _ in 0..self.newton_limit {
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
    pub(crate) fn solve_grid(
        &self,
        grid: &Grid,
        start: Option<(&[f64], f64)>,
        h: f64,
        steps: usize,
    ) -> Result<Solved, ModelError> {
        self.solve_grid_with(grid, start, h, steps, true)
    }

    /// [`Self::solve_grid`], the stiffness (one more CG solve) optional.
    pub(crate) fn solve_grid_with(
        &self,
        grid: &Grid,
        start: Option<(&[f64], f64)>,
        h: f64,
        steps: usize,
        stiffness: bool,
    ) -> Result<Solved, ModelError> {
        let d = self.linear.design;
        let tread = Tread::new(d, grid, &self.linear.surface, &self.x0);
        let c = crate::solvers::contact::cell_compliance(&self.linear.compliance, grid);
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
            for _ in 0..crate::solvers::contact::MAX_ITERATIONS {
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
    pub(crate) fn increment(&self, x: &[f64]) -> Vec<Vec<f64>> {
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
