//! Scenarios as data: a TOML file naming the map, start pose, allocation mode, seed, sensor
//! noise, an optional current, "explore first", a mission and a time limit.
//!
//! ```toml
//! map = "harbour"            # bundled name, or a file (PNG / Moving AI .map / .txt)
//! resolution = 0.1           # m per cell (default: the bundled map's, 0.1 for files)
//! origin = [0.0, 0.0]        # south-west corner, m (default: the bundled map's, [0, 0])
//! start = [5.0, 3.0, 0.0]    # x m, y m, heading deg (default: the map's start pose)
//! mode = "fixed"             # fixed | 1 | 2 | 3 | 4
//! seed = 7
//! explore_first = false
//! time_limit_s = 600
//! mission = "dock.plan"      # a QGC .plan or QGC WPL 110 file, or instead inline [[items]]
//! geo_origin = [63.4389, 10.3996]  # lat, lon [deg] of x = y = 0 for the file's global items
//! current = [0.0, 0.0]       # water current, north / east [m/s]; only zero until the hull models it
//! pose = "truth"             # truth (noisy ground truth, default) | slam (lidar SLAM)
//! [noise]                    # optional; every key has the simulator's default
//! enabled = true
//! pose_sigma_m = 0.01
//! ```
//! File names (map, mission) are relative to the scenario file. Every error names the field.
//! Inline items are described in [`items`], mission files in [`mission_file`].

mod fields;
pub mod items;
pub mod mission_file;
pub mod pose_source;

pub use items::{Attitude, Item, Place, Side};
pub use mission_file::{MissionFile, MissionFormat, DEFAULT_GEO_ORIGIN_DEG};
pub use pose_source::PoseSource;

use autopilot::frames::PoseNed;
use fields::{bad, boolean, in_range, numbers, only_known, positive, string, table, unsigned};
use serde::{Deserialize, Serialize};
use std::path::{Path, PathBuf};

/// Errors from reading a scenario.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum ScenarioError {
    /// The file could not be read.
    #[error("cannot read scenario {path}: {source}")]
    Io {
        /// The file.
        path: String,
        /// The cause.
        source: std::io::Error,
    },
    /// The text is not TOML.
    #[error("scenario is not valid TOML: {0}")]
    Toml(String),
    /// A field is missing, of the wrong type or out of range.
    #[error("scenario field `{field}`: {reason}")]
    Field {
        /// The field, as a TOML path (`items[2].heading_deg`).
        field: String,
        /// What is wrong.
        reason: String,
    },
}

/// The allocation mode a scenario runs (thesis ch. 4): `fixed`, `1`, `2`, `3`, `4`.
pub use autopilot::allocation::Mode;

/// Which map to load.
#[derive(Debug, Clone, PartialEq, Eq, Serialize, Deserialize)]
pub enum MapSource {
    /// A map bundled with the autopilot crate (`harbour`, `basin`, `open`).
    Bundled(String),
    /// A map file, already resolved against the scenario's folder.
    File(PathBuf),
}

/// Sensor and pose noise (all on by default, at the simulator's defaults where `None`).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Noise {
    /// False turns every noise source off (perfect sensors, as in the thesis's simulations).
    pub enabled: bool,
    /// Lidar range noise σ [m].
    pub lidar_sigma_m: Option<f64>,
    /// Probability that a lidar beam returns nothing.
    pub lidar_dropout: Option<f64>,
    /// Ultrasonic range noise σ [m].
    pub ultrasonic_sigma_m: Option<f64>,
    /// Probability of a spurious ~10 cm ultrasonic reading (thesis sec. 6.3).
    pub ultrasonic_spurious: Option<f64>,
    /// Position measurement noise σ [m].
    pub pose_sigma_m: f64,
    /// Heading measurement noise σ [rad].
    pub pose_sigma_rad: f64,
}

impl Default for Noise {
    fn default() -> Self {
        Self {
            enabled: true,
            lidar_sigma_m: None,
            lidar_dropout: None,
            ultrasonic_sigma_m: None,
            ultrasonic_spurious: None,
            pose_sigma_m: 0.005,
            pose_sigma_rad: 0.3f64.to_radians(),
        }
    }
}

/// A parsed scenario.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Scenario {
    /// Name for reports (the file stem, or `"inline"`).
    pub name: String,
    /// The map.
    pub map: MapSource,
    /// Cell size [m]; `None`: the bundled map's own, or 0.1 for a file.
    pub resolution_m: Option<f64>,
    /// World position of the map's south-west corner, north / east [m]; `None`: the bundled
    /// map's own, or [0, 0] for a file.
    pub origin_ned: Option<[f64; 2]>,
    /// Start pose; `None` means the map's own start pose.
    pub start: Option<PoseNed>,
    /// Allocation mode.
    pub mode: Mode,
    /// Seed for every random source of the run.
    pub seed: u64,
    /// Explore the whole reachable water before the mission.
    pub explore_first: bool,
    /// Simulated time after which the run ends as a timeout [s].
    pub time_limit_s: f64,
    /// The inline mission (`[[items]]`), in order; empty when the mission is a file.
    pub items: Vec<Item>,
    /// The mission read from a `.plan` / `.waypoints` file (`mission = "FILE"`), if any.
    pub mission_file: Option<MissionFile>,
    /// Noise settings.
    pub noise: Noise,
    /// Water current in the NED frame, north / east [m/s].
    pub current_ned_mps: [f64; 2],
    /// Rate of the pose measurements given to the autopilot [Hz] (`pose = "truth"` only).
    pub pose_rate_hz: f64,
    /// Where the autopilot's pose measurements come from.
    #[serde(default)]
    pub pose: PoseSource,
}

const KEYS: [&str; 18] = [
    "map",
    "resolution",
    "origin",
    "start",
    "mode",
    "seed",
    "explore_first",
    "time_limit_s",
    "mission",
    "geo_origin",
    "wpl_home_line",
    "items",
    "noise",
    "current",
    "pose_rate_hz",
    "pose",
    "name",
    "description",
];

const NOISE_KEYS: [&str; 7] = [
    "enabled",
    "lidar_sigma_m",
    "lidar_dropout",
    "ultrasonic_sigma_m",
    "ultrasonic_spurious",
    "pose_sigma_m",
    "pose_sigma_deg",
];

impl Scenario {
    /// Reads and parses a scenario file; relative paths in it are resolved against its folder.
    ///
    /// # Errors
    /// [`ScenarioError`] naming the file or the field at fault.
    pub fn load(path: &Path) -> Result<Self, ScenarioError> {
        let text = std::fs::read_to_string(path).map_err(|source| ScenarioError::Io {
            path: path.display().to_string(),
            source,
        })?;
        let dir = path.parent().unwrap_or_else(|| Path::new("."));
        let mut s = Self::parse(&text, dir)?;
        if let Some(stem) = path.file_stem().and_then(|s| s.to_str()) {
            if s.name == "inline" {
                s.name = stem.to_string();
            }
        }
        Ok(s)
    }

    /// Parses scenario text; relative paths are resolved against `base_dir`.
    ///
    /// # Errors
    /// [`ScenarioError::Toml`] for bad syntax, [`ScenarioError::Field`] naming the field at fault.
    pub fn parse(text: &str, base_dir: &Path) -> Result<Self, ScenarioError> {
        let t: toml::Table = text.parse().map_err(|e: toml::de::Error| {
            ScenarioError::Toml(e.to_string().trim_end().to_string())
        })?;
        only_known("", &t, &KEYS)?;
        let get = |k: &str| t.get(k);
        let map_v =
            get("map").ok_or_else(|| bad("map", "missing: a bundled map name or a map file"))?;
        let map_s = string("map", map_v)?;
        if map_s.is_empty() {
            return Err(bad("map", "must not be empty"));
        }
        let map = if map_s.contains(['/', '\\', '.']) {
            MapSource::File(base_dir.join(map_s))
        } else {
            MapSource::Bundled(map_s.to_string())
        };
        let resolution_m = get("resolution")
            .map(|v| positive("resolution", v))
            .transpose()?;
        let origin_ned = get("origin")
            .map(|v| numbers::<2>("origin", v))
            .transpose()?;
        let start = get("start")
            .map(|v| numbers::<3>("start", v))
            .transpose()?
            .map(|[x, y, h]| PoseNed::new(x, y, h.to_radians()));
        let mode = match get("mode") {
            None => Mode::Fixed,
            Some(toml::Value::Integer(i)) => parse_mode(&i.to_string())?,
            Some(v) => parse_mode(string("mode", v)?)?,
        };
        let seed = get("seed")
            .map(|v| unsigned("seed", v))
            .transpose()?
            .unwrap_or(0);
        let explore_first = get("explore_first")
            .map(|v| boolean("explore_first", v))
            .transpose()?
            .unwrap_or(false);
        let time_limit_s = get("time_limit_s")
            .map(|v| positive("time_limit_s", v))
            .transpose()?
            .unwrap_or(600.0);
        let current_ned_mps = get("current")
            .map(|v| numbers::<2>("current", v))
            .transpose()?
            .unwrap_or([0.0, 0.0]);
        if current_ned_mps != [0.0, 0.0] {
            // The simulated hull (sim::hull) has no current term yet: refuse rather than ignore.
            return Err(bad(
                "current",
                "a water current is not modelled by the simulator yet; use [0, 0]",
            ));
        }
        let pose_rate_hz = get("pose_rate_hz")
            .map(|v| in_range("pose_rate_hz", v, 1.0, 100.0))
            .transpose()?
            .unwrap_or(20.0);
        let pose = pose_source::parse(get("pose"))?;
        let noise = match get("noise") {
            None => Noise::default(),
            Some(toml::Value::Boolean(b)) => Noise {
                enabled: *b,
                ..Noise::default()
            },
            Some(v) => parse_noise(table("noise", v)?)?,
        };
        let name = get("name")
            .map(|v| string("name", v).map(str::to_string))
            .transpose()?;
        if let Some(d) = get("description") {
            string("description", d)?;
        }
        if get("mission").is_some() && get("items").is_some() {
            return Err(bad(
                "items",
                "give either mission = \"FILE\" or [[items]], not both",
            ));
        }
        let mission_file = mission_file::read(&t, base_dir)?;
        let items = match get("items") {
            Some(v) => {
                let toml::Value::Array(a) = v else {
                    return Err(bad("items", "expected an array of tables ([[items]])"));
                };
                a.iter()
                    .enumerate()
                    .map(|(i, v)| items::parse_item(i, v))
                    .collect::<Result<Vec<_>, _>>()?
            }
            None => Vec::new(),
        };
        if items.is_empty() && mission_file.is_none() && !explore_first {
            return Err(bad(
                "items",
                "the scenario has nothing to do: give a mission, [[items]] or explore_first = true",
            ));
        }
        Ok(Self {
            name: name.unwrap_or_else(|| "inline".to_string()),
            map,
            resolution_m,
            origin_ned,
            start,
            mode,
            seed,
            explore_first,
            time_limit_s,
            items,
            mission_file,
            noise,
            current_ned_mps,
            pose_rate_hz,
            pose,
        })
    }
}

fn parse_mode(s: &str) -> Result<Mode, ScenarioError> {
    // Only the documented names: fixed, 1, 2, 3, 4.
    Mode::ALL
        .into_iter()
        .find(|m| m.name() == s.trim())
        .ok_or_else(|| bad("mode", format!("unknown mode {s:?} (fixed, 1, 2, 3 or 4)")))
}

fn parse_noise(t: &toml::Table) -> Result<Noise, ScenarioError> {
    only_known("noise", t, &NOISE_KEYS)?;
    let mut n = Noise::default();
    let opt = |k: &str, lo: f64, hi: f64| -> Result<Option<f64>, ScenarioError> {
        t.get(k)
            .map(|v| in_range(&format!("noise.{k}"), v, lo, hi))
            .transpose()
    };
    if let Some(v) = t.get("enabled") {
        n.enabled = boolean("noise.enabled", v)?;
    }
    n.lidar_sigma_m = opt("lidar_sigma_m", 0.0, 1.0)?;
    n.lidar_dropout = opt("lidar_dropout", 0.0, 1.0)?;
    n.ultrasonic_sigma_m = opt("ultrasonic_sigma_m", 0.0, 1.0)?;
    n.ultrasonic_spurious = opt("ultrasonic_spurious", 0.0, 1.0)?;
    if let Some(v) = opt("pose_sigma_m", 0.0, 1.0)? {
        n.pose_sigma_m = v;
    }
    if let Some(v) = t.get("pose_sigma_deg") {
        n.pose_sigma_rad = in_range("noise.pose_sigma_deg", v, 0.0, 45.0)?.to_radians();
    }
    Ok(n)
}

#[cfg(test)]
mod mission_tests;
#[cfg(test)]
mod tests;
