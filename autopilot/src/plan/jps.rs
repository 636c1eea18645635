//! Jump point search (Harabor & Grastien 2011) for the uniform grids of
//! [`GridAstar::search_prepared`] (every passable cell the same weight: the Moving AI
//! benchmarks, a plain passable map), in the no-corner-cutting move model of the A* core: a
//! diagonal step needs both orthogonal cells beside it free.
//!
//! Straight jumps stop at a cell with a forced neighbour (a free cell beside it whose cell
//! behind is blocked, so that only a path through this cell reaches it optimally); diagonal jumps
//! stop where a straight jump from them finds something. Successors of a jump point are pruned
//! to its natural and forced directions. Costs between jump points are the octile step counts ×
//! the uniform weight, so the search returns the same optimal cost as the plain A* (checked on
//! every Moving AI map, `plan::scen`); the path is filled in cell by cell between jump points.

use super::astar::{relax, GridAstar, SQRT_2};
use super::heap;

/// Direction of a move as (d_row, d_col), each −1, 0 or 1.
type Dir = (isize, isize);

/// The grid as the jumps see it: padded cells (the padding is blocked, so no bounds checks).
struct Grid<'a> {
    w: &'a [f64],
    stride: isize,
    goal: usize,
}

impl Grid<'_> {
    #[inline]
    fn free(&self, p: usize, (dr, dc): Dir) -> bool {
        self.w
            .get(p.wrapping_add_signed(dr * self.stride + dc))
            .is_some_and(|w| w.is_finite())
    }

    #[inline]
    fn step(&self, p: usize, (dr, dc): Dir) -> usize {
        p.wrapping_add_signed(dr * self.stride + dc)
    }

    /// Whether the move from `p` in direction `d` is allowed (free target, no corner cut).
    #[inline]
    fn can_move(&self, p: usize, d: Dir) -> bool {
        self.free(p, d)
            && (d.0 == 0 || d.1 == 0 || (self.free(p, (d.0, 0)) && self.free(p, (0, d.1))))
    }

    /// Whether the straight move into `p` along `d` gives `p` a forced neighbour.
    #[inline]
    fn forced_straight(&self, p: usize, d: Dir) -> bool {
        let (dr, dc) = d;
        if dr == 0 {
            (self.free(p, (-1, 0)) && !self.free(p, (-1, -dc)))
                || (self.free(p, (1, 0)) && !self.free(p, (1, -dc)))
        } else {
            (self.free(p, (0, -1)) && !self.free(p, (-dr, -1)))
                || (self.free(p, (0, 1)) && !self.free(p, (-dr, 1)))
        }
    }

    /// The next jump point from `p` along straight `d` and the steps taken.
    fn jump_straight(&self, mut p: usize, d: Dir) -> Option<(usize, u32)> {
        let mut n = 0u32;
        loop {
            if !self.can_move(p, d) {
                return None;
            }
            p = self.step(p, d);
            n += 1;
            if p == self.goal || self.forced_straight(p, d) {
                return Some((p, n));
            }
        }
    }

    /// The next jump point from `p` along diagonal `d` and the diagonal steps taken.
    fn jump_diagonal(&self, mut p: usize, d: Dir) -> Option<(usize, u32)> {
        let mut n = 0u32;
        loop {
            if !self.can_move(p, d) {
                return None;
            }
            p = self.step(p, d);
            n += 1;
            if p == self.goal
                || self.jump_straight(p, (d.0, 0)).is_some()
                || self.jump_straight(p, (0, d.1)).is_some()
            {
                return Some((p, n));
            }
        }
    }

    /// Directions to search from `p`, reached along `d` (`None`: the start, all eight).
    fn successors(d: Option<Dir>, out: &mut Vec<Dir>) {
        out.clear();
        let Some((dr, dc)) = d else {
            for dr in -1..=1 {
                for dc in -1..=1 {
                    if (dr, dc) != (0, 0) {
                        out.push((dr, dc));
                    }
                }
            }
            return;
        };
        if dr != 0 && dc != 0 {
            out.extend([(dr, 0), (0, dc), (dr, dc)]);
        } else if dr == 0 {
            // Natural: ahead; the sides and the diagonals ahead are kept whenever open (a
            // superset of the forced ones, safe for optimality in this move model).
            out.extend([(0, dc), (-1, 0), (1, 0), (-1, dc), (1, dc)]);
        } else {
            out.extend([(dr, 0), (0, -1), (0, 1), (dr, -1), (dr, 1)]);
        }
    }
}

/// Unit direction from padded cell `a` to `b` on a straight or diagonal line.
fn direction(a: usize, b: usize, stride: usize) -> Dir {
    let (ar, ac) = ((a / stride) as isize, (a % stride) as isize);
    let (br, bc) = ((b / stride) as isize, (b % stride) as isize);
    ((br - ar).signum(), (bc - ac).signum())
}

impl GridAstar {
    /// Jump point search from padded `ps` to `pg`, every free cell weighing `w_uniform`; the
    /// visit records hold jump points (their parents the previous jump point).
    pub(super) fn run_jps(
        &mut self,
        ps: usize,
        pg: usize,
        w_uniform: f64,
    ) -> Option<(usize, super::astar::SearchStats)> {
        let stride = self.stride;
        let (gr, gc) = ((pg / stride) as isize, (pg % stride) as isize);
        let octile = |p: usize| {
            let dr = ((p / stride) as isize - gr).unsigned_abs() as f64;
            let dc = ((p % stride) as isize - gc).unsigned_abs() as f64;
            let (lo, hi) = if dr < dc { (dr, dc) } else { (dc, dr) };
            (hi + (SQRT_2 - 1.0) * lo) * w_uniform
        };
        let Self {
            w,
            slot,
            visits,
            heap,
            dirs,
            ..
        } = self;
        let grid = Grid {
            w,
            stride: stride as isize,
            goal: pg,
        };
        heap.clear();
        visits.clear();
        visits.push(super::astar::Visit {
            g: 0.0,
            cell: ps as u32,
            parent: 0,
        });
        slot[ps] = 0;
        heap.push(heap::key(octile(ps), 0.0, 0));
        let mut expanded = 0usize;
        while let Some(k) = heap.pop() {
            let cur_slot = heap::index(k) as usize;
            let super::astar::Visit { g, cell, parent } = visits[cur_slot];
            if g == f64::NEG_INFINITY {
                continue;
            }
            visits[cur_slot].g = f64::NEG_INFINITY;
            expanded += 1;
            let cur = cell as usize;
            if cur == pg {
                return Some((cur_slot, super::astar::SearchStats { cost: g, expanded }));
            }
            let from = (cur_slot != 0)
                .then(|| direction(visits[parent as usize].cell as usize, cur, stride));
            Grid::successors(from, dirs);
            for &d in dirs.iter() {
                let found = if d.0 != 0 && d.1 != 0 {
                    grid.jump_diagonal(cur, d)
                        .map(|(p, n)| (p, f64::from(n) * SQRT_2))
                } else {
                    grid.jump_straight(cur, d).map(|(p, n)| (p, f64::from(n)))
                };
                let Some((nb, steps)) = found else { continue };
                let g_nb = g + steps * w_uniform;
                let Some(target) = relax(visits, slot, nb, g_nb, cur_slot) else {
                    continue;
                };
                heap.push(heap::key(g_nb + octile(nb), g_nb, target as u32));
            }
        }
        None
    }
}

#[cfg(test)]
mod tests {
    use super::super::astar::{GridAstar, Passable, SQRT_2};
    use rand::{Rng, SeedableRng};

    /// Path length [cells] of consecutive cells, each step one of the 8 moves with no corner cut.
    fn walk_length(path: &[usize], cols: usize, pass: &[bool]) -> f64 {
        let mut len = 0.0;
        for w in path.windows(2) {
            let (a, b) = (w[0], w[1]);
            let (dr, dc) = (
                (b / cols) as isize - (a / cols) as isize,
                (b % cols) as isize - (a % cols) as isize,
            );
            assert!(
                dr.abs() <= 1 && dc.abs() <= 1 && (dr, dc) != (0, 0),
                "{a} → {b}"
            );
            assert!(pass[b], "blocked cell {b} on the path");
            if dr != 0 && dc != 0 {
                let side_r = a.wrapping_add_signed(dr * cols as isize);
                let side_c = a.wrapping_add_signed(dc);
                assert!(pass[side_r] && pass[side_c], "corner cut {a} → {b}");
                len += SQRT_2;
            } else {
                len += 1.0;
            }
        }
        len
    }

    #[test]
    fn jump_point_search_matches_plain_astar_on_random_grids() {
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(21);
        let mut solved = 0;
        for case in 0..200 {
            let (rows, cols) = (rng.random_range(2..40), rng.random_range(2..40));
            let density = [0.05, 0.2, 0.35][case % 3];
            let pass: Vec<bool> = (0..rows * cols)
                .map(|_| !rng.random_bool(density))
                .collect();
            let mut astar = GridAstar::new(rows, cols);
            astar.prepare(&Passable(&pass));
            let free: Vec<usize> = (0..rows * cols).filter(|&i| pass[i]).collect();
            if free.len() < 2 {
                continue;
            }
            for _ in 0..10 {
                let s = free[rng.random_range(0..free.len())];
                let g = free[rng.random_range(0..free.len())];
                let plain = astar.plain_uniform(s, g);
                let jps = astar.search_prepared(s, g).ok().map(|st| st.cost);
                match (plain, jps) {
                    (None, None) => {}
                    (Some(a), Some(b)) => {
                        // Both optimal: equal within 1e-9 cells.
                        assert!((a - b).abs() < 1e-9, "case {case} {s}→{g}: A* {a}, JPS {b}");
                        let path = astar.path();
                        assert_eq!((path.first(), path.last()), (Some(&s), Some(&g)));
                        let len = walk_length(path, cols, &pass);
                        assert!((len - b).abs() < 1e-9, "path {len} cells vs cost {b}");
                        solved += 1;
                    }
                    other => panic!("case {case} {s}→{g}: {other:?}"),
                }
            }
        }
        assert!(solved > 1000, "{solved} solved queries");
    }
}
