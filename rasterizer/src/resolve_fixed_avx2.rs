//! The AVX2 passes of the fixed-point grid resolve ([`super`]): the horizontal pass of
//! one sample row into one half of a row pair, and the vertical pass of one output row
//! from the ring of row pairs.
//!
//! Both are exact integer sums (`vpmaddwd`: two `i16 × i16` products added in `i32`),
//! so the order of the terms does not matter and the results equal the scalar model's
//! ([`super::model`], tested bit for bit). The entry points take an [`Avx2`] token, which
//! exists only once `is_x86_feature_detected!("avx2")` has said yes and says whether
//! AVX-512 VNNI with VL is there too, in which case the kernels multiply and accumulate
//! with one `vpdpwssd` ([`madd_acc`]); the kernels carry `#[target_feature(enable = "avx2")]`, so
//! the intrinsics are safe inside them, and the entry points call them in `unsafe`
//! blocks justified by the token. Loads and stores go through fixed-size array
//! references (in bounds by type) or, in the unrolled groups and the uniform test,
//! through pointers into a slice whose length was checked first (each `// SAFETY:`
//! comment gives the bound).
//!
//! A chunk whose samples are one colour per row is written as `64·c` without the taps
//! ([`uniform_pair`], or the renderer's [`KnownTiles`]); each filtered pair ends with
//! one flag and colour per chunk, which lets [`vertical_avx2`] write whole 16-output
//! groups of one colour directly.
#![allow(unsafe_code)]

use core::arch::x86_64::*;

use super::{HTaps, KnownTiles, CHUNK};

/// Proof that the CPU has AVX2 (see the module doc), and whether it also has AVX-512
/// VNNI with VL: the passes then multiply and accumulate with `vpdpwssd` (one
/// instruction for `vpmaddwd` + `vpaddd`, on 256-bit vectors), the same exact sums in
/// half the vector instructions. The horizontal pass is bound by the vector pipes (four
/// a cycle on Zen 4, `vpmaddwd` on two of them): at Lanczos-3 4x4 the adds were as many
/// as the products.
#[derive(Clone, Copy, Debug)]
pub(in crate::resolve) struct Avx2 {
    vnni: bool,
}

impl Avx2 {
    /// The widest form this CPU runs.
    pub(super) fn detect() -> Option<Self> {
        std::arch::is_x86_feature_detected!("avx2").then(|| Self {
            vnni: std::arch::is_x86_feature_detected!("avx512vl")
                && std::arch::is_x86_feature_detected!("avx512vnni"),
        })
    }

    /// Every form this CPU runs: the plain AVX2 one and, where it has VNNI, that one
    /// (the tests hold each to the scalar model).
    #[cfg(test)]
    pub(in crate::resolve) fn forms() -> Vec<Self> {
        Self::detect().map_or(Vec::new(), |c| {
            let mut v = vec![Self { vnni: false }];
            v.extend(c.vnni.then_some(c));
            v
        })
    }

    /// Filters the sample rows `2m`, `2m + 1` (`4·K·W` bytes each) horizontally into
    /// the pair `dst` ([`HTaps::pair_len`] values: `4·W`, each an `i16` pair, low half
    /// the even row, then the chunk flags), prefetching the rows of the next pair.
    /// `known` says which tiles the renderer knows to be one colour. `row16` is scratch
    /// of [`HTaps::scratch`] values.
    pub(super) fn horizontal(
        self,
        rows: [&[u8]; 2],
        ahead: Option<[&[u8]; 2]>,
        known: KnownTiles<'_>,
        row16: &mut [i16],
        taps: &HTaps,
        dst: &mut [i32],
    ) {
        // SAFETY: `self` exists only if the CPU supports AVX2, all `horizontal_avx2`
        // requires, and has `vnni` set only if it has AVX-512 VNNI and VL (the
        // `vpdpwssd` of the `VNNI` form).
        unsafe {
            if self.vnni {
                horizontal_avx2::<true>(rows, ahead, known, row16, taps, dst);
            } else {
                horizontal_avx2::<false>(rows, ahead, known, row16, taps, dst);
            }
        }
    }

    /// One output row from its row pairs: pair `j` ([`HTaps::pair_len`] values, the
    /// chunk flags included) is `pairs[j]`, with packed weights `w[j]`. The caller
    /// collects the pairs, so that the ring they live in can be one buffer (the
    /// whole-buffer resolve) or a ring of bands another task is writing one band of
    /// (the fused resolve, `crate::fused`).
    pub(super) fn vertical(self, pairs: &[&[i32]], w: &[i32], taps: &HTaps, out: &mut [[u8; 4]]) {
        // SAFETY: as in `horizontal`.
        unsafe {
            if self.vnni {
                vertical_avx2::<true>(pairs, w, taps, out);
            } else {
                vertical_avx2::<false>(pairs, w, taps, out);
            }
        }
    }
}

/// `acc + vpmaddwd(a, b)`: with `VNNI` one `vpdpwssd` (the caller holds an [`Avx2`]
/// token with `vnni` set), else `vpmaddwd` + `vpaddd`. Both wrap alike, so the sums are equal bit for
/// bit.
#[inline]
#[target_feature(enable = "avx2")]
fn madd_acc<const VNNI: bool>(acc: __m256i, a: __m256i, b: __m256i) -> __m256i {
    if VNNI {
        let mut acc = acc;
        // SAFETY: register-only arithmetic (no memory, stack or flags touched), reached
        // only from the `VNNI` instantiations, which only an `Avx2` token with `vnni`
        // set (a CPU with AVX-512 VNNI and VL) calls. Written as `asm!` because LLVM, for the generic
        // x86-64-v3 target, splits the `vpdpwssd` intrinsic back into `vpmaddwd` +
        // `vpaddd` to shorten the accumulation chain.
        unsafe {
            core::arch::asm!(
                "vpdpwssd {acc}, {a}, {b}",
                acc = inout(ymm_reg) acc,
                a = in(ymm_reg) a,
                b = in(ymm_reg) b,
                options(pure, nomem, nostack, preserves_flags),
            );
        }
        acc
    } else {
        _mm256_add_epi32(acc, _mm256_madd_epi16(a, b))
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

/// [`group4`] for `K = 4·S` and `G` weight vectors known when compiling: pixel `j`'s
/// window is vectors `S·j .. S·j + G` of the group, so the four windows overlap in all
/// but `S·3` vectors, and with the loops unrolled each of the `3·S + G` vectors is
/// loaded once (not `4·G` times) and multiplied by weights held in registers. Loads
/// bound [`group4`] (the windows of neighbouring pixels overlap by `G − S` vectors);
/// this form reads a quarter of them at Lanczos-3, 4x4.
#[inline]
#[target_feature(enable = "avx2")]
fn group4_fixed<const S: usize, const G: usize, const VNNI: bool>(
    row16: &[i16],
    at: usize,
    w: &[__m256i; G],
) -> [__m256i; 2] {
    let grp = &row16[at..at + 16 * (3 * S + G)];
    let v: [__m256i; 16] = std::array::from_fn(|i| {
        if i < 3 * S + G {
            // SAFETY: `16·i + 16 ≤ 16·(3·S + G) = grp.len()`: the 32 bytes read are
            // inside `grp`; `loadu` has no alignment requirement.
            unsafe { _mm256_loadu_si256(grp.as_ptr().add(16 * i).cast()) }
        } else {
            _mm256_setzero_si256()
        }
    });
    let mut acc = [_mm256_setzero_si256(); 4];
    for (j, a) in acc.iter_mut().enumerate() {
        for (g, w) in w.iter().enumerate() {
            *a = madd_acc::<VNNI>(*a, v[S * j + g], *w);
        }
    }
    [
        round_q6(fold2(acc[0], acc[1])),
        round_q6(fold2(acc[2], acc[3])),
    ]
}

/// [`groups`] through [`group4_fixed`].
#[inline]
#[target_feature(enable = "avx2")]
fn groups_fixed<const S: usize, const G: usize, const VNNI: bool>(
    even16: &[i16],
    odd16: &[i16],
    wv: &[[i16; 16]],
    out: &mut [i32],
) {
    let w: [__m256i; G] = std::array::from_fn(|g| load(&wv[g]));
    for (i, out) in out.chunks_exact_mut(16).enumerate() {
        let at = 64 * S * i;
        let e = group4_fixed::<S, G, VNNI>(even16, at, &w);
        let o = group4_fixed::<S, G, VNNI>(odd16, at, &w);
        let (lo, hi) = out.split_at_mut(8);
        store32(lo.try_into().expect("8 values"), interleave(e[0], o[0]));
        store32(hi.try_into().expect("8 values"), interleave(e[1], o[1]));
    }
}

/// The interior groups of one chunk: [`groups_fixed`] for the shapes it is compiled for
/// (`K` = 4 or 8, up to 8 weight vectors: Lanczos-4 at 4x4), else [`groups`].
#[inline]
#[target_feature(enable = "avx2")]
fn groups_any<const VNNI: bool>(
    even16: &[i16],
    odd16: &[i16],
    k: usize,
    wv: &[[i16; 16]],
    out: &mut [i32],
) {
    macro_rules! by_vectors {
        ($s:literal) => {
            match wv.len() {
                1 => groups_fixed::<$s, 1, VNNI>(even16, odd16, wv, out),
                2 => groups_fixed::<$s, 2, VNNI>(even16, odd16, wv, out),
                3 => groups_fixed::<$s, 3, VNNI>(even16, odd16, wv, out),
                4 => groups_fixed::<$s, 4, VNNI>(even16, odd16, wv, out),
                5 => groups_fixed::<$s, 5, VNNI>(even16, odd16, wv, out),
                6 => groups_fixed::<$s, 6, VNNI>(even16, odd16, wv, out),
                7 => groups_fixed::<$s, 7, VNNI>(even16, odd16, wv, out),
                8 => groups_fixed::<$s, 8, VNNI>(even16, odd16, wv, out),
                _ => groups(even16, odd16, k, wv, out),
            }
        };
    }
    match k {
        4 => by_vectors!(1),
        8 => by_vectors!(2),
        _ => groups(even16, odd16, k, wv, out),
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

/// The colour every sample of `src` (whole RGBA samples) has, if there is one. Exits at
/// the first 32-sample block that differs, so a textured chunk costs a few compares.
#[target_feature(enable = "avx2")]
fn uniform(src: &[u8]) -> Option<[u8; 4]> {
    let c: [u8; 4] = src.get(..4)?.try_into().ok()?;
    let cv = _mm256_set1_epi32(i32::from_le_bytes(c));
    let blocks = src.chunks_exact(128);
    let rest = blocks.remainder();
    for b in blocks {
        let eq = |i: usize| {
            // SAFETY: `b` is 128 readable bytes and `32·i + 32 ≤ 128` for `i ≤ 3`;
            // `loadu` has no alignment requirement.
            let v = unsafe { _mm256_loadu_si256(b.as_ptr().add(32 * i).cast()) };
            _mm256_cmpeq_epi32(v, cv)
        };
        let all = _mm256_and_si256(
            _mm256_and_si256(eq(0), eq(1)),
            _mm256_and_si256(eq(2), eq(3)),
        );
        if _mm256_movemask_epi8(all) != -1 {
            return None;
        }
    }
    rest.chunks_exact(4).all(|p| p == c).then_some(c)
}

/// The colours (RGBA bytes as `i32`) of a chunk whose two sample spans are each of one
/// colour (see [`uniform`]).
#[inline]
#[target_feature(enable = "avx2")]
fn uniform_pair(even: &[u8], odd: &[u8]) -> Option<(i32, i32)> {
    let e = uniform(even)?;
    let o = uniform(odd)?;
    Some((i32::from_le_bytes(e), i32::from_le_bytes(o)))
}

#[target_feature(enable = "avx2")]
fn horizontal_avx2<const VNNI: bool>(
    rows: [&[u8]; 2],
    ahead: Option<[&[u8]; 2]>,
    known: KnownTiles<'_>,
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
    let (values, flags) = dst.split_at_mut(4 * n);
    let mut x0 = a;
    while x0 < end {
        let x1 = (x0 + CHUNK).min(end);
        let flag = &mut flags[2 * ((x0 - a) / CHUNK)..][..2];
        let s0 = ((x0 * k) as isize + taps.fast_d) as usize;
        let len = (x1 - 1 - x0) * k + 4 * wv.len();
        let bytes = 4 * s0..4 * (s0 + len);
        let out = &mut values[4 * x0..4 * x1];
        let colours = match known.colour(s0..s0 + len) {
            Some(c) => Some((i32::from_le_bytes(c), i32::from_le_bytes(c))),
            None => uniform_pair(&rows[0][bytes.clone()], &rows[1][bytes.clone()]),
        };
        // A chunk of one colour on both rows: the vertical pass may skip its outputs.
        let same = colours.filter(|(e, o)| e == o);
        flag.copy_from_slice(&[i32::from(same.is_some()), same.map_or(0, |c| c.0)]);
        if let Some((e, o)) = colours {
            // Every window of the chunk reads one colour per row: each sum is that
            // colour times the weights' total, 2¹⁵ exactly, so each value is `64·c`.
            let [e, o] = [e, o].map(i32::to_le_bytes);
            let v: [i32; 4] =
                std::array::from_fn(|c| (i32::from(e[c]) << 6) | (i32::from(o[c]) << 22));
            for px in out.chunks_exact_mut(4) {
                px.copy_from_slice(&v);
            }
            x0 = x1;
            continue;
        }
        let next = |r: usize| ahead.map_or(&[][..], |a| &a[r][bytes.clone()]);
        widen_pairs(&rows[0][bytes.clone()], &mut even16[..4 * len], next(0));
        widen_pairs(&rows[1][bytes.clone()], &mut odd16[..4 * len], next(1));
        groups_any::<VNNI>(even16, odd16, k, wv, out);
        x0 = x1;
    }
    for x in (0..a).chain(end..n) {
        let (e, o) = (single(rows[0], taps, x), single(rows[1], taps, x));
        for c in 0..4 {
            let q6 = |s: i32| (s + (1 << 8)) >> 9;
            values[4 * x + c] = (q6(e[c]) & 0xFFFF) | (q6(o[c]) << 16);
        }
    }
}

/// The colour of a group of outputs inside horizontal chunk `chunk` if every pair the
/// output row reads was one colour there, the same on both rows and across all pairs
/// (the flags after the `flags` values of each pair).
#[inline]
fn uniform_group(pairs: &[&[i32]], flags: usize, chunk: usize) -> Option<i32> {
    let at = flags + 2 * chunk;
    let colour = *pairs.first()?.get(at + 1)?;
    pairs
        .iter()
        .all(|p| p[at] == 1 && p[at + 1] == colour)
        .then_some(colour)
}

#[target_feature(enable = "avx2")]
fn vertical_avx2<const VNNI: bool>(pairs: &[&[i32]], w: &[i32], taps: &HTaps, out: &mut [[u8; 4]]) {
    let n = out.len();
    let half = _mm256_set1_epi32(1 << 20);
    // Pixel order after the two in-lane packs: [0 2 4 6 | 1 3 5 7].
    let order = _mm256_setr_epi32(0, 4, 1, 5, 2, 6, 3, 7);
    for (g, bytes) in out.as_flattened_mut().chunks_exact_mut(64).enumerate() {
        if let Some(c) = taps
            .chunk_of(16 * g..16 * g + 16)
            .and_then(|i| uniform_group(pairs, 4 * n, i))
        {
            // Every pair is `64·c` on both rows here: the sum is `c` times 2²¹.
            for px in bytes.chunks_exact_mut(4) {
                px.copy_from_slice(&c.to_le_bytes());
            }
            continue;
        }
        let mut acc = [_mm256_setzero_si256(); 8];
        for (p, &wj) in pairs.iter().zip(w) {
            let at = 64 * g;
            let src = p[at..at + 64].chunks_exact(8);
            let wv = _mm256_set1_epi32(wj);
            for (a, s) in acc.iter_mut().zip(src) {
                let s = load32(s.try_into().expect("8 values"));
                *a = madd_acc::<VNNI>(*a, s, wv);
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

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn uniform_finds_one_colour_and_any_difference() {
        if Avx2::detect().is_none() {
            return;
        }
        let c = [3u8, 200, 17, 255];
        for n in [0usize, 1, 2, 31, 32, 33, 64, 100, 277] {
            let mut v: Vec<u8> = std::iter::repeat_n(c, n).flatten().collect();
            // SAFETY: AVX2 detected above.
            let got = unsafe { uniform(&v) };
            assert_eq!(got, (n > 0).then_some(c), "n={n}");
            for i in 0..v.len() * usize::from(n > 1) {
                v[i] ^= 0x40;
                // SAFETY: as above.
                assert_eq!(unsafe { uniform(&v) }, None, "n={n} byte {i}");
                v[i] ^= 0x40;
            }
        }
        let (e, o) = ([1u8, 2, 3, 255], [250u8, 0, 7, 255]);
        let even: Vec<u8> = std::iter::repeat_n(e, 40).flatten().collect();
        let odd: Vec<u8> = std::iter::repeat_n(o, 40).flatten().collect();
        // SAFETY: as above.
        let v = unsafe { uniform_pair(&even, &odd) };
        assert_eq!(v, Some((i32::from_le_bytes(e), i32::from_le_bytes(o))));
    }
}
