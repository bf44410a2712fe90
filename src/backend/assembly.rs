//! The batch assembly seam between the model and the backends.
//!
//! A sweep evaluates designs in batches and in stages (docs/architecture.md):
//! *prepare* (tire -> midline, laminate, node tables; CPU), *assemble* (the
//! integrands of docs/model.md §6 at the quadrature points, for every design of
//! the batch at once: the backend's job), *solve* (faer, rayon over designs).
//! Stage 1 -> prestress -> stage 2 means two assembly passes per batch: one
//! with [`crate::solvers::inflation::STAGE1_TERMS`], one with each design's
//! [`crate::solvers::loading::stage2_terms`]. An [`Assembler`] computes, for each job,
//! what [`energy::assemble`] computes for it, to round-off.

use crate::model::basis::BasisTables;
use crate::model::energy::{self, EnergyTerms, HarmonicMatrices, NodeTable, Scope};
use rayon::prelude::*;
use std::sync::Arc;

/// One design's assembly: its node tables, energy terms and scope.
#[derive(Clone, Copy, Debug)]
pub struct AssemblyJob<'a> {
    pub nodes: &'a NodeTable,
    pub terms: EnergyTerms<'a>,
    pub scope: Scope,
}

/// A backend failure (lost device, out of memory, validation): the batch
/// it names can be retried elsewhere, its designs are not lost.
#[derive(Debug, Clone, thiserror::Error)]
#[error("{backend} backend: {message}")]
pub struct AssemblyError {
    pub backend: String,
    pub message: String,
}

/// Which kind of backend an [`Assembler`] is (`summary.json` `backend`).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Kind {
    Cpu,
    Gpu,
}

impl Kind {
    pub fn name(self) -> &'static str {
        match self {
            Kind::Cpu => "cpu",
            Kind::Gpu => "gpu",
        }
    }
}

/// Assembles the harmonic matrices of a batch of designs that share one
/// basis table.
pub trait Assembler: Send + Sync {
    /// The kind of backend (the CPU path is also the fallback of the others).
    fn kind(&self) -> Kind;
    /// The device used (adapter name for a GPU, `"cpu"` otherwise).
    fn device(&self) -> String;
    /// The matrices of each job, in job order (jobs with identical inputs
    /// may share one set: a design's matrices are read, never changed).
    fn assemble_batch(
        &self,
        basis: &BasisTables,
        jobs: &[AssemblyJob<'_>],
    ) -> Result<Vec<Arc<HarmonicMatrices>>, AssemblyError>;
}

/// The CPU reference backend: [`energy::assemble`] for each job, rayon over
/// the jobs (faer sequential inside each), except that designs differing only
/// in pressure are assembled twice per group and interpolated
/// ([`pressure_groups`]: the README sweep's six pressures per crown angle and
/// ply count cost two assemblies instead of six).
#[derive(Clone, Copy, Debug, Default)]
pub struct Cpu;

impl Assembler for Cpu {
    fn kind(&self) -> Kind {
        Kind::Cpu
    }

    fn device(&self) -> String {
        "cpu".into()
    }

    fn assemble_batch(
        &self,
        basis: &BasisTables,
        jobs: &[AssemblyJob<'_>],
    ) -> Result<Vec<Arc<HarmonicMatrices>>, AssemblyError> {
        let groups = pressure_groups(jobs);
        let mut out: Vec<Option<Arc<HarmonicMatrices>>> = jobs.iter().map(|_| None).collect();
        let done: Vec<Vec<(usize, Arc<HarmonicMatrices>)>> = groups
            .par_iter()
            .map(|g| assemble_group(basis, jobs, g))
            .collect();
        for (i, m) in done.into_iter().flatten() {
            out[i] = Some(m);
        }
        Ok(out
            .into_iter()
            .map(|m| m.expect("every job is in a group"))
            .collect())
    }
}

/// Jobs that differ only in pressure: the same nodes (midline and laminate)
/// and scope, with prestress in proportion to the pressure (the inflated
/// state of the linear model is, A5.2). Their matrices are affine in the
/// pressure, `K(p) = K_e + p K_1` (A5.2, A5.3), so two assemblies give all
/// of them.
fn same_design(a: &AssemblyJob<'_>, b: &AssemblyJob<'_>) -> bool {
    a.scope == b.scope && a.nodes.same_as(b.nodes)
}

/// Whether `b`'s energy terms are `a`'s scaled by the ratio of their
/// pressures (prestress to 1e-12 of its largest value).
fn in_proportion(a: &EnergyTerms<'_>, b: &EnergyTerms<'_>) -> bool {
    match (a.prestress, b.prestress) {
        (None, None) => a.pressure_v2 == b.pressure_v2,
        (Some(na), Some(nb)) if a.pressure_v2 != 0.0 && na.len() == nb.len() => {
            let t = b.pressure_v2 / a.pressure_v2;
            let scale = na.iter().flatten().fold(0.0f64, |m, v| m.max(v.abs()));
            na.iter()
                .flatten()
                .zip(nb.iter().flatten())
                .all(|(x, y)| (t * x - y).abs() <= 1e-12 * scale)
        }
        _ => false,
    }
}

/// The batch in groups of [`same_design`] jobs in proportion to the group's
/// first (job order kept within each group).
fn pressure_groups(jobs: &[AssemblyJob<'_>]) -> Vec<Vec<usize>> {
    let mut groups: Vec<Vec<usize>> = vec![];
    for (i, j) in jobs.iter().enumerate() {
        let first = |g: &Vec<usize>| &jobs[g[0]];
        match groups
            .iter_mut()
            .find(|g| same_design(first(g), j) && in_proportion(&first(g).terms, &j.terms))
        {
            Some(g) => g.push(i),
            None => groups.push(vec![i]),
        }
    }
    groups
}

/// The matrices of one [`pressure_groups`] group: identical terms are
/// assembled once and shared (a stage-1 batch: every pressure of a design);
/// otherwise the lowest and the highest pressure are assembled and the
/// others interpolated between them (round-off of the order of the
/// assembly's own).
fn assemble_group(
    basis: &BasisTables,
    jobs: &[AssemblyJob<'_>],
    g: &[usize],
) -> Vec<(usize, Arc<HarmonicMatrices>)> {
    let run = |i: usize| {
        Arc::new(energy::assemble(
            basis,
            jobs[i].nodes,
            &jobs[i].terms,
            jobs[i].scope,
        ))
    };
    let p = |i: usize| jobs[i].terms.pressure_v2;
    if g.len() < 3 && g.iter().any(|&i| p(i) != p(g[0])) {
        return g.iter().map(|&i| (i, run(i))).collect();
    }
    let lo = *g
        .iter()
        .min_by(|&&a, &&b| p(a).total_cmp(&p(b)))
        .expect("a job");
    let hi = *g
        .iter()
        .max_by(|&&a, &&b| p(a).total_cmp(&p(b)))
        .expect("a job");
    let (ka, kb) = (run(lo), if p(hi) == p(lo) { None } else { Some(run(hi)) });
    g.iter()
        .map(|&i| {
            let m = match &kb {
                None => ka.clone(),
                Some(kb) if i == hi => kb.clone(),
                Some(_) if i == lo => ka.clone(),
                Some(kb) => Arc::new(ka.between(kb, (p(i) - p(lo)) / (p(hi) - p(lo)))),
            };
            (i, m)
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::model::design::Design;
    use crate::model::tire::Tire;
    use crate::solvers::inflation::{self, STAGE1_TERMS};

    /// Largest entry difference over the largest entry, every matrix.
    fn relative_difference(a: &HarmonicMatrices, b: &HarmonicMatrices) -> f64 {
        let pairs = std::iter::once((&a.p0_cos, &b.p0_cos)).chain(a.p.iter().zip(&b.p));
        pairs
            .map(|(x, y)| {
                let scale = y.norm_max();
                if scale == 0.0 {
                    x.norm_max()
                } else {
                    (x - y).norm_max() / scale
                }
            })
            .fold(0.0, f64::max)
    }

    /// Five pressures of one design (the stage-2 terms of each, from its own
    /// inflation) form one group, and the matrices interpolated between the
    /// lowest and the highest equal those assembled directly; a design with
    /// another laminate, and terms out of proportion, are groups of their
    /// own; the identical stage-1 jobs are one group.
    #[test]
    fn pressure_variants_interpolate_to_their_direct_assembly() {
        let base = Tire::load("cooper-8.00-14").unwrap();
        let basis = BasisTables::new(base.model.meridional_terms, base.model.quadrature_points);
        let build = |f: &dyn Fn(&mut Tire)| {
            let mut t = base.clone();
            f(&mut t);
            let d = Design::new(&t, &basis).unwrap();
            let inf = inflation::inflate(&d, &basis).unwrap();
            (d, inf)
        };
        let mut built: Vec<_> = [0.6, 0.9, 1.0, 1.4, 2.1]
            .iter()
            .map(|&s| build(&|t: &mut Tire| t.pressure *= s))
            .collect();
        built.push(build(&|t: &mut Tire| t.plies.cord_modulus *= 1.3));
        let mut jobs: Vec<AssemblyJob> = built
            .iter()
            .map(|(d, inf)| AssemblyJob {
                nodes: &d.nodes,
                terms: EnergyTerms {
                    prestress: Some(&inf.n0),
                    pressure_v2: d.tire.pressure,
                },
                scope: Scope::All,
            })
            .collect();
        // the prestress of the first design at the second's pressure
        jobs.push(AssemblyJob {
            terms: EnergyTerms {
                prestress: Some(&built[0].1.n0),
                pressure_v2: built[1].0.tire.pressure,
            },
            ..jobs[0]
        });
        let stage1 = |i: usize| AssemblyJob {
            nodes: &built[i].0.nodes,
            terms: STAGE1_TERMS,
            scope: Scope::Axisymmetric,
        };
        jobs.extend([stage1(0), stage1(3), stage1(4)]);
        assert_eq!(
            pressure_groups(&jobs),
            vec![vec![0, 1, 2, 3, 4], vec![5], vec![6], vec![7, 8, 9]]
        );
        let got = Cpu.assemble_batch(&basis, &jobs).unwrap();
        let mut worst: f64 = 0.0;
        for (m, j) in got.iter().zip(&jobs) {
            let direct = energy::assemble(&basis, j.nodes, &j.terms, j.scope);
            worst = worst.max(relative_difference(m, &direct));
        }
        assert!(worst < 1e-13, "{worst:e}");
        // the prestress does change the matrices (the test would pass
        // trivially otherwise)
        assert!(relative_difference(&got[0], &got[4]) > 1e-3);
    }
}
