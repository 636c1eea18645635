//! A stored plan (the items of one mission type and its id) and the set of all three.

use crate::item::{Dock, Item};
use crate::wire::MissionType;
use serde::{Deserialize, Serialize};

/// The items of one plan and its id (MISSION_ACK / MISSION_COUNT `opaque_id`, MISSION_CURRENT
/// `mission_id` / `fence_id` / `rally_points_id`).
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
pub struct Plan {
    /// The items in sequence order.
    pub items: Vec<Item>,
    /// Bumped on every change (never 0 after the first change); see [`Plan::opaque_id`].
    pub generation: u32,
}

impl Plan {
    /// A plan of `items` with generation 1.
    #[must_use]
    pub fn new(items: Vec<Item>) -> Self {
        Self {
            items,
            generation: 1,
        }
    }

    /// The id to report: 0 for an empty plan (MAVLink: "0 if no plan loaded"), else the
    /// generation.
    #[must_use]
    pub fn opaque_id(&self) -> u32 {
        if self.items.is_empty() {
            0
        } else {
            self.generation
        }
    }

    /// Replaces the items and bumps the generation (skipping 0 on wrap-around).
    pub fn replace(&mut self, items: Vec<Item>) {
        self.items = items;
        self.generation = self.generation.wrapping_add(1).max(1);
    }

    /// The dock that ends this mission, if any: an explicit dock item last, or — when
    /// `last_waypoint_with_yaw_is_dock` (PROTOCOL.md "Docking in a mission", default on) — a
    /// final waypoint with a finite yaw, read as a dock by heading with default approach.
    #[must_use]
    pub fn final_dock(&self, last_waypoint_with_yaw_is_dock: bool) -> Option<Dock> {
        as_final_dock(self.items.last()?, last_waypoint_with_yaw_is_dock)
    }
}

/// `item` read as the dock that ends a mission (see [`Plan::final_dock`]).
#[must_use]
pub fn as_final_dock(item: &Item, last_waypoint_with_yaw_is_dock: bool) -> Option<Dock> {
    match *item {
        Item::Dock(d) => Some(d),
        Item::Waypoint(w) if last_waypoint_with_yaw_is_dock => w.yaw_rad.map(|yaw| Dock {
            position: w.position,
            side: None,
            yaw_rad: Some(yaw),
            approach_distance_m: None,
            final_speed_mps: None,
        }),
        _ => None,
    }
}

/// The mission, fence and rally plans together.
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
pub struct Plans {
    /// MAV_MISSION_TYPE_MISSION.
    pub mission: Plan,
    /// MAV_MISSION_TYPE_FENCE.
    pub fence: Plan,
    /// MAV_MISSION_TYPE_RALLY.
    pub rally: Plan,
}

impl Plans {
    /// The plan of `mission_type`.
    #[must_use]
    pub fn get(&self, mission_type: MissionType) -> &Plan {
        match mission_type {
            MissionType::Mission => &self.mission,
            MissionType::Fence => &self.fence,
            MissionType::Rally => &self.rally,
        }
    }

    /// The plan of `mission_type`, mutably.
    pub fn get_mut(&mut self, mission_type: MissionType) -> &mut Plan {
        match mission_type {
            MissionType::Mission => &mut self.mission,
            MissionType::Fence => &mut self.fence,
            MissionType::Rally => &mut self.rally,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::item::{Position, Waypoint};

    fn wp(yaw_rad: Option<f64>) -> Item {
        Item::Waypoint(Waypoint {
            position: Position::LocalNed {
                north_m: 1.0,
                east_m: 2.0,
                down_m: 0.0,
            },
            hold_s: 0.0,
            acceptance_radius_m: 0.0,
            pass_radius_m: 0.0,
            yaw_rad,
        })
    }

    #[test]
    fn ids_bump_and_empty_reports_zero() {
        let mut p = Plan::default();
        assert_eq!(p.opaque_id(), 0);
        p.replace(vec![wp(None)]);
        assert_eq!(p.opaque_id(), 1);
        p.replace(vec![]);
        assert_eq!((p.opaque_id(), p.generation), (0, 2));
        p.generation = u32::MAX;
        p.replace(vec![wp(None)]);
        assert_eq!(p.opaque_id(), 1, "wraps past 0");
    }

    #[test]
    fn final_waypoint_with_yaw_is_a_dock_when_enabled() {
        let p = Plan::new(vec![wp(None), wp(Some(1.5))]);
        let d = p.final_dock(true).unwrap();
        assert_eq!(d.yaw_rad, Some(1.5));
        assert_eq!(p.final_dock(false), None);
        assert_eq!(
            Plan::new(vec![wp(Some(1.5)), wp(None)]).final_dock(true),
            None
        );
    }
}
