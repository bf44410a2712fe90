//! The model at each rig row, and the residuals: model minus measured,
//! absolute and relative (docs/model.md §15.1).

use super::data::{Given, Quantity, RigData, RigRow};
use crate::model::basis::BasisTables;
use crate::model::design::{Design, ModelError};
use crate::model::tire::Tire;
use crate::model::units::{self, Dim};
use crate::report::columns::{self, System};
use crate::solvers::loading::LoadReport;
use crate::solvers::nonlinear::ShellModel;
use rayon::prelude::*;
use serde::Serialize;

/// The model's state at one row (deflection and load, 0 for an inflation
/// row) and its value of each measured quantity, in the row's order.
#[derive(Clone, Debug)]
pub struct Point {
    pub deflection: f64,
    pub load: f64,
    pub model: Vec<f64>,
}

/// A quantity off a load report.
fn value(q: Quantity, r: &LoadReport) -> f64 {
    let f = &r.figures;
    match q {
        Quantity::Deflection => f.deflection_m,
        Quantity::Load => f.load_N,
        Quantity::SidewallBulge => f.sidewall_bulge_m,
        Quantity::PatchLength => f.patch_length_m,
        Quantity::PatchWidth => f.patch_width_m,
        Quantity::ContactArea => f.contact_area_m2,
        Quantity::CrownGrowth => r.inflation.crown_growth_m,
    }
}

/// The model at one row: the tire at the row's pressure, inflated, and
/// pressed to its deflection or by its load.
pub fn point(t: &Tire, basis: &BasisTables, row: &RigRow) -> Result<Point, ModelError> {
    let mut t = t.clone();
    t.pressure = row.pressure;
    let d = Design::new(&t, basis)?;
    let solver = ShellModel::new(&d, basis)?;
    let r = match row.given {
        Given::Deflection(h) => {
            let h_max = solver.linear().max_deflection();
            if h > h_max {
                return Err(ModelError::Contact(format!(
                    "deflection {:.4} in is beyond half the section height of this tire ({:.4} in)",
                    h / units::IN,
                    h_max / units::IN
                )));
            }
            solver.figures_at_deflection(h)?
        }
        Given::Load(f) => solver.figures_at_load(f)?,
        Given::Inflation => {
            let growth = solver.linear().inflated.crown_growth_m;
            return Ok(Point {
                deflection: 0.0,
                load: 0.0,
                model: row.measured.iter().map(|_| growth).collect(),
            });
        }
    };
    Ok(Point {
        deflection: r.figures.deflection_m,
        load: r.figures.load_N,
        model: row.measured.iter().map(|&(q, _)| value(q, &r)).collect(),
    })
}

/// A row that the model could not solve: its line and why.
#[derive(Debug)]
pub struct RowError {
    pub line: usize,
    pub error: ModelError,
}

impl std::fmt::Display for RowError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "rig row at line {}: {}", self.line, self.error)
    }
}

/// The model at every row (rows in parallel: each is its own design).
pub fn points(t: &Tire, basis: &BasisTables, rig: &RigData) -> Result<Vec<Point>, RowError> {
    rig.rows
        .par_iter()
        .map(|row| {
            point(t, basis, row).map_err(|error| RowError {
                line: row.line,
                error,
            })
        })
        .collect()
}

/// One measured value against the model: SI, names as `load` writes them.
#[allow(non_snake_case)]
#[derive(Clone, Debug, Serialize)]
pub struct Residual {
    pub line: usize,
    pub label: String,
    /// `linear` or `nonlinear`: the mode the model ran in.
    pub kinematics: &'static str,
    pub pressure_Pa: f64,
    /// The model's state at the row (the given one as measured).
    pub deflection_m: f64,
    pub load_N: f64,
    /// The compared quantity by its SI column name (`load_N`).
    pub quantity: String,
    pub measured: f64,
    pub model: f64,
    /// Model minus measured, in the quantity's unit.
    pub residual: f64,
    /// The residual over the measured value.
    pub relative_residual: f64,
    pub weight: f64,
}

/// Every measured value of `rig` against the model's `points`.
pub fn residuals(rig: &RigData, points: &[Point], kinematics: &'static str) -> Vec<Residual> {
    let mut out = vec![];
    for (row, p) in rig.rows.iter().zip(points) {
        for (&(q, measured), &model) in row.measured.iter().zip(&p.model) {
            out.push(Residual {
                line: row.line,
                label: row.label.clone(),
                kinematics,
                pressure_Pa: row.pressure,
                deflection_m: p.deflection,
                load_N: p.load,
                quantity: q.si_name(),
                measured,
                model,
                residual: model - measured,
                relative_residual: (model - measured) / measured,
                weight: row.weight,
            });
        }
    }
    out
}

/// The weighted root-mean-square relative residual,
/// `sqrt(sum w r^2 / sum w)` (docs/model.md §15.2).
pub fn rms_relative(rs: &[Residual]) -> f64 {
    let w: f64 = rs.iter().map(|r| r.weight).sum();
    let s: f64 = rs
        .iter()
        .map(|r| r.weight * r.relative_residual.powi(2))
        .sum();
    (s / w).sqrt()
}

impl Residual {
    /// The compared quantity in `sys`: its name carrying the unit, its
    /// three values in it (the state columns convert by their names, as
    /// every CSV column does).
    pub fn quantity_in(&self, sys: System) -> Residual {
        let c = columns::output(&self.quantity, sys);
        Residual {
            quantity: c.name.clone(),
            measured: c.value(self.measured),
            model: c.value(self.model),
            residual: c.value(self.residual),
            ..self.clone()
        }
    }
}

/// The residuals as an aligned text table in `sys` (what `curve
/// --measured` and `fit` print).
pub fn table(rs: &[Residual], sys: System) -> String {
    let p = columns::shown_unit(Dim::Pressure, sys);
    let mut lines = vec![format!(
        "{:>5}  {:<9}  {:>9}  {:<18} {:>12} {:>12} {:>12} {:>9}",
        "line",
        "mode",
        format!("p ({p})"),
        "quantity",
        "measured",
        "model",
        "residual",
        "relative"
    )];
    let pressure = columns::output("pressure_Pa", sys);
    for r in rs.iter().map(|r| r.quantity_in(sys)) {
        lines.push(format!(
            "{:>5}  {:<9}  {:>9.2}  {:<18} {:>12} {:>12} {:>12} {:>8.2}%",
            r.line,
            r.kinematics,
            pressure.value(r.pressure_Pa),
            r.quantity,
            significant(r.measured),
            significant(r.model),
            significant(r.residual),
            100.0 * r.relative_residual
        ));
    }
    lines.join("\n") + "\n"
}

/// Five significant digits, in plain notation down to 1e-5.
pub(crate) fn significant(v: f64) -> String {
    if v == 0.0 || !v.is_finite() {
        return format!("{v}");
    }
    let digits = (4 - v.abs().log10().floor() as i32).clamp(0, 9) as usize;
    format!("{v:.digits$}")
}
