//! The AVX2 loop of [`line`](super): two probes per pass, the pair `(j, N-1-j)` in
//! eight lanes (probe `j`'s four lanes low, probe `N-1-j`'s high), on the levels the
//! AVX2 taps of `texel4` take (UNORM8, `Repeat` on a power of two or `ClampToEdge`).
//!
//! Per pass and level: the coordinates of all eight lanes floored at once and checked
//! against the exact range of the taps' integer addressing (one branch for the pass;
//! outside it the whole line goes to the portable path), the same integer steps as the
//! isotropic taps, the rows' texel pairs gathered, the rows blended by `vpmaddwd` and
//! the columns in `i32` (`R = s0 · 2^b + (s1 - s0) β`, exact), the pair's two probes
//! added, and the sum accumulated: in `i32` for box weights, else in `f64` as
//! `S + w_j · P`. The final division and level blend are those of the portable path,
//! element for element, so results are bit-identical (tested in `line`).
//!
//! Compiled only when the build enables AVX2 and FMA (the `cfg` on this module in
//! `line.rs`), which is what makes calling the intrinsics sound. The per-pass helpers
//! are plain `#[inline(always)]` functions rather than `#[target_feature]` ones, which
//! the compiler called, passing their results through memory (callgrind on `tu_time`,
//! instructions per anisotropic quad: 1744 so, 1654 inlined, 1476 once the pass also
//! stopped returning its taps as an array).
#![allow(unsafe_code)]

use core::arch::x86_64::*;

use glam::{Vec2, Vec4};

use super::Probes;
use crate::filter::texel4::{
    gather_pairs, interleave, row_sums, row_weights, FastAxis, FastLevel, FastSampler,
};

/// One axis of eight lanes: the wrapped `i0`, `i0 + 1` and the integer weight `α` of
/// `i0 + 1`.
#[derive(Clone, Copy)]
struct Axis8 {
    lo: __m256i,
    hi: __m256i,
    alpha: __m256i,
}

/// The line of [`unorm8_line`](super::unorm8_line) on `levels` (one, or two blended by
/// `hw`) from the lanes' `st = (s, t)`, `scale_total` = `255 · 2^2b · total`; all lanes
/// returned (the caller zeroes the dead ones). `None` when a coordinate leaves the exact
/// range of the integer addressing.
#[inline(never)]
pub(crate) fn line<const L: usize>(
    levels: [&FastLevel<'_>; L],
    fs: &FastSampler,
    st: (Vec4, Vec4),
    dir: Vec2,
    probes: &Probes<'_>,
    scale_total: f64,
    hw: f32,
) -> Option<[Vec4; 4]> {
    // SAFETY: this module is compiled only when the build enables AVX2 and FMA, all that
    // the intrinsics and `#[target_feature]` helpers here require; the gathers' own
    // safety is argued at `gather8` and `texel4::gather_pairs`.
    unsafe {
        // Per line, not per pass: the weights' kind, and whether both axes repeat
        // (their wrap is then one `and`, the power-of-two mask).
        let sums = match (probes.w.is_none(), fs.repeat == [true; 2]) {
            (true, true) => sums::<L, true, true>(levels, fs, st, dir, probes)?,
            (true, false) => sums::<L, true, false>(levels, fs, st, dir, probes)?,
            (false, true) => sums::<L, false, true>(levels, fs, st, dir, probes)?,
            (false, false) => sums::<L, false, false>(levels, fs, st, dir, probes)?,
        };
        Some(finish(sums, scale_total, hw))
    }
}

/// The sums `S` per level and lane (channels in order): pass `j` takes the probes
/// `(j, N-1-j)`, the last pass of an odd `N` the middle probe in both halves, of which
/// only the low half is added. With box weights (`probes.w` `None`) the pair sums are
/// accumulated in `i32` and converted once, else in `f64` as `S + w_j · P`.
#[inline]
#[target_feature(enable = "avx2,fma")]
fn sums<const L: usize, const BOX: bool, const REPEAT: bool>(
    levels: [&FastLevel<'_>; L],
    fs: &FastSampler,
    (s, t): (Vec4, Vec4),
    dir: Vec2,
    probes: &Probes<'_>,
) -> Option<[[__m256d; 4]; L]> {
    let (d, n) = (probes.d, probes.d.len());
    // Coarser levels need no range check of their own: a level no larger than the
    // first has coordinates `|st · size · 2^(bits+1)|` no larger (the products and the
    // floor are monotonic in `size`), and NaN is NaN on every level.
    let check = levels.map(|l| l.s.size > levels[0].s.size || l.t.size > levels[0].t.size);
    let mut acc_i = [[_mm256_setzero_si256(); 2]; L];
    let mut acc_f = [[_mm256_setzero_pd(); 4]; L];
    for j in 0..n.div_ceil(2) {
        let mid = 2 * j + 1 == n;
        let (x, y) = probe_pair((s, t), dir, (d[j], d[n - 1 - j]));
        // The middle probe's high half is not added.
        let keep = _mm256_set1_epi32(if mid { 0 } else { -1 });
        // All levels' floors first: one range check for the pass.
        let mut ok = _mm256_castsi256_ps(_mm256_set1_epi32(-1));
        let (mut fx, mut fy) = ([_mm256_setzero_ps(); L], [_mm256_setzero_ps(); L]);
        for k in 0..L {
            let (f, in_s) = floor8(fs, &levels[k].s, x);
            let (g, in_t) = floor8(fs, &levels[k].t, y);
            (fx[k], fy[k]) = (f, g);
            if k == 0 || check[k] {
                ok = _mm256_and_ps(ok, _mm256_and_ps(in_s, in_t));
            }
        }
        if _mm256_movemask_ps(ok) != 0xff {
            return None;
        }
        for k in 0..L {
            let lvl = levels[k];
            let r = tap8(
                lvl,
                fs,
                steps8::<REPEAT>(fs, &lvl.s, fx[k]),
                steps8::<REPEAT>(fs, &lvl.t, fy[k]),
            );
            let p02 = _mm256_add_epi32(r[0], _mm256_and_si256(r[2], keep));
            let p13 = _mm256_add_epi32(r[1], _mm256_and_si256(r[3], keep));
            if BOX {
                acc_i[k][0] = _mm256_add_epi32(acc_i[k][0], p02);
                acc_i[k][1] = _mm256_add_epi32(acc_i[k][1], p13);
            } else {
                let w = _mm256_set1_pd(probes.weight(j));
                let p = lanes_f64(p02, p13);
                for i in 0..4 {
                    acc_f[k][i] = _mm256_add_pd(acc_f[k][i], _mm256_mul_pd(p[i], w));
                }
            }
        }
    }
    if BOX {
        for k in 0..L {
            acc_f[k] = lanes_f64(acc_i[k][0], acc_i[k][1]);
        }
    }
    Some(acc_f)
}

/// `v = S / st` per level, blended `v_lo + (v_hi - v_lo) hw` for two levels, rounded to
/// `f32`: per lane its colour.
#[inline]
#[target_feature(enable = "avx2,fma")]
fn finish<const L: usize>(sums: [[__m256d; 4]; L], st: f64, hw: f32) -> [Vec4; 4] {
    let st = _mm256_set1_pd(st);
    let w = _mm256_set1_pd(f64::from(hw));
    core::array::from_fn(|i| {
        let lo = _mm256_div_pd(sums[0][i], st);
        let v = if L == 2 {
            let hi = _mm256_div_pd(sums[L - 1][i], st);
            _mm256_add_pd(lo, _mm256_mul_pd(_mm256_sub_pd(hi, lo), w))
        } else {
            lo
        };
        Vec4::from(_mm256_cvtpd_ps(v))
    })
}

/// Per lane its four channels in `f64`, from `i32` channels in the blend's layout
/// (`p02`: lanes 0 | 2, `p13`: lanes 1 | 3).
#[inline(always)]
fn lanes_f64(p02: __m256i, p13: __m256i) -> [__m256d; 4] {
    // SAFETY: the build enables AVX2 and FMA (see the module docs).
    unsafe {
        [
            _mm256_cvtepi32_pd(_mm256_castsi256_si128(p02)),
            _mm256_cvtepi32_pd(_mm256_castsi256_si128(p13)),
            _mm256_cvtepi32_pd(_mm256_extracti128_si256::<1>(p02)),
            _mm256_cvtepi32_pd(_mm256_extracti128_si256::<1>(p13)),
        ]
    }
}

/// The coordinates of probes `(da, db)`, eight lanes: `s + d · dir.x`, `t + d · dir.y`
/// with `d` `da` in the low four lanes and `db` in the high ones (the portable path's
/// `f32` steps).
#[inline(always)]
fn probe_pair((s, t): (Vec4, Vec4), dir: Vec2, (da, db): (f32, f32)) -> (__m256, __m256) {
    // SAFETY: the build enables AVX2 and FMA (see the module docs).
    unsafe {
        let (s, t) = (__m128::from(s), __m128::from(t));
        let offset = |k: f32| _mm256_set_m128(_mm_set1_ps(db * k), _mm_set1_ps(da * k));
        (
            _mm256_add_ps(_mm256_set_m128(s, s), offset(dir.x)),
            _mm256_add_ps(_mm256_set_m128(t, t), offset(dir.y)),
        )
    }
}

/// `floor(st · size · 2^(bits+1))` of eight lanes (the isotropic taps' two products),
/// and per lane whether it lies within the exact range (`|floor| < bound`; NaN not).
#[inline(always)]
fn floor8(fs: &FastSampler, a: &FastAxis, st: __m256) -> (__m256, __m256) {
    // SAFETY: the build enables AVX2 and FMA (see the module docs).
    unsafe {
        let x = _mm256_mul_ps(
            _mm256_mul_ps(st, _mm256_set1_ps(a.size)),
            _mm256_set1_ps(fs.unit),
        );
        let f = _mm256_round_ps::<{ _MM_FROUND_TO_NEG_INF | _MM_FROUND_NO_EXC }>(x);
        let abs = _mm256_and_ps(f, _mm256_castsi256_ps(_mm256_set1_epi32(i32::MAX)));
        (
            f,
            _mm256_cmp_ps::<_CMP_LT_OQ>(abs, _mm256_set1_ps(fs.bound)),
        )
    }
}

/// The isotropic taps' integer steps on floored in-range `f`:
/// `fixed = f - 2^bits`, `i0 = fixed >> (bits + 1)`, `α = (fixed mod 2^(bits+1)) >> 1`,
/// both indices wrapped as `min(max(i & and, 0), hi)`, or as `i & and` when `REPEAT`
/// says the axis repeats (`and = hi = size - 1`, a power of two: the same value).
#[inline(always)]
fn steps8<const REPEAT: bool>(fs: &FastSampler, a: &FastAxis, f: __m256) -> Axis8 {
    // SAFETY: the build enables AVX2 and FMA (see the module docs).
    unsafe {
        let fixed = _mm256_sub_epi32(_mm256_cvtps_epi32(f), _mm256_set1_epi32(1 << fs.bits));
        let i0 = _mm256_sra_epi32(fixed, _mm_cvtsi32_si128(fs.bits as i32 + 1));
        let frac = _mm256_and_si256(fixed, _mm256_set1_epi32((2 << fs.bits) - 1));
        let (and, hi, zero) = (
            _mm256_set1_epi32(a.and),
            _mm256_set1_epi32(a.hi),
            _mm256_setzero_si256(),
        );
        let wrap = |i: __m256i| {
            if REPEAT {
                _mm256_and_si256(i, and)
            } else {
                _mm256_min_epi32(_mm256_max_epi32(_mm256_and_si256(i, and), zero), hi)
            }
        };
        Axis8 {
            lo: wrap(i0),
            hi: wrap(_mm256_add_epi32(i0, _mm256_set1_epi32(1))),
            alpha: _mm256_srli_epi32::<1>(frac),
        }
    }
}

/// Texel indices `y · w + x` of eight lanes, kept at most `n_last` (they are inside the
/// level by construction; the clamp is what makes the gathers' safety local).
#[inline(always)]
fn index8(x: __m256i, y: __m256i, w: __m256i, n_last: __m256i) -> __m256i {
    // SAFETY: the build enables AVX2 and FMA (see the module docs).
    unsafe { _mm256_min_epu32(_mm256_add_epi32(_mm256_mullo_epi32(y, w), x), n_last) }
}

/// Eight texels `texels[idx[i]]` (4 bytes each).
#[inline]
#[target_feature(enable = "avx2,fma")]
fn gather8(texels: &[u8], idx: __m256i) -> __m256i {
    debug_assert!(texels.len() >= 4 && texels.len() % 4 == 0);
    // SAFETY: every index went through `index8` with the bound `FastLevel::last`,
    // `texels.len() / 4 - 1` of these texels (< 2^30, so positive as `i32`); the gather
    // reads 4 bytes at `texels.as_ptr() + 4 * idx`, inside the slice. Unaligned reads
    // are allowed.
    unsafe { _mm256_i32gather_epi32::<4>(texels.as_ptr().cast(), idx) }
}

/// The exact bilinear integers of eight lanes on `lvl`: `[A02, A13, B02, B13]`, the low
/// four lanes' `R` (lanes 0 | 2, 1 | 3, channels in order), then the high four's.
#[inline(always)]
fn tap8(lvl: &FastLevel<'_>, fs: &FastSampler, x: Axis8, y: Axis8) -> [__m256i; 4] {
    // SAFETY: the build enables AVX2 and FMA (see the module docs).
    unsafe {
        let texels = lvl.texels;
        debug_assert_eq!(lvl.last, (texels.len() / 4) as i32 - 1);
        let w = _mm256_set1_epi32(lvl.w);
        let adjacent = _mm256_movemask_epi8(_mm256_cmpeq_epi32(
            x.hi,
            _mm256_add_epi32(x.lo, _mm256_set1_epi32(1)),
        ));
        // Per row and four-lane half the texels (x0, x1) of each lane as one 8-byte element.
        let (r0, r1) = if adjacent == -1 && lvl.pair_last >= 0 {
            // Every lane's two texels of a row are neighbours in memory: one 8-byte read per
            // lane and row. The indices are clamped to `FastLevel::pair_last`, as
            // `gather_pairs` requires.
            let n_pair = _mm256_set1_epi32(lvl.pair_last);
            let (i0, i1) = (index8(x.lo, y.lo, w, n_pair), index8(x.lo, y.hi, w, n_pair));
            let halves = |i: __m256i| {
                [
                    gather_pairs(texels, _mm256_castsi256_si128(i)),
                    gather_pairs(texels, _mm256_extracti128_si256::<1>(i)),
                ]
            };
            (halves(i0), halves(i1))
        } else {
            let n_last = _mm256_set1_epi32(lvl.last);
            let row = |y: __m256i| {
                let t0 = gather8(texels, index8(x.lo, y, w, n_last));
                let t1 = gather8(texels, index8(x.hi, y, w, n_last));
                [
                    interleave(_mm256_castsi256_si128(t0), _mm256_castsi256_si128(t1)),
                    interleave(
                        _mm256_extracti128_si256::<1>(t0),
                        _mm256_extracti128_si256::<1>(t1),
                    ),
                ]
            };
            (row(y.lo), row(y.hi))
        };
        let wa = row_weights(x.alpha, fs.bits);
        let [a02, a13] = blend_half::<0>((r0[0], r1[0]), wa, y.alpha, fs.bits);
        let [b02, b13] = blend_half::<4>((r0[1], r1[1]), wa, y.alpha, fs.bits);
        [a02, a13, b02, b13]
    }
}

/// The exact bilinear integers of the four lanes `H..H + 4` from their rows' texel pairs
/// (`rows.0`: row `y0`, `rows.1`: row `y1`, lanes `H, H+1 | H+2, H+3`), the row weights
/// `wa` and column weights `beta` of all eight lanes: `[R of lanes H | H+2, R of lanes
/// H+1 | H+3]`, channels in order.
///
/// The row sums `t0 (2^b - α) + t1 α` come from [`row_sums`] (`vpmaddwd`, bytes times weights at most
/// `2^b <= 256`), the column `s0 (2^b - β) + s1 β = s0 · 2^b + (s1 - s0) β` in `i32`:
/// integers at most `255 · 2^16`, exact.
#[inline(always)]
fn blend_half<const H: i32>(
    (r0, r1): (__m256i, __m256i),
    wa: __m256i,
    beta: __m256i,
    bits: u32,
) -> [__m256i; 2] {
    // SAFETY: the build enables AVX2 and FMA (see the module docs).
    unsafe {
        let ([s0_02, s1_02], [s0_13, s1_13], (i02, i13)) = row_sums::<H>((r0, r1), wa);
        let (b02, b13) = (
            _mm256_permutevar8x32_epi32(beta, i02),
            _mm256_permutevar8x32_epi32(beta, i13),
        );
        let shift = _mm_cvtsi32_si128(bits as i32);
        let column = |s0: __m256i, s1: __m256i, b: __m256i| {
            _mm256_add_epi32(
                _mm256_sll_epi32(s0, shift),
                _mm256_mullo_epi32(_mm256_sub_epi32(s1, s0), b),
            )
        };
        [column(s0_02, s1_02, b02), column(s0_13, s1_13, b13)]
    }
}
