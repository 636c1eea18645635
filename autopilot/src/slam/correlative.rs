//! The brute-force baseline: exhaustive correlative matching (Olson 2009, without the
//! multi-resolution speed-ups) over a window at the finest grid resolution. It evaluates
//! every pose of the window and keeps the one whose endpoints land on the most occupied cells.
//! Used by the benchmark as the reference the Gauss–Newton matcher is timed against.

use super::grid::OccupancyGrid;
use crate::frames::PoseNed;

/// The search window around the start pose.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct CorrelativeWindow {
    /// Half-width in x and y [m]; the step is the grid resolution.
    pub half_width_m: f64,
    /// Half-width in heading [rad].
    pub half_angle_rad: f64,
    /// Heading step [rad] (> 0).
    pub angle_step_rad: f64,
}

impl Default for CorrelativeWindow {
    /// ±0.2 m, ±5° in 0.25° steps.
    fn default() -> Self {
        Self {
            half_width_m: 0.2,
            half_angle_rad: 5f64.to_radians(),
            angle_step_rad: 0.25f64.to_radians(),
        }
    }
}

/// The best pose of the window and its score (mean occupancy probability at the endpoints,
/// nearest cell). `None` when the window or the start is not finite or has more than 10⁷
/// poses.
#[must_use]
pub fn correlative_match(
    grid: &OccupancyGrid,
    points_body: &[[f64; 2]],
    start: PoseNed,
    window: CorrelativeWindow,
) -> Option<(PoseNed, f64)> {
    let res = grid.geometry().resolution_m;
    let w = window;
    let finite = [
        w.half_width_m,
        w.half_angle_rad,
        w.angle_step_rad,
        start.x_m,
        start.y_m,
    ]
    .iter()
    .all(|v| v.is_finite());
    if !finite || w.angle_step_rad <= 0.0 || w.half_width_m < 0.0 || w.half_angle_rad < 0.0 {
        return None;
    }
    let nxy = (w.half_width_m / res).floor() as i64;
    let na = (w.half_angle_rad / w.angle_step_rad).floor() as i64;
    let poses = (2 * nxy + 1).pow(2) * (2 * na + 1);
    if poses > 10_000_000 {
        return None;
    }
    let mut rotated = vec![[0.0; 2]; points_body.len()];
    let mut best: Option<(PoseNed, f64)> = None;
    for ka in -na..=na {
        let psi = start.psi_rad + ka as f64 * w.angle_step_rad;
        let (s, c) = psi.sin_cos();
        for (r, &[bx, by]) in rotated.iter_mut().zip(points_body) {
            *r = [c * bx - s * by, s * bx + c * by];
        }
        for kx in -nxy..=nxy {
            let x = start.x_m + kx as f64 * res;
            for ky in -nxy..=nxy {
                let y = start.y_m + ky as f64 * res;
                let sum: f64 = rotated
                    .iter()
                    .map(|&[rx, ry]| grid.probability_at_ned(x + rx, y + ry))
                    .sum();
                if best.is_none_or(|(_, b)| sum > b) {
                    best = Some((PoseNed::new(x, y, psi), sum));
                }
            }
        }
    }
    let n = points_body.len().max(1) as f64;
    best.map(|(p, s)| (p, s / n))
}
