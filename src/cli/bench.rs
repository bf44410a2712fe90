//! `tiresweep bench`.

use super::args::*;
use crate::model::tire::{self};
use crate::model::units::Dim;
use crate::report::output;
use anyhow::Result;

#[derive(clap::Args, Debug)]
pub struct Args {
    // the single solve's flags say nothing to a timed sweep: refused with
    // --backend rather than ignored
    #[arg(long, default_value = tire::DEFAULT_TIRE, conflicts_with = "backend")]
    tire: String,
    #[arg(
        long,
        default_value = "1.0 in",
        allow_hyphen_values = true,
        conflicts_with = "backend"
    )]
    deflection: String,
    #[arg(
        long,
        default_value = "30",
        allow_hyphen_values = true,
        conflicts_with = "backend"
    )]
    repeat: String,
    /// Override a tire-file key: --set plies.crown_angle="38 deg" (repeatable).
    #[arg(
        long = "set",
        value_name = "KEY=VALUE",
        allow_hyphen_values = true,
        conflicts_with = "backend"
    )]
    set: Vec<String>,
    /// Time a whole staged sweep on this backend instead, stage by stage
    /// (the README sweep unless --sweep).
    #[arg(long, value_enum)]
    backend: Option<crate::backend::Backend>,
    /// The sweep file to time (needs --backend).
    #[arg(long, requires = "backend")]
    sweep: Option<std::path::PathBuf>,
    /// Worker threads of the timed sweep (needs --backend; default: all cores).
    #[arg(long, allow_hyphen_values = true, requires = "backend")]
    threads: Option<String>,
}

/// The README sweep, timed when no --sweep is given.
const README_SWEEP: &str = include_str!("../../sweeps/cord-angle-plies.toml");

pub fn run(a: Args) -> Result<()> {
    let Args {
        tire,
        deflection,
        repeat,
        set,
        backend,
        sweep,
        threads,
    } = a;
    if let Some(backend) = backend {
        return sweep_stages(backend, sweep, threads);
    }
    let h = quantity("--deflection", &deflection, Dim::Length)?;
    let repeat = count("--repeat", &repeat)?;
    let t = load_tire_with(&tire, None, &set)?;
    let text =
        crate::study::phases::load_solve(&t, h, repeat).map_err(|e| blame("--deflection", e))?;
    output::print(&text)?;
    Ok(())
}

/// `bench --backend B [--sweep FILE]`: a staged sweep in a scratch folder
/// (removed after), timed by stage.
fn sweep_stages(
    backend: crate::backend::Backend,
    file: Option<std::path::PathBuf>,
    threads: Option<String>,
) -> Result<()> {
    use crate::study::sweep::{self, folder::Shard, run::RunOptions};
    let threads = threads.map(|t| count("--threads", &t)).transpose()?;
    let (spec, name) = match &file {
        Some(f) => (sweep::load_spec(f)?, f.display().to_string()),
        None => (
            sweep::spec::SweepSpec::from_str(README_SWEEP, &sweep::outputs::output_names(false))?,
            "cord-angle-plies (the README sweep)".to_string(),
        ),
    };
    let out = std::env::temp_dir().join(format!("tiresweep-bench-{}", std::process::id()));
    let opts = RunOptions {
        out: out.clone(),
        threads,
        shard: Shard::ALL,
        resume: false,
        force: true,
        progress: false,
        assembler: crate::backend::assembler_for(backend)?,
        batch_size: None,
    };
    let text = crate::study::phases::sweep_stages(&spec, &name, &opts);
    let _ = std::fs::remove_dir_all(&out);
    output::print(&text?)?;
    Ok(())
}
