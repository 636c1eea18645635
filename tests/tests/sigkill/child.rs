//! The daemon in a child process: this test binary run again with [`CHILD_ENV`] set runs only
//! the daemon shell (in-process, `saucer_tests::daemon`) until it is killed, so the parent can
//! SIGKILL it. (A test of another package cannot name the `autopilot` executable.)

use anyhow::{bail, Context as _};
use saucer_tests::daemon::{Daemon, Options};
use std::os::unix::process::ExitStatusExt as _;
use std::path::{Path, PathBuf};
use std::process::{Child, ChildStdin, Command, ExitCode, Stdio};

/// Set in the child's environment: the ground station's UDP port.
pub const CHILD_ENV: &str = "SAUCER_SIGKILL_CHILD_GCS_PORT";
/// Set in the child's environment: the state directory.
const STATE_ENV: &str = "SAUCER_SIGKILL_CHILD_STATE_DIR";

/// The child's `main`: runs the daemon until killed; a daemon that stops by itself (a state
/// file it cannot load, a write that fails) exits 3 with its error on stderr. It also exits
/// when its stdin closes: a parent that died does not leave it running.
pub fn run(port: &str) -> ExitCode {
    std::thread::spawn(|| {
        let _ = std::io::copy(&mut std::io::stdin(), &mut std::io::sink());
        std::process::exit(4);
    });
    let opts = Options {
        gcs: vec![format!("udpout:127.0.0.1:{port}")],
        state_dir: std::env::var_os(STATE_ENV).map_or_else(|| PathBuf::from("."), PathBuf::from),
        ..Options::default()
    };
    match Daemon::start(&opts).wait() {
        Ok(()) => {
            eprintln!("sigkill child: the daemon stopped by itself");
            ExitCode::from(3)
        }
        Err(e) => {
            eprintln!("sigkill child: the daemon failed: {e:#}");
            ExitCode::from(3)
        }
    }
}

/// A daemon process.
pub struct DaemonProcess {
    child: Child,
    /// Held open while the parent lives (see [`run`]).
    _stdin: Option<ChildStdin>,
}

impl DaemonProcess {
    /// Starts the daemon on `state_dir`, sending to the ground station on `port`.
    ///
    /// # Errors
    /// The test binary cannot be found or started.
    pub fn spawn(port: u16, state_dir: &Path) -> anyhow::Result<Self> {
        let exe = std::env::current_exe().context("finding the test binary")?;
        let mut child = Command::new(exe)
            .env(CHILD_ENV, port.to_string())
            .env(STATE_ENV, state_dir)
            .stdin(Stdio::piped())
            .stdout(Stdio::null())
            .stderr(Stdio::inherit())
            .spawn()
            .context("starting the daemon process")?;
        let stdin = child.stdin.take();
        Ok(Self {
            child,
            _stdin: stdin,
        })
    }

    /// Why the process is no longer running, if it is not.
    pub fn exited(&mut self) -> Option<String> {
        match self.child.try_wait() {
            Ok(Some(s)) => Some(format!("daemon process exited by itself: {s}")),
            Ok(None) => None,
            Err(e) => Some(format!("daemon process: {e}")),
        }
    }

    /// SIGKILL, and reaps it.
    ///
    /// # Errors
    /// The process was already gone (it must die of the signal, not before).
    pub fn kill(mut self) -> anyhow::Result<()> {
        self.child.kill().context("SIGKILL")?;
        let status = self.child.wait().context("reaping the daemon")?;
        if status.signal() != Some(9) {
            bail!("the daemon did not die of SIGKILL but {status}: it had stopped before");
        }
        Ok(())
    }
}

impl Drop for DaemonProcess {
    fn drop(&mut self) {
        // A test that fails half-way leaves no daemon behind (a no-op once reaped).
        let _ = self.child.kill();
        let _ = self.child.wait();
    }
}
