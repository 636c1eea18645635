//! PNG maps with the thesis colours (appendix A.1): red = occupied for every sensor,
//! green = occupied below the lidar plane (ultrasonic only), blue = free water.
//!
//! A pixel is red when R > 250 and G, B < 128 (likewise green and blue). The thesis script
//! tests only the dominant channel (> 250), which would read white as red; we are stricter so
//! that any other colour (white, black, anti-aliased edges) is an error naming the pixel and
//! its RGB. Alpha is ignored. Pixel row 0 is the top of the picture = north.

use super::error::check_geometry;
use super::{GridGeometry, MapError, Terrain, TerrainGrid};
use std::io::Cursor;

/// Exact colours written by [`TerrainGrid::to_png_bytes`].
const RED: [u8; 3] = [255, 0, 0];
const GREEN: [u8; 3] = [0, 255, 0];
const BLUE: [u8; 3] = [0, 0, 255];

fn classify([r, g, b]: [u8; 3]) -> Option<Terrain> {
    const HI: u8 = 250;
    const LO: u8 = 128;
    match (r > HI, g > HI, b > HI) {
        (true, false, false) if g < LO && b < LO => Some(Terrain::Occupied),
        (false, true, false) if r < LO && b < LO => Some(Terrain::Low),
        (false, false, true) if r < LO && g < LO => Some(Terrain::Free),
        _ => None,
    }
}

impl TerrainGrid {
    /// Decodes a PNG map (see the module doc for the colours). Any bit depth and colour type
    /// is accepted; grey pixels are never one of the three colours.
    ///
    /// # Errors
    /// [`MapError::Png`] when the bytes are not a PNG, [`MapError::Colour`] naming the first
    /// pixel (row, column, RGB) of another colour, [`MapError::Size`], resolution / origin errors.
    pub fn from_png_bytes(
        bytes: &[u8],
        resolution_m: f64,
        origin_ned: [f64; 2],
    ) -> Result<Self, MapError> {
        let png_err = |e: png::DecodingError| MapError::Png(e.to_string());
        let mut decoder = png::Decoder::new(Cursor::new(bytes));
        decoder.set_transformations(png::Transformations::normalize_to_color8());
        let mut reader = decoder.read_info().map_err(png_err)?;
        let (width, height) = reader.info().size();
        let cols = usize::try_from(width).unwrap_or(usize::MAX);
        let rows = usize::try_from(height).unwrap_or(usize::MAX);
        check_geometry(rows, cols, resolution_m, origin_ned)?;
        let size = reader
            .output_buffer_size()
            .ok_or_else(|| MapError::Png("image too large".to_owned()))?;
        let mut buf = vec![0; size];
        let info = reader.next_frame(&mut buf).map_err(png_err)?;
        let channels = match info.color_type {
            png::ColorType::Grayscale => 1,
            png::ColorType::GrayscaleAlpha => 2,
            png::ColorType::Rgb => 3,
            png::ColorType::Rgba => 4,
            png::ColorType::Indexed => {
                return Err(MapError::Png("palette was not expanded".to_owned()))
            }
        };
        let mut cells = Vec::with_capacity(rows * cols);
        for row in 0..rows {
            let line = buf
                .get(row * info.line_size..(row + 1) * info.line_size)
                .ok_or_else(|| MapError::Png(format!("row {row} is missing")))?;
            for col in 0..cols {
                let px = line
                    .get(col * channels..(col + 1) * channels)
                    .ok_or_else(|| MapError::Png(format!("row {row} is short")))?;
                let rgb = if channels < 3 {
                    [px[0], px[0], px[0]]
                } else {
                    [px[0], px[1], px[2]]
                };
                let terrain = classify(rgb).ok_or(MapError::Colour {
                    row,
                    col,
                    r: rgb[0],
                    g: rgb[1],
                    b: rgb[2],
                })?;
                cells.push(terrain);
            }
        }
        Self::new(
            GridGeometry::new(rows, cols, resolution_m, origin_ned),
            cells,
        )
    }

    /// Encodes the grid as an 8-bit RGB PNG in the thesis colours (inverse of
    /// [`Self::from_png_bytes`]; resolution and origin are not stored in the image).
    ///
    /// # Errors
    /// [`MapError::Png`] if the encoder fails (it does not for valid grids) or the grid is
    /// wider or taller than 2³² − 1 pixels.
    pub fn to_png_bytes(&self) -> Result<Vec<u8>, MapError> {
        let g = self.geometry();
        let too_big = || MapError::Png("grid too large for PNG".to_owned());
        let width = u32::try_from(g.cols).map_err(|_| too_big())?;
        let height = u32::try_from(g.rows).map_err(|_| too_big())?;
        let mut data = Vec::with_capacity(self.cells().len() * 3);
        for t in self.cells() {
            data.extend_from_slice(match t {
                Terrain::Free => &BLUE,
                Terrain::Occupied => &RED,
                Terrain::Low => &GREEN,
            });
        }
        let enc_err = |e: png::EncodingError| MapError::Png(e.to_string());
        let mut out = Vec::new();
        {
            let mut encoder = png::Encoder::new(&mut out, width, height);
            encoder.set_color(png::ColorType::Rgb);
            encoder.set_depth(png::BitDepth::Eight);
            let mut writer = encoder.write_header().map_err(enc_err)?;
            writer.write_image_data(&data).map_err(enc_err)?;
            writer.finish().map_err(enc_err)?;
        }
        Ok(out)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::world::Cell;

    fn rgb_png(width: u32, height: u32, data: &[u8]) -> Vec<u8> {
        let mut out = Vec::new();
        let mut e = png::Encoder::new(&mut out, width, height);
        e.set_color(png::ColorType::Rgb);
        e.set_depth(png::BitDepth::Eight);
        let mut w = e.write_header().unwrap();
        w.write_image_data(data).unwrap();
        w.finish().unwrap();
        out
    }

    #[test]
    fn thesis_colours_map_to_terrain_and_round_trip() {
        // 2×2: red, green / blue, slightly-off red (paint-style 251,10,3).
        let data = [255, 0, 0, 0, 255, 0, 0, 0, 255, 251, 10, 3];
        let g = TerrainGrid::from_png_bytes(&rgb_png(2, 2, &data), 0.1, [0.0, 0.0]).unwrap();
        assert_eq!(g.get(Cell::new(0, 0)), Some(Terrain::Occupied));
        assert_eq!(g.get(Cell::new(0, 1)), Some(Terrain::Low));
        assert_eq!(g.get(Cell::new(1, 0)), Some(Terrain::Free));
        assert_eq!(g.get(Cell::new(1, 1)), Some(Terrain::Occupied));
        let again = TerrainGrid::from_png_bytes(&g.to_png_bytes().unwrap(), 0.1, [0.0, 0.0]);
        assert_eq!(again.unwrap(), g);
    }

    #[test]
    fn other_colour_names_pixel_and_rgb() {
        // White at row 1, column 2 of a 3×2 image.
        let mut data = [0u8, 0, 255].repeat(6);
        data[(3 + 2) * 3..(3 + 2) * 3 + 3].copy_from_slice(&[255, 255, 255]);
        let e = TerrainGrid::from_png_bytes(&rgb_png(3, 2, &data), 0.1, [0.0, 0.0]).unwrap_err();
        let s = e.to_string();
        assert!(
            matches!(
                e,
                MapError::Colour {
                    row: 1,
                    col: 2,
                    r: 255,
                    g: 255,
                    b: 255
                }
            ),
            "{s}"
        );
        assert!(
            s.contains("row 1, column 2") && s.contains("(255, 255, 255)"),
            "{s}"
        );
    }

    #[test]
    fn garbage_is_a_png_error() {
        let e = TerrainGrid::from_png_bytes(b"not a png", 0.1, [0.0, 0.0]).unwrap_err();
        assert!(matches!(e, MapError::Png(_)), "{e}");
    }
}
