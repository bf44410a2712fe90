//! The batch assembly seam between the model and the backends.
//!
//! A sweep evaluates designs in batches and in stages (README "Architecture"):
//! *prepare* (tire -> midline, laminate, node tables; CPU), *assemble* (the
//! integrands of MODEL.md A5 at the quadrature points, for every design of
//! the batch at once: the backend's job), *solve* (faer, rayon over designs).
//! Stage 1 -> prestress -> stage 2 means two assembly passes per batch: one
//! with [`crate::inflation::STAGE1_TERMS`], one with each design's
//! [`crate::loading::stage2_terms`]. An [`Assembler`] computes, for each job,
//! exactly what [`energy::assemble`] computes for it.

use crate::basis::BasisTables;
use crate::energy::{self, EnergyTerms, HarmonicMatrices, NodeTable, Scope};
use rayon::prelude::*;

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

/// Assembles the harmonic matrices of a batch of designs that share one
/// basis table.
pub trait Assembler: Send + Sync {
    /// `"cpu"` or `"gpu"`.
    fn backend(&self) -> &'static str;
    /// The device used (adapter name for a GPU, `"cpu"` otherwise).
    fn device(&self) -> String;
    /// The matrices of each job, in job order.
    fn assemble_batch(
        &self,
        basis: &BasisTables,
        jobs: &[AssemblyJob<'_>],
    ) -> Result<Vec<HarmonicMatrices>, AssemblyError>;
}

/// The CPU reference backend: [`energy::assemble`] for each job, rayon over
/// the jobs (faer sequential inside each).
#[derive(Clone, Copy, Debug, Default)]
pub struct Cpu;

impl Assembler for Cpu {
    fn backend(&self) -> &'static str {
        "cpu"
    }

    fn device(&self) -> String {
        "cpu".into()
    }

    fn assemble_batch(
        &self,
        basis: &BasisTables,
        jobs: &[AssemblyJob<'_>],
    ) -> Result<Vec<HarmonicMatrices>, AssemblyError> {
        Ok(jobs
            .par_iter()
            .map(|j| energy::assemble(basis, j.nodes, &j.terms, j.scope))
            .collect())
    }
}
