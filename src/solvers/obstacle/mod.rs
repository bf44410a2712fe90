//! Model B (docs/model.md §10, Lessem & Green 1968): the tire's non-rotating active
//! region as radial springs, towed over a rigid obstacle on a carriage.

pub mod profile;
mod setup;
mod sweep;
mod traverse;

pub(crate) use setup::{Calibration, G, free_radius, in_range};
pub use setup::{Carriage, Names, Segments, short};
pub use sweep::{
    DEFAULT_ACTIVE_ANGLE_DEG, DEFAULT_SPEED, SWEEP_KEYS, SWEEP_OUTPUTS, SweepObstacle,
    sweep_outputs,
};
pub use traverse::{ObstacleReport, Run, RunFigures, Sample, Traversal};
