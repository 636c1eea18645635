//! A planned path: NED points in metres, and its re-discretisation at a fixed spacing
//! (Ueland's Path2SetPoint).

use serde::{Deserialize, Serialize};

/// A point in the NED world frame [m].
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
pub struct PointNed {
    /// North [m].
    pub x_m: f64,
    /// East [m].
    pub y_m: f64,
}

impl PointNed {
    /// A point from north and east [m].
    #[must_use]
    pub fn new(x_m: f64, y_m: f64) -> Self {
        Self { x_m, y_m }
    }

    /// Euclidean distance [m].
    #[must_use]
    pub fn distance_m(self, other: PointNed) -> f64 {
        (self.x_m - other.x_m).hypot(self.y_m - other.y_m)
    }

    /// Whether both coordinates are finite.
    #[must_use]
    pub fn is_finite(self) -> bool {
        self.x_m.is_finite() && self.y_m.is_finite()
    }
}

/// A path from the vessel to the goal.
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
pub struct Path {
    /// The points, start first, at most `spacing` apart.
    pub points: Vec<PointNed>,
    /// Optimal search cost (metres × eq. 5.6 weight) of the grid path before shortcutting.
    pub cost: f64,
    /// Length of the polyline [m].
    pub length_m: f64,
    /// Whether the path crosses unknown cells (it will be replanned as the map fills in).
    pub through_unknown: bool,
    /// Whether unknown cells were allowed only because known water had no way to the known
    /// goal (`PlannerParams::unknown_when_unreachable`).
    pub unknown_fallback: bool,
    /// Search nodes expanded.
    pub expanded: usize,
    /// Obstacle distance the path was allowed to come down to [m]: the inflation radius, or
    /// less where its start or goal lies inside the inflation (a berth, a boat leaving one).
    pub allowed_clearance_m: f64,
}

impl Path {
    /// Index and distance [m] of the path point nearest to `p` (`None` for an empty path).
    #[must_use]
    pub fn nearest(&self, p: PointNed) -> Option<(usize, f64)> {
        self.points
            .iter()
            .enumerate()
            .map(|(i, q)| (i, q.distance_m(p)))
            .min_by(|a, b| a.1.total_cmp(&b.1))
    }

    /// Polyline length of `points` [m].
    #[must_use]
    pub fn polyline_length_m(points: &[PointNed]) -> f64 {
        points.windows(2).map(|w| w[0].distance_m(w[1])).sum()
    }
}

/// Re-discretises the polyline `input` into `out` with consecutive points exactly `spacing_m`
/// apart along the polyline (the last gap may be shorter); keeps first and last point.
/// A non-positive or non-finite spacing copies the input.
pub fn resample(input: &[PointNed], spacing_m: f64, out: &mut Vec<PointNed>) {
    out.clear();
    let Some(&first) = input.first() else { return };
    out.push(first);
    if !(spacing_m.is_finite() && spacing_m > 0.0) {
        out.extend_from_slice(&input[1..]);
        return;
    }
    // Distance along the polyline of the next output point.
    let mut next = spacing_m;
    let mut travelled = 0.0;
    for w in input.windows(2) {
        let seg = w[0].distance_m(w[1]);
        if seg <= 0.0 {
            continue;
        }
        while next < travelled + seg - 1e-9 {
            let t = (next - travelled) / seg;
            out.push(PointNed::new(
                w[0].x_m + t * (w[1].x_m - w[0].x_m),
                w[0].y_m + t * (w[1].y_m - w[0].y_m),
            ));
            next += spacing_m;
        }
        travelled += seg;
    }
    if let Some(&last) = input.last() {
        if out.last().is_none_or(|p| p.distance_m(last) > 1e-9) {
            out.push(last);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn resample_keeps_spacing_and_ends() {
        let poly = [
            PointNed::new(0.0, 0.0),
            PointNed::new(1.0, 0.0),
            PointNed::new(1.0, 0.55),
        ];
        let mut out = Vec::new();
        resample(&poly, 0.1, &mut out);
        // 1.55 m at 0.1 m: points at 0, 0.1, …, 1.5 and the end at 1.55.
        assert_eq!(out.len(), 17);
        assert_eq!(out[0], poly[0]);
        assert_eq!(*out.last().unwrap(), poly[2]);
        // Arc-length spacing: straight-line gaps ≤ 0.1 m (tolerance 1e-9 m).
        for w in out.windows(2) {
            assert!(w[0].distance_m(w[1]) <= 0.1 + 1e-9);
        }
        let total = Path::polyline_length_m(&out);
        // The corner is cut by at most one gap: length within 0.03 m of 1.55.
        assert!((total - 1.55).abs() < 0.03, "{total}");
    }
}
