//! Stage 2, loading (docs/model.md §8): the inflated tire pressed against a flat
//! frictionless plane, by deflection or by load. A linear perturbation about
//! the inflated state; the increment minimises `U_e + U_sigma - p V2 + U_tread`.

mod figures;
mod solver;

pub use figures::{BEAD_ZONE, FootprintCell, LoadFigures, LoadReport, MidlineTable};
pub use solver::{Ahead, LoadSolver, Start, Tread, stage2_terms};
