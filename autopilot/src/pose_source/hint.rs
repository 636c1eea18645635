//! The odometry hint SLAM matches each revolution from: the observer's predicted pose at the
//! scan's stamp (its motion model driven by the thrust that went out). Along directions the
//! scan does not constrain (one straight quay in range), SLAM keeps it.

use crate::frames::{ForceBody, PoseNed};
use crate::observer::Observer;
use crate::time::Instant;

/// The observer's predicted pose at `stamp` with `tau` (body frame) applied since its filter
/// time: the motion model's odometry for SLAM. `None` before the observer's first
/// measurement. The observer is not changed (a copy is advanced).
#[must_use]
pub fn observer_hint(observer: &Observer, stamp: Instant, tau: ForceBody) -> Option<PoseNed> {
    let mut o = observer.clone();
    o.predict(stamp, tau).ok()?;
    o.estimate().map(|e| e.pose)
}
