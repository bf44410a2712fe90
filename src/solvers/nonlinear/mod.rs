//! The geometrically nonlinear mode (docs/model.md §11): Green-Lagrange membrane
//! strains, the exact follower-pressure volume, the tread at the deformed
//! surface, solved by Newton (stage 1) and Newton-Krylov with semismooth
//! contact (stage 2).

// index loops over grid points and quantities read as the equations do
#![allow(clippy::needless_range_loop)]

pub mod field;
pub mod figures;
pub mod model;
mod pcg;
mod potential;
pub mod solve;
pub mod strain;

pub use model::ShellModel;
pub use solve::{NonlinearSolver, Solved};

#[cfg(test)]
mod tests;
