//! Wrapper of `shaders/factor.wgsl`: the stage-2 harmonic blocks of a
//! batch factored where they were assembled (docs/model.md §8.3).
//!
//! Per chunk of jobs, one submission: the assembly dispatches of
//! [`GpuAssembler::encode_assembly`], then `blocks`, `factor`, `forward` and
//! `dots` over the products the assembly left on the device. What comes
//! back is what a [`crate::solvers::contact::compliance::Compliance`] keeps
//! ([`BlockFactors`]), never the matrices. Jobs are run in groups of equal
//! harmonics and station count (one group in most sweeps), in job order.

use super::assemble::{GpuAssembler, check_job, storage_entry};
use crate::backend::assembly::{AssemblyError, AssemblyJob, FactorJob};
use crate::model::basis::BasisTables;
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
/// stations.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
struct Shape {
    n: usize,
    nk: usize,
    ms: usize,
}

impl Shape {
    /// f64 values per design of L, z and S (the [`BlockFactors`] layout).
    fn per_design(self) -> [usize; 3] {
        let Shape { n, nk, ms } = self;
        [
            nk * (3 * n) * (3 * n + 1) / 2,
            nk * 6 * n * ms,
            nk * 4 * ms * ms,
        ]
    }

    /// Bytes per design of everything the chunk reads back (flags included).
    fn bytes_per_design(self) -> u64 {
        let [l, z, s] = self.per_design();
        ((l + z + s) * 8 + self.nk * 4) as u64
    }
}

/// Buffers sized for a chunk of `designs` designs of one [`Shape`].
struct Buffers {
    designs: usize,
    shape: Shape,
    params: wgpu::Buffer,
    load: wgpu::Buffer,
    blk: wgpu::Buffer,
    z: wgpu::Buffer,
    sb: wgpu::Buffer,
    bad: wgpu::Buffer,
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
}

impl Factorer {
    /// Compile the pipelines (inside the caller's validation scope).
    pub(super) fn new(device: &wgpu::Device) -> Factorer {
        let module = device.create_shader_module(wgpu::ShaderModuleDescriptor {
            label: Some("factor.wgsl"),
            source: wgpu::ShaderSource::Wgsl(SOURCE.into()),
        });
        let mut entries = vec![wgpu::BindGroupLayoutEntry {
            binding: 0,
            visibility: wgpu::ShaderStages::COMPUTE,
            ty: wgpu::BindingType::Buffer {
                ty: wgpu::BufferBindingType::Uniform,
                has_dynamic_offset: false,
                min_binding_size: None,
            },
            count: None,
        }];
        entries.extend((1..=6).map(|b| storage_entry(b, b <= 2)));
        let layout = device.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
            label: Some("factor"),
            entries: &entries,
        });
        let pipeline_layout = device.create_pipeline_layout(&wgpu::PipelineLayoutDescriptor {
            label: Some("factor"),
            bind_group_layouts: &[Some(&layout)],
            immediate_size: 0,
        });
        let pipeline = |entry: &str| {
            device.create_compute_pipeline(&wgpu::ComputePipelineDescriptor {
                label: Some(entry),
                layout: Some(&pipeline_layout),
                module: &module,
                entry_point: Some(entry),
                compilation_options: Default::default(),
                cache: None,
            })
        };
        Factorer {
            blocks: pipeline("blocks"),
            factor: pipeline("factor"),
            forward: pipeline("forward"),
            dots: pipeline("dots"),
            layout,
            buffers: Mutex::new(None),
        }
    }

    /// Drop the buffers (after a failure: they may be its cause).
    pub(super) fn forget_buffers(&self) {
        *self.buffers.lock().unwrap_or_else(|p| p.into_inner()) = None;
    }
}

fn make_buffers(d: &wgpu::Device, designs: usize, shape: Shape) -> Buffers {
    let buf = |label: &str, size: usize, usage: wgpu::BufferUsages| {
        d.create_buffer(&wgpu::BufferDescriptor {
            label: Some(label),
            size: (size.max(1) as u64).next_multiple_of(8),
            usage,
            mapped_at_creation: false,
        })
    };
    use wgpu::BufferUsages as U;
    let [l, z, s] = shape.per_design();
    let out = U::STORAGE | U::COPY_SRC;
    Buffers {
        designs,
        shape,
        params: buf("factor params", 16, U::UNIFORM | U::COPY_DST),
        load: buf(
            "load",
            designs * 6 * shape.n * shape.ms * 8,
            U::STORAGE | U::COPY_DST,
        ),
        blk: buf("blocks", designs * l * 8, out),
        z: buf("z", designs * z * 8, out),
        sb: buf("s-blocks", designs * s * 8, out),
        bad: buf("flags", designs * shape.nk * 4, out),
        staging: buf(
            "factor staging",
            designs * shape.bytes_per_design() as usize,
            U::MAP_READ | U::COPY_DST,
        ),
    }
}

/// Most designs per chunk of `shape` within the limits and the budget.
fn capacity(gpu: &GpuAssembler, basis: &BasisTables, shape: Shape) -> usize {
    let bind = gpu
        .limits
        .max_storage_buffer_binding_size
        .min(gpu.limits.max_buffer_size);
    factor_capacity(bind, shape).min(gpu.chunk_capacity(basis.terms, basis.points()))
}

/// Most designs per factor chunk of `shape` when no buffer may exceed
/// `bind` bytes (nor the budget; at least one).
fn factor_capacity(bind: u64, shape: Shape) -> usize {
    let largest = shape.per_design().into_iter().max().unwrap_or(1) as u64 * 8;
    (bind.min(FACTOR_BUDGET) / largest.max(1)).max(1) as usize
}

/// Designs per device submission of the factor stage (assembly included)
/// for N terms, nq nodes, K harmonics and ms stations, when no buffer may
/// exceed `bind` bytes: what `gpu-info` reports.
pub(super) fn chunk_designs(bind: u64, n: usize, nq: usize, harmonics: usize, ms: usize) -> usize {
    let shape = Shape {
        n,
        nk: harmonics + 1,
        ms,
    };
    factor_capacity(bind, shape).min(super::assemble::capacity(bind, n, nq))
}

/// [`crate::backend::assembly::Assembler::factor_batch`] on the GPU.
pub(super) fn factor_batch(
    gpu: &GpuAssembler,
    basis: &BasisTables,
    jobs: &[FactorJob<'_>],
) -> Result<Vec<BlockFactors>, AssemblyError> {
    let fail = |what, message| gpu.batch_error(jobs.len(), what, message);
    let n = basis.terms;
    for (i, j) in jobs.iter().enumerate() {
        check_job(basis, &j.assembly).map_err(|m| fail(format!("job {i}"), m))?;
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
    }
    if jobs.is_empty() {
        return Ok(vec![]);
    }
    if n == 0 || basis.points() == 0 {
        return Err(fail("the basis".into(), "no terms or no nodes".into()));
    }
    if let Some(f) = gpu.failure() {
        return Err(fail("before the first dispatch".into(), f));
    }
    let shape_of = |j: &FactorJob| Shape {
        n,
        nk: j.harmonics + 1,
        ms: j.load.ncols() / 2,
    };
    let mut shapes: Vec<(Shape, Vec<usize>)> = vec![];
    for (i, j) in jobs.iter().enumerate() {
        let s = shape_of(j);
        match shapes.iter_mut().find(|g| g.0 == s) {
            Some(g) => g.1.push(i),
            None => shapes.push((s, vec![i])),
        }
    }
    let mut out: Vec<Option<BlockFactors>> = jobs.iter().map(|_| None).collect();
    for (shape, members) in &shapes {
        let cap = capacity(gpu, basis, *shape).min(gpu.max_chunk);
        let got = gpu.chunked(members.len(), cap, fail, |range| {
            let chunk: Vec<&FactorJob> = members[range].iter().map(|&i| &jobs[i]).collect();
            run_chunk(gpu, basis, &chunk, *shape)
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

/// One chunk: assembly and the four factor dispatches in one submission.
fn run_chunk(
    gpu: &GpuAssembler,
    basis: &BasisTables,
    jobs: &[&FactorJob<'_>],
    shape: Shape,
) -> Result<Vec<BlockFactors>, String> {
    let assembly: Vec<AssemblyJob> = jobs.iter().map(|j| j.assembly).collect();
    let mut aslot = gpu.buffers.lock().unwrap_or_else(|p| p.into_inner());
    let timer = gpu.timer.lock().unwrap_or_else(|p| p.into_inner());
    let mut enc = gpu.encode_assembly(basis, &assembly, &mut aslot, timer.as_ref())?;
    let products = &aslot
        .as_ref()
        .expect("encode_assembly made the buffers")
        .out;
    let mut fslot = gpu
        .factorer
        .buffers
        .lock()
        .unwrap_or_else(|p| p.into_inner());
    let fits = fslot
        .as_ref()
        .is_some_and(|b| b.shape == shape && b.designs >= jobs.len());
    if !fits {
        let cap = capacity(gpu, basis, shape).min(gpu.max_chunk);
        let want = jobs.len().next_power_of_two().min(cap).max(jobs.len());
        *fslot = None;
        *fslot = Some(make_buffers(&gpu.device, want, shape));
    }
    let b = fslot.as_ref().expect("buffers were just made");
    let Shape { n, nk, ms } = shape;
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
    gpu.queue
        .write_buffer(&b.params, 0, bytemuck::bytes_of(&params));
    gpu.queue
        .write_buffer(&b.load, 0, bytemuck::cast_slice(&loads));
    let resources = [&b.params, products, &b.load, &b.blk, &b.z, &b.sb, &b.bad];
    let entries: Vec<wgpu::BindGroupEntry> = resources
        .iter()
        .enumerate()
        .map(|(i, buf)| wgpu::BindGroupEntry {
            binding: i as u32,
            resource: buf.as_entire_binding(),
        })
        .collect();
    let bind = gpu.device.create_bind_group(&wgpu::BindGroupDescriptor {
        label: Some("factor"),
        layout: &gpu.factorer.layout,
        entries: &entries,
    });
    let slots = jobs.len() * nk;
    let [l, z, s] = shape.per_design();
    let f = &gpu.factorer;
    // factor: one workgroup per slot, the grid 2-D within the limits
    let maxdim = gpu.limits.max_compute_workgroups_per_dimension.max(1) as usize;
    let fx = slots.min(maxdim);
    let fy = slots.div_ceil(fx);
    if fy > maxdim {
        return Err(format!("{slots} blocks exceed the dispatch limits"));
    }
    let passes = [
        (&f.blocks, gpu.grid(slots * l / nk)?),
        (&f.factor, (fx as u32, fy as u32)),
        (&f.forward, gpu.grid(slots * 2 * ms)?),
        (&f.dots, gpu.grid(slots * 4 * ms * ms)?),
    ];
    for (i, (pipeline, (x, y))) in passes.into_iter().enumerate() {
        // passes 0 and 1 are the assembly's
        let mut pass = enc.begin_compute_pass(&wgpu::ComputePassDescriptor {
            label: Some("factor"),
            timestamp_writes: timer.as_ref().and_then(|t| t.writes(2 + i as u32)),
        });
        pass.set_pipeline(pipeline);
        pass.set_bind_group(0, &bind, &[]);
        pass.dispatch_workgroups(x, y, 1);
    }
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
    if let Some(t) = timer.as_ref() {
        t.resolve(&mut enc, 6);
    }
    gpu.queue.submit([enc.finish()]);
    let bytes = gpu.read_back(&b.staging, at)?;
    gpu.add_device_seconds(timer.as_ref(), 6, 2);
    let (lb, rest) = bytes.split_at(d * l * 8);
    let (zb, rest) = rest.split_at(d * z * 8);
    let (sbb, flags) = rest.split_at(d * s * 8);
    let (lv, zv, sv): (Vec<f64>, Vec<f64>, Vec<f64>) = (
        bytemuck::pod_collect_to_vec(lb),
        bytemuck::pod_collect_to_vec(zb),
        bytemuck::pod_collect_to_vec(sbb),
    );
    let bad: Vec<u32> = bytemuck::pod_collect_to_vec(flags);
    Ok((0..d)
        .map(|i| BlockFactors {
            l: lv[i * l..(i + 1) * l].to_vec(),
            z: zv[i * z..(i + 1) * z].to_vec(),
            s: sv[i * s..(i + 1) * s].to_vec(),
            bad: bad[i * nk..(i + 1) * nk].iter().map(|&f| f != 0).collect(),
        })
        .collect())
}
