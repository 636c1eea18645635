//! `mission = "FILE"`: a mission made in a ground station, read with [`mission::file`] — a
//! QGroundControl `.plan` (JSON) or a `QGC WPL 110` text file (`.waypoints`).
//!
//! ```toml
//! mission = "dock.plan"             # relative to the scenario file
//! geo_origin = [63.4389, 10.3996]   # lat, lon [deg] of the map's NED origin (x = y = 0)
//! wpl_home_line = true              # QGC WPL 110 only: line 0 is the home position
//! ```
//! The format is the extension's (`.plan`, `.waypoints`), else the content's (`{` → `.plan`,
//! `QGC WPL` → WPL). Global (lat / lon) items are placed on the map around `geo_origin`, which
//! defaults to the daemon's `ORIGIN_LAT` / `ORIGIN_LON` parameter defaults
//! ([`DEFAULT_GEO_ORIGIN_DEG`]), so a plan made in QGC against our SITL lands where it did
//! there. A `.plan`'s `plannedHomePosition` is not the origin: the daemon places uploads by its
//! ORIGIN_* parameters too, and QGC never uploads the planned home. Local-NED items need no
//! origin. Home (where a Return item goes) is the start pose, as the daemon's is where the boat
//! was armed. Fence and rally plans of a `.plan` are not used by the runner; each one present
//! becomes a note.

use super::fields::{bad, boolean, numbers, string};
use super::ScenarioError;
use mav_dialect::units;
use mission::file::{qgc_plan, wpl};
use mission::FlatEarth;
use serde::{Deserialize, Serialize};
use std::path::{Path, PathBuf};

/// The daemon's default geodetic origin, lat / lon [deg] (its `ORIGIN_LAT` / `ORIGIN_LON`
/// parameter defaults, checked against `autopilot::gcs::PARAMS` by a test).
pub const DEFAULT_GEO_ORIGIN_DEG: [f64; 2] = [63.4389, 10.3996];

/// Largest |latitude| accepted for `geo_origin` [deg]: the flat-earth placement degenerates at
/// the poles.
const MAX_ORIGIN_LAT_DEG: f64 = 85.0;

/// The file formats a scenario's `mission` can be in.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub enum MissionFormat {
    /// QGroundControl `.plan` (JSON).
    Plan,
    /// `QGC WPL 110` text (`.waypoints`).
    Wpl,
}

/// A mission read from a ground station's file, still as [`mission::Item`]s: the runner turns
/// them into pilot tasks with `autopilot::onboard::tasks::expand`, as the daemon does with an
/// uploaded mission.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct MissionFile {
    /// The file, resolved against the scenario's folder.
    pub path: PathBuf,
    /// Its format.
    pub format: MissionFormat,
    /// The mission items, in upload order.
    pub items: Vec<mission::Item>,
    /// Places global items: the map's NED origin (x = y = 0) on the WGS84 ellipsoid.
    pub geo_origin: FlatEarth,
    /// The file's home position, lat / lon [rad] (a `.plan`'s `plannedHomePosition`, a WPL
    /// home line), if any. Not used for placing; the runner notes one that lies off the map.
    pub home_rad: Option<[f64; 2]>,
    /// What the file holds that the runner does not carry out (fence, rally), in words.
    pub notes: Vec<String>,
}

impl MissionFile {
    /// The file name as errors and notes show it.
    #[must_use]
    pub fn display_name(&self) -> String {
        self.path.display().to_string()
    }
}

/// Reads `mission`, `geo_origin` and `wpl_home_line` of a scenario table; `Ok(None)` when there
/// is no `mission` key.
///
/// # Errors
/// [`ScenarioError::Field`] naming the key: a bad value, a file that cannot be read, a file
/// that is neither format, or the importer's reason (JSON path or line and field).
pub(crate) fn read(t: &toml::Table, base_dir: &Path) -> Result<Option<MissionFile>, ScenarioError> {
    let Some(m) = t.get("mission") else {
        for k in ["geo_origin", "wpl_home_line"] {
            if t.contains_key(k) {
                return Err(bad(
                    k,
                    "only applies to mission = \"FILE\"; inline [[items]] are local NED [m]",
                ));
            }
        }
        return Ok(None);
    };
    let name = string("mission", m)?;
    if name.trim().is_empty() {
        return Err(bad("mission", "must name a .plan or .waypoints file"));
    }
    let geo_origin = geo_origin(t)?;
    let path = base_dir.join(name);
    let shown = path.display().to_string();
    let text = std::fs::read_to_string(&path)
        .map_err(|e| bad("mission", format!("cannot read {shown}: {e}")))?;
    let format = format_of(&path, &text).ok_or_else(|| {
        bad(
            "mission",
            format!(
                "{shown}: neither a QGC .plan (JSON) nor a QGC WPL 110 file; its first line is {:?}",
                text.lines().next().unwrap_or("").trim()
            ),
        )
    })?;
    let home_line = t
        .get("wpl_home_line")
        .map(|v| boolean("wpl_home_line", v))
        .transpose()?;
    let mut notes = Vec::new();
    let (items, home) = match format {
        MissionFormat::Plan => {
            if home_line.is_some() {
                return Err(bad(
                    "wpl_home_line",
                    format!("only applies to QGC WPL 110 files; {shown} is a .plan"),
                ));
            }
            let p = qgc_plan::parse(&text).map_err(|e| bad("mission", format!("{shown}: {e}")))?;
            if !p.fence.is_empty() {
                notes.push(format!(
                    "{shown}: geoFence: {} fence item(s) not used (the runner has no geofence)",
                    p.fence.len()
                ));
            }
            if !p.rally.is_empty() {
                notes.push(format!(
                    "{shown}: rallyPoints: {} rally point(s) not used (the runner has no rally)",
                    p.rally.len()
                ));
            }
            (p.mission, p.home)
        }
        MissionFormat::Wpl => {
            let mode = if home_line.unwrap_or(true) {
                wpl::HomeLine::First
            } else {
                wpl::HomeLine::Absent
            };
            let w = wpl::parse(&text, mode).map_err(|e| bad("mission", format!("{shown}: {e}")))?;
            (w.items, w.home)
        }
    };
    if items.is_empty() {
        return Err(bad(
            "mission",
            format!("{shown}: the file holds no mission items"),
        ));
    }
    Ok(Some(MissionFile {
        path,
        format,
        items,
        geo_origin,
        home_rad: home.map(|h| [h.lat_rad, h.lon_rad]),
        notes,
    }))
}

/// `geo_origin` or the daemon's default.
fn geo_origin(t: &toml::Table) -> Result<FlatEarth, ScenarioError> {
    let [lat, lon] = match t.get("geo_origin") {
        None => DEFAULT_GEO_ORIGIN_DEG,
        Some(v) => numbers::<2>("geo_origin", v)?,
    };
    if lat.abs() > MAX_ORIGIN_LAT_DEG {
        return Err(bad(
            "geo_origin[0]",
            format!(
                "latitude must be within [-{MAX_ORIGIN_LAT_DEG}, {MAX_ORIGIN_LAT_DEG}] deg, found {lat}"
            ),
        ));
    }
    if lon.abs() > 180.0 {
        return Err(bad(
            "geo_origin[1]",
            format!("longitude must be within [-180, 180] deg, found {lon}"),
        ));
    }
    Ok(FlatEarth::new(
        units::deg_to_rad(lat),
        units::deg_to_rad(lon),
    ))
}

/// The format by extension, else by content.
fn format_of(path: &Path, text: &str) -> Option<MissionFormat> {
    match path.extension().and_then(|e| e.to_str()) {
        Some(e) if e.eq_ignore_ascii_case("plan") => return Some(MissionFormat::Plan),
        Some(e) if e.eq_ignore_ascii_case("waypoints") => return Some(MissionFormat::Wpl),
        _ => {}
    }
    let head = text.trim_start();
    if head.starts_with('{') {
        Some(MissionFormat::Plan)
    } else if head.starts_with("QGC WPL") {
        Some(MissionFormat::Wpl)
    } else {
        None
    }
}
