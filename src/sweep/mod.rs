//! Design sweeps (issue "Sweep engine"): sweep files, design spaces, batched
//! parallel evaluation in stages, resumable output, shards and their merge.

pub mod design;
pub mod run;
pub mod sensitivity;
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
    let hash = run::tire_hash(&spec);
    let mut merged: Option<Results> = None;
    let (mut seconds, mut threads, mut evaluated) = (0.0, 0, 0);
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
        match run::stored_tire_hash(d) {
            Some(h) if h == hash => {}
            Some(h) => bail_input!(
                "merge: {} was computed with another tire than {:?} is now (tire hash {h}, now {hash}): the table would mix two tires",
                d.display(),
                spec.tire_name
            ),
            None => bail_input!(
                "merge: {} has no {}, so its tire cannot be checked",
                d.display(),
                run::TIRE_HASH_FILE
            ),
        }
        // the shards' own figures (a shard without a summary did not finish)
        let sj = std::fs::read_to_string(d.join("summary.json")).with_context(|| {
            format!(
                "merge: {}: no summary.json (did the shard finish?)",
                d.display()
            )
        })?;
        let v: serde_json::Value = serde_json::from_str(&sj)
            .with_context(|| format!("merge: {}/summary.json", d.display()))?;
        seconds += v["seconds"].as_f64().unwrap_or(0.0);
        threads = threads.max(v["threads"].as_u64().unwrap_or(0) as usize);
        evaluated += v["designs_evaluated_this_run"].as_u64().unwrap_or(0) as usize;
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
    let mut files = crate::output::Outputs::new();
    files.create_dir(out)?;
    let all: Vec<usize> = (0..m.rows.len()).collect();
    files.write(&out.join("results.csv"), |tmp| m.write_rows_to(tmp, &all))?;
    files.bytes(&out.join("sweep.toml"), &text)?;
    files.bytes(&out.join(run::TIRE_HASH_FILE), format!("{hash}\n"))?;
    // seconds: the shards' compute time added up (not the wall time of a
    // parallel job); threads: the largest shard's
    run::finish(&spec, out, &m, files, |counts| Summary {
        shard: "merged".into(),
        designs_resumed: total,
        seconds,
        threads,
        designs_per_second: evaluated as f64 / seconds.max(1e-9),
        ..Summary::of(&spec, &out.join("sweep.toml"), counts)
    })
}
