//! The GPU backend: WGSL compute shaders (top-level `shaders/`) behind the
//! [`crate::backend::assembly::Assembler`] seam, through wgpu.
//!
//! Everything runs in f64 (`SHADER_F64`): shell matrices mix membrane and
//! bending scales over many orders of magnitude. Vulkan has no f64
//! transcendental functions, so the CPU tabulates everything trigonometric
//! and the shaders only multiply, add, divide and take square roots.
//!
//! Adapter choice: backends from `WGPU_BACKEND` (default Vulkan, and DX12 on
//! Windows); `WGPU_ADAPTER_NAME` picks an adapter by (case-insensitive)
//! substring of its name, software ones included. Otherwise the best
//! hardware adapter with f64 is used (discrete, integrated, virtual, other),
//! and a software adapter (device type Cpu, e.g. Mesa's llvmpipe) only when
//! the caller allows it: it is a correctness vehicle for tests, not speed.
//!
//! The children, each using only those before it: `timing` (timestamps),
//! `adapter` (finding one), `context` (the opened device and what the
//! kernels share), `assemble`, `compliance`, `contact` and `factor` (the
//! kernels' wrappers; `factor` records the passes of `compliance` and
//! `contact` in its submission); this module puts them together as
//! [`GpuAssembler`].

mod adapter;
pub mod assemble;
mod compliance;
mod contact;
mod context;
mod factor;
mod timing;

pub(crate) use adapter::auto_should_probe;
pub use adapter::{AdapterSummary, GpuError, adapters, selected_adapter};

use crate::backend::assembly::{Assembler, AssemblyError, AssemblyJob, FactorJob, Kind, stage};
use crate::model::basis::BasisTables;
use crate::model::energy::HarmonicMatrices;
use crate::solvers::contact::compliance::BlockFactors;
use assemble::Assembly;
use context::Context;
use factor::Factorer;
use std::sync::Arc;

/// The stages this backend runs on its device, in order.
const DEVICE_STAGES: &[&str] = &[
    stage::ASSEMBLE,
    stage::FACTOR,
    stage::COMPLIANCE,
    stage::CONTACT,
];

/// The GPU backend: one device, its kernels and their reusable buffers.
pub struct GpuAssembler {
    ctx: Context,
    assembly: Assembly,
    factorer: Factorer,
}

impl std::fmt::Debug for GpuAssembler {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("GpuAssembler")
            .field("adapter", &self.ctx.adapter.label())
            .finish()
    }
}

impl GpuAssembler {
    /// Open the device of the adapter chosen by the rules above
    /// (`allow_software` admits software adapters, for tests) and compile
    /// the kernels. Errors say why no adapter fits or the device failed.
    pub fn new(allow_software: bool) -> Result<GpuAssembler, GpuError> {
        let ctx = Context::open(allow_software)?;
        let scope = ctx.device.push_error_scope(wgpu::ErrorFilter::Validation);
        let assembly = Assembly::new(&ctx);
        let factorer = Factorer::new(&ctx);
        if let Some(e) = pollster::block_on(scope.pop()) {
            return Err(ctx.adapter.device_error(format!("shader pipelines: {e}")));
        }
        Ok(GpuAssembler {
            ctx,
            assembly,
            factorer,
        })
    }

    /// The adapter in use.
    pub fn adapter(&self) -> &AdapterSummary {
        &self.ctx.adapter
    }

    /// At most `designs` designs per chunk (tests of the chunked path; the
    /// device limits set the chunk size otherwise).
    #[doc(hidden)]
    pub fn with_chunk_limit(mut self, designs: usize) -> GpuAssembler {
        self.ctx.max_chunk = designs.max(1);
        self
    }

    /// Destroy the device (tests of the failure path): every later batch
    /// fails with an [`AssemblyError`].
    #[doc(hidden)]
    pub fn destroy_device(&self) {
        self.ctx.device.destroy();
    }

    /// Forget every kernel's buffers (after a failure: they may be its cause).
    fn forget_buffers(&self) {
        self.assembly.forget_buffers();
        self.factorer.forget_buffers();
    }
}

impl Assembler for GpuAssembler {
    fn kind(&self) -> Kind {
        Kind::Gpu
    }

    fn device(&self) -> String {
        self.ctx.adapter.name.clone()
    }

    fn assemble_batch(
        &self,
        basis: &BasisTables,
        jobs: &[AssemblyJob<'_>],
    ) -> Result<Vec<Arc<HarmonicMatrices>>, AssemblyError> {
        self.assembly
            .assemble_batch(&self.ctx, basis, jobs, &|| self.forget_buffers())
    }

    fn device_stages(&self) -> &'static [&'static str] {
        DEVICE_STAGES
    }

    fn contact_cells(&self) -> usize {
        contact::MAX_CELLS
    }

    fn device_seconds(&self) -> Vec<(&'static str, f64)> {
        match self.ctx.device_seconds() {
            Some([a, f, c, k]) => vec![
                (stage::ASSEMBLE, a),
                (stage::FACTOR, f),
                (stage::COMPLIANCE, c),
                (stage::CONTACT, k),
            ],
            None => vec![],
        }
    }

    fn factor_batch(
        &self,
        basis: &BasisTables,
        jobs: &[FactorJob<'_>],
    ) -> Result<Vec<BlockFactors>, AssemblyError> {
        self.factorer
            .factor_batch(&self.ctx, &self.assembly, basis, jobs, &|| {
                self.forget_buffers()
            })
    }
}

/// The model `gpu-info` sizes a submission for: the default N, nodes,
/// harmonics, tread stations (the cells and the two observers) and theta
/// cells.
fn chunk_example() -> [usize; 5] {
    use crate::model::tire::ModelOptions as M;
    let n = M::DEFAULT_N;
    [
        n,
        M::default_quadrature(n),
        M::DEFAULT_K,
        M::DEFAULT_TREAD_S + 2,
        M::DEFAULT_TREAD_THETA,
    ]
}

/// The text of `tiresweep gpu-info`: each adapter, its f64 support and
/// limits, the designs per device submission, which adapter the GPU
/// backend would use, and what runs on the device and what on the host.
pub fn adapters_report() -> String {
    let mut out = adapter::report(&|a| {
        // the kernels use 64 invocations per workgroup and no workgroup
        // storage; the largest buffer sizes the chunks
        let bind = a.max_storage_buffer_binding_size.min(a.max_buffer_size);
        let model = chunk_example();
        let [n, nq, k, ms, nt] = model;
        format!(
            "  designs per submission        {} (N = {n}, {nq} nodes, K = {k}, {ms} stations, {} cells)\n",
            factor::chunk_designs([bind, a.max_buffer_size], model),
            (ms - 2) * nt
        )
    });
    out.push_str(&format!(
        "on the device (the linear kinematics): {}: both assemblies, the harmonic blocks \
         factored, the compliance over the cells of each design's first contact grid \
         (unilateral contact) and, under deflection control, the contact on it (grids of at \
         most {} cells, {} active-set iterations)\n\
         on the host: geometry, the inflation solve, the compliance over the seed's rectangles \
         and any widened grid, the contact on those and the load search, the report, the \
         nonlinear kinematics and model B\n",
        DEVICE_STAGES.join(", "),
        contact::MAX_CELLS,
        contact::ITERATIONS,
    ));
    out
}

#[cfg(test)]
mod tests {
    /// Every shader of the crate: file name, source, the entry points its
    /// wrapper dispatches (in order) and the structs the wrapper uploads
    /// (WGSL name, Rust size in bytes, Rust field count).
    type Layouts = &'static [(&'static str, usize, usize)];
    const SHADERS: &[(&str, &str, &[&str], Layouts)] = &[
        (
            "assemble.wgsl",
            super::assemble::SOURCE,
            &["integrands", "products"],
            super::assemble::LAYOUTS,
        ),
        (
            "factor.wgsl",
            super::factor::SOURCE,
            &["blocks", "factor", "forward", "dots"],
            super::factor::LAYOUTS,
        ),
        (
            "compliance.wgsl",
            super::compliance::SOURCE,
            &["sums", "cells"],
            super::compliance::LAYOUTS,
        ),
        (
            "contact.wgsl",
            super::contact::SOURCE,
            &["contact"],
            super::contact::LAYOUTS,
        ),
    ];

    /// Every shader parses and validates with f64, on any machine (no
    /// device involved): a broken shader fails `cargo test` everywhere.
    #[test]
    fn shaders_validate_with_f64() {
        use naga::valid::{Capabilities, ValidationFlags, Validator};
        assert!(!SHADERS.is_empty());
        for &(name, source, wanted, layouts) in SHADERS {
            let module = naga::front::wgsl::parse_str(source)
                .unwrap_or_else(|e| panic!("{name}: {}", e.emit_to_string(source)));
            Validator::new(ValidationFlags::all(), Capabilities::FLOAT64)
                .validate(&module)
                .unwrap_or_else(|e| panic!("{name}: {}", e.emit_to_string(source)));
            // the entry points the wrapper dispatches
            let entries: Vec<&str> = module
                .entry_points
                .iter()
                .map(|e| e.name.as_str())
                .collect();
            assert_eq!(entries, wanted, "{name}");
            // the structs the host writes: WGSL's layout is the Rust one
            for &(ty, size, fields) in layouts {
                let found = module
                    .types
                    .iter()
                    .find_map(|(_, t)| match (&t.name, &t.inner) {
                        (Some(n), naga::TypeInner::Struct { members, span }) if n == ty => {
                            Some((*span as usize, members.len()))
                        }
                        _ => None,
                    });
                assert_eq!(
                    found,
                    Some((size, fields)),
                    "{name}: struct {ty} (size, fields)"
                );
            }
            // and without f64 the same shader is refused: it really is f64
            assert!(
                Validator::new(ValidationFlags::all(), Capabilities::empty())
                    .validate(&module)
                    .is_err()
            );
        }
    }
}
