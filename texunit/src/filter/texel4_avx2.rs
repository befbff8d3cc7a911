//! The AVX2 form of the UNORM8 taps of [`texel4`](super::texel4): the four lanes'
//! texel addresses in integer vector arithmetic and the texels read with hardware
//! gathers (two gathers per bilinear tap instead of 16 scalar loads with 16 bounds
//! checks).
//!
//! [`FastSampler::new`] (once per quad: no border, wraps `Repeat` or `ClampToEdge`) and
//! [`FastLevel::new`] (once per level and quad, so once for all the probes of an
//! anisotropic lookup: UNORM8 bytes, a repeating axis a power of two) decide whether a
//! level takes this path; both wraps are then written as one
//! branch-free `min(max(i & and, 0), hi)`. Each tap then still checks its coordinates:
//! `|u · size · 2^(bits+1)|` below [`linear_bound`] (`2^30` at the default 8 bits),
//! else `None` and the caller takes the portable path. Within that range every step is
//! exact integer arithmetic (flooring an integer-valued `f32`, shifts and masks), the
//! same values the portable path computes in `f32`, and the blend is the same exact
//! integer sum with the same final division: results are bit-identical (tested against
//! the portable path in `texel4`).
//!
//! Compiled when the build enables AVX2 and FMA (`.cargo/config.toml` targets
//! x86-64-v3); other builds use the portable path only. The helpers carry
//! `#[target_feature]` so the intrinsics are safe to call inside them; the entry points
//! call them in `unsafe` blocks justified by that `cfg`.
#![allow(unsafe_code)]

use core::arch::x86_64::*;

use glam::Vec4;

use crate::address::Axis;
use crate::filter::texel4::Soa4;
use crate::level::Level;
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

/// One axis of a level prepared for the fast path: its size and its wrap as
/// `min(max(i & and, 0), hi)` (`Repeat` on a power-of-two axis: `and = hi = size - 1`;
/// `ClampToEdge`: `and = !0`, `hi = size - 1`).
#[derive(Clone, Copy, Debug)]
struct FastAxis {
    size: f32,
    and: i32,
    hi: i32,
}

impl FastAxis {
    /// `None` when the axis repeats but is not a power of two.
    #[inline(always)]
    fn new(axis: Axis, repeat: bool) -> Option<Self> {
        let last = axis.size() as i32 - 1;
        let and = if repeat {
            if !axis.is_pot() {
                return None;
            }
            last
        } else {
            !0
        };
        Some(Self {
            size: axis.size_f32(),
            and,
            hi: last,
        })
    }
}

/// The sampler's part of the fast path, derived once per quad and shared by its levels:
/// which axes repeat (the others clamp to the edge) and the constants of the bilinear
/// weights.
#[derive(Clone, Copy, Debug)]
pub(crate) struct FastSampler {
    /// Whether `s`, `t` repeat (else they clamp to the edge).
    repeat: [bool; 2],
    /// Sub-texel bits of the bilinear weights.
    bits: u32,
    /// `2^(bits+1)`, `2^bits`, `255 · 2^(2 bits)`, [`linear_bound`].
    unit: f32,
    one: f32,
    scale: f32,
    bound: f32,
}

impl FastSampler {
    /// `None` when a wrap mode is neither `Repeat` nor `ClampToEdge`.
    #[inline(always)]
    pub(crate) fn new((wrap_s, wrap_t): (Wrap, Wrap), bits: u32) -> Option<Self> {
        let repeats = |w| match w {
            Wrap::Repeat => Some(true),
            Wrap::ClampToEdge => Some(false),
            _ => None,
        };
        let one = (1u32 << bits) as f32;
        Some(Self {
            repeat: [repeats(wrap_s)?, repeats(wrap_t)?],
            bits,
            unit: 2.0 * one,
            one,
            scale: UNORM8_SCALE * one * one,
            bound: linear_bound(bits),
        })
    }
}

/// A UNORM8 level prepared once per quad for the AVX2 taps (see the module docs).
#[derive(Clone, Copy, Debug)]
pub(crate) struct FastLevel<'a> {
    texels: &'a [u8],
    /// Row length in texels.
    w: i32,
    s: FastAxis,
    t: FastAxis,
}

impl<'a> FastLevel<'a> {
    /// `lvl` (UNORM8 bytes `texels`) for sampler `k`; `None` when the fast path does not
    /// apply (a repeating axis that is not a power of two, or a level of one texel).
    #[inline(always)]
    pub(crate) fn new(texels: &'a [u8], lvl: &Level, k: &FastSampler) -> Option<Self> {
        debug_assert_eq!(
            texels.len() / 4,
            lvl.width() as usize * lvl.height() as usize
        );
        if texels.len() < 8 {
            return None;
        }
        Some(Self {
            texels,
            w: lvl.width() as i32,
            s: FastAxis::new(lvl.axis_s(), k.repeat[0])?,
            t: FastAxis::new(lvl.axis_t(), k.repeat[1])?,
        })
    }

    /// Bilinear taps of four lanes at `(s, t)`; `None` outside the fast path's range.
    #[inline(always)]
    pub(crate) fn linear4(&self, fs: &FastSampler, s: Vec4, t: Vec4) -> Option<(Soa4, TapIndices)> {
        // SAFETY: this module is compiled only when the build enables AVX2 and FMA, all
        // that the intrinsics and `#[target_feature]` helpers here require; the gathers'
        // own safety is argued at `gather8` and `gather_pairs`. (The body is not a
        // `#[target_feature]` function itself so that it inlines into its callers.)
        unsafe {
            let (x, a) = linear_axis(fs, &self.s, s)?;
            let (y, b) = linear_axis(fs, &self.t, t)?;
            let texels = self.texels;
            let w = _mm_set1_epi32(self.w);
            let one = _mm_set1_ps(fs.one);
            let (a0, b0) = (_mm_sub_ps(one, a), _mm_sub_ps(one, b));
            let (w00, w10, w01, w11) = (
                _mm_mul_ps(a0, b0),
                _mm_mul_ps(a, b0),
                _mm_mul_ps(a0, b),
                _mm_mul_ps(a, b),
            );
            let adjacent = _mm_movemask_epi8(_mm_cmpeq_epi32(
                x.hi,
                _mm_add_epi32(x.lo, _mm_set1_epi32(1)),
            ));
            let mut ch = [Vec4::ZERO; 4];
            if adjacent == 0xffff {
                // Every lane's two texels of a row are neighbours in memory (no wrap between
                // them): one 8-byte read per lane and row, two 4-element gathers in alself.
                let n_pair = _mm_set1_epi32((texels.len() / 4 - 2) as i32);
                let r0 = gather_pairs(texels, index(x.lo, y.lo, w, n_pair));
                let r1 = gather_pairs(texels, index(x.lo, y.hi, w, n_pair));
                // Per lane (t_x0, t_x1) of the row: weights interleaved the same way.
                let wr0 = _mm256_set_m128(_mm_unpackhi_ps(w00, w10), _mm_unpacklo_ps(w00, w10));
                let wr1 = _mm256_set_m128(_mm_unpackhi_ps(w01, w11), _mm_unpacklo_ps(w01, w11));
                let scale = _mm256_set1_ps(fs.scale);
                for k in [0, 2] {
                    // Exact integers below 2^24 in any order.
                    let acc0 =
                        _mm256_fmadd_ps(channel8(r1, k), wr1, _mm256_mul_ps(channel8(r0, k), wr0));
                    let acc1 = _mm256_fmadd_ps(
                        channel8(r1, k + 1),
                        wr1,
                        _mm256_mul_ps(channel8(r0, k + 1), wr0),
                    );
                    // [c0 l0, c0 l1, c1 l0, c1 l1 | c0 l2, c0 l3, c1 l2, c1 l3] -> [c0 | c1].
                    let h = _mm256_hadd_ps(acc0, acc1);
                    let q = _mm256_castpd_ps(_mm256_permute4x64_pd::<0b11_01_10_00>(
                        _mm256_castps_pd(h),
                    ));
                    let q = _mm256_div_ps(q, scale);
                    ch[k] = Vec4::from(_mm256_castps256_ps128(q));
                    ch[k + 1] = Vec4::from(_mm256_extractf128_ps::<1>(q));
                }
            } else {
                let n_last = _mm_set1_epi32((texels.len() / 4 - 1) as i32);
                // A = [t00 | t10], B = [t01 | t11], each half four lanes.
                let ga = gather8(
                    texels,
                    _mm256_set_m128i(index(x.hi, y.lo, w, n_last), index(x.lo, y.lo, w, n_last)),
                );
                let gb = gather8(
                    texels,
                    _mm256_set_m128i(index(x.hi, y.hi, w, n_last), index(x.lo, y.hi, w, n_last)),
                );
                let wa = _mm256_set_m128(w10, w00);
                let wb = _mm256_set_m128(w11, w01);
                for (k, o) in ch.iter_mut().enumerate() {
                    // Exact integers below 2^24 in any order: t00 w00 + t10 w10 + t01 w01 + t11 w11.
                    let acc =
                        _mm256_fmadd_ps(channel8(gb, k), wb, _mm256_mul_ps(channel8(ga, k), wa));
                    let sum =
                        _mm_add_ps(_mm256_castps256_ps128(acc), _mm256_extractf128_ps::<1>(acc));
                    *o = Vec4::from(sum) / fs.scale;
                }
            }
            let idx = TapIndices {
                x: [x.lo, x.hi],
                y: [y.lo, y.hi],
            };
            Some((Soa4 { ch }, idx))
        }
    }

    /// Nearest taps of four lanes at `(s, t)`; `None` outside the fast path's range.
    #[inline(always)]
    pub(crate) fn nearest4(&self, s: Vec4, t: Vec4) -> Option<(Soa4, TapIndices)> {
        // SAFETY: as in `linear4`: the build enables AVX2 and FMA.
        unsafe {
            // `floor(u · size)` is exact at any magnitude, and so is the portable path's
            // remainder for the two wrap modes covered here.
            let x = wrap(&self.s, floor_within(s * self.s.size, MAX_ABS)?);
            let y = wrap(&self.t, floor_within(t * self.t.size, MAX_ABS)?);
            let n_last = _mm_set1_epi32((self.texels.len() / 4 - 1) as i32);
            let g = gather4(self.texels, index(x, y, _mm_set1_epi32(self.w), n_last));
            let m = _mm_set1_epi32(0xff);
            let ch = [
                unorm4(_mm_and_si128(g, m)),
                unorm4(_mm_and_si128(_mm_srli_epi32::<8>(g), m)),
                unorm4(_mm_and_si128(_mm_srli_epi32::<16>(g), m)),
                unorm4(_mm_srli_epi32::<24>(g)),
            ];
            Some((
                Soa4 { ch },
                TapIndices {
                    x: [x, x],
                    y: [y, y],
                },
            ))
        }
    }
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

/// `min(max(i & and, 0), hi)`: the axis' wrap of integer texel coordinates.
#[inline]
#[target_feature(enable = "avx2,fma")]
fn wrap(a: &FastAxis, i: __m128i) -> __m128i {
    let masked = _mm_and_si128(i, _mm_set1_epi32(a.and));
    _mm_min_epi32(
        _mm_max_epi32(masked, _mm_setzero_si128()),
        _mm_set1_epi32(a.hi),
    )
}

/// The bilinear taps of four lanes along one axis: the wrapped `i0`, `i0 + 1` and the
/// integer weight `alpha` (units of `2^-bits`) as `f32`, as the portable `taps4`
/// computes them: `fixed = floor(u · size · 2^(bits+1)) - 2^bits`,
/// `i0 = fixed >> (bits + 1)`, `alpha = (fixed mod 2^(bits+1)) >> 1`.
#[inline]
#[target_feature(enable = "avx2,fma")]
fn linear_axis(l: &FastSampler, a: &FastAxis, st: Vec4) -> Option<(Wrapped, __m128)> {
    let f = floor_within(st * a.size * l.unit, l.bound)?;
    let fixed = _mm_sub_epi32(f, _mm_set1_epi32(1 << l.bits));
    let i0 = _mm_sra_epi32(fixed, _mm_cvtsi32_si128(l.bits as i32 + 1));
    let frac = _mm_and_si128(fixed, _mm_set1_epi32((2 << l.bits) - 1));
    let alpha = _mm_cvtepi32_ps(_mm_srli_epi32::<1>(frac));
    let i1 = _mm_add_epi32(i0, _mm_set1_epi32(1));
    Some((
        Wrapped {
            lo: wrap(a, i0),
            hi: wrap(a, i1),
        },
        alpha,
    ))
}

/// Texel indices `y · w + x`, kept at most `n_last` (they are inside the level by
/// construction; the clamp is what makes the gathers' safety local).
#[inline]
#[target_feature(enable = "avx2,fma")]
fn index(x: __m128i, y: __m128i, w: __m128i, n_last: __m128i) -> __m128i {
    _mm_min_epu32(_mm_add_epi32(_mm_mullo_epi32(y, w), x), n_last)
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

/// Four texel pairs `texels[idx[i]], texels[idx[i] + 1]` (8 bytes each), as the 32-bit
/// elements `[t(idx0), t(idx0 + 1), t(idx1), ...]`.
#[inline]
#[target_feature(enable = "avx2,fma")]
fn gather_pairs(texels: &[u8], idx: __m128i) -> __m256i {
    debug_assert!(texels.len() >= 8 && texels.len() % 4 == 0);
    // SAFETY: every index went through `index` with the bound `texels.len() / 4 - 2`
    // (< 2^30, positive as `i32`); the gather reads 8 bytes at `texels.as_ptr() + 4 * idx`,
    // which ends at most at the slice's end. Unaligned reads are allowed.
    unsafe { _mm256_i32gather_epi64::<4>(texels.as_ptr().cast(), idx) }
}

/// Four texels `texels[idx[i]]` (4 bytes each).
#[inline]
#[target_feature(enable = "avx2,fma")]
fn gather4(texels: &[u8], idx: __m128i) -> __m128i {
    debug_assert!(texels.len() >= 4 && texels.len() % 4 == 0);
    // SAFETY: as in `gather8`: `idx` is clamped to the slice's last texel by `index`.
    unsafe { _mm_i32gather_epi32::<4>(texels.as_ptr().cast(), idx) }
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

/// The texel indices a tap read, per lane, for the counters (extracted only by
/// counters that record texels).
#[derive(Clone, Copy, Debug)]
pub(crate) struct TapIndices {
    /// `s` indices: `i0`, `i0 + 1` (equal for nearest).
    x: [__m128i; 2],
    /// `t` indices: `j0`, `j0 + 1` (equal for nearest).
    y: [__m128i; 2],
}

impl TapIndices {
    /// The indices per lane: `x[0][i]` = `i0` of lane `i`, `x[1][i]` = `i0 + 1`, and
    /// `y` likewise.
    #[inline(always)]
    pub(crate) fn lanes(&self) -> ([[u32; 4]; 2], [[u32; 4]; 2]) {
        let lanes = |v: __m128i| -> [u32; 4] {
            let mut out = [0u32; 4];
            // SAFETY: `out` is 16 writable bytes; `storeu` has no alignment requirement,
            // and SSE2 is part of every x86-64 build.
            unsafe { _mm_storeu_si128(out.as_mut_ptr().cast(), v) };
            out
        };
        (self.x.map(lanes), self.y.map(lanes))
    }
}

/// Four channel bytes `0..=255` decoded to `[0, 1]`: `byte / 255`.
#[inline]
#[target_feature(enable = "avx2,fma")]
fn unorm4(v: __m128i) -> Vec4 {
    Vec4::from(_mm_cvtepi32_ps(v)) / UNORM8_SCALE
}
