//! The test ground station: system 255, component 190 (QGC's ids), UDP on loopback.

// PROTOCOL_VERSION and MISSION_REQUEST are deprecated upstream; QGC still uses them.
#![allow(deprecated)]

use anyhow::{bail, Context as _};
use autopilot::gcs::frame::{self, DecodeStats, Frame, Outbound};
use autopilot::gcs::raw;
use mav_dialect::saucer::*;
use mission::wire::ItemInt;
use std::collections::{BTreeMap, VecDeque};
use std::net::{SocketAddr, UdpSocket};
use std::time::{Duration, Instant};

/// QGC's system id.
pub const SYSTEM: u8 = 255;
/// QGC's component id.
pub const COMPONENT: u8 = 190;

/// A frame and when it arrived.
#[derive(Debug, Clone)]
pub struct Received {
    /// Arrival time.
    pub at: Instant,
    /// The frame.
    pub frame: Frame,
}

/// What the connect sequence learned.
#[derive(Debug, Clone)]
pub struct ConnectReport {
    /// AUTOPILOT_VERSION.
    pub version: AUTOPILOT_VERSION_DATA,
    /// AVAILABLE_MODES by index.
    pub modes: BTreeMap<u8, AVAILABLE_MODES_DATA>,
    /// Every parameter by name.
    pub params: BTreeMap<String, f32>,
    /// Items of mission, fence, rally.
    pub plans: [Vec<ItemInt>; 3],
}

/// A ground station on a UDP socket.
pub struct GroundStation {
    socket: UdpSocket,
    vehicle: Option<SocketAddr>,
    /// Every frame received, oldest first (the tests look at rates and contents).
    pub log: Vec<Received>,
    pending: VecDeque<usize>,
    /// Decoder counters.
    pub stats: DecodeStats,
    seq: u8,
    /// Target system (learned from the first HEARTBEAT).
    pub target: u8,
    /// MAVLink 2 signing by the `mavlink` crate's own implementation (an independent peer of
    /// the daemon's): every frame sent is signed, every frame received is checked.
    signing: Option<mavlink_core::SigningData>,
    /// Received frames that passed / failed the signing check (while signing is set).
    pub signature_counts: (u64, u64),
    /// The bytes of the last datagram sent (to replay it).
    pub last_sent: Vec<u8>,
}

impl GroundStation {
    /// Binds 127.0.0.1:0 (the daemon's `--gcs udpout:127.0.0.1:PORT` points here).
    ///
    /// # Errors
    /// Socket errors.
    pub fn bind() -> anyhow::Result<Self> {
        let socket = UdpSocket::bind("127.0.0.1:0")?;
        socket.set_read_timeout(Some(Duration::from_millis(20)))?;
        Ok(Self {
            socket,
            vehicle: None,
            log: Vec::new(),
            pending: VecDeque::new(),
            stats: DecodeStats::default(),
            seq: 0,
            target: 1,
            signing: None,
            signature_counts: (0, 0),
            last_sent: Vec::new(),
        })
    }

    /// Signs everything sent from now on with `key` on `link_id` and checks every frame
    /// received (`None`: back to unsigned).
    pub fn set_signing(&mut self, key: Option<[u8; 32]>, link_id: u8) {
        self.signing = key.map(|k| {
            mavlink_core::SigningData::from_config(mavlink_core::SigningConfig::new(
                k, link_id, true, false,
            ))
        });
        self.signature_counts = (0, 0);
    }

    /// `o` as a frame signed by the `mavlink` crate.
    fn signed_frame(
        signing: &mavlink_core::SigningData,
        o: &Outbound,
        seq: u8,
    ) -> anyhow::Result<Vec<u8>> {
        use mavlink_core::{MAVLinkV2MessageRaw, MavHeader, MavlinkVersion, Message as _};
        let msg = match o {
            Outbound::Message(m) => m.clone(),
            Outbound::Raw { msg_id, payload } => {
                MavMessage::parse(MavlinkVersion::V2, *msg_id, payload).with_context(|| {
                    format!("message {msg_id} cannot be signed: it does not parse")
                })?
            }
        };
        let mut raw = MAVLinkV2MessageRaw::new();
        let header = MavHeader {
            system_id: SYSTEM.into(),
            component_id: COMPONENT,
            sequence: seq,
        };
        raw.serialize_message_for_signing(header, &msg);
        signing.sign_message(&mut raw);
        Ok(raw.raw_bytes().to_vec())
    }

    /// Checks a received frame's signature with the `mavlink` crate.
    fn check_signature(&mut self, bytes: &[u8]) {
        let Some(signing) = &self.signing else {
            return;
        };
        let mut raw = mavlink_core::MAVLinkV2MessageRaw::new();
        let ok = bytes.len() <= raw.as_mut_slice().len() && {
            raw.as_mut_slice()[..bytes.len()].copy_from_slice(bytes);
            signing.verify_signature(&raw)
        };
        if ok {
            self.signature_counts.0 += 1;
        } else {
            self.signature_counts.1 += 1;
        }
    }

    /// Our port.
    ///
    /// # Errors
    /// Socket errors.
    pub fn port(&self) -> anyhow::Result<u16> {
        Ok(self.socket.local_addr()?.port())
    }

    /// How long one receive waits (20 ms unless set): a station that must send at a steady
    /// rate while it receives waits less.
    ///
    /// # Errors
    /// A zero duration or a socket error.
    pub fn set_read_timeout(&mut self, d: Duration) -> anyhow::Result<()> {
        self.socket.set_read_timeout(Some(d))?;
        Ok(())
    }

    /// Sends to `addr` (for a `udpin` daemon before it has heard from us).
    pub fn set_vehicle(&mut self, addr: SocketAddr) {
        self.vehicle = Some(addr);
    }

    /// Forgets everything not yet looked at (e.g. frames of a daemon that was restarted).
    pub fn forget(&mut self) {
        self.pending.clear();
    }

    /// Sends raw bytes as one datagram to the vehicle.
    ///
    /// # Errors
    /// No vehicle heard yet, or socket errors.
    pub fn send_bytes(&mut self, bytes: &[u8]) -> anyhow::Result<()> {
        let to = self.vehicle.context("no vehicle address yet")?;
        self.socket.send_to(bytes, to)?;
        self.last_sent = bytes.to_vec();
        Ok(())
    }

    /// Sends a pose as external positioning would (ODOMETRY, local NED, heading `psi_rad`).
    ///
    /// # Errors
    /// A socket error.
    pub fn send_pose(&mut self, x_m: f64, y_m: f64, psi_rad: f64) -> anyhow::Result<()> {
        let h = psi_rad / 2.0;
        self.send(MavMessage::ODOMETRY(mav_dialect::saucer::ODOMETRY_DATA {
            x: x_m as f32,
            y: y_m as f32,
            q: [h.cos() as f32, 0.0, 0.0, h.sin() as f32],
            frame_id: mav_dialect::saucer::MavFrame::MAV_FRAME_LOCAL_NED,
            child_frame_id: mav_dialect::saucer::MavFrame::MAV_FRAME_BODY_FRD,
            ..mav_dialect::saucer::ODOMETRY_DATA::DEFAULT
        }))
    }

    /// Sends a message as one MAVLink 2 frame.
    ///
    /// # Errors
    /// As [`GroundStation::send_bytes`].
    pub fn send(&mut self, msg: MavMessage) -> anyhow::Result<()> {
        self.send_out(&Outbound::Message(msg))
    }

    /// Sends an [`Outbound`].
    ///
    /// # Errors
    /// As [`GroundStation::send_bytes`].
    pub fn send_out(&mut self, o: &Outbound) -> anyhow::Result<()> {
        let bytes = match &self.signing {
            Some(signing) => Self::signed_frame(signing, o, self.seq)?,
            None => frame::encode(o, SYSTEM, COMPONENT, self.seq),
        };
        self.seq = self.seq.wrapping_add(1);
        self.send_bytes(&bytes)
    }

    /// Receives for up to `timeout`, logging everything.
    pub fn pump(&mut self, timeout: Duration) {
        let end = Instant::now() + timeout;
        loop {
            self.receive_one();
            if Instant::now() >= end {
                break;
            }
        }
    }

    /// Receives and logs one datagram, waiting at most the socket's 20 ms read timeout (or not
    /// at all when non-blocking). True if one arrived.
    fn receive_one(&mut self) -> bool {
        let mut buf = [0u8; 2048];
        let Ok((n, from)) = self.socket.recv_from(&mut buf) else {
            return false;
        };
        // Follow the latest sender: a restarted udpout daemon has a new port.
        self.vehicle = Some(from);
        for f in frame::decode_datagram(&buf[..n], &mut self.stats) {
            self.check_signature(&f.bytes);
            self.pending.push_back(self.log.len());
            self.log.push(Received {
                at: Instant::now(),
                frame: f,
            });
        }
        true
    }

    /// Receives one datagram into `buf` without decoding or logging it, waiting at most the
    /// read timeout; its length if one arrived (a load test counts frames this cheaply).
    pub fn receive_raw(&mut self, buf: &mut [u8]) -> Option<usize> {
        self.socket.recv_from(buf).ok().map(|(n, _)| n)
    }

    /// Logs every datagram already queued on the socket without waiting, then forgets them all
    /// (after a daemon was killed: nothing it sent can be mistaken for its successor's).
    ///
    /// # Errors
    /// Socket errors while switching blocking mode.
    pub fn drain(&mut self) -> anyhow::Result<()> {
        self.socket.set_nonblocking(true)?;
        while self.receive_one() {}
        self.socket.set_nonblocking(false)?;
        self.forget();
        Ok(())
    }

    /// The next received message matching `pred` within `timeout` (messages before it that do
    /// not match are consumed but stay in the log).
    ///
    /// # Errors
    /// Timeout, naming `what`.
    pub fn expect<T>(
        &mut self,
        what: &str,
        timeout: Duration,
        mut pred: impl FnMut(&Frame) -> Option<T>,
    ) -> anyhow::Result<T> {
        let end = Instant::now() + timeout;
        loop {
            while let Some(i) = self.pending.pop_front() {
                if let Some(t) = pred(&self.log[i].frame) {
                    return Ok(t);
                }
            }
            if Instant::now() >= end {
                bail!("timed out after {timeout:?} waiting for {what}");
            }
            // Back as soon as a datagram arrives (at most 20 ms): a long exchange such as a
            // download does not wait 20 ms a step.
            self.receive_one();
        }
    }

    /// Waits for the vehicle's HEARTBEAT and learns its system id.
    ///
    /// # Errors
    /// No heartbeat within `timeout`.
    pub fn wait_heartbeat(&mut self, timeout: Duration) -> anyhow::Result<HEARTBEAT_DATA> {
        let hb = self.expect("HEARTBEAT", timeout, |f| match &f.message {
            Some(MavMessage::HEARTBEAT(h)) => Some((h.clone(), f.header.system_id)),
            _ => None,
        })?;
        self.target = u8::try_from(hb.1).unwrap_or(1);
        Ok(hb.0)
    }

    /// COMMAND_LONG and its COMMAND_ACK result (MAV_RESULT value).
    ///
    /// # Errors
    /// No ACK within 2 s.
    pub fn command(&mut self, command: u16, params: [f32; 7]) -> anyhow::Result<u8> {
        let mut p = Vec::with_capacity(33);
        for v in params {
            p.extend_from_slice(&v.to_le_bytes());
        }
        p.extend_from_slice(&command.to_le_bytes());
        p.extend_from_slice(&[self.target, 1, 0]);
        self.send_out(&Outbound::Raw {
            msg_id: raw::COMMAND_LONG_ID,
            payload: p,
        })?;
        self.wait_ack(command)
    }

    /// COMMAND_INT (params 1-4, x, y as the frame encodes them, z) and its ACK result.
    ///
    /// # Errors
    /// No ACK within 2 s.
    pub fn command_int(
        &mut self,
        command: u16,
        frame: u8,
        params: [f32; 4],
        xy: [i32; 2],
        z: f32,
    ) -> anyhow::Result<u8> {
        let mut p = Vec::with_capacity(35);
        for v in params {
            p.extend_from_slice(&v.to_le_bytes());
        }
        p.extend_from_slice(&xy[0].to_le_bytes());
        p.extend_from_slice(&xy[1].to_le_bytes());
        p.extend_from_slice(&z.to_le_bytes());
        p.extend_from_slice(&command.to_le_bytes());
        p.extend_from_slice(&[self.target, 1, frame, 0, 1]);
        self.send_out(&Outbound::Raw {
            msg_id: raw::COMMAND_INT_ID,
            payload: p,
        })?;
        self.wait_ack(command)
    }

    /// The result of the next COMMAND_ACK for `command`, within 2 s.
    fn wait_ack(&mut self, command: u16) -> anyhow::Result<u8> {
        self.expect(
            &format!("COMMAND_ACK for {command}"),
            Duration::from_secs(2),
            |f| {
                (f.msg_id == raw::COMMAND_ACK_ID
                    && u16::from_le_bytes([f.payload[0], f.payload[1]]) == command)
                    .then_some(f.payload[2])
            },
        )
    }

    /// Arms, retrying every 200 ms until the daemon accepts (it refuses until a pose arrived).
    ///
    /// # Errors
    /// Not armed within `timeout`, with the STATUSTEXTs so far.
    pub fn arm_when_ready(&mut self, timeout: Duration) -> anyhow::Result<()> {
        let end = Instant::now() + timeout;
        while self.command(400, [1.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0])? != 0 {
            if Instant::now() >= end {
                anyhow::bail!("never armed: {:?}", self.texts());
            }
            self.pump(Duration::from_millis(200));
        }
        Ok(())
    }

    /// Rebuilds the map from the MAP_INFO and MAP_TILEs logged from `since` on, receiving until
    /// `n_tiles` distinct tiles arrived or `timeout` passed; returns the mirror and how many
    /// distinct tiles it got.
    ///
    /// # Errors
    /// A tile the mirror refuses.
    pub fn mirror_tiles(
        &mut self,
        since: usize,
        n_tiles: usize,
        timeout: Duration,
    ) -> anyhow::Result<(autopilot::gcs::tiles::Mirror, usize)> {
        let mut mirror = autopilot::gcs::tiles::Mirror::default();
        let mut seen = std::collections::BTreeSet::new();
        let end = Instant::now() + timeout;
        while seen.len() < n_tiles && Instant::now() < end {
            self.pump(Duration::from_millis(50));
            for r in &self.log[since..] {
                match &r.frame.message {
                    Some(MavMessage::MAP_INFO(i)) if mirror.tile_size == 0 => mirror.apply_info(i),
                    Some(MavMessage::MAP_TILE(t))
                        if mirror.tile_size > 0 && seen.insert((t.tile_row, t.tile_col)) =>
                    {
                        mirror.apply_tile(t).map_err(|e| {
                            anyhow::anyhow!("tile {}, {}: {e:?}", t.tile_row, t.tile_col)
                        })?;
                    }
                    _ => {}
                }
            }
        }
        Ok((mirror, seen.len()))
    }

    /// MAV_CMD_REQUEST_MESSAGE; returns the ACK result.
    ///
    /// # Errors
    /// As [`GroundStation::command`].
    pub fn request_message(&mut self, msg_id: u32, p2: f32) -> anyhow::Result<u8> {
        self.command(512, [msg_id as f32, p2, 0.0, 0.0, 0.0, 0.0, 0.0])
    }

    /// QGC's connect sequence: AUTOPILOT_VERSION, PROTOCOL_VERSION, AVAILABLE_MODES, the full
    /// parameter list, then mission, fence and rally downloads.
    ///
    /// # Errors
    /// Any step that times out or is refused.
    pub fn connect(&mut self) -> anyhow::Result<ConnectReport> {
        self.wait_heartbeat(Duration::from_secs(5))?;
        anyhow::ensure!(
            self.request_message(148, 0.0)? == 0,
            "AUTOPILOT_VERSION refused"
        );
        let version = self.expect("AUTOPILOT_VERSION", Duration::from_secs(2), |f| {
            match &f.message {
                Some(MavMessage::AUTOPILOT_VERSION(v)) => Some(v.clone()),
                _ => None,
            }
        })?;
        anyhow::ensure!(
            self.request_message(300, 0.0)? == 0,
            "PROTOCOL_VERSION refused"
        );
        self.expect("PROTOCOL_VERSION", Duration::from_secs(2), |f| {
            matches!(&f.message, Some(MavMessage::PROTOCOL_VERSION(_))).then_some(())
        })?;
        anyhow::ensure!(
            self.request_message(435, 0.0)? == 0,
            "AVAILABLE_MODES refused"
        );
        let mut modes = BTreeMap::new();
        loop {
            let m = self.expect("AVAILABLE_MODES", Duration::from_secs(2), |f| {
                match &f.message {
                    Some(MavMessage::AVAILABLE_MODES(m)) => Some(m.clone()),
                    _ => None,
                }
            })?;
            let n = m.number_modes;
            modes.insert(m.mode_index, m);
            if modes.len() >= usize::from(n) {
                break;
            }
        }
        let params = self.param_list()?;
        let fence_rally = version
            .capabilities
            .contains(MavProtocolCapability::MAV_PROTOCOL_CAPABILITY_MISSION_FENCE);
        let mission = self.download(0)?;
        let (fence, rally) = if fence_rally {
            (self.download(1)?, self.download(2)?)
        } else {
            (Vec::new(), Vec::new())
        };
        Ok(ConnectReport {
            version,
            modes,
            params,
            plans: [mission, fence, rally],
        })
    }

    /// PARAM_REQUEST_LIST, collecting every PARAM_VALUE; missing ones re-read by index as QGC does.
    ///
    /// # Errors
    /// Parameters still missing after the retries.
    pub fn param_list(&mut self) -> anyhow::Result<BTreeMap<String, f32>> {
        self.send(MavMessage::PARAM_REQUEST_LIST(PARAM_REQUEST_LIST_DATA {
            target_system: self.target,
            target_component: 1,
        }))?;
        let mut got: BTreeMap<u16, (String, f32)> = BTreeMap::new();
        let mut count = None;
        for _round in 0..3 {
            while let Ok(p) = self.expect("PARAM_VALUE", Duration::from_millis(500), |f| {
                match &f.message {
                    Some(MavMessage::PARAM_VALUE(p)) => Some(p.clone()),
                    _ => None,
                }
            }) {
                count = Some(p.param_count);
                got.insert(
                    p.param_index,
                    (p.param_id.to_str().unwrap_or("").to_owned(), p.param_value),
                );
                if got.len() == usize::from(p.param_count) {
                    break;
                }
            }
            let Some(n) = count else {
                bail!("no PARAM_VALUE at all")
            };
            let missing: Vec<u16> = (0..n).filter(|i| !got.contains_key(i)).collect();
            if missing.is_empty() {
                return Ok(got.into_values().collect());
            }
            for i in missing {
                self.send(MavMessage::PARAM_REQUEST_READ(PARAM_REQUEST_READ_DATA {
                    param_index: i as i16,
                    target_system: self.target,
                    target_component: 1,
                    param_id: "".into(),
                }))?;
            }
        }
        bail!(
            "parameters missing after retries: have {} of {count:?}",
            got.len()
        )
    }

    /// PARAM_SET and the echoed value.
    ///
    /// # Errors
    /// No echo within 2 s.
    pub fn param_set(&mut self, name: &str, value: f32) -> anyhow::Result<f32> {
        self.send(MavMessage::PARAM_SET(PARAM_SET_DATA {
            param_value: value,
            target_system: self.target,
            target_component: 1,
            param_id: name.into(),
            param_type: MavParamType::MAV_PARAM_TYPE_REAL32,
        }))?;
        let name = name.to_owned();
        self.expect("PARAM_VALUE echo", Duration::from_secs(2), |f| {
            match &f.message {
                Some(MavMessage::PARAM_VALUE(p)) if p.param_id.to_str().unwrap_or("") == name => {
                    Some(p.param_value)
                }
                _ => None,
            }
        })
    }

    /// PARAM_REQUEST_READ by name and the PARAM_VALUE answer.
    ///
    /// # Errors
    /// No answer within 2 s.
    pub fn param_read(&mut self, name: &str) -> anyhow::Result<f32> {
        self.send(MavMessage::PARAM_REQUEST_READ(PARAM_REQUEST_READ_DATA {
            param_index: -1,
            target_system: self.target,
            target_component: 1,
            param_id: name.into(),
        }))?;
        self.expect(
            &format!("PARAM_VALUE {name}"),
            // 5 s, not 2: a CI run on a loaded 2-core machine once took longer (the daemon's
            // reply was not late for the protocol, the test process was starved).
            Duration::from_secs(5),
            |f| match &f.message {
                Some(MavMessage::PARAM_VALUE(p)) if p.param_id.to_str().unwrap_or("") == name => {
                    Some(p.param_value)
                }
                _ => None,
            },
        )
    }

    fn mission_type(t: u8) -> MavMissionType {
        match t {
            1 => MavMissionType::MAV_MISSION_TYPE_FENCE,
            2 => MavMissionType::MAV_MISSION_TYPE_RALLY,
            _ => MavMissionType::MAV_MISSION_TYPE_MISSION,
        }
    }

    /// Mission download in QGC's order: REQUEST_LIST → COUNT → REQUEST_INT each → ACK.
    ///
    /// # Errors
    /// A step that times out.
    pub fn download(&mut self, mission_type: u8) -> anyhow::Result<Vec<ItemInt>> {
        let mt = Self::mission_type(mission_type);
        self.send(MavMessage::MISSION_REQUEST_LIST(
            MISSION_REQUEST_LIST_DATA {
                target_system: self.target,
                target_component: 1,
                mission_type: mt,
            },
        ))?;
        let count = self.expect("MISSION_COUNT", Duration::from_secs(2), |f| {
            match &f.message {
                Some(MavMessage::MISSION_COUNT(c)) if c.mission_type == mt => Some(c.count),
                _ => None,
            }
        })?;
        let mut items = Vec::new();
        for seq in 0..count {
            self.send(MavMessage::MISSION_REQUEST_INT(MISSION_REQUEST_INT_DATA {
                seq,
                target_system: self.target,
                target_component: 1,
                mission_type: mt,
            }))?;
            let item = self.expect(
                &format!("MISSION_ITEM_INT {seq}"),
                Duration::from_secs(2),
                |f| {
                    (f.msg_id == raw::MISSION_ITEM_INT_ID)
                        .then(|| raw::item_from_payload(&f.payload).0)
                        .filter(|w| w.seq == seq && w.mission_type == mission_type)
                },
            )?;
            items.push(item);
        }
        self.send(MavMessage::MISSION_ACK(MISSION_ACK_DATA {
            target_system: self.target,
            target_component: 1,
            mavtype: MavMissionResult::MAV_MISSION_ACCEPTED,
            mission_type: mt,
            opaque_id: 0,
        }))?;
        Ok(items)
    }

    /// Mission upload in QGC's order: COUNT → answer each REQUEST_INT → the final MISSION_ACK.
    /// Returns the ACK's MAV_MISSION_RESULT value.
    ///
    /// # Errors
    /// A step that times out.
    pub fn upload(&mut self, mission_type: u8, items: &[ItemInt]) -> anyhow::Result<u8> {
        let mt = Self::mission_type(mission_type);
        self.send(MavMessage::MISSION_COUNT(MISSION_COUNT_DATA {
            count: items.len() as u16,
            target_system: self.target,
            target_component: 1,
            mission_type: mt,
            opaque_id: 0,
        }))?;
        loop {
            let next = self.expect(
                "MISSION_REQUEST_INT or MISSION_ACK",
                Duration::from_secs(3),
                |f| match &f.message {
                    Some(MavMessage::MISSION_REQUEST_INT(r)) if r.mission_type == mt => {
                        Some(Err(r.seq))
                    }
                    Some(MavMessage::MISSION_ACK(a)) if a.mission_type == mt => {
                        Some(Ok(a.mavtype as u8))
                    }
                    _ => None,
                },
            )?;
            match next {
                Ok(result) => return Ok(result),
                Err(seq) => {
                    let w = items
                        .get(usize::from(seq))
                        .context("vehicle requested an item we do not have")?;
                    let item = ItemInt {
                        seq,
                        mission_type,
                        ..*w
                    };
                    self.send_out(&Outbound::Raw {
                        msg_id: raw::MISSION_ITEM_INT_ID,
                        payload: raw::item_to_payload(&item, (self.target, 1)),
                    })?;
                }
            }
        }
    }

    /// Frames of `msg_id` received in the last `window` (by arrival time).
    #[must_use]
    pub fn count_since(&self, msg_id: u32, since: Instant) -> usize {
        self.log
            .iter()
            .filter(|r| r.at >= since && r.frame.msg_id == msg_id)
            .count()
    }

    /// STATUSTEXT lines received so far, a long one's chunks (same non-zero `id`) joined in
    /// the order they arrived.
    #[must_use]
    pub fn lines(&self) -> Vec<String> {
        let mut lines: Vec<(u16, String)> = Vec::new();
        for r in &self.log {
            if let Some(MavMessage::STATUSTEXT(s)) = &r.frame.message {
                let chunk = s.text.to_str().unwrap_or("");
                match lines.iter_mut().find(|(id, _)| s.id != 0 && *id == s.id) {
                    Some((_, line)) => line.push_str(chunk),
                    None => lines.push((s.id, chunk.to_owned())),
                }
            }
        }
        lines.into_iter().map(|(_, l)| l).collect()
    }

    /// STATUSTEXT chunks received so far (a line longer than 50 characters comes in several:
    /// see [`GroundStation::lines`]).
    #[must_use]
    pub fn texts(&self) -> Vec<String> {
        self.log
            .iter()
            .filter_map(|r| match &r.frame.message {
                Some(MavMessage::STATUSTEXT(s)) => Some(s.text.to_str().unwrap_or("").to_owned()),
                _ => None,
            })
            .collect()
    }
}
