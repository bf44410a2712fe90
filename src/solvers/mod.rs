//! The solves, layer 3 (docs/architecture.md): model A's inflation, contact
//! and loading in the linear and nonlinear kinematics, and model B's
//! obstacle traversal. One design at a time; batching is the backends' job.

pub mod contact;
pub mod inflation;
pub mod loading;
pub mod nonlinear;
pub mod obstacle;
