//! Stage 2 on a backend that factors on its device
//! ([`crate::backend::assembly::stage::FACTOR`]): the linear designs'
//! harmonic blocks assembled and factored there, only the factors coming
//! back, and the compliance made of them (docs/model.md §8.3); on a backend
//! that also forms the compliance over the cells
//! ([`crate::backend::assembly::stage::COMPLIANCE`]), that of each
//! unilateral design's first contact grid too, and on one that solves the
//! contact there ([`crate::backend::assembly::stage::CONTACT`]), the contact
//! at a deflection-controlled first load case.

use super::batch::{InflatedDesign, Stage, backend_items, by_basis, contained, per_design};
use super::evaluate::Outcome;
use crate::backend::assembly::{Assembler, AssemblyJob, ContactJob, FactorJob, stage};
use crate::model::design::ModelError;
use crate::model::energy::{HarmonicMatrices, Scope};
use crate::solvers::contact::Grid;
use crate::solvers::contact::compliance::{BlockFactors, Compliance, load_matrix};
use crate::solvers::loading::{self, Ahead, Start, Tread};
use rayon::prelude::*;
use std::panic::{AssertUnwindSafe, catch_unwind};
use std::sync::Arc;
use std::time::Instant;

/// A design's stage-2 stiffness as stage 2 receives it.
pub enum Stiffness {
    /// The matrices (the CPU backend, the nonlinear mode, a retry).
    Matrices(Arc<HarmonicMatrices>),
    /// The blocks factored on a device, with the tread they were factored for.
    Factored(Box<Factored>),
}

/// A linear design's factors from the device, with the tread and load
/// vectors they were computed for, the grid of the cell compliance formed
/// there ([`BlockFactors::cells`]), if one was, and the deflection of the
/// contact solved on it ([`BlockFactors::contact`]), if one was.
pub struct Factored {
    pub tread: Tread,
    pub load: faer::Mat<f64>,
    pub factors: BlockFactors,
    pub first: Option<Grid>,
    pub h: Option<f64>,
}

impl Factored {
    /// The compliance of the factors (or the error of a block that was not
    /// positive definite). Made in stage 2, per design, where its lane
    /// buffers are recycled: made for a whole batch at once, fresh memory
    /// for every design cost the host more than the factoring it saved.
    pub fn compliance(
        self,
        n: usize,
        harmonics: usize,
    ) -> (Tread, Result<Compliance, ModelError>, Option<Ahead>) {
        let Factored {
            tread,
            load,
            factors,
            first,
            h,
        } = self;
        let c = Compliance::from_factors(n, harmonics, load, &factors);
        let ahead = first.map(|grid| Ahead {
            grid,
            cells: factors.cell_matrix(),
            contact: h
                .zip(factors.contact)
                .map(|(h, (solved, end))| (h, solved, end)),
        });
        (tread, c, ahead)
    }
}

/// A linear design's tread, the `[alpha beta]` load vectors of its
/// stations, and the grid of its first contact solve with, where the
/// device solves it, its deflection, intrusions and inverse springs: what
/// the device factors for.
struct TreadLoads {
    tread: Tread,
    load: faer::Mat<f64>,
    first: Option<Grid>,
    contact: Option<(f64, Vec<f64>, Vec<f64>)>,
}

/// The linear designs of a batch assembled and factored on the device:
/// each one's [`Tread`] first (CPU), then one device call per basis table
/// with the stations' load vectors; only the factors come back. A failed
/// call (an error, a panic, factors of the wrong shape or not finite) leaves
/// its designs to be assembled as any other, their blocks factored on the
/// CPU, counted in [`Stage::on_cpu`]. `start` is how the sweep's first load
/// case starts ([`Tread::first_grid`]: the grid whose cell compliance a
/// backend with [`stage::COMPLIANCE`] forms).
pub(crate) fn factor_on_device(
    asm: &dyn Assembler,
    pool: &rayon::ThreadPool,
    s: Stage<InflatedDesign>,
    start: Option<Start>,
) -> Stage<(InflatedDesign, Option<Stiffness>)> {
    let t0 = Instant::now();
    let stages = asm.device_stages();
    let start = start.filter(|_| stages.contains(&stage::COMPLIANCE));
    // the contact where its deflection is known ahead (not a load's search)
    let contact_h = match start {
        Some(Start::Deflection(h)) if stages.contains(&stage::CONTACT) => Some(h),
        _ => None,
    };
    // the tread and its load vectors, where the compliance is formed: the
    // same steps and messages as LoadSolver::with_matrices
    let mut s = pool.install(|| {
        per_design(s, "loading", |d: InflatedDesign| {
            if d.nonlinear.is_some() {
                return Ok((d, None));
            }
            let design = &d.prepared.design;
            let tread = Tread::new(design, &d.inflation).map_err(|e| e.to_string())?;
            let load = load_matrix(
                design.tire.model.meridional_terms,
                &tread.points,
                design.midline.half_length,
            );
            let first = start.and_then(|st| tread.first_grid(design, st));
            let small = |g: &&Grid| g.ns() * g.nt() <= asm.contact_cells();
            let contact = first.as_ref().filter(small).zip(contact_h).map(|(g, h)| {
                let (hx, springs) = tread.intrusions(g, h);
                (h, hx, springs.iter().map(|k| 1.0 / k).collect())
            });
            let t = TreadLoads {
                tread,
                load,
                first,
                contact,
            };
            Ok((d, Some(t)))
        })
    });
    let groups = by_basis(&s.items, |(d, t)| t.as_ref().map(|_| &d.prepared.basis));
    let mut factors: Vec<Option<BlockFactors>> = s.items.iter().map(|_| None).collect();
    for (basis, members) in &groups {
        let jobs: Vec<FactorJob> = members
            .iter()
            .map(|&i| {
                let (d, t) = s.items[i].as_ref().expect("ok items only");
                let design = &d.prepared.design;
                let t = t.as_ref().expect("a linear design");
                FactorJob {
                    assembly: AssemblyJob {
                        nodes: &design.nodes,
                        terms: loading::stage2_terms(design, d.prestress()),
                        scope: Scope::All,
                    },
                    harmonics: design.tire.model.harmonics,
                    load: &t.load,
                    cells: t.first.as_ref(),
                    contact: t
                        .contact
                        .as_ref()
                        .map(|(_, hx, inv_k)| ContactJob { hx, inv_k }),
                }
            })
            .collect();
        // each design's factors are checked below, one by one
        let called = catch_unwind(AssertUnwindSafe(|| asm.factor_batch(basis, &jobs)));
        match backend_items(asm.kind().name(), "factor sets", jobs.len(), called) {
            Ok(got) => {
                // a design whose factors are unusable alone goes to the CPU
                let name = asm.kind().name();
                for (&i, (f, j)) in members.iter().zip(got.into_iter().zip(&jobs)) {
                    let ms = j.load.ncols() / 2;
                    if f.usable(
                        basis.terms,
                        j.harmonics,
                        ms,
                        j.cell_count(),
                        j.contact.is_some(),
                    ) {
                        factors[i] = Some(f);
                    } else {
                        s.retries.push(format!(
                            "stage-2 factoring of design {}: {name} backend: its factors have the wrong shape or are not finite; factored on the CPU",
                            s.ids[i]
                        ));
                        s.on_cpu[i] = true;
                    }
                }
            }
            Err(why) => {
                let (first, last) = (s.ids[members[0]], s.ids[*members.last().expect("a member")]);
                s.retries.push(format!(
                    "stage-2 assembly and factoring of designs {first}..={last}: {why}; factored on the CPU"
                ));
                members.iter().for_each(|&i| s.on_cpu[i] = true);
            }
        }
    }
    let items: Vec<_> = pool.install(|| {
        std::mem::take(&mut s.items)
            .into_par_iter()
            .zip(factors)
            .map(|(it, f)| contained("loading", || factored(it, f)))
            .collect()
    });
    let factored = |it: &&Outcome<(InflatedDesign, Option<Stiffness>)>| match it {
        Ok((_, Some(Stiffness::Factored(f)))) => Some((f.first.is_some(), f.h.is_some())),
        _ => None,
    };
    let done: Vec<(bool, bool)> = items.iter().filter_map(|it| factored(&it)).collect();
    s.factored_on_device += done.len();
    s.cells_on_device += done.iter().filter(|c| c.0).count();
    s.contact_on_device += done.iter().filter(|c| c.1).count();
    s.times.factor += t0.elapsed().as_secs_f64();
    s.with(items)
}

/// A linear design with its device factors (a design without them is left
/// to be assembled).
fn factored(
    it: Outcome<(InflatedDesign, Option<TreadLoads>)>,
    f: Option<BlockFactors>,
) -> Outcome<(InflatedDesign, Option<Stiffness>)> {
    let (d, tread) = it?;
    let done = match (tread, f) {
        (Some(t), Some(factors)) => {
            // the contact's deflection where one was solved
            let h = t.contact.filter(|_| factors.contact.is_some()).map(|c| c.0);
            Some(Stiffness::Factored(Box::new(Factored {
                tread: t.tread,
                load: t.load,
                factors,
                first: t.first,
                h,
            })))
        }
        _ => None,
    };
    Ok((d, done))
}
