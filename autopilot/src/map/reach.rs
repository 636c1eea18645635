//! The reachable region (thesis 5.3, issue 3): the cells connected to the vessel through
//! traversable cells, with the planner's connectivity (8-connected, no corner cutting).

use super::cost::{CellClass, CostMap};

/// Reusable flood fill over a [`CostMap`].
#[derive(Debug, Clone, Default)]
pub struct Reachable {
    reached: Vec<bool>,
    stack: Vec<usize>,
    count: usize,
}

impl Reachable {
    /// An empty region.
    #[must_use]
    pub fn new() -> Self {
        Self::default()
    }

    /// Fills from cell `start` through cells of class Free (and Unknown when `through_unknown`).
    /// The start cell counts as reached whatever its class (the vessel is there), unless it is
    /// outside the map. Returns the number of reached cells.
    pub fn fill(&mut self, cost: &CostMap, start: usize, through_unknown: bool) -> usize {
        let (rows, cols) = cost.size();
        let n = rows * cols;
        self.reached.clear();
        self.reached.resize(n, false);
        self.stack.clear();
        self.count = 0;
        if start >= n {
            return 0;
        }
        let ok = |i: usize| match cost.class(i) {
            CellClass::Free => true,
            CellClass::Unknown => through_unknown,
            _ => false,
        };
        self.reached[start] = true;
        self.count = 1;
        self.stack.push(start);
        while let Some(cur) = self.stack.pop() {
            let (r, c) = ((cur / cols) as isize, (cur % cols) as isize);
            let at = |dr: isize, dc: isize| -> Option<usize> {
                let (nr, nc) = (r + dr, c + dc);
                (nr >= 0 && nc >= 0 && nr < rows as isize && nc < cols as isize)
                    .then(|| nr as usize * cols + nc as usize)
            };
            let open = |dr, dc| at(dr, dc).filter(|&i| ok(i));
            for (dr, dc) in [
                (-1, -1),
                (-1, 0),
                (-1, 1),
                (0, -1),
                (0, 1),
                (1, -1),
                (1, 0),
                (1, 1),
            ] {
                let Some(nb) = open(dr, dc) else { continue };
                if dr != 0 && dc != 0 && (open(dr, 0).is_none() || open(0, dc).is_none()) {
                    continue; // no corner cutting, as in the planner
                }
                if !self.reached[nb] {
                    self.reached[nb] = true;
                    self.count += 1;
                    self.stack.push(nb);
                }
            }
        }
        self.count
    }

    /// Whether cell `idx` was reached by the last fill.
    #[must_use]
    pub fn contains(&self, idx: usize) -> bool {
        self.reached.get(idx).copied().unwrap_or(false)
    }

    /// Number of reached cells.
    #[must_use]
    pub fn len(&self) -> usize {
        self.count
    }

    /// True when nothing was reached.
    #[must_use]
    pub fn is_empty(&self) -> bool {
        self.count == 0
    }

    /// The reached mask, row-major.
    #[must_use]
    pub fn mask(&self) -> &[bool] {
        &self.reached
    }
}
