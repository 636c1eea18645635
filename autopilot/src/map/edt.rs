//! Exact Euclidean distance transform in linear time (Felzenszwalb & Huttenlocher, "Distance
//! Transforms of Sampled Functions", 2012): the squared distance from every cell centre to the
//! nearest obstacle cell centre, by the lower envelope of parabolas, first along columns and
//! then along rows. O(rows·cols), exact (integer squared distances up to f64 rounding, which is
//! exact for any grid below 2²⁶ cells a side).

/// Squared distance given to cells when the grid holds no obstacle at all.
pub const FAR: f64 = 1e20;

/// Reusable distance-transform buffers for one grid size.
#[derive(Debug, Clone, Default)]
pub struct DistanceTransform {
    rows: usize,
    cols: usize,
    /// Squared distance in cells² per cell (row-major).
    d2: Vec<f64>,
    f: Vec<f64>,
    out: Vec<f64>,
    v: Vec<usize>,
    z: Vec<f64>,
}

impl DistanceTransform {
    /// Buffers for a `rows × cols` grid.
    #[must_use]
    pub fn new(rows: usize, cols: usize) -> Self {
        let n = rows.max(cols);
        Self {
            rows,
            cols,
            d2: vec![FAR; rows * cols],
            f: vec![0.0; n],
            out: vec![0.0; n],
            v: vec![0; n],
            z: vec![0.0; n + 1],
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
    pub fn compute(&mut self, mut is_obstacle: impl FnMut(usize) -> bool) {
        let (rows, cols) = (self.rows, self.cols);
        for (i, d) in self.d2.iter_mut().enumerate() {
            *d = if is_obstacle(i) { 0.0 } else { FAR };
        }
        // Columns.
        for c in 0..cols {
            for r in 0..rows {
                self.f[r] = self.d2[r * cols + c];
            }
            envelope(
                &self.f[..rows],
                &mut self.out[..rows],
                &mut self.v,
                &mut self.z,
            );
            for r in 0..rows {
                self.d2[r * cols + c] = self.out[r];
            }
        }
        // Rows.
        for r in 0..rows {
            let row = &mut self.d2[r * cols..(r + 1) * cols];
            self.f[..cols].copy_from_slice(row);
            envelope(&self.f[..cols], row, &mut self.v, &mut self.z);
        }
    }
}

/// Where the parabolas rooted at p and q (p < q) intersect.
#[inline]
fn intersection(f: &[f64], p: usize, q: usize) -> f64 {
    let (pf, qf) = (p as f64, q as f64);
    ((f[q] + qf * qf) - (f[p] + pf * pf)) / (2.0 * (qf - pf))
}

/// One-dimensional squared distance transform: out[q] = min_p (q − p)² + f[p].
fn envelope(f: &[f64], out: &mut [f64], v: &mut [usize], z: &mut [f64]) {
    let n = f.len();
    if n == 0 {
        return;
    }
    let mut k = 0usize;
    v[0] = 0;
    z[0] = f64::NEG_INFINITY;
    z[1] = f64::INFINITY;
    for q in 1..n {
        // z[0] = −∞, so the loop stops at k = 0 at the latest.
        let mut s = intersection(f, v[k], q);
        while s <= z[k] {
            k -= 1;
            s = intersection(f, v[k], q);
        }
        k += 1;
        v[k] = q;
        z[k] = s;
        z[k + 1] = f64::INFINITY;
    }
    let mut k = 0usize;
    for (q, o) in out.iter_mut().enumerate() {
        let qf = q as f64;
        while z[k + 1] < qf {
            k += 1;
        }
        let p = v[k] as f64;
        *o = (qf - p) * (qf - p) + f[v[k]];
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
