//! The `--backend` choice and the assembler it gives.

use super::assembly::{Assembler, Cpu};
use super::gpu::{self, GpuAssembler};
use crate::model::error::Result;

/// The `--backend` choice.
#[derive(Clone, Copy, Debug, PartialEq, Eq, clap::ValueEnum)]
pub enum Backend {
    /// A hardware GPU adapter with f64 when there is one, else the CPU.
    Auto,
    Cpu,
    /// The GPU, or an error saying why not.
    Gpu,
}

/// The assembler for a `--backend` choice.
pub fn assembler_for(backend: Backend) -> Result<Box<dyn Assembler>> {
    match backend {
        Backend::Cpu => Ok(Box::new(Cpu)),
        // a hardware adapter with f64 when there is one (a software device
        // is for tests, not speed: only when WGPU_ADAPTER_NAME names it);
        // on Linux without a GPU device node, no probe (gpu::auto_should_probe)
        Backend::Auto if !gpu::auto_should_probe() => Ok(Box::new(Cpu)),
        Backend::Auto => Ok(match GpuAssembler::new(false) {
            Ok(g) => Box::new(g),
            Err(_) => Box::new(Cpu),
        }),
        Backend::Gpu => match GpuAssembler::new(false) {
            Ok(g) => Ok(Box::new(g)),
            Err(e) => Err(crate::input_err!("--backend gpu: {e}")),
        },
    }
}
