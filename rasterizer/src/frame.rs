//! One frame, end to end: clip → setup → bin → tiles in parallel (raster → quads →
//! depth test → shade → colour).

use std::sync::atomic::{AtomicUsize, Ordering};

use rayon::prelude::*;

use crate::bin::{Bins, FULL_TILE, TILE_SIZE};
use crate::clip::{ClipOutcome, ClipVolume, MAX_POLY};
use crate::fixed::{guard_band_ndc, MAX_TARGET_SIZE};
use crate::interp::w_quad;
use crate::quad::Quad;
use crate::raster::raster_tile;
use crate::setup::{CullMode, Rect, Rejected, Triangle, Viewport};
use crate::shader::{to_rgba8, QuadShader};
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
    let (width, height) = (settings.width, settings.height);
    check_size(width, height)?;
    let mut stats = FrameStats::default();
    let (tris, owner) = setup_draws(settings, draws, &mut stats, 0)?;
    let mut bins = Bins::new(width, height);
    for (i, t) in tris.iter().enumerate() {
        stats.bin_entries += bins.insert(i as u32, t);
    }
    // Zeroed (lazily mapped) memory; every tile writes its own rows, clear colour
    // included, so the clear runs in parallel and touches each pixel once.
    let mut image = Target::new(width, height, [0; 4]);
    let slots = image.tile_slots();
    let tiles_x = bins.tiles_x as usize;
    let ctx = TileContext {
        tris: &tris,
        owner: &owner,
        draws,
        settings,
    };
    let (tile_stats, local) = slots
        .into_par_iter()
        .enumerate()
        .map_init(
            || {
                Box::new(TileScratch {
                    depth: [1.0; (TILE_SIZE * TILE_SIZE) as usize],
                    color: [[0; 4]; (TILE_SIZE * TILE_SIZE) as usize],
                })
            },
            |scratch, (i, mut slot)| {
                debug_assert_eq!(
                    i,
                    (slot.y / TILE_SIZE) as usize * tiles_x + (slot.x / TILE_SIZE) as usize
                );
                let r = ctx.render_tile(&bins.bins[i], &mut slot, scratch);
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
    stats.add_tile(&tile_stats);
    Ok(Frame {
        image,
        stats,
        shader: local,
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

type DepthTile = [f32; (TILE_SIZE * TILE_SIZE) as usize];
type ColorTile = [[u8; 4]; (TILE_SIZE * TILE_SIZE) as usize];

/// Per-thread scratch: the tile being rendered (32 KiB, stays in L1/L2).
struct TileScratch {
    depth: DepthTile,
    color: ColorTile,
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
        scratch.depth.fill(self.settings.clear_depth);
        scratch.color.fill(self.settings.clear);
        let origin = (i64::from(slot.x), i64::from(slot.y));
        let area = Rect {
            x0: i64::from(slot.x),
            y0: i64::from(slot.y),
            x1: i64::from(slot.x) + slot.rows[0].len() as i64 - 1,
            y1: i64::from(slot.y) + slot.rows.len() as i64 - 1,
        };
        for &entry in bin {
            let index = (entry & !FULL_TILE) as usize;
            let tri = &self.tris[index];
            let shader = self.draws[self.owner[index] as usize].shader;
            stats.blocks_full += raster_tile(tri, &area, entry & FULL_TILE != 0, |x, y, m| {
                shade_quad(
                    tri, shader, &mut local, &mut stats, scratch, origin, x, y, m,
                );
            });
        }
        let ts = TILE_SIZE as usize;
        for (r, row) in slot.rows.iter_mut().enumerate() {
            let n = row.len();
            row.copy_from_slice(&scratch.color[r * ts..r * ts + n]);
        }
        (stats, local)
    }
}

/// Depth test, interpolation, shading and colour write of one quad.
#[inline]
#[allow(clippy::too_many_arguments)]
fn shade_quad<S: QuadShader<N>, const N: usize>(
    tri: &Triangle<N>,
    shader: &S,
    local: &mut S::Local,
    stats: &mut FrameStats,
    scratch: &mut TileScratch,
    origin: (i64, i64),
    x: i64,
    y: i64,
    coverage: u8,
) {
    stats.pixels_covered += u64::from(coverage.count_ones());
    let (fx, fy) = (x as f64, y as f64);
    let z = tri.z.lanes(fx, fy);
    let lx = (x - origin.0) as usize;
    let ly = (y - origin.1) as usize;
    let ts = TILE_SIZE as usize;
    let base = ly * ts + lx;
    // One slice covering the quad's two rows: one bounds check for all four lanes.
    let d = &mut scratch.depth[base..=base + ts + 1];
    let old = Vec4::new(d[0], d[1], d[ts], d[ts + 1]);
    let live = coverage & z.cmplt(old).bitmask() as u8;
    if live == 0 {
        return;
    }
    let w = w_quad(tri.oow.lanes(fx, fy));
    let attrs = std::array::from_fn(|k| (tri.attrs[k].lanes(fx, fy) * w).to_array());
    let zq = z.to_array();
    let quad = Quad {
        x: x as u32,
        y: y as u32,
        mask: live,
        attrs,
        depth: zq,
    };
    let colors = shader.shade(&quad, local);
    let n = live.count_ones();
    stats.quads += 1;
    stats.pixels_written += u64::from(n);
    stats.helper_pixels += u64::from(4 - n);
    let (top, bottom) = scratch.color[base..=base + ts + 1].split_at_mut(ts);
    for lane in 0..4 {
        if live >> lane & 1 == 1 {
            let off = (lane & 1) + (lane >> 1) * ts;
            d[off] = zq[lane];
            let px = to_rgba8(colors[lane]);
            if lane < 2 {
                top[lane] = px;
            } else {
                bottom[lane - 2] = px;
            }
        }
    }
}
