//! SSAA render and resolve fused band by band: the samples are resolved while they
//! are still in cache, and the full-size sample buffer never exists.
//!
//! # Why
//!
//! Rendering the whole `K·W × K·H` sample grid and resolving it afterwards streams
//! the sample buffer through DRAM twice (written by the tiles, read by the resolve):
//! 132 MB at 4x4 and 1920x1080, eight times the 32 MiB L3. The resolve of a real frame
//! measured 18–20 ms for Lanczos-3 against 14.8 ms on a synthetic, already-mapped
//! buffer, and 2 threads resolved only 1.3–1.6x faster than one: bound by memory, not
//! arithmetic. Here the grid is rendered one *band* at a time (one row of
//! [`TILE_SIZE`]-row tiles, ~2 MB at 4x4 1920 wide) into a small ring of bands, and
//! the output rows whose samples are complete are resolved right behind it, while the
//! samples are in L2/L3.
//!
//! # Schedule
//!
//! Step `s` runs, as one parallel batch (work-stealing over tiles and resolve pieces):
//!
//! * the tiles of band `s`;
//! * two-pass resolve ([`GridPlan::two_pass`]): the horizontal pass of the sample-row
//!   pairs of band `s − 1` (finished at step `s − 1`) into a ring of filtered pairs,
//!   and the vertical pass of every output row whose pairs were all filtered by step
//!   `s − 1`;
//! * vertical-first resolve: every output row whose sample rows were all rendered by
//!   step `s − 1`, straight from the sample ring.
//!
//! After the last band, steps continue until every output row is resolved. Each ring
//! holds exactly the bands the schedule reads while the next one is written (computed
//! from the taps, [`Rings::new`]): 2 sample bands for the two-pass resolve (the band
//! being rendered and the one being filtered, ~4 MB at 4x4 1920 wide) plus 3 bands of
//! filtered pairs (~1 MB each) for every filter up to Lanczos-3; for the vertical-first
//! resolve the bands spanned by the vertical windows plus the one being rendered (2 for
//! the box and the tent, 6 for the widest kernel, [`texunit::kernel::MAX_RADIUS`] =
//! 16 px at K = 8: a 256-row window). Against the 132 MB buffer at 4x4 (0.53 GB at
//! 8x8) of render-then-resolve, that also saves the page faults of a fresh buffer
//! each frame.
//!
//! # What it saved (measured, README "Anti-aliasing performance")
//!
//! The SSAA 4x4 frame got 25–45 % faster (the tiles no longer write 132 MB to
//! DRAM through freshly faulted pages), the resolve's own work only ~20 %: in cache
//! the two-pass resolve is bound by its arithmetic (six `vpmaddwd` per output pixel
//! and sample row for Lanczos-3 at 4x4), not by memory as the 1.3–1.6x 2-thread
//! scaling of the unfused resolve suggested.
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
//! own wall time ([`Instant`], ~25 ns a call, one pair per task: ~10k tasks a 4x4
//! frame, under 0.5 ms); [`Fused::resolve_busy`] sums the resolve tasks' times over all
//! threads and [`Fused::render_busy`] the tiles'. On an otherwise idle core a task's
//! wall time is its CPU time; preemption by other processes inflates both sums alike.

use std::sync::atomic::{AtomicUsize, Ordering};
use std::sync::Mutex;
use std::time::{Duration, Instant};

use rayon::prelude::*;

use crate::bin::TILE_SIZE;
use crate::resolve::{GridPlan, GridScratch};
use crate::stats::FrameStats;

/// Rows of a band (one row of tiles).
const BAND: usize = TILE_SIZE as usize;
/// Filtered row pairs per band.
const BAND_PAIRS: usize = BAND / 2;
/// Sample-row pairs per horizontal-pass task (8 sample rows, ~250 KB at 4x4 1920
/// wide): 8 tasks per band, enough to balance 2 threads.
const PAIRS_PER_TASK: usize = 4;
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
}

/// What [`run`] returns.
#[derive(Debug)]
pub(crate) struct Fused<L> {
    /// The resolved image, row-major (zeros if the resolve was skipped).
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

/// Ring sizes and the step at which each output row is resolved.
#[derive(Debug, Clone, PartialEq, Eq)]
struct Rings {
    /// Sample bands in the ring.
    samples: usize,
    /// Filtered-pair bands in the ring (two-pass only; 0 otherwise).
    pairs: usize,
    /// `ready[y]`: the step that resolves output row `y` (non-decreasing).
    ready: Vec<usize>,
}

impl Rings {
    /// The schedule of the module doc for `h` output rows over `bands` sample bands,
    /// `reads(y)` the sample rows (vertical-first) or pairs (two-pass) row `y` reads.
    fn new(
        two_pass: bool,
        h: usize,
        bands: usize,
        reads: impl Fn(usize) -> std::ops::Range<usize>,
    ) -> Self {
        let unit = if two_pass { BAND_PAIRS } else { BAND };
        // A row is resolved one step after its last band is ready (rendered, or for
        // the two-pass resolve filtered, one step after being rendered); never
        // before the row above it, so each step's rows are one contiguous run.
        let lag = if two_pass { 2 } else { 1 };
        let mut ready = Vec::with_capacity(h);
        let mut prev = 0;
        for y in 0..h {
            let r = reads(y);
            let last = r.end.max(r.start + 1) - 1;
            prev = prev.max(last / unit + lag);
            ready.push(prev);
        }
        // The oldest band each step reads, against the newest it writes: the ring
        // holds both and everything between.
        let mut span = 1;
        for (y, &s) in ready.iter().enumerate() {
            let oldest = reads(y).start / unit;
            let newest = s - if two_pass { 1 } else { 0 };
            span = span.max(newest.saturating_sub(oldest) + 1);
        }
        let _ = bands;
        if two_pass {
            Self {
                samples: 2,
                pairs: span,
                ready,
            }
        } else {
            Self {
                samples: span,
                pairs: 0,
                ready,
            }
        }
    }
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
    /// Horizontal pass of pairs `m0..` into `dst` (whole pairs).
    Pairs { m0: usize, dst: &'a mut [i32] },
    /// Output rows `y0..` into `out` (whole rows).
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
    let rings = Rings::new(two_pass, h, bands, |y| plan.reads(y));
    let mut samples = Ring::<[u8; 4]>::new(rings.samples, BAND * gw);
    let pair_len = plan.pair_len();
    let mut pairs = Ring::<i32>::new(
        if two_pass && resolve { rings.pairs } else { 0 },
        BAND_PAIRS * pair_len,
    );
    let mut pixels = vec![[0u8; 4]; if resolve { w * h } else { 0 }];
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
        let filter_band = (two_pass && resolve && s >= 1 && s - 1 < bands).then(|| s - 1);
        let (pair_buf, pview) = pairs.split(filter_band);
        // The step's tasks, each with its own disjoint `&mut` piece.
        let mut items: Vec<Work<'_>> = Vec::with_capacity(tiles_x + 16);
        if let (Some(buf), Some(m_band)) = (pair_buf, filter_band) {
            let n_pairs = (gh / 2 - m_band * BAND_PAIRS).min(BAND_PAIRS);
            for (i, dst) in buf[..n_pairs * pair_len]
                .chunks_mut(PAIRS_PER_TASK * pair_len)
                .enumerate()
            {
                items.push(Work::Pairs {
                    m0: m_band * BAND_PAIRS + i * PAIRS_PER_TASK,
                    dst,
                });
            }
        }
        if y1 > y0 {
            let (out, tail) = std::mem::take(&mut rest).split_at_mut((y1 - y0) * w);
            rest = tail;
            for (i, out) in out.chunks_mut(ROWS_PER_TASK * w).enumerate() {
                items.push(Work::Rows {
                    y0: y0 + i * ROWS_PER_TASK,
                    out,
                });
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
        let pair = |m: usize| -> &[i32] {
            let b = pview.band(m / BAND_PAIRS);
            &b[(m % BAND_PAIRS) * pair_len..(m % BAND_PAIRS + 1) * pair_len]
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
                    Work::Pairs { m0, dst } => {
                        let gs = gs.as_mut().expect("resolve scratch");
                        for (j, d) in dst.chunks_exact_mut(pair_len).enumerate() {
                            let m = m0 + j;
                            let rows = [sample_row(2 * m), sample_row(2 * m + 1)];
                            // Prefetch the next pair only inside this band (the next
                            // band is being rendered).
                            let ahead = ((2 * m + 2) % BAND != 0 && 2 * m + 3 < gh)
                                .then(|| [sample_row(2 * m + 2), sample_row(2 * m + 3)]);
                            plan.horizontal(rows, ahead, gs, d);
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
                        if two_pass {
                            for (j, orow) in out.chunks_exact_mut(w).enumerate() {
                                plan.vertical(y0 + j, &pair, orow);
                            }
                        } else {
                            plan.rows(&sample_row, y0, out, gs);
                        }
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
    }

    fn cell(gw: usize, x: usize, y: usize) -> [u8; 4] {
        let v = mix64((y * gw + x) as u64).to_le_bytes();
        [v[0], v[1], v[2], v[3]]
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
                    *v = cell(self.gw, x as usize + c, y as usize + r);
                }
            }
            (FrameStats::default(), 1)
        }

        fn merge(a: &mut u64, b: u64) {
            *a += b;
        }
    }

    /// The fused render-and-resolve of noise against `resolve_grid` of the same
    /// buffer, byte for byte: every K, odd sizes (bands that do not divide the grid,
    /// one band, many), narrow to the widest kernel (rings of 2 to 10 bands), both
    /// encodings, 1 and 2 threads.
    #[test]
    fn fused_noise_equals_render_then_resolve() {
        let kernels = [
            Kernel1d::Box { radius: 0.5 },
            Kernel1d::Tent { radius: 1.0 },
            Kernel1d::Gaussian {
                sigma: 0.5,
                radius: 1.5,
            },
            Kernel1d::mitchell_default(),
            Kernel1d::catmull_rom(),
            Kernel1d::Lanczos { a: 3 },
            Kernel1d::Box { radius: 3.3 },
            Kernel1d::Tent { radius: MAX_RADIUS },
        ];
        let sizes = [(1, 1), (7, 5), (37, 29), (45, 70)];
        for threads in [1, 2] {
            let pool = rayon::ThreadPoolBuilder::new()
                .num_threads(threads)
                .build()
                .unwrap();
            for k in 1..=8u32 {
                for &(w, h) in &sizes {
                    let (gw, gh) = ((w * k) as usize, (h * k) as usize);
                    let data = (0..gw * gh).map(|i| cell(gw, i % gw, i / gw)).collect();
                    let buf = SampleBuffer::from_vec(gw as u32, gh as u32, 1, data).unwrap();
                    for kernel in &kernels {
                        for enc in [Encoding::Linear, Encoding::Srgb] {
                            let want = resolve_grid(&buf, k, w, h, kernel, enc).unwrap();
                            let taps = GridTaps::new(kernel, k, w, h).unwrap();
                            let plan = GridPlan::new(&taps, k, enc);
                            let p = AtomicUsize::new(0);
                            let f =
                                pool.install(|| run(&Noise { gw }, gw, gh, &plan, Some(&p), true));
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

    /// The ring sizes of the module doc: two sample bands for the two-pass resolve,
    /// the vertical window's bands plus one otherwise, up to 10 bands of pairs.
    #[test]
    fn ring_sizes_follow_the_support() {
        let rings = |kernel: &Kernel1d, k: u32, enc| {
            let taps = GridTaps::new(kernel, k, 1920, 1080).unwrap();
            let plan = GridPlan::new(&taps, k, enc);
            let (_, h) = plan.size();
            let r = Rings::new(
                plan.two_pass(),
                h,
                (1080 * k as usize).div_ceil(BAND),
                |y| plan.reads(y),
            );
            (plan.two_pass(), r.samples, r.pairs)
        };
        let lanczos = Kernel1d::Lanczos { a: 3 };
        let (two, s, p) = rings(&lanczos, 4, Encoding::Linear);
        if two {
            // 24 sample rows (13 pairs) read from at most two pair bands, older than
            // the one being filtered.
            assert_eq!((s, p), (2, 3));
        }
        // Box of ½ at K = 4: each output row's 4 sample rows lie in one band.
        assert_eq!(
            rings(&Kernel1d::Box { radius: 0.5 }, 4, Encoding::Linear),
            (false, 2, 0)
        );
        // The widest kernel at K = 8, sRGB: a window of 2·16·8 = 256 sample rows
        // spans 5 bands, plus the one being rendered.
        let (_, s, _) = rings(&Kernel1d::Tent { radius: MAX_RADIUS }, 8, Encoding::Srgb);
        assert_eq!(s, 6);
    }
}
