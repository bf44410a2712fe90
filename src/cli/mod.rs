//! Command-line interface: clap arguments resolved into validated inputs
//! before any work starts, one module (and one `run` function) per command.

mod args;
mod bench;
mod curve;
mod design;
mod fit;
mod inflate;
mod info;
mod load;
pub mod obstacle;
mod pareto;
mod plot;
mod refine;
mod report;
mod sensitivity;
mod sweep;

use crate::report::output;
use anyhow::Result;
use clap::{Parser, Subcommand};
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

#[derive(Subcommand, Debug)]
pub enum Command {
    /// List the embedded tires.
    Tires,
    /// List the GPU adapters found (name, backend, driver, type, f64, limits)
    /// and which one `--backend gpu` and `--backend auto` would use.
    GpuInfo,
    /// Inflate a tire (model A, stage 1) and report the inflated state.
    Inflate(inflate::Args),
    /// Press the inflated tire against a flat frictionless plane (model A, stage 2).
    Load(load::Args),
    /// Evaluate a design space (sweep file) into results, Pareto table and plot.
    Sweep(sweep::Args),
    /// Re-solve a finished sweep's Pareto front (and the designs within
    /// --margin of it) in the nonlinear mode: DIR/pareto-nonlinear.csv, .svg.
    Refine(refine::Args),
    /// Unite shard outputs into one results table and recompute the front.
    Merge(sweep::MergeArgs),
    /// Recompute a Pareto front from any results file.
    Pareto(pareto::Args),
    /// Scatter plot of any two numeric columns of a results table.
    Plot(plot::Args),
    /// Tow the tire over a rigid obstacle (model B, Lessem & Green 1968).
    Obstacle(obstacle::Args),
    /// Time a single load solve by phase (median of repeats, one thread).
    Bench(bench::Args),
    /// One design of a sweep: its inputs and outputs, and its tire file.
    Design(design::Args),
    /// The sweep's report page: one self-contained HTML file
    /// (DIR/report.html), the front, every design and each design's card.
    Report(report::Args),
    /// Sobol indices of a saltelli sweep's outputs (DIR/sensitivity.csv and .svg).
    Sensitivity(sensitivity::Args),
    /// Load-deflection curve over a range of deflections (CSV and SVG).
    Curve(curve::Args),
    /// Fit a tire's uncertain keys to rig data (fitted.toml, fit.json, fit.svg).
    Fit(fit::Args),
}

/// Run the command (each in its own module, one function per command).
pub fn run(cli: Cli) -> Result<ExitCode> {
    match cli.command {
        Command::GpuInfo => {
            // the batch a sweep hands the device (run::batch_size)
            let threads = rayon::current_num_threads();
            let batch = crate::study::sweep::run::batch_size(crate::backend::Kind::Gpu, threads);
            let text = crate::backend::gpu::adapters_report();
            output::print(&format!(
                "{text}sweep batch on the GPU backend: {batch} designs (at least 1024, 32 per thread; {threads} threads)\n"
            ))?
        }
        Command::Tires => info::tires()?,
        Command::Inflate(a) => inflate::run(a)?,
        Command::Load(a) => load::run(a)?,
        Command::Sweep(a) => sweep::run(a)?,
        Command::Refine(a) => refine::run(a)?,
        Command::Merge(a) => sweep::merge(a)?,
        Command::Pareto(a) => pareto::run(a)?,
        Command::Plot(a) => plot::run(a)?,
        Command::Obstacle(a) => obstacle::run(a)?,
        Command::Bench(a) => bench::run(a)?,
        Command::Design(a) => design::run(a)?,
        Command::Report(a) => report::run(a)?,
        Command::Sensitivity(a) => sensitivity::run(a)?,
        Command::Curve(a) => curve::run(a)?,
        Command::Fit(a) => fit::run(a)?,
    }
    Ok(ExitCode::SUCCESS)
}
