//! `tiresweep pareto`.

use crate::report::columns::{self, System};
use crate::report::{output, plot};
use crate::study::sweep;
use crate::study::sweep::spec::Sense;
use anyhow::{Context, Result};
use std::path::PathBuf;

#[derive(clap::Args, Debug)]
pub struct Args {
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
}

pub fn run(a: Args) -> Result<()> {
    let Args {
        results,
        objectives,
        constraints,
        out,
        plot: plot_path,
        units,
    } = a;
    if let Some(p) = &plot_path {
        plot::ImageFormat::of("--plot", p)?;
    }
    // header first: objectives are checked before the table is read
    let columns = sweep::table::header(&mut sweep::table::reader(&results)?, &results)?;
    if let Some(u) = units {
        let held = columns::system_of(&columns);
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
                Some(u) if !columns.iter().any(|c| c == n) => columns::output(n, u).name,
                _ => n.to_string(),
            };
            sweep::outputs::col(&columns, &n).map_err(|e| anyhow::anyhow!("--objective: {e}"))?;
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
    let (columns, tally) = sweep::tally::scan(&results, &objs, &cons)?;
    let (dropped, ok) = (tally.not_a_number, tally.ok);
    if dropped > 0 {
        crate::note!("pareto: {dropped} of {ok} ok rows left out: an objective is not a number");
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
        sweep::front::plot_front(&mut files, p, &pic, &objs)?;
    }
    let front = pic.front;
    let sources = [results];
    match out {
        Some(p) => {
            files.write(&p, |tmp| {
                sweep::tally::write_rows_to(tmp, &sources, &columns, &front)
            })?;
            files.commit()?;
        }
        None => {
            files.commit()?;
            sweep::tally::copy_rows(
                &sources,
                &columns,
                &front,
                std::io::BufWriter::new(std::io::stdout().lock()),
            )?
        }
    }
    Ok(())
}
