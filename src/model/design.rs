//! One design prepared for solving: tire -> midline and laminate at the Gauss
//! nodes (the per-design quadrature tables of the data flow).

use crate::model::basis::BasisTables;
use crate::model::energy::NodeTable;
use crate::model::geometry::{GeometryError, Midline};
use crate::model::laminate::{Laminate, LaminateError};
use crate::model::tire::Tire;

/// Why a design cannot be analysed.
#[derive(Debug, thiserror::Error)]
pub enum ModelError {
    #[error(transparent)]
    Geometry(#[from] GeometryError),
    #[error(transparent)]
    Laminate(#[from] LaminateError),
    #[error(
        "{stage}: the stiffness matrix is not positive definite (unstable design or bad input)"
    )]
    NotPositiveDefinite { stage: &'static str },
    /// Not positive definite, with the design's likely cause named.
    #[error("{0}")]
    Unstable(String),
    #[error("{0}")]
    Contact(String),
    /// The nonlinear mode's Newton iteration failed; the message carries its
    /// convergence report.
    #[error("nonlinear solve did not converge: {0}")]
    NotConverged(String),
}

/// What the midline of a tire depends on: its profile and cord path.
pub(crate) fn midline_key(tire: &Tire) -> String {
    format!(
        "{:?}|{:?}|{:?}",
        tire.profile, tire.plies.crown_angle, tire.plies.angle_law
    )
}

/// A tire with its midline and node tables.
#[derive(Clone, Debug)]
pub struct Design {
    pub tire: Tire,
    pub midline: Midline,
    pub nodes: NodeTable,
}

impl Design {
    pub fn new(tire: &Tire, basis: &BasisTables) -> Result<Design, ModelError> {
        Self::with_midline(tire, basis, Midline::of_tire(tire)?)
    }

    /// With a midline already built for this tire (sweeps reuse one midline
    /// for every design that shares the profile and cord angle).
    pub(crate) fn with_midline(
        tire: &Tire,
        basis: &BasisTables,
        midline: Midline,
    ) -> Result<Design, ModelError> {
        let l = midline.half_length;
        let rho_c = midline.point(0.0).rho;
        let points: Vec<_> = basis.xi.iter().map(|x| midline.point(x * l)).collect();
        let laminates = points
            .iter()
            .map(|p| Laminate::at(p.rho, p.s, rho_c, &tire.plies, &tire.rubber))
            .collect::<Result<Vec<_>, _>>()?;
        Ok(Design {
            tire: tire.clone(),
            nodes: NodeTable {
                half_length: l,
                points,
                laminates,
            },
            midline,
        })
    }

    /// The laminate at arc length s.
    pub(crate) fn laminate_at(&self, s: f64) -> Result<Laminate, ModelError> {
        let p = self.midline.point(s);
        let rho_c = self.midline.point(0.0).rho;
        Ok(Laminate::at(
            p.rho,
            p.s,
            rho_c,
            &self.tire.plies,
            &self.tire.rubber,
        )?)
    }
}
