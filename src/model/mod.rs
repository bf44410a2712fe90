//! Model A's inputs and operators, layer 2 (docs/architecture.md): units and
//! plausible ranges, the tire file, the midline, the laminate, the Ritz basis
//! and the harmonic energy matrices of one design. Nothing here solves.

pub mod basis;
pub mod design;
pub mod energy;
pub mod error;
pub mod geometry;
pub mod kinematics;
pub mod laminate;
pub mod limits;
pub mod tire;
pub mod units;
pub mod values;
