//! An emulated RPLidar A1 speaking the real serial protocol (sans-IO): request bytes in,
//! answer bytes out, measurement nodes paced by the simulated clock at the device's sample
//! rate, one revolution taken from the lidar model at each start flag.

use autopilot::lidar::protocol::{DeviceInfo, Health, HealthStatus, Node, Request, SYNC_1};
use autopilot::sensors::Scan;
use autopilot::time::Instant;
use std::collections::VecDeque;
use std::f64::consts::TAU;

/// Quality reported for a beam with a return (6-bit field; the A1 reports ~47 on a wall).
const QUALITY: u8 = 47;

/// Where revolutions come from: the simulator's lidar model at the boat's pose.
pub trait ScanSource {
    /// A revolution as seen at `now`.
    fn scan(&mut self, now: Instant) -> Scan;
}

impl<F: FnMut(Instant) -> Scan> ScanSource for F {
    fn scan(&mut self, now: Instant) -> Scan {
        self(now)
    }
}

/// Counters.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct EmulatorStats {
    /// Requests understood.
    pub requests: u64,
    /// Bytes that were not a request.
    pub garbage_bytes: u64,
    /// Nodes sent.
    pub nodes: u64,
    /// Revolutions started.
    pub revolutions: u64,
}

/// The emulated device.
#[derive(Debug, Clone)]
pub struct Emulator {
    info: DeviceInfo,
    health: Health,
    sample_period_us: u64,
    rx: Vec<u8>,
    out: VecDeque<u8>,
    scanning: bool,
    current: Vec<Node>,
    next_node: usize,
    next_node_at_us: u64,
    stats: EmulatorStats,
}

impl Emulator {
    /// An A1 (model 0x18, firmware 1.29, hardware 7) sampling at `sample_rate_hz`.
    #[must_use]
    pub fn new(sample_rate_hz: f64) -> Self {
        let period = if sample_rate_hz.is_finite() && sample_rate_hz > 0.0 {
            1e6 / sample_rate_hz
        } else {
            500.0
        };
        Self {
            info: DeviceInfo {
                model: 0x18,
                firmware_major: 1,
                firmware_minor: 29,
                hardware: 7,
                serial: *b"SAUCER-SIM-LIDAR",
            },
            health: Health {
                status: HealthStatus::Good,
                error_code: 0,
            },
            sample_period_us: (period.round() as u64).max(1),
            rx: Vec::new(),
            out: VecDeque::new(),
            scanning: false,
            current: Vec::new(),
            next_node: 0,
            next_node_at_us: 0,
            stats: EmulatorStats::default(),
        }
    }

    /// Makes GET_HEALTH report `health` (to test the driver's reaction).
    pub fn set_health(&mut self, health: Health) {
        self.health = health;
    }

    /// Counters.
    #[must_use]
    pub fn stats(&self) -> EmulatorStats {
        self.stats
    }

    /// Whether a scan is running.
    #[must_use]
    pub fn scanning(&self) -> bool {
        self.scanning
    }

    /// Bytes from the host at `now`.
    pub fn receive(&mut self, bytes: &[u8], now: Instant) {
        self.rx.extend_from_slice(bytes);
        let mut pos = 0;
        while pos < self.rx.len() {
            if self.rx[pos] != SYNC_1 {
                self.stats.garbage_bytes += 1;
                pos += 1;
                continue;
            }
            let Some(&cmd) = self.rx.get(pos + 1) else {
                break;
            };
            if cmd & 0x80 != 0 {
                // A request with a payload (e.g. EXPRESS_SCAN): A5 cmd size payload checksum.
                let Some(&size) = self.rx.get(pos + 2) else {
                    break;
                };
                let total = 3 + usize::from(size) + 1;
                if self.rx.len() < pos + total {
                    break;
                }
                self.stats.garbage_bytes += total as u64; // not supported: ignored like unknown
                pos += total;
                continue;
            }
            pos += 2;
            match Request::from_command(cmd) {
                Some(r) => {
                    self.stats.requests += 1;
                    self.handle(r, now);
                }
                None => self.stats.garbage_bytes += 2,
            }
        }
        self.rx.drain(..pos);
    }

    fn handle(&mut self, r: Request, now: Instant) {
        match r {
            Request::Stop | Request::Reset => {
                self.scanning = false;
                self.out.clear();
            }
            Request::GetInfo => {
                self.queue_descriptor(r);
                self.out.extend(self.info.encode());
            }
            Request::GetHealth => {
                self.queue_descriptor(r);
                self.out.extend(self.health.encode());
            }
            Request::Scan => {
                self.queue_descriptor(r);
                self.scanning = true;
                self.current.clear();
                self.next_node = 0;
                self.next_node_at_us = now.as_micros();
            }
        }
    }

    fn queue_descriptor(&mut self, r: Request) {
        if let Some(d) = r.answer() {
            self.out.extend(d.encode());
        }
    }

    /// Emits the nodes due by `now`, taking a new revolution from `source` at each turn.
    pub fn poll(&mut self, now: Instant, source: &mut impl ScanSource) {
        while self.scanning && self.next_node_at_us <= now.as_micros() {
            if self.next_node >= self.current.len() {
                self.current = nodes_of(&source.scan(Instant::from_micros(self.next_node_at_us)));
                self.next_node = 0;
                self.stats.revolutions += 1;
                if self.current.is_empty() {
                    break;
                }
            }
            if let Some(n) = self.current.get(self.next_node) {
                self.out.extend(n.encode());
                self.stats.nodes += 1;
            }
            self.next_node += 1;
            self.next_node_at_us += self.sample_period_us;
        }
    }

    /// Moves pending output bytes into `out`.
    pub fn transmit(&mut self, out: &mut Vec<u8>) {
        out.extend(self.out.drain(..));
    }
}

/// A revolution as the device would report it: clockwise angles in [0°, 360°) starting at
/// the smallest, first node flagged as start; no return = distance 0, quality 0.
#[must_use]
pub fn nodes_of(scan: &Scan) -> Vec<Node> {
    let mut nodes: Vec<Node> = scan
        .beams
        .iter()
        .map(|b| {
            let deg = b.angle_body_rad.rem_euclid(TAU).to_degrees();
            let angle_q6 = ((deg * 64.0).round() as u32 % u32::from(Node::ANGLE_Q6_LIMIT)) as u16;
            let (quality, distance_q2) = match b.range_m {
                Some(r) if r.is_finite() && r > 0.0 => (
                    QUALITY,
                    (r * 4000.0).round().min(f64::from(u16::MAX)) as u16,
                ),
                _ => (0, 0),
            };
            Node {
                start: false,
                quality,
                angle_q6,
                distance_q2,
            }
        })
        .collect();
    nodes.sort_by_key(|n| n.angle_q6);
    if let Some(first) = nodes.first_mut() {
        first.start = true;
    }
    nodes
}

#[cfg(test)]
mod tests {
    use super::*;
    use autopilot::lidar::{Decoder, Event};
    use autopilot::sensors::Beam;

    fn scan(n: usize) -> Scan {
        Scan {
            stamp: Instant::ZERO,
            beams: (0..n)
                .map(|k| Beam {
                    angle_body_rad: autopilot::frames::wrap_pi(k as f64 * TAU / n as f64),
                    range_m: (k % 7 != 0).then_some(1.0 + k as f64 * 0.01),
                })
                .collect(),
            range_min_m: 0.15,
            range_max_m: 6.0,
        }
    }

    #[test]
    fn answers_requests_and_paces_nodes() {
        let mut emu = Emulator::new(2000.0);
        let mut src = |_t: Instant| scan(360);
        let mut bytes = Vec::new();
        emu.receive(&[0x00, 0xA5, 0x50, 0xA5, 0x52, 0xA5, 0x20], Instant::ZERO);
        // 0.5 s at 2 kHz = 1000 nodes (+1 for t = 0).
        emu.poll(Instant::from_micros(500_000), &mut src);
        emu.transmit(&mut bytes);
        let mut d = Decoder::new();
        let mut ev = Vec::new();
        d.push(&bytes, &mut ev);
        assert!(matches!(ev[0], Event::Info(i) if i.model == 0x18));
        assert!(matches!(ev[1], Event::Health(h) if h.status == HealthStatus::Good));
        assert_eq!(ev[2], Event::ScanStarted);
        let nodes: Vec<Node> = ev[3..]
            .iter()
            .filter_map(|e| {
                if let Event::Node(n) = e {
                    Some(*n)
                } else {
                    None
                }
            })
            .collect();
        assert_eq!(nodes.len(), 1001);
        assert_eq!(
            nodes.iter().filter(|n| n.start).count(),
            3,
            "starts at 0, 360, 720"
        );
        // Beam 3 (3°, 1.03 m) → q6 192, q2 4120.
        assert_eq!(
            (nodes[3].angle_q6, nodes[3].distance_q2, nodes[3].quality),
            (192, 4120, 47)
        );
        assert_eq!(
            (nodes[7].distance_q2, nodes[7].quality),
            (0, 0),
            "no return"
        );
        assert_eq!(emu.stats().garbage_bytes, 1);
        // STOP ends the stream.
        emu.receive(&[0xA5, 0x25], Instant::from_micros(500_000));
        emu.poll(Instant::from_micros(900_000), &mut src);
        bytes.clear();
        emu.transmit(&mut bytes);
        assert!(bytes.is_empty());
    }
}
