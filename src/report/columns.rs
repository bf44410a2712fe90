//! Results-table columns and their units: what a column name says of its
//! dimension (`load_N`, `deflection_in`, an axis's dotted key), the `--units
//! si|us` naming of output columns and JSON keys, and the shortest
//! round-trip writing of numbers.

use crate::model::tire;
use crate::model::units::{Dim, IN, LBF, UnitError, parse, split};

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
pub(crate) fn column_unit(name: &str) -> (Dim, &'static str) {
    if let Some(kind) = tire::key_kind(name) {
        return match kind {
            tire::KeyKind::Quantity(d) => (d, d.units()[0].0),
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
pub(crate) fn column_value(text: &str, column: &str) -> Result<f64, UnitError> {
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
    let (stem, unit) = split_unit(si_name);
    SUFFIXES
        .iter()
        .find(|s| s.0 == unit)
        .map(|&(_, us, f)| Column {
            name: format!("{stem}{us}"),
            unit_si: f,
        })
        .unwrap_or_else(same)
}

/// An SI output name as its stem and its unit ending (`load_N` -> (`load`,
/// `_N`)); a name without one is all stem.
pub fn split_unit(si_name: &str) -> (&str, &str) {
    SUFFIXES
        .iter()
        .find_map(|&(si, _, _)| {
            si_name
                .strip_suffix(si)
                .filter(|stem| !stem.is_empty())
                .map(|stem| (stem, &si_name[stem.len()..]))
        })
        .unwrap_or((si_name, ""))
}

/// The unit system a table's column names are in: `si` if a name has an
/// SI unit ending (`load_N`), else `us` if one has a US one (`load_lbf`);
/// None for a table without units in its names.
pub(crate) fn system_of(columns: &[String]) -> Option<System> {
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
pub(crate) fn shown_unit(d: Dim, sys: System) -> &'static str {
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
    use crate::model::units::*;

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
