//! The report figures: `map.png` (the explored map in the thesis's visual language with the
//! path, the vessel and the berths), `pose.png` (η against η_d, thesis Fig. 6.2d-e) and
//! `thrust.png` (forces and azimuths, Fig. 4.4).

use super::trace::Trace;
use crate::plot::{panels, Axes, Canvas, Panel, PixelRect, Rgb, Series, Stroke, PALETTE};
use autopilot::frames::PoseNed;

/// What the autopilot's map says about a cell (thesis 5.3.6 layers, merged for display).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum CellClass {
    /// Never observed.
    Unknown,
    /// Seen free by the lidar.
    Free,
    /// Occupied in the lidar layer.
    LidarOccupied,
    /// Occupied in the proximity (ultrasonic) layer only.
    ProximityOccupied,
}

/// What the real world holds, drawn faintly under the map so unseen obstacles are visible.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Truth {
    /// Open water.
    Water,
    /// An obstacle every sensor sees.
    Occupied,
    /// An obstacle below the lidar plane.
    Low,
}

/// Colours of the map figure: white unknown, blue-grey free, dark grey lidar-occupied, black
/// proximity-occupied (thesis Fig. 5.2b / 6.1b / 6.5).
pub mod colours {
    use crate::plot::Rgb;
    /// Unknown cell.
    pub const UNKNOWN: Rgb = Rgb(255, 255, 255);
    /// Free cell.
    pub const FREE: Rgb = Rgb(196, 212, 228);
    /// Lidar-occupied cell.
    pub const LIDAR: Rgb = Rgb(90, 90, 90);
    /// Proximity-occupied cell.
    pub const PROXIMITY: Rgb = Rgb(0, 0, 0);
    /// A real occupied cell the map does not know (faint red).
    pub const TRUTH_OCCUPIED: Rgb = Rgb(250, 200, 200);
    /// A real low obstacle the map does not know (faint green).
    pub const TRUTH_LOW: Rgb = Rgb(190, 235, 190);
    /// Travelled path.
    pub const PATH: Rgb = Rgb(215, 40, 40);
    /// Last planned path.
    pub const PLAN: Rgb = Rgb(31, 90, 200);
    /// Vessel outlines.
    pub const VESSEL: Rgb = Rgb(240, 140, 0);
    /// Berth markers.
    pub const BERTH: Rgb = Rgb(30, 150, 60);
}

/// A berth to mark: position and the heading the boat must lie at.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct BerthMark {
    /// North / east [m].
    pub position: [f64; 2],
    /// Required heading [rad].
    pub heading_rad: f64,
}

/// Inputs of the map figure.
pub struct MapFigure<'a> {
    /// Map extent [x_min, x_max, y_min, y_max] in NED [m].
    pub extent_ned: [f64; 4],
    /// The autopilot's map at a world point (x north, y east).
    pub class_at: &'a dyn Fn(f64, f64) -> CellClass,
    /// The real world at a world point, if known.
    pub truth_at: Option<&'a dyn Fn(f64, f64) -> Truth>,
    /// Hull radius [m].
    pub hull_radius_m: f64,
    /// Draw the vessel every this many seconds.
    pub vessel_every_s: f64,
    /// Berths.
    pub berths: Vec<BerthMark>,
    /// Title.
    pub title: String,
}

const MAP_PX: f64 = 820.0;

/// Renders `map.png`: x north up, y east right, equal aspect.
#[must_use]
pub fn map_figure(fig: &MapFigure<'_>, trace: &Trace) -> Canvas {
    let (w, h) = (MAP_PX + 240.0, MAP_PX + 90.0);
    let mut c = Canvas::new(w as usize, h as usize, Rgb::WHITE);
    let rect = PixelRect {
        left: 70.0,
        top: 40.0,
        right: 70.0 + MAP_PX - 20.0,
        bottom: 40.0 + MAP_PX - 20.0,
    };
    let [x0, x1, y0, y1] = fig.extent_ned;
    // Horizontal data axis = east (y), vertical = north (x).
    let mut axes = Axes::equal_aspect(rect, (y0, y1), (x0, x1));
    axes.grid = false;
    for py in rect.top as usize..rect.bottom as usize {
        for px in rect.left as usize..rect.right as usize {
            let (east, north) = axes.from_px(px as f64 + 0.5, py as f64 + 0.5);
            if north < x0 || north > x1 || east < y0 || east > y1 {
                continue;
            }
            let class = (fig.class_at)(north, east);
            let colour = match class {
                CellClass::Free => colours::FREE,
                CellClass::LidarOccupied => colours::LIDAR,
                CellClass::ProximityOccupied => colours::PROXIMITY,
                CellClass::Unknown => colours::UNKNOWN,
            };
            let colour = match (class, fig.truth_at.map(|f| f(north, east))) {
                (CellClass::Unknown | CellClass::Free, Some(Truth::Occupied)) => {
                    colours::TRUTH_OCCUPIED
                }
                (CellClass::Unknown | CellClass::Free, Some(Truth::Low)) => colours::TRUTH_LOW,
                _ => colour,
            };
            c.set(px as i64, py as i64, colour);
        }
    }
    axes.draw_frame(&mut c, "y (east) [m]", "x (north) [m]", &fig.title);
    if !trace.last_path.is_empty() {
        let pts: Vec<(f64, f64)> = trace.last_path.iter().map(|p| (p[1], p[0])).collect();
        axes.polyline(&mut c, &pts, 2.0, colours::PLAN, Stroke::Dashed);
    }
    let pts: Vec<(f64, f64)> = trace
        .samples
        .iter()
        .map(|s| (s.eta.y_m, s.eta.x_m))
        .collect();
    axes.polyline(&mut c, &pts, 2.0, colours::PATH, Stroke::Solid);
    let mut next_t = f64::NEG_INFINITY;
    for s in &trace.samples {
        if s.t_s >= next_t {
            vessel(&mut c, &axes, s.eta, fig.hull_radius_m);
            next_t = s.t_s + fig.vessel_every_s.max(0.1);
        }
    }
    if let Some(last) = trace.samples.last() {
        vessel(&mut c, &axes, last.eta, fig.hull_radius_m);
    }
    for b in &fig.berths {
        berth(&mut c, &axes, b, fig.hull_radius_m);
    }
    legend(&mut c, rect.right + 20.0, rect.top);
    c
}

/// The hull as a circle with a bow triangle pointing along ψ.
fn vessel(c: &mut Canvas, axes: &Axes, eta: PoseNed, r_m: f64) {
    let r_px = r_m * axes.px_per_x();
    let (cx, cy) = axes.to_px(eta.y_m, eta.x_m);
    let n = 24;
    let ring: Vec<(f64, f64)> = (0..n)
        .map(|k| {
            let a = f64::from(k) / f64::from(n) * std::f64::consts::TAU;
            (cx + r_px * a.cos(), cy + r_px * a.sin())
        })
        .collect();
    c.stroke_polygon(&ring, 1.5, colours::VESSEL);
    // Bow: a filled triangle from the centre towards the bow. On the picture, north is up and
    // east right, so a heading ψ points at (sin ψ, −cos ψ) in pixels.
    let (s, co) = eta.psi_rad.sin_cos();
    let tip = (cx + 1.5 * r_px * s, cy - 1.5 * r_px * co);
    let side = |sign: f64| (cx + 0.6 * r_px * sign * co, cy + 0.6 * r_px * sign * s);
    c.fill_polygon(&[tip, side(1.0), side(-1.0)], colours::VESSEL);
}

fn berth(c: &mut Canvas, axes: &Axes, b: &BerthMark, r_m: f64) {
    let (cx, cy) = axes.to_px(b.position[1], b.position[0]);
    let r = (r_m * axes.px_per_x()).max(8.0);
    c.stroke_rect(
        cx - 0.4 * r,
        cy - 0.4 * r,
        cx + 0.4 * r,
        cy + 0.4 * r,
        colours::BERTH,
    );
    let (s, co) = b.heading_rad.sin_cos();
    let tip = (cx + 1.6 * r * s, cy - 1.6 * r * co);
    c.line(cx, cy, tip.0, tip.1, 2.0, colours::BERTH);
    let head = |sign: f64| {
        (
            tip.0 - 0.5 * r * s + 0.3 * r * sign * co,
            tip.1 + 0.5 * r * co + 0.3 * r * sign * s,
        )
    };
    c.fill_polygon(&[tip, head(1.0), head(-1.0)], colours::BERTH);
}

fn legend(c: &mut Canvas, x: f64, y: f64) {
    let cells = [
        ("unknown", colours::UNKNOWN),
        ("free", colours::FREE),
        ("occupied (lidar)", colours::LIDAR),
        ("occupied (proximity)", colours::PROXIMITY),
        ("unseen obstacle", colours::TRUTH_OCCUPIED),
        ("unseen low obstacle", colours::TRUTH_LOW),
    ];
    for (i, (label, col)) in cells.iter().enumerate() {
        let yy = y + 18.0 * i as f64;
        c.fill_rect(x, yy, x + 12.0, yy + 12.0, *col);
        c.stroke_rect(x, yy, x + 12.0, yy + 12.0, Rgb::BLACK);
        c.text(x + 18.0, yy + 3.0, label, 1, Rgb::BLACK);
    }
    let y2 = y + 18.0 * cells.len() as f64 + 8.0;
    c.line(x, y2 + 6.0, x + 12.0, y2 + 6.0, 2.0, colours::PATH);
    c.text(x + 18.0, y2 + 3.0, "travelled path", 1, Rgb::BLACK);
    c.dashed_line(
        (x, y2 + 24.0),
        (x + 12.0, y2 + 24.0),
        2.0,
        3.0,
        colours::PLAN,
    );
    c.text(x + 18.0, y2 + 21.0, "last planned path", 1, Rgb::BLACK);
    c.disc(x + 6.0, y2 + 42.0, 5.0, colours::VESSEL);
    c.text(x + 18.0, y2 + 39.0, "vessel, bow", 1, Rgb::BLACK);
    c.line(x, y2 + 60.0, x + 12.0, y2 + 60.0, 2.0, colours::BERTH);
    c.text(x + 18.0, y2 + 57.0, "berth, heading", 1, Rgb::BLACK);
}

/// Renders `pose.png`: x, y and ψ against their setpoints over time (thesis Fig. 6.2d-e).
#[must_use]
pub fn pose_figure(trace: &Trace) -> Canvas {
    let s = &trace.samples;
    let series = |label: &str,
                  colour: Rgb,
                  stroke: Stroke,
                  f: &dyn Fn(&super::trace::Sample) -> f64| Series {
        label: label.into(),
        color: colour,
        stroke,
        points: s.iter().map(|x| (x.t_s, f(x))).collect(),
    };
    let nan = f64::NAN;
    // Heading drawn unwrapped so a pass through ±180° does not draw a vertical jump (as thesis
    // Fig. 6.6b, "only for readability").
    let psi = unwrap_deg(s.iter().map(|x| x.eta.psi_rad.to_degrees()));
    // ψ_d is drawn on the same branch as ψ: ψ + wrap(ψ_d − ψ), so the gap is the true error.
    let psi_d: Vec<f64> = s
        .iter()
        .zip(&psi)
        .map(|(x, p)| {
            x.eta_d.map_or(nan, |e| {
                p + autopilot::frames::wrap_pi(e.psi_rad - x.eta.psi_rad).to_degrees()
            })
        })
        .collect();
    let panels = [
        Panel {
            title: "north position x and setpoint x_d".into(),
            y_label: "x [m]".into(),
            series: vec![
                series("x", PALETTE[0], Stroke::Solid, &|x| x.eta.x_m),
                series("x_d", PALETTE[1], Stroke::Dashed, &|x| {
                    x.eta_d.map_or(nan, |e| e.x_m)
                }),
            ],
        },
        Panel {
            title: "east position y and setpoint y_d".into(),
            y_label: "y [m]".into(),
            series: vec![
                series("y", PALETTE[0], Stroke::Solid, &|x| x.eta.y_m),
                series("y_d", PALETTE[1], Stroke::Dashed, &|x| {
                    x.eta_d.map_or(nan, |e| e.y_m)
                }),
            ],
        },
        Panel {
            title: "heading ψ and setpoint ψ_d".into(),
            y_label: "ψ [deg]".into(),
            series: vec![
                Series {
                    label: "ψ".into(),
                    color: PALETTE[0],
                    stroke: Stroke::Solid,
                    points: s.iter().map(|x| x.t_s).zip(psi).collect(),
                },
                Series {
                    label: "ψ_d".into(),
                    color: PALETTE[1],
                    stroke: Stroke::Dashed,
                    points: s.iter().map(|x| x.t_s).zip(psi_d).collect(),
                },
            ],
        },
    ];
    panels::render(&panels, "t [s]")
}

/// Renders `thrust.png`: thrust per thruster, desired against achieved τ, and the azimuths
/// (thesis Fig. 4.4).
#[must_use]
pub fn thrust_figure(trace: &Trace) -> Canvas {
    let s = &trace.samples;
    let pts = |f: &dyn Fn(&super::trace::Sample) -> f64| -> Vec<(f64, f64)> {
        s.iter().map(|x| (x.t_s, f(x))).collect()
    };
    let mk = |label: String, colour: Rgb, stroke: Stroke, points| Series {
        label,
        color: colour,
        stroke,
        points,
    };
    let thrusts = (0..3)
        .map(|i| {
            mk(
                format!("f{}", i + 1),
                PALETTE[i],
                Stroke::Solid,
                pts(&|x| x.command.thrust_n[i]),
            )
        })
        .collect();
    let angles = (0..3)
        .map(|i| {
            mk(
                format!("α{}", i + 1),
                PALETTE[i],
                Stroke::Solid,
                pts(&|x| autopilot::frames::wrap_pi(x.command.angle_body_rad[i]).to_degrees()),
            )
        })
        .collect();
    let taus = vec![
        mk(
            "X_d".into(),
            PALETTE[0],
            Stroke::Dashed,
            pts(&|x| x.tau_desired.x_n),
        ),
        mk(
            "X".into(),
            PALETTE[0],
            Stroke::Solid,
            pts(&|x| x.tau_achieved.x_n),
        ),
        mk(
            "Y_d".into(),
            PALETTE[1],
            Stroke::Dashed,
            pts(&|x| x.tau_desired.y_n),
        ),
        mk(
            "Y".into(),
            PALETTE[1],
            Stroke::Solid,
            pts(&|x| x.tau_achieved.y_n),
        ),
        mk(
            "N_d".into(),
            PALETTE[2],
            Stroke::Dashed,
            pts(&|x| x.tau_desired.n_nm),
        ),
        mk(
            "N".into(),
            PALETTE[2],
            Stroke::Solid,
            pts(&|x| x.tau_achieved.n_nm),
        ),
    ];
    let panels = [
        Panel {
            title: "thrust per thruster".into(),
            y_label: "f [N]".into(),
            series: thrusts,
        },
        Panel {
            title: "desired τ_d (dashed) and produced τ".into(),
            y_label: "X, Y [N], N [Nm]".into(),
            series: taus,
        },
        Panel {
            title: "azimuth per thruster".into(),
            y_label: "α [deg]".into(),
            series: angles,
        },
    ];
    panels::render(&panels, "t [s]")
}

/// Removes ±360° jumps between consecutive finite samples.
fn unwrap_deg(values: impl Iterator<Item = f64>) -> Vec<f64> {
    let mut out = Vec::new();
    let mut prev: Option<(f64, f64)> = None; // (raw, unwrapped)
    for v in values {
        if !v.is_finite() {
            out.push(v);
            continue;
        }
        let u = match prev {
            Some((raw, un)) => un + autopilot::frames::wrap_pi((v - raw).to_radians()).to_degrees(),
            None => v,
        };
        prev = Some((v, u));
        out.push(u);
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn unwrapping_removes_the_jump_through_180() {
        let u = unwrap_deg([170.0, 179.0, -179.0, -170.0].into_iter());
        // Continuous within 1e-9°: 170, 179, 181, 190.
        assert!((u[2] - 181.0).abs() < 1e-9 && (u[3] - 190.0).abs() < 1e-9);
    }
}
