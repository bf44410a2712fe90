//! Numeric columns of a results table read for a plot, streamed.

use crate::input_err;
use crate::model::error::Result;
use std::path::Path;

/// The rows of some columns of a results table (`ok` rows only when it has
/// a `status` column), read record by record: memory grows with the rows
/// times the columns asked for, not with the file.
pub struct Columns {
    /// One entry per kept row, one value per column asked for (NaN: empty).
    pub rows: Vec<Vec<f64>>,
    /// Rows whose status was not `ok` (failed designs, no outputs).
    pub not_ok: usize,
}

fn open_csv(path: &Path) -> Result<csv::Reader<std::fs::File>> {
    let f =
        std::fs::File::open(path).map_err(|e| input_err!("cannot read {}: {e}", path.display()))?;
    Ok(csv::ReaderBuilder::new().from_reader(f))
}

fn cell(s: &str) -> Option<f64> {
    if s.trim().is_empty() {
        Some(f64::NAN)
    } else {
        s.trim().parse().ok()
    }
}

/// The columns of `path` that hold numbers in every `ok` row (one pass).
pub fn numeric_columns(path: &Path) -> Result<Vec<String>> {
    let mut rd = open_csv(path)?;
    let header: Vec<String> = rd.headers()?.iter().map(String::from).collect();
    let status = header.iter().position(|c| c == "status");
    let mut numeric = vec![true; header.len()];
    let mut seen = vec![false; header.len()];
    for rec in rd.records() {
        let rec = rec?;
        if status.is_some_and(|s| rec.get(s) != Some("ok")) {
            continue;
        }
        for (k, v) in rec.iter().enumerate().take(header.len()) {
            match cell(v) {
                Some(x) => seen[k] |= !x.is_nan(),
                None => numeric[k] = false,
            }
        }
    }
    Ok(header
        .into_iter()
        .enumerate()
        .filter(|(k, _)| numeric[*k] && seen[*k])
        .map(|(_, c)| c)
        .collect())
}

/// Read the columns named in `wanted` (flag, column). An unknown or
/// non-numeric column is an error naming the flag and the column and
/// listing the numeric columns.
pub fn read_columns(path: &Path, wanted: &[(&str, &str)]) -> Result<Columns> {
    let listing = || -> String {
        numeric_columns(path)
            .map(|c| c.join(", "))
            .unwrap_or_default()
    };
    let mut rd = open_csv(path)?;
    let header: Vec<String> = rd
        .headers()
        .map_err(|e| input_err!("{}: no header: {e}", path.display()))?
        .iter()
        .map(String::from)
        .collect();
    let mut idx = vec![];
    for (flag, name) in wanted {
        match header.iter().position(|c| c == name) {
            Some(i) => idx.push(i),
            None => {
                return Err(input_err!(
                    "{flag}: {name:?} is not a column of {}; its numeric columns are: {}",
                    path.display(),
                    listing()
                ));
            }
        }
    }
    let status = header.iter().position(|c| c == "status");
    let mut out = Columns {
        rows: vec![],
        not_ok: 0,
    };
    for (line, rec) in rd.records().enumerate() {
        let rec = rec.map_err(|e| input_err!("{}: row {}: {e}", path.display(), line + 2))?;
        if status.is_some_and(|s| rec.get(s) != Some("ok")) {
            out.not_ok += 1;
            continue;
        }
        let mut row = Vec::with_capacity(idx.len());
        for (&i, (flag, name)) in idx.iter().zip(wanted) {
            let v = rec.get(i).unwrap_or("");
            row.push(cell(v).ok_or_else(|| {
                input_err!(
                    "{flag}: column {name:?} is not numeric (row {}: {v:?}); the numeric columns of {} are: {}",
                    line + 2,
                    path.display(),
                    listing()
                )
            })?);
        }
        out.rows.push(row);
    }
    Ok(out)
}
