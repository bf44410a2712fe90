//! The `load` report of a contact state (docs/model.md §9.2-9.4): the
//! strain field at the report angles, cord loads by region and ply,
//! interply shear, patch figures, the footprint and the deformed midline.

use super::solver::LoadSolver;
use crate::model::basis::BasisTables;
use crate::model::design::{Design, ModelError};
use crate::model::kinematics::{self, Fields, Strains};
use crate::model::laminate::Laminate;
use crate::model::tire::ContactMode;
use crate::numeric::solve::{by_columns, col, product};
use crate::solvers::contact::Contact;
use crate::solvers::inflation::{Inflation, InflationFigures, fields_at};
use faer::Mat;
use serde::Serialize;

/// Strain amplitudes of every harmonic (inflation added to k = 0) at a set of
/// arc lengths 0 <= s <= L.
struct StrainField {
    points: Vec<crate::model::geometry::MidlinePoint>,
    /// `[station][k]`
    amp: Vec<Vec<Strains>>,
    /// Green-Lagrange membrane strains (the nonlinear mode, A10) instead of
    /// the A3 ones.
    green: bool,
}

impl StrainField {
    fn new(d: &Design, inf: &Inflation, x: &[Vec<f64>], s: &[f64]) -> StrainField {
        let n = inf.u.len();
        let l = d.midline.half_length;
        let xi: Vec<f64> = s.iter().map(|s| (s / l).clamp(0.0, 1.0)).collect();
        let b = BasisTables::at(n, xi.clone(), vec![1.0; xi.len()]);
        let points: Vec<_> = xi.iter().map(|x| d.midline.point(x * l)).collect();
        // the inflated state joins harmonic 0
        let mut x0 = x[0].clone();
        x0[..n].iter_mut().zip(&inf.u).for_each(|(a, b)| *a += b);
        x0[n..2 * n]
            .iter_mut()
            .zip(&inf.w)
            .for_each(|(a, b)| *a += b);
        let coeffs: Vec<&[f64]> = std::iter::once(x0.as_slice())
            .chain(x[1..].iter().map(Vec::as_slice))
            .collect();
        // the fields of every station and harmonic at once: basis table
        // (stations x N) times coefficients (N x harmonics), one product per
        // field instead of a dot product per station, harmonic and field
        let (np, nk) = (xi.len(), coeffs.len());
        let group = |off: usize| Mat::from_fn(n, nk, |j, k| coeffs[k][off + j]);
        let (cu, cw, cv) = (group(0), group(n), group(2 * n));
        let field = |table: &[f64], c: &Mat<f64>| {
            product(faer::MatRef::from_row_major_slice(table, np, n), c.as_ref())
        };
        let (u, u_x) = (field(&b.u, &cu), field(&b.u_x, &cu));
        let (v, v_x) = (field(&b.v, &cv), field(&b.v_x, &cv));
        let (w, w_x, w_xx) = (field(&b.w, &cw), field(&b.w_x, &cw), field(&b.w_xx, &cw));
        crate::numeric::simd::settle();
        let amp = (0..np)
            .map(|q| {
                let sc = points[q].phi.sin_cos();
                (0..nk)
                    .map(|k| {
                        let f = Fields {
                            u: u[(q, k)],
                            u_s: u_x[(q, k)] / l,
                            v: v[(q, k)],
                            v_s: v_x[(q, k)] / l,
                            w: w[(q, k)],
                            w_s: w_x[(q, k)] / l,
                            w_ss: w_xx[(q, k)] / (l * l),
                        };
                        kinematics::strains_with(k as f64, &points[q], sc, &f)
                    })
                    .collect()
            })
            .collect();
        StrainField {
            points,
            amp,
            green: d.tire.model.kinematics == crate::model::tire::Kinematics::Nonlinear,
        }
    }

    /// Membrane strain (eps_s, eps_th, gam) and curvature change at every
    /// station q and every angle of `trig` (cos and sin of k theta), and
    /// their theta-derivatives at the stations where `deriv(q)` (zero at the
    /// others: the report reads them at the centre of each station's
    /// s-stencil only): `[q * trig.len() + j]`. The harmonic sums of all
    /// stations and angles are matrix products (amplitudes times trig
    /// tables) rather than one sum per station and angle.
    fn table(&self, angles: &ReportAngles, deriv: impl Fn(usize) -> bool) -> Vec<[[f64; 3]; 4]> {
        let trig = &angles.trig;
        let (np, mt) = (self.amp.len(), trig.len());
        let nk = self.amp.first().map_or(0, Vec::len);
        debug_assert_eq!(angles.t1.nrows(), nk);
        let with_d: Vec<usize> = (0..np).filter(|&q| deriv(q)).collect();
        // cos-class amplitudes (eps_s, eps_th, kap_s, kap_th) and sin-class
        // ones (gam, kap_sth2), one row per station and quantity
        let amplitudes = |qs: &[usize]| {
            let x1 = by_columns(4 * qs.len(), nk, |k, c| {
                for (&q, r) in qs.iter().zip(c.chunks_exact_mut(4)) {
                    let a = &self.amp[q][k];
                    r.copy_from_slice(&[a.eps_s, a.eps_th, a.kap_s, a.kap_th]);
                }
            });
            let x2 = by_columns(2 * qs.len(), nk, |k, c| {
                for (&q, r) in qs.iter().zip(c.chunks_exact_mut(2)) {
                    let a = &self.amp[q][k];
                    r.copy_from_slice(&[a.gam, a.kap_sth2]);
                }
            });
            (x1, x2)
        };
        let all: Vec<usize> = (0..np).collect();
        let (x1, x2) = amplitudes(&all);
        let (x1d, x2d) = amplitudes(&with_d);
        let a = angles;
        let (r1, r2) = (
            product(x1.as_ref(), a.t1.as_ref()),
            product(x2.as_ref(), a.t2.as_ref()),
        );
        let (r1d, r2d) = (
            product(x1d.as_ref(), a.t1d.as_ref()),
            product(x2d.as_ref(), a.t2d.as_ref()),
        );
        crate::numeric::simd::settle();
        let mut out = Vec::with_capacity(np * mt);
        let mut d = 0;
        for q in 0..np {
            let has_d = with_d.get(d) == Some(&q);
            for j in 0..mt {
                let (a, b) = (
                    &col(&r1, j)[4 * q..4 * q + 4],
                    &col(&r2, j)[2 * q..2 * q + 2],
                );
                let mut e = [[a[0], a[1], b[0]], [a[2], a[3], b[1]], [0.0; 3], [0.0; 3]];
                if has_d {
                    let (da, db) = (
                        &col(&r1d, j)[4 * d..4 * d + 4],
                        &col(&r2d, j)[2 * d..2 * d + 2],
                    );
                    e[2] = [-da[0], -da[1], db[0]];
                    e[3] = [-da[2], -da[3], db[1]];
                }
                out.push(e);
            }
            d += usize::from(has_d);
        }
        if self.green {
            for q in 0..np {
                for (j, t) in trig.iter().enumerate() {
                    self.add_green(q, t, &mut out[q * mt + j]);
                }
            }
        }
        out
    }

    /// The quadratic parts of the Green strains (A10) and their
    /// theta-derivatives, added to the membrane rows of one entry of
    /// [`StrainField::table`].
    fn add_green(&self, q: usize, trig: &(Vec<f64>, Vec<f64>), out: &mut [[f64; 3]; 4]) {
        // psi_s (cos), psi_th, chi_s, chi_th (sin), each with d/dtheta
        let mut v = [[0.0; 2]; 4];
        for (k, a) in self.amp[q].iter().enumerate() {
            let kf = k as f64;
            let (c, s) = (trig.0[k], trig.1[k]);
            let sins = [a.psi_th, 0.5 * a.gam + a.omega, 0.5 * a.gam - a.omega];
            v[0][0] += c * a.psi_s;
            v[0][1] -= kf * s * a.psi_s;
            for (i, amp) in sins.iter().enumerate() {
                v[i + 1][0] += s * amp;
                v[i + 1][1] += kf * c * amp;
            }
        }
        let [ps, pt, cs, ct] = v;
        let (es, et) = (out[0][0], out[0][1]);
        let (des, det) = (out[2][0], out[2][1]);
        out[0][0] += 0.5 * (es * es + ps[0] * ps[0] + cs[0] * cs[0]);
        out[0][1] += 0.5 * (et * et + pt[0] * pt[0] + ct[0] * ct[0]);
        out[0][2] += es * ct[0] + et * cs[0] + ps[0] * pt[0];
        out[2][0] += es * des + ps[0] * ps[1] + cs[0] * cs[1];
        out[2][1] += et * det + pt[0] * pt[1] + ct[0] * ct[1];
        out[2][2] +=
            des * ct[0] + es * ct[1] + det * cs[0] + et * cs[1] + ps[1] * pt[0] + ps[0] * pt[1];
    }
}

/// The report's angles round the tire, `theta = pi j / (REPORT_ANGLES - 1)`
/// (5 deg steps), with their harmonic trig tables: the same for every design
/// with the same number of harmonics, so built once per thread and count
/// ([`ReportAngles::shared`]) instead of once per report.
struct ReportAngles {
    theta: Vec<f64>,
    /// cos(k theta) and sin(k theta) of each angle.
    trig: Vec<(Vec<f64>, Vec<f64>)>,
    /// nk x angles: cos(k theta), sin(k theta), and for the
    /// theta-derivatives k sin(k theta), k cos(k theta).
    t1: Mat<f64>,
    t2: Mat<f64>,
    t1d: Mat<f64>,
    t2d: Mat<f64>,
}

const REPORT_ANGLES: usize = 37;

impl ReportAngles {
    fn new(nk: usize) -> ReportAngles {
        let mt = REPORT_ANGLES;
        let theta: Vec<f64> = (0..mt)
            .map(|jt| std::f64::consts::PI * jt as f64 / (mt - 1) as f64)
            .collect();
        let trig: Vec<_> = theta
            .iter()
            .map(|&t| crate::model::basis::harmonic_trig(t, nk))
            .collect();
        let scaled = |c: &mut [f64], t: &[f64]| {
            for (k, (v, &x)) in c.iter_mut().zip(t).enumerate() {
                *v = k as f64 * x;
            }
        };
        ReportAngles {
            t1: by_columns(nk, mt, |j, c| c.copy_from_slice(&trig[j].0[..nk])),
            t2: by_columns(nk, mt, |j, c| c.copy_from_slice(&trig[j].1[..nk])),
            t1d: by_columns(nk, mt, |j, c| scaled(c, &trig[j].1)),
            t2d: by_columns(nk, mt, |j, c| scaled(c, &trig[j].0)),
            theta,
            trig,
        }
    }

    /// The tables for `nk` harmonics (k = 0..nk), this thread's copy.
    fn shared(nk: usize) -> std::rc::Rc<ReportAngles> {
        thread_local! {
            static LAST: std::cell::RefCell<Option<std::rc::Rc<ReportAngles>>> =
                const { std::cell::RefCell::new(None) };
        }
        LAST.with_borrow_mut(|last| match last {
            Some(a) if a.t1.nrows() == nk => a.clone(),
            _ => last.insert(std::rc::Rc::new(ReportAngles::new(nk))).clone(),
        })
    }
}

/// The bead zone: this fraction of the half meridian next to the bead,
/// where the clamped Ritz edge (u = v = w = 0) concentrates cord force.
pub const BEAD_ZONE: f64 = 0.15;

/// The most loaded cord: force, ply (1-based), s and theta.
type CordPeak = (f64, usize, f64, f64);

/// Loaded-tire figures (docs/model.md §9.2; increments over the inflated
/// state unless stated).
#[derive(Clone, Debug, Default, Serialize)]
#[allow(non_snake_case)]
pub struct LoadFigures {
    pub deflection_m: f64,
    pub load_N: f64,
    /// dF/dH: exact at the converged contact set (unilateral), by central
    /// difference (seed, whose rectangle moves with H).
    pub vertical_stiffness_N_per_m: f64,
    pub patch_half_length_m: f64,
    pub patch_length_m: f64,
    pub patch_width_m: f64,
    pub contact_area_m2: f64,
    pub mean_contact_pressure_Pa: f64,
    pub max_contact_pressure_Pa: f64,
    /// F / (p x contact area) (A9.5).
    pub load_over_pressure_area: f64,
    pub crown_deflection_m: f64,
    pub sidewall_bulge_m: f64,
    /// Total cord force (inflation plus loading) of the most loaded cord.
    pub max_cord_tension_N: f64,
    /// Its ply (1 = innermost), arc length and angle from the patch centre.
    pub max_cord_tension_ply: usize,
    pub max_cord_tension_s_m: f64,
    pub max_cord_tension_theta_rad: f64,
    /// The most loaded cord in each zone of the meridian (README "Cord
    /// tension by zone"): crown band under the tread, sidewall, bead zone.
    pub max_cord_tension_crown_N: f64,
    pub max_cord_tension_sidewall_N: f64,
    pub max_cord_tension_bead_N: f64,
    /// `plies.breaking_strength` over the zone's maximum; none when the key
    /// is not set (no strength given, no margin claimed): absent from JSON,
    /// an empty cell in a table, never a 0 that reads as "failed".
    #[serde(skip_serializing_if = "Option::is_none")]
    pub cord_safety_factor_crown: Option<f64>,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub cord_safety_factor_sidewall: Option<f64>,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub cord_safety_factor_bead: Option<f64>,
    /// Total interply shear stress magnitude, largest over the interfaces.
    pub max_interply_shear_Pa: f64,
    pub contact_iterations: usize,
    /// Minimised potential of the loading increment (A9.4).
    pub potential_energy_J: f64,
}

impl LoadFigures {
    /// Figures with every optional field present: their serialized keys
    /// are the names of every output column.
    pub fn every_key() -> LoadFigures {
        LoadFigures {
            cord_safety_factor_crown: Some(0.0),
            cord_safety_factor_sidewall: Some(0.0),
            cord_safety_factor_bead: Some(0.0),
            ..LoadFigures::default()
        }
    }
}

/// The midline at theta = 0, undeformed and deformed (inflation plus loading).
#[derive(Clone, Debug, Serialize)]
pub struct MidlineTable {
    pub s_m: Vec<f64>,
    pub rho_m: Vec<f64>,
    pub z_m: Vec<f64>,
    pub rho_deformed_m: Vec<f64>,
    pub z_deformed_m: Vec<f64>,
}

/// One footprint cell: ground-plane position and contact pressure.
#[derive(Clone, Debug, Serialize)]
#[allow(non_snake_case)]
pub struct FootprintCell {
    pub x_m: f64,
    pub y_m: f64,
    pub s_m: f64,
    pub theta_rad: f64,
    pub pressure_Pa: f64,
}

/// The `load` report.
#[derive(Clone, Debug, Serialize)]
pub struct LoadReport {
    pub tire: String,
    pub contact: &'static str,
    #[serde(flatten)]
    pub figures: LoadFigures,
    #[serde(flatten)]
    pub inflation: InflationFigures,
    pub meridional_terms: usize,
    pub harmonics: usize,
    /// `"linear"` or `"nonlinear"` (`[model] kinematics`).
    pub kinematics: &'static str,
    /// Convergence of the nonlinear Newton solves (nonlinear mode only).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub nonlinear: Option<crate::solvers::inflation::Convergence>,
    #[serde(skip)]
    pub footprint: Vec<FootprintCell>,
    #[serde(skip)]
    pub midline: MidlineTable,
}

/// Where a sampled quantity crosses zero going outward: linear interpolation
/// between the last positive and the first non-positive sample.
fn zero_crossing(x: &[f64], y: &[f64]) -> f64 {
    for i in 1..x.len() {
        if y[i] <= 0.0 && y[i - 1] > 0.0 {
            return x[i - 1] + y[i - 1] / (y[i - 1] - y[i]) * (x[i] - x[i - 1]);
        }
    }
    if y[0] <= 0.0 {
        x[0]
    } else {
        *x.last().expect("samples")
    }
}

impl LoadSolver<'_> {
    /// The full report: figures, footprint cells and deformed midline.
    pub fn report(&self, c: &Contact) -> Result<LoadReport, ModelError> {
        self.report_with(c, &self.coefficients(c))
    }

    /// The figures only (footprint and midline tables left empty): what a
    /// sweep's row holds, without the 80 midline stations it never reads.
    pub fn report_figures(&self, c: &Contact) -> Result<LoadReport, ModelError> {
        self.report_parts(c, &self.coefficients(c), false)
    }

    /// The full report of a contact state whose loading increment has Ritz
    /// coefficients `x` (one 3N vector per harmonic).
    pub(crate) fn report_with(
        &self,
        c: &Contact,
        x: &[Vec<f64>],
    ) -> Result<LoadReport, ModelError> {
        self.report_parts(c, x, true)
    }

    /// The report, with the footprint and midline tables if `tables`.
    fn report_parts(
        &self,
        c: &Contact,
        x: &[Vec<f64>],
        tables: bool,
    ) -> Result<LoadReport, ModelError> {
        let d = self.design;
        let tire = &d.tire;
        let g = &c.grid;
        let (ns, nt) = (g.ns(), g.nt());
        let mt = nt + 2;
        // patch extent along the centre line and across at theta = 0
        let row: Vec<f64> = (0..mt).map(|j| c.delta[j]).collect();
        let theta_edge = match tire.model.contact {
            ContactMode::Seed => g.theta[nt + 1],
            ContactMode::Unilateral => zero_crossing(&g.theta, &row),
        };
        // below the resolution of the tread cells (no cell in contact) the
        // patch is reported as empty, consistent with the zero load
        let touching = c.forces.iter().any(|f| f.2 > 0.0);
        let half_length = if touching {
            self.surface.r0 * theta_edge.sin()
        } else {
            0.0
        };
        let col: Vec<f64> = (0..ns + 2).map(|i| c.delta[i * mt]).collect();
        let s_st: Vec<f64> = g.stations.iter().map(|st| st.s).collect();
        let s_edge = match tire.model.contact {
            ContactMode::Seed => self.surface.shoulder_s,
            ContactMode::Unilateral => zero_crossing(&s_st, &col),
        };
        let zt = |s: f64| {
            let i = s_st.partition_point(|&v| v <= s).clamp(1, s_st.len() - 1);
            let (a, b) = (&g.stations[i - 1], &g.stations[i]);
            a.z_t + (s - a.s) / (b.s - a.s) * (b.z_t - a.z_t)
        };
        let width = if touching { 2.0 * zt(s_edge) } else { 0.0 };
        let mut area = 0.0;
        let mut p_max: f64 = 0.0;
        let mut footprint = vec![];
        for &(i, j, f) in &c.forces {
            let a = g.area(i, j);
            if f > 0.0 {
                area += a;
            }
            let p = f / a;
            p_max = p_max.max(p);
            if !tables {
                continue;
            }
            let st = &g.stations[i];
            for (sx, sy) in [(1.0, 1.0), (-1.0, 1.0), (1.0, -1.0), (-1.0, -1.0)] {
                footprint.push(FootprintCell {
                    x_m: sx * st.rho_t * g.theta[j].sin(),
                    y_m: sy * st.z_t,
                    s_m: sy * st.s,
                    theta_rad: sx * g.theta[j],
                    pressure_Pa: p,
                });
            }
        }
        let n = tire.model.meridional_terms;
        let l = d.midline.half_length;
        // loading displacement (u, w) at theta = 0, s >= 0
        // (u, w) at theta = 0 sum over the harmonics (cos 0 = 1): the
        // loading increment, and with the inflated state added
        let mut u_load = vec![0.0; n];
        let mut w_load = vec![0.0; n];
        for xk in x {
            for m in 0..n {
                u_load[m] += xk[m];
                w_load[m] += xk[n + m];
            }
        }
        let add = |a: &[f64], b: &[f64]| a.iter().zip(b).map(|(p, q)| p + q).collect::<Vec<f64>>();
        let (u_tot, w_tot) = (
            add(&u_load, &self.inflation.u),
            add(&w_load, &self.inflation.w),
        );
        let zero = vec![0.0; n];
        let disp_at = |s: f64, with_inflation: bool| -> (f64, f64) {
            let b = BasisTables::at(n, vec![(s.abs() / l).min(1.0)], vec![1.0]);
            let (u, w) = if with_inflation {
                (&u_tot, &w_tot)
            } else {
                (&u_load, &w_load)
            };
            let f = fields_at(&b, 0, l, u, &zero, w);
            (if s < 0.0 { -f.u } else { f.u }, f.w)
        };
        let (_, w0) = disp_at(0.0, false);
        // crown deflection toward the axle: minus the downward displacement
        let crown_deflection = -w0;
        let mw = d.midline.max_width_point();
        let (ub, wb) = disp_at(mw.s, false);
        let (sp, cp) = mw.phi.sin_cos();
        let bulge = ub * cp + wb * sp;
        // deformed midline at theta = 0
        let mut midline = MidlineTable {
            s_m: vec![],
            rho_m: vec![],
            z_m: vec![],
            rho_deformed_m: vec![],
            z_deformed_m: vec![],
        };
        for i in (0..=80).filter(|_| tables) {
            let s = -l + 2.0 * l * i as f64 / 80.0;
            let p = d.midline.point(s);
            let (u, w) = disp_at(s, true);
            let (sp, cp) = p.phi.sin_cos();
            midline.s_m.push(s);
            midline.rho_m.push(p.rho);
            midline.z_m.push(p.z);
            midline.rho_deformed_m.push(p.rho - u * sp + w * cp);
            midline.z_deformed_m.push(p.z + u * cp + w * sp);
        }
        let (cord, zones, shear) = self.cord_loads(x)?;
        // a zone without cord tension has no finite margin: infinite
        let safety = |t: f64| tire.plies.breaking_strength.map(|b| b / t.max(0.0));
        let load = c.load;
        Ok(LoadReport {
            tire: tire.name.clone(),
            contact: match tire.model.contact {
                ContactMode::Seed => "seed",
                ContactMode::Unilateral => "unilateral",
            },
            figures: LoadFigures {
                deflection_m: c.height,
                load_N: load,
                vertical_stiffness_N_per_m: c.stiffness,
                patch_half_length_m: half_length,
                patch_length_m: 2.0 * half_length,
                patch_width_m: width,
                contact_area_m2: area,
                mean_contact_pressure_Pa: if area > 0.0 { load / area } else { 0.0 },
                max_contact_pressure_Pa: p_max,
                load_over_pressure_area: if area > 0.0 {
                    load / (tire.pressure * area)
                } else {
                    0.0
                },
                crown_deflection_m: crown_deflection,
                sidewall_bulge_m: bulge,
                max_cord_tension_N: cord.0,
                max_cord_tension_ply: cord.1,
                max_cord_tension_s_m: cord.2,
                max_cord_tension_theta_rad: cord.3,
                max_cord_tension_crown_N: zones[0],
                max_cord_tension_sidewall_N: zones[1],
                max_cord_tension_bead_N: zones[2],
                cord_safety_factor_crown: safety(zones[0]),
                cord_safety_factor_sidewall: safety(zones[1]),
                cord_safety_factor_bead: safety(zones[2]),
                max_interply_shear_Pa: shear,
                contact_iterations: c.iterations,
                potential_energy_J: c.energy,
            },
            inflation: self.inflated.clone(),
            meridional_terms: n,
            harmonics: tire.model.harmonics,
            kinematics: "linear",
            nonlinear: None,
            footprint,
            midline,
        })
    }

    /// The zone boundaries on the half meridian (README "Cord tension by
    /// zone"): the crown band ends at the tread shoulder, the bead zone is
    /// the last [`BEAD_ZONE`] of the half length.
    pub fn zone_bounds(&self) -> (f64, f64) {
        let l = self.design.midline.half_length;
        let bead = (1.0 - BEAD_ZONE) * l;
        (self.surface.shoulder_s.min(bead), bead)
    }

    /// The zone (0 crown, 1 sidewall, 2 bead) of arc length s >= 0.
    pub fn zone_of(&self, s: f64) -> usize {
        let (crown, bead) = self.zone_bounds();
        if s <= crown {
            0
        } else if s < bead {
            1
        } else {
            2
        }
    }

    /// Largest total cord force (value, ply 1-based, s, theta), the largest
    /// in each zone, and the largest interply shear stress, over a grid of
    /// the meridian and circumference.
    fn cord_loads(&self, x: &[Vec<f64>]) -> Result<(CordPeak, [f64; 3], f64), ModelError> {
        let d = self.design;
        let plies = &d.tire.plies;
        let l = d.midline.half_length;
        // 16 intervals crown to bead plus the two zone boundaries, 5 deg
        // steps round the tire
        let mth = REPORT_ANGLES;
        let hs = 1e-4 * l;
        let mut s_st: Vec<f64> = (0..17)
            .map(|i| (l - 2.0 * hs) * i as f64 / 16.0 + hs)
            .collect();
        let (crown, bead) = self.zone_bounds();
        s_st.extend([crown.clamp(hs, l - hs), bead.clamp(hs, l - hs)]);
        s_st.sort_by(f64::total_cmp);
        let ms = s_st.len();
        // each station with its neighbours for the s-derivative
        let mut s_all = vec![];
        for &s in &s_st {
            s_all.extend([s - hs, s, s + hs]);
        }
        let field = StrainField::new(d, &self.inflation, x, &s_all);
        let lams = s_all
            .iter()
            .map(|&s| d.laminate_at(s))
            .collect::<Result<Vec<Laminate>, _>>()?;
        let mut best = (f64::NEG_INFINITY, 0, 0.0, 0.0);
        let mut zones = [f64::NEG_INFINITY; 3];
        let mut shear2: f64 = 0.0;
        // ply stress and cord force are linear in the ply strain: their
        // matrices per station and cord-angle sign, from the laminate's own
        // functions at the unit strains, instead of two rotations per ply and
        // point of the search
        let unit = [[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]];
        type Linear = ([[f64; 3]; 3], [f64; 3]);
        let lin: Vec<[Linear; 2]> = lams
            .iter()
            .map(|lam| {
                [1.0, -1.0].map(|sign| {
                    (
                        unit.map(|e| lam.ply_stress(e, sign)),
                        unit.map(|e| lam.cord_force(e, sign, plies.gauge)),
                    )
                })
            })
            .collect();
        let side = |sign: f64| usize::from(sign < 0.0);
        let stress = |q: usize, e: &[[f64; 3]; 4], k: usize, deriv: bool| {
            let (z, sign) = Laminate::ply_position(k, plies);
            let (a, b) = if deriv { (2, 3) } else { (0, 1) };
            let strain = [
                e[a][0] + z * e[b][0],
                e[a][1] + z * e[b][1],
                e[a][2] + z * e[b][2],
            ];
            let m = &lin[q][side(sign)].0;
            let sigma: [f64; 3] = std::array::from_fn(|r| {
                m[0][r] * strain[0] + m[1][r] * strain[1] + m[2][r] * strain[2]
            });
            (sigma, strain, sign)
        };
        let angles = ReportAngles::shared(x.len());
        let thetas = &angles.theta;
        // theta-derivatives at the centre of each station's stencil only
        let table = field.table(&angles, |q| q % 3 == 1);
        let at = |q: usize, jt: usize| &table[q * mth + jt];
        for (i, &s) in s_st.iter().enumerate().take(ms) {
            let q = 3 * i + 1;
            let rho = field.points[q].rho;
            let zone = self.zone_of(s);
            for (jt, &th) in thetas.iter().enumerate() {
                let (em, e0, ep) = (at(q - 1, jt), at(q, jt), at(q + 1, jt));
                let mut tau_s = 0.0;
                let mut tau_t = 0.0;
                // plies from the outermost inward; interface below ply k
                for k in (0..plies.count).rev() {
                    // the ply strain alone (its stress is not needed here)
                    let (z, sign) = Laminate::ply_position(k, plies);
                    let strain: [f64; 3] = std::array::from_fn(|c| e0[0][c] + z * e0[1][c]);
                    let cf = &lin[q][side(sign)].1;
                    let f = cf[0] * strain[0] + cf[1] * strain[1] + cf[2] * strain[2];
                    if f > best.0 {
                        best = (f, k + 1, field.points[q].s, th);
                    }
                    zones[zone] = zones[zone].max(f);
                    if k == 0 {
                        break;
                    }
                    let (sm, _, _) = stress(q - 1, em, k, false);
                    let (sp, _, _) = stress(q + 1, ep, k, false);
                    let (dth, _, _) = stress(q, e0, k, true);
                    let t = plies.gauge;
                    tau_s += t * ((sp[0] - sm[0]) / (2.0 * hs) + dth[2] / rho);
                    tau_t += t * ((sp[2] - sm[2]) / (2.0 * hs) + dth[1] / rho);
                    // squared: one square root at the end, not a hypot per point
                    shear2 = shear2.max(tau_s * tau_s + tau_t * tau_t);
                }
            }
        }
        // a zone without a station (a tread reaching the bead zone) reports 0
        Ok((
            best,
            zones.map(|z| if z.is_finite() { z } else { 0.0 }),
            shear2.sqrt(),
        ))
    }
}
