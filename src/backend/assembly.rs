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
use crate::solvers::contact::compliance::BlockFactors;
use crate::solvers::contact::{Grid, MAX_ITERATIONS, active_set};
use faer::Mat;
use rayon::prelude::*;
use std::sync::Arc;

/// One design's assembly: its node tables, energy terms and scope.
#[derive(Clone, Copy, Debug)]
pub struct AssemblyJob<'a> {
    pub nodes: &'a NodeTable,
    pub terms: EnergyTerms<'a>,
    pub scope: Scope,
}

/// One design's stage-2 assembly for a backend that also factors its
/// harmonic blocks (docs/model.md §8.3), with what the factoring needs: the
/// design's harmonics and the `[alpha beta]` load vectors of its tread
/// stations ([`crate::solvers::contact::compliance::load_matrix`]); and,
/// for a backend that also forms the compliance over the cells
/// ([`stage::COMPLIANCE`]), the grid to form it on (its cells are the
/// stations `1..=ns` of the load vectors' `ns + 2`).
#[derive(Clone, Copy, Debug)]
pub struct FactorJob<'a> {
    pub assembly: AssemblyJob<'a>,
    pub harmonics: usize,
    pub load: &'a Mat<f64>,
    pub cells: Option<&'a Grid>,
    /// With `cells`, for a backend that also solves the contact on them
    /// ([`stage::CONTACT`]): the solve's intrusions and inverse springs.
    /// Then the cell compliance stays on the device and the solve comes
    /// back instead.
    pub contact: Option<ContactJob<'a>>,
}

/// The unilateral contact of a design on its grid's cells (i-major, as the
/// cell compliance): the rigid intrusions `H_x` of the plane at the solve's
/// deflection and the inverse spring stiffnesses `1 / k` (docs/model.md
/// §8.2-8.4).
#[derive(Clone, Copy, Debug)]
pub struct ContactJob<'a> {
    pub hx: &'a [f64],
    pub inv_k: &'a [f64],
}

impl FactorJob<'_> {
    /// The cells of its grid (0 without one).
    pub fn cell_count(&self) -> usize {
        self.cells.map_or(0, |g| g.ns() * g.nt())
    }
}

/// The names of the stages a backend can run on its device
/// (`summary.json` `device_stages`).
pub mod stage {
    /// Both assemblies (docs/model.md §6).
    pub const ASSEMBLE: &str = "assemble";
    /// The stage-2 harmonic blocks factored and the s-blocks formed where
    /// they were assembled (docs/model.md §8.3).
    pub const FACTOR: &str = "factor";
    /// The compliance over the cells of each design's first contact grid,
    /// formed from the s-blocks where they were (docs/model.md §8.3).
    pub const COMPLIANCE: &str = "compliance";
    /// The unilateral contact on that grid at the first deflection of a
    /// deflection-controlled load case (docs/model.md §8.4).
    pub const CONTACT: &str = "contact";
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
    /// The stages this backend runs on its device ([`stage`]); none for
    /// the CPU, whose work is all host work.
    fn device_stages(&self) -> &'static [&'static str] {
        &[]
    }
    /// The most cells a grid may have for this backend to solve its contact
    /// where it formed its compliance ([`stage::CONTACT`]); larger grids
    /// are solved on the host.
    fn contact_cells(&self) -> usize {
        usize::MAX
    }
    /// Device seconds so far per device stage, from the adapter's
    /// timestamps: empty where they are not measured (the CPU, an adapter
    /// without timestamp queries).
    fn device_seconds(&self) -> Vec<(&'static str, f64)> {
        vec![]
    }
    /// Each job assembled and its blocks factored, in job order: on the
    /// device, only the factors coming back, for a backend whose
    /// [`Assembler::device_stages`] include [`stage::FACTOR`]. By default
    /// (the CPU) this backend's matrices and [`BlockFactors::of`] (with
    /// [`BlockFactors::with_cells`] where a job has a grid, and
    /// [`active_set`] on them where it has a contact), the reference
    /// the device's are tested against; a sweep on the CPU backend factors
    /// in stage 2 instead, with its vector lanes.
    fn factor_batch(
        &self,
        basis: &BasisTables,
        jobs: &[FactorJob<'_>],
    ) -> Result<Vec<BlockFactors>, AssemblyError> {
        let assembly: Vec<AssemblyJob> = jobs.iter().map(|j| j.assembly).collect();
        let m = self.assemble_batch(basis, &assembly)?;
        Ok(m.iter()
            .zip(jobs)
            .map(|(m, j)| {
                let f = BlockFactors::of(m, j.harmonics, j.load);
                let Some(g) = j.cells else { return f };
                let mut f = f.with_cells(m.terms, j.harmonics, j.load, [g.ns(), g.nt()], g.dtheta);
                if let (Some(k), Some(c)) = (j.contact, f.cell_matrix()) {
                    f.contact = Some(active_set(&c, k.hx, k.inv_k, MAX_ITERATIONS));
                    f.cells.clear();
                }
                f
            })
            .collect())
    }
}

/// The CPU reference backend: [`energy::assemble`] for each job, rayon over
/// the jobs (faer sequential inside each); identical jobs once ([`groups`]).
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
        let groups = groups(jobs);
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

/// Jobs with the same nodes (midline and laminate), scope and energy terms:
/// a stage-1 batch gives every pressure of a design the same terms.
fn same_job(a: &AssemblyJob<'_>, b: &AssemblyJob<'_>) -> bool {
    a.scope == b.scope
        && a.nodes.same_as(b.nodes)
        && a.terms.pressure_v2 == b.terms.pressure_v2
        && a.terms.prestress == b.terms.prestress
}

/// The batch in groups of [`same_job`] jobs (job order kept within each).
/// Jobs that differ in anything, pressure included, are assembled each from
/// its own terms, so that a design's matrices depend on that design alone,
/// never on which designs share its batch: a sweep writes the same bytes on
/// any thread count and in any shard. (Interpolating between the lowest and
/// highest pressure of a batch, `K(p) = K_e + p K_1`, was about 10 % faster
/// on pressure grids, but its round-off followed the batch.)
fn groups(jobs: &[AssemblyJob<'_>]) -> Vec<Vec<usize>> {
    let mut groups: Vec<Vec<usize>> = vec![];
    for (i, j) in jobs.iter().enumerate() {
        match groups.iter_mut().find(|g| same_job(&jobs[g[0]], j)) {
            Some(g) => g.push(i),
            None => groups.push(vec![i]),
        }
    }
    groups
}

/// The matrices of one [`groups`] group: assembled once, shared.
fn assemble_group(
    basis: &BasisTables,
    jobs: &[AssemblyJob<'_>],
    g: &[usize],
) -> Vec<(usize, Arc<HarmonicMatrices>)> {
    let j = &jobs[g[0]];
    let m = Arc::new(energy::assemble(basis, j.nodes, &j.terms, j.scope));
    g.iter().map(|&i| (i, m.clone())).collect()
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
    /// inflation) are five groups, each assembled as it would be alone (to
    /// the bit); the identical stage-1 jobs of three of them are one group;
    /// the same batch in another order gives the same matrices.
    #[test]
    fn each_design_is_assembled_as_alone_and_identical_jobs_once() {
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
            groups(&jobs),
            vec![
                vec![0],
                vec![1],
                vec![2],
                vec![3],
                vec![4],
                vec![5],
                vec![6],
                vec![7, 8, 9]
            ]
        );
        let got = Cpu.assemble_batch(&basis, &jobs).unwrap();
        for (m, j) in got.iter().zip(&jobs) {
            let direct = energy::assemble(&basis, j.nodes, &j.terms, j.scope);
            assert_eq!(relative_difference(m, &direct), 0.0);
        }
        // a batch of other designs, in another order: the same bits
        let alone = Cpu.assemble_batch(&basis, &[jobs[3], jobs[0]]).unwrap();
        assert_eq!(relative_difference(&alone[0], &got[3]), 0.0);
        assert_eq!(relative_difference(&alone[1], &got[0]), 0.0);
        // the prestress does change the matrices (the test would pass
        // trivially otherwise)
        assert!(relative_difference(&got[0], &got[4]) > 1e-3);
    }
}
