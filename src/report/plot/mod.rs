//! Pictures with plotters, SVG or PNG by the output's extension: the
//! footprint pressure map and the midlines at theta = 0 (seed Figs. 8-11),
//! x-y curves, scatter plots (the Pareto front, `tiresweep plot`), the
//! model B history and the table of Sobol indices. Every value encoded by colour has a colour bar with its
//! unit.

mod draw;
mod indices;
mod input;
mod lines;
mod load;
mod scatter;

pub(crate) use draw::drawn;
pub use draw::{ColourScale, ImageFormat, PressureScale, label};
pub use indices::{IndexTable, Interval, indices};
pub use input::{Columns, numeric_columns, read_columns};
pub use lines::{Move, Panel, Series, curves, history, moves, panels};
pub(crate) use load::cell_half_sizes_in;
pub use load::load_plot;
pub use scatter::{FRONT, GREY, LIGHT, Mark, PLAIN, Scatter, scatter};
