//! Render targets: the frame's RGBA8 colour image and the per-tile working buffers.

use crate::bin::TILE_SIZE;

/// An RGBA8 image, row 0 at the top.
#[derive(Clone, PartialEq, Eq)]
pub struct Target {
    width: u32,
    height: u32,
    pixels: Vec<[u8; 4]>,
}

impl std::fmt::Debug for Target {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Target")
            .field("width", &self.width)
            .field("height", &self.height)
            .finish_non_exhaustive()
    }
}

impl Target {
    /// A target filled with `clear`.
    #[must_use]
    pub fn new(width: u32, height: u32, clear: [u8; 4]) -> Self {
        Self {
            width,
            height,
            pixels: vec![clear; width as usize * height as usize],
        }
    }

    /// This target's memory as a `width`×`height` target for a frame whose tiles
    /// write every pixel: the pixels are left as they are (only a larger size
    /// fills the new ones), so a caller that renders frame after frame into the
    /// previous frame's image neither allocates nor clears one.
    #[must_use]
    pub(crate) fn reshaped_for_tiles(mut self, width: u32, height: u32) -> Self {
        self.pixels.resize(width as usize * height as usize, [0; 4]);
        self.width = width;
        self.height = height;
        self
    }

    /// A target holding `pixels` (row-major, row 0 first).
    ///
    /// # Panics
    /// When `pixels.len() != width · height` (a caller bug, not user input).
    #[must_use]
    pub fn from_pixels(width: u32, height: u32, pixels: Vec<[u8; 4]>) -> Self {
        assert_eq!(pixels.len(), width as usize * height as usize);
        Self {
            width,
            height,
            pixels,
        }
    }

    /// The pixels, row-major, row 0 first, by value.
    #[must_use]
    pub fn into_pixels(self) -> Vec<[u8; 4]> {
        self.pixels
    }

    /// Width in pixels.
    #[must_use]
    pub fn width(&self) -> u32 {
        self.width
    }

    /// Height in pixels.
    #[must_use]
    pub fn height(&self) -> u32 {
        self.height
    }

    /// Pixels, row-major, row 0 first.
    #[must_use]
    pub fn pixels(&self) -> &[[u8; 4]] {
        &self.pixels
    }

    /// The pixel at column `x`, row `y`.
    ///
    /// # Panics
    /// When `(x, y)` is outside the image.
    #[must_use]
    pub fn pixel(&self, x: u32, y: u32) -> [u8; 4] {
        assert!(
            x < self.width && y < self.height,
            "pixel ({x}, {y}) outside {}x{}",
            self.width,
            self.height
        );
        self.pixels[y as usize * self.width as usize + x as usize]
    }

    /// RGBA bytes, row 0 first (what a PNG encoder takes).
    #[must_use]
    pub fn as_bytes(&self) -> Vec<u8> {
        self.pixels.iter().flatten().copied().collect()
    }

    /// Splits the image into disjoint per-tile row slices, tile-row-major.
    pub(crate) fn tile_slots(&mut self) -> Vec<TileSlot<'_>> {
        let ts = TILE_SIZE as usize;
        let (w, h) = (self.width as usize, self.height as usize);
        let (tx, ty) = (w.div_ceil(ts), h.div_ceil(ts));
        let mut slots: Vec<TileSlot<'_>> = (0..tx * ty)
            .map(|i| TileSlot {
                x: ((i % tx) * ts) as u32,
                y: ((i / tx) * ts) as u32,
                rows: Vec::with_capacity(ts),
            })
            .collect();
        for (y, row) in self.pixels.chunks_mut(w.max(1)).enumerate() {
            let base = (y / ts) * tx;
            for (i, seg) in row.chunks_mut(ts).enumerate() {
                slots[base + i].rows.push(seg);
            }
        }
        slots
    }
}

/// One tile's share of the target: up to `TILE_SIZE` row segments.
#[derive(Debug)]
pub(crate) struct TileSlot<'a> {
    /// Column of the tile's first pixel.
    pub x: u32,
    /// Row of the tile's first pixel.
    pub y: u32,
    /// The tile's rows, each at most `TILE_SIZE` pixels.
    pub rows: Vec<&'a mut [[u8; 4]]>,
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn tile_slots_partition_the_image() {
        let mut t = Target::new(130, 70, [0; 4]);
        let slots = t.tile_slots();
        assert_eq!(slots.len(), 3 * 2);
        let total: usize = slots
            .iter()
            .flat_map(|s| s.rows.iter())
            .map(|r| r.len())
            .sum();
        assert_eq!(total, 130 * 70);
        assert_eq!(
            (
                slots[5].x,
                slots[5].y,
                slots[5].rows.len(),
                slots[5].rows[0].len()
            ),
            (128, 64, 6, 2)
        );
    }

    #[test]
    fn reshaped_targets_take_the_new_size() {
        let t = Target::new(5, 3, [0; 4]).reshaped_for_tiles(7, 4);
        assert_eq!((t.width(), t.height(), t.pixels().len()), (7, 4, 28));
        let t = t.reshaped_for_tiles(2, 2);
        assert_eq!((t.width(), t.height(), t.pixels().len()), (2, 2, 4));
    }
}
