//! Many designs, layer 6 (docs/architecture.md): sweeps with their output
//! folders, shards and merge ([`sweep`]), the Pareto filter ([`pareto`]) and
//! what is read off a front ([`indicators`]),
//! Sobol indices ([`sobol`]), rig data and the fit of a tire to it
//! ([`rig`]) and the phase benchmark ([`phases`]).

pub(crate) mod indicators;
pub mod pareto;
pub mod phases;
pub mod rig;
pub mod sobol;
pub mod sweep;
