//! The netting (equilibrium) shape of an inflated net of inextensible cords
//! on the pantograph law (docs/model.md §2, [beyond the seed]).
//!
//! `cos(phi) = f(rho) = (rho^2 - rho_m^2) sin(beta(rho)) / ((rho_c^2 - rho_m^2) sin(beta_c))`
//! is traced in arc length, where it is smooth even at rho_m:
//! `rho' = -sin(phi)`, `z' = cos(phi)`, `phi' = f'(rho)` (differentiate the
//! shape equation along s). The angle is carried as the unit tangent
//! `(c, s) = (cos(phi), sin(phi))`, turning at the rate phi':
//! `c' = -s f'(rho)`, `s' = c f'(rho)`, so that a step needs no sine or
//! cosine (the four pairs per RK4 step were two thirds of its cost, and the
//! shooting takes thousands of steps per design). The right-hand side is
//! smooth, so a classical fixed-step RK4 on a fine grid is accurate to
//! ~1e-11 of the radius; an adaptive crate (ode_solvers) would add nalgebra for no gain in accuracy
//! here, and stepping in fixed steps gives exact, cheap evaluation at any s
//! (one partial step from the stored grid).

use super::point::{GeometryError, MidlinePoint};
use crate::model::tire::{AngleLaw, NettingClosure};

/// RK4 steps of the stored meridian table (error ~1e-11 of the radius).
const STEPS: usize = 600;
/// Trace step while shooting, per unit of (rho_c - rho_b) (about 230 steps
/// per meridian; shape error ~1e-8, far below the shooting tolerance).
const TRACE_STEPS: f64 = 150.0;
/// The coarse trace that scans for the bracket (error below 1e-7 of rho_c, see
/// [`shoot_max_width`]).
const SCAN_STEPS: f64 = 40.0;
/// A coarse z farther than this from the bead half-width (as a fraction of
/// rho_c) has the sign of the fine one.
const SCAN_MARGIN: f64 = 1e-3;

#[derive(Clone, Debug)]
pub(super) struct Netting {
    law: Law,
    h: f64,
    /// State (rho, z, cos(phi), sin(phi)) at s = i h.
    states: Vec<[f64; 4]>,
}

/// The shape function f(rho) and its derivatives.
#[derive(Clone, Copy, Debug)]
struct Law {
    rho_c: f64,
    rho_m: f64,
    pantograph: bool,
    /// sin and cos of the crown angle, once (the shape equation is
    /// evaluated four times per RK4 step, thousands of steps per shape).
    sin_bc: f64,
    cos_bc: f64,
}

impl Law {
    fn new(rho_c: f64, rho_m: f64, beta_c: f64, pantograph: bool) -> Law {
        Law {
            rho_c,
            rho_m,
            pantograph,
            sin_bc: beta_c.sin(),
            cos_bc: beta_c.cos(),
        }
    }

    /// (f, f', f'') at rho.
    fn f(&self, rho: f64) -> [f64; 3] {
        let denom = (self.rho_c.powi(2) - self.rho_m.powi(2)) * self.sin_bc;
        // S = sin(beta(rho)) and its derivatives in rho; cos(beta) = c rho.
        let (s, s1, s2) = if self.pantograph {
            let c = self.cos_bc / self.rho_c;
            let s = (1.0 - (c * rho).powi(2)).max(1e-300).sqrt();
            let s1 = -c * c * rho / s;
            let s2 = -c * c / s - c.powi(4) * rho * rho / s.powi(3);
            (s, s1, s2)
        } else {
            (self.sin_bc, 0.0, 0.0)
        };
        let g = rho * rho - self.rho_m.powi(2);
        [
            g * s / denom,
            (2.0 * rho * s + g * s1) / denom,
            (2.0 * s + 4.0 * rho * s1 + g * s2) / denom,
        ]
    }

    /// d/ds of the state (rho, z, cos(phi), sin(phi)).
    fn rhs(&self, y: [f64; 4]) -> [f64; 4] {
        let turn = self.f(y[0])[1];
        [-y[3], y[2], -y[3] * turn, y[2] * turn]
    }

    fn rk4(&self, y: [f64; 4], h: f64) -> [f64; 4] {
        let add = |a: [f64; 4], b: [f64; 4], t: f64| std::array::from_fn(|i| a[i] + t * b[i]);
        let k1 = self.rhs(y);
        let k2 = self.rhs(add(y, k1, h / 2.0));
        let k3 = self.rhs(add(y, k2, h / 2.0));
        let k4 = self.rhs(add(y, k3, h));
        let mut out = y;
        for i in 0..4 {
            out[i] += h / 6.0 * (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i]);
        }
        out
    }

    /// Trace from the crown until rho = rho_b. Returns the arc length to the
    /// bead and z there, or None when the net turns back (cos(phi) = -1)
    /// before reaching the bead, or cannot exist (cos(phi) would exceed 1).
    fn trace(&self, rho_b: f64, steps: f64) -> Option<(f64, f64)> {
        // step size from a generous bound on the length (half a circle of
        // the crown-to-bead radius difference, times a safety factor)
        let h = (self.rho_c - rho_b) / steps;
        let mut y = [self.rho_c, 0.0, 1.0, 0.0];
        let mut s = 0.0;
        for _ in 0..(20.0 * steps) as usize {
            let next = self.rk4(y, h);
            // phi stays in (0, pi), i.e. sin(phi) > 0: at phi = 0 again the
            // shape equation has cos(phi) = f(rho) > 1 ahead (no net there)
            // and the integrated curve would leave the shape, turning back
            // to the crown; at pi the net turns back above the bead
            if next[3].is_nan() || next[3] <= 0.0 {
                return None;
            }
            if next[0] <= rho_b {
                // land exactly on the bead radius: Newton on the partial step
                let mut dh = (y[0] - rho_b) / y[3].max(1e-12);
                for _ in 0..8 {
                    let p = self.rk4(y, dh);
                    dh -= (p[0] - rho_b) / (-p[3]).min(-1e-12);
                }
                return Some((s + dh, self.rk4(y, dh)[1]));
            }
            y = next;
            s += h;
        }
        None
    }
}

/// One shape of the shooting: rho_m and its trace (arc length to the bead,
/// z there; None: no shape), traced finely or only coarsely.
#[derive(Clone, Copy)]
struct Sample {
    rm: f64,
    trace: Option<(f64, f64)>,
    fine: bool,
}

/// Shoot for the radius of maximum width rho_m in (rho_b, rho_c) whose
/// shape ends at the bead half-width `z_b`; `trace(rho_m, steps)` traces a
/// shape at `steps` per unit of (rho_c - rho_b). Returns rho_m and the arc
/// length of its shape.
///
/// The shapes exist on an interval of rho_m only, and z falls steeply at
/// its narrow end (where the net turns back exactly at the bead), so a
/// bracket grown from one end misses roots there. Instead: sample rho_m on a
/// grid and solve in the first bracket (widest side) where z - z_b changes
/// sign between neighbouring shapes; failing that, bisect every edge between
/// a shape and no shape down to the last shape and look again. Without a
/// bracket, the error is the reachable range [min z, max z] of the shapes
/// found (None: no shape).
///
/// The grid is scanned with coarse traces (a quarter of the cost): a coarse
/// z farther than [`SCAN_MARGIN`] from z_b (ten thousand times its error) has
/// the fine one's sign, and every other sample, every bracket and the
/// fallback are traced finely, so the root is the one a fine scan finds, to
/// the bit.
fn shoot_max_width(
    trace: impl Fn(f64, f64) -> Option<(f64, f64)>,
    rho_b: f64,
    rho_c: f64,
    z_b: f64,
) -> Result<(f64, f64), Option<(f64, f64)>> {
    const GRID: usize = 32;
    let eps = 1e-9 * rho_c;
    let tol = 1e-10 * rho_c;
    let margin = SCAN_MARGIN * rho_c;
    let (a, b) = (rho_b + eps, rho_c - eps);
    let fine = |rm: f64| trace(rm, TRACE_STEPS);
    let refine = |p: &mut Sample| {
        if !p.fine {
            *p = Sample {
                trace: fine(p.rm),
                fine: true,
                ..*p
            };
        }
    };
    // the root (and its length) in one window of neighbouring fine samples,
    // if z - z_b changes sign there
    let window = |w: &[Sample]| {
        let (Some(ta), Some(tb)) = (w[0].trace, w[1].trace) else {
            return None;
        };
        let (fa, fb) = (ta.1 - z_b, tb.1 - z_b);
        if fa.abs() <= tol {
            return Some((w[0].rm, ta.0));
        }
        if fa * fb < 0.0 {
            // illinois wants f(a) > 0 > f(b)
            let sign = fa.signum();
            let root = crate::numeric::roots::illinois(
                |rm| fine(rm).map(|t| (sign * (t.1 - z_b), t.0)).ok_or(()),
                (w[0].rm, sign * fa),
                (w[1].rm, sign * fb),
                tol,
                eps,
                100,
            );
            if let Ok(Some((rm, length, _))) = root {
                return Some((rm, length));
            }
        }
        None
    };
    // the first sign change of z - z_b between neighbouring shapes
    let solve = |samples: &[Sample]| samples.windows(2).find_map(window);
    // The grid is shot in order and each window tried as soon as it is
    // complete: the first window with a root is the one a scan of the whole
    // grid would pick, so the root is the same, and the shapes beyond it
    // (about half the grid for common tires) are never traced.
    let mut samples: Vec<Sample> = Vec::with_capacity(GRID + 1);
    for k in 0..=GRID {
        let rm = a + (b - a) * k as f64 / GRID as f64;
        let coarse = trace(rm, SCAN_STEPS).filter(|t| (t.1 - z_b).abs() > margin);
        samples.push(Sample {
            rm,
            fine: coarse.is_none(),
            trace: coarse.or_else(|| fine(rm)),
        });
        if k == 0 {
            continue;
        }
        let w = &mut samples[k - 1..=k];
        // a window that may hold a root is decided on fine traces
        if let (Some(ta), Some(tb)) = (w[0].trace, w[1].trace) {
            let (fa, fb) = (ta.1 - z_b, tb.1 - z_b);
            if fa * fb < 0.0 || fa.abs() <= tol {
                w.iter_mut().for_each(refine);
            }
        }
        if let Some(root) = window(w) {
            return Ok(root);
        }
    }
    samples.iter_mut().for_each(refine);
    let mut edges = vec![];
    for w in samples.windows(2) {
        let (ok, bad) = match (w[0].trace, w[1].trace) {
            (Some(_), None) => (w[0].rm, w[1].rm),
            (None, Some(_)) => (w[1].rm, w[0].rm),
            _ => continue,
        };
        let (mut ok, mut bad, mut t_ok) = (ok, bad, fine(ok));
        for _ in 0..60 {
            let mid = 0.5 * (ok + bad);
            match fine(mid) {
                Some(t) => (ok, t_ok) = (mid, Some(t)),
                None => bad = mid,
            }
            if (ok - bad).abs() < eps {
                break;
            }
        }
        let sample = |rm, trace| Sample {
            rm,
            trace,
            fine: true,
        };
        edges.push(sample(ok, t_ok));
        edges.push(sample(bad, None));
    }
    samples.extend(edges);
    samples.sort_by(|p, q| p.rm.total_cmp(&q.rm));
    if let Some(root) = solve(&samples) {
        return Ok(root);
    }
    // the last shape itself ends at the bead
    if let Some((rm, (length, _))) = samples
        .last()
        .and_then(|p| p.trace.map(|t| (p.rm, t)))
        .filter(|(_, t)| (t.1 - z_b).abs() <= tol)
    {
        return Ok((rm, length));
    }
    let zs: Vec<f64> = samples
        .iter()
        .filter_map(|p| p.trace.map(|t| t.1))
        .collect();
    if zs.is_empty() {
        return Err(None);
    }
    let lo = zs.iter().copied().fold(f64::INFINITY, f64::min);
    let hi = zs.iter().copied().fold(f64::NEG_INFINITY, f64::max);
    Err(Some((lo, hi)))
}

/// The netting shape (docs/model.md §2.2) and its half length.
pub(super) fn shape(
    rho_c: f64,
    rho_b: f64,
    closure: NettingClosure,
    beta_c: f64,
    law: AngleLaw,
) -> Result<(f64, Netting), GeometryError> {
    let make = |rho_m: f64| Law::new(rho_c, rho_m, beta_c, law == AngleLaw::Pantograph);
    let (law, length) = match closure {
        NettingClosure::MaxWidthRadius(rho_m) => {
            let l = make(rho_m);
            let Some((length, _)) = l.trace(rho_b, TRACE_STEPS) else {
                return Err(GeometryError::NoNettingShape(format!(
                    "with carcass.max_width_radius = {:.4} m the net turns back (cos(phi) = -1) \
                     above carcass.bead_radius = {rho_b:.4} m, or has no shape at all \
                     (cos(phi) > 1) at crown angle {:.2} deg; lower max_width_radius or raise \
                     bead_radius",
                    rho_m,
                    beta_c.to_degrees()
                )));
            };
            (l, length)
        }
        NettingClosure::BeadHalfWidth(z_b) => {
            let (rho_m, length) =
                shoot_max_width(|rm, steps| make(rm).trace(rho_b, steps), rho_b, rho_c, z_b)
                    .map_err(|range| {
                        // a range the shooting found only by overflowing (a crown
                        // angle near 0: the net barely turns) is no range to offer
                        let range = range.filter(|&(lo, hi): &(f64, f64)| {
                            lo.is_finite()
                                && hi.is_finite()
                                && lo.abs().max(hi.abs()) <= 10.0 * rho_c
                        });
                        GeometryError::NoNettingShape(match range {
                            Some((lo, hi)) => format!(
                                "carcass.bead_half_width = {z_b:.4} m is not reachable from \
                         carcass.crown_radius {rho_c:.4} m at plies.crown_angle {:.2} deg to \
                         carcass.bead_radius {rho_b:.4} m; \
                         reachable bead half-widths lie between {lo:.4} m and {hi:.4} m",
                                beta_c.to_degrees()
                            ),
                            None => format!(
                                "no net of cords at plies.crown_angle {:.2} deg closes from \
                         carcass.crown_radius {rho_c:.4} m to carcass.bead_radius {rho_b:.4} m \
                         (carcass.bead_half_width = \
                         {z_b:.4} m); raise plies.crown_angle or carcass.bead_radius",
                                beta_c.to_degrees()
                            ),
                        })
                    })?;
            (make(rho_m), length)
        }
    };
    let h = length / STEPS as f64;
    let mut states = Vec::with_capacity(STEPS + 1);
    let mut y = [rho_c, 0.0, 1.0, 0.0];
    states.push(y);
    for _ in 0..STEPS {
        y = law.rk4(y, h);
        states.push(y);
    }
    Ok((length, Netting { law, h, states }))
}

impl Netting {
    /// The point at 0 <= s <= L: one partial RK4 step from the stored grid.
    pub(super) fn point(&self, s: f64) -> MidlinePoint {
        let i = ((s / self.h).floor() as usize).min(self.states.len() - 2);
        let y = self.law.rk4(self.states[i], s - i as f64 * self.h);
        let [_, f1, f2] = self.law.f(y[0]);
        // the tangent's length stays 1 to the RK4 error
        let phi = y[3].atan2(y[2]);
        MidlinePoint {
            s,
            rho: y[0],
            z: y[1],
            phi,
            k1: f1,
            // d f'(rho)/ds = f''(rho) rho' = -f'' sin(phi)
            dk1: -f2 * phi.sin(),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The trace keeps the netting law's first integral: along the stored
    /// table cos(phi) = f(rho) and the carried tangent stays a unit vector,
    /// to 1e-11 (9.9e-12 measured; bound 3e-11), for crown angles 30-55 deg
    /// and both angle laws (the state carries cos and sin of phi, not phi).
    #[test]
    fn the_trace_keeps_cos_phi_equal_to_the_shape_function() {
        const IN: f64 = 0.0254;
        let (rho_c, rho_b) = (13.6 * IN, 7.6 * IN);
        let mut worst: f64 = 0.0;
        for deg in (30..=55).step_by(5) {
            for law in [AngleLaw::Pantograph, AngleLaw::Constant] {
                let closure = NettingClosure::BeadHalfWidth(2.5 * IN);
                let (length, n) =
                    shape(rho_c, rho_b, closure, (deg as f64).to_radians(), law).unwrap();
                let n = &n;
                for y in &n.states {
                    let f = n.law.f(y[0])[0];
                    worst = worst
                        .max((y[2] - f).abs())
                        .max((y[2].hypot(y[3]) - 1.0).abs());
                }
                // and the points report phi consistently with the tangent
                let p = n.point(0.5 * length);
                assert!((p.phi.cos() - n.law.f(p.rho)[0]).abs() < 1e-11);
            }
        }
        assert!(worst < 3e-11, "{worst:e}");
    }

    /// The coarse scan's premise: wherever both traces find a shape, the
    /// coarse z is within a thousandth of [`SCAN_MARGIN`] of the fine one,
    /// over the grid of rho_m that the shooting samples, for crown angles
    /// from 25 to 60 deg and both angle laws (the docs/model.md §2 bead, and a
    /// narrower one).
    #[test]
    fn coarse_scan_error_is_far_below_its_margin() {
        const IN: f64 = 0.0254;
        let (rho_c, rho_b) = (13.6 * IN, 7.6 * IN);
        let mut worst: f64 = 0.0;
        let mut shapes = 0;
        for deg in (25..=60).step_by(5) {
            for pantograph in [true, false] {
                for k in 0..=64 {
                    let rm = rho_b + (rho_c - rho_b) * (k as f64 + 0.5) / 65.0;
                    let law = Law::new(rho_c, rm, (deg as f64).to_radians(), pantograph);
                    if let (Some(c), Some(f)) =
                        (law.trace(rho_b, SCAN_STEPS), law.trace(rho_b, TRACE_STEPS))
                    {
                        worst = worst.max((c.1 - f.1).abs() / rho_c);
                        shapes += 1;
                    }
                }
            }
        }
        assert!(shapes > 200, "{shapes}");
        assert!(worst < 1e-3 * SCAN_MARGIN, "{worst:e}");
    }

    /// The shooting with the coarse scan returns what it returns when every
    /// trace is fine, bit for bit: the root and its length, or the same
    /// reachable range when there is none. Bead half-widths 0.5-6.5 in on
    /// the docs/model.md §2 crown and bead radii, crown angles 25-60 deg, both
    /// angle laws.
    #[test]
    fn coarse_scan_finds_the_fine_scans_root_to_the_bit() {
        const IN: f64 = 0.0254;
        let (rho_c, rho_b) = (13.6 * IN, 7.6 * IN);
        let bits = |r: Result<(f64, f64), Option<(f64, f64)>>| match r {
            Ok((a, b)) => Ok([a, b].map(f64::to_bits)),
            Err(range) => Err(range.map(|(a, b)| [a, b].map(f64::to_bits))),
        };
        let (mut roots, mut none) = (0, 0);
        for deg in (25..=60).step_by(5) {
            for pantograph in [true, false] {
                let make = |rm| Law::new(rho_c, rm, (deg as f64).to_radians(), pantograph);
                for i in 0..=12 {
                    let z_b = (0.5 + 0.5 * i as f64) * IN;
                    let shoot = |steps: Option<f64>| {
                        shoot_max_width(
                            |rm, s| make(rm).trace(rho_b, steps.unwrap_or(s)),
                            rho_b,
                            rho_c,
                            z_b,
                        )
                    };
                    let (scanned, fine) = (shoot(None), shoot(Some(TRACE_STEPS)));
                    if scanned.is_ok() {
                        roots += 1;
                    } else {
                        none += 1;
                    }
                    assert_eq!(bits(scanned), bits(fine), "{deg} deg, z_b {z_b}");
                }
            }
        }
        assert!(roots > 50 && none > 10, "{roots} roots, {none} without");
    }
}
