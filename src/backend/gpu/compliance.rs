//! Wrapper of `shaders/compliance.wgsl`: the compliance over the cells of
//! each design's first contact grid, formed from the s-blocks the factor
//! stage left on the device (docs/model.md §8.3), its two passes recorded
//! into the factor stage's submission ([`super::factor`]), C into a buffer
//! of that stage's.

use super::context::{Context, Reused};
use super::timing::Timer;
use crate::backend::assembly::FactorJob;
use crate::model::basis::harmonic_trig;
use bytemuck::{Pod, Zeroable};

/// The shader source.
pub(crate) const SOURCE: &str = include_str!("../../../shaders/compliance.wgsl");

/// `CParams` of the shader (uniform, 16 bytes).
#[repr(C)]
#[derive(Clone, Copy, Debug, Pod, Zeroable)]
struct CParams {
    designs: u32,
    nk: u32,
    ms: u32,
    nt: u32,
}

const _: () = assert!(std::mem::size_of::<CParams>() == 16);

/// The structs uploaded to the shader (checked against it by a test).
#[cfg(test)]
pub(crate) const LAYOUTS: &[(&str, usize, usize)] =
    &[("CParams", std::mem::size_of::<CParams>(), 4)];

/// The cells of one grid of `ms - 2` s-cells by `nt` theta cells.
pub(super) fn cell_count(ms: usize, nt: usize) -> usize {
    ms.saturating_sub(2) * nt
}

/// Buffers for a chunk of `designs` designs with `nk` harmonics, `ms`
/// stations and `nt` theta cells.
struct Buffers {
    designs: usize,
    dims: [usize; 3],
    params: wgpu::Buffer,
    trig: wgpu::Buffer,
    sums: wgpu::Buffer,
}

/// f64 values per design of the trig tables and the harmonic sums.
fn per_design([nk, ms, nt]: [usize; 3]) -> [usize; 2] {
    let ns = ms.saturating_sub(2);
    [4 * nt * nk + 2 * nt, ns * (ns + 1) / 2 * 4 * 2 * nt]
}

/// The trig tables of one design's grid (the shader's layout): the values
/// `Compliance::cells` computes, by the same functions.
fn trig(nk: usize, nt: usize, dtheta: f64, out: &mut Vec<f64>) {
    let table: Vec<(Vec<f64>, Vec<f64>)> = (0..2 * nt)
        .map(|d| harmonic_trig(d as f64 * dtheta, nk))
        .collect();
    table.iter().for_each(|t| out.extend_from_slice(&t.0));
    table.iter().for_each(|t| out.extend_from_slice(&t.1));
    let (s1, c1): (Vec<f64>, Vec<f64>) = (0..nt)
        .map(|m| ((m as f64 + 0.5) * dtheta).sin_cos())
        .unzip();
    out.extend(c1);
    out.extend(s1);
}

/// The pipelines of the two passes and their reusable buffers.
pub(super) struct Cells {
    layout: wgpu::BindGroupLayout,
    sums: wgpu::ComputePipeline,
    cells: wgpu::ComputePipeline,
    buffers: Reused<Buffers>,
}

/// The passes of the stage.
pub(super) const PASSES: usize = 2;

impl Cells {
    /// Compile the pipelines (inside the caller's validation scope).
    pub(super) fn new(ctx: &Context) -> Cells {
        let (layout, p) = ctx.pipelines(
            "compliance.wgsl",
            SOURCE,
            &[true, true, false, false],
            &["sums", "cells"],
        );
        let [sums, cells]: [wgpu::ComputePipeline; PASSES] = p.try_into().expect("two pipelines");
        Cells {
            layout,
            sums,
            cells,
            buffers: Reused::new(),
        }
    }

    /// Drop the buffers (after a failure: they may be its cause).
    pub(super) fn forget_buffers(&self) {
        self.buffers.forget();
    }

    /// Record the passes that write into `c` (np x np per design) the
    /// cell compliance of `jobs` from their s-blocks `sb` (each job with a
    /// grid of `nt` theta cells over its `ms - 2` s-cells; timer slots from
    /// `slot`). `room` designs is the chunk capacity the buffers are sized
    /// for.
    #[allow(clippy::too_many_arguments)]
    pub(super) fn encode(
        &self,
        ctx: &Context,
        enc: &mut wgpu::CommandEncoder,
        (sb, c): (&wgpu::Buffer, &wgpu::Buffer),
        jobs: &[&FactorJob<'_>],
        dims: [usize; 3],
        room: usize,
        (timer, slot): (Option<&Timer>, u32),
    ) -> Result<(), String> {
        let [nk, ms, nt] = dims;
        let [per_trig, per_sums] = per_design(dims);
        let mut tables = Vec::with_capacity(jobs.len() * per_trig);
        for (i, j) in jobs.iter().enumerate() {
            let g = j
                .cells
                .ok_or_else(|| format!("job {i} of the chunk has no grid"))?;
            trig(nk, nt, g.dtheta, &mut tables);
        }
        let fit = |b: &Buffers| b.dims == dims && b.designs >= jobs.len();
        let make = || {
            use wgpu::BufferUsages as U;
            let d = room.max(jobs.len());
            Buffers {
                designs: d,
                dims,
                params: ctx.buffer("cells params", 16, U::UNIFORM | U::COPY_DST),
                trig: ctx.buffer("cells trig", d * per_trig * 8, U::STORAGE | U::COPY_DST),
                sums: ctx.buffer("harmonic sums", d * per_sums * 8, U::STORAGE),
            }
        };
        self.buffers.with(fit, make, |b| {
            let params = CParams {
                designs: jobs.len() as u32,
                nk: nk as u32,
                ms: ms as u32,
                nt: nt as u32,
            };
            ctx.queue
                .write_buffer(&b.params, 0, bytemuck::bytes_of(&params));
            ctx.queue
                .write_buffer(&b.trig, 0, bytemuck::cast_slice(&tables));
            let bind = ctx.bind("cells", &self.layout, &[&b.params, sb, &b.trig, &b.sums, c]);
            let per_c = cell_count(ms, nt).pow(2);
            let passes = [
                (&self.sums, ctx.grid(jobs.len() * per_sums)?),
                (&self.cells, ctx.grid(jobs.len() * per_c)?),
            ];
            ctx.passes(enc, &bind, &passes, timer, slot);
            Ok(())
        })
    }
}
