//! SSAA render and resolve fused band by band: the samples are resolved while they
//! are still in cache, and the full-size sample buffer never exists.
//!
//! # Why
//!
//! Rendering the whole `K·W × K·H` sample grid and resolving it afterwards streams
//! the sample buffer through DRAM twice (written by the tiles, read by the resolve):
//! 132 MB at 4x4 and 1920x1080 (four times the 32 MiB L3; 264 MB of traffic a frame). The resolve of a real frame
//! measured 18–20 ms for Lanczos-3 against 14.8 ms on a synthetic, already-mapped
//! buffer, and 2 threads resolved only 1.3–1.6x faster than one, which suggested a
//! resolve bound by memory. Here the grid is rendered one *band* at a time (one row of
//! [`TILE_SIZE`]-row tiles, ~2 MB at 4x4 1920 wide) into a small ring of bands, and
//! the output rows whose samples are complete are resolved right behind it, while the
//! samples are in L2/L3.
//!
//! # Schedule
//!
//! Step `s` runs, as one parallel batch (work-stealing over tiles and resolve pieces):
//!
//! * the tiles of band `s`;
//! * every output row whose sample rows were all rendered by step `s − 1`, straight
//!   from the sample ring: for the vertical-first resolve in pieces of
//!   [`ROWS_PER_TASK`] rows; for the two-pass resolve ([`GridPlan::two_pass`]) as one
//!   task that filters each sample-row pair once, when the first row needing it comes,
//!   into a ring of filtered pairs carried from step to step ([`PairRing`], in L2),
//!   then runs the vertical pass.
//!
//! After the last band, one more step resolves the last rows. The sample ring holds
//! exactly the bands the schedule reads while the next one is written (computed from
//! the taps, [`Rings::new`]): 2 bands (~2 MB each at 4x4 1920 wide) for the box at
//! K = 1, 2, 4, 8, 3 for the box at odd K, the tent and the filters up to Lanczos-3,
//! 6 for the widest kernel
//! ([`texunit::kernel::MAX_RADIUS`] = 16 px at K = 8: a 256-row window). Against the
//! 132 MB buffer at 4x4 (0.53 GB at 8x8) of render-then-resolve, that also saves the
//! page faults of a fresh buffer each frame.
//!
//! # What it saved (measured, README "Anti-aliasing performance")
//!
//! The SSAA 4x4 frame got 15–45 % faster (loaded sittings; the tiles no longer write
//! 132 MB to DRAM through freshly faulted pages), the resolve's own work about as much
//! as before: in cache the two-pass resolve is bound by its own instructions (six
//! `vpmaddwd` plus loads and adds per output pixel and sample row for Lanczos-3 at
//! 4x4), not by memory as the 1.3–1.6x 2-thread scaling of the unfused resolve
//! suggested. A cheaper frame raises the resolve's share: on merged main (README, the
//! 17:05–17:30 UTC sittings) the < 10 % target holds for the box on both scenes and the tent
//! and Gaussian on `plane` only.
//!
//! # Identical images
//!
//! Every output row is computed by the same functions with the same taps as
//! [`crate::resolve::resolve_grid`] ([`GridPlan`]); the split into pieces does not
//! change any sum (see `rows_piece` and the exact integer passes), and the tiles are
//! the same tiles. `tests/aa.rs` compares fused and unfused images byte for byte.
//!
//! # Time accounting
//!
//! The resolve no longer has a wall-clock interval of its own. Each task measures its
//! own wall time ([`Instant`], ~25 ns a call, one pair per task: ~8k tiles and a few
//! hundred resolve tasks a 4x4 frame, under 0.5 ms); [`Fused::resolve_busy`] sums the resolve tasks' times over all
//! threads and [`Fused::render_busy`] the tiles'. On an otherwise idle core a task's
//! wall time is its CPU time; preemption by other processes inflates both sums alike.

use std::sync::atomic::{AtomicUsize, Ordering};
use std::sync::Mutex;
use std::time::{Duration, Instant};

use rayon::prelude::*;

use crate::bin::TILE_SIZE;
use crate::resolve::{GridPlan, GridScratch, KnownTiles};
use crate::stats::FrameStats;

/// Rows of a band (one row of tiles).
const BAND: usize = TILE_SIZE as usize;
/// Output rows per resolve task after a band (K = 4: 16 rows ready a band, 4 tasks).
const ROWS_PER_TASK: usize = 4;

/// A tiled renderer of a sample grid (`samples = 1` per cell), one tile at a time.
pub(crate) trait BandRender: Sync {
    /// The shaders' per-tile state.
    type Local: Send + Default;
    /// Per-thread scratch.
    type Scratch: Send;

    /// Fresh scratch for one thread.
    fn scratch(&self) -> Self::Scratch;

    /// Renders tile `index` (tile-row-major over the grid), whose top-left cell is
    /// `(x, y)`, into `rows` (its row segments, top first), every cell written.
    fn tile(
        &self,
        index: usize,
        x: u32,
        y: u32,
        rows: Vec<&mut [[u8; 4]]>,
        scratch: &mut Self::Scratch,
    ) -> (FrameStats, Self::Local);

    /// Folds `b` (later tiles) into `a`.
    fn merge(a: &mut Self::Local, b: Self::Local);

    /// The one colour every cell of tile `index` will have, if known before rendering
    /// (a tile no triangle touches: the clear colour). The two-pass resolve then
    /// filters no chunk that lies inside such tiles.
    fn uniform_tile(&self, index: usize) -> Option<[u8; 4]>;
}

/// What [`run`] returns.
#[derive(Debug)]
pub(crate) struct Fused<L> {
    /// The resolved image, row-major (empty if the resolve was skipped).
    pub pixels: Vec<[u8; 4]>,
    /// Merged tile statistics.
    pub stats: FrameStats,
    /// Merged shader state.
    pub local: L,
    /// Time inside tile tasks, summed over threads.
    pub render_busy: Duration,
    /// Time inside resolve tasks, summed over threads.
    pub resolve_busy: Duration,
}

/// The sample ring's size and the step at which each output row is resolved.
#[derive(Debug, Clone, PartialEq, Eq)]
struct Rings {
    /// Sample bands in the ring.
    samples: usize,
    /// `ready[y]`: the step that resolves output row `y` (non-decreasing).
    ready: Vec<usize>,
}

impl Rings {
    /// The schedule of the module doc for `h` output rows, `rows(y)` the sample rows
    /// output row `y` reads.
    fn new(h: usize, rows: impl Fn(usize) -> std::ops::Range<usize>) -> Self {
        // A row is resolved one step after its last band is rendered; never before
        // the row above it, so each step's rows are one contiguous run.
        let mut ready = Vec::with_capacity(h);
        let mut prev = 0;
        for y in 0..h {
            let r = rows(y);
            let last = r.end.max(r.start + 1) - 1;
            prev = prev.max(last / BAND + 1);
            ready.push(prev);
        }
        // The oldest band each step reads, against the one it renders: the ring
        // holds both and everything between.
        let mut span = 2;
        for (y, &s) in ready.iter().enumerate() {
            span = span.max(s.saturating_sub(rows(y).start / BAND) + 1);
        }
        Self {
            samples: span,
            ready,
        }
    }
}

/// The two-pass resolve's filtered row pairs: a ring of the most pairs one output row
/// reads (pair `m` in slot `m mod n`, `tags` saying which pair a slot holds), carried
/// from step to step: ~390 KB for Lanczos-3 at 4x4 1920 wide, so the vertical pass
/// reads them from L2 (a ring of whole bands of pairs, filtered by parallel tasks,
/// measured slower: its 3 MB were read back from L3 by every output row).
struct PairRing {
    pairs: Vec<i32>,
    tags: Vec<usize>,
}

/// One task of a step.
enum Work<'a> {
    /// Tile `index` at `(x, y)` with its rows.
    Tile {
        index: usize,
        x: u32,
        y: u32,
        rows: Vec<&'a mut [[u8; 4]]>,
    },
    /// Two-pass: output rows `y0..` into `out` (whole rows), filtering the pairs they
    /// read that `ring` does not hold yet (one such task per step).
    Pairs {
        y0: usize,
        out: &'a mut [[u8; 4]],
        ring: &'a mut PairRing,
    },
    /// Vertical-first: output rows `y0..` into `out` (whole rows).
    Rows { y0: usize, out: &'a mut [[u8; 4]] },
}

/// A ring of bands: `slots[i]` holds band `tags[i]`.
struct Ring<T> {
    slots: Vec<Vec<T>>,
    tags: Vec<usize>,
}

impl<T: Copy + Default> Ring<T> {
    fn new(bands: usize, len: usize) -> Self {
        Self {
            slots: (0..bands).map(|_| vec![T::default(); len]).collect(),
            tags: vec![usize::MAX; bands],
        }
    }

    /// The slot of band `write` (mutable, retagged) and read views of the others.
    fn split(&mut self, write: Option<usize>) -> (Option<&mut [T]>, RingView<'_, T>) {
        let n = self.slots.len();
        let w = write.map(|b| b % n.max(1));
        if let (Some(b), Some(i)) = (write, w) {
            self.tags[i] = b;
        }
        let mut out = None;
        let mut views = Vec::with_capacity(n);
        for (i, s) in self.slots.iter_mut().enumerate() {
            if Some(i) == w {
                out = Some(&mut s[..]);
                views.push(None);
            } else {
                views.push(Some(&s[..]));
            }
        }
        (
            out,
            RingView {
                views,
                tags: &self.tags,
            },
        )
    }
}

/// Read-only bands of a [`Ring`] during one step.
struct RingView<'a, T> {
    views: Vec<Option<&'a [T]>>,
    tags: &'a [usize],
}

impl<'a, T> RingView<'a, T> {
    /// Band `b`'s slot.
    ///
    /// # Panics
    /// If band `b` is not in the ring or is the one being written: the ring sizes of
    /// [`Rings::new`] exclude that, so it would be a bug of this module.
    #[inline]
    fn band(&self, b: usize) -> &'a [T] {
        let i = b % self.views.len();
        assert_eq!(self.tags[i], b, "band {b} is not in the ring");
        self.views[i].expect("band being written is not read")
    }
}

/// Renders the `gw × gh` sample grid with `r` and resolves it with `plan` (when
/// `resolve`; otherwise renders only, for timing), band by band as the module doc
/// describes.
pub(crate) fn run<R: BandRender>(
    r: &R,
    gw: usize,
    gh: usize,
    plan: &GridPlan<'_>,
    progress: Option<&AtomicUsize>,
    resolve: bool,
) -> Fused<R::Local> {
    let (w, h) = plan.size();
    let two_pass = plan.two_pass();
    let bands = gh.div_ceil(BAND);
    let tiles_x = gw.div_ceil(BAND);
    // The sample rows each output row reads (two-pass: those of its pairs).
    let rows_of = |y: usize| {
        let r = plan.reads(y);
        if two_pass {
            2 * r.start..2 * r.end
        } else {
            r
        }
    };
    let rings = Rings::new(h, rows_of);
    let mut samples = Ring::<[u8; 4]>::new(rings.samples, BAND * gw);
    let pair_len = plan.pair_len();
    let ring_pairs = if two_pass && resolve {
        (0..h).map(|y| plan.reads(y).len()).max().unwrap_or(0)
    } else {
        0
    };
    let mut pair_ring = PairRing {
        pairs: vec![0; ring_pairs * pair_len],
        tags: vec![usize::MAX; ring_pairs],
    };
    let mut pixels = vec![[0u8; 4]; if resolve { w * h } else { 0 }];
    // Per band and tile column, the colour the tile is known to have.
    let known: Vec<Option<[u8; 4]>> = if two_pass && resolve {
        (0..bands * tiles_x).map(|i| r.uniform_tile(i)).collect()
    } else {
        Vec::new()
    };
    let mut rest: &mut [[u8; 4]] = &mut pixels;
    let threads = rayon::current_num_threads().max(1);
    let scratch: Vec<Mutex<(R::Scratch, Option<GridScratch>)>> = (0..threads)
        .map(|_| Mutex::new((r.scratch(), resolve.then(|| plan.scratch()))))
        .collect();
    let mut stats = FrameStats::default();
    let mut local = R::Local::default();
    let (mut render_busy, mut resolve_busy) = (Duration::ZERO, Duration::ZERO);
    let last_step = if resolve {
        rings.ready.last().copied().unwrap_or(0).max(bands - 1)
    } else {
        bands - 1
    };
    let mut next_row = 0;
    for s in 0..=last_step {
        // Output rows resolved at this step.
        let y0 = next_row;
        let mut y1 = y0;
        if resolve {
            while y1 < h && rings.ready[y1] <= s {
                y1 += 1;
            }
        }
        next_row = y1;
        let (band_buf, sview) = samples.split((s < bands).then_some(s));
        // The step's tasks, each with its own disjoint `&mut` piece.
        let mut items: Vec<Work<'_>> = Vec::with_capacity(tiles_x + 16);
        if y1 > y0 {
            let (out, tail) = std::mem::take(&mut rest).split_at_mut((y1 - y0) * w);
            rest = tail;
            if two_pass {
                items.push(Work::Pairs {
                    y0,
                    out,
                    ring: &mut pair_ring,
                });
            } else {
                for (i, out) in out.chunks_mut(ROWS_PER_TASK * w).enumerate() {
                    items.push(Work::Rows {
                        y0: y0 + i * ROWS_PER_TASK,
                        out,
                    });
                }
            }
        }
        if let Some(buf) = band_buf {
            let top = s * BAND;
            let bh = (gh - top).min(BAND);
            let mut tiles: Vec<Vec<&mut [[u8; 4]]>> =
                (0..tiles_x).map(|_| Vec::with_capacity(bh)).collect();
            for row in buf[..bh * gw].chunks_mut(gw) {
                for (t, seg) in tiles.iter_mut().zip(row.chunks_mut(BAND)) {
                    t.push(seg);
                }
            }
            for (tx, rows) in tiles.into_iter().enumerate() {
                items.push(Work::Tile {
                    index: s * tiles_x + tx,
                    x: (tx * BAND) as u32,
                    y: top as u32,
                    rows,
                });
            }
        }
        let sample_row = |row: usize| -> &[u8] {
            let b = sview.band(row / BAND);
            b[(row % BAND) * gw..(row % BAND + 1) * gw].as_flattened()
        };
        let (st, lo, rb, sb) = items
            .into_par_iter()
            .with_max_len(1)
            .map(|work| {
                let i = rayon::current_thread_index().unwrap_or(0) % threads;
                let mut guard = scratch[i].try_lock();
                // A thread never runs two tasks at once here (tasks do not nest), so
                // the lock is free; a fresh scratch covers the impossible case.
                let mut spare = None;
                let (rs, gs) = match guard.as_deref_mut() {
                    Ok(g) => (&mut g.0, &mut g.1),
                    Err(_) => {
                        let sp = spare.insert((r.scratch(), resolve.then(|| plan.scratch())));
                        (&mut sp.0, &mut sp.1)
                    }
                };
                let t = Instant::now();
                match work {
                    Work::Tile { index, x, y, rows } => {
                        let (st, lo) = r.tile(index, x, y, rows, rs);
                        if let Some(p) = progress {
                            p.fetch_add(1, Ordering::Relaxed);
                        }
                        (st, lo, t.elapsed(), Duration::ZERO)
                    }
                    Work::Pairs { y0, out, ring } => {
                        let gs = gs.as_mut().expect("resolve scratch");
                        let n = ring.tags.len();
                        for (j, orow) in out.chunks_exact_mut(w).enumerate() {
                            let y = y0 + j;
                            for m in plan.reads(y) {
                                let slot = m % n;
                                if ring.tags[slot] == m {
                                    continue;
                                }
                                let rows = [sample_row(2 * m), sample_row(2 * m + 1)];
                                // Prefetch the next pair only inside a rendered band.
                                let ahead = ((2 * m + 2) % BAND != 0 && 2 * m + 3 < gh)
                                    .then(|| [sample_row(2 * m + 2), sample_row(2 * m + 3)]);
                                let dst = &mut ring.pairs[slot * pair_len..(slot + 1) * pair_len];
                                let band = 2 * m / BAND;
                                let known = KnownTiles {
                                    colours: known
                                        .get(band * tiles_x..(band + 1) * tiles_x)
                                        .unwrap_or(&[]),
                                    width: BAND,
                                };
                                plan.horizontal(rows, ahead, known, gs, dst);
                                ring.tags[slot] = m;
                            }
                            let pairs = &ring.pairs;
                            let pair =
                                |m: usize| &pairs[(m % n) * pair_len..(m % n + 1) * pair_len];
                            plan.vertical(y, &pair, orow);
                        }
                        (
                            FrameStats::default(),
                            R::Local::default(),
                            Duration::ZERO,
                            t.elapsed(),
                        )
                    }
                    Work::Rows { y0, out } => {
                        let gs = gs.as_mut().expect("resolve scratch");
                        plan.rows(&sample_row, y0, out, gs);
                        (
                            FrameStats::default(),
                            R::Local::default(),
                            Duration::ZERO,
                            t.elapsed(),
                        )
                    }
                }
            })
            .reduce(
                || {
                    (
                        FrameStats::default(),
                        R::Local::default(),
                        Duration::ZERO,
                        Duration::ZERO,
                    )
                },
                |(mut sa, mut la, ra, qa), (sb, lb, rb, qb)| {
                    sa.add_tile(&sb);
                    R::merge(&mut la, lb);
                    (sa, la, ra + rb, qa + qb)
                },
            );
        stats.add_tile(&st);
        R::merge(&mut local, lo);
        render_busy += rb;
        resolve_busy += sb;
    }
    debug_assert!(!resolve || next_row == h);
    Fused {
        pixels,
        stats,
        local,
        render_busy,
        resolve_busy,
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::hash::mix64;
    use crate::resolve::{resolve_grid, Encoding, GridTaps};
    use crate::sample_buffer::SampleBuffer;
    use texunit::kernel::{Kernel1d, MAX_RADIUS};

    /// Noise: every cell's bytes from a hash of its position (so every tap counts).
    struct Noise {
        gw: usize,
        /// Tile columns, from the left, that are one flat colour in even tile rows
        /// (declared through `uniform_tile`); every other tile is noise.
        flat: usize,
    }

    /// The flat tiles' colour.
    const FLAT: [u8; 4] = [10, 200, 30, 255];

    impl Noise {
        fn flat_tile(&self, tx: usize, ty: usize) -> bool {
            tx < self.flat && ty % 2 == 0
        }

        fn cell(&self, x: usize, y: usize) -> [u8; 4] {
            if self.flat_tile(x / BAND, y / BAND) {
                return FLAT;
            }
            let v = mix64((y * self.gw + x) as u64).to_le_bytes();
            [v[0], v[1], v[2], v[3]]
        }

        fn buffer(&self, gh: usize) -> SampleBuffer {
            let gw = self.gw;
            let data = (0..gw * gh).map(|i| self.cell(i % gw, i / gw)).collect();
            SampleBuffer::from_vec(gw as u32, gh as u32, 1, data).unwrap()
        }
    }

    impl BandRender for Noise {
        type Local = u64;
        type Scratch = ();

        fn scratch(&self) {}

        fn tile(
            &self,
            index: usize,
            x: u32,
            y: u32,
            rows: Vec<&mut [[u8; 4]]>,
            (): &mut (),
        ) -> (FrameStats, u64) {
            let tiles_x = self.gw.div_ceil(BAND);
            assert_eq!(index, (y as usize / BAND) * tiles_x + x as usize / BAND);
            for (r, row) in rows.into_iter().enumerate() {
                for (c, v) in row.iter_mut().enumerate() {
                    *v = self.cell(x as usize + c, y as usize + r);
                }
            }
            (FrameStats::default(), 1)
        }

        fn merge(a: &mut u64, b: u64) {
            *a += b;
        }

        fn uniform_tile(&self, index: usize) -> Option<[u8; 4]> {
            let tiles_x = self.gw.div_ceil(BAND);
            self.flat_tile(index % tiles_x, index / tiles_x)
                .then_some(FLAT)
        }
    }

    /// The fused render-and-resolve of noise against `resolve_grid` of the same
    /// buffer, byte for byte: every K, odd sizes (bands that do not divide the grid,
    /// one band, many), narrow to the widest kernel (rings of 2 to 10 bands), both
    /// encodings, 1 and 2 threads.
    #[test]
    fn fused_noise_equals_render_then_resolve() {
        let mut kernels = crate::resolve::tests::kernels();
        kernels.extend([
            Kernel1d::Box { radius: 3.3 },
            Kernel1d::Tent { radius: MAX_RADIUS },
        ]);
        let sizes = [(1, 1), (7, 5), (37, 29), (45, 70)];
        for threads in [1, 2] {
            let pool = rayon::ThreadPoolBuilder::new()
                .num_threads(threads)
                .build()
                .unwrap();
            for k in 1..=8u32 {
                for &(w, h) in &sizes {
                    let (gw, gh) = ((w * k) as usize, (h * k) as usize);
                    let noise = Noise { gw, flat: 0 };
                    let buf = noise.buffer(gh);
                    for kernel in &kernels {
                        for enc in [Encoding::Linear, Encoding::Srgb] {
                            let want = resolve_grid(&buf, k, w, h, kernel, enc).unwrap();
                            let taps = GridTaps::new(kernel, k, w, h).unwrap();
                            let plan = GridPlan::new(&taps, k, enc);
                            let p = AtomicUsize::new(0);
                            let f = pool.install(|| run(&noise, gw, gh, &plan, Some(&p), true));
                            let tiles = gw.div_ceil(BAND) * gh.div_ceil(BAND);
                            assert_eq!(f.local as usize, tiles);
                            assert_eq!(p.into_inner(), tiles);
                            assert!(
                                f.pixels == want.pixels(),
                                "K {k}, {w}x{h}, {kernel:?}, {enc:?}, {threads} threads"
                            );
                        }
                    }
                }
            }
        }
    }

    /// Tiles declared flat (`uniform_tile`) next to noise: the two-pass resolve takes
    /// their chunks as uniform without reading them, and must still equal
    /// `resolve_grid` of the same samples (which compares them) byte for byte.
    #[test]
    fn fused_known_flat_tiles_equal_render_then_resolve() {
        let mut taken = 0;
        for k in [2u32, 4, 8] {
            let (w, h) = (300u32, 53u32);
            let (gw, gh) = ((w * k) as usize, (h * k) as usize);
            let noise = Noise {
                gw,
                flat: gw.div_ceil(BAND) / 2,
            };
            let buf = noise.buffer(gh);
            for kernel in crate::resolve::tests::kernels() {
                let want = resolve_grid(&buf, k, w, h, &kernel, Encoding::Linear).unwrap();
                let taps = GridTaps::new(&kernel, k, w, h).unwrap();
                let plan = GridPlan::new(&taps, k, Encoding::Linear);
                taken += usize::from(plan.two_pass());
                let f = run(&noise, gw, gh, &plan, None, true);
                assert!(f.pixels == want.pixels(), "K {k}, {kernel:?}");
            }
        }
        if std::arch::is_x86_feature_detected!("avx2") {
            assert!(taken >= 12, "{taken} two-pass plans");
        }
    }

    /// The ring sizes of the module doc: the bands spanned by the vertical windows
    /// plus the one being rendered.
    #[test]
    fn ring_sizes_follow_the_support() {
        let rings = |kernel: &Kernel1d, k: u32, enc| {
            let taps = GridTaps::new(kernel, k, 1920, 1080).unwrap();
            let plan = GridPlan::new(&taps, k, enc);
            let (_, h) = plan.size();
            let two = plan.two_pass();
            let r = Rings::new(h, |y| {
                let r = plan.reads(y);
                if two {
                    2 * r.start..2 * r.end
                } else {
                    r
                }
            });
            // Every row is resolved after its rows are rendered and while they are
            // in the ring.
            for y in 0..h {
                let p = plan.reads(y);
                let rows = if two { 2 * p.start..2 * p.end } else { p };
                assert!((rows.end - 1) / BAND < r.ready[y]);
                assert!(r.ready[y] - rows.start / BAND < r.samples);
            }
            (two, r.samples)
        };
        // Box of ½ at K = 4: each output row's 4 sample rows lie in one band.
        assert_eq!(
            rings(&Kernel1d::Box { radius: 0.5 }, 4, Encoding::Linear),
            (false, 2)
        );
        // Lanczos-3 at 4x4: a 24–26-row window over at most two bands.
        assert_eq!(rings(&Kernel1d::Lanczos { a: 3 }, 4, Encoding::Linear).1, 3);
        // The widest kernel at K = 8, sRGB: a window of 2·16·8 = 256 sample rows
        // spans 5 bands, plus the one being rendered.
        let (_, s) = rings(&Kernel1d::Tent { radius: MAX_RADIUS }, 8, Encoding::Srgb);
        assert_eq!(s, 6);
    }
}
