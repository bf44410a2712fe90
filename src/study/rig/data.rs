//! The rig-data file (README "Rig data"): one CSV row per measured point,
//! each column named like a result column with its unit (`load_lbf`,
//! `deflection_in`, `pressure_psi`). What a row gives decides what it is
//! compared on (docs/model.md §15.1).

use crate::model::error::Result;
use crate::model::limits;
use crate::model::units::{self, Dim};
use crate::{bail_input, input_err};
use std::path::Path;

/// A quantity the model reports and a rig measures.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Quantity {
    Deflection,
    Load,
    SidewallBulge,
    PatchLength,
    PatchWidth,
    ContactArea,
    CrownGrowth,
}

impl Quantity {
    pub const ALL: [Quantity; 7] = [
        Quantity::Deflection,
        Quantity::Load,
        Quantity::SidewallBulge,
        Quantity::PatchLength,
        Quantity::PatchWidth,
        Quantity::ContactArea,
        Quantity::CrownGrowth,
    ];

    /// The column stem (the name without its unit).
    pub fn stem(self) -> &'static str {
        match self {
            Quantity::Deflection => "deflection",
            Quantity::Load => "load",
            Quantity::SidewallBulge => "sidewall_bulge",
            Quantity::PatchLength => "patch_length",
            Quantity::PatchWidth => "patch_width",
            Quantity::ContactArea => "contact_area",
            Quantity::CrownGrowth => "crown_growth",
        }
    }

    pub fn dim(self) -> Dim {
        match self {
            Quantity::Load => Dim::Force,
            Quantity::ContactArea => Dim::Area,
            _ => Dim::Length,
        }
    }

    /// The SI result column (`load_N`), as `load` and `curve` write it.
    pub fn si_name(self) -> String {
        format!("{}_{}", self.stem(), self.dim().units()[0].0)
    }

    /// Does it need a loaded tire (everything but the inflated growth)?
    pub fn loaded(self) -> bool {
        self != Quantity::CrownGrowth
    }
}

/// The state a row puts the model in.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Given {
    /// Pressed to this deflection (m): compared on its load and the rest.
    Deflection(f64),
    /// Pressed by this load (N): compared on its deflection and the rest.
    Load(f64),
    /// Inflated only (a row without deflection or load).
    Inflation,
}

/// One measured point.
#[derive(Clone, Debug)]
pub struct RigRow {
    /// Line in the file (the header is line 1).
    pub line: usize,
    /// The text of the `label` column, if the file has one.
    pub label: String,
    pub pressure: f64,
    pub given: Given,
    /// What the model is compared on: the quantity and its measured SI value.
    pub measured: Vec<(Quantity, f64)>,
    pub weight: f64,
}

/// A rig-data file, read and checked.
#[derive(Clone, Debug)]
pub struct RigData {
    pub path: String,
    pub rows: Vec<RigRow>,
}

/// What a header names: a quantity in a unit (its size in SI), the
/// pressure, the weight or the label.
#[derive(Clone, Copy, Debug, PartialEq)]
enum Field {
    Pressure(f64),
    Measured(Quantity, f64),
    Weight,
    Label,
    /// `deflection` or `load`: what the rig controlled, for a row with both.
    Given,
}

/// The accepted column names, for the error on one that is not.
fn accepted() -> String {
    let mut names = vec!["pressure_psi|_Pa|_kPa|_bar".to_string()];
    for q in Quantity::ALL {
        let units: Vec<&str> = q
            .dim()
            .units()
            .iter()
            .map(|u| u.0)
            .filter(|u| !u.contains('/'))
            .collect();
        names.push(format!("{}_{}", q.stem(), units.join("|_")));
    }
    names.push("weight".into());
    names.push("label".into());
    names.push("given".into());
    names.join(", ")
}

/// A header cell as a field: `<stem>_<unit>` with a unit of the stem's
/// dimension, as listed for unit strings (`load_lbf`, `contact_area_in2`).
fn field(name: &str) -> Option<Field> {
    let name = name.trim();
    match name {
        "weight" => return Some(Field::Weight),
        "label" => return Some(Field::Label),
        "given" => return Some(Field::Given),
        _ => {}
    }
    let unit = |stem: &str, dim: Dim| {
        let unit = name.strip_prefix(stem)?.strip_prefix('_')?;
        // a unit as the unit strings write it ("1 psi", "1 in2")
        units::parse(&format!("1 {unit}"), dim)
            .ok()
            .filter(|_| !unit.is_empty())
    };
    if let Some(f) = unit("pressure", Dim::Pressure) {
        return Some(Field::Pressure(f));
    }
    Quantity::ALL
        .iter()
        .find_map(|&q| unit(q.stem(), q.dim()).map(|f| Field::Measured(q, f)))
}

impl RigData {
    /// Read and check a rig-data file; every error names the file, the line
    /// and the column.
    pub fn read(path: &Path) -> Result<RigData> {
        let shown = path.display().to_string();
        let text = std::fs::read_to_string(path)
            .map_err(|e| input_err!("cannot read rig data {shown}: {e}"))?;
        Self::parse(&text, &shown)
    }

    /// [`Self::read`] on the text of a file named `shown`.
    pub fn parse(text: &str, shown: &str) -> Result<RigData> {
        let mut rd = csv::ReaderBuilder::new()
            .trim(csv::Trim::All)
            .comment(Some(b'#'))
            .flexible(false)
            .from_reader(text.as_bytes());
        let header = rd
            .headers()
            .map_err(|e| input_err!("{shown}: {e}"))?
            .clone();
        let mut fields = vec![];
        for (c, name) in header.iter().enumerate() {
            let f = field(name).ok_or_else(|| {
                input_err!(
                    "{shown}:1, column {} ({name:?}): not a rig-data column; columns are {}",
                    c + 1,
                    accepted()
                )
            })?;
            let same = |g: &Field| match (g, &f) {
                (Field::Pressure(_), Field::Pressure(_)) => true,
                (Field::Measured(a, _), Field::Measured(b, _)) => a == b,
                (a, b) => a == b,
            };
            if let Some(k) = fields.iter().position(same) {
                bail_input!(
                    "{shown}:1: columns {:?} and {name:?} give the same quantity: keep one",
                    &header[k]
                );
            }
            fields.push(f);
        }
        if !fields.iter().any(|f| matches!(f, Field::Pressure(_))) {
            bail_input!("{shown}:1: no pressure column (pressure_psi or pressure_Pa)");
        }
        let mut rows = vec![];
        for rec in rd.records() {
            let rec = rec.map_err(|e| input_err!("{shown}: {e}"))?;
            let line = rec.position().map_or(0, |p| p.line() as usize);
            rows.push(row(&rec, &header, &fields, shown, line)?);
        }
        if rows.is_empty() {
            bail_input!("{shown}: no data rows under the header");
        }
        if rows.iter().all(|r| r.weight == 0.0) {
            bail_input!("{shown}: every row has weight 0: nothing to compare");
        }
        Ok(RigData {
            path: shown.to_string(),
            rows,
        })
    }

    /// How many measured values there are (the residual count).
    pub fn points(&self) -> usize {
        self.rows.iter().map(|r| r.measured.len()).sum()
    }
}

/// A cell `x` of a column in a unit of size `unit` (SI), checked against
/// the range `limit` of the flag or key that takes the same quantity; a
/// number in an SI column that is surely a slip says what was meant.
fn plausible(limit: &str, at: &str, x: f64, unit: f64, column: &str) -> Result<f64> {
    let written = match column.trim().rsplit_once('_') {
        Some((_, u)) if unit != 1.0 => format!("{x} {u}"),
        _ => format!("{x}"),
    };
    limits::check(limit, at, x * unit, &written).map_err(|e| input_err!("{e}"))
}

/// One data row, checked.
fn row(
    rec: &csv::StringRecord,
    header: &csv::StringRecord,
    fields: &[Field],
    shown: &str,
    line: usize,
) -> Result<RigRow> {
    let mut r = RigRow {
        line,
        label: String::new(),
        pressure: f64::NAN,
        given: Given::Inflation,
        measured: vec![],
        weight: 1.0,
    };
    let mut deflection = None;
    let mut load = None;
    let mut given = None;
    for (c, (cell, f)) in rec.iter().zip(fields).enumerate() {
        if cell.is_empty() {
            continue;
        }
        let at = || format!("{shown}:{line}, column {} ({})", c + 1, &header[c]);
        match f {
            Field::Label => {
                r.label = cell.to_string();
                continue;
            }
            Field::Given => {
                given = Some(match cell {
                    "deflection" => Quantity::Deflection,
                    "load" => Quantity::Load,
                    _ => bail_input!("{}: {cell:?}: expected deflection or load", at()),
                });
                continue;
            }
            _ => {}
        }
        let x: f64 = cell
            .parse()
            .ok()
            .filter(|x: &f64| x.is_finite())
            .ok_or_else(|| input_err!("{}: {cell:?} is not a number", at()))?;
        match *f {
            Field::Pressure(u) => {
                r.pressure = plausible("inflation.pressure", &at(), x, u, &header[c])?;
            }
            Field::Weight => {
                if x < 0.0 {
                    bail_input!("{}: a weight is 0 or more, got {cell}", at());
                }
                r.weight = x;
            }
            Field::Measured(q, u) => {
                if x <= 0.0 {
                    bail_input!(
                        "{}: {cell} is not positive: a measured {} is compared relatively, so it must be above 0",
                        at(),
                        q.stem().replace('_', " ")
                    );
                }
                match q {
                    Quantity::Deflection => {
                        deflection = Some(plausible("--deflection", &at(), x, u, &header[c])?)
                    }
                    Quantity::Load => load = Some(plausible("--load", &at(), x, u, &header[c])?),
                    _ => r.measured.push((q, x * u)),
                }
            }
            Field::Label | Field::Given => unreachable!("read above"),
        }
    }
    if r.pressure.is_nan() {
        bail_input!("{shown}:{line}: no pressure: every row needs one");
    }
    // the controlled quantity is the model's input, the other one is
    // compared; with both, `given` says which the rig controlled
    match (deflection, load, given) {
        (Some(h), _, None | Some(Quantity::Deflection)) => {
            r.given = Given::Deflection(h);
            if let Some(f) = load {
                r.measured.insert(0, (Quantity::Load, f));
            }
        }
        (_, Some(f), Some(Quantity::Load)) | (None, Some(f), None) => {
            r.given = Given::Load(f);
            if let Some(h) = deflection {
                r.measured.insert(0, (Quantity::Deflection, h));
            }
        }
        (None, None, None) => {}
        (_, _, Some(q)) => bail_input!(
            "{shown}:{line}: `given` is {}, but the row has no {0}",
            q.stem()
        ),
    }
    if let Given::Inflation = r.given {
        if let Some((q, _)) = r.measured.iter().find(|(q, _)| q.loaded()) {
            bail_input!(
                "{shown}:{line}: a {} needs the deflection or the load it was measured at",
                q.stem().replace('_', " ")
            );
        }
    }
    if r.measured.is_empty() {
        bail_input!(
            "{shown}:{line}: nothing to compare: give a load (at a deflection), a deflection (at a load), or one of sidewall_bulge, patch_length, patch_width, contact_area, crown_growth"
        );
    }
    Ok(r)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn what_a_row_gives_decides_what_it_is_compared_on() {
        let text = "label,pressure_psi,deflection_in,load_lbf,given,crown_growth_mm,sidewall_bulge_in\n\
                    a,20,1.0,650,,,0.1\n\
                    b,20,1.0,650,load,,\n\
                    c,20,,650,,,0.1\n\
                    d,24,,,,2.5,\n";
        let rig = RigData::parse(text, "r.csv").unwrap();
        let r = &rig.rows;
        assert_eq!(r[0].given, Given::Deflection(0.0254));
        assert_eq!(
            r[0].measured.iter().map(|m| m.0).collect::<Vec<_>>(),
            [Quantity::Load, Quantity::SidewallBulge]
        );
        assert!((r[0].measured[0].1 - 650.0 * units::LBF).abs() < 1e-9);
        // the rig controlled the load: the deflection is compared
        assert_eq!(r[1].given, Given::Load(650.0 * units::LBF));
        assert_eq!(r[1].measured, [(Quantity::Deflection, 0.0254)]);
        assert_eq!(r[2].given, Given::Load(650.0 * units::LBF));
        assert_eq!(r[3].given, Given::Inflation);
        assert_eq!(r[3].measured, [(Quantity::CrownGrowth, 2.5e-3)]);
        assert_eq!((r[3].line, r[3].label.as_str()), (5, "d"));
        assert_eq!(rig.points(), 5);
        let e = RigData::parse(
            "pressure_psi,deflection_in,sidewall_bulge_in,given\n20,1,0.1,load\n",
            "r.csv",
        )
        .unwrap_err()
        .to_string();
        assert!(
            e.contains("r.csv:2: `given` is load, but the row has no load"),
            "{e}"
        );
    }
}
