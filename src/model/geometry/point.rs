//! The primitives of a midline: a point with its derivatives, and why a
//! profile cannot be built.

/// A profile that cannot be built.
#[derive(Debug, thiserror::Error)]
pub enum GeometryError {
    #[error("carcass: no netting shape reaches the bead: {0}")]
    NoNettingShape(String),
    #[error("carcass.rho/z: {0}")]
    BadTable(String),
    #[error("carcass.point_precision: {0}")]
    TooCoarse(String),
}

/// The midline and its derivatives at one arc-length position.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct MidlinePoint {
    pub s: f64,
    pub rho: f64,
    pub z: f64,
    /// Angle of the outward normal from the midplane (the seed's alpha).
    pub phi: f64,
    /// Meridional curvature 1/r1 = dphi/ds.
    pub k1: f64,
    /// d(1/r1)/ds.
    pub dk1: f64,
}

impl MidlinePoint {
    /// Circumferential curvature 1/r2 = cos(phi)/rho.
    pub(crate) fn k2(&self) -> f64 {
        self.phi.cos() / self.rho
    }

    /// The same point on the other side of the midplane (s -> -s).
    pub(super) fn mirrored(self) -> MidlinePoint {
        MidlinePoint {
            s: -self.s,
            z: -self.z,
            phi: -self.phi,
            dk1: -self.dk1,
            ..self
        }
    }
}
