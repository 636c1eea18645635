//! Revolutions: measurement nodes grouped from one start flag to the next, and their
//! conversion into the map's [`Scan`].

use super::protocol::Node;
use crate::sensors::{Beam, Scan};
use crate::time::Instant;
use std::f64::consts::TAU;

/// One full turn of the device, nodes in the order received.
#[derive(Debug, Clone, PartialEq)]
pub struct Revolution {
    /// When the revolution completed (the next start flag arrived).
    pub stamp: Instant,
    /// The nodes, first one with the start flag.
    pub nodes: Vec<Node>,
}

/// How the lidar sits on the hull and what it can measure.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LidarMount {
    /// Body-frame direction of the device's 0° [rad], clockwise (the RPLidar's angles are
    /// clockwise already, like the body frame's).
    pub yaw_body_rad: f64,
    /// Shortest range trusted [m] (A1: 0.15).
    pub range_min_m: f64,
    /// Longest range trusted [m] (A1: 6.0, thesis sec. 2.1.4.5).
    pub range_max_m: f64,
}

impl Default for LidarMount {
    fn default() -> Self {
        Self {
            yaw_body_rad: 0.0,
            range_min_m: 0.15,
            range_max_m: 6.0,
        }
    }
}

impl Revolution {
    /// `[angle_rad, range_m, quality]` per node as the device reports them (clockwise from the
    /// device's front; range 0 = no valid measurement).
    #[must_use]
    pub fn points(&self) -> Vec<(f64, f64, u8)> {
        self.nodes
            .iter()
            .map(|n| (n.angle_rad(), n.range_m(), n.quality))
            .collect()
    }

    /// The revolution as a [`Scan`]: beams in the body frame (angles in [0, 2π), clockwise),
    /// sorted by angle. A node with distance 0 or quality 0, or outside the mount's range
    /// limits, becomes a beam without a return.
    #[must_use]
    pub fn to_scan(&self, mount: &LidarMount) -> Scan {
        let mut beams: Vec<Beam> = self
            .nodes
            .iter()
            .map(|n| {
                let r = n.range_m();
                let valid = n.distance_q2 != 0
                    && n.quality != 0
                    && (mount.range_min_m..=mount.range_max_m).contains(&r);
                Beam {
                    angle_body_rad: (n.angle_rad() + mount.yaw_body_rad).rem_euclid(TAU),
                    range_m: valid.then_some(r),
                }
            })
            .collect();
        beams.sort_by(|a, b| a.angle_body_rad.total_cmp(&b.angle_body_rad));
        Scan {
            stamp: self.stamp,
            beams,
            range_min_m: mount.range_min_m,
            range_max_m: mount.range_max_m,
        }
    }
}

/// Groups nodes into revolutions. The partial turn before the first start flag is dropped.
#[derive(Debug, Clone, Default)]
pub struct Assembler {
    current: Vec<Node>,
    synced: bool,
    dropped_nodes: u64,
}

impl Assembler {
    /// An empty assembler.
    #[must_use]
    pub fn new() -> Self {
        Self::default()
    }

    /// Adds a node received at `now`; returns the revolution it completed, if any.
    pub fn push(&mut self, node: Node, now: Instant) -> Option<Revolution> {
        if !node.start && !self.synced {
            self.dropped_nodes += 1;
            return None;
        }
        let done = if node.start && self.synced && !self.current.is_empty() {
            Some(Revolution {
                stamp: now,
                nodes: std::mem::take(&mut self.current),
            })
        } else {
            None
        };
        self.synced = true;
        self.current.push(node);
        done
    }

    /// Forgets the current partial revolution (after a stop or a resync).
    pub fn reset(&mut self) {
        self.dropped_nodes += self.current.len() as u64;
        self.current.clear();
        self.synced = false;
    }

    /// Nodes discarded because they were not part of a complete revolution.
    #[must_use]
    pub fn dropped_nodes(&self) -> u64 {
        self.dropped_nodes
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn n(start: bool, deg: f64, mm: u16, quality: u8) -> Node {
        Node {
            start,
            quality,
            angle_q6: (deg * 64.0) as u16,
            distance_q2: mm * 4,
        }
    }

    #[test]
    fn revolutions_split_at_start_flags() {
        let mut a = Assembler::new();
        let t = Instant::from_micros;
        assert!(a.push(n(false, 350.0, 100, 9), t(0)).is_none()); // before sync: dropped
        assert!(a.push(n(true, 0.5, 1000, 9), t(1)).is_none());
        assert!(a.push(n(false, 180.0, 0, 0), t(2)).is_none());
        assert!(a.push(n(false, 359.0, 7000, 9), t(3)).is_none());
        let rev = a.push(n(true, 0.7, 1000, 9), t(4)).unwrap();
        assert_eq!(rev.stamp, t(4));
        assert_eq!(rev.nodes.len(), 3);
        assert_eq!(a.dropped_nodes(), 1);

        let scan = rev.to_scan(&LidarMount::default());
        assert_eq!(scan.beams.len(), 3);
        // 0.5° → 8.727 mrad, 1.0 m; 180° no return; 359° at 7 m beyond the 6 m limit: no return.
        assert!((scan.beams[0].angle_body_rad - 0.5f64.to_radians()).abs() < 1e-12);
        assert_eq!(scan.beams[0].range_m, Some(1.0));
        assert_eq!(scan.beams[1].range_m, None);
        assert_eq!(scan.beams[2].range_m, None);
        let pts = rev.points();
        assert_eq!(pts[2], (359f64.to_radians(), 7.0, 9));
    }

    #[test]
    fn mount_yaw_rotates_clockwise_and_wraps() {
        let rev = Revolution {
            stamp: Instant::ZERO,
            nodes: vec![n(true, 350.0, 1000, 9), n(false, 90.0, 1000, 9)],
        };
        let mount = LidarMount {
            yaw_body_rad: 20f64.to_radians(),
            ..LidarMount::default()
        };
        let scan = rev.to_scan(&mount);
        // 350° + 20° = 10°; 90° + 20° = 110°, sorted by angle (±1e-9 rad).
        assert!((scan.beams[0].angle_body_rad - 10f64.to_radians()).abs() < 1e-9);
        assert!((scan.beams[1].angle_body_rad - 110f64.to_radians()).abs() < 1e-9);
    }
}
