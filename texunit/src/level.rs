//! One mip level: its size, addressing constants and texels.

use core::fmt;
use core::num::NonZeroU32;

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
