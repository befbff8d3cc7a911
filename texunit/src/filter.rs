//! Filter kernels: one texture lookup at a single `(s, t)` on level 0.
//!
//! Kernels are zero-sized types implementing [`Kernel`]; the draw picks one
//! with a `match` on the sampler outside the quad loop and the per-pixel code
//! is monomorphised for it (no dynamic dispatch, no allocation).

use glam::Vec4;

use crate::sampler::{Filter, Sampler, Wrap};
use crate::texture::Texture;

mod bilinear;
mod nearest;
pub mod taps;

pub use bilinear::BilinearKernel;
pub use nearest::{nearest_index, NearestKernel};

/// A texture filter kernel (one lookup, level 0).
pub trait Kernel: Copy + Send + Sync + 'static {
    /// Texel fetches per lookup (counted even when a weight is zero).
    const FETCHES: u64;

    /// The sampler [`Filter`] this kernel implements.
    const FILTER: Filter;

    /// Filters `tex` at normalized coordinates `(s, t)`.
    ///
    /// Returns R, G, B, A in `[0, 1]`. Never panics: every `f32` coordinate,
    /// including NaN (addressed like `0.0`) and infinities, gives a defined
    /// texel blend. `sub_texel_bits` is clamped to
    /// [`MAX_SUB_TEXEL_BITS`](crate::sampler::MAX_SUB_TEXEL_BITS).
    fn sample(
        tex: &Texture,
        wrap_s: Wrap,
        wrap_t: Wrap,
        sub_texel_bits: u8,
        s: f32,
        t: f32,
    ) -> Vec4;

    /// Samples the four lanes of a quad at once (`s[i], t[i]` for lane `i`). Lanes
    /// outside `mask` return zero. Bit-identical to calling [`Kernel::sample`] per
    /// live lane; this is the path the renderer uses.
    fn sample4(tex: &Texture, sampler: &Sampler, s: [f32; 4], t: [f32; 4], mask: u8) -> [Vec4; 4];
}
