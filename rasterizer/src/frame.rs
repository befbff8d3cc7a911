//! One frame, end to end: clip → setup → bin → tiles in parallel (raster → quads →
//! depth test → shade → colour).

use std::sync::atomic::{AtomicUsize, Ordering};

use rayon::prelude::*;

use crate::bin::{Bins, FULL_TILE, TILE_SIZE};
use crate::clip::{ClipOutcome, ClipVolume, MAX_POLY};
use crate::fixed::{guard_band_ndc, MAX_TARGET_SIZE};
use crate::gl_plane::PlaneArithmetic;
use crate::interp::{w_quad, QuadPlanes};
use crate::quad::Quad;
use crate::raster::{for_each_quad_index, intersect, raster_tile_blocks};
use crate::setup::{CullMode, Rect, Rejected, Triangle, Viewport};
use crate::shader::{to_rgba8, to_rgba8_row, QuadShader};
use crate::stats::FrameStats;
use crate::target::{Target, TileSlot};
use crate::vertex::ClipVertex;
use glam::Vec4;

/// Frame-wide state.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct RenderSettings {
    /// Target width in pixels (1..=16384).
    pub width: u32,
    /// Target height in pixels (1..=16384).
    pub height: u32,
    /// Clear colour, RGBA8.
    pub clear: [u8; 4],
    /// Clear depth (the depth test is LESS).
    pub clear_depth: f32,
    /// Face culling.
    pub cull: CullMode,
    /// The arithmetic of the attribute planes (default: GL's `f32`).
    pub planes: PlaneArithmetic,
}

/// One draw: an indexed triangle list and the shader for its quads.
#[derive(Debug)]
pub struct Draw<'a, S, const N: usize> {
    /// Clip-space vertices (see [`crate::vertex::transform`]).
    pub vertices: &'a [ClipVertex<N>],
    /// Three indices per triangle.
    pub indices: &'a [u32],
    /// The quad shader.
    pub shader: &'a S,
}

/// Invalid frame input.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
pub enum FrameError {
    /// The target size is zero or larger than the fixed-point budget allows.
    #[error("target size {width}x{height} is outside 1..={max} per side")]
    BadSize {
        /// Requested width.
        width: u32,
        /// Requested height.
        height: u32,
        /// Largest side allowed.
        max: u32,
    },
    /// The index count of a draw is not a multiple of three.
    #[error("draw {draw}: {len} indices is not a whole number of triangles")]
    IndexCount {
        /// Draw number.
        draw: usize,
        /// Index count.
        len: usize,
    },
    /// An index points past the vertex array.
    #[error("draw {draw}: index {index} is out of range for {vertices} vertices")]
    IndexOutOfRange {
        /// Draw number.
        draw: usize,
        /// The offending index.
        index: u32,
        /// Vertex count.
        vertices: usize,
    },
    /// More triangles than a bin entry can address (2^31).
    #[error("{0} triangles after clipping exceed the renderer's limit")]
    TooManyTriangles(usize),
}

/// A rendered frame.
#[derive(Debug)]
pub struct Frame<L> {
    /// The colour image.
    pub image: Target,
    /// Rasterizer statistics.
    pub stats: FrameStats,
    /// The shaders' merged per-tile state (e.g. texture-unit counters).
    pub shader: L,
}

/// Renders `draws` in order into a new target.
///
/// # Errors
/// [`FrameError`] for an invalid target size or index buffer. Invalid *geometry*
/// (NaN/infinite vertices, zero-area or huge triangles) is not an error: such
/// triangles are dropped or clipped and counted in [`FrameStats`].
pub fn render<S: QuadShader<N>, const N: usize>(
    settings: &RenderSettings,
    draws: &[Draw<'_, S, N>],
) -> Result<Frame<S::Local>, FrameError> {
    render_with_progress(settings, None, draws)
}

/// Checks a target size against the fixed-point budget.
pub(crate) fn check_size(width: u32, height: u32) -> Result<(), FrameError> {
    if width == 0 || height == 0 || width > MAX_TARGET_SIZE || height > MAX_TARGET_SIZE {
        return Err(FrameError::BadSize {
            width,
            height,
            max: MAX_TARGET_SIZE,
        });
    }
    Ok(())
}

/// [`render`], adding 1 to `progress` after each finished tile (a progress
/// display can poll it; the image does not depend on it).
///
/// # Errors
/// As [`render`].
pub fn render_with_progress<S: QuadShader<N>, const N: usize>(
    settings: &RenderSettings,
    progress: Option<&AtomicUsize>,
    draws: &[Draw<'_, S, N>],
) -> Result<Frame<S::Local>, FrameError> {
    render_into(settings, None, progress, draws)
}

/// [`render_with_progress`] into the memory of `target` (e.g. the previous frame's
/// image) when one is given: every pixel is written, so its contents and size do not
/// matter, and the frame neither allocates nor clears an image. Without one, a new
/// image is made. The result is the same either way.
///
/// # Errors
/// As [`render`].
pub fn render_into<S: QuadShader<N>, const N: usize>(
    settings: &RenderSettings,
    target: Option<Target>,
    progress: Option<&AtomicUsize>,
    draws: &[Draw<'_, S, N>],
) -> Result<Frame<S::Local>, FrameError> {
    let (mut stats, (image, (tile_stats, local))) = with_grid_tiles(settings, draws, |tiles| {
        // Every tile writes its own rows, clear colour included, so the image needs
        // no clear: a new one is zeroed memory, a reused one keeps its old pixels
        // until its tiles overwrite them.
        let (w, h) = (settings.width, settings.height);
        let mut image = match target {
            Some(t) => t.reshaped_for_tiles(w, h),
            None => Target::new(w, h, [0; 4]),
        };
        let tiles_x = tiles.bins.tiles_x as usize;
        let r = image
            .tile_slots()
            .into_par_iter()
            .enumerate()
            .map_init(new_scratch, |scratch, (i, mut slot)| {
                debug_assert_eq!(
                    i,
                    (slot.y / TILE_SIZE) as usize * tiles_x + (slot.x / TILE_SIZE) as usize
                );
                let r = tiles
                    .ctx
                    .render_tile(&tiles.bins.bins[i], &mut slot, scratch);
                if let Some(p) = progress {
                    p.fetch_add(1, Ordering::Relaxed);
                }
                r
            })
            .reduce(
                || (FrameStats::default(), S::Local::default()),
                merge_tile_results::<S, N>,
            );
        (image, r)
    })?;
    stats.add_tile(&tile_stats);
    Ok(Frame {
        image,
        stats,
        shader: local,
    })
}

/// The tiles of one frame, set up and binned, rendered one at a time by the fused
/// SSAA pipeline ([`crate::fused`]) into whatever rows it hands each tile.
pub(crate) struct GridTiles<'a, 'd, S, const N: usize> {
    ctx: TileContext<'a, 'd, S, N>,
    bins: &'a Bins,
}

impl<S: QuadShader<N>, const N: usize> crate::fused::BandRender for GridTiles<'_, '_, S, N> {
    type Local = S::Local;
    type Scratch = Box<TileScratch>;

    fn scratch(&self) -> Box<TileScratch> {
        new_scratch()
    }

    fn tile(
        &self,
        index: usize,
        x: u32,
        y: u32,
        rows: Vec<&mut [[u8; 4]]>,
        scratch: &mut Box<TileScratch>,
    ) -> (FrameStats, S::Local) {
        let mut slot = TileSlot { x, y, rows };
        self.ctx
            .render_tile(&self.bins.bins[index], &mut slot, scratch)
    }

    fn merge(a: &mut S::Local, b: S::Local) {
        S::merge(a, b);
    }

    fn uniform_tile(&self, index: usize) -> Option<[u8; 4]> {
        // An empty bin: `render_tile` fills the tile with the clear colour.
        self.bins.bins[index]
            .is_empty()
            .then_some(self.ctx.settings.clear)
    }
}

/// Sets up and bins `draws` as [`render_with_progress`] does and hands the tiles to
/// `f`; returns the set-up statistics (tile counters are `f`'s to add) and `f`'s
/// result.
///
/// # Errors
/// As [`render`].
pub(crate) fn with_grid_tiles<S: QuadShader<N>, const N: usize, T>(
    settings: &RenderSettings,
    draws: &[Draw<'_, S, N>],
    f: impl FnOnce(&GridTiles<'_, '_, S, N>) -> T,
) -> Result<(FrameStats, T), FrameError> {
    check_size(settings.width, settings.height)?;
    let mut stats = FrameStats::default();
    let (tris, owner) = setup_draws(settings, draws, &mut stats, 0)?;
    let mut bins = Bins::new(settings.width, settings.height);
    for (i, t) in tris.iter().enumerate() {
        stats.bin_entries += bins.insert(i as u32, t);
    }
    let tiles = GridTiles {
        ctx: TileContext {
            tris: &tris,
            owner: &owner,
            draws,
            settings,
        },
        bins: &bins,
    };
    let out = f(&tiles);
    Ok((stats, out))
}

fn new_scratch() -> Box<TileScratch> {
    Box::new(TileScratch {
        depth: [[[[1.0; 2]; QS]; 2]; QS],
        color: [[[[[0.0; 4]; 2]; QS]; 2]; QS],
        columns: [[0.0; 4]; QS],
        rows: [[0.0; 4]; QS],
    })
}

/// Combines the statistics and shader state of two runs of tiles (the left one first):
/// the reduction every tile-parallel pass ends with.
pub(crate) fn merge_tile_results<S: QuadShader<N>, const N: usize>(
    (mut sa, mut la): (FrameStats, S::Local),
    (sb, lb): (FrameStats, S::Local),
) -> (FrameStats, S::Local) {
    sa.add_tile(&sb);
    S::merge(&mut la, lb);
    (sa, la)
}

/// Clips and sets up every triangle of every draw, in submission order, with
/// bounding boxes grown by `margin` sub-pixel units (displaced samples; see
/// [`Viewport::setup_with_margin`]).
pub(crate) fn setup_draws<S, const N: usize>(
    settings: &RenderSettings,
    draws: &[Draw<'_, S, N>],
    stats: &mut FrameStats,
    margin: i64,
) -> Result<(Vec<Triangle<N>>, Vec<u32>), FrameError> {
    let vp = Viewport {
        width: settings.width,
        height: settings.height,
        planes: settings.planes,
    };
    let vol = ClipVolume {
        gx: guard_band_ndc(settings.width),
        gy: guard_band_ndc(settings.height),
    };
    let mut tris = Vec::new();
    let mut owner = Vec::new();
    let mut poly = [ClipVertex {
        pos: glam::Vec4::ZERO,
        attrs: [0.0; N],
    }; MAX_POLY];
    for (d, draw) in draws.iter().enumerate() {
        if draw.indices.len() % 3 != 0 {
            return Err(FrameError::IndexCount {
                draw: d,
                len: draw.indices.len(),
            });
        }
        let nv = draw.vertices.len();
        if let Some(&index) = draw.indices.iter().find(|&&i| i as usize >= nv) {
            return Err(FrameError::IndexOutOfRange {
                draw: d,
                index,
                vertices: nv,
            });
        }
        for t in draw.indices.chunks_exact(3) {
            stats.triangles_in += 1;
            let v = [0, 1, 2].map(|k| &draw.vertices[t[k] as usize]);
            if !v.iter().all(|x| x.is_finite()) {
                stats.triangles_invalid += 1;
                continue;
            }
            let mut push = |tri: [&ClipVertex<N>; 3], stats: &mut FrameStats| match vp
                .setup_with_margin(tri, settings.cull, margin)
            {
                Ok(t) => {
                    stats.triangles_rasterized += 1;
                    tris.push(t);
                    owner.push(d as u32);
                }
                Err(Rejected::Culled | Rejected::ZeroArea) => stats.triangles_culled += 1,
                Err(Rejected::Empty) => stats.triangles_empty += 1,
            };
            match vol.clip_triangle(v, &mut poly) {
                (ClipOutcome::Inside, _) => push(v, stats),
                (ClipOutcome::Outside, _) => stats.triangles_outside += 1,
                (ClipOutcome::Clipped, n) => {
                    stats.triangles_clipped += 1;
                    for k in 1..n - 1 {
                        push([&poly[0], &poly[k], &poly[k + 1]], stats);
                    }
                }
            }
        }
    }
    if tris.len() >= FULL_TILE as usize {
        return Err(FrameError::TooManyTriangles(tris.len()));
    }
    Ok((tris, owner))
}

struct TileContext<'a, 'd, S, const N: usize> {
    tris: &'a [Triangle<N>],
    owner: &'a [u32],
    draws: &'a [Draw<'d, S, N>],
    settings: &'a RenderSettings,
}

/// Tile edge in pixels and in quads.
const TS: usize = TILE_SIZE as usize;
const QS: usize = TS / 2;

/// A tile's depths as pairs of rows: `depth[qy][row][qx]` holds the two pixels of
/// quad `(qx, qy)` in row `2·qy + row`. Each pair of rows is 64 consecutive pixels
/// per row, so the layout is row-major; the split only lets the indices of a quad's
/// four pixels be checked once (masked to the tile) instead of per lane.
type DepthTile = [[[[f32; 2]; QS]; 2]; QS];
/// A tile's colours as shaded (RGBA `f32`, converted to RGBA8 once per pixel when the
/// tile is done), laid out as [`DepthTile`].
type ColorTile = [[[[[f32; 4]; 2]; QS]; 2]; QS];

/// Per-thread scratch: the tile being rendered (82 KiB, stays in L2) and the
/// current triangle's plane terms per quad column and row of the tile (see
/// [`QuadPlanes::column`]).
pub(crate) struct TileScratch {
    depth: DepthTile,
    color: ColorTile,
    columns: [[f64; 4]; QS],
    rows: [[f64; 4]; QS],
}

/// Per-tile quad counters (folded into [`FrameStats`] once per tile).
#[derive(Default)]
struct QuadCounts {
    covered: u64,
    quads: u64,
    written: u64,
}

impl<S: QuadShader<N>, const N: usize> TileContext<'_, '_, S, N> {
    fn render_tile(
        &self,
        bin: &[u32],
        slot: &mut TileSlot<'_>,
        scratch: &mut TileScratch,
    ) -> (FrameStats, S::Local) {
        let mut stats = FrameStats::default();
        let mut local = S::Local::default();
        if bin.is_empty() {
            for row in &mut slot.rows {
                row.fill(self.settings.clear);
            }
            return (stats, local);
        }
        for pair in &mut scratch.depth {
            for row in pair {
                row.fill([self.settings.clear_depth; 2]);
            }
        }
        // The clear colour as the float that converts back to it exactly.
        let clear = self.settings.clear.map(|b| f32::from(b) / 255.0);
        debug_assert_eq!(to_rgba8(Vec4::from_array(clear)), self.settings.clear);
        for pair in &mut scratch.color {
            for row in pair {
                row.fill([clear; 2]);
            }
        }
        let origin = (i64::from(slot.x), i64::from(slot.y));
        let area = Rect {
            x0: i64::from(slot.x),
            y0: i64::from(slot.y),
            x1: i64::from(slot.x) + slot.rows[0].len() as i64 - 1,
            y1: i64::from(slot.y) + slot.rows.len() as i64 - 1,
        };
        let mut counts = QuadCounts::default();
        // Union of the triangles' rectangles: pixels outside keep the clear colour.
        let mut touched: Option<Rect> = None;
        let TileScratch {
            depth,
            color,
            columns,
            rows,
        } = scratch;
        for &entry in bin {
            let index = (entry & !FULL_TILE) as usize;
            let tri = &self.tris[index];
            let Some(r) = intersect(&area, &tri.bbox) else {
                continue;
            };
            touched = Some(touched.map_or(r, |t: Rect| Rect {
                x0: t.x0.min(r.x0),
                y0: t.y0.min(r.y0),
                x1: t.x1.max(r.x1),
                y1: t.y1.max(r.y1),
            }));
            let planes = QuadPlanes::new(&tri.oow, &tri.z, &tri.attrs);
            // The plane terms of the quad columns and rows the triangle can touch.
            let quads = |a: i64, b: i64, o: i64| ((a - o) >> 1) as usize..=((b - o) >> 1) as usize;
            for q in quads(r.x0, r.x1, origin.0) {
                columns[q] = planes.column((origin.0 + 2 * q as i64) as f64);
            }
            for q in quads(r.y0, r.y1, origin.1) {
                rows[q] = planes.row((origin.1 + 2 * q as i64) as f64);
            }
            let shader = self.draws[self.owner[index] as usize].shader;
            let full = entry & FULL_TILE != 0;
            // For a shader that pairs them, the triangle's live quads are shaded two at
            // a time, in raster order (their pixels are distinct, so neither's depth test
            // sees the other's write): a held quad waits for the next one, also from the
            // next block; the last odd one is shaded alone before the next triangle.
            let mut held: Option<LiveQuad<N>> = None;
            stats.blocks_full += raster_tile_blocks(tri, &area, full, |bx, by, block| {
                counts.covered += u64::from(block.count_ones());
                // The block's first quad column and row in the tile (even offsets).
                let (qx0, qy0) = ((bx - origin.0) as usize >> 1, (by - origin.1) as usize >> 1);
                for_each_quad_index(block, |q, m| {
                    let (dx, dy) = ((q & 1) as usize, (q >> 1) as usize);
                    let Some(next) = depth_test_quad(
                        &planes,
                        (columns, rows),
                        depth,
                        (bx + 2 * dx as i64, by + 2 * dy as i64),
                        (qx0 + dx, qy0 + dy),
                        m,
                    ) else {
                        return;
                    };
                    if !S::PAIRS {
                        let c = shader.shade(&next.quad, &mut local);
                        write_quad(&next, c, &mut counts, (depth, color));
                        return;
                    }
                    match held.take() {
                        None => held = Some(next),
                        Some(first) => {
                            let [a, b] = shader.shade_pair([&first.quad, &next.quad], &mut local);
                            write_quad(&first, a, &mut counts, (depth, color));
                            write_quad(&next, b, &mut counts, (depth, color));
                        }
                    }
                });
            });
            if let Some(last) = held {
                let c = shader.shade(&last.quad, &mut local);
                write_quad(&last, c, &mut counts, (depth, color));
            }
        }
        stats.pixels_covered += counts.covered;
        stats.quads += counts.quads;
        stats.pixels_written += counts.written;
        stats.helper_pixels += 4 * counts.quads - counts.written;
        // Colour conversion of the touched pixels, one vectorizable pass per row.
        let t = touched.unwrap_or(Rect {
            x0: 0,
            y0: 0,
            x1: -1,
            y1: -1,
        });
        let (c0, c1) = ((t.x0 - origin.0) as usize, (t.x1 + 1 - origin.0) as usize);
        for (r, row) in slot.rows.iter_mut().enumerate() {
            let y = origin.1 + r as i64;
            if y < t.y0 || y > t.y1 {
                row.fill(self.settings.clear);
                continue;
            }
            row[..c0].fill(self.settings.clear);
            row[c1..].fill(self.settings.clear);
            to_rgba8_row(
                &color[r / 2][r % 2].as_flattened()[c0..c1],
                &mut row[c0..c1],
            );
        }
        (stats, local)
    }
}

/// A quad that passed its depth test: what the shader gets and where it is written.
struct LiveQuad<const N: usize> {
    quad: Quad<N>,
    /// Its column and row of quads in the tile.
    at: (usize, usize),
    /// Its lanes' depths.
    z: Vec4,
}

/// Depth test and interpolation of one quad: `None` when no lane passes.
#[inline]
fn depth_test_quad<const N: usize>(
    planes: &QuadPlanes<N>,
    (columns, rows): (&[[f64; 4]; QS], &[[f64; 4]; QS]),
    depth: &DepthTile,
    (x, y): (i64, i64),
    (qx, qy): (usize, usize),
    coverage: u8,
) -> Option<LiveQuad<N>> {
    debug_assert!(qx < QS && qy < QS);
    // Masking keeps the indices in range without a check per lane.
    let (qx, qy) = (qx & (QS - 1), qy & (QS - 1));
    let (oow, z, attrs) = planes.lanes_at(&columns[qx], &rows[qy], x as f64, y as f64);
    let [d_top, d_bottom] = &depth[qy];
    let (d_top, d_bottom) = (&d_top[qx], &d_bottom[qx]);
    let old = Vec4::new(d_top[0], d_top[1], d_bottom[0], d_bottom[1]);
    let live = coverage & z.cmplt(old).bitmask() as u8;
    if live == 0 {
        return None;
    }
    let w = w_quad(oow);
    let attrs = attrs.map(|a| (a * w).to_array());
    Some(LiveQuad {
        quad: Quad {
            x: x as u32,
            y: y as u32,
            mask: live,
            attrs,
            depth: z.to_array(),
        },
        at: (qx, qy),
        z,
    })
}

/// Depth and colour write of a shaded quad's live lanes.
#[inline]
fn write_quad<const N: usize>(
    q: &LiveQuad<N>,
    colors: [Vec4; 4],
    counts: &mut QuadCounts,
    (depth, color): (&mut DepthTile, &mut ColorTile),
) {
    let ((qx, qy), z, live) = (q.at, q.z, q.quad.mask);
    counts.quads += 1;
    counts.written += u64::from(live.count_ones());
    let px = colors.map(|c| c.to_array());
    let [d_top, d_bottom] = &mut depth[qy];
    let (d_top, d_bottom) = (&mut d_top[qx], &mut d_bottom[qx]);
    let [c_top, c_bottom] = &mut color[qy];
    let (c_top, c_bottom) = (&mut c_top[qx], &mut c_bottom[qx]);
    if live == 0xF {
        *d_top = [z.x, z.y];
        *d_bottom = [z.z, z.w];
        *c_top = [px[0], px[1]];
        *c_bottom = [px[2], px[3]];
        return;
    }
    // Lanes outside `live` keep their old values.
    let on = |lane: u8| live >> lane & 1 == 1;
    let pick = |lane: u8, new: f32, old: f32| if on(lane) { new } else { old };
    *d_top = [pick(0, z.x, d_top[0]), pick(1, z.y, d_top[1])];
    *d_bottom = [pick(2, z.z, d_bottom[0]), pick(3, z.w, d_bottom[1])];
    let pick = |lane: u8, new: [f32; 4], old: [f32; 4]| if on(lane) { new } else { old };
    *c_top = [pick(0, px[0], c_top[0]), pick(1, px[1], c_top[1])];
    *c_bottom = [pick(2, px[2], c_bottom[0]), pick(3, px[3], c_bottom[1])];
}
