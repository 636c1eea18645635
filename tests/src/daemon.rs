//! The `autopilot` daemon run in-process: the binary's own shell (`autopilot/src/bin/autopilot/
//! daemon.rs`, compiled here unchanged) on a thread, stopped on drop. A test binary of another
//! package cannot name the `autopilot` executable (`CARGO_BIN_EXE_*` exists only inside its own
//! package), and an executable found in `target/` may be stale; this always tests the current code.

#[allow(dead_code, clippy::all)]
#[path = "../../autopilot/src/bin/autopilot/daemon.rs"]
mod shell;

use std::path::PathBuf;
use std::sync::Arc;
use std::thread::JoinHandle;
use tokio::sync::Notify;

/// A running daemon.
pub struct Daemon {
    stop: Arc<Notify>,
    thread: Option<JoinHandle<anyhow::Result<std::process::ExitCode>>>,
}

/// Options for a test daemon.
#[derive(Debug, Clone, Default)]
pub struct Options {
    /// `--gcs` endpoints.
    pub gcs: Vec<String>,
    /// `--state-dir`.
    pub state_dir: PathBuf,
    /// `--tlog`.
    pub tlog: Option<PathBuf>,
    /// `--map` (default harbour).
    pub map: Option<String>,
    /// `--boat` (boat link endpoint).
    pub boat: Option<String>,
    /// `--lidar` (RPLidar serial port or pty).
    pub lidar: Option<String>,
    /// `--mode` (allocation mode; default fixed).
    pub mode: Option<String>,
    /// `--speedup` (SITL faster than real time; default 1).
    pub speedup: Option<f64>,
    /// `--inject-cycle-delay N:MS` (testing: every Nth control cycle MS longer).
    pub inject_cycle_delay: Option<String>,
    /// `--pose-source` (`external` or `slam`; default: the stored POSE_SOURCE).
    pub pose_source: Option<String>,
    /// `--start X,Y,PSI_DEG` (north m, east m, heading deg).
    pub start: Option<[f64; 3]>,
}

impl Daemon {
    /// Starts the daemon with `opts`.
    #[must_use]
    pub fn start(opts: &Options) -> Daemon {
        let args = shell::Args {
            config: None,
            gcs: opts.gcs.clone(),
            boat: opts.boat.clone(),
            lidar: opts.lidar.clone(),
            mode: opts.mode.clone().unwrap_or_else(|| "fixed".to_owned()),
            speedup: opts.speedup.unwrap_or(1.0),
            tlog: opts.tlog.clone(),
            state_dir: Some(opts.state_dir.clone()),
            map: opts.map.clone(),
            pose_source: opts
                .pose_source
                .as_deref()
                .map(|s| s.parse().unwrap_or_else(|e| panic!("{e}"))),
            start: opts.start,
            inject_cycle_delay: opts
                .inject_cycle_delay
                .as_deref()
                .map(|s| shell::parse_cycle_delay(s).unwrap_or_else(|e| panic!("{e}"))),
        };
        let stop = Arc::new(Notify::new());
        let s = stop.clone();
        let thread = std::thread::spawn(move || shell::start(args, s));
        Daemon {
            stop,
            thread: Some(thread),
        }
    }

    /// Stops the daemon and returns its result.
    ///
    /// # Errors
    /// The daemon's own error, or a panic of its thread.
    pub fn stop(mut self) -> anyhow::Result<()> {
        self.halt()
    }

    /// Waits for the daemon to end by itself (it runs until its process is killed, or fails)
    /// and returns its result: a child process that only runs the daemon uses this.
    ///
    /// # Errors
    /// The daemon's own error, or a panic of its thread.
    pub fn wait(mut self) -> anyhow::Result<()> {
        match self.thread.take() {
            Some(t) => match t.join() {
                Ok(r) => r.map(|_| ()),
                Err(_) => anyhow::bail!("daemon thread panicked"),
            },
            None => Ok(()),
        }
    }

    fn halt(&mut self) -> anyhow::Result<()> {
        self.stop.notify_one();
        match self.thread.take() {
            Some(t) => match t.join() {
                Ok(r) => r.map(|_| ()),
                Err(_) => anyhow::bail!("daemon thread panicked"),
            },
            None => Ok(()),
        }
    }
}

impl Drop for Daemon {
    fn drop(&mut self) {
        let _ = self.halt();
    }
}

/// A fresh, empty directory under the system temp dir for one test.
///
/// # Panics
/// If the directory cannot be created (test setup).
#[must_use]
pub fn temp_dir(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("saucer-tests-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    #[allow(clippy::unwrap_used)]
    std::fs::create_dir_all(&d).unwrap();
    d
}
