//! Geometric degeneracy of a scan: the pose directions the scan's surfaces do not constrain
//! (one straight wall leaves the translation along it free). Taken from the scan's own surface
//! normals, not from the map's Hessian: a noisy occupancy map has gradients along a wall's face
//! (its cells are speckled by range noise), which make the Hessian report information along
//! the wall that is not there.

use nalgebra::{Matrix3, Vector3};

/// Neighbours on each side whose chord gives a point's tangent.
const SPAN: usize = 2;
/// Largest chord between those neighbours [m]: farther apart, they are not one surface.
const MAX_CHORD_M: f64 = 0.5;
/// A direction is weak when its eigenvalue of Σ JJᵀ / n (J = [n, p × n], unit normals n) is
/// below this: the scan's normals give it less than this share of their energy. For a
/// prediction that only repeats the last motion (no odometry).
pub const WEAK_SHARE: f64 = 0.02;
/// … and for a prediction from odometry (the observer's motion model). Higher, because such a
/// prediction is worth more than a handful of points: with the point-to-line match
/// ([`super::surfels`]) the pose no longer jitters where the scan constrains it well, and what
/// remained were matches that a few points constrained (shares 0.02-0.05), moving the pose
/// 2-4 cm at once (docking bench with SLAM, n = 60, seed 1, fixed / mode 1, 2026-12-22, while
/// tuning: 95 / 92 % at 0.02, 98 / 98 % at 0.05, 95 / 92 % at 0.08; the final configuration
/// 95 / 97 %). Without odometry the same 0.05
/// lets the repeated motion carry the pose off (the matching bench's basin run: ATE RMSE
/// 118 mm against 6.6 mm at 0.02).
pub const WEAK_SHARE_WITH_ODOMETRY: f64 = 0.05;

/// How a scan's surfaces constrain the pose: the eigen-directions of Σ JJᵀ / n (J = [n, p × n],
/// unit normals n, points p) in [x, y, ψ·1 m] of the world frame, with their shares of the
/// normals' energy (eigenvalues). A share below `weak_share` is a free direction; a small share
/// above it is constrained weakly (a wall seen end-on, a few points across a corridor).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ScanConstraint {
    /// Orthonormal directions in [x, y, ψ] (ψ scaled by 1 m), world frame.
    pub directions_world: [Vector3<f64>; 3],
    /// The share of each direction (its eigenvalue), ≥ 0.
    pub shares: [f64; 3],
    /// Below this share a direction was free ([`WEAK_SHARE`] or [`WEAK_SHARE_WITH_ODOMETRY`]).
    pub weak_share: f64,
}

impl ScanConstraint {
    /// The directions the scan does not constrain (share below `weak_share`).
    #[must_use]
    pub fn weak(&self) -> Vec<Vector3<f64>> {
        (0..3)
            .filter(|&k| self.shares[k] < self.weak_share)
            .map(|k| self.directions_world[k])
            .collect()
    }

    /// The covariance [m², m·rad, rad²] with which a filter should fuse the matched pose:
    /// `base` (the noise of a well-constrained match) plus, along each constrained direction
    /// whose share is below `full_share`, `base_sigma_m² · (full_share / share − 1)`: the
    /// information of a direction is proportional to its share. Free directions (share below
    /// `weak_share`) get `base` alone: there the match kept the filter's own prediction, so
    /// the innovation is zero whatever the noise, and the plain noise keeps the filter's
    /// covariance from growing along them (see `pose_source::fusion` for why).
    #[must_use]
    pub fn fusion_covariance(
        &self,
        base: Matrix3<f64>,
        base_sigma_m: f64,
        full_share: f64,
    ) -> Matrix3<f64> {
        let mut r = base;
        for k in 0..3 {
            let share = self.shares[k];
            if share < self.weak_share {
                continue;
            }
            let extra = base_sigma_m.powi(2) * (full_share / share - 1.0).max(0.0);
            let v = self.directions_world[k];
            r += v * v.transpose() * extra;
        }
        r
    }
}

/// Unit normals of body points (in scan order) from the chord between their neighbours
/// [`SPAN`] on each side, `None` where those are missing or farther apart than [`MAX_CHORD_M`]
/// (not one surface). The degeneracy analysis and the point-to-line finish
/// (`super::surfels::refine`) use the same normals.
pub(crate) fn body_normals(points_body: &[[f64; 2]]) -> Vec<Option<[f64; 2]>> {
    (0..points_body.len())
        .map(|i| {
            let a = points_body.get(i.checked_sub(SPAN)?)?;
            let b = points_body.get(i + SPAN)?;
            let (tx, ty) = (b[0] - a[0], b[1] - a[1]);
            let chord = tx.hypot(ty);
            (chord > 1e-6 && chord <= MAX_CHORD_M).then(|| [-ty / chord, tx / chord])
        })
        .collect()
}

/// The constraint of the body-frame points (in scan order, with their [`body_normals`]) at
/// heading `psi_rad`, free below `weak_share`; `None` when there are too few usable normals to
/// say.
///
/// `weights` (one per point, 0-1; missing entries count 1) say how much each point can
/// constrain (a normal counts with the least weight of the point and its chord's ends): a point that falls where the map knows no surface (a wall just come into range)
/// has nothing to be matched against, so its normal gives no information yet
/// (see `Slam::known_weights`).
pub(crate) fn constraint(
    points_body: &[[f64; 2]],
    normals_body: &[Option<[f64; 2]>],
    weights: &[f64],
    psi_rad: f64,
    weak_share: f64,
) -> Option<ScanConstraint> {
    let mut h = Matrix3::zeros();
    let mut used = 0.0;
    for i in SPAN..points_body.len().saturating_sub(SPAN) {
        // The normal comes from the chord between the neighbours: all three must be known.
        let w = [i - SPAN, i, i + SPAN]
            .iter()
            .map(|&k| weights.get(k).copied().unwrap_or(1.0))
            .fold(1.0, f64::min);
        if w.is_nan() || w <= 0.0 {
            continue;
        }
        let w = w.min(1.0);
        let (Some(&Some([nx, ny])), Some(&[px, py])) = (normals_body.get(i), points_body.get(i))
        else {
            continue;
        };
        let j = Vector3::new(nx, ny, px * ny - py * nx);
        h += j * j.transpose() * w;
        used += w;
    }
    if used < 3.0 {
        return None;
    }
    let eig = (h / used).symmetric_eigen();
    let (s, c) = psi_rad.sin_cos();
    let direction = |k: usize| {
        let v = eig.eigenvectors.column(k);
        // Body translation to world: R(ψ)·[vx, vy]; ψ is frame-independent.
        Vector3::new(c * v[0] - s * v[1], s * v[0] + c * v[1], v[2])
    };
    Some(ScanConstraint {
        directions_world: [direction(0), direction(1), direction(2)],
        shares: eig.eigenvalues.map(|v| v.max(0.0)).into(),
        weak_share,
    })
}

/// Unit directions in [x, y, ψ] (ψ scaled by 1 m, world frame at heading `psi_rad`) that the
/// body-frame points (in scan order) do not constrain; empty when every direction is
/// constrained or there are no usable normals (see [`constraint`]), free below [`WEAK_SHARE`].
pub(crate) fn weak_directions(
    points_body: &[[f64; 2]],
    normals_body: &[Option<[f64; 2]>],
    weights: &[f64],
    psi_rad: f64,
) -> Vec<Vector3<f64>> {
    constraint(points_body, normals_body, weights, psi_rad, WEAK_SHARE)
        .map_or_else(Vec::new, |c| c.weak())
}

#[cfg(test)]
mod tests {
    use super::*;

    fn weak_of(points: &[[f64; 2]], weights: &[f64], psi_rad: f64) -> Vec<Vector3<f64>> {
        weak_directions(points, &body_normals(points), weights, psi_rad)
    }

    /// Body-frame points of a straight wall 3 m ahead (x = 3 m), y from −4 m to 4 m every 5 cm,
    /// with a ±5 mm saw-tooth of range noise.
    fn wall() -> Vec<[f64; 2]> {
        (0..=160)
            .map(|k| {
                let noise = if k % 2 == 0 { 0.005 } else { -0.005 };
                [3.0 + noise, -4.0 + 0.05 * f64::from(k)]
            })
            .collect()
    }

    #[test]
    fn a_straight_wall_leaves_the_translation_along_it_free() {
        for psi in [0.0, 0.7, -2.0] {
            let weak = weak_of(&wall(), &[], psi);
            assert_eq!(weak.len(), 1, "psi {psi}: {weak:?}");
            // Along the wall: body y, i.e. world (−sin ψ, cos ψ), no rotation (to 0.05 of the
            // unit vector, sign free).
            let v = weak[0];
            let along = -psi.sin() * v[0] + psi.cos() * v[1];
            assert!(along.abs() > 0.99, "psi {psi}: {v:?}");
            assert!(v[2].abs() < 0.05, "psi {psi}: {v:?}");
        }
    }

    #[test]
    fn a_corner_constrains_everything() {
        let mut pts = wall();
        // A second wall across the first, at y = 4 m, from x = 3 m back to 0.5 m.
        pts.extend((0..=50).map(|k| [3.0 - 0.05 * f64::from(k), 4.0]));
        assert!(weak_of(&pts, &[], 0.3).is_empty());
    }

    #[test]
    fn too_few_or_scattered_points_give_no_directions() {
        assert!(weak_of(&[], &[], 0.0).is_empty());
        assert!(weak_of(&[[1.0, 0.0], [0.0, 1.0]], &[], 0.0).is_empty());
        // Points 1 m apart are not one surface: no normals.
        let far: Vec<[f64; 2]> = (0..20).map(|k| [f64::from(k), 0.0]).collect();
        assert!(weak_of(&far, &[], 0.0).is_empty());
    }
}
