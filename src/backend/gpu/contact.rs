//! Wrapper of `shaders/contact.wgsl`: the unilateral contact of each
//! design's first grid on the cell compliance the compliance stage left on
//! the device (docs/model.md §8.4), recorded into the factor stage's
//! submission ([`super::factor`]); only the forces, `C F` and three scalars
//! a design come back.

use super::context::{Context, Reused};
use super::timing::Timer;
use crate::backend::assembly::FactorJob;
use crate::solvers::contact::{SetEnd, Solved};
use bytemuck::{Pod, Zeroable};

/// The shader source.
pub(crate) const SOURCE: &str = include_str!("../../../shaders/contact.wgsl");

/// `KParams` of the shader (uniform, 16 bytes).
#[repr(C)]
#[derive(Clone, Copy, Debug, Pod, Zeroable)]
struct KParams {
    designs: u32,
    np: u32,
    pad0: u32,
    pad1: u32,
}

const _: () = assert!(std::mem::size_of::<KParams>() == 16);

/// The structs uploaded to the shader (checked against it by a test).
#[cfg(test)]
pub(crate) const LAYOUTS: &[(&str, usize, usize)] =
    &[("KParams", std::mem::size_of::<KParams>(), 4)];

/// Active-set iterations on the device, a dispatch each: a design not
/// settled after them is finished on the CPU (which allows
/// [`crate::solvers::contact::MAX_ITERATIONS`]; the shipped sweeps settle in
/// 3-6).
pub(super) const ITERATIONS: usize = 16;

/// The most cells a grid may have for its contact to be solved on the
/// device: one workgroup per design factors the set's matrix, and on Mesa's
/// llvmpipe no invocation may loop more than 65,535 times in all (the
/// default grid has 192 cells, an iteration about 16,000 loop steps).
pub(crate) const MAX_CELLS: usize = 256;

/// f64 values read back per design of np cells: F, C F, the solves'
/// vectors (read with them: one copy, not one per design), and iterations,
/// state, dF/dH and a pad.
pub(super) fn read_back(np: usize) -> usize {
    4 * np + 4
}

/// Buffers for a chunk of `designs` designs of `np` cells.
struct Buffers {
    designs: usize,
    np: usize,
    params: wgpu::Buffer,
    kin: wgpu::Buffer,
    a: wgpu::Buffer,
    vecs: wgpu::Buffer,
    idx: wgpu::Buffer,
    res: wgpu::Buffer,
}

/// The contact pipeline and its reusable buffers.
pub(super) struct Contact {
    layout: wgpu::BindGroupLayout,
    pipeline: wgpu::ComputePipeline,
    buffers: Reused<Buffers>,
}

impl Contact {
    /// Compile the pipeline (inside the caller's validation scope).
    pub(super) fn new(ctx: &Context) -> Contact {
        let (layout, mut p) = ctx.pipelines(
            "contact.wgsl",
            SOURCE,
            &[true, true, false, false, false, false],
            &["contact"],
        );
        Contact {
            layout,
            pipeline: p.pop().expect("one pipeline"),
            buffers: Reused::new(),
        }
    }

    /// Drop the buffers (after a failure: they may be its cause).
    pub(super) fn forget_buffers(&self) {
        self.buffers.forget();
    }

    /// Record the contact pass of `jobs` (np cells each) over their cell
    /// compliance `c` (timer slot `slot`) and the copy of what comes back
    /// into `staging` at byte `at`; returns the bytes copied. `room` designs
    /// is the chunk capacity the buffers are sized for.
    #[allow(clippy::too_many_arguments)]
    pub(super) fn encode(
        &self,
        ctx: &Context,
        enc: &mut wgpu::CommandEncoder,
        c: &wgpu::Buffer,
        jobs: &[&FactorJob<'_>],
        (np, room): (usize, usize),
        (timer, slot): (Option<&Timer>, u32),
        (staging, at): (&wgpu::Buffer, u64),
    ) -> Result<u64, String> {
        let mut kin = Vec::with_capacity(jobs.len() * 2 * np);
        for (i, j) in jobs.iter().enumerate() {
            let k = j
                .contact
                .ok_or_else(|| format!("job {i} of the chunk has no contact"))?;
            kin.extend_from_slice(k.hx);
            kin.extend_from_slice(k.inv_k);
        }
        let fit = |b: &Buffers| b.np == np && b.designs >= jobs.len();
        let make = || {
            use wgpu::BufferUsages as U;
            let d = room.max(jobs.len());
            Buffers {
                designs: d,
                np,
                params: ctx.buffer("contact params", 16, U::UNIFORM | U::COPY_DST),
                kin: ctx.buffer("intrusions", d * 2 * np * 8, U::STORAGE | U::COPY_DST),
                a: ctx.buffer("set factors", d * np * np * 8, U::STORAGE),
                vecs: ctx.buffer("forces", d * 4 * np * 8, U::STORAGE | U::COPY_SRC),
                idx: ctx.buffer("active sets", d * 2 * np * 4, U::STORAGE),
                res: ctx.buffer(
                    "contact ends",
                    d * 4 * 8,
                    U::STORAGE | U::COPY_SRC | U::COPY_DST,
                ),
            }
        };
        self.buffers.with(fit, make, |b| {
            let params = KParams {
                designs: jobs.len() as u32,
                np: np as u32,
                pad0: 0,
                pad1: 0,
            };
            ctx.queue
                .write_buffer(&b.params, 0, bytemuck::bytes_of(&params));
            ctx.queue
                .write_buffer(&b.kin, 0, bytemuck::cast_slice(&kin));
            let bind = ctx.bind(
                "contact",
                &self.layout,
                &[&b.params, c, &b.kin, &b.a, &b.vecs, &b.idx, &b.res],
            );
            // one workgroup per design, an iteration per dispatch, in one pass
            let (x, y) = ctx.workgroups(jobs.len())?;
            enc.clear_buffer(&b.res, 0, None);
            {
                let mut pass = enc.begin_compute_pass(&wgpu::ComputePassDescriptor {
                    label: Some("contact"),
                    timestamp_writes: timer.and_then(|t| t.writes(slot)),
                });
                pass.set_pipeline(&self.pipeline);
                pass.set_bind_group(0, &bind, &[]);
                for _ in 0..ITERATIONS {
                    pass.dispatch_workgroups(x, y, 1);
                }
            }
            let (v, r) = (
                (jobs.len() * 4 * np * 8) as u64,
                (jobs.len() * 4 * 8) as u64,
            );
            enc.copy_buffer_to_buffer(&b.vecs, 0, staging, at, v);
            enc.copy_buffer_to_buffer(&b.res, 0, staging, at + v, r);
            Ok(v + r)
        })
    }
}

/// Design `i` of a chunk of `d` designs from the bytes [`Contact::encode`]
/// copied.
pub(super) fn solved(bytes: &[u8], d: usize, np: usize, i: usize) -> (Solved, SetEnd) {
    let (vecs, res) = bytes.split_at(d * 4 * np * 8);
    let v: Vec<f64> = bytemuck::pod_collect_to_vec(&vecs[i * 4 * np * 8..(i + 1) * 4 * np * 8]);
    let r: Vec<f64> = bytemuck::pod_collect_to_vec(&res[i * 32..(i + 1) * 32]);
    let end = match r[1] as u32 {
        0 if r[0] > 0.0 => SetEnd::Settled,
        2 => SetEnd::NotPositiveDefinite,
        _ => SetEnd::Unsettled,
    };
    let solved = Solved {
        forces: v[..np].to_vec(),
        cf: v[np..2 * np].to_vec(),
        stiffness: r[2],
        iterations: r[0] as usize,
    };
    (solved, end)
}
