//! The fixed-point SSAA grid resolve for a linear target: horizontal taps first, then
//! vertical, both as exact integer sums, one rounding in between.
//!
//! * **Horizontal pass, per sample row.** Each sample row is read once, in order, and
//!   reduced to `W` RGBA values: `v = ⌊(Σ_i q_i · byte_i + 2⁸) / 2⁹⌋`, the weights `q`
//!   in Q15 (per output, summing to exactly 2¹⁵; [`LinearI16::q15`](super::LinearI16)),
//!   the sum exact in `i32`, the result rounded to nearest in units of 1/64 level (Q6,
//!   within `i16` by [`LinearI16::fits`](super::LinearI16)).
//! * **Vertical pass, per output row.** `out = clamp(⌊(Σ_j q_j · v_j + 2²⁰) / 2²¹⌋, 0,
//!   255)`, exact in `i32`.
//!
//! The sample buffer is streamed once, row after row (a band of output rows re-reads
//! the few sample rows it shares with the band above); the horizontally filtered rows
//! live in a ring of `P` row *pairs* (rows `2m` and `2m + 1` interleaved per value, so
//! that one `vpmaddwd` applies two vertical taps), small enough to stay in L2 while
//! every output row that needs them reads them.
//!
//! Error against exact arithmetic: the only roundings are the Q15 weights (at most
//! `n/257` level for `n` taps along an axis, see [`LinearI16`](super::LinearI16)) and
//! the Q6 intermediate (1/128 level), so the output is within one level of the f32
//! resolve (Lanczos-3 at 8x8, 48 taps per axis: under 0.5 level before the final
//! rounding). A constant image stays exactly constant: its weights sum to 2¹⁵, so both
//! sums are exact multiples.
//!
//! **Uniform chunks.** A chunk of the horizontal pass (64 outputs) whose samples, on
//! both rows of the pair, are one colour each (a background, a flat region) is not
//! filtered: each of its sums is the colour times 2¹⁵, so its values are `64·c`
//! exactly, written directly. The compare that decides it stops at the first
//! differing block of 32 samples. Images are unchanged (tested against the model);
//! on `sphere` about 65 % of the frame is background.
//!
//! The passes exist in AVX2 (`resolve_fixed_avx2.rs`, runtime-detected), in the same
//! file in a VNNI form (`vpdpwssd` in place of `vpmaddwd` + `vpaddd`) chosen where the
//! CPU has AVX-512 VNNI, and for `K` = 4 and 8 with windows of up to 8 vectors (every
//! filter to Lanczos-4 at 4x4) unrolled so that overlapping windows share their loads.
//! Without AVX2 the caller takes the autovectorised [`LinearI16`](super::LinearI16)
//! pass. The tests check every form bit for bit against a plain scalar model of the
//! two sums.

use rayon::prelude::*;

use super::{AxisTaps, LinearI16};

/// What the renderer knows of a row pair's samples before they are read: per tile
/// column of `width` samples, the one colour the tile's cells all have, if it knows one
/// (a tile no triangle touched holds the clear colour). Both rows of a pair lie in one
/// row of tiles. The horizontal pass takes a chunk over such tiles as uniform without
/// reading it; where nothing is known it compares the samples themselves.
#[derive(Clone, Copy, Debug, Default)]
pub(crate) struct KnownTiles<'a> {
    pub colours: &'a [Option<[u8; 4]>],
    pub width: usize,
}

impl KnownTiles<'_> {
    /// The colour all of `samples` have by the tiles they fall in, if known.
    #[must_use]
    fn colour(&self, samples: std::ops::Range<usize>) -> Option<[u8; 4]> {
        if self.width == 0 || samples.is_empty() {
            return None;
        }
        let tiles = samples.start / self.width..(samples.end - 1) / self.width + 1;
        let c = (*self.colours.get(tiles.start)?)?;
        self.colours
            .get(tiles)?
            .iter()
            .all(|&t| t == Some(c))
            .then_some(c)
    }
}

/// Interior outputs per chunk of the horizontal pass (a multiple of 16): each chunk's
/// samples are widened once into scratch small enough for L1.
const CHUNK: usize = 64;
use crate::sample_buffer::SampleBuffer;

#[cfg(target_arch = "x86_64")]
#[path = "resolve_fixed_avx2.rs"]
mod avx2;

/// Horizontal taps of every output pixel, in the form the AVX2 pass reads: a window of
/// whole 4-sample vectors starting at an even sample (`vectors > 0`), or the plain taps
/// when such a window does not fit in the row (tiny images).
#[derive(Debug)]
struct HTaps {
    /// Per output: first sample of the window.
    start: Vec<usize>,
    /// Per output: first vector in `wv` and vector count (0: use `q`).
    voff: Vec<usize>,
    vectors: Vec<usize>,
    /// Per output: first weight in `q` and count (the unpadded taps).
    qoff: Vec<usize>,
    qlen: Vec<usize>,
    /// Per 4-sample vector, the weights as `vpmaddwd` pairs them: lanes `[q0 q1] × 4`
    /// for samples 0 and 1 (low 128 bits), `[q2 q3] × 4` for samples 2 and 3.
    wv: Vec<[i16; 16]>,
    q: Vec<i16>,
    /// Interior outputs `fast.0..fast.1`: all with the weight vectors
    /// `wv[fast_voff..][..fast_vectors]` and window start `x·K + fast_d`.
    fast: (usize, usize),
    fast_d: isize,
    fast_voff: usize,
    fast_vectors: usize,
    /// Samples per output.
    k: usize,
}

impl HTaps {
    fn new(tx: &AxisTaps, k: usize) -> Self {
        let n = tx.outputs();
        let n_in = n * k;
        let mut t = Self {
            start: Vec::with_capacity(n),
            voff: Vec::with_capacity(n),
            vectors: Vec::with_capacity(n),
            qoff: Vec::with_capacity(n),
            qlen: Vec::with_capacity(n),
            wv: Vec::new(),
            q: Vec::new(),
            fast: (0, 0),
            fast_d: 0,
            fast_voff: 0,
            fast_vectors: 0,
            k,
        };
        let mut q = Vec::new();
        // The previous output's window relative to its own position and its
        // quantised taps: equal for every interior output, shared once.
        let mut prev: Option<(isize, isize, Vec<i16>)> = None;
        for x in 0..n {
            let (s, w) = tx.taps(x);
            LinearI16::q15(w, &mut q);
            let lead = s & 1;
            let len = (q.len() + lead).div_ceil(4) * 4;
            let fits = len <= n_in;
            let se = if fits { (s - lead).min(n_in - len) } else { s };
            let at = (x * k) as isize;
            let key = (se as isize - at, s as isize - at);
            if let Some((ps, pq, pw)) = &prev {
                if (*ps, *pq) == key && *pw == q {
                    t.start.push(se);
                    t.voff.push(t.voff[x - 1]);
                    t.vectors.push(t.vectors[x - 1]);
                    t.qoff.push(t.qoff[x - 1]);
                    t.qlen.push(q.len());
                    continue;
                }
            }
            t.start.push(se);
            t.qoff.push(t.q.len());
            t.qlen.push(q.len());
            t.q.extend_from_slice(&q);
            t.voff.push(t.wv.len());
            if fits {
                let mut padded = vec![0i16; len];
                padded[s - se..s - se + q.len()].copy_from_slice(&q);
                t.vectors.push(len / 4);
                t.wv.extend(
                    padded
                        .chunks_exact(4)
                        .map(|c| std::array::from_fn(|i| c[(i / 8) * 2 + i % 2])),
                );
            } else {
                t.vectors.push(0);
            }
            prev = Some((key.0, key.1, q.clone()));
        }
        // The longest run of outputs sharing one vector window (the interior).
        let (mut best, mut run) = ((0, 0), 0);
        for x in 0..=n {
            let same = x < n
                && x > run
                && t.vectors[x] > 0
                && t.voff[x] == t.voff[run]
                && t.start[x] as isize - (x * k) as isize
                    == t.start[run] as isize - (run * k) as isize;
            if !same {
                if x > run && t.vectors[run] > 0 && x - run > best.1 - best.0 {
                    best = (run, x);
                }
                run = x;
            }
        }
        if best.1 > best.0 {
            let a = best.0;
            t.fast = best;
            t.fast_d = t.start[a] as isize - (a * k) as isize;
            t.fast_voff = t.voff[a];
            t.fast_vectors = t.vectors[a];
        }
        t
    }

    /// The horizontal chunk that holds all of `outputs`, if one does (the vertical
    /// pass may then use its uniform-colour flag).
    #[inline]
    fn chunk_of(&self, outputs: std::ops::Range<usize>) -> Option<usize> {
        let (a, end) = self.chunked();
        let i = outputs.start.checked_sub(a)? / CHUNK;
        (outputs.end <= (a + CHUNK * (i + 1)).min(end)).then_some(i)
    }

    /// The outputs the horizontal pass takes in chunks of [`CHUNK`]: the interior
    /// run's whole groups of four.
    fn chunked(&self) -> (usize, usize) {
        let (a, b) = self.fast;
        (a, a + (b - a) / 4 * 4)
    }

    /// Values of one filtered row pair: 4 per output, then per chunk a flag (1: both
    /// rows' samples were one colour, the same) and that colour (RGBA bytes as an
    /// `i32`), which let the vertical pass skip groups of outputs inside such chunks.
    fn pair_len(&self) -> usize {
        let (a, end) = self.chunked();
        4 * self.start.len() + 2 * (end - a).div_ceil(CHUNK)
    }
}

#[cfg(target_arch = "x86_64")]
impl HTaps {
    /// Scratch values for one widened chunk of the horizontal pass.
    fn scratch(&self) -> usize {
        8 * ((CHUNK - 1) * self.k + 4 * self.fast_vectors)
    }
}

/// The most row pairs an output row reads: the widest window is `2·MAX_RADIUS·K + 2`
/// taps at K = 8 (`AxisTaps` spans the support, plus one for an odd start), i.e.
/// 130 pairs, with 2 to spare (132); [`applies`] checks it (a larger K through [`super::resolve_grid`] takes
/// the vertical-first passes).
const MAX_PAIRS: usize = (2 * texunit::kernel::MAX_RADIUS as usize * 8 + 4) / 2 + 2;

/// Vertical taps of every output row as row pairs: pairs `first..first + pairs` (rows
/// `2m`, `2m + 1`), each pair's two Q15 weights packed in one `i32` (low half: the
/// even row), the form `vpmaddwd` multiplies a pair-interleaved value by.
#[derive(Debug)]
struct VTaps {
    first: Vec<usize>,
    off: Vec<usize>,
    pairs: Vec<usize>,
    packed: Vec<i32>,
    /// The most pairs any output row reads: the ring's size.
    max_pairs: usize,
}

impl VTaps {
    fn new(ty: &AxisTaps) -> Self {
        let mut t = Self {
            first: Vec::new(),
            off: Vec::new(),
            pairs: Vec::new(),
            packed: Vec::new(),
            max_pairs: 0,
        };
        let mut q = Vec::new();
        for y in 0..ty.outputs() {
            let (s, w) = ty.taps(y);
            LinearI16::q15(w, &mut q);
            let lead = s & 1;
            let mut padded = vec![0i16; (q.len() + lead).div_ceil(2) * 2];
            padded[lead..lead + q.len()].copy_from_slice(&q);
            t.first.push(s / 2);
            t.off.push(t.packed.len());
            t.pairs.push(padded.len() / 2);
            t.max_pairs = t.max_pairs.max(padded.len() / 2);
            assert!(t.max_pairs <= MAX_PAIRS, "{} row pairs", t.max_pairs);
            t.packed.extend(
                padded
                    .chunks_exact(2)
                    .map(|p| i32::from(p[0] as u16) | (i32::from(p[1] as u16) << 16)),
            );
        }
        t
    }

    #[inline]
    fn taps(&self, y: usize) -> (usize, &[i32]) {
        let o = self.off[y];
        (self.first[y], &self.packed[o..o + self.pairs[y]])
    }
}

/// Whether the fixed-point two-pass resolve applies: K even (so every output's window
/// can start at an even sample and rows pair up), weights that fit ([`LinearI16::fits`]
/// on both axes), an AVX2 CPU, and a filter reaching past its own output pixel (more
/// than `K` taps per output: the tent and everything wider). The box of one pixel stays
/// on [`LinearBytes`](super::LinearBytes), which reads each sample once and is bound by
/// streaming them; the tent moved here once the passes were unrolled (13.7 → 11.9 ms
/// CPU on `resolve_time 4 tent`, medians of 3 interleaved runs, no uniform chunks).
pub(super) fn available(tx: &AxisTaps, ty: &AxisTaps, k: u32) -> bool {
    applies(tx, ty, k) && tx.width() > k as usize
}

/// [`available`] without the width rule (the tests run every filter through the path).
pub(super) fn applies(tx: &AxisTaps, ty: &AxisTaps, k: u32) -> bool {
    k >= 2
        && k % 2 == 0
        && LinearI16::fits(tx)
        && LinearI16::fits(ty)
        && (ty.width() + 1).div_ceil(2) <= MAX_PAIRS
        && avx2_detected()
}

#[cfg(target_arch = "x86_64")]
fn avx2_detected() -> bool {
    avx2::Avx2::detect().is_some()
}

#[cfg(not(target_arch = "x86_64"))]
fn avx2_detected() -> bool {
    false
}

/// Output rows per task: about four tasks per thread (each re-filters the sample rows
/// it shares with the band above, so fewer, taller bands), at least 8 rows.
fn band_rows(out_h: usize) -> usize {
    out_h
        .div_ceil(4 * rayon::current_num_threads().max(1))
        .max(8)
}

/// The resolve (see the module doc); `None` without AVX2 (check [`available`] first).
pub(super) fn resolve(
    buf: &SampleBuffer,
    k: usize,
    tx: &AxisTaps,
    ty: &AxisTaps,
) -> Option<Vec<[u8; 4]>> {
    #[cfg(target_arch = "x86_64")]
    {
        Some(resolve_on(Cpu::detect()?, buf, k, tx, ty))
    }
    #[cfg(not(target_arch = "x86_64"))]
    {
        let _ = (buf, k, tx, ty);
        None
    }
}

/// [`resolve`] in the SIMD form `cpu`.
pub(super) fn resolve_on(
    cpu: Cpu,
    buf: &SampleBuffer,
    k: usize,
    tx: &AxisTaps,
    ty: &AxisTaps,
) -> Vec<[u8; 4]> {
    #[cfg(target_arch = "x86_64")]
    {
        let (w, h) = (tx.outputs(), ty.outputs());
        let (ht, vt) = (HTaps::new(tx, k), VTaps::new(ty));
        let n_rows = h * k;
        let ring = vt.max_pairs;
        let stride = ht.pair_len();
        let mut pixels = vec![[0u8; 4]; w * h];
        let band = band_rows(h);
        pixels.par_chunks_mut(w * band).enumerate().for_each_init(
            || {
                (
                    vec![0i16; ht.scratch()],
                    vec![0i32; ring * stride],
                    vec![usize::MAX; ring],
                    Vec::with_capacity(ring),
                )
            },
            |(row16, pairs, tags, slots), (bi, out)| {
                let row = |r: usize| buf.row(r as u32).as_flattened();
                for (j, orow) in out.chunks_exact_mut(w).enumerate() {
                    let y = bi * band + j;
                    let (first, wp) = vt.taps(y);
                    slots.clear();
                    for m in first..first + wp.len() {
                        let slot = m % ring;
                        if tags[slot] != m {
                            let dst = &mut pairs[slot * stride..(slot + 1) * stride];
                            let pair = [row(2 * m), row(2 * m + 1)];
                            let ahead =
                                (2 * m + 3 < n_rows).then(|| [row(2 * m + 2), row(2 * m + 3)]);
                            let known = KnownTiles::default();
                            cpu.horizontal(pair, ahead, known, row16, &ht, dst);
                            tags[slot] = m;
                        }
                        slots.push(slot);
                    }
                    let pairs = &*pairs;
                    let mut refs: [&[i32]; MAX_PAIRS] = [&[]; MAX_PAIRS];
                    for (r, &slot) in refs.iter_mut().zip(slots.iter()) {
                        *r = &pairs[slot * stride..(slot + 1) * stride];
                    }
                    cpu.vertical(&refs[..slots.len()], wp, &ht, orow);
                }
            },
        );
        pixels
    }
    #[cfg(not(target_arch = "x86_64"))]
    {
        let _ = (buf, k, tx, ty);
        match cpu {}
    }
}

/// The interior window's vector count of the horizontal pass (the tests check that
/// they reach every unrolled form).
#[cfg(test)]
pub(super) fn interior_vectors(tx: &AxisTaps, k: usize) -> usize {
    HTaps::new(tx, k).fast_vectors
}

/// The two sums of the module doc as plain scalar loops, straight from the taps: what
/// the AVX2 path must reproduce bit for bit.
#[cfg(test)]
pub(super) fn model(buf: &SampleBuffer, k: usize, tx: &AxisTaps, ty: &AxisTaps) -> Vec<[u8; 4]> {
    let (w, h) = (tx.outputs(), ty.outputs());
    let mut q = Vec::new();
    let rows: Vec<Vec<[i32; 4]>> = (0..h * k)
        .map(|r| {
            let row = buf.row(r as u32);
            (0..w)
                .map(|x| {
                    let (s, wf) = tx.taps(x);
                    LinearI16::q15(wf, &mut q);
                    std::array::from_fn(|c| {
                        let sum: i32 = q
                            .iter()
                            .enumerate()
                            .map(|(i, &qi)| i32::from(qi) * i32::from(row[s + i][c]))
                            .sum();
                        (sum + (1 << 8)) >> 9
                    })
                })
                .collect()
        })
        .collect();
    let mut out = Vec::with_capacity(w * h);
    for y in 0..h {
        let (s, wf) = ty.taps(y);
        LinearI16::q15(wf, &mut q);
        for x in 0..w {
            out.push(std::array::from_fn(|c| {
                let sum: i32 = q
                    .iter()
                    .zip(&rows[s..])
                    .map(|(&qj, row)| i32::from(qj) * row[x][c])
                    .sum();
                ((sum + (1 << 20)) >> 21).clamp(0, 255) as u8
            }));
        }
    }
    out
}

/// The CPU token of the passes (AVX2, with or without VNNI: [`avx2::Avx2`]), chosen once
/// per resolve; uninhabited where they do not exist, so a [`Plan`] cannot be made there.
#[cfg(target_arch = "x86_64")]
pub(super) type Cpu = avx2::Avx2;
#[cfg(not(target_arch = "x86_64"))]
#[derive(Clone, Copy, Debug)]
pub(super) enum Cpu {}

#[cfg(all(test, not(target_arch = "x86_64")))]
impl Cpu {
    pub(super) fn forms() -> Vec<Self> {
        Vec::new()
    }
}

/// The two passes prepared once per frame for the fused render-and-resolve
/// (`crate::fused`), which runs them band by band: [`Plan::horizontal`] on each
/// sample-row pair as soon as its band is rendered, [`Plan::vertical`] on each output
/// row as soon as the pairs it reads are filtered. The sums are those of
/// [`resolve`], so the images are the same bit for bit (tested against it).
#[derive(Debug)]
pub(super) struct Plan {
    cpu: Cpu,
    ht: HTaps,
    vt: VTaps,
}

impl Plan {
    /// `None` without AVX2 (check [`available`] first).
    pub(super) fn new(tx: &AxisTaps, ty: &AxisTaps, k: usize) -> Option<Self> {
        #[cfg(target_arch = "x86_64")]
        let cpu = Cpu::detect()?;
        #[cfg(not(target_arch = "x86_64"))]
        let cpu: Cpu = {
            let _ = (tx, ty, k);
            return None;
        };
        #[allow(unreachable_code)]
        Some(Self {
            cpu,
            ht: HTaps::new(tx, k),
            vt: VTaps::new(ty),
        })
    }

    /// The row pairs output row `y` reads.
    pub(super) fn pairs(&self, y: usize) -> std::ops::Range<usize> {
        let (first, w) = self.vt.taps(y);
        first..first + w.len()
    }

    /// Values of one filtered row pair (see [`HTaps::pair_len`]).
    pub(super) fn pair_len(&self) -> usize {
        self.ht.pair_len()
    }

    /// `i16` scratch values [`Self::horizontal`] needs.
    pub(super) fn scratch(&self) -> usize {
        #[cfg(target_arch = "x86_64")]
        {
            self.ht.scratch()
        }
        #[cfg(not(target_arch = "x86_64"))]
        match self.cpu {}
    }

    /// The horizontal pass of one pair of sample rows into `dst` (`4·W` values),
    /// prefetching `ahead`.
    pub(super) fn horizontal(
        &self,
        rows: [&[u8]; 2],
        ahead: Option<[&[u8]; 2]>,
        known: KnownTiles<'_>,
        row16: &mut [i16],
        dst: &mut [i32],
    ) {
        #[cfg(target_arch = "x86_64")]
        self.cpu
            .horizontal(rows, ahead, known, row16, &self.ht, dst);
        #[cfg(not(target_arch = "x86_64"))]
        {
            let _ = (rows, ahead, known, row16, dst);
            match self.cpu {}
        }
    }

    /// The vertical pass of output row `y`: `pair(m)` is the filtered pair `m` of
    /// [`Self::pairs`]`(y)` (looked up once per pair and row).
    pub(super) fn vertical<'p>(
        &self,
        y: usize,
        pair: &dyn Fn(usize) -> &'p [i32],
        orow: &mut [[u8; 4]],
    ) {
        let (first, w) = self.vt.taps(y);
        let mut refs: [&[i32]; MAX_PAIRS] = [&[]; MAX_PAIRS];
        for (j, r) in refs.iter_mut().take(w.len()).enumerate() {
            *r = pair(first + j);
        }
        #[cfg(target_arch = "x86_64")]
        self.cpu.vertical(&refs[..w.len()], w, &self.ht, orow);
        #[cfg(not(target_arch = "x86_64"))]
        {
            let _ = (refs, orow);
            match self.cpu {}
        }
    }
}
#[cfg(all(test, target_arch = "x86_64"))]
mod speed {
    use super::*;
    use texunit::kernel::Kernel1d;

    /// Prints the nanoseconds of the horizontal pass per output pixel and sample row,
    /// per SIMD form, on two 1920-pixel 4x4 rows that stay in L1/L2 (the fastest of 40
    /// short runs, so that some run undisturbed on a shared machine), and checks that
    /// the forms wrote the same values: `cargo test --release -p rasterizer --lib
    /// horizontal_speed -- --ignored --nocapture`. A timing report, not a target: the
    /// speed targets are the frame benchmarks'.
    #[test]
    #[ignore]
    fn horizontal_speed() {
        let (w, k, reps) = (1920usize, 4usize, 100);
        let row: Vec<u8> = (0..4 * w * k).map(|i| (i * 7 % 251) as u8).collect();
        for kernel in [
            Kernel1d::Tent { radius: 1.0 },
            Kernel1d::mitchell_default(),
            Kernel1d::Lanczos { a: 3 },
        ] {
            let tx = AxisTaps::new(&kernel, k as u32, w as u32).unwrap();
            let ht = HTaps::new(&tx, k);
            let mut first: Option<Vec<i32>> = None;
            for cpu in Cpu::forms() {
                let mut row16 = vec![0i16; ht.scratch()];
                let mut dst = vec![0i32; ht.pair_len()];
                let best = (0..40)
                    .map(|_| {
                        let t = std::time::Instant::now();
                        for _ in 0..reps {
                            let known = KnownTiles::default();
                            cpu.horizontal([&row, &row], None, known, &mut row16, &ht, &mut dst);
                        }
                        t.elapsed().as_nanos()
                    })
                    .min()
                    .unwrap_or(0);
                let ns = best as f64 / (reps as f64 * 2.0 * w as f64);
                println!("{kernel} {cpu:?}: {ns:.3} ns per pixel and row");
                assert_eq!(
                    *first.get_or_insert_with(|| dst.clone()),
                    dst,
                    "{kernel} {cpu:?}"
                );
            }
        }
    }
}
