//! `tiresweep design`.

use crate::report::output;
use crate::study::sweep;
use anyhow::Result;
use std::path::PathBuf;

#[derive(clap::Args, Debug)]
pub struct Args {
    /// The sweep's output directory (with sweep.toml and results.csv).
    dir: PathBuf,
    /// The design id (results.csv design_id).
    #[arg(long, allow_hyphen_values = true)]
    id: String,
    /// Write the complete tire file that reproduces the design.
    #[arg(long)]
    export: Option<PathBuf>,
}

pub fn run(a: Args) -> Result<()> {
    let Args { dir, id, export } = a;
    let id: usize = id
        .trim()
        .parse()
        .map_err(|_| anyhow::anyhow!("--id: expected a design id (0, 1, ...), got {id:?}"))?;
    let d = sweep::pick::DesignRecord::read(&dir, id)?;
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
    Ok(())
}
