//! Texel addressing: from texel-space `f32` coordinates to in-range integer
//! texel indices (Vulkan "Wrapping Operation").
//!
//! Integer texel coordinates are `i64`, so `floor(s * size)` is exact for every
//! finite coordinate with `|s * size| < 2^63` (e.g. `s = ±1e6` on a
//! 32768-texel axis) and saturates beyond; nothing here can overflow or panic.
//!
//! NaN coordinates: [`floor_to_i64`] maps NaN to `0`, so a NaN coordinate
//! addresses exactly like the coordinate `0.0`.

use core::num::NonZeroU32;

use crate::sampler::Wrap;

/// `floor(u)` as an integer texel coordinate, defined for every `f32`.
///
/// Exact for `|u| < 2^63`; `+inf` and larger values give `i64::MAX`, `-inf`
/// and smaller give `i64::MIN`; NaN gives `0`.
///
/// Uses truncation and a compare instead of `f32::floor`, which is a libm
/// call on baseline x86-64.
#[inline]
#[must_use]
pub fn floor_to_i64(u: f32) -> i64 {
    // Saturating truncation toward zero (NaN -> 0). `trunc(u)` is representable
    // as `f32`, so `i as f32` is exact and the comparison detects the negative
    // non-integer case.
    let i = u as i64;
    i.saturating_sub(i64::from((i as f32) > u))
}

/// Repeat wrap: `i mod size` (euclidean, result in `0..size`).
///
/// Returns `0` when `size == 0`. In-range indices skip the division.
#[inline]
#[must_use]
pub fn repeat(i: i64, size: u32) -> u32 {
    if (i as u64) < u64::from(size) {
        i as u32
    } else if size == 0 {
        0
    } else {
        // Result is in 0..size, fits u32.
        i.rem_euclid(i64::from(size)) as u32
    }
}

/// Repeat wrap for a power-of-two `size`: `i & (size - 1)`.
///
/// Equals [`repeat`] when `size` is a power of two. For other sizes the result
/// is still in `0..size` (but not `i mod size`); `size == 0` returns `0`.
#[inline]
#[must_use]
pub fn repeat_pot(i: i64, size: u32) -> u32 {
    (i & i64::from(size.saturating_sub(1))) as u32
}

/// Clamp-to-edge wrap: `clamp(i, 0, size - 1)`; `size == 0` returns `0`.
#[inline]
#[must_use]
pub fn clamp_to_edge(i: i64, size: u32) -> u32 {
    i.clamp(0, i64::from(size.saturating_sub(1))) as u32
}

/// Index returned by the wrap functions for a texel outside the texture under
/// [`Wrap::ClampToBorder`]: the fetch reads the border colour instead of memory.
pub const BORDER: u32 = u32::MAX;

/// `mirror(n) = n` for `n >= 0`, else `-(1 + n)` (Vulkan "Wrapping Operation").
#[inline]
#[must_use]
pub const fn mirror(n: i64) -> i64 {
    if n >= 0 {
        n
    } else {
        -(1 + n)
    }
}

/// Mirrored repeat: `(size - 1) - mirror((i mod 2 size) - size)`, in `0..size`.
///
/// Returns `0` when `size == 0`.
#[inline]
#[must_use]
pub fn mirrored_repeat(i: i64, size: u32) -> u32 {
    if size == 0 {
        return 0;
    }
    let n = i64::from(size);
    let t = i.rem_euclid(2 * n);
    (n - 1 - mirror(t - n)) as u32
}

/// Clamp to border: in-range indices as they are, anything else [`BORDER`].
#[inline]
#[must_use]
pub fn clamp_to_border(i: i64, size: u32) -> u32 {
    if (i as u64) < u64::from(size) {
        i as u32
    } else {
        BORDER
    }
}

/// Mirror clamp to edge: `clamp(mirror(i), 0, size - 1)`.
#[inline]
#[must_use]
pub fn mirror_clamp_to_edge(i: i64, size: u32) -> u32 {
    clamp_to_edge(mirror(i), size)
}

/// Applies `mode` to integer texel coordinate `i` on an axis of `size` texels.
///
/// Result is in `0..size` (`0` when `size == 0`), or [`BORDER`] for
/// [`Wrap::ClampToBorder`] outside the texture. Prefer [`Axis::wrap`] in per-pixel
/// code: it knows whether the size is a power of two.
#[inline]
#[must_use]
pub fn wrap(mode: Wrap, i: i64, size: u32) -> u32 {
    match mode {
        Wrap::Repeat => repeat(i, size),
        Wrap::MirroredRepeat => mirrored_repeat(i, size),
        Wrap::ClampToEdge => clamp_to_edge(i, size),
        Wrap::ClampToBorder => clamp_to_border(i, size),
        Wrap::MirrorClampToEdge => mirror_clamp_to_edge(i, size),
    }
}

/// One texture axis with its addressing constants precomputed (once per
/// texture), so [`Axis::wrap`] is a mask for power-of-two `Repeat`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Axis {
    size: u32,
    last: u32,
    pot: bool,
    size_f: f32,
    /// `1 / size` rounded (exact for a power of two).
    inv_size_f: f32,
}

// `size_f` is an exact copy of `size` and `inv_size_f` a function of it, never NaN,
// so equality is total.
impl Eq for Axis {}

impl Axis {
    /// An axis of `size` texels.
    #[inline]
    #[must_use]
    pub const fn new(size: NonZeroU32) -> Self {
        let size = size.get();
        Self {
            size,
            last: size - 1,
            pot: size.is_power_of_two(),
            size_f: size as f32,
            inv_size_f: 1.0 / size as f32,
        }
    }

    /// Number of texels along the axis (at least 1).
    #[inline]
    #[must_use]
    pub const fn size(self) -> u32 {
        self.size
    }

    /// Number of texels as `f32` (exact for sizes up to `2^24`).
    #[inline]
    #[must_use]
    pub const fn size_f32(self) -> f32 {
        self.size_f
    }

    /// `1.0 / self.size_f32()`, precomputed (the same rounded value).
    #[inline]
    #[must_use]
    pub const fn inv_size_f32(self) -> f32 {
        self.inv_size_f
    }

    /// Whether the size is a power of two.
    #[inline]
    #[must_use]
    pub const fn is_pot(self) -> bool {
        self.pot
    }

    /// Applies `mode` to integer texel coordinate `i`; result in `0..size`.
    #[inline]
    #[must_use]
    pub fn wrap(self, mode: Wrap, i: i64) -> u32 {
        match mode {
            Wrap::Repeat => {
                if self.pot {
                    (i & i64::from(self.last)) as u32
                } else {
                    repeat(i, self.size)
                }
            }
            Wrap::ClampToEdge => i.clamp(0, i64::from(self.last)) as u32,
            other => wrap(other, i, self.size),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn axis(size: u32) -> Axis {
        Axis::new(NonZeroU32::new(size).unwrap())
    }

    /// Reference wrap in i128 arithmetic.
    fn reference(mode: Wrap, i: i64, size: u32) -> u32 {
        let (i, n) = (i128::from(i), i128::from(size));
        match mode {
            Wrap::Repeat => (((i % n) + n) % n) as u32,
            Wrap::ClampToEdge => i.clamp(0, n - 1) as u32,
            Wrap::MirroredRepeat => {
                let t = ((i % (2 * n)) + 2 * n) % (2 * n);
                if t < n {
                    t as u32
                } else {
                    (2 * n - 1 - t) as u32
                }
            }
            Wrap::ClampToBorder => {
                if (0..n).contains(&i) {
                    i as u32
                } else {
                    BORDER
                }
            }
            Wrap::MirrorClampToEdge => {
                let m = if i >= 0 { i } else { -1 - i };
                m.min(n - 1) as u32
            }
        }
    }

    const MODES: [Wrap; 5] = [
        Wrap::Repeat,
        Wrap::MirroredRepeat,
        Wrap::ClampToEdge,
        Wrap::ClampToBorder,
        Wrap::MirrorClampToEdge,
    ];

    #[test]
    fn floor_exact_values() {
        assert_eq!(floor_to_i64(0.0), 0);
        assert_eq!(floor_to_i64(-0.0), 0);
        assert_eq!(floor_to_i64(0.5), 0);
        assert_eq!(floor_to_i64(0.999_999_94), 0);
        assert_eq!(floor_to_i64(1.0), 1);
        assert_eq!(floor_to_i64(-0.5), -1);
        assert_eq!(floor_to_i64(-1.0), -1);
        assert_eq!(floor_to_i64(-1.000_000_1), -2);
        assert_eq!(floor_to_i64(-1e-30), -1);
        assert_eq!(floor_to_i64(8_388_607.5), 8_388_607);
        assert_eq!(floor_to_i64(-8_388_607.5), -8_388_608);
        // s = ±1e6 on a 32768 axis: exact integer product.
        assert_eq!(floor_to_i64(1e6 * 32768.0), 32_768_000_000);
        assert_eq!(floor_to_i64(-1e6 * 32768.0), -32_768_000_000);
    }

    #[test]
    fn floor_matches_f64_floor_on_grid() {
        let mut x = -1000.0f32;
        while x < 1000.0 {
            assert_eq!(floor_to_i64(x), f64::from(x).floor() as i64, "x = {x}");
            x += 0.0625 + 1.0 / 1024.0;
        }
    }

    #[test]
    fn floor_saturates_and_maps_nan_to_zero() {
        assert_eq!(floor_to_i64(f32::NAN), 0);
        assert_eq!(floor_to_i64(-f32::NAN), 0);
        assert_eq!(floor_to_i64(f32::INFINITY), i64::MAX);
        assert_eq!(floor_to_i64(f32::NEG_INFINITY), i64::MIN);
        assert_eq!(floor_to_i64(f32::MAX), i64::MAX);
        assert_eq!(floor_to_i64(f32::MIN), i64::MIN);
        assert_eq!(floor_to_i64(-9.223_372e18), i64::MIN);
    }

    #[test]
    fn repeat_boundaries_pot() {
        for size in [1u32, 2, 8, 256, 32768] {
            let n = i64::from(size);
            let a = axis(size);
            for f in [repeat, repeat_pot] {
                assert_eq!(f(-1, size), size - 1);
                assert_eq!(f(0, size), 0);
                assert_eq!(f(n - 1, size), size - 1);
                assert_eq!(f(n, size), 0);
                assert_eq!(f(n + 1, size), 1 % size);
                assert_eq!(f(-n, size), 0);
                assert_eq!(f(32_768_000_003, size), (32_768_000_003i64 % n) as u32);
                assert_eq!(
                    f(-32_768_000_003, size),
                    reference(Wrap::Repeat, -32_768_000_003, size)
                );
                assert_eq!(f(i64::MAX, size), size - 1);
                assert_eq!(f(i64::MIN, size), 0);
            }
            assert_eq!(a.wrap(Wrap::Repeat, -1), size - 1);
            assert_eq!(a.wrap(Wrap::Repeat, n), 0);
            assert_eq!(a.wrap(Wrap::Repeat, i64::MIN), 0);
        }
        // -32768000003 mod 8 = 8 - 3.
        assert_eq!(repeat(-32_768_000_003, 8), 5);
    }

    #[test]
    fn repeat_boundaries_npot() {
        for size in [3u32, 5, 7, 100, 32767] {
            let n = i64::from(size);
            let a = axis(size);
            assert!(!a.is_pot());
            for i in [
                -1,
                0,
                n - 1,
                n,
                n + 1,
                -n,
                -n - 1,
                32_768_000_000,
                -32_768_000_000,
            ] {
                let want = reference(Wrap::Repeat, i, size);
                assert_eq!(repeat(i, size), want, "i = {i}, size = {size}");
                assert_eq!(a.wrap(Wrap::Repeat, i), want);
            }
            assert_eq!(repeat(-1, size), size - 1);
            assert_eq!(repeat(n, size), 0);
            assert_eq!(
                repeat(i64::MAX, size),
                reference(Wrap::Repeat, i64::MAX, size)
            );
            assert_eq!(
                repeat(i64::MIN, size),
                reference(Wrap::Repeat, i64::MIN, size)
            );
        }
        // 32768000000 = 5 * 6553600000, and -1 mod 5 = 4.
        assert_eq!(repeat(32_768_000_000, 5), 0);
        assert_eq!(repeat(-32_768_000_001, 5), 4);
    }

    #[test]
    fn clamp_boundaries() {
        for size in [1u32, 3, 8, 32768] {
            let n = i64::from(size);
            let a = axis(size);
            for (i, want) in [
                (-1, 0),
                (0, 0),
                (n - 1, size - 1),
                (n, size - 1),
                (32_768_000_000, size - 1),
                (-32_768_000_000, 0),
                (i64::MAX, size - 1),
                (i64::MIN, 0),
            ] {
                assert_eq!(clamp_to_edge(i, size), want);
                assert_eq!(a.wrap(Wrap::ClampToEdge, i), want);
                assert_eq!(wrap(Wrap::ClampToEdge, i, size), want);
            }
        }
    }

    #[test]
    fn axis_matches_reference_exhaustively_on_small_sizes() {
        for size in 1..=33u32 {
            let a = axis(size);
            assert_eq!(a.size(), size);
            assert_eq!(a.size_f32(), size as f32);
            assert_eq!(a.is_pot(), size.is_power_of_two());
            for i in -200..200i64 {
                for mode in MODES {
                    let want = reference(mode, i, size);
                    assert_eq!(a.wrap(mode, i), want, "mode {mode:?} i {i} size {size}");
                    assert_eq!(wrap(mode, i, size), want);
                }
            }
        }
    }

    #[test]
    fn mirror_modes_closed_forms() {
        // size 3, period 6: -6..6 gives 0 1 2 2 1 0 | 0 1 2 2 1 0.
        let want = [0, 1, 2, 2, 1, 0, 0, 1, 2, 2, 1, 0];
        for (k, i) in (-6..6i64).enumerate() {
            assert_eq!(mirrored_repeat(i, 3), want[k], "i = {i}");
            assert_eq!(mirrored_repeat(i + 60, 3), want[k]);
        }
        assert_eq!(mirror_clamp_to_edge(-1, 4), 0);
        assert_eq!(mirror_clamp_to_edge(-2, 4), 1);
        assert_eq!(mirror_clamp_to_edge(-9, 4), 3);
        assert_eq!(mirror_clamp_to_edge(9, 4), 3);
        assert_eq!(clamp_to_border(-1, 4), BORDER);
        assert_eq!(clamp_to_border(4, 4), BORDER);
        assert_eq!(clamp_to_border(3, 4), 3);
        assert_eq!(
            mirrored_repeat(i64::MIN, 5),
            mirrored_repeat(i64::MIN % 10, 5)
        );
        assert_eq!(mirrored_repeat(7, 0), 0);
    }

    #[test]
    fn repeat_pot_stays_in_range_for_npot() {
        for size in 1..=40u32 {
            for i in -100..100 {
                assert!(repeat_pot(i, size) < size);
            }
        }
    }

    #[test]
    fn zero_size_is_defined() {
        for i in [-5, 0, 5, i64::MIN, i64::MAX] {
            assert_eq!(repeat(i, 0), 0);
            assert_eq!(repeat_pot(i, 0), 0);
            assert_eq!(clamp_to_edge(i, 0), 0);
        }
    }

    #[test]
    fn nan_and_huge_coordinates_address_in_range() {
        for size in [1u32, 5, 8, 32768] {
            let a = axis(size);
            for mode in MODES {
                assert_eq!(a.wrap(mode, floor_to_i64(f32::NAN)), 0);
                for u in [
                    f32::INFINITY,
                    f32::NEG_INFINITY,
                    f32::MAX,
                    f32::MIN,
                    1e30,
                    -1e30,
                ] {
                    let i = a.wrap(mode, floor_to_i64(u));
                    if mode == Wrap::ClampToBorder {
                        assert_eq!(i, BORDER);
                    } else {
                        assert!(i < size);
                    }
                }
            }
        }
    }
}
