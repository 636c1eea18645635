//! An RGB raster with the few drawing primitives the report figures need: pixels, rectangles,
//! thick lines, filled polygons, discs and text, encoded as PNG.
//!
//! Pixel coordinates are `f64` with (0, 0) at the top-left corner and y growing downwards;
//! anything outside the raster is clipped, never an error.

use super::font;
use std::io::Write;

/// An sRGB colour.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub struct Rgb(pub u8, pub u8, pub u8);

impl Rgb {
    /// White.
    pub const WHITE: Rgb = Rgb(255, 255, 255);
    /// Black.
    pub const BLACK: Rgb = Rgb(0, 0, 0);
    /// Mid grey, for grid lines.
    pub const GREY: Rgb = Rgb(200, 200, 200);

    /// Linear blend: `t = 0` gives `self`, `t = 1` gives `other` (t is clamped to [0, 1]).
    #[must_use]
    pub fn mix(self, other: Rgb, t: f64) -> Rgb {
        let t = if t.is_finite() {
            t.clamp(0.0, 1.0)
        } else {
            0.0
        };
        let m = |a: u8, b: u8| (f64::from(a) + (f64::from(b) - f64::from(a)) * t).round() as u8;
        Rgb(m(self.0, other.0), m(self.1, other.1), m(self.2, other.2))
    }
}

/// Errors from writing a canvas as PNG.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum PngError {
    /// The PNG encoder refused the image.
    #[error("PNG encoding failed: {0}")]
    Encode(#[from] png::EncodingError),
    /// Writing the file failed.
    #[error("cannot write {path}: {source}")]
    Io {
        /// The file.
        path: String,
        /// The cause.
        source: std::io::Error,
    },
}

/// A width × height RGB raster.
#[derive(Debug, Clone, PartialEq)]
pub struct Canvas {
    width: usize,
    height: usize,
    pixels: Vec<Rgb>,
}

impl Canvas {
    /// A canvas filled with `background`. Zero sizes are raised to 1 pixel.
    #[must_use]
    pub fn new(width: usize, height: usize, background: Rgb) -> Self {
        let (width, height) = (width.max(1), height.max(1));
        Self {
            width,
            height,
            pixels: vec![background; width * height],
        }
    }

    /// Width [px].
    #[must_use]
    pub fn width(&self) -> usize {
        self.width
    }

    /// Height [px].
    #[must_use]
    pub fn height(&self) -> usize {
        self.height
    }

    /// The colour at (x, y), `None` outside the raster.
    #[must_use]
    pub fn get(&self, x: usize, y: usize) -> Option<Rgb> {
        (x < self.width && y < self.height).then(|| self.pixels[y * self.width + x])
    }

    /// Sets one pixel; outside the raster nothing happens.
    pub fn set(&mut self, x: i64, y: i64, c: Rgb) {
        if x >= 0 && y >= 0 && (x as usize) < self.width && (y as usize) < self.height {
            let i = y as usize * self.width + x as usize;
            self.pixels[i] = c;
        }
    }

    /// Fills the axis-aligned rectangle [x0, x1) × [y0, y1) (pixel edges, rounded).
    pub fn fill_rect(&mut self, x0: f64, y0: f64, x1: f64, y1: f64, c: Rgb) {
        let (xa, xb) = order(x0.round(), x1.round());
        let (ya, yb) = order(y0.round(), y1.round());
        let xa = clamp_to(xa, self.width);
        let xb = clamp_to(xb, self.width);
        let ya = clamp_to(ya, self.height);
        let yb = clamp_to(yb, self.height);
        for y in ya..yb {
            let row = &mut self.pixels[y * self.width..(y + 1) * self.width];
            for p in &mut row[xa..xb] {
                *p = c;
            }
        }
    }

    /// Outline of a rectangle, 1 px wide, through the given pixel centres.
    pub fn stroke_rect(&mut self, x0: f64, y0: f64, x1: f64, y1: f64, c: Rgb) {
        self.line(x0, y0, x1, y0, 1.0, c);
        self.line(x1, y0, x1, y1, 1.0, c);
        self.line(x1, y1, x0, y1, 1.0, c);
        self.line(x0, y1, x0, y0, 1.0, c);
    }

    /// A straight line of the given width [px] between two points (pixel centres).
    /// Drawn as discs stamped every half pixel, so thick lines have round ends and joints.
    pub fn line(&mut self, x0: f64, y0: f64, x1: f64, y1: f64, width_px: f64, c: Rgb) {
        if ![x0, y0, x1, y1, width_px].iter().all(|v| v.is_finite()) {
            return;
        }
        let len = (x1 - x0).hypot(y1 - y0);
        // A line far off the canvas would stamp forever: clip to a generous box first.
        let lim = 4.0 * (self.width + self.height) as f64;
        if len > 4.0 * lim {
            return;
        }
        let steps = (len * 2.0).ceil().max(1.0) as usize;
        let r = (width_px * 0.5).max(0.5);
        for k in 0..=steps {
            let t = k as f64 / steps as f64;
            let (x, y) = (x0 + (x1 - x0) * t, y0 + (y1 - y0) * t);
            if width_px <= 1.0 {
                self.set(x.round() as i64, y.round() as i64, c);
            } else {
                self.disc(x, y, r, c);
            }
        }
    }

    /// A dashed line: `dash_px` drawn, `dash_px` skipped.
    pub fn dashed_line(
        &mut self,
        a: (f64, f64),
        b: (f64, f64),
        width_px: f64,
        dash_px: f64,
        c: Rgb,
    ) {
        self.dashed_segment(a, b, width_px, dash_px, 0.0, c);
    }

    /// One segment of a dashed polyline that starts `phase_px` into the dash pattern; returns
    /// the phase at its end so consecutive short segments keep one pattern.
    pub fn dashed_segment(
        &mut self,
        a: (f64, f64),
        b: (f64, f64),
        width_px: f64,
        dash_px: f64,
        phase_px: f64,
        c: Rgb,
    ) -> f64 {
        let len = (b.0 - a.0).hypot(b.1 - a.1);
        if !len.is_finite() || len <= 0.0 || !dash_px.is_finite() || dash_px <= 0.0 {
            return phase_px;
        }
        let period = 2.0 * dash_px;
        let p = |t: f64| (a.0 + (b.0 - a.0) * t / len, a.1 + (b.1 - a.1) * t / len);
        // s runs along the segment; the pattern position is (phase + s) mod period.
        let mut s = 0.0;
        while s < len {
            let pos = (phase_px + s).rem_euclid(period);
            if pos < dash_px {
                let e = (s + dash_px - pos).min(len);
                let (p0, p1) = (p(s), p(e));
                self.line(p0.0, p0.1, p1.0, p1.1, width_px, c);
                s = e;
            } else {
                s += period - pos;
            }
        }
        (phase_px + len).rem_euclid(period)
    }

    /// A filled disc of radius `r` [px] centred at (cx, cy).
    pub fn disc(&mut self, cx: f64, cy: f64, r: f64, c: Rgb) {
        if !(cx.is_finite() && cy.is_finite() && r.is_finite()) {
            return;
        }
        let (y0, y1) = ((cy - r).floor() as i64, (cy + r).ceil() as i64);
        let (x0, x1) = ((cx - r).floor() as i64, (cx + r).ceil() as i64);
        for y in y0.max(0)..=y1.min(self.height as i64) {
            for x in x0.max(0)..=x1.min(self.width as i64) {
                let (dx, dy) = (x as f64 - cx, y as f64 - cy);
                if dx * dx + dy * dy <= r * r {
                    self.set(x, y, c);
                }
            }
        }
    }

    /// Fills a polygon (even-odd rule) by scanlines through pixel centres.
    pub fn fill_polygon(&mut self, vertices: &[(f64, f64)], c: Rgb) {
        if vertices.len() < 3
            || vertices
                .iter()
                .any(|(x, y)| !x.is_finite() || !y.is_finite())
        {
            return;
        }
        let ymin = vertices.iter().map(|v| v.1).fold(f64::INFINITY, f64::min);
        let ymax = vertices
            .iter()
            .map(|v| v.1)
            .fold(f64::NEG_INFINITY, f64::max);
        let ya = clamp_to(ymin.floor(), self.height);
        let yb = clamp_to(ymax.ceil() + 1.0, self.height);
        let mut xs = Vec::new();
        for y in ya..yb {
            let yc = y as f64;
            xs.clear();
            for i in 0..vertices.len() {
                let (a, b) = (vertices[i], vertices[(i + 1) % vertices.len()]);
                // Half-open rule on y so shared vertices count once.
                if (a.1 <= yc && b.1 > yc) || (b.1 <= yc && a.1 > yc) {
                    xs.push(a.0 + (yc - a.1) * (b.0 - a.0) / (b.1 - a.1));
                }
            }
            xs.sort_by(f64::total_cmp);
            for pair in xs.chunks_exact(2) {
                let xa = clamp_to(pair[0].round(), self.width);
                let xb = clamp_to(pair[1].round() + 1.0, self.width);
                for x in xa..xb {
                    self.pixels[y * self.width + x] = c;
                }
            }
        }
    }

    /// Outline of a closed polygon.
    pub fn stroke_polygon(&mut self, vertices: &[(f64, f64)], width_px: f64, c: Rgb) {
        for i in 0..vertices.len() {
            let (a, b) = (vertices[i], vertices[(i + 1) % vertices.len()]);
            self.line(a.0, a.1, b.0, b.1, width_px, c);
        }
    }

    /// Draws `text` with its top-left corner at (x, y), glyphs scaled by `scale` (1 = 5×7 px).
    pub fn text(&mut self, x: f64, y: f64, text: &str, scale: usize, c: Rgb) {
        let scale = scale.max(1);
        let mut cx = x.round() as i64;
        let cy = y.round() as i64;
        for ch in text.chars() {
            let g = font::glyph(ch);
            for (row, bits) in g.iter().enumerate() {
                for col in 0..font::GLYPH_WIDTH {
                    if bits & (1 << (font::GLYPH_WIDTH - 1 - col)) != 0 {
                        for dy in 0..scale {
                            for dx in 0..scale {
                                self.set(
                                    cx + (col * scale + dx) as i64,
                                    cy + (row * scale + dy) as i64,
                                    c,
                                );
                            }
                        }
                    }
                }
            }
            cx += (font::ADVANCE * scale) as i64;
        }
    }

    /// Width of `text` in pixels at `scale`.
    #[must_use]
    pub fn text_width(text: &str, scale: usize) -> f64 {
        let n = text.chars().count();
        if n == 0 {
            return 0.0;
        }
        (n * font::ADVANCE * scale.max(1) - scale.max(1)) as f64
    }

    /// Draws `text` rotated 90° counter-clockwise (reading bottom to top), its bottom-left at (x, y).
    pub fn text_vertical(&mut self, x: f64, y: f64, text: &str, scale: usize, c: Rgb) {
        let scale = scale.max(1);
        let x0 = x.round() as i64;
        let mut cy = y.round() as i64;
        for ch in text.chars() {
            let g = font::glyph(ch);
            for (row, bits) in g.iter().enumerate() {
                for col in 0..font::GLYPH_WIDTH {
                    if bits & (1 << (font::GLYPH_WIDTH - 1 - col)) != 0 {
                        for dy in 0..scale {
                            for dx in 0..scale {
                                // (col, row) → (row, -col): rotate counter-clockwise.
                                self.set(
                                    x0 + (row * scale + dx) as i64,
                                    cy - (col * scale + dy) as i64,
                                    c,
                                );
                            }
                        }
                    }
                }
            }
            cy -= (font::ADVANCE * scale) as i64;
        }
    }

    /// Encodes the canvas as an 8-bit RGB PNG.
    ///
    /// # Errors
    /// [`PngError::Encode`] if the encoder fails (it does not for a valid canvas).
    pub fn encode_png(&self) -> Result<Vec<u8>, PngError> {
        let mut out = Vec::new();
        {
            let mut enc = png::Encoder::new(&mut out, self.width as u32, self.height as u32);
            enc.set_color(png::ColorType::Rgb);
            enc.set_depth(png::BitDepth::Eight);
            let mut w = enc.write_header()?;
            let data: Vec<u8> = self.pixels.iter().flat_map(|p| [p.0, p.1, p.2]).collect();
            w.write_image_data(&data)?;
            w.finish()?;
        }
        Ok(out)
    }

    /// Writes the canvas as PNG to `path`.
    ///
    /// # Errors
    /// [`PngError`] when encoding or writing fails.
    pub fn save_png(&self, path: &std::path::Path) -> Result<(), PngError> {
        let bytes = self.encode_png()?;
        let io = |source| PngError::Io {
            path: path.display().to_string(),
            source,
        };
        let mut f = std::fs::File::create(path).map_err(io)?;
        f.write_all(&bytes).map_err(io)?;
        Ok(())
    }
}

fn order(a: f64, b: f64) -> (f64, f64) {
    if a <= b {
        (a, b)
    } else {
        (b, a)
    }
}

/// Clamps a pixel edge to [0, n] (NaN goes to 0).
fn clamp_to(v: f64, n: usize) -> usize {
    if v.is_nan() || v <= 0.0 {
        0
    } else if v >= n as f64 {
        n
    } else {
        v as usize
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn polygon_fill_covers_inside_only() {
        let mut c = Canvas::new(20, 20, Rgb::WHITE);
        c.fill_polygon(
            &[(5.0, 5.0), (15.0, 5.0), (15.0, 15.0), (5.0, 15.0)],
            Rgb::BLACK,
        );
        assert_eq!(c.get(10, 10), Some(Rgb::BLACK));
        assert_eq!(c.get(2, 10), Some(Rgb::WHITE));
        assert_eq!(c.get(10, 18), Some(Rgb::WHITE));
        // A triangle: a point right of the hypotenuse stays white.
        let mut t = Canvas::new(20, 20, Rgb::WHITE);
        t.fill_polygon(&[(0.0, 0.0), (19.0, 19.0), (0.0, 19.0)], Rgb::BLACK);
        assert_eq!(t.get(2, 15), Some(Rgb::BLACK));
        assert_eq!(t.get(15, 2), Some(Rgb::WHITE));
    }

    #[test]
    fn lines_and_text_clip_without_panicking() {
        let mut c = Canvas::new(10, 10, Rgb::WHITE);
        c.line(-100.0, -100.0, 100.0, 100.0, 3.0, Rgb::BLACK);
        c.line(f64::NAN, 0.0, 1.0, 1.0, 1.0, Rgb::BLACK);
        c.text(-3.0, 8.0, "HELLO 123", 2, Rgb::BLACK);
        c.text_vertical(2.0, 2.0, "AB", 1, Rgb::BLACK);
        c.fill_rect(-5.0, -5.0, 1e9, 3.0, Rgb::GREY);
        assert_eq!(
            c.get(5, 5),
            Some(Rgb::BLACK),
            "diagonal passes through (5, 5)"
        );
        assert_eq!(c.get(9, 0), Some(Rgb::GREY));
        assert_eq!(c.get(10, 0), None);
    }

    #[test]
    fn png_round_trips_pixels() {
        let mut c = Canvas::new(7, 3, Rgb(1, 2, 3));
        c.set(6, 2, Rgb(200, 100, 50));
        let bytes = c.encode_png().unwrap();
        let dec = png::Decoder::new(std::io::Cursor::new(bytes));
        let mut r = dec.read_info().unwrap();
        let mut buf = vec![0; r.output_buffer_size().unwrap()];
        let info = r.next_frame(&mut buf).unwrap();
        assert_eq!((info.width, info.height), (7, 3));
        assert_eq!(&buf[0..3], &[1, 2, 3]);
        let last = (2 * 7 + 6) * 3;
        assert_eq!(&buf[last..last + 3], &[200, 100, 50]);
    }
}
