//! `tiresweep refine`.

use super::args::Workers;
use crate::model::limits;
use crate::study::sweep;
use anyhow::Result;
use std::path::PathBuf;

#[derive(clap::Args, Debug)]
pub struct Args {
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
}

pub fn run(a: Args) -> Result<()> {
    let Args {
        dir,
        margin,
        workers,
        force,
    } = a;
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
        progress: true,
        assembler: workers.assembler()?,
    })?;
    if s.complete {
        crate::note!(
            "{} of {} candidates re-solved nonlinear this run ({:.1} s); nonlinear front: {} designs ({} of the linear front's {} kept, {} new), rank 1: design {}; {} failed, {} now infeasible; in {}",
            s.evaluated_this_run,
            s.candidates,
            s.seconds,
            s.front.nonlinear_front,
            s.front.kept_on_front,
            s.linear_front,
            s.front.new_on_front,
            s.front
                .front_rank_1_design_id
                .map_or("none".into(), |i| i.to_string()),
            s.front.nonlinear_failed,
            s.front.nonlinear_infeasible,
            dir.join("pareto-nonlinear.csv").display()
        );
        // a page written before shows the refinement now
        if dir.join("report.html").is_file() {
            super::report::at_end(&dir);
        }
    } else {
        crate::note!(
            "{} candidates re-solved nonlinear this run; {} of {} done: run `tiresweep refine {}` when every shard has finished",
            s.evaluated_this_run,
            s.candidates_done,
            s.candidates,
            dir.display()
        );
    }
    Ok(())
}
