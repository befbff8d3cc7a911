//! Measurement: texel layouts and rasterization orders on a synthetic trace.
//!
//! A 512x512-pixel screen samples a 1024x1024 RGBA8 texture (wrap repeat)
//! bilinearly at 2 texels per pixel, with texture axes rotated 30° against the
//! screen — a minified, rotated footprint like a textured plane seen at an
//! angle. Quads are issued either the way the rasterizer does (64x64 tiles,
//! inside them 16x16 then 4x4 blocks, then 2x2 quads, all row-major) or in
//! plain scanline order (rows of quads across the screen), four lanes per quad
//! (top-left, top-right, bottom-left, bottom-right), four texels per lane.

use super::{CacheConfig, CacheStats, Layout, TexelCache, TexelMemory};

const SCREEN: u32 = 512;
const TEX: u32 = 1024;

/// Quad issue order.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Order {
    /// 64x64 tiles → 16x16 → 4x4 → 2x2, each row-major (the rasterizer's order).
    Tiled,
    /// Rows of 2x2 quads across the whole screen.
    Scanline,
    /// [`Order::Tiled`] with the cache emptied at every tile start: what a
    /// thread-count-invariant model (one cold cache per tile) would measure.
    TiledCold,
}

/// Quads per 64x64 tile.
const QUADS_PER_TILE: usize = 32 * 32;

/// Top-left pixels of every quad, in `order`.
fn quads(order: Order) -> Vec<(u32, u32)> {
    let mut out = Vec::with_capacity((SCREEN as usize / 2).pow(2));
    match order {
        Order::Scanline => {
            for y in (0..SCREEN).step_by(2) {
                for x in (0..SCREEN).step_by(2) {
                    out.push((x, y));
                }
            }
        }
        Order::Tiled | Order::TiledCold => {
            // Nested blocks of side 64, 16, 4, 2: each level row-major.
            let mut stack = vec![];
            for ty in (0..SCREEN).step_by(64) {
                for tx in (0..SCREEN).step_by(64) {
                    stack.push((tx, ty, 64u32));
                    while let Some((x, y, side)) = stack.pop() {
                        if side == 2 {
                            out.push((x, y));
                            continue;
                        }
                        let sub = if side == 4 { 2 } else { side / 4 };
                        let n = side / sub;
                        // Push in reverse so they pop row-major.
                        for j in (0..n).rev() {
                            for i in (0..n).rev() {
                                stack.push((x + i * sub, y + j * sub, sub));
                            }
                        }
                    }
                }
            }
        }
    }
    out
}

/// Feeds the bilinear footprints of every pixel, in quad order, to a cache.
fn run(layout: Layout, order: Order, config: CacheConfig) -> CacheStats {
    let mem = TexelMemory::new(&[(TEX, TEX)], 4, layout, 0).unwrap();
    let mut cache = TexelCache::with_line_tracking(config, mem.end());
    let (s, c) = 30f64.to_radians().sin_cos();
    let wrap = |i: i64| u32::try_from(i.rem_euclid(i64::from(TEX))).unwrap();
    for (k, (qx, qy)) in quads(order).into_iter().enumerate() {
        if order == Order::TiledCold && k % QUADS_PER_TILE == 0 {
            cache.invalidate();
        }
        for (dx, dy) in [(0, 0), (1, 0), (0, 1), (1, 1)] {
            let px = f64::from(qx + dx) + 0.5;
            let py = f64::from(qy + dy) + 0.5;
            let u = 2.0 * (c * px - s * py) + 37.25;
            let v = 2.0 * (s * px + c * py) + 11.5;
            #[allow(clippy::cast_possible_truncation)]
            let (i0, j0) = ((u - 0.5).floor() as i64, (v - 0.5).floor() as i64);
            let (x0, x1, y0, y1) = (wrap(i0), wrap(i0 + 1), wrap(j0), wrap(j0 + 1));
            cache.access4([
                mem.address(0, x0, y0),
                mem.address(0, x1, y0),
                mem.address(0, x0, y1),
                mem.address(0, x1, y1),
            ]);
        }
    }
    *cache.stats()
}

#[test]
fn tiled_quad_order_is_the_rasterizers() {
    let q = quads(Order::Tiled);
    assert_eq!(q.len(), 256 * 256);
    assert_eq!(&q[..6], &[(0, 0), (2, 0), (0, 2), (2, 2), (4, 0), (6, 0)]);
    // The 17th quad starts the second 4x4... the fifth 4x4 block is the second row
    // of 4x4 blocks in the first 16x16 block: (0, 4).
    assert_eq!(q[16], (0, 4));
    // After 16x16 = 64 quads, the next 16x16 block to the right.
    assert_eq!(q[64], (16, 0));
    // After a 64x64 tile = 1024 quads, the next tile.
    assert_eq!(q[1024], (64, 0));
    let mut sorted = q.clone();
    sorted.sort_unstable();
    sorted.dedup();
    assert_eq!(sorted.len(), q.len());
}

#[test]
fn blocked_and_morton_layouts_and_tile_order_miss_less() {
    let config = CacheConfig::default();
    let mut table = Vec::new();
    for order in [Order::Tiled, Order::Scanline, Order::TiledCold] {
        for layout in Layout::ALL {
            let s = run(layout, order, config);
            assert_eq!(s.accesses, u64::from(SCREEN * SCREEN) * 4);
            println!(
                "{config} {order:?} {layout}: accesses {} misses {} (distinct lines {}) = {:.3} misses/pixel, {:.1} bytes/pixel",
                s.accesses,
                s.misses,
                s.distinct_lines.unwrap_or(0),
                s.misses as f64 / f64::from(SCREEN * SCREEN),
                s.bytes_from_memory as f64 / f64::from(SCREEN * SCREEN),
            );
            table.push(((order, layout), s.misses));
        }
    }
    let m = |o, l| {
        table
            .iter()
            .find(|(k, _)| *k == (o, l))
            .map_or(0, |(_, v)| *v)
    };
    for order in [Order::Tiled, Order::Scanline] {
        assert!(
            m(order, Layout::Blocked) < m(order, Layout::Linear),
            "{order:?}"
        );
        assert!(
            m(order, Layout::Morton) < m(order, Layout::Linear),
            "{order:?}"
        );
    }
    // Tile order needs a layout with 2-D lines to pay off: it cuts the misses
    // of blocked and Morton layouts by 40-50 % (asserted: by over a third).
    // A linear layout's lines are 16x1-texel strips that a screen row runs
    // along (at 30°); the small blocks of tile order cut them into shorter
    // runs, so here linear gains nothing from tile order (it misses slightly
    // more) and blocked + tiled is the pairing that wins.
    for layout in [Layout::Blocked, Layout::Morton] {
        assert!(
            3 * m(Order::Tiled, layout) < 2 * m(Order::Scanline, layout),
            "{layout}"
        );
    }
    assert!(3 * m(Order::Tiled, Layout::Blocked) < m(Order::Tiled, Layout::Linear));
    // An emptied cache holds a subset of what a warm LRU cache holds, so cold
    // tiles can only miss more; by little, as tiles share few lines.
    for layout in Layout::ALL {
        let (warm, cold) = (m(Order::Tiled, layout), m(Order::TiledCold, layout));
        assert!(
            warm <= cold && cold < warm + warm / 4,
            "{layout}: {warm} {cold}"
        );
    }
}
