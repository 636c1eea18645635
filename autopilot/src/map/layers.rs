//! The layered occupancy map of thesis sec. 5.3.6: lidar/SLAM layer (log-odds), proximity layer
//! (sec. 5.3.2) and path layer, with per-tile revisions.

use super::raycast::{traverse, Dda};
use super::GridGeometry;
use crate::frames::PoseNed;
use crate::sensors::Scan;
use serde::{Deserialize, Serialize};

/// What the lidar layer says about a cell.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum LidarState {
    /// Not (yet) observed well enough either way.
    Unknown,
    /// Seen through: water.
    Free,
    /// A lidar return: obstacle.
    Occupied,
}

/// Parameters of the map layers (all tunable; defaults are the thesis set-up).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(default)]
pub struct MapParams {
    /// Log-odds added to a cell a lidar beam ends in.
    pub log_odds_hit: f32,
    /// Log-odds added (negative) to a cell a lidar beam passes through.
    pub log_odds_miss: f32,
    /// Lower clamp of the log-odds (keeps the map able to change its mind).
    pub log_odds_min: f32,
    /// Upper clamp of the log-odds.
    pub log_odds_max: f32,
    /// A cell is occupied when its log-odds is above this.
    pub occupied_above: f32,
    /// A cell is free when its log-odds is below this (between the two: unknown).
    pub free_below: f32,
    /// Proximity readings strictly above this mark a cell [m] (thesis 5.3.2: 0.15).
    pub proximity_min_m: f64,
    /// Proximity readings strictly below this mark a cell [m] (thesis 5.3.2: 1.0).
    pub proximity_max_m: f64,
    /// A proximity detection is cleared after this many later readings saw through it
    /// (0 = never clear, the thesis behaviour).
    pub proximity_clear_after: u8,
    /// Tile edge length in cells, for revisions and streaming.
    pub tile_cells: usize,
}

impl Default for MapParams {
    fn default() -> Self {
        Self {
            log_odds_hit: 0.85,
            log_odds_miss: -0.4,
            log_odds_min: -2.0,
            log_odds_max: 3.5,
            occupied_above: 0.5,
            free_below: -0.3,
            proximity_min_m: 0.15,
            proximity_max_m: 1.0,
            proximity_clear_after: 2,
            tile_cells: 16,
        }
    }
}

/// What went wrong building a map.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum LayerError {
    /// The geometry has no cells.
    #[error("map geometry has no cells")]
    Empty,
    /// A parameter is out of range.
    #[error("bad map parameter: {0}")]
    BadParam(&'static str),
}

/// What one scan update did.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct ScanOutcome {
    /// Beams used.
    pub beams_used: usize,
    /// Beams dropped (non-finite angle or range, or below the sensor's minimum range).
    pub beams_dropped: usize,
    /// Cells whose lidar state changed.
    pub cells_changed: usize,
    /// No-return beams taken for dropouts (both neighbours hit something well inside the
    /// range) and not used to clear.
    pub dropouts: usize,
}

/// The layered occupancy map.
#[derive(Debug, Clone)]
pub struct OccupancyMap {
    pub(super) geometry: GridGeometry,
    pub(super) params: MapParams,
    pub(super) log_odds: Vec<f32>,
    /// Proximity layer: 1 = occupied by a proximity reading.
    pub(super) proximity: Vec<u8>,
    /// See-through count of each proximity detection.
    pub(super) proximity_misses: Vec<u8>,
    pub(super) path: Vec<bool>,
    pub(super) path_cells: Vec<usize>,
    /// Per-cell stamp of the last range reading that touched it (so a cone visits each cell once).
    pub(super) stamp: Vec<u32>,
    pub(super) stamp_now: u32,
    pub(super) tiles_r: usize,
    pub(super) tiles_c: usize,
    pub(super) tile_rev: Vec<u64>,
    /// Proximity detections per tile (so a range reading skips its see-through pass over
    /// tiles that hold none: the pass could only clear detections).
    pub(super) tile_proximity: Vec<u32>,
    /// Proximity detections made so far (a cell marked again counts again).
    pub(super) proximity_marks: u64,
    pub(super) revision: u64,
}

impl OccupancyMap {
    /// An all-unknown map over `geometry`.
    ///
    /// # Errors
    /// [`LayerError`] for an empty geometry or inconsistent parameters.
    pub fn new(geometry: GridGeometry, params: MapParams) -> Result<Self, LayerError> {
        let (rows, cols) = (geometry.rows, geometry.cols);
        let n = rows * cols;
        if n == 0 {
            return Err(LayerError::Empty);
        }
        if params.tile_cells == 0 {
            return Err(LayerError::BadParam("tile_cells must be > 0"));
        }
        if !(params.free_below <= params.occupied_above
            && params.log_odds_min < params.log_odds_max
            && params.log_odds_hit > 0.0
            && params.log_odds_miss < 0.0)
        {
            return Err(LayerError::BadParam("log-odds thresholds inconsistent"));
        }
        if !(params.proximity_min_m >= 0.0 && params.proximity_min_m < params.proximity_max_m) {
            return Err(LayerError::BadParam(
                "proximity_min_m must be in [0, proximity_max_m)",
            ));
        }
        let tiles_r = rows.div_ceil(params.tile_cells);
        let tiles_c = cols.div_ceil(params.tile_cells);
        Ok(Self {
            geometry,
            params,
            log_odds: vec![0.0; n],
            proximity: vec![0; n],
            proximity_misses: vec![0; n],
            path: vec![false; n],
            path_cells: Vec::new(),
            stamp: vec![0; n],
            stamp_now: 0,
            tiles_r,
            tiles_c,
            tile_rev: vec![0; tiles_r * tiles_c],
            tile_proximity: vec![0; tiles_r * tiles_c],
            proximity_marks: 0,
            revision: 0,
        })
    }

    /// The map's geometry (the one cell ⇄ NED conversion, from `world`).
    #[must_use]
    pub fn geometry(&self) -> &GridGeometry {
        &self.geometry
    }

    /// The parameters.
    #[must_use]
    pub fn params(&self) -> &MapParams {
        &self.params
    }

    /// (rows, cols).
    #[must_use]
    pub fn size(&self) -> (usize, usize) {
        (self.geometry.rows, self.geometry.cols)
    }

    /// NED metres to continuous grid coordinates (row_f, col_f): cell (r, c) covers
    /// [r, r+1) × [c, c+1). Derived from the geometry's cell centres.
    #[must_use]
    pub fn grid_coords(&self, x_m: f64, y_m: f64) -> (f64, f64) {
        super::grid_frac(&self.geometry, x_m, y_m)
    }

    /// The cell index holding NED point (x, y), if inside.
    #[must_use]
    pub fn cell_at(&self, x_m: f64, y_m: f64) -> Option<usize> {
        self.geometry.index_at_ned(x_m, y_m)
    }

    #[inline]
    pub(super) fn state_of(&self, l: f32) -> LidarState {
        if l > self.params.occupied_above {
            LidarState::Occupied
        } else if l < self.params.free_below {
            LidarState::Free
        } else {
            LidarState::Unknown
        }
    }

    /// Lidar-layer state of cell `idx` (Unknown outside the map).
    #[must_use]
    pub fn lidar(&self, idx: usize) -> LidarState {
        self.log_odds
            .get(idx)
            .map_or(LidarState::Unknown, |&l| self.state_of(l))
    }

    /// Whether the proximity layer marks cell `idx`.
    #[must_use]
    pub fn proximity(&self, idx: usize) -> bool {
        self.proximity.get(idx).is_some_and(|&p| p != 0)
    }

    /// Whether the path layer holds cell `idx`.
    #[must_use]
    pub fn on_path(&self, idx: usize) -> bool {
        self.path.get(idx).copied().unwrap_or(false)
    }

    /// Obstacle in either occupied layer (what inflation and costs are built from).
    #[must_use]
    pub fn is_obstacle(&self, idx: usize) -> bool {
        self.proximity(idx) || self.lidar(idx) == LidarState::Occupied
    }

    /// Proximity detections made so far: increases with every cell the proximity layer marks
    /// (the replanning policy replans when it does).
    #[must_use]
    pub fn proximity_marks(&self) -> u64 {
        self.proximity_marks
    }

    /// The map-wide revision: increases by one with every update that changed something.
    #[must_use]
    pub fn revision(&self) -> u64 {
        self.revision
    }

    #[inline]
    fn tile_of(&self, idx: usize) -> usize {
        let cols = self.geometry.cols;
        (idx / cols / self.params.tile_cells) * self.tiles_c + (idx % cols) / self.params.tile_cells
    }

    #[inline]
    pub(super) fn touch_tile(&mut self, idx: usize) {
        let t = self.tile_of(idx);
        if let Some(r) = self.tile_rev.get_mut(t) {
            *r = self.revision;
        }
    }

    /// Sets or clears the proximity detection of cell `idx` (keeping the per-tile counts);
    /// returns whether it changed. The tile revision is touched on a change.
    pub(super) fn set_proximity_cell(&mut self, idx: usize, on: bool) -> bool {
        let Some(cell) = self.proximity.get_mut(idx) else {
            return false;
        };
        if (*cell != 0) == on {
            return false;
        }
        *cell = u8::from(on);
        self.proximity_marks += u64::from(on);
        let t = self.tile_of(idx);
        if let Some(n) = self.tile_proximity.get_mut(t) {
            *n = if on { *n + 1 } else { n.saturating_sub(1) };
        }
        self.touch_tile(idx);
        true
    }

    /// Whether the proximity layer holds any detection (by the per-tile counts).
    pub(super) fn any_proximity(&self) -> bool {
        self.tile_proximity.iter().any(|&n| n > 0)
    }

    /// Whether any proximity detection lies in the tiles overlapping the grid-coordinate box
    /// rows `r0..=r1`, columns `c0..=c1` (clamped to the map).
    pub(super) fn any_proximity_in(&self, (r0, r1): (f64, f64), (c0, c1): (f64, f64)) -> bool {
        let (rows, cols) = self.size();
        let ts = self.params.tile_cells;
        let clamp = |v: f64, n: usize| (v.max(0.0) as usize).min(n - 1) / ts;
        let (tr0, tr1) = (clamp(r0.floor(), rows), clamp(r1.ceil(), rows));
        let (tc0, tc1) = (clamp(c0.floor(), cols), clamp(c1.ceil(), cols));
        (tr0..=tr1).any(|tr| {
            (tc0..=tc1).any(|tc| {
                self.tile_proximity
                    .get(tr * self.tiles_c + tc)
                    .is_some_and(|&n| n > 0)
            })
        })
    }

    /// Sets a cell's lidar state directly (a known map, e.g. for tests or a prior chart).
    pub fn set_lidar(&mut self, idx: usize, state: LidarState) {
        let l = match state {
            LidarState::Unknown => 0.0,
            LidarState::Free => self.params.log_odds_min,
            LidarState::Occupied => self.params.log_odds_max,
        };
        if let Some(old) = self.log_odds.get(idx).copied() {
            if self.state_of(old) != state {
                self.begin_update();
                self.touch_tile(idx);
            }
            self.log_odds[idx] = l;
        }
    }

    /// Sets or clears a cell's proximity detection directly (tests, a known low obstacle);
    /// the same as a reading marking or clearing it.
    pub fn set_proximity(&mut self, idx: usize, on: bool) {
        if self.proximity.get(idx).is_some_and(|&p| (p != 0) != on) {
            self.begin_update();
            self.set_proximity_cell(idx, on);
        }
    }

    pub(super) fn begin_update(&mut self) {
        // One revision per update call; idempotent within it via the caller's `changed` flag.
        self.revision += 1;
    }

    /// Integrates one lidar revolution taken at `pose` (the lidar at the hull centre): the
    /// cells along each beam become more free, the end cell more occupied; beams with no return
    /// or at the sensor's maximum range only clear. Exact grid traversal, no allocation.
    ///
    /// A beam with no return whose two neighbours both hit something closer than 90 % of the
    /// maximum range is a dropout, not open water: an RPLidar reports both as distance 0, and
    /// clearing along it would cut a free ray through a quay wall. It is skipped and counted.
    pub fn update_scan(&mut self, pose: PoseNed, scan: &Scan) -> ScanOutcome {
        let mut out = ScanOutcome::default();
        let (rows, cols) = self.size();
        let start = self.grid_coords(pose.x_m, pose.y_m);
        let res = self.geometry.resolution_m;
        let rev_before = self.revision;
        self.revision += 1;
        let (hit, miss) = (self.params.log_odds_hit, self.params.log_odds_miss);
        let max_m = scan.range_max_m;
        let n = scan.beams.len();
        let near_hit = |i: usize| {
            scan.beams
                .get(i % n.max(1))
                .and_then(|b| b.range_m)
                .is_some_and(|r| r.is_finite() && r >= scan.range_min_m && r < 0.9 * max_m)
        };
        let mut walk = BeamWalk {
            log_odds: &mut self.log_odds,
            tile_rev: &mut self.tile_rev,
            rows,
            cols,
            tile_cells: self.params.tile_cells,
            tiles_c: self.tiles_c,
            rev: self.revision,
            lo: self.params.log_odds_min,
            hi: self.params.log_odds_max,
            occ: self.params.occupied_above,
            free: self.params.free_below,
            miss,
        };
        for (i, beam) in scan.beams.iter().enumerate() {
            if beam.range_m.is_none() && n >= 3 && near_hit(i + n - 1) && near_hit(i + 1) {
                out.dropouts += 1;
                continue;
            }
            let (range_m, hits) = match beam.range_m {
                Some(r) if r.is_finite() && r >= scan.range_min_m && r < max_m => (r, true),
                Some(r) if r.is_finite() && r >= max_m => (max_m, false),
                None if max_m.is_finite() && max_m > 0.0 => (max_m, false),
                _ => {
                    out.beams_dropped += 1;
                    continue;
                }
            };
            if !beam.angle_body_rad.is_finite() {
                out.beams_dropped += 1;
                continue;
            }
            out.beams_used += 1;
            let (s, c) = (pose.psi_rad + beam.angle_body_rad).sin_cos();
            // NED: north = cos, east = sin; grid row grows southwards.
            let end = (start.0 - c * range_m / res, start.1 + s * range_m / res);
            let last = if hits { hit } else { miss };
            out.cells_changed += match Dda::new(start, end) {
                Some(dda) if dda.inside(rows, cols) => beam_inside(&mut walk, dda, last),
                Some(_) => beam_general(&mut walk, start, end, last),
                None => 0,
            };
        }
        if out.cells_changed == 0 {
            self.revision = rev_before;
        }
        out
    }
}

/// What a beam update writes to, and the constants of one scan.
struct BeamWalk<'a> {
    log_odds: &'a mut [f32],
    tile_rev: &'a mut [u64],
    rows: usize,
    cols: usize,
    tile_cells: usize,
    tiles_c: usize,
    rev: u64,
    lo: f32,
    hi: f32,
    occ: f32,
    free: f32,
    miss: f32,
}

impl BeamWalk<'_> {
    /// Adds `delta` to the log-odds of cell (`r`, `c`) (in the grid), clamped; returns 1 and
    /// stamps the cell's tile when the cell's state changed, else 0.
    #[inline(always)]
    fn apply(&mut self, r: usize, c: usize, delta: f32) -> usize {
        let Some(l) = self.log_odds.get_mut(r * self.cols + c) else {
            return 0;
        };
        let before = *l;
        let after = (before + delta).clamp(self.lo, self.hi);
        *l = after;
        let (occ, free) = (self.occ, self.free);
        let class = |l: f32| u8::from(l > occ) | (u8::from(l < free) << 1);
        if class(before) == class(after) {
            return 0;
        }
        let t = (r / self.tile_cells) * self.tiles_c + c / self.tile_cells;
        if let Some(t) = self.tile_rev.get_mut(t) {
            *t = self.rev;
        }
        1
    }
}

/// One beam from a start cell inside the grid: `miss` on every cell before the end cell,
/// `last` on the end cell, stopping where the walk leaves the grid (it cannot come back).
/// The cells of [`traverse`] in one tight loop; returns the cells whose state changed.
fn beam_inside(w: &mut BeamWalk<'_>, mut dda: Dda, last: f32) -> usize {
    let (rows, cols, miss) = (w.rows, w.cols, w.miss);
    let mut changed = 0;
    for _ in 0..dda.steps {
        changed += w.apply(dda.r as usize, dda.c as usize, miss);
        dda.advance();
        if !dda.inside(rows, cols) {
            return changed;
        }
    }
    changed + w.apply(dda.r as usize, dda.c as usize, last)
}

/// One beam from anywhere (the start outside the grid): the general walk.
fn beam_general(w: &mut BeamWalk<'_>, start: (f64, f64), end: (f64, f64), last: f32) -> usize {
    let (rows, cols, miss) = (w.rows, w.cols, w.miss);
    let mut changed = 0;
    traverse(rows, cols, start, end, |r, c, is_last| {
        changed += w.apply(r, c, if is_last { last } else { miss });
        true
    });
    changed
}
