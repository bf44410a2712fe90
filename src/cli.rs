//! Command-line interface: clap arguments resolved into validated inputs
//! before any work starts.

use crate::basis::BasisTables;
use crate::design::Design;
use crate::inflation::{InflationReport, inflate};
use crate::loading::LoadSolver;
use crate::sweep::run::{RunOptions, Shard};
use crate::sweep::spec::Sense;
use crate::tire::{self, Tire};
use crate::units::{self, Dim};
use crate::{limits, output, plot, sweep};
use anyhow::{Context, Result};
use clap::{Parser, Subcommand, ValueEnum};
use std::io::IsTerminal;
use std::path::PathBuf;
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

#[derive(Clone, Copy, Debug, ValueEnum)]
pub enum Backend {
    /// The best available: the CPU path (no GPU backend is built yet).
    Auto,
    Cpu,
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
        #[arg(long, allow_hyphen_values = true)]
        pressure: Option<String>,
        #[arg(long, value_enum, default_value_t = Format::Table)]
        format: Format,
    },
    /// Press the inflated tire against a flat frictionless plane (model A, stage 2).
    Load {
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
        #[arg(long, allow_hyphen_values = true)]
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
    /// Evaluate a design space (sweep file) into results, Pareto table and plot.
    Sweep {
        /// The sweep file (TOML).
        file: PathBuf,
        /// Output directory (default: out/<sweep file name>).
        #[arg(long)]
        out: Option<PathBuf>,
        /// Worker threads (default: all cores).
        #[arg(long, allow_hyphen_values = true)]
        threads: Option<String>,
        #[arg(long, value_enum, default_value_t = Backend::Auto)]
        backend: Backend,
        /// Evaluate shard I of N (ids with id % N == I), into DIR/shard-I-of-N.
        #[arg(long, allow_hyphen_values = true)]
        shard: Option<String>,
        /// Shard count for Kubernetes Indexed Jobs (with JOB_COMPLETION_INDEX).
        #[arg(long, allow_hyphen_values = true)]
        shard_count: Option<String>,
        /// Skip the designs already in DIR/results.csv.
        #[arg(long)]
        resume: bool,
    },
    /// Unite shard outputs into one results table and recompute the front.
    Merge {
        /// Shard output directories.
        #[arg(required = true)]
        dirs: Vec<PathBuf>,
        #[arg(long)]
        out: PathBuf,
    },
    /// Recompute a Pareto front from any results file.
    Pareto {
        results: PathBuf,
        /// NAME=min or NAME=max, one per objective.
        #[arg(long = "objective", required = true)]
        objectives: Vec<String>,
        /// Write here instead of standard output.
        #[arg(long)]
        out: Option<PathBuf>,
    },
    /// Tow the tire over a rigid obstacle (model B, Lessem & Green 1968).
    Obstacle {
        #[command(flatten)]
        args: crate::obstacle::cli::Args,
        #[arg(long, default_value = "history.csv")]
        out: PathBuf,
        #[arg(long, default_value = "history.svg")]
        plot: PathBuf,
        #[arg(long, value_enum, default_value_t = Format::Table)]
        format: Format,
    },
    /// Time a single load solve by phase (median of repeats, one thread).
    Bench {
        #[arg(long, default_value = tire::DEFAULT_TIRE)]
        tire: String,
        #[arg(long, default_value = "1.0 in", allow_hyphen_values = true)]
        deflection: String,
        #[arg(long, default_value = "30", allow_hyphen_values = true)]
        repeat: String,
    },
    /// Load-deflection curve over a range of deflections (CSV and SVG).
    Curve {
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
        #[arg(long, default_value = "curve.csv")]
        out: PathBuf,
        #[arg(long, default_value = "curve.svg")]
        plot: PathBuf,
    },
}

/// Load a tire and apply a `--pressure` override.
pub fn load_tire(name: &str, pressure: Option<&str>) -> Result<Tire> {
    let mut t = Tire::load(name)?;
    if let Some(p) = pressure {
        let v = quantity("--pressure", p, Dim::Pressure)?;
        if v <= 0.0 {
            anyhow::bail!("--pressure: must be positive, got {p:?}");
        }
        t.pressure = v;
    }
    Ok(t)
}

/// A quantity flag in SI, checked against its range in
/// [`limits::COMMAND_FLAGS`] (the message in the user's unit).
pub fn quantity(flag: &str, text: &str, dim: Dim) -> Result<f64> {
    let v = units::parse(text, dim).map_err(|e| anyhow::anyhow!("{flag}: {e}"))?;
    Ok(limits::check(flag, flag, v, text)?)
}

/// A whole-number flag checked against its range ("1e7" reads as 10^7, so
/// that it meets the range, not a parse error).
pub fn count(flag: &str, text: &str) -> Result<usize> {
    let whole = || anyhow::anyhow!("{flag}: {text:?} is not a whole number");
    let v: f64 = text.trim().parse().map_err(|_| whole())?;
    limits::check(flag, flag, v, text)?;
    if v.fract() != 0.0 {
        return Err(whole());
    }
    Ok(v as usize)
}

/// Name the flag in a solver error (whose text names the quantity only).
fn blame(flag: &str, e: impl std::fmt::Display) -> anyhow::Error {
    let e = e.to_string();
    if e.starts_with(&format!("{flag}:")) {
        anyhow::anyhow!(e)
    } else {
        anyhow::anyhow!("{flag}: {e}")
    }
}

/// A deflection flag that the tire can take: at most half its section height.
fn within_reach(flag: &str, text: &str, h: f64, solver: &LoadSolver) -> Result<()> {
    let h_max = solver.max_deflection();
    if h > h_max {
        let unit = units::unit_of(text, Dim::Length).unwrap_or("m");
        anyhow::bail!(
            "{flag}: {} is beyond half the section height of this tire ({:.4} {unit}): a linear shell says nothing beyond",
            text.trim(),
            units::to_unit(h_max, Dim::Length, unit)
        );
    }
    Ok(())
}

pub fn run(cli: Cli) -> Result<ExitCode> {
    match cli.command {
        Command::Tires => {
            let mut s = String::new();
            for (name, text) in tire::EMBEDDED {
                let t = Tire::from_toml_str(text).context(name.to_string())?;
                s += &format!(
                    "{name:<18} {} plies, crown angle {:.1} deg, {:.1} psi\n",
                    t.plies.count,
                    t.plies.crown_angle.to_degrees(),
                    units::to_unit(t.pressure, Dim::Pressure, "psi")
                );
            }
            output::print(&s)?;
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
                Format::Table => output::print(&output::inflation_table(&r))?,
                Format::Json => output::print(&(serde_json::to_string_pretty(&r)? + "\n"))?,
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
            // every flag is read before the model runs
            let target = match (&deflection, &load) {
                (Some(h), _) => Ok(quantity("--deflection", h, Dim::Length)?),
                (None, Some(f)) => Err(quantity("--load", f, Dim::Force)?),
                (None, None) => anyhow::bail!("give --deflection or --load"),
            };
            let t = load_tire(&tire, pressure.as_deref())?;
            let mut files = output::Outputs::new();
            for p in footprint.iter().chain(&plot) {
                files.stage(p)?;
            }
            let basis = BasisTables::new(t.model.meridional_terms, t.model.quadrature_points);
            let d = Design::new(&t, &basis)?;
            let solver = LoadSolver::new(&d, &basis)?;
            let contact = match target {
                Ok(h) => {
                    let text = deflection.as_deref().unwrap_or_default();
                    within_reach("--deflection", text, h, &solver)?;
                    solver
                        .at_deflection(h)
                        .map_err(|e| blame("--deflection", e))?
                }
                Err(f) => solver.at_load(f).map_err(|e| blame("--load", e))?,
            };
            let r = solver.report(&contact)?;
            if let Some(path) = &footprint {
                files.csv(path, &r.footprint)?;
            }
            if let Some(path) = &plot {
                files.write::<crate::error::Error>(path, |tmp| plot::load_plot(&r, tmp))?;
            }
            files.commit()?;
            match format {
                Format::Table => output::print(&output::load_table(&r))?,
                Format::Json => output::print(&(serde_json::to_string_pretty(&r)? + "\n"))?,
            }
        }
        Command::Sweep {
            file,
            out,
            threads,
            backend: _,
            shard,
            shard_count,
            resume,
        } => {
            let threads = threads.map(|t| count("--threads", &t)).transpose()?;
            let shard_count = shard_count
                .map(|n| count("--shard-count", &n))
                .transpose()?;
            let shard = match shard {
                Some(s) => Shard::parse(&s)?,
                None => Shard::from_env(&|k| std::env::var(k).ok(), shard_count)?,
            };
            let spec = sweep::load_spec(&file)?;
            let out = out.unwrap_or_else(|| {
                PathBuf::from("out").join(file.file_stem().unwrap_or_else(|| "sweep".as_ref()))
            });
            let opts = RunOptions {
                out,
                threads,
                shard,
                resume,
                progress: std::io::stderr().is_terminal(),
            };
            let s = sweep::run::run(&spec, &opts)?;
            eprintln!(
                "{} designs ({} this run, {} ok, {} failed) in {:.1} s, {:.0} designs/s on {} threads; {} on the Pareto front; in {}",
                s.designs_in_shard,
                s.designs_evaluated_this_run,
                s.designs_ok,
                s.designs_failed,
                s.seconds,
                s.designs_per_second,
                s.threads,
                s.pareto_designs,
                sweep::run::shard_dir(&opts.out, shard).display()
            );
        }
        Command::Merge { dirs, out } => {
            let s = sweep::merge(&dirs, &out)?;
            eprintln!(
                "merged {} designs ({} ok); {} on the Pareto front; in {}",
                s.designs_total,
                s.designs_ok,
                s.pareto_designs,
                out.display()
            );
        }
        Command::Pareto {
            results,
            objectives,
            out,
        } => {
            // header first: objectives are checked before the table is read
            let columns = sweep::table::header(&mut sweep::table::reader(&results)?, &results)?;
            let objs = objectives
                .iter()
                .map(|o| {
                    let (n, s) = o.split_once('=').with_context(|| {
                        format!("--objective: expected NAME=min or NAME=max, got {o:?}")
                    })?;
                    sweep::table::col(&columns, n)
                        .map_err(|e| anyhow::anyhow!("--objective: {e}"))?;
                    let sense = match s {
                        "min" => Sense::Min,
                        "max" => Sense::Max,
                        _ => anyhow::bail!("--objective: {s:?} is not min or max in {o:?}"),
                    };
                    Ok((n.to_string(), sense))
                })
                .collect::<Result<Vec<_>>>()?;
            let mut files = output::Outputs::new();
            if let Some(p) = &out {
                files.stage(p)?;
            }
            let (columns, tally) = sweep::table::scan(&results, &objs, &[])?;
            let (dropped, ok) = (tally.not_a_number, tally.ok);
            if dropped > 0 {
                eprintln!(
                    "pareto: {dropped} of {ok} ok rows left out: an objective is not a number"
                );
            }
            let (front, _) = tally.finish();
            let sources = [results];
            match out {
                Some(p) => {
                    files.write(&p, |tmp| {
                        sweep::table::write_rows_to(tmp, &sources, &columns, &front)
                    })?;
                    files.commit()?;
                }
                None => sweep::table::copy_rows(
                    &sources,
                    &columns,
                    &front,
                    std::io::BufWriter::new(std::io::stdout().lock()),
                )?,
            }
        }
        Command::Obstacle {
            args,
            out,
            plot: plot_path,
            format,
        } => {
            let mut files = output::Outputs::new();
            files.stage(&out)?;
            files.stage(&plot_path)?;
            let r = crate::obstacle::cli::run(&args)?;
            files.write(&out, |tmp| output::history_to(tmp, &r.run))?;
            files.write::<crate::error::Error>(&plot_path, |tmp| {
                plot::history(tmp, &r.report, &r.run)
            })?;
            files.commit()?;
            match format {
                Format::Table => output::print(&output::obstacle_table(&r.report))?,
                Format::Json => output::print(&(serde_json::to_string_pretty(&r.report)? + "\n"))?,
            }
        }
        Command::Bench {
            tire,
            deflection,
            repeat,
        } => {
            let h = quantity("--deflection", &deflection, Dim::Length)?;
            let repeat = count("--repeat", &repeat)?;
            let t = load_tire(&tire, None)?;
            let text =
                crate::bench::load_solve(&t, h, repeat).map_err(|e| blame("--deflection", e))?;
            output::print(&text)?;
        }
        Command::Curve {
            tire,
            pressure,
            from,
            to,
            steps,
            out,
            plot: plot_path,
        } => {
            let h0 = quantity("--from", &from, Dim::Length)?;
            let h1 = quantity("--to", &to, Dim::Length)?;
            if h0 >= h1 {
                anyhow::bail!("--from/--to: need from < to, got {from:?} and {to:?}");
            }
            let steps = count("--steps", &steps)?;
            let t = load_tire(&tire, pressure.as_deref())?;
            let mut files = output::Outputs::new();
            files.stage(&out)?;
            files.stage(&plot_path)?;
            let basis = BasisTables::new(t.model.meridional_terms, t.model.quadrature_points);
            let d = Design::new(&t, &basis)?;
            let solver = LoadSolver::new(&d, &basis)?;
            within_reach("--to", &to, h1, &solver)?;
            let mut rows = vec![];
            for i in 0..steps {
                let h = h0 + (h1 - h0) * i as f64 / (steps - 1) as f64;
                let r = solver
                    .at_deflection(h)
                    .and_then(|c| solver.report(&c))
                    .with_context(|| format!("--from/--to: at {h:.5} m"))?;
                rows.push(output::CurveRow::from(&r.figures));
            }
            files.csv(&out, &rows)?;
            let pts: Vec<(f64, f64)> = rows
                .iter()
                .map(|r| (r.deflection_m / 0.0254, r.load_N / 4.448_221_615_260_5))
                .collect();
            let title = format!(
                "{} at {:.1} psi: load-deflection",
                t.name,
                units::to_unit(t.pressure, Dim::Pressure, "psi")
            );
            files.write::<crate::error::Error>(&plot_path, |tmp| {
                plot::curves(
                    tmp,
                    &title,
                    "deflection (in)",
                    "load (lbf)",
                    &[("model A", pts.clone())],
                )
            })?;
            files.commit()?;
            eprintln!("wrote {} and {}", out.display(), plot_path.display());
        }
    }
    Ok(ExitCode::SUCCESS)
}
