//! Level-of-detail from 2x2 quad derivatives (Vulkan "Scale Factor and
//! Level-of-Detail Operation", isotropic, coarse derivatives).
//!
//! At this stage only the sign of `lambda` is used: it selects the
//! magnification (`lambda <= 0`) or minification (`lambda > 0`) filter.

use crate::quad::{QuadCoords, LANE_BL, LANE_TL, LANE_TR};
use crate::texture::Texture;

/// Coarse texel-space derivatives of a quad: `du/dx = u_TR - u_TL`,
/// `du/dy = u_BL - u_TL` (same for `v`), in texels per pixel.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct QuadDerivatives {
    /// `du/dx` in texels per pixel.
    pub du_dx: f32,
    /// `dv/dx` in texels per pixel.
    pub dv_dx: f32,
    /// `du/dy` in texels per pixel.
    pub du_dy: f32,
    /// `dv/dy` in texels per pixel.
    pub dv_dy: f32,
}

impl QuadDerivatives {
    /// Coarse derivatives of `q` on an axis-scaled texture of `width x height` texels.
    #[inline]
    #[must_use]
    pub fn coarse(q: &QuadCoords, width: f32, height: f32) -> Self {
        Self {
            du_dx: (q.s[LANE_TR] - q.s[LANE_TL]) * width,
            dv_dx: (q.t[LANE_TR] - q.t[LANE_TL]) * height,
            du_dy: (q.s[LANE_BL] - q.s[LANE_TL]) * width,
            dv_dy: (q.t[LANE_BL] - q.t[LANE_TL]) * height,
        }
    }

    /// Coarse derivatives of `q` on `tex` (level 0).
    #[inline]
    #[must_use]
    pub fn for_texture(q: &QuadCoords, tex: &Texture) -> Self {
        Self::coarse(q, tex.axis_s().size_f32(), tex.axis_t().size_f32())
    }

    /// Scale factor `rho = max(sqrt(du/dx^2 + dv/dx^2), sqrt(du/dy^2 + dv/dy^2))`.
    ///
    /// A NaN derivative in one direction is ignored; NaN in both gives NaN.
    #[inline]
    #[must_use]
    pub fn rho(&self) -> f32 {
        let x = self.du_dx * self.du_dx + self.dv_dx * self.dv_dx;
        let y = self.du_dy * self.du_dy + self.dv_dy * self.dv_dy;
        // sqrt is monotonic, so max(sqrt(x), sqrt(y)) == sqrt(max(x, y)).
        x.max(y).sqrt()
    }

    /// `lambda = log2(rho)`; `-inf` for a constant quad.
    #[inline]
    #[must_use]
    pub fn lambda(&self) -> f32 {
        self.rho().log2()
    }

    /// Whether the quad is minified (`lambda > 0`, i.e. `rho > 1`).
    ///
    /// Computed without the logarithm. NaN `rho` counts as magnified.
    #[inline]
    #[must_use]
    pub fn is_minified(&self) -> bool {
        self.rho() > 1.0
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A quad whose texel-space footprint is `ddx` per pixel in x and `ddy` in y,
    /// on a `w x h` texture.
    fn quad(w: f32, h: f32, ddx: (f32, f32), ddy: (f32, f32)) -> QuadCoords {
        let (s0, t0) = (0.25, 0.5);
        QuadCoords {
            s: [s0, s0 + ddx.0 / w, s0 + ddy.0 / w, s0 + (ddx.0 + ddy.0) / w],
            t: [t0, t0 + ddx.1 / h, t0 + ddy.1 / h, t0 + (ddx.1 + ddy.1) / h],
        }
    }

    #[test]
    fn coarse_uses_tl_tr_bl() {
        let q = QuadCoords {
            s: [0.0, 0.25, 0.5, 100.0],
            t: [0.0, 0.125, 0.75, -100.0],
        };
        let d = QuadDerivatives::coarse(&q, 16.0, 8.0);
        assert_eq!(
            d,
            QuadDerivatives {
                du_dx: 4.0,
                dv_dx: 1.0,
                du_dy: 8.0,
                dv_dy: 6.0
            }
        );
        // rho = max(sqrt(17), sqrt(100)) = 10.
        assert_eq!(d.rho(), 10.0);
        assert_eq!(d.lambda(), 10.0f32.log2());
        assert!(d.is_minified());
    }

    #[test]
    fn lambda_closed_forms() {
        let w = 64.0;
        let h = 32.0;
        for (ddx, ddy, lambda) in [
            ((2.0, 0.0), (0.0, 2.0), 1.0),
            ((0.5, 0.0), (0.0, 0.5), -1.0),
            ((0.0, 0.0), (0.0, 4.0), 2.0),
            ((0.0, 8.0), (0.0, 0.0), 3.0),
            ((1.0, 0.0), (0.0, 1.0), 0.0),
            ((0.25, 0.0), (0.0, 0.125), -2.0),
        ] {
            let d = QuadDerivatives::coarse(&quad(w, h, ddx, ddy), w, h);
            assert_eq!(d.lambda(), lambda, "ddx {ddx:?} ddy {ddy:?}");
            assert_eq!(d.is_minified(), lambda > 0.0);
        }
        // 3-4-5 triangle: rho = 5.
        let d = QuadDerivatives {
            du_dx: 3.0,
            dv_dx: -4.0,
            du_dy: 0.0,
            dv_dy: 1.0,
        };
        assert_eq!(d.rho(), 5.0);
    }

    #[test]
    fn exactly_one_texel_per_pixel_is_magnification() {
        let d = QuadDerivatives {
            du_dx: 1.0,
            dv_dx: 0.0,
            du_dy: 0.0,
            dv_dy: -1.0,
        };
        assert_eq!(d.lambda(), 0.0);
        assert!(!d.is_minified());
        // Components below 1 but length above 1 is minification.
        let d = QuadDerivatives {
            du_dx: 0.8,
            dv_dx: 0.8,
            du_dy: 0.0,
            dv_dy: 0.0,
        };
        assert!(d.lambda() > 0.0);
        assert!(d.is_minified());
    }

    #[test]
    fn constant_quad_is_magnified() {
        let q = QuadCoords::splat(0.3, 0.7);
        let d = QuadDerivatives::coarse(&q, 256.0, 256.0);
        assert_eq!(d.rho(), 0.0);
        assert_eq!(d.lambda(), f32::NEG_INFINITY);
        assert!(!d.is_minified());
    }

    #[test]
    fn nan_derivatives_do_not_panic() {
        let d = QuadDerivatives {
            du_dx: f32::NAN,
            dv_dx: 0.0,
            du_dy: 2.0,
            dv_dy: 0.0,
        };
        assert_eq!(d.rho(), 2.0);
        let d = QuadDerivatives {
            du_dx: f32::NAN,
            dv_dx: 0.0,
            du_dy: f32::NAN,
            dv_dy: 0.0,
        };
        assert!(d.rho().is_nan());
        assert!(!d.is_minified());
    }
}
