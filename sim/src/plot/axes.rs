//! Data axes on a canvas: a rectangle of pixels mapped linearly onto a data range, with a
//! frame, "nice" ticks (1, 2, 5 × 10ᵏ), grid lines, labels, series and a legend.

use super::canvas::{Canvas, Rgb};
use super::font;

/// A rectangle in pixel coordinates (left < right, top < bottom).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PixelRect {
    /// Left edge [px].
    pub left: f64,
    /// Top edge [px].
    pub top: f64,
    /// Right edge [px].
    pub right: f64,
    /// Bottom edge [px].
    pub bottom: f64,
}

/// How a series is stroked.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Stroke {
    /// Continuous.
    Solid,
    /// Dashed (setpoints and references, as in the thesis figures).
    Dashed,
}

/// A linear map from a data range onto a pixel rectangle; data y grows upwards.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Axes {
    /// Where the plot area is on the canvas.
    pub rect: PixelRect,
    /// Data range shown horizontally (min, max).
    pub x_range: (f64, f64),
    /// Data range shown vertically (min, max).
    pub y_range: (f64, f64),
    /// Draw dashed grid lines at the ticks (on by default; maps turn it off).
    pub grid: bool,
}

impl Axes {
    /// Axes over the given ranges; empty or non-finite ranges are widened so the map is defined.
    #[must_use]
    pub fn new(rect: PixelRect, x_range: (f64, f64), y_range: (f64, f64)) -> Self {
        Self {
            rect,
            x_range: sane_range(x_range),
            y_range: sane_range(y_range),
            grid: true,
        }
    }

    /// Axes whose data ranges are grown (around their centres) so one data unit is as long
    /// horizontally as vertically: what a map needs.
    #[must_use]
    pub fn equal_aspect(rect: PixelRect, x_range: (f64, f64), y_range: (f64, f64)) -> Self {
        let (x, y) = (sane_range(x_range), sane_range(y_range));
        let (w, h) = (rect.right - rect.left, rect.bottom - rect.top);
        let sx = (x.1 - x.0) / w;
        let sy = (y.1 - y.0) / h;
        let s = sx.max(sy);
        let grow = |r: (f64, f64), px: f64| {
            let c = 0.5 * (r.0 + r.1);
            (c - 0.5 * s * px, c + 0.5 * s * px)
        };
        Self::new(rect, grow(x, w), grow(y, h))
    }

    /// Pixel position of a data point.
    #[must_use]
    pub fn to_px(&self, x: f64, y: f64) -> (f64, f64) {
        let r = self.rect;
        let tx = (x - self.x_range.0) / (self.x_range.1 - self.x_range.0);
        let ty = (y - self.y_range.0) / (self.y_range.1 - self.y_range.0);
        (
            r.left + tx * (r.right - r.left),
            r.bottom - ty * (r.bottom - r.top),
        )
    }

    /// Data point at a pixel position (the inverse of [`Axes::to_px`]).
    #[must_use]
    pub fn from_px(&self, px: f64, py: f64) -> (f64, f64) {
        let r = self.rect;
        let tx = (px - r.left) / (r.right - r.left);
        let ty = (r.bottom - py) / (r.bottom - r.top);
        (
            self.x_range.0 + tx * (self.x_range.1 - self.x_range.0),
            self.y_range.0 + ty * (self.y_range.1 - self.y_range.0),
        )
    }

    /// Pixels per data unit horizontally.
    #[must_use]
    pub fn px_per_x(&self) -> f64 {
        (self.rect.right - self.rect.left) / (self.x_range.1 - self.x_range.0)
    }

    /// Draws grid, frame, ticks with numbers, and the axis labels and title.
    pub fn draw_frame(&self, c: &mut Canvas, x_label: &str, y_label: &str, title: &str) {
        let r = self.rect;
        let xt = nice_ticks(self.x_range.0, self.x_range.1, 8);
        let yt = nice_ticks(self.y_range.0, self.y_range.1, 6);
        let step = |t: &[f64]| if t.len() > 1 { t[1] - t[0] } else { 1.0 };
        let (sx, sy) = (step(&xt), step(&yt));
        for &v in &xt {
            let (px, _) = self.to_px(v, 0.0);
            if self.grid {
                c.dashed_line((px, r.top), (px, r.bottom), 1.0, 2.0, Rgb::GREY);
            }
            c.line(px, r.bottom, px, r.bottom + 4.0, 1.0, Rgb::BLACK);
            let s = format_tick(v, sx);
            let w = Canvas::text_width(&s, 1);
            c.text(px - w / 2.0, r.bottom + 7.0, &s, 1, Rgb::BLACK);
        }
        let mut widest: f64 = 0.0;
        for &v in &yt {
            let (_, py) = self.to_px(0.0, v);
            if self.grid {
                c.dashed_line((r.left, py), (r.right, py), 1.0, 2.0, Rgb::GREY);
            }
            c.line(r.left - 4.0, py, r.left, py, 1.0, Rgb::BLACK);
            let s = format_tick(v, sy);
            let w = Canvas::text_width(&s, 1);
            widest = widest.max(w);
            c.text(r.left - 7.0 - w, py - 3.0, &s, 1, Rgb::BLACK);
        }
        c.stroke_rect(r.left, r.top, r.right, r.bottom, Rgb::BLACK);
        let w = Canvas::text_width(x_label, 1);
        c.text(
            0.5 * (r.left + r.right) - w / 2.0,
            r.bottom + 20.0,
            x_label,
            1,
            Rgb::BLACK,
        );
        let h = Canvas::text_width(y_label, 1);
        c.text_vertical(
            (r.left - 7.0 - widest - 14.0).max(0.0),
            0.5 * (r.top + r.bottom) + h / 2.0,
            y_label,
            1,
            Rgb::BLACK,
        );
        let tw = Canvas::text_width(title, 2);
        c.text(
            0.5 * (r.left + r.right) - tw / 2.0,
            r.top - 20.0,
            title,
            2,
            Rgb::BLACK,
        );
    }

    /// Draws a polyline through data points, clipped to the plot area. Non-finite points
    /// break the line.
    pub fn polyline(
        &self,
        c: &mut Canvas,
        pts: &[(f64, f64)],
        width_px: f64,
        color: Rgb,
        stroke: Stroke,
    ) {
        let mut prev: Option<(f64, f64)> = None;
        let mut phase = 0.0;
        for &(x, y) in pts {
            if !(x.is_finite() && y.is_finite()) {
                prev = None;
                continue;
            }
            let p = self.to_px(x, y);
            if let Some(q) = prev {
                if let Some((a, b)) = self.clip(q, p) {
                    match stroke {
                        Stroke::Solid => c.line(a.0, a.1, b.0, b.1, width_px, color),
                        Stroke::Dashed => {
                            phase = c.dashed_segment(a, b, width_px, 5.0, phase, color);
                        }
                    }
                }
            }
            prev = Some(p);
        }
    }

    /// Liang–Barsky clipping of a pixel segment to the plot rectangle.
    fn clip(&self, a: (f64, f64), b: (f64, f64)) -> Option<((f64, f64), (f64, f64))> {
        let r = self.rect;
        let (dx, dy) = (b.0 - a.0, b.1 - a.1);
        let mut t0: f64 = 0.0;
        let mut t1: f64 = 1.0;
        for (p, q) in [
            (-dx, a.0 - r.left),
            (dx, r.right - a.0),
            (-dy, a.1 - r.top),
            (dy, r.bottom - a.1),
        ] {
            if p == 0.0 {
                if q < 0.0 {
                    return None;
                }
            } else {
                let t = q / p;
                if p < 0.0 {
                    t0 = t0.max(t);
                } else {
                    t1 = t1.min(t);
                }
            }
        }
        (t0 <= t1).then_some({
            (
                (a.0 + t0 * dx, a.1 + t0 * dy),
                (a.0 + t1 * dx, a.1 + t1 * dy),
            )
        })
    }

    /// A boxed legend in the plot area's top-right corner.
    pub fn legend(&self, c: &mut Canvas, entries: &[(&str, Rgb, Stroke)]) {
        if entries.is_empty() {
            return;
        }
        let r = self.rect;
        let wmax = entries
            .iter()
            .map(|e| Canvas::text_width(e.0, 1))
            .fold(0.0, f64::max);
        let line_h = (font::GLYPH_HEIGHT + 5) as f64;
        let (w, h) = (wmax + 34.0, line_h * entries.len() as f64 + 6.0);
        let (x0, y0) = (r.right - w - 6.0, r.top + 6.0);
        c.fill_rect(x0, y0, x0 + w, y0 + h, Rgb::WHITE);
        c.stroke_rect(x0, y0, x0 + w, y0 + h, Rgb::BLACK);
        for (i, (label, color, stroke)) in entries.iter().enumerate() {
            let y = y0 + 4.0 + line_h * i as f64;
            let (a, b) = ((x0 + 4.0, y + 3.0), (x0 + 24.0, y + 3.0));
            match stroke {
                Stroke::Solid => c.line(a.0, a.1, b.0, b.1, 2.0, *color),
                Stroke::Dashed => c.dashed_line(a, b, 2.0, 3.0, *color),
            }
            c.text(x0 + 29.0, y, label, 1, Rgb::BLACK);
        }
    }
}

fn sane_range(r: (f64, f64)) -> (f64, f64) {
    let (mut a, mut b) = r;
    if !a.is_finite() || !b.is_finite() {
        return (0.0, 1.0);
    }
    if a > b {
        std::mem::swap(&mut a, &mut b);
    }
    if b - a < 1e-9 {
        let pad = (a.abs() * 0.1).max(0.5);
        (a - pad, b + pad)
    } else {
        (a, b)
    }
}

/// Tick values inside [min, max] at a step of 1, 2 or 5 × 10ᵏ giving about `target` ticks.
#[must_use]
pub fn nice_ticks(min: f64, max: f64, target: usize) -> Vec<f64> {
    let (min, max) = sane_range((min, max));
    let raw = (max - min) / target.max(1) as f64;
    let mag = 10f64.powf(raw.log10().floor());
    let step = [1.0, 2.0, 5.0, 10.0]
        .iter()
        .map(|m| m * mag)
        .find(|s| *s >= raw)
        .unwrap_or(10.0 * mag);
    let first = (min / step).ceil() as i64;
    let last = (max / step).floor() as i64;
    (first..=last).map(|k| k as f64 * step).collect()
}

/// Formats a tick value with as many decimals as its step needs.
#[must_use]
pub fn format_tick(v: f64, step: f64) -> String {
    let decimals = if step >= 1.0 || step <= 0.0 || !step.is_finite() {
        0
    } else {
        (-step.log10().floor()) as usize
    };
    let v = if v.abs() < step * 1e-6 { 0.0 } else { v };
    format!("{v:.decimals$}")
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn ticks_are_round_and_inside() {
        assert_eq!(
            nice_ticks(0.0, 10.0, 5),
            vec![0.0, 2.0, 4.0, 6.0, 8.0, 10.0]
        );
        let t = nice_ticks(-0.37, 1.2, 6);
        // Range 1.57 / 6 = 0.26 rounds up to a step of 0.5.
        assert_eq!(t, vec![0.0, 0.5, 1.0]);
        assert!(t.iter().all(|v| (-0.37..=1.2).contains(v)));
        assert_eq!(format_tick(0.30000000000000004, 0.1), "0.3");
        assert_eq!(format_tick(-1e-17, 0.5), "0.0");
        assert_eq!(format_tick(25.0, 5.0), "25");
    }

    #[test]
    fn mapping_puts_max_y_at_the_top_and_equal_aspect_is_square() {
        let rect = PixelRect {
            left: 10.0,
            top: 0.0,
            right: 110.0,
            bottom: 50.0,
        };
        let a = Axes::new(rect, (0.0, 1.0), (0.0, 1.0));
        assert_eq!(a.to_px(0.0, 1.0), (10.0, 0.0));
        assert_eq!(a.to_px(1.0, 0.0), (110.0, 50.0));
        let (x, y) = a.from_px(60.0, 25.0);
        assert!((x - 0.5).abs() < 1e-12 && (y - 0.5).abs() < 1e-12);
        let e = Axes::equal_aspect(rect, (0.0, 1.0), (0.0, 1.0));
        let (x0, y0) = e.to_px(0.0, 0.0);
        let (x1, y1) = e.to_px(1.0, 1.0);
        // One data unit spans the same pixel count both ways (within 1e-9 px).
        assert!(((x1 - x0) - (y0 - y1)).abs() < 1e-9);
    }

    #[test]
    fn clipped_polyline_stays_in_the_plot_area() {
        let rect = PixelRect {
            left: 10.0,
            top: 10.0,
            right: 30.0,
            bottom: 30.0,
        };
        let a = Axes::new(rect, (0.0, 1.0), (0.0, 1.0));
        let mut c = Canvas::new(40, 40, Rgb::WHITE);
        a.polyline(
            &mut c,
            &[(-5.0, 0.5), (5.0, 0.5)],
            1.0,
            Rgb::BLACK,
            Stroke::Solid,
        );
        assert_eq!(c.get(20, 20), Some(Rgb::BLACK));
        assert_eq!(c.get(5, 20), Some(Rgb::WHITE), "clipped left of the frame");
        assert_eq!(
            c.get(35, 20),
            Some(Rgb::WHITE),
            "clipped right of the frame"
        );
    }
}
