//! What the page's script draws from, as serialised into it: SI values,
//! one array per column (the page converts for its unit switch).

use crate::study::sweep::sensitivity::IndexRow;
use serde::Serialize;

/// How one results column reads on the page.
#[derive(Serialize)]
pub(crate) struct Column {
    /// The SI name (an axis's dotted path, an output's SI column name).
    pub key: String,
    /// `axis`, `objective`, `constraint` or `output`.
    pub role: &'static str,
    /// Its label and the size in SI of its unit, per unit system (angles in
    /// degrees in both, as the tables show them).
    pub si: (String, f64),
    pub us: (String, f64),
    #[serde(skip_serializing_if = "Option::is_none")]
    pub sense: Option<&'static str>,
    /// A constraint's window, SI (either side may be open).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub window: Option<[Option<f64>; 2]>,
    /// A text or switch axis: its values, the cells holding their index.
    #[serde(skip_serializing_if = "Vec::is_empty")]
    pub categories: Vec<String>,
}

/// The designs drawn: the front first (id order), then the others.
#[derive(Serialize, Default)]
pub(crate) struct Designs {
    pub ids: Vec<usize>,
    /// 0 on the front, 1 feasible and dominated, 2 outside a constraint.
    pub kind: Vec<u8>,
    /// One array per plotted column (`Page::plotted`), SI.
    pub values: Vec<Vec<f64>>,
}

/// The front's complete rows, one array per column (SI), and their ranks.
#[derive(Serialize, Default)]
pub(crate) struct Front {
    pub rank: Vec<usize>,
    pub values: Vec<Vec<f64>>,
}

/// Everything the page's script draws from.
#[derive(Serialize)]
pub(crate) struct Page {
    pub folder: String,
    pub sweep_file: String,
    pub summary: serde_json::Value,
    /// The folder's own unit system, the page's first view.
    pub units: &'static str,
    pub columns: Vec<Column>,
    /// Indices into `columns`: axes, objectives and constraints.
    pub plotted: Vec<usize>,
    pub designs: Designs,
    pub front: Front,
    /// Designs off the front, and how many of them are drawn.
    pub others: usize,
    pub others_shown: usize,
    pub pictures: std::collections::BTreeMap<usize, Picture>,
    /// Why some front designs have no pictures (empty when all have).
    pub pictures_note: String,
    pub sensitivity: Option<Sensitivity>,
    pub refine: Option<Refine>,
}

/// One design's pictures: the loaded cells of the footprint (with the cell
/// half-sizes) and the midline at the patch centre, undeformed and deformed
/// (docs/model.md §9.2); lengths in whole steps of 0.1 mm, pressures of
/// 100 Pa (`extras::LENGTH_STEP`, `PRESSURE_STEP`; page.js reads them back).
#[derive(Serialize)]
pub(crate) struct Picture {
    pub x: Vec<i64>,
    pub y: Vec<i64>,
    pub p: Vec<i64>,
    pub half: [f64; 2],
    pub z: Vec<i64>,
    pub rho: Vec<i64>,
    pub z1: Vec<i64>,
    pub rho1: Vec<i64>,
}

/// Sobol indices of a Saltelli sweep, or why there are none.
#[derive(Serialize)]
pub(crate) struct Sensitivity {
    pub rows: Vec<IndexRow>,
    pub constant: Vec<String>,
    pub note: String,
}

/// `refine`'s outcome: its summary and, per design of the nonlinear front,
/// each objective in both modes (SI).
#[derive(Serialize)]
pub(crate) struct Refine {
    pub summary: serde_json::Value,
    /// SI names of the objectives, in the sweep's order.
    pub objectives: Vec<String>,
    pub ids: Vec<usize>,
    pub rank: Vec<f64>,
    pub rank_linear: Vec<f64>,
    /// `linear[k][i]`: objective k of design i.
    pub linear: Vec<Vec<f64>>,
    pub nonlinear: Vec<Vec<f64>>,
}
