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
//! All buffers live in [`GridAstar`] and are reused: a query neither clears arrays nor allocates
//! once the buffers have grown to the grid. A grid searched many times is loaded once with
//! [`GridAstar::prepare`] and searched with [`GridAstar::search_prepared`]: jump point search
//! ([`super::jps`]) when every passable cell weighs the same, otherwise a bidirectional A*
//! ([`super::bidir`]); both are exact, and tested against the one-sided search here.

use super::bidir::Bidir;
use super::heap::{self, QuadHeap};

/// √2, the diagonal step in cells.
pub const SQRT_2: f64 = std::f64::consts::SQRT_2;

/// Per-cell traversal weight: the cost model the search runs on.
pub trait CellWeight {
    /// Weight of cell `idx` (≥ [`CellWeight::min_weight`]); `f64::INFINITY` means not traversable.
    fn weight(&self, idx: usize) -> f64;
    /// A lower bound on every finite weight (scales the heuristic; must be > 0).
    fn min_weight(&self) -> f64;
    /// The weights of cells `first..first + out.len()` into `out` (one grid row at a time;
    /// the default asks [`CellWeight::weight`] cell by cell).
    fn weights_into(&self, first: usize, out: &mut [f64]) {
        for (i, o) in out.iter_mut().enumerate() {
            *o = self.weight(first + i);
        }
    }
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

/// Offers cost `g_nb` for padded cell `nb` from the visit in slot `parent`: a first visit is
/// recorded, a known open one improved; returns its slot, or `None` when the cost is no better
/// (closed cells hold −∞ and never improve). Shared by the search loops (plain, lazy, jump point).
#[inline(always)]
pub(super) fn relax(
    visits: &mut Vec<Visit>,
    slot: &mut [u32],
    nb: usize,
    g_nb: f64,
    parent: usize,
) -> Option<usize> {
    let s = slot[nb] as usize;
    if let Some(v) = visits.get_mut(s).filter(|v| v.cell as usize == nb) {
        if g_nb >= v.g {
            return None;
        }
        v.g = g_nb;
        v.parent = parent as u32;
        return Some(s);
    }
    Some(push_visit(visits, slot, nb, g_nb, parent))
}

/// Records the first visit of padded cell `nb` (cost `g`, from slot `parent`) and returns its
/// slot.
#[inline(always)]
pub(super) fn push_visit(
    visits: &mut Vec<Visit>,
    slot: &mut [u32],
    nb: usize,
    g: f64,
    parent: usize,
) -> usize {
    let s = visits.len();
    slot[nb] = s as u32;
    visits.push(Visit {
        g,
        cell: nb as u32,
        parent: parent as u32,
    });
    s
}

/// The row-major index of padded cell `p` of a grid with padded rows of `stride` cells.
#[inline]
pub(super) fn unpad(p: usize, stride: usize) -> usize {
    (p / stride - 1) * (stride - 2) + p % stride - 1
}

/// One visited cell of the current query (dense, in visit order).
#[derive(Debug, Clone, Copy)]
pub(super) struct Visit {
    /// Best cost so far; `f64::NEG_INFINITY` once closed.
    pub(super) g: f64,
    /// Padded cell index.
    pub(super) cell: u32,
    /// Visit slot of the predecessor.
    pub(super) parent: u32,
}

/// Reusable A* search state for one grid size.
///
/// Layout, chosen so a query touches little memory it did not touch just before:
/// - the grid carries a one-cell border of blocked cells, and a byte per cell says which of
///   the 8 moves are allowed (neighbour passable, no corner cutting), so an expansion reads
///   one byte instead of testing coordinates and passability;
/// - the search records of a query are dense, in visit order; a 4-byte slot per cell points
///   at its record (a sparse set: valid when the record points back), so nothing is cleared
///   between queries and no generation stamps are needed.
#[derive(Debug, Clone, Default)]
pub struct GridAstar {
    pub(super) rows: usize,
    cols: usize,
    /// Padded row length (cols + 2).
    pub(super) stride: usize,
    /// Padded weights (∞ = blocked).
    pub(super) w: Vec<f64>,
    /// Padded allowed-move masks (bit k = move k of [`MOVES`]).
    pub(super) moves: Vec<u8>,
    /// Padded passability (1 = finite weight), from which the move masks are made.
    open: Vec<u8>,
    /// All finite weights are this one value (plain passable grids): searched by jump point
    /// search ([`super::jps`]), no weight reads needed.
    uniform: Option<f64>,
    /// Heuristic scale of the prepared weights.
    pub(super) h_scale: f64,
    /// Padded cell → visit slot of the current query (valid when the visit names the cell).
    pub(super) slot: Vec<u32>,
    pub(super) visits: Vec<Visit>,
    pub(super) heap: QuadHeap,
    /// The bidirectional search's open lists and reverse records.
    pub(super) bidir: Bidir,
    pub(super) path: Vec<usize>,
    /// Jump point search: the directions to search from the current jump point.
    pub(super) dirs: Vec<(isize, isize)>,
}

/// The 8 moves: (d_row, d_col, step length in cells); orthogonal moves first.
pub(super) const MOVES: [(isize, isize, f64); 8] = [
    (-1, 0, 1.0),
    (1, 0, 1.0),
    (0, -1, 1.0),
    (0, 1, 1.0),
    (-1, -1, SQRT_2),
    (-1, 1, SQRT_2),
    (1, -1, SQRT_2),
    (1, 1, SQRT_2),
];

/// For each diagonal move of [`MOVES`] (index − 4), the two orthogonal moves it passes between.
const CORNERS: [(usize, usize); 4] = [(0, 2), (0, 3), (1, 2), (1, 3)];

impl GridAstar {
    /// A search for a `rows × cols` grid (buffers are allocated here, once).
    #[must_use]
    pub fn new(rows: usize, cols: usize) -> Self {
        let mut s = Self::default();
        s.resize(rows, cols);
        s
    }

    /// Adapts the buffers to a grid size (allocates only when the size changes). All cells are
    /// blocked until weights are loaded by [`GridAstar::prepare`] or [`GridAstar::search`].
    pub fn resize(&mut self, rows: usize, cols: usize) {
        let n = (rows + 2) * (cols + 2);
        self.rows = rows;
        self.cols = cols;
        self.stride = cols + 2;
        self.w.clear();
        self.w.resize(n, f64::INFINITY);
        self.moves.clear();
        self.moves.resize(n, 0);
        self.open.clear();
        self.open.resize(n, 0);
        self.slot.clear();
        self.slot.resize(n, u32::MAX);
        self.bidir.slot.clear();
        self.bidir.slot.resize(n, u32::MAX);
        self.visits.clear();
        self.visits.reserve(rows * cols);
        self.uniform = None;
        self.h_scale = 1.0;
    }

    /// Grid size (rows, cols) this search is set up for.
    #[must_use]
    pub fn size(&self) -> (usize, usize) {
        (self.rows, self.cols)
    }

    #[inline]
    fn padded(&self, idx: usize) -> usize {
        (idx / self.cols + 1) * self.stride + idx % self.cols + 1
    }

    #[inline]
    fn unpadded(&self, p: usize) -> usize {
        unpad(p, self.stride)
    }

    /// Loads the weights of every cell from `weight` (linear in the cells, no allocation) for
    /// the following [`GridAstar::search_prepared`] calls: a grid searched many times (a
    /// benchmark, one cost map) is loaded once.
    pub fn prepare<W: CellWeight>(&mut self, weight: &W) {
        let (cols, stride) = (self.cols, self.stride);
        // The smallest and largest finite weight: equal when the grid is uniform.
        let (mut lo, mut hi) = (f64::INFINITY, f64::NEG_INFINITY);
        for r in 1..=self.rows {
            let cells = r * stride + 1..r * stride + 1 + cols;
            let row = &mut self.w[cells.clone()];
            weight.weights_into((r - 1) * cols, row);
            for (cell, open) in row.iter_mut().zip(&mut self.open[cells]) {
                // NaN or non-positive weights would break the search: treat them as blocked.
                let w = if *cell > 0.0 { *cell } else { f64::INFINITY };
                *cell = w;
                let finite = w < f64::INFINITY;
                *open = u8::from(finite);
                if finite {
                    lo = lo.min(w);
                    hi = hi.max(w);
                }
            }
        }
        self.uniform = (lo == hi).then_some(lo);
        // The minimum of a uniform grid is its weight (exact, and perhaps tighter).
        self.h_scale = self
            .uniform
            .unwrap_or_else(|| weight.min_weight())
            .max(f64::MIN_POSITIVE);
        // The move masks from the passability bytes of three padded rows at a time (bit k is
        // move k of MOVES; a diagonal needs both orthogonal neighbours open: no corner cutting).
        let open = &self.open;
        for r in 1..=self.rows {
            let (Some(up), Some(mid), Some(down)) = (
                open.get((r - 1) * stride..r * stride),
                open.get(r * stride..(r + 1) * stride),
                open.get((r + 1) * stride..(r + 2) * stride),
            ) else {
                continue;
            };
            // Equal-length shifted views (left, centre, right) let the loop run without bounds
            // checks, vectorised.
            fn v(row: &[u8], k: usize, cols: usize) -> &[u8] {
                &row[k..k + cols]
            }
            let (ul, uc, ur) = (v(up, 0, cols), v(up, 1, cols), v(up, 2, cols));
            let (ml, mc, mr) = (v(mid, 0, cols), v(mid, 1, cols), v(mid, 2, cols));
            let (dl, dc, dr) = (v(down, 0, cols), v(down, 1, cols), v(down, 2, cols));
            let out = &mut self.moves[r * stride + 1..r * stride + 1 + cols];
            for i in 0..cols {
                let (n, s, w, e) = (uc[i], dc[i], ml[i], mr[i]);
                let m = n
                    | s << 1
                    | w << 2
                    | e << 3
                    | (n & w & ul[i]) << 4
                    | (n & e & ur[i]) << 5
                    | (s & w & dl[i]) << 6
                    | (s & e & dr[i]) << 7;
                out[i] = m * mc[i];
            }
        }
    }

    pub(super) fn offsets(stride: usize) -> [isize; 8] {
        let s = stride as isize;
        MOVES.map(|(dr, dc, _)| dr * s + dc)
    }

    #[inline]
    pub(super) fn octile(r: isize, c: isize, gr: isize, gc: isize) -> f64 {
        let dr = (r - gr).unsigned_abs() as f64;
        let dc = (c - gc).unsigned_abs() as f64;
        let (lo, hi) = if dr < dc { (dr, dc) } else { (dc, dr) };
        hi + (SQRT_2 - 1.0) * lo
    }

    /// Finds an optimal path from cell `start` to cell `goal` over the weights of `weight`,
    /// asked cell by cell as the search reaches them (a short query costs little however
    /// large the grid); the cells are then available from [`GridAstar::path`] (start first).
    ///
    /// # Errors
    /// [`SearchError`] when start or goal is outside the grid or blocked, or no path exists.
    pub fn search<W: CellWeight>(
        &mut self,
        weight: &W,
        start: usize,
        goal: usize,
    ) -> Result<SearchStats, SearchError> {
        self.path.clear();
        let n = self.rows * self.cols;
        if start >= n {
            return Err(SearchError::StartOutside(start, n));
        }
        if goal >= n {
            return Err(SearchError::GoalOutside(goal, n));
        }
        let blocked = |w: f64| !(w > 0.0 && w < f64::INFINITY);
        if blocked(weight.weight(start)) {
            return Err(SearchError::StartBlocked(start));
        }
        if blocked(weight.weight(goal)) {
            return Err(SearchError::GoalBlocked(goal));
        }
        match self.run_lazy(weight, start, goal) {
            Some((goal_slot, stats)) => {
                self.build_path(goal_slot);
                Ok(stats)
            }
            None => Err(SearchError::Unreachable),
        }
    }

    /// The search loop asking `weight` as it goes (bounds and corner tests per neighbour);
    /// visits and slots use padded indices like [`GridAstar::run`].
    fn run_lazy<W: CellWeight>(
        &mut self,
        weight: &W,
        start: usize,
        goal: usize,
    ) -> Option<(usize, SearchStats)> {
        let h_scale = weight.min_weight().max(f64::MIN_POSITIVE);
        let (rows, cols) = (self.rows as isize, self.cols as isize);
        let stride = self.stride as isize;
        let (ps, pg) = (self.padded(start), self.padded(goal));
        let Self {
            slot, visits, heap, ..
        } = self;
        heap.clear();
        visits.clear();
        let (gr, gc) = ((goal as isize) / cols, (goal as isize) % cols);
        let (sr, sc) = ((start as isize) / cols, (start as isize) % cols);
        visits.push(Visit {
            g: 0.0,
            cell: ps as u32,
            parent: 0,
        });
        slot[ps] = 0;
        heap.push(heap::key(Self::octile(sr, sc, gr, gc) * h_scale, 0.0, 0));
        let mut expanded = 0usize;
        while let Some(k) = heap.pop() {
            let cur_slot = heap::index(k) as usize;
            let Visit { g, cell, .. } = visits[cur_slot];
            if g == f64::NEG_INFINITY {
                continue;
            }
            visits[cur_slot].g = f64::NEG_INFINITY;
            expanded += 1;
            let cur = cell as usize;
            if cur == pg {
                return Some((cur_slot, SearchStats { cost: g, expanded }));
            }
            let r = cur as isize / stride - 1;
            let c = cur as isize % stride - 1;
            let half_w = 0.5 * weight.weight((r * cols + c) as usize);
            // Orthogonal passability, needed for the corner-cutting rule of the diagonals.
            let mut open4 = [false; 4];
            for (k, &(dr, dc, step)) in MOVES.iter().enumerate() {
                let (nr, nc) = (r + dr, c + dc);
                if nr < 0 || nc < 0 || nr >= rows || nc >= cols {
                    continue;
                }
                if k >= 4 {
                    let (a, b) = CORNERS[k - 4];
                    if !(open4[a] && open4[b]) {
                        continue;
                    }
                }
                let w_nb = weight.weight((nr * cols + nc) as usize);
                if !(w_nb > 0.0 && w_nb < f64::INFINITY) {
                    continue;
                }
                if k < 4 {
                    open4[k] = true;
                }
                let g_nb = g + step * (half_w + 0.5 * w_nb);
                let nb = ((nr + 1) * stride + nc + 1) as usize;
                let Some(target) = relax(visits, slot, nb, g_nb, cur_slot) else {
                    continue;
                };
                let f = g_nb + Self::octile(nr, nc, gr, gc) * h_scale;
                heap.push(heap::key(f, g_nb, target as u32));
            }
        }
        None
    }

    /// Finds an optimal path from cell `start` to cell `goal` over the weights loaded by the
    /// last [`GridAstar::prepare`] (all cells blocked if none were loaded).
    ///
    /// # Errors
    /// [`SearchError`] when start or goal is outside the grid or blocked, or no path exists.
    pub fn search_prepared(
        &mut self,
        start: usize,
        goal: usize,
    ) -> Result<SearchStats, SearchError> {
        self.path.clear();
        let n = self.rows * self.cols;
        if start >= n {
            return Err(SearchError::StartOutside(start, n));
        }
        if goal >= n {
            return Err(SearchError::GoalOutside(goal, n));
        }
        let (ps, pg) = (self.padded(start), self.padded(goal));
        if !self.w[ps].is_finite() {
            return Err(SearchError::StartBlocked(start));
        }
        if !self.w[pg].is_finite() {
            return Err(SearchError::GoalBlocked(goal));
        }
        let Some(u) = self.uniform else {
            return self.run_bidir(ps, pg).ok_or(SearchError::Unreachable);
        };
        match self.run_jps(ps, pg, u) {
            Some((goal_slot, stats)) => {
                self.build_path(goal_slot);
                Ok(stats)
            }
            None => Err(SearchError::Unreachable),
        }
    }

    /// The plain A* on the prepared uniform grid (the oracle jump point search is tested
    /// against): the optimal cost, or `None` when unreachable or an end is blocked.
    #[cfg(test)]
    pub(super) fn plain_uniform(&mut self, start: usize, goal: usize) -> Option<f64> {
        let (ps, pg) = (self.padded(start), self.padded(goal));
        let u = self.uniform?;
        if !(self.w[ps].is_finite() && self.w[pg].is_finite()) {
            return None;
        }
        self.run::<true>(ps, pg, u).map(|(_, st)| st.cost)
    }

    /// The one-sided search loop on the prepared grid (the oracle the bidirectional search and
    /// jump point search are tested against); `UNIFORM`: every passable cell weighs `w_uniform`.
    #[cfg(test)]
    fn run<const UNIFORM: bool>(
        &mut self,
        ps: usize,
        pg: usize,
        w_uniform: f64,
    ) -> Option<(usize, SearchStats)> {
        let h_scale = self.h_scale;
        let stride = self.stride as u32;
        let offsets = Self::offsets(self.stride);
        let steps: [f64; 8] = MOVES.map(|(_, _, s)| s);
        let deltas: [(isize, isize); 8] = MOVES.map(|(dr, dc, _)| (dr, dc));
        let Self {
            w,
            moves,
            slot,
            visits,
            heap,
            ..
        } = self;
        heap.clear();
        visits.clear();
        let rc = |p: usize| {
            let r = p as u32 / stride;
            (r as isize, (p as u32 - r * stride) as isize)
        };
        let (gr, gc) = rc(pg);
        let (sr, sc) = rc(ps);
        visits.push(Visit {
            g: 0.0,
            cell: ps as u32,
            parent: 0,
        });
        slot[ps] = 0;
        heap.push(heap::key(Self::octile(sr, sc, gr, gc) * h_scale, 0.0, 0));
        let mut expanded = 0usize;
        while let Some(k) = heap.pop() {
            let cur_slot = heap::index(k) as usize;
            let Visit { g, cell, .. } = visits[cur_slot];
            // With a consistent heuristic a cell's first pop carries its best g; later entries
            // of it are stale (lazy decrease-key). Closed cells hold g = −∞.
            if g == f64::NEG_INFINITY {
                continue;
            }
            visits[cur_slot].g = f64::NEG_INFINITY;
            expanded += 1;
            let cur = cell as usize;
            if cur == pg {
                return Some((cur_slot, SearchStats { cost: g, expanded }));
            }
            let (r, c) = rc(cur);
            let half_w = if UNIFORM { 0.0 } else { 0.5 * w[cur] };
            let mut m = moves[cur];
            while m != 0 {
                let k = m.trailing_zeros() as usize;
                m &= m - 1;
                let nb = cur.wrapping_add_signed(offsets[k]);
                let g_nb = if UNIFORM {
                    g + steps[k] * w_uniform
                } else {
                    g + steps[k] * (half_w + 0.5 * w[nb])
                };
                let Some(target) = relax(visits, slot, nb, g_nb, cur_slot) else {
                    continue;
                };
                let (dr, dc) = deltas[k];
                let f = g_nb + Self::octile(r + dr, c + dc, gr, gc) * h_scale;
                heap.push(heap::key(f, g_nb, target as u32));
            }
        }
        None
    }

    fn build_path(&mut self, goal_slot: usize) {
        self.path.clear();
        let mut s = goal_slot;
        let stride = self.stride;
        loop {
            let v = self.visits[s];
            let cell = v.cell as usize;
            self.path.push(self.unpadded(cell));
            if s == 0 {
                break;
            }
            // Jump point search links jump points: fill in the cells of the straight or
            // diagonal line between them (one step for the plain search).
            let prev = self.visits[v.parent as usize].cell as usize;
            let (dr, dc) = (
                ((prev / stride) as isize - (cell / stride) as isize).signum(),
                ((prev % stride) as isize - (cell % stride) as isize).signum(),
            );
            let step = dr * stride as isize + dc;
            let mut p = cell.wrapping_add_signed(step);
            while p != prev && step != 0 {
                self.path.push(self.unpadded(p));
                p = p.wrapping_add_signed(step);
            }
            s = v.parent as usize;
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
    fn lazy_and_prepared_searches_agree() {
        // The same queries on random weighted and on plain grids: asked cell by cell
        // (`search`) and loaded first (`prepare` + `search_prepared`) give the same cost
        // (tolerance 1e-9 cells) or the same error, and paths of that cost.
        use rand::{Rng, SeedableRng};
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(21);
        let (rows, cols) = (23, 31);
        for case in 0..40 {
            let uniform = case % 2 == 0;
            let w: Vec<f64> = (0..rows * cols)
                .map(|_| match (rng.random_bool(0.25), uniform) {
                    (true, _) => f64::INFINITY,
                    (false, true) => 1.0,
                    (false, false) => rng.random_range(1.0..6.0),
                })
                .collect();
            let weights = Weights(w.clone());
            let (mut lazy, mut loaded) = (GridAstar::new(rows, cols), GridAstar::new(rows, cols));
            loaded.prepare(&weights);
            for _ in 0..10 {
                let (s, g) = (
                    rng.random_range(0..rows * cols),
                    rng.random_range(0..rows * cols),
                );
                let a = lazy.search(&weights, s, g);
                let b = loaded.search_prepared(s, g);
                match (a, b) {
                    (Ok(a), Ok(b)) => {
                        assert!((a.cost - b.cost).abs() < 1e-9, "case {case}: {a:?} {b:?}");
                        for p in [lazy.path(), loaded.path()] {
                            assert_eq!((p.first(), p.last()), (Some(&s), Some(&g)), "case {case}");
                            let adjacent = |e: &[usize]| {
                                let (r0, c0, r1, c1) =
                                    (e[0] / cols, e[0] % cols, e[1] / cols, e[1] % cols);
                                e[0] != e[1] && r0.abs_diff(r1) <= 1 && c0.abs_diff(c1) <= 1
                            };
                            assert!(p.windows(2).all(adjacent), "case {case}: {p:?}");
                            let c: f64 = p
                                .windows(2)
                                .map(|e| {
                                    let diag =
                                        e[0] / cols != e[1] / cols && e[0] % cols != e[1] % cols;
                                    let step = if diag { SQRT_2 } else { 1.0 };
                                    step * 0.5 * (w[e[0]] + w[e[1]])
                                })
                                .sum();
                            assert!(
                                (c - a.cost).abs() < 1e-9,
                                "case {case}: path {c} vs {}",
                                a.cost
                            );
                        }
                    }
                    (a, b) => assert_eq!(a.map(|x| x.cost), b.map(|x| x.cost), "case {case}"),
                }
            }
        }
    }

    #[test]
    fn bidirectional_search_is_optimal_on_cost_map_like_grids() {
        // Larger grids with walls and smoothly varying weights (≥ 1, like eq. 5.6 near walls):
        // the bidirectional search on the prepared grid and the one-sided search agree on the
        // optimal cost (tolerance 1e-9 cells) for far and near queries.
        use rand::{Rng, SeedableRng};
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(8);
        let (rows, cols) = (70, 90);
        for case in 0..12 {
            let walls: Vec<(usize, usize, usize)> = (0..14)
                .map(|_| {
                    (
                        rng.random_range(0..rows),
                        rng.random_range(0..cols),
                        rng.random_range(1..9),
                    )
                })
                .collect();
            let phase = rng.random_range(0.0..6.0);
            let w: Vec<f64> = (0..rows * cols)
                .map(|i| {
                    let (r, c) = (i / cols, i % cols);
                    let wall = walls.iter().any(|&(wr, wc, len)| {
                        (r == wr && c >= wc && c < wc + 4 * len)
                            || (c == wc && r >= wr && r < wr + 3 * len)
                    });
                    if wall {
                        f64::INFINITY
                    } else {
                        2.0 + ((r as f64) * 0.21 + phase).sin() + ((c as f64) * 0.17).cos()
                    }
                })
                .collect();
            let weights = Weights(w);
            let mut loaded = GridAstar::new(rows, cols);
            loaded.prepare(&weights);
            let mut lazy = GridAstar::new(rows, cols);
            for _ in 0..8 {
                let (s, g) = (
                    rng.random_range(0..rows * cols),
                    rng.random_range(0..rows * cols),
                );
                let a = lazy.search(&weights, s, g).map(|x| x.cost);
                let b = loaded.search_prepared(s, g).map(|x| x.cost);
                match (a, b) {
                    (Ok(a), Ok(b)) => assert!((a - b).abs() < 1e-9, "case {case}: {a} vs {b}"),
                    (a, b) => assert_eq!(a, b, "case {case}"),
                }
            }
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
