//! RGBA8 UNORM textures (level 0), row-major, row `0` at `t` near `0`.

use core::fmt;
use core::num::NonZeroU32;

use crate::address::Axis;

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
    /// The byte buffer is not `width * height * 4` bytes long.
    #[error("texel data has {got} bytes, expected {expected}")]
    SizeMismatch {
        /// `width * height * 4`.
        expected: usize,
        /// Length of the given buffer.
        got: usize,
    },
}

/// An RGBA8 UNORM texture, level 0 only.
///
/// Texels are stored row-major, 4 bytes each (R, G, B, A), row `0` first;
/// texel `(x, y)` covers texture coordinates
/// `[x / width, (x + 1) / width) x [y / height, (y + 1) / height)`.
///
/// Immutable after creation, so it is `Send + Sync` and can be shared by
/// render threads. `Debug` prints the size only, never the texels.
#[derive(Clone, PartialEq, Eq)]
pub struct Texture {
    axis_s: Axis,
    axis_t: Axis,
    bytes: Vec<u8>,
}

/// Validates a size and returns its axes and byte length.
fn validate(width: u32, height: u32) -> Result<(Axis, Axis, usize), TextureError> {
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
    Ok((Axis::new(w), Axis::new(h), len))
}

impl Texture {
    /// Creates a texture from `width * height * 4` RGBA bytes, row `0` first.
    ///
    /// Takes ownership of `bytes` without copying.
    ///
    /// # Errors
    ///
    /// [`TextureError::ZeroSize`] if a side is zero, [`TextureError::TooLarge`]
    /// if a side exceeds [`MAX_TEXTURE_SIZE`], [`TextureError::SizeMismatch`]
    /// if `bytes.len() != width * height * 4` (checked in that order).
    pub fn from_rgba8(width: u32, height: u32, bytes: Vec<u8>) -> Result<Self, TextureError> {
        let (axis_s, axis_t, expected) = validate(width, height)?;
        if bytes.len() != expected {
            return Err(TextureError::SizeMismatch {
                expected,
                got: bytes.len(),
            });
        }
        Ok(Self {
            axis_s,
            axis_t,
            bytes,
        })
    }

    /// Creates a texture whose texel `(x, y)` is `f(x, y)`.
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
        let (axis_s, axis_t, len) = validate(width, height)?;
        let mut bytes = Vec::with_capacity(len);
        for y in 0..height {
            for x in 0..width {
                bytes.extend_from_slice(&f(x, y));
            }
        }
        Ok(Self {
            axis_s,
            axis_t,
            bytes,
        })
    }

    /// Width in texels (at least 1).
    #[inline]
    #[must_use]
    pub fn width(&self) -> u32 {
        self.axis_s.size()
    }

    /// Height in texels (at least 1).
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

    /// The RGBA bytes of texel `(x, y)`.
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

    /// The RGBA bytes of texel `(x, y)`, or `None` if out of range.
    #[inline]
    #[must_use]
    pub fn get(&self, x: u32, y: u32) -> Option<[u8; 4]> {
        (x < self.width() && y < self.height()).then(|| self.fetch(x, y))
    }

    /// Texel fetch for coordinates already wrapped into range (hot path).
    ///
    /// Out-of-range coordinates are a bug in the caller: they trip a debug
    /// assertion, and in release builds either read another in-bounds texel or
    /// panic on the slice bound (never undefined behaviour).
    #[inline]
    #[must_use]
    pub(crate) fn fetch(&self, x: u32, y: u32) -> [u8; 4] {
        debug_assert!(x < self.width() && y < self.height());
        let i = (y as usize * self.width() as usize + x as usize) * 4;
        let b = &self.bytes[i..i + 4];
        [b[0], b[1], b[2], b[3]]
    }

    /// All texels as RGBA bytes, row `0` first (for hashing or PNG encoding).
    #[inline]
    #[must_use]
    pub fn as_bytes(&self) -> &[u8] {
        &self.bytes
    }
}

impl fmt::Debug for Texture {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.debug_struct("Texture")
            .field("width", &self.width())
            .field("height", &self.height())
            .field("format", &"RGBA8_UNORM")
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
    fn debug_does_not_dump_texels() {
        let tex = Texture::from_fn(64, 64, |_, _| [171, 171, 171, 171]).unwrap();
        let s = format!("{tex:?}");
        assert_eq!(
            s,
            r#"Texture { width: 64, height: 64, format: "RGBA8_UNORM", .. }"#
        );
    }
}
