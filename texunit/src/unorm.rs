//! UNORM8 <-> `f32` conversion of RGBA texels.
//!
//! A byte `b` decodes to `b as f32 / 255.0` (correctly rounded), so that
//! [`encode_unorm8`] (`(x * 255 + 0.5) as u8`) round-trips every byte.

use glam::Vec4;

/// Scale between UNORM8 integers and `[0, 1]`.
pub const UNORM8_SCALE: f32 = 255.0;

/// Texel bytes as integer-valued floats `0.0..=255.0` (R, G, B, A).
#[inline]
#[must_use]
pub fn texel_to_vec4_raw(texel: [u8; 4]) -> Vec4 {
    Vec4::new(
        f32::from(texel[0]),
        f32::from(texel[1]),
        f32::from(texel[2]),
        f32::from(texel[3]),
    )
}

/// Texel bytes decoded to `[0, 1]`: `byte as f32 / 255.0` per channel.
#[inline]
#[must_use]
pub fn texel_to_vec4(texel: [u8; 4]) -> Vec4 {
    texel_to_vec4_raw(texel) / UNORM8_SCALE
}

/// Encodes one `[0, 1]` value to a byte: `(clamp(x, 0, 1) * 255 + 0.5) as u8`;
/// NaN encodes to `0`.
#[inline]
#[must_use]
pub fn encode_unorm8(x: f32) -> u8 {
    // `as u8` saturates (negative -> 0, above 255 -> 255) and maps NaN to 0.
    (x * UNORM8_SCALE + 0.5) as u8
}

/// Encodes a `[0, 1]` colour to RGBA bytes with [`encode_unorm8`] per channel.
#[inline]
#[must_use]
pub fn vec4_to_texel(v: Vec4) -> [u8; 4] {
    [
        encode_unorm8(v.x),
        encode_unorm8(v.y),
        encode_unorm8(v.z),
        encode_unorm8(v.w),
    ]
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn decode_matches_scalar_division_and_round_trips() {
        for b in 0..=255u8 {
            let v = texel_to_vec4([b, 255 - b, b / 2, b]);
            assert_eq!(v.x, f32::from(b) / 255.0);
            assert_eq!(v.y, f32::from(255 - b) / 255.0);
            assert_eq!(encode_unorm8(v.x), b);
            assert_eq!(((v.x * 255.0 + 0.5) as u8), b);
            assert_eq!(vec4_to_texel(v), [b, 255 - b, b / 2, b]);
        }
        assert_eq!(
            texel_to_vec4([0, 255, 0, 255]),
            Vec4::new(0.0, 1.0, 0.0, 1.0)
        );
        assert_eq!(
            texel_to_vec4_raw([1, 2, 3, 250]),
            Vec4::new(1.0, 2.0, 3.0, 250.0)
        );
    }

    #[test]
    fn encode_clamps_and_handles_nan() {
        assert_eq!(encode_unorm8(-0.5), 0);
        assert_eq!(encode_unorm8(1.5), 255);
        assert_eq!(encode_unorm8(f32::INFINITY), 255);
        assert_eq!(encode_unorm8(f32::NEG_INFINITY), 0);
        assert_eq!(encode_unorm8(f32::NAN), 0);
        assert_eq!(encode_unorm8(0.5), 128);
    }
}
