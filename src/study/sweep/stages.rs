//! The staged batch evaluation of a sweep (docs/architecture.md): a batch
//! of designs flows through
//!
//! [`prepare`] (tire table -> [`Tire`], [`Design`]; CPU, rayon) ->
//! [`assemble_stage1`] (the backend, whole batch) -> [`solve_stage1`]
//! (inflation, rayon) -> [`assemble_stage2`] (the backend, whole batch, each
//! design's own prestress) -> [`solve_stage2`] (compliance, contact, report,
//! obstacle; rayon) -> [`rows`].
//!
//! Every stage takes the previous stage's [`Stage`] by value and keeps one
//! [`Outcome`] per design: a design that fails (an error or a panic, caught
//! per design) carries its message to its row while the others go on. A
//! backend failure of a whole batch ([`AssemblyError`], a panic, or matrices
//! of the wrong shape or not finite) is retried design by design on the CPU
//! backend and recorded in [`Stage::retries`].
//!
//! [`Pipeline::run`] keeps two batches in flight when the backend is not the
//! CPU: the front of batch i+1 (prepare, both assemblies, inflation) on its
//! own thread, which waits for the device there, while the pool solves stage
//! 2 of batch i. On the CPU backend both would compete for the same cores, so
//! it runs the stages one batch after the other (measured, README
//! "Performance").

pub use super::batch::{InflatedDesign, PreparedDesign, Stage, StageTimes, caught, in_design};
use super::batch::{backend_items, by_basis, contained, per_design};
use super::evaluate::{Cache, DesignError, Outcome, design_outputs};
use super::factored::{Stiffness, factor_on_device};
use super::space::Space;
use super::spec::{LoadCase, SweepSpec};
use super::table;
use crate::backend::Kind;
use crate::backend::assembly::{self, Assembler, AssemblyJob, stage};
use crate::model::basis::BasisTables;
use crate::model::design::Design;
use crate::model::energy::{HarmonicMatrices, Scope};
use crate::model::error::Result;
use crate::model::tire::{Kinematics, Tire};
use crate::solvers::inflation;
use crate::solvers::loading::{self, LoadSolver, Start};
use crate::solvers::nonlinear::{self, NonlinearSolver, ShellModel};
use rayon::prelude::*;
use std::panic::{AssertUnwindSafe, catch_unwind};
use std::sync::Arc;
use std::time::Instant;

/// A design with its stage-1 matrices ([`inflation::STAGE1_TERMS`]; the
/// designs that differ only in pressure share them).
pub(crate) struct Stage1Ready {
    pub prepared: PreparedDesign,
    pub matrices: Arc<HarmonicMatrices>,
}

/// An inflated design with its stage-2 stiffness ([`loading::stage2_terms`]).
pub struct Stage2Ready {
    pub inflated: InflatedDesign,
    pub stiffness: Stiffness,
}

pub(crate) type PreparedBatch = Stage<PreparedDesign>;
pub(crate) type Stage1Batch = Stage<Stage1Ready>;
pub(crate) type InflatedBatch = Stage<InflatedDesign>;
pub(crate) type Stage2Batch = Stage<Stage2Ready>;
/// The output values of each design, in [`super::outputs::output_names`] order.
pub(crate) type SolvedBatch = Stage<Vec<f64>>;

/// Stage 0: the designs of `ids` from the sweep's base tire and axes.
pub fn prepare(spec: &SweepSpec, space: &Space, cache: &Cache, ids: &[usize]) -> PreparedBatch {
    let t0 = Instant::now();
    let values: Vec<Vec<toml::Value>> = ids.iter().map(|&id| space.values(spec, id)).collect();
    let items = values
        .par_iter()
        .map(|v| contained("prepare", || prepare_one(spec, cache, v)))
        .collect();
    Stage {
        ids: ids.to_vec(),
        values,
        on_cpu: vec![false; ids.len()],
        factored_on_device: 0,
        cells_on_device: 0,
        contact_on_device: 0,
        items,
        retries: vec![],
        times: StageTimes {
            prepare: t0.elapsed().as_secs_f64(),
            ..StageTimes::default()
        },
    }
}

/// The same steps and messages as [`super::evaluate::evaluate`].
fn prepare_one(spec: &SweepSpec, cache: &Cache, values: &[toml::Value]) -> Outcome<PreparedDesign> {
    let t = Tire::from_table(spec.tire_table(values)).map_err(|e| e.to_string())?;
    let basis = cache.basis(t.model.meridional_terms, t.model.quadrature_points);
    let design = Design::with_midline(&t, &basis, cache.midline(&t)?).map_err(|e| e.to_string())?;
    Ok(PreparedDesign { design, basis })
}

/// Whether `m` has the shape of an assembly with basis `b` and only finite
/// entries (what a backend must return; anything else is retried).
fn well_formed(m: &HarmonicMatrices, b: &BasisTables) -> bool {
    let nd = 3 * b.terms;
    // column slices: an indexed (i, j) scan with bounds checks cost 1.5 %
    // of a CPU sweep
    let ok = |x: &faer::Mat<f64>| {
        x.nrows() == nd && x.ncols() == nd && x.col_iter().all(|c| c.iter().all(|v| v.is_finite()))
    };
    m.terms == b.terms && ok(&m.p0_cos) && m.p.iter().all(ok)
}

/// The backend's matrices for `jobs`, or why the batch failed. The CPU
/// backend computes in the sweep's pool; any other waits for its device on
/// the calling thread, not on a pool worker.
fn try_backend(
    asm: &dyn Assembler,
    pool: &rayon::ThreadPool,
    basis: &BasisTables,
    jobs: &[AssemblyJob<'_>],
) -> std::result::Result<Vec<Arc<HarmonicMatrices>>, String> {
    let call = || catch_unwind(AssertUnwindSafe(|| asm.assemble_batch(basis, jobs)));
    let r = if asm.kind() == Kind::Cpu {
        pool.install(call)
    } else {
        call()
    };
    let name = asm.kind().name();
    let v = backend_items(name, "matrices", jobs.len(), r)?;
    // the CPU backend is what a retry would run: its matrices are not checked
    if asm.kind() == Kind::Cpu {
        return Ok(v);
    }
    match v.iter().position(|m| !well_formed(m, basis)) {
        Some(i) => Err(format!(
            "{name} backend: the matrices of design {i} of the batch have the wrong shape or are not finite"
        )),
        None => Ok(v),
    }
}

/// Assemble the designs still ok, one backend call per basis table; a failed
/// call is retried design by design on the CPU backend (a design whose
/// assembly panics there too gets that as its error).
fn assemble<T: Send, U: Send>(
    asm: &dyn Assembler,
    pool: &rayon::ThreadPool,
    mut s: Stage<T>,
    stage: &'static str,
    job: impl Fn(&T) -> Option<(&Arc<BasisTables>, AssemblyJob<'_>)> + Sync,
    join: impl Fn(T, Option<Arc<HarmonicMatrices>>) -> U + Sync,
) -> Stage<U> {
    let t0 = Instant::now();
    let mut matrices: Vec<Option<Outcome<Arc<HarmonicMatrices>>>> =
        s.items.iter().map(|_| None).collect();
    // groups of designs sharing one basis table (one group in most sweeps);
    // a design without a job is joined without matrices
    let groups = by_basis(&s.items, |x| job(x).map(|j| j.0));
    for (basis, members) in &groups {
        let jobs: Vec<AssemblyJob> = members
            .iter()
            .map(|&i| {
                job(s.items[i].as_ref().expect("ok items only"))
                    .expect("a job")
                    .1
            })
            .collect();
        let got = match try_backend(asm, pool, basis, &jobs) {
            Ok(v) => v.into_iter().map(Ok).collect(),
            Err(why) => {
                let (first, last) = (s.ids[members[0]], s.ids[*members.last().expect("a member")]);
                s.retries.push(format!(
                    "{stage} of designs {first}..={last}: {why}; retried on the CPU"
                ));
                members.iter().for_each(|&i| s.on_cpu[i] = true);
                let one = |j: &AssemblyJob| {
                    contained(stage, || {
                        let mut v = assembly::Cpu
                            .assemble_batch(basis, std::slice::from_ref(j))
                            .map_err(|e| e.to_string())?;
                        Ok(v.pop().expect("one job, one matrix set"))
                    })
                };
                pool.install(|| jobs.par_iter().map(one).collect::<Vec<_>>())
            }
        };
        for (&i, m) in members.iter().zip(got) {
            matrices[i] = Some(m);
        }
    }
    let items = std::mem::take(&mut s.items)
        .into_iter()
        .zip(matrices)
        .map(|(it, m)| {
            let x = it?;
            Ok(join(x, m.transpose()?))
        })
        .collect();
    s.times.assemble += t0.elapsed().as_secs_f64();
    s.with(items)
}

/// Stage-1 assembly ([`inflation::STAGE1_TERMS`], k = 0 only) of a batch.
pub(crate) fn assemble_stage1(
    asm: &dyn Assembler,
    pool: &rayon::ThreadPool,
    s: PreparedBatch,
) -> Stage1Batch {
    assemble(
        asm,
        pool,
        s,
        "stage-1 assembly",
        |p: &PreparedDesign| {
            Some((
                &p.basis,
                AssemblyJob {
                    nodes: &p.design.nodes,
                    terms: inflation::STAGE1_TERMS,
                    scope: Scope::Axisymmetric,
                },
            ))
        },
        |prepared, matrices| Stage1Ready {
            prepared,
            matrices: matrices.expect("every design has a stage-1 job"),
        },
    )
}

/// Stage 1 of every design: the inflated state and its prestress.
pub(crate) fn solve_stage1(s: Stage1Batch) -> InflatedBatch {
    let t0 = Instant::now();
    let mut out = per_design(s, "inflation", |r: Stage1Ready| {
        let (d, b) = (&r.prepared.design, &r.prepared.basis);
        let inflation = inflation::inflate_with(d, b, &r.matrices).map_err(|e| e.to_string())?;
        // the nonlinear mode's own stage 1 (docs/model.md §11.4), from the
        // batch's linear inflation
        let nonlinear = match d.tire.model.kinematics {
            Kinematics::Linear => None,
            Kinematics::Nonlinear => {
                Some(nonlinear::solve::inflate_from(d, b, &inflation).map_err(|e| e.to_string())?)
            }
        };
        Ok(InflatedDesign {
            prepared: r.prepared,
            inflation,
            nonlinear,
        })
    });
    out.times.inflate += t0.elapsed().as_secs_f64();
    out
}

/// Stage-2 assembly of a batch, each design with its own prestress
/// ([`loading::stage2_terms`]), every harmonic. On a backend that factors
/// on its device, the linear designs' blocks are factored there too
/// ([`factor_on_device`]); the other designs get their matrices.
pub(crate) fn assemble_stage2(
    asm: &dyn Assembler,
    pool: &rayon::ThreadPool,
    s: InflatedBatch,
    spec: &SweepSpec,
) -> Stage2Batch {
    let s = if asm.device_stages().contains(&stage::FACTOR) {
        let start = spec.loads.first().map(|c| match *c {
            LoadCase::Deflection(h) => Start::Deflection(h),
            LoadCase::Load(_) => Start::Load,
        });
        factor_on_device(asm, pool, s, start)
    } else {
        let mut s = s;
        let items = std::mem::take(&mut s.items);
        s.with(items.into_iter().map(|it| it.map(|d| (d, None))).collect())
    };
    // what the device factored needs no matrices
    assemble(
        asm,
        pool,
        s,
        "stage-2 assembly",
        |(d, done): &(InflatedDesign, Option<Stiffness>)| {
            done.is_none().then(|| {
                (
                    &d.prepared.basis,
                    AssemblyJob {
                        nodes: &d.prepared.design.nodes,
                        terms: loading::stage2_terms(&d.prepared.design, d.prestress()),
                        scope: Scope::All,
                    },
                )
            })
        },
        |(inflated, done), matrices| Stage2Ready {
            inflated,
            stiffness: done.unwrap_or_else(|| {
                Stiffness::Matrices(matrices.expect("a design without factors was assembled"))
            }),
        },
    )
}

/// Stage 2 of every design (compliance, contact at the sweep's load case,
/// report, obstacle traversal): its output values. `tick` is called once
/// per design finished.
pub(crate) fn solve_stage2(
    spec: &SweepSpec,
    s: Stage2Batch,
    tick: &(dyn Fn() + Sync),
) -> SolvedBatch {
    let t0 = Instant::now();
    // the designs that failed earlier are done too
    s.items.iter().filter(|it| it.is_err()).for_each(|_| tick());
    let mut out = per_design(s, "loading", |r: Stage2Ready| {
        let InflatedDesign {
            prepared,
            inflation,
            nonlinear,
        } = r.inflated;
        // either mode from the batch's stage-2 matrices (the nonlinear
        // one's are about its own inflated state)
        let design = &prepared.design;
        let model = match (nonlinear, r.stiffness) {
            (None, Stiffness::Matrices(m)) => {
                LoadSolver::with_matrices(design, inflation, &m).map(ShellModel::Linear)
            }
            (None, Stiffness::Factored(f)) => {
                let m = &design.tire.model;
                let (tread, compliance, first) = f.compliance(m.meridional_terms, m.harmonics);
                LoadSolver::with_compliance(design, inflation, tread, compliance, first)
                    .map(ShellModel::Linear)
            }
            (Some(nl), Stiffness::Matrices(m)) => {
                NonlinearSolver::with_matrices(design, &prepared.basis, nl, &m)
                    .map(|s| ShellModel::Nonlinear(Box::new(s)))
            }
            (Some(_), Stiffness::Factored(_)) => {
                unreachable!("only linear designs are factored on a device")
            }
        };
        let out = model
            .map_err(|e| DesignError::Failed(e.to_string()))
            .and_then(|solver| {
                let v = design_outputs(spec, &design.tire, &solver)?;
                // a contact solved on the device that was not the answer
                let missed = matches!(&solver, ShellModel::Linear(s) if s.missed_ahead());
                Ok((v, missed))
            });
        tick();
        out
    });
    out.times.solve += t0.elapsed().as_secs_f64();
    let items = std::mem::take(&mut out.items);
    let items = items
        .into_iter()
        .zip(out.on_cpu.iter_mut())
        .map(|(it, on_cpu)| {
            it.map(|(v, missed)| {
                *on_cpu |= missed;
                v
            })
        })
        .collect();
    out.with(items)
}

/// The results.csv lines of a solved batch, in id order (formatted in
/// parallel: on the main thread the pool would wait, 1.5 % of a sweep).
pub fn rows(spec: &SweepSpec, s: &SolvedBatch, ncols: usize) -> Vec<String> {
    s.ids
        .par_iter()
        .zip(&s.values)
        .zip(&s.items)
        .map(|((&id, v), r)| table::row_line(spec, id, v, r, ncols))
        .collect()
}

/// A sweep's staged evaluation: the stages with what they share.
#[derive(Clone, Copy)]
pub struct Pipeline<'a> {
    pub spec: &'a SweepSpec,
    pub space: &'a Space,
    pub cache: &'a Cache,
    pub assembler: &'a dyn Assembler,
    pub pool: &'a rayon::ThreadPool,
    /// Called once per design solved (progress).
    pub tick: &'a (dyn Fn() + Sync),
    /// Keep two batches in flight ([`Pipeline::overlap_for`]).
    pub overlap: bool,
}

impl<'a> Pipeline<'a> {
    /// The stages of `spec`'s designs on `assembler` in `pool`, `tick` once
    /// per design solved; two batches in flight where the backend gains
    /// ([`Pipeline::overlap_for`]).
    pub fn new(
        spec: &'a SweepSpec,
        space: &'a Space,
        cache: &'a Cache,
        assembler: &'a dyn Assembler,
        pool: &'a rayon::ThreadPool,
        tick: &'a (dyn Fn() + Sync),
    ) -> Pipeline<'a> {
        Pipeline {
            spec,
            space,
            cache,
            assembler,
            pool,
            tick,
            overlap: Self::overlap_for(assembler),
        }
    }

    /// Whether to keep two batches in flight with this backend: not on the
    /// CPU (see the module notes).
    pub(crate) fn overlap_for(assembler: &dyn Assembler) -> bool {
        assembler.kind() != Kind::Cpu
    }

    /// Prepare, both assemblies and inflation of one batch.
    pub fn front(&self, ids: &[usize]) -> Stage2Batch {
        let p = self
            .pool
            .install(|| prepare(self.spec, self.space, self.cache, ids));
        let a1 = assemble_stage1(self.assembler, self.pool, p);
        let inf = self.pool.install(|| solve_stage1(a1));
        assemble_stage2(self.assembler, self.pool, inf, self.spec)
    }

    /// The results.csv lines of a solved batch ([`rows`], in the pool).
    pub fn rows(&self, s: &SolvedBatch, ncols: usize) -> Vec<String> {
        self.pool.install(|| rows(self.spec, s, ncols))
    }

    /// Stage 2 of one batch.
    pub fn back(&self, s: Stage2Batch) -> SolvedBatch {
        self.pool.install(|| solve_stage2(self.spec, s, self.tick))
    }

    /// One batch through every stage.
    pub fn evaluate(&self, ids: &[usize]) -> SolvedBatch {
        self.back(self.front(ids))
    }

    /// Every batch through the stages, in order; `sink` gets each solved
    /// batch in batch order (and may stop the run with an error).
    pub fn run<'b>(
        &self,
        batches: impl IntoIterator<Item = &'b [usize]>,
        mut sink: impl FnMut(SolvedBatch) -> Result<()>,
    ) -> Result<()> {
        if !self.overlap {
            for ids in batches {
                sink(self.evaluate(ids))?;
            }
            return Ok(());
        }
        std::thread::scope(|scope| {
            let mut pending: Option<Stage2Batch> = None;
            for ids in batches {
                let next = scope.spawn(move || self.front(ids));
                if let Some(prev) = pending.take() {
                    sink(self.back(prev))?;
                }
                let next = next.join().unwrap_or_else(|p| std::panic::resume_unwind(p));
                pending = Some(next);
            }
            if let Some(prev) = pending {
                sink(self.back(prev))?;
            }
            Ok(())
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::model::energy;

    fn stage<T>(items: Vec<Outcome<T>>) -> Stage<T> {
        Stage {
            ids: (0..items.len()).collect(),
            values: items.iter().map(|_| vec![]).collect(),
            on_cpu: vec![false; items.len()],
            factored_on_device: 0,
            cells_on_device: 0,
            contact_on_device: 0,
            items,
            retries: vec![],
            times: StageTimes::default(),
        }
    }

    #[test]
    fn a_panic_in_one_design_is_its_error_and_the_others_go_on() {
        let s = stage(vec![Ok(1), Ok(2), Err("earlier".into()), Ok(4)]);
        let out = per_design(s, "loading", |x: i32| {
            if x == 2 {
                panic!("index out of bounds");
            }
            Ok(x * 10)
        });
        assert_eq!(
            out.items,
            vec![
                Ok(10),
                Err(DesignError::Panicked {
                    stage: Some("loading"),
                    message: "index out of bounds".into()
                }),
                Err("earlier".into()),
                Ok(40)
            ]
        );
    }

    #[test]
    fn a_design_whose_assembly_panics_fails_alone_after_the_cpu_retry() {
        let tire = Tire::load(crate::model::tire::DEFAULT_TIRE).unwrap();
        let basis = Arc::new(BasisTables::new(
            tire.model.meridional_terms,
            tire.model.quadrature_points,
        ));
        let design = Design::new(&tire, &basis).unwrap();
        let mut broken = design.clone();
        // fewer nodes than quadrature points: energy::assemble indexes past the end
        broken.nodes.points.truncate(3);
        let items = [design.clone(), broken, design.clone()]
            .into_iter()
            .map(|design| {
                Ok(PreparedDesign {
                    design,
                    basis: basis.clone(),
                })
            })
            .collect();
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(2)
            .build()
            .unwrap();
        let out = assemble_stage1(&assembly::Cpu, &pool, stage(items));
        assert_eq!(out.retries.len(), 1);
        assert!(
            out.retries[0].starts_with("stage-1 assembly of designs 0..=2: cpu backend panicked"),
            "{}",
            out.retries[0]
        );
        let direct = energy::assemble(
            &basis,
            &design.nodes,
            &inflation::STAGE1_TERMS,
            Scope::Axisymmetric,
        );
        for i in [0, 2] {
            let m = &out.items[i].as_ref().unwrap().matrices;
            assert_eq!(m.p0_cos, direct.p0_cos, "design {i}");
        }
        let e = out.items[1].as_ref().err().unwrap().to_string();
        assert!(
            e.starts_with(
                "stage-1 assembly: internal error (panic) in this design: index out of bounds"
            ),
            "{e}"
        );
    }
}
