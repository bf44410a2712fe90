//! Fit a tire's uncertain keys to rig data (docs/model.md §15.2): bounded
//! nonlinear least squares on the weighted relative residuals, by the
//! MINPACK Levenberg-Marquardt of the `levenberg-marquardt` crate.
//!
//! That crate has no bounds, so each key is mapped as MINUIT and lmfit do:
//! a fit coordinate `y` (the logarithm for a key whose range is positive,
//! else the value) and `y = lo + (hi - lo) (1 + sin u) / 2` with `u` free.
//! The uncertainties come from the Jacobian in `y` at the solution.

use super::compare::{self, Residual};
use super::data::RigData;
use crate::model::basis::BasisTables;
use crate::model::error::Result;
use crate::model::limits;
use crate::model::tire::{self, KeyKind, Tire};
use crate::model::units::{self, Dim};
use crate::report::columns;
use crate::{bail_input, input_err};
use levenberg_marquardt::{LeastSquaresProblem, LevenbergMarquardt, TerminationReason};
use nalgebra::{DMatrix, DVector, Dyn, Owned};
use rayon::prelude::*;
use serde::Serialize;
use std::sync::Mutex;
use std::sync::atomic::{AtomicUsize, Ordering};

/// Forward-difference step of the Jacobian in the fit coordinate (0.1 %
/// of a log-fitted key).
const STEP: f64 = 1e-3;
/// |correlation| above which two keys are called inseparable.
const INSEPARABLE: f64 = 0.95;
/// A key within this fraction of its range (in `y`) of a bound ends there.
const AT_BOUND: f64 = 1e-3;
/// The relative residual a row that fails to solve counts as: a trial
/// step into a region the model cannot solve is refused, not fatal.
const FAILED: f64 = 1e3;
/// Relative change of the (scaled) keys at which the fit stops: 1e-6 is
/// far below any rig's precision, and each step spared is a model solve
/// per row and key.
const XTOL: f64 = 1e-6;
/// Residual evaluations of the Levenberg-Marquardt loop, per key plus one.
const PATIENCE: usize = 40;

/// A key to fit and its range.
#[derive(Clone, Debug)]
pub struct Parameter {
    pub key: String,
    pub dim: Dim,
    /// Range in SI.
    pub lo: f64,
    pub hi: f64,
    /// Fitted as its logarithm (a positive range).
    pub log: bool,
    /// Start value in SI.
    pub start: f64,
    /// The unit the tire file writes it in (for fitted.toml and messages).
    pub unit: &'static str,
}

impl Parameter {
    /// `--fit KEY[=MIN:MAX]` against the start tire's table; without a
    /// range, the key's plausible range (README "Tire file").
    pub fn parse(spec: &str, table: &toml::Table, start_tire: &Tire) -> Result<Parameter> {
        let (key, range) = match spec.split_once('=') {
            Some((k, r)) => (k.trim(), Some(r.trim())),
            None => (spec.trim(), None),
        };
        let flag = format!("--fit {key}");
        let dim = match tire::key_kind(key) {
            Some(KeyKind::Quantity(d)) => d,
            Some(_) => bail_input!(
                "{flag}: not a quantity (counts, switches and names cannot be fitted; sweep them instead)"
            ),
            None => {
                let keys: Vec<&str> = tire::KEYS
                    .iter()
                    .filter(|k| matches!(k.1, KeyKind::Quantity(_)))
                    .map(|k| k.0)
                    .collect();
                bail_input!(
                    "{flag}: not a tire-file key; quantity keys are: {}",
                    keys.join(", ")
                )
            }
        };
        if key == "inflation.pressure" {
            bail_input!("{flag}: each rig row sets its own pressure, so it cannot be fitted");
        }
        let written = lookup(table, key).and_then(|v| v.as_str().map(str::to_string));
        let unit = written
            .as_deref()
            .and_then(|w| units::unit_of(w, dim))
            .filter(|u| !u.is_empty())
            .unwrap_or_else(|| columns::shown_unit(dim, columns::System::Si));
        let start = match lookup(table, key) {
            Some(v) => crate::model::values::si(v, dim, key)?,
            None => serialized(start_tire, key).ok_or_else(|| {
                input_err!("{flag}: the tire does not set it; give a start with --set {key}=...")
            })?,
        };
        let limit = limits::find(key).expect("every quantity key has a limit");
        let (lo, hi) = match range {
            None => (limit.min, limit.max),
            Some(r) => {
                let (a, b) = r
                    .split_once(':')
                    .ok_or_else(|| input_err!("{flag}: expected KEY=MIN:MAX, got {spec:?}"))?;
                let side = |t: &str, what: &str| -> Result<f64> {
                    let v = units::parse(t, dim).map_err(|e| input_err!("{flag} {what}: {e}"))?;
                    limit
                        .check(&format!("{flag} {what}"), v, t)
                        .map_err(|e| input_err!("{e}"))
                };
                (side(a, "MIN")?, side(b, "MAX")?)
            }
        };
        if lo >= hi {
            bail_input!("{flag}: need MIN < MAX, got {spec:?}");
        }
        Ok(Parameter {
            key: key.to_string(),
            dim,
            lo,
            hi,
            log: lo > 0.0,
            start,
            unit,
        })
    }

    fn y(&self, x: f64) -> f64 {
        if self.log { x.ln() } else { x }
    }

    fn x(&self, y: f64) -> f64 {
        if self.log { y.exp() } else { y }
    }

    fn y_range(&self) -> (f64, f64) {
        (self.y(self.lo), self.y(self.hi))
    }

    /// The fit coordinate of the free variable `u`, and dy/du.
    fn of_u(&self, u: f64) -> (f64, f64) {
        let (a, b) = self.y_range();
        (a + (b - a) * (1.0 + u.sin()) / 2.0, (b - a) * u.cos() / 2.0)
    }

    /// The free variable of a start strictly inside the range (at a bound
    /// the map is flat, so a start there would never move).
    fn u_of(&self, x: f64) -> f64 {
        let (a, b) = self.y_range();
        let t = ((self.y(x) - a) / (b - a)).clamp(0.01, 0.99);
        (2.0 * t - 1.0).asin()
    }

    /// Whether fit coordinate `y` ends at a bound: Some(true) the upper,
    /// Some(false) the lower.
    fn bound_at(&self, y: f64) -> Option<bool> {
        let (a, b) = self.y_range();
        if y - a < AT_BOUND * (b - a) {
            Some(false)
        } else if b - y < AT_BOUND * (b - a) {
            Some(true)
        } else {
            None
        }
    }

    /// A value in the key's tire-file unit, for messages ("3.4 GPa").
    pub fn show(&self, x: f64) -> String {
        let v = compare::significant(units::to_unit(x, self.dim, self.unit));
        format!("{v} {}", self.unit).trim_end().to_string()
    }
}

/// A dotted key's value in a TOML table.
fn lookup<'t>(table: &'t toml::Table, key: &str) -> Option<&'t toml::Value> {
    let (section, name) = key.split_once('.')?;
    table.get(section)?.as_table()?.get(name)
}

/// A key the file leaves to its default, off the resolved tire (its
/// sections serialise under the file's names).
fn serialized(t: &Tire, key: &str) -> Option<f64> {
    let v = serde_json::to_value(t).ok()?;
    let (section, name) = key.split_once('.')?;
    v.get(section)?.get(name)?.as_f64()
}

/// The problem as the crate sees it: parameters `u`, residuals
/// `sqrt(w) (model - measured) / measured`.
struct Problem<'a> {
    table: &'a toml::Table,
    params: &'a [Parameter],
    rig: &'a RigData,
    basis: &'a BasisTables,
    u: DVector<f64>,
    /// Model evaluations of the whole data set, and Jacobians.
    evaluations: AtomicUsize,
    jacobians: AtomicUsize,
    /// The residuals at the last `u` asked for (the Jacobian's base point).
    last: Mutex<Option<(DVector<f64>, DVector<f64>)>>,
}

impl Problem<'_> {
    /// The tire with the keys at their SI values `x`.
    fn tire(&self, x: &[f64]) -> Result<Tire> {
        let mut t = self.table.clone();
        for (p, &v) in self.params.iter().zip(x) {
            crate::model::values::set_path(&mut t, &p.key, toml::Value::Float(v));
        }
        Tire::from_table(t).map_err(|e| input_err!("{e}"))
    }

    /// The weighted relative residuals at fit coordinates `y`, a failed
    /// row counting as [`FAILED`].
    fn residuals_at_y(&self, y: &[f64]) -> DVector<f64> {
        self.evaluations.fetch_add(1, Ordering::Relaxed);
        let x: Vec<f64> = self.params.iter().zip(y).map(|(p, &y)| p.x(y)).collect();
        let mut out = Vec::with_capacity(self.rig.points());
        let Ok(t) = self.tire(&x) else {
            return DVector::from_element(self.rig.points(), FAILED);
        };
        let points: Vec<_> = self
            .rig
            .rows
            .par_iter()
            .map(|row| compare::point(&t, self.basis, row).ok())
            .collect();
        for (row, p) in self.rig.rows.iter().zip(points) {
            for (k, &(_, measured)) in row.measured.iter().enumerate() {
                let r = p
                    .as_ref()
                    .map_or(FAILED, |p| (p.model[k] - measured) / measured);
                out.push(row.weight.sqrt() * r);
            }
        }
        DVector::from_vec(out)
    }

    fn y_of_u(&self, u: &DVector<f64>) -> Vec<f64> {
        self.params
            .iter()
            .zip(u.iter())
            .map(|(p, &u)| p.of_u(u).0)
            .collect()
    }

    /// The Jacobian in `y` by forward differences (backward at the top of
    /// a range), the columns solved in parallel.
    fn jacobian_y(&self, y: &[f64], r0: &DVector<f64>) -> DMatrix<f64> {
        let cols: Vec<DVector<f64>> = (0..y.len())
            .into_par_iter()
            .map(|k| {
                let (_, top) = self.params[k].y_range();
                let h = if y[k] + STEP > top { -STEP } else { STEP };
                let mut yk = y.to_vec();
                yk[k] += h;
                (self.residuals_at_y(&yk) - r0) / h
            })
            .collect();
        DMatrix::from_columns(&cols)
    }
}

impl LeastSquaresProblem<f64, Dyn, Dyn> for Problem<'_> {
    type ResidualStorage = Owned<f64, Dyn>;
    type JacobianStorage = Owned<f64, Dyn, Dyn>;
    type ParameterStorage = Owned<f64, Dyn>;

    fn set_params(&mut self, u: &DVector<f64>) {
        self.u.copy_from(u);
    }

    fn params(&self) -> DVector<f64> {
        self.u.clone()
    }

    fn residuals(&self) -> Option<DVector<f64>> {
        let r = self.residuals_at_y(&self.y_of_u(&self.u));
        *self.last.lock().expect("not poisoned") = Some((self.u.clone(), r.clone()));
        Some(r)
    }

    fn jacobian(&self) -> Option<DMatrix<f64>> {
        self.jacobians.fetch_add(1, Ordering::Relaxed);
        let cached = self.last.lock().expect("not poisoned").clone();
        let r0 = match cached {
            Some((u, r)) if u == self.u => r,
            _ => self.residuals()?,
        };
        let mut j = self.jacobian_y(&self.y_of_u(&self.u), &r0);
        for (k, p) in self.params.iter().enumerate() {
            let dy_du = p.of_u(self.u[k]).1;
            j.column_mut(k).scale_mut(dy_du);
        }
        Some(j)
    }
}

/// One fitted key (SI).
#[derive(Clone, Debug, Serialize)]
pub struct Fitted {
    /// The key (fit.json's name for this object).
    #[serde(skip)]
    pub key: String,
    pub value: f64,
    pub start: f64,
    pub bounds: [f64; 2],
    /// `log` or `linear`: the coordinate it was fitted in.
    pub scale: &'static str,
    /// One standard error, from the Jacobian at the solution (None when
    /// the data cannot tell it: no degrees of freedom or no sensitivity).
    pub std_error: Option<f64>,
    /// The 95 % interval (Student t on the residual degrees of freedom; in
    /// the log coordinate for a log-fitted key, so it stays positive).
    pub ci95: Option<[f64; 2]>,
}

/// The correlation of the fitted keys (rows and columns in `keys` order).
#[derive(Clone, Debug, Serialize)]
pub struct Correlation {
    pub keys: Vec<String>,
    pub matrix: Vec<Vec<Option<f64>>>,
}

/// `fit.json` (README "tiresweep fit"): values in SI.
#[derive(Clone, Debug, Serialize)]
pub struct FitReport {
    pub tire: String,
    pub data: String,
    pub kinematics: &'static str,
    /// In `--fit` order; fit.json writes them as an object by key.
    #[serde(serialize_with = "by_key")]
    pub fitted: Vec<Fitted>,
    pub correlation: Correlation,
    pub residuals: Vec<Residual>,
    pub rms_relative_residual: f64,
    pub start_rms_relative_residual: f64,
    pub degrees_of_freedom: usize,
    pub iterations: usize,
    pub evaluations: usize,
    pub converged: bool,
    pub termination: String,
    pub warnings: Vec<String>,
    #[serde(skip)]
    pub start_residuals: Vec<Residual>,
}

fn by_key<S: serde::Serializer>(f: &[Fitted], s: S) -> std::result::Result<S::Ok, S::Error> {
    s.collect_map(f.iter().map(|f| (&f.key, f)))
}

impl FitReport {
    /// The fitted key `key`.
    pub fn key(&self, key: &str) -> Option<&Fitted> {
        self.fitted.iter().find(|f| f.key == key)
    }

    /// The fitted values in `--fit` order (SI).
    pub fn values(&self) -> Vec<f64> {
        self.fitted.iter().map(|f| f.value).collect()
    }
}

/// A fit's set-up: the start tire (its table), the keys and the data.
pub struct Fit<'a> {
    pub table: toml::Table,
    pub params: Vec<Parameter>,
    pub rig: &'a RigData,
}

impl Fit<'_> {
    /// Run the fit: Levenberg-Marquardt from the start values, then the
    /// statistics at the solution.
    pub fn run(&self) -> Result<FitReport> {
        let start_tire = Tire::from_table(self.table.clone()).map_err(|e| input_err!("{e}"))?;
        let basis = BasisTables::new(
            start_tire.model.meridional_terms,
            start_tire.model.quadrature_points,
        );
        let start_points = compare::points(&start_tire, &basis, self.rig)
            .map_err(|e| input_err!("at the start values: {e}"))?;
        let mode = start_tire.model.kinematics.name();
        let start_residuals = compare::residuals(self.rig, &start_points, mode);
        let u0 = DVector::from_iterator(
            self.params.len(),
            self.params.iter().map(|p| p.u_of(p.start)),
        );
        let problem = Problem {
            table: &self.table,
            params: &self.params,
            rig: self.rig,
            basis: &basis,
            u: u0,
            evaluations: AtomicUsize::new(0),
            jacobians: AtomicUsize::new(0),
            last: Mutex::new(None),
        };
        let (problem, report) = LevenbergMarquardt::new()
            .with_xtol(XTOL)
            .with_patience(PATIENCE)
            .minimize(problem);
        let y = problem.y_of_u(&problem.u);
        let x: Vec<f64> = self.params.iter().zip(&y).map(|(p, &y)| p.x(y)).collect();
        let tire = problem.tire(&x)?;
        let points = compare::points(&tire, &basis, self.rig)
            .map_err(|e| input_err!("at the fitted values: {e}"))?;
        let residuals = compare::residuals(self.rig, &points, mode);
        // the weighted relative residuals of the solution, as the loop's
        let r0 = DVector::from_iterator(
            residuals.len(),
            residuals
                .iter()
                .map(|r| r.weight.sqrt() * r.relative_residual),
        );
        let j = problem.jacobian_y(&y, &r0);
        let stats = Statistics::new(&j, &r0);
        let converged = report.termination.was_successful();
        let mut warnings = vec![];
        if !converged {
            warnings.push(format!(
                "the fit did not converge ({}): the values are the best found, not a minimum",
                termination(&report.termination)
            ));
        }
        warnings.extend(self.warnings(&y, &stats));
        let mut fitted = vec![];
        for (k, p) in self.params.iter().enumerate() {
            let t = student_t_975(stats.dof);
            // the Jacobian's covariance holds at an interior minimum only
            let sigma = stats.sigma[k].filter(|_| p.bound_at(y[k]).is_none());
            let (std_error, ci95) = match sigma {
                Some(s) if p.log => (
                    Some(x[k] * s),
                    Some([x[k] * (-t * s).exp(), x[k] * (t * s).exp()]),
                ),
                Some(s) => (Some(s), Some([x[k] - t * s, x[k] + t * s])),
                None => (None, None),
            };
            fitted.push(Fitted {
                key: p.key.clone(),
                value: x[k],
                start: p.start,
                bounds: [p.lo, p.hi],
                scale: if p.log { "log" } else { "linear" },
                std_error,
                ci95,
            });
        }
        Ok(FitReport {
            tire: start_tire.name.clone(),
            data: self.rig.path.clone(),
            kinematics: mode,
            fitted,
            correlation: Correlation {
                keys: self.params.iter().map(|p| p.key.clone()).collect(),
                matrix: stats.correlation.clone(),
            },
            rms_relative_residual: compare::rms_relative(&residuals),
            start_rms_relative_residual: compare::rms_relative(&start_residuals),
            residuals,
            degrees_of_freedom: stats.dof,
            iterations: problem.jacobians.load(Ordering::Relaxed),
            // the loop's and the Jacobian's, plus the start and the solution
            evaluations: problem.evaluations.load(Ordering::Relaxed) + 2,
            converged,
            termination: termination(&report.termination),
            warnings,
            start_residuals,
        })
    }

    /// What the data cannot tell: inseparable pairs, keys that end at a
    /// bound, keys the data do not move.
    fn warnings(&self, y: &[f64], s: &Statistics) -> Vec<String> {
        let mut w = vec![];
        let p = &self.params;
        for a in 0..p.len() {
            for b in a + 1..p.len() {
                if let Some(c) = s.correlation[a][b].filter(|c| c.abs() > INSEPARABLE) {
                    w.push(format!(
                        "{} and {} correlate at {c:+.3}: the data cannot separate them (fix one, or add data that moves them differently)",
                        p[a].key, p[b].key
                    ));
                }
            }
        }
        for (k, q) in p.iter().enumerate() {
            match q.bound_at(y[k]) {
                Some(false) => w.push(format!(
                    "{} ends at its lower bound {}: the data want it lower (no uncertainty at a bound)",
                    q.key,
                    q.show(q.lo)
                )),
                Some(true) => w.push(format!(
                    "{} ends at its upper bound {}: the data want it higher (no uncertainty at a bound)",
                    q.key,
                    q.show(q.hi)
                )),
                None => {}
            }
            if !s.sensitive[k] {
                w.push(format!(
                    "the data do not move {}: a {} change of it changes no residual by 1e-9",
                    q.key,
                    if q.log { "0.1 %" } else { "small" }
                ));
            }
        }
        if s.dof == 0 {
            w.push(format!(
                "{} keys for {} measured values: no degrees of freedom left, so no uncertainty",
                p.len(),
                self.rig.points()
            ));
        }
        w
    }
}

impl Fit<'_> {
    /// The start tire file with the fitted values, each in the unit the
    /// file wrote it in: a complete tire file that `load` reads.
    pub fn fitted_toml(&self, r: &FitReport) -> Result<String> {
        let mut t = self.table.clone();
        for (p, x) in self.params.iter().zip(r.values()) {
            let v = if p.unit.is_empty() {
                toml::Value::Float(x)
            } else {
                let shown = columns::shortest(units::to_unit(x, p.dim, p.unit));
                toml::Value::String(format!("{shown} {}", p.unit))
            };
            crate::model::values::set_path(&mut t, &p.key, v);
        }
        let name = format!("{} fitted", r.tire);
        t.insert("name".into(), toml::Value::String(name));
        let body = toml::to_string(&t).map_err(|e| input_err!("fitted tire: {e}"))?;
        let keys: Vec<&str> = self.params.iter().map(|p| p.key.as_str()).collect();
        Ok(format!(
            "# Tire {:?} with {} fitted to {} ({} kinematics) by `tiresweep fit`:\n# rms relative residual {:.3} % (start {:.3} %); uncertainties in fit.json.\n{body}",
            r.tire,
            keys.join(", "),
            r.data,
            r.kinematics,
            100.0 * r.rms_relative_residual,
            100.0 * r.start_rms_relative_residual,
        ))
    }
}

fn termination(t: &TerminationReason) -> String {
    format!("{t:?}")
}

/// The covariance at the solution: `s^2 (J^T J)^-1` in the fit
/// coordinates, `s^2` the residual variance (docs/model.md §15.2).
struct Statistics {
    dof: usize,
    sensitive: Vec<bool>,
    sigma: Vec<Option<f64>>,
    correlation: Vec<Vec<Option<f64>>>,
}

impl Statistics {
    fn new(j: &DMatrix<f64>, r: &DVector<f64>) -> Statistics {
        let (m, n) = j.shape();
        let dof = m.saturating_sub(n);
        // a key whose column changes no residual by 1e-9 per step
        let sensitive: Vec<bool> = (0..n).map(|k| j.column(k).amax() * STEP > 1e-9).collect();
        let keep: Vec<usize> = (0..n).filter(|&k| sensitive[k]).collect();
        let mut sigma = vec![None; n];
        let mut correlation = vec![vec![None; n]; n];
        if dof == 0 || keep.is_empty() {
            return Statistics {
                dof,
                sensitive,
                sigma,
                correlation,
            };
        }
        let js = j.select_columns(&keep);
        let s2 = r.norm_squared() / dof as f64;
        // pseudo-inverse: an inseparable pair stays finite (and is warned of)
        let Ok(inv) = (js.transpose() * &js).pseudo_inverse(1e-14) else {
            return Statistics {
                dof,
                sensitive,
                sigma,
                correlation,
            };
        };
        let cov = inv * s2;
        for (a, &ka) in keep.iter().enumerate() {
            sigma[ka] = Some(cov[(a, a)].sqrt());
            for (b, &kb) in keep.iter().enumerate() {
                let c = cov[(a, b)] / (cov[(a, a)] * cov[(b, b)]).sqrt();
                correlation[ka][kb] = c.is_finite().then_some(c.clamp(-1.0, 1.0));
            }
        }
        Statistics {
            dof,
            sensitive,
            sigma,
            correlation,
        }
    }
}

/// The 97.5 % quantile of Student's t with `nu` degrees of freedom: exact
/// for 1 and 2, the tabulated value for 3 and 4, else the Cornish-Fisher
/// expansion about the normal quantile (Abramowitz & Stegun 26.7.5; within
/// 1.1e-4 from 5 on).
pub(crate) fn student_t_975(nu: usize) -> f64 {
    match nu {
        0 => f64::NAN,
        1 => (std::f64::consts::PI * 0.475).tan(),
        2 => 0.95 / (2.0 * 0.975 * 0.025_f64).sqrt(),
        // where the expansion is off by 1.2e-3 and 3e-4 (R: qt(0.975, 3:4))
        3 => 3.182_446_305_284_263,
        4 => 2.776_445_105_197_8,
        _ => {
            let z = 1.959_963_984_540_054_f64;
            let n = nu as f64;
            let z2 = z * z;
            z + z * (z2 + 1.0) / (4.0 * n)
                + z * (5.0 * z2 * z2 + 16.0 * z2 + 3.0) / (96.0 * n * n)
                + z * (3.0 * z2.powi(3) + 19.0 * z2 * z2 + 17.0 * z2 - 15.0) / (384.0 * n.powi(3))
                + z * (79.0 * z2.powi(4) + 776.0 * z2.powi(3) + 1482.0 * z2 * z2
                    - 1920.0 * z2
                    - 945.0)
                    / (92160.0 * n.powi(4))
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn student_t_matches_the_tables() {
        // R: qt(0.975, nu)
        for (nu, t) in [
            (1, 12.706_204_736),
            (2, 4.302_652_730),
            (3, 3.182_446_305),
            (4, 2.776_445_105),
            (5, 2.570_581_836),
            (13, 2.160_368_656),
            (30, 2.042_272_456),
            (1000, 1.962_339_081),
        ] {
            let got = student_t_975(nu);
            assert!((got - t).abs() < 2e-4 * t, "nu = {nu}: {got} against {t}");
        }
    }

    #[test]
    fn the_bound_map_is_inside_and_inverts() {
        let p = Parameter {
            key: "plies.cord_modulus".into(),
            dim: Dim::Pressure,
            lo: 1e9,
            hi: 1e10,
            log: true,
            start: 3.4e9,
            unit: "GPa",
        };
        let u = p.u_of(3.4e9);
        let (y, _) = p.of_u(u);
        assert!((p.x(y) - 3.4e9).abs() < 1e-6 * 3.4e9);
        for u in [-10.0, -1.0, 0.0, 2.0, 40.0] {
            let x = p.x(p.of_u(u).0);
            assert!((1e9 * (1.0 - 1e-12)..=1e10 * (1.0 + 1e-12)).contains(&x));
        }
    }
}
