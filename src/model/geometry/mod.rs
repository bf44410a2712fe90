//! Carcass midline geometry (docs/model.md §2): the meridian curve (rho(s), z(s)),
//! its normal angle phi(s) and meridional curvature 1/r1 = dphi/ds, from a
//! netting shape or a table of points.

mod netting;
mod point;
mod spline;

pub use point::{GeometryError, MidlinePoint};

use crate::model::tire::{AngleLaw, NettingClosure, Profile, Tire};

/// The carcass midline from crown (s = 0) to bead (s = +-L), symmetric.
#[derive(Clone, Debug)]
pub struct Midline {
    /// Half meridian length L (crown to bead).
    pub half_length: f64,
    /// Radius of maximum section width (where cos(phi) = 0).
    pub rho_max_width: f64,
    /// [`Midline::max_width_point`], found once when the midline is built
    /// (every design of a sweep that shares the midline reads it).
    max_width: MidlinePoint,
    shape: Shape,
}

#[derive(Clone, Debug)]
enum Shape {
    Netting(netting::Netting),
    Table(Box<spline::ArcSpline>),
}

impl Midline {
    /// Build the midline of a tire.
    pub fn of_tire(tire: &Tire) -> Result<Midline, GeometryError> {
        match &tire.profile {
            Profile::Netting {
                crown_radius,
                bead_radius,
                closure,
            } => netting_profile(
                *crown_radius,
                *bead_radius,
                *closure,
                tire.plies.crown_angle,
                tire.plies.angle_law,
            ),
            Profile::Table { rho, z, precision } => Midline::from_points(rho, z, *precision),
        }
    }

    /// A smooth (quintic spline) midline through exact table points, crown
    /// first.
    pub fn from_table(rho: &[f64], z: &[f64]) -> Result<Midline, GeometryError> {
        Self::from_points(rho, z, 0.0)
    }

    /// A smooth (quintic smoothing spline) midline fitted to table points
    /// known to within `precision` (0: through them), crown first.
    pub fn from_points(rho: &[f64], z: &[f64], precision: f64) -> Result<Midline, GeometryError> {
        let spline = spline::ArcSpline::through_half_profile(rho, z, precision)?;
        Ok(Midline::finish(
            spline.half_length(),
            Shape::Table(Box::new(spline)),
        ))
    }

    fn finish(half_length: f64, shape: Shape) -> Midline {
        let mut m = Midline {
            half_length,
            rho_max_width: f64::NAN,
            max_width: MidlinePoint {
                s: f64::NAN,
                rho: f64::NAN,
                z: f64::NAN,
                phi: f64::NAN,
                k1: f64::NAN,
                dk1: f64::NAN,
            },
            shape,
        };
        m.max_width = m.find_max_width_point();
        m.rho_max_width = m.max_width.rho;
        m
    }

    /// The point at arc length `s` in [-L, L].
    pub fn point(&self, s: f64) -> MidlinePoint {
        let a = s.abs().min(self.half_length);
        let p = match &self.shape {
            Shape::Netting(n) => n.point(a),
            Shape::Table(t) => t.point(a),
        };
        if s < 0.0 { p.mirrored() } else { p }
    }

    /// The point of maximum section width (cos(phi) = 0), or the widest point
    /// if phi never reaches 90 deg.
    pub fn max_width_point(&self) -> MidlinePoint {
        self.max_width
    }

    /// The search behind [`Midline::max_width_point`]: 100 samples, then
    /// bisection on the sign of cos(phi).
    fn find_max_width_point(&self) -> MidlinePoint {
        let l = self.half_length;
        let n = 100;
        let samples: Vec<MidlinePoint> = (0..=n)
            .map(|i| self.point(l * i as f64 / n as f64))
            .collect();
        let crossing = samples
            .windows(2)
            .find(|w| w[0].phi.cos() > 0.0 && w[1].phi.cos() <= 0.0);
        match crossing {
            Some(w) => {
                let (mut a, mut b) = (w[0].s, w[1].s);
                for _ in 0..60 {
                    let m = 0.5 * (a + b);
                    if self.point(m).phi.cos() > 0.0 {
                        a = m
                    } else {
                        b = m
                    }
                }
                self.point(0.5 * (a + b))
            }
            None => *samples
                .iter()
                .max_by(|p, q| p.z.total_cmp(&q.z))
                .expect("samples are not empty"),
        }
    }
}

/// Build the netting midline (docs/model.md §2.2).
pub fn netting_profile(
    rho_c: f64,
    rho_b: f64,
    closure: NettingClosure,
    beta_c: f64,
    law: AngleLaw,
) -> Result<Midline, GeometryError> {
    let (length, n) = netting::shape(rho_c, rho_b, closure, beta_c, law)?;
    Ok(Midline::finish(length, Shape::Netting(n)))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::model::tire::{AngleLaw, NettingClosure};

    const IN: f64 = 0.0254;

    #[test]
    fn netting_worked_figure_of_model_md() {
        // docs/model.md §2: rho_c = 13.6 in, beta_c = 36 deg, bead (7.6 in, 2.5 in)
        // gives rho_m ~ 10.2 in, half-width ~ 4.05 in, half meridian ~ 9.06 in.
        let m = netting_profile(
            13.6 * IN,
            7.6 * IN,
            NettingClosure::BeadHalfWidth(2.5 * IN),
            36f64.to_radians(),
            AngleLaw::Pantograph,
        )
        .unwrap();
        assert!(
            (m.rho_max_width / IN - 10.2).abs() < 0.05,
            "{}",
            m.rho_max_width / IN
        );
        // to the digits docs/model.md §2 prints
        assert!((m.max_width_point().z / IN - 4.05).abs() <= 0.005);
        assert!(
            (m.half_length / IN - 9.06).abs() <= 0.005,
            "{}",
            m.half_length / IN
        );
        let bead = m.point(m.half_length);
        assert!((bead.rho / IN - 7.6).abs() < 1e-6 && (bead.z / IN - 2.5).abs() < 1e-6);
        // the netting equation holds along the whole meridian
        let (rc, rm, bc) = (13.6 * IN, m.rho_max_width, 36f64.to_radians());
        for i in 0..=20 {
            let p = m.point(m.half_length * i as f64 / 20.0);
            let beta = (p.rho * bc.cos() / rc).acos();
            let f = (p.rho.powi(2) - rm * rm) * beta.sin() / ((rc * rc - rm * rm) * bc.sin());
            assert!((p.phi.cos() - f).abs() < 1e-6, "s = {}", p.s);
        }
    }

    /// Max curvature error of the spline through n points of a circular arc.
    fn circle_curvature_error(n: usize) -> f64 {
        // A circular meridian of radius a centred at rho0: k1 = 1/a exactly.
        let (rho0, a) = (0.25, 0.08);
        let t: Vec<f64> = (0..n).map(|i| 2.4 * i as f64 / (n - 1) as f64).collect();
        let rho: Vec<f64> = t.iter().map(|t| rho0 + a * t.cos()).collect();
        let z: Vec<f64> = t.iter().map(|t| a * t.sin()).collect();
        let m = Midline::from_table(&rho, &z).unwrap();
        assert!((m.half_length - 2.4 * a).abs() < 1e-5 * a);
        let mut worst: f64 = 0.0;
        let mut prev = m.point(0.0);
        for i in 0..=400 {
            let p = m.point(m.half_length * i as f64 / 400.0);
            assert!(
                (p.phi - p.s / a).abs() < 1e-3,
                "phi {} vs {}",
                p.phi,
                p.s / a
            );
            // curvature is continuous: neighbours differ by about dk1 ds
            let jump = (p.k1 - prev.k1) - 0.5 * (p.dk1 + prev.dk1) * (p.s - prev.s);
            assert!(jump.abs() * a < 1e-6, "curvature jump {jump}");
            worst = worst.max((p.k1 * a - 1.0).abs());
            prev = p;
        }
        worst
    }

    #[test]
    fn table_spline_curvature_is_smooth_and_converges() {
        let (e1, e2) = (circle_curvature_error(10), circle_curvature_error(20));
        assert!(e2 < 2e-4, "{e1} {e2}");
        // a quintic spline's curvature converges at about h^4
        assert!(e1 / e2 > 8.0, "{e1} {e2}");
    }

    #[test]
    fn smoothing_removes_rounding_noise_from_the_curvature() {
        // a circular meridian (k1 = 1/a) at 200 points rounded to 0.1 mm
        let (rho0, a, step) = (0.25, 0.08, 1e-4);
        let n = 200;
        let round = |v: f64| (v / step).round() * step;
        let t: Vec<f64> = (0..n).map(|i| 2.4 * i as f64 / (n - 1) as f64).collect();
        let rho: Vec<f64> = t.iter().map(|t| round(rho0 + a * t.cos())).collect();
        let z: Vec<f64> = t.iter().map(|t| round(a * t.sin())).collect();
        // worst curvature error over the meridian short of the bead end,
        // where the smoothing spline's natural end condition (no third
        // derivative) bends the curvature over the last few points
        let worst = |m: &Midline| {
            (0..=90)
                .map(|i| (m.point(m.half_length * i as f64 / 100.0).k1 * a - 1.0).abs())
                .fold(0.0, f64::max)
        };
        let through = worst(&Midline::from_table(&rho, &z).unwrap());
        let smooth = Midline::from_points(&rho, &z, 0.5 * step).unwrap();
        let fitted = worst(&smooth);
        assert!(through > 0.5, "interpolated: {through}");
        assert!(fitted < 0.02, "smoothed: {fitted}");
        // the fitted curve stays within the rounding of the circle
        for i in 0..=100 {
            let p = smooth.point(smooth.half_length * i as f64 / 100.0);
            let d = ((p.rho - rho0).hypot(p.z) - a).abs();
            assert!(d < 0.5 * step, "{d} at {i}");
        }
        let dl = smooth.half_length - 2.4 * a;
        assert!(dl.abs() < 2.0 * step, "half length off by {dl}");
    }

    #[test]
    fn netting_shape_that_cannot_reach_the_bead_is_an_error() {
        let e = netting_profile(
            13.6 * IN,
            7.6 * IN,
            NettingClosure::BeadHalfWidth(9.0 * IN),
            36f64.to_radians(),
            AngleLaw::Pantograph,
        )
        .unwrap_err();
        assert!(e.to_string().contains("bead_half_width"), "{e}");
    }
}
