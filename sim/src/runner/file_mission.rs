//! A scenario's mission file ([`MissionFile`]) to pilot tasks, the way the daemon takes an
//! uploaded mission: every item is checked with [`mission::Validator`] against the map
//! (`autopilot::gcs::terrain_query::TerrainQuery`, the daemon's upload check), then
//! [`autopilot::onboard::tasks::expand`] turns the items into tasks. What `expand` cannot carry
//! out comes back as notes, never dropped.

use super::setup::{SetupError, Site};
use crate::scenario::{MissionFile, MissionFormat};
use autopilot::frames::PoseNed;
use autopilot::gcs::terrain_query::TerrainQuery;
use autopilot::onboard::tasks::expand;
use autopilot::pilot::Task;
use mission::wire::MissionType;
use mission::{GeoFrame, PointNed, Position, ValidationConfig, Validator};

/// The tasks of a mission file and what could not be carried out, in words.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct FileTasks {
    /// The tasks, in order.
    pub tasks: Vec<Task>,
    /// Notes for the run output and `report.json`.
    pub notes: Vec<String>,
}

/// Validates and expands `f` on `site` for a boat starting at `start` (also home, as the
/// daemon's home is where the boat was armed).
///
/// # Errors
/// [`SetupError::Mission`] for an item the daemon would refuse on upload (outside the map, in
/// an obstacle, unreachable, a berth the hull does not fit, …), naming the item.
pub fn file_tasks(
    f: &MissionFile,
    site: &Site,
    start: PoseNed,
    hull_radius_m: f64,
) -> Result<FileTasks, SetupError> {
    let file = f.display_name();
    let refused = |reason: String| SetupError::Mission {
        file: file.clone(),
        reason,
    };
    let home = PointNed::new(start.x_m, start.y_m);
    let terrain = TerrainQuery::new(site.world.grid(), hull_radius_m, home);
    let validator = Validator {
        config: ValidationConfig::default(),
        map: Some(&terrain),
        geo: Some(&f.geo_origin),
    };
    let count = u16::try_from(f.items.len())
        .map_err(|_| refused(format!("{} items; at most 65535", f.items.len())))?;
    let item_name = |i: usize| match f.format {
        MissionFormat::Plan => format!("mission.items[{i}]"),
        MissionFormat::Wpl => format!("mission item {i}"),
    };
    let origin_deg = [
        f.geo_origin.origin_lat_rad.to_degrees(),
        f.geo_origin.origin_lon_rad.to_degrees(),
    ];
    for (i, item) in f.items.iter().enumerate() {
        let seq = u16::try_from(i).unwrap_or(u16::MAX);
        validator
            .check_item(MissionType::Mission, seq, count, item, &f.items[..i])
            .map_err(|r| {
                let hint = if matches!(item.position(), Some(Position::Global { .. })) {
                    format!(
                        " (global positions are placed around geo_origin = [{:.7}, {:.7}])",
                        origin_deg[0], origin_deg[1]
                    )
                } else {
                    String::new()
                };
                refused(format!("{} refused: {r}{hint}", item_name(i)))
            })?;
    }
    validator
        .check_plan(MissionType::Mission, &f.items)
        .map_err(|r| refused(format!("refused: {r}")))?;

    let e = expand(&f.items, 0, home, Some(f.geo_origin));
    let mut notes = f.notes.clone();
    if let Some([lat_rad, lon_rad]) = f.home_rad {
        if let Some(p) = f.geo_origin.to_ned(lat_rad, lon_rad) {
            let [x0, x1, y0, y1] = site.world.grid().geometry().extent_ned();
            if !(x0..=x1).contains(&p.north_m) || !(y0..=y1).contains(&p.east_m) {
                notes.push(format!(
                    "{file}: its home position lies off the map ({:.1} m N, {:.1} m E of the \
                     origin): was the plan made for another geo_origin? Home here is the start pose",
                    p.north_m, p.east_m
                ));
            }
        }
    }
    notes.extend(e.notes.into_iter().map(|n| format!("{file}: {n}")));
    Ok(FileTasks {
        tasks: e.tasks,
        notes,
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::runner::load_site;
    use crate::scenario::{Scenario, DEFAULT_GEO_ORIGIN_DEG};
    use autopilot::pilot::DockAttitude;
    use mission::{Dock, FlatEarth, GlobalFrame, Item, Setting};
    use std::path::PathBuf;

    fn origin() -> FlatEarth {
        let [lat, lon] = DEFAULT_GEO_ORIGIN_DEG;
        FlatEarth::new(lat.to_radians(), lon.to_radians())
    }

    /// The global position of local point `north_m`, `east_m` around the default origin.
    fn global(north_m: f64, east_m: f64) -> Position {
        let (lat_rad, lon_rad) = origin().to_geodetic(PointNed::new(north_m, east_m));
        Position::Global {
            lat_rad,
            lon_rad,
            alt_m: 0.0,
            frame: GlobalFrame::GlobalRelativeAltInt,
        }
    }

    fn dock(position: Position) -> Item {
        Item::Dock(Dock {
            position,
            side: None,
            yaw_rad: Some(std::f64::consts::FRAC_PI_2),
            approach_distance_m: None,
            final_speed_mps: None,
        })
    }

    fn file(items: Vec<Item>) -> MissionFile {
        MissionFile {
            path: PathBuf::from("dock.plan"),
            format: MissionFormat::Plan,
            items,
            geo_origin: origin(),
            home_rad: None,
            notes: Vec::new(),
        }
    }

    fn harbour() -> Site {
        let s = Scenario::parse("map = \"harbour\"\nexplore_first = true", ".".as_ref()).unwrap();
        load_site(&s).unwrap()
    }

    const START: PoseNed = PoseNed {
        x_m: 19.0,
        y_m: 9.3,
        psi_rad: 0.0,
    };

    #[test]
    fn a_global_dock_lands_on_its_berth_and_what_cannot_be_done_is_noted() {
        let speed = Item::SpeedChange {
            speed_type: 1,
            speed_mps: Setting::Value(0.3),
            throttle_pct: Setting::Unchanged,
        };
        let f = file(vec![speed, dock(global(17.42, 9.3)), Item::Return]);
        let t = file_tasks(&f, &harbour(), START, 0.274).unwrap();
        assert_eq!(t.tasks.len(), 2, "{:?}", t.tasks);
        match t.tasks[0] {
            Task::Dock {
                x_m,
                y_m,
                attitude: DockAttitude::Heading(h),
            } => {
                // On pier1-north within 1 cm, 90° within 1e-6 rad.
                assert!(
                    (x_m - 17.42).abs() < 0.01 && (y_m - 9.3).abs() < 0.01,
                    "{x_m} {y_m}"
                );
                assert!((h - std::f64::consts::FRAC_PI_2).abs() < 1e-6);
            }
            ref other => panic!("{other:?}"),
        }
        // Return goes to the start pose (home), within 1e-9 m.
        assert!(matches!(
            t.tasks[1],
            Task::Goto { x_m, y_m, .. } if (x_m - 19.0).abs() < 1e-9 && (y_m - 9.3).abs() < 1e-9
        ));
        assert_eq!(t.notes.len(), 1, "{:?}", t.notes);
        assert!(t.notes[0].starts_with("dock.plan: "), "{:?}", t.notes);
        assert!(t.notes[0].contains("speed change"), "{:?}", t.notes);
    }

    #[test]
    fn an_item_the_daemon_would_refuse_is_an_error_naming_it() {
        let f = file(vec![dock(global(17.42, 9.3)), dock(global(300.0, 9.3))]);
        let e = file_tasks(&f, &harbour(), START, 0.274).unwrap_err();
        let text = e.to_string();
        assert!(matches!(e, SetupError::Mission { .. }), "{text}");
        for w in [
            "scenario field `mission`: dock.plan: mission.items[1] refused",
            "outside the map",
            "geo_origin",
        ] {
            assert!(text.contains(w), "{text:?} lacks {w:?}");
        }
    }

    #[test]
    fn a_home_off_the_map_is_noted() {
        let mut f = file(vec![dock(global(17.42, 9.3))]);
        let (lat, lon) = origin().to_geodetic(PointNed::new(5_000.0, 0.0));
        f.home_rad = Some([lat, lon]);
        let t = file_tasks(&f, &harbour(), START, 0.274).unwrap();
        assert_eq!(t.notes.len(), 1, "{:?}", t.notes);
        assert!(
            t.notes[0].contains("home position lies off the map"),
            "{:?}",
            t.notes
        );
    }
}
