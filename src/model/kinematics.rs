//! Linear Sanders-Koiter shell kinematics (docs/model.md §4) for one circumferential
//! harmonic.
//!
//! Fields of harmonic k: `u = U cos(k theta)`, `v = V sin(k theta)`,
//! `w = W cos(k theta)`. Every strain is then an amplitude times cos or sin of
//! k theta; the functions here return the amplitudes. Replacing k by -k gives
//! the other parity (u, w ~ sin, v ~ cos), which the rigid-body test uses.

use crate::model::geometry::MidlinePoint;

/// Amplitudes of the displacement fields and their s-derivatives at a point.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Fields {
    pub u: f64,
    pub u_s: f64,
    pub v: f64,
    pub v_s: f64,
    pub w: f64,
    pub w_s: f64,
    pub w_ss: f64,
}

/// Strain amplitudes. `cos` quantities multiply cos(k theta), `sin` ones
/// sin(k theta).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Strains {
    /// cos
    pub eps_s: f64,
    /// cos
    pub eps_th: f64,
    /// sin
    pub gam: f64,
    /// cos
    pub kap_s: f64,
    /// cos
    pub kap_th: f64,
    /// sin; twice the twist, 2 kap_sth
    pub kap_sth2: f64,
    /// cos
    pub psi_s: f64,
    /// sin
    pub psi_th: f64,
    /// sin
    pub omega: f64,
}

impl Strains {
    /// Membrane strains and curvature changes, the quantities that must vanish
    /// for rigid motions (A9.1).
    pub fn deformation(&self) -> [f64; 6] {
        [
            self.eps_s,
            self.eps_th,
            self.gam,
            self.kap_s,
            self.kap_th,
            self.kap_sth2,
        ]
    }
}

/// The strain amplitudes of harmonic `k` (docs/model.md §4).
pub fn strains(k: f64, g: &MidlinePoint, f: &Fields) -> Strains {
    strains_with(k, g, g.phi.sin_cos(), f)
}

/// [`strains`] with `(sin(phi), cos(phi))` of the point given: the
/// assembly evaluates thousands of fields at each node, one sincos serves
/// them all.
pub(crate) fn strains_with(k: f64, g: &MidlinePoint, (sp, cp): (f64, f64), f: &Fields) -> Strains {
    let r = g.rho;
    let k2 = cp / r;
    let eps_s = f.u_s + f.w * g.k1;
    let eps_th = (k * f.v - f.u * sp + f.w * cp) / r;
    let gam = -k * f.u / r + f.v_s + f.v * sp / r;
    let psi_s = -f.w_s + f.u * g.k1;
    let psi_th = (k * f.w + f.v * cp) / r;
    let omega = 0.5 * (f.v_s - f.v * sp / r + k * f.u / r);
    let kap_s = -f.w_ss + f.u_s * g.k1 + f.u * g.dk1;
    let kap_th = (k * psi_th - psi_s * sp) / r;
    // rho (psi_th / rho)_s = psi_th' + psi_th sin(phi) / rho, with
    // psi_th' = (k w_s + v_s cos - v sin k1) / rho + psi_th sin / rho
    let dpsi_th = (k * f.w_s + f.v_s * cp - f.v * sp * g.k1) / r + psi_th * sp / r;
    let kap_sth2 = dpsi_th + psi_th * sp / r - k * psi_s / r + (k2 - g.k1) * omega;
    Strains {
        eps_s,
        eps_th,
        gam,
        kap_s,
        kap_th,
        kap_sth2,
        psi_s,
        psi_th,
        omega,
    }
}
