//! Endpoint centroids of the map, for a sub-cell final match. A log-odds grid places a wall
//! only to within its cells (4 cm), and Gauss–Newton on it pulls endpoints towards the centres
//! of the occupied cells: on a noise-free synthetic room the match settles 2-4 cm off however
//! good its start (`tests::the_point_to_line_match_is_sub_cell_accurate`), by an amount that
//! changes as the walls in range change; each map update writes that error in and the pose
//! drifts. Each finest cell here also keeps the count and sum of the endpoints that fell in it;
//! pooled over 3 × 3 cells, their centroid lies on the surface to a fraction of the range noise
//! (one cell's alone does not: see [`Surfels::pooled_centroid`]). [`refine`] then
//! minimises point-to-line distances (Censi 2008, against the map instead of the previous
//! scan): for each scan point, the distance along its own surface normal (from its scan
//! neighbours) to the centroid of the endpoints in the 3 × 3 cells around it.
//!
//! The refinement also weighs the prediction (`prediction_weight`, in points' worth of
//! information per direction): negligible where hundreds of points constrain the pose, it keeps
//! a direction that a few points constrain close to the prediction rather than moved by those
//! few points' noise.

use crate::frames::{wrap_pi, PoseNed};
use crate::world::GridGeometry;
use nalgebra::{Matrix3, Vector2, Vector3};
use std::collections::HashMap;

/// Residuals beyond this count with a falling weight (Huber) [m].
const HUBER_M: f64 = 0.02;
/// Fewest matched points for a refinement.
const MIN_MATCHES: usize = 30;
/// Correspondence rounds (each one Gauss–Newton step on the linearised problem).
const ROUNDS: usize = 3;

/// Endpoint count and sum of one cell (NED, relative to the cell's centre) [m].
#[derive(Debug, Clone, Copy, Default, PartialEq)]
struct Sum {
    n: f64,
    sx: f64,
    sy: f64,
}

/// The endpoint sums of every finest cell that had an endpoint (sparse: surfaces only).
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct Surfels {
    geometry: GridGeometry,
    cells: HashMap<usize, Sum>,
}

impl Surfels {
    /// No endpoints yet, cells placed by `geometry` (the finest level's).
    pub fn new(geometry: GridGeometry) -> Self {
        Self {
            geometry,
            cells: HashMap::new(),
        }
    }

    /// Adds world endpoints; those outside the grid are ignored.
    pub fn add(&mut self, ends_ned: &[[f64; 2]]) {
        for &[x, y] in ends_ned {
            let Some(cell) = self.geometry.cell_at_ned(x, y) else {
                continue;
            };
            let Some(i) = self.geometry.index(cell) else {
                continue;
            };
            let [cx, cy] = self.geometry.cell_center_ned(cell);
            let m = self.cells.entry(i).or_default();
            m.n += 1.0;
            m.sx += x - cx;
            m.sy += y - cy;
        }
    }

    /// The centroid of every endpoint in the 3 × 3 cells around (x, y) (`None`: none there).
    ///
    /// Pooled rather than the nearest single cell's centroid: range noise spreads a wall's
    /// endpoints over the cells on both sides of it, and each of those cells' centroids lies
    /// off the surface on its own side (a 4 cm cell cut by the wall keeps only the endpoints
    /// that fell on its side). Matched to the nearest of them, a point displaced by a pose
    /// error finds a centroid on its own side and is hardly pulled back: a dead zone of about a
    /// centimetre in which the pose drifted freely. The pooled centroid takes the endpoints of
    /// both sides, so it lies on the surface (for a surface straight over the 12 cm window).
    /// Docking bench with SLAM (n = 60 × seeds 1, 1000, 2000, fixed / mode 1, 2026-12-22):
    /// SLAM ATE RMSE median 10 → 6 mm, final dock error median 17 → 13-14 mm.
    fn pooled_centroid(&self, x: f64, y: f64) -> Option<Vector2<f64>> {
        let g = &self.geometry;
        let centre = g.cell_at_ned(x, y)?;
        let [ox, oy] = g.cell_center_ned(centre);
        // Sums relative to the centre cell's centre (small numbers, no cancellation).
        let (mut n, mut sx, mut sy) = (0.0, 0.0, 0.0);
        for dr in -1..=1 {
            for dc in -1..=1 {
                let Some(c) = g.offset(centre, dr, dc) else {
                    continue;
                };
                let Some(m) = g.index(c).and_then(|i| self.cells.get(&i)) else {
                    continue;
                };
                let [cx, cy] = g.cell_center_ned(c);
                n += m.n;
                sx += m.sx + m.n * (cx - ox);
                sy += m.sy + m.n * (cy - oy);
            }
        }
        (n > 0.0).then(|| Vector2::new(ox + sx / n, oy + sy / n))
    }
}

/// Point-to-line refinement of `start` for body points (with their [`super::degeneracy::body_normals`]) against
/// the centroids of `surfels`, with `prediction` weighted by `prediction_weight` (0: not at
/// all), not moving along the orthonormal `weak` directions (as
/// [`super::matcher::gauss_newton`]). `None` when fewer than 30 points found a centroid or the
/// normal equations were singular.
pub(crate) fn refine(
    surfels: &Surfels,
    points_body: &[[f64; 2]],
    normals_body: &[Option<[f64; 2]>],
    start: PoseNed,
    weak: &[Vector3<f64>],
    prediction: PoseNed,
    prediction_weight: f64,
) -> Option<PoseNed> {
    let projection = super::matcher::WeakProjection::new(weak);
    let mut pose = start;
    for _ in 0..ROUNDS {
        let (s, c) = pose.psi_rad.sin_cos();
        let (mut h, mut g, mut used) = (Matrix3::zeros(), Vector3::zeros(), 0usize);
        for (&[bx, by], nb) in points_body.iter().zip(normals_body) {
            let Some([nbx, nby]) = *nb else {
                continue;
            };
            let (x, y) = (pose.x_m + c * bx - s * by, pose.y_m + s * bx + c * by);
            let Some(centroid) = surfels.pooled_centroid(x, y) else {
                continue;
            };
            let nrm = Vector2::new(c * nbx - s * nby, s * nbx + c * nby);
            let r = nrm.dot(&(Vector2::new(x, y) - centroid));
            let w = if r.abs() <= HUBER_M {
                1.0
            } else {
                HUBER_M / r.abs()
            };
            // ∂S/∂ψ for S = R(ψ)·b + t.
            let (dx_dpsi, dy_dpsi) = (-s * bx - c * by, c * bx - s * by);
            let j = Vector3::new(nrm[0], nrm[1], nrm[0] * dx_dpsi + nrm[1] * dy_dpsi);
            h += j * j.transpose() * w;
            g -= j * (w * r);
            used += 1;
        }
        if used < MIN_MATCHES {
            return None;
        }
        if prediction_weight > 0.0 {
            let d = Vector3::new(
                pose.x_m - prediction.x_m,
                pose.y_m - prediction.y_m,
                wrap_pi(pose.psi_rad - prediction.psi_rad),
            );
            h += Matrix3::identity() * prediction_weight;
            g -= d * prediction_weight;
        }
        let (next, converged) = projection.step(pose, h, g)?;
        pose = next;
        if converged {
            break;
        }
    }
    Some(pose)
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::{Rng, SeedableRng};
    use rand_chacha::ChaCha8Rng;

    /// Endpoints of a straight wall along y at x = `wall_x` (north), every 1 mm over 2 m, with
    /// uniform noise of ±`spread` m across it (seeded).
    fn wall(wall_x: f64, spread: f64, seed: u64) -> Vec<[f64; 2]> {
        let mut rng = ChaCha8Rng::seed_from_u64(seed);
        (0..2000)
            .map(|k| {
                let n = (rng.random::<f64>() * 2.0 - 1.0) * spread;
                [wall_x + n, 0.5 + 0.001 * f64::from(k)]
            })
            .collect()
    }

    #[test]
    fn the_pooled_centroid_lies_on_a_noisy_wall_wherever_the_query_falls() {
        // 4 cm cells; the wall 1 cm inside a row of cells, its endpoints spread ±2.5 cm, so
        // they fall into two rows of cells (the single cells' centroids lie 1-2 cm off it on
        // either side).
        let g = GridGeometry::new(100, 100, 0.04, [0.0, 0.0]);
        let wall_x = 2.01;
        let mut s = Surfels::new(g);
        s.add(&wall(wall_x, 0.025, 7));
        // Queries up to 1.5 cm either side of the wall (a pose error of that size), along it:
        // the centroid within 4 mm of the wall across it (the mean of ±2.5 cm uniform noise
        // over the 120 endpoints of a 12 cm window: σ ≈ 1.3 mm). The nearest single cell's
        // centroid (the match before) is 1-2 cm off on the query's side.
        for k in -3..=3 {
            for j in 0..5 {
                let qx = wall_x + 0.005 * f64::from(k);
                let qy = 1.0 + 0.17 * f64::from(j);
                let c = s
                    .pooled_centroid(qx, qy)
                    .expect("endpoints around the query");
                assert!(
                    (c[0] - wall_x).abs() < 0.004,
                    "query ({qx:.3}, {qy:.2}): centroid x {:.4} m, wall at {wall_x} m",
                    c[0]
                );
            }
        }
        // Nothing within a cell of the query: no centroid.
        assert!(s.pooled_centroid(wall_x + 0.2, 1.0).is_none());
    }
}
