//! `tiresweep obstacle`: flags resolved into a traversal, run, reported.

use super::args::Format;
use super::args::json;
use crate::model::basis::BasisTables;
use crate::model::design::Design;
use crate::model::units::{self, Dim};
use crate::report::columns::System;
use crate::report::{output, plot};
use crate::solvers::obstacle;
use crate::solvers::obstacle::{
    Calibration, Carriage, Names, ObstacleReport, Run, Segments, Traversal, free_radius, in_range,
    profile::Obstacle,
};
use anyhow::{Result, anyhow, bail};
use std::path::PathBuf;

/// The command's flags as given (checked by [`run`] before any work).
/// Values may start with '-' so that a negative number reaches the range
/// check (`--speed "-2 ft/s"`) instead of clap's "unexpected argument".
#[derive(clap::Args, Debug)]
pub(crate) struct TowArgs {
    #[arg(long, default_value = "wes-9.00-14-2pr")]
    pub tire: String,
    /// Override a tire-file key: --set plies.crown_angle="38 deg" (repeatable).
    #[arg(long = "set", value_name = "KEY=VALUE", allow_hyphen_values = true)]
    pub set: Vec<String>,
    /// Total static wheel load, carriage weight plus pneumatic load.
    #[arg(long, default_value = "1000 lbf", allow_hyphen_values = true)]
    pub load: String,
    /// Inflation pressure for the shell calibration.
    #[arg(long, allow_hyphen_values = true)]
    pub pressure: Option<String>,
    #[arg(long, default_value = "2 ft/s", allow_hyphen_values = true)]
    pub speed: String,
    /// rect:H:L, trap:H:TOP:RAMP, ramp:H:L, halfround:R, step:H, or a CSV file of x,height.
    #[arg(long, default_value = "rect:2in:8in", allow_hyphen_values = true)]
    pub obstacle: String,
    #[arg(long, default_value = "10", allow_hyphen_values = true)]
    pub segments: String,
    /// Half-angle of the active region.
    #[arg(long, default_value = "40 deg", allow_hyphen_values = true)]
    pub active_angle: String,
    /// "shell" (model A of the tire at 1 in), "shell@D", or "point:F@D".
    #[arg(long, default_value = "shell", allow_hyphen_values = true)]
    pub calibrate: String,
    /// Carriage constants (a [carriage] section); defaults are assumed values.
    #[arg(long)]
    pub carriage: Option<String>,
    /// Time step of the RK4 integration [default: 1/128 of the fastest time
    /// scale of the tire and carriage].
    #[arg(long, allow_hyphen_values = true)]
    pub time_step: Option<String>,
}

pub(crate) struct Towed {
    pub report: ObstacleReport,
    pub run: Run,
}

/// A quantity flag, parsed and checked against `obstacle.{key}`.
fn quantity(key: &str, s: &str, d: Dim) -> Result<f64> {
    let flag = Names::Flags.key(key);
    let v = units::parse(s, d).map_err(|e| anyhow!("{flag}: {e}"))?;
    Ok(in_range(key, &flag, v, s)?)
}

pub(crate) fn traverse(a: &TowArgs) -> Result<Towed> {
    // every flag is checked before the shell model runs
    let load = quantity("load", &a.load, Dim::Force)?;
    let speed = quantity("speed", &a.speed, Dim::Speed)?;
    let half = quantity("active_angle", &a.active_angle, Dim::Angle)?;
    let dt = match &a.time_step {
        Some(s) => Some(quantity("time_step", s, Dim::Time)?),
        None => None,
    };
    let n: f64 = a
        .segments
        .trim()
        .parse::<u64>()
        .map_err(|_| anyhow!("--segments: expected a whole number, got {:?}", a.segments))?
        as f64;
    let segments_n = in_range("segments", "--segments", n, &a.segments)? as usize;
    let obstacle = Obstacle::parse(&a.obstacle)?;
    let calibration = Calibration::parse(&a.calibrate)?;
    let carriage = match &a.carriage {
        Some(p) => Carriage::from_file(p)?,
        None => Carriage::default(),
    };
    if let Some(dt) = dt {
        let stable = carriage.stable_dt();
        if dt > stable {
            bail!(
                "--time-step: {} s is longer than the largest stable step of the carriage alone, {} s; leave it out for the default",
                obstacle::short(dt),
                obstacle::short(stable)
            );
        }
    }
    let tire = super::args::load_tire_with(&a.tire, a.pressure.as_deref(), &a.set)?;
    let segments = Segments::new(free_radius(&tire)?, segments_n, half);
    // the height limit needs only the geometry: refuse before the shell solve
    segments.check_obstacle(&obstacle, Names::Flags)?;
    let (f1, delta, how) = match calibration {
        Calibration::Point { f1, delta } => (f1, delta, "point".to_string()),
        Calibration::Shell { delta } => {
            let basis = BasisTables::new(tire.model.meridional_terms, tire.model.quadrature_points);
            let d = Design::new(&tire, &basis)?;
            let s = crate::solvers::nonlinear::ShellModel::new(&d, &basis)?;
            let f1 = s.load_at(delta).map_err(|e| anyhow!("--calibrate: {e}"))?;
            let how = match tire.model.kinematics {
                crate::model::tire::Kinematics::Linear => "shell (model A)".to_string(),
                crate::model::tire::Kinematics::Nonlinear => {
                    "shell (model A, nonlinear)".to_string()
                }
            };
            (f1, delta, how)
        }
    };
    let k = segments
        .calibrate(f1, delta)
        .map_err(|e| anyhow!("--calibrate: {e}"))?;
    let mut tr = Traversal {
        k,
        segments: segments.clone(),
        carriage: carriage.clone(),
        load,
        speed,
        obstacle,
        dt: 0.0,
    };
    tr.dt = dt.unwrap_or_else(|| tr.default_dt());
    tr.check(Names::Flags)?;
    let run = tr.run()?;
    let dt = tr.dt;
    let report = ObstacleReport {
        tire: tire.name.clone(),
        obstacle: a.obstacle.clone(),
        calibration: how,
        calibration_load_N: f1,
        calibration_deflection_m: delta,
        K_N_per_m: k,
        F0_N: load - carriage.mass_kg * obstacle::G,
        carriage,
        static_load_N: load,
        radius_m: segments.radius,
        speed_m_per_s: speed,
        segments: segments_n,
        active_half_angle_rad: half,
        segment_angles_rad: segments.angles.clone(),
        threshold_heights_m: segments.thresholds.clone(),
        time_step_s: dt,
        figures: run.summary.clone(),
    };
    Ok(Towed { report, run })
}

// The `obstacle` command: the tow flags with the outputs.
#[derive(clap::Args, Debug)]
pub struct Args {
    #[command(flatten)]
    args: TowArgs,
    #[arg(long, default_value = "history.csv")]
    out: PathBuf,
    #[arg(long, default_value = "history.svg")]
    plot: PathBuf,
    #[arg(long, value_enum, default_value_t = Format::Table)]
    format: Format,
    /// Units of the outputs: si, or us (psi, lbf, in, deg; each name
    /// carries its unit).
    #[arg(long, value_enum, default_value_t = System::Si)]
    units: System,
}

pub fn run(a: Args) -> Result<()> {
    let Args {
        args,
        out,
        plot: plot_path,
        format,
        units,
    } = a;
    let plot_format = plot::ImageFormat::of("--plot", &plot_path)?;
    let mut files = output::Outputs::new();
    files.stage(&out)?;
    files.stage(&plot_path)?;
    let r = traverse(&args)?;
    files.write(&out, |tmp| output::history_to(tmp, &r.run, units))?;
    files.write::<crate::model::error::Error>(&plot_path, |tmp| {
        plot::history(tmp, plot_format, &r.report, &r.run)
    })?;
    files.commit()?;
    match format {
        Format::Table => output::print(&output::obstacle_table(&r.report, units))?,
        Format::Json => output::print(&json(&r.report, units)?)?,
    }
    Ok(())
}
