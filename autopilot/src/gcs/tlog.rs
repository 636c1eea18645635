//! The `.tlog` telemetry log MAVProxy, MAVExplorer and QGC replay: each frame preceded by an
//! 8-byte big-endian timestamp in microseconds since the Unix epoch.

/// One record: timestamp and frame bytes.
#[must_use]
pub fn record(unix_us: u64, frame: &[u8]) -> Vec<u8> {
    let mut r = Vec::with_capacity(8 + frame.len());
    r.extend_from_slice(&unix_us.to_be_bytes());
    r.extend_from_slice(frame);
    r
}

/// Why a log did not parse.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
#[non_exhaustive]
pub enum TlogError {
    /// The bytes at `offset` are not a timestamp followed by a MAVLink frame.
    #[error("no MAVLink frame after the timestamp at byte {offset}")]
    NotAFrame {
        /// Byte offset of the record.
        offset: usize,
    },
    /// The log ends inside a record.
    #[error("log truncated in the record at byte {offset}")]
    Truncated {
        /// Byte offset of the record.
        offset: usize,
    },
}

/// Splits a log into (timestamp, frame bytes) records, strictly: every record must be a
/// timestamp and one complete MAVLink 1 or 2 frame (length from its header).
///
/// # Errors
/// [`TlogError`] at the first record that is not.
pub fn parse(log: &[u8]) -> Result<Vec<(u64, &[u8])>, TlogError> {
    let mut out = Vec::new();
    let mut at = 0;
    while at < log.len() {
        let rest = &log[at..];
        if rest.len() < 8 + 3 {
            return Err(TlogError::Truncated { offset: at });
        }
        let mut ts = [0u8; 8];
        ts.copy_from_slice(&rest[..8]);
        let frame = &rest[8..];
        let len = match frame[0] {
            0xFD => {
                let sig = if frame[2] & 1 != 0 { 13 } else { 0 };
                12 + usize::from(frame[1]) + sig
            }
            0xFE => 8 + usize::from(frame[1]),
            _ => return Err(TlogError::NotAFrame { offset: at }),
        };
        if frame.len() < len {
            return Err(TlogError::Truncated { offset: at });
        }
        out.push((u64::from_be_bytes(ts), &frame[..len]));
        at += 8 + len;
    }
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn record_and_parse() {
        let f1 = [0xFD, 1, 0, 0, 0, 1, 1, 0, 0, 0, 7, 0xAA, 0xBB];
        let f2 = [0xFE, 0, 3, 1, 1, 0, 0x11, 0x22];
        let mut log = record(1_700_000_000_000_000, &f1);
        log.extend(record(1_700_000_000_000_001, &f2));
        let r = parse(&log).unwrap();
        assert_eq!(r.len(), 2);
        assert_eq!(r[0], (1_700_000_000_000_000, &f1[..]));
        assert_eq!(&log[..8], &1_700_000_000_000_000u64.to_be_bytes());
        assert_eq!(
            parse(&log[..log.len() - 1]),
            Err(TlogError::Truncated { offset: 21 })
        );
        let mut bad = log.clone();
        bad[8] = 0;
        assert_eq!(parse(&bad), Err(TlogError::NotAFrame { offset: 0 }));
    }
}
