//! Many designs, layer 6 (docs/architecture.md): sweeps with their output
//! folders, shards and merge ([`sweep`]), the Pareto filter ([`pareto`]) and
//! what is read off a front ([`indicators`]),
//! Sobol indices ([`sobol`]) and the phase benchmark ([`phases`]).

pub(crate) mod indicators;
pub mod pareto;
pub mod phases;
pub mod sobol;
pub mod sweep;
