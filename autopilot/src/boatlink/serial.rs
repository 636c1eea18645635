//! Serial boat link (the real boat's USB serial, or a pseudo-terminal in SITL): 115 200 8N1,
//! reconnecting after the device disappears (unplug and re-plug, or a pty closed and
//! reopened at the same path).

use super::link::{Link, LinkError, Received};
use serialport::{DataBits, FlowControl, Parity, SerialPort, StopBits};
use std::io::{ErrorKind, Read, Write};
use std::time::{Duration, Instant};

/// Baud rate of the boat link.
pub const BAUD: u32 = 115_200;

/// A serial port by path, reopened on failure.
pub struct SerialLink {
    path: String,
    baud: u32,
    port: Option<Box<dyn SerialPort>>,
    retry_every: Duration,
    next_attempt: Instant,
    connections: u32,
    last_error: String,
}

impl std::fmt::Debug for SerialLink {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("SerialLink")
            .field("path", &self.path)
            .field("connected", &self.port.is_some())
            .field("connections", &self.connections)
            .finish_non_exhaustive()
    }
}

impl SerialLink {
    /// A link to `path` at `baud` (8N1, no flow control). Does not open yet: the first
    /// [`Link::send`] / [`Link::recv`] does, and retries every `retry_every` while it fails.
    #[must_use]
    pub fn new(path: &str, baud: u32, retry_every: Duration) -> Self {
        Self {
            path: path.to_owned(),
            baud,
            port: None,
            retry_every,
            next_attempt: Instant::now(),
            connections: 0,
            last_error: "not opened yet".to_owned(),
        }
    }

    fn disconnected(&self) -> LinkError {
        LinkError::Disconnected {
            link: self.describe(),
            reason: self.last_error.clone(),
        }
    }

    fn drop_port(&mut self, reason: String) -> LinkError {
        self.port = None;
        self.last_error = reason;
        self.next_attempt = Instant::now() + self.retry_every;
        self.disconnected()
    }

    fn ensure_open(&mut self) -> Result<&mut Box<dyn SerialPort>, LinkError> {
        if self.port.is_none() {
            if Instant::now() < self.next_attempt {
                return Err(self.disconnected());
            }
            let opened = serialport::new(&self.path, self.baud)
                .data_bits(DataBits::Eight)
                .parity(Parity::None)
                .stop_bits(StopBits::One)
                .flow_control(FlowControl::None)
                .timeout(Duration::from_millis(10))
                .open();
            match opened {
                Ok(p) => {
                    // Stale bytes from before the (re)connect would only be a partial frame.
                    let _nothing_to_discard = p.clear(serialport::ClearBuffer::Input);
                    self.port = Some(p);
                    self.connections += 1;
                }
                Err(e) => return Err(self.drop_port(e.to_string())),
            }
        }
        let err = self.disconnected();
        self.port.as_mut().ok_or(err)
    }
}

fn is_gone(e: &std::io::Error) -> bool {
    // A vanished USB device gives EIO/ENXIO, a pty whose master closed gives POLLHUP, which
    // `serialport` reports as BrokenPipe.
    matches!(e.kind(), ErrorKind::BrokenPipe | ErrorKind::NotConnected | ErrorKind::UnexpectedEof)
        || matches!(e.raw_os_error(), Some(5 | 6 | 19)) // EIO, ENXIO, ENODEV
        || e.to_string().contains("Input/output error")
}

impl Link for SerialLink {
    fn send(&mut self, frame: &[u8]) -> Result<(), LinkError> {
        let port = self.ensure_open()?;
        let r = port.write_all(frame).and_then(|()| port.flush());
        match r {
            Ok(()) => Ok(()),
            Err(e) if is_gone(&e) => Err(self.drop_port(e.to_string())),
            Err(source) => Err(LinkError::Io {
                link: self.describe(),
                source,
            }),
        }
    }

    fn recv(&mut self, buf: &mut [u8], timeout: Duration) -> Result<Received, LinkError> {
        let port = match self.ensure_open() {
            Ok(p) => p,
            Err(e) => {
                // Do not spin: a closed link still takes its timeout.
                std::thread::sleep(timeout.min(self.retry_every));
                return Err(e);
            }
        };
        if let Err(source) = port.set_timeout(timeout) {
            return Err(self.drop_port(source.to_string()));
        }
        match port.read(buf) {
            Ok(0) => Err(self.drop_port("end of file".to_owned())),
            Ok(n) => Ok(Received::Stream(n)),
            Err(e)
                if matches!(
                    e.kind(),
                    ErrorKind::TimedOut | ErrorKind::WouldBlock | ErrorKind::Interrupted
                ) =>
            {
                Ok(Received::Nothing)
            }
            Err(e) if is_gone(&e) => Err(self.drop_port(e.to_string())),
            Err(source) => Err(LinkError::Io {
                link: self.describe(),
                source,
            }),
        }
    }

    fn is_connected(&self) -> bool {
        self.port.is_some()
    }

    fn connections(&self) -> u32 {
        self.connections
    }

    fn describe(&self) -> String {
        format!("serial:{}@{}", self.path, self.baud)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::boatlink::codec::{Codec, Inbound};
    use crate::boatlink::command::WireScaling;
    use firmware::command::WatchdogState;
    use firmware::link::Transmitter;
    use serialport::TTYPort;

    fn heartbeat() -> Vec<u8> {
        let mut buf = [0u8; 280];
        let n = Transmitter::new(1)
            .heartbeat(WatchdogState::Active, &mut buf)
            .unwrap();
        buf[..n].to_vec()
    }

    /// A pty pair published under a stable symlink, like a udev by-id link.
    fn plug(link: &std::path::Path) -> (TTYPort, TTYPort) {
        let (master, slave) = TTYPort::pair().unwrap();
        let tmp = link.with_extension("new");
        let _ = std::fs::remove_file(&tmp);
        std::os::unix::fs::symlink(slave.name().unwrap(), &tmp).unwrap();
        std::fs::rename(&tmp, link).unwrap();
        (master, slave)
    }

    fn recv_all(link: &mut SerialLink, codec: &mut Codec, wait: Duration) -> Vec<Inbound> {
        let mut out = Vec::new();
        let mut buf = [0u8; 512];
        let until = Instant::now() + wait;
        while Instant::now() < until {
            if let Ok(Received::Stream(n)) = link.recv(&mut buf, Duration::from_millis(10)) {
                codec.decode(&buf[..n], &mut out);
            }
        }
        out
    }

    #[test]
    fn split_frames_reassemble_and_replug_reconnects() {
        let dir = std::env::temp_dir().join(format!("boatlink-serial-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let path = dir.join("boat");
        let (mut master, slave) = plug(&path);
        let mut link = SerialLink::new(path.to_str().unwrap(), BAUD, Duration::from_millis(20));
        let mut codec = Codec::new(
            1,
            WireScaling {
                max_forward_n: 1.0,
                max_reverse_n: 1.0,
                servo_min_rad: -1.0,
                servo_max_rad: 1.0,
            },
        );
        let mut buf = [0u8; 64];
        assert!(matches!(
            link.recv(&mut buf, Duration::from_millis(10)),
            Ok(Received::Nothing)
        ));
        assert!(link.is_connected());
        // One frame in three writes with pauses: the reads see pieces.
        let hb = heartbeat();
        for (k, piece) in [&hb[..4], &hb[4..11], &hb[11..]].into_iter().enumerate() {
            master.write_all(piece).unwrap();
            master.flush().unwrap();
            let got = recv_all(&mut link, &mut codec, Duration::from_millis(30));
            if k < 2 {
                assert!(got.is_empty(), "a partial frame decoded");
            } else {
                assert_eq!(got, [Inbound::Heartbeat]);
            }
        }
        // Daemon → device direction.
        link.send(&hb).unwrap();
        let mut rx = vec![0u8; hb.len()];
        master.read_exact(&mut rx).unwrap();
        assert_eq!(rx, hb);

        // Unplug: the device disappears.
        drop(master);
        drop(slave);
        let mut saw_disconnect = false;
        for _ in 0..50 {
            if let Err(LinkError::Disconnected { .. }) =
                link.recv(&mut buf, Duration::from_millis(10))
            {
                saw_disconnect = true;
                break;
            }
        }
        assert!(saw_disconnect, "no disconnect seen");
        assert!(!link.is_connected());
        // Re-plug at the same path: the link reopens on its own.
        let (mut master, _slave) = plug(&path);
        let mut got = Vec::new();
        for _ in 0..20 {
            master.write_all(&heartbeat()).unwrap();
            got.extend(recv_all(&mut link, &mut codec, Duration::from_millis(30)));
            if !got.is_empty() {
                break;
            }
        }
        assert!(
            got.contains(&Inbound::Heartbeat),
            "no heartbeat after replug"
        );
        assert_eq!(link.connections(), 2);
        let _ = std::fs::remove_dir_all(&dir);
    }
}
