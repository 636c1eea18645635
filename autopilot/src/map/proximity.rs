//! The proximity layer (thesis sec. 5.3.2): ultrasonic readings mark obstacles the 2-D lidar
//! cannot see (below its plane). Cone-aware: the echo can come from anywhere on the arc at the
//! measured distance inside the ±half-cone, so the whole arc is marked; everything the cone
//! covers closer than the echo was seen through and (configurably) clears earlier detections.

use super::layers::{LidarState, OccupancyMap};
use super::raycast::traverse;
use crate::frames::PoseNed;
use crate::sensors::Range;

/// What one range update did.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub enum RangeOutcome {
    /// The reading was inside the marking band: this many cells were newly marked.
    Marked(usize),
    /// The reading was outside the band (or no echo); this many detections were cleared.
    Cleared(usize),
    /// The reading carried no usable information (non-finite, at or below the band's minimum).
    #[default]
    Ignored,
}

impl OccupancyMap {
    /// Integrates one ultrasonic reading taken at vessel `pose`.
    ///
    /// A distance d with `proximity_min_m < d < proximity_max_m` marks the cells on the arc at d
    /// whose lidar state is free or unknown (thesis 5.3.2). With `proximity_clear_after > 0`,
    /// every reading that reaches past a marked cell (inside the cone, closer than the echo or
    /// the sensor's range when there is none) counts as a see-through; after that many the
    /// detection is cleared (the false readings of thesis sec. 6.2.2).
    pub fn update_range(&mut self, pose: PoseNed, reading: &Range) -> RangeOutcome {
        let m = reading.mount;
        let p = self.params;
        let (sx, sy) = pose.body_to_ned(m.x_body_m, m.y_body_m);
        let yaw = pose.psi_rad + m.yaw_body_rad;
        let half = m.half_cone_rad.abs();
        if !(sx.is_finite() && sy.is_finite() && yaw.is_finite() && half.is_finite()) {
            return RangeOutcome::Ignored;
        }
        let (d, echo) = match reading.distance_m {
            Some(d) if d.is_finite() => (d, true),
            Some(_) => return RangeOutcome::Ignored,
            None => (m.range_max_m, false),
        };
        if d <= p.proximity_min_m {
            return RangeOutcome::Ignored;
        }
        let res = self.geometry.resolution_m;
        self.stamp_now = self.stamp_now.wrapping_add(1);
        if self.stamp_now == 0 {
            self.stamp.fill(0);
            self.stamp_now = 1;
        }
        let rev_before = self.revision;
        self.revision += 1;
        // Rays across the cone, spaced so neighbouring rays are ≤ half a cell apart at d.
        let n_rays = ((2.0 * half * d / (0.5 * res)).ceil() as usize).clamp(1, 4096) + 1;
        let start = self.grid_coords(sx, sy);
        let (rows, cols) = self.size();
        let mut marked = 0usize;
        let mut cleared = 0usize;
        let mark = echo && d < p.proximity_max_m;
        // Cells nearer than the echo by more than half a cell were seen through.
        let clear_len = (d - 0.5 * res).max(0.0);
        // The see-through pass only clears detections: skip it when the disc it sweeps holds
        // none (exact, by the per-tile counts).
        let reach = clear_len / res + 1.0;
        let see_through = p.proximity_clear_after > 0
            && clear_len > 0.0
            && self.any_proximity_in(
                (start.0 - reach, start.0 + reach),
                (start.1 - reach, start.1 + reach),
            );
        // Two passes: first what the cone saw through, then the echo arc (a fresh echo wins).
        for (phase, k) in (0..2).flat_map(|ph| (0..n_rays).map(move |k| (ph, k))) {
            let a = if n_rays == 1 {
                yaw
            } else {
                yaw - half + 2.0 * half * (k as f64) / ((n_rays - 1) as f64)
            };
            let (s, c) = a.sin_cos();
            if phase == 0 && see_through {
                let end = (start.0 - c * clear_len / res, start.1 + s * clear_len / res);
                traverse(rows, cols, start, end, |r, col, _| {
                    let idx = r * cols + col;
                    if self.stamp[idx] != self.stamp_now {
                        self.stamp[idx] = self.stamp_now;
                        if self.proximity[idx] != 0 {
                            self.proximity_misses[idx] =
                                self.proximity_misses[idx].saturating_add(1);
                            if self.proximity_misses[idx] >= p.proximity_clear_after {
                                self.proximity_misses[idx] = 0;
                                if self.set_proximity_cell(idx, false) {
                                    cleared += 1;
                                }
                            }
                        }
                    }
                    true
                });
            }
            if phase == 1 && mark {
                let (er, ec) = (start.0 - c * d / res, start.1 + s * d / res);
                if er >= 0.0 && ec >= 0.0 && (er as usize) < rows && (ec as usize) < cols {
                    let idx = er as usize * cols + ec as usize;
                    if self.lidar(idx) != LidarState::Occupied {
                        self.proximity_misses[idx] = 0;
                        if self.set_proximity_cell(idx, true) {
                            marked += 1;
                        }
                    }
                }
            }
        }
        if marked == 0 && cleared == 0 {
            self.revision = rev_before;
        }
        if mark {
            RangeOutcome::Marked(marked)
        } else {
            RangeOutcome::Cleared(cleared)
        }
    }
}
