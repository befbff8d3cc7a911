//! Byte addresses of texels: the mip levels of a texture placed one after
//! another in a simulated address space shared by all textures of a frame.

use super::layout::{Layout, LevelMap};

/// Alignment of every level base (and texture base), in bytes. A multiple of
/// every cache line size up to 256 bytes, so no line straddles two levels.
pub const LEVEL_ALIGN: u64 = 256;

/// Most mip levels a texture can have (a 2^31 side has 32 levels).
pub const MAX_LEVELS: usize = 32;

/// Errors placing a texture in memory.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
pub enum MemoryError {
    /// No level sizes were given.
    #[error("a texture needs at least one level")]
    NoLevels,
    /// More than [`MAX_LEVELS`] levels.
    #[error("{0} levels exceed the maximum of {MAX_LEVELS}")]
    TooManyLevels(usize),
    /// A level has a zero width or height.
    #[error("level {level} has a zero dimension ({width}x{height})")]
    ZeroSize {
        /// Level index.
        level: usize,
        /// Its width.
        width: u32,
        /// Its height.
        height: u32,
    },
    /// Bytes per texel is not a power of two between 1 and 256.
    #[error("bytes per texel must be a power of two in 1..=256, got {0}")]
    BadTexelSize(u32),
    /// The texture does not fit in the 64-bit address space after `base`.
    #[error("texture does not fit in the address space")]
    Overflow,
}

/// One placed level.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
struct Level {
    base: u64,
    map: LevelMap,
}

/// Where each texel of one texture lives: per-level bases and layout maps.
///
/// Built once per texture; [`address`](Self::address) is the per-fetch hot path
/// (no allocation, no division, no panic).
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct TexelMemory {
    levels: Vec<Level>,
    /// `log2(bytes per texel)`.
    texel_shift: u32,
    base: u64,
    end: u64,
}

/// Rounds `v` up to a multiple of [`LEVEL_ALIGN`].
fn align_up(v: u64) -> Option<u64> {
    v.checked_add(LEVEL_ALIGN - 1)
        .map(|x| x & !(LEVEL_ALIGN - 1))
}

impl TexelMemory {
    /// Places a texture with the given per-level `(width, height)` sizes (level 0
    /// first), `bytes_per_texel` (4 for RGBA8, 16 for RGBA32F) and layout at
    /// `base` rounded up to [`LEVEL_ALIGN`]; each level starts at the next
    /// aligned address after the previous one.
    ///
    /// # Errors
    /// No levels, too many, a zero dimension, a texel size that is not a power
    /// of two in `1..=256`, or an address overflow.
    pub fn new(
        sizes: &[(u32, u32)],
        bytes_per_texel: u32,
        layout: Layout,
        base: u64,
    ) -> Result<Self, MemoryError> {
        if sizes.is_empty() {
            return Err(MemoryError::NoLevels);
        }
        if sizes.len() > MAX_LEVELS {
            return Err(MemoryError::TooManyLevels(sizes.len()));
        }
        if !bytes_per_texel.is_power_of_two() || bytes_per_texel > 256 {
            return Err(MemoryError::BadTexelSize(bytes_per_texel));
        }
        let texel_shift = bytes_per_texel.trailing_zeros();
        let base = align_up(base).ok_or(MemoryError::Overflow)?;
        let mut next = base;
        let mut levels = Vec::with_capacity(sizes.len());
        for (level, &(width, height)) in sizes.iter().enumerate() {
            if width == 0 || height == 0 {
                return Err(MemoryError::ZeroSize {
                    level,
                    width,
                    height,
                });
            }
            let map = LevelMap::new(layout, width, height);
            let bytes = map
                .slots()
                .checked_mul(u64::from(bytes_per_texel))
                .ok_or(MemoryError::Overflow)?;
            levels.push(Level { base: next, map });
            next = next
                .checked_add(bytes)
                .and_then(align_up)
                .ok_or(MemoryError::Overflow)?;
        }
        Ok(Self {
            levels,
            texel_shift,
            base,
            end: next,
        })
    }

    /// Byte address of texel `(x, y)` of `level`.
    ///
    /// Callers pass wrapped, in-range coordinates; out-of-range input is clamped
    /// (a level past the last one means the last level, coordinates past the
    /// edge mean the last column / row), so every result lies inside the level.
    #[inline]
    #[must_use]
    pub fn address(&self, level: u32, x: u32, y: u32) -> u64 {
        self.level(level).map_or(self.base, |l| {
            l.base + (l.map.offset(x, y) << self.texel_shift)
        })
    }

    /// The placed level, clamped to the last one (`None` only if there are no
    /// levels, which [`new`](Self::new) rules out).
    #[inline]
    fn level(&self, level: u32) -> Option<&Level> {
        let last = self.levels.len().saturating_sub(1);
        let i = usize::try_from(level).map_or(last, |l| l.min(last));
        self.levels.get(i)
    }

    /// Address of the first byte of `level` (clamped like [`address`](Self::address)).
    #[must_use]
    pub fn level_base(&self, level: u32) -> u64 {
        self.level(level).map_or(self.base, |l| l.base)
    }

    /// Bytes `level` occupies, padding included (clamped level).
    #[must_use]
    pub fn level_bytes(&self, level: u32) -> u64 {
        self.level(level)
            .map_or(0, |l| l.map.slots() << self.texel_shift)
    }

    /// Number of levels.
    #[must_use]
    pub fn levels(&self) -> u32 {
        // At most MAX_LEVELS = 32, so the conversion is exact.
        u32::try_from(self.levels.len()).unwrap_or(u32::MAX)
    }

    /// First byte of the texture (level 0's base).
    #[must_use]
    pub const fn base(&self) -> u64 {
        self.base
    }

    /// One past the texture's last byte, aligned to [`LEVEL_ALIGN`]: the base
    /// for the next texture in the same address space.
    #[must_use]
    pub const fn end(&self) -> u64 {
        self.end
    }
}

/// Places textures one after another in one simulated address space.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct AddressSpace {
    next: u64,
}

impl AddressSpace {
    /// An empty address space starting at 0.
    #[must_use]
    pub const fn new() -> Self {
        Self { next: 0 }
    }

    /// Places a texture after the previous ones (see [`TexelMemory::new`]).
    ///
    /// # Errors
    /// As [`TexelMemory::new`].
    pub fn place(
        &mut self,
        sizes: &[(u32, u32)],
        bytes_per_texel: u32,
        layout: Layout,
    ) -> Result<TexelMemory, MemoryError> {
        let mem = TexelMemory::new(sizes, bytes_per_texel, layout, self.next)?;
        self.next = mem.end();
        Ok(mem)
    }

    /// Bytes used so far (one past the last placed byte): the size to give
    /// [`TexelCache::with_line_tracking`](super::TexelCache::with_line_tracking).
    #[must_use]
    pub const fn end(&self) -> u64 {
        self.next
    }
}

/// Level sizes of a full mip chain for a `width x height` texture, halving
/// with floor down to 1x1 (both dimensions at least 1).
#[must_use]
pub fn mip_chain(width: u32, height: u32) -> Vec<(u32, u32)> {
    let (mut w, mut h) = (width.max(1), height.max(1));
    let mut out = vec![(w, h)];
    while w > 1 || h > 1 {
        w = (w / 2).max(1);
        h = (h / 2).max(1);
        out.push((w, h));
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn mip_chain_halves_with_floor() {
        assert_eq!(mip_chain(1, 1), vec![(1, 1)]);
        assert_eq!(mip_chain(5, 3), vec![(5, 3), (2, 1), (1, 1)]);
        assert_eq!(mip_chain(8, 2), vec![(8, 2), (4, 1), (2, 1), (1, 1)]);
        assert_eq!(mip_chain(1024, 1024).len(), 11);
    }

    #[test]
    fn linear_levels_follow_each_other_aligned() {
        // 5x3 RGBA8: level 0 = 60 bytes at 256 (base 1 rounded up),
        // level 1 (2x1) = 8 bytes at 512, level 2 (1x1) at 768; end 1024.
        let m = TexelMemory::new(&mip_chain(5, 3), 4, Layout::Linear, 1).unwrap();
        assert_eq!(m.base(), 256);
        assert_eq!(m.levels(), 3);
        assert_eq!(m.address(0, 0, 0), 256);
        assert_eq!(m.address(0, 4, 2), 256 + 4 * 14);
        assert_eq!(m.address(1, 1, 0), 512 + 4);
        assert_eq!(m.address(2, 0, 0), 768);
        assert_eq!(m.end(), 1024);
        assert_eq!(m.level_base(1), 512);
        assert_eq!(m.level_bytes(0), 60);
    }

    #[test]
    fn blocked_rgba32f_addresses() {
        // 6x5 RGBA32F blocked: 64 slots * 16 B = 1024 B at 0; level 1 = 3x2 → one
        // block, 256 B at 1024; level 2 = 1x1 → one block at 1280.
        let m = TexelMemory::new(&mip_chain(6, 5), 16, Layout::Blocked, 0).unwrap();
        assert_eq!(m.address(0, 5, 4), 16 * (16 * 3 + 1));
        assert_eq!(m.address(1, 2, 1), 1024 + 16 * 6);
        assert_eq!(m.address(2, 0, 0), 1280);
        assert_eq!(m.end(), 1536);
    }

    #[test]
    fn levels_distinct_and_non_overlapping_in_every_layout() {
        for layout in Layout::ALL {
            for &(w, h, bpt) in &[(1, 1, 4), (5, 3, 4), (7, 13, 16), (64, 1, 4), (33, 33, 4)] {
                let m = TexelMemory::new(&mip_chain(w, h), bpt, layout, 0).unwrap();
                let mut all = Vec::new();
                for (level, &(lw, lh)) in mip_chain(w, h).iter().enumerate() {
                    let level = u32::try_from(level).unwrap();
                    let lo = m.level_base(level);
                    let hi = lo + m.level_bytes(level);
                    assert_eq!(lo % LEVEL_ALIGN, 0);
                    for y in 0..lh {
                        for x in 0..lw {
                            let a = m.address(level, x, y);
                            assert!(a >= lo && a + u64::from(bpt) <= hi, "{layout} {w}x{h}");
                            assert_eq!(a % u64::from(bpt), 0);
                            all.push(a);
                        }
                    }
                }
                let n = all.len();
                all.sort_unstable();
                all.dedup();
                assert_eq!(
                    all.len(),
                    n,
                    "{layout} {w}x{h}: two texels share an address"
                );
                assert!(*all.last().unwrap() < m.end());
            }
        }
    }

    #[test]
    fn address_space_places_textures_without_overlap() {
        let mut space = AddressSpace::new();
        let a = space.place(&mip_chain(16, 16), 4, Layout::Morton).unwrap();
        let b = space.place(&[(3, 3)], 16, Layout::Linear).unwrap();
        assert_eq!(a.base(), 0);
        assert_eq!(b.base(), a.end());
        assert!(a.address(0, 15, 15) < b.base());
        assert_eq!(space.end(), b.end());
    }

    #[test]
    fn out_of_range_inputs_clamp() {
        let m = TexelMemory::new(&mip_chain(5, 3), 4, Layout::Blocked, 0).unwrap();
        assert_eq!(m.address(9, 0, 0), m.address(2, 0, 0));
        assert_eq!(m.address(u32::MAX, u32::MAX, u32::MAX), m.address(2, 0, 0));
        assert_eq!(m.address(0, 100, 100), m.address(0, 4, 2));
    }

    #[test]
    fn invalid_textures_are_errors() {
        assert_eq!(
            TexelMemory::new(&[], 4, Layout::Linear, 0),
            Err(MemoryError::NoLevels)
        );
        assert_eq!(
            TexelMemory::new(&[(4, 0)], 4, Layout::Linear, 0),
            Err(MemoryError::ZeroSize {
                level: 0,
                width: 4,
                height: 0
            })
        );
        assert_eq!(
            TexelMemory::new(&[(4, 4)], 12, Layout::Linear, 0),
            Err(MemoryError::BadTexelSize(12))
        );
        assert_eq!(
            TexelMemory::new(&[(1, 1); 33], 4, Layout::Linear, 0),
            Err(MemoryError::TooManyLevels(33))
        );
        assert_eq!(
            TexelMemory::new(
                &[(u32::MAX, u32::MAX)],
                256,
                Layout::Linear,
                u64::MAX - 1024
            ),
            Err(MemoryError::Overflow)
        );
        assert_eq!(
            TexelMemory::new(&[(1, 1)], 4, Layout::Linear, u64::MAX),
            Err(MemoryError::Overflow)
        );
    }
}
