//! Mip pyramids: level sizes and the downsampling filters that build level `n + 1`
//! from level `n`.
//!
//! Level sizes halve with floor, down to 1x1: `size(n) = max(1, size(0) >> n)`, so a
//! `w x h` texture has `floor(log2(max(w, h))) + 1` levels. Levels are built lazily by
//! [`Texture::level`](crate::Texture::level), once, the first time a lookup needs them.

mod box_filter;
mod resample;

use core::num::NonZeroU32;

use crate::kernel::{Kernel1d, KernelError};
use crate::level::Level;

pub use box_filter::{box_downsample, mesa_average};
pub use resample::resample_downsample;

/// How level `n + 1` is computed from level `n`.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub enum MipFilter {
    /// The 2x2 box. For 8-bit data and even sizes bit-exactly Mesa's
    /// `glGenerateMipmap`: `h(h(a, b), h(c, d))` with `h(p, q) = (p + q + 1) >> 1`;
    /// odd sizes use the exact area weights of a box `2 + 1/(n-1)` texels wide (no
    /// shifted levels); sRGB is averaged in linear light.
    #[default]
    Box,
    /// Separable resampling with a reconstruction kernel (Mitchell–Netravali,
    /// Lanczos, Gaussian, ...) scaled to the level ratio, in linear light, edges
    /// clamped; negative lobes clamp the result to `[0, 1]` for 8-bit formats.
    Kernel(Kernel1d),
}

impl MipFilter {
    /// Mitchell–Netravali with B = C = 1/3.
    #[must_use]
    pub const fn mitchell() -> Self {
        Self::Kernel(Kernel1d::mitchell_default())
    }

    /// Lanczos with 3 lobes.
    #[must_use]
    pub const fn lanczos() -> Self {
        Self::Kernel(Kernel1d::Lanczos { a: 3 })
    }

    /// Checks the kernel's parameters.
    ///
    /// # Errors
    /// The kernel's [`KernelError`].
    pub fn validate(&self) -> Result<(), KernelError> {
        match self {
            Self::Box => Ok(()),
            Self::Kernel(k) => k.validate(),
        }
    }

    /// Short name (`box`, `mitchell`, `lanczos`, ...).
    #[must_use]
    pub fn name(&self) -> &'static str {
        match self {
            Self::Box => "box",
            Self::Kernel(k) => k.name(),
        }
    }
}

/// Number of levels of a `width x height` texture: `floor(log2(max(w, h))) + 1`.
#[inline]
#[must_use]
pub const fn level_count(width: u32, height: u32) -> u32 {
    let m = if width > height { width } else { height };
    if m == 0 {
        0
    } else {
        32 - m.leading_zeros()
    }
}

/// Size of level `n` along an axis of `size0` texels: `max(1, size0 >> n)`.
#[inline]
#[must_use]
pub const fn level_size(size0: u32, n: u32) -> u32 {
    let s = if n >= 32 { 0 } else { size0 >> n };
    if s == 0 {
        1
    } else {
        s
    }
}

/// The next level of `prev` with `filter`.
#[must_use]
pub fn downsample(prev: &Level, filter: &MipFilter) -> Level {
    let next = |n: u32| NonZeroU32::new((n / 2).max(1)).unwrap_or(NonZeroU32::MIN);
    let (w, h) = (next(prev.width()), next(prev.height()));
    match filter {
        MipFilter::Box => box_downsample(prev, w, h),
        MipFilter::Kernel(k) => resample_downsample(prev, w, h, k),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn level_counts_and_sizes() {
        assert_eq!(level_count(1, 1), 1);
        assert_eq!(level_count(1024, 1024), 11);
        assert_eq!(level_count(1023, 1), 10);
        assert_eq!(level_count(1025, 3), 11);
        assert_eq!(level_count(5, 300), 9);
        assert_eq!(level_count(0, 0), 0);
        assert_eq!(level_size(1024, 10), 1);
        assert_eq!(level_size(1024, 11), 1);
        assert_eq!(level_size(1024, 40), 1);
        assert_eq!(level_size(13, 1), 6);
        assert_eq!(level_size(13, 2), 3);
        assert_eq!(level_size(13, 3), 1);
        // Every level of a 300x5 texture: 300 150 75 37 18 9 4 2 1 / 5 2 1 1 ...
        let w: Vec<u32> = (0..level_count(300, 5))
            .map(|n| level_size(300, n))
            .collect();
        assert_eq!(w, [300, 150, 75, 37, 18, 9, 4, 2, 1]);
    }
}
