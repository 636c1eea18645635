//! The path layer (thesis sec. 5.3.6, third layer): the cells under the current planned path.

use super::layers::OccupancyMap;
use super::raycast::traverse;

impl OccupancyMap {
    /// Replaces the path layer with the polyline through NED points `points` [m].
    pub fn set_path(&mut self, points: impl IntoIterator<Item = (f64, f64)>) {
        self.revision += 1;
        let old = std::mem::take(&mut self.path_cells);
        for &idx in &old {
            if let Some(p) = self.path.get_mut(idx) {
                *p = false;
            }
            self.touch_tile(idx);
        }
        let mut cells = old;
        cells.clear();
        let (rows, cols) = self.size();
        let mut prev: Option<(f64, f64)> = None;
        for (x, y) in points {
            let cur = self.grid_coords(x, y);
            let from = prev.unwrap_or(cur);
            traverse(rows, cols, from, cur, |r, c, _| {
                let idx = r * cols + c;
                if !self.path[idx] {
                    self.path[idx] = true;
                    cells.push(idx);
                }
                true
            });
            prev = Some(cur);
        }
        for &idx in &cells {
            self.touch_tile(idx);
        }
        self.path_cells = cells;
    }
}
