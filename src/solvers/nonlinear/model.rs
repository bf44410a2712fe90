//! Model A in either kinematics (`[model] kinematics`): one interface for
//! the commands and the sweep.

use super::solve::NonlinearSolver;
use crate::model::basis::BasisTables;
use crate::model::design::{Design, ModelError};
use crate::model::tire::Kinematics;
use crate::solvers::loading::{LoadReport, LoadSolver};

/// The loaded-tire solver of a design, linear (A6) or nonlinear (A10).
// the linear variant stays unboxed: the sweep's hot path builds millions
#[allow(clippy::large_enum_variant)]
pub enum ShellModel<'a> {
    Linear(LoadSolver<'a>),
    Nonlinear(Box<NonlinearSolver<'a>>),
}

impl<'a> ShellModel<'a> {
    /// The solver the design's tire asks for.
    pub fn new(d: &'a Design, basis: &BasisTables) -> Result<ShellModel<'a>, ModelError> {
        Ok(match d.tire.model.kinematics {
            Kinematics::Linear => ShellModel::Linear(LoadSolver::new(d, basis)?),
            Kinematics::Nonlinear => {
                ShellModel::Nonlinear(Box::new(NonlinearSolver::new(d, basis)?))
            }
        })
    }

    /// The linearised solver (the nonlinear mode's about its own inflated
    /// state): tread geometry and the deflection range.
    pub fn linear(&self) -> &LoadSolver<'a> {
        match self {
            ShellModel::Linear(s) => s,
            ShellModel::Nonlinear(s) => &s.linear,
        }
    }

    pub(crate) fn report_at_deflection(&self, h: f64) -> Result<LoadReport, ModelError> {
        match self {
            ShellModel::Linear(s) => s.report(&s.at_deflection(h)?),
            ShellModel::Nonlinear(s) => s.report(&s.at_deflection(h)?),
        }
    }

    pub(crate) fn report_at_load(&self, f: f64) -> Result<LoadReport, ModelError> {
        match self {
            ShellModel::Linear(s) => s.report(&s.at_load(f)?),
            ShellModel::Nonlinear(s) => s.report(&s.at_load(f)?),
        }
    }

    /// What a sweep row holds: [`Self::report_at_deflection`] without the
    /// footprint and midline tables in the linear mode (the nonlinear
    /// report is cheap beside its solve).
    pub(crate) fn figures_at_deflection(&self, h: f64) -> Result<LoadReport, ModelError> {
        match self {
            ShellModel::Linear(s) => s.report_figures(&s.at_deflection(h)?),
            ShellModel::Nonlinear(_) => self.report_at_deflection(h),
        }
    }

    pub(crate) fn figures_at_load(&self, f: f64) -> Result<LoadReport, ModelError> {
        match self {
            ShellModel::Linear(s) => s.report_figures(&s.at_load(f)?),
            ShellModel::Nonlinear(_) => self.report_at_load(f),
        }
    }

    /// The load at deflection h.
    pub(crate) fn load_at(&self, h: f64) -> Result<f64, ModelError> {
        match self {
            ShellModel::Linear(s) => Ok(s.at_deflection(h)?.load),
            ShellModel::Nonlinear(s) => Ok(s.at_deflection(h)?.contact.load),
        }
    }
}
