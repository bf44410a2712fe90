//! `tiresweep curve`.

use super::args::*;
use crate::model::basis::BasisTables;
use crate::model::design::Design;
use crate::model::tire::{self, Kinematics};
use crate::model::units::{self, Dim, IN, LBF};
use crate::report::columns::System;
use crate::report::{output, plot};
use crate::study::rig::{Given, Quantity, RigData, RigRow, compare};
use anyhow::{Context, Result};
use std::path::PathBuf;

#[derive(clap::Args, Debug)]
pub struct Args {
    #[arg(long, default_value = tire::DEFAULT_TIRE)]
    tire: String,
    #[arg(long, allow_hyphen_values = true, conflicts_with = "measured")]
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
    /// Rig data (CSV, README "Rig data"): its points drawn on the curves,
    /// one curve per pressure in the file, and the residuals written.
    #[arg(long, value_name = "FILE")]
    measured: Option<PathBuf>,
    /// Where the residuals go (with --measured): model minus measured per
    /// measured value, absolute and relative.
    #[arg(long, default_value = "residuals.csv", requires = "measured")]
    residuals: PathBuf,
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
        measured,
        residuals,
    } = a;
    let h0 = quantity("--from", &from, Dim::Length)?;
    let h1 = quantity("--to", &to, Dim::Length)?;
    if h0 >= h1 {
        anyhow::bail!("--from/--to: need from < to, got {from:?} and {to:?}");
    }
    let steps = count("--steps", &steps)?;
    let plot_format = plot::ImageFormat::of("--plot", &plot_path)?;
    let t = load_tire_with(&tire, pressure.as_deref(), &set)?;
    let rig = measured.as_deref().map(RigData::read).transpose()?;
    let mut files = output::Outputs::new();
    files.stage(&out)?;
    files.stage(&plot_path)?;
    if rig.is_some() {
        files.stage(&residuals)?;
    }
    // one curve per pressure of the rig data, else at the tire's
    let mut pressures: Vec<f64> = match &rig {
        Some(r) => r.rows.iter().map(|row| row.pressure).collect(),
        None => vec![t.pressure],
    };
    pressures.sort_by(f64::total_cmp);
    pressures.dedup();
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
    let mut found = vec![];
    for (m, mode) in modes.iter().enumerate() {
        for (k, &p) in pressures.iter().enumerate() {
            let mut tm = t.clone();
            tm.model.kinematics = *mode;
            tm.pressure = p;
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
                pts.push((row.deflection_m / IN, row.load_N / LBF));
                rows.push(row);
            }
            let at = units::to_unit(p, Dim::Pressure, "psi");
            series.push(plot::Series {
                name: format!("model A, {}, {at:.1} psi", mode.name()),
                points: pts,
                marks: false,
                colour: m * pressures.len() + k,
            });
        }
        if let Some(rig) = &rig {
            let mut tm = t.clone();
            tm.model.kinematics = *mode;
            let points = compare::points(&tm, &basis, rig)
                .map_err(|e| anyhow::anyhow!("--measured: {e}"))?;
            found.extend(compare::residuals(rig, &points, mode.name()));
        }
    }
    if let Some(rig) = &rig {
        // the measured load-deflection points, coloured as their pressure's curve
        for (k, &p) in pressures.iter().enumerate() {
            let pts: Vec<(f64, f64)> = rig
                .rows
                .iter()
                .filter(|r| r.pressure == p)
                .filter_map(|r| load_deflection(r).map(|(h, f)| (h / IN, f / LBF)))
                .collect();
            if !pts.is_empty() {
                let at = units::to_unit(p, Dim::Pressure, "psi");
                series.push(plot::Series {
                    name: format!("measured, {at:.1} psi"),
                    points: pts,
                    marks: true,
                    colour: k,
                });
            }
        }
        let shown: Vec<_> = found.iter().map(|r| r.quantity_in(units)).collect();
        files.csv_in(&residuals, &shown, units)?;
    }
    files.csv_in(&out, &rows, units)?;
    // the kinematics named, so that a single nonlinear curve does not pass
    // for a linear one
    let kinematics = modes
        .iter()
        .map(|m| m.name())
        .collect::<Vec<_>>()
        .join(" and ");
    let title = match &rig {
        None => format!(
            "{} at {:.1} psi: load-deflection, model A {kinematics}",
            t.name,
            units::to_unit(t.pressure, Dim::Pressure, "psi")
        ),
        Some(r) => format!(
            "{}: load-deflection, model A {kinematics}, against {}",
            t.name, r.path
        ),
    };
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
    if rig.is_some() {
        output::print(&compare::table(&found, units))?;
        for mode in &modes {
            let of: Vec<_> = found
                .iter()
                .filter(|r| r.kinematics == mode.name())
                .cloned()
                .collect();
            crate::note!(
                "{}: rms relative residual {:.2} % over {} measured values",
                mode.name(),
                100.0 * compare::rms_relative(&of),
                of.len()
            );
        }
        crate::note!(
            "wrote {}, {} and {}",
            out.display(),
            plot_path.display(),
            residuals.display()
        );
    } else {
        crate::note!("wrote {} and {}", out.display(), plot_path.display());
    }
    Ok(())
}

/// A row's measured load-deflection point (deflection, load), if it has
/// both.
fn load_deflection(r: &RigRow) -> Option<(f64, f64)> {
    let of = |q| r.measured.iter().find(|m| m.0 == q).map(|m| m.1);
    match r.given {
        Given::Deflection(h) => of(Quantity::Load).map(|f| (h, f)),
        Given::Load(f) => of(Quantity::Deflection).map(|h| (h, f)),
        Given::Inflation => None,
    }
}
