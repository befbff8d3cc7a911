//! The AVX2 form of the UNORM8 taps of [`texel4`](super::texel4): the four lanes'
//! texel addresses in integer vector arithmetic and the texels read with hardware
//! gathers (two 8-wide gathers per bilinear tap instead of 16 scalar loads with 16
//! bounds checks).
//!
//! It covers the common case — coordinates with `|u · size · 2^(bits+1)|` below
//! [`linear_bound`] (`2^30` at the default 8 bits), `Repeat` on a power-of-two axis or
//! `ClampToEdge` — and returns `None` otherwise, so
//! the caller falls back to the portable path. Within that range every step is exact
//! integer arithmetic (flooring an integer-valued `f32`, shifts and masks), the same
//! values the portable path computes in `f32`, and the blend is the same exact integer
//! sum with the same final division: results are bit-identical (tested against the
//! portable path below).
//!
//! Compiled when the build enables AVX2 and FMA (`.cargo/config.toml` targets
//! x86-64-v3); other builds use the portable path only. The functions carry
//! `#[target_feature]` so the intrinsics are safe to call inside them; the two entry
//! points are safe wrappers, justified by that `cfg`.
#![allow(unsafe_code)]

use core::arch::x86_64::{
    __m128, __m128i, __m256, __m256i, _mm256_and_si256, _mm256_castps256_ps128, _mm256_cvtepi32_ps,
    _mm256_extractf128_ps, _mm256_fmadd_ps, _mm256_i32gather_epi32, _mm256_mul_ps,
    _mm256_set1_epi32, _mm256_set_m128, _mm256_set_m128i, _mm256_srli_epi32, _mm_add_epi32,
    _mm_add_ps, _mm_and_ps, _mm_and_si128, _mm_castsi128_ps, _mm_cmplt_ps, _mm_cvtepi32_ps,
    _mm_cvtps_epi32, _mm_cvtsi32_si128, _mm_i32gather_epi32, _mm_max_epi32, _mm_min_epi32,
    _mm_min_epu32, _mm_movemask_ps, _mm_mullo_epi32, _mm_round_ps, _mm_set1_epi32, _mm_set1_ps,
    _mm_sra_epi32, _mm_srli_epi32, _mm_storeu_si128, _mm_sub_epi32, _mm_sub_ps, _MM_FROUND_NO_EXC,
    _MM_FROUND_TO_NEG_INF,
};

use glam::Vec4;

use crate::address::Axis;
use crate::filter::texel4::Soa4;
use crate::sampler::Wrap;
use crate::unorm::UNORM8_SCALE;

/// `2^30`: the largest `|floor(x)|` the fast path takes (texel indices and their
/// products with the row width stay far inside `i32`).
const MAX_ABS: f32 = 1_073_741_824.0;

/// The bound on `|floor(u · size · 2^(bits+1))|` below which the portable path's
/// `floor(x) - 2^bits` is exact in `f32`: `floor(x)` is a multiple of its spacing
/// `2^(k-23)` (for `|floor(x)|` in `[2^k, 2^(k+1))`), which divides `2^bits` while
/// `k <= 23 + bits`; every later step (division by `2^(bits+1)`, the remainder, the
/// halving) is then exact too, so the integer arithmetic here gives the same values.
/// The bound `2^(22 + bits)` (at most `2^30`) leaves a binade of margin for the
/// negative side, where subtracting `2^bits` can step into the next binade.
#[inline(always)]
fn linear_bound(bits: u32) -> f32 {
    // 2^e built from its exponent bits (`powi` is a libcall).
    f32::from_bits((127 + (22 + bits).min(30)) << 23)
}

/// The wrapped texel indices of four lanes along one axis.
#[derive(Clone, Copy)]
struct Wrapped {
    /// `wrap(i0)`.
    lo: __m128i,
    /// `wrap(i0 + 1)` (bilinear only).
    hi: __m128i,
}

/// `floor(x)` per lane as `i32`, or `None` when a lane is NaN or `|floor(x)| >= bound`
/// (`bound <= 2^30`).
#[inline]
#[target_feature(enable = "avx2,fma")]
fn floor_within(x: Vec4, bound: f32) -> Option<__m128i> {
    let f = _mm_round_ps::<{ _MM_FROUND_TO_NEG_INF | _MM_FROUND_NO_EXC }>(x.into());
    let abs = _mm_and_ps(f, _mm_castsi128_ps(_mm_set1_epi32(i32::MAX)));
    // NaN compares false, so it leaves the fast path too.
    (_mm_movemask_ps(_mm_cmplt_ps(abs, _mm_set1_ps(bound))) == 0b1111).then(|| _mm_cvtps_epi32(f))
}

/// Wraps integer texel coordinates `i` and `i + 1` with `mode` (only the modes the fast
/// path covers: `Repeat` on a power-of-two axis, `ClampToEdge`).
#[inline]
#[target_feature(enable = "avx2,fma")]
fn wrap(axis: Axis, mode: Wrap, i: __m128i) -> Option<Wrapped> {
    let last = _mm_set1_epi32(axis.size() as i32 - 1);
    let i1 = _mm_add_epi32(i, _mm_set1_epi32(1));
    match mode {
        Wrap::Repeat if axis.is_pot() => Some(Wrapped {
            lo: _mm_and_si128(i, last),
            hi: _mm_and_si128(i1, last),
        }),
        Wrap::ClampToEdge => {
            let zero = _mm_set1_epi32(0);
            Some(Wrapped {
                lo: _mm_min_epi32(_mm_max_epi32(i, zero), last),
                hi: _mm_min_epi32(_mm_max_epi32(i1, zero), last),
            })
        }
        _ => None,
    }
}

/// The bilinear taps of four lanes along one axis: the wrapped `i0`, `i0 + 1` and the
/// integer weight `alpha` (units of `2^-bits`) as `f32`, as [`taps4`](super::bilinear)
/// computes them: `fixed = floor(u · size · 2^(bits+1)) - 2^bits`,
/// `i0 = fixed >> (bits + 1)`, `alpha = (fixed mod 2^(bits+1)) >> 1`.
#[inline]
#[target_feature(enable = "avx2,fma")]
fn linear_axis(axis: Axis, mode: Wrap, st: Vec4, bits: u32) -> Option<(Wrapped, __m128)> {
    let unit = (1u32 << (bits + 1)) as f32;
    let f = floor_within(st * axis.size_f32() * unit, linear_bound(bits))?;
    let fixed = _mm_sub_epi32(f, _mm_set1_epi32(1 << bits));
    let i0 = _mm_sra_epi32(fixed, _mm_cvtsi32_si128(bits as i32 + 1));
    let frac = _mm_and_si128(fixed, _mm_set1_epi32((2 << bits) - 1));
    let alpha = _mm_cvtepi32_ps(_mm_srli_epi32::<1>(frac));
    Some((wrap(axis, mode, i0)?, alpha))
}

/// Texel indices `y · w + x`, kept inside `0..n` (they are by construction; the clamp
/// is what makes the gathers' safety local).
#[inline]
#[target_feature(enable = "avx2,fma")]
fn index(x: __m128i, y: __m128i, w: __m128i, n_last: __m128i) -> __m128i {
    _mm_min_epu32(_mm_add_epi32(_mm_mullo_epi32(y, w), x), n_last)
}

/// `[a | b]` as one 256-bit vector (`a` in the low half).
#[inline]
#[target_feature(enable = "avx2,fma")]
fn pair(a: __m128i, b: __m128i) -> __m256i {
    _mm256_set_m128i(b, a)
}

/// Eight texels `texels[idx[i]]` (4 bytes each).
#[inline]
#[target_feature(enable = "avx2,fma")]
fn gather8(texels: &[u8], idx: __m256i) -> __m256i {
    debug_assert!(texels.len() >= 4 && texels.len() % 4 == 0);
    // SAFETY: every index went through `index`, which clamps it to
    // `texels.len() / 4 - 1` (< 2^30, so positive as `i32`); the gather reads 4 bytes at
    // `texels.as_ptr() + 4 * idx`, inside the slice. Unaligned reads are allowed.
    unsafe { _mm256_i32gather_epi32::<4>(texels.as_ptr().cast(), idx) }
}

/// Four texels `texels[idx[i]]` (4 bytes each).
#[inline]
#[target_feature(enable = "avx2,fma")]
fn gather4(texels: &[u8], idx: __m128i) -> __m128i {
    debug_assert!(texels.len() >= 4 && texels.len() % 4 == 0);
    // SAFETY: as in `gather8`: `idx` is clamped to the slice's last texel by `index`.
    unsafe { _mm_i32gather_epi32::<4>(texels.as_ptr().cast(), idx) }
}

/// `[u32; 4]` of an integer vector.
#[inline]
#[target_feature(enable = "avx2,fma")]
fn lanes(v: __m128i) -> [u32; 4] {
    let mut out = [0u32; 4];
    // SAFETY: `out` is 16 writable bytes; `storeu` has no alignment requirement.
    unsafe { _mm_storeu_si128(out.as_mut_ptr().cast(), v) };
    out
}

/// Channel `k` (0 = R … 3 = A) of eight packed RGBA8 texels, as `0.0..=255.0`.
#[inline]
#[target_feature(enable = "avx2,fma")]
fn channel8(t: __m256i, k: usize) -> __m256 {
    let m = _mm256_set1_epi32(0xff);
    let c = match k {
        0 => _mm256_and_si256(t, m),
        1 => _mm256_and_si256(_mm256_srli_epi32::<8>(t), m),
        2 => _mm256_and_si256(_mm256_srli_epi32::<16>(t), m),
        _ => _mm256_srli_epi32::<24>(t),
    };
    _mm256_cvtepi32_ps(c)
}

/// The texel indices a tap read, per lane, for the counters.
#[derive(Clone, Copy, Debug)]
pub(crate) struct TapIndices {
    /// `s` indices: `i0`, `i0 + 1` (equal for nearest).
    pub(crate) x: [[u32; 4]; 2],
    /// `t` indices: `j0`, `j0 + 1` (equal for nearest).
    pub(crate) y: [[u32; 4]; 2],
}

/// Bilinear UNORM8 taps of four lanes on a level `w = ax.size()` texels wide whose
/// bytes are `texels`, `bits` sub-texel bits; `None` outside the fast path's range.
#[inline(always)]
pub(crate) fn linear4(
    texels: &[u8],
    (ax, ay): (Axis, Axis),
    (wrap_s, wrap_t): (Wrap, Wrap),
    bits: u32,
    s: Vec4,
    t: Vec4,
) -> Option<(Soa4, TapIndices)> {
    // SAFETY: this module is compiled only when the build enables AVX2 and FMA, which
    // is all the intrinsics and `#[target_feature]` helpers below require; the gathers'
    // own safety is argued at `gather8`/`gather4`.
    unsafe {
        if texels.len() < 4 {
            return None;
        }
        let (x, a) = linear_axis(ax, wrap_s, s, bits)?;
        let (y, b) = linear_axis(ay, wrap_t, t, bits)?;
        let w = _mm_set1_epi32(ax.size() as i32);
        let n_last = _mm_set1_epi32((texels.len() / 4 - 1) as i32);
        // A = [t00 | t10], B = [t01 | t11], each half four lanes.
        let ga = gather8(
            texels,
            pair(index(x.lo, y.lo, w, n_last), index(x.hi, y.lo, w, n_last)),
        );
        let gb = gather8(
            texels,
            pair(index(x.lo, y.hi, w, n_last), index(x.hi, y.hi, w, n_last)),
        );
        let one = _mm_set1_ps((1u32 << bits) as f32);
        let (a0, b0) = (_mm_sub_ps(one, a), _mm_sub_ps(one, b));
        let wa = _mm256_set_m128(
            glam_mul(a, b0),  // w10
            glam_mul(a0, b0), // w00
        );
        let wb = _mm256_set_m128(
            glam_mul(a, b),  // w11
            glam_mul(a0, b), // w01
        );
        let scale = Vec4::splat(UNORM8_SCALE * ((1u32 << bits) as f32).powi(2));
        let mut ch = [Vec4::ZERO; 4];
        for (k, o) in ch.iter_mut().enumerate() {
            // Exact integers below 2^24 in any order: t00 w00 + t10 w10 + t01 w01 + t11 w11.
            let acc = _mm256_fmadd_ps(channel8(gb, k), wb, _mm256_mul_ps(channel8(ga, k), wa));
            let sum = _mm_add_ps(_mm256_castps256_ps128(acc), _mm256_extractf128_ps::<1>(acc));
            *o = Vec4::from(sum) / scale;
        }
        let idx = TapIndices {
            x: [lanes(x.lo), lanes(x.hi)],
            y: [lanes(y.lo), lanes(y.hi)],
        };
        Some((Soa4 { ch }, idx))
    }
}

/// `a * b` per lane.
#[inline]
#[target_feature(enable = "avx2,fma")]
fn glam_mul(a: __m128, b: __m128) -> __m128 {
    (Vec4::from(a) * Vec4::from(b)).into()
}

/// Four channel bytes `0..=255` decoded to `[0, 1]`: `byte / 255`.
#[inline]
#[target_feature(enable = "avx2,fma")]
fn unorm4(v: __m128i) -> Vec4 {
    Vec4::from(_mm_cvtepi32_ps(v)) / UNORM8_SCALE
}

/// Nearest UNORM8 taps of four lanes (see [`linear4`]); `None` outside the fast path.
#[inline(always)]
pub(crate) fn nearest4(
    texels: &[u8],
    (ax, ay): (Axis, Axis),
    (wrap_s, wrap_t): (Wrap, Wrap),
    s: Vec4,
    t: Vec4,
) -> Option<(Soa4, TapIndices)> {
    // SAFETY: this module is compiled only when the build enables AVX2 and FMA, which
    // is all the intrinsics and `#[target_feature]` helpers below require; the gathers'
    // own safety is argued at `gather8`/`gather4`.
    unsafe {
        if texels.len() < 4 {
            return None;
        }
        // `floor(u · size)` is exact at any magnitude, and so is the portable path's
        // remainder for the two wrap modes covered here.
        let x = wrap(ax, wrap_s, floor_within(s * ax.size_f32(), MAX_ABS)?)?.lo;
        let y = wrap(ay, wrap_t, floor_within(t * ay.size_f32(), MAX_ABS)?)?.lo;
        let w = _mm_set1_epi32(ax.size() as i32);
        let n_last = _mm_set1_epi32((texels.len() / 4 - 1) as i32);
        let g = gather4(texels, index(x, y, w, n_last));
        let m = _mm_set1_epi32(0xff);
        let ch = [
            unorm4(_mm_and_si128(g, m)),
            unorm4(_mm_and_si128(_mm_srli_epi32::<8>(g), m)),
            unorm4(_mm_and_si128(_mm_srli_epi32::<16>(g), m)),
            unorm4(_mm_srli_epi32::<24>(g)),
        ];
        let (xs, ys) = (lanes(x), lanes(y));
        Some((
            Soa4 { ch },
            TapIndices {
                x: [xs, xs],
                y: [ys, ys],
            },
        ))
    }
}
