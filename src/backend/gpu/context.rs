//! The opened device and what every kernel wrapper shares: the queue, the
//! limits, the failure a callback recorded, the pass timer, reading a
//! buffer back, the dispatch grid, and running a batch in chunks inside
//! error scopes.

use super::adapter::{self, AdapterSummary, GpuError};
use super::timing::Timer;
use crate::backend::assembly::AssemblyError;
use std::sync::{Arc, Mutex};

/// Threads per workgroup of every kernel (`WG` in the shaders).
pub(super) const WORKGROUP: u32 = 64;

/// An opened device.
pub(super) struct Context {
    pub(super) adapter: AdapterSummary,
    pub(super) device: wgpu::Device,
    pub(super) queue: wgpu::Queue,
    /// The adapter's own limits: large storage bindings mean large chunks.
    pub(super) limits: wgpu::Limits,
    /// Set by the device-lost callback and the uncaptured-error handler.
    failure: Arc<Mutex<Option<String>>>,
    /// Timestamps of the passes, where the adapter has them.
    pub(super) timer: Mutex<Option<Timer>>,
    /// Device seconds so far: assembly, factor, cells and contact passes.
    device_seconds: Mutex<[f64; 4]>,
    /// Most designs per chunk, below what the limits allow (tests).
    pub(super) max_chunk: usize,
}

impl Context {
    /// Open the device of the adapter chosen by the rules of [`super`]
    /// (`allow_software` admits software adapters, for tests), with f64
    /// shaders and, where the adapter has them, timestamp queries.
    pub(super) fn open(allow_software: bool) -> Result<Context, GpuError> {
        let instance = adapter::instance();
        let adapters = adapter::enumerate(&instance);
        let summaries: Vec<AdapterSummary> = adapters.iter().map(AdapterSummary::of).collect();
        let i = adapter::choose(
            &summaries,
            adapter::wanted_name().as_deref(),
            allow_software,
        )?;
        let (chosen, summary) = (&adapters[i], summaries[i].clone());
        let limits = chosen.limits();
        let (device, queue) = pollster::block_on(chosen.request_device(&wgpu::DeviceDescriptor {
            label: Some("tiresweep"),
            required_features: wgpu::Features::SHADER_F64
                | (chosen.features() & wgpu::Features::TIMESTAMP_QUERY),
            required_limits: limits.clone(),
            ..Default::default()
        }))
        .map_err(|e| summary.device_error(e.to_string()))?;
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
        let timer = Timer::new(&device, &queue);
        Ok(Context {
            adapter: summary,
            device,
            queue,
            limits,
            failure,
            timer: Mutex::new(timer),
            device_seconds: Mutex::new([0.0; 4]),
            max_chunk: usize::MAX,
        })
    }

    /// The largest buffer a kernel may bind, bytes.
    pub(super) fn bind_limit(&self) -> u64 {
        self.limits
            .max_storage_buffer_binding_size
            .min(self.limits.max_buffer_size)
    }

    /// What the device-lost callback or the error handler recorded.
    pub(super) fn failure(&self) -> Option<String> {
        self.failure
            .lock()
            .unwrap_or_else(|p| p.into_inner())
            .clone()
    }

    /// A compute pipeline per entry point of `source`, over one bind group
    /// of a uniform (binding 0) and storage buffers (1.., `read_only` each).
    pub(super) fn pipelines(
        &self,
        label: &str,
        source: &str,
        read_only: &[bool],
        entries: &[&str],
    ) -> (wgpu::BindGroupLayout, Vec<wgpu::ComputePipeline>) {
        let d = &self.device;
        let module = d.create_shader_module(wgpu::ShaderModuleDescriptor {
            label: Some(label),
            source: wgpu::ShaderSource::Wgsl(source.into()),
        });
        let buffer = |binding: u32, ty| wgpu::BindGroupLayoutEntry {
            binding,
            visibility: wgpu::ShaderStages::COMPUTE,
            ty: wgpu::BindingType::Buffer {
                ty,
                has_dynamic_offset: false,
                min_binding_size: None,
            },
            count: None,
        };
        let mut layout_entries = vec![buffer(0, wgpu::BufferBindingType::Uniform)];
        layout_entries.extend(read_only.iter().enumerate().map(|(i, &read_only)| {
            buffer(i as u32 + 1, wgpu::BufferBindingType::Storage { read_only })
        }));
        let layout = d.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
            label: Some(label),
            entries: &layout_entries,
        });
        let pipeline_layout = d.create_pipeline_layout(&wgpu::PipelineLayoutDescriptor {
            label: Some(label),
            bind_group_layouts: &[Some(&layout)],
            immediate_size: 0,
        });
        let pipelines = entries
            .iter()
            .map(|entry| {
                d.create_compute_pipeline(&wgpu::ComputePipelineDescriptor {
                    label: Some(entry),
                    layout: Some(&pipeline_layout),
                    module: &module,
                    entry_point: Some(entry),
                    compilation_options: Default::default(),
                    cache: None,
                })
            })
            .collect();
        (layout, pipelines)
    }

    /// A bind group of `buffers` in binding order.
    pub(super) fn bind(
        &self,
        label: &str,
        layout: &wgpu::BindGroupLayout,
        buffers: &[&wgpu::Buffer],
    ) -> wgpu::BindGroup {
        let entries: Vec<wgpu::BindGroupEntry> = buffers
            .iter()
            .enumerate()
            .map(|(i, b)| wgpu::BindGroupEntry {
                binding: i as u32,
                resource: b.as_entire_binding(),
            })
            .collect();
        self.device.create_bind_group(&wgpu::BindGroupDescriptor {
            label: Some(label),
            layout,
            entries: &entries,
        })
    }

    /// A buffer of at least `size` bytes (a multiple of 8, never empty).
    pub(super) fn buffer(
        &self,
        label: &str,
        size: usize,
        usage: wgpu::BufferUsages,
    ) -> wgpu::Buffer {
        self.device.create_buffer(&wgpu::BufferDescriptor {
            label: Some(label),
            size: (size.max(1) as u64).next_multiple_of(8),
            usage,
            mapped_at_creation: false,
        })
    }

    /// Record one compute pass per `(pipeline, grid)` over `bind`, the
    /// timer's slots `first..` timing them.
    pub(super) fn passes(
        &self,
        enc: &mut wgpu::CommandEncoder,
        bind: &wgpu::BindGroup,
        passes: &[(&wgpu::ComputePipeline, (u32, u32))],
        timer: Option<&Timer>,
        first: u32,
    ) {
        for (i, &(pipeline, (x, y))) in passes.iter().enumerate() {
            let mut pass = enc.begin_compute_pass(&wgpu::ComputePassDescriptor {
                label: None,
                timestamp_writes: timer.and_then(|t| t.writes(first + i as u32)),
            });
            pass.set_pipeline(pipeline);
            pass.set_bind_group(0, bind, &[]);
            pass.dispatch_workgroups(x, y, 1);
        }
    }

    /// Add the device time of a finished submission's passes, pass i to
    /// stage `stages[i]` (0 assembly, 1 factoring, 2 cells, 3 contact).
    pub(super) fn add_device_seconds(&self, timer: Option<&Timer>, stages: &[usize]) {
        if let Some(secs) = timer.and_then(|t| t.seconds(&self.device, stages.len() as u32)) {
            let mut d = self
                .device_seconds
                .lock()
                .unwrap_or_else(|p| p.into_inner());
            for (&st, s) in stages.iter().zip(&secs) {
                d[st] += s;
            }
        }
    }

    /// Device seconds so far (assembly, factoring, cells, contact), where
    /// measured.
    pub(super) fn device_seconds(&self) -> Option<[f64; 4]> {
        let timed = self
            .timer
            .lock()
            .unwrap_or_else(|p| p.into_inner())
            .is_some();
        timed.then(|| {
            *self
                .device_seconds
                .lock()
                .unwrap_or_else(|p| p.into_inner())
        })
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

    /// The 2-D grid of workgroups that covers `groups` workgroups within
    /// the dispatch limits (the shaders linearise it).
    pub(super) fn workgroups(&self, groups: usize) -> Result<(u32, u32), String> {
        let maxdim = self.limits.max_compute_workgroups_per_dimension.max(1) as u64;
        let groups = groups as u64;
        let x = groups.min(maxdim);
        let y = groups.div_ceil(x.max(1));
        if y > maxdim {
            return Err(format!("{groups} workgroups exceed the dispatch limits"));
        }
        Ok((x as u32, y.max(1) as u32))
    }

    /// The grid of [`WORKGROUP`]-thread workgroups that covers `threads`.
    pub(super) fn grid(&self, threads: usize) -> Result<(u32, u32), String> {
        self.workgroups(threads.div_ceil(WORKGROUP as usize))
    }

    /// `run` over the chunks of `len` jobs of at most `cap` each, every
    /// chunk inside error scopes: a validation, memory or internal error,
    /// or a panic in wgpu, fails the batch with `fail(chunk, why)`, and
    /// `forget` drops the buffers (they may be the culprit; fresh ones are
    /// made next time).
    pub(super) fn chunked<R>(
        &self,
        len: usize,
        cap: usize,
        fail: impl Fn(std::ops::Range<usize>, String) -> AssemblyError,
        forget: &dyn Fn(),
        mut run: impl FnMut(std::ops::Range<usize>) -> Result<Vec<R>, String>,
    ) -> Result<Vec<R>, AssemblyError> {
        let mut out = Vec::with_capacity(len);
        let cap = cap.max(1);
        for start in (0..len).step_by(cap) {
            let range = start..(start + cap).min(len);
            let what = range.clone();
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
            let result = match scoped {
                Some(e) => Err(e),
                None => result,
            };
            match result {
                Ok(m) => out.extend(m),
                Err(e) => {
                    forget();
                    return Err(fail(what, e));
                }
            }
        }
        Ok(out)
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

/// A kernel's reusable buffers: kept between batches, made anew when
/// missing or unfit for the next one, dropped after a failure (they may be
/// its cause).
pub(super) struct Reused<B>(Mutex<Option<B>>);

impl<B> Reused<B> {
    pub(super) fn new() -> Reused<B> {
        Reused(Mutex::new(None))
    }

    /// Drop them.
    pub(super) fn forget(&self) {
        *self.0.lock().unwrap_or_else(|p| p.into_inner()) = None;
    }

    /// `run` on the buffers kept if they `fit`, else on fresh ones from
    /// `make` (the old ones dropped first).
    pub(super) fn with<R>(
        &self,
        fit: impl Fn(&B) -> bool,
        make: impl FnOnce() -> B,
        run: impl FnOnce(&B) -> R,
    ) -> R {
        let mut slot = self.0.lock().unwrap_or_else(|p| p.into_inner());
        if !slot.as_ref().is_some_and(fit) {
            *slot = None;
            *slot = Some(make());
        }
        run(slot.as_ref().expect("buffers were just made"))
    }
}
