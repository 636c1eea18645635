//! The simulator's end of a serial link: a pseudo-terminal pair whose slave is published at a
//! stable path (a symlink, like udev's `/dev/serial/by-id/…`), so "unplugging" (closing the
//! pair) and "re-plugging" (a new pair at the same path) look to the daemon like a USB device
//! going away and coming back.

use serialport::{SerialPort, TTYPort};
use std::io::{ErrorKind, Read, Write};
use std::path::{Path, PathBuf};
use std::time::Duration;

/// A pty pair behind a symlink.
#[derive(Debug)]
pub struct PtyPort {
    link_path: PathBuf,
    master: Option<TTYPort>,
    /// Kept open so the master does not see a hang-up while the daemon reconnects.
    slave: Option<TTYPort>,
    slave_name: String,
}

impl PtyPort {
    /// Creates a pair and points `link_path` at its slave.
    ///
    /// # Errors
    /// Creating the pty or the symlink failed.
    pub fn open(link_path: &Path) -> std::io::Result<Self> {
        let mut p = Self {
            link_path: link_path.to_owned(),
            master: None,
            slave: None,
            slave_name: String::new(),
        };
        p.replug()?;
        Ok(p)
    }

    /// The path the daemon should open.
    #[must_use]
    pub fn link_path(&self) -> &Path {
        &self.link_path
    }

    /// The pty slave currently behind the link (`/dev/pts/N`).
    #[must_use]
    pub fn slave_name(&self) -> &str {
        &self.slave_name
    }

    /// Whether a pair is open.
    #[must_use]
    pub fn is_plugged(&self) -> bool {
        self.master.is_some()
    }

    /// Closes the pair and removes the link: the daemon's reads fail as on a USB unplug.
    pub fn unplug(&mut self) {
        self.master = None;
        self.slave = None;
        // The link may already be gone; nothing else to do then.
        let _already_removed = std::fs::remove_file(&self.link_path);
    }

    /// A new pair at the same path.
    ///
    /// # Errors
    /// Creating the pty or the symlink failed.
    pub fn replug(&mut self) -> std::io::Result<()> {
        self.unplug();
        let (master, slave) = TTYPort::pair().map_err(std::io::Error::other)?;
        let name = slave
            .name()
            .ok_or_else(|| std::io::Error::other("pty slave has no name"))?;
        let tmp = self.link_path.with_extension("replug");
        let _stale = std::fs::remove_file(&tmp);
        std::os::unix::fs::symlink(&name, &tmp)?;
        std::fs::rename(&tmp, &self.link_path)?;
        self.slave_name = name;
        self.master = Some(master);
        self.slave = Some(slave);
        Ok(())
    }

    /// Reads what the daemon sent, waiting at most `timeout`; 0 when nothing came or unplugged.
    ///
    /// # Errors
    /// An I/O error other than a timeout.
    pub fn read(&mut self, buf: &mut [u8], timeout: Duration) -> std::io::Result<usize> {
        let Some(m) = self.master.as_mut() else {
            return Ok(0);
        };
        m.set_timeout(timeout.max(Duration::from_micros(1)))
            .map_err(std::io::Error::other)?;
        match m.read(buf) {
            Ok(n) => Ok(n),
            Err(e)
                if matches!(
                    e.kind(),
                    ErrorKind::TimedOut | ErrorKind::WouldBlock | ErrorKind::Interrupted
                ) =>
            {
                Ok(0)
            }
            Err(e) => Err(e),
        }
    }

    /// Sends bytes to the daemon (dropped while unplugged, like a cable that is not there).
    ///
    /// # Errors
    /// An I/O error.
    pub fn write_all(&mut self, bytes: &[u8]) -> std::io::Result<()> {
        match self.master.as_mut() {
            Some(m) => m.write_all(bytes),
            None => Ok(()),
        }
    }
}

impl Drop for PtyPort {
    fn drop(&mut self) {
        self.unplug();
    }
}
