//! Attribute planes in `f32` with the arithmetic of an OpenGL CPU rasterizer (Mesa's
//! llvmpipe), so that a texture coordinate within an ulp of a texel boundary rounds to
//! the same side as there.
//!
//! The rule, operation by operation (every step one `f32` rounding unless it says
//! fused):
//!
//! * Frame: GL window coordinates (y up, row 0 at the bottom), pixel `(gx, gy)` with
//!   its centre at `(gx + 0.5, gy + 0.5)`. Upright row `r` is GL row `H - 1 - r`.
//! * Vertex order: a triangle counter-clockwise on screen is set up as `(v1, v0, v2)`,
//!   a clockwise one as `(v0, v1, v2)` (the rasterizer's one winding, reached by
//!   swapping the first two vertices).
//! * Per triangle ([`GlSetup::new`]): `dxy01 = p0 - p1`, `dxy20 = p2 - p0`,
//!   `ooa = 1 / (dx01·dy20 - dy01·dx20)`, then `dxy01·ooa`, `dxy20·ooa`, and vertex 0
//!   relative to the centre of pixel (0, 0): `p0 - 0.5`.
//! * Per quantity ([`GlSetup::plane`]), from vertex values `a0, a1, a2` (already
//!   multiplied by the vertex's `1/w` for perspective-correct attributes):
//!   `da01 = a0 - a1`, `da20 = a2 - a0`,
//!   `dadx = da01·dy20' - da20·dy01'`, `dady = da20·dx01' - da01·dx20'` (primes: times
//!   `ooa`), and the value at the centre of pixel (0, 0)
//!   `c = a0 - (dadx·(x0 - 0.5) + dady·(y0 - 0.5))`. No fused operations.
//! * Per pixel ([`GlPlane::lanes`]): `fma(dady, gy, fma(dadx, gx, c))`.
//!
//! The extrapolation to pixel (0, 0) costs bits when the triangle is far from the
//! origin with a steep plane; the setup only uses these planes for triangles whose
//! vertices lie within [`GL_PLANE_MAX_COORD`] pixels of the origin (the region such a
//! rasterizer, which clips to the viewport, ever sets up) and keeps the exact `f64`
//! planes of [`crate::interp::Plane`] for the rest.

use glam::Vec4;

/// The arithmetic of the attribute planes, chosen per frame.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash)]
pub enum PlaneArithmetic {
    /// The `f32` arithmetic of a GL CPU rasterizer described above: texture
    /// coordinates round as Mesa's llvmpipe rounds them (the peer scenes' nearest
    /// renders match it pixel for pixel). Each triangle's planes carry the `f32`
    /// rounding of its setup: a few ulps on well-shaped triangles, more on slivers,
    /// and a little different per vertex order.
    #[default]
    Gl,
    /// The `f64` planes of [`crate::interp::Plane`] alone: the exact plane through the
    /// vertices, rounded once per quad corner; the same values for any vertex order.
    Exact,
}

/// Largest window coordinate magnitude (pixels) of a triangle set up with `f32`
/// planes: the largest target side, `2^14`.
pub const GL_PLANE_MAX_COORD: f32 = crate::fixed::MAX_TARGET_SIZE as f32;

/// The per-triangle terms shared by all of a triangle's planes.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct GlSetup {
    /// Vertex 0 relative to the centre of pixel (0, 0).
    x0c: f32,
    y0c: f32,
    /// `(p0 - p1) / area2`.
    dx01: f32,
    dy01: f32,
    /// `(p2 - p0) / area2`.
    dx20: f32,
    dy20: f32,
    /// GL row of upright row 0: `H - 1`.
    top: f32,
}

impl GlSetup {
    /// The setup of the triangle `p` (GL window coordinates, already in set-up
    /// order) on a target `height` rows high. `None` when a coordinate exceeds
    /// [`GL_PLANE_MAX_COORD`] or the `f32` area is zero or not finite.
    #[must_use]
    pub fn new(p: [[f32; 2]; 3], height: u32) -> Option<GlSetup> {
        let inside = |c: f32| c.abs() <= GL_PLANE_MAX_COORD;
        if !p.iter().flatten().all(|&c| inside(c)) {
            return None;
        }
        let (dx01, dy01) = (p[0][0] - p[1][0], p[0][1] - p[1][1]);
        let (dx20, dy20) = (p[2][0] - p[0][0], p[2][1] - p[0][1]);
        let ooa = 1.0 / (dx01 * dy20 - dy01 * dx20);
        if !ooa.is_finite() {
            return None;
        }
        Some(GlSetup {
            x0c: p[0][0] - 0.5,
            y0c: p[0][1] - 0.5,
            dx01: dx01 * ooa,
            dy01: dy01 * ooa,
            dx20: dx20 * ooa,
            dy20: dy20 * ooa,
            top: height as f32 - 1.0,
        })
    }

    /// The plane through the vertex values `a` (same order as the positions).
    /// `None` when a coefficient is not finite.
    #[must_use]
    pub fn plane(&self, a: [f32; 3]) -> Option<GlPlane> {
        let da01 = a[0] - a[1];
        let da20 = a[2] - a[0];
        let dadx = da01 * self.dy20 - da20 * self.dy01;
        let dady = da20 * self.dx01 - da01 * self.dx20;
        let c = a[0] - (dadx * self.x0c + dady * self.y0c);
        (c.is_finite() && dadx.is_finite() && dady.is_finite()).then_some(GlPlane {
            c,
            dadx,
            dady,
            top: self.top,
        })
    }
}

/// One quantity's plane: `c + dadx·gx + dady·gy` over GL pixel indices.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct GlPlane {
    /// Value at the centre of GL pixel (0, 0).
    c: f32,
    /// Change per pixel to the right.
    dadx: f32,
    /// Change per GL row upward.
    dady: f32,
    /// GL row of upright row 0.
    top: f32,
}

impl GlPlane {
    /// GL lane coordinates `(gx, gy)` of the quad whose top-left pixel is upright
    /// `(px, py)`, lanes TL, TR, BL, BR (exact: integers below `2^24`).
    #[inline]
    #[must_use]
    pub fn quad_coords(&self, px: f64, py: f64) -> (Vec4, Vec4) {
        let (x, y) = (px as f32, self.top - py as f32);
        (
            Vec4::new(x, x + 1.0, x, x + 1.0),
            Vec4::new(y, y, y - 1.0, y - 1.0),
        )
    }

    /// Values at the lanes `(gx, gy)` from [`Self::quad_coords`]: two fused
    /// multiply-adds per lane, x first.
    #[inline]
    #[must_use]
    pub fn lanes(&self, (gx, gy): (Vec4, Vec4)) -> Vec4 {
        let row = Vec4::splat(self.dadx).mul_add(gx, Vec4::splat(self.c));
        Vec4::splat(self.dady).mul_add(gy, row)
    }

    /// Change per pixel to the right, upright frame.
    #[must_use]
    pub fn dx(&self) -> f32 {
        self.dadx
    }

    /// Change per pixel downward, upright frame.
    #[must_use]
    pub fn dy(&self) -> f32 {
        -self.dady
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The plane's value at upright pixel `(px, py)`, one lane at a time.
    fn at(p: &GlPlane, px: f64, py: f64) -> f32 {
        p.lanes(p.quad_coords(px, py)).x
    }

    #[test]
    fn affine_values_are_reproduced_near_the_vertices() {
        // f = 3 + 2x - 0.5y in GL coordinates, vertices on a 64-row target.
        // Edges of 128 and 64 pixels: 1/area is a power of two, every step exact.
        let p = [[10.0, 20.0], [138.0, 20.0], [10.0, 84.0]];
        let f = p.map(|q| 3.0 + 2.0 * q[0] - 0.5 * q[1]);
        let s = GlSetup::new(p, 64).unwrap();
        let pl = s.plane(f).unwrap();
        assert_eq!((pl.dx(), pl.dy()), (2.0, 0.5));
        // Upright pixel (9, 43) is GL pixel (9, 20), centre (9.5, 20.5).
        assert_eq!(at(&pl, 9.0, 43.0), 3.0 + 19.0 - 10.25);
        let l = pl.lanes(pl.quad_coords(4.0, 6.0)).to_array();
        assert_eq!([l[1] - l[0], l[2] - l[0], l[3] - l[0]], [2.0, 0.5, 2.5]);
    }

    #[test]
    fn per_pixel_evaluation_is_fused_x_first() {
        let pl = GlPlane {
            c: 0.1,
            dadx: 1.0 / 3.0,
            dady: -1.0 / 7.0,
            top: 99.0,
        };
        let (px, py) = (37.0, 11.0);
        let want = (-1.0f32 / 7.0).mul_add(88.0, (1.0f32 / 3.0).mul_add(37.0, 0.1));
        assert_eq!(at(&pl, px, py), want);
    }

    #[test]
    fn the_setup_rounds_like_the_documented_sequence() {
        let p = [[100.3, 7.9], [3.25, 40.1], [55.5, 90.7]];
        let a = [0.123, 4.56, -7.89];
        let pl = GlSetup::new(p, 100).unwrap().plane(a).unwrap();
        let (dx01, dy01) = (p[0][0] - p[1][0], p[0][1] - p[1][1]);
        let (dx20, dy20) = (p[2][0] - p[0][0], p[2][1] - p[0][1]);
        let ooa = 1.0 / (dx01 * dy20 - dy01 * dx20);
        let (da01, da20) = (a[0] - a[1], a[2] - a[0]);
        let dadx = da01 * (dy20 * ooa) - da20 * (dy01 * ooa);
        let dady = da20 * (dx01 * ooa) - da01 * (dx20 * ooa);
        let c = a[0] - (dadx * (p[0][0] - 0.5) + dady * (p[0][1] - 0.5));
        assert_eq!(
            pl,
            GlPlane {
                c,
                dadx,
                dady,
                top: 99.0
            }
        );
    }

    #[test]
    fn degenerate_and_far_triangles_have_no_gl_setup() {
        assert_eq!(GlSetup::new([[0.0, 0.0], [1.0, 1.0], [2.0, 2.0]], 8), None);
        let far = GL_PLANE_MAX_COORD * 2.0;
        assert_eq!(GlSetup::new([[0.0, 0.0], [far, 0.0], [0.0, 5.0]], 8), None);
        assert!(GlSetup::new([[0.0, 0.0], [GL_PLANE_MAX_COORD, 0.0], [0.0, 5.0]], 8).is_some());
    }
}
