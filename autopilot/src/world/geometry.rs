//! Grid geometry: THE one conversion between map cells and world (NED) positions.
//!
//! Row 0 is the top of the picture, which is north. Cell (row, col) covers
//! x ∈ [x0 + (rows−1−row)·res, x0 + (rows−row)·res), y ∈ [y0 + col·res, y0 + (col+1)·res),
//! so its centre is at x = x0 + (rows−1−row+0.5)·res, y = y0 + (col+0.5)·res, where
//! (x0, y0) = `origin_ned` is the world position of the map's south-west corner.
//! Nobody else converts (DESIGN.md, "Map images").

use serde::{Deserialize, Serialize};

/// A cell of a grid: row 0 at the top (north), column 0 at the left (west).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord, Serialize, Deserialize)]
pub struct Cell {
    /// Row, counted from the top (north) edge.
    pub row: usize,
    /// Column, counted from the left (west) edge.
    pub col: usize,
}

impl Cell {
    /// The cell at `row`, `col`.
    #[must_use]
    pub const fn new(row: usize, col: usize) -> Self {
        Self { row, col }
    }
}

/// Size, resolution and placement of a grid in the NED world frame.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct GridGeometry {
    /// Number of rows (north-south extent in cells).
    pub rows: usize,
    /// Number of columns (east-west extent in cells).
    pub cols: usize,
    /// Edge length of a cell [m].
    pub resolution_m: f64,
    /// World position [x north, y east] of the grid's south-west corner [m].
    pub origin_ned: [f64; 2],
}

impl GridGeometry {
    /// A geometry; resolution must be finite and positive (checked by the map loaders, see
    /// [`super::MapError::BadResolution`]).
    #[must_use]
    pub const fn new(rows: usize, cols: usize, resolution_m: f64, origin_ned: [f64; 2]) -> Self {
        Self {
            rows,
            cols,
            resolution_m,
            origin_ned,
        }
    }

    /// Number of cells.
    #[must_use]
    pub const fn len(&self) -> usize {
        self.rows * self.cols
    }

    /// True when the grid has no cells.
    #[must_use]
    pub const fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// True when the cell is inside the grid.
    #[must_use]
    pub const fn contains(&self, cell: Cell) -> bool {
        cell.row < self.rows && cell.col < self.cols
    }

    /// Row-major index of a cell (row · cols + col), `None` outside the grid.
    #[must_use]
    pub const fn index(&self, cell: Cell) -> Option<usize> {
        if self.contains(cell) {
            Some(cell.row * self.cols + cell.col)
        } else {
            None
        }
    }

    /// The cell at a row-major index, `None` outside the grid.
    #[must_use]
    pub const fn cell_of_index(&self, index: usize) -> Option<Cell> {
        if index < self.len() {
            Some(Cell::new(index / self.cols, index % self.cols))
        } else {
            None
        }
    }

    /// World position [x north, y east] of a cell's centre [m]. Defined for any cell, also
    /// outside the grid.
    #[must_use]
    pub fn cell_center_ned(&self, cell: Cell) -> [f64; 2] {
        let res = self.resolution_m;
        [
            self.origin_ned[0] + (self.rows as f64 - 1.0 - cell.row as f64 + 0.5) * res,
            self.origin_ned[1] + (cell.col as f64 + 0.5) * res,
        ]
    }

    /// The cell containing a world position, `None` outside the grid (or non-finite input).
    /// Cells are half-open: the south and west edges belong to the cell.
    #[must_use]
    pub fn cell_at_ned(&self, x_ned_m: f64, y_ned_m: f64) -> Option<Cell> {
        let (i, j) = self.lattice_at_ned(x_ned_m, y_ned_m)?;
        self.cell_of_lattice(i, j)
    }

    /// Row-major index of the cell containing a world position, `None` outside the grid (the
    /// flat-array form of [`Self::cell_at_ned`] that the map layers and cost map use).
    #[must_use]
    pub fn index_at_ned(&self, x_ned_m: f64, y_ned_m: f64) -> Option<usize> {
        self.cell_at_ned(x_ned_m, y_ned_m)
            .and_then(|c| self.index(c))
    }

    /// Lattice coordinates (i north-up from the south edge, j = column) of the cell containing a
    /// world position, possibly outside the grid; `None` for non-finite input or overflow.
    /// Used by ray casting, which walks `i` and `j` as integers.
    #[must_use]
    pub fn lattice_at_ned(&self, x_ned_m: f64, y_ned_m: f64) -> Option<(i64, i64)> {
        let fi = ((x_ned_m - self.origin_ned[0]) / self.resolution_m).floor();
        let fj = ((y_ned_m - self.origin_ned[1]) / self.resolution_m).floor();
        let limit = 9.0e15;
        if fi.is_finite() && fj.is_finite() && fi.abs() < limit && fj.abs() < limit {
            Some((fi as i64, fj as i64))
        } else {
            None
        }
    }

    /// The cell at lattice coordinates (i counted north from the south edge, j = column),
    /// `None` outside the grid.
    #[must_use]
    pub fn cell_of_lattice(&self, i: i64, j: i64) -> Option<Cell> {
        let i = usize::try_from(i).ok()?;
        let j = usize::try_from(j).ok()?;
        if i < self.rows && j < self.cols {
            Some(Cell::new(self.rows - 1 - i, j))
        } else {
            None
        }
    }

    /// World bounds of a cell: [x_min, x_max, y_min, y_max] [m].
    #[must_use]
    pub fn cell_bounds_ned(&self, cell: Cell) -> [f64; 4] {
        let [cx, cy] = self.cell_center_ned(cell);
        let h = 0.5 * self.resolution_m;
        [cx - h, cx + h, cy - h, cy + h]
    }

    /// World extent of the grid: [x_min, x_max, y_min, y_max] [m].
    #[must_use]
    pub fn extent_ned(&self) -> [f64; 4] {
        let [x0, y0] = self.origin_ned;
        [
            x0,
            x0 + self.rows as f64 * self.resolution_m,
            y0,
            y0 + self.cols as f64 * self.resolution_m,
        ]
    }

    /// The neighbour `d_row`, `d_col` away, `None` when it falls outside the grid.
    #[must_use]
    pub fn offset(&self, cell: Cell, d_row: isize, d_col: isize) -> Option<Cell> {
        let row = cell.row.checked_add_signed(d_row)?;
        let col = cell.col.checked_add_signed(d_col)?;
        let c = Cell::new(row, col);
        self.contains(c).then_some(c)
    }

    /// Iterates over all cells in row-major order.
    pub fn cells(&self) -> impl Iterator<Item = Cell> + '_ {
        (0..self.len()).map(|i| Cell::new(i / self.cols, i % self.cols))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn top_left_cell_is_north_west() {
        let g = GridGeometry::new(4, 3, 0.5, [10.0, -2.0]);
        // Centre of (0, 0): x = 10 + (4-1-0+0.5)·0.5 = 11.75, y = -2 + 0.25 (exact).
        assert_eq!(g.cell_center_ned(Cell::new(0, 0)), [11.75, -1.75]);
        assert_eq!(g.cell_center_ned(Cell::new(3, 2)), [10.25, -0.75]);
        assert_eq!(g.extent_ned(), [10.0, 12.0, -2.0, -0.5]);
    }

    #[test]
    fn centre_and_lookup_round_trip() {
        let g = GridGeometry::new(7, 5, 0.1, [1.0, 2.0]);
        for cell in g.cells() {
            let [x, y] = g.cell_center_ned(cell);
            assert_eq!(g.cell_at_ned(x, y), Some(cell));
            assert_eq!(g.cell_of_index(g.index(cell).unwrap()), Some(cell));
        }
        assert_eq!(g.cell_at_ned(0.99, 2.2), None);
        assert_eq!(g.cell_at_ned(1.05, 1.99), None);
        assert_eq!(g.cell_at_ned(1.71, 2.2), None);
        assert_eq!(g.cell_at_ned(f64::NAN, 2.2), None);
        assert_eq!(g.offset(Cell::new(0, 0), -1, 0), None);
        assert_eq!(g.offset(Cell::new(0, 0), 1, 4), Some(Cell::new(1, 4)));
        assert_eq!(g.offset(Cell::new(0, 0), 1, 5), None);
    }

    #[test]
    fn bounds_contain_centre() {
        let g = GridGeometry::new(3, 3, 0.2, [0.0, 0.0]);
        let b = g.cell_bounds_ned(Cell::new(2, 0));
        // South-west cell spans [0, 0.2] × [0, 0.2] (1e-12 m).
        for (got, want) in b.iter().zip([0.0, 0.2, 0.0, 0.2]) {
            assert!((got - want).abs() < 1e-12, "{b:?}");
        }
    }
}
