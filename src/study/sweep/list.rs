//! A list study (README "Sweep file", `[sampling] method = "list"`): the
//! designs of a CSV file, a column per tire-file key, a design per row in
//! file order, as Dakota's list parameter study. Each column becomes an
//! axis (`spec`) whose values are the rows', so design `id` takes row `id`
//! of every axis.

use crate::model::error::Result;
use crate::model::limits::{self, MAX_DESIGNS};
use crate::model::tire::{self, KeyKind};
use crate::model::units;
use crate::{bail_input, input_err};

/// The copy of the list an output folder keeps beside `sweep.toml`: what
/// `--resume`, `merge`, `design` and `refine` read.
pub const LIST_FILE: &str = "list.csv";

/// A header unit: its size in SI and its text.
type Unit = (f64, String);

/// A header cell: a key (`plies.crown_angle`), or a key with its unit as an
/// axis column names it (`plies.crown_angle_deg`, `plies.end_count_per_in`,
/// `inflation.pressure_psi`): the key, its kind, and the unit's size in SI
/// with its text (None: the cells carry their units, a bare number is SI).
fn column(name: &str) -> Option<(String, KeyKind, Option<Unit>)> {
    let name = name.trim();
    if let Some(kind) = tire::key_kind(name) {
        return Some((name.to_string(), kind, None));
    }
    // the key is the longest prefix that is one, the rest its unit
    let (key, unit) = tire::KEYS
        .iter()
        .filter_map(|(k, _)| name.strip_prefix(k)?.strip_prefix('_').map(|u| (*k, u)))
        .max_by_key(|(k, _)| k.len())?;
    let KeyKind::Quantity(dim) = tire::key_kind(key)? else {
        return None;
    };
    let unit = unit.replace("per_", "/");
    let f = units::parse(&format!("1 {unit}"), dim).ok()?;
    Some((key.to_string(), KeyKind::Quantity(dim), Some((f, unit))))
}

/// One column of a list file: its key, what the key holds, every row's value.
pub(crate) struct Column {
    pub path: String,
    pub kind: KeyKind,
    pub values: Vec<toml::Value>,
}

/// The columns of a list file's text (`shown`: its name in messages); every
/// error names the file, line and column.
pub(crate) fn columns(text: &str, shown: &str) -> Result<Vec<Column>> {
    let mut rd = csv::ReaderBuilder::new()
        .trim(csv::Trim::All)
        .comment(Some(b'#'))
        .from_reader(text.as_bytes());
    let header = rd
        .headers()
        .map_err(|e| input_err!("{shown}: {e}"))?
        .clone();
    let mut cols = vec![];
    for (c, name) in header.iter().enumerate() {
        let col = column(name).ok_or_else(|| {
            input_err!(
                "{shown}:1, column {} ({name:?}): not a tire-file key (or a key with its unit, plies.crown_angle_deg)",
                c + 1
            )
        })?;
        if cols.iter().any(|(k, _, _)| *k == col.0) {
            bail_input!("{shown}:1: {} appears twice", col.0);
        }
        cols.push(col);
    }
    if cols.is_empty() {
        bail_input!("{shown}: no columns: give a tire-file key per column");
    }
    let mut values: Vec<Vec<toml::Value>> = vec![vec![]; cols.len()];
    for rec in rd.records() {
        let rec = rec.map_err(|e| input_err!("{shown}: {e}"))?;
        let line = rec.position().map_or(0, |p| p.line());
        if values[0].len() >= MAX_DESIGNS {
            bail_input!("{shown}: more than {MAX_DESIGNS} designs, the most a sweep takes");
        }
        for (c, ((key, kind, unit), cell)) in cols.iter().zip(rec.iter()).enumerate() {
            let at = format!("{shown}:{line}, column {} ({key})", c + 1);
            values[c].push(cell_value(cell, *kind, unit.as_ref(), key, &at)?);
        }
    }
    if values[0].is_empty() {
        bail_input!("{shown}: no designs under the header");
    }
    Ok(cols
        .into_iter()
        .zip(values)
        .map(|((path, kind, _), values)| Column { path, kind, values })
        .collect())
}

/// One cell as the TOML value the tire file would hold, checked against
/// the key's plausible range (so that a bare SI slip says what was meant).
fn cell_value(
    cell: &str,
    kind: KeyKind,
    unit: Option<&Unit>,
    key: &str,
    at: &str,
) -> Result<toml::Value> {
    if cell.is_empty() {
        bail_input!("{at}: empty: every design gives every column");
    }
    Ok(match kind {
        KeyKind::Quantity(dim) => {
            let (si, written) = match (cell.parse::<f64>(), unit) {
                (Ok(x), Some((f, u))) => (x * f, format!("{cell} {u}")),
                _ => (
                    units::parse(cell, dim).map_err(|e| input_err!("{at}: {e}"))?,
                    cell.to_string(),
                ),
            };
            // every quantity key has a range (model::limits' tests)
            limits::check(key, at, si, &written).map_err(|e| input_err!("{e}"))?;
            toml::Value::Float(si)
        }
        KeyKind::Integer => toml::Value::Integer(
            cell.parse()
                .map_err(|_| input_err!("{at}: expected a whole number, got {cell:?}"))?,
        ),
        KeyKind::Bool => toml::Value::Boolean(
            cell.parse()
                .map_err(|_| input_err!("{at}: expected true or false, got {cell:?}"))?,
        ),
        KeyKind::Text => toml::Value::String(cell.to_string()),
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn headers_carry_keys_and_units() {
        let text = "plies.crown_angle_deg,plies.count,plies.end_count_per_in,inflation.pressure\n36,4,23,20 psi\n38.5,6,20,150000\n";
        let a = columns(text, "d.csv").unwrap();
        let paths: Vec<&str> = a.iter().map(|a| a.path.as_str()).collect();
        assert_eq!(
            paths,
            [
                "plies.crown_angle",
                "plies.count",
                "plies.end_count",
                "inflation.pressure"
            ]
        );
        assert_eq!(a[0].values[1].as_float(), Some(38.5f64.to_radians()));
        assert!((a[2].values[0].as_float().unwrap() - 23.0 / 0.0254).abs() < 1e-9);
        let v = &a[3].values;
        assert!((v[0].as_float().unwrap() - 137_895.145_863_367).abs() < 1e-6);
        assert_eq!(v[1].as_float(), Some(150_000.0));
    }

    #[test]
    fn bad_cells_name_line_and_column() {
        for (text, needle) in [
            ("plies.crown_angle_deg\n", "no designs"),
            ("plies.crown_angel\n36\n", "d.csv:1, column 1"),
            (
                "plies.count\n4.5\n",
                "d.csv:2, column 1 (plies.count): expected a whole number",
            ),
            ("inflation.pressure\n20\n", "did you mean \"20 psi\""),
            ("plies.crown_angle_deg,plies.count\n36,\n", "empty"),
            ("plies.count,plies.count\n4,6\n", "appears twice"),
        ] {
            let e = columns(text, "d.csv").map(|_| ()).unwrap_err().to_string();
            assert!(e.contains(needle), "{text:?}: {e}");
        }
    }
}
