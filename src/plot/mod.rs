//! Plots of every bifur result file (`bifur plot`): branches with stable
//! parts solid and unstable parts dashed and special points labelled,
//! two-parameter curves, sweeps as dot clouds, Poincaré sections, heat maps
//! of grid maps, time series and Lyapunov traces. Several files overlay.

pub mod bars;
pub mod layers;
pub mod render;
pub mod units;

pub use bars::render_bars;
pub use layers::{layers_of_file, Axes, FileLayers, Layer};
pub use render::{render, FigureStyle};
pub use units::DisplayUnit;
