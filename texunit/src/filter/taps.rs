//! Linear-filter taps along one axis: `i0 = floor(u - 0.5)`, `i1 = i0 + 1` and
//! the truncated sub-texel weight `alpha` (Vulkan "Linear Filtering").

use crate::address::floor_to_i64;
use crate::sampler::clamp_sub_texel_bits;

/// The two taps of a linear filter along one axis.
///
/// The weights are `(2^bits - alpha) / 2^bits` for `i0` and
/// `alpha / 2^bits` for `i0 + 1`.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub struct LinearTaps {
    /// `floor(u - 0.5)` (unwrapped).
    pub i0: i64,
    /// `floor(frac(u - 0.5) * 2^bits)`, in `0..2^bits`.
    pub alpha: u32,
}

/// Computes the linear taps for texel-space coordinate `u` with `bits`
/// sub-texel fraction bits (clamped to
/// [`MAX_SUB_TEXEL_BITS`](crate::sampler::MAX_SUB_TEXEL_BITS)).
///
/// Works in fixed point with `bits + 1` fraction bits, so the half-texel
/// offset is subtracted exactly: the result is exact (no rounding of
/// `u - 0.5`) for `|u| < 2^53`. NaN behaves like `u = 0` (`i0 = -1`,
/// `alpha = 2^bits / 2`); infinities saturate. Never panics.
#[inline]
#[must_use]
pub fn linear_taps(u: f32, bits: u8) -> LinearTaps {
    let bits = u32::from(clamp_sub_texel_bits(bits));
    let shift = bits + 1;
    // Multiplying by a power of two is exact (no overflow below 2^119).
    let fixed = floor_to_i64(u * (1u32 << shift) as f32).saturating_sub(1i64 << bits);
    LinearTaps {
        i0: fixed >> shift,
        // In 0..2^bits after dropping the extra half bit.
        alpha: ((fixed & ((1i64 << shift) - 1)) >> 1) as u32,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Reference in f64 (exact for these inputs): floor(u - 0.5) and
    /// floor(frac(u - 0.5) * 2^bits).
    fn reference(u: f32, bits: u8) -> LinearTaps {
        let x = f64::from(u) - 0.5;
        let i0 = x.floor();
        let alpha = ((x - i0) * f64::from(1u32 << bits)).floor();
        LinearTaps {
            i0: i0 as i64,
            alpha: alpha as u32,
        }
    }

    #[test]
    fn matches_reference_on_a_fine_grid() {
        for bits in 0..=8u8 {
            let mut u = -40.0f32;
            while u < 40.0 {
                assert_eq!(
                    linear_taps(u, bits),
                    reference(u, bits),
                    "u = {u}, bits = {bits}"
                );
                u += 1.0 / 512.0 + 1.0 / 8192.0;
            }
        }
    }

    #[test]
    fn texel_centres_and_edges() {
        // u = k + 0.5 is texel k's centre: full weight on i0 = k.
        for k in -5..5i64 {
            let t = linear_taps(k as f32 + 0.5, 8);
            assert_eq!(t, LinearTaps { i0: k, alpha: 0 });
        }
        // u = k (texel edge) is halfway between k - 1 and k.
        for k in -5..5i64 {
            let t = linear_taps(k as f32, 8);
            assert_eq!(
                t,
                LinearTaps {
                    i0: k - 1,
                    alpha: 128
                }
            );
        }
    }

    #[test]
    fn alpha_is_truncated_to_sub_texel_bits() {
        // bits = 1: alpha is 0 or 1 (weight 0 or 0.5).
        for (frac, want) in [
            (0.0, 0),
            (0.3, 0),
            (0.499, 0),
            (0.5, 1),
            (0.7, 1),
            (0.999, 1),
        ] {
            let t = linear_taps(3.5 + frac, 1);
            assert_eq!(t, LinearTaps { i0: 3, alpha: want }, "frac = {frac}");
        }
        // bits = 0: alpha is always 0.
        for frac in [0.0, 0.25, 0.5, 0.75, 0.999] {
            assert_eq!(linear_taps(3.5 + frac, 0), LinearTaps { i0: 3, alpha: 0 });
        }
        // bits = 8: 1/256 steps, truncated not rounded.
        assert_eq!(linear_taps(0.5 + 3.0 / 256.0, 8).alpha, 3);
        assert_eq!(linear_taps(0.5 + 3.9 / 256.0, 8).alpha, 3);
        assert_eq!(
            linear_taps(0.5 + 255.5 / 256.0, 8),
            LinearTaps { i0: 0, alpha: 255 }
        );
        // Out-of-range bit counts clamp to 8.
        assert_eq!(linear_taps(0.5 + 3.9 / 256.0, 200).alpha, 3);
    }

    #[test]
    fn exact_for_large_coordinates() {
        // 1e6 * 4096 is an integer: halfway between u - 1 and u.
        let u = 1e6f32 * 4096.0;
        assert_eq!(
            linear_taps(u, 8),
            LinearTaps {
                i0: 4_096_000_000 - 1,
                alpha: 128
            }
        );
        assert_eq!(
            linear_taps(-u, 8),
            LinearTaps {
                i0: -4_096_000_000 - 1,
                alpha: 128
            }
        );
    }

    #[test]
    fn nan_behaves_like_zero_and_infinities_saturate() {
        for bits in [0u8, 1, 4, 8] {
            assert_eq!(linear_taps(f32::NAN, bits), linear_taps(0.0, bits));
            let hi = linear_taps(f32::INFINITY, bits);
            assert!(hi.i0 > 0 && hi.alpha < 1 << bits);
            let lo = linear_taps(f32::NEG_INFINITY, bits);
            assert!(lo.i0 < 0 && lo.alpha < 1 << bits);
        }
        assert_eq!(linear_taps(f32::NAN, 8), LinearTaps { i0: -1, alpha: 128 });
    }
}
