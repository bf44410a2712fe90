//! `tiresweep report`, and the page `sweep`, `merge` and `refine` write when
//! they end.

use crate::page::{self, PageOptions};
use anyhow::Result;
use std::path::{Path, PathBuf};

#[derive(clap::Args, Debug)]
pub struct Args {
    /// The sweep's output directory (with sweep.toml, results.csv and
    /// summary.json).
    dir: PathBuf,
    /// Write the page here (default: DIR/report.html).
    #[arg(long)]
    out: Option<PathBuf>,
    /// Front designs (nearest the ideal point first) whose footprint and
    /// midline the page draws; each is solved again.
    #[arg(long, default_value_t = page::DEFAULT_PICTURES.to_string(), allow_hyphen_values = true)]
    pictures: String,
}

pub fn run(a: Args) -> Result<()> {
    let pictures = super::args::count("--pictures", &a.pictures)?;
    if let Some(p) = &a.out {
        if !p
            .extension()
            .and_then(|e| e.to_str())
            .is_some_and(|e| e.eq_ignore_ascii_case("html"))
        {
            anyhow::bail!("--out: {}: give an .html file", p.display());
        }
    }
    let w = page::write(
        &a.dir,
        &PageOptions {
            out: a.out,
            pictures,
            ..PageOptions::new()
        },
    )?;
    said(&w);
    Ok(())
}

fn said(w: &page::Written) {
    let drawn = if w.others_shown < w.others {
        format!(
            "the front ({}) and {} of {} other designs, sampled",
            w.front, w.others_shown, w.others
        )
    } else {
        format!("{} designs, {} on the front", w.front + w.others, w.front)
    };
    crate::note!(
        "wrote {} ({:.1} MB): {drawn}; pictures of {}",
        w.path.display(),
        w.bytes as f64 / 1e6,
        w.pictures
    );
}

/// The page at the end of a command that finished `dir`'s tables: a failure
/// is said, not fatal (the tables are written; `tiresweep report` retries).
pub(crate) fn at_end(dir: &Path) {
    match page::write(dir, &PageOptions::new()) {
        Ok(w) => said(&w),
        Err(e) => crate::note!(
            "report: {e}; the tables are written: `tiresweep report {}` tries again",
            dir.display()
        ),
    }
}
