//! Where a batch's matrices are assembled, layer 4 (docs/architecture.md):
//! the seam ([`assembly`]) with its CPU implementation, and the WGSL twin on
//! a wgpu device ([`gpu`]).

pub mod assembly;
pub mod gpu;

mod choice;

pub use assembly::Kind;
pub use choice::{Backend, assembler_for};
