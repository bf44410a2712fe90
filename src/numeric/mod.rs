//! Numerics with no knowledge of tires, layer 1 (docs/architecture.md): dense SPD solves and the eight-lane
//! block kernels ([`solve`]), scalar root finding ([`roots`]) and the
//! floating-point environment of the hot loops ([`simd`]).

pub mod roots;
pub mod simd;
pub mod solve;
