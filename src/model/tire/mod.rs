//! The tire description: the TOML tire file (a documented contract, README
//! "Tire file"), its validation, and the embedded tires.
//!
//! Two stages, as in ripgrep's configuration: `raw` structs mirror the file
//! (serde, unknown keys rejected), then `resolve` turns them into a validated
//! [`Tire`] in SI units. Every error names the key path.

use crate::model::units::Dim;
use serde::Serialize;

/// What a tire-file key holds (for sweep axes addressed by dotted path).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum KeyKind {
    Quantity(Dim),
    Integer,
    Bool,
    Text,
}

/// Every scalar key of the tire file and what it holds.
pub(crate) const KEYS: &[(&str, KeyKind)] = &[
    ("carcass.profile", KeyKind::Text),
    ("carcass.crown_radius", KeyKind::Quantity(Dim::Length)),
    ("carcass.bead_radius", KeyKind::Quantity(Dim::Length)),
    ("carcass.bead_half_width", KeyKind::Quantity(Dim::Length)),
    ("carcass.max_width_radius", KeyKind::Quantity(Dim::Length)),
    ("carcass.point_precision", KeyKind::Quantity(Dim::Length)),
    ("plies.count", KeyKind::Integer),
    ("plies.crown_angle", KeyKind::Quantity(Dim::Angle)),
    ("plies.cord_modulus", KeyKind::Quantity(Dim::Pressure)),
    ("plies.cord_diameter", KeyKind::Quantity(Dim::Length)),
    ("plies.end_count", KeyKind::Quantity(Dim::PerLength)),
    ("plies.gauge", KeyKind::Quantity(Dim::Length)),
    ("plies.angle_law", KeyKind::Text),
    ("plies.cord_poisson", KeyKind::Quantity(Dim::Dimensionless)),
    ("plies.breaking_strength", KeyKind::Quantity(Dim::Force)),
    ("rubber.shear_modulus", KeyKind::Quantity(Dim::Pressure)),
    ("rubber.poisson", KeyKind::Quantity(Dim::Dimensionless)),
    ("tread.crown_thickness", KeyKind::Quantity(Dim::Length)),
    ("tread.width", KeyKind::Quantity(Dim::Length)),
    ("tread.surface_radius", KeyKind::Quantity(Dim::Length)),
    ("tread.modulus", KeyKind::Quantity(Dim::Pressure)),
    ("tread.land_ratio", KeyKind::Quantity(Dim::Dimensionless)),
    ("inflation.pressure", KeyKind::Quantity(Dim::Pressure)),
    ("model.meridional_terms", KeyKind::Integer),
    ("model.harmonics", KeyKind::Integer),
    ("model.quadrature_points", KeyKind::Integer),
    ("model.prestress", KeyKind::Bool),
    ("model.contact", KeyKind::Text),
    ("model.tread_cells_s", KeyKind::Integer),
    ("model.tread_cells_theta", KeyKind::Integer),
    ("model.kinematics", KeyKind::Text),
    ("model.theta_points", KeyKind::Integer),
    ("model.load_steps", KeyKind::Integer),
];

/// The kind of a dotted tire-file key, if it is one.
pub(crate) fn key_kind(path: &str) -> Option<KeyKind> {
    KEYS.iter().find(|(k, _)| *k == path).map(|k| k.1)
}

/// Why `path` is refused as a tire-file key (a sweep axis, `--set`): the
/// nearest key when it looks like a typo, then every key.
pub(crate) fn unknown_key(path: &str) -> String {
    let keys: Vec<&str> = KEYS.iter().map(|k| k.0).collect();
    let near = keys
        .iter()
        .map(|k| (strsim::levenshtein(path, k), *k))
        .filter(|&(d, _)| d <= 2)
        .min_by_key(|&(d, _)| d);
    let hint = near.map_or(String::new(), |(_, k)| format!(" (did you mean {k:?}?)"));
    format!(
        "{path:?} is not a tire-file key{hint}; keys are: {}",
        keys.join(", ")
    )
}

/// A tire file that could not be read.
#[derive(Debug, thiserror::Error)]
pub enum TireError {
    #[error("{0}")]
    Syntax(String),
    #[error("{key}: {msg}")]
    Key { key: String, msg: String },
    #[error("cannot read tire file {path}: {source}")]
    Io {
        path: String,
        source: std::io::Error,
    },
    #[error("unknown tire {0:?}: give a tire file path or one of the embedded tires ({1})")]
    Unknown(String, String),
    #[error("tire file {0} not found (it is no embedded tire either: {1})")]
    NotFound(String, String),
}

fn key_err(key: &str, msg: impl Into<String>) -> TireError {
    TireError::Key {
        key: key.to_string(),
        msg: msg.into(),
    }
}

/// Tires compiled into the binary (`tiresweep tires` lists them).
pub const EMBEDDED: &[(&str, &str)] = &[
    (
        "cooper-8.00-14",
        include_str!("../../../sweeps/tires/cooper-8.00-14.toml"),
    ),
    (
        "wes-9.00-14-2pr",
        include_str!("../../../sweeps/tires/wes-9.00-14-2pr.toml"),
    ),
];

/// The embedded tire used when none is named.
pub(crate) const DEFAULT_TIRE: &str = "cooper-8.00-14";

/// How the carcass midline is given (docs/model.md §2).
#[derive(Clone, Debug, PartialEq, Serialize)]
pub enum Profile {
    /// Netting (equilibrium) shape through the crown at `crown_radius`.
    Netting {
        crown_radius: f64,
        bead_radius: f64,
        closure: NettingClosure,
    },
    /// Midline points (rho, z) from the crown (z = 0) to the bead, each
    /// within `precision` of the true midline (0: exact, interpolated).
    Table {
        rho: Vec<f64>,
        z: Vec<f64>,
        precision: f64,
    },
}

/// The second condition that fixes a netting shape.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub enum NettingClosure {
    /// The bead point's lateral distance from the midplane; `rho_m` is shot for.
    BeadHalfWidth(f64),
    /// The radius of maximum section width `rho_m`; the bead's z follows.
    MaxWidthRadius(f64),
}

/// Cord path along the meridian (docs/model.md §3).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
pub enum AngleLaw {
    Pantograph,
    Constant,
}

/// Contact model for the loaded tire (docs/model.md §8.4-8.5).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
pub enum ContactMode {
    Seed,
    Unilateral,
}

#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Plies {
    pub count: usize,
    pub crown_angle: f64,
    pub cord_modulus: f64,
    pub cord_diameter: f64,
    /// Ends per unit width at the crown.
    pub end_count: f64,
    pub gauge: f64,
    pub angle_law: AngleLaw,
    pub cord_poisson: f64,
    /// Breaking force of one cord (optional): gives the cord safety factors.
    pub breaking_strength: Option<f64>,
}

#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Rubber {
    pub shear_modulus: f64,
    pub poisson: f64,
}

#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Tread {
    pub crown_thickness: f64,
    pub width: f64,
    pub surface_radius: f64,
    pub modulus: f64,
    pub land_ratio: f64,
}

/// Shell kinematics: the linearised model (A6) or the geometrically
/// nonlinear one (A10).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
pub enum Kinematics {
    Linear,
    Nonlinear,
}

impl Kinematics {
    pub fn name(self) -> &'static str {
        match self {
            Kinematics::Linear => "linear",
            Kinematics::Nonlinear => "nonlinear",
        }
    }
}

/// Discretisation and model switches (`[model]`).
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct ModelOptions {
    /// N: Ritz terms per displacement component (docs/model.md §5).
    pub meridional_terms: usize,
    /// K: highest circumferential harmonic.
    pub harmonics: usize,
    /// Gauss points on the half meridian (crown to bead).
    pub quadrature_points: usize,
    /// Initial-stress and second-order pressure terms (docs/model.md §6.2-6.3).
    pub prestress: bool,
    pub contact: ContactMode,
    /// Tread column cells across the half tread width (crown to shoulder).
    pub tread_cells_s: usize,
    /// Tread column cells along the half patch (theta >= 0).
    pub tread_cells_theta: usize,
    pub kinematics: Kinematics,
    /// M: theta points on the half circle of the nonlinear energy (A10).
    pub theta_points: usize,
    /// Deflection steps of the nonlinear stage 2.
    pub load_steps: usize,
}

impl ModelOptions {
    /// Converged defaults, from the study in the README ("Discretisation"):
    /// doubling N and K from here moves the load by 0.06 % and the patch
    /// length by 0.6 % on the cooper tire at 1 in.
    pub(crate) const DEFAULT_N: usize = 16;
    pub(crate) const DEFAULT_K: usize = 32;
    pub(crate) const DEFAULT_TREAD_S: usize = 8;
    pub(crate) const DEFAULT_TREAD_THETA: usize = 24;
    /// Deflection steps of the nonlinear mode (the answer does not depend
    /// on them, A10.6; a step whose Newton iteration fails is halved).
    pub(crate) const DEFAULT_LOAD_STEPS: usize = 2;

    /// Default M for K harmonics: the smallest that integrates the degree-4
    /// energy exactly (A10).
    pub(crate) fn default_theta_points(k: usize) -> usize {
        2 * k + 1
    }

    /// Default quadrature for N terms: products of two basis functions have
    /// up to 2N half-waves on the half meridian; 3N Gauss points integrate
    /// them to 6 digits (4N changes no printed figure).
    pub(crate) fn default_quadrature(n: usize) -> usize {
        (3 * n).max(48)
    }
}

/// A validated tire, SI units throughout.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Tire {
    pub name: String,
    pub profile: Profile,
    pub plies: Plies,
    pub rubber: Rubber,
    pub tread: Tread,
    pub pressure: f64,
    pub model: ModelOptions,
}

impl Tire {
    /// The canonical text of the resolved tire, which [`Tire::hash`] hashes:
    /// compact JSON (serde_json) of every field in declaration order, SI
    /// values, floats in their shortest round-trip form, enums by name.
    /// Stable across builds; a new field changes it (a tire read
    /// differently is another tire).
    pub fn canonical(&self) -> String {
        serde_json::to_string(self).expect("a tire serializes")
    }

    /// The tire hash (`tire.hash`, `summary.json` `tire_hash`): 64-bit
    /// FNV-1a of [`Tire::canonical`], 16 hex digits.
    pub fn hash(&self) -> String {
        fnv1a(self.canonical().as_bytes())
    }

    /// The hash versions before the canonical text wrote (of the tire's
    /// `Debug` text, not a stable format): still accepted in a folder's
    /// `tire.hash` so that those folders resume and merge.
    pub fn legacy_hash(&self) -> String {
        fnv1a(format!("{self:?}").as_bytes())
    }
}

/// The precision of table points when the file gives none: a drawing
/// digitised to 0.01 in is within half of that.
pub const DEFAULT_POINT_PRECISION: f64 = 0.005 * 0.0254;

mod read;

/// 64-bit FNV-1a of `bytes`, 16 hex digits.
fn fnv1a(bytes: &[u8]) -> String {
    let mut h: u64 = 0xcbf2_9ce4_8422_2325;
    for &b in bytes {
        h ^= u64::from(b);
        h = h.wrapping_mul(0x0100_0000_01b3);
    }
    format!("{h:016x}")
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_tire_hash_is_of_the_canonical_text_and_the_legacy_one_is_known() {
        let t = Tire::load(DEFAULT_TIRE).unwrap();
        // what versions before the canonical text wrote for this tire (the
        // tire.hash of their cord-angle-plies sweep): folders that hold it
        // must still be recognised
        assert_eq!(t.legacy_hash(), "7c6686958e2d93be");
        // the canonical text is JSON of the resolved values, in SI
        let v: serde_json::Value = serde_json::from_str(&t.canonical()).unwrap();
        assert_eq!(v["pressure"].as_f64(), Some(t.pressure));
        assert_eq!(
            v["plies"]["crown_angle"].as_f64(),
            Some(t.plies.crown_angle)
        );
        assert_eq!(v["model"]["kinematics"], "Linear");
        // pinned (a regression guard, not a validation): the scheme is part
        // of every sweep folder, so a change of it must be deliberate
        assert_eq!(t.hash(), "e2a8c0b3b83e31e8");
        // one ulp of one value is another tire
        let mut u = t.clone();
        u.tread.modulus = f64::from_bits(u.tread.modulus.to_bits() + 1);
        assert_ne!(u.hash(), t.hash());
        assert_eq!(Tire::load(DEFAULT_TIRE).unwrap().hash(), t.hash());
    }
}
