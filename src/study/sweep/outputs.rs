//! The names of a design's outputs, in the results table's column order
//! (the fields of the load and inflation figures, then model B's), their
//! values from the figures, and a column's index by name.

use crate::model::error::{Context, Result};
use crate::solvers::loading::LoadFigures;
use serde::Serialize;

/// Names of the per-design outputs, in column order.
pub fn output_names(with_obstacle: bool) -> Vec<String> {
    let mut names = keys(&LoadFigures::default());
    names.extend(keys(&crate::solvers::inflation::InflationFigures::default()));
    if with_obstacle {
        names.extend(
            crate::solvers::obstacle::SWEEP_OUTPUTS
                .iter()
                .map(|s| s.to_string()),
        );
    }
    names
}

fn keys<T: Serialize>(t: &T) -> Vec<String> {
    match serde_json::to_value(t).expect("plain struct") {
        serde_json::Value::Object(m) => m.keys().cloned().collect(),
        _ => unreachable!("figures serialize to objects"),
    }
}

pub(super) fn values<T: Serialize>(t: &T) -> Vec<f64> {
    match serde_json::to_value(t).expect("plain struct") {
        serde_json::Value::Object(m) => {
            m.values().map(|v| v.as_f64().unwrap_or(f64::NAN)).collect()
        }
        _ => unreachable!("figures serialize to objects"),
    }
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
