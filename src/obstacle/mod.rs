//! Model B (MODEL.md, Lessem & Green 1968): the tire's non-rotating active
//! region as radial springs, towed over a rigid obstacle on a carriage.

pub mod cli;
pub mod profile;

use crate::bail_input;
use crate::error::{Context, Result};
use crate::tire::Tire;
use crate::units::{self, Dim};
use profile::Obstacle;
use serde::Serialize;

/// Standard gravity.
pub const G: f64 = 9.806_65;
const IN: f64 = 0.0254;
const LBF: f64 = 4.448_221_615_260_5;

/// The segments of the active region and their rigid-wheel thresholds.
#[derive(Clone, Debug, PartialEq)]
pub struct Segments {
    /// Free radius R of the tire.
    pub radius: f64,
    /// Segment angles phi_i from the vertical, positive ahead of the axle.
    pub angles: Vec<f64>,
    /// H_ri = R (1 - cos(phi_i)), seed Fig. 11.
    pub thresholds: Vec<f64>,
}

impl Segments {
    /// `n` segments of equal width over [-half_angle, half_angle], at their
    /// centres; one segment is point contact at phi = 0.
    pub fn new(radius: f64, n: usize, half_angle: f64) -> Segments {
        let angles: Vec<f64> = (0..n)
            .map(|i| -half_angle + (i as f64 + 0.5) * 2.0 * half_angle / n as f64)
            .collect();
        let thresholds = angles.iter().map(|p| radius * (1.0 - p.cos())).collect();
        Segments {
            radius,
            angles,
            thresholds,
        }
    }

    /// `sum_i Delta_i cos(phi_i)` on flat ground at centre-line deflection d.
    fn flat_sum(&self, d: f64) -> f64 {
        self.angles
            .iter()
            .zip(&self.thresholds)
            .map(|(p, h)| (d - h).max(0.0) * p.cos())
            .sum()
    }

    /// K from one point F1 at deflection delta of the load-deflection curve
    /// (seed eqs. 1-2).
    pub fn calibrate(&self, f1: f64, delta: f64) -> Result<f64> {
        let s = self.flat_sum(delta);
        if s <= 0.0 {
            bail_input!("calibration: no segment is deflected at {delta} m");
        }
        Ok(f1 / s)
    }

    /// The model's static load at deflection d on flat ground.
    pub fn static_load(&self, k: f64, d: f64) -> f64 {
        k * self.flat_sum(d)
    }

    /// The static deflection under load W (bisection; the load is monotone).
    pub fn static_deflection(&self, k: f64, w: f64) -> Result<f64> {
        if w <= 0.0 {
            bail_input!("--load: the static load must be positive, got {w} N");
        }
        let (mut a, mut b) = (0.0, self.radius);
        if self.static_load(k, b) < w {
            bail_input!("--load: {w:.0} N exceeds what the segments carry at full deflection");
        }
        for _ in 0..100 {
            let m = 0.5 * (a + b);
            if self.static_load(k, m) < w {
                a = m
            } else {
                b = m
            }
        }
        Ok(0.5 * (a + b))
    }
}

/// The test carriage (seed Fig. 10). The seed measured these with a rigid
/// wheel but does not give them: the defaults are assumed (README).
#[derive(Clone, Debug, PartialEq, Serialize)]
#[allow(non_snake_case)]
pub struct Carriage {
    pub mass_kg: f64,
    pub B_V_N_s_per_m: f64,
    pub B_H_N_s_per_m: f64,
    pub K_H_N_per_m: f64,
    /// Dashpot per segment [beyond the seed, Part V]; 0 = the seed's model.
    pub segment_damping_N_s_per_m: f64,
}

impl Default for Carriage {
    fn default() -> Carriage {
        Carriage {
            mass_kg: 300.0 * 0.453_592_37,
            B_V_N_s_per_m: 15.0 * LBF / IN,
            B_H_N_s_per_m: 10.0 * LBF / IN,
            K_H_N_per_m: 600.0 * LBF / IN,
            segment_damping_N_s_per_m: 0.0,
        }
    }
}

impl Carriage {
    /// Apply the keys of a `[carriage]` table (or the sweep's `[obstacle]`).
    pub fn apply(&mut self, t: &toml::Table, prefix: &str) -> Result<()> {
        for (k, v) in t {
            let (dim, slot): (Dim, &mut f64) = match k.as_str() {
                "mass" => (Dim::Mass, &mut self.mass_kg),
                "vertical_damping" => (Dim::Damping, &mut self.B_V_N_s_per_m),
                "horizontal_damping" => (Dim::Damping, &mut self.B_H_N_s_per_m),
                "horizontal_stiffness" => (Dim::Stiffness, &mut self.K_H_N_per_m),
                "segment_damping" => (Dim::Damping, &mut self.segment_damping_N_s_per_m),
                _ => continue,
            };
            let key = format!("{prefix}{k}");
            let x = crate::sweep::spec::si(v, dim, &key)?;
            if x < 0.0 || (k == "mass" && x == 0.0) {
                bail_input!(
                    "{key}: must be {}, got {x}",
                    if k == "mass" { "positive" } else { ">= 0" }
                );
            }
            *slot = x;
        }
        Ok(())
    }

    /// Read a carriage file: a `[carriage]` section with the keys above.
    pub fn from_file(path: &str) -> Result<Carriage> {
        let text = std::fs::read_to_string(path)
            .with_context(|| format!("--carriage: cannot read {path}"))?;
        let t: toml::Table = text
            .parse()
            .map_err(|e| crate::input_err!("--carriage {path}: {e}"))?;
        let mut c = Carriage::default();
        for k in t.keys() {
            if k != "carriage" {
                bail_input!(
                    "--carriage {path}: unknown section or key {k:?} (expected [carriage])"
                );
            }
        }
        if let Some(sec) = t.get("carriage") {
            let sec = sec
                .as_table()
                .context("--carriage: [carriage] must be a table")?;
            for k in sec.keys() {
                if !CARRIAGE_KEYS.contains(&k.as_str()) {
                    bail_input!(
                        "--carriage {path}: carriage.{k} is not one of {}",
                        CARRIAGE_KEYS.join(", ")
                    );
                }
            }
            c.apply(sec, "carriage.")?;
        }
        Ok(c)
    }
}

pub const CARRIAGE_KEYS: &[&str] = &[
    "mass",
    "vertical_damping",
    "horizontal_damping",
    "horizontal_stiffness",
    "segment_damping",
];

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
        let reach = self
            .segments
            .angles
            .iter()
            .map(|p| p.sin())
            .fold(0.0, f64::max);
        self.segments.radius * (reach + 0.05)
    }

    /// Segment deflections, forces and (fx, fz) on the axle at time t.
    fn forces(&self, t: f64, y: &[f64; 4], deltas: &mut [f64]) -> (f64, f64) {
        let [z, zd, x, xd] = *y;
        let gap = self.start_gap();
        let axle = self.speed * t + x;
        let (mut fx, mut fz) = (0.0, 0.0);
        for (i, (p, h)) in self
            .segments
            .angles
            .iter()
            .zip(&self.segments.thresholds)
            .enumerate()
        {
            let pos = axle + self.segments.radius * p.sin() - gap;
            let yi = self.obstacle.height(pos);
            let d = (yi - h - z).max(0.0);
            deltas[i] = d;
            if d > 0.0 {
                let c = self.carriage.segment_damping_N_s_per_m;
                let rate = if c > 0.0 {
                    let e = 1e-4;
                    let slope =
                        (self.obstacle.height(pos + e) - self.obstacle.height(pos - e)) / (2.0 * e);
                    slope * (self.speed + xd) - zd
                } else {
                    0.0
                };
                let f = (self.k * d + c * rate).max(0.0);
                fz += f * p.cos();
                fx -= f * p.sin();
            }
        }
        (fx, fz)
    }

    fn rhs(&self, t: f64, y: &[f64; 4], deltas: &mut [f64]) -> [f64; 4] {
        let (fx, fz) = self.forces(t, y, deltas);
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
        if self.speed <= 0.0 {
            bail_input!("--speed: must be positive, got {}", self.speed);
        }
        if self.carriage.mass_kg <= 0.0 {
            bail_input!("carriage mass must be positive");
        }
        // RK4 needs the fastest mode resolved: all springs on the carriage mass
        let omega = (self.k * self.segments.angles.len() as f64 / self.carriage.mass_kg).sqrt();
        if self.dt * omega > 0.5 {
            bail_input!(
                "--time-step: {} s is too long for the segment springs (the fastest mode has a period of {:.4} s); use at most {:.2e} s",
                self.dt,
                2.0 * std::f64::consts::PI / omega,
                0.5 / omega
            );
        }
        let w = self.load;
        let d0 = self.segments.static_deflection(self.k, w)?;
        let n = self.segments.angles.len();
        let mut y = [-d0, 0.0, 0.0, 0.0];
        let dt = self.dt;
        let gap = self.start_gap();
        let behind = self.segments.radius
            * self
                .segments
                .angles
                .iter()
                .map(|p| p.sin())
                .fold(0.0, f64::max);
        let length = self.obstacle.length();
        // the obstacle's end has passed behind the active region
        let t_pass = if length.is_finite() {
            (gap + length + behind) / self.speed
        } else {
            (gap + behind) / self.speed
        };
        let t_max = t_pass + 20.0;
        let record_every = ((1e-3 / dt).round() as usize).max(1);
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
            let acc = self.rhs(t, &y, &mut deltas);
            let (fx, fz) = self.forces(t, &y, &mut deltas);
            let ground = self.obstacle.height(self.speed * t + y[2] - gap);
            fig.peak_fx_N = fig.peak_fx_N.max(fx);
            fig.min_fx_N = fig.min_fx_N.min(fx);
            fig.peak_fz_N = fig.peak_fz_N.max(fz);
            fig.peak_z_m = fig.peak_z_m.max(y[0]);
            fig.min_z_m = fig.min_z_m.min(y[0]);
            // the obstacle deflects a segment: its height shows under one
            let touched = self.segments.angles.iter().enumerate().any(|(i, p)| {
                deltas[i] > 0.0
                    && self
                        .obstacle
                        .height(self.speed * t + y[2] + self.segments.radius * p.sin() - gap)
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

/// How K is found.
#[derive(Clone, Debug, PartialEq)]
pub enum Calibration {
    /// F1 at deflection delta (`point:1000lbf@1in`).
    Point { f1: f64, delta: f64 },
    /// F1 from model A of the same tire at deflection delta (`shell`,
    /// `shell@0.8in`; default 1 in).
    Shell { delta: f64 },
}

impl Calibration {
    pub fn parse(s: &str) -> Result<Calibration> {
        let s = s.trim();
        if let Some(rest) = s.strip_prefix("point:") {
            let (f, d) = rest.split_once('@').with_context(|| {
                format!("--calibrate {s:?}: expected point:F@DEFLECTION, e.g. point:1000lbf@1in")
            })?;
            let f1 =
                units::parse(f, Dim::Force).map_err(|e| crate::input_err!("--calibrate: {e}"))?;
            let delta =
                units::parse(d, Dim::Length).map_err(|e| crate::input_err!("--calibrate: {e}"))?;
            if f1 <= 0.0 || delta <= 0.0 {
                bail_input!("--calibrate {s:?}: load and deflection must be positive");
            }
            return Ok(Calibration::Point { f1, delta });
        }
        if s == "shell" {
            return Ok(Calibration::Shell { delta: IN });
        }
        if let Some(d) = s.strip_prefix("shell@") {
            let delta =
                units::parse(d, Dim::Length).map_err(|e| crate::input_err!("--calibrate: {e}"))?;
            if delta <= 0.0 {
                bail_input!("--calibrate {s:?}: deflection must be positive");
            }
            return Ok(Calibration::Shell { delta });
        }
        bail_input!("--calibrate {s:?}: expected \"shell\", \"shell@D\" or \"point:F@D\"")
    }
}

/// The free radius of the tire: carcass crown radius plus the tread.
pub fn free_radius(t: &Tire) -> Result<f64> {
    let m = crate::geometry::Midline::of_tire(t)?;
    Ok(m.point(0.0).rho + t.tread.crown_thickness)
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

/// Sweep outputs of the `[obstacle]` section, in column order.
pub const SWEEP_OUTPUTS: &[&str] = &[
    "obstacle_K_N_per_m",
    "obstacle_static_deflection_m",
    "obstacle_peak_fx_N",
    "obstacle_min_fx_N",
    "obstacle_peak_fz_N",
    "obstacle_peak_z_m",
    "obstacle_min_z_m",
    "obstacle_response_duration_s",
];

/// Keys of a sweep's `[obstacle]` section.
pub const SWEEP_KEYS: &[&str] = &[
    "obstacle",
    "speed",
    "load",
    "segments",
    "active_angle",
    "calibration_deflection",
    "time_step",
];

/// Default step: 0.25 ms (converged to 0.5 % in the peaks, README).
pub const DEFAULT_DT: f64 = 2.5e-4;

/// A sweep's `[obstacle]` section, validated; K comes per design.
#[derive(Clone, Debug)]
pub struct SweepObstacle {
    pub obstacle: Obstacle,
    pub segments: usize,
    pub half_angle: f64,
    pub calibration_deflection: f64,
    pub carriage: Carriage,
    pub load: f64,
    pub speed: f64,
    pub dt: f64,
}

impl SweepObstacle {
    pub fn from_table(ob: &toml::Table) -> Result<SweepObstacle> {
        for k in ob.keys() {
            if !SWEEP_KEYS.contains(&k.as_str()) && !CARRIAGE_KEYS.contains(&k.as_str()) {
                bail_input!(
                    "obstacle.{k} is not a key (keys: {}, {})",
                    SWEEP_KEYS.join(", "),
                    CARRIAGE_KEYS.join(", ")
                );
            }
        }
        let q = |k: &str, d: Dim, default: f64| -> Result<f64> {
            let v = ob.get(k).map_or(Ok(default), |v| {
                crate::sweep::spec::si(v, d, &format!("obstacle.{k}"))
            })?;
            if v > 0.0 {
                Ok(v)
            } else {
                bail_input!("obstacle.{k}: must be positive, got {v}")
            }
        };
        let spec = match ob.get("obstacle") {
            None => "rect:2in:8in",
            Some(v) => v
                .as_str()
                .context("obstacle.obstacle: expected a string such as \"rect:2in:8in\"")?,
        };
        let obstacle =
            Obstacle::parse(spec).map_err(|e| crate::input_err!("obstacle.obstacle: {e}"))?;
        let segments = match ob.get("segments") {
            None => 10,
            Some(toml::Value::Integer(n)) if *n >= 1 => *n as usize,
            Some(v) => bail_input!("obstacle.segments: expected an integer >= 1, got {v}"),
        };
        let mut carriage = Carriage::default();
        carriage.apply(ob, "obstacle.")?;
        Ok(SweepObstacle {
            obstacle,
            segments,
            half_angle: q(
                "active_angle",
                Dim::Angle,
                DEFAULT_ACTIVE_ANGLE_DEG.to_radians(),
            )?,
            calibration_deflection: q("calibration_deflection", Dim::Length, IN)?,
            carriage,
            load: q("load", Dim::Force, 1000.0 * LBF)?,
            speed: q("speed", Dim::Speed, DEFAULT_SPEED)?,
            dt: q("time_step", Dim::Time, DEFAULT_DT)?,
        })
    }

    /// The traversal of one design, K from its shell model.
    pub fn traversal(&self, t: &Tire, solver: &crate::loading::LoadSolver) -> Result<Traversal> {
        let segments = Segments::new(free_radius(t)?, self.segments, self.half_angle);
        let f1 = solver.at_deflection(self.calibration_deflection)?.load;
        Ok(Traversal {
            k: segments.calibrate(f1, self.calibration_deflection)?,
            segments,
            carriage: self.carriage.clone(),
            load: self.load,
            speed: self.speed,
            obstacle: self.obstacle.clone(),
            dt: self.dt,
        })
    }
}

/// Default half-angle of the active region (assumed; README).
pub const DEFAULT_ACTIVE_ANGLE_DEG: f64 = 40.0;
/// Default towing speed, 2 ft/s (the middle of the seed's 1/2/3 ft/s).
pub const DEFAULT_SPEED: f64 = 2.0 * 0.3048;

/// The obstacle outputs of one sweep design.
pub fn sweep_outputs(
    ob: &toml::Table,
    t: &Tire,
    solver: &crate::loading::LoadSolver,
) -> Result<Vec<f64>> {
    let tr = SweepObstacle::from_table(ob)?.traversal(t, solver)?;
    let r = tr.run()?.summary;
    Ok(vec![
        tr.k,
        r.static_deflection_m,
        r.peak_fx_N,
        r.min_fx_N,
        r.peak_fz_N,
        r.peak_z_m,
        r.min_z_m,
        r.response_duration_s,
    ])
}
