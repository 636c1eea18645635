//! Dubins paths (Dubins 1957; closed forms after Shkel & Lumelsky 2001): the shortest
//! forward-only path between two poses with a minimum turning radius, made of three segments,
//! each a turn at the minimum radius or a straight line.
//!
//! Frame: NED, ψ clockwise from north. "Plus" turns increase ψ (starboard), "minus" turns
//! decrease it. Every candidate word is integrated and kept only if it lands on the goal
//! (within 1e-6 of the radius), so a closed form can never return a wrong path.

use crate::frames::{wrap_pi, PoseNed};
use std::f64::consts::TAU;

/// One segment kind.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Segment {
    /// Turn increasing ψ (to starboard) at the minimum radius.
    Plus,
    /// Straight.
    Straight,
    /// Turn decreasing ψ (to port) at the minimum radius.
    Minus,
}

/// A Dubins path: three segments with their lengths [m].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Dubins {
    /// Start pose.
    pub start: PoseNed,
    /// Turning radius [m].
    pub radius_m: f64,
    /// The segments and their lengths [m].
    pub segments: [(Segment, f64); 3],
}

fn m2pi(a: f64) -> f64 {
    a.rem_euclid(TAU)
}

/// Moves `p` by `len_m` along a segment of radius `r`.
#[must_use]
pub fn advance(p: PoseNed, seg: Segment, len_m: f64, r: f64) -> PoseNed {
    let (x, y, th) = (p.x_m, p.y_m, p.psi_rad);
    match seg {
        Segment::Straight => PoseNed::new(x + len_m * th.cos(), y + len_m * th.sin(), th),
        Segment::Plus => {
            let th1 = th + len_m / r;
            PoseNed::new(
                x + r * (th1.sin() - th.sin()),
                y - r * (th1.cos() - th.cos()),
                th1,
            )
        }
        Segment::Minus => {
            let th1 = th - len_m / r;
            PoseNed::new(
                x - r * (th1.sin() - th.sin()),
                y + r * (th1.cos() - th.cos()),
                th1,
            )
        }
    }
}

impl Dubins {
    /// Total length [m].
    #[must_use]
    pub fn length_m(&self) -> f64 {
        self.segments.iter().map(|s| s.1).sum()
    }

    /// The pose `s_m` along the path (clamped to its ends).
    #[must_use]
    pub fn sample(&self, s_m: f64) -> PoseNed {
        let mut p = self.start;
        let mut left = s_m.max(0.0);
        for &(seg, len) in &self.segments {
            let l = left.min(len);
            p = advance(p, seg, l, self.radius_m);
            left -= l;
            if left <= 0.0 {
                break;
            }
        }
        p
    }

    /// The shortest Dubins path from `a` to `b` with radius `r` (`None` for a non-positive or
    /// non-finite radius or pose).
    #[must_use]
    pub fn shortest(a: PoseNed, b: PoseNed, r: f64) -> Option<Dubins> {
        if !(r.is_finite()
            && r > 0.0
            && a.x_m.is_finite()
            && a.y_m.is_finite()
            && b.x_m.is_finite()
            && b.y_m.is_finite())
        {
            return None;
        }
        let (dx, dy) = (b.x_m - a.x_m, b.y_m - a.y_m);
        let d = dx.hypot(dy) / r;
        let phi = dy.atan2(dx);
        let al = m2pi(a.psi_rad - phi);
        let be = m2pi(b.psi_rad - phi);
        let (sa, ca, sb, cb) = (al.sin(), al.cos(), be.sin(), be.cos());
        let cab = (al - be).cos();
        use Segment::{Minus as R, Plus as L, Straight as S};
        let mut cands: [Option<([Segment; 3], [f64; 3])>; 6] = [None; 6];
        // "L" = turning towards increasing angle in these formulas (Plus).
        let p2 = 2.0 + d * d - 2.0 * cab + 2.0 * d * (sa - sb);
        if p2 >= 0.0 {
            let tmp = (cb - ca).atan2(d + sa - sb);
            cands[0] = Some(([L, S, L], [m2pi(-al + tmp), p2.sqrt(), m2pi(be - tmp)]));
        }
        let p2 = 2.0 + d * d - 2.0 * cab + 2.0 * d * (sb - sa);
        if p2 >= 0.0 {
            let tmp = (ca - cb).atan2(d - sa + sb);
            cands[1] = Some(([R, S, R], [m2pi(al - tmp), p2.sqrt(), m2pi(-be + tmp)]));
        }
        let p2 = -2.0 + d * d + 2.0 * cab + 2.0 * d * (sa + sb);
        if p2 >= 0.0 {
            let p = p2.sqrt();
            let tmp = (-ca - cb).atan2(d + sa + sb) - (-2.0f64).atan2(p);
            cands[2] = Some(([L, S, R], [m2pi(-al + tmp), p, m2pi(-be + tmp)]));
        }
        let p2 = d * d - 2.0 + 2.0 * cab - 2.0 * d * (sa + sb);
        if p2 >= 0.0 {
            let p = p2.sqrt();
            let tmp = (ca + cb).atan2(d - sa - sb) - 2.0f64.atan2(p);
            cands[3] = Some(([R, S, L], [m2pi(al - tmp), p, m2pi(be - tmp)]));
        }
        let t = (6.0 - d * d + 2.0 * cab + 2.0 * d * (sa - sb)) / 8.0;
        if t.abs() <= 1.0 {
            let p = m2pi(TAU - t.acos());
            let tt = m2pi(al - (ca - cb).atan2(d - sa + sb) + p / 2.0);
            cands[4] = Some(([R, L, R], [tt, p, m2pi(al - be - tt + p)]));
        }
        let t = (6.0 - d * d + 2.0 * cab + 2.0 * d * (sb - sa)) / 8.0;
        if t.abs() <= 1.0 {
            let p = m2pi(TAU - t.acos());
            let tt = m2pi(-al - (ca - cb).atan2(d + sa - sb) + p / 2.0);
            cands[5] = Some(([L, R, L], [tt, p, m2pi(be - al - tt + p)]));
        }
        let mut best: Option<Dubins> = None;
        for (segs, lens) in cands.into_iter().flatten() {
            let path = Dubins {
                start: a,
                radius_m: r,
                segments: [
                    (segs[0], lens[0] * r),
                    (segs[1], lens[1] * r),
                    (segs[2], lens[2] * r),
                ],
            };
            let end = path.sample(path.length_m());
            let ok = end.distance_m(b) <= 1e-6 * r.max(1.0)
                && wrap_pi(end.psi_rad - b.psi_rad).abs() <= 1e-6;
            if ok && best.is_none_or(|bp| path.length_m() < bp.length_m()) {
                best = Some(path);
            }
        }
        best
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::{Rng, SeedableRng};

    #[test]
    fn always_finds_a_path_that_lands_on_the_goal() {
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(5);
        for _ in 0..2000 {
            let a = PoseNed::new(
                rng.random_range(-5.0..5.0),
                rng.random_range(-5.0..5.0),
                rng.random_range(-3.1..3.1),
            );
            let b = PoseNed::new(
                rng.random_range(-5.0..5.0),
                rng.random_range(-5.0..5.0),
                rng.random_range(-3.1..3.1),
            );
            let r = rng.random_range(0.2..2.0);
            let p =
                Dubins::shortest(a, b, r).unwrap_or_else(|| panic!("no path {a:?} -> {b:?} r {r}"));
            // Never shorter than the straight line; tolerance 1e-9 m.
            assert!(p.length_m() + 1e-9 >= a.distance_m(b));
            let e = p.sample(p.length_m());
            assert!(e.distance_m(b) < 1e-5, "{e:?} vs {b:?}");
        }
    }

    #[test]
    fn straight_ahead_is_straight() {
        let p = Dubins::shortest(
            PoseNed::new(0.0, 0.0, 0.0),
            PoseNed::new(3.0, 0.0, 0.0),
            0.5,
        )
        .unwrap();
        assert!((p.length_m() - 3.0).abs() < 1e-9, "{p:?}");
    }
}
