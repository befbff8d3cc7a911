//! Binning: which triangles touch which 64x64 tile.

use crate::setup::{Rect, Triangle};

/// Tile edge in pixels (a power of two).
pub const TILE_SIZE: u32 = 64;
const TILE_SHIFT: u32 = TILE_SIZE.trailing_zeros();

/// Flag in a bin entry: the triangle covers every pixel centre of the tile.
pub const FULL_TILE: u32 = 1 << 31;

/// Per-tile lists of triangle indices, in submission order.
#[derive(Debug)]
pub struct Bins {
    /// Tiles per row.
    pub tiles_x: u32,
    /// Tile rows.
    pub tiles_y: u32,
    /// `bins[ty · tiles_x + tx]`: triangle indices, optionally or-ed with [`FULL_TILE`].
    pub bins: Vec<Vec<u32>>,
}

impl Bins {
    /// Empty bins for a `width`×`height` target.
    #[must_use]
    pub fn new(width: u32, height: u32) -> Self {
        let tiles_x = width.div_ceil(TILE_SIZE);
        let tiles_y = height.div_ceil(TILE_SIZE);
        Self {
            tiles_x,
            tiles_y,
            bins: vec![Vec::new(); (tiles_x * tiles_y) as usize],
        }
    }

    /// Adds triangle `index` to every tile its bounding box touches and no edge rejects.
    /// Returns the number of bins it went into.
    pub fn insert<const N: usize>(&mut self, index: u32, tri: &Triangle<N>) -> u64 {
        debug_assert!(index < FULL_TILE);
        let Rect { x0, y0, x1, y1 } = tri.bbox;
        let size = i64::from(TILE_SIZE);
        let mut n = 0;
        for ty in (y0 >> TILE_SHIFT)..=(y1 >> TILE_SHIFT) {
            for tx in (x0 >> TILE_SHIFT)..=(x1 >> TILE_SHIFT) {
                let (px, py) = (tx * size, ty * size);
                if tri.edges.iter().any(|e| e.block_max(px, py, size) < 0) {
                    continue;
                }
                let full = tri.edges.iter().all(|e| e.block_min(px, py, size) >= 0);
                let entry = if full { index | FULL_TILE } else { index };
                self.bins[(ty as u32 * self.tiles_x + tx as u32) as usize].push(entry);
                n += 1;
            }
        }
        n
    }
}
