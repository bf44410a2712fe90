//! What the commands share: tires with `--set` and `--pressure`, quantity and
//! count flags checked against their ranges, JSON in a unit system, and
//! solver errors that name the flag.

use crate::backend::Backend;
use crate::model::limits;
use crate::model::tire::Tire;
use crate::model::units::{self, Dim};
use crate::report::columns::{self, System};
use crate::solvers::loading::LoadSolver;
use crate::study::sweep;
use crate::study::sweep::folder::Shard;
use anyhow::Result;
use clap::ValueEnum;

/// Load a tire with `--set key.path=value` overrides (each checked like a
/// sweep axis), then a `--pressure` override.
pub(crate) fn load_tire_with(name: &str, pressure: Option<&str>, sets: &[String]) -> Result<Tire> {
    if pressure.is_some()
        && sets
            .iter()
            .any(|s| s.trim_start().starts_with("inflation.pressure"))
    {
        anyhow::bail!("--pressure and --set inflation.pressure: give one of them");
    }
    let mut t = if sets.is_empty() {
        Tire::load(name)?
    } else {
        sweep::pick::tire_with(name, sets)?
    };
    if let Some(p) = pressure {
        let v = quantity("--pressure", p, Dim::Pressure)?;
        if v <= 0.0 {
            anyhow::bail!("--pressure: must be positive, got {p:?}");
        }
        t.pressure = v;
    }
    Ok(t)
}

/// A quantity flag in SI, checked against its range in
/// [`limits::COMMAND_FLAGS`] (the message in the user's unit).
pub fn quantity(flag: &str, text: &str, dim: Dim) -> Result<f64> {
    let v = units::parse(text, dim).map_err(|e| anyhow::anyhow!("{flag}: {e}"))?;
    Ok(limits::check(flag, flag, v, text)?)
}

/// A whole-number flag checked against its range ("1e7" reads as 10^7, so
/// that it meets the range, not a parse error).
pub fn count(flag: &str, text: &str) -> Result<usize> {
    let whole = || anyhow::anyhow!("{flag}: {text:?} is not a whole number");
    let v: f64 = text.trim().parse().map_err(|_| whole())?;
    limits::check(flag, flag, v, text)?;
    if v.fract() != 0.0 {
        return Err(whole());
    }
    Ok(v as usize)
}

/// A report as pretty JSON, keys and values in `sys`.
pub fn json<T: serde::Serialize>(r: &T, sys: System) -> Result<String> {
    let v = columns::json(serde_json::to_value(r)?, sys);
    Ok(serde_json::to_string_pretty(&v)? + "\n")
}

/// Name the flag in a solver error (whose text names the quantity only).
pub(crate) fn blame(flag: &str, e: impl std::fmt::Display) -> anyhow::Error {
    let e = e.to_string();
    if e.starts_with(&format!("{flag}:")) {
        anyhow::anyhow!(e)
    } else {
        anyhow::anyhow!("{flag}: {e}")
    }
}

/// A deflection flag that the tire can take: at most half its section height.
pub(crate) fn within_reach(flag: &str, text: &str, h: f64, solver: &LoadSolver) -> Result<()> {
    let h_max = solver.max_deflection();
    if h > h_max {
        let unit = units::unit_of(text, Dim::Length).unwrap_or("m");
        anyhow::bail!(
            "{flag}: {} is beyond half the section height of this tire ({:.4} {unit}): a linear shell says nothing beyond",
            text.trim(),
            units::to_unit(h_max, Dim::Length, unit)
        );
    }
    Ok(())
}

/// The end of `sweep` and `merge`: failure reasons, constraint counts, the
/// best design per objective and the best-ranked one (also in summary.json).
pub(crate) fn print_findings(s: &sweep::run::Summary) {
    for line in s.findings.lines() {
        crate::note!("{line}");
    }
    if let Some(id) = s.front_rank_1_design_id {
        crate::note!("front_rank 1 (nearest the ideal point): design {id}");
    }
}

/// A sweep (or merge) in which no design succeeded has no answer: an error
/// (exit 2) after the grouped reasons, its rows kept.
pub(crate) fn fail_if_none_ok(s: &sweep::run::Summary, dir: &std::path::Path) -> Result<()> {
    if s.designs_ok == 0 && s.designs_in_shard > 0 {
        anyhow::bail!(
            "every one of the {} designs failed (reasons above; each row of {} has its own in `status`)",
            s.designs_in_shard,
            dir.join("results.csv").display()
        );
    }
    Ok(())
}

/// `--format` of the single-design commands.
#[derive(Clone, Copy, Debug, ValueEnum)]
pub(crate) enum Format {
    Table,
    Json,
}

/// The flags of the commands that evaluate designs in batches (`sweep`,
/// `refine`).
#[derive(clap::Args, Debug)]
pub(crate) struct Workers {
    /// Worker threads (default: all cores).
    #[arg(long, allow_hyphen_values = true)]
    threads: Option<String>,
    #[arg(long, value_enum, default_value_t = Backend::Auto)]
    backend: Backend,
    /// Evaluate shard I of N (ids with id % N == I), into DIR/shard-I-of-N.
    #[arg(long, allow_hyphen_values = true)]
    shard: Option<String>,
    /// Shard count for Kubernetes Indexed Jobs (with JOB_COMPLETION_INDEX).
    #[arg(long, allow_hyphen_values = true)]
    shard_count: Option<String>,
}

impl Workers {
    /// The thread count and the shard (from the flags or the batch
    /// system's variables), checked.
    pub(super) fn resolve(&self) -> Result<(Option<usize>, Shard)> {
        let threads = self
            .threads
            .as_ref()
            .map(|t| count("--threads", t))
            .transpose()?;
        let shard_count = self
            .shard_count
            .as_ref()
            .map(|n| count("--shard-count", n))
            .transpose()?;
        let shard = match &self.shard {
            Some(s) => Shard::parse(s)?,
            None => Shard::from_env(&|k| std::env::var(k).ok(), shard_count)?,
        };
        Ok((threads, shard))
    }

    pub(super) fn assembler(&self) -> Result<Box<dyn crate::backend::assembly::Assembler>> {
        Ok(crate::backend::assembler_for(self.backend)?)
    }
}
