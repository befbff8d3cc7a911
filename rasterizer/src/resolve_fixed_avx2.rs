//! The AVX2 passes of the fixed-point grid resolve ([`super`]): the horizontal pass of
//! one sample row into one half of a row pair, and the vertical pass of one output row
//! from the ring of row pairs.
//!
//! Both are exact integer sums (`vpmaddwd`: two `i16 × i16` products added in `i32`),
//! so the order of the terms does not matter and the results equal the scalar model's
//! ([`super::model`], tested bit for bit). The entry points take an [`Avx2`] token, which
//! exists only once `is_x86_feature_detected!("avx2")` has said yes; the kernels carry
//! `#[target_feature(enable = "avx2")]`, so the intrinsics are safe inside them, and the
//! entry points call them in `unsafe` blocks justified by the token. Every load and
//! store goes through a fixed-size array reference, so it is in bounds by type.
#![allow(unsafe_code)]

use core::arch::x86_64::*;

use super::HTaps;

/// Proof that the CPU has AVX2 (see the module doc).
#[derive(Clone, Copy, Debug)]
pub(super) struct Avx2(());

impl Avx2 {
    pub(super) fn detect() -> Option<Self> {
        std::arch::is_x86_feature_detected!("avx2").then_some(Self(()))
    }

    /// Filters the sample rows `2m`, `2m + 1` (`4·K·W` bytes each) horizontally into
    /// the pair `dst` (`4·W` values, each an `i16` pair: low half the even row),
    /// prefetching the rows of the next pair. `row16` is scratch of [`HTaps::scratch`]
    /// values.
    pub(super) fn horizontal(
        self,
        rows: [&[u8]; 2],
        ahead: Option<[&[u8]; 2]>,
        row16: &mut [i16],
        taps: &HTaps,
        dst: &mut [i32],
    ) {
        // SAFETY: `self` exists only if the CPU supports AVX2, all `horizontal_avx2`
        // requires.
        unsafe { horizontal_avx2(rows, ahead, row16, taps, dst) }
    }

    /// One output row from its row pairs: pair `j` (at least `4·out.len()` values) is
    /// `pairs[j]`, with packed weights `w[j]`. The caller collects the pairs, so that
    /// the ring they live in can be one buffer (the whole-buffer resolve) or a ring of
    /// bands another task is writing one band of (the fused resolve, `crate::fused`).
    pub(super) fn vertical(self, pairs: &[&[i32]], w: &[i32], out: &mut [[u8; 4]]) {
        // SAFETY: as in `horizontal`: the token proves AVX2.
        unsafe { vertical_avx2(pairs, w, out) }
    }
}

#[inline]
#[target_feature(enable = "avx2")]
fn load(a: &[i16; 16]) -> __m256i {
    // SAFETY: `a` is 32 readable bytes; `loadu` has no alignment requirement.
    unsafe { _mm256_loadu_si256(a.as_ptr().cast()) }
}

#[inline]
#[target_feature(enable = "avx2")]
fn load32(a: &[i32; 8]) -> __m256i {
    // SAFETY: `a` is 32 readable bytes; `loadu` has no alignment requirement.
    unsafe { _mm256_loadu_si256(a.as_ptr().cast()) }
}

#[inline]
#[target_feature(enable = "avx2")]
fn store32(a: &mut [i32; 8], v: __m256i) {
    // SAFETY: `a` is 32 writable bytes; `storeu` has no alignment requirement.
    unsafe { _mm256_storeu_si256(a.as_mut_ptr().cast(), v) }
}

/// Interior pixels per widened chunk of the horizontal pass (a multiple of 4).
pub(super) const CHUNK: usize = 64;

/// Bytes → `i16`, each pair of samples as `[r0 r1 g0 g1 b0 b1 a0 a1]` (the lanes
/// `vpmaddwd` pairs are one channel of two neighbouring samples).
#[target_feature(enable = "avx2")]
fn widen_pairs(src: &[u8], dst: &mut [i16], ahead: &[u8]) {
    let shuffle = _mm_setr_epi8(0, 4, 1, 5, 2, 6, 3, 7, 8, 12, 9, 13, 10, 14, 11, 15);
    let whole = src.len() / 16 * 16;
    let (src, s_tail) = src.split_at(whole);
    let (dst, d_tail) = dst.split_at_mut(whole);
    for (i, (s, d)) in src
        .chunks_exact(16)
        .zip(dst.chunks_exact_mut(16))
        .enumerate()
    {
        if i % 4 == 0 && !ahead.is_empty() {
            // Sample rows are read once, from memory: ask for the same line of the row
            // the next pair reads.
            _mm_prefetch::<_MM_HINT_T0>(ahead[16 * i..].as_ptr().cast());
        }
        // SAFETY: `s` is 16 readable bytes; `loadu` has no alignment requirement.
        let v = unsafe { _mm_loadu_si128(s.as_ptr().cast()) };
        let v = _mm256_cvtepu8_epi16(_mm_shuffle_epi8(v, shuffle));
        // SAFETY: `d` is 32 writable bytes; `storeu` has no alignment requirement.
        unsafe { _mm256_storeu_si256(d.as_mut_ptr().cast(), v) };
    }
    for (s, d) in s_tail.chunks_exact(8).zip(d_tail.chunks_exact_mut(8)) {
        for c in 0..4 {
            d[2 * c] = i16::from(s[c]);
            d[2 * c + 1] = i16::from(s[4 + c]);
        }
    }
}

/// The pair shuffle of [`widen_pairs`] for 4 samples (16 bytes).
#[inline]
#[target_feature(enable = "avx2")]
fn widen4(s: &[u8; 16]) -> __m256i {
    let shuffle = _mm_setr_epi8(0, 4, 1, 5, 2, 6, 3, 7, 8, 12, 9, 13, 10, 14, 11, 15);
    // SAFETY: `s` is 16 readable bytes; `loadu` has no alignment requirement.
    let v = unsafe { _mm_loadu_si128(s.as_ptr().cast()) };
    _mm256_cvtepu8_epi16(_mm_shuffle_epi8(v, shuffle))
}

/// Σ over the window's vectors of `vpmaddwd(samples, weights)`, widening the bytes on
/// the fly: per 128-bit half, the RGBA sums of one sample pair.
#[inline]
#[target_feature(enable = "avx2")]
fn window(src: &[u8], start: usize, wv: &[[i16; 16]]) -> __m256i {
    let win = src[4 * start..4 * start + 16 * wv.len()].chunks_exact(16);
    let mut acc = _mm256_setzero_si256();
    for (s, w) in win.zip(wv) {
        let s = widen4(s.try_into().expect("16 bytes"));
        acc = _mm256_add_epi32(acc, _mm256_madd_epi16(s, load(w)));
    }
    acc
}

/// `⌊(v + 2⁸) / 2⁹⌋` per `i32` lane: the Q6 value.
#[inline]
#[target_feature(enable = "avx2")]
fn round_q6(v: __m256i) -> __m256i {
    _mm256_srai_epi32::<9>(_mm256_add_epi32(v, _mm256_set1_epi32(1 << 8)))
}

/// `[a | b]` from two pixels' window sums: each pixel's two sample-pair halves added.
#[inline]
#[target_feature(enable = "avx2")]
fn fold2(a: __m256i, b: __m256i) -> __m256i {
    _mm256_add_epi32(
        _mm256_permute2x128_si256::<0x20>(a, b),
        _mm256_permute2x128_si256::<0x31>(a, b),
    )
}

/// Four interior pixels `x..x + 4` (window start `x·K + d`, shared weights `wv`): their
/// Q6 values as `[x | x + 1]` and `[x + 2 | x + 3]`.
#[inline]
#[target_feature(enable = "avx2")]
fn group4(row16: &[i16], at: usize, k: usize, wv: &[[i16; 16]]) -> [__m256i; 2] {
    // Pixel j's window is `row16[at + 4·K·j..][..16·wv.len()]`: all four inside `grp`.
    let grp = &row16[at..at + 12 * k + 16 * wv.len()];
    let p = grp.as_ptr();
    let mut acc = [_mm256_setzero_si256(); 4];
    for (g, w) in wv.iter().enumerate() {
        let w = load(w);
        for (j, a) in acc.iter_mut().enumerate() {
            // SAFETY: `4·K·j + 16·g + 16 ≤ 12·K + 16·wv.len() = grp.len()` for `j ≤ 3`,
            // `g < wv.len()`: the 32 bytes read are inside `grp`; `loadu` has no alignment
            // requirement.
            let s = unsafe { _mm256_loadu_si256(p.add(4 * k * j + 16 * g).cast()) };
            *a = _mm256_add_epi32(*a, _mm256_madd_epi16(s, w));
        }
    }
    [
        round_q6(fold2(acc[0], acc[1])),
        round_q6(fold2(acc[2], acc[3])),
    ]
}

/// The interior groups of one chunk, both rows of the pair, into `out` (4 values per
/// pixel, a multiple of 4 pixels).
#[inline]
#[target_feature(enable = "avx2")]
fn groups(even16: &[i16], odd16: &[i16], k: usize, wv: &[[i16; 16]], out: &mut [i32]) {
    for (i, out) in out.chunks_exact_mut(16).enumerate() {
        let at = 16 * k * i;
        let e = group4(even16, at, k, wv);
        let o = group4(odd16, at, k, wv);
        let (lo, hi) = out.split_at_mut(8);
        store32(lo.try_into().expect("8 values"), interleave(e[0], o[0]));
        store32(hi.try_into().expect("8 values"), interleave(e[1], o[1]));
    }
}

/// A row pair's values: the even row's in the low halves, the odd row's in the high.
#[inline]
#[target_feature(enable = "avx2")]
fn interleave(even: __m256i, odd: __m256i) -> __m256i {
    _mm256_blend_epi16::<0xAA>(even, _mm256_slli_epi32::<16>(odd))
}

/// One pixel with its own taps (the edges, the interior's last few): its four sums.
#[inline]
#[target_feature(enable = "avx2")]
fn single(src: &[u8], taps: &HTaps, x: usize) -> [i32; 4] {
    let v = taps.vectors[x];
    if v > 0 {
        let o = taps.voff[x];
        let a = window(src, taps.start[x], &taps.wv[o..o + v]);
        let s = _mm_add_epi32(_mm256_castsi256_si128(a), _mm256_extracti128_si256::<1>(a));
        let mut o = [0i32; 4];
        // SAFETY: `o` is 16 writable bytes; `storeu` has no alignment requirement.
        unsafe { _mm_storeu_si128(o.as_mut_ptr().cast(), s) };
        o
    } else {
        // A window that does not fit the row: the plain taps from the bytes.
        let (s, q) = (
            taps.start[x],
            &taps.q[taps.qoff[x]..taps.qoff[x] + taps.qlen[x]],
        );
        std::array::from_fn(|c| {
            q.iter()
                .enumerate()
                .map(|(i, &qi)| i32::from(qi) * i32::from(src[4 * (s + i) + c]))
                .sum()
        })
    }
}

#[target_feature(enable = "avx2")]
fn horizontal_avx2(
    rows: [&[u8]; 2],
    ahead: Option<[&[u8]; 2]>,
    row16: &mut [i16],
    taps: &HTaps,
    dst: &mut [i32],
) {
    let n = taps.start.len();
    let (a, b) = taps.fast;
    let end = a + (b - a) / 4 * 4;
    let wv = &taps.wv[taps.fast_voff..taps.fast_voff + taps.fast_vectors];
    let k = taps.k;
    let (even16, odd16) = row16.split_at_mut(row16.len() / 2);
    // The interior in chunks of `CHUNK` pixels: each chunk's samples of both rows
    // widened once into `row16` (small enough to stay in L1), then read by every
    // window over them.
    let mut x0 = a;
    while x0 < end {
        let x1 = (x0 + CHUNK).min(end);
        let s0 = ((x0 * k) as isize + taps.fast_d) as usize;
        let len = (x1 - 1 - x0) * k + 4 * wv.len();
        let bytes = 4 * s0..4 * (s0 + len);
        let next = |r: usize| ahead.map_or(&[][..], |a| &a[r][bytes.clone()]);
        widen_pairs(&rows[0][bytes.clone()], &mut even16[..4 * len], next(0));
        widen_pairs(&rows[1][bytes.clone()], &mut odd16[..4 * len], next(1));
        groups(even16, odd16, k, wv, &mut dst[4 * x0..4 * x1]);
        x0 = x1;
    }
    for x in (0..a).chain(end..n) {
        let (e, o) = (single(rows[0], taps, x), single(rows[1], taps, x));
        for c in 0..4 {
            let q6 = |s: i32| (s + (1 << 8)) >> 9;
            dst[4 * x + c] = (q6(e[c]) & 0xFFFF) | (q6(o[c]) << 16);
        }
    }
}

#[target_feature(enable = "avx2")]
fn vertical_avx2(pairs: &[&[i32]], w: &[i32], out: &mut [[u8; 4]]) {
    let n = out.len();
    let half = _mm256_set1_epi32(1 << 20);
    // Pixel order after the two in-lane packs: [0 2 4 6 | 1 3 5 7].
    let order = _mm256_setr_epi32(0, 4, 1, 5, 2, 6, 3, 7);
    for (g, bytes) in out.as_flattened_mut().chunks_exact_mut(64).enumerate() {
        let mut acc = [_mm256_setzero_si256(); 8];
        for (p, &wj) in pairs.iter().zip(w) {
            let at = 64 * g;
            let src = p[at..at + 64].chunks_exact(8);
            let wv = _mm256_set1_epi32(wj);
            for (a, s) in acc.iter_mut().zip(src) {
                let s = load32(s.try_into().expect("8 values"));
                *a = _mm256_add_epi32(*a, _mm256_madd_epi16(s, wv));
            }
        }
        let v = acc.map(|a| _mm256_srai_epi32::<21>(_mm256_add_epi32(a, half)));
        for (d, v) in bytes.chunks_exact_mut(32).zip(v.chunks_exact(4)) {
            let lo = _mm256_packs_epi32(v[0], v[1]);
            let hi = _mm256_packs_epi32(v[2], v[3]);
            let b = _mm256_permutevar8x32_epi32(_mm256_packus_epi16(lo, hi), order);
            // SAFETY: `d` is 32 writable bytes; `storeu` has no alignment requirement.
            unsafe { _mm256_storeu_si256(d.as_mut_ptr().cast(), b) };
        }
    }
    for (x, o) in out.iter_mut().enumerate().skip(16 * (n / 16)) {
        *o = std::array::from_fn(|c| {
            let sum: i32 = pairs
                .iter()
                .zip(w)
                .map(|(p, &wj)| {
                    let v = p[4 * x + c];
                    i32::from(v as i16) * i32::from(wj as i16) + (v >> 16) * (wj >> 16)
                })
                .sum();
            ((sum + (1 << 20)) >> 21).clamp(0, 255) as u8
        });
    }
}
