//! The AVX2 form of the UNORM8 taps of [`texel4`](super::texel4): the four lanes'
//! texel addresses in integer vector arithmetic, the texels read with hardware gathers
//! (two gathers per bilinear tap instead of 16 scalar loads with 16 bounds checks), the
//! rows blended by `vpmaddwd` on the bytes, results lane-major.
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
use crate::filter::texel4::Quad4;
use crate::level::Level;
use crate::sampler::Wrap;
use crate::unorm::UNORM8_SCALE;

/// `2^30`: the largest `|floor(x)|` the fast path takes (texel indices and their
/// products with the row width stay far inside `i32`).
const MAX_ABS: f32 = 1_073_741_824.0;

/// The bound on `|floor(u · size · 2^(bits+1))|` below which the fast path computes:
/// `2^(22 + bits)`, at most `2^30`, so `floor(x) - 2^bits`, the indices and their
/// products with the row width stay far inside `i32`. The portable path
/// (`bilinear::taps4`) is exact there too: it splits `floor(x)` by `2^(bits+1)` instead
/// of subtracting `2^bits` in `f32`, exact below `2^(25 + bits)`; so both give the same
/// integers. (It did subtract, which rounds where the difference falls into the next
/// binade past `2^24` as an odd multiple of its spacing: the two paths differed just
/// below `-2^k`, found by the probe-line test at `t · size · 2^9` near `-2^24`;
/// `texel4`'s binade-edge test covers it.)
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
pub(crate) struct FastAxis {
    pub(crate) size: f32,
    pub(crate) and: i32,
    pub(crate) hi: i32,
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
    pub(crate) repeat: [bool; 2],
    /// Sub-texel bits of the bilinear weights.
    pub(crate) bits: u32,
    /// `2^(bits+1)`, `2^bits`, `255 · 2^(2 bits)`, [`linear_bound`].
    pub(crate) unit: f32,
    one: f32,
    scale: f32,
    pub(crate) bound: f32,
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

/// A UNORM8 level prepared once per draw for the AVX2 taps (see the module docs).
#[derive(Clone, Copy, Debug)]
pub(crate) struct FastLevel<'a> {
    pub(crate) texels: &'a [u8],
    /// Row length in texels.
    pub(crate) w: i32,
    /// The last texel index, `texels.len() / 4 - 1`: the bound of single-texel reads.
    pub(crate) last: i32,
    /// The last index an 8-byte pair read may start at, `texels.len() / 4 - 2`; `-1` for
    /// a level of one texel, which has no pairs (and whose taps never find neighbours).
    pub(crate) pair_last: i32,
    pub(crate) s: FastAxis,
    pub(crate) t: FastAxis,
}

impl<'a> FastLevel<'a> {
    /// `lvl` (UNORM8 bytes `texels`) for sampler `k`; `None` when the fast path does not
    /// apply (a repeating axis that is not a power of two). A level of one texel takes
    /// it too (the far end of a minified plane reads it): its taps never read pairs.
    #[inline(always)]
    pub(crate) fn new(texels: &'a [u8], lvl: &Level, k: &FastSampler) -> Option<Self> {
        debug_assert_eq!(
            texels.len() / 4,
            lvl.width() as usize * lvl.height() as usize
        );
        // Below 2^30 texels (`MAX_TEXTURE_SIZE`), so both bounds fit `i32`.
        let count = (texels.len() / 4) as i32;
        Some(Self {
            texels,
            w: lvl.width() as i32,
            last: count - 1,
            pair_last: count - 2,
            s: FastAxis::new(lvl.axis_s(), k.repeat[0])?,
            t: FastAxis::new(lvl.axis_t(), k.repeat[1])?,
        })
    }

    /// Bilinear taps of four lanes at `(s, t)`; `None` outside the fast path's range.
    #[inline(always)]
    pub(crate) fn linear4(
        &self,
        fs: &FastSampler,
        s: Vec4,
        t: Vec4,
    ) -> Option<(Quad4, TapIndices)> {
        // SAFETY: this module is compiled only when the build enables AVX2 and FMA, all
        // that the intrinsics and `#[target_feature]` helpers here require; the gathers'
        // own safety is argued at `gather4` and `gather_pairs`. (The body is not a
        // `#[target_feature]` function itself so that it inlines into its callers.)
        unsafe {
            let (x, a) = linear_axis(fs, &self.s, s)?;
            let (y, b) = linear_axis(fs, &self.t, t)?;
            Some(self.tap((x, a), (y, b), fs))
        }
    }

    /// The bilinear tap of four lanes from their wrapped indices and weights along
    /// both axes: the rows' texel pairs gathered, blended by [`blend_rows`].
    #[inline]
    #[target_feature(enable = "avx2,fma")]
    fn tap(
        &self,
        (x, a): (Wrapped, __m128i),
        (y, b): (Wrapped, __m128i),
        fs: &FastSampler,
    ) -> (Quad4, TapIndices) {
        let texels = self.texels;
        debug_assert_eq!(self.last, (texels.len() / 4) as i32 - 1);
        let w = _mm_set1_epi32(self.w);
        let adjacent = _mm_movemask_epi8(_mm_cmpeq_epi32(
            x.hi,
            _mm_add_epi32(x.lo, _mm_set1_epi32(1)),
        ));
        // Per lane and row the texels (x0, x1) as one 8-byte element.
        let (r0, r1) = if adjacent == 0xffff && self.pair_last >= 0 {
            // Every lane's two texels of a row are neighbours in memory (no wrap between
            // them): one 8-byte read per lane and row.
            let n_pair = _mm_set1_epi32(self.pair_last);
            (
                gather_pairs(texels, index(x.lo, y.lo, w, n_pair)),
                gather_pairs(texels, index(x.lo, y.hi, w, n_pair)),
            )
        } else {
            let n_last = _mm_set1_epi32(self.last);
            let row = |y| {
                let t0 = gather4(texels, index(x.lo, y, w, n_last));
                let t1 = gather4(texels, index(x.hi, y, w, n_last));
                interleave(t0, t1)
            };
            (row(y.lo), row(y.hi))
        };
        let lane = blend_rows((r0, r1), (a, b), fs);
        let idx = TapIndices {
            x: [x.lo, x.hi],
            y: [y.lo, y.hi],
        };
        (Quad4 { lane }, idx)
    }

    /// Nearest taps of four lanes at `(s, t)`; `None` outside the fast path's range.
    #[inline(always)]
    pub(crate) fn nearest4(&self, s: Vec4, t: Vec4) -> Option<(Quad4, TapIndices)> {
        // SAFETY: as in `linear4`: the build enables AVX2 and FMA.
        unsafe {
            // `floor(u · size)` is exact at any magnitude, and so is the portable path's
            // remainder for the two wrap modes covered here.
            let x = wrap(&self.s, floor_within(s * self.s.size, MAX_ABS)?);
            let y = wrap(&self.t, floor_within(t * self.t.size, MAX_ABS)?);
            let n_last = _mm_set1_epi32(self.last);
            let g = gather4(self.texels, index(x, y, _mm_set1_epi32(self.w), n_last));
            Some((
                Quad4 {
                    lane: unorm_lanes(g),
                },
                TapIndices {
                    x: [x, x],
                    y: [y, y],
                },
            ))
        }
    }
}

/// The bilinear taps of two levels at the same four lanes' `(s, t)` (the two levels of
/// a trilinear probe): the coordinates of both in one 8-lane pass (level `lo` in the
/// low half, `hi` in the high half), then per level the tap of [`FastLevel::linear4`],
/// so each level's result is bit-identical to its own `linear4` (tested). `None` when either level is outside the fast path's range.
#[inline(always)]
pub(crate) fn linear4x2(
    lo: &FastLevel<'_>,
    hi: &FastLevel<'_>,
    fs: &FastSampler,
    s: Vec4,
    t: Vec4,
) -> Option<([Quad4; 2], [TapIndices; 2])> {
    // SAFETY: as in `FastLevel::linear4`: the build enables AVX2 and FMA; the gathers'
    // own safety is argued at `gather4` and `gather_pairs`.
    unsafe {
        let [xl, xh] = linear_axis8(fs, (&lo.s, &hi.s), s)?;
        let [yl, yh] = linear_axis8(fs, (&lo.t, &hi.t), t)?;
        let (ql, il) = lo.tap(xl, yl, fs);
        let (qh, ih) = hi.tap(xh, yh, fs);
        Some(([ql, qh], [il, ih]))
    }
}

/// Two quads' trilinear taps: per quad, its two levels' colours and tap indices.
pub(crate) type PairTaps = ([[Quad4; 2]; 2], [[TapIndices; 2]; 2]);

/// [`linear4x2`] of two quads at once, each on its own two levels (`levels[q]`, at
/// `s[q], t[q]`): the four levels' coordinates and taps in one straight run, so the two
/// quads' chains of dependent steps overlap. Each level's result is that of
/// [`linear4x2`] (the same steps per lane). `None` when a level is outside the fast
/// path's range.
#[inline(always)]
pub(crate) fn linear4x2_pair(
    levels: [(&FastLevel<'_>, &FastLevel<'_>); 2],
    fs: &FastSampler,
    s: [Vec4; 2],
    t: [Vec4; 2],
) -> Option<PairTaps> {
    // SAFETY: as in `linear4x2`.
    unsafe {
        let [(a_lo, a_hi), (b_lo, b_hi)] = levels;
        let [xal, xah] = linear_axis8(fs, (&a_lo.s, &a_hi.s), s[0])?;
        let [xbl, xbh] = linear_axis8(fs, (&b_lo.s, &b_hi.s), s[1])?;
        let [yal, yah] = linear_axis8(fs, (&a_lo.t, &a_hi.t), t[0])?;
        let [ybl, ybh] = linear_axis8(fs, (&b_lo.t, &b_hi.t), t[1])?;
        let (qal, ial) = a_lo.tap(xal, yal, fs);
        let (qbl, ibl) = b_lo.tap(xbl, ybl, fs);
        let (qah, iah) = a_hi.tap(xah, yah, fs);
        let (qbh, ibh) = b_hi.tap(xbh, ybh, fs);
        Some(([[qal, qah], [qbl, qbh]], [[ial, iah], [ibl, ibh]]))
    }
}

/// `[t0[0], t1[0], t0[1], t1[1] | t0[2], t1[2], t0[3], t1[3]]`: two texels per lane as
/// one 8-byte element, the layout [`gather_pairs`] reads.
#[inline]
#[target_feature(enable = "avx2,fma")]
pub(crate) fn interleave(t0: __m128i, t1: __m128i) -> __m256i {
    _mm256_set_m128i(_mm_unpackhi_epi32(t0, t1), _mm_unpacklo_epi32(t0, t1))
}

/// The bilinear blend of four lanes, lane-major. `rows.0`, `rows.1` hold per lane the
/// texels `(x0, x1)` of rows `y0`, `y1` (8 bytes per lane, lanes `0, 1 | 2, 3`);
/// `alpha.0`, `alpha.1` the integer weights `a`, `b` of `x1`, `y1` (units of `2^-bits`).
///
/// The same exact integer as the portable blend, `(t00 (1-a) + t10 a)(1-b) +
/// (t01 (1-a) + t11 a) b` in units of `2^-2bits`, divided by the same `255 · 2^2bits`:
/// the row sums come from `vpmaddwd` (bytes times 16-bit weights up to `2^bits <= 256`,
/// below `2^16`), the column blend in `f32` is exact (products and sum below
/// `255 · 2^16 < 2^24`), so the results are bit-identical.
#[inline]
#[target_feature(enable = "avx2,fma")]
fn blend_rows(
    (r0, r1): (__m256i, __m256i),
    (a, b): (__m128i, __m128i),
    fs: &FastSampler,
) -> [Vec4; 4] {
    let wa = row_weights(_mm256_castsi128_si256(a), fs.bits);
    let ([s0_02, s1_02], [s0_13, s1_13], (i02, i13)) = row_sums::<0>((r0, r1), wa);
    let b1 = _mm256_castps128_ps256(_mm_cvtepi32_ps(b));
    let b0 = _mm256_sub_ps(_mm256_set1_ps(fs.one), b1);
    let col = |s0: __m256i, s1: __m256i, idx: __m256i| {
        let (w0, w1) = (
            _mm256_permutevar8x32_ps(b0, idx),
            _mm256_permutevar8x32_ps(b1, idx),
        );
        let sum = _mm256_fmadd_ps(
            _mm256_cvtepi32_ps(s1),
            w1,
            _mm256_mul_ps(_mm256_cvtepi32_ps(s0), w0),
        );
        _mm256_div_ps(sum, _mm256_set1_ps(fs.scale))
    };
    let (o02, o13) = (col(s0_02, s1_02, i02), col(s0_13, s1_13, i13));
    [
        Vec4::from(_mm256_castps256_ps128(o02)),
        Vec4::from(_mm256_castps256_ps128(o13)),
        Vec4::from(_mm256_extractf128_ps::<1>(o02)),
        Vec4::from(_mm256_extractf128_ps::<1>(o13)),
    ]
}

/// Per lane the 16-bit pair `(2^bits - α, α)` of the row weights, from the integer
/// weights `α` (one per 32-bit lane): what [`row_sums`] multiplies the texel pairs by.
#[inline(always)]
pub(crate) fn row_weights(alpha: __m256i, bits: u32) -> __m256i {
    // SAFETY: this module is compiled only when the build enables AVX2 and FMA.
    unsafe {
        _mm256_or_si256(
            _mm256_sub_epi32(_mm256_set1_epi32(1 << bits), alpha),
            _mm256_slli_epi32::<16>(alpha),
        )
    }
}

/// The row sums `t0 (2^bits - α) + t1 α` per channel (integers below `2^16`, from
/// `vpmaddwd` on the bytes) of the four lanes `H..H + 4`: `rows.0`, `rows.1` hold per
/// lane the texels `(x0, x1)` of rows `y0`, `y1` (8 bytes per lane, lanes `H, H+1 |
/// H+2, H+3`), `wa` the [`row_weights`] of all the lanes (lane `k` in element `k`).
/// Returns `[s0, s1]` of lanes `H | H+2`, `[s0, s1]` of lanes `H+1 | H+3` (channels in
/// order), and the two permutations that spread a per-lane value over those layouts,
/// for the column weights.
///
/// Shared by the isotropic taps ([`blend_rows`]) and the probe lines (`line_avx2`);
/// always inlined (a plain function: its intrinsics are sound to call because this
/// module is compiled only with AVX2 and FMA), so its results stay in registers.
#[allow(clippy::type_complexity)]
#[inline(always)]
pub(crate) fn row_sums<const H: i32>(
    (r0, r1): (__m256i, __m256i),
    wa: __m256i,
) -> ([__m256i; 2], [__m256i; 2], (__m256i, __m256i)) {
    // SAFETY: this module is compiled only when the build enables AVX2 and FMA.
    unsafe {
        // Per lane [t0 rgba, t1 rgba] -> [t0r, t1r, t0g, t1g, t0b, t1b, t0a, t1a].
        let pairs = _mm256_setr_epi8(
            0, 4, 1, 5, 2, 6, 3, 7, 8, 12, 9, 13, 10, 14, 11, 15, 0, 4, 1, 5, 2, 6, 3, 7, 8, 12, 9,
            13, 10, 14, 11, 15,
        );
        let z = _mm256_setzero_si256();
        let (p0, p1) = (
            _mm256_shuffle_epi8(r0, pairs),
            _mm256_shuffle_epi8(r1, pairs),
        );
        // Widened to 16 bits: lanes [H | H+2] from the low 8 bytes of each half,
        // [H+1 | H+3] from the high ones.
        let (r0_02, r0_13) = (_mm256_unpacklo_epi8(p0, z), _mm256_unpackhi_epi8(p0, z));
        let (r1_02, r1_13) = (_mm256_unpacklo_epi8(p1, z), _mm256_unpackhi_epi8(p1, z));
        let (i02, i13) = (
            _mm256_setr_epi32(H, H, H, H, H + 2, H + 2, H + 2, H + 2),
            _mm256_setr_epi32(H + 1, H + 1, H + 1, H + 1, H + 3, H + 3, H + 3, H + 3),
        );
        let (wa02, wa13) = (
            _mm256_permutevar8x32_epi32(wa, i02),
            _mm256_permutevar8x32_epi32(wa, i13),
        );
        (
            [
                _mm256_madd_epi16(r0_02, wa02),
                _mm256_madd_epi16(r1_02, wa02),
            ],
            [
                _mm256_madd_epi16(r0_13, wa13),
                _mm256_madd_epi16(r1_13, wa13),
            ],
            (i02, i13),
        )
    }
}

/// Four packed RGBA8 texels decoded to `[0, 1]` (`byte / 255`), one per lane.
#[inline]
#[target_feature(enable = "avx2,fma")]
fn unorm_lanes(g: __m128i) -> [Vec4; 4] {
    let scale = _mm256_set1_ps(UNORM8_SCALE);
    let l01 = _mm256_div_ps(_mm256_cvtepi32_ps(_mm256_cvtepu8_epi32(g)), scale);
    let l23 = _mm256_div_ps(
        _mm256_cvtepi32_ps(_mm256_cvtepu8_epi32(_mm_unpackhi_epi64(g, g))),
        scale,
    );
    [
        Vec4::from(_mm256_castps256_ps128(l01)),
        Vec4::from(_mm256_extractf128_ps::<1>(l01)),
        Vec4::from(_mm256_castps256_ps128(l23)),
        Vec4::from(_mm256_extractf128_ps::<1>(l23)),
    ]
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
/// integer weight `alpha` (units of `2^-bits`), as the portable `taps4`
/// computes them: `fixed = floor(u · size · 2^(bits+1)) - 2^bits`,
/// `i0 = fixed >> (bits + 1)`, `alpha = (fixed mod 2^(bits+1)) >> 1`.
#[inline]
#[target_feature(enable = "avx2,fma")]
fn linear_axis(l: &FastSampler, a: &FastAxis, st: Vec4) -> Option<(Wrapped, __m128i)> {
    let f = floor_within(st * a.size * l.unit, l.bound)?;
    let fixed = _mm_sub_epi32(f, _mm_set1_epi32(1 << l.bits));
    let i0 = _mm_sra_epi32(fixed, _mm_cvtsi32_si128(l.bits as i32 + 1));
    let frac = _mm_and_si128(fixed, _mm_set1_epi32((2 << l.bits) - 1));
    let alpha = _mm_srli_epi32::<1>(frac);
    let i1 = _mm_add_epi32(i0, _mm_set1_epi32(1));
    Some((
        Wrapped {
            lo: wrap(a, i0),
            hi: wrap(a, i1),
        },
        alpha,
    ))
}

/// [`linear_axis`] of two levels at once: lanes `0..4` on axis `axes.0`, `4..8` on
/// `axes.1`, both at the four coordinates `st`; the same integer steps per lane, the
/// result split per level.
#[inline]
#[target_feature(enable = "avx2,fma")]
fn linear_axis8(
    l: &FastSampler,
    axes: (&FastAxis, &FastAxis),
    st: Vec4,
) -> Option<[(Wrapped, __m128i); 2]> {
    let st = __m128::from(st);
    // `st · size · unit` per half: the same two f32 products as `linear_axis`.
    let scaled = |a: &FastAxis| __m128::from(Vec4::from(st) * a.size * l.unit);
    let x = _mm256_set_m128(scaled(axes.1), scaled(axes.0));
    let f = _mm256_round_ps::<{ _MM_FROUND_TO_NEG_INF | _MM_FROUND_NO_EXC }>(x);
    let abs = _mm256_and_ps(f, _mm256_castsi256_ps(_mm256_set1_epi32(i32::MAX)));
    // NaN compares false, so it leaves the fast path too.
    if _mm256_movemask_ps(_mm256_cmp_ps::<_CMP_LT_OQ>(abs, _mm256_set1_ps(l.bound))) != 0xff {
        return None;
    }
    let fixed = _mm256_sub_epi32(_mm256_cvtps_epi32(f), _mm256_set1_epi32(1 << l.bits));
    let i0 = _mm256_sra_epi32(fixed, _mm_cvtsi32_si128(l.bits as i32 + 1));
    let frac = _mm256_and_si256(fixed, _mm256_set1_epi32((2 << l.bits) - 1));
    let alpha = _mm256_srli_epi32::<1>(frac);
    let i1 = _mm256_add_epi32(i0, _mm256_set1_epi32(1));
    let and = _mm256_set_m128i(_mm_set1_epi32(axes.1.and), _mm_set1_epi32(axes.0.and));
    let top = _mm256_set_m128i(_mm_set1_epi32(axes.1.hi), _mm_set1_epi32(axes.0.hi));
    let wrap = |i: __m256i| {
        _mm256_min_epi32(
            _mm256_max_epi32(_mm256_and_si256(i, and), _mm256_setzero_si256()),
            top,
        )
    };
    let (lo, hi) = (wrap(i0), wrap(i1));
    let half = |v: __m256i, h: usize| {
        if h == 0 {
            _mm256_castsi256_si128(v)
        } else {
            _mm256_extracti128_si256::<1>(v)
        }
    };
    Some(core::array::from_fn(|h| {
        (
            Wrapped {
                lo: half(lo, h),
                hi: half(hi, h),
            },
            half(alpha, h),
        )
    }))
}

/// Texel indices `y · w + x`, kept at most `n_last` (they are inside the level by
/// construction; the clamp is what makes the gathers' safety local).
#[inline]
#[target_feature(enable = "avx2,fma")]
fn index(x: __m128i, y: __m128i, w: __m128i, n_last: __m128i) -> __m128i {
    _mm_min_epu32(_mm_add_epi32(_mm_mullo_epi32(y, w), x), n_last)
}

/// Four texel pairs `texels[idx[i]], texels[idx[i] + 1]` (8 bytes each), as the 32-bit
/// elements `[t(idx0), t(idx0 + 1), t(idx1), ...]`.
#[inline]
#[target_feature(enable = "avx2,fma")]
pub(crate) fn gather_pairs(texels: &[u8], idx: __m128i) -> __m256i {
    debug_assert!(texels.len() >= 8 && texels.len() % 4 == 0);
    // SAFETY: every index went through `index` with the bound `FastLevel::pair_last`,
    // `texels.len() / 4 - 2` of these texels, and only when it is at least 0 (< 2^30,
    // so positive as `i32`); the gather reads 8 bytes at `texels.as_ptr() + 4 * idx`,
    // which ends at most at the slice's end. Unaligned reads are allowed.
    unsafe { _mm256_i32gather_epi64::<4>(texels.as_ptr().cast(), idx) }
}

/// Four texels `texels[idx[i]]` (4 bytes each).
#[inline]
#[target_feature(enable = "avx2,fma")]
fn gather4(texels: &[u8], idx: __m128i) -> __m128i {
    debug_assert!(texels.len() >= 4 && texels.len() % 4 == 0);
    // SAFETY: every index went through `index`, which clamps it to `FastLevel::last`,
    // `texels.len() / 4 - 1` of these texels (< 2^30, so positive as `i32`); the gather
    // reads 4 bytes at `texels.as_ptr() + 4 * idx`, inside the slice. Unaligned reads
    // are allowed.
    unsafe { _mm_i32gather_epi32::<4>(texels.as_ptr().cast(), idx) }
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
