//! The transport under the boat link: one trait, a serial port (the real boat) or UDP (SITL).

use std::time::Duration;

/// What a read returned.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Received {
    /// Nothing within the timeout.
    Nothing,
    /// `n` bytes of a byte stream (frames may be split across reads).
    Stream(usize),
    /// One whole datagram of `n` bytes: parse it on its own (DESIGN.md "Known traps").
    Datagram(usize),
}

/// A link failure.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum LinkError {
    /// The device is gone (unplugged, pty closed) or could not be opened; the link retries.
    #[error("boat link {link} disconnected: {reason}")]
    Disconnected {
        /// Which link.
        link: String,
        /// Why.
        reason: String,
    },
    /// Any other I/O failure.
    #[error("boat link {link}: {source}")]
    Io {
        /// Which link.
        link: String,
        /// The error.
        source: std::io::Error,
    },
}

/// A bidirectional byte link to the firmware. Blocking with timeouts: the daemon runs it on
/// its own thread (or `spawn_blocking`).
pub trait Link: Send {
    /// Sends one encoded frame (whole: a datagram link sends it as one datagram).
    ///
    /// # Errors
    /// [`LinkError`]; after `Disconnected` the link tries to reconnect on later calls.
    fn send(&mut self, frame: &[u8]) -> Result<(), LinkError>;

    /// Reads what arrived, waiting at most `timeout`.
    ///
    /// # Errors
    /// [`LinkError`]; after `Disconnected` the link tries to reconnect on later calls.
    fn recv(&mut self, buf: &mut [u8], timeout: Duration) -> Result<Received, LinkError>;

    /// Whether the link is currently connected.
    fn is_connected(&self) -> bool;

    /// Times the link (re)connected.
    fn connections(&self) -> u32;

    /// A human-readable name (`serial:/dev/ttyACM0@115200`, `udp:127.0.0.1:14560`).
    fn describe(&self) -> String;
}
