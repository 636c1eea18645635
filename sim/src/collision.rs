//! Exact collision of the circular hull with blocking cells (occupied and low both block).
//!
//! A move from p₀ to p₁ is swept: the earliest fraction t ∈ [0, 1] at which the circle of
//! radius r touches a blocking cell is found exactly, as the entry of the segment into the
//! cell grown by r (two rectangles and four corner discs, the Minkowski sum). Long moves are
//! split into pieces of at most [`MAX_PIECE_M`] so the work stays linear in the distance:
//! no tunnelling at any speed.

use crate::world::World;

/// Longest piece of a move swept at once [m].
const MAX_PIECE_M: f64 = 1.0;

/// Distance kept between the hull and an obstacle after a stop [m]; keeps the next sweep
/// from starting inside the obstacle.
pub const SKIN_M: f64 = 1e-6;

impl World {
    /// Distance from (x, y) to the nearest cell that blocks the hull, searched up to
    /// `search_m`; `None` when nothing blocks within that distance. 0 when inside one.
    #[must_use]
    pub fn clearance_m(&self, x_ned_m: f64, y_ned_m: f64, search_m: f64) -> Option<f64> {
        let (i0, i1, j0, j1) = self.lattice_box(
            x_ned_m - search_m,
            x_ned_m + search_m,
            y_ned_m - search_m,
            y_ned_m + search_m,
        )?;
        let mut best: Option<f64> = None;
        for i in i0..=i1 {
            for j in j0..=j1 {
                if self.terrain_lattice(i, j).blocks_hull() {
                    let [x0, x1, y0, y1] = self.lattice_bounds(i, j);
                    let d =
                        (x_ned_m.clamp(x0, x1) - x_ned_m).hypot(y_ned_m.clamp(y0, y1) - y_ned_m);
                    if d <= search_m && best.is_none_or(|b| d < b) {
                        best = Some(d);
                    }
                }
            }
        }
        best
    }

    /// True when a circle of `radius_m` at (x, y) overlaps a blocking cell.
    #[must_use]
    pub fn circle_blocked(&self, x_ned_m: f64, y_ned_m: f64, radius_m: f64) -> bool {
        self.clearance_m(x_ned_m, y_ned_m, radius_m)
            .is_some_and(|d| d < radius_m)
    }

    /// Sweeps a circle of `radius_m` from `from` to `to` ([x, y] NED, m). Returns the fraction
    /// t ∈ [0, 1] of the move at which it first touches a blocking cell, `None` if it does not.
    /// Cells the circle already overlaps at the start are ignored while it moves away from them.
    #[must_use]
    pub fn sweep_circle(&self, from: [f64; 2], to: [f64; 2], radius_m: f64) -> Option<f64> {
        let d = [to[0] - from[0], to[1] - from[1]];
        let length = d[0].hypot(d[1]);
        if !length.is_finite() || length == 0.0 {
            return None;
        }
        let pieces = (length / MAX_PIECE_M).ceil().max(1.0);
        let n = pieces as u64;
        for k in 0..n {
            let (t0, t1) = (k as f64 / pieces, (k + 1) as f64 / pieces);
            let a = [from[0] + d[0] * t0, from[1] + d[1] * t0];
            let b = [from[0] + d[0] * t1, from[1] + d[1] * t1];
            if let Some(t) = self.sweep_piece(a, b, radius_m) {
                return Some(t0 + t * (t1 - t0));
            }
        }
        None
    }

    fn sweep_piece(&self, p: [f64; 2], q: [f64; 2], r: f64) -> Option<f64> {
        let (i0, i1, j0, j1) = self.lattice_box(
            p[0].min(q[0]) - r,
            p[0].max(q[0]) + r,
            p[1].min(q[1]) - r,
            p[1].max(q[1]) + r,
        )?;
        let d = [q[0] - p[0], q[1] - p[1]];
        let mut best: Option<f64> = None;
        for i in i0..=i1 {
            for j in j0..=j1 {
                if !self.terrain_lattice(i, j).blocks_hull() {
                    continue;
                }
                let cell = self.lattice_bounds(i, j);
                if let Some(t) = sweep_box(p, d, r, cell) {
                    if best.is_none_or(|b| t < b) {
                        best = Some(t);
                    }
                }
            }
        }
        best
    }
}

/// Earliest t ∈ [0, 1] at which a circle of radius r centred at p + t·d touches the box
/// [x0, x1] × [y0, y1]; `None` if never, or if it starts overlapping and moves away.
pub(crate) fn sweep_box(
    p: [f64; 2],
    d: [f64; 2],
    r: f64,
    [x0, x1, y0, y1]: [f64; 4],
) -> Option<f64> {
    let closest = [p[0].clamp(x0, x1), p[1].clamp(y0, y1)];
    let away = [p[0] - closest[0], p[1] - closest[1]];
    if away[0].hypot(away[1]) < r {
        // Already overlapping (should not happen after a stop, see SKIN_M): block only motion
        // that goes deeper; a centre inside the box blocks everything.
        let outward = away[0] * d[0] + away[1] * d[1];
        return (away == [0.0, 0.0] || outward <= 0.0).then_some(0.0);
    }
    let mut best: Option<f64> = None;
    let mut take = |t: Option<f64>| {
        if let Some(t) = t {
            if best.is_none_or(|b| t < b) {
                best = Some(t);
            }
        }
    };
    take(segment_rect(p, d, [x0 - r, x1 + r, y0, y1]));
    take(segment_rect(p, d, [x0, x1, y0 - r, y1 + r]));
    for corner in [[x0, y0], [x0, y1], [x1, y0], [x1, y1]] {
        take(segment_disc(p, d, corner, r));
    }
    best
}

/// Entry fraction t ∈ [0, 1] of the segment p + t·d into a closed box (slab method).
fn segment_rect(p: [f64; 2], d: [f64; 2], [x0, x1, y0, y1]: [f64; 4]) -> Option<f64> {
    let mut t_in = 0.0_f64;
    let mut t_out = 1.0_f64;
    for (pk, dk, lo, hi) in [(p[0], d[0], x0, x1), (p[1], d[1], y0, y1)] {
        if dk == 0.0 {
            if pk < lo || pk > hi {
                return None;
            }
        } else {
            let (a, b) = ((lo - pk) / dk, (hi - pk) / dk);
            t_in = t_in.max(a.min(b));
            t_out = t_out.min(a.max(b));
        }
    }
    (t_in <= t_out).then_some(t_in)
}

/// First fraction t ∈ [0, 1] at which p + t·d is within r of c.
fn segment_disc(p: [f64; 2], d: [f64; 2], c: [f64; 2], r: f64) -> Option<f64> {
    let m = [p[0] - c[0], p[1] - c[1]];
    let a = d[0] * d[0] + d[1] * d[1];
    let b = 2.0 * (m[0] * d[0] + m[1] * d[1]);
    let cc = m[0] * m[0] + m[1] * m[1] - r * r;
    if cc <= 0.0 {
        return Some(0.0);
    }
    let disc = b * b - 4.0 * a * cc;
    if a == 0.0 || disc < 0.0 {
        return None;
    }
    let t = (-b - disc.sqrt()) / (2.0 * a);
    (0.0..=1.0).contains(&t).then_some(t)
}

#[cfg(test)]
mod tests {
    use super::*;
    use autopilot::world::TerrainGrid;

    #[test]
    fn head_on_hit_stops_at_radius_from_the_face() {
        // A wall column at y ∈ [0.9, 1.0] (col 9 of 10), 0.1 m cells.
        let row = ".........#\n";
        let w = World::new(TerrainGrid::from_text(&row.repeat(10), 0.1, [0.0, 0.0]).unwrap());
        let t = w.sweep_circle([0.5, 0.2], [0.5, 0.8], 0.274).unwrap();
        // Contact when centre y = 0.9 − 0.274 = 0.626 ⇒ t = 0.426 / 0.6 (exact to 1e-12).
        assert!((t - 0.426 / 0.6).abs() < 1e-12, "{t}");
        assert_eq!(w.sweep_circle([0.5, 0.2], [0.5, 0.6], 0.274), None);
    }

    #[test]
    fn corner_hit_uses_the_disc() {
        // One occupied cell [0.5, 0.6] × [0.5, 0.6] (row 4 of 10 rows, col 5).
        let mut text = String::new();
        for r in 0..10 {
            text.push_str(if r == 4 {
                ".....#....\n"
            } else {
                "..........\n"
            });
        }
        let w = World::new(TerrainGrid::from_text(&text, 0.1, [0.0, 0.0]).unwrap());
        // Moving east along x = 0.7 with r = 0.2: touches corner (0.6, 0.5) when
        // (y − 0.5)² + 0.1² = 0.2² ⇒ y = 0.5 − √0.03.
        let t = w.sweep_circle([0.7, 0.0], [0.7, 1.0], 0.2).unwrap();
        assert!((t - (0.5 - 0.03f64.sqrt())).abs() < 1e-12, "{t}");
    }

    #[test]
    fn no_tunnelling_through_a_thin_wall_at_huge_speed() {
        let row = ".....#....\n";
        let w = World::new(TerrainGrid::from_text(&row.repeat(10), 0.1, [0.0, 0.0]).unwrap());
        // 1000 km in one step straight through the wall still stops at it.
        let t = w.sweep_circle([0.5, 0.1], [0.5, 1.0e6], 0.05).unwrap();
        let y = 0.1 + t * (1.0e6 - 0.1);
        assert!((y - 0.45).abs() < 1e-6, "stopped at y = {y} m");
    }

    #[test]
    fn overlapping_start_may_move_away_only() {
        let row = ".....#....\n";
        let w = World::new(TerrainGrid::from_text(&row.repeat(10), 0.1, [0.0, 0.0]).unwrap());
        assert_eq!(w.sweep_circle([0.5, 0.45], [0.5, 0.2], 0.1), None);
        assert_eq!(w.sweep_circle([0.5, 0.45], [0.5, 0.47], 0.1), Some(0.0));
        assert!(w.circle_blocked(0.5, 0.45, 0.1));
        assert!(!w.circle_blocked(0.5, 0.3, 0.1));
    }
}
