//! Canvas drawing with plotters-canvas, and the pure geometry behind it.

pub mod axes;
pub mod canvas_size;
pub mod contour;
pub mod decimate;
pub mod palette;
pub mod plot_lines;
pub mod strokes;
pub mod timeseries;
pub mod transform;
