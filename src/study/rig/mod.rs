//! Rig data (README "Rig data"): measured points read from a CSV
//! ([`data`]), the model at each and the residuals ([`compare`]), and the
//! fit of a tire's uncertain keys to them ([`fit`]).

pub mod compare;
pub mod data;
pub mod fit;

pub use data::{Given, Quantity, RigData, RigRow};
