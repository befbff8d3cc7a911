//! Camera rays for the reference renderer: the scene's own view and projection,
//! inverted in `f64`.
//!
//! Image point `(x, y)` (continuous, y down, pixel `(c, r)` centred at
//! `(c + 0.5, r + 0.5)`) has `x_ndc = 2x/W − 1` and `y_ndc = 1 − 2y/H`, the
//! inverse of the rasterizer's `x_img = (x_ndc + 1)·W/2`, `y_img = (1 − y_ndc)·H/2`.
//! The ray runs from the near-plane point (`z_ndc = −1`, parameter 0) to the
//! far-plane point (`z_ndc = 1`, parameter 1), so the parameter range `[0, 1]`
//! is exactly what the rasterizer's near and far clipping keeps.

use glam::{DMat4, DVec3, DVec4};
use scenes::Camera;

/// A ray `origin + t·dir`, `t ∈ [0, 1]` between the near and far planes.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Ray {
    /// Point on the near plane.
    pub origin: DVec3,
    /// Near point to far point.
    pub dir: DVec3,
}

/// Turns image points into world-space rays.
#[derive(Clone, Copy, Debug)]
pub struct RayGen {
    inv: DMat4,
    sx: f64,
    sy: f64,
    ok: bool,
}

impl RayGen {
    /// Rays of `camera` for a `width x height` image.
    #[must_use]
    pub fn new(camera: &Camera, width: u32, height: u32) -> Self {
        let vp = camera.view_proj();
        let inv = vp.inverse();
        let ok = vp.determinant().is_finite()
            && vp.determinant() != 0.0
            && inv.to_cols_array().iter().all(|v| v.is_finite());
        Self {
            inv,
            sx: 2.0 / f64::from(width.max(1)),
            sy: 2.0 / f64::from(height.max(1)),
            ok,
        }
    }

    fn unproject(&self, x: f64, y: f64, z: f64) -> Option<DVec3> {
        let p = self.inv * DVec4::new(x, y, z, 1.0);
        if p.w.abs() < 1e-300 || !p.is_finite() {
            return None;
        }
        Some(p.truncate() / p.w)
    }

    /// The ray through image point `(x, y)`; `None` for a singular camera.
    #[must_use]
    pub fn ray(&self, x: f64, y: f64) -> Option<Ray> {
        if !self.ok {
            return None;
        }
        let xn = x * self.sx - 1.0;
        let yn = 1.0 - y * self.sy;
        let a = self.unproject(xn, yn, -1.0)?;
        let b = self.unproject(xn, yn, 1.0)?;
        let dir = b - a;
        dir.is_finite().then_some(Ray { origin: a, dir })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn rays_project_back_to_their_pixel() {
        let s = scenes::builtin("plane", 1920, 1080).unwrap();
        let g = RayGen::new(&s.camera, 1920, 1080);
        let vp = s.camera.view_proj();
        for (x, y) in [
            (0.5, 0.5),
            (960.0, 586.53),
            (1919.5, 1079.5),
            (100.25, 700.75),
        ] {
            let r = g.ray(x, y).unwrap();
            for t in [0.0, 0.3, 1.0] {
                let p = vp * (r.origin + r.dir * t).extend(1.0);
                let (xi, yi) = ((p.x / p.w + 1.0) * 960.0, (1.0 - p.y / p.w) * 540.0);
                assert!((xi - x).abs() < 1e-6 && (yi - y).abs() < 1e-6, "{xi} {yi}");
            }
        }
        // Landmark of the peer README: ground point (0, 0, -10) at (960, 586.53).
        let r = g.ray(960.0, 586.53).unwrap();
        let t = -r.origin.y / r.dir.y;
        let p = r.origin + r.dir * t;
        assert!((p.z + 10.0).abs() < 0.01, "{p}");
    }
}
