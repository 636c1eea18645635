//! The cell codec of `MAP_TILE.data`: run-length or nibble-packed, whichever is shorter.
//!
//! A cell value is 4 bits: the lidar layer's `SaucerCellState` in bits 0-1 and the proximity
//! (ultrasonic) layer's in bits 2-3 ([`cell_value`], [`cell_layers`]). Cells run row-major from
//! the tile's top-left cell; a tile cut by the map edge carries only its cells inside the map.
//!
//! Run-length byte: value in the high nibble, `n` in the low nibble; `n < 15` is a run of
//! `n + 1` cells, `n == 15` takes the next byte `b` and runs `16 + b` cells (16..=271). A
//! uniform 16×16 tile is 2 bytes. Packed: two cells per byte, the first in the low nibble,
//! 128 bytes for 16×16. The encoder picks the shorter, so a tile never needs more than
//! `ceil(cells / 2)` bytes.

use crate::saucer::SaucerTileEncoding;

/// Capacity of `MAP_TILE.data` in bytes.
pub const DATA_LEN: usize = 240;
/// The most cells one tile may hold: packed form must fit [`DATA_LEN`].
pub const MAX_CELLS: usize = DATA_LEN * 2;
/// Longest run one run-length entry can express.
const MAX_RUN: usize = 16 + 255;

/// Why a tile could not be encoded or decoded.
#[derive(Debug, Clone, Copy, PartialEq, Eq, thiserror::Error)]
#[non_exhaustive]
pub enum TileError {
    /// More cells than one MAP_TILE can carry.
    #[error("tile of {0} cells exceeds the {MAX_CELLS}-cell limit")]
    TooManyCells(usize),
    /// A cell value above 15 (only 4 bits are sent).
    #[error("cell value {0} does not fit 4 bits")]
    BadCell(u8),
    /// `len` larger than the data array.
    #[error("tile data length {0} exceeds {DATA_LEN}")]
    BadLength(usize),
    /// The data decodes to a different number of cells than the tile holds.
    #[error("tile data decodes to {got} cells, expected {expected}")]
    CellCount {
        /// Cells the tile geometry calls for.
        expected: usize,
        /// Cells the data described (saturating at expected + 1 for overruns).
        got: usize,
    },
    /// A run-length entry with its extension byte missing.
    #[error("run-length data ends inside a run")]
    Truncated,
}

/// Encoded cells, ready for `MAP_TILE_DATA { encoding, len, data, .. }`.
#[derive(Debug, Clone, PartialEq)]
pub struct Encoded {
    /// How `data` is to be read.
    pub encoding: SaucerTileEncoding,
    /// Used bytes of `data`.
    pub len: u8,
    /// The bytes; unused ones are zero (MAVLink 2 truncation then drops them on the wire).
    pub data: [u8; DATA_LEN],
}

/// The 4-bit cell value for a lidar and a proximity `SaucerCellState` (each 0..=3).
#[must_use]
pub fn cell_value(lidar: u8, proximity: u8) -> u8 {
    (lidar & 0b11) | ((proximity & 0b11) << 2)
}

/// `(lidar, proximity)` states of a 4-bit cell value.
#[must_use]
pub fn cell_layers(value: u8) -> (u8, u8) {
    (value & 0b11, (value >> 2) & 0b11)
}

/// Encodes `cells` (4-bit values, row-major) in the shorter of the two forms.
///
/// # Errors
/// [`TileError::TooManyCells`] beyond [`MAX_CELLS`], [`TileError::BadCell`] for a value > 15.
pub fn encode(cells: &[u8]) -> Result<Encoded, TileError> {
    if cells.len() > MAX_CELLS {
        return Err(TileError::TooManyCells(cells.len()));
    }
    if let Some(&bad) = cells.iter().find(|&&c| c > 0x0F) {
        return Err(TileError::BadCell(bad));
    }
    let mut data = [0u8; DATA_LEN];
    if let Some(len) = encode_rle(cells, &mut data) {
        let packed_len = cells.len().div_ceil(2);
        if len <= packed_len {
            return Ok(Encoded {
                encoding: SaucerTileEncoding::SAUCER_TILE_ENCODING_RLE,
                len: len as u8,
                data,
            });
        }
    }
    let mut data = [0u8; DATA_LEN];
    for (i, &c) in cells.iter().enumerate() {
        data[i / 2] |= c << ((i % 2) * 4);
    }
    Ok(Encoded {
        encoding: SaucerTileEncoding::SAUCER_TILE_ENCODING_PACKED,
        len: cells.len().div_ceil(2) as u8,
        data,
    })
}

/// Run-length form into `out`; `None` if it does not fit.
fn encode_rle(cells: &[u8], out: &mut [u8; DATA_LEN]) -> Option<usize> {
    let mut len = 0;
    let mut i = 0;
    while i < cells.len() {
        let value = cells[i];
        let mut run = 1;
        while i + run < cells.len() && cells[i + run] == value && run < MAX_RUN {
            run += 1;
        }
        if run <= 15 {
            *out.get_mut(len)? = (value << 4) | (run as u8 - 1);
            len += 1;
        } else {
            *out.get_mut(len)? = (value << 4) | 0x0F;
            *out.get_mut(len + 1)? = (run - 16) as u8;
            len += 2;
        }
        i += run;
    }
    Some(len)
}

/// Decodes `data[..len]` into `cells`, which must have exactly the tile's cell count.
///
/// # Errors
/// [`TileError::BadLength`] if `len > data.len()`, [`TileError::CellCount`] if the data holds a
/// different number of cells, [`TileError::Truncated`] for a cut run-length entry,
/// [`TileError::TooManyCells`] if `cells` is longer than a tile can be.
pub fn decode(
    encoding: SaucerTileEncoding,
    data: &[u8],
    len: usize,
    cells: &mut [u8],
) -> Result<(), TileError> {
    if cells.len() > MAX_CELLS {
        return Err(TileError::TooManyCells(cells.len()));
    }
    let bytes = data.get(..len).ok_or(TileError::BadLength(len))?;
    let expected = cells.len();
    match encoding {
        SaucerTileEncoding::SAUCER_TILE_ENCODING_PACKED => {
            if len != expected.div_ceil(2) {
                return Err(TileError::CellCount {
                    expected,
                    got: len * 2,
                });
            }
            for (i, c) in cells.iter_mut().enumerate() {
                *c = (bytes[i / 2] >> ((i % 2) * 4)) & 0x0F;
            }
            Ok(())
        }
        SaucerTileEncoding::SAUCER_TILE_ENCODING_RLE => {
            let mut at = 0;
            let mut iter = bytes.iter();
            while let Some(&b) = iter.next() {
                let run = if b & 0x0F == 0x0F {
                    16 + usize::from(*iter.next().ok_or(TileError::Truncated)?)
                } else {
                    usize::from(b & 0x0F) + 1
                };
                let end = at + run;
                let slot = cells
                    .get_mut(at..end)
                    .ok_or(TileError::CellCount { expected, got: end })?;
                slot.fill(b >> 4);
                at = end;
            }
            if at == expected {
                Ok(())
            } else {
                Err(TileError::CellCount { expected, got: at })
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    fn roundtrip(cells: &[u8]) -> Encoded {
        let e = encode(cells).unwrap();
        let mut back = vec![0xFFu8; cells.len()];
        decode(e.encoding, &e.data, usize::from(e.len), &mut back).unwrap();
        assert_eq!(back, cells);
        e
    }

    #[test]
    fn uniform_tile_is_two_bytes() {
        let free = cell_value(1, 1);
        let e = roundtrip(&[free; 256]);
        assert_eq!(e.encoding, SaucerTileEncoding::SAUCER_TILE_ENCODING_RLE);
        assert_eq!(e.len, 2);
        assert_eq!(&e.data[..2], &[0x5F, 240]);
    }

    #[test]
    fn noisy_tile_falls_back_to_packed() {
        let cells: Vec<u8> = (0..256).map(|i| (i % 3) as u8).collect();
        let e = roundtrip(&cells);
        assert_eq!(e.encoding, SaucerTileEncoding::SAUCER_TILE_ENCODING_PACKED);
        assert_eq!(e.len, 128);
        // cells 0, 1 → 0x10; cells 2, 0 → 0x02
        assert_eq!(&e.data[..2], &[0x10, 0x02]);
    }

    #[test]
    fn short_runs_by_hand() {
        // 3 × value 2, 1 × value 9, 20 × value 1
        let mut cells = vec![2, 2, 2, 9];
        cells.extend([1u8; 20]);
        let e = roundtrip(&cells);
        assert_eq!(e.encoding, SaucerTileEncoding::SAUCER_TILE_ENCODING_RLE);
        assert_eq!(&e.data[..usize::from(e.len)], &[0x22, 0x90, 0x1F, 4]);
    }

    #[test]
    fn layers_roundtrip() {
        for l in 0..4 {
            for p in 0..4 {
                assert_eq!(cell_layers(cell_value(l, p)), (l, p));
            }
        }
    }

    #[test]
    fn bad_inputs_are_errors() {
        assert_eq!(encode(&[16]), Err(TileError::BadCell(16)));
        assert_eq!(
            encode(&[0; MAX_CELLS + 1]),
            Err(TileError::TooManyCells(MAX_CELLS + 1))
        );
        let rle = SaucerTileEncoding::SAUCER_TILE_ENCODING_RLE;
        let mut cells = [0u8; 4];
        assert_eq!(
            decode(rle, &[0x0F], 1, &mut cells),
            Err(TileError::Truncated)
        );
        assert_eq!(
            decode(rle, &[0x04], 1, &mut cells),
            Err(TileError::CellCount {
                expected: 4,
                got: 5
            })
        );
        assert_eq!(
            decode(rle, &[0x02], 1, &mut cells),
            Err(TileError::CellCount {
                expected: 4,
                got: 3
            })
        );
        assert_eq!(
            decode(rle, &[0x02], 2, &mut cells),
            Err(TileError::BadLength(2))
        );
        let packed = SaucerTileEncoding::SAUCER_TILE_ENCODING_PACKED;
        assert!(decode(packed, &[0; 3], 3, &mut cells).is_err());
    }

    proptest! {
        #[test]
        fn encode_decode_roundtrip(cells in proptest::collection::vec(0u8..16, 0..=MAX_CELLS)) {
            let e = encode(&cells).unwrap();
            prop_assert!(usize::from(e.len) <= cells.len().div_ceil(2));
            let mut back = vec![0xFFu8; cells.len()];
            decode(e.encoding, &e.data, usize::from(e.len), &mut back).unwrap();
            prop_assert_eq!(back, cells);
        }

        #[test]
        fn decode_never_panics(data in proptest::collection::vec(any::<u8>(), 0..=DATA_LEN),
                               n in 0usize..=MAX_CELLS, packed in any::<bool>()) {
            let enc = if packed {
                SaucerTileEncoding::SAUCER_TILE_ENCODING_PACKED
            } else {
                SaucerTileEncoding::SAUCER_TILE_ENCODING_RLE
            };
            let mut cells = vec![0u8; n];
            let _ = decode(enc, &data, data.len(), &mut cells);
        }
    }
}
