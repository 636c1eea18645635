//! How the daemon reports its own health over MAVLink: the control cycle's timing and every
//! frame it dropped, as numbers a ground station (or a test) reads without a debugger.
//!
//! The choice follows what ArduPilot and PX4 already send, so QGroundControl shows it:
//! - **SYS_STATUS** (1 Hz): `load` is the control cycle's busy time over its period in d%
//!   (MAVLink: "maximum usage in percent of the mainloop time", 1000 = all of it; PX4 puts its
//!   CPU load there, ArduPilot its scheduler's load average). `drop_rate_comm` / `errors_comm`
//!   are the decoder's dropped frames. The four autopilot-specific `errors_count1..4` (ArduPilot
//!   uses them for its own internal error counters) are, saturating at 65 535:
//!   1 control-cycle overruns, 2 control ticks skipped, 3 inbound datagrams dropped before
//!   decoding (at the full input queue, or by the kernel at a full socket buffer), 4 outbound
//!   frames not sent (socket full or a TCP peer's queue full).
//! - **NAMED_VALUE_FLOAT / NAMED_VALUE_INT** (1 Hz each; QGC's MAVLink Inspector plots them,
//!   ArduPilot scripts and PX4's `debug` module use them the same way) for numbers SYS_STATUS
//!   has no field for, or would saturate: see [`FLOAT_NAMES`] and [`INT_NAMES`]. Times are in
//!   milliseconds there (the name says so), since start of the daemon.
//!
//! STATUSTEXT still says in words when cycles overrun; it is not where the numbers are.

use super::cycle::CycleReport;
use super::frame::DecodeStats;
use mav_dialect::saucer::*;
use std::time::Duration;

/// Drops the shell counts on its queues and sockets (nothing is dropped silently).
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct QueueDrops {
    /// Datagrams received but dropped because the bounded input queue was full.
    pub rx_queue: u64,
    /// Datagrams the kernel dropped at our full UDP socket buffers before we could read them
    /// (Linux: the `drops` column of `/proc/net/udp`, read by the shell; see [`kernel_drops`]).
    pub rx_kernel: u64,
    /// Outbound frames not sent: a UDP send that failed (socket buffer full, peer gone) or a
    /// TCP peer's bounded write queue full.
    pub tx: u64,
    /// Boat-link readings (status, ultrasonic) dropped at the full queue to the control loop.
    pub boat_rx: u64,
    /// Thruster commands dropped at the full queue to the boat link thread (a stuck link).
    pub commands: u64,
    /// Lidar revolutions dropped at the full queue to the control loop.
    pub lidar_rx: u64,
    /// Ultrasonic readings dropped because more than a cycle's worth arrived between two
    /// control cycles.
    pub ranges: u64,
}

/// The NAMED_VALUE_FLOAT names, in the order [`named_floats`] sends them, all in ms:
/// control-cycle start jitter p50, p99 and max since start, the longest cycle since start, and
/// the start jitter p50, p99 and max of the last [`super::cycle::WINDOW`] cycles (10 s).
pub const FLOAT_NAMES: [&str; 7] = [
    "LOOP_P50MS",
    "LOOP_P99MS",
    "LOOP_MAXMS",
    "LOOP_RUNMS",
    "WIN_P50MS",
    "WIN_P99MS",
    "WIN_MAXMS",
];

/// The NAMED_VALUE_INT names, in the order [`named_ints`] sends them: control cycles run,
/// overruns, ticks skipped; frames decoded, frames dropped by the decoder, datagrams dropped at
/// the input queue, datagrams dropped by the kernel, outbound frames not sent; then the
/// [`QueueDrops`] of the boat's links: boat-link readings, thruster commands, lidar
/// revolutions and ultrasonic readings dropped. Saturate at `i32::MAX`.
pub const INT_NAMES: [&str; 12] = [
    "LOOP_N",
    "LOOP_OVER",
    "LOOP_SKIP",
    "RX_FRAMES",
    "RX_BAD",
    "RX_QDROP",
    "RX_KDROP",
    "TX_DROP",
    "BOAT_QDROP",
    "CMD_QDROP",
    "LIDAR_QDRP",
    "RANGE_DROP",
];

fn ms(now: Duration) -> u32 {
    u32::try_from(now.as_millis()).unwrap_or(u32::MAX)
}

fn millis(d: Duration) -> f32 {
    (d.as_secs_f64() * 1e3) as f32
}

/// The NAMED_VALUE_FLOATs of [`FLOAT_NAMES`].
#[must_use]
pub fn named_floats(c: &CycleReport, now: Duration) -> Vec<MavMessage> {
    let values = [
        c.jitter_p50,
        c.jitter_p99,
        c.jitter_max,
        c.busy_max,
        c.recent[0],
        c.recent[1],
        c.recent[2],
    ];
    FLOAT_NAMES
        .iter()
        .zip(values)
        .map(|(name, v)| {
            MavMessage::NAMED_VALUE_FLOAT(NAMED_VALUE_FLOAT_DATA {
                time_boot_ms: ms(now),
                value: millis(v),
                name: (*name).into(),
            })
        })
        .collect()
}

/// The NAMED_VALUE_INTs of [`INT_NAMES`].
#[must_use]
pub fn named_ints(
    c: &CycleReport,
    d: &DecodeStats,
    q: &QueueDrops,
    now: Duration,
) -> Vec<MavMessage> {
    let values = [
        c.cycles,
        c.overruns,
        c.skipped,
        d.frames,
        d.dropped,
        q.rx_queue,
        q.rx_kernel,
        q.tx,
        q.boat_rx,
        q.commands,
        q.lidar_rx,
        q.ranges,
    ];
    INT_NAMES
        .iter()
        .zip(values)
        .map(|(name, v)| {
            MavMessage::NAMED_VALUE_INT(NAMED_VALUE_INT_DATA {
                time_boot_ms: ms(now),
                value: i32::try_from(v).unwrap_or(i32::MAX),
                name: (*name).into(),
            })
        })
        .collect()
}

/// SYS_STATUS's `errors_count1..4` as the module docs list them.
#[must_use]
pub fn error_counts(c: &CycleReport, q: &QueueDrops) -> [u16; 4] {
    [c.overruns, c.skipped, q.rx_queue + q.rx_kernel, q.tx]
        .map(|v| u16::try_from(v).unwrap_or(u16::MAX))
}

/// The kernel's drop count of the UDP socket bound to local `port`, from the text of Linux's
/// `/proc/net/udp` or `/proc/net/udp6` (`local_address` is `ADDR:PORT` in hex, `drops` the
/// last column). `None` when no socket has that port or the line does not parse.
#[must_use]
pub fn kernel_drops(proc_net_udp: &str, port: u16) -> Option<u64> {
    let want = format!(":{port:04X}");
    proc_net_udp.lines().skip(1).find_map(|l| {
        let cols: Vec<&str> = l.split_whitespace().collect();
        if cols.get(1)?.ends_with(&want) {
            cols.last()?.parse().ok()
        } else {
            None
        }
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::gcs::frame::{decode_datagram, encode, Outbound};

    fn report() -> CycleReport {
        CycleReport {
            period: Duration::from_millis(20),
            cycles: 5_000_000_000,
            overruns: 3,
            skipped: 70_000,
            jitter_p50: Duration::from_micros(250),
            jitter_p99: Duration::from_micros(1500),
            jitter_max: Duration::from_millis(4),
            recent: [Duration::from_micros(100); 3],
            busy_max: Duration::from_micros(800),
            load_permille: 40,
        }
    }

    #[test]
    fn names_fit_and_values_are_in_ms() {
        for n in FLOAT_NAMES.iter().chain(&INT_NAMES) {
            assert!(n.len() <= 10, "{n} longer than NAMED_VALUE's 10 chars");
        }
        let f = named_floats(&report(), Duration::from_millis(1234));
        let MavMessage::NAMED_VALUE_FLOAT(p99) = &f[1] else {
            panic!("{f:?}")
        };
        assert_eq!(p99.name.to_str().unwrap(), "LOOP_P99MS");
        assert!((p99.value - 1.5).abs() < 1e-6, "{} ms (1.5 ms)", p99.value);
        assert_eq!(p99.time_boot_ms, 1234);
    }

    #[test]
    fn counters_saturate_and_round_trip() {
        let d = DecodeStats {
            frames: 10,
            dropped: 2,
            junk_bytes: 9,
        };
        let q = QueueDrops {
            rx_queue: 7,
            rx_kernel: 2,
            tx: 1,
            boat_rx: 3,
            commands: 4,
            lidar_rx: 5,
            ranges: 6,
        };
        let ints = named_ints(&report(), &d, &q, Duration::ZERO);
        assert_eq!(ints.len(), INT_NAMES.len());
        let mut stats = DecodeStats::default();
        let back: Vec<(String, i32)> = ints
            .into_iter()
            .flat_map(|m| decode_datagram(&encode(&Outbound::Message(m), 1, 1, 0), &mut stats))
            .filter_map(|f| match f.message {
                Some(MavMessage::NAMED_VALUE_INT(v)) => {
                    Some((v.name.to_str().unwrap().to_owned(), v.value))
                }
                _ => None,
            })
            .collect();
        assert_eq!(back[0], ("LOOP_N".to_owned(), i32::MAX));
        assert_eq!(back[5], ("RX_QDROP".to_owned(), 7));
        assert_eq!(back[6], ("RX_KDROP".to_owned(), 2));
        assert_eq!(
            back[8..],
            [
                ("BOAT_QDROP".to_owned(), 3),
                ("CMD_QDROP".to_owned(), 4),
                ("LIDAR_QDRP".to_owned(), 5),
                ("RANGE_DROP".to_owned(), 6)
            ]
        );
        assert_eq!(error_counts(&report(), &q), [3, u16::MAX, 9, 1]);
    }

    #[test]
    fn kernel_drops_by_port() {
        let text = "   sl  local_address rem_address   st tx_queue rx_queue tr tm->when retrnsmt   uid  timeout inode ref pointer drops\n\
  1: 0100007F:3A99 00000000:0000 07 00000000:00000000 00:00000000 00000000  1000        0 4242 2 0000000000000000 0\n\
  2: 0100007F:D431 00000000:0000 07 00000000:00034000 00:00000000 00000000  1000        0 4243 2 0000000000000000 2488\n";
        assert_eq!(kernel_drops(text, 0xD431), Some(2488));
        assert_eq!(kernel_drops(text, 0x3A99), Some(0));
        assert_eq!(kernel_drops(text, 1), None);
        assert_eq!(kernel_drops("", 1), None);
    }
}
