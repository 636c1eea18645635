//! The page state, rebuilt from the daemon's MAVLink alone, and its wire form for the page:
//! a binary map frame (header + one byte per cell: bits 0-3 the MAP_TILE cell value, bit 4 the
//! inflation overlay) and a JSON telemetry object.

use super::request::Bounds;
use crate::gcs::tiles::{Mirror, MirrorError};
use crate::gcs::Mode;
use mav_dialect::saucer::{MavMessage, MavResult, MAP_INFO_DATA};
use mav_dialect::tile;
use mav_dialect::units;
use std::collections::VecDeque;

/// Trail points kept (at 0.05 m spacing: 100 m of track).
pub const TRAIL_LEN: usize = 2000;
/// Minimum spacing of trail points [m].
pub const TRAIL_STEP_M: f64 = 0.05;
/// STATUSTEXT lines kept.
pub const LOG_LEN: usize = 200;
/// Bit of a map-frame cell set where the inflation overlay covers it.
pub const INFLATED_BIT: u8 = 0x10;
/// Map-frame header [bytes]: magic "MAP1", rows u16, cols u16, origin x f32, origin y f32,
/// resolution f32, revision u32 (little endian).
pub const MAP_HEADER: usize = 24;

/// One STATUSTEXT line.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct LogLine {
    /// MAV_SEVERITY value.
    pub severity: u8,
    /// The words.
    pub text: String,
}

/// The daemon's answer to our last command.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct Answer {
    /// MAV_CMD value.
    pub command: u32,
    /// True for MAV_RESULT_ACCEPTED.
    pub accepted: bool,
    /// MAV_RESULT name.
    pub result: String,
    /// The daemon's reason (the warning STATUSTEXT just before the ACK), empty if none.
    pub reason: String,
}

/// Everything the page shows except the cells.
#[derive(Debug, Clone, PartialEq, Default, serde::Serialize)]
pub struct Telemetry {
    /// Pose (x north, y east [m], heading [deg], clockwise from north), once known.
    pub pose: Option<[f64; 3]>,
    /// Trail, oldest first, [x, y] [m].
    pub trail: Vec<[f64; 2]>,
    /// Planned path [x, y] [m] (empty until the daemon streams one).
    pub path: Vec<[f64; 2]>,
    /// Mode name, "" until the first HEARTBEAT.
    pub mode: String,
    /// Mission item being executed and the item count (MISSION_CURRENT).
    pub mission: Option<[u16; 2]>,
    /// Newest last.
    pub log: Vec<LogLine>,
    /// Number of log lines ever received (so the page knows which ones are new).
    pub log_total: u64,
    /// Answer to the last command.
    pub answer: Option<Answer>,
    /// Heard from the daemon at least once.
    pub connected: bool,
    /// Berth markers [x, y [m], heading [deg]] and names (from the view's `--map`).
    pub berths: Vec<([f64; 3], String)>,
    /// Browser requests that became commands.
    pub requests_accepted: u64,
    /// Browser texts and frames dropped (never sent to the daemon).
    pub requests_dropped: u64,
}

/// The view's state.
#[derive(Debug, Clone, Default)]
pub struct ViewModel {
    /// Map rebuilt from tiles.
    pub mirror: Mirror,
    info: Option<MAP_INFO_DATA>,
    trail: VecDeque<[f64; 2]>,
    log: VecDeque<LogLine>,
    log_total: u64,
    pending_text: String,
    last_warning: String,
    tel: Telemetry,
    /// Tiles that failed to apply (counted, not fatal).
    pub bad_tiles: u64,
    map_dirty: bool,
}

impl ViewModel {
    /// Applies one message from the daemon.
    pub fn apply(&mut self, msg: &MavMessage) {
        self.tel.connected = true;
        match msg {
            MavMessage::MAP_INFO(i) => {
                self.mirror.apply_info(i);
                self.info = Some(i.clone());
                self.map_dirty = true;
            }
            MavMessage::MAP_TILE(t) => match self.mirror.apply_tile(t) {
                Ok(()) => self.map_dirty = true,
                Err(MirrorError::NoInfo | MirrorError::OutOfMap(..) | MirrorError::Data(_)) => {
                    self.bad_tiles += 1;
                }
            },
            MavMessage::HEARTBEAT(h) => {
                self.tel.mode = Mode::from_custom_mode(h.custom_mode).map_or_else(
                    || format!("mode {}", h.custom_mode),
                    |m| m.name().to_owned(),
                );
            }
            MavMessage::LOCAL_POSITION_NED(p) => {
                let heading = self.tel.pose.map_or(0.0, |q| q[2]);
                self.set_pose(f64::from(p.x), f64::from(p.y), heading);
            }
            MavMessage::ATTITUDE(a) => {
                // ATTITUDE.yaw is clockwise from north in NED; shown as a 0..360 heading.
                let deg = units::rad_to_deg(f64::from(a.yaw)).rem_euclid(360.0);
                if let Some(p) = self.tel.pose.as_mut() {
                    p[2] = deg;
                } else {
                    self.tel.pose = Some([f64::NAN, f64::NAN, deg]);
                }
            }
            MavMessage::MISSION_CURRENT(m) => self.tel.mission = Some([m.seq, m.total]),
            MavMessage::MAP_PATH(t) => {
                let n = usize::from(t.count).min(t.x.len());
                self.tel.path = (0..n)
                    .map(|i| [f64::from(t.x[i]), f64::from(t.y[i])])
                    .filter(|p| p[0].is_finite() && p[1].is_finite())
                    .collect();
            }
            MavMessage::STATUSTEXT(s) => self.status_text(s),
            MavMessage::COMMAND_ACK(a) => {
                let accepted = a.result == MavResult::MAV_RESULT_ACCEPTED;
                self.tel.answer = Some(Answer {
                    command: a.command as u32,
                    accepted,
                    result: format!("{:?}", a.result),
                    reason: if accepted {
                        String::new()
                    } else {
                        std::mem::take(&mut self.last_warning)
                    },
                });
            }
            _ => {}
        }
    }

    fn set_pose(&mut self, x: f64, y: f64, heading_deg: f64) {
        if !(x.is_finite() && y.is_finite()) {
            return;
        }
        self.tel.pose = Some([x, y, heading_deg]);
        let far = self
            .trail
            .back()
            .is_none_or(|b| (b[0] - x).hypot(b[1] - y) >= TRAIL_STEP_M);
        if far {
            if self.trail.len() == TRAIL_LEN {
                self.trail.pop_front();
            }
            self.trail.push_back([x, y]);
        }
    }

    /// STATUSTEXT, joining chunks that share a non-zero id (a chunk shorter than 50 ends it).
    fn status_text(&mut self, s: &mav_dialect::saucer::STATUSTEXT_DATA) {
        let raw = s.text.to_str().unwrap_or("");
        let part = raw.trim_end_matches('\0');
        self.pending_text.push_str(part);
        if s.id != 0 && part.len() >= 50 && self.pending_text.len() < 1024 {
            return;
        }
        let text = std::mem::take(&mut self.pending_text);
        let severity = s.severity as u8;
        // Status lines the daemon sends on its own (link and loop health, failsafes) are never
        // the reason for a refused command, even when they land just before its ACK.
        const STATUS: [&str; 6] = [
            "Control:",
            "Failsafe:",
            "Boat link:",
            "Lidar",
            "Pose:",
            "Explore:",
        ];
        if severity <= 4 && !STATUS.iter().any(|p| text.starts_with(p)) {
            // The reason may come just before or just after the refused COMMAND_ACK.
            match self.tel.answer.as_mut() {
                Some(a) if !a.accepted && a.reason.is_empty() => a.reason.clone_from(&text),
                _ => self.last_warning.clone_from(&text),
            }
        }
        if self.log.len() == LOG_LEN {
            self.log.pop_front();
        }
        self.log.push_back(LogLine { severity, text });
        self.log_total += 1;
    }

    /// The map bounds for validating clicks, once a MAP_INFO arrived.
    #[must_use]
    pub fn bounds(&self) -> Option<Bounds> {
        let i = self.info.as_ref()?;
        let res = f64::from(i.resolution);
        let o = [f64::from(i.origin_x), f64::from(i.origin_y)];
        Some(Bounds {
            min_ned_m: o,
            max_ned_m: [
                o[0] + f64::from(i.rows) * res,
                o[1] + f64::from(i.cols) * res,
            ],
        })
    }

    /// Sets the berth markers.
    pub fn set_berths(&mut self, berths: Vec<([f64; 3], String)>) {
        self.tel.berths = berths;
    }

    /// Sets the browser-input counters shown on the page.
    pub fn set_input_stats(&mut self, s: &super::request::InputStats) {
        self.tel.requests_accepted = s.accepted;
        self.tel.requests_dropped = s.rejected + s.bad_frames;
    }

    /// True (once) when the map changed since the last call.
    pub fn take_map_dirty(&mut self) -> bool {
        std::mem::take(&mut self.map_dirty)
    }

    /// The binary map frame for the page, `None` before MAP_INFO. Cells inflated within
    /// `inflation_m` of an occupied cell (either layer) get [`INFLATED_BIT`] (thesis sec. 5.3.3).
    #[must_use]
    pub fn map_frame(&self, inflation_m: f64) -> Option<Vec<u8>> {
        let i = self.info.as_ref()?;
        let (rows, cols) = self.mirror.size;
        let mut out = Vec::with_capacity(MAP_HEADER + rows * cols);
        out.extend_from_slice(b"MAP1");
        out.extend_from_slice(&i.rows.to_le_bytes());
        out.extend_from_slice(&i.cols.to_le_bytes());
        out.extend_from_slice(&i.origin_x.to_le_bytes());
        out.extend_from_slice(&i.origin_y.to_le_bytes());
        out.extend_from_slice(&i.resolution.to_le_bytes());
        out.extend_from_slice(&self.mirror.revision.to_le_bytes());
        let res = f64::from(i.resolution);
        let r_cells = if res > 0.0 && inflation_m.is_finite() {
            (inflation_m / res).clamp(0.0, 32.0)
        } else {
            0.0
        };
        let inflated = inflate(&self.mirror.cells, rows, cols, r_cells);
        out.extend(
            self.mirror
                .cells
                .iter()
                .zip(&inflated)
                .map(|(&c, &f)| (c & 0x0F) | if f { INFLATED_BIT } else { 0 }),
        );
        Some(out)
    }

    /// The telemetry object for the page.
    #[must_use]
    pub fn telemetry(&self) -> Telemetry {
        let mut t = self.tel.clone();
        t.trail = self.trail.iter().copied().collect();
        t.log = self.log.iter().cloned().collect();
        t.log_total = self.log_total;
        if let Some(p) = t.pose {
            if !p[0].is_finite() {
                t.pose = None;
            }
        }
        t
    }
}

/// True where a cell value is occupied in either layer (RESERVED counts as occupied).
#[must_use]
pub fn occupied(value: u8) -> bool {
    let (l, p) = tile::cell_layers(value);
    l >= 2 || p >= 2
}

/// Cells within `r_cells` (Euclidean, cell centres) of an occupied cell, occupied ones included.
#[must_use]
pub fn inflate(cells: &[u8], rows: usize, cols: usize, r_cells: f64) -> Vec<bool> {
    let mut out = vec![false; cells.len()];
    if cells.len() != rows * cols {
        return out;
    }
    let r = r_cells.floor() as isize;
    let r2 = r_cells * r_cells;
    let offsets: Vec<(isize, isize)> = (-r..=r)
        .flat_map(|dr| (-r..=r).map(move |dc| (dr, dc)))
        .filter(|&(dr, dc)| ((dr * dr + dc * dc) as f64) <= r2)
        .collect();
    for row in 0..rows {
        for col in 0..cols {
            if !occupied(cells[row * cols + col]) {
                continue;
            }
            for &(dr, dc) in &offsets {
                let (rr, cc) = (row as isize + dr, col as isize + dc);
                if rr >= 0 && cc >= 0 && (rr as usize) < rows && (cc as usize) < cols {
                    out[rr as usize * cols + cc as usize] = true;
                }
            }
        }
    }
    out
}
