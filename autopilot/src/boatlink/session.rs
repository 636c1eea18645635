//! The daemon's boat link: a [`Link`] plus the [`Codec`] and the [`LinkHealth`], with the
//! reconnect bookkeeping. Blocking; run it on its own thread.

use super::codec::{Codec, CodecStats, Inbound};
use super::health::{LinkHealth, LinkState};
use super::link::{Link, LinkError, Received};
use crate::actuation::ThrusterCommand;
use crate::time::Instant;
use std::time::Duration;

/// Counters of the session.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct SessionStats {
    /// Codec counters.
    pub codec: CodecStats,
    /// Commands that could not be sent (link down).
    pub send_failures: u32,
    /// Times the link was found disconnected.
    pub disconnects: u32,
    /// Times the link (re)connected.
    pub connections: u32,
}

/// The boat link, daemon side.
pub struct BoatLink<L> {
    link: L,
    codec: Codec,
    health: LinkHealth,
    buf: Vec<u8>,
    send_failures: u32,
    disconnects: u32,
    seen_connections: u32,
    was_connected: bool,
}

impl<L: Link> BoatLink<L> {
    /// Wraps `link`.
    pub fn new(link: L, codec: Codec, health: LinkHealth) -> Self {
        Self {
            link,
            codec,
            health,
            buf: vec![0; 4096],
            send_failures: 0,
            disconnects: 0,
            seen_connections: 0,
            was_connected: false,
        }
    }

    /// Sends the next thruster command; returns its sequence number.
    ///
    /// # Errors
    /// The link's error (counted; the link keeps trying to reconnect).
    pub fn send_command(&mut self, cmd: &ThrusterCommand, armed: bool) -> Result<u16, LinkError> {
        let mut frame = Vec::with_capacity(64);
        let seq = self.codec.encode_command(cmd, armed, &mut frame);
        let r = self.link.send(&frame);
        self.track_connection();
        match r {
            Ok(()) => Ok(seq),
            Err(e) => {
                self.codec.frame_not_sent();
                self.send_failures += 1;
                Err(e)
            }
        }
    }

    /// Reads once (waiting at most `timeout`) and returns what was decoded, updating the
    /// link health with the arrival time `now`.
    ///
    /// # Errors
    /// The link's error.
    pub fn poll(&mut self, now: Instant, timeout: Duration) -> Result<Vec<Inbound>, LinkError> {
        let mut out = Vec::new();
        let r = self.link.recv(&mut self.buf, timeout);
        self.track_connection();
        match r? {
            Received::Nothing => {}
            Received::Stream(n) => self
                .codec
                .decode(&self.buf[..n.min(self.buf.len())], &mut out),
            Received::Datagram(n) => {
                self.codec
                    .decode(&self.buf[..n.min(self.buf.len())], &mut out);
                self.codec.end_datagram();
            }
        }
        for m in &out {
            match m {
                Inbound::Heartbeat => self.health.on_heartbeat(now),
                Inbound::Status(s) => self.health.on_status(now, s.watchdog, s.last_seq),
                Inbound::Distance(_) | Inbound::Other => {}
            }
        }
        self.health.update(now);
        Ok(out)
    }

    fn track_connection(&mut self) {
        let c = self.link.connections();
        if c != self.seen_connections {
            // A new connection: the firmware may have restarted; start framing afresh.
            self.seen_connections = c;
            self.codec.restart();
        }
        let connected = self.link.is_connected();
        if self.was_connected && !connected {
            self.disconnects += 1;
        }
        self.was_connected = connected;
    }

    /// The link state at `now` (failsafe input).
    #[must_use]
    pub fn state(&self, now: Instant) -> LinkState {
        self.health.state(now)
    }

    /// The health record.
    #[must_use]
    pub fn health(&self) -> &LinkHealth {
        &self.health
    }

    /// Counters.
    #[must_use]
    pub fn stats(&self) -> SessionStats {
        SessionStats {
            codec: self.codec.stats(),
            send_failures: self.send_failures,
            disconnects: self.disconnects,
            connections: self.link.connections(),
        }
    }

    /// The link.
    #[must_use]
    pub fn link(&self) -> &L {
        &self.link
    }
}
