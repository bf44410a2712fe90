//! What the page adds to the sweep's own tables: the footprint and midline
//! pictures of front designs (solved again, as the sweep solved them), the
//! Sobol indices of a Saltelli sweep, and the shifts that `refine` found.

use super::data::{Page, Picture, Refine, Sensitivity};
use crate::model::error::Result;
use crate::report::columns;
use crate::study::sweep::evaluate::{Cache, design_report};
use crate::study::sweep::spec::{Method, SweepSpec};
use crate::study::sweep::tally::FrontRow;
use crate::study::sweep::{folder, refine, sensitivity, space::Space, table};
use rayon::prelude::*;
use std::path::Path;

/// Lengths in tenths of a millimetre and pressures in hundreds of pascals,
/// as whole numbers: plenty for a picture, a third of the bytes of SI text.
const LENGTH_STEP: f64 = 1e-4;
const PRESSURE_STEP: f64 = 100.0;

fn steps(v: impl IntoIterator<Item = f64>, step: f64) -> Vec<i64> {
    v.into_iter().map(|x| (x / step).round() as i64).collect()
}

impl Picture {
    fn of(r: &crate::solvers::loading::LoadReport) -> Picture {
        let loaded: Vec<_> = r.footprint.iter().filter(|c| c.pressure_Pa > 0.0).collect();
        let (dx, dy) = crate::report::plot::cell_half_sizes_in(&r.footprint);
        let in_steps = crate::model::units::IN / LENGTH_STEP;
        let m = &r.midline;
        let l = |v: &[f64]| steps(v.iter().copied(), LENGTH_STEP);
        Picture {
            x: steps(loaded.iter().map(|c| c.x_m), LENGTH_STEP),
            y: steps(loaded.iter().map(|c| c.y_m), LENGTH_STEP),
            p: steps(loaded.iter().map(|c| c.pressure_Pa), PRESSURE_STEP),
            half: [
                (dx * in_steps * 10.0).round() / 10.0,
                (dy * in_steps * 10.0).round() / 10.0,
            ],
            z: l(&m.z_m),
            rho: l(&m.rho_m),
            z1: l(&m.z_deformed_m),
            rho1: l(&m.rho_deformed_m),
        }
    }
}

/// The pictures of the `count` front designs nearest the ideal point
/// (front_rank order), solved in parallel; a design that fails now (it did
/// not in the sweep) is named in the note.
pub(crate) fn add_pictures(
    page: &mut Page,
    dir: &Path,
    spec: &SweepSpec,
    front: &[FrontRow],
    count: usize,
) {
    let mut order: Vec<&FrontRow> = front.iter().collect();
    order.sort_by_key(|r| (r.rank, r.id));
    order.truncate(count);
    if order.is_empty() {
        return;
    }
    let unchanged =
        folder::stored_tire_hash(dir).is_some_and(|h| folder::tire_hash_matches(spec, &h));
    if !unchanged {
        page.pictures_note = format!(
            "No pictures: the tire {:?} has changed since the sweep ran (its tire.hash differs), so they would not show these rows.",
            spec.tire_name
        );
        return;
    }
    let space = Space::new(spec);
    let cache = Cache::default();
    let solved: Vec<(usize, Result<Picture, String>)> = order
        .par_iter()
        .map(|r| {
            let table = spec.tire_table(&space.values(spec, r.id));
            let p = design_report(spec, table, &cache)
                .map(|rep| Picture::of(&rep))
                .map_err(|e| e.to_string());
            (r.id, p)
        })
        .collect();
    let mut failed = vec![];
    for (id, p) in solved {
        match p {
            Ok(p) => {
                page.pictures.insert(id, p);
            }
            Err(e) => failed.push(format!("design {id}: {e}")),
        }
    }
    let mut note = vec![];
    if front.len() > order.len() {
        note.push(format!(
            "Pictures are computed for the {} front designs nearest the ideal point (front_rank 1 to {}) of {}; `tiresweep report --pictures N` draws more.",
            order.len(),
            order.last().map_or(0, |r| r.rank),
            front.len()
        ));
    }
    if !failed.is_empty() {
        note.push(format!(
            "Solved again without success: {}.",
            failed.join("; ")
        ));
    }
    page.pictures_note = note.join(" ");
}

/// Bootstrap resamples for the page's intervals (as `tiresweep sensitivity`).
const RESAMPLES: usize = 1000;

pub(crate) fn add_sensitivity(page: &mut Page, dir: &Path, spec: &SweepSpec) {
    if spec.method != Method::Saltelli {
        return;
    }
    page.sensitivity = Some(match sensitivity::Study::read(dir, &[], RESAMPLES) {
        Ok(s) => Sensitivity {
            rows: s.rows(),
            note: format!(
                "{} base rows ({} dropped: a design of the row failed), 95 % bootstrap intervals over {RESAMPLES} resamples",
                s.base_rows - s.failed_rows,
                s.failed_rows
            ),
            constant: s.constant,
        },
        Err(e) => Sensitivity {
            rows: vec![],
            constant: vec![],
            note: format!("no indices: {e}"),
        },
    });
}

pub(crate) fn add_refine(page: &mut Page, dir: &Path, spec: &SweepSpec) -> Result<()> {
    let summary_path = dir.join(refine::REFINE_DIR).join("summary.json");
    let front_path = dir.join("pareto-nonlinear.csv");
    if !summary_path.is_file() || !front_path.is_file() {
        return Ok(());
    }
    let summary = serde_json::from_str(&std::fs::read_to_string(&summary_path)?)?;
    let t = table::Results::read(&front_path)?;
    let objectives: Vec<String> = spec.objectives.iter().map(|o| o.0.clone()).collect();
    let cell = |r: &Vec<String>, c: usize| r[c].parse::<f64>().unwrap_or(f64::NAN);
    let mode = |suffix: &str| -> Result<Vec<Vec<f64>>> {
        objectives
            .iter()
            .map(|o| {
                let c = columns::output(o, spec.units);
                let k = t.col(&format!("{}_{suffix}", c.name))?;
                Ok(t.rows.iter().map(|r| c.si(cell(r, k))).collect())
            })
            .collect()
    };
    let (rank, rank_linear) = (t.col("front_rank")?, t.col("front_rank_linear")?);
    page.refine = Some(Refine {
        summary,
        ids: t.ids()?,
        rank: t.rows.iter().map(|r| cell(r, rank)).collect(),
        rank_linear: t.rows.iter().map(|r| cell(r, rank_linear)).collect(),
        linear: mode("linear")?,
        nonlinear: mode("nonlinear")?,
        objectives,
    });
    Ok(())
}
