//! Vertex transform: object space to OpenGL-style clip space.

use glam::{Mat4, Vec3, Vec4};

/// A vertex in homogeneous clip space with `N` scalar attributes (varyings).
///
/// Clip space is OpenGL's: a point is inside the view volume when
/// `-w <= x, y, z <= w`; NDC is `(x, y, z) / w` in `[-1, 1]³`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ClipVertex<const N: usize> {
    /// Homogeneous clip-space position `P · V · M · p`.
    pub pos: Vec4,
    /// Attributes interpolated perspective-correctly across the triangle.
    pub attrs: [f32; N],
}

impl<const N: usize> ClipVertex<N> {
    /// Linear interpolation in clip space, `a + t · (b - a)`, used by the clipper.
    ///
    /// Attributes interpolate linearly in clip space, which is what keeps them
    /// perspective-correct after the divide.
    #[inline]
    #[must_use]
    pub fn lerp(a: &Self, b: &Self, t: f32) -> Self {
        let mut attrs = a.attrs;
        for (o, (&x, &y)) in attrs.iter_mut().zip(a.attrs.iter().zip(b.attrs.iter())) {
            *o = x + t * (y - x);
        }
        Self {
            pos: a.pos + t * (b.pos - a.pos),
            attrs,
        }
    }

    /// True when every coordinate and attribute is finite.
    #[inline]
    #[must_use]
    pub fn is_finite(&self) -> bool {
        self.pos.is_finite() && self.attrs.iter().all(|a| a.is_finite())
    }
}

/// Transforms object-space positions by `mvp` (column vectors, `mvp · (p, 1)`) and pairs
/// them with their attributes.
///
/// `attrs` yields one attribute array per position; the two sequences must have the
/// same length (extra items of the longer one are ignored).
#[must_use]
pub fn transform<const N: usize>(
    mvp: &Mat4,
    positions: impl IntoIterator<Item = Vec3>,
    attrs: impl IntoIterator<Item = [f32; N]>,
) -> Vec<ClipVertex<N>> {
    positions
        .into_iter()
        .zip(attrs)
        .map(|(p, attrs)| ClipVertex {
            pos: *mvp * p.extend(1.0),
            attrs,
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn transform_applies_column_vector_convention() {
        let m = Mat4::from_translation(Vec3::new(1.0, 2.0, 3.0));
        let v = transform(&m, [Vec3::ZERO, Vec3::X], [[0.5f32], [0.25]]);
        assert_eq!(v.len(), 2);
        assert_eq!(v[0].pos, Vec4::new(1.0, 2.0, 3.0, 1.0));
        assert_eq!(v[1].pos, Vec4::new(2.0, 2.0, 3.0, 1.0));
        assert_eq!(v[1].attrs, [0.25]);
    }

    #[test]
    fn lerp_endpoints_are_exact() {
        let a = ClipVertex {
            pos: Vec4::new(1.0, 2.0, 3.0, 4.0),
            attrs: [5.0, 6.0],
        };
        let b = ClipVertex {
            pos: Vec4::new(-1.0, 0.0, 7.0, 2.0),
            attrs: [1.0, -6.0],
        };
        assert_eq!(ClipVertex::lerp(&a, &b, 0.0), a);
        let m = ClipVertex::lerp(&a, &b, 0.5);
        assert_eq!(m.pos, Vec4::new(0.0, 1.0, 5.0, 3.0));
        assert_eq!(m.attrs, [3.0, 0.0]);
    }
}
