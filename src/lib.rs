//! tiresweep: structural analysis and design sweeps of bias-ply tires.
//!
//! Data flow (README "Architecture"): tire file ([`tire`]) -> midline
//! ([`geometry`]) and laminate ([`laminate`]) at the Gauss nodes ([`design`],
//! [`basis`]) -> harmonic matrices ([`energy`], via [`kinematics`]) -> solve
//! ([`inflation`]) -> reports ([`output`]).

pub mod assembly;
pub mod basis;
pub mod bench;
pub mod cli;
pub mod contact;
pub mod design;
pub mod energy;
pub mod error;
pub mod geometry;
pub mod gpu;
pub mod inflation;
pub mod kinematics;
pub mod laminate;
pub mod limits;
pub mod loading;
pub mod nonlinear;
pub mod obstacle;
pub mod output;
pub mod pareto;
pub mod plot;
pub mod roots;
pub mod sensitivity;
pub mod simd;
pub mod solve;
pub mod sweep;
pub mod tire;
pub mod units;
