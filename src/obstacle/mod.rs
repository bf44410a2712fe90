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
    /// Half-angle of the active region.
    pub half_angle: f64,
    sin: Vec<f64>,
    cos: Vec<f64>,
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
            sin: angles.iter().map(|p| p.sin()).collect(),
            cos: angles.iter().map(|p| p.cos()).collect(),
            angles,
            thresholds,
            half_angle,
        }
    }

    /// The width of one segment along the tread, R 2 phi_a / n.
    pub fn width(&self) -> f64 {
        self.radius * 2.0 * self.half_angle / self.angles.len() as f64
    }

    /// The tallest obstacle the active region can take: the threshold height
    /// of its edge, R (1 - cos phi_a). A taller one meets the tire above the
    /// active region, where the model has no springs (README).
    pub fn max_obstacle_height(&self) -> f64 {
        self.radius * (1.0 - self.half_angle.cos())
    }

    /// Refuse an obstacle taller than [`Segments::max_obstacle_height`].
    pub fn check_obstacle(&self, ob: &Obstacle, names: Names) -> Result<()> {
        let (h, h_max) = (ob.max_height(), self.max_obstacle_height());
        if h > h_max {
            bail_input!(
                "{}: the obstacle is {h:.4} m ({:.2} in) tall, taller than the active region reaches, R (1 - cos phi_a) = {h_max:.4} m ({:.2} in) for the free radius R = {:.4} m and {} = {:.1} deg: it would meet the tire above its segments",
                names.key("obstacle"),
                h / IN,
                h_max / IN,
                self.radius,
                names.key("active_angle"),
                self.half_angle.to_degrees()
            );
        }
        Ok(())
    }

    /// `sum_i Delta_i cos(phi_i)` on flat ground at centre-line deflection d.
    fn flat_sum(&self, d: f64) -> f64 {
        self.cos
            .iter()
            .zip(&self.thresholds)
            .map(|(c, h)| (d - h).max(0.0) * c)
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
    /// Apply the keys of a `[carriage]` table (or the sweep's `[obstacle]`),
    /// each checked against its range (`limits::OBSTACLE`).
    pub fn apply(&mut self, t: &toml::Table, names: Names) -> Result<()> {
        for (k, v) in t {
            let (dim, slot): (Dim, &mut f64) = match k.as_str() {
                "mass" => (Dim::Mass, &mut self.mass_kg),
                "vertical_damping" => (Dim::Damping, &mut self.B_V_N_s_per_m),
                "horizontal_damping" => (Dim::Damping, &mut self.B_H_N_s_per_m),
                "horizontal_stiffness" => (Dim::Stiffness, &mut self.K_H_N_per_m),
                "segment_damping" => (Dim::Damping, &mut self.segment_damping_N_s_per_m),
                _ => continue,
            };
            let key = names.key(k);
            let x = crate::sweep::spec::si(v, dim, &key)?;
            *slot = in_range(k, &key, x, &written(v))?;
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
            c.apply(sec, Names::Flags)?;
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

/// How the inputs are named in messages: the `obstacle` command's flags (and
/// its carriage file), or the keys of a sweep's `[obstacle]` section.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Names {
    Flags,
    Sweep,
}

impl Names {
    /// The flag or key of the `[obstacle]` key `k` (`time_step`).
    pub fn key(self, k: &str) -> String {
        match self {
            Names::Sweep => format!("obstacle.{k}"),
            Names::Flags if CARRIAGE_KEYS.contains(&k) => format!("carriage.{k}"),
            Names::Flags if k == "calibration_deflection" => "--calibrate".to_string(),
            Names::Flags => format!("--{}", k.replace('_', "-")),
        }
    }
}

/// Check `si` against the range `obstacle.{key}` of `limits::OBSTACLE`.
pub fn in_range(key: &str, label: &str, si: f64, written: &str) -> Result<f64> {
    crate::limits::check(&format!("obstacle.{key}"), label, si, written)
        .map_err(|e| crate::input_err!("{e}"))
}

/// A TOML value as the user wrote it, for messages.
fn written(v: &toml::Value) -> String {
    match v {
        toml::Value::String(s) => s.clone(),
        other => other.to_string(),
    }
}

/// A value to 5 significant digits, shortest form, for messages.
fn short(v: f64) -> String {
    let r: f64 = format!("{v:.4e}").parse().unwrap_or(v);
    if r != 0.0 && (r.abs() < 1e-3 || r.abs() >= 1e7) {
        format!("{r:e}")
    } else {
        format!("{r}")
    }
}

/// Steps of the default time step per fastest time scale (README).
const STEPS_PER_SCALE: f64 = 128.0;
/// Most time allowed after the obstacle has passed for the motion to die out.
const TAIL_S: f64 = 20.0;
/// Most RK4 steps one traversal may take, and steps times segments (some
/// seconds of work): more is work the user cannot have meant.
pub const MAX_STEPS: f64 = 5e6;
pub const MAX_SEGMENT_STEPS: f64 = 5e7;
/// Most values the recorded history may hold (160 MB).
pub const MAX_HISTORY_VALUES: f64 = 2e7;
/// Interval of the recorded history.
const RECORD_S: f64 = 1e-3;
/// The narrowest slope window of a segment dashpot (point contact).
const MIN_SLOPE_WINDOW: f64 = 1e-3;

/// The two roots (re, im) of m s^2 + C s + K = 0: a mode's eigenvalues.
fn roots(m: f64, k: f64, c: f64) -> [(f64, f64); 2] {
    let a = -c / (2.0 * m);
    let disc = a * a - k / m;
    if disc >= 0.0 {
        [(a + disc.sqrt(), 0.0), (a - disc.sqrt(), 0.0)]
    } else {
        [(a, (-disc).sqrt()), (a, -(-disc).sqrt())]
    }
}

/// The largest h for which classical RK4 is stable on y' = lambda y, i.e.
/// |1 + z + z^2/2 + z^3/6 + z^4/24| <= 1 at z = h lambda (the region meets
/// every ray of the left half-plane in one interval, |z| < 3).
fn rk4_stable_step((re, im): (f64, f64)) -> f64 {
    let r = re.hypot(im);
    if r == 0.0 {
        return f64::INFINITY;
    }
    let amp = |h: f64| {
        let (x, y) = (h * re, h * im);
        // Horner in complex arithmetic: ((((z/24 + 1/6) z + 1/2) z + 1) z + 1)
        let mul = |(a, b): (f64, f64)| (a * x - b * y, a * y + b * x);
        let mut p = (1.0 / 24.0, 0.0);
        for c in [1.0 / 6.0, 0.5, 1.0, 1.0] {
            let q = mul(p);
            p = (q.0 + c, q.1);
        }
        p.0.hypot(p.1)
    };
    // on the imaginary axis |R| = 1 - y^6/72 + ...: round-off must not
    // count as growth near h = 0
    let grows = |h: f64| amp(h) > 1.0 + 1e-12;
    let n = 600;
    let step = 3.5 / r / n as f64;
    let mut hi = (1..=n)
        .map(|i| i as f64 * step)
        .find(|&h| grows(h))
        .unwrap_or(3.5 / r);
    let mut lo = hi - step;
    for _ in 0..60 {
        let m = 0.5 * (lo + hi);
        if grows(m) { hi = m } else { lo = m }
    }
    lo
}

/// The largest stable RK4 step over a set of eigenvalues.
fn stable_step(eig: &[(f64, f64)]) -> f64 {
    eig.iter()
        .copied()
        .map(rk4_stable_step)
        .fold(f64::INFINITY, f64::min)
}

impl Carriage {
    /// The eigenvalues of the carriage alone: the towing spring and dashpot
    /// horizontally, the vertical dashpot (no tire): no design can run a
    /// step beyond their stable limit.
    fn eigenvalues(&self) -> Vec<(f64, f64)> {
        let m = self.mass_kg;
        let mut e = roots(m, self.K_H_N_per_m, self.B_H_N_s_per_m).to_vec();
        e.extend(roots(m, 0.0, self.B_V_N_s_per_m));
        e
    }

    /// The largest stable RK4 step of the carriage alone.
    pub fn stable_dt(&self) -> f64 {
        stable_step(&self.eigenvalues())
    }
}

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
            let f1 = in_range("calibration_load", "--calibrate load", f1, f)?;
            let delta =
                units::parse(d, Dim::Length).map_err(|e| crate::input_err!("--calibrate: {e}"))?;
            let delta = in_range("calibration_deflection", "--calibrate deflection", delta, d)?;
            return Ok(Calibration::Point { f1, delta });
        }
        if s == "shell" {
            return Ok(Calibration::Shell { delta: IN });
        }
        if let Some(d) = s.strip_prefix("shell@") {
            let delta =
                units::parse(d, Dim::Length).map_err(|e| crate::input_err!("--calibrate: {e}"))?;
            let delta = in_range("calibration_deflection", "--calibrate deflection", delta, d)?;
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
    /// The `time_step` given; None: each design's default.
    pub dt: Option<f64>,
}

impl SweepObstacle {
    /// Read the section and check every value against its range, and a
    /// given time step against the carriage alone, before any design runs.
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
        let given = |k: &str, d: Dim| -> Result<Option<f64>> {
            let Some(v) = ob.get(k) else { return Ok(None) };
            let key = format!("obstacle.{k}");
            let x = crate::sweep::spec::si(v, d, &key)?;
            in_range(k, &key, x, &written(v)).map(Some)
        };
        let spec = match ob.get("obstacle") {
            None => "rect:2in:8in",
            Some(v) => v
                .as_str()
                .context("obstacle.obstacle: expected a string such as \"rect:2in:8in\"")?,
        };
        let obstacle = Obstacle::parse_as(spec, "obstacle.obstacle")?;
        let segments = match ob.get("segments") {
            None => 10,
            Some(toml::Value::Integer(n)) => {
                in_range("segments", "obstacle.segments", *n as f64, &n.to_string())? as usize
            }
            Some(v) => bail_input!("obstacle.segments: expected an integer, got {v}"),
        };
        let mut carriage = Carriage::default();
        carriage.apply(ob, Names::Sweep)?;
        let dt = given("time_step", Dim::Time)?;
        if let Some(dt) = dt {
            let stable = carriage.stable_dt();
            if dt > stable {
                bail_input!(
                    "obstacle.time_step: {} s is longer than the largest stable step of the carriage alone, {} s, so no design can use it; leave it out for each design's default",
                    short(dt),
                    short(stable)
                );
            }
        }
        Ok(SweepObstacle {
            obstacle,
            segments,
            half_angle: given("active_angle", Dim::Angle)?
                .unwrap_or(DEFAULT_ACTIVE_ANGLE_DEG.to_radians()),
            calibration_deflection: given("calibration_deflection", Dim::Length)?.unwrap_or(IN),
            carriage,
            load: given("load", Dim::Force)?.unwrap_or(1000.0 * LBF),
            speed: given("speed", Dim::Speed)?.unwrap_or(DEFAULT_SPEED),
            dt,
        })
    }

    /// The traversal of one design, K from its shell model, checked.
    pub fn traversal(&self, t: &Tire, solver: &crate::nonlinear::ShellModel) -> Result<Traversal> {
        let segments = Segments::new(free_radius(t)?, self.segments, self.half_angle);
        let f1 = solver
            .load_at(self.calibration_deflection)
            .map_err(|e| crate::input_err!("obstacle.calibration_deflection: {e}"))?;
        let mut tr = Traversal {
            k: segments
                .calibrate(f1, self.calibration_deflection)
                .map_err(|e| crate::input_err!("obstacle.calibration_deflection: {e}"))?,
            segments,
            carriage: self.carriage.clone(),
            load: self.load,
            speed: self.speed,
            obstacle: self.obstacle.clone(),
            dt: 0.0,
        };
        tr.dt = self.dt.unwrap_or_else(|| tr.default_dt());
        tr.check(Names::Sweep)?;
        Ok(tr)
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
    solver: &crate::nonlinear::ShellModel,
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
