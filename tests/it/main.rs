//! The integration tests, one module per subject, linked into one binary
//! (a cold `cargo test` links it once instead of once per subject).
//! `common` drives the real binary; GPU tests skip visibly without an
//! adapter (see `gpu`).

mod common;

mod cli;
mod design;
mod fit;
mod fuzz;
mod geometry;
mod gpu;
mod inflation;
mod list;
mod load_cases;
mod loading;
mod obstacle;
mod pipeline;
mod plot;
mod quoted;
mod reference;
mod refine;
mod report;
mod sensitivity;
mod sweep;
mod sweep_folders;
mod units;
