//! Wrapper of `shaders/assemble.wgsl`: the harmonic matrices of a batch of
//! designs ([`energy::assemble`] for each job) on the GPU.
//!
//! Per chunk of jobs: upload the design heads and node rows (midline with
//! tabulated sin/cos, weight, laminate, prestress), dispatch `integrands`
//! then `products`, read the compact product matrices back and scatter them
//! into [`HarmonicMatrices`] in the order the CPU adds its blocks. The
//! device, pipelines and buffers are created once and reused; buffers grow
//! when a chunk needs more.

use super::context::Context;
use super::timing::Timer;
use crate::backend::assembly::{AssemblyError, AssemblyJob};
use crate::model::basis::BasisTables;
use crate::model::energy::{self, HarmonicMatrices, Scope};
use bytemuck::{Pod, Zeroable};
use faer::Mat;
use std::sync::{Arc, Mutex};

/// The shader source.
pub(crate) const SOURCE: &str = include_str!("../../../shaders/assemble.wgsl");

/// Upper bound on the scratch buffer of one chunk (G and CG of every node).
const SCRATCH_BUDGET: u64 = 512 << 20;

/// `Params` of the shader (uniform, 16 bytes).
#[repr(C)]
#[derive(Clone, Copy, Debug, Pod, Zeroable)]
struct Params {
    designs: u32,
    nq: u32,
    terms: u32,
    _pad: u32,
}

/// `BasisRow`: the basis of one term at one node (64 bytes).
#[repr(C)]
#[derive(Clone, Copy, Debug, Pod, Zeroable)]
struct BasisRow {
    u: f64,
    u_x: f64,
    v: f64,
    v_x: f64,
    w: f64,
    w_x: f64,
    w_xx: f64,
    _pad: f64,
}

/// `DesignHead` (24 bytes; f64 alignment).
#[repr(C)]
#[derive(Clone, Copy, Debug, Pod, Zeroable)]
struct DesignHead {
    half_length: f64,
    pressure_v2: f64,
    scope: u32,
    _pad: u32,
}

/// `NodeRow`: one Gauss node of one design (128 bytes).
#[repr(C)]
#[derive(Clone, Copy, Debug, Pod, Zeroable)]
struct NodeRow {
    rho: f64,
    sin_phi: f64,
    cos_phi: f64,
    k1: f64,
    dk1: f64,
    wq: f64,
    a_ss: f64,
    a_st: f64,
    a_tt: f64,
    a_shear: f64,
    d_ss: f64,
    d_st: f64,
    d_tt: f64,
    d_shear: f64,
    n0_s: f64,
    n0_th: f64,
}

/// The structs uploaded to the shader: WGSL name, Rust size, field count
/// (checked against the WGSL source by a test).
#[cfg(test)]
pub(crate) const LAYOUTS: &[(&str, usize, usize)] = &[
    ("Params", std::mem::size_of::<Params>(), 4),
    ("BasisRow", std::mem::size_of::<BasisRow>(), 8),
    ("DesignHead", std::mem::size_of::<DesignHead>(), 4),
    ("NodeRow", std::mem::size_of::<NodeRow>(), 16),
];

// The WGSL layouts: every member f64 or u32, structs padded to 8 bytes.
const _: () = assert!(std::mem::size_of::<Params>() == 16);
const _: () = assert!(std::mem::size_of::<BasisRow>() == 64);
const _: () = assert!(std::mem::size_of::<DesignHead>() == 24);
const _: () = assert!(std::mem::size_of::<NodeRow>() == 128);

/// Values of f64 per design and node in the scratch buffer (G and CG).
fn scratch_per_node(n: usize) -> usize {
    2 * 50 * n
}

/// Values of f64 per design in the output (cos 4N x 4N, sin 3N x 3N).
fn out_per_design(n: usize) -> usize {
    25 * n * n
}

/// Most designs per assembly chunk for N terms and nq nodes when no buffer
/// may exceed `bind` bytes (at least one).
pub(super) fn capacity(bind: u64, n: usize, nq: usize) -> usize {
    let per_scratch = (scratch_per_node(n) * nq * 8) as u64;
    let per_out = (out_per_design(n) * 8) as u64;
    let per_nodes = (nq * std::mem::size_of::<NodeRow>()) as u64;
    let cap = [
        bind.min(SCRATCH_BUDGET) / per_scratch.max(1),
        bind / per_out.max(1),
        bind / per_nodes.max(1),
    ]
    .into_iter()
    .min()
    .unwrap_or(0);
    cap.max(1) as usize
}

/// Buffers sized for a chunk of `designs` designs with N terms and nq nodes.
pub(super) struct Buffers {
    designs: usize,
    terms: usize,
    nq: usize,
    params: wgpu::Buffer,
    basis: wgpu::Buffer,
    heads: wgpu::Buffer,
    nodes: wgpu::Buffer,
    /// Only the bind group uses it; held with the others.
    _scratch: wgpu::Buffer,
    /// The product matrices, which the factor stage reads on the device.
    pub(super) out: wgpu::Buffer,
    staging: wgpu::Buffer,
    bind: wgpu::BindGroup,
}

/// The assembly kernels: their pipelines and reusable buffers.
pub(super) struct Assembly {
    layout: wgpu::BindGroupLayout,
    integrands: wgpu::ComputePipeline,
    products: wgpu::ComputePipeline,
    pub(super) buffers: Mutex<Option<Buffers>>,
}

impl Assembly {
    /// Compile the pipelines (inside the caller's validation scope).
    pub(super) fn new(ctx: &Context) -> Assembly {
        let (layout, mut p) = ctx.pipelines(
            "assemble.wgsl",
            SOURCE,
            &[true, true, true, false, false],
            &["integrands", "products"],
        );
        let products = p.pop().expect("two pipelines");
        let integrands = p.pop().expect("two pipelines");
        Assembly {
            layout,
            integrands,
            products,
            buffers: Mutex::new(None),
        }
    }

    /// Drop the buffers (after a failure: they may be its cause).
    pub(super) fn forget_buffers(&self) {
        *self.buffers.lock().unwrap_or_else(|p| p.into_inner()) = None;
    }

    /// Most designs per chunk for N terms and nq nodes within the limits.
    pub(super) fn chunk_capacity(ctx: &Context, n: usize, nq: usize) -> usize {
        capacity(ctx.bind_limit(), n, nq).min(ctx.max_chunk)
    }

    fn buffers(&self, ctx: &Context, designs: usize, terms: usize, nq: usize) -> Buffers {
        use wgpu::BufferUsages as U;
        let store = U::STORAGE | U::COPY_DST;
        let params = ctx.buffer("params", 16, U::UNIFORM | U::COPY_DST);
        let basis = ctx.buffer("basis", nq * terms * 64, store);
        let heads = ctx.buffer("heads", designs * 24, store);
        let nodes = ctx.buffer("nodes", designs * nq * 128, store);
        let scratch = ctx.buffer(
            "scratch",
            designs * nq * scratch_per_node(terms) * 8,
            U::STORAGE,
        );
        let out_bytes = designs * out_per_design(terms) * 8;
        let out = ctx.buffer("out", out_bytes, U::STORAGE | U::COPY_SRC);
        let staging = ctx.buffer("staging", out_bytes, U::MAP_READ | U::COPY_DST);
        let bind = ctx.bind(
            "assemble",
            &self.layout,
            &[&params, &basis, &heads, &nodes, &scratch, &out],
        );
        Buffers {
            designs,
            terms,
            nq,
            params,
            basis,
            heads,
            nodes,
            _scratch: scratch,
            out,
            staging,
            bind,
        }
    }

    /// Every job's matrices, in job order, in chunks within the limits.
    pub(super) fn assemble_batch(
        &self,
        ctx: &Context,
        basis: &BasisTables,
        jobs: &[AssemblyJob<'_>],
        forget: &dyn Fn(),
    ) -> Result<Vec<Arc<HarmonicMatrices>>, AssemblyError> {
        let fail = |what, message| ctx.batch_error(jobs.len(), what, message);
        for (i, j) in jobs.iter().enumerate() {
            check_job(basis, j).map_err(|m| fail(format!("job {i}"), m))?;
        }
        let (n, nq) = (basis.terms, basis.points());
        if n == 0 || nq == 0 || jobs.is_empty() {
            // nothing for a device to do: the matrices are empty or zero
            return Ok(jobs
                .iter()
                .map(|j| Arc::new(energy::assemble(basis, j.nodes, &j.terms, j.scope)))
                .collect());
        }
        if let Some(f) = ctx.failure() {
            return Err(fail("before the first dispatch".into(), f));
        }
        let cap = Self::chunk_capacity(ctx, n, nq);
        let failed = |r: std::ops::Range<usize>, message| {
            fail(format!("jobs {}..{}", r.start, r.end), message)
        };
        ctx.chunked(jobs.len(), cap, failed, forget, |range| {
            let mut slot = self.buffers.lock().unwrap_or_else(|p| p.into_inner());
            let m = self.run_chunk(ctx, basis, &jobs[range], &mut slot)?;
            Ok(m.into_iter().map(Arc::new).collect())
        })
    }

    /// One chunk of jobs (at most the capacity) through both dispatches,
    /// the products read back.
    fn run_chunk(
        &self,
        ctx: &Context,
        basis: &BasisTables,
        jobs: &[AssemblyJob<'_>],
        slot: &mut Option<Buffers>,
    ) -> Result<Vec<HarmonicMatrices>, String> {
        let n = basis.terms;
        let timer = ctx.timer.lock().unwrap_or_else(|p| p.into_inner());
        let mut enc = self.encode(ctx, basis, jobs, slot, timer.as_ref())?;
        let b = slot.as_ref().expect("encode made the buffers");
        let out_bytes = (jobs.len() * out_per_design(n) * 8) as u64;
        enc.copy_buffer_to_buffer(&b.out, 0, &b.staging, 0, out_bytes);
        if let Some(t) = timer.as_ref() {
            t.resolve(&mut enc, 2);
        }
        ctx.queue.submit([enc.finish()]);
        let values: Vec<f64> = bytemuck::pod_collect_to_vec(&ctx.read_back(&b.staging, out_bytes)?);
        ctx.add_device_seconds(timer.as_ref(), &[0, 0]);
        let per = out_per_design(n);
        Ok(jobs
            .iter()
            .enumerate()
            .map(|(d, j)| scatter(n, j.scope, &values[d * per..(d + 1) * per]))
            .collect())
    }

    /// Upload one chunk of jobs and record both assembly dispatches (timed
    /// in the timer's slots 0 and 1): when the encoder's work is done, the
    /// chunk's product matrices are in the `out` buffer of `slot` (made or
    /// grown here).
    pub(super) fn encode(
        &self,
        ctx: &Context,
        basis: &BasisTables,
        jobs: &[AssemblyJob<'_>],
        slot: &mut Option<Buffers>,
        timer: Option<&Timer>,
    ) -> Result<wgpu::CommandEncoder, String> {
        let (n, nq) = (basis.terms, basis.points());
        let fits = slot
            .as_ref()
            .is_some_and(|b| b.terms == n && b.nq == nq && b.designs >= jobs.len());
        if !fits {
            let cap = Self::chunk_capacity(ctx, n, nq);
            // grow in steps, so that many small batches do not reallocate
            let want = jobs.len().next_power_of_two().min(cap).max(jobs.len());
            *slot = None;
            *slot = Some(self.buffers(ctx, want, n, nq));
        }
        let b = slot.as_ref().expect("buffers were just made");
        // uploads
        let rows: Vec<BasisRow> = (0..nq * n)
            .map(|i| BasisRow {
                u: basis.u[i],
                u_x: basis.u_x[i],
                v: basis.v[i],
                v_x: basis.v_x[i],
                w: basis.w[i],
                w_x: basis.w_x[i],
                w_xx: basis.w_xx[i],
                _pad: 0.0,
            })
            .collect();
        let heads: Vec<DesignHead> = jobs
            .iter()
            .map(|j| DesignHead {
                half_length: j.nodes.half_length,
                pressure_v2: j.terms.pressure_v2,
                scope: u32::from(j.scope == Scope::All),
                _pad: 0,
            })
            .collect();
        let mut nodes: Vec<NodeRow> = Vec::with_capacity(jobs.len() * nq);
        for j in jobs {
            let l = j.nodes.half_length;
            for q in 0..nq {
                let pt = &j.nodes.points[q];
                let lam = &j.nodes.laminates[q];
                let (sp, cp) = pt.phi.sin_cos();
                let [ns, nt] = j.terms.prestress.map_or([0.0; 2], |n0| n0[q]);
                nodes.push(NodeRow {
                    rho: pt.rho,
                    sin_phi: sp,
                    cos_phi: cp,
                    k1: pt.k1,
                    dk1: pt.dk1,
                    // as energy::assemble: both halves, ds = L dxi
                    wq: 2.0 * basis.weight[q] * l * pt.rho,
                    a_ss: lam.a.ss,
                    a_st: lam.a.st,
                    a_tt: lam.a.tt,
                    a_shear: lam.a.shear,
                    d_ss: lam.d.ss,
                    d_st: lam.d.st,
                    d_tt: lam.d.tt,
                    d_shear: lam.d.shear,
                    n0_s: ns,
                    n0_th: nt,
                });
            }
        }
        let params = Params {
            designs: jobs.len() as u32,
            nq: nq as u32,
            terms: n as u32,
            _pad: 0,
        };
        let q = &ctx.queue;
        q.write_buffer(&b.params, 0, bytemuck::bytes_of(&params));
        q.write_buffer(&b.basis, 0, bytemuck::cast_slice(&rows));
        q.write_buffer(&b.heads, 0, bytemuck::cast_slice(&heads));
        q.write_buffer(&b.nodes, 0, bytemuck::cast_slice(&nodes));
        let g1 = ctx.grid(jobs.len() * nq * 3 * n)?;
        let g2 = ctx.grid(jobs.len() * out_per_design(n))?;
        let mut enc = ctx
            .device
            .create_command_encoder(&wgpu::CommandEncoderDescriptor {
                label: Some("assemble"),
            });
        // two passes: the products read what the integrands wrote
        let passes = [(&self.integrands, g1), (&self.products, g2)];
        ctx.passes(&mut enc, &b.bind, &passes, timer, 0);
        Ok(enc)
    }
}

/// The harmonic matrices from one design's product matrices, adding the
/// blocks in the order of [`energy::assemble`] (class, then powers a <= b,
/// then rows and columns), so that sums of several blocks round alike.
fn scatter(n: usize, scope: Scope, m: &[f64]) -> HarmonicMatrices {
    let nd = 3 * n;
    let mut p: [Mat<f64>; 5] = std::array::from_fn(|_| Mat::zeros(nd, nd));
    let mut p0_cos = Mat::<f64>::zeros(nd, nd);
    let (uw, w, v) = (0..2 * n, n..2 * n, 2 * n..3 * n);
    // dof range of each (class, power) and the extended column of a dof
    let cols = |cos: bool, a: usize| match (cos, a) {
        (true, 0) | (false, 1) => Some(uw.clone()),
        (true, 1) | (false, 0) => Some(v.clone()),
        (true, 2) => Some(w.clone()),
        _ => None,
    };
    let ext = |cos: bool, a: usize, dof: usize| if cos && a == 2 { 3 * n + dof - n } else { dof };
    let (powers, classes): (usize, &[bool]) = match scope {
        Scope::All => (3, &[true, false]),
        Scope::Axisymmetric => (1, &[true]),
    };
    for &cos in classes {
        let (off, width) = if cos { (0, 4 * n) } else { (16 * n * n, 3 * n) };
        for a in 0..powers {
            for bb in a..powers {
                let (Some(ca), Some(cb)) = (cols(cos, a), cols(cos, bb)) else {
                    continue;
                };
                let j = a + bb;
                for gi in ca.clone() {
                    let row = off + ext(cos, a, gi) * width;
                    for gj in cb.clone() {
                        let val = m[row + ext(cos, bb, gj)];
                        p[j][(gi, gj)] += val;
                        if a != bb {
                            p[j][(gj, gi)] += val;
                        }
                        if cos && j == 0 {
                            p0_cos[(gi, gj)] += val;
                        }
                    }
                }
            }
        }
    }
    HarmonicMatrices {
        terms: n,
        p0_cos,
        p,
    }
}

/// The inputs the shader indexes, checked so that a bad job is an error,
/// not an out-of-bounds read.
pub(super) fn check_job(basis: &BasisTables, j: &AssemblyJob<'_>) -> Result<(), String> {
    let nq = basis.points();
    if j.nodes.points.len() != nq || j.nodes.laminates.len() != nq {
        return Err(format!(
            "node table has {} points and {} laminates for a {nq}-point basis",
            j.nodes.points.len(),
            j.nodes.laminates.len()
        ));
    }
    if let Some(n0) = j.terms.prestress
        && n0.len() != nq
    {
        return Err(format!("prestress has {} nodes, not {nq}", n0.len()));
    }
    Ok(())
}
