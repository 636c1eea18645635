//! QGroundControl `.plan` files (JSON, `fileType` "Plan", version 1): mission `SimpleItem`s,
//! `geoFence` polygons and circles (version 2), `rallyPoints` (version 2) and
//! `plannedHomePosition`. NaN parameters are `null`. As in QGC, `doJumpId` is 1-based (home is 0)
//! and a DO_JUMP's param1 names the target's `doJumpId`. Fence and rally positions are global
//! only; fence items come back as MAV_FRAME_GLOBAL, polygons before circles, group 0, and rally
//! points as MAV_FRAME_GLOBAL_RELATIVE_ALT (what the format can hold).

use super::wpl::Home;
use super::{decode_all, encode_all, FileItem};
use crate::item::{Item, Position};
use crate::wire::{cmd, frame, MissionType};
use mav_dialect::units;
use serde_json::{json, Map, Value};

/// The three plans of a `.plan` file and its planned home.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct PlanFile {
    /// Mission items.
    pub mission: Vec<Item>,
    /// Fence items (polygon vertices, circles).
    pub fence: Vec<Item>,
    /// Rally points.
    pub rally: Vec<Item>,
    /// `mission.plannedHomePosition`.
    pub home: Option<Home>,
}

/// Why a `.plan` file could not be read or written; names the JSON path of the field.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum PlanError {
    /// Not JSON.
    #[error("line {line}, column {column}: {message}")]
    Json {
        /// 1-based line.
        line: usize,
        /// 1-based column.
        column: usize,
        /// What the parser says.
        message: String,
    },
    /// A field missing or of the wrong kind.
    #[error("{path}: {message}")]
    Field {
        /// JSON path, e.g. `mission.items[2].params[4]`.
        path: String,
        /// What was expected.
        message: String,
    },
    /// An item MAVLink would refuse, or one the format cannot hold on export.
    #[error("{path}: {reason}")]
    Item {
        /// JSON path of the item.
        path: String,
        /// Why.
        reason: String,
    },
}

fn field(path: &str, message: impl Into<String>) -> PlanError {
    PlanError::Field {
        path: path.to_string(),
        message: message.into(),
    }
}

fn get<'a>(obj: &'a Map<String, Value>, path: &str, key: &str) -> Result<&'a Value, PlanError> {
    obj.get(key).ok_or_else(|| {
        let full = if path.is_empty() {
            key.to_string()
        } else {
            format!("{path}.{key}")
        };
        field(&full, "missing")
    })
}

fn object<'a>(v: &'a Value, path: &str) -> Result<&'a Map<String, Value>, PlanError> {
    v.as_object()
        .ok_or_else(|| field(path, "expected an object"))
}

fn array<'a>(v: &'a Value, path: &str) -> Result<&'a Vec<Value>, PlanError> {
    v.as_array().ok_or_else(|| field(path, "expected an array"))
}

fn number(v: &Value, path: &str) -> Result<f64, PlanError> {
    v.as_f64()
        .ok_or_else(|| field(path, format!("expected a number, found {v}")))
}

fn uint(v: &Value, path: &str, max: u64) -> Result<u64, PlanError> {
    v.as_u64()
        .filter(|n| *n <= max)
        .ok_or_else(|| field(path, format!("expected an integer 0..={max}, found {v}")))
}

/// Numbers of a fixed-length array (`null` → NaN when `nullable`).
fn numbers<const N: usize>(v: &Value, path: &str, nullable: bool) -> Result<[f64; N], PlanError> {
    let a = array(v, path)?;
    if a.len() != N {
        return Err(field(
            path,
            format!("expected {N} values, found {}", a.len()),
        ));
    }
    let mut out = [0.0; N];
    for (i, (slot, x)) in out.iter_mut().zip(a).enumerate() {
        *slot = if nullable && x.is_null() {
            f64::NAN
        } else {
            number(x, &format!("{path}[{i}]"))?
        };
    }
    Ok(out)
}

/// Parses a QGC `.plan` file.
///
/// # Errors
/// [`PlanError`] naming the JSON path (or line and column for malformed JSON).
pub fn parse(text: &str) -> Result<PlanFile, PlanError> {
    let root: Value = serde_json::from_str(text).map_err(|e| PlanError::Json {
        line: e.line(),
        column: e.column(),
        message: e.to_string(),
    })?;
    let root = object(&root, "(root)")?;
    if get(root, "", "fileType")?.as_str() != Some("Plan") {
        return Err(field("fileType", "expected \"Plan\""));
    }
    if get(root, "", "version")?.as_u64() != Some(1) {
        return Err(field("version", "expected 1"));
    }
    let mission = object(get(root, "", "mission")?, "mission")?;
    let mut out = PlanFile::default();
    if let Some(h) = mission.get("plannedHomePosition").filter(|v| !v.is_null()) {
        let [lat, lon, alt] = numbers::<3>(h, "mission.plannedHomePosition", false)?;
        out.home = Some(home(lat, lon, alt).ok_or_else(|| {
            field(
                "mission.plannedHomePosition",
                "not a valid latitude / longitude",
            )
        })?);
    }
    let items = array(get(mission, "mission", "items")?, "mission.items")?;
    let mut rows = Vec::with_capacity(items.len());
    let mut jump_ids = Vec::with_capacity(items.len());
    for (i, it) in items.iter().enumerate() {
        let path = format!("mission.items[{i}]");
        let o = object(it, &path)?;
        let kind = get(o, &path, "type")?;
        if kind.as_str() != Some("SimpleItem") {
            return Err(PlanError::Item {
                path,
                reason: format!("item type {kind} is not supported; only \"SimpleItem\""),
            });
        }
        let autocontinue = get(o, &path, "autoContinue")?
            .as_bool()
            .ok_or_else(|| field(&format!("{path}.autoContinue"), "expected true or false"))?;
        rows.push(FileItem {
            frame: uint(get(o, &path, "frame")?, &format!("{path}.frame"), 255)? as u8,
            command: uint(
                get(o, &path, "command")?,
                &format!("{path}.command"),
                65_535,
            )? as u16,
            autocontinue,
            params: numbers::<7>(get(o, &path, "params")?, &format!("{path}.params"), true)?,
        });
        jump_ids.push(o.get("doJumpId").and_then(Value::as_u64));
    }
    // DO_JUMP names the target's doJumpId; turn it into the vehicle's sequence number.
    for row in rows.iter_mut().filter(|r| r.command == cmd::DO_JUMP) {
        let target = row.params[0];
        let seq = jump_ids
            .iter()
            .position(|id| id.is_some_and(|id| id as f64 == target));
        row.params[0] = seq.map_or(target - 1.0, |s| s as f64);
    }
    out.mission =
        decode_all(&rows, MissionType::Mission).map_err(|(i, reason)| PlanError::Item {
            path: format!("mission.items[{i}]"),
            reason,
        })?;
    if let Some(fence) = root.get("geoFence") {
        out.fence = parse_fence(object(fence, "geoFence")?)?;
    }
    if let Some(rally) = root.get("rallyPoints") {
        let rally = object(rally, "rallyPoints")?;
        let points = array(get(rally, "rallyPoints", "points")?, "rallyPoints.points")?;
        let mut rows = Vec::with_capacity(points.len());
        for (i, p) in points.iter().enumerate() {
            let [lat, lon, alt] = numbers::<3>(p, &format!("rallyPoints.points[{i}]"), false)?;
            rows.push(geo_row(
                frame::GLOBAL_RELATIVE_ALT,
                cmd::NAV_RALLY_POINT,
                0.0,
                lat,
                lon,
                alt,
            ));
        }
        out.rally =
            decode_all(&rows, MissionType::Rally).map_err(|(i, reason)| PlanError::Item {
                path: format!("rallyPoints.points[{i}]"),
                reason,
            })?;
    }
    Ok(out)
}

fn home(lat: f64, lon: f64, alt_m: f64) -> Option<Home> {
    let rad = |d: f64| units::deg_to_deg_e7(d).map(units::deg_e7_to_rad);
    Some(Home {
        lat_rad: rad(lat)?,
        lon_rad: rad(lon)?,
        alt_m,
    })
}

fn geo_row(frame_id: u8, command: u16, param1: f64, lat: f64, lon: f64, alt: f64) -> FileItem {
    FileItem {
        frame: frame_id,
        command,
        autocontinue: true,
        params: [param1, 0.0, 0.0, 0.0, lat, lon, alt],
    }
}

fn parse_fence(fence: &Map<String, Value>) -> Result<Vec<Item>, PlanError> {
    if get(fence, "geoFence", "version")?.as_u64() != Some(2) {
        return Err(field(
            "geoFence.version",
            "expected 2 (polygons and circles)",
        ));
    }
    let mut rows = Vec::new();
    let mut paths = Vec::new();
    let empty = Vec::new();
    let polygons = fence
        .get("polygons")
        .map_or(Ok(&empty), |v| array(v, "geoFence.polygons"))?;
    for (i, p) in polygons.iter().enumerate() {
        let path = format!("geoFence.polygons[{i}]");
        let o = object(p, &path)?;
        let inclusion = get(o, &path, "inclusion")?
            .as_bool()
            .ok_or_else(|| field(&format!("{path}.inclusion"), "expected true or false"))?;
        let vertices = array(get(o, &path, "polygon")?, &format!("{path}.polygon"))?;
        let command = if inclusion {
            cmd::NAV_FENCE_POLYGON_VERTEX_INCLUSION
        } else {
            cmd::NAV_FENCE_POLYGON_VERTEX_EXCLUSION
        };
        for (k, v) in vertices.iter().enumerate() {
            let vpath = format!("{path}.polygon[{k}]");
            let [lat, lon] = numbers::<2>(v, &vpath, false)?;
            rows.push(geo_row(
                frame::GLOBAL,
                command,
                vertices.len() as f64,
                lat,
                lon,
                0.0,
            ));
            paths.push(vpath);
        }
    }
    let circles = fence
        .get("circles")
        .map_or(Ok(&empty), |v| array(v, "geoFence.circles"))?;
    for (i, c) in circles.iter().enumerate() {
        let path = format!("geoFence.circles[{i}]");
        let o = object(c, &path)?;
        let inclusion = get(o, &path, "inclusion")?
            .as_bool()
            .ok_or_else(|| field(&format!("{path}.inclusion"), "expected true or false"))?;
        let circle = object(get(o, &path, "circle")?, &format!("{path}.circle"))?;
        let [lat, lon] = numbers::<2>(
            get(circle, &path, "center")?,
            &format!("{path}.circle.center"),
            false,
        )?;
        let radius = number(
            get(circle, &path, "radius")?,
            &format!("{path}.circle.radius"),
        )?;
        let command = if inclusion {
            cmd::NAV_FENCE_CIRCLE_INCLUSION
        } else {
            cmd::NAV_FENCE_CIRCLE_EXCLUSION
        };
        rows.push(geo_row(frame::GLOBAL, command, radius, lat, lon, 0.0));
        paths.push(path);
    }
    let items = decode_all(&rows, MissionType::Fence).map_err(|(i, reason)| PlanError::Item {
        path: paths.get(i).cloned().unwrap_or_default(),
        reason,
    })?;
    let v = crate::validate::Validator::new();
    v.check_plan(MissionType::Fence, &items)
        .map_err(|r| PlanError::Item {
            path: "geoFence".into(),
            reason: r.to_string(),
        })?;
    Ok(items)
}

fn lat_lon_deg(position: Position, path: &str) -> Result<(f64, f64, f64), PlanError> {
    match position {
        Position::Global {
            lat_rad,
            lon_rad,
            alt_m,
            ..
        } => {
            let deg = |r: f64| units::rad_to_deg_e7(r).map_or(0.0, units::deg_e7_to_deg);
            Ok((deg(lat_rad), deg(lon_rad), super::short(alt_m as f32)))
        }
        Position::LocalNed { .. } => Err(PlanError::Item {
            path: path.to_string(),
            reason:
                "a LOCAL_NED position cannot be stored here; .plan fence and rally items are global"
                    .into(),
        }),
    }
}

/// Writes a QGC `.plan` file.
///
/// # Errors
/// [`PlanError::Item`] for a fence or rally item the format cannot hold (a local position).
pub fn emit(plan: &PlanFile) -> Result<String, PlanError> {
    let mut rows = encode_all(&plan.mission, MissionType::Mission);
    let items: Vec<Value> = rows
        .iter_mut()
        .enumerate()
        .map(|(i, r)| {
            r.shift_jump(1.0);
            let params: Vec<Value> = r
                .params
                .iter()
                .map(|p| if p.is_nan() { Value::Null } else { json!(p) })
                .collect();
            json!({"type": "SimpleItem", "autoContinue": r.autocontinue, "command": r.command,
                   "doJumpId": i + 1, "frame": r.frame, "params": params})
        })
        .collect();
    let mut polygons = Vec::new();
    let mut circles = Vec::new();
    let mut current: Option<(bool, Vec<Value>)> = None;
    for (i, item) in plan.fence.iter().enumerate() {
        let path = format!("fence item {i}");
        match *item {
            Item::FenceVertex {
                inclusion,
                vertex_count,
                position,
                ..
            } => {
                let (lat, lon, _) = lat_lon_deg(position, &path)?;
                let run = current.get_or_insert_with(|| (inclusion, Vec::new()));
                run.1.push(json!([lat, lon]));
                if run.1.len() >= usize::from(vertex_count) {
                    if let Some((inclusion, polygon)) = current.take() {
                        polygons.push(
                            json!({"version": 1, "inclusion": inclusion, "polygon": polygon}),
                        );
                    }
                }
            }
            Item::FenceCircle {
                inclusion,
                radius_m,
                position,
                ..
            } => {
                let (lat, lon, _) = lat_lon_deg(position, &path)?;
                circles.push(json!({"version": 1, "inclusion": inclusion,
                    "circle": {"center": [lat, lon], "radius": super::short(radius_m as f32)}}));
            }
            _ => {
                return Err(PlanError::Item {
                    path,
                    reason: format!("a {} is not a fence item", item.noun()),
                })
            }
        }
    }
    let mut points = Vec::new();
    for (i, item) in plan.rally.iter().enumerate() {
        let path = format!("rally item {i}");
        let position = item.position().ok_or_else(|| PlanError::Item {
            path: path.clone(),
            reason: "no position".into(),
        })?;
        let (lat, lon, alt) = lat_lon_deg(position, &path)?;
        points.push(json!([lat, lon, alt]));
    }
    let home = plan.home.map_or(Value::Null, |h| {
        let deg = |r: f64| units::rad_to_deg_e7(r).map_or(0.0, units::deg_e7_to_deg);
        json!([deg(h.lat_rad), deg(h.lon_rad), h.alt_m])
    });
    let doc = json!({
        "fileType": "Plan",
        "groundStation": "saucer",
        "version": 1,
        // firmwareType MAV_AUTOPILOT_GENERIC (0), vehicleType MAV_TYPE_SURFACE_BOAT (11).
        "mission": {"version": 2, "firmwareType": 0, "vehicleType": 11, "cruiseSpeed": 0.5,
                    "hoverSpeed": 0.5, "plannedHomePosition": home, "items": items},
        "geoFence": {"version": 2, "polygons": polygons, "circles": circles},
        "rallyPoints": {"version": 2, "points": points},
    });
    serde_json::to_string_pretty(&doc).map_err(|e| PlanError::Json {
        line: 0,
        column: 0,
        message: e.to_string(),
    })
}
