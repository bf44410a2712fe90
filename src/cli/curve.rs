//! `tiresweep curve`.

use super::args::*;
use crate::model::basis::BasisTables;
use crate::model::design::Design;
use crate::model::tire::{self, Kinematics};
use crate::model::units::{self, Dim};
use crate::report::columns::System;
use crate::report::{output, plot};
use anyhow::{Context, Result};
use std::path::PathBuf;

#[derive(clap::Args, Debug)]
pub struct Args {
    #[arg(long, default_value = tire::DEFAULT_TIRE)]
    tire: String,
    #[arg(long, allow_hyphen_values = true)]
    pressure: Option<String>,
    /// Smallest deflection.
    #[arg(long, default_value = "0.1 in", allow_hyphen_values = true)]
    from: String,
    /// Largest deflection.
    #[arg(long, default_value = "1.5 in", allow_hyphen_values = true)]
    to: String,
    #[arg(long, default_value = "15", allow_hyphen_values = true)]
    steps: String,
    /// Override a tire-file key: --set plies.crown_angle="38 deg" (repeatable).
    #[arg(long = "set", value_name = "KEY=VALUE", allow_hyphen_values = true)]
    set: Vec<String>,
    #[arg(long, default_value = "curve.csv")]
    out: PathBuf,
    #[arg(long, default_value = "curve.svg")]
    plot: PathBuf,
    /// Units of the outputs: si, or us (psi, lbf, in, deg; each name
    /// carries its unit).
    #[arg(long, value_enum, default_value_t = System::Si)]
    units: System,
    /// Also solve the other kinematics (linear / nonlinear): both curves
    /// in the CSV (column `kinematics`) and in one plot.
    #[arg(long)]
    compare: bool,
}

pub fn run(a: Args) -> Result<()> {
    let Args {
        tire,
        pressure,
        from,
        to,
        steps,
        set,
        out,
        plot: plot_path,
        units,
        compare,
    } = a;
    let h0 = quantity("--from", &from, Dim::Length)?;
    let h1 = quantity("--to", &to, Dim::Length)?;
    if h0 >= h1 {
        anyhow::bail!("--from/--to: need from < to, got {from:?} and {to:?}");
    }
    let steps = count("--steps", &steps)?;
    let plot_format = plot::ImageFormat::of("--plot", &plot_path)?;
    let t = load_tire_with(&tire, pressure.as_deref(), &set)?;
    let mut files = output::Outputs::new();
    files.stage(&out)?;
    files.stage(&plot_path)?;
    let basis = BasisTables::new(t.model.meridional_terms, t.model.quadrature_points);
    // the tire's own mode first, then the other one with --compare
    let mut modes = vec![t.model.kinematics];
    if compare {
        modes.push(match t.model.kinematics {
            Kinematics::Linear => Kinematics::Nonlinear,
            Kinematics::Nonlinear => Kinematics::Linear,
        });
    }
    let mut rows = vec![];
    let mut series = vec![];
    for mode in modes {
        let mut tm = t.clone();
        tm.model.kinematics = mode;
        let d = Design::new(&tm, &basis)?;
        let solver = crate::solvers::nonlinear::ShellModel::new(&d, &basis)?;
        within_reach("--to", &to, h1, solver.linear())?;
        let mut pts = vec![];
        for i in 0..steps {
            let h = h0 + (h1 - h0) * i as f64 / (steps - 1) as f64;
            let r = solver
                .report_at_deflection(h)
                .with_context(|| format!("--from/--to: at {h:.5} m ({})", mode.name()))?;
            let row = output::CurveRow::of(&r);
            pts.push((row.deflection_m / 0.0254, row.load_N / 4.448_221_615_260_5));
            rows.push(row);
        }
        series.push((format!("model A, {}", mode.name()), pts));
    }
    files.csv_in(&out, &rows, units)?;
    let title = format!(
        "{} at {:.1} psi: load-deflection",
        t.name,
        units::to_unit(t.pressure, Dim::Pressure, "psi")
    );
    let series: Vec<(&str, Vec<(f64, f64)>)> = series
        .iter()
        .map(|(n, p)| (n.as_str(), p.clone()))
        .collect();
    files.write::<crate::model::error::Error>(&plot_path, |tmp| {
        plot::curves(
            tmp,
            plot_format,
            &title,
            "deflection (in)",
            "load (lbf)",
            &series,
        )
    })?;
    files.commit()?;
    crate::note!("wrote {} and {}", out.display(), plot_path.display());
    Ok(())
}
