//! [`Gcs`]: the ground-station link as a sans-IO core. Frames and the time go in
//! ([`Gcs::handle`], [`Gcs::poll`]), messages to broadcast come out, [`Gcs::poll_at`] says when to
//! call again. It answers QGC's connect sequence (PROTOCOL.md), serves parameters, commands,
//! missions (through `mission::Server`), telemetry at settable rates and map tiles.

// SET_GPS_GLOBAL_ORIGIN and SET_MODE are deprecated upstream but still sent by QGC and MAVProxy.
#![allow(deprecated)]

use super::failsafe::{Action as FsAction, Failsafes, Settings as FsSettings};
use super::frame::{DecodeStats, Frame, Outbound};
use super::modes::Mode;
use super::params::{ParamDef, ParamError, Params};
use super::signing_link::{Admission, LinkSigning};
use super::streams::{id, Streams};
use super::telemetry::{self as tm, Origin};
use super::tiles::{TileSource, TileSync};
use super::vehicle::{Vehicle, VehicleCommand, VehicleEvent};
use super::{mission_link, raw};
use mav_dialect::saucer::*;
use mav_dialect::units;
use mission::wire::{MissionType, Peer};
use mission::{
    FlatEarth, MapQuery, Output, Plans, PointNed, ProtocolConfig, Server, ValidationConfig,
    Validator,
};
use std::collections::VecDeque;
use std::time::Duration;

/// Our component id: QGC only takes position and home from component 1 (PROTOCOL.md).
pub const COMPONENT_ID: u8 = 1;
/// Time between two PARAM_VALUEs of a list (paced, not one burst).
pub const PARAM_PACE: Duration = Duration::from_millis(5);

/// The link's own parameters.
pub const PARAMS: &[ParamDef] = &[
    ParamDef::new(
        "SYSID_THISMAV",
        1.0,
        1.0,
        255.0,
        "MAVLink system id of the boat",
    ),
    ParamDef::new(
        "ORIGIN_LAT",
        63.4389,
        -90.0,
        90.0,
        "latitude of the local origin [deg]",
    ),
    ParamDef::new(
        "ORIGIN_LON",
        10.3996,
        -180.0,
        180.0,
        "longitude of the local origin [deg]",
    ),
    ParamDef::new(
        "ORIGIN_ALT",
        0.0,
        -500.0,
        9000.0,
        "altitude of the local origin AMSL [m]",
    ),
    ParamDef::new(
        "MAP_TILE_BPS",
        2880.0,
        0.0,
        1.0e6,
        "map tile budget [bytes/s]; 2880 = 50 % of 57 600 baud",
    ),
    ParamDef::new(
        "MAP_SYNC_S",
        60.0,
        0.0,
        3600.0,
        "period of full map syncs [s], 0 = on request only",
    ),
    ParamDef::new(
        "DOCK_LASTWP",
        1.0,
        0.0,
        1.0,
        "1: a final waypoint with a yaw is a dock",
    ),
    ParamDef::new(
        "DOCK_MARGIN",
        0.1,
        0.0,
        2.0,
        "hull clearance a berth must keep [m]",
    ),
    ParamDef::new(
        "DOCK_QUAY_DIST",
        1.0,
        0.0,
        10.0,
        "how far a side dock's quay may be [m]",
    ),
    ParamDef::new(
        "SIGN_TLM_OPEN",
        1.0,
        0.0,
        1.0,
        "with a signing key: 1 sends telemetry to every peer, 0 only to peers that sent a signed frame",
    ),
    ParamDef::new(
        "FS_GCS_ENABLE",
        1.0,
        0.0,
        1.0,
        "1: act when the ground station's heartbeat is lost",
    ),
    ParamDef::new(
        "FS_GCS_TIMEOUT",
        5.0,
        1.0,
        120.0,
        "ground station silent this long is lost [s]",
    ),
    ParamDef::new(
        "FS_ACTION",
        2.0,
        0.0,
        2.0,
        "ground station lost: 0 continue, 1 return, 2 hold",
    ),
    ParamDef::new(
        "BATT_LOW_VOLT",
        10.5,
        0.0,
        30.0,
        "low battery below this [V] (3S pack, 11.1 V nominal); 0 off",
    ),
    ParamDef::new(
        "BATT_CRT_VOLT",
        9.9,
        0.0,
        30.0,
        "critical battery below this [V]; 0 off",
    ),
    ParamDef::new(
        "BATT_FS_LOW_ACT",
        1.0,
        0.0,
        2.0,
        "low battery: 0 warn, 1 return, 2 hold",
    ),
    ParamDef::new(
        "BATT_FS_CRT_ACT",
        2.0,
        0.0,
        2.0,
        "critical battery: 0 warn, 1 return, 2 hold",
    ),
    ParamDef::new(
        "PRX_STOP_DIST",
        0.5,
        0.0,
        1.0,
        "an ultrasonic reading nearer than this ahead stops the boat and replans [m]; 0 off; at most the proximity layer's 1 m, so the obstacle is in the map",
    ),
    ParamDef::new(
        "POSE_SOURCE",
        0.0,
        0.0,
        1.0,
        "pose from 0: external positioning over MAVLink (ODOMETRY, VISION_POSITION_ESTIMATE, ATT_POS_MOCAP), 1: lidar SLAM (external poses ignored)",
    ),
    ParamDef::new(
        "MIS_MAX_ITEMS",
        1000.0,
        1.0,
        65535.0,
        "most items in one plan",
    ),
];

/// What the shell must write to disk after a call.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Persist {
    /// Parameter file text, if a value changed.
    pub params: Option<String>,
    /// The plans, if one changed.
    pub plans: Option<Plans>,
    /// The signing state file's text, if the key changed.
    pub signing: Option<String>,
}

/// Counters the link reports (nothing is dropped silently).
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct LinkStats {
    /// Frames addressed to another system or component.
    pub not_for_us: u64,
    /// Commands answered with MAV_RESULT_UNSUPPORTED.
    pub unsupported: u64,
    /// PARAM_SET / READ refused.
    pub param_errors: u64,
    /// External pose messages handed to the vehicle.
    pub poses: u64,
    /// External pose messages refused (wrong frame, not finite).
    pub poses_refused: u64,
    /// Decoder counters of every transport, summed by the shell.
    pub decode: DecodeStats,
    /// The control cycle's timing, set by the shell after every cycle.
    pub cycle: super::cycle::CycleReport,
    /// Queue and socket drops, counted by the shell.
    pub queues: super::health::QueueDrops,
    /// The pose source's state, set by the shell every control cycle.
    pub pose: super::pose_health::PoseHealth,
}

/// What the core needs from the rest of the daemon on each call.
pub struct Context<'a> {
    /// The vehicle.
    pub vehicle: &'a mut dyn Vehicle,
    /// The map for mission validation, if one is loaded.
    pub map: Option<&'a dyn MapQuery>,
    /// The map to send as tiles, if one is loaded.
    pub tiles: Option<&'a dyn TileSource>,
}

/// The GCS link core.
pub struct Gcs {
    pub(super) params: Params,
    pub(super) streams: Streams,
    pub(super) server: Server,
    pub(super) tiles: TileSync,
    pub(super) home: PointNed,
    pub(super) param_queue: VecDeque<usize>,
    next_param: Duration,
    pub(super) out: Vec<Outbound>,
    last_mode: Option<Mode>,
    text_id: u16,
    pub(super) persist: Persist,
    failsafes: Failsafes,
    pub(super) signing: LinkSigning,
    /// Counters.
    pub stats: LinkStats,
}

impl Gcs {
    /// A link serving `params` (which must hold [`PARAMS`]; add them with
    /// `params.register_all(PARAMS)`) and `plans`, with home at `home`.
    ///
    /// # Errors
    /// [`ParamError::Unknown`] if a link parameter is missing.
    pub fn new(params: Params, plans: Plans, home: PointNed) -> Result<Self, ParamError> {
        for d in PARAMS {
            if params.get(d.name).is_none() {
                return Err(ParamError::Unknown(d.name.to_owned()));
            }
        }
        Ok(Self {
            params,
            streams: Streams::new(),
            server: Server::new(plans, ProtocolConfig::default()),
            tiles: TileSync::default(),
            home,
            param_queue: VecDeque::new(),
            next_param: Duration::ZERO,
            out: Vec::new(),
            last_mode: None,
            text_id: 0,
            persist: Persist::default(),
            failsafes: Failsafes::default(),
            signing: LinkSigning::default(),
            stats: LinkStats::default(),
        })
    }

    pub(super) fn param(&self, name: &str) -> f64 {
        self.params.get(name).unwrap_or(0.0)
    }

    /// Our MAVLink system id (parameter SYSID_THISMAV).
    #[must_use]
    pub fn system_id(&self) -> u8 {
        self.param("SYSID_THISMAV").clamp(1.0, 255.0) as u8
    }

    /// The parameters.
    #[must_use]
    pub fn params(&self) -> &Params {
        &self.params
    }

    /// The stored plans.
    #[must_use]
    pub fn plans(&self) -> Plans {
        self.server.plans()
    }

    /// The geodetic origin from the ORIGIN_* parameters.
    #[must_use]
    pub fn origin(&self) -> Origin {
        Origin {
            geo: FlatEarth::new(
                units::deg_to_rad(self.param("ORIGIN_LAT")),
                units::deg_to_rad(self.param("ORIGIN_LON")),
            ),
            alt_m: self.param("ORIGIN_ALT"),
        }
    }

    /// What to write to disk since the last call.
    pub fn take_persist(&mut self) -> Persist {
        std::mem::take(&mut self.persist)
    }

    pub(super) fn send(&mut self, m: MavMessage) {
        self.out.push(Outbound::Message(m));
    }

    pub(super) fn text(&mut self, severity: u8, text: &str) {
        self.text_id = self.text_id.wrapping_add(1).max(1);
        for m in tm::status_text(severity, text, self.text_id) {
            self.send(m);
        }
    }

    pub(super) fn params_changed(&mut self) {
        self.persist.params = Some(self.params.to_json());
    }

    /// True when a message addressed to (system, component) is for us (0 = broadcast).
    #[must_use]
    pub fn for_us(&self, system: u8, component: u8) -> bool {
        (system == 0 || system == self.system_id()) && (component == 0 || component == COMPONENT_ID)
    }

    /// Handles one received frame at `now`.
    pub fn handle(&mut self, f: &Frame, now: Duration, ctx: &mut Context<'_>) -> Vec<Outbound> {
        self.handle_frame(f, now, ctx).1
    }

    /// Handles one received frame at `now` and says whether signing admitted it (the shell
    /// marks peers that sent a signed frame; see [`super::signing_link`]).
    pub fn handle_frame(
        &mut self,
        f: &Frame,
        now: Duration,
        ctx: &mut Context<'_>,
    ) -> (Admission, Vec<Outbound>) {
        let admission = self.admit(f, now);
        if !admission.admitted() {
            return (admission, std::mem::take(&mut self.out));
        }
        let from = Peer {
            system: u8::try_from(f.header.system_id).unwrap_or(u8::MAX),
            component: f.header.component_id,
        };
        if f.msg_id == raw::COMMAND_LONG_ID || f.msg_id == raw::COMMAND_INT_ID {
            let c = if f.msg_id == raw::COMMAND_LONG_ID {
                raw::Command::from_long(&f.payload)
            } else {
                raw::Command::from_int(&f.payload)
            };
            if self.for_us(c.target_system, c.target_component) {
                self.command(&c, from, now, ctx);
            } else {
                self.stats.not_for_us += 1;
            }
        } else if let Some((msg, ts, tc)) = mission_link::incoming(f) {
            if self.for_us(ts, tc) {
                let geo = self.origin().geo;
                let validator = Validator {
                    config: self.validation_config(),
                    map: ctx.map,
                    geo: Some(&geo),
                };
                let out = self.server.handle(from, msg, now, &validator);
                self.mission_outputs(out, ctx);
            } else {
                self.stats.not_for_us += 1;
            }
        } else if let Some(m) = &f.message {
            self.message(m, now, ctx);
        }
        self.after(now, ctx);
        (admission, std::mem::take(&mut self.out))
    }

    /// Failsafe settings from the parameters.
    fn failsafe_settings(&self) -> FsSettings {
        FsSettings {
            gcs_enabled: self.param("FS_GCS_ENABLE") >= 0.5,
            gcs_timeout_s: self.param("FS_GCS_TIMEOUT"),
            gcs_action: FsAction::from_param(self.param("FS_ACTION")),
            battery_low_v: self.param("BATT_LOW_VOLT"),
            battery_critical_v: self.param("BATT_CRT_VOLT"),
            low_action: FsAction::from_param(self.param("BATT_FS_LOW_ACT")),
            critical_action: FsAction::from_param(self.param("BATT_FS_CRT_ACT")),
        }
    }

    /// Validation settings from the parameters. Global items are always placeable: the origin
    /// parameters have a default.
    pub(super) fn validation_config(&self) -> ValidationConfig {
        ValidationConfig {
            dock_margin_m: self.param("DOCK_MARGIN"),
            last_waypoint_with_yaw_is_dock: self.param("DOCK_LASTWP") >= 0.5,
            quay_search_m: self.param("DOCK_QUAY_DIST"),
            max_items: self.param("MIS_MAX_ITEMS") as u16,
        }
    }

    fn mission_outputs(&mut self, out: Vec<Output>, ctx: &mut Context<'_>) {
        for o in out {
            match o {
                Output::Send { to, msg } => self.out.push(mission_link::outgoing(to, &msg)),
                Output::StatusText { severity, text } => self.text(severity as u8, &text),
                Output::PlanChanged { mission_type, .. } => {
                    let plans = self.server.plans();
                    self.persist.plans = Some(plans.clone());
                    let _ = ctx.vehicle.command(VehicleCommand::PlansChanged(plans));
                    if mission_type == MissionType::Mission {
                        self.streams.trigger(id::MISSION_CURRENT, Duration::ZERO);
                    }
                }
            }
        }
    }

    fn message(&mut self, m: &MavMessage, now: Duration, ctx: &mut Context<'_>) {
        match m {
            MavMessage::PARAM_REQUEST_LIST(r)
                if self.for_us(r.target_system, r.target_component) =>
            {
                self.param_queue = (0..self.params.len()).collect();
            }
            MavMessage::PARAM_REQUEST_READ(r)
                if self.for_us(r.target_system, r.target_component) =>
            {
                let name = r
                    .param_id
                    .to_str()
                    .unwrap_or("")
                    .trim_end_matches('\0')
                    .to_owned();
                let index = if r.param_index >= 0 {
                    Some(r.param_index as usize).filter(|i| *i < self.params.len())
                } else {
                    self.params.index_of(&name)
                };
                match index {
                    Some(i) => self.param_value(i),
                    None => {
                        self.stats.param_errors += 1;
                        self.text(
                            4,
                            &format!("Param: no parameter {name:?} / index {}", r.param_index),
                        );
                    }
                }
            }
            MavMessage::PARAM_SET(s) if self.for_us(s.target_system, s.target_component) => {
                self.param_set(
                    s.param_id.to_str().unwrap_or("").trim_end_matches('\0'),
                    s.param_value,
                );
            }
            MavMessage::SET_GPS_GLOBAL_ORIGIN(o)
                if o.target_system == 0 || o.target_system == self.system_id() =>
            {
                let lat = units::rad_to_deg(units::deg_e7_to_rad(o.latitude));
                let lon = units::rad_to_deg(units::deg_e7_to_rad(o.longitude));
                let ok = self.params.set("ORIGIN_LAT", lat).is_ok()
                    && self.params.set("ORIGIN_LON", lon).is_ok()
                    && self
                        .params
                        .set("ORIGIN_ALT", units::mm_to_m(o.altitude))
                        .is_ok();
                if ok {
                    self.params_changed();
                    self.streams.trigger(id::GPS_GLOBAL_ORIGIN, now);
                    self.streams.trigger(id::HOME_POSITION, now);
                } else {
                    self.text(4, "Origin: SET_GPS_GLOBAL_ORIGIN out of range, ignored");
                }
            }
            MavMessage::HEARTBEAT(h) if h.mavtype == MavType::MAV_TYPE_GCS => {
                self.failsafes.gcs_heartbeat(now);
            }
            MavMessage::SET_MODE(s) if s.target_system == self.system_id() => {
                match Mode::from_custom_mode(s.custom_mode) {
                    Some(mode) => {
                        if let super::vehicle::Outcome::Denied(why)
                        | super::vehicle::Outcome::Rejected(why) =
                            ctx.vehicle.command(VehicleCommand::SetMode(mode))
                        {
                            self.text(4, &why);
                        }
                    }
                    None => self.text(4, &format!("Mode: unknown custom mode {}", s.custom_mode)),
                }
            }
            m => match super::pose_in::pose_of(m) {
                Some(Ok(pose)) => {
                    self.stats.poses += 1;
                    ctx.vehicle.measure_pose(now, pose);
                }
                Some(Err(_)) => self.stats.poses_refused += 1,
                None => {}
            },
        }
    }

    pub(super) fn param_value(&mut self, index: usize) {
        let Some((def, value)) = self.params.at(index) else {
            return;
        };
        let msg = MavMessage::PARAM_VALUE(PARAM_VALUE_DATA {
            param_value: value as f32,
            param_count: self.params.len() as u16,
            param_index: index as u16,
            param_id: def.name.into(),
            param_type: MavParamType::MAV_PARAM_TYPE_REAL32,
        });
        self.send(msg);
    }

    fn param_set(&mut self, name: &str, value: f32) {
        match self.params.set(name, f64::from(value)) {
            Ok(i) => {
                self.params_changed();
                self.param_value(i);
                if name.starts_with("ORIGIN_") {
                    self.streams.trigger(id::GPS_GLOBAL_ORIGIN, Duration::ZERO);
                }
            }
            Err(e) => {
                self.stats.param_errors += 1;
                // Echo the unchanged value so the ground station shows the truth.
                if let Some(i) = self.params.index_of(name) {
                    self.param_value(i);
                }
                self.text(4, &format!("Param: {e}"));
            }
        }
    }

    /// Events, mode changes: run after every call.
    fn after(&mut self, now: Duration, ctx: &mut Context<'_>) {
        for e in ctx.vehicle.take_events() {
            match e {
                VehicleEvent::Text { severity, text } => self.text(severity, &text),
                VehicleEvent::ItemReached(seq) => {
                    self.send(MavMessage::MISSION_ITEM_REACHED(
                        MISSION_ITEM_REACHED_DATA { seq },
                    ));
                    self.streams.trigger(id::MISSION_CURRENT, now);
                }
            }
        }
        let mode = ctx.vehicle.state().mode;
        if self.last_mode != Some(mode) {
            self.last_mode = Some(mode);
            self.streams.trigger(id::CURRENT_MODE, now);
            self.streams.trigger(id::HEARTBEAT, now);
        }
    }

    /// Periodic work at `now`: paced parameters, mission timeouts, telemetry, tiles.
    pub fn poll(&mut self, now: Duration, ctx: &mut Context<'_>) -> Vec<Outbound> {
        let out = self.server.poll(now);
        self.mission_outputs(out, ctx);
        if now >= self.next_param {
            if let Some(i) = self.param_queue.pop_front() {
                self.param_value(i);
                self.next_param = now + PARAM_PACE;
            }
        }
        let state = ctx.vehicle.state();
        let settings = self.failsafe_settings();
        for trip in self.failsafes.check(now, &state, &settings) {
            self.text(trip.severity, &trip.text);
            let cmd = match trip.action {
                Some(FsAction::Hold) => Some(VehicleCommand::SetMode(Mode::Hold)),
                Some(FsAction::Return) => Some(VehicleCommand::ReturnHome),
                Some(FsAction::Continue) | None => None,
            };
            if let Some(c) = cmd {
                if let super::vehicle::Outcome::Denied(why)
                | super::vehicle::Outcome::Rejected(why) = ctx.vehicle.command(c)
                {
                    self.text(2, &format!("Failsafe: action refused: {why}"));
                }
            }
        }
        for msg_id in self.streams.due(now) {
            self.stream(msg_id, &state, now, ctx);
        }
        if let Some(src) = ctx.tiles {
            let period = Duration::from_secs_f64(self.param("MAP_SYNC_S").max(0.0));
            for m in self
                .tiles
                .poll(src, now, self.param("MAP_TILE_BPS"), period)
            {
                self.send(m);
            }
        }
        self.after(now, ctx);
        std::mem::take(&mut self.out)
    }

    /// When to call [`Gcs::poll`] next.
    #[must_use]
    pub fn poll_at(&self, now: Duration) -> Duration {
        let mut t = self
            .streams
            .poll_at()
            .unwrap_or(now + Duration::from_secs(1));
        if let Some(m) = self.server.poll_at() {
            t = t.min(m);
        }
        if !self.param_queue.is_empty() {
            t = t.min(self.next_param);
        }
        if self.tiles.busy() {
            t = t.min(now + Duration::from_millis(20));
        }
        t.max(now)
    }
}
