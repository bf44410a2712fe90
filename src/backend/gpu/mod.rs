//! The GPU backend: WGSL compute shaders (top-level `shaders/`) behind the
//! [`crate::backend::assembly::Assembler`] seam, through wgpu.
//!
//! Everything runs in f64 (`SHADER_F64`): shell matrices mix membrane and
//! bending scales over many orders of magnitude. Vulkan has no f64
//! transcendental functions, so the CPU tabulates everything trigonometric
//! and the shaders only multiply, add and divide.
//!
//! Adapter choice: backends from `WGPU_BACKEND` (default Vulkan, and DX12 on
//! Windows); `WGPU_ADAPTER_NAME` picks an adapter by (case-insensitive)
//! substring of its name, software ones included. Otherwise the best
//! hardware adapter with f64 is used (discrete, integrated, virtual, other),
//! and a software adapter (device type Cpu, e.g. Mesa's llvmpipe) only when
//! the caller allows it: it is a correctness vehicle for tests, not speed.

mod adapter;
pub mod assemble;
mod factor;
mod timing;

pub(crate) use adapter::auto_should_probe;
pub use adapter::{AdapterSummary, GpuError, adapters, adapters_report, selected_adapter};
pub use assemble::GpuAssembler;
