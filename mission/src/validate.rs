//! Checks of items and plans against the map and the plan's own structure, each failure a
//! specific MAV_MISSION_* result with words. The map is behind [`MapQuery`] so this crate does not
//! depend on the planner.

use crate::codec;
use crate::geo::{GeoFrame, PointNed};
use crate::item::{Item, Position};
use crate::plan::as_final_dock;
use crate::rejection::Rejection;
use crate::wire::{ItemInt, MissionResult, MissionType};

/// Whether the planner can get somewhere.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Reachability {
    /// A path through known free space exists.
    Reachable,
    /// No known path, but one may exist through unexplored space.
    Explorable,
    /// Enclosed by known obstacles: no path can exist.
    Unreachable,
}

/// A quay face near a berth.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct QuayEdge {
    /// The closest point of the face [m, NED].
    pub point: PointNed,
    /// Direction from the berth towards the face [rad, NED, clockwise from north].
    pub normal_rad: f64,
}

/// What validation asks of the map (implemented by the daemon over the planner's grid).
pub trait MapQuery {
    /// `p` lies inside the map's bounds.
    fn contains(&self, p: PointNed) -> bool;
    /// `p` is free for the planner: not inside an obstacle or its inflation.
    fn traversable(&self, p: PointNed) -> bool;
    /// Distance (m) from the hull outline, placed at `p` with `heading_rad`, to the nearest
    /// obstacle (negative if they overlap). A berth is valid when this is ≥ the dock margin even
    /// if `p` lies inside the planner's inflation.
    fn hull_clearance_m(&self, p: PointNed, heading_rad: f64) -> f64;
    /// Whether the boat can get to `p`. With `berth`, `p` may lie inside the inflation: reachable
    /// means a path ends in free space next to it.
    fn reachability(&self, p: PointNed, berth: bool) -> Reachability;
    /// The nearest quay face within `max_distance_m` of `p`.
    fn nearest_quay(&self, p: PointNed, max_distance_m: f64) -> Option<QuayEdge>;
}

/// Validation settings (daemon parameters).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ValidationConfig {
    /// Clearance the hull must keep at a berth (m) (default 0.1).
    pub dock_margin_m: f64,
    /// A final waypoint with a finite yaw is a dock (default on).
    pub last_waypoint_with_yaw_is_dock: bool,
    /// How far from a side-dock berth a quay face may be (m) (default 1.0).
    pub quay_search_m: f64,
    /// Most items a plan may hold; a larger MISSION_COUNT gets MAV_MISSION_NO_SPACE (default 1000).
    pub max_items: u16,
}

impl Default for ValidationConfig {
    fn default() -> Self {
        Self {
            dock_margin_m: 0.1,
            last_waypoint_with_yaw_is_dock: true,
            quay_search_m: 1.0,
            max_items: 1000,
        }
    }
}

/// Validates items against a map (optional: without one only numbers and structure are checked)
/// and places global items with a geodetic frame (optional: without one they are refused).
#[derive(Clone, Copy)]
pub struct Validator<'a> {
    /// Settings.
    pub config: ValidationConfig,
    /// The map, if one is loaded.
    pub map: Option<&'a dyn MapQuery>,
    /// The WGS84 → local converter, if an origin is set.
    pub geo: Option<&'a dyn GeoFrame>,
}

impl<'a> Validator<'a> {
    /// A validator with default settings, no map and no origin.
    #[must_use]
    pub fn new() -> Self {
        Self {
            config: ValidationConfig::default(),
            map: None,
            geo: None,
        }
    }

    /// The local NED point of a position.
    ///
    /// # Errors
    /// MAV_MISSION_UNSUPPORTED_FRAME for a global position without an origin, INVALID_PARAM5_X
    /// if the converter cannot place it.
    pub fn local(&self, p: Position) -> Result<PointNed, Rejection> {
        match p {
            Position::LocalNed {
                north_m, east_m, ..
            } => Ok(PointNed::new(north_m, east_m)),
            Position::Global {
                lat_rad, lon_rad, ..
            } => {
                let geo = self.geo.ok_or_else(|| {
                    Rejection::new(
                        MissionResult::UnsupportedFrame,
                        "no geodetic origin is set, so global items cannot be placed; set one \
                         (SET_GPS_GLOBAL_ORIGIN) or use LOCAL_NED",
                    )
                })?;
                geo.to_ned(lat_rad, lon_rad).ok_or_else(|| {
                    Rejection::new(
                        MissionResult::InvalidParam5X,
                        "position is too far from the local origin to be placed",
                    )
                })
            }
        }
    }

    /// Checks item `seq` of a `count`-item plan of `mission_type`, given the items before it.
    ///
    /// # Errors
    /// The specific MAV_MISSION_* result and why.
    pub fn check_item(
        &self,
        mission_type: MissionType,
        seq: u16,
        count: u16,
        item: &Item,
        earlier: &[Item],
    ) -> Result<(), Rejection> {
        match *item {
            Item::Jump { target_seq, .. } => {
                if target_seq >= count {
                    return Err(Rejection::new(
                        MissionResult::InvalidParam1,
                        format!(
                            "jump target {target_seq} is past the last item {}",
                            count.saturating_sub(1)
                        ),
                    ));
                }
                if target_seq == seq {
                    return Err(Rejection::new(
                        MissionResult::InvalidParam1,
                        "jump to itself",
                    ));
                }
                Ok(())
            }
            Item::FenceVertex { position, .. } => {
                self.local(position)?;
                check_vertex(seq, count, item, earlier)
            }
            Item::FenceCircle { position, .. } => self.local(position).map(|_| ()),
            _ => {
                if mission_type == MissionType::Fence {
                    return Ok(());
                }
                let Some(position) = item.position() else {
                    return Ok(());
                };
                let p = self.local(position)?;
                let is_last = seq.checked_add(1) == Some(count);
                let dock = if matches!(item, Item::Dock(_)) || is_last {
                    as_final_dock(item, self.config.last_waypoint_with_yaw_is_dock)
                } else {
                    None
                };
                let Some(map) = self.map else { return Ok(()) };
                if !map.contains(p) {
                    return Err(Rejection::new(
                        MissionResult::InvalidParam5X,
                        format!(
                            "{} is outside the map ({:.2} m N, {:.2} m E)",
                            item.noun(),
                            p.north_m,
                            p.east_m
                        ),
                    ));
                }
                match dock {
                    Some(d) => self.check_berth(map, p, &d)?,
                    None if !map.traversable(p) => {
                        return Err(Rejection::new(
                            MissionResult::InvalidParam5X,
                            format!(
                                "{} is inside an obstacle or its safety inflation ({:.2} m N, {:.2} m E)",
                                item.noun(),
                                p.north_m,
                                p.east_m
                            ),
                        ))
                    }
                    None => {}
                }
                if map.reachability(p, dock.is_some()) == Reachability::Unreachable {
                    return Err(Rejection::new(
                        MissionResult::InvalidParam5X,
                        format!(
                            "{} is unreachable: enclosed by obstacles ({:.2} m N, {:.2} m E)",
                            item.noun(),
                            p.north_m,
                            p.east_m
                        ),
                    ));
                }
                Ok(())
            }
        }
    }

    fn check_berth(
        &self,
        map: &dyn MapQuery,
        p: PointNed,
        d: &crate::item::Dock,
    ) -> Result<(), Rejection> {
        // With a side the berth heading follows the quay face (the dialect's param4 is then
        // ignored, though kept for the download); by heading it is param4.
        let heading = match (d.side, d.yaw_rad) {
            (Some(side), _) => side.heading_for_quay(self.quay(map, p, side)?.normal_rad),
            (None, Some(yaw)) => yaw,
            // `codec::decode` refuses a dock with neither; keep a clear word anyway.
            (None, None) => {
                return Err(Rejection::new(
                    MissionResult::InvalidParam4,
                    "dock has neither a side nor a heading",
                ))
            }
        };
        let clearance = map.hull_clearance_m(p, heading);
        // NaN clearance (a broken map query) fails too.
        if clearance.is_nan() || clearance < self.config.dock_margin_m {
            return Err(Rejection::new(
                MissionResult::InvalidParam5X,
                format!(
                    "the hull does not fit at the berth: clearance {clearance:.2} m < dock margin {:.2} m",
                    self.config.dock_margin_m
                ),
            ));
        }
        Ok(())
    }

    fn quay(
        &self,
        map: &dyn MapQuery,
        p: PointNed,
        side: crate::item::DockSide,
    ) -> Result<QuayEdge, Rejection> {
        map.nearest_quay(p, self.config.quay_search_m)
            .ok_or_else(|| {
                Rejection::new(
                    MissionResult::InvalidParam1,
                    format!(
                        "no quay within {:.1} m of the berth for a {}-side dock",
                        self.config.quay_search_m,
                        side.noun()
                    ),
                )
            })
    }

    /// Checks a complete plan's structure (what only the whole shows: an unfinished polygon).
    ///
    /// # Errors
    /// MAV_MISSION_INVALID_PARAM1 for a polygon with fewer vertices than it announced.
    pub fn check_plan(&self, _mission_type: MissionType, items: &[Item]) -> Result<(), Rejection> {
        if let Some((start, count, have)) = open_polygon(items) {
            return Err(Rejection::new(
                MissionResult::InvalidParam1,
                format!(
                    "fence polygon starting at item {start} has {have} of its {count} vertices"
                ),
            ));
        }
        Ok(())
    }

    /// Decodes and checks a single command outside a mission (guided docking via COMMAND_INT goes
    /// through the same checks as an uploaded item).
    ///
    /// # Errors
    /// As [`codec::decode`] and [`Validator::check_item`].
    pub fn check_command(&self, w: &ItemInt) -> Result<Item, Rejection> {
        let item = codec::decode(w, MissionType::Mission)?;
        self.check_item(MissionType::Mission, 0, 1, &item, &[])?;
        Ok(item)
    }
}

impl Default for Validator<'_> {
    fn default() -> Self {
        Self::new()
    }
}

/// The polygon still being filled at the end of `items`: (start seq, announced count, have).
fn open_polygon(items: &[Item]) -> Option<(usize, u16, usize)> {
    let mut start = 0;
    let mut run = 0usize;
    let mut announced = 0u16;
    for (i, item) in items.iter().enumerate() {
        if let Item::FenceVertex { vertex_count, .. } = *item {
            if run == 0 {
                start = i;
                announced = vertex_count;
            }
            run += 1;
            if run == usize::from(announced) {
                run = 0;
            }
        } else {
            run = 0;
        }
    }
    (run > 0).then_some((start, announced, run))
}

fn check_vertex(seq: u16, count: u16, item: &Item, earlier: &[Item]) -> Result<(), Rejection> {
    let Item::FenceVertex {
        inclusion,
        vertex_count,
        group,
        ..
    } = *item
    else {
        return Ok(());
    };
    match open_polygon(earlier) {
        Some((start, announced, _)) => {
            let Some(Item::FenceVertex {
                inclusion: i0,
                group: g0,
                ..
            }) = earlier.get(start)
            else {
                return Ok(());
            };
            if announced != vertex_count || *i0 != inclusion || *g0 != group {
                return Err(Rejection::new(
                    MissionResult::InvalidParam1,
                    format!(
                        "fence vertex {seq} does not match the polygon started at item {start} \
                         ({announced} vertices); vertex count, kind and group must agree"
                    ),
                ));
            }
        }
        None => {
            if u32::from(seq) + u32::from(vertex_count) > u32::from(count) {
                return Err(Rejection::new(
                    MissionResult::InvalidParam1,
                    format!(
                        "fence polygon at item {seq} needs {vertex_count} vertices but only {} items remain",
                        count.saturating_sub(seq)
                    ),
                ));
            }
        }
    }
    Ok(())
}
