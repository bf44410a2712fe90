//! Tread geometry (docs/model.md §8.2): the tread thickness q(s) along the carcass
//! normal up to the circular tread surface, the shoulder, and the grid of
//! tread columns on which contact is solved.

use crate::model::design::{Design, ModelError};
use crate::solvers::inflation::Inflation;

/// The tread surface over the meridian, measured from the inflated carcass.
#[derive(Clone, Debug)]
pub struct TreadSurface {
    /// Shoulder arc length s_sh (the tread spans |s| <= s_sh).
    pub shoulder_s: f64,
    /// Radius of the inflated tread surface at the crown, R0.
    pub r0: f64,
    /// Column modulus E_t = tread modulus x land ratio.
    pub modulus: f64,
}

/// The tread at one arc-length station.
#[derive(Clone, Copy, Debug)]
pub struct TreadStation {
    pub s: f64,
    /// Tread thickness along the carcass normal.
    pub q: f64,
    /// Radius of the inflated tread surface point.
    pub rho_t: f64,
    /// Lateral position of the tread surface point.
    pub z_t: f64,
    /// |dz_t/ds|, for the ground-plane area element.
    pub dzt_ds: f64,
}

/// Tread thickness and surface point (undeformed) at arc length s.
fn surface(d: &Design, s: f64) -> (f64, f64, f64) {
    let t = &d.tire.tread;
    let c = d.midline.point(0.0).rho + t.crown_thickness - t.surface_radius;
    let p = d.midline.point(s);
    let (sp, cp) = p.phi.sin_cos();
    // |P + q n - (c, 0)| = R1, the root with q near q0
    let (dx, dz) = (p.rho - c, p.z);
    let nd = cp * dx + sp * dz;
    let disc = nd * nd - (dx * dx + dz * dz) + t.surface_radius.powi(2);
    let q = -nd + disc.max(0.0).sqrt();
    (q, p.rho + q * cp, p.z + q * sp)
}

impl TreadSurface {
    pub fn new(d: &Design, inf: &Inflation) -> Result<TreadSurface, ModelError> {
        let half = 0.5 * d.tire.tread.width;
        let mw = d.midline.max_width_point().s;
        if surface(d, mw).2 < half {
            return Err(ModelError::Contact(format!(
                "tread.width = {:.4} m is wider than the tire section ({:.4} m at the tread surface, \
                 whose shape tread.surface_radius = {:.4} m and tread.crown_thickness = {:.4} m set)",
                d.tire.tread.width,
                2.0 * surface(d, mw).2,
                d.tire.tread.surface_radius,
                d.tire.tread.crown_thickness
            )));
        }
        // z_t rises from 0 at the crown: bisect for the shoulder
        let (mut a, mut b) = (0.0, mw);
        for _ in 0..60 {
            let m = 0.5 * (a + b);
            if surface(d, m).2 < half { a = m } else { b = m }
        }
        let shoulder_s = 0.5 * (a + b);
        if surface(d, shoulder_s).0 <= 0.0 {
            return Err(ModelError::Contact(
                "tread.surface_radius: the tread surface passes inside the carcass before the shoulder"
                    .into(),
            ));
        }
        let mut me = TreadSurface {
            shoulder_s,
            r0: 0.0,
            modulus: d.tire.tread.modulus * d.tire.tread.land_ratio,
        };
        me.r0 = me.station(d, inf, 0.0)?.rho_t;
        Ok(me)
    }

    /// The tread at arc length s, on the inflated carcass.
    pub fn station(&self, d: &Design, inf: &Inflation, s: f64) -> Result<TreadStation, ModelError> {
        let (q, rho_t0, z_t) = surface(d, s);
        let st = inf.station(d, s.abs())?;
        let (sp, cp) = st.point.phi.sin_cos();
        // radial displacement of the carcass point in the inflated state
        let grow = -st.fields.u * sp + st.fields.w * cp;
        let h = 1e-6 * d.midline.half_length;
        let dzt_ds = ((surface(d, s + h).2 - surface(d, s - h).2) / (2.0 * h)).abs();
        Ok(TreadStation {
            s,
            q,
            rho_t: rho_t0 + grow,
            z_t,
            dzt_ds,
        })
    }
}
