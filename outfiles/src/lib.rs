//! Output files shared by `ringsim` and the FE application (`fea_offline`, `fe_tire`'s
//! checkpoints):
//!
//! - [`write_atomic`]: a file written whole or not at all (a temporary file in the same
//!   directory, then a rename), so that a run killed while writing leaves the previous file or
//!   none, never half of one;
//! - [`LinePlot`]: an SVG figure of curves over one abscissa, with an optional second ordinate
//!   axis on the right, in a caller's [`Style`];
//! - [`HeatMap`]: an SVG map of a value on a grid of cells, coloured, with a colour bar.

mod atomic;
mod heatmap;
mod plot;

pub use atomic::{WriteError, write_atomic};
pub use heatmap::{HeatMap, viridis};
pub use plot::{Legend, LinePlot, Series, Style, padded_range};
