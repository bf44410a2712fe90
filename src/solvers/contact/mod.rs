//! Contact of the tread with the flat frictionless plane (docs/model.md §8.2-8.4).
//!
//! The tread is a bed of independent columns on a grid of cells over the
//! quarter footprint (s >= 0, theta >= 0; the load is symmetric in both), each
//! a spring of stiffness `E_t dA / q_v` standing for its four mirror images.
//! With the carcass eliminated through the compliance C, the column forces F
//! solve `(K_t^-1 + C_AA) F_A = H_x,A` on the active set A.

pub mod active;
pub mod compliance;
pub mod tread;

use crate::model::design::ModelError;
use crate::numeric::solve::{Cholesky, col, col_mut};
use active::mat_vec;
pub use active::{SetEnd, Solved, active_set};
use compliance::{Compliance, theta_factors};
use faer::Mat;
pub use tread::{TreadStation, TreadSurface};

/// Most contact iterations before giving up.
pub(crate) const MAX_ITERATIONS: usize = 60;

/// The tread column grid: s-stations `[0, cells.., shoulder]` (the first and
/// last only observe) and theta-stations `[0, cells.., theta_max]`.
#[derive(Clone, Debug)]
pub struct Grid {
    pub stations: Vec<TreadStation>,
    pub ds: f64,
    pub theta: Vec<f64>,
    pub dtheta: f64,
    /// theta factors of every theta-station (shared: every solve's
    /// [`Contact`] keeps its grid, and a load search solves several times).
    pub tf: std::sync::Arc<[(Vec<f64>, Vec<f64>)]>,
}

impl Grid {
    pub fn ns(&self) -> usize {
        self.stations.len() - 2
    }
    pub fn nt(&self) -> usize {
        self.theta.len() - 2
    }

    /// The uniform theta cells over [0, theta_max].
    pub(crate) fn with_theta(
        stations: Vec<TreadStation>,
        ds: f64,
        nt: usize,
        theta_max: f64,
        harmonics: usize,
    ) -> Grid {
        let dtheta = theta_max / nt as f64;
        let mut theta = vec![0.0];
        theta.extend((0..nt).map(|j| (j as f64 + 0.5) * dtheta));
        theta.push(theta_max);
        let tf = theta
            .iter()
            .map(|&t| theta_factors(t, harmonics))
            .collect::<Vec<_>>()
            .into();
        Grid {
            stations,
            ds,
            theta,
            dtheta,
            tf,
        }
    }

    /// Rigid intrusion H_x of the plane raised by H (docs/model.md §8.2).
    pub(crate) fn intrusion(&self, surf: &TreadSurface, h: f64, i: usize, j: usize) -> f64 {
        h - (surf.r0 - self.stations[i].rho_t * self.theta[j].cos())
    }

    /// Spring stiffness of cell (i, j), four mirror images together.
    pub fn spring(&self, surf: &TreadSurface, i: usize, j: usize) -> f64 {
        let st = &self.stations[i];
        let c = self.theta[j].cos();
        let area = 4.0 * st.rho_t * c * st.dzt_ds * self.ds * self.dtheta;
        surf.modulus * area / (st.q * c)
    }

    /// The interior cells `(i, j)`, i-major (the order of C's rows).
    pub fn cells(&self) -> Vec<(usize, usize)> {
        let nt = self.nt();
        (1..=self.ns())
            .flat_map(|i| (1..=nt).map(move |j| (i, j)))
            .collect()
    }

    /// Ground-plane area of cell (i, j), four mirror images together.
    pub fn area(&self, i: usize, j: usize) -> f64 {
        let st = &self.stations[i];
        4.0 * st.rho_t * self.theta[j].cos() * st.dzt_ds * self.ds * self.dtheta
    }
}

/// The solved contact state.
#[derive(Clone, Debug)]
pub struct Contact {
    pub grid: Grid,
    /// Upward force of every spring cell `(i, j, F)` (four mirrors together).
    pub forces: Vec<(usize, usize, f64)>,
    /// Rise H of the plane from the inflated tire (the deflection).
    pub height: f64,
    /// Column compression at every station pair, `[i * (nt + 2) + j]`.
    pub delta: Vec<f64>,
    pub load: f64,
    /// Minimised potential of the increment, carcass plus tread.
    pub energy: f64,
    /// dF/dH at fixed contact set.
    pub stiffness: f64,
    pub iterations: usize,
}

/// The factor of `K_t^-1 + C` over an active set, its rows in the order
/// `order` (cells by decreasing rigid intrusion). The iterations of a solve
/// only drop cells, nearly all of them the shallowest of the set, i.e. the
/// last rows: the next set's factor keeps this one's leading block up to the
/// first dropped cell and computes only the rows after it ([`Cholesky::extend`]),
/// where a fresh factorisation per iteration cost 3x more.
#[derive(Clone)]
struct SetFactor {
    order: Vec<usize>,
    factor: Cholesky,
}

impl SetFactor {
    /// The factor over `set` (sorted cell indices), from `prev`'s where it
    /// can: the rows of `prev.order` up to its first cell not in `set` are
    /// kept, the rest of `set` follows in decreasing intrusion `hx`.
    fn over(
        sys: &System,
        hx: &[f64],
        set: &[usize],
        prev: Option<SetFactor>,
    ) -> Result<SetFactor, ModelError> {
        let mut member = vec![false; sys.cells.len()];
        set.iter().for_each(|&p| member[p] = true);
        let keep = prev.as_ref().map_or(0, |f| {
            f.order
                .iter()
                .position(|&p| !member[p])
                .unwrap_or(f.order.len())
        });
        let mut order: Vec<usize> = prev.as_ref().map_or(vec![], |f| f.order[..keep].to_vec());
        order.iter().for_each(|&p| member[p] = false);
        let mut rest: Vec<usize> = set.iter().copied().filter(|&p| member[p]).collect();
        rest.sort_by(|&a, &b| hx[b].total_cmp(&hx[a]).then(a.cmp(&b)));
        order.extend(&rest);
        let (c, springs) = (&sys.c, &sys.springs);
        let m = rest.len();
        // the new rows against the kept ones, and among themselves, gathered
        // from C's contiguous columns
        let mut a21 = Mat::<f64>::zeros(m, keep);
        let mut a22 = Mat::<f64>::zeros(m, m);
        for (b, &pb) in order.iter().enumerate() {
            let src = col(c, pb);
            let (dst, row0) = if b < keep {
                (col_mut(&mut a21, b), 0)
            } else {
                (col_mut(&mut a22, b - keep), b - keep)
            };
            // lower triangle only: the factor reads no more
            for (r, &pa) in rest.iter().enumerate().skip(row0) {
                dst[r] = src[pa];
            }
            if b >= keep {
                dst[b - keep] += 1.0 / springs[pb];
            }
        }
        let not_pd = |_| ModelError::NotPositiveDefinite { stage: "contact" };
        let factor = match prev {
            Some(f) if keep > 0 => f.factor.extend(keep, a21.as_ref(), a22),
            _ => Cholesky::factor(a22),
        }
        .map_err(not_pd)?;
        Ok(SetFactor { order, factor })
    }

    /// The forces `F` (every cell, zero off the set).
    fn solve(&self, hx: &[f64], np: usize) -> Vec<f64> {
        let mut x = Mat::from_fn(self.order.len(), 1, |a, _| hx[self.order[a]]);
        self.factor.solve_in_place(x.as_mut());
        let mut f = vec![0.0; np];
        for (a, &p) in self.order.iter().enumerate() {
            f[p] = x[(a, 0)];
        }
        f
    }

    /// `sum dF/dH` at this set: every intrusion grows with H alike.
    fn stiffness(&self) -> f64 {
        let mut x = Mat::from_fn(self.order.len(), 1, |_, _| 1.0);
        self.factor.solve_in_place(x.as_mut());
        x.col(0).iter().sum()
    }

    /// Its cells, sorted.
    fn set(&self) -> Vec<usize> {
        let mut s = self.order.clone();
        s.sort_unstable();
        s
    }
}

/// Factors of settled active sets kept per grid ([`System`]): only the
/// settled ones, so that a solve's memory does not grow with its iterations.
const FACTORS_KEPT: usize = 2;

/// What every solve on one grid shares, whatever the deflection: the
/// compliance over its cells, the spring stiffnesses, and the factors of
/// the active sets met so far (a load-controlled solve passes the same grid
/// and often the same sets several times).
pub struct System {
    pub grid: Grid,
    /// theta factors of the cell angles, `Compliance::theta_matrix`.
    t: Mat<f64>,
    /// C over the cells (i-major).
    c: Mat<f64>,
    springs: Vec<f64>,
    cells: Vec<(usize, usize)>,
    factors: std::sync::Mutex<Vec<(Vec<usize>, SetFactor)>>,
    /// The factor of the first set of the latest solve on this grid. The
    /// intrusions at any deflection differ by a constant (A5.4), so every
    /// solve orders the cells alike and the next solve's first set, the
    /// cells with `hx > 0`, is a prefix of this one's order or extends it.
    start: std::sync::Mutex<Option<SetFactor>>,
}

/// C over the interior cells of `grid` (i-major, [`Compliance::cells`]).
pub(crate) fn cell_compliance(comp: &Compliance, grid: &Grid) -> Mat<f64> {
    // Compliance::cells needs the uniform cells of Grid::with_theta
    debug_assert!((grid.theta[1] - 0.5 * grid.dtheta).abs() <= 1e-12 * grid.dtheta);
    let np = grid.ns() * grid.nt();
    let mut c = SPARE_C
        .with_borrow_mut(|spare| {
            let at = spare.iter().position(|m| m.nrows() == np)?;
            Some(spare.swap_remove(at))
        })
        .unwrap_or_else(|| Mat::zeros(np, np));
    comp.cells_into(grid.ns(), grid.nt(), grid.dtheta, &mut c);
    c
}

thread_local! {
    /// C matrices of dropped [`System`]s, for the next one on this thread
    /// ([`cell_compliance`] overwrites every entry): a fresh 192 x 192 per
    /// design was zeroed and brought into the cache anew, 2 % of a sweep.
    static SPARE_C: std::cell::RefCell<Vec<Mat<f64>>> = const { std::cell::RefCell::new(Vec::new()) };
}

impl Drop for System {
    fn drop(&mut self) {
        let c = std::mem::replace(&mut self.c, Mat::new());
        SPARE_C.with_borrow_mut(|spare| {
            // a load search keeps a few systems alive at once; two spares
            // serve the next design
            if spare.len() < 2 {
                spare.push(c);
            }
        });
    }
}

impl System {
    pub fn new(comp: &Compliance, surf: &TreadSurface, grid: Grid) -> System {
        let c = cell_compliance(comp, &grid);
        System::with_cells(comp, surf, grid, c)
    }

    /// The system of a grid whose cell compliance `c` (i-major, what
    /// [`Compliance::cells`] gives) was formed elsewhere: by a device, from
    /// the same s-blocks.
    pub fn with_cells(comp: &Compliance, surf: &TreadSurface, grid: Grid, c: Mat<f64>) -> System {
        let (ns, nt) = (grid.ns(), grid.nt());
        assert_eq!(
            (c.nrows(), c.ncols()),
            (ns * nt, ns * nt),
            "cell compliance shape"
        );
        let cells = grid.cells();
        let t = comp.theta_matrix(&grid.tf[1..=nt].iter().collect::<Vec<_>>());
        let springs: Vec<f64> = cells
            .iter()
            .map(|&(i, j)| grid.spring(surf, i, j))
            .collect();
        System {
            grid,
            t,
            c,
            springs,
            cells,
            factors: std::sync::Mutex::new(vec![]),
            start: std::sync::Mutex::new(None),
        }
    }
}

/// Contact mode of the solve.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Mode {
    /// Pointwise, F >= 0, active set iterated to consistency.
    Unilateral,
    /// Every cell of the grid in contact (the seed's rectangle).
    Rectangle,
}

/// Solve the contact on a grid for the plane raised by `h`.
pub fn solve(
    comp: &Compliance,
    surf: &TreadSurface,
    grid: Grid,
    h: f64,
    mode: Mode,
) -> Result<Contact, ModelError> {
    solve_system(comp, surf, &System::new(comp, surf, grid), h, mode)
}

/// [`solve`] on a grid whose [`System`] is already built.
pub(crate) fn solve_system(
    comp: &Compliance,
    surf: &TreadSurface,
    sys: &System,
    h: f64,
    mode: Mode,
) -> Result<Contact, ModelError> {
    let grid = &sys.grid;
    let (cells, c, springs, t) = (&sys.cells, &sys.c, &sys.springs, &sys.t);
    let np = cells.len();
    let hx: Vec<f64> = cells
        .iter()
        .map(|&(i, j)| grid.intrusion(surf, h, i, j))
        .collect();
    let mut active: Vec<usize> = match mode {
        Mode::Rectangle => (0..np).collect(),
        Mode::Unilateral => (0..np).filter(|&p| hx[p] > 0.0).collect(),
    };
    let mut iterations = 0;
    // the factor of the set being solved, carried from one iteration to the
    // next, and from the latest solve on this grid to the first iteration
    let mut factor: Option<SetFactor> = sys.start.lock().unwrap_or_else(|e| e.into_inner()).clone();
    // the forces, dF/dH and, once computed, C f
    let (f, stiffness, cf) = loop {
        iterations += 1;
        if active.is_empty() {
            break (vec![0.0; np], 0.0, None);
        }
        // the settled set of an earlier solve on this grid (the deflection
        // search of a load comes back to it): the same matrix, so its factor
        let known = {
            let known = sys.factors.lock().unwrap_or_else(|e| e.into_inner());
            known
                .iter()
                .find(|(set, _)| *set == active)
                .map(|(_, f)| f.clone())
        };
        let fresh = known.is_none();
        let sf = match known {
            Some(f) => f,
            None => SetFactor::over(sys, &hx, &active, factor.take())?,
        };
        if iterations == 1 && fresh {
            *sys.start.lock().unwrap_or_else(|e| e.into_inner()) = Some(sf.clone());
        }
        let f = sf.solve(&hx, np);
        // compression everywhere; the consistent set is {delta > 0}
        let cf = (mode == Mode::Unilateral).then(|| mat_vec(c, &f));
        let settled = cf.as_ref().is_none_or(|cf| {
            let next: Vec<usize> = (0..np).filter(|&p| hx[p] - cf[p] > 0.0).collect();
            let same = next == active;
            if !same {
                active = next;
            }
            same
        });
        if settled {
            // dF/dH only at the set that settled (its own solve: the
            // iterations before need F alone)
            let df = sf.stiffness();
            if fresh {
                let mut known = sys.factors.lock().unwrap_or_else(|e| e.into_inner());
                if known.len() >= FACTORS_KEPT {
                    known.remove(0);
                }
                known.push((sf.set(), sf));
            }
            break (f, df, cf);
        }
        factor = Some(sf);
        if iterations >= MAX_ITERATIONS {
            return Err(ModelError::Contact(format!(
                "the unilateral contact set did not settle in {MAX_ITERATIONS} iterations \
                 (deflection {h:.5} m); try contact = \"seed\" or a finer tread grid"
            )));
        }
    };
    let cf = cf.unwrap_or_else(|| mat_vec(c, &f));
    let solved = Solved {
        forces: f,
        cf,
        stiffness,
        iterations,
    };
    Ok(contact_of(comp, surf, grid, (t, springs), &hx, h, solved))
}

/// The [`Contact`] of a solve on `grid` (theta factors `t` of its cells and
/// their springs, intrusions `hx` at the plane raised by `h`): load,
/// energy, and the column compression at the cells and along the
/// observation lines.
pub(crate) fn contact_of(
    comp: &Compliance,
    surf: &TreadSurface,
    grid: &Grid,
    (t, springs): (&Mat<f64>, &[f64]),
    hx: &[f64],
    h: f64,
    solved: Solved,
) -> Contact {
    let (ns, nt) = (grid.ns(), grid.nt());
    let Solved {
        forces: f,
        cf,
        stiffness,
        iterations,
    } = solved;
    let cells = grid.cells();
    let np = cells.len();
    let load: f64 = f.iter().sum();
    let energy = 0.5 * (0..np).map(|p| f[p] * cf[p]).sum::<f64>()
        + (0..np).map(|p| 0.5 * f[p] * f[p] / springs[p]).sum::<f64>();
    let forces: Vec<(usize, usize, f64)> = cells
        .iter()
        .zip(&f)
        .map(|(&(i, j), &fv)| (i, j, fv))
        .collect();
    // compression at the cells, and along the observation lines (centre
    // line s = 0, theta = 0, the shoulder and theta_max)
    let mt = nt + 2;
    let mut delta = vec![f64::NAN; (ns + 2) * mt];
    for (p, &(i, j)) in cells.iter().enumerate() {
        delta[i * mt + j] = hx[p] - cf[p];
    }
    let all_theta = comp.theta_matrix(&grid.tf.iter().collect::<Vec<_>>());
    // theta amplitudes of each cell row's forces, y_i2 = T f_i2; the
    // displacement at station i is then left^T sum_i2 D_ii2 y_i2
    let nk2 = t.nrows();
    let y: Vec<Option<Vec<f64>>> = (1..=ns)
        .map(|i2| {
            let fi = &f[(i2 - 1) * nt..i2 * nt];
            if fi.iter().all(|&v| v == 0.0) {
                return None;
            }
            Some(
                (0..nk2)
                    .map(|r| (0..nt).map(|j| t[(r, j)] * fi[j]).sum::<f64>())
                    .collect(),
            )
        })
        .collect();
    let mut z = vec![0.0; nk2];
    for i in 0..ns + 2 {
        // all angles on the crown and shoulder lines, the two ends elsewhere
        let full = i == 0 || i == ns + 1;
        let js: Vec<usize> = if full {
            (0..mt).collect()
        } else {
            vec![0, nt + 1]
        };
        z.iter_mut().for_each(|v| *v = 0.0);
        for (i2, yi) in y.iter().enumerate() {
            if let Some(yi) = yi {
                comp.apply(i, i2 + 1, yi, &mut z);
            }
        }
        for &j in &js {
            let disp = (0..nk2).map(|r| all_theta[(r, j)] * z[r]).sum::<f64>();
            delta[i * mt + j] = grid.intrusion(surf, h, i, j) - disp;
        }
    }
    Contact {
        grid: grid.clone(),
        forces,
        height: h,
        delta,
        load,
        energy,
        stiffness,
        iterations,
    }
}
