//! From a [`Scenario`] to what a run needs: the world, the start pose, the berths and the
//! pilot's task list.

use super::file_mission::{file_tasks, FileTasks};
use crate::scenario::{Attitude, Item, MapSource, Place, Scenario};
use crate::World;
use autopilot::frames::PoseNed;
use autopilot::pilot::{DockAttitude, Task};
use autopilot::world::{MapInfo, TerrainGrid};

/// Why a scenario cannot be set up.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum SetupError {
    /// The map could not be loaded.
    #[error("scenario field `map`: {0}")]
    Map(#[from] autopilot::world::MapError),
    /// A dock names a berth the map does not have.
    #[error(
        "scenario field `items[{index}].berth`: map has no berth {name:?} (it has: {available})"
    )]
    UnknownBerth {
        /// Item index.
        index: usize,
        /// The name given.
        name: String,
        /// The berths there are.
        available: String,
    },
    /// The simulated boat could not be placed.
    #[error("scenario field `start`: {0}")]
    Start(#[from] crate::BoatError),
    /// The mission file holds an item the daemon would refuse on upload.
    #[error("scenario field `mission`: {file}: {reason}")]
    Mission {
        /// The mission file.
        file: String,
        /// Which item and why.
        reason: String,
    },
    /// The pilot refused its configuration.
    #[error("autopilot: {0}")]
    Pilot(String),
    /// SLAM could not be set up for `pose = "slam"`.
    #[error("scenario field `pose`: SLAM: {0}")]
    Slam(#[from] autopilot::slam::SlamError),
}

/// The world with its metadata.
pub struct Site {
    /// The world.
    pub world: World,
    /// Start pose and berths (empty berths for map files).
    pub info: MapInfo,
}

/// Loads the scenario's map, placed at its resolution and origin.
///
/// # Errors
/// [`SetupError::Map`] for an unknown name or a bad file.
pub fn load_site(s: &Scenario) -> Result<Site, SetupError> {
    match &s.map {
        MapSource::Bundled(name) => {
            let (world, info) = World::bundled(name)?;
            let (r0, o0) = (info.resolution_m, info.origin_ned);
            let r1 = s.resolution_m.unwrap_or(r0);
            let o1 = s.origin_ned.unwrap_or(o0);
            if r1 == r0 && o1 == o0 {
                return Ok(Site { world, info });
            }
            // Re-placing a bundled map moves its start and berths with it.
            let k = r1 / r0;
            let place = |p: PoseNed| {
                PoseNed::new(
                    o1[0] + (p.x_m - o0[0]) * k,
                    o1[1] + (p.y_m - o0[1]) * k,
                    p.psi_rad,
                )
            };
            let grid = world.grid().clone().with_placement(r1, o1)?;
            let mut info = info;
            info.resolution_m = r1;
            info.origin_ned = o1;
            info.start = place(info.start);
            for b in &mut info.berths {
                b.pose = place(b.pose);
            }
            Ok(Site {
                world: World::new(grid),
                info,
            })
        }
        MapSource::File(path) => {
            let res = s.resolution_m.unwrap_or(0.1);
            let origin = s.origin_ned.unwrap_or([0.0, 0.0]);
            let grid = TerrainGrid::load(path, res, origin)?;
            let [x0, x1, y0, y1] = grid.geometry().extent_ned();
            let info = MapInfo {
                name: path
                    .file_stem()
                    .and_then(|n| n.to_str())
                    .unwrap_or("map")
                    .to_string(),
                resolution_m: res,
                origin_ned: origin,
                // Without metadata the map's centre is the default start.
                start: PoseNed::new(0.5 * (x0 + x1), 0.5 * (y0 + y1), 0.0),
                berths: Vec::new(),
            };
            Ok(Site {
                world: World::new(grid),
                info,
            })
        }
    }
}

/// The scenario's pilot tasks, explore first if asked, and what of its mission could not be
/// carried out (notes, for the run output and `report.json`).
#[derive(Debug, Clone, Default, PartialEq)]
pub struct TaskList {
    /// The tasks, in order.
    pub tasks: Vec<Task>,
    /// What the mission asks that the pilot cannot do, in words (empty for inline items).
    pub notes: Vec<String>,
}

/// The scenario's mission as pilot tasks: inline items with named berths resolved, or a
/// mission file validated and expanded like an upload to the daemon ([`file_tasks`]).
///
/// # Errors
/// [`SetupError::UnknownBerth`], [`SetupError::Mission`].
pub fn tasks(s: &Scenario, site: &Site, hull_radius_m: f64) -> Result<TaskList, SetupError> {
    let mut out = TaskList::default();
    if s.explore_first {
        out.tasks.push(Task::Explore);
    }
    if let Some(f) = &s.mission_file {
        let start = s.start.unwrap_or(site.info.start);
        let FileTasks { tasks, notes } = file_tasks(f, site, start, hull_radius_m)?;
        out.tasks.extend(tasks);
        out.notes = notes;
    }
    out.tasks.extend(inline_tasks(s, &site.info)?);
    Ok(out)
}

/// The inline `[[items]]` as pilot tasks (named berths resolved).
fn inline_tasks(s: &Scenario, info: &MapInfo) -> Result<Vec<Task>, SetupError> {
    let mut out = Vec::new();
    for (index, item) in s.items.iter().enumerate() {
        out.push(match item {
            Item::Waypoint {
                position,
                heading_rad,
            } => Task::Goto {
                x_m: position[0],
                y_m: position[1],
                heading_rad: *heading_rad,
            },
            Item::Dock { place, attitude } => {
                let (pos, own) = match place {
                    Place::Position(p) => (*p, None),
                    Place::Berth(name) => {
                        let b = info.berth(name).ok_or_else(|| SetupError::UnknownBerth {
                            index,
                            name: name.clone(),
                            available: info
                                .berths
                                .iter()
                                .map(|b| b.name.as_str())
                                .collect::<Vec<_>>()
                                .join(", "),
                        })?;
                        ([b.pose.x_m, b.pose.y_m], Some(b.pose.psi_rad))
                    }
                };
                let attitude = match (attitude, own) {
                    (Some(Attitude::Heading(h)), _) => DockAttitude::Heading(*h),
                    (Some(Attitude::Side(side)), _) => DockAttitude::Side(*side),
                    (None, Some(h)) => DockAttitude::Heading(h),
                    (None, None) => {
                        return Err(SetupError::Pilot(format!(
                            "items[{index}]: a dock needs heading_deg or side"
                        )))
                    }
                };
                Task::Dock {
                    x_m: pos[0],
                    y_m: pos[1],
                    attitude,
                }
            }
            Item::TakeOff => Task::TakeOff,
            Item::Explore => Task::Explore,
            Item::Hold { seconds } => Task::Hold { seconds: *seconds },
        });
    }
    Ok(out)
}
