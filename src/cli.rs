//! Command-line interface: clap arguments resolved into validated inputs
//! before any work starts.

use crate::basis::BasisTables;
use crate::design::Design;
use crate::inflation::{InflationReport, inflate};
use crate::loading::LoadSolver;
use crate::sweep::run::{RunOptions, Shard};
use crate::sweep::spec::Sense;
use crate::tire::{self, Kinematics, Tire};
use crate::units::{self, Dim, System};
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
    /// A hardware GPU adapter with f64 when there is one, else the CPU.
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
    /// List the GPU adapters found (name, backend, driver, type, f64, limits)
    /// and which one `--backend gpu` and `--backend auto` would use.
    GpuInfo,
    /// Inflate a tire (model A, stage 1) and report the inflated state.
    Inflate {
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
    },
    /// Evaluate a design space (sweep file) into results, Pareto table and plot.
    Sweep {
        /// The sweep file (TOML).
        file: PathBuf,
        /// Output directory (default: out/<sweep file name>).
        #[arg(long)]
        out: Option<PathBuf>,
        #[command(flatten)]
        workers: Workers,
        /// Skip the designs already in DIR/results.csv.
        #[arg(long)]
        resume: bool,
        /// Replace the results in DIR (of this or another sweep) with a new run.
        #[arg(long, conflicts_with = "resume")]
        force: bool,
        /// Units of the tables: si or us (default: si for a new sweep,
        /// the directory's own on --resume).
        #[arg(long, value_enum)]
        units: Option<System>,
    },
    /// Re-solve a finished sweep's Pareto front (and the designs within
    /// --margin of it) in the nonlinear mode: DIR/pareto-nonlinear.csv, .svg.
    Refine {
        /// The sweep's output directory.
        dir: PathBuf,
        /// Keep designs beaten by at most this fraction of each objective's
        /// range (and constraints met to this fraction of each bound).
        #[arg(long, allow_hyphen_values = true)]
        margin: Option<String>,
        #[command(flatten)]
        workers: Workers,
        /// Start the refinement again (DIR/refine is removed).
        #[arg(long)]
        force: bool,
    },
    /// Unite shard outputs into one results table and recompute the front.
    Merge {
        /// Shard output directories.
        #[arg(required = true)]
        dirs: Vec<PathBuf>,
        #[arg(long)]
        out: PathBuf,
        /// The units the shards hold (si or us; default: theirs).
        #[arg(long, value_enum)]
        units: Option<System>,
    },
    /// Recompute a Pareto front from any results file.
    Pareto {
        results: PathBuf,
        /// NAME=min or NAME=max, one per objective.
        #[arg(long = "objective", required = true)]
        objectives: Vec<String>,
        /// NAME=MIN:MAX, a feasibility window on a column (repeatable; either
        /// side may be empty: load_N=2000:, deflection_m=:"0.9 in").
        #[arg(
            long = "constraint",
            value_name = "NAME=MIN:MAX",
            allow_hyphen_values = true
        )]
        constraints: Vec<String>,
        /// Write here instead of standard output.
        #[arg(long)]
        out: Option<PathBuf>,
        /// Draw the designs and the front (.svg or .png), as pareto.svg.
        #[arg(long)]
        plot: Option<PathBuf>,
        /// The units of the results file (si or us): objectives may then
        /// be named in SI (`load_N`) and read from the file's columns
        /// (`load_lbf`); the file must be in these units.
        #[arg(long, value_enum)]
        units: Option<System>,
    },
    /// Scatter plot of any two numeric columns of a results table.
    Plot {
        results: PathBuf,
        /// Column on the x axis.
        #[arg(long)]
        x: String,
        /// Column on the y axis.
        #[arg(long)]
        y: String,
        /// Column that colours the points (with a colour bar).
        #[arg(long)]
        color: Option<String>,
        /// Mark the non-dominated set of (x, y): the senses of x and y,
        /// "min,max" (x minimised, y maximised).
        #[arg(long, value_name = "XSENSE,YSENSE")]
        front: Option<String>,
        /// The picture (.svg or .png).
        #[arg(long)]
        out: PathBuf,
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
        /// Units of the outputs: si, or us (psi, lbf, in, deg; each name
        /// carries its unit).
        #[arg(long, value_enum, default_value_t = System::Si)]
        units: System,
    },
    /// Time a single load solve by phase (median of repeats, one thread).
    Bench {
        #[arg(long, default_value = tire::DEFAULT_TIRE)]
        tire: String,
        #[arg(long, default_value = "1.0 in", allow_hyphen_values = true)]
        deflection: String,
        #[arg(long, default_value = "30", allow_hyphen_values = true)]
        repeat: String,
        /// Override a tire-file key: --set plies.crown_angle="38 deg" (repeatable).
        #[arg(long = "set", value_name = "KEY=VALUE", allow_hyphen_values = true)]
        set: Vec<String>,
    },
    /// One design of a sweep: its inputs and outputs, and its tire file.
    Design {
        /// The sweep's output directory (with sweep.toml and results.csv).
        dir: PathBuf,
        /// The design id (results.csv design_id).
        #[arg(long, allow_hyphen_values = true)]
        id: String,
        /// Write the complete tire file that reproduces the design.
        #[arg(long)]
        export: Option<PathBuf>,
    },
    /// Sobol indices of a saltelli sweep's outputs (DIR/sensitivity.csv and .svg).
    Sensitivity {
        /// The sweep's output directory (with sweep.toml and results.csv).
        dir: PathBuf,
        /// An output to analyse (repeatable; default: every output).
        #[arg(long = "output")]
        outputs: Vec<String>,
        /// Bootstrap resamples for the 95 % intervals.
        #[arg(long, default_value = "1000", allow_hyphen_values = true)]
        resamples: String,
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
    },
}

/// The flags of the commands that evaluate designs in batches (`sweep`,
/// `refine`).
#[derive(clap::Args, Debug)]
pub struct Workers {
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
}

impl Workers {
    /// The thread count and the shard (from the flags or the batch
    /// system's variables), checked.
    fn resolve(&self) -> Result<(Option<usize>, Shard)> {
        let threads = self
            .threads
            .as_ref()
            .map(|t| count("--threads", t))
            .transpose()?;
        let shard_count = self
            .shard_count
            .as_ref()
            .map(|n| count("--shard-count", n))
            .transpose()?;
        let shard = match &self.shard {
            Some(s) => Shard::parse(s)?,
            None => Shard::from_env(&|k| std::env::var(k).ok(), shard_count)?,
        };
        Ok((threads, shard))
    }

    fn assembler(&self) -> Result<Box<dyn crate::assembly::Assembler>> {
        Ok(sweep::stages::assembler_for(self.backend.into())?)
    }
}

/// Load a tire and apply a `--pressure` override.
pub fn load_tire(name: &str, pressure: Option<&str>) -> Result<Tire> {
    load_tire_with(name, pressure, &[])
}

/// Load a tire with `--set key.path=value` overrides (each checked like a
/// sweep axis), then a `--pressure` override.
pub fn load_tire_with(name: &str, pressure: Option<&str>, sets: &[String]) -> Result<Tire> {
    if pressure.is_some()
        && sets
            .iter()
            .any(|s| s.trim_start().starts_with("inflation.pressure"))
    {
        anyhow::bail!("--pressure and --set inflation.pressure: give one of them");
    }
    let mut t = if sets.is_empty() {
        Tire::load(name)?
    } else {
        sweep::design::tire_with(name, sets)?
    };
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

/// A report as pretty JSON, keys and values in `sys`.
fn json<T: serde::Serialize>(r: &T, sys: System) -> Result<String> {
    let v = units::json(serde_json::to_value(r)?, sys);
    Ok(serde_json::to_string_pretty(&v)? + "\n")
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
        Command::GpuInfo => output::print(&crate::gpu::adapters_report())?,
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
            set,
            format,
            units,
        } => {
            let t = load_tire_with(&tire, pressure.as_deref(), &set)?;
            let basis = BasisTables::new(t.model.meridional_terms, t.model.quadrature_points);
            let d = Design::new(&t, &basis)?;
            let r = match t.model.kinematics {
                Kinematics::Linear => InflationReport::new(&d, &inflate(&d, &basis)?)?,
                Kinematics::Nonlinear => {
                    let inf = crate::nonlinear::solve::inflate(&d, &basis)?;
                    crate::nonlinear::solve::inflation_report(&d, &inf)?
                }
            };
            match format {
                Format::Table => output::print(&output::inflation_table(&r, units))?,
                Format::Json => output::print(&json(&r, units)?)?,
            }
        }
        Command::Load {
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
        } => {
            let plot_format = plot
                .as_deref()
                .map(|p| plot::Format::of("--plot", p))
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
            let solver = crate::nonlinear::ShellModel::new(&d, &basis)?;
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
                files.write::<crate::error::Error>(path, |tmp| {
                    plot::load_plot(&r, &scale, tmp, f)
                })?;
            }
            files.commit()?;
            match format {
                Format::Table => output::print(&output::load_table(&r, units))?,
                Format::Json => output::print(&json(&r, units)?)?,
            }
        }
        Command::Sweep {
            file,
            out,
            workers,
            resume,
            force,
            units,
        } => {
            let (threads, shard) = workers.resolve()?;
            let out = out.unwrap_or_else(|| {
                PathBuf::from("out").join(file.file_stem().unwrap_or_else(|| "sweep".as_ref()))
            });
            // fixed when the sweep starts: a resumed (or re-run) one keeps its own
            let dir = sweep::run::shard_dir(&out, shard);
            let units = match units {
                Some(u) => u,
                None if resume || dir.join("results.csv").is_file() => {
                    sweep::run::stored_units(&dir)?
                }
                None => System::Si,
            };
            let spec = sweep::load_spec(&file)?.with_units(units);
            // the same sweep, complete: said, and nothing is touched
            if !resume && !force && dir.join("results.csv").is_file() {
                if let Some(m) = sweep::run::held(&spec, shard, &dir).nothing_to_do() {
                    crate::note!("{m}");
                    return Ok(ExitCode::SUCCESS);
                }
            }
            let opts = RunOptions {
                out,
                threads,
                shard,
                resume,
                force,
                progress: std::io::stderr().is_terminal(),
                assembler: workers.assembler()?,
                batch_size: None,
            };
            let s = sweep::run::run(&spec, &opts)?;
            crate::note!(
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
            print_findings(&s);
        }
        Command::Refine {
            dir,
            margin,
            workers,
            force,
        } => {
            let margin = match margin {
                None => sweep::refine::DEFAULT_MARGIN,
                Some(m) => {
                    let v: f64 = m.trim().parse().map_err(|_| {
                        anyhow::anyhow!("--margin: expected a fraction such as 0.05, got {m:?}")
                    })?;
                    limits::check("--margin", "--margin", v, &m)?
                }
            };
            let (threads, shard) = workers.resolve()?;
            let s = sweep::refine::refine(&sweep::refine::RefineOptions {
                dir: dir.clone(),
                margin,
                threads,
                shard,
                force,
                progress: std::io::stderr().is_terminal(),
                assembler: workers.assembler()?,
            })?;
            if s.complete {
                crate::note!(
                    "{} of {} candidates re-solved nonlinear this run ({:.1} s); nonlinear front: {} designs ({} of the linear front's {} kept, {} new), rank 1: design {}; {} failed, {} now infeasible; in {}",
                    s.evaluated_this_run,
                    s.candidates,
                    s.seconds,
                    s.nonlinear_front,
                    s.kept_on_front,
                    s.linear_front,
                    s.new_on_front,
                    s.front_rank_1_design_id
                        .map_or("none".into(), |i| i.to_string()),
                    s.nonlinear_failed,
                    s.nonlinear_infeasible,
                    dir.join("pareto-nonlinear.csv").display()
                );
            } else {
                crate::note!(
                    "{} candidates re-solved nonlinear this run; {} of {} done: run `tiresweep refine {}` when every shard has finished",
                    s.evaluated_this_run,
                    s.candidates_done,
                    s.candidates,
                    dir.display()
                );
            }
        }
        Command::Merge { dirs, out, units } => {
            let s = sweep::merge(&dirs, &out, units)?;
            crate::note!(
                "merged {} designs ({} ok); {} on the Pareto front; in {}",
                s.designs_total,
                s.designs_ok,
                s.pareto_designs,
                out.display()
            );
            print_findings(&s);
        }
        Command::Pareto {
            results,
            objectives,
            constraints,
            out,
            plot: plot_path,
            units,
        } => {
            if let Some(p) = &plot_path {
                plot::Format::of("--plot", p)?;
            }
            // header first: objectives are checked before the table is read
            let columns = sweep::table::header(&mut sweep::table::reader(&results)?, &results)?;
            if let Some(u) = units {
                let held = units::system_of(&columns);
                if held.is_some_and(|h| h != u) {
                    anyhow::bail!(
                        "--units: {} holds {} columns, not {}: pass --units {} or leave it out",
                        results.display(),
                        held.map_or("", System::name),
                        u.name(),
                        held.map_or("", System::name)
                    );
                }
            }
            let objs = objectives
                .iter()
                .map(|o| {
                    let (n, s) = o.split_once('=').with_context(|| {
                        format!("--objective: expected NAME=min or NAME=max, got {o:?}")
                    })?;
                    // an SI name reads the column of the file's units
                    let n = match units {
                        Some(u) if !columns.iter().any(|c| c == n) => units::output(n, u).name,
                        _ => n.to_string(),
                    };
                    sweep::table::col(&columns, &n)
                        .map_err(|e| anyhow::anyhow!("--objective: {e}"))?;
                    let sense = match s {
                        "min" => Sense::Min,
                        "max" => Sense::Max,
                        _ => anyhow::bail!("--objective: {s:?} is not min or max in {o:?}"),
                    };
                    Ok((n, sense))
                })
                .collect::<Result<Vec<_>>>()?;
            let cons = constraints
                .iter()
                .map(|c| sweep::spec::Constraint::from_flag(c, &columns))
                .collect::<std::result::Result<Vec<_>, _>>()?;
            let mut files = output::Outputs::new();
            if let Some(p) = &out {
                files.stage(p)?;
            }
            let (columns, tally) = sweep::table::scan(&results, &objs, &cons)?;
            let (dropped, ok) = (tally.not_a_number, tally.ok);
            if dropped > 0 {
                crate::note!(
                    "pareto: {dropped} of {ok} ok rows left out: an objective is not a number"
                );
            }
            let pic = tally.finish();
            for line in pic.findings.lines() {
                crate::note!("pareto: {line}");
            }
            if let Some(r) = pic.front.iter().find(|r| r.rank == 1) {
                crate::note!(
                    "pareto: {} designs on the front; front_rank 1: design {}",
                    pic.front.len(),
                    r.id
                );
            }
            if let Some(p) = &plot_path {
                if objs.len() < 2 {
                    anyhow::bail!("--plot: needs two objectives or more, got {}", objs.len());
                }
                sweep::table::plot_front(&mut files, p, &pic, &objs)?;
            }
            let front = pic.front;
            let sources = [results];
            match out {
                Some(p) => {
                    files.write(&p, |tmp| {
                        sweep::table::write_rows_to(tmp, &sources, &columns, &front)
                    })?;
                    files.commit()?;
                }
                None => {
                    files.commit()?;
                    sweep::table::copy_rows(
                        &sources,
                        &columns,
                        &front,
                        std::io::BufWriter::new(std::io::stdout().lock()),
                    )?
                }
            }
        }
        Command::Obstacle {
            args,
            out,
            plot: plot_path,
            format,
            units,
        } => {
            let plot_format = plot::Format::of("--plot", &plot_path)?;
            let mut files = output::Outputs::new();
            files.stage(&out)?;
            files.stage(&plot_path)?;
            let r = crate::obstacle::cli::run(&args)?;
            files.write(&out, |tmp| output::history_to(tmp, &r.run, units))?;
            files.write::<crate::error::Error>(&plot_path, |tmp| {
                plot::history(tmp, plot_format, &r.report, &r.run)
            })?;
            files.commit()?;
            match format {
                Format::Table => output::print(&output::obstacle_table(&r.report, units))?,
                Format::Json => output::print(&json(&r.report, units)?)?,
            }
        }
        Command::Bench {
            tire,
            deflection,
            repeat,
            set,
        } => {
            let h = quantity("--deflection", &deflection, Dim::Length)?;
            let repeat = count("--repeat", &repeat)?;
            let t = load_tire_with(&tire, None, &set)?;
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
            set,
            out,
            plot: plot_path,
            units,
            compare,
        } => {
            let h0 = quantity("--from", &from, Dim::Length)?;
            let h1 = quantity("--to", &to, Dim::Length)?;
            if h0 >= h1 {
                anyhow::bail!("--from/--to: need from < to, got {from:?} and {to:?}");
            }
            let steps = count("--steps", &steps)?;
            let plot_format = plot::Format::of("--plot", &plot_path)?;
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
                let solver = crate::nonlinear::ShellModel::new(&d, &basis)?;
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
            files.write::<crate::error::Error>(&plot_path, |tmp| {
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
        }
        Command::Sensitivity {
            dir,
            outputs,
            resamples,
        } => {
            let resamples = count("--resamples", &resamples)?;
            let study = sweep::sensitivity::Study::read(&dir, &outputs, resamples)?;
            sweep::sensitivity::write(&dir, &study)?;
            if study.failed_rows > 0 {
                crate::note!(
                    "sensitivity: {} of {} base rows dropped (a design of the row failed or is missing)",
                    study.failed_rows,
                    study.base_rows
                );
            }
            if !study.constant.is_empty() {
                crate::note!(
                    "sensitivity: {} outputs do not vary, no indices: {}",
                    study.constant.len(),
                    study.constant.join(", ")
                );
            }
            crate::note!(
                "{} outputs x {} axes from {} base rows; wrote {} and {}",
                study.outputs.len(),
                study.axes.len(),
                study.base_rows - study.failed_rows,
                dir.join("sensitivity.csv").display(),
                dir.join("sensitivity.svg").display()
            );
        }
        Command::Design { dir, id, export } => {
            let id: usize = id.trim().parse().map_err(|_| {
                anyhow::anyhow!("--id: expected a design id (0, 1, ...), got {id:?}")
            })?;
            let d = sweep::design::DesignRecord::read(&dir, id)?;
            if let Some(path) = &export {
                if !d.tire_unchanged {
                    anyhow::bail!(
                        "--export: the tire {:?} may have changed since the sweep in {} ran (its tire.hash differs or is missing): the file would not reproduce the row",
                        d.spec.tire_name,
                        dir.display()
                    );
                }
                let mut files = output::Outputs::new();
                files.bytes(path, d.tire_toml()?)?;
                files.commit()?;
            }
            output::print(&d.table())?;
            if let Some(path) = &export {
                crate::note!(
                    "wrote {}; reproduce the row: tiresweep load --tire {} {}",
                    path.display(),
                    path.display(),
                    d.load_flag()
                );
            }
        }
        Command::Plot {
            results,
            x,
            y,
            color,
            front,
            out,
        } => scatter_plot(&results, &x, &y, color.as_deref(), front.as_deref(), &out)?,
    }
    Ok(ExitCode::SUCCESS)
}

/// The end of `sweep` and `merge`: failure reasons, constraint counts, the
/// best design per objective and the best-ranked one (also in summary.json).
fn print_findings(s: &sweep::run::Summary) {
    for line in s.findings.lines() {
        crate::note!("{line}");
    }
    if let Some(id) = s.front_rank_1_design_id {
        crate::note!("front_rank 1 (nearest the ideal point): design {id}");
    }
}

/// `tiresweep plot`: columns read from the file (streaming), the front of
/// (x, y) by [`crate::pareto::front`], the picture staged.
fn scatter_plot(
    results: &std::path::Path,
    x: &str,
    y: &str,
    color: Option<&str>,
    front: Option<&str>,
    out: &std::path::Path,
) -> Result<()> {
    let format = plot::Format::of("--out", out)?;
    let senses = front
        .map(|f| {
            let bad = || {
                anyhow::anyhow!(
                    "--front: expected the senses of x and y, min or max each (\"min,max\"), got {f:?}"
                )
            };
            let (a, b) = f.split_once(',').ok_or_else(bad)?;
            let sense = |s: &str| match s.trim() {
                "min" => Ok(1.0),
                "max" => Ok(-1.0),
                _ => Err(bad()),
            };
            Ok::<_, anyhow::Error>([sense(a)?, sense(b)?])
        })
        .transpose()?;
    let mut wanted = vec![("--x", x), ("--y", y)];
    if let Some(c) = color {
        wanted.push(("--color", c));
    }
    let mut files = output::Outputs::new();
    files.stage(out)?;
    let mut cols = plot::read_columns(results, &wanted)?;
    // angles drawn in degrees, as labelled
    let factors: Vec<f64> = wanted.iter().map(|w| plot::drawn_factor(w.1)).collect();
    for r in &mut cols.rows {
        for (v, f) in r.iter_mut().zip(&factors) {
            *v *= f;
        }
    }
    let usable: Vec<&Vec<f64>> = cols
        .rows
        .iter()
        .filter(|r| r[0].is_finite() && r[1].is_finite())
        .collect();
    let on_front: Vec<bool> = match senses {
        Some(s) => {
            let pts: Vec<Vec<f64>> = usable
                .iter()
                .map(|r| vec![s[0] * r[0], s[1] * r[1]])
                .collect();
            let mut keep = vec![false; usable.len()];
            for i in crate::pareto::front(&pts) {
                keep[i] = true;
            }
            keep
        }
        None => vec![false; usable.len()],
    };
    let points = usable
        .iter()
        .zip(&on_front)
        .map(|(r, &f)| {
            let mark = match (senses.is_some(), f) {
                (true, true) => plot::Mark::Front,
                (true, false) => plot::Mark::Dominated,
                _ => plot::Mark::Plain,
            };
            ((*r).clone(), mark)
        })
        .collect::<Vec<_>>();
    let mut notes = vec![];
    if cols.not_ok > 0 {
        notes.push(format!("{} failed rows (not drawn)", cols.not_ok));
    }
    let empty = cols.rows.len() - usable.len();
    if empty > 0 {
        notes.push(format!("{empty} rows without x or y"));
    }
    let title = match front {
        Some(f) => format!("{} against {} (front: {f})", plot::label(y), plot::label(x)),
        None => format!("{} against {}", plot::label(y), plot::label(x)),
    };
    let s = plot::Scatter {
        title,
        labels: wanted.iter().map(|w| plot::label(w.1)).collect(),
        points,
        colour: color.map(|_| 2),
        notes,
        pairs: false,
    };
    files.write::<crate::error::Error>(out, |tmp| plot::scatter(tmp, format, &s))?;
    files.commit()?;
    if senses.is_some() {
        crate::note!(
            "{} of {} points on the front of ({x}, {y})",
            on_front.iter().filter(|&&f| f).count(),
            on_front.len()
        );
    }
    Ok(())
}
