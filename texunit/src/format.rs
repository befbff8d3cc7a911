//! Texel formats and the sRGB transfer function.
//!
//! 8-bit formats are stored as bytes; `Rgba8Srgb` texels are decoded to linear
//! light on fetch, before any filtering (as GPUs do), through a 256-entry table.
//! `Rgba32Float` texels are stored and filtered as `f32`.

use std::sync::OnceLock;

/// How the texels of a [`Texture`](crate::Texture) are stored and interpreted.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash)]
pub enum Format {
    /// 8 bits per channel, `byte / 255`, filtered as stored (`VK_FORMAT_R8G8B8A8_UNORM`).
    #[default]
    Rgba8Unorm,
    /// 8 bits per channel, R, G, B sRGB-encoded, alpha linear; decoded to linear before
    /// filtering (`VK_FORMAT_R8G8B8A8_SRGB`).
    Rgba8Srgb,
    /// 32-bit float per channel (`VK_FORMAT_R32G32B32A32_SFLOAT`).
    Rgba32Float,
}

impl Format {
    /// Bytes per texel in memory (what the cache model charges).
    #[inline]
    #[must_use]
    pub const fn bytes_per_texel(self) -> u32 {
        match self {
            Self::Rgba8Unorm | Self::Rgba8Srgb => 4,
            Self::Rgba32Float => 16,
        }
    }

    /// Name as in the CLI and the stats (`rgba8-unorm`, `rgba8-srgb`, `rgba32f`).
    #[inline]
    #[must_use]
    pub const fn name(self) -> &'static str {
        match self {
            Self::Rgba8Unorm => "rgba8-unorm",
            Self::Rgba8Srgb => "rgba8-srgb",
            Self::Rgba32Float => "rgba32f",
        }
    }
}

/// The sRGB EOTF: encoded value in `[0, 1]` to linear light (IEC 61966-2-1), in `f64`.
#[inline]
#[must_use]
pub fn srgb_to_linear(c: f64) -> f64 {
    if c <= 0.04045 {
        c / 12.92
    } else {
        ((c + 0.055) / 1.055).powf(2.4)
    }
}

/// The inverse of [`srgb_to_linear`]: linear light in `[0, 1]` to the encoded value.
#[inline]
#[must_use]
pub fn linear_to_srgb(l: f64) -> f64 {
    if l <= 0.003_130_8 {
        l * 12.92
    } else {
        1.055 * l.powf(1.0 / 2.4) - 0.055
    }
}

/// Linear value of each sRGB byte, correctly rounded to `f32`.
#[must_use]
pub fn srgb_decode_table() -> &'static [f32; 256] {
    static TABLE: OnceLock<[f32; 256]> = OnceLock::new();
    TABLE.get_or_init(|| core::array::from_fn(|b| srgb_to_linear(b as f64 / 255.0) as f32))
}

/// Encodes a linear value to the nearest sRGB byte (NaN and negatives give 0, values
/// above 1 give 255).
#[inline]
#[must_use]
pub fn encode_srgb8(l: f32) -> u8 {
    if l.is_nan() || l <= 0.0 {
        return 0;
    }
    if l >= 1.0 {
        return 255;
    }
    (linear_to_srgb(f64::from(l)) * 255.0).round() as u8
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn srgb_round_trips_every_byte() {
        let t = srgb_decode_table();
        assert_eq!(t[0], 0.0);
        assert_eq!(t[255], 1.0);
        for b in 0..=255u8 {
            assert_eq!(encode_srgb8(t[b as usize]), b, "byte {b}");
        }
        // Strictly increasing.
        assert!(t.windows(2).all(|w| w[0] < w[1]));
    }

    #[test]
    fn srgb_known_values() {
        // 0.5 linear encodes to 187.5 -> 188; mid-grey byte 128 is ~0.2158 linear.
        assert_eq!(encode_srgb8(0.5), 188);
        assert!((srgb_decode_table()[128] - 0.215_860_5).abs() < 1e-6);
        // The linear segment.
        assert!((srgb_to_linear(0.04) - 0.04 / 12.92).abs() < 1e-15);
        assert_eq!(encode_srgb8(f32::NAN), 0);
        assert_eq!(encode_srgb8(-1.0), 0);
        assert_eq!(encode_srgb8(7.0), 255);
    }

    #[test]
    fn bytes_per_texel() {
        assert_eq!(Format::Rgba8Unorm.bytes_per_texel(), 4);
        assert_eq!(Format::Rgba8Srgb.bytes_per_texel(), 4);
        assert_eq!(Format::Rgba32Float.bytes_per_texel(), 16);
    }
}
