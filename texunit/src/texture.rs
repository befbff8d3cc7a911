//! Textures: level 0 in one of the [`Format`]s, row-major, row `0` at `t` near `0`,
//! and a lazily built mip pyramid.

use core::fmt;
use core::num::NonZeroU32;
use std::sync::OnceLock;

use crate::address::Axis;
use crate::format::Format;
use crate::level::{Level, Texels};
use crate::mip::{downsample, level_count, MipFilter};
use crate::unorm::vec4_to_texel;

/// Largest supported width or height, in texels.
pub const MAX_TEXTURE_SIZE: u32 = 32768;

/// Errors creating a [`Texture`].
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
pub enum TextureError {
    /// Width or height is zero.
    #[error("texture size {width}x{height} has a zero dimension")]
    ZeroSize {
        /// Requested width.
        width: u32,
        /// Requested height.
        height: u32,
    },
    /// Width or height exceeds [`MAX_TEXTURE_SIZE`].
    #[error("texture size {width}x{height} exceeds the maximum of {max} texels per side")]
    TooLarge {
        /// Requested width.
        width: u32,
        /// Requested height.
        height: u32,
        /// The per-side limit ([`MAX_TEXTURE_SIZE`]).
        max: u32,
    },
    /// 8-bit data was given for a float format.
    #[error("format {} needs float texels", .0.name())]
    FormatMismatch(Format),
    /// A float texel is NaN or infinite.
    #[error("texel {index} is not finite")]
    NonFinite {
        /// Texel index (row-major).
        index: usize,
    },
    /// The texel buffer is not `width * height * 4` values long.
    #[error("texel data has {got} bytes, expected {expected}")]
    SizeMismatch {
        /// `width * height * 4`.
        expected: usize,
        /// Length of the given buffer.
        got: usize,
    },
}

/// A texture: level 0 and its mip pyramid, built lazily.
///
/// Level-0 texels are stored row-major, row `0` first; texel `(x, y)` covers texture
/// coordinates `[x / width, (x + 1) / width) x [y / height, (y + 1) / height)`.
/// Levels `1..level_count()` are computed with the texture's [`MipFilter`] the first
/// time [`Texture::level`] asks for them, once, thread-safely; a scene that never
/// minifies builds none ([`Texture::levels_built`] reports it).
///
/// `Send + Sync`, shared by render threads. `Debug` prints the size, never the texels.
#[derive(Clone)]
pub struct Texture {
    base: Level,
    mip_filter: MipFilter,
    /// Levels `1..`, index `n - 1` for level `n`.
    upper: Box<[OnceLock<Level>]>,
}

impl PartialEq for Texture {
    /// Same format, level-0 texels and mip filter (built levels follow from those).
    fn eq(&self, other: &Self) -> bool {
        self.base == other.base && self.mip_filter == other.mip_filter
    }
}

/// Validates a size and returns it and the number of texel components.
fn validate(width: u32, height: u32) -> Result<(NonZeroU32, NonZeroU32, usize), TextureError> {
    let (Some(w), Some(h)) = (NonZeroU32::new(width), NonZeroU32::new(height)) else {
        return Err(TextureError::ZeroSize { width, height });
    };
    let too_large = TextureError::TooLarge {
        width,
        height,
        max: MAX_TEXTURE_SIZE,
    };
    if width > MAX_TEXTURE_SIZE || height > MAX_TEXTURE_SIZE {
        return Err(too_large);
    }
    // Only overflows on targets with a 32-bit usize.
    let len = (width as usize)
        .checked_mul(height as usize)
        .and_then(|n| n.checked_mul(4))
        .ok_or(too_large)?;
    Ok((w, h, len))
}

impl Texture {
    fn from_level(base: Level) -> Self {
        let n = level_count(base.width(), base.height()) as usize;
        Self {
            base,
            mip_filter: MipFilter::Box,
            upper: (1..n).map(|_| OnceLock::new()).collect(),
        }
    }

    /// Creates an `Rgba8Unorm` texture from `width * height * 4` RGBA bytes, row `0`
    /// first. Takes ownership of `bytes` without copying.
    ///
    /// # Errors
    ///
    /// [`TextureError::ZeroSize`] if a side is zero, [`TextureError::TooLarge`]
    /// if a side exceeds [`MAX_TEXTURE_SIZE`], [`TextureError::SizeMismatch`]
    /// if `bytes.len() != width * height * 4` (checked in that order).
    pub fn from_rgba8(width: u32, height: u32, bytes: Vec<u8>) -> Result<Self, TextureError> {
        Self::from_rgba8_as(width, height, bytes, Format::Rgba8Unorm)
    }

    /// Creates an 8-bit texture (`Rgba8Unorm` or `Rgba8Srgb`) from RGBA bytes.
    ///
    /// # Errors
    ///
    /// As [`Texture::from_rgba8`], and [`TextureError::FormatMismatch`] for
    /// `Rgba32Float`.
    pub fn from_rgba8_as(
        width: u32,
        height: u32,
        bytes: Vec<u8>,
        format: Format,
    ) -> Result<Self, TextureError> {
        let (w, h, expected) = validate(width, height)?;
        if format == Format::Rgba32Float {
            return Err(TextureError::FormatMismatch(format));
        }
        if bytes.len() != expected {
            return Err(TextureError::SizeMismatch {
                expected,
                got: bytes.len(),
            });
        }
        Ok(Self::from_level(Level::new(
            w,
            h,
            format,
            Texels::Bytes(bytes.into_boxed_slice()),
        )))
    }

    /// Creates an `Rgba32Float` texture from `width * height * 4` floats (linear RGBA).
    ///
    /// # Errors
    ///
    /// As [`Texture::from_rgba8`] (the length counts floats), and
    /// [`TextureError::NonFinite`] if a value is NaN or infinite.
    pub fn from_rgba32f(width: u32, height: u32, texels: Vec<f32>) -> Result<Self, TextureError> {
        let (w, h, expected) = validate(width, height)?;
        if texels.len() != expected {
            return Err(TextureError::SizeMismatch {
                expected,
                got: texels.len(),
            });
        }
        if let Some(i) = texels.iter().position(|v| !v.is_finite()) {
            return Err(TextureError::NonFinite { index: i / 4 });
        }
        Ok(Self::from_level(Level::new(
            w,
            h,
            Format::Rgba32Float,
            Texels::Floats(texels.into_boxed_slice()),
        )))
    }

    /// A `w x h` test texture whose texels all differ in every channel over small sizes
    /// (tests of taps and filters compare paths on it).
    #[cfg(test)]
    pub(crate) fn test_pattern(w: u32, h: u32) -> Self {
        Self::from_fn(w, h, |x, y| {
            let v = (x * 73 + y * 151) ^ (x * y * 29);
            [v as u8, (v >> 3) as u8, (v * 7) as u8, (255 - v) as u8]
        })
        .expect("a valid test size")
    }

    /// Creates an `Rgba8Unorm` texture whose texel `(x, y)` is `f(x, y)`.
    ///
    /// `f` is called once per texel in storage order (row `0` first, `x`
    /// increasing within a row).
    ///
    /// # Errors
    ///
    /// [`TextureError::ZeroSize`] or [`TextureError::TooLarge`], as for
    /// [`Texture::from_rgba8`]; `f` is not called then.
    pub fn from_fn(
        width: u32,
        height: u32,
        mut f: impl FnMut(u32, u32) -> [u8; 4],
    ) -> Result<Self, TextureError> {
        let (_, _, len) = validate(width, height)?;
        let mut bytes = Vec::with_capacity(len);
        for y in 0..height {
            for x in 0..width {
                bytes.extend_from_slice(&f(x, y));
            }
        }
        Self::from_rgba8(width, height, bytes)
    }

    /// Returns the texture with another mip filter (levels above 0 not yet built).
    #[must_use]
    pub fn with_mip_filter(mut self, filter: MipFilter) -> Self {
        self.mip_filter = filter;
        self.upper = (0..self.upper.len()).map(|_| OnceLock::new()).collect();
        self
    }

    /// The downsampling filter of the pyramid.
    #[inline]
    #[must_use]
    pub fn mip_filter(&self) -> MipFilter {
        self.mip_filter
    }

    /// The texel format.
    #[inline]
    #[must_use]
    pub fn format(&self) -> Format {
        self.base.format()
    }

    /// Number of levels, `floor(log2(max(width, height))) + 1`.
    #[inline]
    #[must_use]
    pub fn level_count(&self) -> u32 {
        self.upper.len() as u32 + 1
    }

    /// Level `n` (clamped to the last level), built on first use from level `n - 1`.
    #[inline]
    #[must_use]
    pub fn level(&self, n: u32) -> &Level {
        // A one-level texture (1x1) clamps every `n` to level 0.
        let n = n.min(self.upper.len() as u32);
        if n == 0 {
            return &self.base;
        }
        let slot = &self.upper[n as usize - 1];
        if let Some(l) = slot.get() {
            return l;
        }
        self.build(n)
    }

    #[cold]
    fn build(&self, n: u32) -> &Level {
        let prev = self.level(n - 1);
        self.upper[n as usize - 1].get_or_init(|| downsample(prev, &self.mip_filter))
    }

    /// Level 0.
    #[inline]
    #[must_use]
    pub fn base(&self) -> &Level {
        &self.base
    }

    /// Levels built so far, level 0 included.
    #[must_use]
    pub fn levels_built(&self) -> u32 {
        1 + self.upper.iter().filter(|l| l.get().is_some()).count() as u32
    }

    /// Width in texels (at least 1).
    #[inline]
    #[must_use]
    pub fn width(&self) -> u32 {
        self.base.width()
    }

    /// Height in texels (at least 1).
    #[inline]
    #[must_use]
    pub fn height(&self) -> u32 {
        self.base.height()
    }

    /// The level-0 `s` (x) axis with its precomputed addressing constants.
    #[inline]
    #[must_use]
    pub fn axis_s(&self) -> Axis {
        self.base.axis_s()
    }

    /// The level-0 `t` (y) axis with its precomputed addressing constants.
    #[inline]
    #[must_use]
    pub fn axis_t(&self) -> Axis {
        self.base.axis_t()
    }

    /// The RGBA bytes of level-0 texel `(x, y)` (for `Rgba32Float`, the values encoded
    /// to UNORM8).
    ///
    /// # Panics
    ///
    /// If `x >= width` or `y >= height`. Use [`Texture::get`] for a
    /// non-panicking lookup.
    #[inline]
    #[must_use]
    pub fn texel(&self, x: u32, y: u32) -> [u8; 4] {
        assert!(
            x < self.width() && y < self.height(),
            "texel ({x}, {y}) out of range for a {}x{} texture",
            self.width(),
            self.height()
        );
        self.fetch(x, y)
    }

    /// The RGBA bytes of level-0 texel `(x, y)`, or `None` if out of range.
    #[inline]
    #[must_use]
    pub fn get(&self, x: u32, y: u32) -> Option<[u8; 4]> {
        (x < self.width() && y < self.height()).then(|| self.fetch(x, y))
    }

    /// Level-0 texel bytes for coordinates already wrapped into range.
    #[inline]
    #[must_use]
    pub(crate) fn fetch(&self, x: u32, y: u32) -> [u8; 4] {
        debug_assert!(x < self.width() && y < self.height());
        match self.base.texels() {
            Texels::Bytes(b) => Level::fetch_bytes(b, self.width(), x, y),
            Texels::Floats(_) => vec4_to_texel(self.base.texel_linear(x, y)),
        }
    }

    /// Level-0 texels as RGBA bytes, row `0` first (for hashing or PNG encoding);
    /// empty for `Rgba32Float`.
    #[inline]
    #[must_use]
    pub fn as_bytes(&self) -> &[u8] {
        self.base.bytes().unwrap_or(&[])
    }
}

impl fmt::Debug for Texture {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.debug_struct("Texture")
            .field("width", &self.width())
            .field("height", &self.height())
            .field("format", &self.format().name())
            .field("levels", &self.level_count())
            .finish_non_exhaustive()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn texel_of(x: u32, y: u32) -> [u8; 4] {
        [x as u8, y as u8, (x * 3 + y * 7) as u8, 255 - x as u8]
    }

    #[test]
    fn send_sync_debug() {
        fn assert_traits<T: Send + Sync + fmt::Debug + 'static>() {}
        assert_traits::<Texture>();
        assert_traits::<TextureError>();
    }

    #[test]
    fn from_rgba8_layout_is_row_major_row0_first() {
        let bytes: Vec<u8> = (0..3 * 2 * 4).map(|b| b as u8).collect();
        let tex = Texture::from_rgba8(3, 2, bytes.clone()).unwrap();
        assert_eq!((tex.width(), tex.height()), (3, 2));
        assert_eq!(tex.texel(0, 0), [0, 1, 2, 3]);
        assert_eq!(tex.texel(1, 0), [4, 5, 6, 7]);
        assert_eq!(tex.texel(2, 0), [8, 9, 10, 11]);
        assert_eq!(tex.texel(0, 1), [12, 13, 14, 15]);
        assert_eq!(tex.texel(2, 1), [20, 21, 22, 23]);
        assert_eq!(tex.as_bytes(), &bytes[..]);
    }

    #[test]
    fn from_fn_calls_in_storage_order() {
        let mut calls = Vec::new();
        let tex = Texture::from_fn(5, 3, |x, y| {
            calls.push((x, y));
            texel_of(x, y)
        })
        .unwrap();
        let want: Vec<(u32, u32)> = (0..3).flat_map(|y| (0..5).map(move |x| (x, y))).collect();
        assert_eq!(calls, want);
        for y in 0..3 {
            for x in 0..5 {
                assert_eq!(tex.texel(x, y), texel_of(x, y));
                assert_eq!(tex.get(x, y), Some(texel_of(x, y)));
            }
        }
        let expected_bytes: Vec<u8> = want.iter().flat_map(|&(x, y)| texel_of(x, y)).collect();
        assert_eq!(tex.as_bytes(), &expected_bytes[..]);
        assert_eq!(tex, Texture::from_rgba8(5, 3, expected_bytes).unwrap());
    }

    #[test]
    fn axes_are_precomputed() {
        let tex = Texture::from_fn(8, 6, texel_of).unwrap();
        assert_eq!(tex.axis_s().size(), 8);
        assert!(tex.axis_s().is_pot());
        assert_eq!(tex.axis_t().size(), 6);
        assert!(!tex.axis_t().is_pot());
    }

    #[test]
    fn zero_size_errors() {
        assert_eq!(
            Texture::from_rgba8(0, 4, vec![]).unwrap_err(),
            TextureError::ZeroSize {
                width: 0,
                height: 4
            }
        );
        assert_eq!(
            Texture::from_rgba8(4, 0, vec![]).unwrap_err(),
            TextureError::ZeroSize {
                width: 4,
                height: 0
            }
        );
        let mut called = false;
        let err = Texture::from_fn(0, 0, |_, _| {
            called = true;
            [0; 4]
        })
        .unwrap_err();
        assert_eq!(
            err,
            TextureError::ZeroSize {
                width: 0,
                height: 0
            }
        );
        assert!(!called);
    }

    #[test]
    fn too_large_errors_before_length_check() {
        assert_eq!(
            Texture::from_rgba8(MAX_TEXTURE_SIZE + 1, 1, vec![]).unwrap_err(),
            TextureError::TooLarge {
                width: 32769,
                height: 1,
                max: 32768
            }
        );
        assert_eq!(
            Texture::from_fn(1, u32::MAX, |_, _| [0; 4]).unwrap_err(),
            TextureError::TooLarge {
                width: 1,
                height: u32::MAX,
                max: 32768
            }
        );
        // Exactly the limit is accepted by validation (length then mismatches).
        assert_eq!(
            Texture::from_rgba8(MAX_TEXTURE_SIZE, 1, vec![]).unwrap_err(),
            TextureError::SizeMismatch {
                expected: 32768 * 4,
                got: 0
            }
        );
    }

    #[test]
    fn size_mismatch_errors() {
        assert_eq!(
            Texture::from_rgba8(2, 2, vec![0; 15]).unwrap_err(),
            TextureError::SizeMismatch {
                expected: 16,
                got: 15
            }
        );
        assert_eq!(
            Texture::from_rgba8(2, 2, vec![0; 17]).unwrap_err(),
            TextureError::SizeMismatch {
                expected: 16,
                got: 17
            }
        );
        let msg = Texture::from_rgba8(2, 2, vec![0; 3])
            .unwrap_err()
            .to_string();
        assert_eq!(msg, "texel data has 3 bytes, expected 16");
    }

    #[test]
    fn get_out_of_range_is_none() {
        let tex = Texture::from_fn(3, 2, texel_of).unwrap();
        assert_eq!(tex.get(3, 0), None);
        assert_eq!(tex.get(0, 2), None);
        assert_eq!(tex.get(u32::MAX, u32::MAX), None);
    }

    #[test]
    #[should_panic(expected = "out of range")]
    fn texel_panics_out_of_range_x() {
        let tex = Texture::from_fn(3, 2, texel_of).unwrap();
        // (3, 0) would alias (0, 1) in storage; must still panic.
        let _ = tex.texel(3, 0);
    }

    #[test]
    #[should_panic(expected = "out of range")]
    fn texel_panics_out_of_range_y() {
        let tex = Texture::from_fn(3, 2, texel_of).unwrap();
        let _ = tex.texel(0, 2);
    }

    #[test]
    fn level_of_a_one_level_texture_clamps_to_level_0() {
        let tex = Texture::from_fn(1, 1, texel_of).unwrap();
        assert_eq!(tex.level_count(), 1);
        for n in [0, 1, 7, u32::MAX] {
            assert_eq!(tex.level(n).width(), 1);
        }
        let tex = Texture::from_fn(4, 1, texel_of).unwrap();
        assert_eq!(tex.level(u32::MAX).width(), 1);
    }

    #[test]
    fn debug_does_not_dump_texels() {
        let tex = Texture::from_fn(64, 64, |_, _| [171, 171, 171, 171]).unwrap();
        let s = format!("{tex:?}");
        assert_eq!(
            s,
            r#"Texture { width: 64, height: 64, format: "rgba8-unorm", levels: 7, .. }"#
        );
    }
}
