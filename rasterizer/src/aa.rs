//! Anti-aliasing, per frame: pick supersampling or MSAA, render the samples,
//! resolve them. One decision per frame; each path is its own monomorphised
//! pipeline.
//!
//! * **SSAA K** renders the K×K sample grid as the target (`K·W × K·H`
//!   cells), so 2x2 quads — and the texture unit's derivatives — are on the
//!   sample grid (the LOD drops by `log2 K`), and every sample is a texture
//!   lookup (K² per pixel, counted like any other). With the regular grid
//!   (jitter 0) this is the ordinary rasterizer at K times the size; other
//!   patterns go through [`crate::multisample`] and shade at the displaced
//!   sample. The resolve is separable ([`crate::resolve::resolve_grid`]) and runs
//!   fused with the rendering, band by band, while the samples are in cache
//!   (`fused.rs`; byte for byte the images of render-then-resolve).
//! * **MSAA N** keeps the pixel grid: coverage and depth at N standard sample
//!   positions per pixel, shading once per quad at the pixel centres; the
//!   shaded colour goes to the pixel's covered samples
//!   ([`crate::resolve::resolve_pixels`]).
//!
//! # Budget
//!
//! The 24.8 fixed-point budget of [`crate::fixed`] applies to the grid the
//! rasterizer walks, which for SSAA is the sample grid: its sides must stay
//! within `MAX_TARGET_SIZE = 2^14` cells, so the output side is limited to
//! `2^14 / K` pixels (2048 at K = 8), and the guard band is the sample grid's
//! (`guard_band_ndc(K·W)`), i.e. `2^21` sample units = `2^21 / K` pixels. The
//! sub-pixel precision stays 8 bits *of a sample*, i.e. `8 + log2 K` bits of a
//! pixel. Displaced samples add at most `|A|·128 + |B|·128 ≤ 2^38` to an edge
//! value, far inside its `2^61` bound. MSAA does not change the grid.

use std::sync::atomic::AtomicUsize;
use std::time::{Duration, Instant};

use texunit::kernel::{Kernel1d, KernelError};

use crate::bin::TILE_SIZE;
use crate::fixed::MAX_TARGET_SIZE;
use crate::frame::{
    check_size, render_with_progress, with_grid_tiles, Draw, Frame, FrameError, RenderSettings,
};
use crate::fused;
use crate::multisample::{render_samples, with_sample_tiles, ShadeAt};
use crate::positions::{GridOffsets, MsaaOffsets, PatternError, SamplePattern, MSAA_COUNTS};
#[cfg(doc)]
use crate::resolve::resolve_grid;
use crate::resolve::{resolve_pixels, Encoding, GridPlan, GridTaps, ResolveError};
use crate::sample_buffer::SampleBuffer;
use crate::shader::QuadShader;
use crate::target::Target;

/// Which anti-aliasing a frame uses.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum AaMode {
    /// None: one sample per pixel at its centre (the ordinary frame).
    #[default]
    Off,
    /// Supersampling with K×K samples per pixel (K in 1..=8).
    Ssaa {
        /// K.
        k: u32,
    },
    /// Multisampling with N = 2, 4 or 8 samples per pixel.
    Msaa {
        /// N.
        n: u32,
    },
}

/// Anti-aliasing settings of a frame.
///
/// `Eq` holds because [`AaSettings::validate`] rejects NaN parameters; an
/// unvalidated NaN setting only compares unequal to itself.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct AaSettings {
    /// SSAA, MSAA or none.
    pub mode: AaMode,
    /// Sample positions for SSAA (MSAA always uses the standard positions).
    pub pattern: SamplePattern,
    /// Seed of the jitter / scrambling hash.
    pub seed: u64,
    /// The resolve's reconstruction kernel.
    pub kernel: Kernel1d,
    /// How the target encodes colour (the resolve filters in linear light).
    pub encoding: Encoding,
}

impl Eq for AaSettings {}

impl Default for AaSettings {
    fn default() -> Self {
        Self {
            mode: AaMode::Off,
            pattern: SamplePattern::Grid { jitter: 0.0 },
            seed: 0,
            kernel: Kernel1d::Box { radius: 0.5 },
            encoding: Encoding::Linear,
        }
    }
}

/// Invalid anti-aliasing settings or input.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum AaError {
    /// Bad sample-position settings.
    #[error(transparent)]
    Pattern(#[from] PatternError),
    /// Bad resolve kernel.
    #[error(transparent)]
    Kernel(#[from] KernelError),
    /// MSAA count without standard positions.
    #[error("MSAA sample count {0} must be one of 2, 4, 8")]
    MsaaCount(u32),
    /// The supersampled grid exceeds the rasterizer's fixed-point budget.
    #[error(
        "SSAA {k}: the {width}x{height} sample grid exceeds {MAX_TARGET_SIZE} per side \
         (at most {} pixels per side at this factor)",
        MAX_TARGET_SIZE / k
    )]
    GridTooLarge {
        /// K.
        k: u32,
        /// Sample-grid width.
        width: u64,
        /// Sample-grid height.
        height: u64,
    },
    /// The frame's input is invalid.
    #[error(transparent)]
    Frame(#[from] FrameError),
    /// The resolve failed.
    #[error(transparent)]
    Resolve(#[from] ResolveError),
}

impl AaSettings {
    /// Checks every parameter (K, N, jitter, pattern, kernel).
    ///
    /// # Errors
    /// The first invalid parameter, as an [`AaError`].
    pub fn validate(&self) -> Result<(), AaError> {
        self.kernel.validate()?;
        match self.mode {
            AaMode::Off => {}
            AaMode::Ssaa { k } => {
                GridOffsets::new(k, self.pattern, self.seed)?;
            }
            AaMode::Msaa { n } => {
                if !MSAA_COUNTS.contains(&n) {
                    return Err(AaError::MsaaCount(n));
                }
            }
        }
        Ok(())
    }

    /// Samples per output pixel (1 when off).
    #[must_use]
    pub fn samples_per_pixel(&self) -> u32 {
        match self.mode {
            AaMode::Off => 1,
            AaMode::Ssaa { k } => k * k,
            AaMode::Msaa { n } => n,
        }
    }

    /// Number of tiles the frame renders (for progress displays).
    #[must_use]
    pub fn tiles(&self, width: u32, height: u32) -> usize {
        let k = match self.mode {
            AaMode::Ssaa { k } => k,
            _ => 1,
        };
        let t = |s: u32| (u64::from(s) * u64::from(k)).div_ceil(u64::from(TILE_SIZE)) as usize;
        t(width) * t(height)
    }
}

/// A resolved frame.
#[derive(Debug)]
pub struct AaFrame<L> {
    /// The resolved image and the frame's counters (which count samples when
    /// anti-aliasing is on).
    pub frame: Frame<L>,
    /// Time spent rendering the samples. SSAA (fused, see [`AaFrame::fused`]): the
    /// serial set-up's wall time plus the time inside tile tasks summed over threads;
    /// otherwise the wall time of the rendering.
    pub render_time: Duration,
    /// Time spent in the resolve (zero when off). SSAA (fused): the time inside
    /// resolve tasks summed over threads; otherwise the resolve's wall time.
    pub resolve_time: Duration,
    /// Wall time of the whole frame (set-up, samples and resolve).
    pub wall_time: Duration,
    /// Whether samples and resolve ran fused (`fused.rs`: SSAA with one sample
    /// per cell, every pattern); then `render_time + resolve_time` is the frame's
    /// busy time over all threads and the resolve's share of it is
    /// `resolve_time / (render_time + resolve_time)`.
    pub fused: bool,
}

/// Renders `draws` with the anti-aliasing of `aa` and resolves the samples.
///
/// SSAA renders the sample grid band by band and resolves each band's output rows
/// while its samples are in cache (`fused.rs`); the image is byte for byte the
/// one [`render_ssaa_samples`] + [`resolve_grid`] give (tested).
///
/// # Errors
/// [`AaError`] for invalid settings, a sample grid over the budget, or a
/// frame error.
pub fn render_aa<S: QuadShader<N>, const N: usize>(
    settings: &RenderSettings,
    aa: &AaSettings,
    progress: Option<&AtomicUsize>,
    draws: &[Draw<'_, S, N>],
) -> Result<AaFrame<S::Local>, AaError> {
    render_aa_with(settings, aa, progress, draws, true)
}

/// [`render_aa`] without the resolve work, for timing what the resolve adds: the
/// same pipeline (for SSAA the same bands and ring) with every resolve task left
/// out. For SSAA the image is blank (zeros; without AA the frame is rendered as usual);
/// the counters are those of [`render_aa`].
///
/// # Errors
/// As [`render_aa`].
pub fn render_aa_without_resolve<S: QuadShader<N>, const N: usize>(
    settings: &RenderSettings,
    aa: &AaSettings,
    progress: Option<&AtomicUsize>,
    draws: &[Draw<'_, S, N>],
) -> Result<AaFrame<S::Local>, AaError> {
    render_aa_with(settings, aa, progress, draws, false)
}

fn render_aa_with<S: QuadShader<N>, const N: usize>(
    settings: &RenderSettings,
    aa: &AaSettings,
    progress: Option<&AtomicUsize>,
    draws: &[Draw<'_, S, N>],
    resolve: bool,
) -> Result<AaFrame<S::Local>, AaError> {
    aa.validate()?;
    check_size(settings.width, settings.height)?;
    let start = Instant::now();
    let blank = || Target::new(settings.width, settings.height, [0; 4]);
    match aa.mode {
        AaMode::Off => {
            let frame = render_with_progress(settings, progress, draws)?;
            let t = start.elapsed();
            Ok(AaFrame {
                frame,
                render_time: t,
                resolve_time: Duration::ZERO,
                wall_time: t,
                fused: false,
            })
        }
        AaMode::Ssaa { k } => {
            let (gw, gh) = (
                u64::from(settings.width) * u64::from(k),
                u64::from(settings.height) * u64::from(k),
            );
            if gw > u64::from(MAX_TARGET_SIZE) || gh > u64::from(MAX_TARGET_SIZE) {
                return Err(AaError::GridTooLarge {
                    k,
                    width: gw,
                    height: gh,
                });
            }
            let grid = RenderSettings {
                width: gw as u32,
                height: gh as u32,
                ..*settings
            };
            let offsets = GridOffsets::new(k, aa.pattern, aa.seed)?;
            let taps = GridTaps::new(&aa.kernel, k, settings.width, settings.height)?;
            let plan = GridPlan::new(&taps, k, aa.encoding);
            let (gw, gh) = (gw as usize, gh as usize);
            // The serial set-up (clip, set-up, binning) ends where the bands start.
            let mut setup = Duration::ZERO;
            let (stats, f) = if offsets.is_regular() {
                with_grid_tiles(&grid, draws, |t| {
                    setup = start.elapsed();
                    fused::run(t, gw, gh, &plan, progress, resolve)
                })?
            } else {
                with_sample_tiles(&grid, &offsets, draws, |t| {
                    setup = start.elapsed();
                    fused::run(t, gw, gh, &plan, progress, resolve)
                })?
            };
            let mut all = stats;
            all.add_tile(&f.stats);
            let image = if resolve {
                Target::from_pixels(settings.width, settings.height, f.pixels)
            } else {
                blank()
            };
            Ok(AaFrame {
                frame: Frame {
                    image,
                    stats: all,
                    shader: f.local,
                },
                render_time: setup + f.render_busy,
                resolve_time: f.resolve_busy,
                wall_time: start.elapsed(),
                fused: true,
            })
        }
        AaMode::Msaa { n } => {
            let offsets = MsaaOffsets::standard(n).ok_or(AaError::MsaaCount(n))?;
            let f = render_samples(settings, &offsets, ShadeAt::Centre, progress, draws)?;
            let render_time = start.elapsed();
            let t = Instant::now();
            let image = if resolve {
                resolve_pixels(&f.samples, offsets.as_slice(), &aa.kernel, aa.encoding)?
            } else {
                blank()
            };
            Ok(AaFrame {
                frame: Frame {
                    image,
                    stats: f.stats,
                    shader: f.shader,
                },
                render_time,
                resolve_time: t.elapsed(),
                wall_time: start.elapsed(),
                fused: false,
            })
        }
    }
}

/// Renders the raw sample buffer of an SSAA frame without resolving it (for
/// tests and for timing the resolve on its own).
///
/// # Errors
/// As [`render_aa`].
pub fn render_ssaa_samples<S: QuadShader<N>, const N: usize>(
    settings: &RenderSettings,
    k: u32,
    pattern: SamplePattern,
    seed: u64,
    force_displaced_path: bool,
    draws: &[Draw<'_, S, N>],
) -> Result<(SampleBuffer, crate::FrameStats), AaError> {
    let offsets = GridOffsets::new(k, pattern, seed)?;
    let grid = RenderSettings {
        width: settings.width.saturating_mul(k),
        height: settings.height.saturating_mul(k),
        ..*settings
    };
    if offsets.is_regular() && !force_displaced_path {
        let f = render_with_progress(&grid, None, draws)?;
        let buf = SampleBuffer::from_vec(grid.width, grid.height, 1, f.image.into_pixels()).ok_or(
            FrameError::BadSize {
                width: grid.width,
                height: grid.height,
                max: MAX_TARGET_SIZE,
            },
        )?;
        Ok((buf, f.stats))
    } else {
        let f = render_samples(&grid, &offsets, ShadeAt::Sample, None, draws)?;
        Ok((f.samples, f.stats))
    }
}
