//! Texel layouts in memory: where texel `(x, y)` of one mip level sits, in texels
//! from the level's base.
//!
//! All three layouts are described by a [`LevelMap`], built once per level; its
//! [`offset`](LevelMap::offset) is shifts, masks and one multiply (no division).

use core::fmt;
use core::str::FromStr;

/// Side of a [`Layout::Blocked`] block, in texels (4x4 texels = 64 bytes of RGBA8,
/// one 64-byte cache line).
pub const BLOCK_SIDE: u32 = 4;

/// Largest side of a [`Layout::Morton`] tile, in texels (32x32 RGBA8 texels = 4 KiB).
///
/// Z-order is applied inside square power-of-two tiles no larger than this;
/// beyond this size full-texture Z-order gains nothing for caches of tens of KiB,
/// and small tiles keep the padding of non-power-of-two sizes small.
pub const MORTON_MAX_TILE: u32 = 32;

/// How the texels of one mip level are ordered in memory.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash)]
pub enum Layout {
    /// Row-major: offset `y * width + x`.
    #[default]
    Linear,
    /// 4x4-texel blocks stored contiguously (16 texels, row-major inside the
    /// block), blocks row-major. Widths and heights are padded up to a multiple
    /// of 4: a level of `w x h` texels occupies `ceil(w/4) * ceil(h/4) * 16`
    /// texel slots. Offset
    /// `16 * ((y >> 2) * ceil(w/4) + (x >> 2)) + 4 * (y & 3) + (x & 3)`.
    Blocked,
    /// Z-order (Morton) inside square tiles of side
    /// `T = min(MORTON_MAX_TILE, next_power_of_two(min(w, h)))`, tiles row-major,
    /// each tile padded to a full `T x T` (so non-power-of-two and non-square
    /// sizes work: only the last tile row/column carries padding). Offset
    /// `T² * ((y / T) * ceil(w/T) + x / T) + morton(x mod T, y mod T)`, where
    /// `morton` interleaves the bits of x (even bit positions) and y (odd).
    /// A power-of-two square texture of side ≤ 32 is plain Z-order.
    Morton,
}

impl Layout {
    /// Every layout, in declaration order.
    pub const ALL: [Self; 3] = [Self::Linear, Self::Blocked, Self::Morton];

    /// The CLI name (`linear`, `blocked`, `morton`).
    #[must_use]
    pub const fn name(self) -> &'static str {
        match self {
            Self::Linear => "linear",
            Self::Blocked => "blocked",
            Self::Morton => "morton",
        }
    }
}

impl fmt::Display for Layout {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name())
    }
}

/// A layout name that is none of `linear`, `blocked`, `morton`.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
#[error("unknown texel layout {0:?} (expected linear, blocked or morton)")]
pub struct LayoutParseError(pub String);

impl FromStr for Layout {
    type Err = LayoutParseError;

    fn from_str(s: &str) -> Result<Self, Self::Err> {
        Self::ALL
            .into_iter()
            .find(|l| l.name().eq_ignore_ascii_case(s.trim()))
            .ok_or_else(|| LayoutParseError(s.to_owned()))
    }
}

/// Spreads the low 16 bits of `v` to the even bit positions of the result.
#[inline]
#[must_use]
pub const fn spread_bits(v: u32) -> u32 {
    let mut x = v & 0xffff;
    x = (x | (x << 8)) & 0x00ff_00ff;
    x = (x | (x << 4)) & 0x0f0f_0f0f;
    x = (x | (x << 2)) & 0x3333_3333;
    x = (x | (x << 1)) & 0x5555_5555;
    x
}

/// Morton index of `(x, y)` for coordinates below `2^16`: bits of `x` at even
/// positions, bits of `y` at odd positions.
#[inline]
#[must_use]
pub const fn morton(x: u32, y: u32) -> u32 {
    spread_bits(x) | (spread_bits(y) << 1)
}

/// The texel-offset function of one level in one layout.
///
/// Coordinates are expected inside the level (`x < width`, `y < height`);
/// larger ones are clamped to the last column / row, so the result always lies
/// inside the level's [`slots`](Self::slots).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct LevelMap {
    layout: Layout,
    /// `width - 1`, `height - 1` (clamp bounds).
    max_x: u32,
    max_y: u32,
    /// Log2 of the block / tile side (2 for blocked, `log2 T` for Morton, 0 for linear).
    shift: u32,
    /// Blocks or tiles per row (linear: texels per row).
    per_row: u64,
    /// Texel slots the level occupies, padding included (saturating at
    /// `u64::MAX`, which no address space can hold, so placement rejects it).
    slots: u64,
}

impl LevelMap {
    /// The map of a `width x height` level (each clamped to at least 1).
    #[must_use]
    pub fn new(layout: Layout, width: u32, height: u32) -> Self {
        let (w, h) = (width.max(1), height.max(1));
        let shift = match layout {
            Layout::Linear => 0,
            Layout::Blocked => BLOCK_SIDE.trailing_zeros(),
            Layout::Morton => w
                .min(h)
                .min(MORTON_MAX_TILE)
                .next_power_of_two()
                .trailing_zeros(),
        };
        let side = 1u64 << shift;
        let per_row = u64::from(w).div_ceil(side);
        let rows = u64::from(h).div_ceil(side);
        Self {
            layout,
            max_x: w - 1,
            max_y: h - 1,
            shift,
            per_row,
            slots: per_row.saturating_mul(rows).saturating_mul(side * side),
        }
    }

    /// The layout this map implements.
    #[must_use]
    pub const fn layout(&self) -> Layout {
        self.layout
    }

    /// Texel slots the level occupies, padding included.
    #[must_use]
    pub const fn slots(&self) -> u64 {
        self.slots
    }

    /// Side of the block or tile in texels (1 for linear).
    #[must_use]
    pub const fn tile_side(&self) -> u32 {
        1 << self.shift
    }

    /// Offset of texel `(x, y)` from the level base, in texels (clamped, see the
    /// type's docs). Always `< self.slots()`.
    #[inline]
    #[must_use]
    pub fn offset(&self, x: u32, y: u32) -> u64 {
        let x = x.min(self.max_x);
        let y = y.min(self.max_y);
        match self.layout {
            Layout::Linear => u64::from(y) * self.per_row + u64::from(x),
            Layout::Blocked => {
                let block = u64::from(y >> 2) * self.per_row + u64::from(x >> 2);
                (block << 4) | u64::from(((y & 3) << 2) | (x & 3))
            }
            Layout::Morton => {
                let s = self.shift;
                let mask = (1u32 << s) - 1;
                let tile = u64::from(y >> s) * self.per_row + u64::from(x >> s);
                (tile << (2 * s)) | u64::from(morton(x & mask, y & mask))
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn morton_interleaves_bits() {
        assert_eq!(morton(0, 0), 0);
        assert_eq!(morton(1, 0), 1);
        assert_eq!(morton(0, 1), 2);
        assert_eq!(morton(1, 1), 3);
        assert_eq!(morton(2, 0), 4);
        assert_eq!(morton(3, 3), 15);
        assert_eq!(morton(0b101, 0b011), 0b01_10_11);
        assert_eq!(morton(0xffff, 0), 0x5555_5555);
        assert_eq!(morton(0, 0xffff), 0xaaaa_aaaa);
    }

    #[test]
    fn linear_is_row_major() {
        let m = LevelMap::new(Layout::Linear, 5, 3);
        assert_eq!(m.slots(), 15);
        assert_eq!(m.offset(0, 0), 0);
        assert_eq!(m.offset(4, 0), 4);
        assert_eq!(m.offset(0, 1), 5);
        assert_eq!(m.offset(3, 2), 13);
    }

    #[test]
    fn blocked_closed_form_on_odd_size() {
        // 6x5: 2 blocks per row, 2 block rows, 64 slots.
        let m = LevelMap::new(Layout::Blocked, 6, 5);
        assert_eq!(m.slots(), 64);
        for y in 0..5u32 {
            for x in 0..6u32 {
                let want =
                    16 * (u64::from(y / 4) * 2 + u64::from(x / 4)) + u64::from(4 * (y % 4) + x % 4);
                assert_eq!(m.offset(x, y), want, "({x}, {y})");
            }
        }
        assert_eq!(m.offset(3, 3), 15);
        assert_eq!(m.offset(4, 0), 16);
        assert_eq!(m.offset(0, 4), 32);
        assert_eq!(m.offset(5, 4), 16 * 3 + 1);
    }

    #[test]
    fn morton_power_of_two_square_is_plain_z_order() {
        let m = LevelMap::new(Layout::Morton, 8, 8);
        assert_eq!(m.tile_side(), 8);
        assert_eq!(m.slots(), 64);
        for y in 0..8 {
            for x in 0..8 {
                assert_eq!(m.offset(x, y), u64::from(morton(x, y)));
            }
        }
    }

    #[test]
    fn morton_npot_uses_tiles_row_major() {
        // 10x6: T = next_pow2(6) = 8; 2 tiles per row, 1 tile row, 128 slots.
        let m = LevelMap::new(Layout::Morton, 10, 6);
        assert_eq!(m.tile_side(), 8);
        assert_eq!(m.slots(), 128);
        assert_eq!(m.offset(7, 5), u64::from(morton(7, 5)));
        assert_eq!(m.offset(8, 0), 64);
        assert_eq!(m.offset(9, 1), 64 + u64::from(morton(1, 1)));
        // Large non-square: 100x40 → T = 32, 4 tiles per row, 2 tile rows.
        let m = LevelMap::new(Layout::Morton, 100, 40);
        assert_eq!(m.tile_side(), 32);
        assert_eq!(m.slots(), 8 * 1024);
        assert_eq!(m.offset(99, 39), 1024 * (4 + 3) + u64::from(morton(3, 7)));
        // Thin: 7x1 → T = 1, so it degenerates to row-major.
        let m = LevelMap::new(Layout::Morton, 7, 1);
        assert_eq!(m.tile_side(), 1);
        assert_eq!(
            (0..7).map(|x| m.offset(x, 0)).collect::<Vec<_>>(),
            (0..7).collect::<Vec<_>>()
        );
    }

    #[test]
    fn every_layout_is_injective_and_inside_slots() {
        for layout in Layout::ALL {
            for &(w, h) in &[
                (1, 1),
                (1, 7),
                (7, 1),
                (3, 5),
                (6, 5),
                (17, 9),
                (32, 32),
                (33, 70),
            ] {
                let m = LevelMap::new(layout, w, h);
                let mut seen = vec![false; usize::try_from(m.slots()).unwrap()];
                for y in 0..h {
                    for x in 0..w {
                        let o = usize::try_from(m.offset(x, y)).unwrap();
                        assert!(o < seen.len(), "{layout} {w}x{h} ({x},{y}) -> {o}");
                        assert!(!seen[o], "{layout} {w}x{h} ({x},{y}) collides");
                        seen[o] = true;
                    }
                }
            }
        }
    }

    #[test]
    fn out_of_range_coordinates_clamp() {
        for layout in Layout::ALL {
            let m = LevelMap::new(layout, 6, 5);
            assert_eq!(m.offset(6, 0), m.offset(5, 0));
            assert_eq!(m.offset(u32::MAX, u32::MAX), m.offset(5, 4));
        }
        // A zero size behaves as 1.
        assert_eq!(LevelMap::new(Layout::Blocked, 0, 0).slots(), 16);
    }

    #[test]
    fn layout_names_parse() {
        for l in Layout::ALL {
            assert_eq!(l.name().parse::<Layout>(), Ok(l));
            assert_eq!(l.to_string().to_uppercase().parse::<Layout>(), Ok(l));
        }
        let e = "tiled".parse::<Layout>().unwrap_err();
        assert_eq!(
            e.to_string(),
            "unknown texel layout \"tiled\" (expected linear, blocked or morton)"
        );
    }
}
