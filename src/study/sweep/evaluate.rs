//! One design of a sweep evaluated from its tire table to its output values
//! (the per-design reference of the staged path), and what the designs of a
//! sweep share: basis tables for each (N, Q) and the midline of each profile.

use super::outputs::values;
use super::spec::{LoadCase, SweepSpec};
use crate::model::basis::BasisTables;
use crate::model::design::Design;
use crate::model::geometry::Midline;
use crate::model::tire::Tire;
use std::collections::HashMap;
use std::fmt;
use std::sync::{Arc, Mutex};

/// Why one design has no outputs: its row's `status`.
#[derive(Clone, Debug, PartialEq)]
pub enum DesignError {
    /// The model refused the design or a solve failed; the text names the
    /// key or quantity.
    Failed(String),
    /// A panic in the design's evaluation, caught: a bug, not the design's
    /// fault (`stage` when the staged path knows where).
    Panicked {
        stage: Option<&'static str>,
        message: String,
    },
}

impl fmt::Display for DesignError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            DesignError::Failed(m) => f.write_str(m),
            DesignError::Panicked { stage, message } => {
                if let Some(s) = stage {
                    write!(f, "{s}: ")?;
                }
                write!(f, "internal error (panic) in this design: {message}")
            }
        }
    }
}

impl From<String> for DesignError {
    fn from(m: String) -> Self {
        DesignError::Failed(m)
    }
}

impl From<&str> for DesignError {
    fn from(m: &str) -> Self {
        DesignError::Failed(m.to_string())
    }
}

/// One design's result so far, or why it failed.
pub(crate) type Outcome<T> = std::result::Result<T, DesignError>;

/// Evaluate one design from tire table to outputs, all its stages in one go
/// (the per-design reference of the staged batch path, [`super::stages`]).
pub fn evaluate(spec: &SweepSpec, tire: toml::Table, cache: &Cache) -> Outcome<Vec<f64>> {
    with_shell(tire, cache, |t, s| design_outputs(spec, t, s))
}

/// One design's full report at the sweep's load case (footprint and midline
/// included, for pictures), as `evaluate` solves it.
pub(crate) fn design_report(
    spec: &SweepSpec,
    tire: toml::Table,
    cache: &Cache,
) -> Outcome<crate::solvers::loading::LoadReport> {
    with_shell(tire, cache, |_, s| {
        // the first case: the one the page draws
        match spec.loads[0] {
            LoadCase::Deflection(h) => s.report_at_deflection(h),
            LoadCase::Load(f) => s.report_at_load(f),
        }
        .map_err(|e| e.to_string().into())
    })
}

/// The design's shell model (either kinematics), handed to `then`.
fn with_shell<T>(
    tire: toml::Table,
    cache: &Cache,
    then: impl FnOnce(&Tire, &crate::solvers::nonlinear::ShellModel) -> Outcome<T>,
) -> Outcome<T> {
    let t = Tire::from_table(tire).map_err(|e| e.to_string())?;
    let b = cache.basis(t.model.meridional_terms, t.model.quadrature_points);
    let d = Design::with_midline(&t, &b, cache.midline(&t)?).map_err(|e| e.to_string())?;
    let s = crate::solvers::nonlinear::ShellModel::new(&d, &b).map_err(|e| e.to_string())?;
    then(&t, &s)
}

/// A loaded design's output values: the report at each of the sweep's load
/// cases, the inflated state, the obstacle traversal.
pub(crate) fn design_outputs(
    spec: &SweepSpec,
    t: &Tire,
    s: &crate::solvers::nonlinear::ShellModel,
) -> Outcome<Vec<f64>> {
    let mut out = vec![];
    let mut inflation = None;
    let (loaded, inflated) = super::outputs::figure_names();
    for (k, case) in spec.loads.iter().enumerate() {
        let r = match *case {
            LoadCase::Deflection(h) => s.figures_at_deflection(h),
            LoadCase::Load(f) => s.figures_at_load(f),
        }
        .map_err(|e| {
            if spec.loads.len() > 1 {
                format!("load case {}: {e}", k + 1)
            } else {
                e.to_string()
            }
        })?;
        out.extend(values(&r.figures, loaded));
        inflation.get_or_insert(r.inflation);
    }
    out.extend(values(
        &inflation.expect("at least one load case"),
        inflated,
    ));
    if let Some(ob) = &spec.obstacle {
        let traversal = crate::solvers::obstacle::sweep_outputs(ob, t, s)
            .map_err(|e| format!("obstacle: {e:#}"))?;
        out.extend(traversal);
    }
    Ok(out)
}

/// At most this many midlines are cached (a grid over profiles and crown
/// angles rarely has more distinct ones).
const MIDLINES_KEPT: usize = 1024;

/// What designs of a sweep share: basis tables for each (N, Q), and the
/// midline for each profile and cord path (a netting shape is shot for once).
#[derive(Default)]
pub struct Cache {
    tables: Mutex<HashMap<(usize, usize), Arc<BasisTables>>>,
    midlines: Mutex<HashMap<String, Midline>>,
}

impl Cache {
    pub fn basis(&self, n: usize, q: usize) -> Arc<BasisTables> {
        let mut m = self.tables.lock().unwrap_or_else(|e| e.into_inner());
        m.entry((n, q))
            .or_insert_with(|| Arc::new(BasisTables::new(n, q)))
            .clone()
    }

    pub fn midline(&self, t: &Tire) -> std::result::Result<Midline, String> {
        let key = crate::model::design::midline_key(t);
        if let Some(m) = self
            .midlines
            .lock()
            .unwrap_or_else(|e| e.into_inner())
            .get(&key)
        {
            return Ok(m.clone());
        }
        let m = Midline::of_tire(t).map_err(|e| e.to_string())?;
        let mut map = self.midlines.lock().unwrap_or_else(|e| e.into_inner());
        // a continuous crown-angle axis gives every design its own midline:
        // bounded, so that a long sweep's memory stays flat
        if map.len() >= MIDLINES_KEPT {
            map.clear();
        }
        map.insert(key, m.clone());
        Ok(m)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_midline_cache_stays_bounded_and_still_hits() {
        let cache = Cache::default();
        let mut t = Tire::load("cooper-8.00-14").unwrap();
        let base = t.plies.crown_angle;
        // a continuous crown-angle axis: a new midline for every design
        for i in 0..MIDLINES_KEPT + 10 {
            t.plies.crown_angle = base + 1e-6 * i as f64;
            cache.midline(&t).unwrap();
        }
        let len = || cache.midlines.lock().unwrap().len();
        assert_eq!(len(), 10);
        // the same angle again is served from the cache
        cache.midline(&t).unwrap();
        assert_eq!(len(), 10);
    }
}
