//! `tiresweep fit`: a tire's uncertain keys fitted to rig data.

use crate::model::tire;
use crate::model::units::{IN, LBF};
use crate::report::columns::System;
use crate::report::{output, plot};
use crate::study::rig::compare::{self, Residual};
use crate::study::rig::fit::{Fit, FitReport, Parameter};
use crate::study::rig::{Quantity, RigData};
use anyhow::Result;
use std::path::PathBuf;

#[derive(clap::Args, Debug)]
pub struct Args {
    /// The start tire (embedded name or file); its `[model]` decides the
    /// kinematics.
    #[arg(long, default_value = tire::DEFAULT_TIRE)]
    tire: String,
    /// Rig data (CSV, README "Rig data").
    #[arg(long, value_name = "FILE")]
    data: PathBuf,
    /// A key to fit, with its range: --fit plies.cord_modulus="2 GPa:6 GPa"
    /// (repeatable; without a range, the key's plausible range).
    #[arg(long = "fit", value_name = "KEY[=MIN:MAX]", required = true)]
    fit: Vec<String>,
    /// Override a start value: --set plies.crown_angle="38 deg" (repeatable).
    #[arg(long = "set", value_name = "KEY=VALUE", allow_hyphen_values = true)]
    set: Vec<String>,
    /// The fitted tire file.
    #[arg(long, default_value = "fitted.toml")]
    out: PathBuf,
    /// Values, uncertainties, correlation, residuals, warnings (SI).
    #[arg(long, default_value = "fit.json")]
    report: PathBuf,
    /// Measured points against the fitted and the starting model (.svg or .png).
    #[arg(long, default_value = "fit.svg")]
    plot: PathBuf,
    /// Units of the printed tables: si, or us.
    #[arg(long, value_enum, default_value_t = System::Si)]
    units: System,
}

pub fn run(a: Args) -> Result<()> {
    let format = plot::ImageFormat::of("--plot", &a.plot)?;
    let (table, start) = crate::study::sweep::pick::table_with(&a.tire, &a.set)?;
    let mut params: Vec<Parameter> = vec![];
    for spec in &a.fit {
        let p = Parameter::parse(spec, &table, &start)?;
        if params.iter().any(|q| q.key == p.key) {
            anyhow::bail!("--fit {}: given twice", p.key);
        }
        if !(p.lo..=p.hi).contains(&p.start) {
            crate::note!(
                "--fit {}: the start {} is outside [{}, {}]; starting inside the range",
                p.key,
                p.show(p.start),
                p.show(p.lo),
                p.show(p.hi)
            );
        }
        params.push(p);
    }
    let rig = RigData::read(&a.data)?;
    let mut files = output::Outputs::new();
    for p in [&a.out, &a.report, &a.plot] {
        files.stage(p)?;
    }
    let fit = Fit {
        table,
        params,
        rig: &rig,
    };
    let r = fit.run()?;
    files.bytes(&a.out, fit.fitted_toml(&r)?)?;
    files.bytes(&a.report, serde_json::to_string_pretty(&r)? + "\n")?;
    let title = format!(
        "{}: {} fitted to {} ({})",
        r.tire,
        fit.params
            .iter()
            .map(|p| p.key.as_str())
            .collect::<Vec<_>>()
            .join(", "),
        rig.path,
        r.kinematics
    );
    files.write::<crate::model::error::Error>(&a.plot, |tmp| {
        plot::panels(tmp, format, &title, &panels(&r))
    })?;
    files.commit()?;
    output::print(&summary(&fit, &r, a.units))?;
    for w in &r.warnings {
        crate::note!("warning: {w}");
    }
    crate::note!(
        "wrote {}, {} and {}",
        a.out.display(),
        a.report.display(),
        a.plot.display()
    );
    Ok(())
}

/// The printed result: each key's start, fitted value and interval in its
/// tire-file unit, then the residuals.
fn summary(fit: &Fit, r: &FitReport, sys: System) -> String {
    let mut s = format!(
        "{:<24} {:>16} {:>16} {:>16}  95 % interval\n",
        "key", "start", "fitted", "std error"
    );
    for (p, f) in fit.params.iter().zip(&r.fitted) {
        let se = f.std_error.map_or_else(|| "-".into(), |v| p.show(v));
        let ci = f.ci95.map_or_else(
            || "-".into(),
            |[a, b]| format!("[{}, {}]", p.show(a), p.show(b)),
        );
        s += &format!(
            "{:<24} {:>16} {:>16} {:>16}  {ci}\n",
            p.key,
            p.show(p.start),
            p.show(f.value),
            se
        );
    }
    s += &format!(
        "rms relative residual {:.3} % (start {:.3} %), {} iterations, {} evaluations, {}\n\n",
        100.0 * r.rms_relative_residual,
        100.0 * r.start_rms_relative_residual,
        r.iterations,
        r.evaluations,
        if r.converged {
            "converged"
        } else {
            "NOT converged"
        }
    );
    s + &compare::table(&r.residuals, sys)
}

/// One panel per measured quantity: the measured values (markers), the
/// starting and the fitted model at the same rows (lines), against the
/// deflection (the load for a measured deflection, the pressure for crown
/// growth); US units, as the other curves.
fn panels(r: &FitReport) -> Vec<plot::Panel> {
    let mut out = vec![];
    for q in Quantity::ALL {
        let name = q.si_name();
        let of = |rs: &[Residual]| -> Vec<Residual> {
            rs.iter().filter(|x| x.quantity == name).cloned().collect()
        };
        let (fitted, start) = (of(&r.residuals), of(&r.start_residuals));
        if fitted.is_empty() {
            continue;
        }
        let (x_desc, x): (&str, fn(&Residual) -> f64) = match q {
            Quantity::Deflection => ("load (lbf)", |r| r.load_N / LBF),
            Quantity::CrownGrowth => ("pressure (psi)", |r| r.pressure_Pa / (LBF / (IN * IN))),
            _ => ("deflection (in)", |r| r.deflection_m / IN),
        };
        let unit = crate::report::columns::output(&name, System::Us);
        let mut pressures: Vec<f64> = fitted.iter().map(|r| r.pressure_Pa).collect();
        pressures.sort_by(f64::total_cmp);
        pressures.dedup();
        // per pressure: the start and the fitted model (lines through the
        // rows), the measured values in the fitted model's colour
        let mut series = vec![];
        for (k, &p) in pressures.iter().enumerate() {
            let psi = p / (LBF / (IN * IN));
            let line = |rs: &[Residual], value: fn(&Residual) -> f64| {
                let mut pts: Vec<(f64, f64)> = rs
                    .iter()
                    .filter(|r| r.pressure_Pa == p)
                    .map(|r| (x(r), unit.value(value(r))))
                    .collect();
                pts.sort_by(|a, b| a.0.total_cmp(&b.0));
                pts
            };
            for (name, rs, value, marks, colour) in [
                (
                    "start",
                    &start,
                    (|r: &Residual| r.model) as fn(&Residual) -> f64,
                    false,
                    2 * k + 1,
                ),
                ("fitted", &fitted, |r: &Residual| r.model, false, 2 * k),
                ("measured", &fitted, |r: &Residual| r.measured, true, 2 * k),
            ] {
                series.push(plot::Series {
                    name: format!("{name}, {psi:.1} psi"),
                    points: line(rs, value),
                    marks,
                    colour,
                });
            }
        }
        out.push(plot::Panel {
            x_desc: x_desc.into(),
            y_desc: format!("{} ({})", q.stem().replace('_', " "), unit_name(&unit.name)),
            series,
        });
    }
    out
}

/// The unit a US column name ends in (`sidewall_bulge_in` -> `in`).
fn unit_name(column: &str) -> &str {
    column.rsplit('_').next().unwrap_or("")
}
