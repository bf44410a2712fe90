//! Stage 1, inflation (docs/model.md §7): harmonic k = 0 only, minimise
//! `U_e - p V1`. Gives the inflated displacements and the membrane prestress
//! `N0 = A eps0` used by the loading stage.

use crate::model::basis::BasisTables;
use crate::model::design::{Design, ModelError};
use crate::model::energy::{self, EnergyTerms, NodeTable};
use crate::model::geometry::MidlinePoint;
use crate::model::kinematics::{self, Fields, Strains};
use crate::model::laminate::Laminate;
use faer::prelude::*;
use faer::{Mat, Side};
use serde::Serialize;

/// Convergence report of a nonlinear solve (JSON object `nonlinear`); here,
/// below the nonlinear solver, because the linear reports carry it too.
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

/// The inflated state: Ritz coefficients of u and w (k = 0) and the membrane
/// forces at the Gauss nodes.
#[derive(Clone, Debug)]
pub struct Inflation {
    pub pressure: f64,
    pub u: Vec<f64>,
    pub w: Vec<f64>,
    /// (N0_s, N0_th) at each node of the node table.
    pub n0: Vec<[f64; 2]>,
}

/// Sum of coefficient times basis fields at node `qn` of table `b`
/// (derivatives in s for the half meridian length l).
pub(crate) fn fields_at(
    b: &BasisTables,
    qn: usize,
    l: f64,
    u: &[f64],
    v: &[f64],
    w: &[f64],
) -> Fields {
    let n = b.terms;
    let r = qn * n..qn * n + n;
    let dot = |c: &[f64], t: &[f64]| c.iter().zip(&t[r.clone()]).map(|(a, b)| a * b).sum::<f64>();
    Fields {
        u: dot(u, &b.u),
        u_s: dot(u, &b.u_x) / l,
        v: dot(v, &b.v),
        v_s: dot(v, &b.v_x) / l,
        w: dot(w, &b.w),
        w_s: dot(w, &b.w_x) / l,
        w_ss: dot(w, &b.w_xx) / (l * l),
    }
}

/// Membrane forces (N_s, N_th) from the strains at a station.
fn membrane(lam: &Laminate, s: &Strains) -> [f64; 2] {
    [
        lam.a.ss * s.eps_s + lam.a.st * s.eps_th,
        lam.a.st * s.eps_s + lam.a.tt * s.eps_th,
    ]
}

/// Solve stage 1 for a design at its tire's pressure.
pub fn inflate(d: &Design, basis: &BasisTables) -> Result<Inflation, ModelError> {
    let m = energy::assemble(basis, &d.nodes, &STAGE1_TERMS, energy::Scope::Axisymmetric);
    inflate_with(d, basis, &m)
}

/// The energy terms of stage 1: the bare carcass (no prestress, no -p V2).
pub const STAGE1_TERMS: EnergyTerms<'static> = EnergyTerms {
    prestress: None,
    pressure_v2: 0.0,
};

/// Solve stage 1 with matrices already assembled (by any backend) from
/// [`STAGE1_TERMS`] at scope `Axisymmetric` or `All`.
pub(crate) fn inflate_with(
    d: &Design,
    basis: &BasisTables,
    m: &energy::HarmonicMatrices,
) -> Result<Inflation, ModelError> {
    let n = basis.terms;
    let t: &NodeTable = &d.nodes;
    let l = t.half_length;
    let p = d.tire.pressure;
    let k0 = m.block0();
    // V1 = int int w rho ds dtheta: 2 pi for theta, 2 for both halves
    let f = Mat::from_fn(2 * n, 1, |i, _| {
        if i < n {
            return 0.0;
        }
        let j = i - n;
        let integral: f64 = (0..basis.points())
            .map(|qn| 2.0 * basis.weight[qn] * l * t.points[qn].rho * basis.w[qn * n + j])
            .sum();
        p * 2.0 * std::f64::consts::PI * integral
    });
    let x = k0
        .llt(Side::Lower)
        .map_err(|_| ModelError::NotPositiveDefinite { stage: "inflation" })?
        .solve(&f);
    crate::numeric::simd::settle();
    let u: Vec<f64> = (0..n).map(|i| x[(i, 0)]).collect();
    let w: Vec<f64> = (0..n).map(|i| x[(n + i, 0)]).collect();
    let zero = vec![0.0; n];
    let n0 = (0..basis.points())
        .map(|qn| {
            let f = fields_at(basis, qn, l, &u, &zero, &w);
            let s = kinematics::strains(0.0, &t.points[qn], &f);
            membrane(&t.laminates[qn], &s)
        })
        .collect();
    Ok(Inflation {
        pressure: p,
        u,
        w,
        n0,
    })
}

/// The inflated state at one station of the meridian.
#[derive(Clone, Debug)]
pub struct Station {
    pub point: MidlinePoint,
    pub laminate: Laminate,
    pub fields: Fields,
    pub strains: Strains,
    /// (N_s, N_th)
    pub membrane: [f64; 2],
    /// Cord force averaged over the plies: the membrane part, the quantity of
    /// netting theory (A9.3).
    pub cord_tension: f64,
    /// Largest cord force of any ply, bending included (A7).
    pub cord_tension_max: f64,
}

impl Inflation {
    /// The state at arc length 0 <= s <= L.
    pub fn station(&self, d: &Design, s: f64) -> Result<Station, ModelError> {
        let l = d.midline.half_length;
        let xi = (s / l).clamp(0.0, 1.0);
        let b = BasisTables::at(self.u.len(), vec![xi], vec![1.0]);
        let zero = vec![0.0; self.u.len()];
        let fields = fields_at(&b, 0, l, &self.u, &zero, &self.w);
        let point = d.midline.point(xi * l);
        let strains = kinematics::strains(0.0, &point, &fields);
        let laminate = d.laminate_at(xi * l)?;
        let plies = &d.tire.plies;
        let per_ply: Vec<f64> = (0..plies.count)
            .map(|k| {
                let (z, sign) = Laminate::ply_position(k, plies);
                let e = [
                    strains.eps_s + z * strains.kap_s,
                    strains.eps_th + z * strains.kap_th,
                    0.0,
                ];
                laminate.cord_force(e, sign, plies.gauge)
            })
            .collect();
        Ok(Station {
            cord_tension: per_ply.iter().sum::<f64>() / per_ply.len() as f64,
            cord_tension_max: per_ply.iter().copied().fold(f64::NEG_INFINITY, f64::max),
            membrane: membrane(&laminate, &strains),
            point,
            laminate,
            fields,
            strains,
        })
    }
}

/// Stations along the profile table of the report.
pub(crate) const PROFILE_STATIONS: usize = 41;

/// The profile along the meridian, crown (s = 0) to bead (s = L); the other
/// half is its mirror image.
#[derive(Clone, Debug, Serialize)]
#[allow(non_snake_case)]
pub struct ProfileTable {
    pub s_m: Vec<f64>,
    pub rho_m: Vec<f64>,
    pub z_m: Vec<f64>,
    pub phi_rad: Vec<f64>,
    pub cord_angle_rad: Vec<f64>,
    pub u_m: Vec<f64>,
    pub w_m: Vec<f64>,
    pub N_s_N_per_m: Vec<f64>,
    pub N_theta_N_per_m: Vec<f64>,
    /// Mean over the plies, as `crown_cord_tension_N`.
    pub cord_tension_N: Vec<f64>,
}

/// Stage-1 scalar figures (docs/model.md §9.1).
#[derive(Clone, Debug, Default, Serialize)]
#[allow(non_snake_case)]
pub struct InflationFigures {
    pub pressure_Pa: f64,
    pub rho_max_width_m: f64,
    pub crown_radius_m: f64,
    pub half_meridian_length_m: f64,
    pub crown_growth_m: f64,
    pub section_width_growth_m: f64,
    pub crown_N_s_N_per_m: f64,
    pub crown_N_theta_N_per_m: f64,
    pub bead_N_s_N_per_m: f64,
    pub bead_tension_N: f64,
    /// Mean over the plies (membrane, comparable to netting theory).
    pub crown_cord_tension_N: f64,
    /// The most loaded ply at the crown, bending included.
    pub crown_cord_tension_max_N: f64,
}

/// The `inflate` report: figures, discretisation and the profile table.
#[derive(Clone, Debug, Serialize)]
pub struct InflationReport {
    pub tire: String,
    #[serde(flatten)]
    pub figures: InflationFigures,
    pub meridional_terms: usize,
    pub quadrature_points: usize,
    /// `"linear"` or `"nonlinear"` (`[model] kinematics`).
    pub kinematics: &'static str,
    /// Convergence of the nonlinear Newton solve (nonlinear mode only).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub nonlinear: Option<Convergence>,
    pub profile: ProfileTable,
}

impl InflationFigures {
    /// The stage-1 figures alone (three stations: crown, bead, max width),
    /// without the profile table of [`InflationReport`]: what a sweep reads.
    pub fn new(d: &Design, inf: &Inflation) -> Result<InflationFigures, ModelError> {
        let l = d.midline.half_length;
        let crown = inf.station(d, 0.0)?;
        let bead = inf.station(d, l)?;
        let mw = d.midline.max_width_point();
        let width = inf.station(d, mw.s)?;
        let (sp, cp) = mw.phi.sin_cos();
        // lateral displacement of the max-width point, both sides
        let lateral = width.fields.u * cp + width.fields.w * sp;
        Ok(InflationFigures {
            pressure_Pa: inf.pressure,
            rho_max_width_m: d.midline.rho_max_width,
            crown_radius_m: crown.point.rho,
            half_meridian_length_m: l,
            crown_growth_m: crown.fields.w,
            section_width_growth_m: 2.0 * lateral,
            crown_N_s_N_per_m: crown.membrane[0],
            crown_N_theta_N_per_m: crown.membrane[1],
            bead_N_s_N_per_m: bead.membrane[0],
            // hoop force of the bead ring under the radial pull of the carcass
            bead_tension_N: bead.membrane[0] * bead.point.phi.sin() * bead.point.rho,
            crown_cord_tension_N: crown.cord_tension,
            crown_cord_tension_max_N: crown.cord_tension_max,
        })
    }
}

impl InflationReport {
    pub fn new(d: &Design, inf: &Inflation) -> Result<InflationReport, ModelError> {
        let l = d.midline.half_length;
        let figures = InflationFigures::new(d, inf)?;
        let mut prof = ProfileTable {
            s_m: vec![],
            rho_m: vec![],
            z_m: vec![],
            phi_rad: vec![],
            cord_angle_rad: vec![],
            u_m: vec![],
            w_m: vec![],
            N_s_N_per_m: vec![],
            N_theta_N_per_m: vec![],
            cord_tension_N: vec![],
        };
        for i in 0..PROFILE_STATIONS {
            let st = inf.station(d, l * i as f64 / (PROFILE_STATIONS - 1) as f64)?;
            prof.s_m.push(st.point.s);
            prof.rho_m.push(st.point.rho);
            prof.z_m.push(st.point.z);
            prof.phi_rad.push(st.point.phi);
            prof.cord_angle_rad.push(st.laminate.beta);
            prof.u_m.push(st.fields.u);
            prof.w_m.push(st.fields.w);
            prof.N_s_N_per_m.push(st.membrane[0]);
            prof.N_theta_N_per_m.push(st.membrane[1]);
            prof.cord_tension_N.push(st.cord_tension);
        }
        Ok(InflationReport {
            tire: d.tire.name.clone(),
            figures,
            meridional_terms: inf.u.len(),
            quadrature_points: d.nodes.points.len(),
            kinematics: "linear",
            nonlinear: None,
            profile: prof,
        })
    }
}
