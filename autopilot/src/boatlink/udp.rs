//! UDP boat link for SITL: one frame per datagram, each datagram parsed on its own.

use super::link::{Link, LinkError, Received};
use std::io::ErrorKind;
use std::net::{SocketAddr, UdpSocket};
use std::time::Duration;

/// A UDP socket talking to one peer. The peer is either given, or learnt from the first
/// datagram received (the simulator may bind first).
#[derive(Debug)]
pub struct UdpLink {
    socket: UdpSocket,
    peer: Option<SocketAddr>,
    connections: u32,
}

impl UdpLink {
    /// Binds `local` and sends to `peer` (if known).
    ///
    /// # Errors
    /// The bind error.
    pub fn bind(local: SocketAddr, peer: Option<SocketAddr>) -> std::io::Result<Self> {
        let socket = UdpSocket::bind(local)?;
        Ok(Self {
            socket,
            peer,
            connections: u32::from(peer.is_some()),
        })
    }

    /// The bound address.
    ///
    /// # Errors
    /// The socket's error.
    pub fn local_addr(&self) -> std::io::Result<SocketAddr> {
        self.socket.local_addr()
    }

    fn io(&self, source: std::io::Error) -> LinkError {
        LinkError::Io {
            link: self.describe(),
            source,
        }
    }
}

impl Link for UdpLink {
    fn send(&mut self, frame: &[u8]) -> Result<(), LinkError> {
        let Some(peer) = self.peer else {
            return Err(LinkError::Disconnected {
                link: self.describe(),
                reason: "no peer yet (nothing received)".to_owned(),
            });
        };
        match self.socket.send_to(frame, peer) {
            Ok(_) => Ok(()),
            // Nobody listening yet (ICMP port unreachable): the peer may start later.
            Err(e) if e.kind() == ErrorKind::ConnectionRefused => Err(LinkError::Disconnected {
                link: self.describe(),
                reason: e.to_string(),
            }),
            Err(e) => Err(self.io(e)),
        }
    }

    fn recv(&mut self, buf: &mut [u8], timeout: Duration) -> Result<Received, LinkError> {
        let t = if timeout.is_zero() {
            Duration::from_micros(1)
        } else {
            timeout
        };
        self.socket
            .set_read_timeout(Some(t))
            .map_err(|e| self.io(e))?;
        match self.socket.recv_from(buf) {
            Ok((n, from)) => {
                if self.peer != Some(from) {
                    self.peer = Some(from);
                    self.connections += 1;
                }
                Ok(Received::Datagram(n))
            }
            Err(e)
                if matches!(
                    e.kind(),
                    ErrorKind::WouldBlock | ErrorKind::TimedOut | ErrorKind::Interrupted
                ) =>
            {
                Ok(Received::Nothing)
            }
            // Linux reports an earlier send's ICMP error on the next recv.
            Err(e) if e.kind() == ErrorKind::ConnectionRefused => Ok(Received::Nothing),
            Err(e) => Err(self.io(e)),
        }
    }

    fn is_connected(&self) -> bool {
        self.peer.is_some()
    }

    fn connections(&self) -> u32 {
        self.connections
    }

    fn describe(&self) -> String {
        match (self.socket.local_addr(), self.peer) {
            (Ok(l), Some(p)) => format!("udp:{l}->{p}"),
            (Ok(l), None) => format!("udp:{l}"),
            (Err(_), _) => "udp:?".to_owned(),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn datagrams_both_ways_and_peer_learning() {
        let any = "127.0.0.1:0".parse().unwrap();
        let mut a = UdpLink::bind(any, None).unwrap();
        let mut b = UdpLink::bind(any, Some(a.local_addr().unwrap())).unwrap();
        assert!(matches!(a.send(b"x"), Err(LinkError::Disconnected { .. })));
        b.send(b"hello").unwrap();
        let mut buf = [0u8; 64];
        assert_eq!(
            a.recv(&mut buf, Duration::from_secs(1)).unwrap(),
            Received::Datagram(5)
        );
        assert_eq!(&buf[..5], b"hello");
        assert!(a.is_connected());
        a.send(b"back").unwrap();
        assert_eq!(
            b.recv(&mut buf, Duration::from_secs(1)).unwrap(),
            Received::Datagram(4)
        );
        assert_eq!(
            a.recv(&mut buf, Duration::from_millis(10)).unwrap(),
            Received::Nothing
        );
    }
}
