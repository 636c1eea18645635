//! The Moving AI benchmark `.map` format (octile grids, Sturtevant 2012).
//!
//! Header: `type octile`, `height H`, `width W`, `map`, then H lines of W characters, the
//! first line the top (north) row. Passable: `.` (ground), `G` (ground), `S` (swamp) → free.
//! Blocked: `@`, `O` (out of bounds), `T` (trees), `W` (water, passable only from water in the
//! original rules; the benchmark's optimal lengths treat it as blocked) → occupied. Any other
//! character is an error. With this reading an 8-connected planner reproduces the optimal
//! lengths of the benchmark's `.scen` files.

use super::error::check_geometry;
use super::{GridGeometry, MapError, Terrain, TerrainGrid};

impl TerrainGrid {
    /// Parses a Moving AI `.map` file (see the module doc for the characters).
    ///
    /// # Errors
    /// [`MapError::Line`] naming the line of a malformed header, a short or long row, or an
    /// unknown character; [`MapError::Size`]; resolution / origin errors.
    pub fn from_movingai_str(
        text: &str,
        resolution_m: f64,
        origin_ned: [f64; 2],
    ) -> Result<Self, MapError> {
        let bad = |line: usize, message: String| MapError::Line {
            format: "Moving AI",
            line,
            message,
        };
        let mut lines = text.lines().map(|l| l.trim_end_matches('\r')).enumerate();
        let mut header = |key: &str| -> Result<String, MapError> {
            let (n, line) = lines
                .next()
                .ok_or_else(|| bad(0, format!("file ends before the {key:?} header line")))?;
            let mut words = line.split_whitespace();
            match (words.next(), words.next(), words.next()) {
                (Some(k), v, None) if k == key => Ok(v.unwrap_or("").to_owned()),
                _ => Err(bad(
                    n + 1,
                    format!("expected {key:?} header, found {line:?}"),
                )),
            }
        };
        let kind = header("type")?;
        if kind != "octile" {
            return Err(bad(
                1,
                format!("type {kind:?} is not supported (only octile)"),
            ));
        }
        let number = |s: String, line: usize, key: &str| {
            s.parse::<usize>()
                .map_err(|_| bad(line, format!("{key} {s:?} is not a whole number")))
        };
        let rows = number(header("height")?, 2, "height")?;
        let cols = number(header("width")?, 3, "width")?;
        header("map")?;
        check_geometry(rows, cols, resolution_m, origin_ned)?;
        let mut cells = Vec::with_capacity(rows * cols);
        for row in 0..rows {
            let (n, line) = lines
                .next()
                .ok_or_else(|| bad(5 + row, format!("missing row {row} (height is {rows})")))?;
            let len = line.chars().count();
            if len != cols {
                return Err(bad(n + 1, format!("{len} cells, width is {cols}")));
            }
            for (c, ch) in line.chars().enumerate() {
                cells.push(match ch {
                    '.' | 'G' | 'S' => Terrain::Free,
                    '@' | 'O' | 'T' | 'W' => Terrain::Occupied,
                    other => {
                        return Err(bad(
                            n + 1,
                            format!("column {}: unknown character {other:?}", c + 1),
                        ))
                    }
                });
            }
        }
        if let Some((n, line)) = lines.find(|(_, l)| !l.trim().is_empty()) {
            return Err(bad(
                n + 1,
                format!("extra line after {rows} rows: {line:?}"),
            ));
        }
        Self::new(
            GridGeometry::new(rows, cols, resolution_m, origin_ned),
            cells,
        )
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::world::Cell;

    const SMALL: &str = "type octile\nheight 2\nwidth 3\nmap\n.@T\nGSW\n";

    #[test]
    fn parses_passable_and_blocked_characters() {
        let g = TerrainGrid::from_movingai_str(SMALL, 1.0, [0.0, 0.0]).unwrap();
        let want = [
            (0, 0, Terrain::Free),
            (0, 1, Terrain::Occupied),
            (0, 2, Terrain::Occupied),
            (1, 0, Terrain::Free),
            (1, 1, Terrain::Free),
            (1, 2, Terrain::Occupied),
        ];
        for (r, c, t) in want {
            assert_eq!(g.get(Cell::new(r, c)), Some(t), "({r}, {c})");
        }
    }

    #[test]
    fn errors_name_the_line() {
        let cases = [
            ("type grid\nheight 1\nwidth 1\nmap\n.\n", "line 1"),
            ("type octile\nheight x\nwidth 1\nmap\n.\n", "line 2"),
            ("type octile\nheight 2\nwidth 3\nmap\n...\n.?.\n", "line 6"),
            ("type octile\nheight 2\nwidth 3\nmap\n...\n..\n", "line 6"),
            ("type octile\nheight 2\nwidth 3\nmap\n...\n", "line 6"),
            ("type octile\nheight 1\nwidth 3\nmap\n...\n...\n", "line 6"),
        ];
        for (text, want) in cases {
            let e = TerrainGrid::from_movingai_str(text, 1.0, [0.0, 0.0]).unwrap_err();
            assert!(e.to_string().contains(want), "{text:?}: {e}");
        }
    }
}
