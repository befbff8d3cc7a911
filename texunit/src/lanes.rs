//! Four-lane texel addressing: the quad's four coordinates are floored and wrapped
//! together, as `f32` vectors, so a quad costs one pass instead of four.
//!
//! All arithmetic is exact: flooring, scaling by powers of two and the subtraction of
//! `floor(f / size) · size` from an integer-valued `f` produce representable values
//! (for a power-of-two size always; otherwise below `2^24`, beyond which the lanes take
//! the integer path), so these functions agree with the scalar [`crate::address`] rules
//! for every finite coordinate. NaN addresses like `0.0` (as in
//! [`crate::address::floor_to_i64`]); the final mask/clamp keeps every index in range
//! for any input, infinities included.

use glam::Vec4;

use crate::address::Axis;
use crate::sampler::Wrap;

/// `2^23`: adding it to a value in `[0, 2^23)` puts the value's integer part in the
/// low mantissa bits.
const MAGIC: f32 = 8_388_608.0;

/// Integer-valued lanes in `[0, 2^23)` to integers (NaN and out-of-range lanes give
/// some value; callers mask or clamp afterwards).
#[inline]
#[must_use]
fn to_u32(v: Vec4) -> [u32; 4] {
    (v + Vec4::splat(MAGIC))
        .to_array()
        .map(|x| x.to_bits() & 0x7F_FFFF)
}

/// `f(i)` for every lane `i` set in `mask` (bit `i`), zero for the other lanes: the
/// quad's helper lanes are addressed (their coordinates exist) but never fetched.
#[inline(always)]
#[must_use]
pub fn for_live_lanes(mask: u8, mut f: impl FnMut(usize) -> Vec4) -> [Vec4; 4] {
    // A plain loop rather than `core::array::from_fn`, whose per-element closure
    // wrapper LLVM does not always inline (it showed up as a call per lane).
    let mut out = [Vec4::ZERO; 4];
    for (i, o) in out.iter_mut().enumerate() {
        if mask >> i & 1 == 1 {
            *o = f(i);
        }
    }
    out
}

/// `floor(u)` per lane with NaN replaced by `0`.
///
/// A zero result keeps the sign of the input where SSE4.1 is available (`-0.0` gives
/// `-0.0`); only as a texel coordinate, where both zeros address the same texel.
#[inline]
#[must_use]
pub fn floor4(u: Vec4) -> Vec4 {
    let f = floor_fast(u);
    Vec4::select(f.is_nan_mask(), Vec4::ZERO, f)
}

/// `floor` per lane, element by element with `f32::floor`: with SSE4.1 enabled at
/// compile time (the x86-64-v3 build of `.cargo/config.toml`) LLVM turns this into
/// one `roundps`, where glam's `Vec4::floor` emulates it with a dozen SSE2
/// instructions. Both are exact for every input (NaN stays NaN, infinities stay
/// infinite); they differ only in the sign of zero: for `-0.0` glam returns `+0.0`.
#[inline(always)]
#[must_use]
pub(crate) fn floor_fast(u: Vec4) -> Vec4 {
    Vec4::new(u.x.floor(), u.y.floor(), u.z.floor(), u.w.floor())
}

/// Wraps integer-valued texel coordinates `f` (one per lane) with `mode` on `axis`.
/// Every result is in `0..axis.size()`, or [`BORDER`](crate::address::BORDER) for
/// [`Wrap::ClampToBorder`] outside the texture.
#[inline(always)]
#[must_use]
pub fn wrap4(axis: Axis, mode: Wrap, f: Vec4) -> [u32; 4] {
    let last = axis.size() - 1;
    let size = Vec4::splat(axis.size_f32());
    match mode {
        Wrap::Repeat if axis.is_pot() => {
            // f·(1/size) is exact for a power-of-two size.
            let r = f - floor_fast(f * Vec4::splat(axis.inv_size_f32())) * size;
            to_u32(r).map(|i| i & last)
        }
        Wrap::Repeat if f.abs().max_element() >= 16_777_216.0 => {
            // Beyond 2^24 the quotient below is inexact: take the integer path.
            f.to_array()
                .map(|x| crate::address::repeat(x as i64, axis.size()))
        }
        Wrap::Repeat => {
            let mut r = f - floor_fast(f / size) * size;
            // The quotient may round across an integer: fix the remainder once.
            r = Vec4::select(r.cmplt(Vec4::ZERO), r + size, r);
            r = Vec4::select(r.cmpge(size), r - size, r);
            to_u32(r.max(Vec4::ZERO)).map(|i| i.min(last))
        }
        Wrap::ClampToEdge => {
            to_u32(f.clamp(Vec4::ZERO, Vec4::splat(last as f32))).map(|i| i.min(last))
        }
        // The rarer modes take the exact integer path per lane (`as i64` saturates, NaN
        // lanes were replaced by 0 in `floor4`).
        other => f
            .to_array()
            .map(|x| crate::address::wrap(other, x as i64, axis.size())),
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::address::{floor_to_i64, wrap};
    use core::num::NonZeroU32;

    fn axis(n: u32) -> Axis {
        Axis::new(NonZeroU32::new(n).unwrap())
    }

    #[test]
    fn agrees_with_the_scalar_rules() {
        let mut next = crate::test_rng::xorshift32(0x1234_5678);
        for size in [1u32, 2, 3, 5, 7, 16, 100, 1024, 1000, 32768] {
            let ax = axis(size);
            for _ in 0..4000 {
                let u: [f32; 4] = core::array::from_fn(|_| {
                    let r = next();
                    let mag = [1.0f32, 40.0, 3000.0, 1e6, 4e9][(r % 5) as usize];
                    (f64::from(next()) / f64::from(u32::MAX) * 2.0 - 1.0) as f32 * mag
                });
                let f = floor4(Vec4::from(u));
                for mode in [
                    Wrap::Repeat,
                    Wrap::MirroredRepeat,
                    Wrap::ClampToEdge,
                    Wrap::ClampToBorder,
                    Wrap::MirrorClampToEdge,
                ] {
                    let got = wrap4(ax, mode, f);
                    for lane in 0..4 {
                        let want = wrap(mode, floor_to_i64(u[lane]), size);
                        assert_eq!(got[lane], want, "size {size} {mode:?} u {}", u[lane]);
                    }
                }
            }
        }
    }

    #[test]
    fn nan_and_infinity_stay_in_range() {
        for size in [1u32, 3, 64] {
            let f = floor4(Vec4::new(f32::NAN, f32::INFINITY, f32::NEG_INFINITY, -0.0));
            for mode in [Wrap::Repeat, Wrap::ClampToEdge] {
                let got = wrap4(axis(size), mode, f);
                assert!(got.iter().all(|&i| i < size), "{got:?}");
                assert_eq!(got[0], 0, "NaN addresses like 0");
                assert_eq!(got[3], 0);
            }
        }
    }
}
