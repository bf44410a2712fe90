//! The loading solver of one inflated design: deflection control, load
//! control and the seed's rectangle, on the harmonic factors and the tread
//! compliance computed once per design (docs/model.md §8).

use crate::model::basis::BasisTables;
use crate::model::design::{Design, ModelError};
use crate::model::energy::{self, EnergyTerms};
use crate::model::geometry::MidlinePoint;
use crate::model::tire::ContactMode;
use crate::solvers::contact::compliance::Compliance;
use crate::solvers::contact::{
    self, Contact, Grid, Mode, SetEnd, Solved, TreadStation, TreadSurface,
};
use crate::solvers::inflation::{Inflation, InflationFigures, inflate};

/// A design inflated and ready to be loaded: harmonic factors and tread
/// compliance blocks are computed once, every deflection reuses them.
pub struct LoadSolver<'a> {
    pub design: &'a Design,
    pub inflation: Inflation,
    pub surface: TreadSurface,
    pub compliance: Compliance,
    /// Tread s-stations: crown (observer), cell centres, shoulder (observer).
    pub stations: Vec<TreadStation>,
    pub ds: f64,
    /// The inflation figures, reported with every load.
    pub inflated: InflationFigures,
    /// The contact systems of the grids solved on so far, by half-angle
    /// (bits): a load-controlled solve comes back to the same grids.
    systems: std::sync::Mutex<Vec<(u64, std::sync::Arc<contact::System>)>>,
    /// A contact solved ahead on the first grid (by a device), until the
    /// solve it stands for takes it.
    ahead: std::sync::Mutex<Option<(Grid, f64, Solved, SetEnd)>>,
    /// Whether a contact solved ahead was not the answer (not settled, or
    /// the patch reached its grid's edge): the CPU finished the solve.
    missed: std::sync::atomic::AtomicBool,
}

/// The tread of an inflated design: its surface and its s-stations (crown
/// observer, cell centres, shoulder observer) with their midline points,
/// where the compliance is formed.
pub struct Tread {
    pub surface: TreadSurface,
    pub stations: Vec<TreadStation>,
    pub points: Vec<MidlinePoint>,
    /// The cells' width in s.
    pub ds: f64,
}

impl Tread {
    pub fn new(design: &Design, inflation: &Inflation) -> Result<Tread, ModelError> {
        let surface = TreadSurface::new(design, inflation)?;
        let ns = design.tire.model.tread_cells_s;
        let ds = surface.shoulder_s / ns as f64;
        let mut s_at = vec![0.0];
        s_at.extend((0..ns).map(|i| (i as f64 + 0.5) * ds));
        s_at.push(surface.shoulder_s);
        let stations = s_at
            .iter()
            .map(|&s| surface.station(design, inflation, s))
            .collect::<Result<Vec<_>, _>>()?;
        let points = s_at.iter().map(|&s| design.midline.point(s)).collect();
        Ok(Tread {
            surface,
            stations,
            points,
            ds,
        })
    }

    /// The unilateral grid of the first contact solve of a load case, as
    /// [`LoadSolver::at_deflection`] or [`LoadSolver::at_load`] will size it
    /// (to the bit: a device can form its compliance ahead); None where that
    /// solve is not on such a grid (the seed's rectangle, a deflection out
    /// of range).
    pub fn first_grid(&self, design: &Design, start: Start) -> Option<Grid> {
        if design.tire.model.contact != ContactMode::Unilateral {
            return None;
        }
        let r0 = self.surface.r0;
        let h_max = max_deflection(design, r0);
        let h = match start {
            Start::Deflection(h) => h,
            Start::Load => LOAD_START * h_max,
        };
        if !(h >= min_deflection(r0) && h <= h_max) {
            return None;
        }
        let theta = theta_rigid(r0, grid_deflection(r0, h), FIRST_REACH);
        Some(grid_of(design, self.stations.clone(), self.ds, theta))
    }

    /// The rigid intrusions at deflection `h` and the spring stiffnesses
    /// of `grid`'s cells (i-major): what a contact solve on it starts from,
    /// as [`contact::solve_system`] computes them.
    pub fn intrusions(&self, grid: &Grid, h: f64) -> (Vec<f64>, Vec<f64>) {
        intrusions_of(&self.surface, grid, h)
    }
}

/// [`Tread::intrusions`] on a tread surface.
fn intrusions_of(surface: &TreadSurface, grid: &Grid, h: f64) -> (Vec<f64>, Vec<f64>) {
    grid.cells()
        .into_iter()
        .map(|(i, j)| (grid.intrusion(surface, h, i, j), grid.spring(surface, i, j)))
        .unzip()
}

/// What a device formed ahead on a design's first grid
/// ([`Tread::first_grid`]): its cell compliance, or the contact solved on
/// it at the first deflection (its cell compliance then stayed there).
pub struct Ahead {
    pub grid: Grid,
    pub cells: Option<faer::Mat<f64>>,
    /// The deflection and the contact solved there.
    pub contact: Option<(f64, Solved, SetEnd)>,
}

/// How a load case starts its first contact solve ([`Tread::first_grid`]).
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Start {
    /// At this deflection.
    Deflection(f64),
    /// At a load: from [`LOAD_START`] of the largest deflection.
    Load,
}

/// A load-controlled solve's first deflection, a share of the largest:
/// tires work at 10-35 % of it, and from there one power-law step usually
/// lands within the 0.1 % of its first phase.
const LOAD_START: f64 = 0.25;

/// The first unilateral grid reaches where the rigid plane would cut the
/// tread at this many times the deflection (each widening 1.5x more).
const FIRST_REACH: f64 = 1.25;

/// The unilateral grid over `[0, theta_max]` of a design's tread stations.
fn grid_of(design: &Design, stations: Vec<TreadStation>, ds: f64, theta_max: f64) -> Grid {
    let m = &design.tire.model;
    Grid::with_theta(stations, ds, m.tread_cells_theta, theta_max, m.harmonics)
}

/// Half-angle where the rigid plane raised by `h` cuts a tread surface of
/// radius `r0` at a depth `factor h`.
fn theta_rigid(r0: f64, h: f64, factor: f64) -> f64 {
    ((r0 - factor * h) / r0).clamp(-1.0, 1.0).acos()
}

/// The deflection that sizes the unilateral grid: h rounded up on a
/// ladder of ratio 2^(1/4) from R0/1000. Between rungs the grid is fixed,
/// so the discrete potential is a smooth function of h there and
/// F = dPi*/dH holds to round-off (A9.4); across a rung the results move
/// by the grid's discretisation error only.
fn grid_deflection(r0: f64, h: f64) -> f64 {
    let base = 1e-3 * r0;
    let step = 0.25 * std::f64::consts::LN_2;
    base * (((h / base).ln() / step).ceil() * step).exp()
}

/// The smallest deflection solved on a tread surface of radius `r0`
/// ([`LoadSolver::min_deflection`]).
fn min_deflection(r0: f64) -> f64 {
    1e-6 * r0
}

/// The largest deflection solved: half the section height (tread surface
/// of radius `r0` to bead). Tires work at 10-35 % of it; a linear shell is
/// meaningless near bottoming out.
fn max_deflection(design: &Design, r0: f64) -> f64 {
    let bead = design.midline.point(design.midline.half_length).rho;
    0.5 * (r0 - bead)
}

/// Contact systems kept per design (one grid is ~300 kB).
const SYSTEMS_KEPT: usize = 8;

/// The energy terms of stage 2: the prestress of the design's own stage 1
/// and the pressure's second-order work (A5.2, A5.3), unless `prestress` is off.
pub fn stage2_terms<'i>(design: &Design, inflation: &'i Inflation) -> EnergyTerms<'i> {
    let prestress = design.tire.model.prestress;
    EnergyTerms {
        prestress: prestress.then_some(inflation.n0.as_slice()),
        pressure_v2: if prestress { design.tire.pressure } else { 0.0 },
    }
}

impl<'a> LoadSolver<'a> {
    pub fn new(design: &'a Design, basis: &BasisTables) -> Result<LoadSolver<'a>, ModelError> {
        let inflation = inflate(design, basis)?;
        let m = energy::assemble(
            basis,
            &design.nodes,
            &stage2_terms(design, &inflation),
            energy::Scope::All,
        );
        Self::with_matrices(design, inflation, &m)
    }

    /// From the inflated state and the stage-2 matrices assembled (by any
    /// backend) from [`stage2_terms`] at scope `All`.
    pub(crate) fn with_matrices(
        design: &'a Design,
        inflation: Inflation,
        m: &energy::HarmonicMatrices,
    ) -> Result<LoadSolver<'a>, ModelError> {
        let tread = Tread::new(design, &inflation)?;
        let compliance = Compliance::new(
            m,
            design.tire.model.harmonics,
            &tread.points,
            design.midline.half_length,
        );
        Self::with_compliance(design, inflation, tread, compliance, None)
    }

    /// From the inflated state, its [`Tread`] and the compliance of its
    /// stations however it was computed (from the matrices, or by a device
    /// that factored the blocks where it assembled them), and optionally
    /// what that device formed on the first grid ([`Ahead`]): the solves
    /// on that grid use its cell compliance, the solve at its deflection
    /// its contact.
    pub(crate) fn with_compliance(
        design: &'a Design,
        inflation: Inflation,
        tread: Tread,
        compliance: Result<Compliance, ModelError>,
        first: Option<Ahead>,
    ) -> Result<LoadSolver<'a>, ModelError> {
        let compliance = compliance.map_err(|e| unstable(e, design, &inflation))?;
        let inflated = InflationFigures::new(design, &inflation)?;
        let Tread {
            surface,
            stations,
            ds,
            ..
        } = tread;
        let (mut systems, mut ahead) = (vec![], None);
        if let Some(first) = first {
            let key = first
                .grid
                .theta
                .last()
                .expect("a grid has its ends")
                .to_bits();
            if let Some((h, solved, end)) = first.contact {
                ahead = Some((first.grid.clone(), h, solved, end));
            }
            if let Some(c) = first.cells {
                let sys = contact::System::with_cells(&compliance, &surface, first.grid, c);
                systems.push((key, std::sync::Arc::new(sys)));
            }
        }
        Ok(LoadSolver {
            inflated,
            design,
            inflation,
            surface,
            compliance,
            stations,
            ds,
            systems: std::sync::Mutex::new(systems),
            ahead: std::sync::Mutex::new(ahead),
            missed: std::sync::atomic::AtomicBool::new(false),
        })
    }

    /// Contact on the grid of half-angle `theta_max` for the plane raised
    /// by `h`, the grid's system built once per design.
    fn contact_on(&self, theta_max: f64, h: f64, mode: Mode) -> Result<Contact, ModelError> {
        let key = theta_max.to_bits();
        let known = {
            let systems = self.systems.lock().unwrap_or_else(|e| e.into_inner());
            systems
                .iter()
                .find(|(k, _)| *k == key)
                .map(|(_, s)| s.clone())
        };
        let sys = match known {
            Some(s) => s,
            None => {
                let s = std::sync::Arc::new(contact::System::new(
                    &self.compliance,
                    &self.surface,
                    self.grid(theta_max),
                ));
                let mut systems = self.systems.lock().unwrap_or_else(|e| e.into_inner());
                if systems.len() >= SYSTEMS_KEPT {
                    systems.remove(0);
                }
                systems.push((key, s.clone()));
                s
            }
        };
        contact::solve_system(&self.compliance, &self.surface, &sys, h, mode)
    }

    /// The contact solved ahead on the grid of half-angle `theta_max` at
    /// deflection `h`, if that is the one there is (taken: it answers one
    /// solve). One that did not settle is dropped and counted as missed:
    /// the CPU solves instead, and fails as the CPU fails.
    fn take_ahead(&self, theta_max: f64, h: f64) -> Option<Contact> {
        let mut ahead = self.ahead.lock().unwrap_or_else(|e| e.into_inner());
        let fits = ahead.as_ref().is_some_and(|(g, h0, ..)| {
            g.theta.last().map(|t| t.to_bits()) == Some(theta_max.to_bits())
                && h0.to_bits() == h.to_bits()
        });
        if !fits {
            return None;
        }
        let (grid, _, solved, end) = ahead.take()?;
        if end != SetEnd::Settled {
            self.missed
                .store(true, std::sync::atomic::Ordering::Relaxed);
            return None;
        }
        let (hx, springs) = intrusions_of(&self.surface, &grid, h);
        let nt = grid.nt();
        let t = self
            .compliance
            .theta_matrix(&grid.tf[1..=nt].iter().collect::<Vec<_>>());
        let c = contact::contact_of(
            &self.compliance,
            &self.surface,
            &grid,
            (&t, &springs),
            &hx,
            h,
            solved,
        );
        Some(c)
    }

    /// Whether a contact solved ahead was not the answer and the CPU
    /// finished the solve it stood for.
    pub(crate) fn missed_ahead(&self) -> bool {
        self.missed.load(std::sync::atomic::Ordering::Relaxed)
    }

    pub(crate) fn grid(&self, theta_max: f64) -> Grid {
        grid_of(self.design, self.stations.clone(), self.ds, theta_max)
    }

    /// Half-angle where the rigid plane raised by `h` cuts the tread surface
    /// at a depth `factor h`.
    pub(crate) fn theta_rigid(&self, h: f64, factor: f64) -> f64 {
        theta_rigid(self.surface.r0, h, factor)
    }

    /// The deflection that sizes the unilateral grid ([`grid_deflection`]).
    pub(crate) fn grid_deflection(&self, h: f64) -> f64 {
        grid_deflection(self.surface.r0, h)
    }

    /// The largest deflection solved: half the section height (tread surface
    /// to bead). Tires work at 10-35 % of it; a linear shell is meaningless
    /// near bottoming out.
    pub fn max_deflection(&self) -> f64 {
        max_deflection(self.design, self.surface.r0)
    }

    /// The smallest deflection solved: 1e-6 of the tread radius. Below it
    /// the patch half-angle (about sqrt(2 h / R0)) is lost in the rounding of
    /// cos(theta) and the footprint would be NaN.
    pub fn min_deflection(&self) -> f64 {
        min_deflection(self.surface.r0)
    }

    /// Solve for the plane raised by deflection `h` (from the inflated tire).
    pub fn at_deflection(&self, h: f64) -> Result<Contact, ModelError> {
        self.solve_on(h, self.grid_deflection(h))
    }

    /// Solve at deflection h on the unilateral grid sized for deflection `hg`.
    pub(crate) fn solve_on(&self, h: f64, hg: f64) -> Result<Contact, ModelError> {
        let h_max = self.max_deflection();
        let h_min = self.min_deflection();
        let inch = |v: f64| v / 0.0254;
        if h.is_nan() || h <= 0.0 || h > h_max {
            return Err(ModelError::Contact(format!(
                "deflection {h:.4} m ({:.4} in) must be positive and at most half the section \
                 height ({h_max:.4} m, {:.4} in): a linear shell says nothing beyond",
                inch(h),
                inch(h_max)
            )));
        }
        if h < h_min {
            return Err(ModelError::Contact(format!(
                "deflection {h:.3e} m ({:.3e} in) is below the smallest solved, 1e-6 of the \
                 tread radius ({h_min:.3e} m): the contact patch would be narrower than \
                 round-off",
                inch(h)
            )));
        }
        match self.design.tire.model.contact {
            ContactMode::Unilateral => {
                // the patch stays near the rigid intersection; widen the grid
                // if contact reaches its edge
                let mut factor = FIRST_REACH;
                for _ in 0..6 {
                    let theta = self.theta_rigid(hg, factor);
                    let (c, ahead) = match self.take_ahead(theta, h) {
                        Some(c) => (c, true),
                        None => (self.contact_on(theta, h, Mode::Unilateral)?, false),
                    };
                    let nt = c.grid.nt();
                    let edge = c.forces.iter().any(|x| x.1 == nt && x.2 > 0.0);
                    if !edge {
                        return Ok(c);
                    }
                    if ahead {
                        self.missed
                            .store(true, std::sync::atomic::Ordering::Relaxed);
                    }
                    factor *= 1.5;
                }
                Err(ModelError::Contact(
                    "the contact patch keeps reaching the edge of the tread grid".into(),
                ))
            }
            ContactMode::Seed => {
                // the rectangle moves with h: dF/dH by central difference
                let mut c = self.seed_rectangle(h)?;
                let dh = 0.005 * h;
                let (lo, hi) = (self.seed_rectangle(h - dh)?, self.seed_rectangle(h + dh)?);
                c.stiffness = (hi.load - lo.load) / (2.0 * dh);
                Ok(c)
            }
        }
    }

    /// The seed's rectangle: full tread width, half-angle theta_c iterated
    /// until the mean column pressure across the width at the edge vanishes
    /// (regula falsi, Illinois variant).
    fn seed_rectangle(&self, h: f64) -> Result<Contact, ModelError> {
        let edge_pressure = |c: &Contact| {
            let (ns, nt) = (c.grid.ns(), c.grid.nt());
            let tc = c.grid.theta[nt + 1];
            (1..=ns)
                .map(|i| {
                    let st = &c.grid.stations[i];
                    self.surface.modulus * c.delta[i * (nt + 2) + nt + 1] / (st.q * tc.cos())
                })
                .sum::<f64>()
                / ns as f64
        };
        let solve = |tc: f64| -> Result<(f64, Contact), ModelError> {
            let c = self.contact_on(tc, h, Mode::Rectangle)?;
            Ok((edge_pressure(&c), c))
        };
        let tg = self.theta_rigid(h, 1.0);
        let (a, b) = (0.3 * tg, 1.5 * tg);
        let (fa, fb) = (solve(a)?.0, solve(b)?.0);
        if fa <= 0.0 || fb >= 0.0 {
            return Err(ModelError::Contact(format!(
                "seed contact: the edge pressure does not change sign between half-angles \
                 {a:.4} and {b:.4} rad"
            )));
        }
        let tol = 1e-9 * self.surface.modulus * h / self.design.tire.tread.crown_thickness;
        match crate::numeric::roots::illinois(
            solve,
            (a, fa),
            (b, fb),
            tol,
            1e-10,
            contact::MAX_ITERATIONS,
        )? {
            Some((_, mut c, it)) => {
                c.iterations = it;
                Ok(c)
            }
            None => Err(ModelError::Contact(format!(
                "seed contact: the patch half-angle did not converge in {} iterations",
                contact::MAX_ITERATIONS
            ))),
        }
    }

    /// Solve for a given load: the deflection with `int p dA = F`. The load is
    /// monotone in the deflection and its derivative is known exactly (the
    /// contact stiffness), so steps kept inside a bracket converge in a few
    /// solves: first on the rung-sized grids of [`Self::at_deflection`] to
    /// 0.1 % (power-law steps), then on one fixed grid (where the load is a
    /// continuous function of h) to 1e-9 (Newton steps).
    pub fn at_load(&self, load: f64) -> Result<Contact, ModelError> {
        if load.is_nan() || load <= 0.0 {
            return Err(ModelError::Contact(format!(
                "load {load} N must be positive"
            )));
        }
        let h_max = self.max_deflection();
        let mut h = LOAD_START * h_max;
        let mut c = self.at_deflection(h)?;
        for phase in 0..2 {
            // phase 0: rung grids to 0.1 %; phase 1: one grid, sized from
            // phase 0's answer, to 1e-9
            let (tol, hg) = if phase == 0 {
                (1e-3, None)
            } else {
                (1e-9, Some(self.grid_deflection(1.05 * h)))
            };
            let solve = |h: f64| match hg {
                None => self.at_deflection(h),
                Some(hg) => self.solve_on(h, hg),
            };
            // phase 1's grid: phase 0's answer was solved on it when h is on
            // the same rung (then it is that solve, not solved again)
            if phase == 1 && hg != Some(self.grid_deflection(h)) {
                c = solve(h)?;
            }
            let (mut lo, mut hi) = (0.0, h_max);
            let mut converged = false;
            for _ in 0..contact::MAX_ITERATIONS {
                if (c.load / load - 1.0).abs() < tol {
                    converged = true;
                    break;
                }
                if c.load < load {
                    lo = h;
                } else {
                    hi = h;
                }
                if hi - lo < 1e-12 * h_max {
                    break;
                }
                // phase 0 steps as if F grew as a power of h with the local
                // log-slope alpha = h F' / F: the load grows faster than h
                // as the patch spreads, so a tangent step from below
                // overshoots (by 80 % from a third of the answer) where this
                // one lands within a few per cent. Phase 1 steps by the
                // tangent, exact once the contact set has settled (F is
                // affine in h then).
                let alpha = h * c.stiffness / c.load;
                let step = if phase == 0 && c.load > 0.0 && alpha > 0.0 {
                    h * (load / c.load).powf(1.0 / alpha)
                } else if c.stiffness > 0.0 {
                    h + (load - c.load) / c.stiffness
                } else {
                    f64::NAN
                };
                h = if step > lo && step < hi {
                    step
                } else {
                    0.5 * (lo + hi)
                };
                c = solve(h)?;
            }
            if !converged {
                if c.load < load && h > 0.99 * h_max {
                    return Err(ModelError::Contact(format!(
                        "load {load:.1} N needs more than half the section height of deflection \
                         ({h_max:.4} m), beyond a linear shell"
                    )));
                }
                return Err(ModelError::Contact(format!(
                    "load {load:.1} N: the deflection search did not converge"
                )));
            }
        }
        Ok(c)
    }

    /// Ritz coefficients of the loading increment, one vector (3N) per harmonic.
    pub fn coefficients(&self, c: &Contact) -> Vec<Vec<f64>> {
        self.compliance.coefficients(&c.forces, &c.grid.tf)
    }
}

/// A loaded stiffness that is not positive definite on an inflated shell
/// in compression: the initial-stress (prestress) term of the compressed
/// membrane makes it so, a buckling of the inflated shape (a constant angle
/// law at a low crown angle, whose cords cannot hold the pressure as a net
/// does, 10 deg on the cooper tire). The error names the keys behind it.
fn unstable(e: ModelError, design: &Design, inflation: &Inflation) -> ModelError {
    let ModelError::NotPositiveDefinite { stage } = e else {
        return e;
    };
    let tire = &design.tire;
    let least = inflation
        .n0
        .iter()
        .flat_map(|n| n.iter().copied())
        .fold(f64::INFINITY, f64::min);
    if !(tire.model.prestress && least < 0.0) {
        return e;
    }
    let (law, or) = match tire.plies.angle_law {
        crate::model::tire::AngleLaw::Constant => ("constant", " or use the pantograph law"),
        crate::model::tire::AngleLaw::Pantograph => ("pantograph", ""),
    };
    let deg = tire.plies.crown_angle.to_degrees();
    let deg = if deg >= 0.01 {
        format!("{deg:.2}")
    } else {
        format!("{deg:.1e}")
    };
    ModelError::Unstable(format!(
        "{stage}: the stiffness matrix is not positive definite: the inflated shell is in \
         compression (a membrane force of {least:.0} N/m), which its prestress turns into an \
         instability; with plies.angle_law = \"{law}\" at plies.crown_angle = {deg} deg: raise \
         plies.crown_angle{or} (model.prestress = false drops the term)"
    ))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::model::tire::Tire;

    /// The cooper tire designed, inflated and its stage-2 matrices.
    fn cooper() -> (Design, Inflation, energy::HarmonicMatrices) {
        let t = Tire::load("cooper-8.00-14").unwrap();
        let basis = BasisTables::new(t.model.meridional_terms, t.model.quadrature_points);
        let design = Design::new(&t, &basis).unwrap();
        let inflation = inflate(&design, &basis).unwrap();
        let terms = stage2_terms(&design, &inflation);
        let m = energy::assemble(&basis, &design.nodes, &terms, energy::Scope::All);
        (design, inflation, m)
    }

    /// A grid and cell compliance formed ahead ([`Tread::first_grid`], as a
    /// device does) are the ones the first contact solve uses, at a
    /// deflection and at a load's first deflection: given exactly they give
    /// the solver's own result to the bit, and given changed they change it
    /// (so the grid is the very one the solve would build).
    #[test]
    fn a_first_grid_formed_ahead_is_the_one_solved_on() {
        let (design, inflation, m) = cooper();
        let own = LoadSolver::with_matrices(&design, inflation.clone(), &m).unwrap();
        let h = 0.0254;
        for (start, at) in [
            (Start::Deflection(h), h),
            (Start::Load, LOAD_START * own.max_deflection()),
        ] {
            let expected = own.at_deflection(at).unwrap();
            let ahead = |scale: f64| {
                let tread = Tread::new(&design, &inflation).unwrap();
                let grid = tread.first_grid(&design, start).unwrap();
                let k = design.tire.model.harmonics;
                let half = design.midline.half_length;
                let comp = Compliance::new(&m, k, &tread.points, half).unwrap();
                let c0 = comp.cells(grid.ns(), grid.nt(), grid.dtheta);
                let c = faer::Mat::from_fn(c0.nrows(), c0.ncols(), |i, j| scale * c0[(i, j)]);
                let comp = Compliance::new(&m, k, &tread.points, half);
                let s = LoadSolver::with_compliance(
                    &design,
                    inflation.clone(),
                    tread,
                    comp,
                    Some(Ahead {
                        grid,
                        cells: Some(c),
                        contact: None,
                    }),
                )
                .unwrap();
                s.at_deflection(at).unwrap()
            };
            let same = ahead(1.0);
            assert_eq!(same.load.to_bits(), expected.load.to_bits(), "{start:?}");
            assert_eq!(same.forces.len(), expected.forces.len());
            let stiffer = ahead(0.9);
            assert!(stiffer.load > expected.load * 1.001, "{start:?}");
        }
        // the seed's rectangle has no such grid, nor a deflection past half
        // the section height
        let tread = Tread::new(&design, &inflation).unwrap();
        assert!(
            tread
                .first_grid(&design, Start::Deflection(1.01 * own.max_deflection()))
                .is_none()
        );
        let mut seed = design.clone();
        seed.tire.model.contact = ContactMode::Seed;
        assert!(tread.first_grid(&seed, Start::Deflection(h)).is_none());
    }

    /// A contact solved ahead on the first grid (as a device solves it,
    /// `contact::active_set`) answers the solve at its deflection: the
    /// CPU's sets, iterations and, to round-off, forces and figures; one
    /// that did not settle is solved again on the CPU and counted as
    /// missed, as is one whose patch reached its grid's edge.
    #[test]
    fn a_contact_solved_ahead_answers_its_solve_or_is_counted_missed() {
        let (design, inflation, m) = cooper();
        let own = LoadSolver::with_matrices(&design, inflation.clone(), &m).unwrap();
        let h = 0.0254;
        let expected = own.at_deflection(h).unwrap();
        let (k, half) = (design.tire.model.harmonics, design.midline.half_length);
        let ahead = |end: Option<SetEnd>, at: f64| {
            let tread = Tread::new(&design, &inflation).unwrap();
            let grid = tread.first_grid(&design, Start::Deflection(h)).unwrap();
            let comp = Compliance::new(&m, k, &tread.points, half).unwrap();
            let c = comp.cells(grid.ns(), grid.nt(), grid.dtheta);
            let (hx, springs) = tread.intrusions(&grid, at);
            let inv_k: Vec<f64> = springs.iter().map(|k| 1.0 / k).collect();
            let (solved, settled) = contact::active_set(&c, &hx, &inv_k, contact::MAX_ITERATIONS);
            let first = Ahead {
                grid,
                cells: None,
                contact: Some((at, solved, end.unwrap_or(settled))),
            };
            let comp = Compliance::new(&m, k, &tread.points, half);
            LoadSolver::with_compliance(&design, inflation.clone(), tread, comp, Some(first))
                .unwrap()
        };
        let s = ahead(None, h);
        let got = s.at_deflection(h).unwrap();
        assert!(!s.missed_ahead());
        assert_eq!(got.iterations, expected.iterations);
        let active = |c: &Contact| c.forces.iter().map(|f| f.2 != 0.0).collect::<Vec<_>>();
        assert_eq!(active(&got), active(&expected));
        for (a, b) in [
            (got.load, expected.load),
            (got.energy, expected.energy),
            (got.stiffness, expected.stiffness),
        ] {
            assert!((a / b - 1.0).abs() < 1e-12, "{a} vs {b}");
        }
        let edge = |c: &Contact| {
            let nt = c.grid.nt() + 2;
            (0..nt)
                .map(|j| c.delta[j])
                .fold(0.0f64, |w, d| w.max(d.abs()))
        };
        assert!((edge(&got) / edge(&expected) - 1.0).abs() < 1e-10);
        // taken once: the same deflection again is the CPU's own solve
        assert_eq!(s.at_deflection(h).unwrap().load, expected.load);
        // not settled: the CPU's solve, counted
        let s = ahead(Some(SetEnd::Unsettled), h);
        assert_eq!(s.at_deflection(h).unwrap().load, expected.load);
        assert!(s.missed_ahead());
        // solved ahead at another deflection: not this solve's answer
        let s = ahead(None, 1.1 * h);
        assert_eq!(s.at_deflection(h).unwrap().load, expected.load);
        assert!(!s.missed_ahead());
    }
}
