//! Reports of a nonlinear state: the inflation report, the load report in
//! the linear mode's figures, and a station's exact deformed state.

use super::field::Transform;
use super::potential::gather;
use super::solve::{Inflated, NonlinearSolver, Solved};
use super::strain::{self, Point};
use crate::model::basis::BasisTables;
use crate::model::design::{Design, ModelError};

/// The nonlinear state of stage 1 at arc length 0 <= s <= L: Green strains,
/// curvature changes and the membrane forces per unit deformed length.
pub(crate) struct StationState {
    pub green: [f64; 3],
    pub kappa: [f64; 2],
    pub membrane: [f64; 2],
}

/// The stage-1 state at s (coefficients x: 3N, k = 0).
pub(crate) fn station_state(d: &Design, x: &[f64], s: f64) -> Result<StationState, ModelError> {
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
pub(crate) fn inflation_report(
    d: &Design,
    inf: &Inflated,
) -> Result<crate::solvers::inflation::InflationReport, ModelError> {
    use crate::model::laminate::Laminate;
    let mut r = crate::solvers::inflation::InflationReport::new(d, &inf.inflation)?;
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
    pub fn report(&self, s: &Solved) -> Result<crate::solvers::loading::LoadReport, ModelError> {
        let mut r = self.linear.report_with(&s.contact, &self.increment(&s.x))?;
        r.kinematics = "nonlinear";
        let mut c = s.convergence.clone();
        c.steps += self.stage1.steps;
        c.newton_iterations += self.stage1.newton_iterations;
        r.nonlinear = Some(c);
        Ok(r)
    }
}
