//! The `autopilot` daemon's command line: every bad flag or file is one line on stderr naming
//! it, with exit code 2, before any socket or port is opened.
#![allow(clippy::unwrap_used, missing_docs)]

use std::process::Command;

fn autopilot(args: &[&str]) -> (i32, String, String) {
    let out = Command::new(env!("CARGO_BIN_EXE_autopilot"))
        .args(args)
        .output()
        .expect("run autopilot");
    (
        out.status.code().unwrap_or(-1),
        String::from_utf8_lossy(&out.stdout).into_owned(),
        String::from_utf8_lossy(&out.stderr).into_owned(),
    )
}

fn assert_one_line_error(args: &[&str], needle: &str) {
    let (code, out, err) = autopilot(args);
    assert_eq!(code, 2, "{args:?}: stdout {out} stderr {err}");
    assert_eq!(err.trim_end().lines().count(), 1, "{args:?}: {err}");
    assert!(err.contains(needle), "{args:?}: {err:?} lacks {needle:?}");
}

#[test]
fn bad_daemon_flags_and_files_give_one_line_and_exit_2() {
    let dir = std::env::temp_dir().join(format!("autopilot-cli-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let state = dir.to_str().unwrap();
    fn with<'a>(state: &'a str, extra: &[&'a str]) -> Vec<&'a str> {
        let mut v = vec!["run", "--state-dir", state];
        v.extend_from_slice(extra);
        v
    }
    let run = |extra: &[&'static str]| with(state, extra);
    let cfg = dir.join("bad.toml");
    let cfg_s = cfg.to_str().unwrap().to_owned();
    assert_one_line_error(&run(&["--mode", "7"]), "unknown allocation mode");
    assert_one_line_error(&run(&["--boat", "/dev/ttyUSB1:fast"]), "baud rate");
    assert_one_line_error(&run(&["--boat", "udpout:nohost"]), "HOST:PORT");
    assert_one_line_error(&run(&["--gcs", "serial:/dev/ttyUSB0"]), "unknown kind");
    assert_one_line_error(&run(&["--gcs", "udpin:nohost"]), "HOST:PORT");
    assert_one_line_error(&run(&["--map", "atlantis"]), "atlantis");
    assert_one_line_error(&run(&["--speedup", "0"]), "--speedup");
    assert_one_line_error(&run(&["--config", "/nonexistent/boat.toml"]), "--config");
    std::fs::write(&cfg, "[gcs]\nmapp = \"harbour\"\n").unwrap();
    assert_one_line_error(&with(state, &["--config", &cfg_s]), "mapp");
    let params = dir.join("params.json");
    std::fs::write(&params, "{not json").unwrap();
    assert_one_line_error(&run(&[]), "params.json");
    std::fs::remove_dir_all(&dir).ok();
}
