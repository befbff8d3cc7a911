//! Triangle setup: viewport transform, 24.8 snapping, culling, integer edge functions
//! with the top-left fill rule, and the attribute planes.
//!
//! Conventions (upright image): row 0 is the top row, pixel `(c, r)` has its centre at
//! `(c + 0.5, r + 0.5)`, `x_img = (x_ndc + 1)·W/2`, `y_img = (1 - y_ndc)·H/2`. Front
//! faces are counter-clockwise as the viewer sees the upright image.
//!
//! The viewport transform is done the way an OpenGL implementation does it, in `f32`
//! and in GL window coordinates (`y_w = (y_ndc + 1)·H/2`, y up); the snapped GL
//! coordinate is then flipped exactly, in integers, to the upright frame. That keeps
//! snapped positions, and hence coverage, identical to an OpenGL renderer's.

use glam::DVec2;

use crate::fixed::{snap, MAX_COORD_FIXED, SUBPIXEL_BITS, SUBPIXEL_HALF, SUBPIXEL_ONE};
use crate::gl_plane::{GlPlane, GlSetup, PlaneArithmetic};
use crate::interp::Plane;
use crate::vertex::ClipVertex;

/// Which faces to discard.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum CullMode {
    /// Draw both faces.
    None,
    /// Discard faces that are clockwise on screen (the default, as in the peer scenes).
    #[default]
    Back,
    /// Discard faces that are counter-clockwise on screen.
    Front,
}

/// One edge function over pixel indices: `e(px, py) = c + a·px + b·py`; the pixel's
/// centre is inside the edge when `e >= 0` (the fill rule is folded into `c`).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Edge {
    /// Step per pixel to the right (`(y_a - y_b) · 2^8`).
    pub a: i64,
    /// Step per pixel downward (`(x_b - x_a) · 2^8`).
    pub b: i64,
    /// Value at the centre of pixel (0, 0), minus one for edges that are not top-left.
    pub c: i64,
}

impl Edge {
    /// Edge value at the centre of pixel `(px, py)`.
    #[inline]
    #[must_use]
    pub fn at(&self, px: i64, py: i64) -> i64 {
        self.c + self.a * px + self.b * py
    }

    /// Edge value at the point displaced from the centre of pixel `(px, py)` by
    /// `(ox, oy)` sub-pixel units. Exact: the fill rule's bias in `c` applies
    /// to every point, so displaced samples keep the top-left rule.
    #[inline]
    #[must_use]
    pub fn at_offset(&self, px: i64, py: i64, ox: i64, oy: i64) -> i64 {
        self.at(px, py) + (self.a >> SUBPIXEL_BITS) * ox + (self.b >> SUBPIXEL_BITS) * oy
    }

    /// Largest value over the pixel centres of the `size`×`size` block at `(px, py)`.
    #[inline]
    #[must_use]
    pub fn block_max(&self, px: i64, py: i64, size: i64) -> i64 {
        self.at(px, py) + (self.a.max(0) + self.b.max(0)) * (size - 1)
    }

    /// Smallest value over the pixel centres of the `size`×`size` block at `(px, py)`.
    #[inline]
    #[must_use]
    pub fn block_min(&self, px: i64, py: i64, size: i64) -> i64 {
        self.at(px, py) + (self.a.min(0) + self.b.min(0)) * (size - 1)
    }
}

/// Inclusive pixel rectangle.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Rect {
    /// First column.
    pub x0: i64,
    /// First row.
    pub y0: i64,
    /// Last column (inclusive).
    pub x1: i64,
    /// Last row (inclusive).
    pub y1: i64,
}

/// A triangle ready for rasterization.
#[derive(Clone, Copy, Debug)]
pub struct Triangle<const N: usize> {
    /// The three edges, oriented so that the inside is `>= 0` for all.
    pub edges: [Edge; 3],
    /// Pixels whose centres may be covered, clipped to the viewport.
    pub bbox: Rect,
    /// `1/w` plane.
    pub oow: Plane,
    /// Window depth `z_w = (z_ndc + 1)/2` plane.
    pub z: Plane,
    /// `a/w` planes, one per attribute.
    pub attrs: [Plane; N],
}

impl<const N: usize> Triangle<N> {
    /// The triangle with every edge pushed outward far enough that each pixel
    /// with a sample inside `self`, displaced from the pixel centre by at most
    /// `margin` sub-pixel units per axis, has its *centre* inside the result.
    ///
    /// For an offset `(ox, oy)`, the edge value moves by `A·ox + B·oy` with
    /// `A = a/2^8`, `B = b/2^8` (the per-sub-pixel steps), so adding
    /// `(|A| + |B|)·margin` to `c` is enough. Budget: `|A|, |B| ≤ 2^30` and
    /// `margin ≤ 2^7`, so the constant grows by at most `2^38`, far inside the
    /// `2^61` edge-value bound of [`crate::fixed`]. The bounding box is not
    /// changed here (see [`Viewport::setup_with_margin`]).
    #[must_use]
    pub fn dilated(&self, margin: i64) -> Self {
        let mut t = *self;
        for e in &mut t.edges {
            let (a, b) = (e.a >> SUBPIXEL_BITS, e.b >> SUBPIXEL_BITS);
            e.c += (a.abs() + b.abs()) * margin;
        }
        t
    }
}

/// Why setup produced no triangle.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Rejected {
    /// Zero area after snapping.
    ZeroArea,
    /// Removed by the cull mode.
    Culled,
    /// Covers no pixel centre of the viewport.
    Empty,
}

/// A vertex after the viewport transform.
#[derive(Clone, Copy, Debug)]
struct Window {
    /// Snapped position in the upright frame, sub-pixel units, pixel centres at
    /// `k·256 + 128`.
    fixed: [i64; 2],
    /// Unsnapped position in the upright frame, pixels.
    pos: DVec2,
    /// Window depth.
    z: f64,
    /// `1/w`.
    oow: f64,
    /// GL window position `(x, y)` (y up), as computed in `f32`.
    gl: [f32; 2],
    /// `1/w` as computed in `f32`.
    rhw: f32,
}

/// The viewport: target size in pixels.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Viewport {
    /// Width in pixels.
    pub width: u32,
    /// Height in pixels.
    pub height: u32,
    /// The arithmetic of the attribute planes.
    pub planes: PlaneArithmetic,
}

impl Viewport {
    fn window<const N: usize>(&self, v: &ClipVertex<N>) -> Window {
        let (hw, hh) = (self.width as f32 * 0.5, self.height as f32 * 0.5);
        let rhw = 1.0 / v.pos.w;
        // GL window coordinates, f32, one fused multiply-add per axis.
        let xw = (v.pos.x * rhw).mul_add(hw, hw);
        let yw = (v.pos.y * rhw).mul_add(hh, hh);
        let zw = (v.pos.z * rhw).mul_add(0.5, 0.5);
        // Snap relative to pixel centres (GL's half-pixel offset), then move the centres
        // to k·256 + 128 and flip y exactly.
        let sx = snap(f64::from(xw - 0.5)) + SUBPIXEL_HALF;
        let sy = i64::from(self.height) * SUBPIXEL_ONE - SUBPIXEL_HALF - snap(f64::from(yw - 0.5));
        debug_assert!(sx.abs() <= MAX_COORD_FIXED && sy.abs() <= MAX_COORD_FIXED + (1 << 23));
        Window {
            fixed: [sx, sy],
            pos: DVec2::new(f64::from(xw), f64::from(self.height) - f64::from(yw)),
            z: f64::from(zw),
            oow: f64::from(rhw),
            gl: [xw, yw],
            rhw,
        }
    }

    /// Sets up one triangle whose vertices are inside the clip volume.
    ///
    /// # Errors
    /// [`Rejected`] when the triangle has zero area, is culled, or covers no pixel
    /// centre of the viewport.
    pub fn setup<const N: usize>(
        &self,
        tri: [&ClipVertex<N>; 3],
        cull: CullMode,
    ) -> Result<Triangle<N>, Rejected> {
        self.setup_with_margin(tri, cull, 0)
    }

    /// [`Self::setup`] for samples displaced from the pixel centres by at most
    /// `margin` sub-pixel units per axis: the bounding box (and the emptiness
    /// test) grows by `margin` on every side, so a triangle that covers only a
    /// displaced sample is kept. `margin = 0` is exactly [`Self::setup`].
    ///
    /// # Errors
    /// As [`Self::setup`].
    pub fn setup_with_margin<const N: usize>(
        &self,
        tri: [&ClipVertex<N>; 3],
        cull: CullMode,
        margin: i64,
    ) -> Result<Triangle<N>, Rejected> {
        let mut w = tri.map(|v| self.window(v));
        let mut attrs = tri.map(|v| v.attrs);
        let [a, b, c] = w.map(|v| v.fixed);
        // Twice the signed area in the y-down frame: > 0 means clockwise on screen.
        let area2 = (b[0] - a[0]) * (c[1] - a[1]) - (b[1] - a[1]) * (c[0] - a[0]);
        if area2 == 0 {
            return Err(Rejected::ZeroArea);
        }
        let clockwise = area2 > 0;
        match (cull, clockwise) {
            (CullMode::Back, true) | (CullMode::Front, false) => return Err(Rejected::Culled),
            _ => {}
        }
        // The GL-style `f32` planes, in the submitted vertex order (see `gl_plane`).
        let gl = match self.planes {
            PlaneArithmetic::Gl => self.gl_planes(&w, &attrs, clockwise),
            PlaneArithmetic::Exact => None,
        };
        if !clockwise {
            // One winding for the core: swap so the inside is on the positive side.
            w.swap(1, 2);
            attrs.swap(1, 2);
        }
        let edges = [
            edge(w[0].fixed, w[1].fixed),
            edge(w[1].fixed, w[2].fixed),
            edge(w[2].fixed, w[0].fixed),
        ];
        let bbox = self.bbox(&w, margin).ok_or(Rejected::Empty)?;

        let pos = w.map(|v| v.pos);
        let snapped = w.map(|v| {
            let one = SUBPIXEL_ONE as f64;
            DVec2::new(v.fixed[0] as f64 / one, v.fixed[1] as f64 / one)
        });
        let plane = |f: [f64; 3]| {
            Plane::through(pos, f)
                .or_else(|| Plane::through(snapped, f))
                .unwrap_or_else(|| Plane::constant(f[0]))
        };
        let mut oow = plane(w.map(|v| v.oow));
        let z = plane(w.map(|v| v.z));
        let mut attrs: [Plane; N] =
            std::array::from_fn(|k| plane([0, 1, 2].map(|i| f64::from(attrs[i][k]) * w[i].oow)));
        if let Some((gl_oow, gl_attrs)) = gl {
            oow = oow.with_gl(gl_oow);
            for (a, g) in attrs.iter_mut().zip(gl_attrs) {
                *a = a.with_gl(g);
            }
        }
        Ok(Triangle {
            edges,
            bbox,
            oow,
            z,
            attrs,
        })
    }

    /// The `f32` planes of `1/w` and of each `a/w` ([`crate::gl_plane`]) for the
    /// vertices `w` with attributes `attrs` in submitted order, or `None` (the `f64`
    /// planes alone are used) when the triangle is too large or a plane is not
    /// finite. A counter-clockwise triangle is set up as `(v1, v0, v2)`.
    fn gl_planes<const N: usize>(
        &self,
        w: &[Window; 3],
        attrs: &[[f32; N]; 3],
        clockwise: bool,
    ) -> Option<(GlPlane, [GlPlane; N])> {
        let order = if clockwise { [0, 1, 2] } else { [1, 0, 2] };
        let setup = GlSetup::new(order.map(|i| w[i].gl), self.height)?;
        let oow = setup.plane(order.map(|i| w[i].rhw))?;
        let mut planes = [oow; N];
        for (k, p) in planes.iter_mut().enumerate() {
            *p = setup.plane(order.map(|i| attrs[i][k] * w[i].rhw))?;
        }
        Some((oow, planes))
    }

    /// Pixels whose centres lie inside the snapped bounding box, clipped to the viewport.
    /// With `margin > 0`, pixels whose centres are within `margin` of the box.
    fn bbox(&self, w: &[Window; 3], margin: i64) -> Option<Rect> {
        let xs = w.map(|v| v.fixed[0]);
        let ys = w.map(|v| v.fixed[1]);
        let (minx, maxx) = (*xs.iter().min()? - margin, *xs.iter().max()? + margin);
        let (miny, maxy) = (*ys.iter().min()? - margin, *ys.iter().max()? + margin);
        // Centre of pixel k is k·256 + 128: first k with centre >= min, last with <= max.
        let first = |m: i64| (m - SUBPIXEL_HALF + SUBPIXEL_ONE - 1).div_euclid(SUBPIXEL_ONE);
        let last = |m: i64| (m - SUBPIXEL_HALF).div_euclid(SUBPIXEL_ONE);
        let r = Rect {
            x0: first(minx).max(0),
            y0: first(miny).max(0),
            x1: last(maxx).min(i64::from(self.width) - 1),
            y1: last(maxy).min(i64::from(self.height) - 1),
        };
        (r.x0 <= r.x1 && r.y0 <= r.y1).then_some(r)
    }
}

/// The edge function of `p → q` for a triangle wound clockwise on screen (y down), with
/// the top-left rule: a pixel centre exactly on the edge is inside only for a top edge
/// (horizontal, interior below) or a left edge (interior to the right).
fn edge(p: [i64; 2], q: [i64; 2]) -> Edge {
    let (dx, dy) = (q[0] - p[0], q[1] - p[1]);
    // e(x, y) = dx·(y - p_y) - dy·(x - p_x), in units of 2^-16 px².
    let a = -dy;
    let b = dx;
    let top = dy == 0 && dx > 0;
    let left = dy < 0;
    let bias = if top || left { 0 } else { -1 };
    // Value at the centre of pixel (0, 0), i.e. the point (128, 128).
    let c = a * (SUBPIXEL_HALF - p[0]) + b * (SUBPIXEL_HALF - p[1]) + bias;
    Edge {
        a: a << SUBPIXEL_BITS,
        b: b << SUBPIXEL_BITS,
        c,
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use glam::Vec4;

    /// A clip-space vertex that lands at window pixel coordinate (x, y) (upright) on a
    /// 64x64 viewport.
    fn at(x: f32, y: f32) -> ClipVertex<0> {
        ClipVertex {
            pos: Vec4::new(x / 32.0 - 1.0, 1.0 - y / 32.0, 0.0, 1.0),
            attrs: [],
        }
    }

    const VP: Viewport = Viewport {
        width: 64,
        height: 64,
        planes: PlaneArithmetic::Gl,
    };

    fn covered(t: &Triangle<0>, px: i64, py: i64) -> bool {
        t.edges.iter().all(|e| e.at(px, py) >= 0)
    }

    #[test]
    fn winding_and_culling() {
        // (0,0) → (8,0) → (0,8) is clockwise on screen (y down): a back face.
        let (a, b, c) = (at(0.0, 0.0), at(8.0, 0.0), at(0.0, 8.0));
        assert_eq!(
            VP.setup([&a, &b, &c], CullMode::Back).unwrap_err(),
            Rejected::Culled
        );
        assert!(VP.setup([&a, &b, &c], CullMode::Front).is_ok());
        assert!(VP.setup([&a, &c, &b], CullMode::Back).is_ok());
        assert_eq!(
            VP.setup([&a, &c, &b], CullMode::Front).unwrap_err(),
            Rejected::Culled
        );
        let both = VP.setup([&a, &b, &c], CullMode::None).unwrap();
        let flipped = VP.setup([&a, &c, &b], CullMode::None).unwrap();
        for py in 0..10 {
            for px in 0..10 {
                assert_eq!(covered(&both, px, py), covered(&flipped, px, py));
            }
        }
    }

    #[test]
    fn zero_area_is_rejected() {
        let (a, b, c) = (at(1.0, 1.0), at(5.0, 5.0), at(9.0, 9.0));
        assert_eq!(
            VP.setup([&a, &b, &c], CullMode::None).unwrap_err(),
            Rejected::ZeroArea
        );
    }

    #[test]
    fn top_left_rule_on_pixel_centres() {
        // Axis-aligned right triangle with edges through pixel centres:
        // (0.5,0.5) → (4.5,0.5) → (0.5,4.5): top edge y = 0.5, left edge x = 0.5,
        // hypotenuse x + y = 5 through centres (4.5,0.5), (0.5,4.5), (2.5,2.5)...
        let (a, b, c) = (at(0.5, 0.5), at(4.5, 0.5), at(0.5, 4.5));
        let t = VP.setup([&a, &b, &c], CullMode::None).unwrap();
        assert!(covered(&t, 0, 0), "top-left corner: on top and left edges");
        assert!(covered(&t, 3, 0), "on the top edge");
        assert!(covered(&t, 0, 3), "on the left edge");
        assert!(
            !covered(&t, 2, 2),
            "on the hypotenuse (a right/bottom edge)"
        );
        assert!(
            !covered(&t, 4, 0),
            "the right end of the top edge lies on the hypotenuse"
        );
        assert!(covered(&t, 1, 2));
        // The mirrored triangle: bottom edge and right edge are excluded.
        let (a, b, c) = (at(4.5, 4.5), at(0.5, 4.5), at(4.5, 0.5));
        let t = VP.setup([&a, &b, &c], CullMode::None).unwrap();
        assert!(!covered(&t, 2, 4), "bottom edge excluded");
        assert!(!covered(&t, 4, 2), "right edge excluded");
        assert!(
            covered(&t, 2, 2),
            "on the hypotenuse, which is a top-left edge here"
        );
        assert!(covered(&t, 3, 3));
    }

    #[test]
    fn vertex_rotation_gives_identical_edges_up_to_order() {
        let (a, b, c) = (at(1.3, 2.7), at(30.1, 5.9), at(7.7, 40.2));
        let t0 = VP.setup([&a, &b, &c], CullMode::None).unwrap();
        let t1 = VP.setup([&b, &c, &a], CullMode::None).unwrap();
        let mut e0 = t0.edges.to_vec();
        let mut e1 = t1.edges.to_vec();
        e0.sort_by_key(|e| (e.a, e.b, e.c));
        e1.sort_by_key(|e| (e.a, e.b, e.c));
        assert_eq!(e0, e1);
        assert_eq!(t0.bbox, t1.bbox);
    }

    #[test]
    fn bbox_is_clipped_to_the_viewport_and_uses_centres() {
        let (a, b, c) = (at(-10.0, 0.6), at(100.0, 0.6), at(10.0, 30.4));
        let t = VP.setup([&a, &b, &c], CullMode::None).unwrap();
        assert_eq!(
            t.bbox,
            Rect {
                x0: 0,
                y0: 1,
                x1: 63,
                y1: 29
            }
        );
        let (a, b, c) = (at(2.6, 2.6), at(3.4, 2.6), at(3.0, 3.4));
        assert_eq!(
            VP.setup([&a, &b, &c], CullMode::None).unwrap_err(),
            Rejected::Empty
        );
    }
}
