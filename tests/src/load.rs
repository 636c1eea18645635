//! Load (issue #9): several ground stations on one `udpin` endpoint flood the daemon with
//! random valid messages (seeded) and malformed frames, and read what it reports about itself
//! (`autopilot::gcs::health`: NAMED_VALUE_FLOAT / NAMED_VALUE_INT) before and after. Used by
//! the CI test (`tests/tests/load.rs`) and the benchmark (`benches/load.rs`).

use crate::daemon::{temp_dir, Daemon, Options};
use crate::GroundStation;
use autopilot::gcs::health::{FLOAT_NAMES, INT_NAMES};
use mav_dialect::mavlink_core::{MavlinkVersion, Message as _};
use mav_dialect::saucer::*;
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use std::collections::BTreeMap;
use std::net::SocketAddr;
use std::time::{Duration, Instant};

/// One run.
#[derive(Debug, Clone)]
pub struct Config {
    /// Ground stations, each on its own socket.
    pub stations: usize,
    /// Datagrams per second from all stations together (each holds one message or one
    /// malformed frame); 0 = no flood (a baseline run).
    pub rate_hz: f64,
    /// Fraction of the datagrams that are malformed (bit flips, truncations, junk).
    pub malformed: f64,
    /// How long the flood lasts.
    pub flood: Duration,
    /// After the flood: one station sends this many datagrams as fast as it can (0 = none),
    /// to overflow a bounded queue on purpose (the kernel's socket buffer or the input queue).
    pub burst: usize,
    /// Seed of every random choice.
    pub seed: u64,
    /// Name of the state directory.
    pub name: String,
}

/// What the daemon reported about itself (one NAMED_VALUE_* group).
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct Health {
    /// The daemon's time of LOOP_N [ms since its start].
    pub time_boot_ms: u32,
    /// In [`FLOAT_NAMES`] order [ms]: control-cycle start jitter p50, p99, max since start;
    /// the longest cycle; start jitter p50, p99, max of the last 500 cycles (10 s).
    pub jitter_ms: [f32; 7],
    /// Counters in [`INT_NAMES`] order.
    pub counts: [i64; INT_NAMES.len()],
}

impl Health {
    /// A counter by name (see [`INT_NAMES`]); 0 if the name is unknown.
    #[must_use]
    pub fn count(&self, name: &str) -> i64 {
        INT_NAMES
            .iter()
            .position(|n| *n == name)
            .map_or(0, |i| self.counts[i])
    }
}

/// What one station saw.
#[derive(Debug, Clone, Copy, Default)]
pub struct StationReport {
    /// HEARTBEATs received during the flood.
    pub heartbeats: usize,
    /// Valid messages sent during the flood.
    pub sent_valid: u64,
    /// Malformed datagrams sent during the flood.
    pub sent_malformed: u64,
}

/// What a run measured.
#[derive(Debug, Clone)]
pub struct Report {
    /// Per station.
    pub stations: Vec<StationReport>,
    /// The flood's wall-clock length as the stations measured it.
    pub flood: Duration,
    /// The last report before the flood and the first after it.
    pub before: Health,
    /// See `before`.
    pub after: Health,
    /// The last report in the 1.5 s after the burst (equal to `after` without one).
    pub after_burst: Health,
    /// HEARTBEATs station 0 received in the 1.5 s after the burst.
    pub heartbeats_after_burst: usize,
    /// Datagrams the burst sent.
    pub burst_sent: usize,
    /// Datagrams the kernel dropped at the daemon's socket (`/proc/net/udp`, Linux), which the
    /// daemon cannot count itself; `None` where unreadable.
    pub kernel_drops: Option<u64>,
    /// The last SYS_STATUS station 0 received.
    pub sys_status: Option<SYS_STATUS_DATA>,
    /// The machine's own scheduling noise during the flood: how late a thread of this process
    /// that only sleeps until a 50 Hz schedule wakes [ms], p50 / p99 / max. A daemon's jitter
    /// above this is the daemon's; below it, the machine's.
    pub probe_ms: [f64; 3],
}

impl Report {
    /// Counter `name` advanced by this much during the flood.
    #[must_use]
    pub fn delta(&self, name: &str) -> i64 {
        self.after.count(name) - self.before.count(name)
    }

    /// The daemon's time between the two reports [s].
    #[must_use]
    pub fn daemon_secs(&self) -> f64 {
        f64::from(
            self.after
                .time_boot_ms
                .saturating_sub(self.before.time_boot_ms),
        ) / 1e3
    }
}

/// The latest complete NAMED_VALUE group whose messages arrived in `from..to`; with `first`,
/// the earliest instead.
fn health(gs: &GroundStation, from: Instant, to: Instant, first: bool) -> Option<Health> {
    let mut floats: BTreeMap<String, f32> = BTreeMap::new();
    let mut ints: BTreeMap<String, (i32, u32)> = BTreeMap::new();
    let mut found = None;
    for r in gs.log.iter().filter(|r| r.at >= from && r.at < to) {
        match &r.frame.message {
            Some(MavMessage::NAMED_VALUE_FLOAT(v)) => {
                floats.insert(v.name.to_str().unwrap_or("").to_owned(), v.value);
            }
            Some(MavMessage::NAMED_VALUE_INT(v)) => {
                ints.insert(
                    v.name.to_str().unwrap_or("").to_owned(),
                    (v.value, v.time_boot_ms),
                );
            }
            _ => continue,
        }
        if FLOAT_NAMES.iter().all(|n| floats.contains_key(*n))
            && INT_NAMES.iter().all(|n| ints.contains_key(*n))
        {
            let h = Health {
                time_boot_ms: ints["LOOP_N"].1,
                jitter_ms: FLOAT_NAMES.map(|n| floats[n]),
                counts: INT_NAMES.map(|n| i64::from(ints[n].0)),
            };
            found = Some(h);
            if first {
                break;
            }
        }
    }
    found
}

/// A valid message, seeded: half of them of any id of the dialect with random fields (those
/// addressed to a system are readdressed to another one, so they never change the vehicle's
/// state or stored plans), half read-only requests addressed to the vehicle as a ground
/// station sends them (parameter reads, message and interval requests, mission list, poses).
pub fn random_message(rng: &mut ChaCha8Rng, target: u8) -> MavMessage {
    if rng.random_bool(0.5) {
        let ids = MavMessage::all_ids();
        let id = ids[rng.random_range(0..ids.len())];
        let bytes: Vec<u8> = (0..rng.random_range(0..=255))
            .map(|_| rng.random())
            .collect();
        let mut m = MavMessage::parse(MavlinkVersion::V2, id, &bytes)
            .ok()
            .or_else(|| MavMessage::default_message_from_id(id))
            .unwrap_or(MavMessage::HEARTBEAT(HEARTBEAT_DATA::default()));
        if let Some(t) = m.target_system_id_mut() {
            if *t == 0 || *t == target {
                *t = target.wrapping_add(1).max(2);
            }
        }
        return m;
    }
    let command = |command: MavCmd, p1: f32| {
        MavMessage::COMMAND_LONG(COMMAND_LONG_DATA {
            param1: p1,
            command,
            target_system: target,
            target_component: 1,
            ..COMMAND_LONG_DATA::DEFAULT
        })
    };
    match rng.random_range(0..6) {
        0 => MavMessage::PARAM_REQUEST_READ(PARAM_REQUEST_READ_DATA {
            param_index: rng.random_range(-1..120),
            target_system: target,
            target_component: 1,
            param_id: if rng.random_bool(0.5) {
                "DOCK_SPEED".into()
            } else {
                "NO_SUCH".into()
            },
        }),
        1 => {
            // Not HEARTBEAT: the stations count the 1 Hz ones.
            let ids = [148.0, 242.0, 300.0, 49.0, 1.0];
            command(
                MavCmd::MAV_CMD_REQUEST_MESSAGE,
                ids[rng.random_range(0..ids.len())],
            )
        }
        // Deprecated upstream, still what QGC sends.
        #[allow(deprecated)]
        2 => command(
            MavCmd::MAV_CMD_GET_MESSAGE_INTERVAL,
            [30.0, 32.0, 74.0, 1.0][rng.random_range(0..4)],
        ),
        3 => MavMessage::MISSION_REQUEST_LIST(MISSION_REQUEST_LIST_DATA {
            target_system: target,
            target_component: 1,
            mission_type: MavMissionType::MAV_MISSION_TYPE_MISSION,
        }),
        4 => {
            // A pose near the harbour start, as external positioning sends it.
            let h = rng.random_range(-0.3f32..0.3) / 2.0;
            MavMessage::ODOMETRY(ODOMETRY_DATA {
                x: 8.0 + rng.random_range(-0.05..0.05),
                y: 10.0 + rng.random_range(-0.05..0.05),
                q: [h.cos(), 0.0, 0.0, h.sin()],
                frame_id: MavFrame::MAV_FRAME_LOCAL_NED,
                child_frame_id: MavFrame::MAV_FRAME_BODY_FRD,
                ..ODOMETRY_DATA::DEFAULT
            })
        }
        _ => MavMessage::HEARTBEAT(HEARTBEAT_DATA {
            mavtype: MavType::MAV_TYPE_GCS,
            autopilot: MavAutopilot::MAV_AUTOPILOT_INVALID,
            ..HEARTBEAT_DATA::DEFAULT
        }),
    }
}

/// A malformed datagram: a good frame with one bit flipped, a truncated frame, or junk
/// starting with a start byte. Each one costs the decoder at least one dropped frame.
pub fn malformed(rng: &mut ChaCha8Rng, good: &[u8]) -> Vec<u8> {
    match rng.random_range(0..3) {
        0 => {
            let mut g = good.to_vec();
            let k = rng.random_range(1..g.len());
            g[k] ^= 1 << rng.random_range(0..8);
            g
        }
        1 => good[..rng.random_range(1..good.len())].to_vec(),
        _ => std::iter::once(0xFD)
            .chain((0..rng.random_range(1..300)).map(|_| rng.random()))
            .collect(),
    }
}

/// Drops the kernel counted on the local UDP socket at `port` (`/proc/net/udp`).
fn kernel_drops(port: u16) -> Option<u64> {
    let text = std::fs::read_to_string("/proc/net/udp").ok()?;
    autopilot::gcs::health::kernel_drops(&text, port)
}

/// Sleeps to a 50 Hz schedule for `length` and returns how late each wake-up was, sorted.
fn sleeper(length: Duration) -> Vec<Duration> {
    let period = Duration::from_millis(20);
    let start = Instant::now();
    let mut late = Vec::new();
    for k in 1u32.. {
        let due = start + period * k;
        if due > start + length {
            break;
        }
        std::thread::sleep(due.saturating_duration_since(Instant::now()));
        late.push(Instant::now().saturating_duration_since(due));
    }
    late.sort_unstable();
    late
}

/// The `q`-quantile of sorted `v` [ms] (0 when empty).
fn quantile_ms(v: &[Duration], q: f64) -> f64 {
    let k = ((q * v.len() as f64).ceil() as usize).clamp(1, v.len().max(1));
    v.get(k - 1).map_or(0.0, |d| d.as_secs_f64() * 1e3)
}

/// One station's flood: `rate_hz` datagrams a second for `flood`, a GCS HEARTBEAT every second.
fn flood(
    mut gs: GroundStation,
    cfg: &Config,
    index: usize,
    start: Instant,
) -> anyhow::Result<(GroundStation, StationReport)> {
    let mut rng = ChaCha8Rng::seed_from_u64(cfg.seed.wrapping_add(index as u64));
    let rate = cfg.rate_hz / cfg.stations as f64;
    let good = autopilot::gcs::frame::encode(
        &autopilot::gcs::frame::Outbound::Message(random_message(&mut rng, gs.target)),
        crate::station::SYSTEM,
        crate::station::COMPONENT,
        0,
    );
    let mut report = StationReport::default();
    let mut sent = 0u64;
    let mut beats = 0u64;
    let mut buf = [0u8; 2048];
    gs.set_read_timeout(Duration::from_millis(1))?;
    while start.elapsed() < cfg.flood {
        let t = start.elapsed().as_secs_f64();
        if (t as u64) >= beats {
            beats += 1;
            gs.send(MavMessage::HEARTBEAT(HEARTBEAT_DATA {
                mavtype: MavType::MAV_TYPE_GCS,
                autopilot: MavAutopilot::MAV_AUTOPILOT_INVALID,
                ..HEARTBEAT_DATA::DEFAULT
            }))?;
        }
        let due = (t * rate) as u64;
        while sent < due {
            sent += 1;
            if rng.random_bool(cfg.malformed) {
                gs.send_bytes(&malformed(&mut rng, &good))?;
                report.sent_malformed += 1;
            } else {
                let m = random_message(&mut rng, gs.target);
                gs.send(m)?;
                report.sent_valid += 1;
            }
        }
        // Counted from the raw bytes (the daemon sends one frame a datagram): decoding the
        // thousands of replies a second would load the machine the daemon runs on.
        if let Some(n) = gs.receive_raw(&mut buf) {
            if n >= 12 && buf[0] == 0xFD && buf[7..10] == [0, 0, 0] {
                report.heartbeats += 1;
            }
        }
    }
    gs.set_read_timeout(Duration::from_millis(20))?;
    Ok((gs, report))
}

/// Runs one load test: starts the daemon (a `udpin` endpoint on loopback), connects
/// `cfg.stations` ground stations, waits for a health report, floods, waits for the next
/// report, optionally bursts, and stops the daemon.
///
/// # Errors
/// A station that never hears the vehicle, a missing health report, socket errors.
pub fn run(cfg: &Config) -> anyhow::Result<Report> {
    let probe = std::net::UdpSocket::bind("127.0.0.1:0")?;
    let port = probe.local_addr()?.port();
    drop(probe);
    let d = Daemon::start(&Options {
        gcs: vec![format!("udpin:127.0.0.1:{port}")],
        state_dir: temp_dir(&cfg.name),
        ..Options::default()
    });
    let addr: SocketAddr = format!("127.0.0.1:{port}").parse()?;
    let hb = MavMessage::HEARTBEAT(HEARTBEAT_DATA {
        mavtype: MavType::MAV_TYPE_GCS,
        ..HEARTBEAT_DATA::default()
    });
    let mut stations = Vec::new();
    std::thread::sleep(Duration::from_millis(300));
    for _ in 0..cfg.stations {
        let mut gs = GroundStation::bind()?;
        gs.set_vehicle(addr);
        gs.send(hb.clone())?;
        stations.push(gs);
    }
    for gs in &mut stations {
        gs.wait_heartbeat(Duration::from_secs(3))?;
    }
    // A report from before the flood (they come at 1 Hz).
    let t = Instant::now();
    stations[0].pump(Duration::from_millis(1100));
    let before = health(&stations[0], t, Instant::now(), false)
        .ok_or_else(|| anyhow::anyhow!("no health report before the flood"))?;
    let start = Instant::now();
    let flood_length = cfg.flood;
    let prober = std::thread::spawn(move || sleeper(flood_length));
    let handles: Vec<_> = stations
        .into_iter()
        .enumerate()
        .map(|(i, gs)| {
            let cfg = cfg.clone();
            std::thread::spawn(move || flood(gs, &cfg, i, start))
        })
        .collect();
    let mut stations = Vec::new();
    let mut reports = Vec::new();
    for h in handles {
        let (gs, r) = h
            .join()
            .map_err(|_| anyhow::anyhow!("station thread panicked"))??;
        stations.push(gs);
        reports.push(r);
    }
    let end = Instant::now();
    let late = prober
        .join()
        .map_err(|_| anyhow::anyhow!("probe thread panicked"))?;
    let probe_ms = [0.5, 0.99, 1.0].map(|q| quantile_ms(&late, q));
    stations[0].pump(Duration::from_millis(1100));
    let after = health(&stations[0], end, Instant::now(), true)
        .ok_or_else(|| anyhow::anyhow!("no health report after the flood"))?;
    let (mut after_burst, mut heartbeats_after_burst) = (after, 0);
    if cfg.burst > 0 {
        let gs = &mut stations[1 % cfg.stations];
        for _ in 0..cfg.burst {
            gs.send(MavMessage::PARAM_REQUEST_READ(PARAM_REQUEST_READ_DATA {
                param_index: 0,
                target_system: gs.target,
                target_component: 1,
                param_id: "".into(),
            }))?;
        }
        let t = Instant::now();
        stations[0].pump(Duration::from_millis(1500));
        heartbeats_after_burst = stations[0].count_since(0, t);
        // The last report: the daemon reads the kernel's drop counts every 250 ms.
        after_burst = health(
            &stations[0],
            t + Duration::from_millis(500),
            Instant::now(),
            false,
        )
        .ok_or_else(|| anyhow::anyhow!("no health report after the burst"))?;
    }
    let kernel_drops = kernel_drops(port);
    d.stop()?;
    let sys_status = stations[0]
        .log
        .iter()
        .rev()
        .find_map(|r| match &r.frame.message {
            Some(MavMessage::SYS_STATUS(s)) => Some(s.clone()),
            _ => None,
        });
    Ok(Report {
        stations: reports,
        flood: end - start,
        before,
        after,
        after_burst,
        heartbeats_after_burst,
        burst_sent: cfg.burst,
        kernel_drops,
        sys_status,
        probe_ms,
    })
}
