//! Unit strings ("20 psi", "13.6 in", "36 deg") to SI numbers.
//!
//! Inputs may be bare numbers (taken as SI) or strings of a number and a unit.
//! Each input key has one physical dimension; a unit of another dimension is an
//! error that names the key (docs/model.md, "Units").

use std::fmt;

/// The inch and the pound-force in SI, by definition (exact): every US
/// conversion of the crate is built on these two.
pub const IN: f64 = 0.0254;
pub const LBF: f64 = 4.448_221_615_260_5;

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
    pub(crate) fn noun(self) -> &'static str {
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

    /// The units an engineer most likely meant by a bare number that is
    /// implausible in SI, most likely first (a bare `20` for a pressure is
    /// 20 psi, not 20 Pa): what a range error suggests.
    pub fn likely_slips(self) -> &'static [&'static str] {
        match self {
            Dim::Length => &["in", "mm", "cm", "ft"],
            Dim::Pressure => &["psi", "kPa", "MPa", "GPa"],
            Dim::Angle => &["deg"],
            Dim::Force => &["lbf", "kN"],
            Dim::PerLength => &["/in", "/cm"],
            Dim::Speed => &["ft/s", "mph", "km/h"],
            Dim::Mass => &["lbm"],
            Dim::Time => &["ms"],
            Dim::Stiffness => &["lbf/in", "N/mm"],
            Dim::Damping => &["lbf*s/in"],
            Dim::Area => &["in2", "mm2", "cm2"],
            Dim::Dimensionless => &[],
        }
    }

    /// Accepted units and their factor to SI.
    pub fn units(self) -> &'static [(&'static str, f64)] {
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
pub(crate) fn split(text: &str) -> Option<(f64, &str)> {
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
pub(crate) fn unit_of(text: &str, dim: Dim) -> Option<&'static str> {
    let (_, unit) = split(text)?;
    if unit.is_empty() {
        return dim.units().iter().find(|u| u.0.is_empty()).map(|u| u.0);
    }
    lookup(dim, unit).map(|(name, _)| name)
}

/// Convert an SI value to a unit of its dimension (for display only).
pub(crate) fn to_unit(si: f64, dim: Dim, unit: &str) -> f64 {
    let factor = dim
        .units()
        .iter()
        .find(|(name, _)| *name == unit)
        .map(|u| u.1)
        .unwrap_or(1.0);
    si / factor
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

    /// Every customary factor against its legal definition, written out
    /// here and not taken from the table under test: the international inch
    /// and pound (1959), standard gravity (CGPM 1901), so 1 lbf = 0.45359237
    /// kg x 9.80665 m/s^2; the mile is 5280 ft, the hour 3600 s.
    #[test]
    fn customary_units_are_their_definitions() {
        let (inch, lbm, g) = (0.0254, 0.453_592_37, 9.806_65);
        let lbf = lbm * g;
        let close = |a: f64, b: f64| (a - b).abs() <= 4.0 * f64::EPSILON * b.abs();
        for (text, dim, si) in [
            ("1 in", Dim::Length, inch),
            ("1 ft", Dim::Length, 12.0 * inch),
            ("1 lbf", Dim::Force, lbf),
            ("1 lb", Dim::Force, lbf),
            ("1 psi", Dim::Pressure, lbf / (inch * inch)),
            ("1 ksi", Dim::Pressure, 1e3 * lbf / (inch * inch)),
            ("1 lbf/in", Dim::Stiffness, lbf / inch),
            ("1 ft/s", Dim::Speed, 12.0 * inch),
            ("1 mph", Dim::Speed, 5280.0 * 12.0 * inch / 3600.0),
            ("1 km/h", Dim::Speed, 1000.0 / 3600.0),
            ("1 lbm", Dim::Mass, lbm),
            ("1 in2", Dim::Area, inch * inch),
            ("1 /in", Dim::PerLength, 1.0 / inch),
            ("1 deg", Dim::Angle, std::f64::consts::PI / 180.0),
        ] {
            let got = parse(text, dim).unwrap();
            assert!(close(got, si), "{text}: {got} vs {si}");
        }
        assert!(close(LBF, lbf) && IN == inch);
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
}
