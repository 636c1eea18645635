//! Accelerated exact lidar ray casting: Amanatides–Woo traversal near obstacles, and jumps
//! through open water bounded by a precomputed Chebyshev distance to the nearest
//! lidar-visible cell.
//!
//! If the nearest occupied cell is k cells away in the chessboard metric, every cell within
//! k − 1 of the current one is free, so from any point of the current cell the ray can
//! advance (k − 1)·res without passing an obstacle (a Euclidean step of length L moves each
//! coordinate by at most L). Near obstacles (k ≤ 2) the traversal walks cell edges, so the
//! reported range is the exact entry distance, as with [`World::cast_ray`].

/// Chebyshev (chessboard) distance in cells from each cell to the nearest cell for which
/// `blocked` is true, in lattice order (index i·cols + j, i counted north from the south edge).
/// Exact, by the classical two-pass sweep; `u16::MAX` when there is none.
pub(crate) fn chebyshev_distance(
    rows: usize,
    cols: usize,
    blocked: impl Fn(usize) -> bool,
) -> Vec<u16> {
    let mut d: Vec<u16> = (0..rows * cols)
        .map(|k| if blocked(k) { 0 } else { u16::MAX })
        .collect();
    let at = |i: usize, j: usize| i * cols + j;
    for i in 0..rows {
        for j in 0..cols {
            let mut best = d[at(i, j)];
            if i > 0 {
                best = best.min(d[at(i - 1, j)].saturating_add(1));
                if j > 0 {
                    best = best.min(d[at(i - 1, j - 1)].saturating_add(1));
                }
                if j + 1 < cols {
                    best = best.min(d[at(i - 1, j + 1)].saturating_add(1));
                }
            }
            if j > 0 {
                best = best.min(d[at(i, j - 1)].saturating_add(1));
            }
            d[at(i, j)] = best;
        }
    }
    for i in (0..rows).rev() {
        for j in (0..cols).rev() {
            let mut best = d[at(i, j)];
            if i + 1 < rows {
                best = best.min(d[at(i + 1, j)].saturating_add(1));
                if j > 0 {
                    best = best.min(d[at(i + 1, j - 1)].saturating_add(1));
                }
                if j + 1 < cols {
                    best = best.min(d[at(i + 1, j + 1)].saturating_add(1));
                }
            }
            if j + 1 < cols {
                best = best.min(d[at(i, j + 1)].saturating_add(1));
            }
            d[at(i, j)] = best;
        }
    }
    d
}

/// The cell coordinate of `f` for a ray moving with direction component `d`: on a cell edge,
/// the cell the ray is entering.
#[inline]
fn cell_coord(f: f64, d: f64) -> i64 {
    if d < 0.0 {
        f.ceil() as i64 - 1
    } else {
        f.floor() as i64
    }
}

/// Exact range in cell units along (dx, dy) (unit vector) from (fx, fy) (cell units, lattice
/// frame) to the first cell with distance 0 in `dist`, within `max_c` cells.
pub(crate) fn cast(
    dist: &[u16],
    rows: i64,
    cols: i64,
    (fx0, fy0): (f64, f64),
    (dx, dy): (f64, f64),
    max_c: f64,
) -> Option<f64> {
    let inside = |i: i64, j: i64| i >= 0 && j >= 0 && i < rows && j < cols;
    let at = |i: i64, j: i64| dist.get((i * cols + j) as usize).copied();
    let mut t = 0.0_f64;
    // True right after jumping onto the grid's edge, where rounding may put the point a hair
    // outside: the first cell is then clamped into the grid.
    let mut on_edge = false;
    // Start outside the grid: jump to where the ray enters it (slab method), if it does.
    if !inside(cell_coord(fx0, dx), cell_coord(fy0, dy)) {
        let mut t_in = 0.0_f64;
        let mut t_out = f64::INFINITY;
        for (f, d, hi) in [(fx0, dx, rows as f64), (fy0, dy, cols as f64)] {
            if d == 0.0 {
                if f < 0.0 || f >= hi {
                    return None;
                }
            } else {
                let (a, b) = ((0.0 - f) / d, (hi - f) / d);
                t_in = t_in.max(a.min(b));
                t_out = t_out.min(a.max(b));
            }
        }
        if t_in > t_out || t_in > max_c {
            return None;
        }
        t = t_in;
        on_edge = true;
    }
    let (step_i, step_j) = (if dx > 0.0 { 1 } else { -1 }, if dy > 0.0 { 1 } else { -1 });
    let (delta_i, delta_j) = (1.0 / dx.abs(), 1.0 / dy.abs());
    loop {
        let (fx, fy) = (fx0 + dx * t, fy0 + dy * t);
        let (mut i, mut j) = (cell_coord(fx, dx), cell_coord(fy, dy));
        if on_edge {
            (i, j) = (i.clamp(0, rows - 1), j.clamp(0, cols - 1));
            on_edge = false;
        }
        if !inside(i, j) {
            return None; // left the (convex) grid
        }
        let k = at(i, j)?;
        if k == 0 {
            return Some(t);
        }
        if k >= 2 {
            t += f64::from(k - 1);
            if t > max_c {
                return None;
            }
            continue;
        }
        // Next to an obstacle: walk cell edges (Amanatides–Woo) until a hit, the edge of the
        // grid, or open water again.
        let mut t_max_i = if dx > 0.0 {
            t + ((i + 1) as f64 - fx) / dx
        } else if dx < 0.0 {
            t + (i as f64 - fx) / dx
        } else {
            f64::INFINITY
        };
        let mut t_max_j = if dy > 0.0 {
            t + ((j + 1) as f64 - fy) / dy
        } else if dy < 0.0 {
            t + (j as f64 - fy) / dy
        } else {
            f64::INFINITY
        };
        loop {
            if t_max_i < t_max_j {
                t = t_max_i;
                t_max_i += delta_i;
                i += step_i;
            } else {
                t = t_max_j;
                t_max_j += delta_j;
                j += step_j;
            }
            if t > max_c || !inside(i, j) {
                return None;
            }
            let k = at(i, j)?;
            if k == 0 {
                return Some(t);
            }
            if k >= 3 {
                // Open water: the jump bound holds on the whole closed cell we just entered.
                t += f64::from(k - 1);
                if t > max_c {
                    return None;
                }
                break;
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn chebyshev_distance_is_exact() {
        // 5 × 6 with one blocked cell at lattice (1, 4).
        let (rows, cols) = (5, 6);
        let d = chebyshev_distance(rows, cols, |k| k == cols + 4);
        for i in 0..rows {
            for j in 0..cols {
                let want = (i as i64 - 1).abs().max((j as i64 - 4).abs());
                assert_eq!(i64::from(d[i * cols + j]), want, "({i}, {j})");
            }
        }
        assert!(chebyshev_distance(2, 2, |_| false)
            .iter()
            .all(|&k| k == u16::MAX));
    }

    #[test]
    fn accelerated_rays_equal_plain_traversal_on_the_bundled_maps() {
        use crate::World;
        use autopilot::world::Terrain;
        use rand::{Rng, SeedableRng};
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(11);
        for name in ["harbour", "basin"] {
            let (w, _) = World::bundled(name).unwrap();
            let [x0, x1, y0, y1] = w.grid().geometry().extent_ned();
            let mut hits = 0;
            for _ in 0..4000 {
                // Some start outside the grid (1 m margin).
                let x = rng.random_range(x0 - 1.0..x1 + 1.0);
                let y = rng.random_range(y0 - 1.0..y1 + 1.0);
                let bearing = rng.random_range(-4.0..4.0);
                let range = rng.random_range(0.5..12.0);
                let plain = w.cast_ray(x, y, bearing, range, Terrain::seen_by_lidar);
                let fast = w.cast_lidar_ray(x, y, bearing, range);
                match (plain, fast) {
                    // Same entry distance to 1e-9 m.
                    (Some(a), Some(b)) => assert!(
                        (a - b).abs() < 1e-9,
                        "{name} ({x}, {y}) {bearing}: {a} vs {b}"
                    ),
                    (None, None) => {}
                    other => panic!("{name} ({x}, {y}) {bearing} {range}: {other:?}"),
                }
                hits += usize::from(fast.is_some());
            }
            assert!(hits > 1000, "{name}: only {hits} hits");
        }
    }
}
