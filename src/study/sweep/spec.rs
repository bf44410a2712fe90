//! The sweep file (README "Sweep file"): read, then validated against the tire
//! and the output names before any design runs.

use crate::model::error::{Context, Result};
use crate::model::limits::MAX_DESIGNS;
use crate::model::tire::{self, KeyKind, Tire};
use crate::model::units::Dim;
use crate::model::values::{set_path, si};
use crate::report::columns;
use crate::report::columns::System;
use crate::{bail_input, input_err};
use std::path::Path;

/// Sobol samples past this repeat designs (`sobol_burley` draws at most 2^16
/// distinct points per dimension set).
pub(crate) const SOBOL_MAX_SAMPLES: usize = 1 << 16;

/// The most load cases a sweep takes (`[load]` with a list): each is a
/// contact solve of every design.
pub(crate) const MAX_LOAD_CASES: usize = 64;

/// The memory an LHS plan may take (one f64 per sample and axis, plus the
/// shuffled strata).
pub(crate) const LHS_MAX_BYTES: usize = 2 << 30;

/// The load case of every design.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum LoadCase {
    Deflection(f64),
    Load(f64),
}

/// How designs are drawn from the axes.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Method {
    Grid,
    Lhs,
    Sobol,
    /// Saltelli's design for Sobol indices: `samples` base rows of
    /// `axes + 2` designs each ([`crate::study::sobol`]).
    Saltelli,
    /// The designs of a CSV file, in file order ([`super::list`]).
    List,
}

impl Method {
    pub const ALL: [Method; 5] = [
        Method::Grid,
        Method::Lhs,
        Method::Sobol,
        Method::Saltelli,
        Method::List,
    ];

    /// The name the sweep file gives it (`[sampling] method`).
    pub fn name(self) -> &'static str {
        match self {
            Method::Grid => "grid",
            Method::Lhs => "lhs",
            Method::Sobol => "sobol",
            Method::Saltelli => "saltelli",
            Method::List => "list",
        }
    }
}

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Sense {
    Min,
    Max,
}

/// The values an axis takes.
#[derive(Clone, Debug, PartialEq)]
pub enum AxisValues {
    /// Discrete values as written (numbers or unit strings).
    List(Vec<toml::Value>),
    /// A range in SI; `steps` points for a grid, continuous for LHS/Sobol.
    Range {
        from: f64,
        to: f64,
        steps: Option<usize>,
    },
}

#[derive(Clone, Debug, PartialEq)]
pub struct Axis {
    /// Dotted tire-file key, e.g. `plies.crown_angle`.
    pub path: String,
    pub kind: KeyKind,
    pub values: AxisValues,
}

impl Axis {
    /// This axis's results column in `sys` (`plies.crown_angle_deg` in `us`).
    pub fn column(&self, sys: System) -> columns::Column {
        let dim = match self.kind {
            KeyKind::Quantity(d) => Some(d),
            _ => None,
        };
        columns::axis(&self.path, dim, sys)
    }
}

/// A feasibility window on an output.
#[derive(Clone, Debug, PartialEq)]
pub struct Constraint {
    pub name: String,
    pub min: Option<f64>,
    pub max: Option<f64>,
}

impl Constraint {
    /// `pareto --constraint NAME=MIN:MAX` against the table's `columns`:
    /// either side may be empty (`load_N=2000:`); a bound is a number in the
    /// column's unit or a unit string of the column's dimension
    /// ([`columns::column_value`]).
    pub(crate) fn from_flag(text: &str, columns: &[String]) -> Result<Constraint> {
        let bad = || {
            input_err!(
                "--constraint: expected NAME=MIN:MAX, either side may be empty (load_N=2000:), got {text:?}"
            )
        };
        let (name, range) = text.split_once('=').ok_or_else(bad)?;
        let name = name.trim();
        let (lo, hi) = range.split_once(':').ok_or_else(bad)?;
        if hi.contains(':') {
            return Err(bad());
        }
        super::outputs::col(columns, name).map_err(|e| input_err!("--constraint: {e}"))?;
        let bound = |t: &str, side: &str| -> Result<Option<f64>> {
            // quotes a shell passed on (`=:'"0.9 in"'`) are not part of the value
            let t = t.trim().trim_matches('"').trim();
            if t.is_empty() {
                return Ok(None);
            }
            columns::column_value(t, name)
                .map(Some)
                .map_err(|e| input_err!("--constraint {name}: {side}: {e}"))
        };
        let c = Constraint {
            name: name.to_string(),
            min: bound(lo, "MIN")?,
            max: bound(hi, "MAX")?,
        };
        c.check(&format!("--constraint {name}"), "MIN, MAX")?;
        Ok(c)
    }

    /// At least one bound, and min <= max.
    fn check(&self, what: &str, sides: &str) -> Result<()> {
        if self.min.is_none() && self.max.is_none() {
            bail_input!("{what}: give {sides} or both");
        }
        if let (Some(lo), Some(hi)) = (self.min, self.max) {
            if lo > hi {
                bail_input!("{what}: min {lo} is above max {hi}; no design could meet it");
            }
        }
        Ok(())
    }
}

/// A validated sweep.
#[derive(Clone, Debug)]
pub struct SweepSpec {
    /// The sweep file's text (copied into the output directory).
    pub text: String,
    pub tire_name: String,
    /// The base tire as a TOML table; axes set keys in it.
    pub base: toml::Table,
    /// Every load case, in the file's order (`[load]` with a list): a
    /// design is solved at each.
    pub loads: Vec<LoadCase>,
    pub axes: Vec<Axis>,
    pub method: Method,
    pub samples: usize,
    pub seed: u64,
    pub objectives: Vec<(String, Sense)>,
    pub constraints: Vec<Constraint>,
    /// `[obstacle]` section, if any (model B for every design).
    pub obstacle: Option<toml::Table>,
    /// The units of the results tables (`--units`; set by [`Self::with_units`]).
    pub units: System,
    /// The size in SI of each results column's unit after `design_id`
    /// (axes, then outputs): all 1 in `si`.
    pub unit_si: Vec<f64>,
    /// A list study's file as read (the output folder keeps a copy).
    pub list_text: Option<String>,
    /// The tire file as read; None for an embedded tire (the output folder
    /// keeps a copy).
    pub tire_text: Option<String>,
}

/// An output folder's copy of a sweep's tire file (none for an embedded
/// tire).
pub const TIRE_FILE: &str = "tire.toml";

/// Where a sweep's own files are read: its tire file (`tire`, a path) and
/// a list study's `sampling.file`, relative to the sweep file's folder
/// (`Beside`), or an output folder's copies of them (`Copy`:
/// [`TIRE_FILE`], [`super::list::LIST_FILE`]), so that a
/// folder finds its tire from anywhere and holds the one it ran.
#[derive(Clone, Copy, Debug)]
pub enum SourcesAt<'a> {
    Beside(&'a Path),
    Copy(&'a Path),
}

mod raw {
    use serde::Deserialize;

    // toml tables keep the file's order (feature preserve_order): the axes'
    // order fixes the grid's design ids, the objectives' the plot axes.
    #[derive(Deserialize)]
    #[serde(deny_unknown_fields)]
    pub struct Sweep {
        pub tire: String,
        pub load: Load,
        #[serde(default)]
        pub axes: toml::Table,
        #[serde(default)]
        pub sampling: Sampling,
        #[serde(default)]
        pub objectives: toml::Table,
        #[serde(default)]
        pub constraints: toml::Table,
        pub obstacle: Option<toml::Table>,
    }

    #[derive(Deserialize)]
    #[serde(deny_unknown_fields)]
    pub(crate) struct Load {
        pub deflection: Option<toml::Value>,
        pub load: Option<toml::Value>,
    }

    #[derive(Deserialize, Default)]
    #[serde(deny_unknown_fields)]
    pub(crate) struct Sampling {
        pub method: Option<String>,
        pub samples: Option<i64>,
        pub seed: Option<i64>,
        /// `method = "list"`: the CSV of designs, relative to the sweep file.
        pub file: Option<String>,
    }

    #[derive(Deserialize)]
    #[serde(deny_unknown_fields)]
    pub(crate) struct Window {
        pub min: Option<toml::Value>,
        pub max: Option<toml::Value>,
    }

    #[derive(Deserialize)]
    #[serde(deny_unknown_fields)]
    pub(crate) struct Range {
        pub from: toml::Value,
        pub to: toml::Value,
        pub steps: Option<i64>,
        /// The increment between grid points, instead of `steps`.
        pub step: Option<toml::Value>,
    }
}

impl Axis {
    /// Number of grid points.
    pub(crate) fn grid_len(&self) -> usize {
        match &self.values {
            AxisValues::List(v) => v.len(),
            AxisValues::Range { steps, .. } => steps.unwrap_or(0),
        }
    }

    /// The TOML value of grid point i.
    pub(crate) fn grid_value(&self, i: usize) -> toml::Value {
        match &self.values {
            AxisValues::List(v) => v[i].clone(),
            AxisValues::Range { from, to, steps } => {
                let n = steps.expect("grid ranges have steps");
                let t = if n == 1 {
                    0.0
                } else {
                    i as f64 / (n - 1) as f64
                };
                self.number(from + t * (to - from))
            }
        }
    }

    /// The TOML value at fraction u in [0, 1) (LHS, Sobol).
    pub(crate) fn sample_value(&self, u: f64) -> toml::Value {
        match &self.values {
            AxisValues::List(v) => v[((u * v.len() as f64) as usize).min(v.len() - 1)].clone(),
            AxisValues::Range { from, to, .. } => self.number(from + u * (to - from)),
        }
    }

    fn number(&self, x: f64) -> toml::Value {
        match self.kind {
            KeyKind::Integer => toml::Value::Integer(x.round() as i64),
            _ => toml::Value::Float(x),
        }
    }

    /// The value in SI for the results table.
    pub(crate) fn si_value(&self, v: &toml::Value) -> f64 {
        match (self.kind, v) {
            (KeyKind::Quantity(d), _) => si(v, d, &self.path).unwrap_or(f64::NAN),
            (_, toml::Value::Integer(i)) => *i as f64,
            (_, toml::Value::Float(f)) => *f,
            (_, toml::Value::Boolean(b)) => f64::from(u8::from(*b)),
            _ => f64::NAN,
        }
    }
}

impl SweepSpec {
    /// Read and validate a sweep file's text against the tire and the
    /// output names it may use.
    pub fn from_str(text: &str, outputs: &[String]) -> Result<SweepSpec> {
        Self::from_str_in(text, outputs, SourcesAt::Beside(Path::new("")))
    }

    /// [`Self::from_str`] with a list study's file read from `list`. With
    /// several load cases the names objectives and constraints may use are
    /// the per-case ones ([`super::outputs::case_output_names`]), not
    /// `outputs`.
    pub fn from_str_in(text: &str, outputs: &[String], list: SourcesAt) -> Result<SweepSpec> {
        let r: raw::Sweep = toml::from_str(text).map_err(|e| input_err!("{e}"))?;
        let (tire_text, from_file) = tire_source(&r.tire, list)?;
        let base: toml::Table = tire_text
            .parse()
            .map_err(|e| input_err!("tire {}: {e}", r.tire))?;
        Tire::from_table(base.clone()).map_err(|e| input_err!("tire {}: {e}", r.tire))?;
        // checked once here: a value no design can use is refused up front
        let checked = |v: &toml::Value, dim: Dim, key: &str| -> Result<f64> {
            let x = si(v, dim, key)?;
            let written = match v {
                toml::Value::String(s) => s.clone(),
                other => other.to_string(),
            };
            crate::model::limits::check(key, key, x, &written).map_err(|e| input_err!("{e}"))
        };
        // one value or a list of them: a load case each
        let cases = |v: &toml::Value, dim: Dim, key: &str| -> Result<Vec<f64>> {
            let Some(list) = v.as_array() else {
                return Ok(vec![checked(v, dim, key)?]);
            };
            if list.is_empty() || list.len() > MAX_LOAD_CASES {
                bail_input!(
                    "{key}: give 1 to {MAX_LOAD_CASES} load cases, got {}",
                    list.len()
                );
            }
            list.iter()
                .enumerate()
                .map(|(i, x)| checked(x, dim, key).map_err(|e| input_err!("{key}[{i}]: {e}")))
                .collect()
        };
        let loads: Vec<LoadCase> = match (&r.load.deflection, &r.load.load) {
            (Some(d), None) => cases(d, Dim::Length, "load.deflection")?
                .into_iter()
                .map(LoadCase::Deflection)
                .collect(),
            (None, Some(f)) => cases(f, Dim::Force, "load.load")?
                .into_iter()
                .map(LoadCase::Load)
                .collect(),
            _ => bail_input!("[load]: give exactly one of deflection, load"),
        };
        let case_outputs;
        let outputs = if loads.len() > 1 {
            case_outputs = super::outputs::case_output_names(loads.len(), r.obstacle.is_some());
            &case_outputs[..]
        } else {
            outputs
        };
        let (method, mut samples, seed) = sampling(&r.sampling, r.axes.len())?;
        let mut axes = vec![];
        let mut list_text = None;
        if method == Method::List {
            if !r.axes.is_empty() {
                bail_input!(
                    "[axes]: a list study takes its axes from the columns of sampling.file"
                );
            }
            let (path, shown) = list_file(&r.sampling, list)?;
            let t = std::fs::read_to_string(&path)
                .map_err(|e| input_err!("sampling.file: cannot read {shown}: {e}"))?;
            axes = super::list::columns(&t, &shown)?
                .into_iter()
                .map(|c| Axis {
                    path: c.path,
                    kind: c.kind,
                    values: AxisValues::List(c.values),
                })
                .collect();
            samples = axes[0].grid_len();
            // the first design whole: a column every design gets wrong is
            // refused now, not as a status per row
            let first: Vec<toml::Value> = axes.iter().map(|a| a.grid_value(0)).collect();
            let mut t0 = base.clone();
            for (a, v) in axes.iter().zip(first) {
                set_path(&mut t0, &a.path, v);
            }
            Tire::from_table(t0)
                .map_err(|e| input_err!("{shown}, design 0 (its first row): {e}"))?;
            list_text = Some(t);
        } else if r.axes.is_empty() {
            bail_input!("[axes]: give at least one axis");
        }
        for (path, v) in &r.axes {
            axes.push(parse_axis(path, v, method)?);
        }
        if method == Method::Grid {
            let n = axes
                .iter()
                .try_fold(1usize, |n, a| n.checked_mul(a.grid_len()))
                .filter(|&n| n <= MAX_DESIGNS);
            if n.is_none() {
                let lens: Vec<String> = axes.iter().map(|a| a.grid_len().to_string()).collect();
                bail_input!(
                    "[axes]: the grid ({} points) has more than {MAX_DESIGNS} designs, the most a sweep takes",
                    lens.join(" x ")
                );
            }
        }
        for a in axes.iter().filter(|_| method != Method::List) {
            probe_axis(a, &base)?;
        }
        let objectives = objectives(&r.objectives, outputs)?;
        let constraints = constraints(&r.constraints, outputs)?;
        // no strength, no safety factor: every design's cell would be empty
        let strength = base
            .get("plies")
            .and_then(|p| p.get("breaking_strength"))
            .is_some()
            || axes.iter().any(|a| a.path == "plies.breaking_strength");
        let wanted = objectives.iter().map(|(n, _)| ("objectives", n));
        if let Some((section, name)) = wanted
            .chain(constraints.iter().map(|c| ("constraints", &c.name)))
            .find(|(_, n)| n.starts_with("cord_safety_factor"))
            .filter(|_| !strength)
        {
            bail_input!(
                "{section}.{name}: tire {} gives no plies.breaking_strength, so no design has a \
                 safety factor: set it in the tire file or make it an axis (\"plies.breaking_strength\" \
                 = [\"250 N\", \"300 N\"])",
                r.tire
            );
        }
        if let Some(ob) = &r.obstacle {
            crate::solvers::obstacle::SweepObstacle::from_table(ob)?;
        }
        Ok(SweepSpec {
            text: text.to_string(),
            tire_name: r.tire,
            base,
            loads,
            axes,
            method,
            samples,
            seed,
            objectives,
            constraints,
            obstacle: r.obstacle,
            units: System::Si,
            unit_si: vec![],
            list_text,
            tire_text: from_file.then_some(tire_text),
        }
        .with_units(System::Si))
    }

    /// The sweep with its tables in `sys`: column names by
    /// [`columns::axis`] and [`columns::output`], values converted on writing.
    pub(crate) fn with_units(mut self, sys: System) -> SweepSpec {
        self.units = sys;
        let names = self.output_names();
        self.unit_si = self
            .axes
            .iter()
            .map(|a| a.column(sys).unit_si)
            .chain(names.iter().map(|n| columns::output(n, sys).unit_si))
            .collect();
        self
    }

    /// The names of a design's outputs in column order (SI): per load case
    /// when there are several ([`super::outputs::case_output_names`]).
    pub fn output_names(&self) -> Vec<String> {
        super::outputs::case_output_names(self.loads.len(), self.obstacle.is_some())
    }

    /// The objectives by their results-table names (the sweep file names
    /// them in SI in both unit systems).
    pub(crate) fn table_objectives(&self) -> Vec<(String, Sense)> {
        self.objectives
            .iter()
            .map(|(n, s)| (columns::output(n, self.units).name, *s))
            .collect()
    }

    /// The constraints by their results-table names, bounds in the table's
    /// units.
    pub(crate) fn table_constraints(&self) -> Vec<Constraint> {
        self.constraints
            .iter()
            .map(|c| {
                let col = columns::output(&c.name, self.units);
                Constraint {
                    min: c.min.map(|v| col.value(v)),
                    max: c.max.map(|v| col.value(v)),
                    name: col.name,
                }
            })
            .collect()
    }

    /// Number of designs in the space.
    pub fn total(&self) -> usize {
        match self.method {
            // at most MAX_DESIGNS (checked when read)
            Method::Grid => self
                .axes
                .iter()
                .fold(1usize, |n, a| n.saturating_mul(a.grid_len())),
            // at most MAX_DESIGNS (checked when read)
            Method::Saltelli => crate::study::sobol::designs(self.samples, self.axes.len())
                .expect("checked when read"),
            _ => self.samples,
        }
    }

    /// The tire table of a design (axis values set in the base tire).
    pub fn tire_table(&self, values: &[toml::Value]) -> toml::Table {
        let mut t = self.base.clone();
        for (a, v) in self.axes.iter().zip(values) {
            set_path(&mut t, &a.path, v.clone());
        }
        t
    }
}

/// `[sampling]`: the method, its sample count and seed, checked against
/// what the method can draw on `n_axes` axes.
fn sampling(s: &raw::Sampling, n_axes: usize) -> Result<(Method, usize, u64)> {
    let method = match s.method.as_deref() {
        None => Method::Grid,
        Some(m) => Method::ALL
            .into_iter()
            .find(|k| k.name() == m)
            .ok_or_else(|| {
                let names: Vec<String> = Method::ALL
                    .iter()
                    .map(|k| format!("{:?}", k.name()))
                    .collect();
                input_err!("sampling.method: {m:?} is not one of {}", names.join(", "))
            })?,
    };
    if s.file.is_some() != (method == Method::List) {
        bail_input!(
            "sampling.file: the CSV of designs of method \"list\", and only of it (method {:?})",
            method.name()
        );
    }
    let samples = match (method, s.samples) {
        (Method::Grid | Method::List, None) => 0,
        (Method::List, Some(_)) => bail_input!(
            "sampling.samples: a list study has a design per row of sampling.file; leave samples out"
        ),
        (Method::Grid, _) => 0,
        (_, Some(n)) => {
            crate::model::limits::check(
                "sampling.samples",
                "sampling.samples",
                n as f64,
                &n.to_string(),
            )
            .map_err(|e| input_err!("{e}"))?;
            n as usize
        }
        (Method::Saltelli, None) => bail_input!(
            "sampling.samples: needed for method saltelli (the base rows N; the sweep has N (axes + 2) designs)"
        ),
        (_, None) => bail_input!("sampling.samples: needed for method lhs or sobol"),
    };
    if method == Method::Saltelli {
        if samples > SOBOL_MAX_SAMPLES {
            bail_input!(
                "sampling.samples: saltelli draws its base rows from a Sobol sequence, distinct up to {SOBOL_MAX_SAMPLES} rows, got {samples}"
            );
        }
        // A and B are dimensions 0..d and d..2d of one sequence
        let dims = 2 * n_axes;
        if dims > sobol_burley::NUM_DIMENSIONS as usize {
            bail_input!(
                "[axes]: saltelli takes at most {} axes (two Sobol dimensions each), got {}",
                sobol_burley::NUM_DIMENSIONS / 2,
                n_axes
            );
        }
        match crate::study::sobol::designs(samples, n_axes) {
            Some(n) if n <= MAX_DESIGNS => {}
            _ => bail_input!(
                "sampling.samples: {samples} base rows on {} axes are more than {MAX_DESIGNS} designs, the most a sweep takes",
                n_axes
            ),
        }
    }
    if method == Method::Sobol && samples > SOBOL_MAX_SAMPLES {
        bail_input!(
            "sampling.samples: sobol keeps designs distinct up to {SOBOL_MAX_SAMPLES} samples, got {samples}; use method = \"lhs\" for more"
        );
    }
    if method == Method::Sobol && n_axes > sobol_burley::NUM_DIMENSIONS as usize {
        bail_input!(
            "[axes]: sobol draws at most {} axes, got {}",
            sobol_burley::NUM_DIMENSIONS,
            n_axes
        );
    }
    if method == Method::Lhs {
        let bytes = samples.saturating_mul(8 * (n_axes + 1));
        if bytes > LHS_MAX_BYTES {
            bail_input!(
                "sampling.samples: an LHS plan of {samples} samples on {} axes needs {:.1} GiB, more than the {} GiB allowed; take fewer samples or split the study",
                n_axes,
                bytes as f64 / f64::from(1u32 << 30),
                LHS_MAX_BYTES >> 30
            );
        }
    }
    let seed = match s.seed {
        None => 0,
        Some(s) if s >= 0 => s as u64,
        Some(s) => bail_input!("sampling.seed: must be >= 0, got {s}"),
    };
    // sobol_burley scrambles with a 32-bit seed: a larger one would silently
    // give the plan of seed mod 2^32
    if matches!(method, Method::Sobol | Method::Saltelli) && seed > u64::from(u32::MAX) {
        bail_input!(
            "sampling.seed: a sobol or saltelli plan takes a seed in [0, {}], got {seed}",
            u32::MAX
        );
    }
    Ok((method, samples, seed))
}

/// `name` is one of the sweep's outputs.
fn known(name: &str, what: &str, outputs: &[String]) -> Result<()> {
    if outputs.iter().any(|o| o == name) {
        Ok(())
    } else {
        bail_input!(
            "{what}: {name:?} is not an output; outputs are: {}",
            outputs.join(", ")
        )
    }
}

/// `[objectives]`: each an output to minimise or maximise.
fn objectives(r: &toml::Table, outputs: &[String]) -> Result<Vec<(String, Sense)>> {
    let mut objectives = vec![];
    for (name, sense) in r {
        known(name, "objectives", outputs)?;
        let s = match sense.as_str() {
            Some("min") => Sense::Min,
            Some("max") => Sense::Max,
            _ => bail_input!("objectives.{name}: {sense} is not \"min\" or \"max\""),
        };
        objectives.push((name.clone(), s));
    }
    Ok(objectives)
}

/// `[constraints]`: each an output's window, bounds as numbers in the
/// output's unit or unit strings.
fn constraints(r: &toml::Table, outputs: &[String]) -> Result<Vec<Constraint>> {
    let mut constraints = vec![];
    for (name, w) in r {
        known(name, "constraints", outputs)?;
        let w: raw::Window = w
            .clone()
            .try_into()
            .map_err(|e: toml::de::Error| input_err!("constraints.{name}: {e}"))?;
        let num = |v: &Option<toml::Value>, b: &str| -> Result<Option<f64>> {
            v.as_ref()
                .map(|v| match v {
                    toml::Value::Float(f) if f.is_finite() => Ok(*f),
                    toml::Value::Integer(i) => Ok(*i as f64),
                    toml::Value::Float(f) => bail_input!(
                        "constraints.{name}.{b}: {f} is not a finite number; no design could meet it"
                    ),
                    // a unit string, in the output's dimension ("0.9 in")
                    toml::Value::String(t) => columns::column_value(t, name)
                        .map_err(|e| input_err!("constraints.{name}.{b}: {e}")),
                    _ => bail_input!(
                        "constraints.{name}.{b}: expected a number in the output's SI unit or a unit string (\"0.9 in\")"
                    ),
                })
                .transpose()
        };
        let c = Constraint {
            name: name.clone(),
            min: num(&w.min, "min")?,
            max: num(&w.max, "max")?,
        };
        c.check(&format!("constraints.{name}"), "min, max")?;
        constraints.push(c);
    }
    Ok(constraints)
}

fn parse_axis(path: &str, v: &toml::Value, method: Method) -> Result<Axis> {
    let kind =
        tire::key_kind(path).ok_or_else(|| input_err!("axes: {}", tire::unknown_key(path)))?;
    let key = format!("axes.{path:?}");
    let values = match v {
        toml::Value::Array(list) => {
            if list.is_empty() {
                bail_input!("{key}: the list is empty");
            }
            AxisValues::List(list.clone())
        }
        toml::Value::Table(t) => {
            let r: raw::Range = t
                .clone()
                .try_into()
                .map_err(|e: toml::de::Error| input_err!("{key}: {e}"))?;
            let dim = match kind {
                KeyKind::Quantity(d) => d,
                KeyKind::Integer => Dim::Dimensionless,
                _ => bail_input!("{key}: a range needs a numeric key; give a list"),
            };
            let (from, to) = (si(&r.from, dim, &key)?, si(&r.to, dim, &key)?);
            let steps = match (r.steps, &r.step) {
                (Some(_), Some(_)) => {
                    bail_input!(
                        "{key}: give steps (the number of points) or step (the increment), not both"
                    )
                }
                (None, Some(step)) => Some(points_of_step(from, to, step, dim, &key)?),
                (None, None) => None,
                (Some(n), None) if n >= 1 => Some(n as usize),
                (Some(n), None) => {
                    bail_input!("{key}: steps must be >= 1, got {n} (an empty range)")
                }
            };
            if method == Method::Grid && steps.is_none() {
                bail_input!("{key}: a grid range needs steps");
            }
            if !(from.is_finite() && to.is_finite()) || (from == to && steps.unwrap_or(2) > 1) {
                bail_input!("{key}: the range from {from} to {to} is empty");
            }
            AxisValues::Range { from, to, steps }
        }
        other => AxisValues::List(vec![other.clone()]),
    };
    Ok(Axis {
        path: path.to_string(),
        kind,
        values,
    })
}

/// The grid points of a range `from` to `to` at increment `step` (a number
/// in SI or a unit string of the axis's dimension): the increment must
/// divide the range into whole steps (to 1e-9 of one), so that `to` is a
/// point of the grid.
fn points_of_step(from: f64, to: f64, step: &toml::Value, dim: Dim, key: &str) -> Result<usize> {
    let h = si(step, dim, &format!("{key}.step"))?;
    if !(h.is_finite() && h > 0.0) {
        bail_input!("{key}.step: must be a positive increment, got {step}");
    }
    let n = (to - from).abs() / h;
    if (n - n.round()).abs() > 1e-9 * n.max(1.0) {
        bail_input!(
            "{key}.step: {step} does not divide the range into whole steps ({n:.3} of them): change the step or `to`, or give `steps` (the number of points)"
        );
    }
    let points = n.round() + 1.0;
    if points > MAX_STEP_POINTS {
        bail_input!("{key}.step: {step} makes {points} grid points, more than {MAX_STEP_POINTS}");
    }
    Ok(points as usize)
}

/// Grid points a `step` may make on one axis (a slip of unit would make
/// millions).
const MAX_STEP_POINTS: f64 = 1e6;

/// The most values of one axis validated one by one: past it a grid range
/// is probed at this many evenly spaced points (integer keys: at every
/// distinct value), so that validation stays bounded.
const MAX_PROBES: usize = 1000;

/// Every value the axis can take must make a valid tire on its own.
fn probe_axis(axis: &Axis, base: &toml::Table) -> Result<()> {
    let key = format!("axes.{:?}", axis.path);
    let probes: Vec<toml::Value> = match &axis.values {
        AxisValues::List(l) => l.clone(),
        AxisValues::Range { steps: Some(n), .. } if *n <= MAX_PROBES => {
            (0..*n).map(|i| axis.grid_value(i)).collect()
        }
        AxisValues::Range { steps: Some(n), .. } if axis.kind == KeyKind::Integer => {
            let mut seen = std::collections::BTreeSet::new();
            (0..*n)
                .map(|i| axis.grid_value(i))
                .filter(|v| seen.insert(v.as_integer()))
                .take(MAX_PROBES)
                .collect()
        }
        AxisValues::Range { steps: Some(n), .. } => (0..MAX_PROBES)
            .map(|k| axis.grid_value(k * (n - 1) / (MAX_PROBES - 1)))
            .collect(),
        AxisValues::Range { .. } => vec![axis.sample_value(0.0), axis.sample_value(1.0)],
    };
    for p in probes {
        let mut t = base.clone();
        set_path(&mut t, &axis.path, p.clone());
        Tire::from_table(t).map_err(|e| input_err!("{key} = {p}: {e}"))?;
    }
    Ok(())
}

/// Read a sweep file, validated against the outputs it may name.
pub fn load_spec(path: &Path) -> Result<SweepSpec> {
    let text = std::fs::read_to_string(path)
        .with_context(|| format!("cannot read sweep file {}", path.display()))?;
    let beside = SourcesAt::Beside(path.parent().unwrap_or(Path::new("")));
    spec_from_text(&text, beside).with_context(|| format!("sweep file {}", path.display()))
}

/// The sweep of an output folder: its `sweep.toml` copy, and its copy of
/// a list study's file.
pub fn load_folder_spec(dir: &Path) -> Result<SweepSpec> {
    let path = dir.join("sweep.toml");
    let text = std::fs::read_to_string(&path)
        .with_context(|| format!("cannot read sweep file {}", path.display()))?;
    spec_from_text(&text, SourcesAt::Copy(dir))
        .with_context(|| format!("sweep file {}", path.display()))
}

pub(crate) fn spec_from_text(text: &str, list: SourcesAt) -> Result<SweepSpec> {
    let with_obstacle = text
        .parse::<toml::Table>()
        .is_ok_and(|t| t.contains_key("obstacle"));
    SweepSpec::from_str_in(text, &super::outputs::output_names(with_obstacle), list)
}

/// The text of the sweep's tire and whether it came from a file: an
/// embedded tire by name; a file path relative to the sweep file's folder
/// (else, as earlier versions read it, from the current folder); in an
/// output folder its copy (else, in a folder made before copies were kept,
/// the path as given).
fn tire_source(tire: &str, at: SourcesAt) -> Result<(String, bool)> {
    if let Some(text) = Tire::embedded_text(tire) {
        return Ok((text.to_string(), false));
    }
    let candidate = match at {
        SourcesAt::Beside(dir) if Path::new(tire).is_relative() => dir.join(tire),
        SourcesAt::Beside(_) => Path::new(tire).to_path_buf(),
        SourcesAt::Copy(dir) => dir.join(TIRE_FILE),
    };
    let path = if candidate.is_file() {
        candidate
    } else {
        Path::new(tire).to_path_buf()
    };
    let text = Tire::source_text(&path.to_string_lossy()).map_err(|e| match at {
        SourcesAt::Beside(dir) if Path::new(tire).is_relative() && !dir.as_os_str().is_empty() => {
            input_err!(
                "tire: tire file {tire:?} not found beside the sweep file (in {}) nor in the current folder",
                dir.display()
            )
        }
        _ => input_err!("tire: {e}"),
    })?;
    Ok((text, true))
}

/// A list study's file and its name for messages.
fn list_file(s: &raw::Sampling, at: SourcesAt) -> Result<(std::path::PathBuf, String)> {
    let file = s.file.as_deref().expect("checked by sampling()");
    Ok(match at {
        SourcesAt::Beside(dir) => {
            let p = dir.join(file);
            let shown = p.display().to_string();
            (p, shown)
        }
        SourcesAt::Copy(dir) => {
            let p = dir.join(super::list::LIST_FILE);
            let shown = format!("{} (the copy of {file})", p.display());
            (p, shown)
        }
    })
}
