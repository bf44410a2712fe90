//! The names of a design's outputs, in the results table's column order
//! (the fields of the load and inflation figures, then model B's), their
//! values from the figures, and a column's index by name.

use crate::model::error::{Context, Result};
use crate::solvers::loading::LoadFigures;
use serde::Serialize;

/// Names of the per-design outputs of a sweep with one load case, in
/// column order.
pub fn output_names(with_obstacle: bool) -> Vec<String> {
    case_output_names(1, with_obstacle)
}

/// Names of the per-design outputs of a sweep with `cases` load cases: with
/// more than one, the loaded figures once per case, each tagged by
/// [`case_name`], then the inflation figures (and model B's) once.
pub fn case_output_names(cases: usize, with_obstacle: bool) -> Vec<String> {
    let (loaded, inflated) = figure_names();
    let mut names: Vec<String> = if cases <= 1 {
        loaded.clone()
    } else {
        (1..=cases)
            .flat_map(|k| loaded.iter().map(move |n| case_name(n, k)))
            .collect()
    };
    names.extend(inflated.iter().cloned());
    if with_obstacle {
        names.extend(
            crate::solvers::obstacle::SWEEP_OUTPUTS
                .iter()
                .map(|s| s.to_string()),
        );
    }
    names
}

/// A loaded output's name in load case `k` (1-based) of a multi-case
/// sweep: `_case<k>` before the unit ending, so that the name still says
/// its unit (`load_N` -> `load_case2_N`, `vertical_stiffness_N_per_m` ->
/// `vertical_stiffness_case2_N_per_m`, `contact_iterations` ->
/// `contact_iterations_case2`).
pub fn case_name(si_name: &str, k: usize) -> String {
    let (stem, unit) = crate::report::columns::split_unit(si_name);
    format!("{stem}_case{k}{unit}")
}

fn keys<T: Serialize>(t: &T) -> Vec<String> {
    match serde_json::to_value(t).expect("plain struct") {
        serde_json::Value::Object(m) => m.keys().cloned().collect(),
        _ => unreachable!("figures serialize to objects"),
    }
}

/// The figures' values in the column order of `names` (as [`keys`] of a
/// value with every field); a field left out (a safety factor without a
/// strength) is NaN, which the table writes as an empty cell.
pub(super) fn values<T: Serialize>(t: &T, names: &[String]) -> Vec<f64> {
    match serde_json::to_value(t).expect("plain struct") {
        serde_json::Value::Object(m) => names
            .iter()
            .map(|n| m.get(n).and_then(|v| v.as_f64()).unwrap_or(f64::NAN))
            .collect(),
        _ => unreachable!("figures serialize to objects"),
    }
}

/// The names of the loaded figures and of the inflation figures, in
/// column order (one load case).
pub(super) fn figure_names() -> &'static (Vec<String>, Vec<String>) {
    static NAMES: std::sync::LazyLock<(Vec<String>, Vec<String>)> =
        std::sync::LazyLock::new(|| {
            (
                keys(&LoadFigures::every_key()),
                keys(&crate::solvers::inflation::InflationFigures::default()),
            )
        });
    &NAMES
}

/// The index of column `name`.
pub fn col(columns: &[String], name: &str) -> Result<usize> {
    columns.iter().position(|c| c == name).with_context(|| {
        format!(
            "{name:?} is not a column; columns are: {}",
            columns.join(", ")
        )
    })
}
