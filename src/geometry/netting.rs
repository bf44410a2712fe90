//! The netting (equilibrium) shape of an inflated net of inextensible cords
//! on the pantograph law (MODEL.md A1, [beyond the seed]).
//!
//! `cos(phi) = f(rho) = (rho^2 - rho_m^2) sin(beta(rho)) / ((rho_c^2 - rho_m^2) sin(beta_c))`
//! is traced in arc length, where it is smooth even at rho_m:
//! `rho' = -sin(phi)`, `z' = cos(phi)`, `phi' = f'(rho)` (differentiate the
//! shape equation along s). The right-hand side is smooth, so a classical
//! fixed-step RK4 on a fine grid is accurate to ~1e-12 of the radius; an
//! adaptive crate (ode_solvers) would add nalgebra for no gain in accuracy
//! here, and stepping in fixed steps gives exact, cheap evaluation at any s
//! (one partial step from the stored grid).

use super::{GeometryError, Midline, MidlinePoint, Shape};
use crate::tire::{AngleLaw, NettingClosure};

/// RK4 steps of the stored meridian table (error ~1e-11 of the radius).
const STEPS: usize = 600;
/// Trace step while shooting, per unit of (rho_c - rho_b) (about 230 steps
/// per meridian; shape error ~1e-8, far below the shooting tolerance).
const TRACE_STEPS: f64 = 150.0;

#[derive(Clone, Debug)]
pub(super) struct Netting {
    law: Law,
    h: f64,
    /// State (rho, z, phi) at s = i h.
    states: Vec<[f64; 3]>,
}

/// The shape function f(rho) and its derivatives.
#[derive(Clone, Copy, Debug)]
struct Law {
    rho_c: f64,
    rho_m: f64,
    beta_c: f64,
    pantograph: bool,
}

impl Law {
    /// (f, f', f'') at rho.
    fn f(&self, rho: f64) -> [f64; 3] {
        let denom = (self.rho_c.powi(2) - self.rho_m.powi(2)) * self.beta_c.sin();
        // S = sin(beta(rho)) and its derivatives in rho; cos(beta) = c rho.
        let (s, s1, s2) = if self.pantograph {
            let c = self.beta_c.cos() / self.rho_c;
            let s = (1.0 - (c * rho).powi(2)).max(1e-300).sqrt();
            let s1 = -c * c * rho / s;
            let s2 = -c * c / s - c.powi(4) * rho * rho / s.powi(3);
            (s, s1, s2)
        } else {
            (self.beta_c.sin(), 0.0, 0.0)
        };
        let g = rho * rho - self.rho_m.powi(2);
        [
            g * s / denom,
            (2.0 * rho * s + g * s1) / denom,
            (2.0 * s + 4.0 * rho * s1 + g * s2) / denom,
        ]
    }

    fn rhs(&self, y: [f64; 3]) -> [f64; 3] {
        [-y[2].sin(), y[2].cos(), self.f(y[0])[1]]
    }

    fn rk4(&self, y: [f64; 3], h: f64) -> [f64; 3] {
        let add =
            |a: [f64; 3], b: [f64; 3], t: f64| [a[0] + t * b[0], a[1] + t * b[1], a[2] + t * b[2]];
        let k1 = self.rhs(y);
        let k2 = self.rhs(add(y, k1, h / 2.0));
        let k3 = self.rhs(add(y, k2, h / 2.0));
        let k4 = self.rhs(add(y, k3, h));
        let mut out = y;
        for i in 0..3 {
            out[i] += h / 6.0 * (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i]);
        }
        out
    }

    /// Trace from the crown until rho = rho_b. Returns the arc length to the
    /// bead and z there, or None when the net turns back (cos(phi) = -1)
    /// before reaching the bead.
    fn trace(&self, rho_b: f64) -> Option<(f64, f64)> {
        // step size from a generous bound on the length (half a circle of
        // the crown-to-bead radius difference, times a safety factor)
        let h = (self.rho_c - rho_b) / TRACE_STEPS;
        let mut y = [self.rho_c, 0.0, 0.0];
        let mut s = 0.0;
        for _ in 0..(20.0 * TRACE_STEPS) as usize {
            let next = self.rk4(y, h);
            if next[2] >= std::f64::consts::PI || next[2].is_nan() {
                return None;
            }
            if next[0] <= rho_b {
                // land exactly on the bead radius: Newton on the partial step
                let mut dh = (y[0] - rho_b) / y[2].sin().max(1e-12);
                for _ in 0..8 {
                    let p = self.rk4(y, dh);
                    dh -= (p[0] - rho_b) / (-p[2].sin()).min(-1e-12);
                }
                return Some((s + dh, self.rk4(y, dh)[1]));
            }
            y = next;
            s += h;
        }
        None
    }
}

/// Build the netting midline (MODEL.md A1).
pub fn netting_profile(
    rho_c: f64,
    rho_b: f64,
    closure: NettingClosure,
    beta_c: f64,
    law: AngleLaw,
) -> Result<Midline, GeometryError> {
    let make = |rho_m: f64| Law {
        rho_c,
        rho_m,
        beta_c,
        pantograph: law == AngleLaw::Pantograph,
    };
    let law = match closure {
        NettingClosure::MaxWidthRadius(rho_m) => {
            let l = make(rho_m);
            if l.trace(rho_b).is_none() {
                return Err(GeometryError::NoNettingShape(format!(
                    "with carcass.max_width_radius = {:.4} m the net turns back (cos(phi) = -1) \
                     above carcass.bead_radius = {rho_b:.4} m; lower max_width_radius or raise bead_radius",
                    rho_m
                )));
            }
            l
        }
        NettingClosure::BeadHalfWidth(z_b) => {
            // z at the bead falls as rho_m rises, until the net turns back
            // before the bead. Bisect until the root is bracketed by traceable
            // shapes, then regula falsi (Illinois).
            let eps = 1e-9 * rho_c;
            let tol = 1e-10 * rho_c;
            let z_at = |rm: f64| make(rm).trace(rho_b).map(|t| t.1 - z_b);
            let (mut lo, mut hi) = (rho_b + eps, rho_c - eps);
            let widest = z_at(lo);
            let mut f_lo = widest.unwrap_or(f64::NAN);
            let mut f_hi = f64::NAN;
            if f_lo >= 0.0 {
                for _ in 0..60 {
                    match z_at(hi) {
                        Some(f) if f < 0.0 => {
                            f_hi = f;
                            break;
                        }
                        Some(f) => {
                            (lo, f_lo) = (hi, f);
                            hi = 0.5 * (hi + rho_c);
                        }
                        None => hi = 0.5 * (lo + hi),
                    }
                    if hi - lo < eps {
                        break;
                    }
                }
            }
            let mut found = None;
            if f_lo.abs() <= tol {
                found = Some(lo);
            } else if f_lo > 0.0 && f_hi < 0.0 {
                let z = |rm: f64| z_at(rm).ok_or(()).map(|f| (f, ()));
                found = crate::roots::illinois(z, (lo, f_lo), (hi, f_hi), tol, eps, 100)
                    .ok()
                    .flatten()
                    .map(|r| r.0);
            }
            match found {
                Some(rm) => make(rm),
                None => {
                    // the narrowest shape turns back exactly at the bead:
                    // bisect on success of the trace
                    let (mut ok, mut bad) = (rho_b + eps, rho_c - eps);
                    for _ in 0..56 {
                        let mid = 0.5 * (ok + bad);
                        if make(mid).trace(rho_b).is_some() {
                            ok = mid
                        } else {
                            bad = mid
                        }
                    }
                    let narrowest = make(ok).trace(rho_b).map(|t| t.1);
                    return Err(GeometryError::NoNettingShape(format!(
                        "carcass.bead_half_width = {z_b:.4} m is not reachable from crown radius \
                         {rho_c:.4} m at crown angle {:.2} deg to bead radius {rho_b:.4} m; \
                         reachable bead half-widths lie between {:.4} m and {:.4} m",
                        beta_c.to_degrees(),
                        narrowest.unwrap_or(f64::NAN),
                        widest.map_or(f64::NAN, |f| f + z_b),
                    )));
                }
            }
        }
    };
    let (length, _) = law.trace(rho_b).expect("checked above");
    let h = length / STEPS as f64;
    let mut states = Vec::with_capacity(STEPS + 1);
    let mut y = [rho_c, 0.0, 0.0];
    states.push(y);
    for _ in 0..STEPS {
        y = law.rk4(y, h);
        states.push(y);
    }
    Ok(Midline::finish(
        length,
        Shape::Netting(Netting { law, h, states }),
    ))
}

impl Netting {
    /// The point at 0 <= s <= L: one partial RK4 step from the stored grid.
    pub(super) fn point(&self, s: f64) -> MidlinePoint {
        let i = ((s / self.h).floor() as usize).min(self.states.len() - 2);
        let y = self.law.rk4(self.states[i], s - i as f64 * self.h);
        let [_, f1, f2] = self.law.f(y[0]);
        MidlinePoint {
            s,
            rho: y[0],
            z: y[1],
            phi: y[2],
            k1: f1,
            // d f'(rho)/ds = f''(rho) rho' = -f'' sin(phi)
            dk1: -f2 * y[2].sin(),
        }
    }
}
