//! Load (issues #5 and #9), the CI length: five ground stations on one `udpin` endpoint, a
//! seeded flood of 1 000 datagrams/s (random valid messages of every id and read-only requests,
//! 10 % malformed frames) for 10 s, then a burst of 3 000 datagrams that overflows a bounded
//! queue on purpose (on loopback the kernel's socket buffer fills before the daemon's queue).
//! The daemon's own reports (SYS_STATUS, NAMED_VALUE_*) must show the 50 Hz control loop on
//! time and every drop counted; every station keeps getting its 1 Hz HEARTBEAT.
//! `cargo bench -p saucer-tests --bench load` runs the same for 30 s against a baseline.
#![allow(clippy::unwrap_used)]

use saucer_tests::load::{run, Config};
use std::time::Duration;

/// p99 of the control cycle's start jitter [ms] over the last 500 cycles (10 s) at the end of
/// the flood: the 2 ms above what the machine itself does to any thread. This test runs
/// on a 2-core CI machine shared with compilers and the five stations, where a thread that only
/// sleeps to a 50 Hz schedule wakes up to 10 ms late (measured with a load average of 8); the
/// probe thread measures that during the flood, and the daemon may add 2 ms to its p99. The
/// benchmark holds the daemon to 2 ms flat.
const P99_MS: f64 = 2.0;

#[test]
fn flood_from_five_stations_keeps_the_control_loop_on_time_and_counts_every_drop() {
    let cfg = Config {
        stations: 5,
        rate_hz: 1000.0,
        malformed: 0.1,
        flood: Duration::from_secs(10),
        burst: 3000,
        seed: 9,
        name: "load".to_owned(),
    };
    let r = run(&cfg).unwrap();
    eprintln!("{r:#?}");
    let secs = r.flood.as_secs_f64();
    // HEARTBEAT at 1 Hz on every station, ±1.5 beats.
    for (i, s) in r.stations.iter().enumerate() {
        let beats = s.heartbeats as f64;
        assert!(
            (beats - secs).abs() <= 1.5,
            "station {i}: {beats} heartbeats in {secs:.1} s (1 Hz ± 1.5)"
        );
    }
    let sent: u64 = r
        .stations
        .iter()
        .map(|s| s.sent_valid + s.sent_malformed)
        .sum();
    let malformed: u64 = r.stations.iter().map(|s| s.sent_malformed).sum();
    assert!(
        (sent as f64 - 1000.0 * secs).abs() <= 0.02 * 1000.0 * secs,
        "{sent} datagrams in {secs:.1} s (1000/s ± 2 %)"
    );
    // Control loop: 50 Hz over the daemon's own time between the reports, every tick either
    // run or counted as skipped (± 2 ticks), at most 2 % skipped.
    let expected = 50.0 * r.daemon_secs();
    let cycles = r.delta("LOOP_N") as f64;
    let skipped = r.delta("LOOP_SKIP") as f64;
    assert!(
        (cycles + skipped - expected).abs() <= 2.0,
        "{cycles} cycles + {skipped} skipped in {:.2} s (50 Hz ± 2)",
        r.daemon_secs()
    );
    assert!(
        cycles >= 0.98 * expected,
        "{cycles} cycles of {expected:.0} (≥ 98 %)"
    );
    let [_, p99_all, _, run_ms, p50, p99, max] = r.after.jitter_ms.map(f64::from);
    let machine = r.probe_ms[1];
    assert!(
        p99 <= P99_MS + machine,
        "control-cycle start jitter p99 {p99:.2} ms > {P99_MS} ms + the machine's p99 {machine:.2} ms \
         over the last 500 cycles (p50 {p50:.2}, max {max:.2}; since start p99 {p99_all:.2}; \
         longest cycle {run_ms:.2} ms; machine {:?} ms)",
        r.probe_ms
    );
    assert!(
        r.delta("LOOP_OVER") as f64 <= 0.01 * cycles,
        "{} overruns in {cycles} cycles (≤ 1 %)",
        r.delta("LOOP_OVER")
    );
    // Every malformed datagram costs the decoder at least one dropped frame (10 % allowed for
    // what the kernel drops before the daemon sees it).
    let bad = r.delta("RX_BAD");
    assert!(
        bad as f64 >= 0.9 * malformed as f64 && bad > 0,
        "{bad} dropped frames counted for {malformed} malformed datagrams (≥ 90 %)"
    );
    // Every datagram is accounted for: decoded, dropped by the decoder, by the queue or by the
    // kernel.
    let seen = r.delta("RX_FRAMES") + bad + r.delta("RX_QDROP") + r.delta("RX_KDROP");
    assert!(
        seen as f64 >= 0.9 * sent as f64,
        "{seen} datagrams accounted for of {sent} sent (≥ 90 %)"
    );
    // The burst overflows a bounded queue (ours, or the kernel's socket buffer first): the
    // drops are counted and reported, also in SYS_STATUS.errors_count3, every datagram of the
    // burst is accounted for (± 2 %), and the heartbeat goes on.
    let burst = |n: &str| r.after_burst.count(n) - r.after.count(n);
    let dropped = burst("RX_QDROP") + burst("RX_KDROP");
    assert!(
        dropped > 0,
        "a burst of {} datagrams dropped none",
        r.burst_sent
    );
    let accounted = burst("RX_FRAMES") + burst("RX_BAD") + dropped;
    assert!(
        (accounted as f64 - r.burst_sent as f64).abs() <= 0.02 * r.burst_sent as f64 + 20.0,
        "{accounted} of a burst of {} accounted for (± 2 % + 20 other frames)",
        r.burst_sent
    );
    assert!(r.after_burst.count("LOOP_N") > r.after.count("LOOP_N"));
    assert!(
        r.heartbeats_after_burst >= 1,
        "no HEARTBEAT in the 1.5 s after the burst"
    );
    let st = r.sys_status.unwrap();
    assert!(st.errors_count3 > 0 && st.errors_comm > 0, "{st:?}");
}
