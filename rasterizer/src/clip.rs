//! Clipping in homogeneous clip space.
//!
//! Triangles are clipped against the near and far planes (`-w <= z <= w`), a `w > 0`
//! plane, and the x/y guard band `|x| <= g_x·w`, `|y| <= g_y·w` whose size comes from
//! the fixed-point budget ([`crate::fixed::guard_band_ndc`]). Inside the guard band no
//! x/y clipping happens: the rasterizer's bounding box and edge tests cut triangles to
//! the viewport exactly, so most triangles that leave the screen are never clipped.
//!
//! Crack-free rules:
//! * vertices inside every plane are passed through bit-exactly;
//! * an edge crossing a plane is always interpolated *from its inside endpoint toward
//!   its outside endpoint*, so the edge AB of one triangle and the edge BA of its
//!   neighbour produce the bit-identical new vertex.

use crate::vertex::ClipVertex;

/// Maximum vertices of a clipped polygon: 3, plus one per plane.
pub const MAX_POLY: usize = 3 + PLANES;
const PLANES: usize = 7;

/// Smallest `w` kept by the `w > 0` plane. Every point the near plane keeps for a
/// standard perspective projection has `w >= near`; this plane only matters for
/// unusual projection matrices, where it keeps the perspective divide finite.
const W_MIN: f32 = 1e-20;

/// The clip volume used for one viewport: guard-band extents in NDC.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ClipVolume {
    /// Guard band half-width in NDC (x).
    pub gx: f32,
    /// Guard band half-height in NDC (y).
    pub gy: f32,
}

/// What the clipper did with a triangle.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum ClipOutcome {
    /// Entirely inside: passed through untouched.
    Inside,
    /// Entirely outside one plane: nothing to draw.
    Outside,
    /// Crossed at least one plane: replaced by the returned polygon.
    Clipped,
}

impl ClipVolume {
    /// Signed distances of `v` to the seven planes (inside when `>= 0`).
    #[inline]
    fn distances(&self, p: glam::Vec4) -> [f32; PLANES] {
        [
            p.z + p.w,           // near: z >= -w
            p.w - p.z,           // far: z <= w
            p.w - W_MIN,         // w > 0
            self.gx * p.w + p.x, // guard band left
            self.gx * p.w - p.x, // guard band right
            self.gy * p.w + p.y, // guard band bottom
            self.gy * p.w - p.y, // guard band top
        ]
    }

    /// Bit `k` set when the point is outside plane `k`.
    #[inline]
    #[must_use]
    pub fn outcode(&self, p: glam::Vec4) -> u8 {
        self.distances(p)
            .iter()
            .enumerate()
            .fold(0u8, |m, (k, &d)| if d >= 0.0 { m } else { m | (1 << k) })
    }

    /// Clips triangle `tri` into `out` (a convex polygon of `n` vertices, returned) when
    /// it crosses a plane. For [`ClipOutcome::Inside`] and [`ClipOutcome::Outside`] the
    /// polygon is not written and `n` is 0.
    pub fn clip_triangle<const N: usize>(
        &self,
        tri: [&ClipVertex<N>; 3],
        out: &mut [ClipVertex<N>; MAX_POLY],
    ) -> (ClipOutcome, usize) {
        let codes = tri.map(|v| self.outcode(v.pos));
        if codes[0] | codes[1] | codes[2] == 0 {
            return (ClipOutcome::Inside, 0);
        }
        if codes[0] & codes[1] & codes[2] != 0 {
            return (ClipOutcome::Outside, 0);
        }
        let mut a = [*tri[0]; MAX_POLY];
        let mut b = [*tri[0]; MAX_POLY];
        a[1] = *tri[1];
        a[2] = *tri[2];
        let mut n = 3;
        let any = codes[0] | codes[1] | codes[2];
        let mut src = &mut a;
        let mut dst = &mut b;
        for plane in 0..PLANES {
            if any & (1 << plane) == 0 {
                continue;
            }
            n = self.clip_polygon(plane, &src[..n], dst);
            if n < 3 {
                return (ClipOutcome::Outside, 0);
            }
            std::mem::swap(&mut src, &mut dst);
        }
        out[..n].copy_from_slice(&src[..n]);
        (ClipOutcome::Clipped, n)
    }

    /// One Sutherland–Hodgman pass against `plane`.
    fn clip_polygon<const N: usize>(
        &self,
        plane: usize,
        poly: &[ClipVertex<N>],
        out: &mut [ClipVertex<N>; MAX_POLY],
    ) -> usize {
        let mut n = 0;
        let dist = |v: &ClipVertex<N>| self.distances(v.pos)[plane];
        for (i, cur) in poly.iter().enumerate() {
            let next = &poly[(i + 1) % poly.len()];
            let (dc, dn) = (dist(cur), dist(next));
            let (cin, nin) = (dc >= 0.0, dn >= 0.0);
            if cin {
                out[n] = *cur;
                n += 1;
            }
            if cin != nin {
                // Interpolate from the inside endpoint: identical for AB and BA.
                let (inside, outside, di, do_) = if cin {
                    (cur, next, dc, dn)
                } else {
                    (next, cur, dn, dc)
                };
                let t = di / (di - do_);
                let mut v = ClipVertex::lerp(inside, outside, t);
                // Land exactly on the plane's inside so the vertex never fails it again.
                if self.distances(v.pos)[plane] < 0.0 {
                    v = ClipVertex::lerp(inside, outside, t * (1.0 - f32::EPSILON));
                }
                out[n] = v;
                n += 1;
            }
        }
        n
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use glam::Vec4;

    fn v(x: f32, y: f32, z: f32, w: f32) -> ClipVertex<1> {
        ClipVertex {
            pos: Vec4::new(x, y, z, w),
            attrs: [x],
        }
    }

    const VOL: ClipVolume = ClipVolume {
        gx: 100.0,
        gy: 100.0,
    };

    #[test]
    fn inside_and_outside_are_trivial() {
        let mut out = [v(0.0, 0.0, 0.0, 1.0); MAX_POLY];
        let (a, b, c) = (
            v(0.0, 0.0, 0.0, 1.0),
            v(1.0, 0.0, 0.0, 1.0),
            v(0.0, 1.0, 0.0, 1.0),
        );
        assert_eq!(
            VOL.clip_triangle([&a, &b, &c], &mut out),
            (ClipOutcome::Inside, 0)
        );
        let (a, b, c) = (
            v(0.0, 0.0, -2.0, 1.0),
            v(1.0, 0.0, -3.0, 1.0),
            v(0.0, 1.0, -2.0, 1.0),
        );
        assert_eq!(
            VOL.clip_triangle([&a, &b, &c], &mut out).0,
            ClipOutcome::Outside
        );
    }

    #[test]
    fn near_plane_cut_gives_a_quad_on_the_plane() {
        let mut out = [v(0.0, 0.0, 0.0, 1.0); MAX_POLY];
        // One vertex behind the near plane (z < -w).
        let (a, b, c) = (
            v(0.0, 0.0, -3.0, 1.0),
            v(1.0, 0.0, 0.0, 1.0),
            v(0.0, 1.0, 0.0, 1.0),
        );
        let (o, n) = VOL.clip_triangle([&a, &b, &c], &mut out);
        assert_eq!((o, n), (ClipOutcome::Clipped, 4));
        for p in &out[..n] {
            assert!(p.pos.z + p.pos.w >= 0.0, "{p:?}");
        }
        // The two new vertices lie on z = -w, a third of the way from b (and c) to a.
        let on_plane: Vec<_> = out[..n]
            .iter()
            .filter(|p| (p.pos.z + p.pos.w).abs() < 1e-6)
            .collect();
        assert_eq!(on_plane.len(), 2);
        assert!(on_plane
            .iter()
            .any(|p| (p.attrs[0] - 2.0 / 3.0).abs() < 1e-6));
    }

    #[test]
    fn shared_edge_clips_bit_identically_in_both_directions() {
        let mut o1 = [v(0.0, 0.0, 0.0, 1.0); MAX_POLY];
        let mut o2 = o1;
        let a = v(0.3, -0.7, -5.1, 0.9);
        let b = v(-0.2, 0.4, 0.35, 1.7);
        let c1 = v(0.9, 0.8, 0.1, 1.1);
        let c2 = v(-0.9, -0.3, 0.2, 1.3);
        let (_, n1) = VOL.clip_triangle([&a, &b, &c1], &mut o1);
        let (_, n2) = VOL.clip_triangle([&b, &a, &c2], &mut o2);
        let new1: Vec<_> = o1[..n1]
            .iter()
            .filter(|p| ![a, b, c1].contains(p))
            .collect();
        let new2: Vec<_> = o2[..n2]
            .iter()
            .filter(|p| ![a, b, c2].contains(p))
            .collect();
        // The vertex on edge ab appears in both outputs, bit for bit.
        assert!(
            new1.iter().any(|p| new2.contains(p)),
            "{new1:?} vs {new2:?}"
        );
        // Inside vertices pass through unchanged.
        assert!(o1[..n1].contains(&b) && o1[..n1].contains(&c1));
    }

    #[test]
    fn guard_band_clips_far_off_screen_vertices() {
        let mut out = [v(0.0, 0.0, 0.0, 1.0); MAX_POLY];
        let (a, b, c) = (
            v(0.0, 0.0, 0.0, 1.0),
            v(1e6, 0.0, 0.0, 1.0),
            v(0.0, 1.0, 0.0, 1.0),
        );
        let (o, n) = VOL.clip_triangle([&a, &b, &c], &mut out);
        assert_eq!(o, ClipOutcome::Clipped);
        for p in &out[..n] {
            assert!(p.pos.x <= 100.0 * p.pos.w, "{p:?}");
        }
    }

    #[test]
    fn all_behind_the_camera_is_outside() {
        let mut out = [v(0.0, 0.0, 0.0, 1.0); MAX_POLY];
        let (a, b, c) = (
            v(0.0, 0.0, 0.5, -1.0),
            v(1.0, 0.0, 0.5, -1.0),
            v(0.0, 1.0, 0.5, -2.0),
        );
        assert_eq!(
            VOL.clip_triangle([&a, &b, &c], &mut out).0,
            ClipOutcome::Outside
        );
    }
}
