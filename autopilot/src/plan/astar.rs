//! 8-connected A* on a flat grid: the search core shared by the cost-map planner and the Moving AI
//! benchmark runner.
//!
//! The grid is `rows × cols` cells, index `row * cols + col`. A cell's weight comes from a
//! [`CellWeight`] (∞ = blocked). Moving from cell a to a neighbour b costs
//! `step × (w(a) + w(b)) / 2` with `step` = 1 (straight) or √2 (diagonal) cells, times the cell
//! size. With all weights 1 this is exactly Moving AI's octile metric. Diagonal moves need both
//! orthogonal neighbours passable (no corner cutting).
//!
//! The heuristic is the octile distance times the smallest weight any cell can have: for an edge
//! a→b, `c(a,b) ≥ step × w_min ≥ h(a) − h(b)` (octile distance is consistent under unit steps), so
//! it is admissible and consistent and the first time the goal is popped its cost is optimal.
//!
//! All buffers live in [`GridAstar`] and are reused: generation stamps mark which `g` values are
//! valid, so a query neither clears arrays nor allocates once the buffers have grown to the grid.

use super::heap::{self, QuadHeap};

/// √2, the diagonal step in cells.
pub const SQRT_2: f64 = std::f64::consts::SQRT_2;

/// Per-cell traversal weight: the cost model the search runs on.
pub trait CellWeight {
    /// Weight of cell `idx` (≥ [`CellWeight::min_weight`]); `f64::INFINITY` means not traversable.
    fn weight(&self, idx: usize) -> f64;
    /// A lower bound on every finite weight (scales the heuristic; must be > 0).
    fn min_weight(&self) -> f64;
}

/// Plain passable/blocked grid with weight 1 (Moving AI octile semantics).
#[derive(Debug, Clone, Copy)]
pub struct Passable<'a>(pub &'a [bool]);

impl CellWeight for Passable<'_> {
    #[inline]
    fn weight(&self, idx: usize) -> f64 {
        match self.0.get(idx) {
            Some(true) => 1.0,
            _ => f64::INFINITY,
        }
    }
    fn min_weight(&self) -> f64 {
        1.0
    }
}

/// Why a search found no path.
#[derive(Debug, Clone, Copy, PartialEq, Eq, thiserror::Error)]
#[non_exhaustive]
pub enum SearchError {
    /// The start cell lies outside the grid.
    #[error("start cell {0} outside the {1}-cell grid")]
    StartOutside(usize, usize),
    /// The goal cell lies outside the grid.
    #[error("goal cell {0} outside the {1}-cell grid")]
    GoalOutside(usize, usize),
    /// The start cell is not traversable.
    #[error("start cell {0} is blocked")]
    StartBlocked(usize),
    /// The goal cell is not traversable.
    #[error("goal cell {0} is blocked")]
    GoalBlocked(usize),
    /// No path connects start and goal.
    #[error("goal unreachable from start")]
    Unreachable,
}

/// Result of one successful search.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SearchStats {
    /// Cost of the optimal path, in cells × weight (multiply by the cell size for metres).
    pub cost: f64,
    /// Number of nodes expanded (closed).
    pub expanded: usize,
}

#[derive(Debug, Clone, Copy, Default)]
struct Node {
    g: f64,
    parent: u32,
    /// Generation in which `g` was set.
    seen: u32,
    /// Generation in which the node was closed.
    closed: u32,
}

/// Reusable A* search state for one grid size.
#[derive(Debug, Clone, Default)]
pub struct GridAstar {
    rows: usize,
    cols: usize,
    /// Per-cell search state in one record (one cache line touch per neighbour).
    nodes: Vec<Node>,
    generation: u32,
    heap: QuadHeap,
    path: Vec<usize>,
}

/// The 8 moves (d_row, d_col, step length in cells).
const MOVES: [(isize, isize, f64); 8] = [
    (-1, 0, 1.0),
    (1, 0, 1.0),
    (0, -1, 1.0),
    (0, 1, 1.0),
    (-1, -1, SQRT_2),
    (-1, 1, SQRT_2),
    (1, -1, SQRT_2),
    (1, 1, SQRT_2),
];

impl GridAstar {
    /// A search for a `rows × cols` grid (buffers are allocated here, once).
    #[must_use]
    pub fn new(rows: usize, cols: usize) -> Self {
        let mut s = Self::default();
        s.resize(rows, cols);
        s
    }

    /// Adapts the buffers to a grid size (allocates only when the grid grows).
    pub fn resize(&mut self, rows: usize, cols: usize) {
        let n = rows * cols;
        self.rows = rows;
        self.cols = cols;
        if self.nodes.len() != n {
            self.nodes.clear();
            self.nodes.resize(n, Node::default());
            self.generation = 0;
        }
    }

    /// Grid size (rows, cols) this search is set up for.
    #[must_use]
    pub fn size(&self) -> (usize, usize) {
        (self.rows, self.cols)
    }

    fn next_generation(&mut self) {
        self.generation = self.generation.wrapping_add(1);
        if self.generation == 0 {
            // Wrapped after 2³² queries: old stamps could collide, so clear them once.
            self.nodes.fill(Node::default());
            self.generation = 1;
        }
    }

    #[inline]
    fn octile(r: isize, c: isize, gr: isize, gc: isize) -> f64 {
        let dr = (r - gr).unsigned_abs() as f64;
        let dc = (c - gc).unsigned_abs() as f64;
        let (lo, hi) = if dr < dc { (dr, dc) } else { (dc, dr) };
        hi + (SQRT_2 - 1.0) * lo
    }

    /// Finds an optimal path from cell `start` to cell `goal`; the cells are then available from
    /// [`GridAstar::path`] (start first).
    ///
    /// # Errors
    /// [`SearchError`] when start or goal is outside the grid or blocked, or no path exists.
    pub fn search<W: CellWeight>(
        &mut self,
        weight: &W,
        start: usize,
        goal: usize,
    ) -> Result<SearchStats, SearchError> {
        let n = self.rows * self.cols;
        if start >= n {
            return Err(SearchError::StartOutside(start, n));
        }
        if goal >= n {
            return Err(SearchError::GoalOutside(goal, n));
        }
        let w_start = weight.weight(start);
        if !w_start.is_finite() {
            return Err(SearchError::StartBlocked(start));
        }
        if !weight.weight(goal).is_finite() {
            return Err(SearchError::GoalBlocked(goal));
        }
        self.next_generation();
        let gen = self.generation;
        let h_scale = weight.min_weight().max(f64::MIN_POSITIVE);
        self.heap.clear();
        self.path.clear();
        self.nodes[start] = Node {
            g: 0.0,
            parent: start as u32,
            seen: gen,
            closed: 0,
        };
        let cols_i = self.cols as isize;
        let (gr, gc) = ((goal / self.cols) as isize, (goal % self.cols) as isize);
        let (sr, sc) = ((start / self.cols) as isize, (start % self.cols) as isize);
        self.heap.push(heap::key(
            Self::octile(sr, sc, gr, gc) * h_scale,
            0.0,
            start as u32,
        ));
        let (rows, cols) = (self.rows as isize, self.cols as isize);
        let mut expanded = 0usize;
        while let Some(k) = self.heap.pop() {
            let cur = heap::index(k) as usize;
            // With a consistent heuristic a node's first pop carries its best g; later
            // entries of it are stale (lazy decrease-key).
            if self.nodes[cur].closed == gen {
                continue;
            }
            let g = self.nodes[cur].g;
            self.nodes[cur].closed = gen;
            expanded += 1;
            if cur == goal {
                self.build_path(start, goal);
                return Ok(SearchStats { cost: g, expanded });
            }
            let r = (cur / self.cols) as isize;
            let c = cur as isize - r * cols_i;
            let w_cur = weight.weight(cur);
            // Orthogonal passability, needed for the corner-cutting rule of the diagonals.
            let mut open4 = [false; 4];
            for (k, &(dr, dc, step)) in MOVES.iter().enumerate() {
                let nr = r + dr;
                let nc = c + dc;
                if nr < 0 || nc < 0 || nr >= rows || nc >= cols {
                    continue;
                }
                if k >= 4 {
                    let vert = if dr < 0 { 0 } else { 1 };
                    let horiz = if dc < 0 { 2 } else { 3 };
                    if !(open4[vert] && open4[horiz]) {
                        continue;
                    }
                }
                let nb = (nr * cols + nc) as usize;
                let w_nb = weight.weight(nb);
                if !w_nb.is_finite() {
                    continue;
                }
                if k < 4 {
                    open4[k] = true;
                }
                let node = &mut self.nodes[nb];
                if node.closed == gen {
                    continue;
                }
                let g_nb = g + step * 0.5 * (w_cur + w_nb);
                if node.seen != gen || g_nb < node.g {
                    node.seen = gen;
                    node.g = g_nb;
                    node.parent = cur as u32;
                    let f = g_nb + Self::octile(nr, nc, gr, gc) * h_scale;
                    self.heap.push(heap::key(f, g_nb, nb as u32));
                }
            }
        }
        Err(SearchError::Unreachable)
    }

    fn build_path(&mut self, start: usize, goal: usize) {
        self.path.clear();
        let mut cur = goal;
        self.path.push(cur);
        while cur != start {
            cur = self.nodes[cur].parent as usize;
            self.path.push(cur);
        }
        self.path.reverse();
    }

    /// Cells of the last path found, start first (empty after a failed search).
    #[must_use]
    pub fn path(&self) -> &[usize] {
        &self.path
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn grid(text: &str) -> (usize, usize, Vec<bool>) {
        let lines: Vec<&str> = text
            .lines()
            .map(str::trim)
            .filter(|l| !l.is_empty())
            .collect();
        let cols = lines[0].len();
        let cells = lines
            .iter()
            .flat_map(|l| l.chars().map(|c| c == '.'))
            .collect();
        (lines.len(), cols, cells)
    }

    #[test]
    fn open_grid_is_octile_distance() {
        let (r, c, cells) = grid("......\n......\n......\n......");
        let mut a = GridAstar::new(r, c);
        let s = a.search(&Passable(&cells), 0, 3 * c + 5).unwrap();
        // 3 diagonals + 2 straight; tolerance 1e-12 cells.
        assert!((s.cost - (3.0 * SQRT_2 + 2.0)).abs() < 1e-12, "{}", s.cost);
        assert_eq!(a.path().first(), Some(&0));
        assert_eq!(a.path().last(), Some(&(3 * c + 5)));
    }

    #[test]
    fn no_corner_cutting() {
        // Going from top-left to bottom-right past the blocked corner must go around it.
        let (r, c, cells) = grid("..\n#.");
        let mut a = GridAstar::new(r, c);
        let s = a.search(&Passable(&cells), 0, 3).unwrap();
        assert!(
            (s.cost - 2.0).abs() < 1e-12,
            "cutting the corner would cost √2: {}",
            s.cost
        );
    }

    #[test]
    fn errors_are_typed() {
        let (r, c, cells) = grid(".#.\n.#.\n.#.");
        let mut a = GridAstar::new(r, c);
        let w = Passable(&cells);
        assert_eq!(a.search(&w, 0, 2), Err(SearchError::Unreachable));
        assert_eq!(a.search(&w, 1, 0), Err(SearchError::StartBlocked(1)));
        assert_eq!(a.search(&w, 0, 4), Err(SearchError::GoalBlocked(4)));
        assert_eq!(a.search(&w, 99, 0), Err(SearchError::StartOutside(99, 9)));
        assert_eq!(a.search(&w, 0, 9), Err(SearchError::GoalOutside(9, 9)));
        assert!(a.path().is_empty());
        // Buffers are reused: a later query on the same search still works.
        assert!((a.search(&w, 0, 6).unwrap().cost - 2.0).abs() < 1e-12);
    }

    struct Weights(Vec<f64>);
    impl CellWeight for Weights {
        fn weight(&self, idx: usize) -> f64 {
            self.0[idx]
        }
        fn min_weight(&self) -> f64 {
            self.0.iter().copied().fold(f64::INFINITY, f64::min)
        }
    }

    #[test]
    fn weighted_cells_are_avoided_when_cheaper_around() {
        // 3×3, centre heavy: straight across the middle row costs 2 × (1+10)/2 = 11, around
        // the top via diagonals costs 2√2·1 ≈ 2.83.
        let mut w = vec![1.0; 9];
        w[4] = 10.0;
        let mut a = GridAstar::new(3, 3);
        let s = a.search(&Weights(w), 3, 5).unwrap();
        assert!((s.cost - 2.0 * SQRT_2).abs() < 1e-12, "{}", s.cost);
        assert!(!a.path().contains(&4));
    }
}
