//! Tile rasterization: 16x16 blocks, then 4x4 blocks, with trivial accept/reject per
//! edge, then 2x2 quads with 4-bit coverage masks.
//!
//! An edge that accepts a whole block is not tested again inside it, so fully covered
//! blocks cost no per-pixel edge test at all. Edge values are evaluated once per 16x16
//! block and stepped (exact integer adds) to the 4x4 blocks and pixels inside it; a 4x4
//! block inside the clipped area that no live edge cuts gets its full mask without any
//! mask arithmetic.

use crate::setup::{Edge, Rect, Triangle};

/// Coverage of the 4x4 block at `(x, y)` by one edge: bit `4·row + column`.
#[inline]
#[must_use]
pub fn edge_mask4(e: &Edge, x: i64, y: i64) -> u16 {
    mask4_from(e.at(x, y), e.a, e.b)
}

/// Coverage of a 4x4 block by an edge whose value at the block's top-left pixel is
/// `v0`, stepping `a` per column and `b` per row: bit `4·row + column` is `v >= 0`.
///
/// Not inlined: only blocks that an edge cuts need it, and kept out of line its vector
/// constants are not reloaded after every shader call of the quad loop around it.
#[inline(never)]
fn mask4_from(v0: i64, a: i64, b: i64) -> u16 {
    let cols = [v0, v0 + a, v0 + 2 * a, v0 + 3 * a];
    let mut m = 0u16;
    for j in 0..4 {
        let dy = b * j;
        let mut row = 0u16;
        for (i, c) in cols.iter().enumerate() {
            // Sign bit clear <=> value >= 0.
            row |= (((c + dy) >> 63) as u16 & 1) << i;
        }
        m |= (!row & 0xF) << (4 * j);
    }
    m
}

/// Pixels of the 4x4 block at `(x, y)` that lie inside `r`.
#[inline]
#[must_use]
pub fn rect_mask4(r: &Rect, x: i64, y: i64) -> u16 {
    let c0 = (r.x0 - x).clamp(0, 4);
    let c1 = (r.x1 - x + 1).clamp(0, 4);
    let r0 = (r.y0 - y).clamp(0, 4);
    let r1 = (r.y1 - y + 1).clamp(0, 4);
    if c0 >= c1 || r0 >= r1 {
        return 0;
    }
    let row = ((1u16 << c1) - 1) & !((1u16 << c0) - 1);
    let mut m = 0;
    for j in r0..r1 {
        m |= row << (4 * j);
    }
    m
}

/// Intersection of two rectangles, `None` when empty.
#[inline]
#[must_use]
pub fn intersect(a: &Rect, b: &Rect) -> Option<Rect> {
    let r = Rect {
        x0: a.x0.max(b.x0),
        y0: a.y0.max(b.y0),
        x1: a.x1.min(b.x1),
        y1: a.y1.min(b.y1),
    };
    (r.x0 <= r.x1 && r.y0 <= r.y1).then_some(r)
}

/// Per-triangle constants of the block walk: for each edge, the steps and the offsets
/// from a block's top-left value to its largest and smallest values.
struct EdgeSteps {
    a: [i64; 3],
    b: [i64; 3],
    max16: [i64; 3],
    min16: [i64; 3],
    max4: [i64; 3],
    min4: [i64; 3],
}

impl EdgeSteps {
    fn new(edges: &[Edge; 3]) -> Self {
        let hi = edges.map(|e| e.a.max(0) + e.b.max(0));
        let lo = edges.map(|e| e.a.min(0) + e.b.min(0));
        Self {
            a: edges.map(|e| e.a),
            b: edges.map(|e| e.b),
            max16: hi.map(|h| h * 15),
            min16: lo.map(|l| l * 15),
            max4: hi.map(|h| h * 3),
            min4: lo.map(|l| l * 3),
        }
    }
}

/// Rasterizes `tri` inside `area` (a tile clipped to the viewport), calling
/// `emit(x, y, mask)` for every 2x2 quad (top-left pixel `(x, y)`, both even) with at
/// least one covered pixel. `full` says the binner found the whole tile covered.
/// Returns the number of 16x16 blocks that needed no per-pixel edge test.
///
/// Quads come in the order of [`raster_tile_blocks`] and, inside a 4x4 block, in the
/// order of [`for_each_quad`].
pub fn raster_tile<const N: usize, F: FnMut(i64, i64, u8)>(
    tri: &Triangle<N>,
    area: &Rect,
    full: bool,
    mut emit: F,
) -> u64 {
    raster_tile_blocks(tri, area, full, |x, y, mask| {
        for_each_quad(x, y, mask, &mut emit);
    })
}

/// [`raster_tile`] one 4x4 block at a time: `emit(x, y, mask)` gets the block's
/// top-left pixel (both multiples of 4) and its non-zero coverage mask (bit
/// `4·row + column`). Blocks come 16x16 block by 16x16 block (row-major), and
/// row-major inside each.
pub fn raster_tile_blocks<const N: usize, F: FnMut(i64, i64, u16)>(
    tri: &Triangle<N>,
    area: &Rect,
    full: bool,
    mut emit: F,
) -> u64 {
    let Some(r) = intersect(area, &tri.bbox) else {
        return 0;
    };
    let steps = EdgeSteps::new(&tri.edges);
    let mut full_blocks = 0;
    let mut by = r.y0 & !15;
    while by <= r.y1 {
        let mut bx = r.x0 & !15;
        while bx <= r.x1 {
            // Edge values at the block's top-left pixel; bit k of `live`: edge k
            // still to test inside this 16x16 block.
            let v = tri.edges.map(|e| e.at(bx, by));
            let mut live = 0u8;
            let mut rejected = false;
            if !full {
                for (k, &vk) in v.iter().enumerate() {
                    if vk + steps.max16[k] < 0 {
                        rejected = true;
                        break;
                    }
                    live |= u8::from(vk + steps.min16[k] < 0) << k;
                }
            }
            if !rejected {
                full_blocks += u64::from(live == 0);
                block16(&steps, &r, bx, by, v, live, &mut emit);
            }
            bx += 16;
        }
        by += 16;
    }
    full_blocks
}

/// The 4x4 blocks of one 16x16 block at `(bx, by)` whose edge values at the top-left
/// pixel are `v`, testing only the edges in `live`.
#[inline]
fn block16<F: FnMut(i64, i64, u16)>(
    steps: &EdgeSteps,
    r: &Rect,
    bx: i64,
    by: i64,
    v: [i64; 3],
    live: u8,
    emit: &mut F,
) {
    let inside = bx >= r.x0 && by >= r.y0 && bx + 15 <= r.x1 && by + 15 <= r.y1;
    for sy in 0..4 {
        let y = by + 4 * sy;
        if y > r.y1 || y + 3 < r.y0 {
            continue;
        }
        let rows_inside = inside || (y >= r.y0 && y + 3 <= r.y1);
        for sx in 0..4 {
            let x = bx + 4 * sx;
            if x > r.x1 || x + 3 < r.x0 {
                continue;
            }
            let mut mask = if rows_inside && x >= r.x0 && x + 3 <= r.x1 {
                0xFFFF
            } else {
                rect_mask4(r, x, y)
            };
            let mut edges = live;
            while edges != 0 && mask != 0 {
                let k = edges.trailing_zeros() as usize;
                edges &= edges - 1;
                let e = v[k] + steps.a[k] * (4 * sx) + steps.b[k] * (4 * sy);
                if e + steps.max4[k] < 0 {
                    mask = 0;
                } else if e + steps.min4[k] < 0 {
                    mask &= mask4_from(e, steps.a[k], steps.b[k]);
                }
            }
            if mask != 0 {
                emit(x, y, mask);
            }
        }
    }
}

/// A 4x4 block mask (bit `4·row + column`) regrouped by quad: nibble `q` holds the
/// 4-bit lane mask of quad `(q & 1, q >> 1)`, i.e. `quad_mask(block, q & 1, q >> 1)`.
#[inline]
#[must_use]
pub fn quad_masks(block: u16) -> u16 {
    // Per byte (two pixel rows), swap bits 2-3 (row 0, columns 2-3) with bits 4-5
    // (row 1, columns 0-1).
    let d = ((block >> 2) ^ block) & 0x0C0C;
    block ^ (d | (d << 2))
}

/// Calls `emit(x, y, mask)` for each quad of the 4x4 block at `(x, y)` with
/// coverage `block` that has a covered pixel, in the order TL, TR, BL, BR.
#[inline]
pub fn for_each_quad<F: FnMut(i64, i64, u8)>(x: i64, y: i64, block: u16, emit: &mut F) {
    for_each_quad_index(block, |q, m| {
        let q = i64::from(q);
        emit(x + 2 * (q & 1), y + (q & 2), m);
    });
}

/// [`for_each_quad`] by quad index: `emit(q, mask)` for quad `(q & 1, q >> 1)` of the
/// block (`q` in 0..4, in increasing order).
#[inline]
pub fn for_each_quad_index<F: FnMut(u32, u8)>(block: u16, mut emit: F) {
    let quads = quad_masks(block);
    // Bit 4q set: quad q has a covered lane.
    let mut any = (quads | quads >> 1 | quads >> 2 | quads >> 3) & 0x1111;
    while any != 0 {
        let s = any.trailing_zeros();
        any &= any - 1;
        emit(s >> 2, (quads >> s) as u8 & 0xF);
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::quad::quad_mask;

    #[test]
    fn rect_masks() {
        let r = Rect {
            x0: 1,
            y0: 2,
            x1: 2,
            y1: 10,
        };
        assert_eq!(rect_mask4(&r, 0, 0), 0b0110_0110_0000_0000);
        assert_eq!(rect_mask4(&r, 0, 4), 0b0110_0110_0110_0110);
        assert_eq!(rect_mask4(&r, 4, 0), 0);
        let all = Rect {
            x0: -5,
            y0: -5,
            x1: 100,
            y1: 100,
        };
        assert_eq!(rect_mask4(&all, 8, 8), 0xFFFF);
    }

    #[test]
    fn quad_masks_regroup_by_quad() {
        for block in (0..=u16::MAX).step_by(7).chain([0xFFFF, 0x8001, 0x0660]) {
            let q = quad_masks(block);
            for i in 0..4u32 {
                assert_eq!((q >> (4 * i)) as u8 & 0xF, quad_mask(block, i & 1, i >> 1));
            }
        }
    }

    /// The walk as it was first written (per-edge block tests through `Edge`, quads
    /// in TL, TR, BL, BR order): the order and the masks of the emitted quads are
    /// part of the interface (the shader's texel-cache model sees the order).
    fn reference_walk(tri: &Triangle<0>, area: &Rect, full: bool) -> (Vec<(i64, i64, u8)>, u64) {
        let mut out = Vec::new();
        let mut full_blocks = 0;
        let Some(r) = intersect(area, &tri.bbox) else {
            return (out, 0);
        };
        let mut by = r.y0 & !15;
        while by <= r.y1 {
            let mut bx = r.x0 & !15;
            while bx <= r.x1 {
                let mut live = [false; 3];
                let mut rejected = false;
                if !full {
                    for (k, e) in tri.edges.iter().enumerate() {
                        if e.block_max(bx, by, 16) < 0 {
                            rejected = true;
                            break;
                        }
                        live[k] = e.block_min(bx, by, 16) < 0;
                    }
                }
                if !rejected {
                    if !live.iter().any(|&l| l) {
                        full_blocks += 1;
                    }
                    for sy in 0..4 {
                        for sx in 0..4 {
                            let (x, y) = (bx + 4 * sx, by + 4 * sy);
                            if y > r.y1 || y + 3 < r.y0 || x > r.x1 || x + 3 < r.x0 {
                                continue;
                            }
                            let mut mask = rect_mask4(&r, x, y);
                            for (k, e) in tri.edges.iter().enumerate() {
                                if !live[k] || mask == 0 {
                                    continue;
                                }
                                if e.block_max(x, y, 4) < 0 {
                                    mask = 0;
                                } else if e.block_min(x, y, 4) < 0 {
                                    mask &= edge_mask4(e, x, y);
                                }
                            }
                            for qy in 0..2u32 {
                                for qx in 0..2u32 {
                                    let m = quad_mask(mask, qx, qy);
                                    if m != 0 {
                                        out.push((x + 2 * i64::from(qx), y + 2 * i64::from(qy), m));
                                    }
                                }
                            }
                        }
                    }
                }
                bx += 16;
            }
            by += 16;
        }
        (out, full_blocks)
    }

    #[test]
    fn walk_matches_the_reference_walk() {
        use crate::setup::{CullMode, Viewport};
        use crate::vertex::ClipVertex;
        use glam::Vec4;
        let vp = Viewport {
            width: 200,
            height: 150,
            planes: crate::gl_plane::PlaneArithmetic::Gl,
        };
        // A small deterministic generator (xorshift).
        let mut s = 0x9E37_79B9_7F4A_7C15u64;
        let mut rnd = move || {
            s ^= s << 13;
            s ^= s >> 7;
            s ^= s << 17;
            (s >> 11) as f32 / (1u64 << 53) as f32
        };
        let areas = [
            Rect {
                x0: 0,
                y0: 0,
                x1: 63,
                y1: 63,
            },
            Rect {
                x0: 64,
                y0: 64,
                x1: 127,
                y1: 127,
            },
            Rect {
                x0: 192,
                y0: 128,
                x1: 199,
                y1: 149,
            },
            Rect {
                x0: 5,
                y0: 9,
                x1: 130,
                y1: 77,
            },
        ];
        let mut tested = 0;
        for i in 0..400 {
            let scale = if i % 4 == 0 { 2.5 } else { 0.6 };
            let v: [ClipVertex<0>; 3] = std::array::from_fn(|_| ClipVertex {
                pos: Vec4::new((rnd() - 0.5) * scale, (rnd() - 0.5) * scale, 0.0, 1.0),
                attrs: [],
            });
            let Ok(tri) = vp.setup([&v[0], &v[1], &v[2]], CullMode::None) else {
                continue;
            };
            for area in &areas {
                for full in [false, true] {
                    if full
                        && tri
                            .edges
                            .iter()
                            .any(|e| e.block_min(area.x0, area.y0, 64) < 0)
                    {
                        continue;
                    }
                    let mut got = Vec::new();
                    let n = raster_tile(&tri, area, full, |x, y, m| got.push((x, y, m)));
                    let (want, nf) = reference_walk(&tri, area, full);
                    assert_eq!(got, want);
                    assert_eq!(n, nf);
                    tested += got.len();
                }
            }
        }
        assert!(tested > 10_000, "{tested}");
    }

    #[test]
    fn edge_mask_matches_pointwise_evaluation() {
        let e = Edge {
            a: 300,
            b: -700,
            c: 1234,
        };
        let m = edge_mask4(&e, 3, -2);
        for j in 0..4 {
            for i in 0..4 {
                assert_eq!(m >> (4 * j + i) & 1 == 1, e.at(3 + i, -2 + j) >= 0);
            }
        }
    }
}
