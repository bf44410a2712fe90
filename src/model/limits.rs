//! Plausibility ranges of every input (README "Tire file").
//!
//! A value outside its range is an error that names the key or flag, shows
//! the value in the unit the user wrote and the range in that unit, and is
//! raised before any solve. The ranges are wide on purpose: they separate a
//! tire from a typo (a 1e30 psi pressure, a 1e-300 Pa cord), not a good design
//! from a bad one. Three tables, one per kind of input, so each owner edits
//! only its own: tire-file keys, command flags and sweep-level keys, model B.

use crate::model::units::{Dim, IN, LBF, to_unit, unit_of};
use std::f64::consts::PI;

/// The most designs a sweep may have: results.csv and the list of ids to do
/// stay in memory and on disk within reason (10^8 rows is tens of GB of CSV).
pub(crate) const MAX_DESIGNS: usize = 100_000_000;

/// The closed range `[min, max]` of one input, in SI, with the unit used to
/// show it when the user gave a bare (SI) number.
#[derive(Clone, Copy, Debug)]
pub struct Limit {
    /// Key path (`inflation.pressure`) or flag (`--steps`).
    pub name: &'static str,
    pub dim: Dim,
    pub min: f64,
    pub max: f64,
    /// `min` itself is excluded (a radius must be > 0, not >= 0).
    pub min_exclusive: bool,
    /// The unit a range is shown in when the input carries none (SI).
    pub shown: &'static str,
}

const fn lim(name: &'static str, dim: Dim, min: f64, max: f64, shown: &'static str) -> Limit {
    Limit {
        name,
        dim,
        min,
        max,
        min_exclusive: false,
        shown,
    }
}

/// `min` excluded: a strictly positive quantity with an upper bound.
const fn pos(name: &'static str, dim: Dim, min: f64, max: f64, shown: &'static str) -> Limit {
    Limit {
        name,
        dim,
        min,
        max,
        min_exclusive: true,
        shown,
    }
}

/// Tire-file keys (`model/tire/read.rs`).
/// Model-key limits keep the work and memory of one design bounded: the
/// contact matrix is dense in the tread cells (`tread_cells_s` x
/// `tread_cells_theta` at most [`MAX_TREAD_CELLS`]).
pub const TIRE_KEYS: &[Limit] = &[
    // from 1 psi (below it no tire carries a load) to 290 psi (aircraft)
    lim("inflation.pressure", Dim::Pressure, PSI, 2e6, "Pa"),
    pos("carcass.crown_radius", Dim::Length, 0.05, 5.0, "m"),
    pos("carcass.bead_radius", Dim::Length, 0.02, 5.0, "m"),
    pos("carcass.bead_half_width", Dim::Length, 0.0, 2.5, "m"),
    pos("carcass.max_width_radius", Dim::Length, 0.02, 5.0, "m"),
    pos("carcass.rho", Dim::Length, 0.02, 5.0, "m"),
    lim("carcass.z", Dim::Length, 0.0, 2.5, "m"),
    lim("carcass.points", Dim::Dimensionless, 4.0, 5000.0, ""),
    lim("carcass.point_precision", Dim::Length, 0.0, 5e-3, "m"),
    lim("plies.count", Dim::Dimensionless, 2.0, 40.0, ""),
    pos(
        "plies.crown_angle",
        Dim::Angle,
        0.0,
        89.0 * PI / 180.0,
        "rad",
    ),
    lim("plies.cord_modulus", Dim::Pressure, 1e8, 1e12, "Pa"),
    lim("plies.cord_diameter", Dim::Length, 5e-5, 0.01, "m"),
    lim("plies.end_count", Dim::PerLength, 100.0, 1e5, "/m"),
    lim("plies.gauge", Dim::Length, 5e-5, 0.02, "m"),
    lim("plies.cord_poisson", Dim::Dimensionless, 0.0, 0.5, ""),
    // one cord: rayon and nylon ~100-300 N, steel cord up to a few kN
    pos("plies.breaking_strength", Dim::Force, 0.0, 1e5, "N"),
    lim("rubber.shear_modulus", Dim::Pressure, 1e4, 1e9, "Pa"),
    lim("rubber.poisson", Dim::Dimensionless, 0.0, 0.5, ""),
    pos("tread.crown_thickness", Dim::Length, 0.0, 0.2, "m"),
    pos("tread.width", Dim::Length, 0.0, 2.0, "m"),
    lim("tread.surface_radius", Dim::Length, 0.01, 100.0, "m"),
    lim("tread.modulus", Dim::Pressure, 1e5, 1e10, "Pa"),
    pos("tread.land_ratio", Dim::Dimensionless, 0.0, 1.0, ""),
    lim("model.meridional_terms", Dim::Dimensionless, 1.0, 64.0, ""),
    lim("model.harmonics", Dim::Dimensionless, 0.0, 256.0, ""),
    lim(
        "model.quadrature_points",
        Dim::Dimensionless,
        2.0,
        2048.0,
        "",
    ),
    lim("model.tread_cells_s", Dim::Dimensionless, 2.0, 64.0, ""),
    lim(
        "model.tread_cells_theta",
        Dim::Dimensionless,
        4.0,
        256.0,
        "",
    ),
];

/// Largest `model.tread_cells_s * model.tread_cells_theta`: a dense contact
/// matrix of 2048^2 doubles (32 MiB), factored in about a second.
pub(crate) const MAX_TREAD_CELLS: usize = 2048;

/// Command flags and sweep-level values (`cli/`, `study/sweep/spec.rs`).
/// Deflections: from 0.1 mm (below it the tread grid sees no contact and
/// the figures are round-off) to half the section height of the largest
/// tire (5 m crown radius); the tire's own half section height is checked
/// per design.
/// Counts bound the work a flag can ask for (`curve --steps`, `--repeat`).
pub(crate) const COMMAND_FLAGS: &[Limit] = &[
    lim("--pressure", Dim::Pressure, PSI, 2e6, "Pa"),
    lim("--deflection", Dim::Length, 1e-4, 2.5, "m"),
    lim("--load", Dim::Force, 1.0, 1e7, "N"),
    lim("--from", Dim::Length, 1e-4, 2.5, "m"),
    lim("--to", Dim::Length, 1e-4, 2.5, "m"),
    lim("--steps", Dim::Dimensionless, 2.0, 1000.0, ""),
    lim("--threads", Dim::Dimensionless, 1.0, 1024.0, ""),
    lim("--repeat", Dim::Dimensionless, 1.0, 1000.0, ""),
    lim("--shard-count", Dim::Dimensionless, 1.0, 1e6, ""),
    // bootstrap resamples of `sensitivity`: below 100 a 95 % interval rests
    // on a handful of points
    lim("--resamples", Dim::Dimensionless, 100.0, 1e5, ""),
    // report: front designs solved again for their pictures (0: none)
    lim("--pictures", Dim::Dimensionless, 0.0, 1e5, ""),
    // refine: a fraction of each objective's range
    lim("--margin", Dim::Dimensionless, 0.0, 1.0, ""),
    lim("load.deflection", Dim::Length, 1e-4, 2.5, "m"),
    lim("load.load", Dim::Force, 1.0, 1e7, "N"),
    lim(
        "sampling.samples",
        Dim::Dimensionless,
        1.0,
        MAX_DESIGNS as f64,
        "",
    ),
];

/// Model B keys and flags (`solvers/obstacle/`), by their sweep key
/// (`obstacle.speed`); the `obstacle` command's flags (`--speed`) and its
/// carriage file (`carriage.mass`) use the same ranges.
pub(crate) const OBSTACLE: &[Limit] = &[
    pos("obstacle.load", Dim::Force, 0.0, 1e6, "N"),
    // a slower tow takes longer than any traversal we bound; faster than
    // 50 m/s is beyond a towed, non-rotating active region
    lim("obstacle.speed", Dim::Speed, 0.01, 50.0, "m/s"),
    lim("obstacle.segments", Dim::Dimensionless, 1.0, 1000.0, ""),
    pos(
        "obstacle.active_angle",
        Dim::Angle,
        0.0,
        85.0 * PI_180,
        "deg",
    ),
    pos("obstacle.time_step", Dim::Time, 0.0, 0.01, "s"),
    pos(
        "obstacle.calibration_deflection",
        Dim::Length,
        0.0,
        0.5,
        "m",
    ),
    pos("obstacle.calibration_load", Dim::Force, 0.0, 1e6, "N"),
    // obstacle heights (a half-round's radius) and lengths
    pos("obstacle.height", Dim::Length, 0.0, 1.0, "m"),
    lim("obstacle.length", Dim::Length, 1e-3, 20.0, "m"),
    lim("obstacle.mass", Dim::Mass, 1.0, 1e5, "kg"),
    lim("obstacle.vertical_damping", Dim::Damping, 0.0, 1e6, "N*s/m"),
    lim(
        "obstacle.horizontal_damping",
        Dim::Damping,
        0.0,
        1e6,
        "N*s/m",
    ),
    lim(
        "obstacle.horizontal_stiffness",
        Dim::Stiffness,
        0.0,
        1e8,
        "N/m",
    ),
    lim("obstacle.segment_damping", Dim::Damping, 0.0, 1e6, "N*s/m"),
];

const PI_180: f64 = std::f64::consts::PI / 180.0;
/// One psi in Pa: the least plausible inflation pressure.
const PSI: f64 = LBF / (IN * IN);

/// The limit of a key or flag, from any table.
pub fn find(name: &str) -> Option<&'static Limit> {
    TIRE_KEYS
        .iter()
        .chain(COMMAND_FLAGS)
        .chain(OBSTACLE)
        .find(|l| l.name == name)
}

/// A value outside its plausible range.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub struct RangeError {
    /// The key or flag as the user knows it.
    pub label: String,
    /// The value as written.
    pub value: String,
    /// `[min, max]` in the user's unit.
    pub range: String,
    /// For a bare number (read as SI) that would be plausible in a unit an
    /// engineer more likely meant: the value with that unit (`"20 psi"`).
    pub meant: Option<String>,
}

impl RangeError {
    /// The message without the label (for errors that put their own).
    pub fn detail(&self) -> String {
        let mut s = format!(
            "{} is outside the plausible range {}",
            self.value, self.range
        );
        if let Some(m) = &self.meant {
            s += &format!("; a bare number is SI: did you mean \"{m}\"?");
        }
        s
    }
}

impl std::fmt::Display for RangeError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "{}: {}", self.label, self.detail())
    }
}

impl Limit {
    /// Check an SI value that the user wrote as `written` (a unit string or
    /// a bare number), reported under `label` (the key path, the flag, or an
    /// axis). NaN is always outside.
    pub fn check(&self, label: &str, si: f64, written: &str) -> Result<f64, RangeError> {
        if self.contains(si) {
            return Ok(si);
        }
        let unit = unit_of(written, self.dim).unwrap_or(self.shown);
        // five significant digits, shortest form (290.08, not 290.0754744)
        let show = |v: f64| {
            let r: f64 = format!("{:.4e}", to_unit(v, self.dim, unit))
                .parse()
                .unwrap_or(v);
            format!("{r}")
        };
        let (open, space) = (if self.min_exclusive { "(" } else { "[" }, " ");
        let meant = self.meant(written);
        let unit_text = if unit.is_empty() {
            String::new()
        } else {
            format!("{space}{unit}")
        };
        Err(RangeError {
            label: label.to_string(),
            value: written.trim().to_string(),
            range: format!("{open}{}, {}]{unit_text}", show(self.min), show(self.max)),
            meant,
        })
    }

    /// Does the SI value `si` lie in the range?
    fn contains(&self, si: f64) -> bool {
        let above_min = if self.min_exclusive {
            si > self.min
        } else {
            si >= self.min
        };
        above_min && si <= self.max
    }

    /// A bare number (no unit: read as SI) that lies in the range in one of
    /// the units an engineer most likely meant ([`Dim::likely_slips`], the
    /// first that fits): that number with the unit.
    fn meant(&self, written: &str) -> Option<String> {
        let x: f64 = written.trim().parse().ok()?;
        self.dim.likely_slips().iter().find_map(|&u| {
            let factor = self.dim.units().iter().find(|(n, _)| *n == u)?.1;
            self.contains(x * factor)
                .then(|| format!("{} {u}", written.trim()))
        })
    }
}

/// Check `si` against the limit named `name` (which must be in a table),
/// labelled by `label`.
pub fn check(name: &str, label: &str, si: f64, written: &str) -> Result<f64, RangeError> {
    let l = find(name).unwrap_or_else(|| panic!("no limit named {name}"));
    l.check(label, si, written)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_quantity_key_of_the_tire_file_has_a_range() {
        // list studies and `fit` check a key's values against its range
        for (key, kind) in crate::model::tire::KEYS {
            if let crate::model::tire::KeyKind::Quantity(d) = kind {
                let l = find(key).unwrap_or_else(|| panic!("{key} has no range"));
                assert_eq!(l.dim, *d, "{key}");
            }
        }
    }

    #[test]
    fn every_name_is_unique_and_every_range_is_ordered() {
        let all: Vec<&Limit> = TIRE_KEYS
            .iter()
            .chain(COMMAND_FLAGS)
            .chain(OBSTACLE)
            .collect();
        for (i, a) in all.iter().enumerate() {
            assert!(a.min < a.max, "{}: min {} >= max {}", a.name, a.min, a.max);
            assert!(
                all[i + 1..].iter().all(|b| b.name != a.name),
                "{} twice",
                a.name
            );
        }
    }

    #[test]
    fn message_shows_the_users_unit() {
        let e = check("--pressure", "--pressure", 1e30 * 6894.76, "1e30 psi").unwrap_err();
        assert_eq!(
            e.to_string(),
            "--pressure: 1e30 psi is outside the plausible range [1, 290.08] psi"
        );
        let e = check("carcass.crown_radius", "carcass.crown_radius", 0.0, "0").unwrap_err();
        assert_eq!(
            e.to_string(),
            "carcass.crown_radius: 0 is outside the plausible range (0.05, 5] m"
        );
        assert!(check("--pressure", "--pressure", f64::NAN, "NaN").is_err());
        assert_eq!(check("--pressure", "--pressure", 1e5, "1 bar"), Ok(1e5));
    }

    /// The common slips: a bare number is SI, and where it is implausible
    /// there but plausible in the unit an engineer most likely meant, the
    /// error says that unit. The expected SI values are the definitions
    /// (1 psi = 1 lbf/in^2 = 4.4482216152605 N / 0.0254^2 m^2), not the
    /// program's conversion.
    #[test]
    fn a_bare_number_that_is_a_unit_slip_names_the_unit_meant() {
        let psi = 4.448_221_615_260_5 / (0.0254 * 0.0254);
        let cases: &[(&str, &str, &str)] = &[
            // (key, bare number as written, what was probably meant)
            ("inflation.pressure", "20", "20 psi"),
            ("--pressure", "26", "26 psi"),
            ("carcass.crown_radius", "13.6", "13.6 in"),
            ("tread.crown_thickness", "12", "12 mm"),
            ("plies.cord_diameter", "0.7", "0.7 mm"),
            ("plies.crown_angle", "36", "36 deg"),
            ("plies.cord_modulus", "3.4", "3.4 GPa"),
            ("rubber.shear_modulus", "1.2", "1.2 MPa"),
            ("tread.modulus", "7", "7 MPa"),
            ("plies.end_count", "23", "23 /in"),
            ("obstacle.active_angle", "40", "40 deg"),
        ];
        for &(key, bare, meant) in cases {
            let x: f64 = bare.parse().unwrap();
            let e = check(key, key, x, bare).unwrap_err();
            assert_eq!(e.meant.as_deref(), Some(meant), "{key} = {bare}: {e}");
            assert!(
                e.to_string()
                    .ends_with(&format!("; a bare number is SI: did you mean \"{meant}\"?")),
                "{e}"
            );
            // and what was meant is accepted, written with its unit
            let (n, u) = meant.split_once(' ').unwrap();
            let factor = find(key)
                .unwrap()
                .dim
                .units()
                .iter()
                .find(|p| p.0 == u)
                .unwrap()
                .1;
            let si = n.parse::<f64>().unwrap() * factor;
            assert_eq!(check(key, key, si, meant), Ok(si), "{meant}");
        }
        // 1 psi is the least plausible pressure; 20 psi in SI passes as it is
        assert!(check("inflation.pressure", "p", 0.99 * psi, "0.99 psi").is_err());
        assert_eq!(
            check("inflation.pressure", "p", 20.0 * psi, "137895"),
            Ok(20.0 * psi)
        );
        // a value with a unit, or one implausible in every likely unit, gets
        // no guess
        let e = check("inflation.pressure", "p", 20.0, "20 Pa").unwrap_err();
        assert_eq!(e.meant, None);
        let e = check("carcass.crown_radius", "r", 1e6, "1000000").unwrap_err();
        assert_eq!(e.meant, None, "{e}");
    }
}
