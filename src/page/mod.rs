//! The sweep report page (`tiresweep report DIR`, and the end of `sweep` and
//! `merge`): one self-contained HTML file that shows the summary, the Pareto
//! front, every design in parallel coordinates, a sortable table of the
//! front, a card per design with its footprint and midline, the Sobol indices
//! of a Saltelli sweep and the shifts of `refine` (README "The report page").
//!
//! The page is the data as JSON plus a small script and style of our own
//! (`page.js`, `page.css`, compiled in). Plotly (the `plotly` crate with its
//! script embedded) was weighed and left: its script alone is 4.6 MB of the
//! 10 MB a 10^4-design page may take (MathJax comes with it), and its
//! parallel coordinates draw with WebGL, which headless browsers and remote
//! desktops often lack; SVG and a 2-D canvas draw everywhere.

mod data;
mod extras;
mod gather;
mod html;

use crate::model::error::Result;
use crate::report::output;
use std::path::{Path, PathBuf};

/// Front designs whose pictures the page computes by default (the nearest
/// the ideal point first).
pub const DEFAULT_PICTURES: usize = 60;

/// Designs off the front drawn at most; past that they are sampled.
pub const SHOWN: usize = gather::SHOWN;

pub struct PageOptions {
    /// Where to write (default `DIR/report.html`).
    pub out: Option<PathBuf>,
    /// Front designs to draw the footprint and midline of.
    pub pictures: usize,
    /// Designs off the front drawn at most ([`SHOWN`]); past that a
    /// seeded random sample of them.
    pub shown: usize,
}

impl PageOptions {
    /// `DIR/report.html` with the default pictures and sample.
    pub fn new() -> PageOptions {
        PageOptions {
            out: None,
            pictures: DEFAULT_PICTURES,
            shown: SHOWN,
        }
    }
}

impl Default for PageOptions {
    fn default() -> Self {
        PageOptions::new()
    }
}

/// What was written.
#[derive(Debug)]
pub struct Written {
    pub path: PathBuf,
    pub bytes: usize,
    pub front: usize,
    /// Designs off the front, and how many of them the page draws.
    pub others: usize,
    pub others_shown: usize,
    pub pictures: usize,
}

/// Build the page of the finished sweep in `dir` and write it (staged: an
/// existing page stays until the new one is complete).
pub fn write(dir: &Path, opts: &PageOptions) -> Result<Written> {
    let path = opts.out.clone().unwrap_or_else(|| dir.join("report.html"));
    let mut files = output::Outputs::new();
    files.stage(&path)?;
    let spec = gather::spec_of(dir)?;
    let (mut page, front) = gather::gather(dir, &spec, opts.shown)?;
    extras::add_pictures(&mut page, dir, &spec, &front, opts.pictures);
    extras::add_sensitivity(&mut page, dir, &spec);
    extras::add_refine(&mut page, dir, &spec)?;
    let text = html::page(&page)?;
    files.bytes(&path, &text)?;
    files.commit()?;
    Ok(Written {
        path,
        bytes: text.len(),
        front: front.len(),
        others: page.others,
        others_shown: page.others_shown,
        pictures: page.pictures.len(),
    })
}
