//! Dependency-free raster plotting for the report figures: a canvas with lines, filled cells
//! and polygons ([`Canvas`]), data axes with ticks and legends ([`Axes`]), a built-in 5×7
//! font ([`font`]) and stacked time-series panels ([`panels`]); PNG via the `png` crate.

pub mod axes;
pub mod canvas;
pub mod font;
pub mod panels;

pub use axes::{Axes, PixelRect, Stroke};
pub use canvas::{Canvas, PngError, Rgb};
pub use panels::{Panel, Series, PALETTE};
