//! Rasterization at displaced sample points: coverage and depth per sample.
//!
//! Serves jittered / patterned supersampling (one displaced sample per cell of
//! the K×K grid, shaded at that sample) and MSAA (N samples per pixel at the
//! standard positions, shaded once per 2x2 pixel quad at the pixel centres).
//!
//! The hierarchical rasterizer of [`crate::raster`] tests cell *centres*. Here
//! it walks the triangle dilated by the largest offset
//! ([`Triangle::dilated`]), so every cell with a covered sample is emitted;
//! the exact per-sample edge test ([`Edge::at_offset`], integer, top-left rule
//! included) then decides coverage. Attributes and depth at a displaced point
//! add `(dx·ox + dy·oy)/256` to the lane values of [`Plane::lanes`]: with
//! every offset zero this is bit for bit the regular path.

use std::sync::atomic::{AtomicUsize, Ordering};

use glam::Vec4;
use rayon::prelude::*;

use crate::bin::{Bins, FULL_TILE, TILE_SIZE};
use crate::fixed::SUBPIXEL_ONE;
use crate::frame::{check_size, merge_tile_results, setup_draws, Draw, FrameError, RenderSettings};
use crate::interp::{w_quad, Plane};
use crate::positions::{GridOffsets, SampleOffsets, MAX_CELL_SAMPLES, MAX_OFFSET};
use crate::quad::Quad;
use crate::raster::raster_tile;
use crate::sample_buffer::SampleBuffer;
use crate::setup::{Edge, Rect, Triangle};
use crate::shader::{to_rgba8, QuadShader};
use crate::stats::FrameStats;

/// Where a quad is shaded.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum ShadeAt {
    /// At each lane's (single) sample: jittered supersampling.
    Sample,
    /// At the pixel centres, once per quad, for all of a pixel's samples: MSAA.
    Centre,
}

/// A multisampled frame before the resolve.
#[derive(Debug)]
pub struct SampleFrame<L> {
    /// The samples.
    pub samples: SampleBuffer,
    /// Counters; `pixels_covered` and `pixels_written` count *samples* here.
    pub stats: FrameStats,
    /// The shaders' merged per-tile state.
    pub shader: L,
}

/// Renders `draws` into a sample buffer of `settings.width × settings.height`
/// cells with `offsets.count()` samples each.
///
/// # Errors
/// As [`crate::frame::render`].
pub fn render_samples<S: QuadShader<N>, P: SampleOffsets, const N: usize>(
    settings: &RenderSettings,
    offsets: &P,
    shade_at: ShadeAt,
    progress: Option<&AtomicUsize>,
    draws: &[Draw<'_, S, N>],
) -> Result<SampleFrame<S::Local>, FrameError> {
    // Decided once per frame: each choice is its own monomorphised pipeline.
    match shade_at {
        ShadeAt::Sample => render_with::<S, P, N, true>(settings, offsets, progress, draws),
        ShadeAt::Centre => render_with::<S, P, N, false>(settings, offsets, progress, draws),
    }
}

fn render_with<S: QuadShader<N>, P: SampleOffsets, const N: usize, const AT_SAMPLE: bool>(
    settings: &RenderSettings,
    offsets: &P,
    progress: Option<&AtomicUsize>,
    draws: &[Draw<'_, S, N>],
) -> Result<SampleFrame<S::Local>, FrameError> {
    let (width, height) = (settings.width, settings.height);
    let m = offsets.count().clamp(1, MAX_CELL_SAMPLES);
    let (mut stats, (data, (tile_stats, local))) =
        with_binned::<S, P, N, AT_SAMPLE, _>(settings, offsets, m, draws, |ctx, bins| {
            let mut data = vec![[0u8; 4]; width as usize * height as usize * m];
            let slots = tile_slots(&mut data, width as usize, m);
            let r = slots
                .into_par_iter()
                .enumerate()
                .map_init(
                    || Scratch::new(m),
                    |scratch, (i, mut slot)| {
                        let r = ctx.tile(&bins.bins[i], &mut slot, scratch);
                        if let Some(p) = progress {
                            p.fetch_add(1, Ordering::Relaxed);
                        }
                        r
                    },
                )
                .reduce(
                    || (FrameStats::default(), S::Local::default()),
                    merge_tile_results::<S, N>,
                );
            (data, r)
        })?;
    stats.add_tile(&tile_stats);
    let samples = SampleBuffer::from_vec(width, height, m, data).ok_or(FrameError::BadSize {
        width,
        height,
        max: crate::fixed::MAX_TARGET_SIZE,
    })?;
    Ok(SampleFrame {
        samples,
        stats,
        shader: local,
    })
}

/// The tiles of one SSAA frame at displaced samples (one sample per cell), set up
/// and binned, rendered one at a time by the fused pipeline ([`crate::fused`]).
pub(crate) struct SampleTiles<'c, 'a, 'd, S, P, const N: usize> {
    ctx: &'c Ctx<'a, 'd, S, P, N, true>,
    bins: &'c Bins,
}

impl<S: QuadShader<N>, P: SampleOffsets, const N: usize> crate::fused::BandRender
    for SampleTiles<'_, '_, '_, S, P, N>
{
    type Local = S::Local;
    type Scratch = Scratch;

    fn scratch(&self) -> Scratch {
        Scratch::new(1)
    }

    fn tile(
        &self,
        index: usize,
        x: u32,
        y: u32,
        rows: Vec<&mut [[u8; 4]]>,
        scratch: &mut Scratch,
    ) -> (FrameStats, S::Local) {
        let cols = rows.first().map_or(0, |r| r.len());
        let mut slot = Slot { x, y, cols, rows };
        self.ctx.tile(&self.bins.bins[index], &mut slot, scratch)
    }

    fn merge(a: &mut S::Local, b: S::Local) {
        S::merge(a, b);
    }

    fn uniform_tile(&self, index: usize) -> Option<[u8; 4]> {
        // An empty bin: `tile` fills the tile with the clear colour.
        self.bins.bins[index]
            .is_empty()
            .then_some(self.ctx.settings.clear)
    }
}

/// Sets up and bins `draws` as [`render_samples`] with [`ShadeAt::Sample`] does and
/// hands the tiles to `f` (the SSAA patterns: one sample per cell). Returns the
/// set-up statistics (tile counters are `f`'s to add) and `f`'s result.
///
/// # Errors
/// As [`crate::frame::render`].
pub(crate) fn with_sample_tiles<S: QuadShader<N>, const N: usize, T>(
    settings: &RenderSettings,
    offsets: &GridOffsets,
    draws: &[Draw<'_, S, N>],
    f: impl FnOnce(&SampleTiles<'_, '_, '_, S, GridOffsets, N>) -> T,
) -> Result<(FrameStats, T), FrameError> {
    debug_assert_eq!(offsets.count(), 1);
    with_binned::<S, GridOffsets, N, true, _>(settings, offsets, 1, draws, |ctx, bins| {
        f(&SampleTiles { ctx, bins })
    })
}

/// Checks the size, sets up `draws` with bounding boxes grown by the offsets' reach
/// (the exact triangles shade, the dilated ones are binned), bins them, and hands
/// the frame's context (`m` samples per cell) and bins to `f`. Returns the set-up
/// statistics (tile counters are `f`'s to add) and `f`'s result.
fn with_binned<S: QuadShader<N>, P: SampleOffsets, const N: usize, const AT_SAMPLE: bool, T>(
    settings: &RenderSettings,
    offsets: &P,
    m: usize,
    draws: &[Draw<'_, S, N>],
    f: impl FnOnce(&Ctx<'_, '_, S, P, N, AT_SAMPLE>, &Bins) -> T,
) -> Result<(FrameStats, T), FrameError> {
    check_size(settings.width, settings.height)?;
    let margin = offsets.max_offset();
    let mut stats = FrameStats::default();
    let (exact, owner) = setup_draws(settings, draws, &mut stats, margin)?;
    let dilated: Vec<Triangle<N>> = exact.iter().map(|t| t.dilated(margin)).collect();
    let mut bins = Bins::new(settings.width, settings.height);
    for (i, t) in dilated.iter().enumerate() {
        stats.bin_entries += bins.insert(i as u32, t);
    }
    let ctx = Ctx {
        exact: &exact,
        dilated: &dilated,
        owner: &owner,
        draws,
        settings,
        offsets,
        m,
    };
    let out = f(&ctx, &bins);
    Ok((stats, out))
}

/// One tile's rows of the sample buffer (each `tile width · m` samples).
struct Slot<'a> {
    x: u32,
    y: u32,
    cols: usize,
    rows: Vec<&'a mut [[u8; 4]]>,
}

fn tile_slots(data: &mut [[u8; 4]], width: usize, m: usize) -> Vec<Slot<'_>> {
    let ts = TILE_SIZE as usize;
    let row_len = (width * m).max(1);
    let height = data.len() / row_len;
    let (tx, ty) = (width.div_ceil(ts), height.div_ceil(ts));
    let mut slots: Vec<Slot<'_>> = (0..tx * ty)
        .map(|i| Slot {
            x: ((i % tx) * ts) as u32,
            y: ((i / tx) * ts) as u32,
            cols: ts.min(width - (i % tx) * ts),
            rows: Vec::with_capacity(ts),
        })
        .collect();
    for (y, row) in data.chunks_mut(row_len).enumerate() {
        let base = (y / ts) * tx;
        for (i, seg) in row.chunks_mut(ts * m).enumerate() {
            slots[base + i].rows.push(seg);
        }
    }
    slots
}

/// Per-thread tile scratch: `TILE_SIZE² · m` depths and colours (at most
/// 256 KiB for m = 8), cell-major like the sample buffer.
pub(crate) struct Scratch {
    depth: Vec<f32>,
    color: Vec<[u8; 4]>,
}

impl Scratch {
    /// Scratch for one tile of `m` samples per cell.
    fn new(m: usize) -> Self {
        let cells = (TILE_SIZE * TILE_SIZE) as usize * m;
        Self {
            depth: vec![0.0; cells],
            color: vec![[0; 4]; cells],
        }
    }
}

struct Ctx<'a, 'd, S, P, const N: usize, const AT_SAMPLE: bool> {
    exact: &'a [Triangle<N>],
    dilated: &'a [Triangle<N>],
    owner: &'a [u32],
    draws: &'a [Draw<'d, S, N>],
    settings: &'a RenderSettings,
    offsets: &'a P,
    m: usize,
}

impl<S: QuadShader<N>, P: SampleOffsets, const N: usize, const AT_SAMPLE: bool>
    Ctx<'_, '_, S, P, N, AT_SAMPLE>
{
    fn tile(
        &self,
        bin: &[u32],
        slot: &mut Slot<'_>,
        scratch: &mut Scratch,
    ) -> (FrameStats, S::Local) {
        let mut stats = FrameStats::default();
        let mut local = S::Local::default();
        if bin.is_empty() {
            for row in &mut slot.rows {
                row.fill(self.settings.clear);
            }
            return (stats, local);
        }
        scratch.depth.fill(self.settings.clear_depth);
        scratch.color.fill(self.settings.clear);
        let area = Rect {
            x0: i64::from(slot.x),
            y0: i64::from(slot.y),
            x1: i64::from(slot.x) + slot.cols as i64 - 1,
            y1: i64::from(slot.y) + slot.rows.len() as i64 - 1,
        };
        let origin = (i64::from(slot.x), i64::from(slot.y));
        for &entry in bin {
            let index = (entry & !FULL_TILE) as usize;
            let (exact, dilated) = (&self.exact[index], &self.dilated[index]);
            let shader = self.draws[self.owner[index] as usize].shader;
            raster_tile(dilated, &area, entry & FULL_TILE != 0, |x, y, cand| {
                self.quad(
                    exact, shader, &mut local, &mut stats, scratch, origin, x, y, cand,
                );
            });
        }
        let row_len = (TILE_SIZE as usize) * self.m;
        for (r, row) in slot.rows.iter_mut().enumerate() {
            let n = row.len();
            row.copy_from_slice(&scratch.color[r * row_len..r * row_len + n]);
        }
        (stats, local)
    }

    /// Coverage, depth test, shading and writes of one quad of cells whose
    /// centres are inside the dilated triangle (`cand`).
    #[inline]
    #[allow(clippy::too_many_arguments)]
    fn quad(
        &self,
        tri: &Triangle<N>,
        shader: &S,
        local: &mut S::Local,
        stats: &mut FrameStats,
        scratch: &mut Scratch,
        origin: (i64, i64),
        x: i64,
        y: i64,
        cand: u8,
    ) {
        let m = self.m;
        let ts = TILE_SIZE as usize;
        let (fx, fy) = (x as f64, y as f64);
        let z_lanes = tri.z.lanes(fx, fy).to_array();
        // Per lane: the live-sample mask, the offsets and the sample depths.
        let mut live = [0u8; 4];
        let mut offs = [[[0i64; 2]; MAX_CELL_SAMPLES]; 4];
        let mut zs = [[0f32; MAX_CELL_SAMPLES]; 4];
        for lane in 0..4 {
            if cand >> lane & 1 == 0 {
                continue;
            }
            let (px, py) = (x + (lane & 1) as i64, y + (lane >> 1) as i64);
            self.offsets.offsets(px as u32, py as u32, &mut offs[lane]);
            let base = ((py - origin.1) as usize * ts + (px - origin.0) as usize) * m;
            for s in 0..m {
                let [ox, oy] = offs[lane][s];
                // The dilation (and the edge-value budget) assume this bound.
                debug_assert!(ox.abs() <= MAX_OFFSET && oy.abs() <= MAX_OFFSET);
                if !covers(&tri.edges, px, py, ox, oy) {
                    continue;
                }
                stats.pixels_covered += 1;
                let z = z_lanes[lane] + delta(&tri.z, ox, oy);
                zs[lane][s] = z;
                if z < scratch.depth[base + s] {
                    live[lane] |= 1 << s;
                }
            }
        }
        let mask = (0..4).fold(0u8, |acc, l| acc | (u8::from(live[l] != 0) << l));
        if mask == 0 {
            return;
        }
        let mut oow = tri.oow.lanes(fx, fy);
        let mut attrs: [Vec4; N] = std::array::from_fn(|k| tri.attrs[k].lanes(fx, fy));
        if AT_SAMPLE {
            // One sample per cell: shade where it is (helper lanes at their
            // own, possibly uncovered, sample so derivatives stay on the grid).
            for (lane, off) in offs.iter_mut().enumerate() {
                if cand >> lane & 1 == 0 {
                    let (px, py) = (x + (lane & 1) as i64, y + (lane >> 1) as i64);
                    self.offsets.offsets(px as u32, py as u32, off);
                }
            }
            let d = |p: &Plane| {
                Vec4::from_array(std::array::from_fn(|l| {
                    delta(p, offs[l][0][0], offs[l][0][1])
                }))
            };
            oow += d(&tri.oow);
            for (a, p) in attrs.iter_mut().zip(&tri.attrs) {
                *a += d(p);
            }
        }
        let w = w_quad(oow);
        let attrs = std::array::from_fn(|k| (attrs[k] * w).to_array());
        let depth = std::array::from_fn(|l| if m == 1 { zs[l][0] } else { z_lanes[l] });
        let quad = Quad {
            x: x as u32,
            y: y as u32,
            mask,
            attrs,
            depth,
        };
        let colors = shader.shade(&quad, local);
        let n = mask.count_ones();
        stats.quads += 1;
        stats.helper_pixels += u64::from(4 - n);
        for lane in 0..4 {
            if live[lane] == 0 {
                continue;
            }
            let (px, py) = (x + (lane & 1) as i64, y + (lane >> 1) as i64);
            let base = ((py - origin.1) as usize * ts + (px - origin.0) as usize) * m;
            let c = to_rgba8(colors[lane]);
            for (s, &z) in zs[lane].iter().enumerate().take(m) {
                if live[lane] >> s & 1 == 1 {
                    scratch.depth[base + s] = z;
                    scratch.color[base + s] = c;
                    stats.pixels_written += 1;
                }
            }
        }
    }
}

/// Whether the point `(ox, oy)` sub-pixel units from the centre of cell
/// `(px, py)` is inside all three edges (exact integer test).
#[inline]
fn covers(edges: &[Edge; 3], px: i64, py: i64, ox: i64, oy: i64) -> bool {
    edges.iter().all(|e| e.at_offset(px, py, ox, oy) >= 0)
}

/// The change of `p` from a cell centre to a point displaced by `(ox, oy)`
/// sub-pixel units: `(dx·ox + dy·oy)/256`, rounded once to f32 (zero for a
/// zero offset, so undisplaced samples match the regular path exactly).
#[inline]
fn delta(p: &Plane, ox: i64, oy: i64) -> f32 {
    ((p.dx() * ox as f64 + p.dy() * oy as f64) / SUBPIXEL_ONE as f64) as f32
}
