//! The pose source's state as numbers (issue 10): NAMED_VALUE_INTs sent with the link's health
//! counters (1 Hz), so a ground station or a test sees which source is in use, whether SLAM has
//! track and how many of its revolutions were not trusted. STATUSTEXT says the changes in words
//! (`SLAM: lost track ...`, `SLAM: tracking again ...`).

use mav_dialect::saucer::*;
use std::time::Duration;

/// SLAM's state in [`PoseHealth::slam_state`].
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub enum SlamState {
    /// SLAM is not the pose source, or has seen no revolution yet: 0.
    #[default]
    Off,
    /// Tracking (a trusted revolution within the last second): 1.
    Tracking,
    /// Track lost (no trusted revolution for over a second): 2.
    Lost,
}

/// The pose source's numbers, set by the shell every control cycle.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct PoseHealth {
    /// `POSE_SOURCE` in use: 0 external positioning, 1 SLAM.
    pub source: u8,
    /// SLAM's state.
    pub slam_state: SlamState,
    /// SLAM revolutions since it started.
    pub slam_revolutions: u64,
    /// … of which not trusted (too few beams, poor match, jump, degenerate).
    pub slam_untrusted: u64,
    /// External pose messages ignored because SLAM is the pose source.
    pub external_ignored: u64,
}

/// The NAMED_VALUE_INT names, in the order [`named_pose_ints`] sends them: `POSE_SRC`
/// ([`PoseHealth::source`]), `SLAM_STATE` (0 off, 1 tracking, 2 lost), `SLAM_REVS`,
/// `SLAM_UNTR` (untrusted revolutions), `POSE_XIGN` (external poses ignored). Counters saturate
/// at `i32::MAX`.
pub const POSE_INT_NAMES: [&str; 5] = [
    "POSE_SRC",
    "SLAM_STATE",
    "SLAM_REVS",
    "SLAM_UNTR",
    "POSE_XIGN",
];

/// The NAMED_VALUE_INTs of [`POSE_INT_NAMES`].
#[must_use]
pub fn named_pose_ints(p: &PoseHealth, now: Duration) -> Vec<MavMessage> {
    let state = match p.slam_state {
        SlamState::Off => 0,
        SlamState::Tracking => 1,
        SlamState::Lost => 2,
    };
    let values = [
        u64::from(p.source),
        state,
        p.slam_revolutions,
        p.slam_untrusted,
        p.external_ignored,
    ];
    let time_boot_ms = u32::try_from(now.as_millis()).unwrap_or(u32::MAX);
    POSE_INT_NAMES
        .iter()
        .zip(values)
        .map(|(name, v)| {
            MavMessage::NAMED_VALUE_INT(NAMED_VALUE_INT_DATA {
                time_boot_ms,
                value: i32::try_from(v).unwrap_or(i32::MAX),
                name: (*name).into(),
            })
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn names_fit_and_values_come_in_order() {
        assert!(POSE_INT_NAMES.iter().all(|n| n.len() <= 10));
        let p = PoseHealth {
            source: 1,
            slam_state: SlamState::Lost,
            slam_revolutions: 40,
            slam_untrusted: u64::MAX,
            external_ignored: 3,
        };
        let v: Vec<(String, i32)> = named_pose_ints(&p, Duration::from_secs(2))
            .into_iter()
            .filter_map(|m| match m {
                MavMessage::NAMED_VALUE_INT(d) => {
                    Some((d.name.to_str().unwrap_or("").to_owned(), d.value))
                }
                _ => None,
            })
            .collect();
        let want = [
            ("POSE_SRC", 1),
            ("SLAM_STATE", 2),
            ("SLAM_REVS", 40),
            ("SLAM_UNTR", i32::MAX),
            ("POSE_XIGN", 3),
        ];
        assert_eq!(v.len(), want.len());
        for ((n, x), (wn, wx)) in v.iter().zip(want) {
            assert_eq!((n.as_str(), *x), (wn, wx));
        }
    }
}
