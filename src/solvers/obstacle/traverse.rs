//! One traversal (docs/model.md §10.4-10.5): the carriage equations with
//! the segment forces, integrated by classical RK4 at a stable step.

use super::profile::Obstacle;
use super::setup::*;
use crate::bail_input;
use crate::model::error::Result;
use serde::Serialize;

/// Everything a traversal needs.
#[derive(Clone, Debug)]
pub struct Traversal {
    pub segments: Segments,
    /// Segment spring coefficient K.
    pub k: f64,
    pub carriage: Carriage,
    /// Total static load on the tire, m g + F0.
    pub load: f64,
    pub speed: f64,
    pub obstacle: Obstacle,
    /// Fixed RK4 step.
    pub dt: f64,
}

/// One recorded instant.
#[derive(Clone, Debug, PartialEq)]
pub struct Sample {
    pub t: f64,
    pub x: f64,
    pub z: f64,
    pub z_acc: f64,
    pub fx: f64,
    pub fz: f64,
    pub ground: f64,
    pub deltas: Vec<f64>,
}

/// Result of a traversal.
#[derive(Clone, Debug)]
pub struct Run {
    pub history: Vec<Sample>,
    pub static_deflection: f64,
    pub summary: RunFigures,
}

#[derive(Clone, Debug, Default, Serialize)]
#[allow(non_snake_case)]
pub struct RunFigures {
    pub static_deflection_m: f64,
    pub peak_fx_N: f64,
    pub min_fx_N: f64,
    pub peak_fz_N: f64,
    pub peak_z_m: f64,
    pub min_z_m: f64,
    /// Time during which the obstacle deflects some segment.
    pub response_duration_s: f64,
    /// Time during which the obstacle is directly under the axle.
    pub obstacle_duration_s: f64,
    /// Time until the motion has died out after the obstacle.
    pub end_time_s: f64,
}

impl Traversal {
    /// Where the obstacle's foot lies at t = 0: just ahead of the active region.
    fn start_gap(&self) -> f64 {
        self.segments.radius * (self.reach() + 0.05)
    }

    /// sin of the foremost segment angle.
    fn reach(&self) -> f64 {
        self.segments.sin.iter().copied().fold(0.0, f64::max)
    }

    /// The window over which a segment dashpot takes the terrain slope: the
    /// segment's width. A vertical face then loads the dashpot over the time
    /// the segment takes to cross it rather than in one instant (an impulse
    /// that no step resolves; README).
    fn slope_window(&self) -> f64 {
        self.segments.width().max(MIN_SLOPE_WINDOW)
    }

    /// The eigenvalues of the vertical mode (all segment springs and
    /// dashpots in contact, the stiffest state) and the horizontal mode.
    fn eigenvalues(&self) -> Vec<(f64, f64)> {
        let c = &self.carriage;
        let cos: f64 = self.segments.cos.iter().sum();
        let mut e = roots(
            c.mass_kg,
            self.k * cos,
            c.B_V_N_s_per_m + c.segment_damping_N_s_per_m * cos,
        )
        .to_vec();
        e.extend(roots(c.mass_kg, c.K_H_N_per_m, c.B_H_N_s_per_m));
        e
    }

    /// The largest stable RK4 step for this tire and carriage.
    pub fn stable_dt(&self) -> f64 {
        stable_step(&self.eigenvalues())
    }

    /// The shortest time scale of the system: the fastest mode (1 / |s|),
    /// the time the terrain takes to pass the obstacle's shortest feature,
    /// and with segment dashpots the time it takes to pass their slope
    /// window.
    pub fn fastest_time_scale(&self) -> f64 {
        let modes = self
            .eigenvalues()
            .iter()
            .map(|(re, im)| 1.0 / re.hypot(*im))
            .fold(f64::INFINITY, f64::min);
        let mut length = self.obstacle.shortest_feature().unwrap_or(f64::INFINITY);
        if self.carriage.segment_damping_N_s_per_m > 0.0 {
            length = length.min(self.slope_window());
        }
        modes.min(length / self.speed)
    }

    /// The default time step: 1/128 of the fastest time scale (README).
    pub fn default_dt(&self) -> f64 {
        self.fastest_time_scale() / STEPS_PER_SCALE
    }

    /// The simulated time after which the run stops even if still moving.
    fn t_max(&self) -> f64 {
        let length = self.obstacle.length();
        let behind = self.segments.radius * self.reach();
        // the obstacle's end has passed behind the active region
        let run = if length.is_finite() { length } else { 0.0 };
        // 20 decay times of the slowest mode (e^-20 of its amplitude) and the
        // 0.2 s quiet window, at most TAIL_S (undamped carriages); the modes
        // as on flat ground at rest: the segments in contact there, no
        // segment dashpots (fewer contacts decay more slowly)
        let c = &self.carriage;
        let d0 = self
            .segments
            .static_deflection(self.k, self.load)
            .unwrap_or(0.0);
        let k_rest: f64 = (self.segments.cos.iter().zip(&self.segments.thresholds))
            .filter(|(_, h)| **h < d0)
            .map(|(co, _)| self.k * co)
            .sum();
        let decay = roots(c.mass_kg, k_rest, c.B_V_N_s_per_m)
            .into_iter()
            .chain(roots(c.mass_kg, c.K_H_N_per_m, c.B_H_N_s_per_m))
            .map(|(re, _)| -1.0 / re)
            .fold(0.0, f64::max);
        (self.start_gap() + run + behind) / self.speed + (20.0 * decay + 0.2).min(TAIL_S)
    }

    /// Check what no step of the run can fix: an obstacle taller than the
    /// active region, an unstable step, and more work or history than
    /// bounded. `names` names the flags or keys in the messages.
    pub fn check(&self, names: Names) -> Result<()> {
        self.segments.check_obstacle(&self.obstacle, names)?;
        let (dt, label) = (self.dt, names.key("time_step"));
        let stable = self.stable_dt();
        if !(dt > 0.0 && dt <= stable) {
            bail_input!(
                "{label}: {} s is longer than the largest stable step, {} s, for this tire and carriage (segment springs of {} N/m, carriage mass, stiffness and damping); leave it out for the default, {} s",
                short(dt),
                short(stable),
                short(self.k),
                short(self.default_dt())
            );
        }
        let t_max = self.t_max();
        let steps = t_max / dt;
        let n = self.segments.angles.len() as f64;
        if steps > MAX_STEPS || steps * n > MAX_SEGMENT_STEPS {
            bail_input!(
                "{label}: the traversal may need {steps:.3e} RK4 steps ({} s simulated at {} s) of {n} segments, more than the limit of {MAX_STEPS:e} steps and {MAX_SEGMENT_STEPS:e} segment steps: use a longer {label}, a higher {}, a shorter {} or fewer {}",
                short(t_max),
                short(dt),
                names.key("speed"),
                names.key("obstacle"),
                names.key("segments")
            );
        }
        let rows = t_max / (dt * self.record_every() as f64);
        if rows * (n + 7.0) > MAX_HISTORY_VALUES {
            bail_input!(
                "{}: the history of {} s simulated ({rows:.3e} rows of {} values) exceeds the limit of {MAX_HISTORY_VALUES:e} values: use a higher {}, a shorter {} or fewer {}",
                names.key("speed"),
                short(t_max),
                n + 7.0,
                names.key("speed"),
                names.key("obstacle"),
                names.key("segments")
            );
        }
        Ok(())
    }

    /// Record one step in so many (every 1 ms).
    fn record_every(&self) -> usize {
        ((RECORD_S / self.dt).round() as usize).max(1)
    }

    /// Segment deflections, forces and (fx, fz) on the axle at time t.
    fn forces(&self, t: f64, y: &[f64; 4], deltas: &mut [f64]) -> (f64, f64) {
        let [z, zd, x, xd] = *y;
        let gap = self.start_gap();
        let axle = self.speed * t + x;
        let c = self.carriage.segment_damping_N_s_per_m;
        let e = 0.5 * self.slope_window();
        let seg = &self.segments;
        let (mut fx, mut fz) = (0.0, 0.0);
        for (i, ((s, co), h)) in seg
            .sin
            .iter()
            .zip(&seg.cos)
            .zip(&seg.thresholds)
            .enumerate()
        {
            let pos = axle + seg.radius * s - gap;
            let yi = self.obstacle.height(pos);
            let d = (yi - h - z).max(0.0);
            deltas[i] = d;
            if d > 0.0 {
                let rate = if c > 0.0 {
                    let slope =
                        (self.obstacle.height(pos + e) - self.obstacle.height(pos - e)) / (2.0 * e);
                    slope * (self.speed + xd) - zd
                } else {
                    0.0
                };
                let f = (self.k * d + c * rate).max(0.0);
                fz += f * co;
                fx -= f * s;
            }
        }
        (fx, fz)
    }

    fn rhs(&self, t: f64, y: &[f64; 4], deltas: &mut [f64]) -> [f64; 4] {
        let (fx, fz) = self.forces(t, y, deltas);
        self.derivative(y, fx, fz)
    }

    /// The state's rate under the tire forces (fx, fz).
    fn derivative(&self, y: &[f64; 4], fx: f64, fz: f64) -> [f64; 4] {
        let c = &self.carriage;
        let m = c.mass_kg;
        [
            y[1],
            (fz - c.B_V_N_s_per_m * y[1] - self.load) / m,
            y[3],
            (fx - c.B_H_N_s_per_m * y[3] - c.K_H_N_per_m * y[2]) / m,
        ]
    }

    /// Integrate from static equilibrium on flat ground until the motion has
    /// died out behind the obstacle (classical RK4, fixed step: the contact
    /// switches are resolved to the step, whose convergence a test shows).
    pub fn run(&self) -> Result<Run> {
        if !(self.speed > 0.0 && self.carriage.mass_kg > 0.0) {
            bail_input!(
                "the speed and the carriage mass must be positive, got {} m/s and {} kg",
                self.speed,
                self.carriage.mass_kg
            );
        }
        self.check(Names::Flags)?;
        let w = self.load;
        let d0 = self.segments.static_deflection(self.k, w)?;
        let n = self.segments.angles.len();
        let mut y = [-d0, 0.0, 0.0, 0.0];
        let dt = self.dt;
        let gap = self.start_gap();
        let behind = self.segments.radius * self.reach();
        let length = self.obstacle.length();
        // the obstacle's end has passed behind the active region
        let t_pass = if length.is_finite() {
            (gap + length + behind) / self.speed
        } else {
            (gap + behind) / self.speed
        };
        let t_max = self.t_max();
        let record_every = self.record_every();
        let mut deltas = vec![0.0; n];
        let mut hist = vec![];
        let mut t = 0.0;
        let (mut quiet_since, mut step) = (None, 0usize);
        let (mut zd_max, mut xd_max) = (0.0f64, 0.0f64);
        let mut fig = RunFigures {
            static_deflection_m: d0,
            peak_fx_N: f64::NEG_INFINITY,
            min_fx_N: f64::INFINITY,
            peak_fz_N: f64::NEG_INFINITY,
            peak_z_m: f64::NEG_INFINITY,
            min_z_m: f64::INFINITY,
            ..RunFigures::default()
        };
        let (mut resp, mut under) = (
            (f64::INFINITY, f64::NEG_INFINITY),
            (f64::INFINITY, f64::NEG_INFINITY),
        );
        loop {
            let (fx, fz) = self.forces(t, &y, &mut deltas);
            let acc = self.derivative(&y, fx, fz);
            if !(fx.is_finite() && fz.is_finite() && acc[1].is_finite()) {
                bail_input!("the traversal diverged at t = {t:.4} s (non-finite forces)");
            }
            let ground = self.obstacle.height(self.speed * t + y[2] - gap);
            fig.peak_fx_N = fig.peak_fx_N.max(fx);
            fig.min_fx_N = fig.min_fx_N.min(fx);
            fig.peak_fz_N = fig.peak_fz_N.max(fz);
            fig.peak_z_m = fig.peak_z_m.max(y[0]);
            fig.min_z_m = fig.min_z_m.min(y[0]);
            // the obstacle deflects a segment: its height shows under one
            let touched = self.segments.sin.iter().enumerate().any(|(i, s)| {
                deltas[i] > 0.0
                    && self
                        .obstacle
                        .height(self.speed * t + y[2] + self.segments.radius * s - gap)
                        > 0.0
            });
            if touched {
                resp = (resp.0.min(t), resp.1.max(t));
            }
            if ground > 0.0 {
                under = (under.0.min(t), under.1.max(t));
            }
            if step % record_every == 0 {
                hist.push(Sample {
                    t,
                    x: y[2],
                    z: y[0],
                    z_acc: acc[1],
                    fx,
                    fz,
                    ground,
                    deltas: deltas.clone(),
                });
            }
            zd_max = zd_max.max(y[1].abs());
            xd_max = xd_max.max(y[3].abs());
            // died out: both velocities under 0.5 % of their peaks for 0.2 s
            if t > t_pass {
                let quiet =
                    y[1].abs() <= 5e-3 * zd_max.max(1e-9) && y[3].abs() <= 5e-3 * xd_max.max(1e-9);
                match (quiet, quiet_since) {
                    (true, None) => quiet_since = Some(t),
                    (true, Some(s)) if t - s > 0.2 => break,
                    (false, _) => quiet_since = None,
                    _ => {}
                }
            }
            if t > t_max {
                break;
            }
            y = rk4(|tt, yy, d| self.rhs(tt, yy, d), t, &y, dt, &mut deltas);
            if y.iter().any(|v| !v.is_finite()) {
                bail_input!(
                    "the traversal diverged at t = {t:.4} s (step too large for the spring coefficient?)"
                );
            }
            t += dt;
            step += 1;
        }
        fig.response_duration_s = if resp.1 >= resp.0 {
            resp.1 - resp.0 + dt
        } else {
            0.0
        };
        fig.obstacle_duration_s = if under.1 >= under.0 {
            under.1 - under.0 + dt
        } else {
            0.0
        };
        fig.end_time_s = t;
        Ok(Run {
            history: hist,
            static_deflection: d0,
            summary: fig,
        })
    }
}

/// One classical RK4 step for the 4-state carriage (the scratch slice holds
/// segment deflections).
fn rk4(
    f: impl Fn(f64, &[f64; 4], &mut [f64]) -> [f64; 4],
    t: f64,
    y: &[f64; 4],
    h: f64,
    s: &mut [f64],
) -> [f64; 4] {
    let add = |a: &[f64; 4], b: &[f64; 4], c: f64| -> [f64; 4] {
        std::array::from_fn(|i| a[i] + c * b[i])
    };
    let k1 = f(t, y, s);
    let k2 = f(t + h / 2.0, &add(y, &k1, h / 2.0), s);
    let k3 = f(t + h / 2.0, &add(y, &k2, h / 2.0), s);
    let k4 = f(t + h, &add(y, &k3, h), s);
    std::array::from_fn(|i| y[i] + h / 6.0 * (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i]))
}

/// The JSON summary of `tiresweep obstacle`: every parameter used, and the
/// results.
#[derive(Clone, Debug, Serialize)]
#[allow(non_snake_case)]
pub struct ObstacleReport {
    pub tire: String,
    pub obstacle: String,
    pub calibration: String,
    pub calibration_load_N: f64,
    pub calibration_deflection_m: f64,
    pub K_N_per_m: f64,
    #[serde(flatten)]
    pub carriage: Carriage,
    pub F0_N: f64,
    pub static_load_N: f64,
    pub radius_m: f64,
    pub speed_m_per_s: f64,
    pub segments: usize,
    pub active_half_angle_rad: f64,
    pub segment_angles_rad: Vec<f64>,
    pub threshold_heights_m: Vec<f64>,
    pub time_step_s: f64,
    #[serde(flatten)]
    pub figures: RunFigures,
}

#[cfg(test)]
mod tests {
    use super::rk4;

    /// A spring-mass-damper, `x'' + 2 zeta w x' + w^2 x = F/m` (the carriage's
    /// vertical mode; docs/model.md §10.5), from rest at x = 1 with a constant
    /// force, against its closed-form response, and RK4's fourth order.
    #[test]
    fn rk4_follows_a_damped_oscillator_to_fourth_order() {
        let (w, zeta, f): (f64, f64, f64) = (2.0 * std::f64::consts::PI * 3.0, 0.1, 4.0);
        let exact = |t: f64| {
            let xs = f / (w * w);
            let wd = w * (1.0 - zeta * zeta).sqrt();
            let a = 1.0 - xs;
            let b = zeta * w * a / wd;
            xs + (-zeta * w * t).exp() * (a * (wd * t).cos() + b * (wd * t).sin())
        };
        // states 2 and 3 carry a second, undamped oscillator: all four move
        let rhs = |_t: f64, y: &[f64; 4], _s: &mut [f64]| -> [f64; 4] {
            [
                y[1],
                f - 2.0 * zeta * w * y[1] - w * w * y[0],
                y[3],
                -w * w * y[2],
            ]
        };
        // an end where the phase error shows (at w t = 3 pi only the O(h^5)
        // amplitude error would)
        let end = 0.53;
        let error = |steps: usize| {
            let h = end / steps as f64;
            let mut y = [1.0, 0.0, 1.0, 0.0];
            for i in 0..steps {
                y = rk4(rhs, i as f64 * h, &y, h, &mut []);
            }
            ((y[0] - exact(end)).abs(), (y[2] - (w * end).cos()).abs())
        };
        let (coarse, fine) = (error(500), error(1000));
        assert!(fine.0 < 1e-9 && fine.1 < 1e-8, "{fine:?}");
        // halving the step divides the error by 2^4
        for (c, f) in [(coarse.0, fine.0), (coarse.1, fine.1)] {
            let ratio = c / f;
            assert!((14.0..18.0).contains(&ratio), "error ratio {ratio}");
        }
    }
}
