//! Canvas drawing with plotters-canvas, and the pure geometry behind it.

pub mod axes;
pub mod contour;
pub mod decimate;
pub mod defs;
pub mod palette;
pub mod strokes;
pub mod surface;
pub mod timeseries;
pub mod transform;
