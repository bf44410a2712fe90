//! Wrapper of `shaders/assemble.wgsl`: the harmonic matrices of a batch of
//! designs ([`energy::assemble`] for each job) on the GPU.
//!
//! Per chunk of jobs: upload the design heads and node rows (midline with
//! tabulated sin/cos, weight, laminate, prestress), dispatch `integrands`
//! then `products`, read the compact product matrices back and scatter them
//! into [`HarmonicMatrices`] in the order the CPU adds its blocks. The
//! device, pipelines and buffers are created once and reused; buffers grow
//! when a chunk needs more.

use super::adapter::{AdapterSummary, GpuError};
use super::factor::Factorer;
use super::timing::Timer;
use crate::backend::assembly::{Assembler, AssemblyError, AssemblyJob, FactorJob, stage};
use crate::model::basis::BasisTables;
use crate::model::energy::{self, HarmonicMatrices, Scope};
use crate::solvers::contact::compliance::BlockFactors;
use bytemuck::{Pod, Zeroable};
use faer::Mat;
use std::sync::{Arc, Mutex};

/// The shader source.
pub(crate) const SOURCE: &str = include_str!("../../../shaders/assemble.wgsl");

const WORKGROUP: u32 = 64;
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

/// The GPU assembly backend: one device, its pipelines and reusable buffers.
pub struct GpuAssembler {
    adapter: AdapterSummary,
    pub(super) device: wgpu::Device,
    pub(super) queue: wgpu::Queue,
    layout: wgpu::BindGroupLayout,
    integrands: wgpu::ComputePipeline,
    products: wgpu::ComputePipeline,
    pub(super) buffers: Mutex<Option<Buffers>>,
    /// The factor stage's pipelines and buffers (`shaders/factor.wgsl`).
    pub(super) factorer: Factorer,
    /// Timestamps of the passes, where the adapter has them.
    pub(super) timer: Mutex<Option<Timer>>,
    /// Device seconds so far: assembly passes, factor passes.
    pub(super) device_seconds: Mutex<[f64; 2]>,
    /// Set by the device-lost callback and the uncaptured-error handler.
    failure: Arc<Mutex<Option<String>>>,
    pub(super) limits: wgpu::Limits,
    /// Most designs per chunk, below what the limits allow (tests).
    pub(super) max_chunk: usize,
}

impl std::fmt::Debug for GpuAssembler {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("GpuAssembler")
            .field("adapter", &self.adapter.label())
            .finish()
    }
}

pub(super) fn storage_entry(binding: u32, read_only: bool) -> wgpu::BindGroupLayoutEntry {
    wgpu::BindGroupLayoutEntry {
        binding,
        visibility: wgpu::ShaderStages::COMPUTE,
        ty: wgpu::BindingType::Buffer {
            ty: wgpu::BufferBindingType::Storage { read_only },
            has_dynamic_offset: false,
            min_binding_size: None,
        },
        count: None,
    }
}

impl GpuAssembler {
    /// Open the device of the adapter chosen by the rules of [`super`]
    /// (`allow_software` admits software adapters, for tests), compile the
    /// pipelines. Errors say why no adapter fits or the device failed.
    pub fn new(allow_software: bool) -> Result<GpuAssembler, GpuError> {
        let instance = super::adapter::instance();
        let adapters = super::adapter::enumerate(&instance);
        let summaries: Vec<AdapterSummary> = adapters.iter().map(AdapterSummary::of).collect();
        let i = super::adapter::choose(
            &summaries,
            super::adapter::wanted_name().as_deref(),
            allow_software,
        )?;
        let (adapter, summary) = (&adapters[i], summaries[i].clone());
        let device_error = |message: String| GpuError::Device {
            adapter: summary.label(),
            message,
        };
        // the adapter's own limits: large storage bindings mean large chunks
        let limits = adapter.limits();
        let (device, queue) = pollster::block_on(adapter.request_device(&wgpu::DeviceDescriptor {
            label: Some("tiresweep assembly"),
            // timestamps where the adapter has them (summary.json's device seconds)
            required_features: wgpu::Features::SHADER_F64
                | (adapter.features() & wgpu::Features::TIMESTAMP_QUERY),
            required_limits: limits.clone(),
            ..Default::default()
        }))
        .map_err(|e| device_error(e.to_string()))?;
        let failure: Arc<Mutex<Option<String>>> = Arc::new(Mutex::new(None));
        {
            let f = failure.clone();
            device.set_device_lost_callback(move |reason, message| {
                let mut g = f.lock().unwrap_or_else(|p| p.into_inner());
                let why = if message.is_empty() {
                    String::new()
                } else {
                    format!(": {message}")
                };
                g.get_or_insert(format!("device lost ({reason:?}){why}"));
            });
            let f = failure.clone();
            // wgpu's default handler panics; record the error instead
            device.on_uncaptured_error(Arc::new(move |e: wgpu::Error| {
                let mut g = f.lock().unwrap_or_else(|p| p.into_inner());
                g.get_or_insert(format!("device error: {e}"));
            }));
        }
        let scope = device.push_error_scope(wgpu::ErrorFilter::Validation);
        let module = device.create_shader_module(wgpu::ShaderModuleDescriptor {
            label: Some("assemble.wgsl"),
            source: wgpu::ShaderSource::Wgsl(SOURCE.into()),
        });
        let layout = device.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
            label: Some("assemble"),
            entries: &[
                wgpu::BindGroupLayoutEntry {
                    binding: 0,
                    visibility: wgpu::ShaderStages::COMPUTE,
                    ty: wgpu::BindingType::Buffer {
                        ty: wgpu::BufferBindingType::Uniform,
                        has_dynamic_offset: false,
                        min_binding_size: None,
                    },
                    count: None,
                },
                storage_entry(1, true),
                storage_entry(2, true),
                storage_entry(3, true),
                storage_entry(4, false),
                storage_entry(5, false),
            ],
        });
        let pipeline_layout = device.create_pipeline_layout(&wgpu::PipelineLayoutDescriptor {
            label: Some("assemble"),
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
        let integrands = pipeline("integrands");
        let products = pipeline("products");
        let factorer = Factorer::new(&device);
        let timer = Timer::new(&device, &queue);
        if let Some(e) = pollster::block_on(scope.pop()) {
            return Err(device_error(format!("shader pipelines: {e}")));
        }
        Ok(GpuAssembler {
            adapter: summary,
            device,
            queue,
            layout,
            integrands,
            products,
            buffers: Mutex::new(None),
            factorer,
            timer: Mutex::new(timer),
            device_seconds: Mutex::new([0.0; 2]),
            failure,
            limits,
            max_chunk: usize::MAX,
        })
    }

    /// The adapter in use.
    pub fn adapter(&self) -> &AdapterSummary {
        &self.adapter
    }

    /// At most `designs` designs per chunk (tests of the chunked path; the
    /// device limits set the chunk size otherwise).
    #[doc(hidden)]
    pub fn with_chunk_limit(mut self, designs: usize) -> GpuAssembler {
        self.max_chunk = designs.max(1);
        self
    }

    /// Destroy the device (tests of the failure path): every later batch
    /// fails with an [`AssemblyError`].
    #[doc(hidden)]
    pub fn destroy_device(&self) {
        self.device.destroy();
    }

    /// Most designs per chunk for N terms and nq nodes within the limits.
    pub(super) fn chunk_capacity(&self, n: usize, nq: usize) -> usize {
        let bind = self
            .limits
            .max_storage_buffer_binding_size
            .min(self.limits.max_buffer_size);
        capacity(bind, n, nq).min(self.max_chunk)
    }

    fn buffers(&self, designs: usize, terms: usize, nq: usize) -> Buffers {
        let d = &self.device;
        let buf = |label: &str, size: usize, usage: wgpu::BufferUsages| {
            d.create_buffer(&wgpu::BufferDescriptor {
                label: Some(label),
                size: (size.max(1) as u64).next_multiple_of(8),
                usage,
                mapped_at_creation: false,
            })
        };
        use wgpu::BufferUsages as U;
        let store = U::STORAGE | U::COPY_DST;
        let params = buf("params", 16, U::UNIFORM | U::COPY_DST);
        let basis = buf("basis", nq * terms * 64, store);
        let heads = buf("heads", designs * 24, store);
        let nodes = buf("nodes", designs * nq * 128, store);
        let scratch = buf(
            "scratch",
            designs * nq * scratch_per_node(terms) * 8,
            U::STORAGE,
        );
        let out_bytes = designs * out_per_design(terms) * 8;
        let out = buf("out", out_bytes, U::STORAGE | U::COPY_SRC);
        let staging = buf("staging", out_bytes, U::MAP_READ | U::COPY_DST);
        let entries: Vec<wgpu::BindGroupEntry> = [&params, &basis, &heads, &nodes, &scratch, &out]
            .iter()
            .enumerate()
            .map(|(i, b)| wgpu::BindGroupEntry {
                binding: i as u32,
                resource: b.as_entire_binding(),
            })
            .collect();
        let bind = d.create_bind_group(&wgpu::BindGroupDescriptor {
            label: Some("assemble"),
            layout: &self.layout,
            entries: &entries,
        });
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

    pub(super) fn failure(&self) -> Option<String> {
        self.failure
            .lock()
            .unwrap_or_else(|p| p.into_inner())
            .clone()
    }

    /// One chunk of jobs (at most the capacity) through both dispatches,
    /// the products read back.
    fn run_chunk(
        &self,
        basis: &BasisTables,
        jobs: &[AssemblyJob<'_>],
        slot: &mut Option<Buffers>,
    ) -> Result<Vec<HarmonicMatrices>, String> {
        let n = basis.terms;
        let timer = self.timer.lock().unwrap_or_else(|p| p.into_inner());
        let mut enc = self.encode_assembly(basis, jobs, slot, timer.as_ref())?;
        let b = slot.as_ref().expect("encode_assembly made the buffers");
        let out_bytes = (jobs.len() * out_per_design(n) * 8) as u64;
        enc.copy_buffer_to_buffer(&b.out, 0, &b.staging, 0, out_bytes);
        if let Some(t) = timer.as_ref() {
            t.resolve(&mut enc, 2);
        }
        self.queue.submit([enc.finish()]);
        let values: Vec<f64> =
            bytemuck::pod_collect_to_vec(&self.read_back(&b.staging, out_bytes)?);
        self.add_device_seconds(timer.as_ref(), 2, 2);
        let per = out_per_design(n);
        Ok(jobs
            .iter()
            .enumerate()
            .map(|(d, j)| scatter(n, j.scope, &values[d * per..(d + 1) * per]))
            .collect())
    }

    /// Add the device time of a finished submission's passes: the first
    /// `assembly` of its `passes` to the assembly, the rest to factoring.
    pub(super) fn add_device_seconds(&self, timer: Option<&Timer>, passes: u32, assembly: usize) {
        if let Some(secs) = timer.and_then(|t| t.seconds(&self.device, passes)) {
            let mut d = self
                .device_seconds
                .lock()
                .unwrap_or_else(|p| p.into_inner());
            for (i, s) in secs.iter().enumerate() {
                d[usize::from(i >= assembly)] += s;
            }
        }
    }

    /// Wait for the device and copy the first `bytes` of a mappable buffer.
    pub(super) fn read_back(&self, staging: &wgpu::Buffer, bytes: u64) -> Result<Vec<u8>, String> {
        let slice = staging.slice(..bytes);
        let mapped: Arc<Mutex<Option<Result<(), wgpu::BufferAsyncError>>>> =
            Arc::new(Mutex::new(None));
        {
            let m = mapped.clone();
            slice.map_async(wgpu::MapMode::Read, move |r| {
                *m.lock().unwrap_or_else(|p| p.into_inner()) = Some(r);
            });
        }
        self.device
            .poll(wgpu::PollType::wait_indefinitely())
            .map_err(|e| format!("waiting for the device: {e}"))?;
        if let Some(f) = self.failure() {
            return Err(f);
        }
        match mapped.lock().unwrap_or_else(|p| p.into_inner()).take() {
            Some(Ok(())) => {}
            Some(Err(e)) => return Err(format!("reading the results back: {e}")),
            None => return Err("the results were never mapped".into()),
        }
        let bytes = slice
            .get_mapped_range()
            .map_err(|e| format!("reading the results back: {e}"))?
            .to_vec();
        staging.unmap();
        Ok(bytes)
    }

    /// Upload one chunk of jobs and record both assembly dispatches: when
    /// the encoder's work is done, the chunk's product matrices are in the
    /// `out` buffer of `slot` (made or grown here).
    pub(super) fn encode_assembly(
        &self,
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
            let cap = self.chunk_capacity(n, nq);
            // grow in steps, so that many small batches do not reallocate
            let want = jobs.len().next_power_of_two().min(cap).max(jobs.len());
            *slot = None;
            *slot = Some(self.buffers(want, n, nq));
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
        let q = &self.queue;
        q.write_buffer(&b.params, 0, bytemuck::bytes_of(&params));
        q.write_buffer(&b.basis, 0, bytemuck::cast_slice(&rows));
        q.write_buffer(&b.heads, 0, bytemuck::cast_slice(&heads));
        q.write_buffer(&b.nodes, 0, bytemuck::cast_slice(&nodes));
        let g1 = self.grid(jobs.len() * nq * 3 * n)?;
        let g2 = self.grid(jobs.len() * out_per_design(n))?;
        let mut enc = self
            .device
            .create_command_encoder(&wgpu::CommandEncoderDescriptor {
                label: Some("assemble"),
            });
        // two passes: the products read what the integrands wrote
        for (i, (pipeline, (x, y))) in [(&self.integrands, g1), (&self.products, g2)]
            .into_iter()
            .enumerate()
        {
            let mut pass = enc.begin_compute_pass(&wgpu::ComputePassDescriptor {
                label: Some("assemble"),
                timestamp_writes: timer.and_then(|t| t.writes(i as u32)),
            });
            pass.set_pipeline(pipeline);
            pass.set_bind_group(0, &b.bind, &[]);
            pass.dispatch_workgroups(x, y, 1);
        }
        Ok(enc)
    }

    /// The 2-D grid of 64-thread workgroups that covers `threads` threads
    /// within the dispatch limits (the shaders linearise it).
    pub(super) fn grid(&self, threads: usize) -> Result<(u32, u32), String> {
        let maxdim = self.limits.max_compute_workgroups_per_dimension.max(1) as u64;
        let groups = threads.div_ceil(WORKGROUP as usize) as u64;
        let x = groups.min(maxdim);
        let y = groups.div_ceil(x.max(1));
        if y > maxdim {
            return Err(format!("{threads} threads exceed the dispatch limits"));
        }
        Ok((x as u32, y.max(1) as u32))
    }

    /// `run` over the chunks of `len` jobs of at most `cap` each, every
    /// chunk inside error scopes (a validation, memory or internal error,
    /// or a panic in wgpu, fails the batch with the chunk named; the
    /// buffers are dropped then, fresh ones are made next time).
    pub(super) fn chunked<R>(
        &self,
        len: usize,
        cap: usize,
        fail: impl Fn(String, String) -> AssemblyError,
        mut run: impl FnMut(std::ops::Range<usize>) -> Result<Vec<R>, String>,
    ) -> Result<Vec<R>, AssemblyError> {
        let mut out = Vec::with_capacity(len);
        let cap = cap.max(1);
        for start in (0..len).step_by(cap) {
            let range = start..(start + cap).min(len);
            let what = format!("jobs {}..{}", range.start, range.end);
            let oom = self.device.push_error_scope(wgpu::ErrorFilter::OutOfMemory);
            let validation = self.device.push_error_scope(wgpu::ErrorFilter::Validation);
            let internal = self.device.push_error_scope(wgpu::ErrorFilter::Internal);
            // wgpu reports some misuse by panicking: keep it an error
            let result = std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| run(range)))
                .unwrap_or_else(|p| {
                    let msg = p
                        .downcast_ref::<String>()
                        .cloned()
                        .or_else(|| p.downcast_ref::<&str>().map(|s| s.to_string()))
                        .unwrap_or_else(|| "panic in wgpu".into());
                    Err(msg)
                });
            let scoped = [internal, validation, oom]
                .into_iter()
                .filter_map(|s| pollster::block_on(s.pop()))
                .map(|e| match e {
                    wgpu::Error::OutOfMemory { .. } => "out of device memory".to_string(),
                    e => e.to_string(),
                })
                .next();
            if let Some(e) = scoped {
                self.drop_buffers();
                return Err(fail(what, e));
            }
            let m = result.map_err(|e| {
                self.drop_buffers();
                fail(what.clone(), e)
            })?;
            out.extend(m);
        }
        Ok(out)
    }

    /// Forget the buffers (they may be what failed).
    fn drop_buffers(&self) {
        *self.buffers.lock().unwrap_or_else(|p| p.into_inner()) = None;
        self.factorer.forget_buffers();
    }

    /// The error of a batch of `jobs` designs on this adapter.
    pub(super) fn batch_error(&self, jobs: usize, what: String, message: String) -> AssemblyError {
        AssemblyError {
            backend: "gpu".into(),
            message: format!(
                "{} ({}), batch of {jobs} designs, {what}: {message}",
                self.adapter.name, self.adapter.backend
            ),
        }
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

impl Assembler for GpuAssembler {
    fn kind(&self) -> crate::backend::assembly::Kind {
        crate::backend::assembly::Kind::Gpu
    }

    fn device(&self) -> String {
        self.adapter.name.clone()
    }

    fn assemble_batch(
        &self,
        basis: &BasisTables,
        jobs: &[AssemblyJob<'_>],
    ) -> Result<Vec<Arc<HarmonicMatrices>>, AssemblyError> {
        let fail = |what, message| self.batch_error(jobs.len(), what, message);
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
        if let Some(f) = self.failure() {
            return Err(fail("before the first dispatch".into(), f));
        }
        let cap = self.chunk_capacity(n, nq);
        self.chunked(jobs.len(), cap, fail, |range| {
            let mut slot = self.buffers.lock().unwrap_or_else(|p| p.into_inner());
            let m = self.run_chunk(basis, &jobs[range], &mut slot)?;
            Ok(m.into_iter().map(Arc::new).collect())
        })
    }

    fn device_stages(&self) -> &'static [&'static str] {
        &[stage::ASSEMBLE, stage::FACTOR]
    }

    fn device_seconds(&self) -> Vec<(&'static str, f64)> {
        if self
            .timer
            .lock()
            .unwrap_or_else(|p| p.into_inner())
            .is_none()
        {
            return vec![];
        }
        let d = *self
            .device_seconds
            .lock()
            .unwrap_or_else(|p| p.into_inner());
        vec![(stage::ASSEMBLE, d[0]), (stage::FACTOR, d[1])]
    }

    fn factor_batch(
        &self,
        basis: &BasisTables,
        jobs: &[FactorJob<'_>],
    ) -> Result<Vec<BlockFactors>, AssemblyError> {
        super::factor::factor_batch(self, basis, jobs)
    }
}
