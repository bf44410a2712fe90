//! `tiresweep inflate`.

use super::args::Format;
use super::args::*;
use crate::model::basis::BasisTables;
use crate::model::design::Design;
use crate::model::tire::{self, Kinematics};
use crate::report::columns::System;
use crate::report::output;
use crate::solvers::inflation::{InflationReport, inflate};
use anyhow::Result;

#[derive(clap::Args, Debug)]
pub struct Args {
    /// Embedded tire name or tire file path.
    #[arg(long, default_value = tire::DEFAULT_TIRE)]
    tire: String,
    /// Inflation pressure, overriding the tire file ("20 psi").
    #[arg(long, allow_hyphen_values = true)]
    pressure: Option<String>,
    /// Override a tire-file key: --set plies.crown_angle="38 deg" (repeatable).
    #[arg(long = "set", value_name = "KEY=VALUE", allow_hyphen_values = true)]
    set: Vec<String>,
    #[arg(long, value_enum, default_value_t = Format::Table)]
    format: Format,
    /// Units of the outputs: si, or us (psi, lbf, in, deg; each name
    /// carries its unit).
    #[arg(long, value_enum, default_value_t = System::Si)]
    units: System,
}

pub fn run(a: Args) -> Result<()> {
    let Args {
        tire,
        pressure,
        set,
        format,
        units,
    } = a;
    let t = load_tire_with(&tire, pressure.as_deref(), &set)?;
    let basis = BasisTables::new(t.model.meridional_terms, t.model.quadrature_points);
    let d = Design::new(&t, &basis)?;
    let r = match t.model.kinematics {
        Kinematics::Linear => InflationReport::new(&d, &inflate(&d, &basis)?)?,
        Kinematics::Nonlinear => {
            let inf = crate::solvers::nonlinear::solve::inflate(&d, &basis)?;
            crate::solvers::nonlinear::figures::inflation_report(&d, &inf)?
        }
    };
    match format {
        Format::Table => output::print(&output::inflation_table(&r, units))?,
        Format::Json => output::print(&json(&r, units)?)?,
    }
    Ok(())
}
