//! What a run measures as it goes: clearance, path length, contacts, dock errors, the water
//! reachable from the start (for the explored fraction), control-cycle CPU time.

use autopilot::frames::{wrap_pi, PoseNed};
use autopilot::world::{Cell, Terrain, TerrainGrid};

/// How far around the hull the clearance is searched [m]; farther obstacles count as this far.
pub const CLEARANCE_SEARCH_M: f64 = 2.0;

/// Running measurements.
#[derive(Debug, Clone, Default)]
pub struct Metrics {
    /// Smallest hull clearance seen [m] (capped at the search radius).
    pub min_clearance_m: f64,
    /// Distance travelled by the hull centre [m].
    pub path_length_m: f64,
    /// Last pose, for the path length.
    last: Option<PoseNed>,
    /// Measured control-cycle CPU time per cycle [µs].
    pub cycle_cpu_us: Vec<f64>,
}

impl Metrics {
    /// Fresh metrics.
    #[must_use]
    pub fn new() -> Self {
        Self {
            min_clearance_m: CLEARANCE_SEARCH_M,
            ..Self::default()
        }
    }

    /// Adds the true pose after a physics step.
    pub fn add_pose(&mut self, pose: PoseNed) {
        if let Some(p) = self.last {
            self.path_length_m += p.distance_m(pose);
        }
        self.last = Some(pose);
    }

    /// Adds a clearance sample [m] (distance from the hull surface to the nearest obstacle).
    pub fn add_clearance(&mut self, clearance_m: f64) {
        if clearance_m.is_finite() {
            self.min_clearance_m = self.min_clearance_m.min(clearance_m);
        }
    }
}

/// Position error [m] and wrapped heading error [deg] of `pose` against `berth`.
#[must_use]
pub fn dock_errors(pose: PoseNed, berth: PoseNed) -> (f64, f64) {
    (
        pose.distance_m(berth),
        wrap_pi(pose.psi_rad - berth.psi_rad).abs().to_degrees(),
    )
}

/// Cells of open water 4-connected to the start cell through open water: the water the boat
/// could in principle map. Returns a mask over the grid's cells.
#[must_use]
pub fn reachable_water(grid: &TerrainGrid, start: PoseNed) -> Vec<bool> {
    let g = grid.geometry();
    let mut mask = vec![false; g.len()];
    let Some(c0) = g.cell_at_ned(start.x_m, start.y_m) else {
        return mask;
    };
    let mut stack = vec![c0];
    while let Some(c) = stack.pop() {
        let Some(i) = g.index(c) else { continue };
        if mask[i] || grid.get(c) != Some(Terrain::Free) {
            continue;
        }
        mask[i] = true;
        for (dr, dc) in [(-1, 0), (1, 0), (0, -1), (0, 1)] {
            if let Some(n) = g.offset(c, dr, dc) {
                stack.push(n);
            }
        }
    }
    mask
}

/// Share of the `reachable` cells for which `known(cell)` is true, 0..1 (0 when none).
#[must_use]
pub fn explored_fraction(
    grid: &TerrainGrid,
    reachable: &[bool],
    known: impl Fn(Cell) -> bool,
) -> f64 {
    let g = grid.geometry();
    let (mut n, mut k) = (0usize, 0usize);
    for (i, r) in reachable.iter().enumerate() {
        if !r {
            continue;
        }
        n += 1;
        if g.cell_of_index(i).is_some_and(&known) {
            k += 1;
        }
    }
    if n == 0 {
        0.0
    } else {
        k as f64 / n as f64
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn reachable_water_stops_at_walls() {
        // Row 0 is north. A wall column splits the map; the start is in the west half.
        let g = TerrainGrid::from_text("..#..\n..#..\n..#..\n", 1.0, [0.0, 0.0]).unwrap();
        let start = PoseNed::new(1.5, 0.5, 0.0);
        let m = reachable_water(&g, start);
        assert_eq!(
            m.iter().filter(|b| **b).count(),
            6,
            "two columns of three cells"
        );
        let f = explored_fraction(&g, &m, |c| c.col == 0);
        assert!((f - 0.5).abs() < 1e-12);
    }

    #[test]
    fn dock_errors_wrap_heading() {
        let (d, h) = dock_errors(PoseNed::new(1.0, 1.0, 3.1), PoseNed::new(1.03, 1.04, -3.1));
        // 5 cm and 2π − 6.2 rad ≈ 4.8° within 1e-9.
        assert!((d - 0.05).abs() < 1e-9);
        assert!((h - (std::f64::consts::TAU - 6.2).to_degrees()).abs() < 1e-9);
    }
}
