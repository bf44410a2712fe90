//! What a traversal is built from: the segments of the active region,
//! the carriage, the calibration of the segment stiffness, and the checks
//! of their inputs (docs/model.md §10.1-10.3).

use crate::bail_input;
use crate::model::error::{Context, Result};
use crate::model::tire::Tire;
use crate::model::units::{self, Dim};
use serde::Serialize;

/// Standard gravity.
pub(crate) const G: f64 = 9.806_65;
pub(super) use crate::model::units::{IN, LBF};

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
    pub(super) sin: Vec<f64>,
    pub(super) cos: Vec<f64>,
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
    pub(crate) fn apply(&mut self, t: &toml::Table, names: Names) -> Result<()> {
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
            let x = crate::model::values::si(v, dim, &key)?;
            *slot = in_range(k, &key, x, &written(v))?;
        }
        Ok(())
    }

    /// Read a carriage file: a `[carriage]` section with the keys above.
    pub(crate) fn from_file(path: &str) -> Result<Carriage> {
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

pub(crate) const CARRIAGE_KEYS: &[&str] = &[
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
pub(crate) fn in_range(key: &str, label: &str, si: f64, written: &str) -> Result<f64> {
    crate::model::limits::check(&format!("obstacle.{key}"), label, si, written)
        .map_err(|e| crate::input_err!("{e}"))
}

/// A TOML value as the user wrote it, for messages.
pub(super) fn written(v: &toml::Value) -> String {
    match v {
        toml::Value::String(s) => s.clone(),
        other => other.to_string(),
    }
}

/// A value to 5 significant digits, shortest form, for messages.
pub fn short(v: f64) -> String {
    let r: f64 = format!("{v:.4e}").parse().unwrap_or(v);
    if r != 0.0 && (r.abs() < 1e-3 || r.abs() >= 1e7) {
        format!("{r:e}")
    } else {
        format!("{r}")
    }
}

/// Steps of the default time step per fastest time scale (README).
pub(super) const STEPS_PER_SCALE: f64 = 128.0;
/// Most time allowed after the obstacle has passed for the motion to die out.
pub(super) const TAIL_S: f64 = 20.0;
/// Most RK4 steps one traversal may take, and steps times segments (some
/// seconds of work): more is work the user cannot have meant.
pub(crate) const MAX_STEPS: f64 = 5e6;
pub(crate) const MAX_SEGMENT_STEPS: f64 = 5e7;
/// Most values the recorded history may hold (160 MB).
pub(crate) const MAX_HISTORY_VALUES: f64 = 2e7;
/// Interval of the recorded history.
pub(super) const RECORD_S: f64 = 1e-3;
/// The narrowest slope window of a segment dashpot (point contact).
pub(super) const MIN_SLOPE_WINDOW: f64 = 1e-3;

/// The two roots (re, im) of m s^2 + C s + K = 0: a mode's eigenvalues.
pub(super) fn roots(m: f64, k: f64, c: f64) -> [(f64, f64); 2] {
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
pub(super) fn rk4_stable_step((re, im): (f64, f64)) -> f64 {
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
pub(super) fn stable_step(eig: &[(f64, f64)]) -> f64 {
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

/// How K is found.
#[derive(Clone, Debug, PartialEq)]
pub(crate) enum Calibration {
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
pub(crate) fn free_radius(t: &Tire) -> Result<f64> {
    let m = crate::model::geometry::Midline::of_tire(t)?;
    Ok(m.point(0.0).rho + t.tread.crown_thickness)
}
