//! One mip level: its size, addressing constants and texels.

use core::fmt;
use core::num::NonZeroU32;
use std::sync::OnceLock;

use glam::Vec4;

use crate::address::Axis;
use crate::format::{srgb_decode_table, Format};
use crate::unorm::texel_to_vec4_raw;

/// Texel storage of a level: bytes for the 8-bit formats, floats for `Rgba32Float`.
#[derive(Clone, PartialEq)]
pub(crate) enum Texels {
    /// 4 bytes per texel, row-major, row 0 first.
    Bytes(Box<[u8]>),
    /// 4 floats per texel, row-major, row 0 first.
    Floats(Box<[f32]>),
}

/// One level of a texture's mip pyramid (level 0 is the image itself).
///
/// Texel `(x, y)` covers `[x, x + 1) x [y, y + 1)` in this level's texel space.
#[derive(Clone, PartialEq)]
pub struct Level {
    axis_s: Axis,
    axis_t: Axis,
    format: Format,
    texels: Texels,
    columns: Columns,
}

/// The largest level [`Level::columns`] copies: 64 MiB, a 4096² RGBA8 level. The copy
/// doubles a level's memory; EWA reads the columns of a larger one a row apart instead
/// (same texels, by gathers only), so an 8192² texture costs no extra 256 MiB. In
/// tests 16 KiB (64 x 64 texels), so that their textures take both paths.
pub(crate) const MAX_COLUMN_COPY: usize = if cfg!(test) { 16 << 10 } else { 64 << 20 };

/// The column-major copy of an 8-bit level ([`Level::columns`]), made on first use:
/// a cache, so two levels are equal whether or not either has made it.
#[derive(Clone, Default)]
#[cfg_attr(
    not(all(
        target_arch = "x86_64",
        target_feature = "avx2",
        target_feature = "fma"
    )),
    allow(dead_code, reason = "read by EWA's AVX2 loop only")
)]
struct Columns(OnceLock<Box<[u8]>>);

impl PartialEq for Columns {
    fn eq(&self, _: &Self) -> bool {
        true
    }
}

impl Level {
    /// A level of `width x height` texels (both at least 1; the caller validated the
    /// data length).
    pub(crate) fn new(
        width: NonZeroU32,
        height: NonZeroU32,
        format: Format,
        texels: Texels,
    ) -> Self {
        debug_assert_eq!(
            match &texels {
                Texels::Bytes(b) => b.len(),
                Texels::Floats(f) => f.len(),
            },
            width.get() as usize * height.get() as usize * 4
        );
        Self {
            axis_s: Axis::new(width),
            axis_t: Axis::new(height),
            format,
            texels,
            columns: Columns::default(),
        }
    }

    /// Width in texels.
    #[inline]
    #[must_use]
    pub fn width(&self) -> u32 {
        self.axis_s.size()
    }

    /// Height in texels.
    #[inline]
    #[must_use]
    pub fn height(&self) -> u32 {
        self.axis_t.size()
    }

    /// The `s` (x) axis with its precomputed addressing constants.
    #[inline]
    #[must_use]
    pub fn axis_s(&self) -> Axis {
        self.axis_s
    }

    /// The `t` (y) axis with its precomputed addressing constants.
    #[inline]
    #[must_use]
    pub fn axis_t(&self) -> Axis {
        self.axis_t
    }

    /// The texel format.
    #[inline]
    #[must_use]
    pub fn format(&self) -> Format {
        self.format
    }

    /// The raw bytes of an 8-bit level (`None` for `Rgba32Float`).
    #[inline]
    #[must_use]
    pub fn bytes(&self) -> Option<&[u8]> {
        match &self.texels {
            Texels::Bytes(b) => Some(b),
            Texels::Floats(_) => None,
        }
    }

    /// The floats of an `Rgba32Float` level (`None` for the 8-bit formats).
    #[inline]
    #[must_use]
    pub fn floats(&self) -> Option<&[f32]> {
        match &self.texels {
            Texels::Bytes(_) => None,
            Texels::Floats(f) => Some(f),
        }
    }

    /// The bytes of a UNORM8 level (four per texel, row-major), `None` for the other
    /// formats.
    #[inline(always)]
    pub(crate) fn bytes_unorm8(&self) -> Option<&[u8]> {
        match (&self.texels, self.format) {
            (Texels::Bytes(b), Format::Rgba8Unorm) => Some(b),
            _ => None,
        }
    }

    /// The texels of an 8-bit level column by column: texel `(x, y)` at bytes
    /// `4 (x · height + y) ..+ 4`, so that a scan down a column reads consecutive
    /// bytes (EWA's chord loop, when the footprint is taller than wide). Made on the
    /// first call, once, thread-safely, and kept with the level (as much memory again
    /// as its texels); `None` for `Rgba32Float` and for levels over
    /// [`MAX_COLUMN_COPY`] bytes.
    #[must_use]
    #[cfg_attr(
        not(all(
            target_arch = "x86_64",
            target_feature = "avx2",
            target_feature = "fma"
        )),
        allow(dead_code, reason = "used by EWA's AVX2 loop only")
    )]
    pub(crate) fn columns(&self) -> Option<&[u8]> {
        let bytes = self.bytes().filter(|b| b.len() <= MAX_COLUMN_COPY)?;
        Some(self.columns.0.get_or_init(|| {
            let (w, h) = (self.width() as usize, self.height() as usize);
            let mut out = vec![0u8; bytes.len()].into_boxed_slice();
            // In 16 x 16 blocks, so that reads and writes both stay in a few cache
            // lines: a 1024² level in 3.7 ms, against 13.8 ms texel by texel in row
            // order (the writes a column apart) and 4.3 / 4.9 ms with 8 / 32 blocks.
            const B: usize = 16;
            for x0 in (0..w).step_by(B) {
                for y0 in (0..h).step_by(B) {
                    for x in x0..(x0 + B).min(w) {
                        let col = &mut out[4 * x * h..4 * (x + 1) * h];
                        for y in y0..(y0 + B).min(h) {
                            let i = 4 * (y * w + x);
                            col[4 * y..4 * y + 4].copy_from_slice(&bytes[i..i + 4]);
                        }
                    }
                }
            }
            out
        }))
    }

    pub(crate) fn texels(&self) -> &Texels {
        &self.texels
    }

    /// The bytes of texel `(x, y)` of an 8-bit level (in range: caller-checked).
    #[inline]
    #[must_use]
    pub(crate) fn fetch_bytes(bytes: &[u8], width: u32, x: u32, y: u32) -> [u8; 4] {
        let i = (y as usize * width as usize + x as usize) * 4;
        let b = &bytes[i..i + 4];
        [b[0], b[1], b[2], b[3]]
    }

    /// Texel `(x, y)` as linear RGBA (UNORM: `byte / 255`; sRGB: decoded; float: as
    /// stored). Coordinates must be in range (a debug assertion; in release an
    /// out-of-range index reads another texel or panics on the slice bound).
    #[inline]
    #[must_use]
    pub fn texel_linear(&self, x: u32, y: u32) -> Vec4 {
        debug_assert!(x < self.width() && y < self.height());
        match &self.texels {
            Texels::Bytes(b) => {
                let t = Self::fetch_bytes(b, self.width(), x, y);
                match self.format {
                    Format::Rgba8Srgb => {
                        let lut = srgb_decode_table();
                        Vec4::new(
                            lut[t[0] as usize],
                            lut[t[1] as usize],
                            lut[t[2] as usize],
                            f32::from(t[3]) / 255.0,
                        )
                    }
                    _ => texel_to_vec4_raw(t) / 255.0,
                }
            }
            Texels::Floats(f) => {
                let i = (y as usize * self.width() as usize + x as usize) * 4;
                Vec4::from_slice(&f[i..i + 4])
            }
        }
    }
}

impl fmt::Debug for Level {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.debug_struct("Level")
            .field("width", &self.width())
            .field("height", &self.height())
            .field("format", &self.format)
            .finish_non_exhaustive()
    }
}

#[cfg(test)]
mod tests {
    use crate::texture::Texture;

    /// The column-major copy holds texel `(x, y)` at `4 (x · height + y)`, for square,
    /// wide, tall and one-texel levels and partial 16 x 16 blocks; it is made once (the same slice each call) and
    /// not at all for float levels.
    #[test]
    fn columns_are_the_transpose() {
        for (w, h) in [(1, 1), (5, 3), (3, 5), (64, 16), (16, 16), (37, 21)] {
            let tex = Texture::from_fn(w, h, |x, y| [x as u8, y as u8, (x * y) as u8, 7]).unwrap();
            let lvl = tex.level(0);
            let bytes = lvl.bytes().unwrap();
            let cols = lvl.columns().unwrap();
            assert_eq!(cols.len(), bytes.len());
            for y in 0..h as usize {
                for x in 0..w as usize {
                    let (r, c) = (4 * (y * w as usize + x), 4 * (x * h as usize + y));
                    assert_eq!(cols[c..c + 4], bytes[r..r + 4], "{w}x{h} ({x}, {y})");
                }
            }
            assert!(core::ptr::eq(cols, lvl.columns().unwrap()));
        }
        let float = Texture::from_rgba32f(2, 2, vec![0.5; 16]).unwrap();
        assert!(float.level(0).columns().is_none());
        // Over the limit: no copy (64 x 64 is the largest copied here, see
        // `MAX_COLUMN_COPY`).
        let big = Texture::from_fn(64, 65, |x, y| [x as u8, y as u8, 0, 0]).unwrap();
        assert!(big.level(0).columns().is_none());
        assert!(big.level(1).columns().is_some());
    }
}
