//! The wider keep-out around ultrasonic detections. An echo places its obstacle only somewhere
//! on a ±15° arc, the four cones leave 60° gaps between them, and a low obstacle the lidar
//! cannot see reaches past the cells its readings marked (the end of a wall passed at an angle
//! is seen last, or never: thesis sec. 6.2). So a proximity detection counts as
//! [`super::CostParams::proximity_margin_m`] nearer than its cell centre: the cost map's
//! distance is `d = min(d_all, max(0, d_proximity − margin))`. That one rule widens the
//! inflation and lowers the eq. 5.6 weights around detections alike, and
//! `plan::still_clear` applies it too, so a path planned before a detection is replanned by
//! the same measure it is planned with.
//!
//! A detection with a lidar-occupied cell within [`LIDAR_EXPLAINS_M`] is the lidar's obstacle
//! seen again (a quay face, a moored hull's end): the lidar already gives that obstacle's
//! extent, so it gets no margin. Berths lie beside such faces, and a margin there would only
//! narrow the way in (and, through the planner's rule for a start inside the inflation, let
//! paths elsewhere come closer to walls).
//!
//! With no detection in the map (the usual case, and every lidar-only benchmark) nothing is
//! computed: [`ProximityKeepOut::update`] returns `false` and the cost map reads the plain
//! distance transform.

use super::edt::{DistanceTransform, FAR};
use super::layers::{LidarState, OccupancyMap};

/// A detection this near a lidar-occupied cell (centre to centre) is that obstacle's [m].
pub const LIDAR_EXPLAINS_M: f64 = 0.1;

impl OccupancyMap {
    /// Whether cell `idx` holds an ultrasonic detection no lidar-occupied cell within
    /// [`LIDAR_EXPLAINS_M`] explains: the detections the proximity margin applies to.
    #[must_use]
    pub fn unexplained_detection(&self, idx: usize) -> bool {
        if !self.proximity(idx) {
            return false;
        }
        let (rows, cols) = self.size();
        let reach_cells = LIDAR_EXPLAINS_M / self.geometry().resolution_m;
        let reach = (reach_cells + 1e-9).floor() as isize;
        let r2 = reach_cells * reach_cells + 1e-9;
        let (r, c) = ((idx / cols) as isize, (idx % cols) as isize);
        for dr in -reach..=reach {
            for dc in -reach..=reach {
                let (nr, nc) = (r + dr, c + dc);
                if ((dr * dr + dc * dc) as f64) > r2
                    || nr < 0
                    || nc < 0
                    || nr >= rows as isize
                    || nc >= cols as isize
                {
                    continue;
                }
                if self.lidar(nr as usize * cols + nc as usize) == LidarState::Occupied {
                    return false;
                }
            }
        }
        true
    }
}

/// Distance transform of the proximity layer alone and the merged squared distances.
#[derive(Debug, Clone)]
pub(crate) struct ProximityKeepOut {
    edt: DistanceTransform,
    /// Detections of the map being built, and those the transform was computed from.
    mask: Vec<bool>,
    edt_from: Vec<bool>,
    edt_valid: bool,
    /// Whether the last update found a detection (and a positive margin).
    active: bool,
    /// `min(d_all, max(0, d_proximity − margin))²` per cell [cells²] when active.
    merged_d2: Vec<f64>,
}

impl ProximityKeepOut {
    /// Buffers for a `rows × cols` grid.
    pub(crate) fn new(rows: usize, cols: usize) -> Self {
        let n = rows * cols;
        Self {
            edt: DistanceTransform::new(rows, cols),
            mask: vec![false; n],
            edt_from: vec![false; n],
            edt_valid: false,
            active: false,
            merged_d2: vec![FAR; n],
        }
    }

    /// Recomputes from `map`'s unexplained detections
    /// ([`OccupancyMap::unexplained_detection`]) and the squared distances to every obstacle
    /// `all_d2` [cells²], one per cell; the margin in cells. Returns whether the merged
    /// distances apply (such a detection exists and the margin is positive); when not, the
    /// caller keeps `all_d2`. Nothing is computed without detections, and the proximity
    /// transform only when the unexplained ones changed.
    pub(crate) fn update(&mut self, map: &OccupancyMap, all_d2: &[f64], margin_cells: f64) -> bool {
        self.active = false;
        if !(map.any_proximity() && margin_cells > 0.0 && all_d2.len() == self.merged_d2.len()) {
            return false;
        }
        let mut any = false;
        for (i, m) in self.mask.iter_mut().enumerate() {
            *m = map.unexplained_detection(i);
            any |= *m;
        }
        if !any {
            return false;
        }
        self.active = true;
        if !(self.edt_valid && self.edt_from == self.mask) {
            let mask = &self.mask;
            self.edt.compute(|i| mask[i]);
            self.edt_from.copy_from_slice(mask);
            self.edt_valid = true;
        }
        let cells = all_d2.iter().zip(self.edt.squared_cells());
        for (out, (&all, &prox)) in self.merged_d2.iter_mut().zip(cells) {
            let nearer = (prox.sqrt() - margin_cells).max(0.0);
            *out = all.min(nearer * nearer);
        }
        true
    }

    /// The squared distances [cells²] to plan by: the merge of the last
    /// [`ProximityKeepOut::update`] when it applied, else `plain` (no copy).
    pub(crate) fn select<'a>(&'a self, plain: &'a [f64]) -> &'a [f64] {
        if self.active {
            &self.merged_d2
        } else {
            plain
        }
    }

    /// Forget the cached transform (the next active update recomputes it).
    pub(crate) fn invalidate(&mut self) {
        self.edt_valid = false;
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    use crate::map::{GridGeometry, MapParams};

    /// A 1 × 12 row of free water, 0.05 m cells.
    fn row() -> OccupancyMap {
        let g = GridGeometry::new(1, 12, 0.05, [0.0, 0.0]);
        let mut m = OccupancyMap::new(g, MapParams::default()).unwrap();
        for i in 0..12 {
            m.set_lidar(i, LidarState::Free);
        }
        m
    }

    fn all_d2(m: &OccupancyMap) -> Vec<f64> {
        let mut edt = DistanceTransform::new(1, 12);
        edt.compute(|i| m.is_obstacle(i));
        edt.squared_cells().to_vec()
    }

    #[test]
    fn a_detection_counts_the_margin_nearer_and_lidar_obstacles_do_not() {
        // A lidar obstacle at column 0, a detection at column 11.
        let mut m = row();
        m.set_lidar(0, LidarState::Occupied);
        let mut k = ProximityKeepOut::new(1, 12);
        assert!(
            !k.update(&m, &all_d2(&m), 2.0),
            "no detection, nothing merged"
        );
        m.set_proximity(11, true);
        let plain = all_d2(&m);
        assert!(k.update(&m, &plain, 2.0));
        let d: Vec<f64> = k.select(&plain).iter().map(|d2| d2.sqrt()).collect();
        // Column 3: 3 cells from the lidar obstacle, 8 from the detection (8 − 2 = 6): 3.
        // Column 6: 6 from the lidar, 5 − 2 = 3 from the detection: 3. Column 9: 0.
        for (c, want) in [
            (0, 0.0),
            (1, 1.0),
            (3, 3.0),
            (6, 3.0),
            (7, 2.0),
            (9, 0.0),
            (11, 0.0),
        ] {
            assert!(
                (d[c] - want).abs() < 1e-12,
                "column {c}: {} cells, want {want}",
                d[c]
            );
        }
        assert!(!k.update(&m, &plain, 0.0), "a zero margin is off");
        assert_eq!(k.select(&plain), &plain[..], "off: the plain distances");
    }

    #[test]
    fn a_detection_beside_a_lidar_obstacle_gets_no_margin() {
        let mut m = row();
        m.set_proximity(5, true);
        assert!(m.unexplained_detection(5));
        // 0.1 m away (2 cells): the lidar's obstacle seen again.
        m.set_lidar(7, LidarState::Occupied);
        assert!(!m.unexplained_detection(5));
        let plain = all_d2(&m);
        let mut k = ProximityKeepOut::new(1, 12);
        assert!(!k.update(&m, &plain, 3.0), "explained: no margin");
        // 0.15 m away: not explained.
        m.set_lidar(7, LidarState::Free);
        m.set_lidar(8, LidarState::Occupied);
        assert!(m.unexplained_detection(5));
        assert!(!m.unexplained_detection(4), "no detection there");
    }
}
