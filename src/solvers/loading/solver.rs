//! The loading solver of one inflated design: deflection control, load
//! control and the seed's rectangle, on the harmonic factors and the tread
//! compliance computed once per design (docs/model.md §8).

use crate::model::basis::BasisTables;
use crate::model::design::{Design, ModelError};
use crate::model::energy::{self, EnergyTerms};
use crate::model::geometry::MidlinePoint;
use crate::model::tire::ContactMode;
use crate::solvers::contact::compliance::Compliance;
use crate::solvers::contact::{self, Contact, Grid, Mode, TreadStation, TreadSurface};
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
        Self::with_compliance(design, inflation, tread, compliance)
    }

    /// From the inflated state, its [`Tread`] and the compliance of its
    /// stations however it was computed (from the matrices, or by a device
    /// that factored the blocks where it assembled them).
    pub(crate) fn with_compliance(
        design: &'a Design,
        inflation: Inflation,
        tread: Tread,
        compliance: Result<Compliance, ModelError>,
    ) -> Result<LoadSolver<'a>, ModelError> {
        let compliance = compliance.map_err(|e| unstable(e, design, &inflation))?;
        let inflated = InflationFigures::new(design, &inflation)?;
        let Tread {
            surface,
            stations,
            ds,
            ..
        } = tread;
        Ok(LoadSolver {
            inflated,
            design,
            inflation,
            surface,
            compliance,
            stations,
            ds,
            systems: std::sync::Mutex::new(vec![]),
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

    pub(crate) fn grid(&self, theta_max: f64) -> Grid {
        Grid::with_theta(
            self.stations.clone(),
            self.ds,
            self.design.tire.model.tread_cells_theta,
            theta_max,
            self.design.tire.model.harmonics,
        )
    }

    /// Half-angle where the rigid plane raised by `h` cuts the tread surface
    /// at a depth `factor h`.
    pub(crate) fn theta_rigid(&self, h: f64, factor: f64) -> f64 {
        let r0 = self.surface.r0;
        ((r0 - factor * h) / r0).clamp(-1.0, 1.0).acos()
    }

    /// The deflection that sizes the unilateral grid: h rounded up on a
    /// ladder of ratio 2^(1/4) from R0/1000. Between rungs the grid is fixed,
    /// so the discrete potential is a smooth function of h there and
    /// F = dPi*/dH holds to round-off (A9.4); across a rung the results move
    /// by the grid's discretisation error only.
    pub(crate) fn grid_deflection(&self, h: f64) -> f64 {
        let base = 1e-3 * self.surface.r0;
        let step = 0.25 * std::f64::consts::LN_2;
        base * (((h / base).ln() / step).ceil() * step).exp()
    }

    /// The largest deflection solved: half the section height (tread surface
    /// to bead). Tires work at 10-35 % of it; a linear shell is meaningless
    /// near bottoming out.
    pub fn max_deflection(&self) -> f64 {
        let bead = self
            .design
            .midline
            .point(self.design.midline.half_length)
            .rho;
        0.5 * (self.surface.r0 - bead)
    }

    /// The smallest deflection solved: 1e-6 of the tread radius. Below it
    /// the patch half-angle (about sqrt(2 h / R0)) is lost in the rounding of
    /// cos(theta) and the footprint would be NaN.
    pub fn min_deflection(&self) -> f64 {
        1e-6 * self.surface.r0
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
                let mut factor = 1.25;
                for _ in 0..6 {
                    let c = self.contact_on(self.theta_rigid(hg, factor), h, Mode::Unilateral)?;
                    let nt = c.grid.nt();
                    let edge = c.forces.iter().any(|x| x.1 == nt && x.2 > 0.0);
                    if !edge {
                        return Ok(c);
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
        // first guess a quarter of the largest deflection: tires work at
        // 10-35 % of it, and from there one power-law step (below) usually
        // lands within the 0.1 % of phase 0
        let mut h = 0.25 * h_max;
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
