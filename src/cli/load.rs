//! `tiresweep load`.

use super::args::Format;
use super::args::*;
use crate::model::basis::BasisTables;
use crate::model::design::Design;
use crate::model::tire::{self};
use crate::model::units::Dim;
use crate::report::columns::System;
use crate::report::{output, plot};
use anyhow::Result;

#[derive(clap::Args, Debug)]
pub struct Args {
    #[arg(long, default_value = tire::DEFAULT_TIRE)]
    tire: String,
    /// Tire deflection from the inflated state ("1.0 in").
    #[arg(
        long,
        conflicts_with = "load",
        required_unless_present = "load",
        allow_hyphen_values = true
    )]
    deflection: Option<String>,
    /// Vertical load ("1000 lbf"); the deflection is solved for.
    #[arg(long, allow_hyphen_values = true)]
    load: Option<String>,
    /// Override a tire-file key: --set plies.crown_angle="38 deg" (repeatable).
    #[arg(long = "set", value_name = "KEY=VALUE", allow_hyphen_values = true)]
    set: Vec<String>,
    #[arg(long, allow_hyphen_values = true)]
    pressure: Option<String>,
    #[arg(long, value_enum, default_value_t = Format::Table)]
    format: Format,
    /// Write the contact pressure on the tread grid as CSV.
    #[arg(long)]
    footprint: Option<std::path::PathBuf>,
    /// Draw the footprint pressure map and the midlines at theta = 0
    /// (.svg or .png).
    #[arg(long)]
    plot: Option<std::path::PathBuf>,
    /// Fix the footprint colour scale, MIN:MAX with a unit ("0:60psi"),
    /// so that plots compare (default: 0 to this plot's maximum).
    #[arg(long, allow_hyphen_values = true, requires = "plot")]
    pressure_scale: Option<String>,
    /// Units of the outputs: si, or us (psi, lbf, in, deg; each name
    /// carries its unit).
    #[arg(long, value_enum, default_value_t = System::Si)]
    units: System,
}

pub fn run(a: Args) -> Result<()> {
    let Args {
        tire,
        deflection,
        load,
        set,
        pressure,
        format,
        footprint,
        plot,
        pressure_scale,
        units,
    } = a;
    let plot_format = plot
        .as_deref()
        .map(|p| plot::ImageFormat::of("--plot", p))
        .transpose()?;
    let scale = match &pressure_scale {
        Some(t) => plot::PressureScale::parse("--pressure-scale", t)?,
        None => plot::PressureScale::default(),
    };
    // every flag is read before the model runs
    let target = match (&deflection, &load) {
        (Some(h), _) => Ok(quantity("--deflection", h, Dim::Length)?),
        (None, Some(f)) => Err(quantity("--load", f, Dim::Force)?),
        (None, None) => anyhow::bail!("give --deflection or --load"),
    };
    let t = load_tire_with(&tire, pressure.as_deref(), &set)?;
    let mut files = output::Outputs::new();
    for p in footprint.iter().chain(&plot) {
        files.stage(p)?;
    }
    let basis = BasisTables::new(t.model.meridional_terms, t.model.quadrature_points);
    let d = Design::new(&t, &basis)?;
    let solver = crate::solvers::nonlinear::ShellModel::new(&d, &basis)?;
    let r = match target {
        Ok(h) => {
            let text = deflection.as_deref().unwrap_or_default();
            within_reach("--deflection", text, h, solver.linear())?;
            solver
                .report_at_deflection(h)
                .map_err(|e| blame("--deflection", e))?
        }
        Err(f) => solver.report_at_load(f).map_err(|e| blame("--load", e))?,
    };
    if let Some(path) = &footprint {
        files.csv_in(path, &r.footprint, units)?;
    }
    if let (Some(path), Some(f)) = (&plot, plot_format) {
        files
            .write::<crate::model::error::Error>(path, |tmp| plot::load_plot(&r, &scale, tmp, f))?;
    }
    files.commit()?;
    match format {
        Format::Table => output::print(&output::load_table(&r, units))?,
        Format::Json => output::print(&json(&r, units)?)?,
    }
    Ok(())
}
