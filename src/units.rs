//! Unit strings ("20 psi", "13.6 in", "36 deg") to SI numbers.
//!
//! Inputs may be bare numbers (taken as SI) or strings of a number and a unit.
//! Each input key has one physical dimension; a unit of another dimension is an
//! error that names the key (MODEL.md, "Units").

use std::fmt;

/// The physical dimension an input key expects.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Dim {
    Length,
    Pressure,
    Angle,
    Force,
    /// Count per unit length (cord end count, "23 /in").
    PerLength,
    Speed,
    Mass,
    Time,
    /// Force per length (spring stiffness, "1000 lbf/in").
    Stiffness,
    /// Force per velocity (dashpot, "10 lbf*s/in").
    Damping,
    /// Area (contact area, "12 in2").
    Area,
    Dimensionless,
}

impl Dim {
    /// The noun used in error messages ("is not a pressure").
    pub fn noun(self) -> &'static str {
        match self {
            Dim::Length => "a length",
            Dim::Pressure => "a pressure",
            Dim::Angle => "an angle",
            Dim::Force => "a force",
            Dim::PerLength => "a count per length",
            Dim::Speed => "a speed",
            Dim::Mass => "a mass",
            Dim::Time => "a time",
            Dim::Stiffness => "a stiffness (force per length)",
            Dim::Damping => "a damping coefficient (force per speed)",
            Dim::Area => "an area",
            Dim::Dimensionless => "a plain number",
        }
    }

    /// Accepted units and their factor to SI.
    fn units(self) -> &'static [(&'static str, f64)] {
        const IN: f64 = 0.0254;
        const LBF: f64 = 4.448_221_615_260_5;
        match self {
            Dim::Length => &[
                ("m", 1.0),
                ("cm", 0.01),
                ("mm", 1e-3),
                ("in", IN),
                ("ft", 12.0 * IN),
            ],
            Dim::Pressure => &[
                ("Pa", 1.0),
                ("kPa", 1e3),
                ("MPa", 1e6),
                ("GPa", 1e9),
                ("bar", 1e5),
                ("psi", LBF / (IN * IN)),
                ("ksi", 1e3 * LBF / (IN * IN)),
            ],
            Dim::Angle => &[("rad", 1.0), ("deg", std::f64::consts::PI / 180.0)],
            Dim::Force => &[("N", 1.0), ("kN", 1e3), ("lbf", LBF), ("lb", LBF)],
            Dim::PerLength => &[
                ("/m", 1.0),
                ("/cm", 100.0),
                ("/mm", 1000.0),
                ("/in", 1.0 / IN),
                ("ends/in", 1.0 / IN),
                ("epi", 1.0 / IN),
            ],
            Dim::Speed => &[
                ("m/s", 1.0),
                ("km/h", 1.0 / 3.6),
                ("ft/s", 12.0 * IN),
                ("in/s", IN),
                ("mph", 0.447_04),
            ],
            Dim::Mass => &[("kg", 1.0), ("g", 1e-3), ("lbm", 0.453_592_37)],
            Dim::Time => &[("s", 1.0), ("ms", 1e-3)],
            Dim::Stiffness => &[
                ("N/m", 1.0),
                ("kN/m", 1e3),
                ("N/mm", 1e3),
                ("lbf/in", LBF / IN),
            ],
            Dim::Damping => &[
                ("N*s/m", 1.0),
                ("N s/m", 1.0),
                ("Ns/m", 1.0),
                ("lbf*s/in", LBF / IN),
                ("lbf s/in", LBF / IN),
            ],
            Dim::Area => &[("m2", 1.0), ("cm2", 1e-4), ("mm2", 1e-6), ("in2", IN * IN)],
            Dim::Dimensionless => &[("", 1.0)],
        }
    }
}

/// A unit string that could not be read as the expected dimension.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub struct UnitError {
    pub text: String,
    pub dim: Dim,
}

impl fmt::Display for UnitError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        if let Some((v, _)) = split(&self.text) {
            if !v.is_finite() {
                return write!(f, "{:?} is not a finite number", self.text);
            }
        }
        let units: Vec<&str> = self.dim.units().iter().map(|u| u.0).collect();
        write!(
            f,
            "{:?} is not {} (a number with one of: {})",
            self.text,
            self.dim.noun(),
            units.join(", ")
        )?;
        if let Some((_, u)) = split(&self.text) {
            if let Some(c) = self
                .dim
                .units()
                .iter()
                .find(|c| c.0.eq_ignore_ascii_case(u))
            {
                write!(
                    f,
                    "; write {:?} as listed: m (milli) and M (mega) differ by case alone",
                    c.0
                )?;
            }
        }
        Ok(())
    }
}

/// The number and the unit text after it ("20 psi" -> (20, "psi")); the
/// number is the longest prefix that parses as f64.
fn split(text: &str) -> Option<(f64, &str)> {
    let t = text.trim();
    let i = t
        .char_indices()
        .map(|(i, _)| i)
        .chain(std::iter::once(t.len()))
        .rfind(|&i| t[..i].trim().parse::<f64>().is_ok())?;
    Some((t[..i].trim().parse().ok()?, t[i..].trim()))
}

/// The unit named `unit` among `dim`'s: exact, else ignoring case ("PSI",
/// "Lbf") unless case is all that tells two units apart: within the list, or
/// milli from mega (`mPa` is not `MPa`, `MS` not `ms`: the letter after the
/// prefix is itself a unit, so the prefix must be written as listed).
fn lookup(dim: Dim, unit: &str) -> Option<(&'static str, f64)> {
    let units = dim.units();
    if let Some(u) = units.iter().find(|u| u.0 == unit) {
        return Some(*u);
    }
    let mut m = units.iter().filter(|u| u.0.eq_ignore_ascii_case(unit));
    let u = *m.next()?;
    if m.next().is_some() {
        return None;
    }
    let prefixed = u.0.len() > 1
        && (u.0.starts_with('m') || u.0.starts_with('M'))
        && units.iter().any(|b| b.0 == &u.0[1..]);
    if prefixed && u.0.as_bytes()[0] != unit.as_bytes()[0] {
        return None;
    }
    Some(u)
}

/// Parse a quantity string such as "20 psi" or "1.0mm" into SI.
/// A bare number is already SI.
pub fn parse(text: &str, dim: Dim) -> Result<f64, UnitError> {
    let err = || UnitError {
        text: text.to_string(),
        dim,
    };
    let (value, unit) = split(text).ok_or_else(err)?;
    if !value.is_finite() {
        return Err(err());
    }
    if unit.is_empty() {
        return Ok(value);
    }
    lookup(dim, unit)
        .map(|(_, factor)| value * factor)
        .ok_or_else(err)
}

/// The unit written after the number in `text`, as listed for `dim`
/// (`"20 PSI"` -> `"psi"`); None for a bare number or an unknown unit.
pub fn unit_of(text: &str, dim: Dim) -> Option<&'static str> {
    let (_, unit) = split(text)?;
    if unit.is_empty() {
        return dim.units().iter().find(|u| u.0.is_empty()).map(|u| u.0);
    }
    lookup(dim, unit).map(|(name, _)| name)
}

/// Convert an SI value to a unit of its dimension (for display only).
pub fn to_unit(si: f64, dim: Dim, unit: &str) -> f64 {
    let factor = dim
        .units()
        .iter()
        .find(|(name, _)| *name == unit)
        .map(|u| u.1)
        .unwrap_or(1.0);
    si / factor
}

/// Results-table column suffixes and what they hold, longest first where
/// one ends another (`_N_per_m` before `_m`): SI columns, then the `--units
/// us` ones.
const COLUMN_UNITS: &[(&str, Dim, &str)] = &[
    ("_N_per_m", Dim::Stiffness, "N/m"),
    ("_lbf_per_in", Dim::Stiffness, "lbf/in"),
    ("_per_m", Dim::PerLength, "/m"),
    ("_per_in", Dim::PerLength, "/in"),
    ("_m2", Dim::Area, "m2"),
    ("_in2", Dim::Area, "in2"),
    ("_Pa", Dim::Pressure, "Pa"),
    ("_psi", Dim::Pressure, "psi"),
    ("_N", Dim::Force, "N"),
    ("_lbf", Dim::Force, "lbf"),
    ("_m", Dim::Length, "m"),
    ("_in", Dim::Length, "in"),
    ("_rad", Dim::Angle, "rad"),
    ("_deg", Dim::Angle, "deg"),
    ("_m_per_s", Dim::Speed, "m/s"),
    ("_ft_per_s", Dim::Speed, "ft/s"),
    ("_s", Dim::Time, "s"),
];

/// The dimension of a results-table column and the unit its numbers are in,
/// from its name: an axis column (a tire-file key by dotted path) holds the
/// key's quantity in SI; an output column says its unit in its suffix
/// (`deflection_m`, `load_lbf`, `crown_angle_deg`); any other column
/// (`contact_iterations`, `cord_safety_factor_crown`) is a plain number.
pub fn column_unit(name: &str) -> (Dim, &'static str) {
    if let Some(kind) = crate::tire::key_kind(name) {
        return match kind {
            crate::tire::KeyKind::Quantity(d) => (d, d.units()[0].0),
            _ => (Dim::Dimensionless, ""),
        };
    }
    COLUMN_UNITS
        .iter()
        .find(|(suffix, _, _)| name.ends_with(suffix))
        .map_or((Dim::Dimensionless, ""), |&(_, d, u)| (d, u))
}

/// A bound on column `column` in the column's own unit: a bare number is
/// taken as written (in the column's unit, SI or `--units us`), a unit
/// string is converted to the column's unit (`"0.9 in"` on `deflection_m` is
/// 0.02286).
pub fn column_value(text: &str, column: &str) -> Result<f64, UnitError> {
    let (dim, unit) = column_unit(column);
    let si = parse(text, dim)?;
    if split(text).is_some_and(|(_, u)| u.is_empty()) {
        return Ok(si);
    }
    let factor = dim
        .units()
        .iter()
        .find(|(name, _)| *name == unit)
        .map_or(1.0, |u| u.1);
    Ok(si / factor)
}

/// The unit system of a command's outputs (`--units si|us`): `si` writes
/// every name and value as computed; `us` writes US customary units, each
/// name carrying its unit by [`output`] and [`axis`] (README "Units").
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, clap::ValueEnum)]
pub enum System {
    #[default]
    Si,
    Us,
}

impl System {
    pub fn name(self) -> &'static str {
        match self {
            System::Si => "si",
            System::Us => "us",
        }
    }

    pub fn parse(text: &str) -> Option<System> {
        match text.trim() {
            "si" => Some(System::Si),
            "us" => Some(System::Us),
            _ => None,
        }
    }
}

const IN: f64 = 0.0254;
const LBF: f64 = 4.448_221_615_260_5;

/// SI name endings and their US customary ones with the size of the US
/// unit in SI, longest first (`_N_per_m` before `_m`). One table for every
/// output: JSON keys, CSV columns, results tables.
const SUFFIXES: &[(&str, &str, f64)] = &[
    ("_N_s_per_m", "_lbf_s_per_in", LBF / IN),
    ("_N_per_m", "_lbf_per_in", LBF / IN),
    ("_m_per_s2", "_in_per_s2", IN),
    ("_m_per_s", "_in_per_s", IN),
    ("_per_m", "_per_in", 1.0 / IN),
    ("_N_m", "_lbf_in", LBF * IN),
    ("_J", "_lbf_in", LBF * IN),
    ("_m2", "_in2", IN * IN),
    ("_Pa", "_psi", LBF / (IN * IN)),
    ("_rad", "_deg", std::f64::consts::PI / 180.0),
    ("_kg", "_lbm", 0.453_592_37),
    ("_N", "_lbf", LBF),
    ("_m", "_in", IN),
];

/// How one output column (or JSON key) reads in a unit system: its name,
/// and the size in SI of its unit (1 for SI and dimensionless names).
#[derive(Clone, Debug, PartialEq)]
pub struct Column {
    pub name: String,
    pub unit_si: f64,
}

impl Column {
    /// The SI value in this column's unit.
    pub fn value(&self, si: f64) -> f64 {
        if self.unit_si == 1.0 {
            si
        } else {
            si / self.unit_si
        }
    }

    /// A value of this column back in SI.
    pub fn si(&self, v: f64) -> f64 {
        if self.unit_si == 1.0 {
            v
        } else {
            v * self.unit_si
        }
    }
}

/// An output named by its SI name (`load_N`) in `sys`: `load_lbf` and the
/// lbf in newtons for `us`; names without a unit ending stay as they are.
pub fn output(si_name: &str, sys: System) -> Column {
    let same = || Column {
        name: si_name.to_string(),
        unit_si: 1.0,
    };
    if sys == System::Si {
        return same();
    }
    SUFFIXES
        .iter()
        .find_map(|&(si, us, f)| {
            si_name
                .strip_suffix(si)
                .filter(|stem| !stem.is_empty())
                .map(|stem| Column {
                    name: format!("{stem}{us}"),
                    unit_si: f,
                })
        })
        .unwrap_or_else(same)
}

/// The unit system a table's column names are in: `si` if a name has an
/// SI unit ending (`load_N`), else `us` if one has a US one (`load_lbf`);
/// None for a table without units in its names.
pub fn system_of(columns: &[String]) -> Option<System> {
    if columns.iter().any(|c| output(c, System::Us).name != *c) {
        return Some(System::Si);
    }
    let us = |c: &String| {
        SUFFIXES
            .iter()
            .any(|s| c.strip_suffix(s.1).is_some_and(|b| !b.is_empty()))
    };
    columns.iter().any(us).then_some(System::Us)
}

/// An SI output name and value to the name and value of `sys`.
pub fn convert(si_name: &str, si: f64, sys: System) -> (String, f64) {
    let c = output(si_name, sys);
    let v = c.value(si);
    (c.name, v)
}

/// The US customary unit of a dimension: its name ending and unit string.
fn us_unit(d: Dim) -> (&'static str, &'static str) {
    match d {
        Dim::Length => ("_in", "in"),
        Dim::Pressure => ("_psi", "psi"),
        Dim::Angle => ("_deg", "deg"),
        Dim::Force => ("_lbf", "lbf"),
        Dim::PerLength => ("_per_in", "/in"),
        Dim::Speed => ("_in_per_s", "in/s"),
        Dim::Mass => ("_lbm", "lbm"),
        Dim::Time => ("_s", "s"),
        Dim::Stiffness => ("_lbf_per_in", "lbf/in"),
        Dim::Area => ("_in2", "in2"),
        Dim::Damping => ("_lbf_s_per_in", "lbf*s/in"),
        Dim::Dimensionless => ("", ""),
    }
}

/// An axis column (a tire key by dotted path, SI in `si`) in `sys`: for
/// `us` the unit is appended (`plies.crown_angle_deg`); `dim` is None for
/// keys that are not quantities (counts, switches).
pub fn axis(path: &str, dim: Option<Dim>, sys: System) -> Column {
    match (sys, dim) {
        (System::Us, Some(d)) if d != Dim::Dimensionless => {
            let (ending, unit) = us_unit(d);
            let f = d.units().iter().find(|u| u.0 == unit).map_or(1.0, |u| u.1);
            Column {
                name: format!("{path}{ending}"),
                unit_si: f,
            }
        }
        _ => Column {
            name: path.to_string(),
            unit_si: 1.0,
        },
    }
}

/// The unit a person reads a quantity in: US customary for `us`; for `si`
/// the SI unit, except angles in degrees in both.
pub fn shown_unit(d: Dim, sys: System) -> &'static str {
    match (sys, d) {
        (_, Dim::Angle) => "deg",
        (System::Us, d) => us_unit(d).1,
        (System::Si, d) => d.units()[0].0,
    }
}

/// Every key of a JSON report renamed and its numbers converted by
/// [`output`] (nested objects and arrays included); unchanged for `si`.
pub fn json(v: serde_json::Value, sys: System) -> serde_json::Value {
    use serde_json::Value;
    fn scale(v: Value, c: &Column) -> Value {
        match v {
            Value::Number(n) => n
                .as_f64()
                .map_or(Value::Number(n), |x| Value::from(c.value(x))),
            Value::Array(a) => Value::Array(a.into_iter().map(|x| scale(x, c)).collect()),
            other => other,
        }
    }
    if sys == System::Si {
        return v;
    }
    match v {
        Value::Object(m) => Value::Object(
            m.into_iter()
                .map(|(k, x)| {
                    let c = output(&k, sys);
                    let x = if c.unit_si == 1.0 {
                        json(x, sys)
                    } else {
                        scale(x, &c)
                    };
                    (c.name, x)
                })
                .collect(),
        ),
        Value::Array(a) => Value::Array(a.into_iter().map(|x| json(x, sys)).collect()),
        other => other,
    }
}

/// A float as written to a CSV file: the fewest significant digits that
/// parse back to the same bits (Rust's `{}` and `{:e}` are both shortest
/// round-trip), in positional form for 1e-4 <= |v| < 1e16 and zero (`0.1`,
/// `32`, `100000`) and in exponent form outside (`1e-20`, `2.5e16`), as
/// Python's `repr` writes floats, never `0.00000000000000000001`.
pub fn shortest(v: f64) -> String {
    let a = v.abs();
    if a == 0.0 || (1e-4..1e16).contains(&a) || !v.is_finite() {
        format!("{v}")
    } else {
        format!("{v:e}")
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn reads_the_documented_examples() {
        let close = |a: f64, b: f64| (a - b).abs() <= 1e-12 * b.abs().max(1.0);
        assert!(close(
            parse("20 psi", Dim::Pressure).unwrap(),
            137_895.145_863_367
        ));
        assert!(close(parse("13.6 in", Dim::Length).unwrap(), 0.345_44));
        assert!(close(
            parse("36 deg", Dim::Angle).unwrap(),
            0.628_318_530_717_958_6
        ));
        assert!(close(parse("1.0 mm", Dim::Length).unwrap(), 1e-3));
        assert!(close(
            parse("23 /in", Dim::PerLength).unwrap(),
            905.511_811_023_622
        ));
        assert!(close(parse("3.4 GPa", Dim::Pressure).unwrap(), 3.4e9));
        assert!(close(
            parse("1000 lbf", Dim::Force).unwrap(),
            4_448.221_615_260_5
        ));
        assert!(close(parse("1e-3", Dim::Length).unwrap(), 1e-3));
        assert!(close(parse("2in", Dim::Length).unwrap(), 0.0508));
    }

    #[test]
    fn rejects_wrong_or_garbled_units() {
        assert!(parse("3.4 GPz", Dim::Pressure).is_err());
        assert!(parse("20 in", Dim::Pressure).is_err());
        assert!(parse("psi", Dim::Pressure).is_err());
        assert!(parse("", Dim::Length).is_err());
        assert!(parse("inf m", Dim::Length).is_err());
        let msg = parse("3.4 GPz", Dim::Pressure).unwrap_err().to_string();
        assert!(msg.contains("\"3.4 GPz\" is not a pressure"), "{msg}");
    }

    #[test]
    fn units_ignore_case_unless_case_tells_units_apart() {
        let psi = parse("20 psi", Dim::Pressure).unwrap();
        assert_eq!(parse("20 PSI", Dim::Pressure), Ok(psi));
        assert_eq!(parse("20 Psi", Dim::Pressure), Ok(psi));
        assert_eq!(unit_of("20 PSI", Dim::Pressure), Some("psi"));
        assert_eq!(parse("2 MPA", Dim::Pressure), Ok(2e6));
        assert_eq!(parse("2 KPA", Dim::Pressure), Ok(2e3));
        assert_eq!(parse("1000 LBF", Dim::Force), parse("1000 lbf", Dim::Force));
        assert_eq!(parse("60 MPH", Dim::Speed), parse("60 mph", Dim::Speed));
        // milli and mega: never guessed
        for (t, d) in [
            ("2 mpa", Dim::Pressure),
            ("2 mPa", Dim::Pressure),
            ("5 MM", Dim::Length),
            ("5 Mm", Dim::Length),
            ("1 MS", Dim::Time),
        ] {
            let e = parse(t, d).unwrap_err().to_string();
            assert!(e.contains("differ by case alone"), "{t}: {e}");
        }
        // no two listed units of one dimension differ by case alone
        for d in [
            Dim::Length,
            Dim::Pressure,
            Dim::Angle,
            Dim::Force,
            Dim::PerLength,
            Dim::Speed,
            Dim::Mass,
            Dim::Time,
            Dim::Stiffness,
            Dim::Damping,
            Dim::Area,
        ] {
            for (i, a) in d.units().iter().enumerate() {
                for b in &d.units()[i + 1..] {
                    assert!(!a.0.eq_ignore_ascii_case(b.0), "{} and {}", a.0, b.0);
                }
            }
        }
        let e = parse("inf in", Dim::Length).unwrap_err().to_string();
        assert_eq!(e, "\"inf in\" is not a finite number");
    }

    #[test]
    fn a_column_name_gives_its_dimension_and_unit() {
        for (name, dim, unit) in [
            ("deflection_m", Dim::Length, "m"),
            ("deflection_in", Dim::Length, "in"),
            ("load_N", Dim::Force, "N"),
            ("load_lbf", Dim::Force, "lbf"),
            ("vertical_stiffness_N_per_m", Dim::Stiffness, "N/m"),
            ("vertical_stiffness_lbf_per_in", Dim::Stiffness, "lbf/in"),
            ("crown_N_s_N_per_m", Dim::Stiffness, "N/m"),
            ("contact_area_m2", Dim::Area, "m2"),
            ("contact_area_in2", Dim::Area, "in2"),
            ("max_contact_pressure_Pa", Dim::Pressure, "Pa"),
            ("max_contact_pressure_psi", Dim::Pressure, "psi"),
            ("max_cord_tension_theta_rad", Dim::Angle, "rad"),
            ("crown_angle_deg", Dim::Angle, "deg"),
            ("obstacle_response_duration_s", Dim::Time, "s"),
            ("speed_m_per_s", Dim::Speed, "m/s"),
            ("plies.end_count_per_in", Dim::PerLength, "/in"),
            ("max_cord_tension_s_m", Dim::Length, "m"),
            // axis columns: the tire key's quantity, in SI
            ("plies.crown_angle", Dim::Angle, "rad"),
            ("inflation.pressure", Dim::Pressure, "Pa"),
            ("plies.end_count", Dim::PerLength, "/m"),
            ("model.tread_cells_s", Dim::Dimensionless, ""),
            ("plies.count", Dim::Dimensionless, ""),
            ("contact_iterations", Dim::Dimensionless, ""),
            ("cord_safety_factor_crown", Dim::Dimensionless, ""),
        ] {
            assert_eq!(column_unit(name), (dim, unit), "{name}");
        }
    }

    #[test]
    fn bounds_convert_to_the_column_unit_and_bare_numbers_stay() {
        let close = |a: f64, b: f64| (a - b).abs() <= 1e-12 * b.abs().max(1.0);
        assert!(close(
            column_value("0.9 in", "deflection_m").unwrap(),
            0.02286
        ));
        assert_eq!(column_value("0.0229", "deflection_m").unwrap(), 0.0229);
        assert!(close(
            column_value("22.86 mm", "deflection_in").unwrap(),
            0.9
        ));
        assert_eq!(column_value("0.9", "deflection_in").unwrap(), 0.9);
        assert!(close(
            column_value("450 lbf", "load_N").unwrap(),
            2_001.699_726_867_225
        ));
        assert!(close(
            column_value("2001.7 N", "load_lbf").unwrap(),
            450.0 * 2001.7 / 2_001.699_726_867_225
        ));
        assert!(close(
            column_value("1 in2", "contact_area_m2").unwrap(),
            6.4516e-4
        ));
        assert!(close(
            column_value("20 psi", "inflation.pressure").unwrap(),
            137_895.145_863_367
        ));
        assert!(close(
            column_value("36 deg", "plies.crown_angle").unwrap(),
            0.628_318_530_717_958_6
        ));
        assert!(close(
            column_value("1 lbf/in", "vertical_stiffness_N_per_m").unwrap(),
            175.126_835_246_476_4
        ));
        assert_eq!(column_value("3", "contact_iterations").unwrap(), 3.0);
        let e = column_value("0.9 psi", "deflection_m")
            .unwrap_err()
            .to_string();
        assert!(e.contains("\"0.9 psi\" is not a length"), "{e}");
        let e = column_value("2 in", "cord_safety_factor_crown")
            .unwrap_err()
            .to_string();
        assert!(e.contains("is not a plain number"), "{e}");
    }

    #[test]
    fn us_names_follow_the_fixed_scheme() {
        let us = |n: &str| output(n, System::Us).name;
        for (si, want) in [
            ("load_N", "load_lbf"),
            ("deflection_m", "deflection_in"),
            ("max_contact_pressure_Pa", "max_contact_pressure_psi"),
            (
                "vertical_stiffness_N_per_m",
                "vertical_stiffness_lbf_per_in",
            ),
            ("crown_N_s_N_per_m", "crown_N_s_lbf_per_in"),
            ("contact_area_m2", "contact_area_in2"),
            ("max_cord_tension_theta_rad", "max_cord_tension_theta_deg"),
            ("twist_N_m", "twist_lbf_in"),
            (
                "obstacle_response_duration_s",
                "obstacle_response_duration_s",
            ),
            ("load_over_pressure_area", "load_over_pressure_area"),
            ("max_cord_tension_ply", "max_cord_tension_ply"),
            ("B_V_N_s_per_m", "B_V_lbf_s_per_in"),
        ] {
            assert_eq!(us(si), want);
            assert_eq!(output(si, System::Si).name, si);
        }
        let (n, v) = convert("load_N", 4448.2216152605, System::Us);
        assert_eq!(n, "load_lbf");
        assert!((v - 1000.0).abs() < 1e-12 * 1000.0, "{v}");
        let (_, p) = convert(
            "pressure_Pa",
            parse("20 psi", Dim::Pressure).unwrap(),
            System::Us,
        );
        assert!((p - 20.0).abs() < 1e-12 * 20.0, "{p}");
        let a = axis("plies.crown_angle", Some(Dim::Angle), System::Us);
        assert_eq!(a.name, "plies.crown_angle_deg");
        let r = parse("36 deg", Dim::Angle).unwrap();
        assert!((a.value(r) - 36.0).abs() < 1e-12 * 36.0);
        assert_eq!(
            axis("inflation.pressure", Some(Dim::Pressure), System::Us).name,
            "inflation.pressure_psi"
        );
        assert_eq!(axis("plies.count", None, System::Us).name, "plies.count");
        assert_eq!(
            axis("plies.crown_angle", Some(Dim::Angle), System::Si).name,
            "plies.crown_angle"
        );
    }

    #[test]
    fn json_keys_and_numbers_convert_at_every_depth() {
        let v = serde_json::json!({
            "tire": "x", "load_N": 4.4482216152605, "meridional_terms": 16,
            "profile": [{"rho_m": 0.0254, "N_s_N_per_m": 175.126835}],
            "angles_rad": [std::f64::consts::PI],
        });
        let u = json(v.clone(), System::Us);
        assert_eq!(json(v, System::Si)["load_N"], 4.4482216152605);
        assert!((u["load_lbf"].as_f64().unwrap() - 1.0).abs() < 1e-15);
        assert_eq!(u["meridional_terms"], 16);
        assert_eq!(u["tire"], "x");
        assert!((u["profile"][0]["rho_in"].as_f64().unwrap() - 1.0).abs() < 1e-15);
        assert!((u["profile"][0]["N_s_lbf_per_in"].as_f64().unwrap() - 1.0).abs() < 1e-6);
        assert!((u["angles_deg"][0].as_f64().unwrap() - 180.0).abs() < 1e-12);
        assert!(u.get("load_N").is_none());
    }

    #[test]
    fn floats_are_written_shortest_and_read_back_bit_for_bit() {
        use rand::{RngExt, SeedableRng};
        for (v, want) in [
            (0.1, "0.1"),
            (2.0, "2"),
            (1e-20, "1e-20"),
            (0.0254, "0.0254"),
            (1e21, "1e21"),
            (-0.5, "-0.5"),
            (123456.0, "123456"),
            (100000.0, "100000"),
            (0.00012, "0.00012"),
            (1.2e-5, "1.2e-5"),
            (-2.5e16, "-2.5e16"),
            (0.0, "0"),
            (f64::NAN, "NaN"),
            (f64::INFINITY, "inf"),
        ] {
            assert_eq!(shortest(v), want);
        }
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(7);
        for _ in 0..20_000 {
            // random bits: every exponent and mantissa, finite only
            let v = f64::from_bits(rng.random::<u64>());
            if !v.is_finite() {
                continue;
            }
            let s = shortest(v);
            assert_eq!(s.parse::<f64>().unwrap().to_bits(), v.to_bits(), "{s}");
            // never a run of zeros that the other form would not need
            assert!(s.len() <= 24, "{s}");
            // no fewer significant digits read back the same value
            let digits = s
                .split(['e', 'E'])
                .next()
                .unwrap()
                .chars()
                .filter(char::is_ascii_digit)
                .collect::<String>();
            let sig = digits
                .trim_start_matches('0')
                .trim_end_matches('0')
                .len()
                .max(1);
            if sig > 1 {
                let fewer = format!("{:.*e}", sig - 2, v);
                assert_ne!(
                    fewer.parse::<f64>().unwrap().to_bits(),
                    v.to_bits(),
                    "{s} vs {fewer}"
                );
            }
        }
    }
}
