//! TEMPORARY stand-in for `crate::world::GridGeometry` until it lands on main (to be deleted).
#![allow(missing_docs)]

#[derive(Debug, Clone, Copy, PartialEq)]
pub struct GridGeometry {
    pub rows: usize,
    pub cols: usize,
    pub resolution_m: f64,
    pub origin_x_m: f64,
    pub origin_y_m: f64,
}

impl GridGeometry {
    pub fn rows(&self) -> usize { self.rows }
    pub fn cols(&self) -> usize { self.cols }
    pub fn resolution_m(&self) -> f64 { self.resolution_m }
    pub fn cell_centre(&self, row: usize, col: usize) -> (f64, f64) {
        (
            self.origin_x_m + ((self.rows - 1 - row) as f64 + 0.5) * self.resolution_m,
            self.origin_y_m + (col as f64 + 0.5) * self.resolution_m,
        )
    }
}
