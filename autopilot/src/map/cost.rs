//! Inflation and the cost map (thesis sec. 5.3.3-5.3.4, appendix A.2): the exact Euclidean
//! distance to the nearest obstacle of either occupied layer, cells nearer than the inflation
//! radius not traversable, the weight w(s) = 1 + 5/(0.1 + d_obj) (eq. 5.6, metres), and the
//! heading cost of appendix A.2.

use super::edt::{DistanceTransform, FAR};
use super::keep_out::ProximityKeepOut;
use super::layers::OccupancyMap;
use super::GridGeometry;
use crate::frames::{wrap_pi, PoseNed};
use serde::{Deserialize, Serialize};

/// Hull radius of CS Saucer [m] (thesis Table 3.1 / sec. 2.1).
pub const HULL_RADIUS_M: f64 = 0.274;

/// Cost-map parameters.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(default)]
pub struct CostParams {
    /// Cells whose centre is nearer than this to an obstacle centre are not traversable [m].
    pub inflation_radius_m: f64,
    /// Numerator of eq. 5.6 (5 in the thesis).
    pub weight_gain: f64,
    /// Offset of eq. 5.6 [m] (0.1 in the thesis).
    pub weight_offset_m: f64,
    /// An ultrasonic detection counts this much nearer than its cell centre [m] (0: off): the
    /// echo's arc, the cones' blind gaps and a low obstacle's unseen ends (`map::keep_out`).
    pub proximity_margin_m: f64,
}

impl Default for CostParams {
    fn default() -> Self {
        Self {
            // Hull radius plus a 5 cm margin.
            inflation_radius_m: HULL_RADIUS_M + 0.05,
            weight_gain: 5.0,
            weight_offset_m: 0.1,
            // The SITL low wall's closest pass grows from 6 cm to 17 cm with it; 0.1 m and
            // more cost a mode-2 harbour berth in the docking bench (the way in between a
            // moored hull and the pier closes), 0.08 m leaves the bench unchanged (2026-12-22).
            proximity_margin_m: 0.08,
        }
    }
}

/// What the cost map says about a cell.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum CellClass {
    /// An obstacle (lidar occupied or proximity detection).
    Obstacle,
    /// Nearer to an obstacle than the inflation radius.
    Inflated,
    /// Never observed (traversable only by planners that allow it).
    Unknown,
    /// Known free water outside the inflation.
    Free,
}

/// The planning view of an [`OccupancyMap`]: distances, weights and classes per cell.
#[derive(Debug, Clone)]
pub struct CostMap {
    geometry: GridGeometry,
    params: CostParams,
    edt: DistanceTransform,
    /// The wider keep-out around ultrasonic detections (`map::keep_out`).
    keep_out: ProximityKeepOut,
    dist_m: Vec<f64>,
    weight: Vec<f64>,
    class: Vec<CellClass>,
    min_weight: f64,
    revision: u64,
    /// Obstacle mask the distance transform was last computed from (valid when `edt_valid`),
    /// and the mask of the map being built.
    edt_from: Vec<bool>,
    edt_valid: bool,
    mask: Vec<bool>,
    /// Squared distance [cells²] each cell's `dist_m` and `weight` were computed from (NaN:
    /// none yet), so a rebuild recomputes them only where the distance changed.
    weighed_d2: Vec<f64>,
    /// Unique stamp of the last rebuild (process-wide), for caches keyed on the contents.
    build: u64,
}

/// Source of [`CostMap::build_stamp`] values.
static BUILDS: std::sync::atomic::AtomicU64 = std::sync::atomic::AtomicU64::new(1);

impl CostMap {
    /// Buffers for maps of `geometry`; call [`CostMap::rebuild`] to fill them.
    #[must_use]
    pub fn new(geometry: GridGeometry, params: CostParams) -> Self {
        let n = geometry.rows * geometry.cols;
        Self {
            geometry,
            params,
            edt: DistanceTransform::new(geometry.rows, geometry.cols),
            keep_out: ProximityKeepOut::new(geometry.rows, geometry.cols),
            dist_m: vec![f64::INFINITY; n],
            weight: vec![1.0; n],
            class: vec![CellClass::Unknown; n],
            min_weight: 1.0,
            revision: 0,
            edt_from: vec![false; n],
            edt_valid: false,
            mask: vec![false; n],
            weighed_d2: vec![f64::NAN; n],
            build: 0,
        }
    }

    /// A cost map built from `map` now.
    #[must_use]
    pub fn from_map(map: &OccupancyMap, params: CostParams) -> Self {
        let mut c = Self::new(*map.geometry(), params);
        c.rebuild(map);
        c
    }

    /// Recomputes distances, inflation and weights from `map` (same geometry as at
    /// construction; a map of another size is ignored and leaves the cost map unchanged).
    /// Linear in the number of cells; no allocation after the first call. The distance
    /// transform is skipped when the obstacles are exactly those of the last one (only free
    /// and unknown water changed, the common case while exploring), and a cell's distance and
    /// weight are recomputed only where its distance changed (new obstacles move few).
    ///
    /// The same as [`CostMap::rebuild_inflation`] followed by [`CostMap::rebuild_weights`].
    pub fn rebuild(&mut self, map: &OccupancyMap) {
        if map.size() != self.size() {
            return;
        }
        self.rebuild_inflation(map);
        self.rebuild_weights();
    }

    /// The first half of [`CostMap::rebuild`]: the obstacles of `map`, their distance
    /// transform (skipped when they did not change) and every cell's class (obstacle, inside
    /// the inflation radius from the squared distance, unknown, free; no square root). The
    /// distances in metres, the weights, [`CostMap::min_weight`] and the build stamp stay those
    /// of the previous build until [`CostMap::rebuild_weights`] (benchmarks time the halves
    /// apart). A map of another size is ignored.
    pub fn rebuild_inflation(&mut self, map: &OccupancyMap) {
        if map.size() != self.size() {
            return;
        }
        self.geometry = *map.geometry();
        let (prox, log_odds) = (&map.proximity, &map.log_odds);
        let (occ, free) = (map.params.occupied_above, map.params.free_below);
        for ((m, &p), &l) in self.mask.iter_mut().zip(prox).zip(log_odds) {
            *m = p != 0 || l > occ;
        }
        if !(self.edt_valid && self.edt_from == self.mask) {
            let mask = &self.mask;
            self.edt.compute(|i| mask[i]);
            self.edt_from.copy_from_slice(mask);
            self.edt_valid = true;
        }
        let margin_cells = self.params.proximity_margin_m / self.geometry.resolution_m;
        self.keep_out
            .update(map, self.edt.squared_cells(), margin_cells);
        let r2 = self.inflation_r2();
        let d2s = self.keep_out.select(self.edt.squared_cells());
        let cells = d2s.iter().zip(&self.mask).zip(log_odds);
        for (((&d2, &obstacle), &l), class) in cells.zip(&mut self.class) {
            *class = if obstacle {
                CellClass::Obstacle
            } else if d2 < r2 {
                CellClass::Inflated
            } else if !(l > occ || l < free) {
                CellClass::Unknown
            } else {
                CellClass::Free
            };
        }
        self.revision = map.revision();
    }

    /// The second half of [`CostMap::rebuild`]: distances [m] and eq. 5.6 weights from the
    /// last distance transform (recomputed only where the squared distance changed since they
    /// were last computed), the smallest weight outside the inflation and a new build stamp.
    pub fn rebuild_weights(&mut self) {
        let res = self.geometry.resolution_m;
        let r2 = self.inflation_r2();
        let (gain, off) = (self.params.weight_gain, self.params.weight_offset_m);
        let mut min_w = f64::INFINITY;
        let cells = self
            .keep_out
            .select(self.edt.squared_cells())
            .iter()
            .zip(&mut self.weighed_d2)
            .zip(self.dist_m.iter_mut().zip(&mut self.weight));
        for ((&d2, weighed), (dist, weight)) in cells {
            // NaN never equals: the first rebuild computes every cell.
            if d2 != *weighed {
                *weighed = d2;
                *dist = if d2 >= FAR * 0.5 {
                    f64::INFINITY
                } else {
                    d2.sqrt() * res
                };
                *weight = 1.0 + gain / (off + *dist);
            }
            let w = *weight;
            if d2 >= r2 && w < min_w {
                min_w = w;
            }
        }
        self.min_weight = if min_w.is_finite() { min_w } else { 1.0 };
        self.build = BUILDS.fetch_add(1, std::sync::atomic::Ordering::Relaxed);
    }

    /// Squared inflation radius [cells²]: blocked when d² < this. The epsilon keeps a centre
    /// exactly on the radius traversable despite rounding in r/res.
    fn inflation_r2(&self) -> f64 {
        let r_cells = self.params.inflation_radius_m / self.geometry.resolution_m;
        r_cells * r_cells - 1e-9
    }

    /// Makes the next [`CostMap::rebuild`] recompute the distance transform whatever the
    /// obstacles (benchmarks of the full rebuild).
    pub fn invalidate(&mut self) {
        self.edt_valid = false;
        self.keep_out.invalidate();
        self.weighed_d2.fill(f64::NAN);
    }

    /// A stamp unique to the last rebuild in this process (0 before the first): equal stamps
    /// mean equal contents (a clone keeps its stamp until rebuilt).
    #[must_use]
    pub fn build_stamp(&self) -> u64 {
        self.build
    }

    /// Geometry shared with the occupancy map.
    #[must_use]
    pub fn geometry(&self) -> &GridGeometry {
        &self.geometry
    }

    /// Parameters.
    #[must_use]
    pub fn params(&self) -> &CostParams {
        &self.params
    }

    /// Map revision this cost map was built from.
    #[must_use]
    pub fn revision(&self) -> u64 {
        self.revision
    }

    /// (rows, cols).
    #[must_use]
    pub fn size(&self) -> (usize, usize) {
        (self.geometry.rows, self.geometry.cols)
    }

    /// Distance from cell centre to the nearest obstacle cell centre [m] (∞ if none), an
    /// ultrasonic detection counted [`CostParams::proximity_margin_m`] nearer.
    #[must_use]
    pub fn distance_m(&self, idx: usize) -> f64 {
        self.dist_m.get(idx).copied().unwrap_or(0.0)
    }

    /// Eq. 5.6 weight of cell `idx` (whatever its class).
    #[must_use]
    pub fn weight(&self, idx: usize) -> f64 {
        self.weight.get(idx).copied().unwrap_or(f64::INFINITY)
    }

    /// Class of cell `idx` (Obstacle outside the map).
    #[must_use]
    pub fn class(&self, idx: usize) -> CellClass {
        self.class.get(idx).copied().unwrap_or(CellClass::Obstacle)
    }

    /// The per-cell layers (weights, classes, distances [m]), row-major, for bulk reads.
    pub(crate) fn layers(&self) -> (&[f64], &[CellClass], &[f64]) {
        (&self.weight, &self.class, &self.dist_m)
    }

    /// Smallest weight of any cell outside the inflation (the heuristic's scale).
    #[must_use]
    pub fn min_weight(&self) -> f64 {
        self.min_weight
    }

    /// NED metres to continuous grid coordinates (see [`OccupancyMap::grid_coords`]).
    #[must_use]
    pub fn grid_coords(&self, x_m: f64, y_m: f64) -> (f64, f64) {
        super::grid_frac(&self.geometry, x_m, y_m)
    }

    /// The cell holding NED point (x, y), if inside.
    #[must_use]
    pub fn cell_at(&self, x_m: f64, y_m: f64) -> Option<usize> {
        self.geometry.index_at_ned(x_m, y_m)
    }

    /// NED centre of cell `idx`.
    #[must_use]
    pub fn centre(&self, idx: usize) -> (f64, f64) {
        let cols = self.geometry.cols.max(1);
        let [x, y] = self
            .geometry
            .cell_center_ned(crate::world::Cell::new(idx / cols, idx % cols));
        (x, y)
    }
}

/// The heading cost of thesis appendix A.2: cells whose bearing from the vessel lies outside a
/// forward sector cost extra, growing with the angle off the bow (most behind).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(default)]
pub struct HeadingCost {
    /// Half-width of the free forward sector [rad] (thesis: 60°).
    pub sector_half_rad: f64,
    /// Extra weight per radian off the bow outside the sector (A.2: 2·|angle|).
    pub gain_per_rad: f64,
    /// Only cells within this distance of the vessel are penalised [m] (A.2: 6.5, lidar range).
    pub range_m: f64,
}

impl Default for HeadingCost {
    fn default() -> Self {
        Self {
            sector_half_rad: 60f64.to_radians(),
            gain_per_rad: 2.0,
            range_m: 6.5,
        }
    }
}

impl HeadingCost {
    /// Extra weight of a cell at NED offset (dx, dy) [m] from a vessel heading `psi_rad`.
    #[must_use]
    pub fn extra(&self, psi_rad: f64, dx_m: f64, dy_m: f64) -> f64 {
        let r2 = dx_m * dx_m + dy_m * dy_m;
        if r2 == 0.0 || r2 > self.range_m * self.range_m {
            return 0.0;
        }
        let off = wrap_pi(dy_m.atan2(dx_m) - psi_rad).abs();
        if off <= self.sector_half_rad {
            0.0
        } else {
            self.gain_per_rad * off
        }
    }

    /// Extra weight of cell `idx` of `cost` for a vessel at `pose`.
    #[must_use]
    pub fn extra_at(&self, cost: &CostMap, pose: PoseNed, idx: usize) -> f64 {
        let (x, y) = cost.centre(idx);
        self.extra(pose.psi_rad, x - pose.x_m, y - pose.y_m)
    }
}
