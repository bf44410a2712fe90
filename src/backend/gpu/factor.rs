//! Wrapper of `shaders/factor.wgsl`: the stage-2 harmonic blocks of a
//! batch factored where they were assembled (docs/model.md §8.3).
//!
//! Per chunk of jobs, one submission: the assembly dispatches of
//! [`GpuAssembler::encode_assembly`], then `blocks`, `factor`, `forward` and
//! `dots` over the products the assembly left on the device. What comes
//! back is what a [`crate::solvers::contact::compliance::Compliance`] keeps
//! ([`BlockFactors`]), never the matrices; where the jobs have grids, the
//! `cells` pass of [`super::compliance`] follows in the same submission and
//! their cell compliance comes back too. Jobs are run in groups of equal
//! harmonics, station count and theta cells (one group in most sweeps), in
//! job order.

use super::assemble::{Assembly, check_job};
use super::compliance::{self, Cells, cell_count};
use super::contact::{self, Contact};
use super::context::Context;
use crate::backend::assembly::{AssemblyError, AssemblyJob, FactorJob};
use crate::model::basis::BasisTables;
use crate::model::energy::Scope;
use crate::solvers::contact::compliance::BlockFactors;
use bytemuck::{Pod, Zeroable};
use std::sync::Mutex;

/// The shader source.
pub(crate) const SOURCE: &str = include_str!("../../../shaders/factor.wgsl");

/// Upper bound on the largest buffer of one chunk (the z vectors).
const FACTOR_BUDGET: u64 = 256 << 20;

/// `FParams` of the shader (uniform, 16 bytes).
#[repr(C)]
#[derive(Clone, Copy, Debug, Pod, Zeroable)]
struct FParams {
    designs: u32,
    terms: u32,
    nk: u32,
    ms: u32,
}

const _: () = assert!(std::mem::size_of::<FParams>() == 16);

/// The structs uploaded to the shader (checked against it by a test).
#[cfg(test)]
pub(crate) const LAYOUTS: &[(&str, usize, usize)] =
    &[("FParams", std::mem::size_of::<FParams>(), 4)];

/// The shape of one design's factors: N terms, nk = K + 1 harmonics, ms
/// stations, and nt theta cells of its grid (0: no cell compliance).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
struct Shape {
    n: usize,
    nk: usize,
    ms: usize,
    nt: usize,
    /// The contact solved on the cells (their compliance then stays).
    contact: bool,
}

impl Shape {
    /// f64 values per design of L, z, S and C (the [`BlockFactors`] layout;
    /// the contact's scratch is C's size).
    fn per_design(self) -> [usize; 4] {
        let Shape { n, nk, ms, nt, .. } = self;
        let np = cell_count(ms, nt);
        [
            nk * (3 * n) * (3 * n + 1) / 2,
            nk * 6 * n * ms,
            nk * 4 * ms * ms,
            np * np,
        ]
    }

    /// f64 values per design of what comes back of the cells: C, or the
    /// contact solved on them.
    fn cells_back(self) -> usize {
        let np = cell_count(self.ms, self.nt);
        match self.contact {
            true => contact::read_back(np),
            false => np * np,
        }
    }

    /// Bytes per design of everything the chunk reads back (flags included).
    fn bytes_per_design(self) -> u64 {
        let [l, z, s, _] = self.per_design();
        ((l + z + s + self.cells_back()) * 8 + self.nk * 4) as u64
    }
}

/// Buffers sized for a chunk of `designs` designs of one [`Shape`]
/// (the bind group is made per chunk: it binds the assembly's products).
struct Buffers {
    designs: usize,
    shape: Shape,
    params: wgpu::Buffer,
    load: wgpu::Buffer,
    blk: wgpu::Buffer,
    z: wgpu::Buffer,
    sb: wgpu::Buffer,
    bad: wgpu::Buffer,
    /// The cell compliance (the compliance stage writes it).
    cells: wgpu::Buffer,
    staging: wgpu::Buffer,
}

/// The factor stage's pipelines and reusable buffers.
pub(crate) struct Factorer {
    layout: wgpu::BindGroupLayout,
    blocks: wgpu::ComputePipeline,
    factor: wgpu::ComputePipeline,
    forward: wgpu::ComputePipeline,
    dots: wgpu::ComputePipeline,
    buffers: Mutex<Option<Buffers>>,
    /// The cell compliance's passes, recorded after `dots`.
    cells: Cells,
    /// The contact's pass, recorded after those.
    contact: Contact,
}

fn make_buffers(ctx: &Context, designs: usize, shape: Shape) -> Buffers {
    use wgpu::BufferUsages as U;
    let [l, z, s, c] = shape.per_design();
    let out = U::STORAGE | U::COPY_SRC;
    Buffers {
        designs,
        shape,
        params: ctx.buffer("factor params", 16, U::UNIFORM | U::COPY_DST),
        load: ctx.buffer(
            "load",
            designs * 6 * shape.n * shape.ms * 8,
            U::STORAGE | U::COPY_DST,
        ),
        blk: ctx.buffer("blocks", designs * l * 8, out),
        z: ctx.buffer("z", designs * z * 8, out),
        sb: ctx.buffer("s-blocks", designs * s * 8, out),
        bad: ctx.buffer("flags", designs * shape.nk * 4, out),
        cells: ctx.buffer("cell compliance", designs * c * 8, out),
        staging: ctx.buffer(
            "factor staging",
            designs * shape.bytes_per_design() as usize,
            U::MAP_READ | U::COPY_DST,
        ),
    }
}

/// Most designs per chunk of `shape` within the limits and the budget.
fn capacity(ctx: &Context, basis: &BasisTables, shape: Shape) -> usize {
    let assembly = Assembly::chunk_capacity(ctx, basis.terms, basis.points());
    factor_capacity(ctx.bind_limit(), ctx.limits.max_buffer_size, shape).min(assembly)
}

/// Most designs per factor chunk of `shape` when no bound buffer may exceed
/// `bind` bytes (nor the budget) and the read-back buffer, which holds
/// them all, `buffer` bytes; at least one.
fn factor_capacity(bind: u64, buffer: u64, shape: Shape) -> usize {
    let largest = shape.per_design().into_iter().max().unwrap_or(1) as u64 * 8;
    let bound = bind.min(FACTOR_BUDGET) / largest.max(1);
    let staged = buffer / shape.bytes_per_design().max(1);
    bound.min(staged).max(1) as usize
}

/// Designs per device submission of the factor stage (assembly included)
/// for N terms, nq nodes, K harmonics, ms stations and nt theta cells on
/// an adapter whose bindings may be `bind` bytes and buffers `buffer`
/// bytes: what `gpu-info` reports.
pub(super) fn chunk_designs(
    [bind, buffer]: [u64; 2],
    [n, nq, harmonics, ms, nt]: [usize; 5],
) -> usize {
    let shape = Shape {
        n,
        nk: harmonics + 1,
        ms,
        nt,
        contact: true,
    };
    factor_capacity(bind, buffer, shape).min(super::assemble::capacity(bind, n, nq))
}

impl Factorer {
    /// Compile the pipelines (inside the caller's validation scope).
    pub(super) fn new(ctx: &Context) -> Factorer {
        let (layout, p) = ctx.pipelines(
            "factor.wgsl",
            SOURCE,
            &[true, true, false, false, false, false],
            &["blocks", "factor", "forward", "dots"],
        );
        let [blocks, factor, forward, dots]: [wgpu::ComputePipeline; 4] =
            p.try_into().expect("four pipelines");
        Factorer {
            layout,
            blocks,
            factor,
            forward,
            dots,
            buffers: Mutex::new(None),
            cells: Cells::new(ctx),
            contact: Contact::new(ctx),
        }
    }

    /// Drop the buffers (after a failure: they may be its cause).
    pub(super) fn forget_buffers(&self) {
        *self.buffers.lock().unwrap_or_else(|p| p.into_inner()) = None;
        self.cells.forget_buffers();
        self.contact.forget_buffers();
    }

    /// Every job assembled and factored, only the factors read back, in
    /// job order (`forget` drops every kernel's buffers after a failure).
    pub(super) fn factor_batch(
        &self,
        ctx: &Context,
        asm: &Assembly,
        basis: &BasisTables,
        jobs: &[FactorJob<'_>],
        forget: &dyn Fn(),
    ) -> Result<Vec<BlockFactors>, AssemblyError> {
        let fail = |what, message| ctx.batch_error(jobs.len(), what, message);
        let n = basis.terms;
        for (i, j) in jobs.iter().enumerate() {
            check_job(basis, &j.assembly).map_err(|m| fail(format!("job {i}"), m))?;
            // the axisymmetric scope leaves the blocks' products unwritten
            if j.assembly.scope != Scope::All {
                return Err(fail(
                    format!("job {i}"),
                    "only stage 2 (every harmonic) is factored, not the axisymmetric scope".into(),
                ));
            }
            if j.load.nrows() != 3 * n || j.load.ncols() % 2 != 0 || j.load.ncols() == 0 {
                return Err(fail(
                    format!("job {i}"),
                    format!(
                        "load vectors are {} x {}, not 3N = {} rows by an even number of columns",
                        j.load.nrows(),
                        j.load.ncols(),
                        3 * n
                    ),
                ));
            }
            if j.contact.is_some() && j.cells.is_none() {
                return Err(fail(format!("job {i}"), "a contact without a grid".into()));
            }
            if let Some(g) = j.cells {
                let np = g.ns() * g.nt();
                let contact_fits = j.contact.is_none_or(|k| {
                    k.hx.len() == np && k.inv_k.len() == np && np <= contact::MAX_CELLS
                });
                if g.ns() + 2 != j.load.ncols() / 2 || g.nt() == 0 || !contact_fits {
                    return Err(fail(
                        format!("job {i}"),
                        format!(
                            "its grid of {} x {} cells does not fit its {} stations (or its \
                             contact's intrusions and springs, on at most {} cells)",
                            g.ns(),
                            g.nt(),
                            j.load.ncols() / 2,
                            contact::MAX_CELLS,
                        ),
                    ));
                }
            }
        }
        if jobs.is_empty() {
            return Ok(vec![]);
        }
        if n == 0 || basis.points() == 0 {
            return Err(fail("the basis".into(), "no terms or no nodes".into()));
        }
        if let Some(f) = ctx.failure() {
            return Err(fail("before the first dispatch".into(), f));
        }
        let mut shapes: Vec<(Shape, Vec<usize>)> = vec![];
        for (i, j) in jobs.iter().enumerate() {
            let s = Shape {
                n,
                nk: j.harmonics + 1,
                ms: j.load.ncols() / 2,
                nt: j.cells.map_or(0, |g| g.nt()),
                contact: j.contact.is_some(),
            };
            match shapes.iter_mut().find(|g| g.0 == s) {
                Some(g) => g.1.push(i),
                None => shapes.push((s, vec![i])),
            }
        }
        let mut out: Vec<Option<BlockFactors>> = jobs.iter().map(|_| None).collect();
        for (shape, members) in &shapes {
            let cap = capacity(ctx, basis, *shape).min(ctx.max_chunk);
            // a failing chunk is named by the caller's job indices
            let failed = |r: std::ops::Range<usize>, message| {
                let what = format!("jobs {}..={}", members[r.start], members[r.end - 1]);
                fail(what, message)
            };
            let got = ctx.chunked(members.len(), cap, failed, forget, |range| {
                let chunk: Vec<&FactorJob> = members[range].iter().map(|&i| &jobs[i]).collect();
                self.run_chunk(ctx, asm, basis, &chunk, *shape)
            })?;
            for (&i, f) in members.iter().zip(got) {
                out[i] = Some(f);
            }
        }
        Ok(out
            .into_iter()
            .map(|f| f.expect("every job is in a shape group"))
            .collect())
    }

    /// One chunk: assembly, the four factor dispatches and, with grids, the
    /// cells passes and the contact pass in one submission (timer slots 0-1
    /// the assembly's, 2-5 the factoring's, 6-7 the cells', 8 the contact's).
    fn run_chunk(
        &self,
        ctx: &Context,
        asm: &Assembly,
        basis: &BasisTables,
        jobs: &[&FactorJob<'_>],
        shape: Shape,
    ) -> Result<Vec<BlockFactors>, String> {
        let assembly: Vec<AssemblyJob> = jobs.iter().map(|j| j.assembly).collect();
        let mut aslot = asm.buffers.lock().unwrap_or_else(|p| p.into_inner());
        let timer = ctx.timer.lock().unwrap_or_else(|p| p.into_inner());
        let mut enc = asm.encode(ctx, basis, &assembly, &mut aslot, timer.as_ref())?;
        let products = &aslot.as_ref().expect("encode made the buffers").out;
        let mut fslot = self.buffers.lock().unwrap_or_else(|p| p.into_inner());
        let fits = fslot
            .as_ref()
            .is_some_and(|b| b.shape == shape && b.designs >= jobs.len());
        if !fits {
            let cap = capacity(ctx, basis, shape).min(ctx.max_chunk);
            let want = jobs.len().next_power_of_two().min(cap).max(jobs.len());
            *fslot = None;
            *fslot = Some(make_buffers(ctx, want, shape));
        }
        let b = fslot.as_ref().expect("buffers were just made");
        let Shape {
            n,
            nk,
            ms,
            nt,
            contact,
        } = shape;
        let loads: Vec<f64> = jobs
            .iter()
            .flat_map(|j| j.load.col_iter().flat_map(|c| c.iter().copied()))
            .collect();
        let params = FParams {
            designs: jobs.len() as u32,
            terms: n as u32,
            nk: nk as u32,
            ms: ms as u32,
        };
        ctx.queue
            .write_buffer(&b.params, 0, bytemuck::bytes_of(&params));
        ctx.queue
            .write_buffer(&b.load, 0, bytemuck::cast_slice(&loads));
        let bind = ctx.bind(
            "factor",
            &self.layout,
            &[&b.params, products, &b.load, &b.blk, &b.z, &b.sb, &b.bad],
        );
        let slots = jobs.len() * nk;
        let [l, z, s, c] = shape.per_design();
        let passes = [
            (&self.blocks, ctx.grid(jobs.len() * l)?),
            // one workgroup per block
            (&self.factor, ctx.workgroups(slots)?),
            (&self.forward, ctx.grid(slots * 2 * ms)?),
            (&self.dots, ctx.grid(slots * 4 * ms * ms)?),
        ];
        ctx.passes(&mut enc, &bind, &passes, timer.as_ref(), 2);
        let d = jobs.len();
        let sizes = [
            (&b.blk, d * l * 8),
            (&b.z, d * z * 8),
            (&b.sb, d * s * 8),
            (&b.bad, d * nk * 4),
        ];
        let mut at = 0u64;
        for (src, bytes) in sizes {
            enc.copy_buffer_to_buffer(src, 0, &b.staging, at, bytes as u64);
            at += bytes as u64;
        }
        let mut stages = vec![0, 0, 1, 1, 1, 1];
        let np = cell_count(ms, nt);
        let room = b.designs;
        if nt > 0 {
            let t = (timer.as_ref(), stages.len() as u32);
            let dims = [nk, ms, nt];
            self.cells
                .encode(ctx, &mut enc, (&b.sb, &b.cells), jobs, dims, room, t)?;
            stages.extend([2; compliance::PASSES]);
        }
        if contact {
            let t = (timer.as_ref(), stages.len() as u32);
            let into = (&b.staging, at);
            at += self
                .contact
                .encode(ctx, &mut enc, &b.cells, jobs, (np, room), t, into)?;
            stages.push(3);
        } else if nt > 0 {
            enc.copy_buffer_to_buffer(&b.cells, 0, &b.staging, at, (d * c * 8) as u64);
            at += (d * c * 8) as u64;
        }
        if let Some(t) = timer.as_ref() {
            t.resolve(&mut enc, stages.len() as u32);
        }
        ctx.queue.submit([enc.finish()]);
        let bytes = ctx.read_back(&b.staging, at)?;
        ctx.add_device_seconds(timer.as_ref(), &stages);
        // each design's arrays straight from the bytes read back
        let (lb, rest) = bytes.split_at(d * l * 8);
        let (zb, rest) = rest.split_at(d * z * 8);
        let (sbb, rest) = rest.split_at(d * s * 8);
        let (flags, cb) = rest.split_at(d * nk * 4);
        let bad: Vec<u32> = bytemuck::pod_collect_to_vec(flags);
        let part = |b: &[u8], per: usize, i: usize| -> Vec<f64> {
            bytemuck::pod_collect_to_vec(&b[i * per * 8..(i + 1) * per * 8])
        };
        Ok((0..d)
            .map(|i| BlockFactors {
                l: part(lb, l, i),
                z: part(zb, z, i),
                s: part(sbb, s, i),
                bad: bad[i * nk..(i + 1) * nk].iter().map(|&f| f != 0).collect(),
                cells: if contact { vec![] } else { part(cb, c, i) },
                contact: contact.then(|| contact::solved(cb, d, np, i)),
            })
            .collect())
    }
}
