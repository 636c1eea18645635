//! The daemon's blocking links to the boat, each on its own thread: the boat link to the
//! firmware (thruster commands out, status and ultrasonic readings in) and the RPLidar
//! (revolutions in). They talk to the control loop through bounded queues only
//! ([`super::queue`]: what finds one full is dropped and counted, [`BOAT_QUEUE`],
//! [`LIDAR_QUEUE`], [`COMMAND_QUEUE`]); the control loop drains them once per cycle. This is shell code (it owns ports and threads); everything it
//! carries is decided by the pure cores.

use super::queue::{self, Sender};
use crate::actuation::ThrusterCommand;
use crate::boatlink::{
    BoatLink, BoatStatus, Codec, Distance, Inbound, LinkHealth, LinkState, SerialLink, UdpLink,
    WireScaling,
};
use crate::lidar::{Device, LidarMount};
use crate::sensors::Scan;
use crate::time::Instant;
use crate::vessel::ThrusterLimits;
use std::net::SocketAddr;
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::mpsc::Receiver;
use std::sync::Arc;
use std::thread::JoinHandle;
use std::time::Duration;

/// Depth of the queue from the boat link thread to the loop: status and ultrasonic readings
/// (a handful per 20 ms cycle; 256 is seconds of them). A link state change waits for room
/// instead of being dropped.
pub const BOAT_QUEUE: usize = 256;
/// Depth of the queue from the lidar thread to the loop (revolutions, about 10 a second).
pub const LIDAR_QUEUE: usize = 4;
/// Depth of the queue of thruster commands from the loop to the boat link thread (one per
/// cycle; 8 is 160 ms: more means the link is stuck, and the firmware's watchdog acts).
pub const COMMAND_QUEUE: usize = 8;

/// Where the boat link is.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum BoatEndpoint {
    /// A serial port (the real boat) at a baud rate.
    Serial {
        /// Device path.
        path: String,
        /// Baud rate.
        baud: u32,
    },
    /// UDP to a simulator listening at this address (one frame per datagram).
    UdpOut(SocketAddr),
    /// UDP, listening here; the peer is whoever sends first.
    UdpIn(SocketAddr),
}

/// A `--boat` value that could not be understood.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
#[error("--boat {given:?}: {why} (expected /dev/PORT[:BAUD], udpout:HOST:PORT or udpin:ADDR:PORT)")]
pub struct EndpointError {
    given: String,
    why: &'static str,
}

impl std::str::FromStr for BoatEndpoint {
    type Err = EndpointError;

    fn from_str(s: &str) -> Result<Self, Self::Err> {
        let err = |why| EndpointError {
            given: s.to_owned(),
            why,
        };
        let addr = |a: &str| -> Result<SocketAddr, EndpointError> {
            std::net::ToSocketAddrs::to_socket_addrs(a)
                .ok()
                .and_then(|mut i| i.next())
                .ok_or_else(|| err("not HOST:PORT"))
        };
        if let Some(a) = s.strip_prefix("udpout:") {
            return Ok(Self::UdpOut(addr(a)?));
        }
        if let Some(a) = s.strip_prefix("udpin:") {
            return Ok(Self::UdpIn(addr(a)?));
        }
        if s.is_empty() {
            return Err(err("empty"));
        }
        match s.rsplit_once(':') {
            Some((path, baud)) if !path.is_empty() => Ok(Self::Serial {
                path: path.to_owned(),
                baud: baud.parse().map_err(|_| err("baud rate is not a number"))?,
            }),
            _ => Ok(Self::Serial {
                path: s.to_owned(),
                baud: crate::boatlink::serial::BAUD,
            }),
        }
    }
}

/// What the boat link thread reports.
#[derive(Debug, Clone, PartialEq)]
pub enum FromBoat {
    /// A BOAT_STATUS.
    Status(BoatStatus),
    /// An ultrasonic reading.
    Distance(Distance),
    /// The link changed state (healthy, lost), in words for STATUSTEXT.
    Link {
        /// Healthy now.
        healthy: bool,
        /// What happened.
        text: String,
    },
}

/// What the lidar thread reports.
#[derive(Debug, Clone, PartialEq)]
pub enum FromLidar {
    /// A complete revolution (stamped with the lidar thread's clock; restamp on use).
    Scan(Scan),
    /// Something went wrong (and the thread retries), in words.
    Trouble(String),
}

/// A running link thread; stops on drop.
pub struct LinkThread {
    stop: Arc<AtomicBool>,
    thread: Option<JoinHandle<()>>,
}

impl Drop for LinkThread {
    fn drop(&mut self) {
        self.stop.store(true, Ordering::Relaxed);
        if let Some(t) = self.thread.take() {
            let _ = t.join();
        }
    }
}

fn now_since(t0: std::time::Instant) -> Instant {
    Instant::from_micros(u64::try_from(t0.elapsed().as_micros()).unwrap_or(u64::MAX))
}

/// Starts the boat link. Send `(command, armed)` once per control cycle on the returned
/// sender (bounded, [`COMMAND_QUEUE`]; its drops are the sender's); a link that stops getting
/// commands lets the firmware's watchdog stop the boat. `to_loop` should be
/// [`BOAT_QUEUE`] deep.
///
/// # Errors
/// A UDP socket that cannot be bound.
pub fn spawn_boat(
    endpoint: &BoatEndpoint,
    limits: &ThrusterLimits,
    t0: std::time::Instant,
    to_loop: Sender<FromBoat>,
) -> std::io::Result<(LinkThread, Sender<(ThrusterCommand, bool)>)> {
    let codec = Codec::new(1, WireScaling::from_limits(limits));
    let health = LinkHealth::new(Duration::from_secs(3));
    let (cmd_tx, cmd_rx) = queue::bounded(COMMAND_QUEUE);
    let stop = Arc::new(AtomicBool::new(false));
    let s = stop.clone();
    let thread = match endpoint {
        BoatEndpoint::Serial { path, baud } => {
            let link = SerialLink::new(path, *baud, Duration::from_secs(1));
            let session = BoatLink::new(link, codec, health);
            std::thread::spawn(move || boat_loop(session, &cmd_rx, &to_loop, &s, t0))
        }
        BoatEndpoint::UdpOut(peer) => {
            let bind: SocketAddr = if peer.is_ipv4() {
                ([0, 0, 0, 0], 0).into()
            } else {
                (std::net::Ipv6Addr::UNSPECIFIED, 0).into()
            };
            let session = BoatLink::new(UdpLink::bind(bind, Some(*peer))?, codec, health);
            std::thread::spawn(move || boat_loop(session, &cmd_rx, &to_loop, &s, t0))
        }
        BoatEndpoint::UdpIn(addr) => {
            let session = BoatLink::new(UdpLink::bind(*addr, None)?, codec, health);
            std::thread::spawn(move || boat_loop(session, &cmd_rx, &to_loop, &s, t0))
        }
    };
    Ok((
        LinkThread {
            stop,
            thread: Some(thread),
        },
        cmd_tx,
    ))
}

fn boat_loop<L: crate::boatlink::Link>(
    mut session: BoatLink<L>,
    commands: &Receiver<(ThrusterCommand, bool)>,
    to_loop: &Sender<FromBoat>,
    stop: &AtomicBool,
    t0: std::time::Instant,
) {
    let mut healthy = false;
    let mut last_error = String::new();
    while !stop.load(Ordering::Relaxed) {
        // Send every command that arrived (normally one per 20 ms cycle), in order.
        while let Ok((cmd, armed)) = commands.try_recv() {
            if let Err(e) = session.send_command(&cmd, armed) {
                report_once(to_loop, &mut last_error, format!("Boat link: {e}"));
            }
        }
        let now = now_since(t0);
        match session.poll(now, Duration::from_millis(2)) {
            Ok(inbound) => {
                for m in inbound {
                    let sent = match m {
                        Inbound::Status(s) => to_loop.send(FromBoat::Status(s)),
                        Inbound::Distance(d) => to_loop.send(FromBoat::Distance(d)),
                        Inbound::Heartbeat | Inbound::Other => Ok(()),
                    };
                    if sent.is_err() {
                        return;
                    }
                }
            }
            Err(e) => {
                report_once(to_loop, &mut last_error, format!("Boat link: {e}"));
                std::thread::sleep(Duration::from_millis(20));
            }
        }
        let now_healthy = session.state(now) == LinkState::Healthy;
        if now_healthy != healthy {
            healthy = now_healthy;
            let text = if healthy {
                "Boat link: firmware heartbeat received".to_owned()
            } else {
                "Boat link: lost (no firmware heartbeat for 3 s); the firmware watchdog stops the thrusters".to_owned()
            };
            if to_loop
                .send_waiting(FromBoat::Link { healthy, text })
                .is_err()
            {
                return;
            }
        }
    }
}

fn report_once(to_loop: &Sender<FromBoat>, last: &mut String, text: String) {
    if *last != text {
        last.clone_from(&text);
        let _ = to_loop.send_waiting(FromBoat::Link {
            healthy: false,
            text,
        });
    }
}

/// Starts the RPLidar on the serial port `path` (115 200 baud): stops any running scan,
/// starts scanning and reports every revolution. On any error it reports it and tries again
/// every 2 s. `to_loop` should be [`LIDAR_QUEUE`] deep.
#[must_use]
pub fn spawn_lidar(path: &str, mount: LidarMount, to_loop: Sender<FromLidar>) -> LinkThread {
    let stop = Arc::new(AtomicBool::new(false));
    let s = stop.clone();
    let path = path.to_owned();
    let thread = std::thread::spawn(move || {
        let mut last = String::new();
        while !s.load(Ordering::Relaxed) {
            let err = match lidar_session(&path, &mount, &to_loop, &s) {
                Ok(()) => return,
                Err(e) => format!("Lidar {path}: {e}; retrying"),
            };
            if err != last {
                last.clone_from(&err);
                if to_loop.send(FromLidar::Trouble(err)).is_err() {
                    return;
                }
            }
            for _ in 0..20 {
                if s.load(Ordering::Relaxed) {
                    return;
                }
                std::thread::sleep(Duration::from_millis(100));
            }
        }
    });
    LinkThread {
        stop,
        thread: Some(thread),
    }
}

fn lidar_session(
    path: &str,
    mount: &LidarMount,
    to_loop: &Sender<FromLidar>,
    stop: &AtomicBool,
) -> Result<(), crate::lidar::DeviceError> {
    let mut dev = Device::open(path, 115_200)?;
    let t = Duration::from_secs(2);
    dev.stop()?;
    dev.start_scan(t)?;
    while !stop.load(Ordering::Relaxed) {
        let rev = dev.next_revolution(t)?;
        if to_loop.send(FromLidar::Scan(rev.to_scan(mount))).is_err() {
            break;
        }
    }
    let _ = dev.stop();
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn boat_endpoints_parse_with_clear_errors() {
        assert_eq!(
            "udpout:127.0.0.1:14700".parse::<BoatEndpoint>(),
            Ok(BoatEndpoint::UdpOut(SocketAddr::from((
                [127, 0, 0, 1],
                14700
            ))))
        );
        assert!(matches!(
            "udpin:0.0.0.0:14700".parse::<BoatEndpoint>(),
            Ok(BoatEndpoint::UdpIn(_))
        ));
        assert_eq!(
            "/dev/ttyAMA0".parse::<BoatEndpoint>(),
            Ok(BoatEndpoint::Serial {
                path: "/dev/ttyAMA0".into(),
                baud: 115_200
            })
        );
        assert_eq!(
            "/dev/ttyUSB1:57600".parse::<BoatEndpoint>(),
            Ok(BoatEndpoint::Serial {
                path: "/dev/ttyUSB1".into(),
                baud: 57_600
            })
        );
        let e = "/dev/ttyUSB1:fast".parse::<BoatEndpoint>().unwrap_err();
        assert!(e.to_string().contains("baud rate"), "{e}");
        let e = "udpout:nohost".parse::<BoatEndpoint>().unwrap_err();
        assert!(e.to_string().contains("HOST:PORT"), "{e}");
    }
}
