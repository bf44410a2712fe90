//! The second stage of reading a tire file: the raw, serde-mirrored file
//! (unknown keys refused) resolved into a validated [`Tire`] in SI units,
//! every error naming its key path.

use super::*;
use crate::model::units::{self, Dim};
use serde::Deserialize;

/// A number (SI) or a string with a unit, as read from the file.
#[derive(Clone, Debug, Deserialize)]
#[serde(untagged)]
pub(super) enum Q {
    Num(f64),
    Str(String),
}

mod raw {
    use super::Q;
    use serde::Deserialize;

    #[derive(Deserialize)]
    #[serde(deny_unknown_fields)]
    pub struct Tire {
        pub name: String,
        pub carcass: Carcass,
        pub plies: Plies,
        pub rubber: Rubber,
        pub tread: Tread,
        pub inflation: Inflation,
        #[serde(default)]
        pub model: Model,
    }

    #[derive(Deserialize)]
    #[serde(deny_unknown_fields)]
    pub struct Carcass {
        pub profile: String,
        pub crown_radius: Option<Q>,
        pub bead_radius: Option<Q>,
        pub bead_half_width: Option<Q>,
        pub max_width_radius: Option<Q>,
        pub rho: Option<Vec<Q>>,
        pub z: Option<Vec<Q>>,
        pub point_precision: Option<Q>,
    }

    #[derive(Deserialize)]
    #[serde(deny_unknown_fields)]
    pub struct Plies {
        pub count: i64,
        pub crown_angle: Q,
        pub cord_modulus: Q,
        pub cord_diameter: Q,
        pub end_count: Q,
        pub gauge: Q,
        pub angle_law: Option<String>,
        pub cord_poisson: Option<Q>,
        pub breaking_strength: Option<Q>,
    }

    #[derive(Deserialize)]
    #[serde(deny_unknown_fields)]
    pub struct Rubber {
        pub shear_modulus: Q,
        pub poisson: Option<Q>,
    }

    #[derive(Deserialize)]
    #[serde(deny_unknown_fields)]
    pub struct Tread {
        pub crown_thickness: Q,
        pub width: Q,
        pub surface_radius: Q,
        pub modulus: Q,
        pub land_ratio: Q,
    }

    #[derive(Deserialize)]
    #[serde(deny_unknown_fields)]
    pub struct Inflation {
        pub pressure: Q,
    }

    #[derive(Deserialize, Default)]
    #[serde(deny_unknown_fields)]
    pub struct Model {
        pub meridional_terms: Option<i64>,
        pub harmonics: Option<i64>,
        pub quadrature_points: Option<i64>,
        pub prestress: Option<bool>,
        pub contact: Option<String>,
        pub tread_cells_s: Option<i64>,
        pub tread_cells_theta: Option<i64>,
        pub kinematics: Option<String>,
        pub theta_points: Option<i64>,
        pub load_steps: Option<i64>,
    }
}

/// Read one quantity of dimension `dim` at `key`.
fn quantity(q: &Q, key: &str, dim: Dim) -> Result<f64, TireError> {
    match q {
        Q::Num(v) if v.is_finite() => Ok(*v),
        Q::Num(v) => Err(key_err(key, format!("{v} is not a finite number"))),
        Q::Str(s) => units::parse(s, dim).map_err(|e| key_err(key, e.to_string())),
    }
}

fn positive(q: &Q, key: &str, dim: Dim) -> Result<f64, TireError> {
    let v = quantity(q, key, dim)?;
    if v > 0.0 {
        Ok(v)
    } else {
        Err(key_err(key, format!("must be positive, got {v}")))
    }
}

/// The value as the user wrote it (for range messages in the user's unit).
fn written(q: &Q) -> String {
    match q {
        Q::Num(v) => format!("{v}"),
        Q::Str(s) => s.clone(),
    }
}

/// The resolution of a length as written, in metres: a unit of its last
/// digit (`"13.60 in"`: 0.01 in; `0.3454`: 1e-4 m; `3.4544e-1`: 1e-5 m);
/// none for a zero, which says nothing of the digits kept.
fn resolution(q: &Q) -> Option<f64> {
    // the number's text and the size in metres of one of its units
    let (number, unit) = match q {
        Q::Num(v) => (format!("{v:e}"), 1.0),
        Q::Str(s) => {
            let t = s.trim();
            let end = t
                .find(|c: char| !(c.is_ascii_digit() || "+-.eE".contains(c)))
                .unwrap_or(t.len());
            let n = &t[..end];
            let x: f64 = n.parse().ok()?;
            let si = units::parse(t, Dim::Length).ok()?;
            (n.to_string(), si / x)
        }
    };
    let (mantissa, exp) = match number.split_once(['e', 'E']) {
        Some((m, e)) => (m, e.parse::<i32>().ok()?),
        None => (number.as_str(), 0),
    };
    if mantissa
        .trim_start_matches(['+', '-'])
        .chars()
        .all(|c| c == '0' || c == '.')
    {
        return None;
    }
    let decimals = mantissa.split_once('.').map_or(0, |(_, d)| d.len()) as i32;
    Some(10f64.powi(exp - decimals) * unit.abs())
}

/// The point precision of a table that states none: half a unit of the
/// last digit of its most finely written point (a drawing digitised to
/// 0.01 in: 0.005 in), so that points rounded to that digit are smoothed
/// and exact ones (17 significant digits) are interpolated: below 1 nm,
/// far under any tire's tolerance, the table is taken as exact. At most
/// the precision's plausible range (whole inches would be 0.5 in).
fn written_precision<'q>(points: impl Iterator<Item = &'q Q>) -> f64 {
    let finest = points.filter_map(resolution).fold(f64::INFINITY, f64::min);
    let p = 0.5 * finest;
    if !p.is_finite() {
        DEFAULT_POINT_PRECISION
    } else if p < 1e-9 {
        0.0
    } else {
        let most = crate::model::limits::find("carcass.point_precision").map_or(p, |l| l.max);
        p.min(most)
    }
}

/// Check an SI value against the plausible range `name` of
/// [`crate::model::limits::TIRE_KEYS`], reported under `key`.
fn in_range(name: &str, key: &str, v: f64, written: &str) -> Result<f64, TireError> {
    crate::model::limits::check(name, key, v, written).map_err(|e| key_err(key, e.detail()))
}

/// A positive quantity within its plausible range (named by its key).
fn ranged(q: &Q, key: &str, dim: Dim) -> Result<f64, TireError> {
    let v = positive(q, key, dim)?;
    in_range(key, key, v, &written(q))
}

fn required<'a>(q: &'a Option<Q>, key: &str, why: &str) -> Result<&'a Q, TireError> {
    q.as_ref()
        .ok_or_else(|| key_err(key, format!("missing: {why}")))
}

/// An integer key: at least `min` (which may depend on other keys), then
/// within its plausible range.
fn count(v: Option<i64>, key: &str, default: usize, min: i64) -> Result<usize, TireError> {
    match v {
        None => Ok(default),
        Some(n) if n >= min => {
            in_range(key, key, n as f64, &n.to_string())?;
            Ok(n as usize)
        }
        Some(n) => Err(key_err(
            key,
            format!("must be an integer >= {min}, got {n}"),
        )),
    }
}

/// An integer key of the nonlinear mode in [min, max] (kept out of the
/// limits table, whose tire-key array another part of the project owns).
fn bounded_count(
    v: Option<i64>,
    key: &str,
    default: usize,
    min: i64,
    max: i64,
) -> Result<usize, TireError> {
    match v {
        None => Ok(default),
        Some(n) if (min..=max).contains(&n) => Ok(n as usize),
        Some(n) => Err(key_err(
            key,
            format!("must be an integer in [{min}, {max}], got {n}"),
        )),
    }
}

impl Tire {
    /// Parse a tire file's text; syntax and unknown-key errors carry the line.
    pub fn from_toml_str(text: &str) -> Result<Tire, TireError> {
        let raw: raw::Tire = toml::from_str(text).map_err(|e| syntax_error(text, &e))?;
        Self::resolve(raw)
    }
    /// Build from an already parsed TOML table (used by sweeps to apply axis
    /// values by dotted key path).
    pub fn from_table(table: toml::Table) -> Result<Tire, TireError> {
        let raw: raw::Tire = table
            .try_into()
            .map_err(|e: toml::de::Error| TireError::Syntax(e.to_string()))?;
        Self::resolve(raw)
    }
    /// The TOML text of an embedded tire or the contents of a tire file.
    /// The text of the embedded tire `name`, if it is one.
    pub fn embedded_text(name: &str) -> Option<&'static str> {
        EMBEDDED.iter().find(|(n, _)| *n == name).map(|e| e.1)
    }

    pub fn source_text(name_or_path: &str) -> Result<String, TireError> {
        if let Some(text) = Self::embedded_text(name_or_path) {
            return Ok(text.to_string());
        }
        let path = std::path::Path::new(name_or_path);
        if path.exists() {
            return std::fs::read_to_string(path).map_err(|source| TireError::Io {
                path: name_or_path.to_string(),
                source,
            });
        }
        let names: Vec<&str> = EMBEDDED.iter().map(|e| e.0).collect();
        // a name that reads as a path is a file the user expected to exist
        if name_or_path.contains(['/', '\\']) || name_or_path.ends_with(".toml") {
            return Err(TireError::NotFound(
                name_or_path.to_string(),
                names.join(", "),
            ));
        }
        Err(TireError::Unknown(
            name_or_path.to_string(),
            names.join(", "),
        ))
    }

    /// An embedded tire by name, or a tire file by path.
    pub fn load(name_or_path: &str) -> Result<Tire, TireError> {
        let text = Self::source_text(name_or_path)?;
        Self::from_toml_str(&text).map_err(|e| match e {
            TireError::Syntax(m) => TireError::Syntax(format!("{name_or_path}: {m}")),
            other => other,
        })
    }

    pub(super) fn resolve(r: raw::Tire) -> Result<Tire, TireError> {
        let profile = resolve_profile(&r.carcass)?;
        let plies = resolve_plies(&r.plies)?;
        let rubber = resolve_rubber(&r.rubber)?;
        let tread = resolve_tread(&r.tread)?;
        let pressure = ranged(&r.inflation.pressure, "inflation.pressure", Dim::Pressure)?;
        let model = resolve_model(&r.model)?;
        Ok(Tire {
            name: r.name,
            profile,
            plies,
            rubber,
            tread,
            pressure,
            model,
        })
    }
}

/// `[plies]`: an even count of plies, the crown angle, the cords.
fn resolve_plies(p: &raw::Plies) -> Result<Plies, TireError> {
    in_range(
        "plies.count",
        "plies.count",
        p.count as f64,
        &p.count.to_string(),
    )?;
    if p.count < 2 || p.count % 2 != 0 {
        return Err(key_err(
            "plies.count",
            format!(
                "must be an even number >= 2 (bias plies come in +/- pairs), got {}",
                p.count
            ),
        ));
    }
    let crown_angle = ranged(&p.crown_angle, "plies.crown_angle", Dim::Angle)?;
    if crown_angle >= std::f64::consts::FRAC_PI_2 {
        return Err(key_err(
            "plies.crown_angle",
            "must lie between 0 and 90 deg (measured from the circumferential direction)",
        ));
    }
    let angle_law = match p.angle_law.as_deref() {
        None | Some("pantograph") => AngleLaw::Pantograph,
        Some("constant") => AngleLaw::Constant,
        Some(other) => {
            return Err(key_err(
                "plies.angle_law",
                format!("{other:?} is not one of \"pantograph\", \"constant\""),
            ));
        }
    };
    let cord_poisson = match &p.cord_poisson {
        None => 0.3,
        Some(q) => poisson(q, "plies.cord_poisson")?,
    };
    let plies = Plies {
        count: p.count as usize,
        crown_angle,
        cord_modulus: ranged(&p.cord_modulus, "plies.cord_modulus", Dim::Pressure)?,
        cord_diameter: ranged(&p.cord_diameter, "plies.cord_diameter", Dim::Length)?,
        end_count: ranged(&p.end_count, "plies.end_count", Dim::PerLength)?,
        gauge: ranged(&p.gauge, "plies.gauge", Dim::Length)?,
        angle_law,
        cord_poisson,
        breaking_strength: p
            .breaking_strength
            .as_ref()
            .map(|q| ranged(q, "plies.breaking_strength", Dim::Force))
            .transpose()?,
    };
    Ok(plies)
}

/// `[rubber]`.
fn resolve_rubber(r: &raw::Rubber) -> Result<Rubber, TireError> {
    Ok(Rubber {
        shear_modulus: ranged(&r.shear_modulus, "rubber.shear_modulus", Dim::Pressure)?,
        poisson: match &r.poisson {
            None => 0.5,
            Some(q) => poisson(q, "rubber.poisson")?,
        },
    })
}

/// `[tread]`.
fn resolve_tread(t: &raw::Tread) -> Result<Tread, TireError> {
    let land_ratio = positive(&t.land_ratio, "tread.land_ratio", Dim::Dimensionless)?;
    if land_ratio > 1.0 {
        return Err(key_err(
            "tread.land_ratio",
            format!("is the land-to-total area ratio, at most 1, got {land_ratio}"),
        ));
    }
    in_range(
        "tread.land_ratio",
        "tread.land_ratio",
        land_ratio,
        &written(&t.land_ratio),
    )?;
    Ok(Tread {
        crown_thickness: ranged(&t.crown_thickness, "tread.crown_thickness", Dim::Length)?,
        width: ranged(&t.width, "tread.width", Dim::Length)?,
        surface_radius: ranged(&t.surface_radius, "tread.surface_radius", Dim::Length)?,
        modulus: ranged(&t.modulus, "tread.modulus", Dim::Pressure)?,
        land_ratio,
    })
}

/// `[model]`: the discretisation and the switches, checked together (the
/// nonlinear mode's exclusions, the tread cells' bound).
fn resolve_model(m: &raw::Model) -> Result<ModelOptions, TireError> {
    let n = count(
        m.meridional_terms,
        "model.meridional_terms",
        ModelOptions::DEFAULT_N,
        1,
    )?;
    let harmonics = count(m.harmonics, "model.harmonics", ModelOptions::DEFAULT_K, 0)?;
    let kinematics = match m.kinematics.as_deref() {
        None | Some("linear") => Kinematics::Linear,
        Some("nonlinear") => Kinematics::Nonlinear,
        Some(other) => {
            return Err(key_err(
                "model.kinematics",
                format!("{other:?} is not one of \"linear\", \"nonlinear\""),
            ));
        }
    };
    let model = ModelOptions {
        meridional_terms: n,
        harmonics,
        kinematics,
        theta_points: bounded_count(
            m.theta_points,
            "model.theta_points",
            ModelOptions::default_theta_points(harmonics),
            2 * harmonics as i64 + 1,
            4097,
        )?,
        load_steps: bounded_count(
            m.load_steps,
            "model.load_steps",
            ModelOptions::DEFAULT_LOAD_STEPS,
            1,
            256,
        )?,
        quadrature_points: count(
            m.quadrature_points,
            "model.quadrature_points",
            ModelOptions::default_quadrature(n),
            2 * n as i64,
        )?,
        prestress: m.prestress.unwrap_or(true),
        tread_cells_s: count(
            m.tread_cells_s,
            "model.tread_cells_s",
            ModelOptions::DEFAULT_TREAD_S,
            2,
        )?,
        tread_cells_theta: count(
            m.tread_cells_theta,
            "model.tread_cells_theta",
            ModelOptions::DEFAULT_TREAD_THETA,
            4,
        )?,
        contact: match m.contact.as_deref() {
            None | Some("unilateral") => ContactMode::Unilateral,
            Some("seed") => ContactMode::Seed,
            Some(other) => {
                return Err(key_err(
                    "model.contact",
                    format!("{other:?} is not one of \"unilateral\", \"seed\""),
                ));
            }
        },
    };
    if model.kinematics == Kinematics::Nonlinear {
        if model.contact == ContactMode::Seed {
            return Err(key_err(
                "model.contact",
                "\"seed\" (the seed's contact rectangle) is linear-only; with \
                 model.kinematics = \"nonlinear\" use \"unilateral\"",
            ));
        }
        if !model.prestress {
            return Err(key_err(
                "model.prestress",
                "false (the seed's purely linear model) is linear-only; the nonlinear \
                 mode always carries the pressure",
            ));
        }
    }
    let cells = model.tread_cells_s * model.tread_cells_theta;
    if cells > crate::model::limits::MAX_TREAD_CELLS {
        return Err(key_err(
            "model.tread_cells_theta",
            format!(
                "model.tread_cells_s x model.tread_cells_theta = {} x {} = {cells} tread \
                 cells, more than the {} the dense contact solve is limited to",
                model.tread_cells_s,
                model.tread_cells_theta,
                crate::model::limits::MAX_TREAD_CELLS
            ),
        ));
    }
    Ok(model)
}

/// A parse error; an unknown key gets its full path (`tread.colour`) and line
/// in front of toml's own message.
fn syntax_error(text: &str, e: &toml::de::Error) -> TireError {
    let msg = e.to_string();
    let Some(span) = e.span() else {
        return TireError::Syntax(msg);
    };
    let start = span.start.min(text.len());
    let line = text[..start].matches('\n').count() + 1;
    let line_text = text.lines().nth(line - 1).unwrap_or("").trim();
    // the section of the span: the last header at or before its line
    let section = text
        .lines()
        .take(line)
        .map(str::trim)
        .filter(|l| l.starts_with('[') && l.ends_with(']'))
        .last()
        .map(|l| l.trim_matches(|c| c == '[' || c == ']').trim().to_string());
    let path = |key: &str| match &section {
        Some(sec) => format!("{sec}.{key}"),
        None => key.to_string(),
    };
    let m = e.message();
    let named = if m.starts_with("unknown field") && line_text.starts_with('[') {
        // the span is a section header: the section is unknown
        let key = text[span.clone()].trim().trim_matches('"');
        let mut s = format!("[{key}]: unknown section at line {line}");
        if let Some(near) = nearest_key(key, m) {
            s += &format!("; did you mean [{near}]?");
        }
        s
    } else if m.starts_with("unknown field") {
        let key = text[span.clone()].trim().trim_matches('"');
        let mut s = format!("{}: unknown key at line {line}", path(key));
        if let Some(near) = nearest_key(key, m) {
            s += &format!("; did you mean {}?", path(near));
        }
        s
    } else if let Some(key) = m
        .strip_prefix("missing field `")
        .and_then(|r| r.split('`').next())
    {
        // the span is the section that lacks the key
        format!("{}: missing (a required key) at line {line}", path(key))
    } else if let Some((key, _)) = line_text.split_once('=') {
        // a value of the wrong type: the span is the value
        let key = key.trim().trim_matches('"');
        // serde names Rust's types; a tire file has whole numbers
        let m = m.replace("expected i64", "expected a whole number");
        format!("{}: {m} at line {line}", path(key))
    } else {
        return TireError::Syntax(msg);
    };
    TireError::Syntax(format!("{named}\n{msg}"))
}

/// The expected key of serde's "unknown field `k`, expected one of `a`,
/// `b`" closest to `key`, if one is within two edits (a typo, not another
/// key).
fn nearest_key<'m>(key: &str, message: &'m str) -> Option<&'m str> {
    let (_, list) = message.split_once("expected one of ")?;
    list.split(", ")
        .map(|k| k.trim().trim_matches('`'))
        .map(|k| (strsim::levenshtein(key, k), k))
        .filter(|&(d, _)| d <= 2)
        .min_by_key(|&(d, _)| d)
        .map(|(_, k)| k)
}

fn poisson(q: &Q, key: &str) -> Result<f64, TireError> {
    let v = quantity(q, key, Dim::Dimensionless)?;
    in_range(key, key, v, &written(q))
}

/// A table profile must be one side of a carcass midline, crown to bead:
/// z = 0 at the crown, the radius falling point after point (so it cannot
/// loop back; rounding may hold it level or raise it by twice the point
/// precision near the crown), no repeated points and no zig-zag (a turn of
/// more than 90 deg between neighbouring chords longer than the rounding is
/// a mistyped point, not a carcass).
fn table_shape(rho: &[f64], z: &[f64], precision: f64) -> Result<(), TireError> {
    if z[0].abs() > 1e-9 * rho[0] {
        return Err(key_err(
            "carcass.z[0]",
            "must be 0: the table starts at the crown, on the midplane",
        ));
    }
    for i in 1..rho.len() {
        let (dr, dz) = (rho[i] - rho[i - 1], z[i] - z[i - 1]);
        if dr.hypot(dz) < 1e-9 * rho[0] {
            return Err(key_err(
                &format!("carcass.rho[{i}]"),
                format!(
                    "point {i} repeats point {} (drop one: points rounded to the same values \
                     say nothing more)",
                    i - 1
                ),
            ));
        }
        if dr > 2.0 * precision || (precision == 0.0 && dr >= 0.0) {
            return Err(key_err(
                &format!("carcass.rho[{i}]"),
                format!(
                    "{} m is above carcass.rho[{}] = {} m: the points run from the crown \
                     (the largest radius) to the bead with the radius falling (unsorted, or a loop?)",
                    rho[i],
                    i - 1,
                    rho[i - 1]
                ),
            ));
        }
    }
    if z[1] <= 0.0 {
        return Err(key_err(
            "carcass.z[1]",
            "must be above 0: the midline leaves the crown sideways",
        ));
    }
    for i in 1..rho.len() - 1 {
        let (dr, dz) = (rho[i] - rho[i - 1], z[i] - z[i - 1]);
        let (dr2, dz2) = (rho[i + 1] - rho[i], z[i + 1] - z[i]);
        let turn = (dr * dz2 - dz * dr2).atan2(dr * dr2 + dz * dz2).abs();
        let long = dr.hypot(dz).min(dr2.hypot(dz2)) > 4.0 * precision;
        if long && turn > std::f64::consts::FRAC_PI_2 {
            return Err(key_err(
                &format!("carcass.z[{i}]"),
                format!(
                    "the midline turns by {:.0} deg at point {i} (a zig-zag): the points \
                     must follow the carcass from crown to bead",
                    turn.to_degrees()
                ),
            ));
        }
    }
    kinks(rho, z, precision)
}

/// A curve digitised as line segments (a few points joined by straight
/// lines, then sampled finely) is no sample of a smooth midline: a spline
/// through it keeps every corner as a curvature spike (11 points of the
/// default midline so joined and sampled at 200 gave 24,790 N at 1 in
/// against 4,882 N). Straight runs, exact to rounding, between sharp turns
/// are refused unless the precision covers the arc each segment cuts off
/// (its sagitta, turn x run / 8), which the smoothing then absorbs.
fn kinks(rho: &[f64], z: &[f64], precision: f64) -> Result<(), TireError> {
    // a smooth midline sampled at the most points a table takes still turns
    // by 1e-4 rad a point; rounding leaves a straight run at 1e-12
    const STRAIGHT: f64 = 1e-7;
    let n = rho.len();
    let chord = |i: usize| (rho[i + 1] - rho[i]).hypot(z[i + 1] - z[i]);
    let turn = |i: usize| {
        let (dr, dz) = (rho[i] - rho[i - 1], z[i] - z[i - 1]);
        let (dr2, dz2) = (rho[i + 1] - rho[i], z[i + 1] - z[i]);
        (dr * dz2 - dz * dr2).atan2(dr * dr2 + dz * dz2).abs()
    };
    let turns: Vec<f64> = (1..n - 1).map(turn).collect();
    let straight = turns.iter().filter(|&&t| t < STRAIGHT).count();
    // a corner between two samples turns at both: one corner, its points
    // first to last
    let mut corners: Vec<(usize, usize)> = vec![];
    for i in (1..n - 1).filter(|&i| turns[i - 1] >= STRAIGHT) {
        match corners.last_mut() {
            Some(c) if c.1 + 1 == i => c.1 = i,
            _ => corners.push((i, i)),
        }
    }
    if corners.len() < 2 || 2 * straight < n - 2 {
        return Ok(());
    }
    // the arc length from point a to point b
    let run = |a: usize, b: usize| (a..b).map(chord).sum::<f64>();
    let mut sagitta: f64 = 0.0;
    for (k, &(a, b)) in corners.iter().enumerate() {
        let before = run(if k == 0 { 0 } else { corners[k - 1].1 }, a);
        let after = run(b, corners.get(k + 1).map_or(n - 1, |c| c.0));
        let angle: f64 = turns[a - 1..b].iter().sum();
        sagitta = sagitta.max(angle * 0.5 * (before + after) / 8.0);
    }
    if precision >= sagitta {
        return Ok(());
    }
    let shown: Vec<String> = corners
        .iter()
        .take(8)
        .map(|&(a, b)| {
            if a == b {
                a.to_string()
            } else {
                format!("{a}-{b}")
            }
        })
        .collect();
    let more = if corners.len() > 8 { ", ..." } else { "" };
    Err(key_err(
        "carcass.rho",
        format!(
            "the table runs straight between sharp turns at points {}{more} (a curve digitised \
             as line segments): a spline through it keeps every corner as a curvature spike. \
             Give the {} points the segments join instead (the ends and the corners); \
             carcass.point_precision = \"{:.3} in\" (the arc a segment cuts off) lets the \
             spline round the corners, but only roughly",
            shown.join(", "),
            corners.len() + 2,
            (sagitta / 0.0254 * 1000.0).ceil() / 1000.0
        ),
    ))
}

fn resolve_profile(c: &raw::Carcass) -> Result<Profile, TireError> {
    let only = |allowed: &[&str]| -> Result<(), TireError> {
        let present = [
            ("crown_radius", c.crown_radius.is_some()),
            ("bead_radius", c.bead_radius.is_some()),
            ("bead_half_width", c.bead_half_width.is_some()),
            ("max_width_radius", c.max_width_radius.is_some()),
            ("rho", c.rho.is_some()),
            ("z", c.z.is_some()),
            ("point_precision", c.point_precision.is_some()),
        ];
        for (name, there) in present {
            if there && !allowed.contains(&name) {
                return Err(key_err(
                    &format!("carcass.{name}"),
                    format!("does not apply to profile = {:?}", c.profile),
                ));
            }
        }
        Ok(())
    };
    match c.profile.as_str() {
        "netting" => {
            only(&[
                "crown_radius",
                "bead_radius",
                "bead_half_width",
                "max_width_radius",
            ])?;
            let why = "a netting profile needs crown_radius and bead_radius";
            let crown_radius = ranged(
                required(&c.crown_radius, "carcass.crown_radius", why)?,
                "carcass.crown_radius",
                Dim::Length,
            )?;
            let bead_radius = ranged(
                required(&c.bead_radius, "carcass.bead_radius", why)?,
                "carcass.bead_radius",
                Dim::Length,
            )?;
            if bead_radius >= crown_radius {
                return Err(key_err(
                    "carcass.bead_radius",
                    "must be smaller than carcass.crown_radius",
                ));
            }
            let closure = match (&c.bead_half_width, &c.max_width_radius) {
                (Some(q), None) => NettingClosure::BeadHalfWidth(ranged(
                    q,
                    "carcass.bead_half_width",
                    Dim::Length,
                )?),
                (None, Some(q)) => {
                    let rm = ranged(q, "carcass.max_width_radius", Dim::Length)?;
                    if !(bead_radius < rm && rm < crown_radius) {
                        return Err(key_err(
                            "carcass.max_width_radius",
                            "must lie between carcass.bead_radius and carcass.crown_radius",
                        ));
                    }
                    NettingClosure::MaxWidthRadius(rm)
                }
                _ => {
                    return Err(key_err(
                        "carcass.bead_half_width",
                        "a netting profile needs exactly one of bead_half_width, max_width_radius",
                    ));
                }
            };
            Ok(Profile::Netting {
                crown_radius,
                bead_radius,
                closure,
            })
        }
        "table" => {
            only(&["rho", "z", "point_precision"])?;
            let read = |v: &Option<Vec<Q>>, key: &str| -> Result<Vec<f64>, TireError> {
                let v = v
                    .as_ref()
                    .ok_or_else(|| key_err(key, "missing: a table profile needs rho and z"))?;
                let n = v.len();
                in_range("carcass.points", key, n as f64, &format!("{n} points"))?;
                v.iter()
                    .enumerate()
                    .map(|(i, q)| {
                        let label = format!("{key}[{i}]");
                        let x = quantity(q, &label, Dim::Length)?;
                        in_range(key, &label, x, &written(q))
                    })
                    .collect()
            };
            let rho = read(&c.rho, "carcass.rho")?;
            let z = read(&c.z, "carcass.z")?;
            if rho.len() != z.len() {
                return Err(key_err(
                    "carcass.z",
                    format!("has {} points but carcass.rho has {}", z.len(), rho.len()),
                ));
            }
            let precision = match &c.point_precision {
                None => written_precision(c.rho.iter().chain(&c.z).flatten()),
                Some(q) => {
                    let v = quantity(q, "carcass.point_precision", Dim::Length)?;
                    in_range(
                        "carcass.point_precision",
                        "carcass.point_precision",
                        v,
                        &written(q),
                    )?
                }
            };
            table_shape(&rho, &z, precision)?;
            Ok(Profile::Table { rho, z, precision })
        }
        other => Err(key_err(
            "carcass.profile",
            format!("{other:?} is not one of \"netting\", \"table\""),
        )),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_tables_default_precision_is_half_its_last_digit() {
        let s = |t: &str| Q::Str(t.into());
        let close = |a: f64, b: f64| (a - b).abs() <= 1e-12 * b;
        for (q, want) in [
            (s("13.60 in"), Some(0.01 * 0.0254)),
            (s("13.6 in"), Some(0.1 * 0.0254)),
            (s("345 mm"), Some(1e-3)),
            (s("1.5e1 mm"), Some(1e-3)),
            (s("0 in"), None),
            (Q::Num(0.3454), Some(1e-4)),
            (Q::Num(3.4544e-1), Some(1e-5)),
            (Q::Num(0.0), None),
        ] {
            match (resolution(&q), want) {
                (Some(r), Some(w)) => assert!(close(r, w), "{}: {r} vs {w}", written(&q)),
                (r, w) => assert_eq!(r, w, "{}", written(&q)),
            }
        }
        // the finest point sets it; exact digits interpolate; none: 0.005 in
        let pts = [s("13.6 in"), s("13.55 in"), Q::Num(0.0)];
        assert!(close(written_precision(pts.iter()), 0.005 * 0.0254));
        let exact = [
            Q::Num(0.345_440_000_000_000_1),
            Q::Num(0.123_456_789_012_345_67),
        ];
        assert_eq!(written_precision(exact.iter()), 0.0);
        assert_eq!(
            written_precision([Q::Num(0.0)].iter()),
            DEFAULT_POINT_PRECISION
        );
        // whole inches are capped at the plausible range (5 mm)
        assert_eq!(written_precision([s("14 in")].iter()), 5e-3);
    }
}
