//! Command-line interface: clap arguments resolved into validated inputs
//! before any work starts.

use crate::basis::BasisTables;
use crate::design::Design;
use crate::inflation::{InflationReport, inflate};
use crate::loading::LoadSolver;
use crate::sweep::run::{RunOptions, Shard};
use crate::sweep::spec::Sense;
use crate::sweep::table::Results;
use crate::tire::{self, Tire};
use crate::units::{self, Dim};
use crate::{output, plot, sweep};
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
    /// The GPU, or an error saying why not.
    Gpu,
}

impl From<Backend> for sweep::stages::Backend {
    fn from(b: Backend) -> Self {
        match b {
            Backend::Auto => Self::Auto,
            Backend::Cpu => Self::Cpu,
            Backend::Gpu => Self::Gpu,
        }
    }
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
    /// Evaluate a design space (sweep file) into results, Pareto table and plot.
    Sweep {
        /// The sweep file (TOML).
        file: PathBuf,
        /// Output directory (default: out/<sweep file name>).
        #[arg(long)]
        out: Option<PathBuf>,
        /// Worker threads (default: all cores).
        #[arg(long)]
        threads: Option<usize>,
        #[arg(long, value_enum, default_value_t = Backend::Auto)]
        backend: Backend,
        /// Evaluate shard I of N (ids with id % N == I), into DIR/shard-I-of-N.
        #[arg(long)]
        shard: Option<String>,
        /// Shard count for Kubernetes Indexed Jobs (with JOB_COMPLETION_INDEX).
        #[arg(long)]
        shard_count: Option<usize>,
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
        #[arg(long, default_value = "1.0 in")]
        deflection: String,
        #[arg(long, default_value_t = 30)]
        repeat: usize,
    },
    /// Load-deflection curve over a range of deflections (CSV and SVG).
    Curve {
        #[arg(long, default_value = tire::DEFAULT_TIRE)]
        tire: String,
        #[arg(long)]
        pressure: Option<String>,
        /// Smallest deflection.
        #[arg(long, default_value = "0.1 in")]
        from: String,
        /// Largest deflection.
        #[arg(long, default_value = "1.5 in")]
        to: String,
        #[arg(long, default_value_t = 15)]
        steps: usize,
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
                    let h = units::parse(&h, Dim::Length)
                        .map_err(|e| anyhow::anyhow!("--deflection: {e}"))?;
                    solver.at_deflection(h)?
                }
                (None, Some(f)) => {
                    let f =
                        units::parse(&f, Dim::Force).map_err(|e| anyhow::anyhow!("--load: {e}"))?;
                    solver.at_load(f)?
                }
                (None, None) => anyhow::bail!("give --deflection or --load"),
            };
            let r = solver.report(&contact)?;
            match format {
                Format::Table => print!("{}", output::load_table(&r)),
                Format::Json => println!("{}", serde_json::to_string_pretty(&r)?),
            }
            if let Some(path) = footprint {
                output::write_csv(&path, &r.footprint)?;
            }
            if let Some(path) = plot {
                output::atomically::<crate::error::Error>(&path, |tmp| plot::load_plot(&r, tmp))?;
            }
        }
        Command::Sweep {
            file,
            out,
            threads,
            backend,
            shard,
            shard_count,
            resume,
        } => {
            let shard = match shard {
                Some(s) => Shard::parse(&s)?,
                None => Shard::from_env(&|k| std::env::var(k).ok(), shard_count)?,
            };
            let spec = sweep::load_spec(&file)?;
            if threads == Some(0) {
                anyhow::bail!("--threads: need at least 1");
            }
            let out = out.unwrap_or_else(|| {
                PathBuf::from("out").join(file.file_stem().unwrap_or_else(|| "sweep".as_ref()))
            });
            let opts = RunOptions {
                out,
                threads,
                shard,
                resume,
                progress: std::io::stderr().is_terminal(),
                assembler: sweep::stages::assembler_for(backend.into())?,
                batch_size: None,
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
            let r = Results::read(&results)?;
            let objs = objectives
                .iter()
                .map(|o| {
                    let (n, s) = o.split_once('=').with_context(|| {
                        format!("--objective: expected NAME=min or NAME=max, got {o:?}")
                    })?;
                    r.col(n).map_err(|e| anyhow::anyhow!("--objective: {e}"))?;
                    let sense = match s {
                        "min" => Sense::Min,
                        "max" => Sense::Max,
                        _ => anyhow::bail!("--objective: {s:?} is not min or max in {o:?}"),
                    };
                    Ok((n.to_string(), sense))
                })
                .collect::<Result<Vec<_>>>()?;
            let feasible = r.feasible(&[]);
            let front = r.front(&feasible, &objs)?;
            match out {
                Some(p) => r.write_rows(&p, &front)?,
                None => r.print_rows(&front)?,
            }
        }
        Command::Obstacle {
            args,
            out,
            plot: plot_path,
            format,
        } => {
            let r = crate::obstacle::cli::run(&args)?;
            output::write_history(&out, &r.run)?;
            output::atomically::<crate::error::Error>(&plot_path, |tmp| {
                plot::history(tmp, &r.report, &r.run)
            })?;
            match format {
                Format::Table => print!("{}", output::obstacle_table(&r.report)),
                Format::Json => println!("{}", serde_json::to_string_pretty(&r.report)?),
            }
        }
        Command::Bench {
            tire,
            deflection,
            repeat,
        } => {
            let t = load_tire(&tire, None)?;
            let h = units::parse(&deflection, Dim::Length)
                .map_err(|e| anyhow::anyhow!("--deflection: {e}"))?;
            print!("{}", crate::bench::load_solve(&t, h, repeat.max(1))?);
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
            let t = load_tire(&tire, pressure.as_deref())?;
            let h0 =
                units::parse(&from, Dim::Length).map_err(|e| anyhow::anyhow!("--from: {e}"))?;
            let h1 = units::parse(&to, Dim::Length).map_err(|e| anyhow::anyhow!("--to: {e}"))?;
            if !(0.0 < h0 && h0 < h1) {
                anyhow::bail!("--from/--to: need 0 < from < to, got {from:?} and {to:?}");
            }
            if steps < 2 {
                anyhow::bail!("--steps: need at least 2, got {steps}");
            }
            let basis = BasisTables::new(t.model.meridional_terms, t.model.quadrature_points);
            let d = Design::new(&t, &basis)?;
            let solver = LoadSolver::new(&d, &basis)?;
            let mut rows = vec![];
            for i in 0..steps {
                let h = h0 + (h1 - h0) * i as f64 / (steps - 1) as f64;
                let r = solver.report(&solver.at_deflection(h)?)?;
                rows.push(output::CurveRow::from(&r.figures));
            }
            output::write_csv(&out, &rows)?;
            let pts: Vec<(f64, f64)> = rows
                .iter()
                .map(|r| (r.deflection_m / 0.0254, r.load_N / 4.448_221_615_260_5))
                .collect();
            let title = format!(
                "{} at {:.1} psi: load-deflection",
                t.name,
                units::to_unit(t.pressure, Dim::Pressure, "psi")
            );
            output::atomically::<crate::error::Error>(&plot_path, |tmp| {
                plot::curves(
                    tmp,
                    &title,
                    "deflection (in)",
                    "load (lbf)",
                    &[("model A", pts.clone())],
                )
            })?;
            eprintln!("wrote {} and {}", out.display(), plot_path.display());
        }
    }
    Ok(ExitCode::SUCCESS)
}
