//! A fence plan as areas in the local frame, for the planner: inclusion areas to stay inside,
//! exclusion areas to treat as obstacles (PROTOCOL.md "Fence polygons/circles and exclusion
//! zones become obstacles for the planner").

use crate::geo::PointNed;
use crate::item::Item;
use crate::rejection::Rejection;
use crate::validate::Validator;
use crate::wire::MissionResult;

/// One fence area in local NED.
#[derive(Debug, Clone, PartialEq)]
pub enum Zone {
    /// A polygon (vertices in order, not closed).
    Polygon {
        /// Stay inside (true) or outside (false).
        inclusion: bool,
        /// Inclusion group (0 for exclusions).
        group: u8,
        /// The vertices.
        vertices: Vec<PointNed>,
    },
    /// A circle.
    Circle {
        /// Stay inside (true) or outside (false).
        inclusion: bool,
        /// Inclusion group (0 for exclusions).
        group: u8,
        /// Centre.
        centre: PointNed,
        /// Radius (m).
        radius_m: f64,
    },
}

impl Zone {
    /// Whether `p` lies inside the area (boundary counts as inside).
    #[must_use]
    pub fn contains(&self, p: PointNed) -> bool {
        match self {
            Zone::Circle {
                centre, radius_m, ..
            } => (p.north_m - centre.north_m).hypot(p.east_m - centre.east_m) <= *radius_m,
            Zone::Polygon { vertices, .. } => {
                // Even-odd ray casting along +east.
                let mut inside = false;
                let n = vertices.len();
                for i in 0..n {
                    let (a, b) = (vertices[i], vertices[(i + n - 1) % n]);
                    if (a.north_m > p.north_m) != (b.north_m > p.north_m) {
                        let t = (p.north_m - a.north_m) / (b.north_m - a.north_m);
                        if p.east_m <= a.east_m + t * (b.east_m - a.east_m) {
                            inside = !inside;
                        }
                    }
                }
                inside
            }
        }
    }
}

/// The areas of a fence plan, placed with `validator`'s geodetic frame.
///
/// # Errors
/// The [`Rejection`] of [`Validator::local`] for a global item without an origin, or
/// MAV_MISSION_INVALID_PARAM1 for an unfinished polygon.
pub fn zones(items: &[Item], validator: &Validator<'_>) -> Result<Vec<Zone>, Rejection> {
    let mut out = Vec::new();
    let mut open: Option<(bool, u8, u16, Vec<PointNed>)> = None;
    for item in items {
        match *item {
            Item::FenceVertex {
                inclusion,
                vertex_count,
                group,
                position,
            } => {
                let p = validator.local(position)?;
                let run = open.get_or_insert_with(|| (inclusion, group, vertex_count, Vec::new()));
                run.3.push(p);
                if run.3.len() >= usize::from(run.2) {
                    if let Some((inclusion, group, _, vertices)) = open.take() {
                        out.push(Zone::Polygon {
                            inclusion,
                            group,
                            vertices,
                        });
                    }
                }
            }
            Item::FenceCircle {
                inclusion,
                radius_m,
                group,
                position,
            } => {
                out.push(Zone::Circle {
                    inclusion,
                    group,
                    centre: validator.local(position)?,
                    radius_m,
                });
            }
            _ => {}
        }
    }
    if let Some((_, _, count, v)) = open {
        return Err(Rejection::new(
            MissionResult::InvalidParam1,
            format!("fence polygon has {} of its {count} vertices", v.len()),
        ));
    }
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::item::Position;

    fn local(n: f64, e: f64) -> Position {
        Position::LocalNed {
            north_m: n,
            east_m: e,
            down_m: 0.0,
        }
    }

    #[test]
    fn polygons_and_circles_become_local_zones() {
        let v = |n, e| Item::FenceVertex {
            inclusion: false,
            vertex_count: 3,
            group: 0,
            position: local(n, e),
        };
        let items = [
            v(0.0, 0.0),
            v(4.0, 0.0),
            v(0.0, 4.0),
            Item::FenceCircle {
                inclusion: true,
                radius_m: 2.0,
                group: 1,
                position: local(10.0, 10.0),
            },
        ];
        let z = zones(&items, &Validator::new()).unwrap();
        assert_eq!(z.len(), 2);
        assert!(z[0].contains(PointNed::new(1.0, 1.0)));
        assert!(
            !z[0].contains(PointNed::new(3.0, 3.0)),
            "beyond the hypotenuse"
        );
        assert!(z[1].contains(PointNed::new(11.0, 11.0)));
        assert!(!z[1].contains(PointNed::new(12.0, 12.0)));
        let err = zones(&items[..2], &Validator::new()).unwrap_err();
        assert!(err.reason.contains("has 2 of its 3 vertices"), "{err}");
    }
}
