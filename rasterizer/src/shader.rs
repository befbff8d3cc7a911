//! The shading interface: one call per 2x2 quad.

use glam::Vec4;

use crate::quad::Quad;

/// A quad shader: receives a whole [`Quad`] (four pixels' attributes and the live mask)
/// and returns four colours (RGBA, nominally in `[0, 1]`).
///
/// The renderer is generic over the shader type, so the call is static and inlined; pick
/// the concrete shader (filter, counters on or off) once per draw with a `match`.
///
/// `Local` is per-task state (statistics counters, scratch): every tile gets a fresh
/// `Local::default()`, and the per-tile values are combined with [`QuadShader::merge`]
/// at the end of the frame. Merging must be associative and commutative (sums of
/// integers are), so totals do not depend on the thread count.
pub trait QuadShader<const N: usize>: Sync {
    /// Per-task state.
    type Local: Default + Send;

    /// Shades one quad. Colours of lanes outside `quad.mask` are ignored.
    fn shade(&self, quad: &Quad<N>, local: &mut Self::Local) -> [Vec4; 4];

    /// Adds `part` into `total`.
    fn merge(total: &mut Self::Local, part: Self::Local);
}

/// Converts a colour in `[0, 1]` to RGBA8, rounding to nearest (ties to even); values
/// outside are clamped and NaN becomes 0.
///
/// Adding `2^23` to a value in `[0, 255]` leaves its rounded integer in the low
/// mantissa bits, so the conversion is four adds and masks, no float-to-int casts.
#[inline]
#[must_use]
pub fn to_rgba8(c: Vec4) -> [u8; 4] {
    let c = Vec4::select(c.is_nan_mask(), Vec4::ZERO, c);
    let v = c.clamp(Vec4::ZERO, Vec4::ONE) * 255.0 + Vec4::splat(8_388_608.0);
    v.to_array().map(|x| x.to_bits() as u8)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn rgba8_round_trips_every_byte() {
        for b in 0..=255u8 {
            let f = f32::from(b) / 255.0;
            assert_eq!(to_rgba8(Vec4::splat(f)), [b; 4]);
        }
        assert_eq!(
            to_rgba8(Vec4::new(-1.0, 2.0, f32::NAN, 0.5)),
            [0, 255, 0, 128]
        );
    }
}
