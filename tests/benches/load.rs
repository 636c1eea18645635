//! Benchmark (issue #9, Load): five ground stations, a seeded flood of 1 000 datagrams/s (random
//! valid messages, 10 % malformed) for `LOAD_SECS` seconds (default 30), against a baseline run
//! in the same invocation: the same five stations connected, no flood. Prints the control
//! cycle's start jitter p50 / p99 / max, overruns and skipped ticks as the daemon reports them
//! (NAMED_VALUE_*), messages handled and dropped per second, and loaded / baseline ratios.
//! Goal: p99 ≤ 2 ms under load. `cargo bench -p saucer-tests --bench load`.
#![allow(clippy::unwrap_used)]

use saucer_tests::load::{run, Config, Report};
use std::time::Duration;

const GOAL_P99_MS: f32 = 2.0;

fn line(name: &str, r: &Report) -> [f64; 3] {
    let secs = r.daemon_secs();
    let [p50, p99, max, run_ms, _, w99, _] = r.after.jitter_ms;
    let per_s = |n: &str| r.delta(n) as f64 / secs;
    let sent: u64 = r
        .stations
        .iter()
        .map(|s| s.sent_valid + s.sent_malformed)
        .sum();
    println!(
        "{name:8} {secs:5.1} s  cycles {:5} ({:5.1}/s) overruns {:3} skipped {:3}  jitter p50 {p50:5.2} \
         p99 {p99:5.2} max {max:6.2} ms (last 10 s p99 {w99:5.2})  longest cycle {run_ms:5.2} ms  sent {:6.0}/s frames {:6.0}/s \
         bad {:5.0}/s queue drops {:4.0}/s  kernel drops {}",
        r.delta("LOOP_N"),
        per_s("LOOP_N"),
        r.delta("LOOP_OVER"),
        r.delta("LOOP_SKIP"),
        sent as f64 / r.flood.as_secs_f64(),
        per_s("RX_FRAMES"),
        per_s("RX_BAD"),
        per_s("RX_QDROP"),
        r.kernel_drops
            .map_or_else(|| "n/a".to_owned(), |k| k.to_string()),
    );
    println!(
        "{:8} machine (a thread sleeping to a 50 Hz schedule, same time): p50 {:5.2} p99 {:5.2} max {:6.2} ms",
        "", r.probe_ms[0], r.probe_ms[1], r.probe_ms[2]
    );
    [f64::from(p50), f64::from(p99), f64::from(max)]
}

fn main() {
    let secs: u64 = std::env::var("LOAD_SECS")
        .ok()
        .and_then(|s| s.parse().ok())
        .unwrap_or(30);
    let cfg = |name: &str, rate_hz: f64| Config {
        stations: 5,
        rate_hz,
        malformed: 0.1,
        flood: Duration::from_secs(secs),
        burst: 0,
        seed: 9,
        name: name.to_owned(),
    };
    let base = run(&cfg("bench-base", 0.0)).unwrap();
    let loaded = run(&cfg("bench-load", 1000.0)).unwrap();
    println!("control-cycle timing, 5 ground stations, {secs} s each (since each daemon's start):");
    let b = line("baseline", &base);
    let l = line("loaded", &loaded);
    println!(
        "loaded / baseline: p50 {:.2}x  p99 {:.2}x  max {:.2}x",
        l[0] / b[0].max(1e-3),
        l[1] / b[1].max(1e-3),
        l[2] / b[2].max(1e-3)
    );
    let p99 = loaded.after.jitter_ms[1];
    println!(
        "goal p99 ≤ {GOAL_P99_MS} ms under load: {} ({p99:.2} ms)",
        if p99 <= GOAL_P99_MS { "met" } else { "MISSED" }
    );
}
