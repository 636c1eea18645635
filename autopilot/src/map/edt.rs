//! Exact Euclidean distance transform in linear time (Meijster, Roerdink & Hesselink 2000; the
//! lower envelope of parabolas of Felzenszwalb & Huttenlocher 2012): the squared distance from
//! every cell centre to the nearest obstacle cell centre, first along columns and then along
//! rows. O(rows·cols) in integer arithmetic, so exact.

/// Squared distance given to cells when the grid holds no obstacle at all.
pub const FAR: f64 = 1e20;

/// Reusable distance-transform buffers for one grid size.
#[derive(Debug, Clone, Default)]
pub struct DistanceTransform {
    rows: usize,
    cols: usize,
    /// Squared distance in cells² per cell (row-major).
    d2: Vec<f64>,
    /// Vertical distance [cells] to the nearest obstacle in the same column (`inf` if none).
    g: Vec<u32>,
    /// g² of the row being transformed.
    g2: Vec<i64>,
    /// Lower-envelope roots and the columns from which each one is the nearest (one row).
    s: Vec<u32>,
    t: Vec<u32>,
    /// 1 at the columns where a new envelope segment starts (all 0 between rows).
    mark: Vec<u32>,
}

impl DistanceTransform {
    /// Buffers for a `rows × cols` grid.
    #[must_use]
    pub fn new(rows: usize, cols: usize) -> Self {
        Self {
            rows,
            cols,
            d2: vec![FAR; rows * cols],
            g: vec![0; rows * cols],
            g2: vec![0; cols],
            s: vec![0; cols],
            t: vec![0; cols],
            mark: vec![0; cols],
        }
    }

    /// Grid size (rows, cols).
    #[must_use]
    pub fn size(&self) -> (usize, usize) {
        (self.rows, self.cols)
    }

    /// Squared distances [cells²] of the last [`DistanceTransform::compute`], row-major;
    /// [`FAR`] (or more) where no obstacle exists.
    #[must_use]
    pub fn squared_cells(&self) -> &[f64] {
        &self.d2
    }

    /// Computes the transform; `is_obstacle(idx)` tells which cells are obstacles.
    ///
    /// Integer arithmetic throughout (Meijster, Roerdink & Hesselink, "A general algorithm
    /// for computing distance transforms in linear time", 2000, the same lower envelope as
    /// Felzenszwalb's): the column pass sweeps whole rows (cache-friendly), the row pass builds
    /// the envelope of the parabolas of each row. A row whose column distances equal the
    /// previous row's (inside land, say) copies its result.
    pub fn compute(&mut self, mut is_obstacle: impl FnMut(usize) -> bool) {
        let (rows, cols) = (self.rows, self.cols);
        if rows * cols == 0 {
            return;
        }
        // Larger than any real distance in the grid, small enough to square in i64.
        let inf = u32::try_from(rows + cols).unwrap_or(u32::MAX / 4);
        // Columns, downwards then upwards, a whole row at a time.
        for (c, g) in self.g[..cols].iter_mut().enumerate() {
            *g = if is_obstacle(c) { 0 } else { inf };
        }
        for r in 1..rows {
            let (above, row) = self.g.split_at_mut(r * cols);
            let above = &above[(r - 1) * cols..];
            for (c, (x, &a)) in row[..cols].iter_mut().zip(above).enumerate() {
                *x = if is_obstacle(r * cols + c) {
                    0
                } else {
                    (a + 1).min(inf)
                };
            }
        }
        for r in (0..rows.saturating_sub(1)).rev() {
            let (row, below) = self.g.split_at_mut((r + 1) * cols);
            let row = &mut row[r * cols..];
            for (x, &b) in row.iter_mut().zip(&below[..cols]) {
                *x = (*x).min(b + 1);
            }
        }
        // Rows: lower envelope of the parabolas x ↦ (x − i)² + g(i)².
        let inf2 = i64::from(inf) * i64::from(inf);
        for r in 0..rows {
            let row = r * cols..(r + 1) * cols;
            if r > 0 && self.g[row.clone()] == self.g[row.start - cols..row.start] {
                self.d2.copy_within(row.start - cols..row.start, row.start);
                continue;
            }
            for (g2, &g) in self.g2.iter_mut().zip(&self.g[row.clone()]) {
                *g2 = i64::from(g) * i64::from(g);
            }
            let (s, t, mark) = (&mut self.s, &mut self.t, &mut self.mark);
            envelope(&self.g2, &mut self.d2[row], s, t, mark, inf2);
        }
    }
}

/// One row of the transform: out[x] = min_i (x − i)² + g2[i] as f64 over the columns i with
/// an obstacle (g2[i] < `inf2`); [`FAR`] everywhere when no column has one. Columns without
/// an obstacle are skipped: their parabolas lie at or above `inf2`, beyond every real
/// distance in the grid. `mark` must be all 0 and is left so.
fn envelope(
    g2: &[i64],
    out: &mut [f64],
    s: &mut [u32],
    t: &mut [u32],
    mark: &mut [u32],
    inf2: i64,
) {
    let m = g2.len();
    if m == 0 || out.len() < m || s.len() < m || t.len() < m || mark.len() < m {
        return;
    }
    let Some(first) = g2.iter().position(|&g| g < inf2) else {
        out[..m].fill(FAR);
        return;
    };
    // The stack of parabolas s[0..=q], parabola s[k] the lowest from column t[k] on; its top
    // (root, first column, height) is kept in registers.
    let mut q = 0usize;
    s[0] = first as u32;
    t[0] = 0;
    let (mut si, mut ti, mut gi) = (first as i64, 0i64, g2[first]);
    for (u, &gu) in g2.iter().enumerate().skip(first + 1) {
        if gu >= inf2 {
            continue;
        }
        let ui = u as i64;
        if (gu | gi) == 0 && si + 1 == ui {
            // A run of obstacles: the top's region ends at its own column (it holds 0 there,
            // u holds 1), and u is the lowest from its own column on.
            q += 1;
            s[q] = u as u32;
            t[q] = u as u32;
            (si, ti) = (ui, ui);
            continue;
        }
        // Whether u is strictly below the top at the top's first column.
        let below = |si: i64, ti: i64, gi: i64| {
            let (a, b) = (ti - si, ti - ui);
            a * a + gi > b * b + gu
        };
        // Drop the parabolas u is below over their whole remaining interval; at the bottom of
        // the stack (t[0] = 0) u wins from the first column on.
        let mut wins = false;
        while below(si, ti, gi) {
            if q == 0 {
                wins = true;
                break;
            }
            q -= 1;
            si = i64::from(s[q]);
            ti = i64::from(t[q]);
            gi = g2[si as usize];
        }
        if wins {
            s[0] = u as u32;
            (si, gi) = (ui, gu);
            continue;
        }
        // First column from which u is below the top: floor(n / d). u is not below the top at
        // ti ≥ 0, i.e. ti·d ≤ n, so n ≥ 0 and the floor is the unsigned quotient.
        let (n, d) = (ui * ui - si * si + gu - gi, 2 * (ui - si));
        debug_assert!(n >= 0 && d > 0);
        let w = 1 + (n as u64 / d as u64) as i64;
        if w < m as i64 {
            q += 1;
            s[q] = u as u32;
            t[q] = w as u32;
            (si, ti, gi) = (ui, w, gu);
        }
    }
    // Segment k covers t[k]..t[k+1]; the running sum of the marks is k (no serial load chain).
    for &tk in &t[1..=q] {
        mark[tk as usize] = 1;
    }
    let mut k = 0usize;
    for (x, (o, mk)) in out[..m].iter_mut().zip(&mut mark[..m]).enumerate() {
        k += *mk as usize;
        *mk = 0;
        let i = s[k] as usize;
        let d = x as i64 - i as i64;
        *o = (d * d + g2[i]) as f64;
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::{Rng, SeedableRng};

    fn brute(rows: usize, cols: usize, obst: &[bool]) -> Vec<f64> {
        let mut out = vec![FAR; rows * cols];
        for (i, o) in out.iter_mut().enumerate() {
            let (r, c) = ((i / cols) as f64, (i % cols) as f64);
            for (j, &b) in obst.iter().enumerate() {
                if b {
                    let (rj, cj) = ((j / cols) as f64, (j % cols) as f64);
                    *o = o.min((r - rj).powi(2) + (c - cj).powi(2));
                }
            }
        }
        out
    }

    #[test]
    fn matches_brute_force_on_random_grids() {
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(7);
        for case in 0..30 {
            let rows = rng.random_range(1..20);
            let cols = rng.random_range(1..20);
            let density = [0.0, 0.02, 0.1, 0.5][case % 4];
            let obst: Vec<bool> = (0..rows * cols).map(|_| rng.random_bool(density)).collect();
            let mut dt = DistanceTransform::new(rows, cols);
            dt.compute(|i| obst[i]);
            let want = brute(rows, cols, &obst);
            for (i, (&got, &w)) in dt.squared_cells().iter().zip(&want).enumerate() {
                if w >= FAR {
                    assert!(got >= FAR * 0.5, "case {case} cell {i}: {got}");
                } else {
                    // Exact integers: tolerance 1e-9 cells².
                    assert!((got - w).abs() < 1e-9, "case {case} cell {i}: {got} vs {w}");
                }
            }
        }
    }

    #[test]
    fn matches_brute_force_on_harbour_like_grids() {
        // Land blocks (rows and runs of obstacles: the rows copied from the previous one, the
        // obstacle runs without division), thin walls and columns without any obstacle (their
        // parabolas skipped), on grids up to 48 cells a side.
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(9);
        for case in 0..40 {
            let rows = rng.random_range(1..48);
            let cols = rng.random_range(1..48);
            let mut obst = vec![false; rows * cols];
            for _ in 0..rng.random_range(0..5) {
                let (r0, c0) = (rng.random_range(0..rows), rng.random_range(0..cols));
                let (h, w) = (rng.random_range(1..=rows), rng.random_range(1..=cols));
                for r in r0..(r0 + h).min(rows) {
                    for c in c0..(c0 + w).min(cols) {
                        obst[r * cols + c] = true;
                    }
                }
            }
            for _ in 0..rng.random_range(0..4) {
                obst[rng.random_range(0..rows * cols)] = true;
            }
            // Clear a few whole columns (no obstacle anywhere in them).
            for _ in 0..rng.random_range(0..3) {
                let c = rng.random_range(0..cols);
                for r in 0..rows {
                    obst[r * cols + c] = false;
                }
            }
            let mut dt = DistanceTransform::new(rows, cols);
            // Twice on the same buffers: the second run must not see leftovers of the first.
            dt.compute(|i| !obst[i]);
            dt.compute(|i| obst[i]);
            let want = brute(rows, cols, &obst);
            for (i, (&got, &w)) in dt.squared_cells().iter().zip(&want).enumerate() {
                if w >= FAR {
                    assert!(got >= FAR * 0.5, "case {case} cell {i}: {got}");
                } else {
                    // Exact integers: tolerance 1e-9 cells².
                    assert!((got - w).abs() < 1e-9, "case {case} cell {i}: {got} vs {w}");
                }
            }
        }
    }
}
