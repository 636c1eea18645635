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
/// below this: the scan's normals give it less than this share of their energy.
pub(crate) const WEAK_SHARE: f64 = 0.02;

/// Unit directions in [x, y, ψ] (ψ scaled by 1 m, world frame at heading `psi_rad`) that the
/// body-frame points (in scan order) do not constrain; empty when every direction is
/// constrained or there are no usable normals.
///
/// `weights` (one per point, 0-1; missing entries count 1) say how much each point can
/// constrain (a normal counts with the least weight of the point and its chord's ends): a point that falls where the map knows no surface (a wall just come into range)
/// has nothing to be matched against, so its normal gives no information yet
/// (see `Slam::known_weights`).
pub(crate) fn weak_directions(
    points_body: &[[f64; 2]],
    weights: &[f64],
    psi_rad: f64,
) -> Vec<Vector3<f64>> {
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
        let ([ax, ay], [bx, by]) = (points_body[i - SPAN], points_body[i + SPAN]);
        let (tx, ty) = (bx - ax, by - ay);
        let chord = tx.hypot(ty);
        if !(chord > 1e-6 && chord <= MAX_CHORD_M) {
            continue;
        }
        let (nx, ny) = (-ty / chord, tx / chord);
        let [px, py] = points_body[i];
        let j = Vector3::new(nx, ny, px * ny - py * nx);
        h += j * j.transpose() * w;
        used += w;
    }
    if used < 3.0 {
        return Vec::new();
    }
    let eig = (h / used).symmetric_eigen();
    let (s, c) = psi_rad.sin_cos();
    (0..3)
        .filter(|&k| eig.eigenvalues[k] < WEAK_SHARE)
        .map(|k| {
            let v = eig.eigenvectors.column(k);
            // Body translation to world: R(ψ)·[vx, vy]; ψ is frame-independent.
            Vector3::new(c * v[0] - s * v[1], s * v[0] + c * v[1], v[2])
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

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
            let weak = weak_directions(&wall(), &[], psi);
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
        assert!(weak_directions(&pts, &[], 0.3).is_empty());
    }

    #[test]
    fn too_few_or_scattered_points_give_no_directions() {
        assert!(weak_directions(&[], &[], 0.0).is_empty());
        assert!(weak_directions(&[[1.0, 0.0], [0.0, 1.0]], &[], 0.0).is_empty());
        // Points 1 m apart are not one surface: no normals.
        let far: Vec<[f64; 2]> = (0..20).map(|k| [f64::from(k), 0.0]).collect();
        assert!(weak_directions(&far, &[], 0.0).is_empty());
    }
}
