//! Streaming decoder for what an RPLidar sends: descriptors, single answers and measurement
//! nodes, resynchronising after garbage (sans-IO: bytes in, events out).
//!
//! Outside a scan the decoder hunts for `A5 5A`; everything else is counted as garbage. Once a
//! measurement descriptor arrived it reads 5-byte nodes; a candidate that fails the node checks
//! (start flag vs. its inverse, check bit, angle < 360°) costs one byte and the search goes on
//! from the next, so a glitch loses at most the nodes it overlaps.

use super::protocol::{
    Descriptor, DeviceInfo, Health, Node, SendMode, DESCRIPTOR_LEN, NODE_LEN, SYNC_1, SYNC_2,
    TYPE_HEALTH, TYPE_INFO, TYPE_MEASUREMENT,
};

/// Answers longer than this are not followed (the protocol's single answers are ≤ 84 bytes).
const MAX_ANSWER_LEN: u32 = 1024;

/// Something decoded.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Event {
    /// GET_INFO answer.
    Info(DeviceInfo),
    /// GET_HEALTH answer.
    Health(Health),
    /// The measurement descriptor: nodes follow.
    ScanStarted,
    /// One measurement.
    Node(Node),
    /// A single answer of a type this driver does not use.
    Other {
        /// Its data type.
        data_type: u8,
        /// Its length [bytes].
        len: u32,
    },
}

/// What the decoder skipped.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct DecoderStats {
    /// Bytes outside any descriptor or valid node.
    pub garbage_bytes: u64,
    /// Node candidates that failed the checks.
    pub bad_nodes: u64,
    /// Descriptors with a length/type combination that cannot be followed.
    pub bad_descriptors: u64,
    /// Valid nodes.
    pub nodes: u64,
}

#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum State {
    Hunting,
    Answer { descriptor: Descriptor },
    Scanning,
}

/// The decoder.
#[derive(Debug, Clone)]
pub struct Decoder {
    buf: Vec<u8>,
    state: State,
    stats: DecoderStats,
}

impl Default for Decoder {
    fn default() -> Self {
        Self::new()
    }
}

impl Decoder {
    /// A decoder looking for a descriptor.
    #[must_use]
    pub fn new() -> Self {
        Self {
            buf: Vec::with_capacity(256),
            state: State::Hunting,
            stats: DecoderStats::default(),
        }
    }

    /// Counters.
    #[must_use]
    pub fn stats(&self) -> DecoderStats {
        self.stats
    }

    /// Forgets buffered bytes and scan mode (after sending STOP or RESET).
    pub fn reset(&mut self) {
        self.buf.clear();
        self.state = State::Hunting;
    }

    /// Whether measurement nodes are expected.
    #[must_use]
    pub fn scanning(&self) -> bool {
        self.state == State::Scanning
    }

    /// Feeds bytes; decoded events are appended to `out`.
    pub fn push(&mut self, bytes: &[u8], out: &mut Vec<Event>) {
        self.buf.extend_from_slice(bytes);
        let mut pos = 0;
        loop {
            let rest = &self.buf[pos..];
            match self.state {
                State::Hunting => {
                    let Some(at) = rest.windows(2).position(|w| w == [SYNC_1, SYNC_2]) else {
                        // Keep a trailing A5: it may start a descriptor.
                        let keep = usize::from(rest.last() == Some(&SYNC_1));
                        self.stats.garbage_bytes += (rest.len() - keep) as u64;
                        pos += rest.len() - keep;
                        break;
                    };
                    self.stats.garbage_bytes += at as u64;
                    pos += at;
                    let Some(d) = self.buf.get(pos..pos + DESCRIPTOR_LEN) else {
                        break;
                    };
                    let mut raw = [0u8; DESCRIPTOR_LEN];
                    raw.copy_from_slice(d);
                    match Descriptor::parse(&raw) {
                        Some(desc) => {
                            pos += DESCRIPTOR_LEN;
                            self.on_descriptor(desc, out);
                        }
                        None => pos += 1,
                    }
                }
                State::Answer { descriptor } => {
                    let len = descriptor.len as usize;
                    let Some(body) = rest.get(..len) else { break };
                    out.push(match descriptor.data_type {
                        TYPE_INFO => DeviceInfo::parse(body).map_or(
                            Event::Other {
                                data_type: TYPE_INFO,
                                len: descriptor.len,
                            },
                            Event::Info,
                        ),
                        TYPE_HEALTH => Health::parse(body).map_or(
                            Event::Other {
                                data_type: TYPE_HEALTH,
                                len: descriptor.len,
                            },
                            Event::Health,
                        ),
                        t => Event::Other {
                            data_type: t,
                            len: descriptor.len,
                        },
                    });
                    pos += len;
                    self.state = State::Hunting;
                }
                State::Scanning => {
                    let Some(c) = rest.get(..NODE_LEN) else { break };
                    let mut raw = [0u8; NODE_LEN];
                    raw.copy_from_slice(c);
                    if let Some(node) = Node::parse(&raw) {
                        self.stats.nodes += 1;
                        out.push(Event::Node(node));
                        pos += NODE_LEN;
                    } else {
                        self.stats.bad_nodes += 1;
                        self.stats.garbage_bytes += 1;
                        pos += 1;
                    }
                }
            }
        }
        self.buf.drain(..pos);
    }

    fn on_descriptor(&mut self, d: Descriptor, out: &mut Vec<Event>) {
        match d.mode {
            SendMode::Multiple if d.data_type == TYPE_MEASUREMENT && d.len == NODE_LEN as u32 => {
                self.state = State::Scanning;
                out.push(Event::ScanStarted);
            }
            SendMode::Single if d.len <= MAX_ANSWER_LEN => {
                self.state = State::Answer { descriptor: d };
            }
            _ => {
                self.stats.bad_descriptors += 1;
                self.state = State::Hunting;
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::lidar::protocol::{HealthStatus, Request};

    fn node(start: bool, deg: f64, mm: f64) -> Node {
        Node {
            start,
            quality: 40,
            angle_q6: (deg * 64.0) as u16,
            distance_q2: (mm * 4.0) as u16,
        }
    }

    /// A device session as bytes, written from the protocol description.
    fn session() -> (Vec<u8>, Vec<Node>) {
        let mut b = Vec::new();
        b.extend(Request::GetInfo.answer().unwrap().encode());
        b.extend([0x18, 0x1D, 0x01, 0x07]);
        b.extend([0xAB; 16]);
        b.extend(Request::GetHealth.answer().unwrap().encode());
        b.extend([0x00, 0x00, 0x00]);
        b.extend(Request::Scan.answer().unwrap().encode());
        let nodes: Vec<Node> = (0..720)
            .map(|i| node(i % 360 == 0, f64::from(i % 360), 500.0 + f64::from(i)))
            .collect();
        for n in &nodes {
            b.extend(n.encode());
        }
        (b, nodes)
    }

    fn decode_in_chunks(bytes: &[u8], chunk: usize) -> (Vec<Event>, DecoderStats) {
        let mut d = Decoder::new();
        let mut out = Vec::new();
        for c in bytes.chunks(chunk) {
            d.push(c, &mut out);
        }
        (out, d.stats())
    }

    #[test]
    fn golden_session_decodes_whatever_the_chunking() {
        let (bytes, nodes) = session();
        for chunk in [1, 2, 3, 5, 7, 64, bytes.len()] {
            let (ev, stats) = decode_in_chunks(&bytes, chunk);
            let Event::Info(info) = ev[0] else {
                panic!("{:?}", ev[0])
            };
            assert_eq!(
                (info.model, info.firmware_major, info.firmware_minor),
                (0x18, 1, 29)
            );
            assert_eq!(
                ev[1],
                Event::Health(Health {
                    status: HealthStatus::Good,
                    error_code: 0
                })
            );
            assert_eq!(ev[2], Event::ScanStarted);
            let got: Vec<Node> = ev[3..]
                .iter()
                .map(|e| match e {
                    Event::Node(n) => *n,
                    e => panic!("{e:?}"),
                })
                .collect();
            assert_eq!(got, nodes, "chunk {chunk}");
            assert_eq!(stats.garbage_bytes, 0);
        }
    }

    #[test]
    fn resynchronises_after_garbage() {
        let (bytes, nodes) = session();
        let scan_at = bytes.len() - nodes.len() * NODE_LEN;
        let mut noisy = vec![0x00, 0xA5, 0x13, 0xA5]; // garbage before the first descriptor
        noisy.extend(&bytes[..scan_at + 100 * NODE_LEN]);
        // Line noise mid-scan: 3 stray bytes that fail the node checks, then a cut node.
        noisy.extend([0xFF, 0xFF, 0xFF]);
        noisy.extend(&bytes[scan_at + 200 * NODE_LEN + 2..]);
        let (ev, stats) = decode_in_chunks(&noisy, 13);
        assert!(matches!(ev[0], Event::Info(_)));
        let got: Vec<Node> = ev
            .iter()
            .filter_map(|e| {
                if let Event::Node(n) = e {
                    Some(*n)
                } else {
                    None
                }
            })
            .collect();
        // All 100 nodes before the glitch, and every node after the cut one (index 200).
        assert_eq!(got[..100], nodes[..100]);
        let tail = &nodes[201..];
        assert_eq!(&got[got.len() - tail.len()..], tail);
        // At most a handful of false nodes during resync (≤ 2 while out of step).
        assert!(got.len() <= 100 + tail.len() + 2, "{} nodes", got.len());
        assert!(
            stats.garbage_bytes >= 4 && stats.bad_nodes >= 1,
            "{stats:?}"
        );
    }

    #[test]
    fn unknown_or_absurd_descriptors_are_skipped() {
        let mut b = Descriptor {
            len: 4,
            mode: SendMode::Single,
            data_type: 0x99,
        }
        .encode()
        .to_vec();
        b.extend([1, 2, 3, 4]);
        b.extend(
            Descriptor {
                len: 0x3FFF_FFFF,
                mode: SendMode::Single,
                data_type: 0x04,
            }
            .encode(),
        );
        b.extend(Request::GetHealth.answer().unwrap().encode());
        b.extend([0x01, 0x05, 0x00]);
        let (ev, stats) = decode_in_chunks(&b, 4);
        assert_eq!(
            ev[0],
            Event::Other {
                data_type: 0x99,
                len: 4
            }
        );
        assert_eq!(
            ev[1],
            Event::Health(Health {
                status: HealthStatus::Warning,
                error_code: 5
            })
        );
        assert_eq!(stats.bad_descriptors, 1);
    }
}
