//! Mission items (as uploaded by a ground station, in [`mission`]'s SI types) to the pilot's
//! [`Task`]s, with the mission sequence number each task came from so the daemon can report
//! MISSION_CURRENT and MISSION_ITEM_REACHED in the ground station's numbering.

use crate::pilot::{DockAttitude, Task};
use crate::sensors::UltrasonicPosition;
use mission::{DockSide, FlatEarth, Item, PointNed, Validator};

/// Most tasks one mission expands to (jumps repeat items); beyond this the rest is dropped
/// with a note.
pub const MAX_TASKS: usize = 2000;

/// The tasks of a mission from item `first` on.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Expanded {
    /// The tasks, in order.
    pub tasks: Vec<Task>,
    /// The mission sequence number of each task (same length as `tasks`).
    pub seqs: Vec<u16>,
    /// What could not be carried out as uploaded, in words (one STATUSTEXT each).
    pub notes: Vec<String>,
}

impl Expanded {
    fn push(&mut self, seq: u16, task: Task) {
        self.tasks.push(task);
        self.seqs.push(seq);
    }
}

/// Expands `items` from `first` on into tasks, with the daemon's default `DOCK_LASTWP = 1` (a
/// final waypoint with a yaw is a dock at that heading, as validation treats it). `home` is
/// where a Return item goes; `origin` places global positions (validation has already refused
/// those it cannot place).
#[must_use]
pub fn expand(items: &[Item], first: u16, home: PointNed, origin: Option<FlatEarth>) -> Expanded {
    expand_with(items, first, home, origin, true)
}

/// [`expand`] with `DOCK_LASTWP` given: `last_waypoint_with_yaw_is_dock`.
#[must_use]
pub fn expand_with(
    items: &[Item],
    first: u16,
    home: PointNed,
    origin: Option<FlatEarth>,
    last_waypoint_with_yaw_is_dock: bool,
) -> Expanded {
    let last_nav = items.iter().rposition(|i| {
        matches!(
            i,
            Item::Waypoint(_) | Item::Dock(_) | Item::Takeoff { .. } | Item::Return
        )
    });
    let validator = Validator {
        geo: origin.as_ref().map(|g| g as &dyn mission::GeoFrame),
        ..Validator::new()
    };
    let mut out = Expanded::default();
    // Remaining repeats of each jump item, by its index.
    let mut jumps_left: Vec<Option<i64>> = vec![None; items.len()];
    let mut i = usize::from(first);
    while let Some(item) = items.get(i) {
        if out.tasks.len() >= MAX_TASKS {
            out.notes.push(format!(
                "Mission: more than {MAX_TASKS} steps after jumps; the rest is dropped"
            ));
            break;
        }
        let seq = u16::try_from(i).unwrap_or(u16::MAX);
        let local = |p| validator.local(p).map(|q| (q.north_m, q.east_m));
        let as_dock = match *item {
            Item::Waypoint(w) if last_waypoint_with_yaw_is_dock && Some(i) == last_nav => {
                w.yaw_rad.filter(|y| y.is_finite()).map(|yaw| {
                    Item::Dock(mission::Dock {
                        position: w.position,
                        side: None,
                        yaw_rad: Some(yaw),
                        approach_distance_m: None,
                        final_speed_mps: None,
                    })
                })
            }
            _ => None,
        };
        match as_dock.unwrap_or(*item) {
            Item::Waypoint(w) => match local(w.position) {
                Ok((x_m, y_m)) => {
                    out.push(
                        seq,
                        Task::Goto {
                            x_m,
                            y_m,
                            heading_rad: w.yaw_rad,
                        },
                    );
                    if w.hold_s > 0.0 {
                        out.push(seq, Task::Hold { seconds: w.hold_s });
                    }
                }
                Err(r) => out.notes.push(format!("Mission: item {seq} skipped: {r}")),
            },
            Item::Dock(d) => match (local(d.position), d.side, d.yaw_rad) {
                (Ok((x_m, y_m)), side, yaw) => {
                    let attitude = match (side, yaw) {
                        (Some(s), _) => Some(DockAttitude::Side(side_position(s))),
                        (None, Some(h)) if h.is_finite() => Some(DockAttitude::Heading(h)),
                        _ => None,
                    };
                    match attitude {
                        Some(attitude) => out.push(seq, Task::Dock { x_m, y_m, attitude }),
                        None => out.notes.push(format!(
                            "Mission: dock item {seq} has neither a heading nor a side; skipped"
                        )),
                    }
                    if d.approach_distance_m.is_some() || d.final_speed_mps.is_some() {
                        out.notes.push(format!(
                            "Mission: dock item {seq}: per-item approach distance and final speed \
                             are not used yet; the DOCK_* settings apply"
                        ));
                    }
                }
                (Err(r), ..) => out.notes.push(format!("Mission: item {seq} skipped: {r}")),
            },
            Item::Takeoff { position, yaw_rad } => {
                out.push(seq, Task::TakeOff);
                if let Some(p) = position {
                    match local(p) {
                        Ok((x_m, y_m)) => out.push(
                            seq,
                            Task::Goto {
                                x_m,
                                y_m,
                                heading_rad: yaw_rad,
                            },
                        ),
                        Err(r) => out.notes.push(format!("Mission: item {seq} target: {r}")),
                    }
                }
            }
            Item::Return => out.push(
                seq,
                Task::Goto {
                    x_m: home.north_m,
                    y_m: home.east_m,
                    heading_rad: None,
                },
            ),
            Item::Delay { delay_s, .. } => out.push(seq, Task::Hold { seconds: delay_s }),
            Item::SpeedChange { .. } => out.notes.push(format!(
                "Mission: speed change at item {seq} is not supported yet; speeds unchanged"
            )),
            Item::Jump { target_seq, repeat } => {
                let left = jumps_left
                    .get_mut(i)
                    .map(|l| *l.get_or_insert(i64::from(repeat)));
                // repeat < 0 means forever: bounded by MAX_TASKS above.
                if left.is_some_and(|l| l != 0) && usize::from(target_seq) < items.len() {
                    if let Some(Some(l)) = jumps_left.get_mut(i) {
                        if *l > 0 {
                            *l -= 1;
                        }
                    }
                    i = usize::from(target_seq);
                    continue;
                }
            }
            // Fence and rally items do not belong in a mission list; validation refuses them.
            Item::FenceVertex { .. } | Item::FenceCircle { .. } | Item::Rally { .. } => {}
        }
        i += 1;
    }
    out
}

/// The ultrasonic position naming the same side of the hull.
#[must_use]
pub fn side_position(side: DockSide) -> UltrasonicPosition {
    match side {
        DockSide::Bow => UltrasonicPosition::Bow,
        DockSide::Stern => UltrasonicPosition::Stern,
        DockSide::Port => UltrasonicPosition::Port,
        DockSide::Starboard => UltrasonicPosition::Starboard,
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use mission::{Dock, Position, Waypoint};

    fn local(north_m: f64, east_m: f64) -> Position {
        Position::LocalNed {
            north_m,
            east_m,
            down_m: 0.0,
        }
    }

    fn wp(n: f64, e: f64, hold_s: f64) -> Item {
        Item::Waypoint(Waypoint {
            position: local(n, e),
            hold_s,
            acceptance_radius_m: 0.0,
            pass_radius_m: 0.0,
            yaw_rad: None,
        })
    }

    #[test]
    fn waypoints_docks_and_holds_keep_their_sequence_numbers() {
        let items = [
            wp(1.0, 2.0, 0.0),
            wp(3.0, 4.0, 5.0),
            Item::Dock(Dock {
                position: local(5.0, 6.0),
                side: None,
                yaw_rad: Some(1.0),
                approach_distance_m: None,
                final_speed_mps: None,
            }),
            Item::Return,
        ];
        let e = expand(&items, 0, PointNed::new(-1.0, -2.0), None);
        assert_eq!(e.seqs, vec![0, 1, 1, 2, 3]);
        assert!(matches!(e.tasks[2], Task::Hold { seconds } if seconds == 5.0));
        assert!(matches!(
            e.tasks[3],
            Task::Dock { x_m, y_m, attitude: DockAttitude::Heading(h) } if x_m == 5.0 && y_m == 6.0 && h == 1.0
        ));
        assert!(matches!(e.tasks[4], Task::Goto { x_m, y_m, .. } if x_m == -1.0 && y_m == -2.0));
        assert!(e.notes.is_empty(), "{:?}", e.notes);
        // From item 2 on: only the dock and the return.
        let e = expand(&items, 2, PointNed::default(), None);
        assert_eq!(e.seqs, vec![2, 3]);
    }

    #[test]
    fn side_dock_and_global_without_origin() {
        let items = [
            Item::Dock(Dock {
                position: local(5.0, 6.0),
                side: Some(DockSide::Port),
                yaw_rad: None,
                approach_distance_m: Some(2.0),
                final_speed_mps: None,
            }),
            Item::Waypoint(Waypoint {
                position: Position::Global {
                    lat_rad: 1.0,
                    lon_rad: 0.2,
                    alt_m: 0.0,
                    frame: mission::GlobalFrame::GlobalInt,
                },
                hold_s: 0.0,
                acceptance_radius_m: 0.0,
                pass_radius_m: 0.0,
                yaw_rad: None,
            }),
        ];
        let e = expand(&items, 0, PointNed::default(), None);
        assert!(matches!(
            e.tasks[0],
            Task::Dock {
                attitude: DockAttitude::Side(UltrasonicPosition::Port),
                ..
            }
        ));
        assert_eq!(e.tasks.len(), 1, "the global waypoint cannot be placed");
        assert_eq!(e.notes.len(), 2, "{:?}", e.notes);
        // With an origin at the point itself it lands at (0, 0) within 1 mm.
        let e = expand(
            &items,
            1,
            PointNed::default(),
            Some(FlatEarth::new(1.0, 0.2)),
        );
        assert!(
            matches!(e.tasks[0], Task::Goto { x_m, y_m, .. } if x_m.abs() < 1e-3 && y_m.abs() < 1e-3)
        );
    }

    #[test]
    fn a_final_waypoint_with_a_yaw_is_a_dock_when_dock_lastwp_is_set() {
        let mut last = wp(3.0, 4.0, 0.0);
        if let Item::Waypoint(w) = &mut last {
            w.yaw_rad = Some(1.5);
        }
        let items = [
            wp(1.0, 2.0, 0.0),
            last,
            Item::Delay {
                delay_s: 1.0,
                kind: mission::DelayKind::Nav,
            },
        ];
        let e = expand(&items, 0, PointNed::default(), None);
        assert!(matches!(e.tasks[0], Task::Goto { .. }));
        assert!(matches!(
            e.tasks[1],
            Task::Dock { attitude: DockAttitude::Heading(h), .. } if h == 1.5
        ));
        let e = expand_with(&items, 0, PointNed::default(), None, false);
        assert!(matches!(e.tasks[1], Task::Goto { heading_rad: Some(h), .. } if h == 1.5));
        // Only the last one: an earlier waypoint with a yaw stays a go-to.
        let e = expand(&[last, wp(5.0, 5.0, 0.0)], 0, PointNed::default(), None);
        assert!(matches!(e.tasks[0], Task::Goto { .. }));
    }

    #[test]
    fn jumps_repeat_and_forever_is_bounded() {
        let items = [
            wp(1.0, 0.0, 0.0),
            Item::Jump {
                target_seq: 0,
                repeat: 2,
            },
            wp(2.0, 0.0, 0.0),
        ];
        let e = expand(&items, 0, PointNed::default(), None);
        assert_eq!(e.seqs, vec![0, 0, 0, 2], "item 0 three times, then item 2");
        let forever = [
            wp(1.0, 0.0, 0.0),
            Item::Jump {
                target_seq: 0,
                repeat: -1,
            },
        ];
        let e = expand(&forever, 0, PointNed::default(), None);
        assert_eq!(e.tasks.len(), MAX_TASKS);
        assert_eq!(e.notes.len(), 1);
    }
}
