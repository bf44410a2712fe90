//! `tiresweep obstacle`: flags resolved into a traversal, run, reported.

use super::{
    Calibration, Carriage, ObstacleReport, Run, Segments, Traversal, free_radius, profile::Obstacle,
};
use crate::basis::BasisTables;
use crate::design::Design;
use crate::loading::LoadSolver;
use crate::units::{self, Dim};
use anyhow::{Result, anyhow, bail};

/// The command's flags as given (checked by [`run`] before any work).
#[derive(clap::Args, Debug)]
pub struct Args {
    #[arg(long, default_value = "wes-9.00-14-2pr")]
    pub tire: String,
    /// Total static wheel load, carriage weight plus pneumatic load.
    #[arg(long, default_value = "1000 lbf", allow_hyphen_values = true)]
    pub load: String,
    /// Inflation pressure for the shell calibration.
    #[arg(long, allow_hyphen_values = true)]
    pub pressure: Option<String>,
    #[arg(long, default_value = "2 ft/s", allow_hyphen_values = true)]
    pub speed: String,
    /// rect:H:L, trap:H:TOP:RAMP, ramp:H:L, halfround:R, step:H, or a CSV file of x,height.
    #[arg(long, default_value = "rect:2in:8in")]
    pub obstacle: String,
    #[arg(long, default_value_t = 10)]
    pub segments: usize,
    /// Half-angle of the active region.
    #[arg(long, default_value = "40 deg", allow_hyphen_values = true)]
    pub active_angle: String,
    /// "shell" (model A of the tire at 1 in), "shell@D", or "point:F@D".
    #[arg(long, default_value = "shell")]
    pub calibrate: String,
    /// Carriage constants (a [carriage] section); defaults are assumed values.
    #[arg(long)]
    pub carriage: Option<String>,
    /// Time step of the RK4 integration.
    #[arg(long, default_value = "0.25 ms")]
    pub time_step: String,
}

pub struct Outcome {
    pub report: ObstacleReport,
    pub run: Run,
}

fn quantity(flag: &str, s: &str, d: Dim) -> Result<f64> {
    let v = units::parse(s, d).map_err(|e| anyhow!("{flag}: {e}"))?;
    if v > 0.0 {
        Ok(v)
    } else {
        bail!("{flag}: must be positive, got {s:?}")
    }
}

pub fn run(a: &Args) -> Result<Outcome> {
    // every flag is checked before the shell model runs
    let load = quantity("--load", &a.load, Dim::Force)?;
    let speed = quantity("--speed", &a.speed, Dim::Speed)?;
    let half = quantity("--active-angle", &a.active_angle, Dim::Angle)?;
    if half >= std::f64::consts::FRAC_PI_2 {
        bail!(
            "--active-angle: must be below 90 deg, got {:?}",
            a.active_angle
        );
    }
    let dt = quantity("--time-step", &a.time_step, Dim::Time)?;
    if a.segments == 0 {
        bail!("--segments: need at least 1");
    }
    let obstacle = Obstacle::parse(&a.obstacle)?;
    let calibration = Calibration::parse(&a.calibrate)?;
    let carriage = match &a.carriage {
        Some(p) => Carriage::from_file(p)?,
        None => Carriage::default(),
    };
    let tire = crate::cli::load_tire(&a.tire, a.pressure.as_deref())?;
    let segments = Segments::new(free_radius(&tire)?, a.segments, half);
    let (f1, delta, how) = match calibration {
        Calibration::Point { f1, delta } => (f1, delta, "point".to_string()),
        Calibration::Shell { delta } => {
            let basis = BasisTables::new(tire.model.meridional_terms, tire.model.quadrature_points);
            let d = Design::new(&tire, &basis)?;
            let s = LoadSolver::new(&d, &basis)?;
            (
                s.at_deflection(delta)?.load,
                delta,
                "shell (model A)".to_string(),
            )
        }
    };
    let k = segments.calibrate(f1, delta)?;
    let tr = Traversal {
        k,
        segments: segments.clone(),
        carriage: carriage.clone(),
        load,
        speed,
        obstacle,
        dt,
    };
    let run = tr.run()?;
    let report = ObstacleReport {
        tire: tire.name.clone(),
        obstacle: a.obstacle.clone(),
        calibration: how,
        calibration_load_N: f1,
        calibration_deflection_m: delta,
        K_N_per_m: k,
        F0_N: load - carriage.mass_kg * super::G,
        carriage,
        static_load_N: load,
        radius_m: segments.radius,
        speed_m_per_s: speed,
        segments: a.segments,
        active_half_angle_rad: half,
        segment_angles_rad: segments.angles.clone(),
        threshold_heights_m: segments.thresholds.clone(),
        time_step_s: dt,
        figures: run.summary.clone(),
    };
    Ok(Outcome { report, run })
}
