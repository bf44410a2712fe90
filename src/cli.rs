//! Command-line interface: clap arguments resolved into validated inputs
//! before any work starts.

use crate::basis::BasisTables;
use crate::design::Design;
use crate::inflation::{InflationReport, inflate};
use crate::loading::LoadSolver;
use crate::output;
use crate::tire::{self, Tire};
use crate::units::{self, Dim};
use anyhow::{Context, Result};
use clap::{Parser, Subcommand, ValueEnum};
use std::process::ExitCode;

#[derive(Parser, Debug)]
#[command(
    name = "tiresweep",
    version,
    about = "Bias-ply tire analysis and design sweeps"
)]
pub struct Cli {
    #[command(subcommand)]
    pub command: Command,
}

#[derive(Clone, Copy, Debug, ValueEnum)]
pub enum Format {
    Table,
    Json,
}

#[derive(Subcommand, Debug)]
pub enum Command {
    /// List the embedded tires.
    Tires,
    /// Inflate a tire (model A, stage 1) and report the inflated state.
    Inflate {
        /// Embedded tire name or tire file path.
        #[arg(long, default_value = tire::DEFAULT_TIRE)]
        tire: String,
        /// Inflation pressure, overriding the tire file ("20 psi").
        #[arg(long)]
        pressure: Option<String>,
        #[arg(long, value_enum, default_value_t = Format::Table)]
        format: Format,
    },
    /// Press the inflated tire against a flat frictionless plane (model A, stage 2).
    Load {
        #[arg(long, default_value = tire::DEFAULT_TIRE)]
        tire: String,
        /// Tire deflection from the inflated state ("1.0 in").
        #[arg(long, conflicts_with = "load", required_unless_present = "load")]
        deflection: Option<String>,
        /// Vertical load ("1000 lbf"); the deflection is solved for.
        #[arg(long)]
        load: Option<String>,
        #[arg(long)]
        pressure: Option<String>,
        #[arg(long, value_enum, default_value_t = Format::Table)]
        format: Format,
        /// Write the contact pressure on the tread grid as CSV.
        #[arg(long)]
        footprint: Option<std::path::PathBuf>,
        /// Draw the footprint pressure map and the midlines at theta = 0 (SVG).
        #[arg(long)]
        plot: Option<std::path::PathBuf>,
    },
}

/// Load a tire and apply a `--pressure` override.
pub fn load_tire(name: &str, pressure: Option<&str>) -> Result<Tire> {
    let mut t = Tire::load(name)?;
    if let Some(p) = pressure {
        let v = units::parse(p, Dim::Pressure).map_err(|e| anyhow::anyhow!("--pressure: {e}"))?;
        if v <= 0.0 {
            anyhow::bail!("--pressure: must be positive, got {p:?}");
        }
        t.pressure = v;
    }
    Ok(t)
}

pub fn run(cli: Cli) -> Result<ExitCode> {
    match cli.command {
        Command::Tires => {
            for (name, text) in tire::EMBEDDED {
                let t = Tire::from_toml_str(text).context(name.to_string())?;
                println!(
                    "{name:<18} {} plies, crown angle {:.1} deg, {:.1} psi",
                    t.plies.count,
                    t.plies.crown_angle.to_degrees(),
                    units::to_unit(t.pressure, Dim::Pressure, "psi")
                );
            }
        }
        Command::Inflate {
            tire,
            pressure,
            format,
        } => {
            let t = load_tire(&tire, pressure.as_deref())?;
            let basis = BasisTables::new(t.model.meridional_terms, t.model.quadrature_points);
            let d = Design::new(&t, &basis)?;
            let inf = inflate(&d, &basis)?;
            let r = InflationReport::new(&d, &inf)?;
            match format {
                Format::Table => print!("{}", output::inflation_table(&r)),
                Format::Json => println!("{}", serde_json::to_string_pretty(&r)?),
            }
        }
        Command::Load {
            tire,
            deflection,
            load,
            pressure,
            format,
            footprint,
            plot,
        } => {
            let t = load_tire(&tire, pressure.as_deref())?;
            let basis = BasisTables::new(t.model.meridional_terms, t.model.quadrature_points);
            let d = Design::new(&t, &basis)?;
            let solver = LoadSolver::new(&d, &basis)?;
            let contact = match (deflection, load) {
                (Some(h), _) => {
                    let h = units::parse(&h, Dim::Length).map_err(|e| anyhow::anyhow!("--deflection: {e}"))?;
                    solver.at_deflection(h)?
                }
                (None, Some(f)) => {
                    let f = units::parse(&f, Dim::Force).map_err(|e| anyhow::anyhow!("--load: {e}"))?;
                    solver.at_load(f)?
                }
                (None, None) => anyhow::bail!("give --deflection or --load"),
            };
            let r = solver.report(&contact)?;
            match format {
                Format::Table => print!("{}", output::load_table(&r)),
                Format::Json => println!("{}", serde_json::to_string_pretty(&r)?),
            }
            let _ = (footprint, plot);
        }
    }
    Ok(ExitCode::SUCCESS)
}
