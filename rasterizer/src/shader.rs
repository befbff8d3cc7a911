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

    /// Whether the renderer should hand quads over in pairs ([`QuadShader::shade_pair`]
    /// overlaps the two); else one at a time.
    const PAIRS: bool = false;

    /// Shades one quad. Colours of lanes outside `quad.mask` are ignored.
    fn shade(&self, quad: &Quad<N>, local: &mut Self::Local) -> [Vec4; 4];

    /// Shades two quads, `quads[0]` first: the same colours (and `local` updates, in
    /// that order) as two [`QuadShader::shade`] calls. The renderer hands a block's
    /// quads over in pairs so that a shader whose work per quad is one long chain of
    /// dependent steps can overlap the two chains.
    #[inline]
    fn shade_pair(&self, quads: [&Quad<N>; 2], local: &mut Self::Local) -> [[Vec4; 4]; 2] {
        let first = self.shade(quads[0], local);
        [first, self.shade(quads[1], local)]
    }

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

/// [`to_rgba8`] of a row of colours, bit for bit, into `dst` (same length): one
/// channel at a time over the flat arrays, which the compiler vectorizes 8-wide.
///
/// # Panics
/// When the lengths differ (a caller bug).
#[inline]
pub fn to_rgba8_row(src: &[[f32; 4]], dst: &mut [[u8; 4]]) {
    assert_eq!(src.len(), dst.len());
    for (d, &x) in dst.as_flattened_mut().iter_mut().zip(src.as_flattened()) {
        // `x >= 0` is false for NaN: NaN and negatives become 0 in one select (`-0.0`
        // stays, and `-0.0·255 + 2^23` is `2^23` all the same); `x` is then a number.
        let x = if x >= 0.0 { x } else { 0.0 };
        let x = if x <= 1.0 { x } else { 1.0 };
        *d = (x * 255.0 + 8_388_608.0).to_bits() as u8;
    }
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

    #[test]
    fn row_conversion_matches_per_colour_conversion() {
        let special = [
            0.0,
            -0.0,
            1.0,
            -1.0,
            0.5,
            1.5,
            f32::NAN,
            -f32::NAN,
            f32::INFINITY,
            f32::NEG_INFINITY,
            f32::MIN_POSITIVE,
            1e-40,
            0.5 / 255.0,
            1.5 / 255.0,
            254.5 / 255.0,
            1.0 - f32::EPSILON,
            1.0 + f32::EPSILON,
        ];
        let mut values: Vec<f32> = special.to_vec();
        // Every 2^-16 step of [-0.25, 1.25], and the neighbours of each rounding tie.
        values.extend((0..98_304).map(|i| i as f32 / 65_536.0 - 0.25));
        for k in 0..256 {
            let tie = (k as f32 + 0.5) / 255.0;
            values.extend([
                tie,
                f32::from_bits(tie.to_bits() + 1),
                f32::from_bits(tie.to_bits() - 1),
            ]);
        }
        for chunk in values.chunks(4 * 37) {
            let src: Vec<[f32; 4]> = chunk
                .chunks(4)
                .map(|c| std::array::from_fn(|i| c[i % c.len()]))
                .collect();
            let mut dst = vec![[0; 4]; src.len()];
            to_rgba8_row(&src, &mut dst);
            for (s, d) in src.iter().zip(&dst) {
                assert_eq!(*d, to_rgba8(Vec4::from_array(*s)), "{s:?}");
            }
        }
    }
}
