//! One design out of a sweep (README "One design out of a sweep"): its axis
//! values, its results row, and the tire file that reproduces it; and the
//! `--set key.path=value` overrides of the single-design commands, checked
//! like sweep axes.

use super::space::Space;
use super::spec::{LoadCase, SweepSpec};
use crate::model::error::{Context, Result};
use crate::model::tire::{self, KeyKind, Tire};
use crate::model::units::{self, Dim};
use crate::report::columns;
use crate::{bail_input, input_err};
use std::fmt::Write;
use std::path::Path;

/// One `--set key.path=value` as the TOML value the tire file would hold.
pub(crate) fn parse_set(text: &str) -> Result<(String, toml::Value)> {
    let (key, value) = text
        .split_once('=')
        .ok_or_else(|| input_err!("--set: expected key.path=value, got {text:?}"))?;
    let key = key.trim();
    let kind =
        tire::key_kind(key).ok_or_else(|| input_err!("--set: {}", tire::unknown_key(key)))?;
    // quotes a shell left in ("\"38 deg\"") are the TOML string's
    let v = value.trim();
    let v = v
        .strip_prefix('"')
        .and_then(|s| s.strip_suffix('"'))
        .unwrap_or(v);
    let value = match kind {
        KeyKind::Quantity(_) => match v.parse::<f64>() {
            Ok(x) => toml::Value::Float(x),
            Err(_) => toml::Value::String(v.to_string()),
        },
        KeyKind::Integer => toml::Value::Integer(
            v.parse()
                .map_err(|_| input_err!("--set {key}: expected a whole number, got {v:?}"))?,
        ),
        KeyKind::Bool => toml::Value::Boolean(
            v.parse()
                .map_err(|_| input_err!("--set {key}: expected true or false, got {v:?}"))?,
        ),
        KeyKind::Text => toml::Value::String(v.to_string()),
    };
    Ok((key.to_string(), value))
}

/// A tire (embedded name or file) with `--set` overrides applied to its
/// table; a value the tire cannot take is an error naming the key.
pub(crate) fn tire_with(name: &str, sets: &[String]) -> Result<Tire> {
    Ok(table_with(name, sets)?.1)
}

/// The table of [`tire_with`], each override checked on its own, and the
/// tire it resolves to.
pub(crate) fn table_with(name: &str, sets: &[String]) -> Result<(toml::Table, Tire)> {
    let text = Tire::source_text(name).map_err(|e| input_err!("{e}"))?;
    let mut table: toml::Table = text.parse().map_err(|e| input_err!("tire {name}: {e}"))?;
    // the base tire's own errors first, unmasked by an override
    Tire::from_table(table.clone()).map_err(|e| input_err!("tire {name}: {e}"))?;
    for s in sets {
        let (key, value) = parse_set(s)?;
        crate::model::values::set_path(&mut table, &key, value.clone());
        // checked one by one, as a sweep checks each axis
        let mut one: toml::Table = text.parse().expect("parsed above");
        crate::model::values::set_path(&mut one, &key, value.clone());
        // the override as written (38, not the float 38.0)
        Tire::from_table(one).map_err(|e| input_err!("--set {}: {e}", s.trim()))?;
    }
    let tire = Tire::from_table(table.clone()).map_err(|e| input_err!("--set: {e}"))?;
    Ok((table, tire))
}

/// One design of a sweep output directory.
pub(crate) struct DesignRecord {
    pub dir: std::path::PathBuf,
    pub id: usize,
    pub spec: SweepSpec,
    pub values: Vec<toml::Value>,
    /// Column names and this design's fields in results.csv.
    pub columns: Vec<String>,
    pub row: Vec<String>,
    /// Whether the tire the sweep names still hashes as when it ran.
    pub tire_unchanged: bool,
}

impl DesignRecord {
    pub fn read(dir: &Path, id: usize) -> Result<DesignRecord> {
        let spec = super::spec::load_folder_spec(dir)
            .with_context(|| format!("{}: not a sweep output directory", dir.display()))?
            .with_units(super::folder::stored_units(dir)?);
        let total = spec.total();
        if id >= total {
            bail_input!(
                "--id: {id} is outside the sweep's {total} designs (0 to {})",
                total - 1
            );
        }
        // one row of a table that may hold 10^7: streamed, never read whole
        let path = dir.join("results.csv");
        let mut rd = super::table::reader(&path)?;
        let columns = super::table::header(&mut rd, &path)?;
        let id_col = super::outputs::col(&columns, "design_id")?;
        let mut row = None;
        for rec in rd.records() {
            let rec = rec.with_context(|| format!("cannot read {}", path.display()))?;
            if rec.get(id_col).and_then(|v| v.parse::<usize>().ok()) == Some(id) {
                row = Some(rec.iter().map(String::from).collect::<Vec<_>>());
                break;
            }
        }
        let row = row.ok_or_else(|| {
            input_err!(
                "--id: design {id} is not in {}/results.csv (not run yet: --resume the sweep)",
                dir.display()
            )
        })?;
        let values = Space::new(&spec).values(&spec, id);
        let tire_unchanged = super::folder::stored_tire_hash(dir)
            .is_some_and(|h| super::folder::tire_hash_matches(&spec, &h));
        Ok(DesignRecord {
            dir: dir.to_path_buf(),
            id,
            values,
            columns,
            row,
            spec,
            tire_unchanged,
        })
    }

    /// The complete tire file of this design: the base tire with the axis
    /// values set.
    pub(crate) fn tire_toml(&self) -> Result<String> {
        let mut t = self.spec.tire_table(&self.values);
        // each axis value in the unit the sweep wrote it in, where that
        // text reads back to the same number (else the SI number stays)
        for (k, a) in self.spec.axes.iter().enumerate() {
            let (KeyKind::Quantity(dim), Some(unit), Some(si)) =
                (a.kind, self.written_unit(k), self.values[k].as_float())
            else {
                continue;
            };
            let text = format!(
                "{} {unit}",
                columns::shortest(units::to_unit(si, dim, unit))
            );
            if units::parse(&text, dim).is_ok_and(|back| back.to_bits() == si.to_bits()) {
                crate::model::values::set_path(&mut t, &a.path, toml::Value::String(text));
            }
        }
        let name = t
            .get("name")
            .and_then(|v| v.as_str())
            .unwrap_or("tire")
            .to_string();
        t.insert(
            "name".into(),
            toml::Value::String(format!("{name} design {}", self.id)),
        );
        let body = toml::to_string(&t).map_err(|e| input_err!("export: {e}"))?;
        Ok(format!(
            "# Design {} of the sweep in {} (tire {:?}; axes {}), exported by `tiresweep design`.\n# Reproduce its row: tiresweep load --tire THIS_FILE {}\n{body}",
            self.id,
            self.dir.display(),
            self.spec.tire_name,
            self.spec
                .axes
                .iter()
                .map(|a| a.path.as_str())
                .collect::<Vec<_>>()
                .join(", "),
            self.load_flag()
        ))
    }

    /// The `load` flag of the sweep's load case (SI, shortest round-trip);
    /// with several, each case's, numbered as the columns are.
    pub(crate) fn load_flag(&self) -> String {
        let flag = |c: &LoadCase| match *c {
            LoadCase::Deflection(h) => format!("--deflection \"{h} m\""),
            LoadCase::Load(f) => format!("--load \"{f} N\""),
        };
        match &self.spec.loads[..] {
            [one] => flag(one),
            many => many
                .iter()
                .enumerate()
                .map(|(k, c)| format!("{} (case {})", flag(c), k + 1))
                .collect::<Vec<_>>()
                .join(", "),
        }
    }

    /// The unit an axis is shown in: US customary in a `us` sweep, else
    /// the unit it was written in (a range's `from`), degrees for an angle
    /// written in SI.
    fn axis_unit(&self, k: usize) -> Option<&'static str> {
        let a = &self.spec.axes[k];
        let KeyKind::Quantity(dim) = a.kind else {
            return None;
        };
        match (self.spec.units, dim) {
            (columns::System::Si, d) if d != Dim::Angle => self.written_unit(k),
            (sys, d) => Some(columns::shown_unit(d, sys)),
        }
    }

    /// The unit an axis was written in (a range's `from`), if any.
    fn written_unit(&self, k: usize) -> Option<&'static str> {
        let a = &self.spec.axes[k];
        let KeyKind::Quantity(dim) = a.kind else {
            return None;
        };
        let raw: toml::Table = self.spec.text.parse().ok()?;
        let written = raw.get("axes")?.get(&a.path)?;
        let first = match written {
            toml::Value::Table(t) => t.get("from")?,
            toml::Value::Array(l) => l.first()?,
            v => v,
        };
        first.as_str().and_then(|s| units::unit_of(s, dim))
    }

    /// The printed view: inputs (in the sweep's units and SI) and outputs.
    pub fn table(&self) -> String {
        let mut s = String::new();
        let status = self
            .columns
            .iter()
            .position(|c| c == "status")
            .map_or("", |c| self.row[c].as_str());
        let _ = writeln!(
            s,
            "design {} of the sweep in {} ({} designs, tire {}), status: {status}",
            self.id,
            self.dir.display(),
            self.spec.total(),
            self.spec.tire_name
        );
        if !self.tire_unchanged {
            let _ = writeln!(
                s,
                "  note: the tire {:?} may have changed since the sweep ran (tire.hash differs or is missing): the outputs below are the sweep's",
                self.spec.tire_name
            );
        }
        let _ = writeln!(s, "inputs:");
        for (k, (a, v)) in self.spec.axes.iter().zip(&self.values).enumerate() {
            let si = a.si_value(v);
            let shown = match (a.kind, self.axis_unit(k), v) {
                // as written where written in the unit shown
                (KeyKind::Quantity(dim), Some(u), toml::Value::String(t))
                    if units::unit_of(t, dim) == Some(u) =>
                {
                    t.clone()
                }
                (KeyKind::Quantity(dim), Some(u), _) => {
                    format!("{} {u}", units::to_unit(si, dim, u))
                }
                (_, _, toml::Value::String(t)) => t.clone(),
                _ => v.to_string(),
            };
            match a.kind {
                KeyKind::Quantity(d) => {
                    let unit = si_unit(d);
                    let _ = writeln!(s, "  {:<28} {shown:<24} ({si} {unit})", a.path);
                }
                _ => {
                    let _ = writeln!(s, "  {:<28} {shown}", a.path);
                }
            }
        }
        let _ = writeln!(s, "outputs:");
        let n_axes = self.spec.axes.len();
        for (c, v) in self.columns.iter().zip(&self.row).skip(1 + n_axes) {
            if c == "status" {
                continue;
            }
            // angles in degrees for people, also beside an SI column
            match (c.strip_suffix("_rad"), v.parse::<f64>()) {
                (Some(_), Ok(x)) => {
                    let deg = units::to_unit(x, Dim::Angle, "deg");
                    let _ = writeln!(s, "  {c:<36} {v} ({} deg)", readable(deg));
                }
                // a figure the design lacks: say why it is empty
                _ if v.is_empty() && c.starts_with("cord_safety_factor") => {
                    let _ = writeln!(s, "  {c:<36} (none: no plies.breaking_strength)");
                }
                // dimensioned: beside the value as written, one a person reads
                (_, Ok(x)) if columns::column_unit(c).0 != Dim::Dimensionless => {
                    let (dim, unit) = columns::column_unit(c);
                    let si = x / units::to_unit(1.0, dim, unit);
                    let sys = if dim.units()[0].0 == unit {
                        columns::System::Si
                    } else {
                        columns::System::Us
                    };
                    let (r, u) = crate::report::output::reading(si, dim, sys);
                    let _ = writeln!(s, "  {c:<36} {v} ({r} {u})");
                }
                _ => {
                    let _ = writeln!(s, "  {c:<36} {v}");
                }
            }
        }
        s
    }
}

/// A value for people: ten significant digits, no conversion noise
/// (`32`, not `31.999999999999996`).
fn readable(x: f64) -> String {
    columns::shortest(format!("{x:.9e}").parse().unwrap_or(x))
}

/// The SI unit of a dimension (the unit of every results.csv column).
fn si_unit(d: Dim) -> &'static str {
    match d {
        Dim::Length => "m",
        Dim::Pressure => "Pa",
        Dim::Angle => "rad",
        Dim::Force => "N",
        Dim::PerLength => "/m",
        Dim::Speed => "m/s",
        Dim::Mass => "kg",
        Dim::Time => "s",
        Dim::Stiffness => "N/m",
        Dim::Damping => "N*s/m",
        Dim::Area => "m2",
        Dim::Dimensionless => "",
    }
}
