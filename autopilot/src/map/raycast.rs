//! Exact grid traversal of a beam (Amanatides & Woo, "A Fast Voxel Traversal Algorithm", 1987):
//! every cell the segment passes through, in order, none skipped and none doubled.
//!
//! Works in continuous grid coordinates: `row_f`, `col_f` with cell (r, c) covering
//! `[r, r+1) × [c, c+1)`; the map converts NED metres to these with its geometry.

/// The state of one walk: the current cell, the steps and the parametric distances of
/// Amanatides & Woo. [`traverse`] and the map's bulk beam update both walk with it, so they
/// visit the same cells (the floating-point sequence is the same).
#[derive(Debug, Clone, Copy)]
pub(crate) struct Dda {
    /// Current cell (may be outside the grid).
    pub r: i64,
    pub c: i64,
    /// Direction of the row and column steps (±1).
    pub step_r: i64,
    pub step_c: i64,
    /// Steps from the start cell to the end cell (Manhattan length in cells): the walk visits
    /// `steps + 1` cells, the last one at step `steps`.
    pub steps: u64,
    dr: f64,
    dc: f64,
    t_max_r: f64,
    t_max_c: f64,
    t_delta_r: f64,
    t_delta_c: f64,
}

impl Dda {
    /// The walk from `(r0, c0)` to `(r1, c1)`; `None` unless all four are finite.
    #[inline]
    pub fn new((r0, c0): (f64, f64), (r1, c1): (f64, f64)) -> Option<Self> {
        if !(r0.is_finite() && c0.is_finite() && r1.is_finite() && c1.is_finite()) {
            return None;
        }
        let r = floor_i64(r0);
        let c = floor_i64(c0);
        let r_end = floor_i64(r1);
        let c_end = floor_i64(c1);
        let dr = r1 - r0;
        let dc = c1 - c0;
        let step_r: i64 = if dr > 0.0 { 1 } else { -1 };
        let step_c: i64 = if dc > 0.0 { 1 } else { -1 };
        // Parametric distance t ∈ [0, 1] along the segment to the next row / column boundary.
        let t_delta_r = if dr != 0.0 {
            (1.0 / dr).abs()
        } else {
            f64::INFINITY
        };
        let t_delta_c = if dc != 0.0 {
            (1.0 / dc).abs()
        } else {
            f64::INFINITY
        };
        let t_max_r = if dr > 0.0 {
            ((r as f64 + 1.0) - r0) / dr
        } else if dr < 0.0 {
            (r0 - r as f64) / -dr
        } else {
            f64::INFINITY
        };
        let t_max_c = if dc > 0.0 {
            ((c as f64 + 1.0) - c0) / dc
        } else if dc < 0.0 {
            (c0 - c as f64) / -dc
        } else {
            f64::INFINITY
        };
        // Upper bound on the steps: Manhattan length in cells (guards against float edge
        // cases). Every step changes one coordinate by one, so the end cell cannot be reached
        // before this step: "last" is exactly "step == steps".
        let steps = (r_end - r).unsigned_abs() + (c_end - c).unsigned_abs();
        Some(Self {
            r,
            c,
            step_r,
            step_c,
            steps,
            dr,
            dc,
            t_max_r,
            t_max_c,
            t_delta_r,
            t_delta_c,
        })
    }

    /// One step to the next cell; returns whether it moved along the rows (else the columns).
    /// Branch-free (the choice alternates unpredictably on a slanted beam).
    #[inline(always)]
    pub fn advance(&mut self) -> bool {
        let go_r = self.t_max_r < self.t_max_c;
        self.r += if go_r { self.step_r } else { 0 };
        self.c += if go_r { 0 } else { self.step_c };
        self.t_max_r = if go_r {
            self.t_max_r + self.t_delta_r
        } else {
            self.t_max_r
        };
        self.t_max_c = if go_r {
            self.t_max_c
        } else {
            self.t_max_c + self.t_delta_c
        };
        go_r
    }

    /// Whether the current cell lies in the `rows × cols` grid.
    #[inline(always)]
    pub fn inside(&self, rows: usize, cols: usize) -> bool {
        (self.r as u64) < rows as u64 && (self.c as u64) < cols as u64
    }

    /// True when the walk is outside the grid and moving away from it on an axis it is
    /// outside of (it cannot come back).
    fn leaving(&self, rows: usize, cols: usize) -> bool {
        let (rows, cols) = (rows as i64, cols as i64);
        let (r, c, sr, sc) = (self.r, self.c, self.step_r, self.step_c);
        let away_r =
            (r < 0 && (sr < 0 || self.dr == 0.0)) || (r >= rows && (sr > 0 || self.dr == 0.0));
        let away_c =
            (c < 0 && (sc < 0 || self.dc == 0.0)) || (c >= cols && (sc > 0 || self.dc == 0.0));
        away_r || away_c
    }
}

/// `x.floor() as i64` for finite `x` (saturating like it), without the library `floor` call
/// that baseline x86-64 (no SSE4.1 `roundsd`) makes for every end point.
#[inline(always)]
fn floor_i64(x: f64) -> i64 {
    let t = x as i64;
    if (t as f64) > x {
        t.saturating_sub(1)
    } else {
        t
    }
}

/// Visits the cells on the segment from `(r0, c0)` to `(r1, c1)` (continuous grid coordinates)
/// in order, calling `visit(row, col, is_last)`. Cells outside `rows × cols` are skipped; the walk
/// stops at the end cell or once it has left the grid for good. `visit` returning `false` stops
/// the walk early. Returns the number of in-grid cells visited.
pub fn traverse(
    rows: usize,
    cols: usize,
    from: (f64, f64),
    to: (f64, f64),
    mut visit: impl FnMut(usize, usize, bool) -> bool,
) -> usize {
    let Some(mut dda) = Dda::new(from, to) else {
        return 0;
    };
    let mut visited = 0usize;
    for step in 0..=dda.steps {
        let last = step == dda.steps;
        if dda.inside(rows, cols) {
            visited += 1;
            if !visit(dda.r as usize, dda.c as usize, last) {
                break;
            }
        } else if dda.leaving(rows, cols) {
            break;
        }
        if last {
            break;
        }
        dda.advance();
    }
    visited
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::{Rng, SeedableRng};

    fn cells(from: (f64, f64), to: (f64, f64), n: usize) -> Vec<(usize, usize, bool)> {
        let mut out = Vec::new();
        traverse(n, n, from, to, |r, c, last| {
            out.push((r, c, last));
            true
        });
        out
    }

    #[test]
    fn floor_matches_the_library() {
        let edge = [
            0.0,
            -0.0,
            0.5,
            -0.5,
            1.0,
            -1.0,
            2.999_999_999_999_999_6,
            -2.000_000_000_000_000_4,
            1e-300,
            -1e-300,
            4.5e15,
            -4.5e15,
            9.2e18,
            -9.2e18,
            1e300,
            -1e300,
        ];
        for x in edge {
            assert_eq!(floor_i64(x), x.floor() as i64, "{x}");
        }
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(5);
        for _ in 0..10_000 {
            let x: f64 = rng.random_range(-1e4..1e4);
            assert_eq!(floor_i64(x), x.floor() as i64, "{x}");
        }
    }

    #[test]
    fn straight_and_diagonal() {
        let v = cells((0.5, 0.5), (0.5, 3.5), 10);
        assert_eq!(
            v,
            vec![(0, 0, false), (0, 1, false), (0, 2, false), (0, 3, true)]
        );
        let v = cells((2.5, 2.5), (0.2, 2.5), 10);
        assert_eq!(v, vec![(2, 2, false), (1, 2, false), (0, 2, true)]);
    }

    #[test]
    fn cells_are_4_connected_and_contain_the_segment() {
        // Property: consecutive cells share an edge, the first and last cells hold the end points,
        // and densely sampled points of the segment all fall in visited cells.
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(3);
        for _ in 0..500 {
            let a = (rng.random_range(0.0..20.0), rng.random_range(0.0..20.0));
            let b = (rng.random_range(0.0..20.0), rng.random_range(0.0..20.0));
            let v = cells(a, b, 20);
            assert_eq!((v[0].0, v[0].1), (a.0 as usize, a.1 as usize));
            let l = v[v.len() - 1];
            assert_eq!((l.0, l.1, l.2), (b.0 as usize, b.1 as usize, true));
            for w in v.windows(2) {
                let d = w[0].0.abs_diff(w[1].0) + w[0].1.abs_diff(w[1].1);
                assert_eq!(d, 1, "{a:?}->{b:?}: {v:?}");
            }
            for k in 0..=1000 {
                let t = f64::from(k) / 1000.0;
                let p = (a.0 + t * (b.0 - a.0), a.1 + t * (b.1 - a.1));
                let cell = (p.0 as usize, p.1 as usize);
                // Points exactly on a boundary may belong to either neighbour: skip those.
                if p.0.fract() < 1e-9 || p.1.fract() < 1e-9 {
                    continue;
                }
                assert!(
                    v.iter().any(|x| (x.0, x.1) == cell),
                    "{a:?}->{b:?} misses {p:?}"
                );
            }
        }
    }

    #[test]
    fn clips_to_the_grid() {
        // From inside to far outside: visits only in-grid cells and stops.
        let v = cells((1.5, 1.5), (1.5, 100.5), 4);
        assert_eq!(v.len(), 3);
        assert!(
            !v.iter().any(|x| x.2),
            "the end cell is outside, so no cell is last"
        );
        // Entirely outside and moving away: nothing.
        assert!(cells((-3.5, 1.5), (-10.5, 1.5), 4).is_empty());
        // Entering from outside.
        let v = cells((-2.5, 1.5), (1.5, 1.5), 4);
        assert_eq!(v, vec![(0, 1, false), (1, 1, true)]);
    }
}
