//! A batch of designs between two stages of a sweep ([`super::stages`]):
//! one outcome per design, the per-design containment of errors and
//! panics, the designs it carries and the time each stage took.

use super::evaluate::{DesignError, Outcome};
use crate::backend::assembly::AssemblyError;
use crate::model::basis::BasisTables;
use crate::model::design::Design;
use crate::solvers::inflation::Inflation;
use crate::solvers::nonlinear;
use rayon::prelude::*;
use std::panic::{AssertUnwindSafe, catch_unwind};
use std::sync::Arc;

/// Wall time spent in each kind of stage, seconds (summed over batches).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct StageTimes {
    pub prepare: f64,
    /// Stage-1 assembly of every design; stage 2 of those not factored on a
    /// device.
    pub assemble: f64,
    /// Stage 1 (inflation).
    pub inflate: f64,
    /// The device's stage-2 assembly with factoring, the treads it needs
    /// and the compliances made of its factors.
    pub factor: f64,
    /// Stage 2 (compliance, contact, report, obstacle).
    pub solve: f64,
}

impl std::ops::AddAssign for StageTimes {
    fn add_assign(&mut self, o: StageTimes) {
        self.prepare += o.prepare;
        self.assemble += o.assemble;
        self.inflate += o.inflate;
        self.factor += o.factor;
        self.solve += o.solve;
    }
}

/// A batch of designs between two stages: ids, axis values and one outcome
/// per design, in id order.
pub struct Stage<T> {
    pub ids: Vec<usize>,
    pub values: Vec<Vec<toml::Value>>,
    pub items: Vec<Outcome<T>>,
    /// Backend failures of this batch, each retried on the CPU.
    pub retries: Vec<String>,
    /// Per design: some of its device work was redone on the CPU (its
    /// assembly after a failed call, or its factoring).
    pub on_cpu: Vec<bool>,
    /// Designs whose blocks were factored on the device.
    pub factored_on_device: usize,
    /// Designs whose first grid's cell compliance was formed on the device.
    pub cells_on_device: usize,
    /// Designs whose first contact was solved on the device.
    pub contact_on_device: usize,
    pub times: StageTimes,
}

/// A design ready to assemble: its node tables and the basis they use.
pub struct PreparedDesign {
    pub design: Design,
    pub basis: Arc<BasisTables>,
}

/// A design inflated (its prestress known): the linear inflation, and in the
/// nonlinear mode the nonlinear inflated state, which stage 2 is about.
pub struct InflatedDesign {
    pub prepared: PreparedDesign,
    pub inflation: Inflation,
    pub nonlinear: Option<nonlinear::solve::Inflated>,
}

impl InflatedDesign {
    /// The inflated state the stage-2 matrices are assembled about.
    pub fn prestress(&self) -> &Inflation {
        self.nonlinear
            .as_ref()
            .map_or(&self.inflation, |n| &n.inflation)
    }
}

impl<T> Stage<T> {
    pub fn len(&self) -> usize {
        self.ids.len()
    }

    pub fn is_empty(&self) -> bool {
        self.ids.is_empty()
    }

    pub(crate) fn with<U>(self, items: Vec<Outcome<U>>) -> Stage<U> {
        Stage {
            ids: self.ids,
            values: self.values,
            items,
            retries: self.retries,
            on_cpu: self.on_cpu,
            factored_on_device: self.factored_on_device,
            cells_on_device: self.cells_on_device,
            contact_on_device: self.contact_on_device,
            times: self.times,
        }
    }

    /// The designs whose device work was redone on the CPU.
    pub fn finished_on_cpu(&self) -> usize {
        self.on_cpu.iter().filter(|&&b| b).count()
    }
}

/// The message of a caught panic.
pub(crate) fn panic_text(p: Box<dyn std::any::Any + Send>) -> String {
    p.downcast_ref::<&str>()
        .map(|s| s.to_string())
        .or_else(|| p.downcast_ref::<String>().cloned())
        .unwrap_or_else(|| "(no message)".into())
}

thread_local! {
    /// Set while this thread evaluates one design (see [`in_design`]).
    static IN_DESIGN: std::cell::Cell<bool> = const { std::cell::Cell::new(false) };
}

/// Is this thread inside one design's evaluation? A panic there becomes
/// that design's status; the binary's panic hook asks this to keep such
/// panics off standard error (they would garble the progress bar, and the
/// row says it). The library installs no hook.
pub fn in_design() -> bool {
    IN_DESIGN.with(|d| d.get())
}

/// Run `f` (one design's work); a panic inside becomes its error.
pub fn caught<U>(f: impl FnOnce() -> Outcome<U>) -> Outcome<U> {
    let was = IN_DESIGN.with(|d| d.replace(true));
    let r = catch_unwind(AssertUnwindSafe(f));
    IN_DESIGN.with(|d| d.set(was));
    r.unwrap_or_else(|p| {
        Err(DesignError::Panicked {
            stage: None,
            message: panic_text(p),
        })
    })
}

/// `f`, with a panic turned into the design's error, naming the stage.
pub(crate) fn contained<U>(stage: &'static str, f: impl FnOnce() -> Outcome<U>) -> Outcome<U> {
    caught(f).map_err(|e| match e {
        DesignError::Panicked {
            stage: None,
            message,
        } => DesignError::Panicked {
            stage: Some(stage),
            message,
        },
        e => e,
    })
}

/// `f` on every design still ok, rayon over the designs (faer sequential
/// inside each), a panic contained per design.
pub(crate) fn per_design<T: Send, U: Send>(
    s: Stage<T>,
    stage: &'static str,
    f: impl Fn(T) -> Outcome<U> + Sync,
) -> Stage<U> {
    let mut s = s;
    let items = std::mem::take(&mut s.items)
        .into_par_iter()
        .map(|it| it.and_then(|x| contained(stage, || f(x))))
        .collect();
    s.with(items)
}

/// The ok items of a batch that `basis_of` gives a basis table, grouped by
/// that table (item indices, in order).
pub(crate) fn by_basis<T>(
    items: &[Outcome<T>],
    basis_of: impl Fn(&T) -> Option<&Arc<BasisTables>>,
) -> Vec<(Arc<BasisTables>, Vec<usize>)> {
    let mut groups: Vec<(Arc<BasisTables>, Vec<usize>)> = vec![];
    for (i, it) in items.iter().enumerate() {
        if let Some(b) = it.as_ref().ok().and_then(&basis_of) {
            match groups.iter_mut().find(|g| Arc::ptr_eq(&g.0, b)) {
                Some(g) => g.1.push(i),
                None => groups.push((b.clone(), vec![i])),
            }
        }
    }
    groups
}

/// A backend call's items for `jobs` designs (caught with `catch_unwind`),
/// or why the call failed: it panicked, erred, or returned another count
/// of `noun` (the stage retries its designs on the CPU then).
pub(crate) fn backend_items<R>(
    name: &str,
    noun: &str,
    jobs: usize,
    r: std::thread::Result<std::result::Result<Vec<R>, AssemblyError>>,
) -> std::result::Result<Vec<R>, String> {
    match r {
        Err(p) => Err(format!("{name} backend panicked: {}", panic_text(p))),
        Ok(Err(AssemblyError { backend, message })) => Err(format!("{backend} backend: {message}")),
        Ok(Ok(v)) if v.len() != jobs => Err(format!(
            "{name} backend returned {} {noun} for {jobs} designs",
            v.len()
        )),
        Ok(Ok(v)) => Ok(v),
    }
}
