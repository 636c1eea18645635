//! The map file formats and the one in-memory entry point every loader goes through
//! ([`TerrainGrid::from_bytes`]): [`TerrainGrid::load`] reads a file and calls it, the fuzz
//! targets and network code call it on bytes they already hold.

use super::{MapError, TerrainGrid};
use std::path::Path;

/// A map file format.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum MapFormat {
    /// PNG in the thesis colours (`.png`, see [`TerrainGrid::from_png_bytes`]).
    Png,
    /// Moving AI benchmark grid (`.map`, see [`TerrainGrid::from_movingai_str`]).
    MovingAi,
    /// The plain text format (`.txt`, see [`TerrainGrid::from_text`]).
    Text,
}

impl MapFormat {
    /// Every format.
    pub const ALL: [MapFormat; 3] = [MapFormat::Png, MapFormat::MovingAi, MapFormat::Text];

    /// The format of a file extension (`png`, `map`, `txt`, any case, without the dot).
    #[must_use]
    pub fn from_extension(ext: &str) -> Option<Self> {
        match ext.to_ascii_lowercase().as_str() {
            "png" => Some(Self::Png),
            "map" => Some(Self::MovingAi),
            "txt" => Some(Self::Text),
            _ => None,
        }
    }

    /// The format of a path, by its extension.
    #[must_use]
    pub fn of_path(path: &Path) -> Option<Self> {
        path.extension()
            .and_then(|e| e.to_str())
            .and_then(Self::from_extension)
    }

    /// The name used in error messages (`"PNG"`, `"Moving AI"`, `"text"`).
    #[must_use]
    pub const fn name(self) -> &'static str {
        match self {
            Self::Png => "PNG",
            Self::MovingAi => "Moving AI",
            Self::Text => "text",
        }
    }
}

impl TerrainGrid {
    /// Decodes a map held in memory in `format`; text formats must be UTF-8.
    ///
    /// # Errors
    /// [`MapError::Line`] naming the line of the first byte that is not UTF-8 (text formats),
    /// or the format's own errors.
    pub fn from_bytes(
        format: MapFormat,
        bytes: &[u8],
        resolution_m: f64,
        origin_ned: [f64; 2],
    ) -> Result<Self, MapError> {
        let text = || {
            std::str::from_utf8(bytes).map_err(|e| MapError::Line {
                format: format.name(),
                line: 1 + bytes[..e.valid_up_to()]
                    .iter()
                    .filter(|b| **b == b'\n')
                    .count(),
                message: "not valid UTF-8".to_owned(),
            })
        };
        match format {
            MapFormat::Png => Self::from_png_bytes(bytes, resolution_m, origin_ned),
            MapFormat::MovingAi => Self::from_movingai_str(text()?, resolution_m, origin_ned),
            MapFormat::Text => Self::from_text(text()?, resolution_m, origin_ned),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::world::{Cell, Terrain};

    #[test]
    fn extensions_name_formats_in_any_case() {
        assert_eq!(MapFormat::from_extension("PNG"), Some(MapFormat::Png));
        assert_eq!(MapFormat::from_extension("map"), Some(MapFormat::MovingAi));
        assert_eq!(
            MapFormat::of_path(Path::new("/a/b.Txt")),
            Some(MapFormat::Text)
        );
        assert_eq!(MapFormat::of_path(Path::new("/a/b.bmp")), None);
        assert_eq!(MapFormat::of_path(Path::new("/a/png")), None);
    }

    #[test]
    fn bytes_of_each_format_decode_to_the_same_grid() {
        let text = TerrainGrid::from_bytes(MapFormat::Text, b"#.\n..\n", 0.5, [1.0, 2.0]).unwrap();
        let map = b"type octile\nheight 2\nwidth 2\nmap\n@.\n..\n";
        let moving_ai = TerrainGrid::from_bytes(MapFormat::MovingAi, map, 0.5, [1.0, 2.0]);
        let png = text.to_png_bytes().unwrap();
        let from_png = TerrainGrid::from_bytes(MapFormat::Png, &png, 0.5, [1.0, 2.0]);
        assert_eq!(text.get(Cell::new(0, 0)), Some(Terrain::Occupied));
        assert_eq!(moving_ai.unwrap(), text);
        assert_eq!(from_png.unwrap(), text);
    }

    #[test]
    fn invalid_utf8_names_the_line_and_the_format() {
        let e =
            TerrainGrid::from_bytes(MapFormat::Text, b"..\n.\xff\n", 0.1, [0.0, 0.0]).unwrap_err();
        assert!(
            matches!(
                e,
                MapError::Line {
                    format: "text",
                    line: 2,
                    ..
                }
            ),
            "{e}"
        );
        let e = TerrainGrid::from_bytes(MapFormat::MovingAi, b"\xfe", 0.1, [0.0, 0.0]).unwrap_err();
        assert!(e.to_string().starts_with("Moving AI map line 1"), "{e}");
    }
}
