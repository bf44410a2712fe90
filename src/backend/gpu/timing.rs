//! Device time of the compute passes, from timestamp queries where the
//! adapter has them (`TIMESTAMP_QUERY`): `summary.json`'s
//! `stage_seconds.<stage>.device`. Without them the device time is not
//! known and stays null; nothing else depends on it.

use std::sync::{Arc, Mutex};

/// Most passes timed in one submission (assembly 2, factoring 4, cells 2,
/// contact 1).
const MAX_PASSES: u32 = 12;

/// A query set with a begin and an end slot per pass, and the buffers its
/// values are resolved into and read back from.
pub(super) struct Timer {
    set: wgpu::QuerySet,
    resolve: wgpu::Buffer,
    read: wgpu::Buffer,
    /// Nanoseconds per tick.
    period: f64,
}

impl Timer {
    /// A timer, if the device was opened with timestamp queries.
    pub(super) fn new(device: &wgpu::Device, queue: &wgpu::Queue) -> Option<Timer> {
        if !device.features().contains(wgpu::Features::TIMESTAMP_QUERY) {
            return None;
        }
        let bytes = u64::from(2 * MAX_PASSES) * 8;
        let buf = |label, usage| {
            device.create_buffer(&wgpu::BufferDescriptor {
                label: Some(label),
                size: bytes,
                usage,
                mapped_at_creation: false,
            })
        };
        use wgpu::BufferUsages as U;
        Some(Timer {
            set: device.create_query_set(&wgpu::QuerySetDescriptor {
                label: Some("pass timestamps"),
                ty: wgpu::QueryType::Timestamp,
                count: 2 * MAX_PASSES,
            }),
            resolve: buf("timestamps", U::QUERY_RESOLVE | U::COPY_SRC),
            read: buf("timestamps read", U::MAP_READ | U::COPY_DST),
            period: f64::from(queue.get_timestamp_period()),
        })
    }

    /// The timestamp writes of pass `i` of a submission.
    pub(super) fn writes(&self, i: u32) -> Option<wgpu::ComputePassTimestampWrites<'_>> {
        (i < MAX_PASSES).then_some(wgpu::ComputePassTimestampWrites {
            query_set: &self.set,
            beginning_of_pass_write_index: Some(2 * i),
            end_of_pass_write_index: Some(2 * i + 1),
        })
    }

    /// Record the resolution of the first `passes` passes' timestamps.
    pub(super) fn resolve(&self, enc: &mut wgpu::CommandEncoder, passes: u32) {
        let n = passes.min(MAX_PASSES);
        enc.resolve_query_set(&self.set, 0..2 * n, &self.resolve, 0);
        enc.copy_buffer_to_buffer(&self.resolve, 0, &self.read, 0, u64::from(2 * n) * 8);
    }

    /// Seconds each of the first `passes` passes took on the device, once
    /// the submission is done (None when they cannot be read).
    pub(super) fn seconds(&self, device: &wgpu::Device, passes: u32) -> Option<Vec<f64>> {
        let n = passes.min(MAX_PASSES);
        let slice = self.read.slice(..u64::from(2 * n) * 8);
        let done: Arc<Mutex<Option<bool>>> = Arc::new(Mutex::new(None));
        {
            let d = done.clone();
            slice.map_async(wgpu::MapMode::Read, move |r| {
                *d.lock().unwrap_or_else(|p| p.into_inner()) = Some(r.is_ok());
            });
        }
        device.poll(wgpu::PollType::wait_indefinitely()).ok()?;
        if *done.lock().unwrap_or_else(|p| p.into_inner()) != Some(true) {
            return None;
        }
        let ticks: Vec<u64> = bytemuck::pod_collect_to_vec(&slice.get_mapped_range().ok()?);
        self.read.unmap();
        Some(
            ticks
                .chunks_exact(2)
                .map(|t| t[1].saturating_sub(t[0]) as f64 * self.period * 1e-9)
                .collect(),
        )
    }
}
