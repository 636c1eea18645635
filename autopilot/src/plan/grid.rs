//! The grid planner over a [`CostMap`] (thesis sec. 5.3.5): optimal 8-connected A* on the
//! eq. 5.6 weights (plus the optional heading cost of appendix A.2), then line-of-sight
//! shortcutting with a clearance check and re-discretisation at a fixed spacing.

use super::astar::{CellWeight, GridAstar, SearchError};
use super::path::{resample, Path, PointNed};
use crate::frames::PoseNed;
use crate::map::raycast::traverse;
use crate::map::{CellClass, CostMap, HeadingCost};
use serde::{Deserialize, Serialize};

/// Grid-planner parameters.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(default)]
pub struct PlannerParams {
    /// Weight multiplier of unknown cells, used only when the goal lies in unknown water
    /// (a take-off target, thesis 5.4, or an unmapped mission item), or when known water
    /// has no way to a known goal and `unknown_when_unreachable` is on. ≥ 1.
    pub unknown_penalty: f64,
    /// A known goal that known water does not reach is planned to through unknown water (a
    /// berth seen past a moored hull, its way in not seen yet); the path says so
    /// ([`Path::unknown_fallback`]) and is replanned as the map fills in.
    pub unknown_when_unreachable: bool,
    /// Line-of-sight shortcutting of the grid path.
    pub shortcut: bool,
    /// Minimum obstacle distance along a shortcut [m].
    pub shortcut_clearance_m: f64,
    /// Spacing of the output points [m] (Path2SetPoint).
    pub spacing_m: f64,
    /// Heading cost (appendix A.2) around the start pose; `None` = off.
    pub heading_cost: Option<HeadingCost>,
}

impl Default for PlannerParams {
    fn default() -> Self {
        Self {
            unknown_penalty: 3.0,
            unknown_when_unreachable: true,
            shortcut: true,
            shortcut_clearance_m: 0.45,
            spacing_m: 0.1,
            heading_cost: None,
        }
    }
}

/// Why planning failed.
#[derive(Debug, Clone, Copy, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum PlanError {
    /// A coordinate was NaN or infinite.
    #[error("non-finite start or goal coordinate")]
    NonFinite,
    /// The start lies outside the map.
    #[error("start ({0:.2}, {1:.2}) m is outside the map")]
    StartOutside(f64, f64),
    /// The goal lies outside the map.
    #[error("goal ({0:.2}, {1:.2}) m is outside the map")]
    GoalOutside(f64, f64),
    /// The start cell is an obstacle.
    #[error("start ({0:.2}, {1:.2}) m is in an obstacle")]
    StartInObstacle(f64, f64),
    /// The goal cell is an obstacle.
    #[error("goal ({0:.2}, {1:.2}) m is in an obstacle")]
    GoalInObstacle(f64, f64),
    /// No traversable connection.
    #[error("goal unreachable from start")]
    Unreachable,
}

/// The cost model one query runs on (shared with the heading-aware planner).
/// Start and goal cells of a query, checked (inside the map, not in an obstacle), and the
/// obstacle distance the search may come down to: the inflation radius, or less where the
/// start or goal itself lies inside the inflation (a berth, a boat leaving one).
///
/// # Errors
/// [`PlanError`] naming which end is outside the map or in an obstacle.
pub(crate) fn endpoints(
    cost: &CostMap,
    (from_x, from_y): (f64, f64),
    (to_x, to_y): (f64, f64),
) -> Result<(usize, usize, f64), PlanError> {
    let s = cost
        .cell_at(from_x, from_y)
        .ok_or(PlanError::StartOutside(from_x, from_y))?;
    let g = cost
        .cell_at(to_x, to_y)
        .ok_or(PlanError::GoalOutside(to_x, to_y))?;
    if cost.class(s) == CellClass::Obstacle {
        return Err(PlanError::StartInObstacle(from_x, from_y));
    }
    if cost.class(g) == CellClass::Obstacle {
        return Err(PlanError::GoalInObstacle(to_x, to_y));
    }
    let mut d_allow = cost.params().inflation_radius_m;
    for cell in [s, g] {
        if cost.class(cell) == CellClass::Inflated {
            d_allow = d_allow.min(cost.distance_m(cell));
        }
    }
    Ok((s, g, d_allow))
}

pub(crate) struct Weights<'a> {
    pub(crate) cost: &'a CostMap,
    /// Inflated cells at least this far from obstacles are allowed (start/goal inside the
    /// inflation may leave/enter it without getting closer to obstacles than they are).
    pub(crate) d_allow_m: f64,
    pub(crate) unknown: Option<f64>,
    pub(crate) heading: Option<(HeadingCost, PoseNed)>,
}

impl CellWeight for Weights<'_> {
    #[inline]
    fn weight(&self, idx: usize) -> f64 {
        let w = self.cost.weight(idx);
        let w = match self.cost.class(idx) {
            CellClass::Free => w,
            CellClass::Unknown => match self.unknown {
                Some(p) => w * p,
                None => return f64::INFINITY,
            },
            CellClass::Inflated if self.cost.distance_m(idx) >= self.d_allow_m => w,
            _ => return f64::INFINITY,
        };
        match &self.heading {
            Some((h, pose)) => w + h.extra_at(self.cost, *pose, idx),
            None => w,
        }
    }
    fn min_weight(&self) -> f64 {
        // Inflated cells allowed near start/goal weigh more than every free cell, unknown
        // cells are multiplied by a penalty ≥ 1 and the heading cost only adds: the free
        // minimum stays a lower bound.
        self.cost.min_weight()
    }
    fn weights_into(&self, first: usize, out: &mut [f64]) {
        let range = first..first + out.len();
        let (w, class, dist) = self.cost.layers();
        let (Some(w), Some(class), Some(dist)) = (
            w.get(range.clone()),
            class.get(range.clone()),
            dist.get(range),
        ) else {
            for (i, o) in out.iter_mut().enumerate() {
                *o = self.weight(first + i);
            }
            return;
        };
        for (((o, &w), &class), &d) in out.iter_mut().zip(w).zip(class).zip(dist) {
            *o = match class {
                CellClass::Free => w,
                CellClass::Unknown => self.unknown.map_or(f64::INFINITY, |p| w * p),
                CellClass::Inflated if d >= self.d_allow_m => w,
                _ => f64::INFINITY,
            };
        }
        if let Some((h, pose)) = &self.heading {
            for (i, o) in out.iter_mut().enumerate() {
                if o.is_finite() {
                    *o += h.extra_at(self.cost, *pose, first + i);
                }
            }
        }
    }
}

/// The grid planner with its reusable search buffers.
#[derive(Debug, Clone, Default)]
pub struct Planner {
    params: PlannerParams,
    astar: GridAstar,
    raw: Vec<PointNed>,
    short: Vec<PointNed>,
}

impl Planner {
    /// A planner with `params` (buffers grow on the first query).
    #[must_use]
    pub fn new(params: PlannerParams) -> Self {
        Self {
            params: PlannerParams {
                unknown_penalty: params.unknown_penalty.max(1.0),
                ..params
            },
            ..Self::default()
        }
    }

    /// The parameters.
    #[must_use]
    pub fn params(&self) -> &PlannerParams {
        &self.params
    }

    /// Plans from the vessel pose `from` to `to` over `cost`.
    ///
    /// # Errors
    /// [`PlanError`] naming the cause: non-finite input, start or goal outside the map or in an
    /// obstacle, or no connection.
    pub fn plan(&mut self, cost: &CostMap, from: PoseNed, to: PointNed) -> Result<Path, PlanError> {
        if !(from.x_m.is_finite() && from.y_m.is_finite() && to.is_finite()) {
            return Err(PlanError::NonFinite);
        }
        let ends = endpoints(cost, (from.x_m, from.y_m), (to.x_m, to.y_m))?;
        let goal_unknown = cost.class(ends.1) == CellClass::Unknown;
        match self.plan_with(cost, from, to, ends, goal_unknown) {
            Err(PlanError::Unreachable)
                if !goal_unknown && self.params.unknown_when_unreachable =>
            {
                let mut path = self.plan_with(cost, from, to, ends, true)?;
                path.unknown_fallback = true;
                Ok(path)
            }
            other => other,
        }
    }

    /// [`Planner::plan`] between the checked `endpoints` (start and goal cells, allowed
    /// clearance) with unknown cells allowed or not.
    fn plan_with(
        &mut self,
        cost: &CostMap,
        from: PoseNed,
        to: PointNed,
        (s, g, d_allow): (usize, usize, f64),
        through_unknown: bool,
    ) -> Result<Path, PlanError> {
        let weights = Weights {
            cost,
            d_allow_m: d_allow,
            unknown: through_unknown.then_some(self.params.unknown_penalty),
            heading: self.params.heading_cost.map(|h| (h, from)),
        };
        // The start cell itself is where the vessel is: allow it whatever its class.
        let (rows, cols) = cost.size();
        if self.astar.size() != (rows, cols) {
            self.astar.resize(rows, cols);
        }
        let start_ok = StartAllowed {
            inner: &weights,
            start: s,
        };
        // A long query reaches most of the grid, and on a harbour-sized grid a short one still
        // expands a good part of it (the eq. 5.6 weights make the heuristic weak): loading every
        // weight first (one pass) and searching on the loaded grid is faster then; a short
        // query on a large grid asks only the cells it reaches. Both are the same exact search.
        let (dr, dc) = ((s / cols).abs_diff(g / cols), (s % cols).abs_diff(g % cols));
        let far = rows * cols <= PREPARE_ALWAYS_CELLS || 16 * (dr * dr + dc * dc) >= rows * cols;
        let result = if far {
            self.astar.prepare(&start_ok);
            self.astar.search_prepared(s, g)
        } else {
            self.astar.search(&start_ok, s, g)
        };
        let stats = result.map_err(|e| match e {
            SearchError::Unreachable | SearchError::GoalBlocked(_) => PlanError::Unreachable,
            SearchError::StartBlocked(_) => PlanError::StartInObstacle(from.x_m, from.y_m),
            SearchError::StartOutside(..) => PlanError::StartOutside(from.x_m, from.y_m),
            SearchError::GoalOutside(..) => PlanError::GoalOutside(to.x_m, to.y_m),
        })?;
        let res = cost.geometry().resolution_m;
        self.raw.clear();
        self.raw.push(PointNed::new(from.x_m, from.y_m));
        let cells = self.astar.path();
        for &c in cells.iter().skip(1).take(cells.len().saturating_sub(2)) {
            let (x, y) = cost.centre(c);
            self.raw.push(PointNed::new(x, y));
        }
        self.raw.push(to);
        if self.params.shortcut {
            let clearance = self.params.shortcut_clearance_m.max(d_allow);
            shortcut(cost, &start_ok, clearance, &self.raw, &mut self.short);
        } else {
            self.short.clone_from(&self.raw);
        }
        let mut points = Vec::with_capacity(self.short.len() * 4);
        resample(&self.short, self.params.spacing_m, &mut points);
        Ok(Path {
            length_m: Path::polyline_length_m(&points),
            points,
            cost: stats.cost * res,
            through_unknown,
            unknown_fallback: false,
            expanded: stats.expanded,
            allowed_clearance_m: d_allow,
        })
    }
}

/// Grids up to this many cells are always loaded whole before a search (the lock-step bench:
/// on the 256 × 256 harbour, 20 % less loop time than asking cell by cell).
const PREPARE_ALWAYS_CELLS: usize = 1 << 18;

/// Wraps the weights so the start cell is always allowed (the vessel is there), at the
/// smallest weight.
struct StartAllowed<'a, W: CellWeight> {
    inner: &'a W,
    start: usize,
}

impl<W: CellWeight> CellWeight for StartAllowed<'_, W> {
    #[inline]
    fn weight(&self, idx: usize) -> f64 {
        let w = self.inner.weight(idx);
        if idx == self.start && !w.is_finite() {
            return self.inner.min_weight();
        }
        w
    }
    fn min_weight(&self) -> f64 {
        // The start cell, when blocked, weighs the minimum: the bound (and with it the
        // heuristic's strength) stays that of the free water.
        self.inner.min_weight()
    }
    fn weights_into(&self, first: usize, out: &mut [f64]) {
        self.inner.weights_into(first, out);
        if let Some(w) = self.start.checked_sub(first).and_then(|i| out.get_mut(i)) {
            if !w.is_finite() {
                *w = self.inner.min_weight();
            }
        }
    }
}

/// Greedy line-of-sight shortcutting: from each kept point, jump to the farthest later point
/// whose straight segment crosses only traversable cells at least `clearance_m` from obstacles
/// (the first failing point ends the scan, which keeps it O(n · segment length)).
fn shortcut<W: CellWeight>(
    cost: &CostMap,
    weights: &W,
    clearance_m: f64,
    raw: &[PointNed],
    out: &mut Vec<PointNed>,
) {
    out.clear();
    let Some(&first) = raw.first() else { return };
    out.push(first);
    let (rows, cols) = cost.size();
    let clear = |a: PointNed, b: PointNed| {
        let ok_end = |p: PointNed| cost.cell_at(p.x_m, p.y_m);
        let (ea, eb) = (ok_end(a), ok_end(b));
        let mut fine = true;
        traverse(
            rows,
            cols,
            cost.grid_coords(a.x_m, a.y_m),
            cost.grid_coords(b.x_m, b.y_m),
            |r, c, _| {
                let idx = r * cols + c;
                // The end cells were accepted by the search already.
                let end = Some(idx) == ea || Some(idx) == eb;
                fine =
                    end || (weights.weight(idx).is_finite() && cost.distance_m(idx) >= clearance_m);
                fine
            },
        );
        fine
    };
    let mut i = 0;
    while i + 1 < raw.len() {
        let mut j = i + 1;
        while j + 1 < raw.len() && clear(raw[i], raw[j + 1]) {
            j += 1;
        }
        out.push(raw[j]);
        i = j;
    }
}
