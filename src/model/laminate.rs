//! Cord-rubber laminate (docs/model.md §3): pantograph cord path, Halpin-Tsai ply
//! constants, and the balanced orthotropic A and D of classical lamination
//! theory. Axes: x along the circumference (theta), y along the meridian (s);
//! the cords of a `+beta` ply lie at `beta` from x.

use crate::model::tire::{AngleLaw, Plies, Rubber};

/// Bad laminate input.
#[derive(Debug, thiserror::Error)]
pub enum LaminateError {
    #[error(
        "plies.end_count, plies.cord_diameter, plies.gauge: cord volume fraction V = {v:.3} at \
         s = {s:.4} m (cord angle {beta_deg:.1} deg) must lie in [0, 0.9] (V = n pi d^2 / 4 / \
         gauge, the ends per width n growing from the crown's as the radius falls: \
         carcass.crown_radius, carcass.bead_radius and plies.crown_angle set how much)"
    )]
    VolumeFraction { v: f64, s: f64, beta_deg: f64 },
}

/// Orthotropic in-plane stiffness in the (s, theta) axes of the shell.
#[derive(Clone, Copy, Debug, PartialEq, Default)]
pub struct Ortho {
    pub ss: f64,
    pub tt: f64,
    pub st: f64,
    pub shear: f64,
}

/// Ply stiffness rotated to the shell axes (the `Qbar` of a `+beta` ply,
/// x = theta, y = s); the `-beta` ply has the odd terms negated.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PlyStiffness {
    pub q11: f64,
    pub q22: f64,
    pub q12: f64,
    pub q66: f64,
}

/// The laminate at one meridian station.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Laminate {
    /// Cord angle from the circumferential direction.
    pub beta: f64,
    /// Cord ends per unit width (normal to the cords).
    pub ends: f64,
    pub volume_fraction: f64,
    /// Membrane stiffness A (force per length).
    pub a: Ortho,
    /// Bending stiffness D (force times length).
    pub d: Ortho,
    /// Ply stiffness in material axes (1 along the cords).
    pub ply: PlyStiffness,
    /// (cos beta, sin beta), kept for the ply stresses: the report
    /// evaluates them at thousands of points per design.
    pub cos_sin_beta: (f64, f64),
}

/// Lamina engineering constants, cord direction 1 (docs/model.md §3).
pub(crate) fn lamina(v: f64, plies: &Plies, rubber: &Rubber) -> (f64, f64, f64, f64) {
    let g_r = rubber.shear_modulus;
    let e_r = 2.0 * g_r * (1.0 + rubber.poisson); // = 3 G_r for nu_r = 0.5
    let e1 = plies.cord_modulus * v + e_r * (1.0 - v);
    let e2 = e_r * (1.0 + 2.0 * v) / (1.0 - v);
    let g12 = g_r * (1.0 + v) / (1.0 - v);
    let nu12 = plies.cord_poisson * v + rubber.poisson * (1.0 - v);
    (e1, e2, g12, nu12)
}

/// Cord angle and end count at radius rho (pantograph law, docs/model.md §3).
pub(crate) fn cord_path(rho: f64, rho_c: f64, plies: &Plies) -> (f64, f64) {
    let bc = plies.crown_angle;
    let beta = match plies.angle_law {
        AngleLaw::Constant => bc,
        AngleLaw::Pantograph => (rho * bc.cos() / rho_c).clamp(-1.0, 1.0).acos(),
    };
    let ends = plies.end_count * rho_c * bc.sin() / (rho * beta.sin());
    (beta, ends)
}

impl Laminate {
    /// The laminate at radius rho (arc length s only for error messages).
    pub fn at(
        rho: f64,
        s: f64,
        rho_c: f64,
        plies: &Plies,
        rubber: &Rubber,
    ) -> Result<Laminate, LaminateError> {
        let (beta, ends) = cord_path(rho, rho_c, plies);
        let d = plies.cord_diameter;
        let v = ends * std::f64::consts::PI * d * d / 4.0 / plies.gauge;
        if !(0.0..=0.9).contains(&v) {
            return Err(LaminateError::VolumeFraction {
                v,
                s,
                beta_deg: beta.to_degrees(),
            });
        }
        let (e1, e2, g12, nu12) = lamina(v, plies, rubber);
        let nu21 = nu12 * e2 / e1;
        let den = 1.0 - nu12 * nu21;
        let ply = PlyStiffness {
            q11: e1 / den,
            q22: e2 / den,
            q12: nu12 * e2 / den,
            q66: g12,
        };
        let (c, sn) = (beta.cos(), beta.sin());
        let (c2, s2) = (c * c, sn * sn);
        let PlyStiffness { q11, q22, q12, q66 } = ply;
        // Qbar of the rotated ply; xx is circumferential, yy meridional.
        let xx = q11 * c2 * c2 + 2.0 * (q12 + 2.0 * q66) * s2 * c2 + q22 * s2 * s2;
        let yy = q11 * s2 * s2 + 2.0 * (q12 + 2.0 * q66) * s2 * c2 + q22 * c2 * c2;
        let xy = (q11 + q22 - 4.0 * q66) * s2 * c2 + q12 * (s2 * s2 + c2 * c2);
        let ss66 = (q11 + q22 - 2.0 * q12 - 2.0 * q66) * s2 * c2 + q66 * (s2 * s2 + c2 * c2);
        // Balanced +-beta stack: A16 = A26 = 0; B, D16, D26 dropped (A2).
        let h = plies.count as f64 * plies.gauge;
        let qbar = Ortho {
            ss: yy,
            tt: xx,
            st: xy,
            shear: ss66,
        };
        let scale = |o: Ortho, f: f64| Ortho {
            ss: o.ss * f,
            tt: o.tt * f,
            st: o.st * f,
            shear: o.shear * f,
        };
        Ok(Laminate {
            beta,
            ends,
            volume_fraction: v,
            a: scale(qbar, h),
            d: scale(qbar, h.powi(3) / 12.0),
            ply,
            cos_sin_beta: (c, sn),
        })
    }

    /// Distance of ply `k` (0 = innermost) mid-surface from the midline, and its
    /// sign of the cord angle (outermost ply +beta, alternating inward).
    pub(crate) fn ply_position(k: usize, plies: &Plies) -> (f64, f64) {
        let t = plies.gauge;
        let np = plies.count;
        let z = -0.5 * np as f64 * t + (k as f64 + 0.5) * t;
        let sign = if (np - 1 - k).is_multiple_of(2) {
            1.0
        } else {
            -1.0
        };
        (z, sign)
    }

    /// Stress (sigma_s, sigma_th, tau) of a ply of cord-angle sign `sign`
    /// under the ply strain (eps_s, eps_th, gam), through its material axes.
    pub(crate) fn ply_stress(&self, strain: [f64; 3], sign: f64) -> [f64; 3] {
        let [es, et, g] = strain;
        let (c, s) = (self.cos_sin_beta.0, sign * self.cos_sin_beta.1);
        let e1 = et * c * c + es * s * s + g * s * c;
        let e2 = et * s * s + es * c * c - g * s * c;
        let g12 = 2.0 * s * c * (es - et) + (c * c - s * s) * g;
        let PlyStiffness { q11, q22, q12, q66 } = self.ply;
        let (s1, s2, t12) = (q11 * e1 + q12 * e2, q12 * e1 + q22 * e2, q66 * g12);
        [
            s1 * s * s + s2 * c * c + 2.0 * t12 * s * c,
            s1 * c * c + s2 * s * s - 2.0 * t12 * s * c,
            (s1 - s2) * s * c + t12 * (c * c - s * s),
        ]
    }

    /// Force per cord in a ply of cord-angle sign `sign` from its strain
    /// (eps_s, eps_th, gam) (docs/model.md §9.3: `P = sigma_11 t / n`).
    pub(crate) fn cord_force(&self, strain: [f64; 3], sign: f64, gauge: f64) -> f64 {
        let [es, et, g] = strain;
        let (c, s) = (self.cos_sin_beta.0, sign * self.cos_sin_beta.1);
        let e1 = et * c * c + es * s * s + g * s * c;
        let e2 = et * s * s + es * c * c - g * s * c;
        let sigma11 = self.ply.q11 * e1 + self.ply.q12 * e2;
        sigma11 * gauge / self.ends
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn plies() -> Plies {
        Plies {
            count: 4,
            crown_angle: 36f64.to_radians(),
            cord_modulus: 3.4e9,
            cord_diameter: 0.66e-3,
            end_count: 23.0 / 0.0254,
            gauge: 1e-3,
            angle_law: AngleLaw::Pantograph,
            cord_poisson: 0.3,
            breaking_strength: None,
        }
    }
    const RUBBER: Rubber = Rubber {
        shear_modulus: 1e6,
        poisson: 0.5,
    };

    #[test]
    fn pantograph_law_and_end_count_conservation() {
        let p = plies();
        let rc = 0.345;
        let (b, n) = cord_path(0.9 * rc, rc, &p);
        assert!((b.cos() / (0.9 * rc) - p.crown_angle.cos() / rc).abs() < 1e-12);
        let lhs = n * 0.9 * rc * b.sin();
        let rhs = p.end_count * rc * p.crown_angle.sin();
        assert!((lhs / rhs - 1.0).abs() < 1e-12);
    }

    #[test]
    fn a_matrix_invariants_of_a_rotated_ply() {
        // Qbar11 + Qbar22 + 2 Qbar12 is invariant under rotation.
        let p = plies();
        let l1 = Laminate::at(0.345, 0.0, 0.345, &p, &RUBBER).unwrap();
        let l2 = Laminate::at(0.25, 0.1, 0.345, &p, &RUBBER).unwrap();
        let inv = |l: &Laminate| (l.a.ss + l.a.tt + 2.0 * l.a.st) / (p.count as f64 * p.gauge);
        for l in [l1, l2] {
            let q = l.ply;
            let plain = q.q11 + q.q22 + 2.0 * q.q12;
            assert!((inv(&l) / plain - 1.0).abs() < 1e-12);
        }
        assert!(l2.beta > l1.beta && l2.ends > l1.ends);
        // D = A h^2 / 12 for identical plies
        let h = 4e-3;
        assert!((l1.d.tt / (l1.a.tt * h * h / 12.0) - 1.0).abs() < 1e-12);
    }

    #[test]
    fn volume_fraction_above_point_nine_is_an_error() {
        let mut p = plies();
        p.cord_diameter = 1.2e-3;
        let e = Laminate::at(0.345, 0.0, 0.345, &p, &RUBBER).unwrap_err();
        assert!(e.to_string().contains("cord volume fraction"), "{e}");
    }

    #[test]
    fn ply_stresses_of_a_balanced_pair_sum_to_the_a_matrix() {
        // sum over +-beta plies of sigma t = A eps (the odd terms cancel)
        let p = plies();
        let l = Laminate::at(0.3, 0.0, 0.345, &p, &RUBBER).unwrap();
        let e = [1e-3, -4e-4, 7e-4];
        let (a, b) = (l.ply_stress(e, 1.0), l.ply_stress(e, -1.0));
        let h = p.count as f64 * p.gauge;
        let n = |i: usize| 0.5 * (a[i] + b[i]) * h;
        let want = [
            l.a.ss * e[0] + l.a.st * e[1],
            l.a.st * e[0] + l.a.tt * e[1],
            l.a.shear * e[2],
        ];
        for (i, w) in want.iter().enumerate() {
            assert!((n(i) - w).abs() < 1e-9 * w.abs().max(1.0), "{i}");
        }
        // and a single ply does carry the shear coupling
        assert!((a[2] - b[2]).abs() > 1e-3 * a[2].abs());
    }

    #[test]
    fn cord_force_of_pure_cord_strain() {
        // strain e along the cords only: eps_th = e cos^2, eps_s = e sin^2,
        // gam = 2 e sin cos; then sigma11 = Q11 e + Q12 e2 with e2 = 0.
        let p = plies();
        let l = Laminate::at(0.345, 0.0, 0.345, &p, &RUBBER).unwrap();
        let (c, s) = (l.beta.cos(), l.beta.sin());
        let e = 1e-3;
        let f = l.cord_force([e * s * s, e * c * c, 2.0 * e * s * c], 1.0, p.gauge);
        assert!((f / (l.ply.q11 * e * p.gauge / l.ends) - 1.0).abs() < 1e-12);
    }
}
