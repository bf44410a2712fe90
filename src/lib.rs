//! tiresweep: structural analysis and design sweeps of bias-ply tires.
//!
//! The crate is layered; each layer imports only the layers before it in
//! this list (docs/architecture.md maps the tree and states the rules):
//! [`numeric`] -> [`model`] -> [`solvers`] -> [`backend`] -> [`report`] ->
//! [`study`] -> [`page`] -> [`cli`].

pub mod backend;
pub mod cli;
pub mod model;
pub mod numeric;
pub mod page;
pub mod report;
pub mod solvers;
pub mod study;
