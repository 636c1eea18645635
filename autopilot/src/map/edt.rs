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
    /// the envelope of the parabolas of each row.
    pub fn compute(&mut self, mut is_obstacle: impl FnMut(usize) -> bool) {
        let (rows, cols) = (self.rows, self.cols);
        if rows * cols == 0 {
            return;
        }
        // Larger than any real distance in the grid, small enough to square in i64.
        let inf = u32::try_from(rows + cols).unwrap_or(u32::MAX / 4);
        // Columns, downwards then upwards, a whole row at a time.
        for r in 0..rows {
            let (above, row) = self.g.split_at_mut(r * cols);
            let row = &mut row[..cols];
            let prev = r.checked_sub(1).map(|p| &above[p * cols..]);
            for c in 0..cols {
                row[c] = if is_obstacle(r * cols + c) {
                    0
                } else {
                    prev.map_or(inf, |p| (p[c] + 1).min(inf))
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
            for (g2, &g) in self.g2.iter_mut().zip(&self.g[r * cols..(r + 1) * cols]) {
                *g2 = i64::from(g) * i64::from(g);
            }
            let out = &mut self.d2[r * cols..(r + 1) * cols];
            envelope(&self.g2, out, &mut self.s, &mut self.t, inf2);
        }
    }
}

/// One row of the transform: out[x] = min_i (x − i)² + g2[i] (as f64, [`FAR`] when only
/// columns without obstacles contribute, i.e. the minimum is ≥ `inf2`).
fn envelope(g2: &[i64], out: &mut [f64], s: &mut [u32], t: &mut [u32], inf2: i64) {
    let m = g2.len();
    if m == 0 || out.len() < m || s.len() < m || t.len() < m {
        return;
    }
    let f = |x: i64, i: u32| {
        let d = x - i64::from(i);
        d * d + g2[i as usize]
    };
    // First column from which parabola u is below parabola i (i < u), floor division.
    let sep = |i: u32, u: i64| {
        let ii = i64::from(i);
        (u * u - ii * ii + g2[u as usize] - g2[i as usize]).div_euclid(2 * (u - ii))
    };
    let mut q = 0usize;
    s[0] = 0;
    t[0] = 0;
    for u in 1..m {
        let ui = u as i64;
        // Drop the parabolas u is below over their whole remaining interval.
        while q > 0 && f(i64::from(t[q]), s[q]) > f(i64::from(t[q]), u as u32) {
            q -= 1;
        }
        if f(i64::from(t[q]), s[q]) > f(i64::from(t[q]), u as u32) {
            // q == 0 and u wins from the first column on.
            s[0] = u as u32;
            t[0] = 0;
            continue;
        }
        let w = 1 + sep(s[q], ui);
        if w < m as i64 {
            q += 1;
            s[q] = u as u32;
            t[q] = u32::try_from(w).unwrap_or(0);
        }
    }
    for u in (0..m).rev() {
        let d = f(u as i64, s[q]);
        let v = d as f64;
        out[u] = if d >= inf2 { FAR } else { v };
        // Branch-free step to the previous parabola (segments are short near obstacles, so a
        // branch here mispredicts often). t[0] = 0, so q stays ≥ 0.
        q -= usize::from(u as u32 == t[q] && q > 0);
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
}
