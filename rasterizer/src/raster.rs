//! Tile rasterization: 16x16 blocks, then 4x4 blocks, with trivial accept/reject per
//! edge, then 2x2 quads with 4-bit coverage masks.
//!
//! An edge that accepts a whole block is not tested again inside it, so fully covered
//! blocks cost no per-pixel edge test at all.

use crate::quad::quad_mask;
use crate::setup::{Edge, Rect, Triangle};

/// Coverage of the 4x4 block at `(x, y)` by one edge: bit `4·row + column`.
#[inline]
#[must_use]
pub fn edge_mask4(e: &Edge, x: i64, y: i64) -> u16 {
    let mut m = 0u16;
    let mut row = e.at(x, y);
    for j in 0..4 {
        let mut v = row;
        for i in 0..4 {
            m |= u16::from(v >= 0) << (4 * j + i);
            v += e.a;
        }
        row += e.b;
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

/// Rasterizes `tri` inside `area` (a tile clipped to the viewport), calling
/// `emit(x, y, mask)` for every 2x2 quad (top-left pixel `(x, y)`, both even) with at
/// least one covered pixel. `full` says the binner found the whole tile covered.
/// Returns the number of 16x16 blocks that needed no per-pixel edge test.
pub fn raster_tile<const N: usize, F: FnMut(i64, i64, u8)>(
    tri: &Triangle<N>,
    area: &Rect,
    full: bool,
    mut emit: F,
) -> u64 {
    let Some(r) = intersect(area, &tri.bbox) else {
        return 0;
    };
    let mut full_blocks = 0;
    let mut by = r.y0 & !15;
    while by <= r.y1 {
        let mut bx = r.x0 & !15;
        while bx <= r.x1 {
            // Edges still to test inside this 16x16 block.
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
                block16(tri, &r, bx, by, live, &mut emit);
            }
            bx += 16;
        }
        by += 16;
    }
    full_blocks
}

#[inline]
fn block16<const N: usize, F: FnMut(i64, i64, u8)>(
    tri: &Triangle<N>,
    r: &Rect,
    bx: i64,
    by: i64,
    live: [bool; 3],
    emit: &mut F,
) {
    for sy in 0..4 {
        let y = by + 4 * sy;
        if y > r.y1 || y + 3 < r.y0 {
            continue;
        }
        for sx in 0..4 {
            let x = bx + 4 * sx;
            if x > r.x1 || x + 3 < r.x0 {
                continue;
            }
            let mut mask = rect_mask4(r, x, y);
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
            if mask == 0 {
                continue;
            }
            for qy in 0..2u32 {
                for qx in 0..2u32 {
                    let m = quad_mask(mask, qx, qy);
                    if m != 0 {
                        emit(x + 2 * i64::from(qx), y + 2 * i64::from(qy), m);
                    }
                }
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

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
