//! The thin serial shell around the protocol core: send requests, read with deadlines,
//! hand bytes to the [`Decoder`], return answers and revolutions. Never waits forever: every
//! call takes a timeout and reports how much (if anything) the device sent.

use super::decoder::{Decoder, DecoderStats, Event};
use super::protocol::{DeviceInfo, Health, Request};
use super::revolution::{Assembler, Revolution};
use crate::time::Instant;
use std::collections::VecDeque;
use std::io::{ErrorKind, Read, Write};
use std::time::Duration;

/// What went wrong talking to the device.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum DeviceError {
    /// The serial port could not be opened.
    #[error("cannot open {path}: {source}")]
    Open {
        /// The port.
        path: String,
        /// Why.
        source: serialport::Error,
    },
    /// Reading or writing failed.
    #[error("serial I/O failed: {0}")]
    Io(#[from] std::io::Error),
    /// Nothing came back at all.
    #[error("no answer to {request} within {waited_ms} ms: the device is silent (is it powered, is this the right port?)")]
    Silent {
        /// What was asked.
        request: &'static str,
        /// How long we waited [ms].
        waited_ms: u128,
    },
    /// Bytes came back, but not what was asked for.
    #[error("no valid answer to {request} within {waited_ms} ms: {bytes} bytes received, {garbage} of them garbage (wrong baud rate, or not an RPLidar?)")]
    Garbled {
        /// What was asked.
        request: &'static str,
        /// How long we waited [ms].
        waited_ms: u128,
        /// Bytes received meanwhile.
        bytes: u64,
        /// Bytes the decoder could not use.
        garbage: u64,
    },
}

/// An RPLidar on a byte stream (a serial port, a pseudo-terminal, a test buffer).
#[derive(Debug)]
pub struct Device<P> {
    port: P,
    decoder: Decoder,
    assembler: Assembler,
    events: VecDeque<Event>,
    bytes_received: u64,
    epoch: std::time::Instant,
}

impl Device<Box<dyn serialport::SerialPort>> {
    /// Opens the serial port `path` at `baud` (8N1; 115 200 for the A1/A2).
    ///
    /// # Errors
    /// [`DeviceError::Open`].
    pub fn open(path: &str, baud: u32) -> Result<Self, DeviceError> {
        let mut port = serialport::new(path, baud)
            .timeout(Duration::from_millis(20))
            .open()
            .map_err(|source| DeviceError::Open {
                path: path.to_owned(),
                source,
            })?;
        // On the A1's USB adapter DTR gates the motor (low = spinning); a pty or a plain
        // UART has no DTR, which is fine.
        let _no_dtr_on_this_port = port.write_data_terminal_ready(false);
        Ok(Self::new(port))
    }
}

impl<P: Read + Write> Device<P> {
    /// Wraps an open byte stream; its reads should time out after a few ms.
    pub fn new(port: P) -> Self {
        Self {
            port,
            decoder: Decoder::new(),
            assembler: Assembler::new(),
            events: VecDeque::new(),
            bytes_received: 0,
            epoch: std::time::Instant::now(),
        }
    }

    /// Decoder counters (garbage, bad nodes).
    #[must_use]
    pub fn stats(&self) -> DecoderStats {
        self.decoder.stats()
    }

    /// Bytes received so far.
    #[must_use]
    pub fn bytes_received(&self) -> u64 {
        self.bytes_received
    }

    fn send(&mut self, request: Request) -> Result<(), DeviceError> {
        self.port.write_all(&request.encode())?;
        self.port.flush()?;
        Ok(())
    }

    /// Stops any scan and discards what the device had queued.
    ///
    /// # Errors
    /// [`DeviceError::Io`].
    pub fn stop(&mut self) -> Result<(), DeviceError> {
        self.send(Request::Stop)?;
        // The device needs ≥ 1 ms after STOP; drain what was in flight.
        let until = std::time::Instant::now() + Duration::from_millis(30);
        let mut buf = [0u8; 512];
        while std::time::Instant::now() < until {
            match self.port.read(&mut buf) {
                Ok(0) => std::thread::sleep(Duration::from_millis(2)),
                Ok(n) => self.bytes_received += n as u64,
                Err(e) if transient(&e) => {}
                Err(e) => return Err(e.into()),
            }
        }
        self.decoder.reset();
        self.assembler.reset();
        self.events.clear();
        Ok(())
    }

    /// Asks for the device info.
    ///
    /// # Errors
    /// [`DeviceError::Silent`] / [`DeviceError::Garbled`] after `timeout`, or I/O.
    pub fn info(&mut self, timeout: Duration) -> Result<DeviceInfo, DeviceError> {
        self.send(Request::GetInfo)?;
        self.wait("GET_INFO", timeout, |e| match e {
            Event::Info(i) => Some(i),
            _ => None,
        })
    }

    /// Asks for the health status.
    ///
    /// # Errors
    /// As [`Self::info`].
    pub fn health(&mut self, timeout: Duration) -> Result<Health, DeviceError> {
        self.send(Request::GetHealth)?;
        self.wait("GET_HEALTH", timeout, |e| match e {
            Event::Health(h) => Some(h),
            _ => None,
        })
    }

    /// Reboots the device's core (needed after a protection stop).
    ///
    /// # Errors
    /// [`DeviceError::Io`].
    pub fn reset(&mut self) -> Result<(), DeviceError> {
        self.send(Request::Reset)?;
        std::thread::sleep(Duration::from_millis(2));
        self.decoder.reset();
        self.assembler.reset();
        Ok(())
    }

    /// Starts scanning.
    ///
    /// # Errors
    /// As [`Self::info`].
    pub fn start_scan(&mut self, timeout: Duration) -> Result<(), DeviceError> {
        self.send(Request::Scan)?;
        self.wait("SCAN", timeout, |e| (e == Event::ScanStarted).then_some(()))
    }

    /// The next complete revolution (a scan must be running).
    ///
    /// # Errors
    /// As [`Self::info`]: a device that stops sending nodes, or sends garbage, times out.
    pub fn next_revolution(&mut self, timeout: Duration) -> Result<Revolution, DeviceError> {
        let start = std::time::Instant::now();
        loop {
            while let Some(e) = self.events.pop_front() {
                if let Event::Node(n) = e {
                    let now = self.now();
                    if let Some(rev) = self.assembler.push(n, now) {
                        return Ok(rev);
                    }
                }
            }
            if start.elapsed() >= timeout {
                return Err(self.timeout_error("a complete revolution", timeout));
            }
            self.read_some()?;
        }
    }

    fn now(&self) -> Instant {
        Instant::from_micros(u64::try_from(self.epoch.elapsed().as_micros()).unwrap_or(u64::MAX))
    }

    fn wait<T>(
        &mut self,
        request: &'static str,
        timeout: Duration,
        mut want: impl FnMut(Event) -> Option<T>,
    ) -> Result<T, DeviceError> {
        let start = std::time::Instant::now();
        let bytes_before = self.bytes_received;
        let garbage_before = self.decoder.stats().garbage_bytes;
        loop {
            while let Some(e) = self.events.pop_front() {
                if let Some(t) = want(e) {
                    return Ok(t);
                }
            }
            if start.elapsed() >= timeout {
                let bytes = self.bytes_received - bytes_before;
                let garbage = self.decoder.stats().garbage_bytes - garbage_before;
                // Bytes drained by `stop` count too: a device that only ever sent noise is
                // garbled, not silent.
                return Err(if self.bytes_received == 0 {
                    DeviceError::Silent {
                        request,
                        waited_ms: timeout.as_millis(),
                    }
                } else {
                    DeviceError::Garbled {
                        request,
                        waited_ms: timeout.as_millis(),
                        bytes,
                        garbage,
                    }
                });
            }
            self.read_some()?;
        }
    }

    fn timeout_error(&self, request: &'static str, timeout: Duration) -> DeviceError {
        DeviceError::Garbled {
            request,
            waited_ms: timeout.as_millis(),
            bytes: self.bytes_received,
            garbage: self.decoder.stats().garbage_bytes,
        }
    }

    fn read_some(&mut self) -> Result<(), DeviceError> {
        let mut buf = [0u8; 1024];
        match self.port.read(&mut buf) {
            Ok(0) => std::thread::sleep(Duration::from_millis(2)),
            Ok(n) => {
                self.bytes_received += n as u64;
                let mut out = Vec::new();
                self.decoder.push(&buf[..n], &mut out);
                self.events.extend(out);
            }
            Err(e) if transient(&e) => {}
            Err(e) => return Err(e.into()),
        }
        Ok(())
    }
}

fn transient(e: &std::io::Error) -> bool {
    matches!(
        e.kind(),
        ErrorKind::TimedOut | ErrorKind::WouldBlock | ErrorKind::Interrupted
    )
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::lidar::protocol::{HealthStatus, Node};

    /// A scripted device: answers requests from a canned byte stream.
    struct Scripted {
        rx: std::io::Cursor<Vec<u8>>,
        tx: Vec<u8>,
    }
    impl Read for Scripted {
        fn read(&mut self, buf: &mut [u8]) -> std::io::Result<usize> {
            // Trickle: at most 7 bytes per read, like a slow UART.
            let n = buf.len().min(7);
            self.rx.read(&mut buf[..n])
        }
    }
    impl Write for Scripted {
        fn write(&mut self, b: &[u8]) -> std::io::Result<usize> {
            self.tx.extend_from_slice(b);
            Ok(b.len())
        }
        fn flush(&mut self) -> std::io::Result<()> {
            Ok(())
        }
    }

    fn device(bytes: Vec<u8>) -> Device<Scripted> {
        Device::new(Scripted {
            rx: std::io::Cursor::new(bytes),
            tx: Vec::new(),
        })
    }

    #[test]
    fn info_health_and_two_revolutions() {
        let mut b = Request::GetInfo.answer().unwrap().encode().to_vec();
        b.extend([0x18, 0x1D, 0x01, 0x07]);
        b.extend([0x11; 16]);
        b.extend(Request::GetHealth.answer().unwrap().encode());
        b.extend([0, 0, 0]);
        b.extend(Request::Scan.answer().unwrap().encode());
        for i in 0..1081u16 {
            let n = Node {
                start: i % 360 == 0,
                quality: 30,
                angle_q6: (i % 360) * 64,
                distance_q2: 4000,
            };
            b.extend(n.encode());
        }
        let mut d = device(b);
        let t = Duration::from_millis(500);
        assert_eq!(d.info(t).unwrap().model, 0x18);
        assert_eq!(d.health(t).unwrap().status, HealthStatus::Good);
        d.start_scan(t).unwrap();
        assert_eq!(d.next_revolution(t).unwrap().nodes.len(), 360);
        assert_eq!(d.next_revolution(t).unwrap().nodes.len(), 360);
        assert_eq!(d.port.tx, [0xA5, 0x50, 0xA5, 0x52, 0xA5, 0x20]);
    }

    #[test]
    fn silent_and_garbled_devices_time_out_with_a_clear_error() {
        let t = Duration::from_millis(100);
        let err = device(Vec::new()).info(t).unwrap_err();
        assert!(
            matches!(
                err,
                DeviceError::Silent {
                    request: "GET_INFO",
                    ..
                }
            ),
            "{err}"
        );
        assert!(err.to_string().contains("silent"));
        let err = device(vec![0x55; 300]).info(t).unwrap_err();
        assert!(
            matches!(
                err,
                DeviceError::Garbled {
                    bytes: 300,
                    garbage: 300,
                    ..
                }
            ),
            "{err}"
        );
        // A scan descriptor followed by garbage never yields a revolution.
        let mut b = Request::Scan.answer().unwrap().encode().to_vec();
        b.extend([0xFF; 500]);
        let mut d = device(b);
        d.start_scan(t).unwrap();
        assert!(matches!(
            d.next_revolution(t),
            Err(DeviceError::Garbled { .. })
        ));
    }
}
