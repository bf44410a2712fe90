//! A TOML value read as an SI number (a bare number, or a unit string such
//! as `"26 psi"`), and dotted-key edits of a TOML table: what the sweep
//! file's axes and model B's keys are read with.

use crate::model::error::Result;
use crate::model::units::{self, Dim};
use crate::{bail_input, input_err};

/// A number or unit string as SI for dimension `dim`.
pub fn si(v: &toml::Value, dim: Dim, key: &str) -> Result<f64> {
    match v {
        toml::Value::Float(f) => Ok(*f),
        toml::Value::Integer(i) => Ok(*i as f64),
        toml::Value::String(s) => units::parse(s, dim).map_err(|e| input_err!("{key}: {e}")),
        other => bail_input!("{key}: expected a number or a unit string, got {other}"),
    }
}

/// Set a dotted key in a TOML table, creating sections as needed.
pub(crate) fn set_path(table: &mut toml::Table, path: &str, value: toml::Value) {
    let mut parts: Vec<&str> = path.split('.').collect();
    let last = parts.pop().expect("non-empty path");
    let mut t = table;
    for p in parts {
        t = t
            .entry(p.to_string())
            .or_insert_with(|| toml::Value::Table(toml::Table::new()))
            .as_table_mut()
            .expect("tire-file sections are tables");
    }
    t.insert(last.to_string(), value);
}
