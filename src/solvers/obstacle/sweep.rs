//! A sweep's `[obstacle]` section: its keys, validation, and the obstacle
//! outputs of one design.

use super::profile::Obstacle;
use super::setup::*;
use super::traverse::Traversal;
use crate::bail_input;
use crate::model::error::{Context, Result};
use crate::model::tire::Tire;
use crate::model::units::Dim;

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
            let x = crate::model::values::si(v, d, &key)?;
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
    pub fn traversal(
        &self,
        t: &Tire,
        solver: &crate::solvers::nonlinear::ShellModel,
    ) -> Result<Traversal> {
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
    solver: &crate::solvers::nonlinear::ShellModel,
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
