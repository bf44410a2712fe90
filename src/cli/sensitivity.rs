//! `tiresweep sensitivity`.

use super::args::*;
use crate::study::sweep;
use anyhow::Result;
use std::path::PathBuf;

#[derive(clap::Args, Debug)]
pub struct Args {
    /// The sweep's output directory (with sweep.toml and results.csv).
    dir: PathBuf,
    /// An output to analyse (repeatable; default: every output).
    #[arg(long = "output")]
    outputs: Vec<String>,
    /// Bootstrap resamples for the 95 % intervals.
    #[arg(long, default_value = "1000", allow_hyphen_values = true)]
    resamples: String,
    /// Write the table here, and its plot beside it as .svg (default:
    /// DIR/sensitivity.csv and DIR/sensitivity.svg).
    #[arg(long)]
    out: Option<PathBuf>,
}

pub fn run(a: Args) -> Result<()> {
    let Args {
        dir,
        outputs,
        resamples,
        out,
    } = a;
    let resamples = count("--resamples", &resamples)?;
    let csv = out.unwrap_or_else(|| dir.join("sensitivity.csv"));
    if !csv
        .extension()
        .and_then(|e| e.to_str())
        .is_some_and(|e| e.eq_ignore_ascii_case("csv"))
    {
        anyhow::bail!(
            "--out: {}: give a .csv file (the plot goes beside it as .svg)",
            csv.display()
        );
    }
    let study = sweep::sensitivity::Study::read(&dir, &outputs, resamples)?;
    sweep::sensitivity::write(&csv, &study)?;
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
        csv.display(),
        csv.with_extension("svg").display()
    );
    Ok(())
}
