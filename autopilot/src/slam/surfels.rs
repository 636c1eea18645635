//! Endpoint centroids of the map, for a sub-cell final match. A log-odds grid places a wall
//! only to within its cells (4 cm), and Gauss–Newton on it pulls endpoints towards the centres
//! of the occupied cells: on a noise-free synthetic room the match settles 2-4 cm off however
//! good its start (`tests::the_point_to_line_match_is_sub_cell_accurate`), by an amount that
//! changes as the walls in range change; each map update writes that error in and the pose
//! drifts. Each finest cell here also keeps the count and sum of the endpoints that fell in it;
//! their centroid lies on the surface to a fraction of the range noise. [`refine`] then
//! minimises point-to-line distances (Censi 2008, against the map instead of the previous
//! scan): for each scan point, the distance along its own surface normal (from its scan
//! neighbours) to the nearest centroid among the 3 × 3 cells around it.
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

    /// Of the centroids of the 3 × 3 cells around (x, y), the nearest one.
    fn nearest_centroid(&self, x: f64, y: f64) -> Option<Vector2<f64>> {
        let g = &self.geometry;
        let centre = g.cell_at_ned(x, y)?;
        let at = Vector2::new(x, y);
        let mut best: Option<(f64, Vector2<f64>)> = None;
        for dr in -1..=1 {
            for dc in -1..=1 {
                let Some(c) = g.offset(centre, dr, dc) else {
                    continue;
                };
                let Some(m) = g.index(c).and_then(|i| self.cells.get(&i)) else {
                    continue;
                };
                let [cx, cy] = g.cell_center_ned(c);
                let p = Vector2::new(cx + m.sx / m.n, cy + m.sy / m.n);
                let d2 = (p - at).norm_squared();
                if best.is_none_or(|(b, _)| d2 < b) {
                    best = Some((d2, p));
                }
            }
        }
        best.map(|(_, p)| p)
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
            let Some(centroid) = surfels.nearest_centroid(x, y) else {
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
