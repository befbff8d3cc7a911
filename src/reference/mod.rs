//! `texrast reference`: the ground-truth image of a scene, independent of the
//! rasterizer and the texture unit's filters.
//!
//! Rays through the pixel area ([`camera`]) meet the scene's triangles
//! ([`bvh`]); the texture is its continuous signal ([`signal`]); each pixel is
//! integrated by adaptive stratified supersampling ([`integrate`]) under the
//! chosen pixel filter ([`filter`]); two independent estimates give the
//! convergence figures ([`convergence`]). Rows of support pixels run in
//! parallel (rayon); every pixel's value is a fixed function of the scene, so
//! the image is identical for any thread count.

pub mod bvh;
pub mod camera;
pub mod convergence;
pub mod filter;
pub mod integrate;
pub mod signal;

use std::time::{Duration, Instant};

use glam::DVec4;
use rasterizer::CullMode;
use rayon::prelude::*;
use scenes::Scene;
use texunit::format::{linear_to_srgb, srgb_to_linear};

pub use convergence::Convergence;
pub use filter::PixelFilter;
use integrate::{Contribution, Integrator, Scratch};
use signal::Signal;

/// Most pixels a reference may have (about 130 bytes each while rendering).
pub const MAX_PIXELS: u64 = 1 << 26;

/// Default minimum strata per pixel and estimate (8 x 8).
pub const DEFAULT_SPP: u32 = 64;

/// How to render the reference.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ReferenceOptions {
    /// Pixel filter.
    pub filter: PixelFilter,
    /// Minimum strata per pixel and estimate (rounded up to a square); the
    /// integrator adds more where the footprint spans many texture cells.
    pub spp: u32,
    /// Face culling, as in the renderer.
    pub cull: CullMode,
}

impl Default for ReferenceOptions {
    fn default() -> Self {
        Self {
            filter: PixelFilter::Box,
            spp: DEFAULT_SPP,
            cull: CullMode::Back,
        }
    }
}

/// Why a reference cannot be rendered.
#[derive(Debug, thiserror::Error)]
pub enum ReferenceError {
    /// The scene is not drawable (size, indices, materials).
    #[error(transparent)]
    Scene(#[from] scenes::SceneError),
    /// The image has more pixels than the reference keeps in memory.
    #[error("{width}x{height} is too large for the reference (at most {max} pixels)")]
    TooLarge {
        /// Width.
        width: u32,
        /// Height.
        height: u32,
        /// Pixel limit.
        max: u64,
    },
    /// `spp` is zero or above the per-pixel limit.
    #[error("--spp must be between 1 and {max}, got {got}")]
    Spp {
        /// Given.
        got: u32,
        /// Limit.
        max: u32,
    },
}

/// A reference image: the mean of two estimates, and the estimates.
#[derive(Clone, Debug)]
pub struct Reference {
    /// Width.
    pub width: u32,
    /// Height.
    pub height: u32,
    /// RGBA per pixel, row-major, row 0 at the top: the mean of the two estimates.
    /// Linear, or sRGB-encoded RGB when the scene renders to an sRGB target (some
    /// material has an sRGB texture): the values the renderer's image should hold.
    pub pixels: Vec<[f32; 4]>,
    /// The two independent estimates.
    pub halves: [Vec<[f32; 4]>; 2],
    /// How far the two estimates are apart.
    pub convergence: Convergence,
    /// Strata integrated exactly / point-sampled, over both estimates.
    pub strata_exact: u64,
    /// Strata point-sampled.
    pub strata_sampled: u64,
    /// Wall time.
    pub time: Duration,
}

impl Reference {
    /// The mean image as RGBA8 (clamped, rounded to nearest).
    #[must_use]
    pub fn to_rgba8(&self) -> Vec<u8> {
        self.pixels.iter().flat_map(|p| p.map(to_u8)).collect()
    }
}

/// `[0, 1]` → byte, rounded to nearest (NaN → 0).
#[must_use]
#[allow(clippy::cast_possible_truncation, clippy::cast_sign_loss)]
pub fn to_u8(v: f32) -> u8 {
    if v.is_nan() {
        0
    } else {
        (v.clamp(0.0, 1.0) * 255.0).round() as u8
    }
}

/// Builds the integrator for a scene.
///
/// # Errors
/// [`ReferenceError`] for an invalid scene or `spp`.
pub fn integrator(scene: &Scene, opts: &ReferenceOptions) -> Result<Integrator, ReferenceError> {
    scene.validate()?;
    if u64::from(scene.width) * u64::from(scene.height) > MAX_PIXELS {
        return Err(ReferenceError::TooLarge {
            width: scene.width,
            height: scene.height,
            max: MAX_PIXELS,
        });
    }
    let max = integrate::N_MAX * integrate::N_MAX;
    if opts.spp == 0 || opts.spp > max {
        return Err(ReferenceError::Spp { got: opts.spp, max });
    }
    #[allow(clippy::cast_possible_truncation, clippy::cast_sign_loss)]
    let n_min = (f64::from(opts.spp).sqrt().ceil() as u32).clamp(1, integrate::N_MAX);
    // The renderer's rule: a scene with an sRGB texture renders to an sRGB target, whose
    // clear colour bytes are sRGB-encoded too; integrate in linear light.
    let srgb = scene.srgb_target();
    let mut c = scene.clear_rgba8.map(|b| f64::from(b) / 255.0);
    if srgb {
        for v in &mut c[..3] {
            *v = srgb_to_linear(*v);
        }
    }
    Ok(Integrator {
        rays: camera::RayGen::new(&scene.camera, scene.width, scene.height),
        bvh: bvh::Bvh::new(scene, opts.cull),
        signals: scene
            .materials
            .iter()
            .map(|m| Signal::of_material(m.texture.clone(), m.wrap, m.procedural.as_ref()))
            .collect(),
        background: DVec4::from_array(c),
        srgb,
        filter: opts.filter,
        n_min,
    })
}

/// Renders the reference of `scene` on the current rayon pool; `progress` is
/// called after each row of support pixels with (rows done, rows total).
///
/// # Errors
/// [`ReferenceError`] for an invalid scene or `spp`.
pub fn render_reference(
    scene: &Scene,
    opts: &ReferenceOptions,
    progress: &(dyn Fn(u64, u64) + Sync),
) -> Result<Reference, ReferenceError> {
    let start = Instant::now();
    let it = integrator(scene, opts)?;
    let (w, h) = (i64::from(scene.width), i64::from(scene.height));
    let reach = opts.filter.reach();
    // Support pixels: the image plus `reach` pixels around it.
    let (qw, qh) = (w + 2 * reach, h + 2 * reach);
    let npx = (scene.width as usize) * (scene.height as usize);
    let mut sums = vec![[DVec4::ZERO; 2]; npx];
    let mut weights = vec![[0.0f64; 2]; npx];
    let (mut exact, mut sampled) = (0u64, 0u64);
    for (done, qy) in (-reach..h + reach).enumerate() {
        let row: Vec<Contribution> = (0..qw)
            .into_par_iter()
            .map_init(Scratch::default, |s, i| it.contribution(i - reach, qy, s))
            .collect();
        // Scatter into the pixels this row touches, in a fixed order.
        for (i, c) in row.iter().enumerate() {
            let qx = i as i64 - reach;
            exact += u64::from(c.exact);
            sampled += u64::from(c.sampled);
            for dy in -reach..=reach {
                for dx in -reach..=reach {
                    let (px, py) = (qx + dx, qy + dy);
                    if px < 0 || py < 0 || px >= w || py >= h {
                        continue;
                    }
                    let k = ((dy + 1) * 3 + dx + 1) as usize;
                    let p = (py * w + px) as usize;
                    for e in 0..2 {
                        sums[p][e] += c.sum[e][k];
                        weights[p][e] += c.weight[e][k];
                    }
                }
            }
        }
        progress(done as u64 + 1, qh as u64);
    }
    let est = |e: usize| -> Vec<[f32; 4]> {
        sums.iter()
            .zip(&weights)
            .map(|(s, w)| {
                let mut v = if w[e] > 0.0 {
                    s[e] / w[e]
                } else {
                    it.background
                };
                if it.srgb {
                    // Filtered in linear light, stored as displayed (alpha stays linear).
                    for c in 0..3 {
                        v[c] = linear_to_srgb(v[c].clamp(0.0, 1.0));
                    }
                }
                v.as_vec4().to_array()
            })
            .collect()
    };
    let halves = [est(0), est(1)];
    let pixels = halves[0]
        .iter()
        .zip(&halves[1])
        .map(|(a, b)| std::array::from_fn(|c| 0.5 * (a[c] + b[c])))
        .collect();
    let convergence = Convergence::of(&halves[0], &halves[1]);
    Ok(Reference {
        width: scene.width,
        height: scene.height,
        pixels,
        halves,
        convergence,
        strata_exact: exact,
        strata_sampled: sampled,
        time: start.elapsed(),
    })
}
