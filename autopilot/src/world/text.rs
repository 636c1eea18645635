//! The plain text map format, for tests and hand-written examples.
//!
//! One line per row, the first line is the top (north) row; every line the same length.
//! `.` free water, `#` occupied (red: every sensor sees it), `l` low (green: only the
//! ultrasonic sensors see it). Blank lines at the end and `\r` line endings are ignored.

use super::error::check_geometry;
use super::{GridGeometry, MapError, Terrain, TerrainGrid};

impl TerrainGrid {
    /// Parses the text format (see the module doc).
    ///
    /// # Errors
    /// [`MapError::Line`] naming the line (and column) of an unknown character or a line of the
    /// wrong length; [`MapError::Size`] for an empty map; resolution / origin errors.
    pub fn from_text(
        text: &str,
        resolution_m: f64,
        origin_ned: [f64; 2],
    ) -> Result<Self, MapError> {
        let lines: Vec<&str> = text.lines().map(|l| l.trim_end_matches('\r')).collect();
        let used = lines
            .iter()
            .rposition(|l| !l.is_empty())
            .map_or(0, |p| p + 1);
        let lines = &lines[..used];
        let cols = lines.first().map_or(0, |l| l.chars().count());
        check_geometry(lines.len(), cols, resolution_m, origin_ned)?;
        let mut cells = Vec::with_capacity(lines.len() * cols);
        for (n, line) in lines.iter().enumerate() {
            let bad = |message: String| MapError::Line {
                format: "text",
                line: n + 1,
                message,
            };
            let len = line.chars().count();
            if len != cols {
                return Err(bad(format!("{len} cells, the first line has {cols}")));
            }
            for (c, ch) in line.chars().enumerate() {
                cells.push(match ch {
                    '.' => Terrain::Free,
                    '#' => Terrain::Occupied,
                    'l' => Terrain::Low,
                    other => {
                        return Err(bad(format!(
                            "column {}: unknown character {other:?} (expected '.', '#' or 'l')",
                            c + 1
                        )))
                    }
                });
            }
        }
        Self::new(
            GridGeometry::new(lines.len(), cols, resolution_m, origin_ned),
            cells,
        )
    }

    /// Writes the text format (inverse of [`Self::from_text`]).
    #[must_use]
    pub fn to_text(&self) -> String {
        let cols = self.geometry().cols;
        let mut s = String::with_capacity(self.cells().len() + self.geometry().rows);
        for row in self.cells().chunks(cols.max(1)) {
            s.extend(row.iter().map(|t| match t {
                Terrain::Free => '.',
                Terrain::Occupied => '#',
                Terrain::Low => 'l',
            }));
            s.push('\n');
        }
        s
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::world::Cell;

    #[test]
    fn parses_rows_north_first_and_round_trips() {
        let text = "#..\n.l.\r\n...\n\n";
        let g = TerrainGrid::from_text(text, 0.5, [0.0, 0.0]).unwrap();
        assert_eq!(g.geometry().rows, 3);
        assert_eq!(g.get(Cell::new(0, 0)), Some(Terrain::Occupied));
        assert_eq!(g.get(Cell::new(1, 1)), Some(Terrain::Low));
        // North-west corner is x near 1.5 m (3 rows of 0.5 m), y near 0.
        assert_eq!(g.terrain_at_ned(1.4, 0.1), Some(Terrain::Occupied));
        assert_eq!(g.to_text(), "#..\n.l.\n...\n");
    }

    #[test]
    fn bad_character_names_line_and_column() {
        let e = TerrainGrid::from_text("...\n.x.\n", 0.1, [0.0, 0.0]).unwrap_err();
        let s = e.to_string();
        assert!(
            s.contains("line 2") && s.contains("column 2") && s.contains("'x'"),
            "{s}"
        );
    }

    #[test]
    fn ragged_and_empty_maps_are_rejected() {
        let e = TerrainGrid::from_text("...\n..\n", 0.1, [0.0, 0.0]).unwrap_err();
        assert!(e.to_string().contains("line 2"), "{e}");
        assert!(matches!(
            TerrainGrid::from_text("\n\n", 0.1, [0.0, 0.0]),
            Err(MapError::Size { .. })
        ));
    }
}
