//! Stacked time-series panels sharing one time axis: the layout of pose.png (η against η_d,
//! thesis Fig. 6.2d-e) and thrust.png (forces and angles, Fig. 4.4).

use super::axes::{Axes, PixelRect, Stroke};
use super::canvas::{Canvas, Rgb};

/// One curve: label, colour, stroke and (t, value) samples.
#[derive(Debug, Clone, PartialEq)]
pub struct Series {
    /// Legend text.
    pub label: String,
    /// Line colour.
    pub color: Rgb,
    /// Solid for measured values, dashed for setpoints.
    pub stroke: Stroke,
    /// Samples (x, y); non-finite samples break the line.
    pub points: Vec<(f64, f64)>,
}

/// One panel: a title, its y-axis label and its curves.
#[derive(Debug, Clone, PartialEq)]
pub struct Panel {
    /// Title above the panel.
    pub title: String,
    /// y-axis label (with its unit).
    pub y_label: String,
    /// Curves.
    pub series: Vec<Series>,
}

/// Colours that stay apart on white: blue, red, green, orange, purple, teal.
pub const PALETTE: [Rgb; 6] = [
    Rgb(31, 90, 200),
    Rgb(215, 40, 40),
    Rgb(30, 150, 60),
    Rgb(240, 140, 0),
    Rgb(140, 60, 170),
    Rgb(0, 150, 150),
];

const WIDTH: usize = 900;
const PANEL_H: f64 = 230.0;
const MARGIN_LEFT: f64 = 80.0;
const MARGIN_RIGHT: f64 = 20.0;
const MARGIN_TOP: f64 = 40.0;
const GAP: f64 = 75.0;

/// Renders the panels one above the other, all over the same x range (the union of the data).
#[must_use]
pub fn render(panels: &[Panel], x_label: &str) -> Canvas {
    let n = panels.len().max(1);
    let height = MARGIN_TOP + n as f64 * PANEL_H + (n as f64 - 1.0) * GAP + 45.0;
    let mut c = Canvas::new(WIDTH, height as usize, Rgb::WHITE);
    let finite = |p: &&(f64, f64)| p.0.is_finite() && p.1.is_finite();
    let xs: Vec<f64> = panels
        .iter()
        .flat_map(|p| p.series.iter())
        .flat_map(|s| s.points.iter().filter(finite).map(|p| p.0))
        .collect();
    let x_range = min_max(&xs);
    for (i, panel) in panels.iter().enumerate() {
        let top = MARGIN_TOP + i as f64 * (PANEL_H + GAP);
        let rect = PixelRect {
            left: MARGIN_LEFT,
            top,
            right: WIDTH as f64 - MARGIN_RIGHT,
            bottom: top + PANEL_H,
        };
        let ys: Vec<f64> = panel
            .series
            .iter()
            .flat_map(|s| s.points.iter().filter(finite).map(|p| p.1))
            .collect();
        let (lo, hi) = min_max(&ys);
        // A flat curve still gets a readable range (±0.5 units or ±10 %).
        let pad = if hi - lo < 1e-6 {
            (0.1 * lo.abs()).max(0.5)
        } else {
            0.08 * (hi - lo)
        };
        let axes = Axes::new(rect, x_range, (lo - pad, hi + pad));
        axes.draw_frame(&mut c, x_label, &panel.y_label, &panel.title);
        for s in &panel.series {
            axes.polyline(&mut c, &s.points, 2.0, s.color, s.stroke);
        }
        let entries: Vec<(&str, Rgb, Stroke)> = panel
            .series
            .iter()
            .map(|s| (s.label.as_str(), s.color, s.stroke))
            .collect();
        axes.legend(&mut c, &entries);
    }
    c
}

fn min_max(v: &[f64]) -> (f64, f64) {
    let lo = v.iter().copied().fold(f64::INFINITY, f64::min);
    let hi = v.iter().copied().fold(f64::NEG_INFINITY, f64::max);
    if lo.is_finite() && hi.is_finite() {
        (lo, hi)
    } else {
        (0.0, 1.0)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_rising_line_reaches_the_top_right_of_its_panel() {
        let p = Panel {
            title: "t".into(),
            y_label: "y".into(),
            series: vec![Series {
                label: "ramp".into(),
                color: PALETTE[1],
                stroke: Stroke::Solid,
                points: (0..=100).map(|k| (f64::from(k), f64::from(k))).collect(),
            }],
        };
        let c = render(&[p], "t [s]");
        // The ramp starts near the bottom-left of the plot area and ends near its top-right:
        // count red pixels in the left-bottom and right-top quarters.
        let red = |x0: usize, x1: usize, y0: usize, y1: usize| {
            (x0..x1)
                .flat_map(|x| (y0..y1).map(move |y| (x, y)))
                .filter(|&(x, y)| c.get(x, y) == Some(PALETTE[1]))
                .count()
        };
        let (l, r) = (MARGIN_LEFT as usize, WIDTH - MARGIN_RIGHT as usize);
        let (t, b) = (MARGIN_TOP as usize, (MARGIN_TOP + PANEL_H) as usize);
        let mx = (l + r) / 2;
        let my = (t + b) / 2;
        assert!(red(l, mx, my, b) > 100, "ramp in the lower-left quarter");
        assert!(red(mx, r, t, my) > 100, "ramp in the upper-right quarter");
        assert!(
            red(l, mx, t, my) < 10,
            "nothing in the upper-left quarter (legend aside)"
        );
    }
}
