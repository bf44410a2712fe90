//! Design sweeps (issue "Sweep engine"): sweep files, design spaces, batched
//! parallel evaluation in stages, resumable output, shards and their merge.

pub mod run;
pub mod space;
pub mod spec;
pub mod stages;
pub mod table;

use crate::bail_input;
use crate::error::{Context, Result};
use run::Summary;
use spec::SweepSpec;
use std::path::{Path, PathBuf};
use table::Results;

/// Read a sweep file, validated against the outputs it may name.
pub fn load_spec(path: &Path) -> Result<SweepSpec> {
    let text = std::fs::read_to_string(path)
        .with_context(|| format!("cannot read sweep file {}", path.display()))?;
    spec_from_text(&text).with_context(|| format!("sweep file {}", path.display()))
}

fn spec_from_text(text: &str) -> Result<SweepSpec> {
    let with_obstacle = text
        .parse::<toml::Table>()
        .is_ok_and(|t| t.contains_key("obstacle"));
    SweepSpec::from_str(text, &run::output_names(with_obstacle))
}

/// Unite shard outputs: every design id exactly once, then the front anew.
pub fn merge(dirs: &[PathBuf], out: &Path) -> Result<Summary> {
    if dirs.is_empty() {
        bail_input!("merge: give the shard directories");
    }
    let text = std::fs::read_to_string(dirs[0].join("sweep.toml")).with_context(|| {
        format!(
            "{}: no sweep.toml (not a sweep output directory?)",
            dirs[0].display()
        )
    })?;
    let spec = spec_from_text(&text)?;
    let mut merged: Option<Results> = None;
    for d in dirs {
        let t = std::fs::read_to_string(d.join("sweep.toml"))
            .with_context(|| format!("{}: no sweep.toml", d.display()))?;
        if t != text {
            bail_input!(
                "{} was made by a different sweep file than {}",
                d.display(),
                dirs[0].display()
            );
        }
        let r = Results::read(&d.join("results.csv"))?;
        match &mut merged {
            None => merged = Some(r),
            Some(m) => {
                if m.columns != r.columns {
                    bail_input!("{}: columns differ from {}", d.display(), dirs[0].display());
                }
                m.rows.extend(r.rows);
            }
        }
    }
    let mut m = merged.expect("at least one directory");
    let ids = m.ids()?;
    let total = spec.total();
    let mut seen = vec![0usize; total];
    for &id in &ids {
        if id >= total {
            bail_input!("merge: design_id {id} is outside the sweep's {total} designs");
        }
        seen[id] += 1;
    }
    if let Some(id) = seen.iter().position(|&n| n > 1) {
        bail_input!("merge: design_id {id} appears {} times", seen[id]);
    }
    let missing: Vec<usize> = (0..total).filter(|&i| seen[i] == 0).collect();
    if !missing.is_empty() {
        bail_input!(
            "merge: {} of {total} designs are missing (first: {:?}); run the missing shards (with --resume to finish one)",
            missing.len(),
            &missing[..missing.len().min(10)]
        );
    }
    // rows by design id
    let mut order: Vec<usize> = (0..m.rows.len()).collect();
    order.sort_by_key(|&r| ids[r]);
    m.rows = order
        .into_iter()
        .map(|r| std::mem::take(&mut m.rows[r]))
        .collect();
    std::fs::create_dir_all(out).with_context(|| format!("cannot create {}", out.display()))?;
    let all: Vec<usize> = (0..m.rows.len()).collect();
    m.write_rows(&out.join("results.csv"), &all)?;
    crate::output::write_atomic(&out.join("sweep.toml"), &text)?;
    run::finish(&spec, out, &m, |counts| Summary {
        shard: "merged".into(),
        designs_resumed: total,
        ..Summary::of(&spec, &out.join("sweep.toml"), counts)
    })
}
