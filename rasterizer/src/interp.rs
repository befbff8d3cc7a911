//! Attribute planes and perspective-correct interpolation.
//!
//! Setup turns every interpolated quantity `f` into a screen-space plane
//! `f(px, py) = c + dx·px + dy·py`, evaluated at pixel centres (pixel `(px, py)` has its
//! centre at `(px + 0.5, py + 0.5)`). Perspective-correct attributes use two planes:
//! `1/w` and `a/w`; per pixel `a = (a/w) / (1/w)`. Depth `z_w` is affine in screen space
//! and uses one plane directly.
//!
//! Every plane is kept in `f64` and evaluated once per quad corner: near the horizon of
//! a grazing plane `1/w` is a small difference of large terms, and `f32` evaluation
//! would lose most of its bits there. The `1/w` and `a/w` planes of a triangle inside
//! [`crate::gl_plane::GL_PLANE_MAX_COORD`] carry in addition the `f32` plane of
//! [`crate::gl_plane`], and are evaluated with that instead: it loses the same bits an
//! OpenGL CPU rasterizer loses, so texel choices on boundaries agree with it. Depth
//! always uses the `f64` plane.

use glam::{DVec2, Vec4};

use crate::gl_plane::GlPlane;

/// A screen-space plane `c + dx·px + dy·py` over pixel indices.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Plane {
    /// Value at the centre of pixel (0, 0).
    c: f64,
    /// Change per pixel to the right.
    dx: f64,
    /// Change per pixel downward.
    dy: f64,
    /// Offsets of the quad lanes TL, TR, BL, BR from TL: `(0, dx, dy, dx + dy)` in
    /// `f32`, derived once per triangle.
    lane_offsets: Vec4,
    /// The `f32` plane the lanes are evaluated with, when the setup made one.
    gl: Option<GlPlane>,
}

impl Plane {
    /// The plane `c + dx·px + dy·py`.
    #[must_use]
    pub fn new(c: f64, dx: f64, dy: f64) -> Plane {
        let (x, y) = (dx as f32, dy as f32);
        Plane {
            c,
            dx,
            dy,
            lane_offsets: Vec4::new(0.0, x, y, x + y),
            gl: None,
        }
    }

    /// This plane, evaluated by [`Self::lanes`] with the `f32` plane `gl` of the same
    /// quantity (the `f64` terms stay for [`Self::at`], [`Self::dx`], [`Self::dy`]).
    #[must_use]
    pub fn with_gl(self, gl: GlPlane) -> Plane {
        Plane {
            gl: Some(gl),
            ..self
        }
    }

    /// A plane with the same value everywhere.
    #[must_use]
    pub fn constant(c: f64) -> Plane {
        Plane::new(c, 0.0, 0.0)
    }

    /// Change per pixel to the right.
    #[must_use]
    pub fn dx(&self) -> f64 {
        self.dx
    }

    /// Change per pixel downward.
    #[must_use]
    pub fn dy(&self) -> f64 {
        self.dy
    }

    /// The plane through three (position, value) pairs, positions in continuous window
    /// coordinates (pixel centres at half-integers). `None` when the positions are
    /// collinear or the result is not finite.
    #[must_use]
    pub fn through(p: [DVec2; 3], f: [f64; 3]) -> Option<Plane> {
        let e1 = p[1] - p[0];
        let e2 = p[2] - p[0];
        let det = e1.x * e2.y - e2.x * e1.y;
        if det == 0.0 || !det.is_finite() {
            return None;
        }
        let (d1, d2) = (f[1] - f[0], f[2] - f[0]);
        let dx = (d1 * e2.y - d2 * e1.y) / det;
        let dy = (d2 * e1.x - d1 * e2.x) / det;
        let c = f[0] + dx * (0.5 - p[0].x) + dy * (0.5 - p[0].y);
        (c.is_finite() && dx.is_finite() && dy.is_finite()).then(|| Plane::new(c, dx, dy))
    }

    /// Value at the centre of pixel `(px, py)`.
    #[inline]
    #[must_use]
    pub fn at(&self, px: f64, py: f64) -> f64 {
        self.c + self.dx * px + self.dy * py
    }

    /// Values at the four pixels of the quad whose top-left pixel is `(px, py)`, in
    /// lane order TL, TR, BL, BR, as `f32`: with an `f32` plane
    /// ([`Self::with_gl`]), its [`GlPlane::lanes`]; otherwise the top-left value is
    /// evaluated in `f64` and rounded once and the other lanes add their small `f32`
    /// offsets to it.
    #[inline]
    #[must_use]
    pub fn lanes(&self, px: f64, py: f64) -> Vec4 {
        if let Some(gl) = &self.gl {
            return gl.lanes(gl.quad_coords(px, py));
        }
        Vec4::splat(self.at(px, py) as f32) + self.lane_offsets
    }
}

/// One triangle's planes laid out for the per-quad evaluation of the tile loop:
/// `1/w`, `z` and the first two `a/w` planes side by side, so that their `f64`
/// evaluations at a quad run as one 4-wide vector operation.
///
/// Every value is bit-identical to [`Plane::lanes`] of the same plane (same `f64`
/// expression `c + dx·px + dy·py`, one rounding to `f32`, the same `f32` lane offsets;
/// or the same [`GlPlane::lanes`] when the triangle's `1/w` and `a/w` planes all
/// carry `f32` planes).
#[derive(Clone, Copy, Debug)]
pub struct QuadPlanes<const N: usize> {
    /// `c`, `dx`, `dy` of `1/w`, `z`, `a_0/w`, `a_1/w` (zero where `N` has no such
    /// attribute).
    c: [f64; 4],
    dx: [f64; 4],
    dy: [f64; 4],
    /// Lane offsets of `1/w` and `z`.
    off: [Vec4; 2],
    /// The `a/w` planes (those past the first two are evaluated from here).
    attrs: [Plane; N],
    /// The `f32` planes of `1/w` and the `a/w`, when every one of them has one.
    gl: Option<(GlPlane, [GlPlane; N])>,
}

impl<const N: usize> QuadPlanes<N> {
    /// The layout of the planes `oow`, `z` and `attrs`.
    #[must_use]
    pub fn new(oow: &Plane, z: &Plane, attrs: &[Plane; N]) -> Self {
        let head = |f: fn(&Plane) -> f64| {
            [
                f(oow),
                f(z),
                attrs.first().map_or(0.0, f),
                attrs.get(1).map_or(0.0, f),
            ]
        };
        Self {
            c: head(|p| p.c),
            dx: head(|p| p.dx),
            dy: head(|p| p.dy),
            off: [oow.lane_offsets, z.lane_offsets],
            attrs: *attrs,
            gl: oow.gl.zip(all_gl(attrs)),
        }
    }

    /// `(1/w, z, a/w)` at the four lanes of the quad at `(px, py)`: exactly
    /// `(oow.lanes(px, py), z.lanes(px, py), attrs.map(|a| a.lanes(px, py)))`.
    #[inline]
    #[must_use]
    pub fn lanes(&self, px: f64, py: f64) -> (Vec4, Vec4, [Vec4; N]) {
        self.lanes_at(&self.column(px), &self.row(py), px, py)
    }

    /// The first term of the planes' sum, `c + dx·px`, for `1/w`, `z`, `a_0/w`,
    /// `a_1/w`: the same for every quad of a column, so a tile computes it once per
    /// column.
    #[inline]
    #[must_use]
    pub fn column(&self, px: f64) -> [f64; 4] {
        std::array::from_fn(|k| self.c[k] + self.dx[k] * px)
    }

    /// The second term, `dy·py`, once per row of quads.
    #[inline]
    #[must_use]
    pub fn row(&self, py: f64) -> [f64; 4] {
        std::array::from_fn(|k| self.dy[k] * py)
    }

    /// [`Self::lanes`] from the quad's [`Self::column`] and [`Self::row`] terms: the
    /// same `f64` sum `(c + dx·px) + dy·py` in the same order, so bit for bit the same
    /// values. `(px, py)` are only read for attributes past the first two.
    #[inline]
    #[must_use]
    pub fn lanes_at(
        &self,
        column: &[f64; 4],
        row: &[f64; 4],
        px: f64,
        py: f64,
    ) -> (Vec4, Vec4, [Vec4; N]) {
        if let Some((oow, attrs)) = &self.gl {
            let at = oow.quad_coords(px, py);
            let z = Vec4::splat((column[1] + row[1]) as f32) + self.off[1];
            return (oow.lanes(at), z, attrs.map(|a| a.lanes(at)));
        }
        let v: [f64; 4] = std::array::from_fn(|k| column[k] + row[k]);
        let v = v.map(|v| v as f32);
        let attrs = std::array::from_fn(|k| {
            if k < 2 {
                Vec4::splat(v[2 + k]) + self.attrs[k].lane_offsets
            } else {
                self.attrs[k].lanes(px, py)
            }
        });
        (
            Vec4::splat(v[0]) + self.off[0],
            Vec4::splat(v[1]) + self.off[1],
            attrs,
        )
    }
}

/// The `f32` planes of `attrs`, when every one has one.
fn all_gl<const N: usize>(attrs: &[Plane; N]) -> Option<[GlPlane; N]> {
    let mut out = [GlPlane::default(); N];
    for (o, a) in out.iter_mut().zip(attrs) {
        *o = a.gl?;
    }
    Some(out)
}

/// Smallest `1/w` used for a lane. Covered pixels always have `1/w >= 1/far`-ish
/// positive values; helper lanes outside the triangle extrapolate the plane and may
/// cross `1/w = 0` when the triangle reaches toward the camera plane. Clamping keeps
/// their attributes finite (they only feed derivatives).
pub const MIN_OOW: f32 = 1e-30;

/// Reciprocals `w = 1 / max(1/w, MIN_OOW)` per lane.
#[inline]
#[must_use]
pub fn w_quad(oow: Vec4) -> Vec4 {
    Vec4::ONE / oow.max(Vec4::splat(MIN_OOW))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn plane_reproduces_vertex_values_and_gradients() {
        let p = [
            DVec2::new(10.0, 20.0),
            DVec2::new(110.0, 20.0),
            DVec2::new(10.0, 70.0),
        ];
        // f = 3 + 2x - 0.5y
        let f = p.map(|q| 3.0 + 2.0 * q.x - 0.5 * q.y);
        let pl = Plane::through(p, f).unwrap();
        assert!((pl.dx() - 2.0).abs() < 1e-12 && (pl.dy() + 0.5).abs() < 1e-12);
        // Pixel (9.5, 19.5)'s centre is (10, 20) → f = 3 + 20 - 10 = 13.
        assert!((pl.at(9.5, 19.5) - 13.0).abs() < 1e-9);
        let l = pl.lanes(4.0, 6.0);
        assert_eq!(l.x, pl.at(4.0, 6.0) as f32);
        assert_eq!((l.y - l.x, l.z - l.x, l.w - l.x), (2.0, -0.5, 1.5));
    }

    #[test]
    fn quad_planes_match_plane_lanes() {
        let p = [
            Plane::new(0.123_456_789, 1.0e-3 / 3.0, -2.0e-4 / 7.0),
            Plane::new(0.7, -1.0 / 3.0, 1.0 / 9.0),
        ];
        let a = [
            Plane::new(1234.567, 0.3 / 7.0, 0.01 / 3.0),
            Plane::new(-5.5, 1.0e-6 / 3.0, 11.0 / 13.0),
            Plane::constant(2.5),
        ];
        let q = QuadPlanes::new(&p[0], &p[1], &a);
        let q1 = QuadPlanes::new(&p[0], &p[1], &[a[1]]);
        let q0 = QuadPlanes::new(&p[0], &p[1], &[]);
        for (px, py) in [(0.0, 0.0), (1918.0, 1078.0), (62.0, 4.0), (1000.0, 2.0)] {
            let (oow, z, lanes) = q.lanes(px, py);
            assert_eq!(oow.to_array(), p[0].lanes(px, py).to_array());
            assert_eq!(z.to_array(), p[1].lanes(px, py).to_array());
            for k in 0..3 {
                assert_eq!(lanes[k].to_array(), a[k].lanes(px, py).to_array());
            }
            let (_, _, one) = q1.lanes(px, py);
            assert_eq!(one[0].to_array(), a[1].lanes(px, py).to_array());
            let (oow0, z0, []) = q0.lanes(px, py);
            assert_eq!((oow0, z0), (oow, z));
        }
    }

    #[test]
    fn collinear_positions_have_no_plane() {
        let p = [
            DVec2::new(0.0, 0.0),
            DVec2::new(1.0, 1.0),
            DVec2::new(2.0, 2.0),
        ];
        assert_eq!(Plane::through(p, [0.0, 1.0, 2.0]), None);
    }

    #[test]
    fn helper_lanes_stay_finite_past_the_camera_plane() {
        let w = w_quad(Vec4::new(0.5, 0.0, -1.0, 1e-38));
        assert_eq!(w.x, 2.0);
        assert!(w.to_array().iter().all(|x| x.is_finite() && *x > 0.0));
    }
}
