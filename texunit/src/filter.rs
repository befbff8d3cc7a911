//! Filter kernels.
//!
//! Two layers, both zero-sized types picked once per draw with a `match` outside the
//! quad loop, so the per-pixel code is monomorphised (no dynamic dispatch, no
//! allocation):
//! - [`Kernel`]: one lookup at level 0 with a fixed filter ([`NearestKernel`],
//!   [`BilinearKernel`]); the fast paths of draws that need no LOD;
//! - [`QuadKernel`]: a whole pipeline for four lanes that share a footprint: the two
//!   level-0 kernels, [`MipmapKernel`] (every isotropic min/mag/mip combination,
//!   trilinear included), [`AnisoKernel`], [`FelineKernel`] and [`EwaKernel`].

use glam::Vec4;

use crate::bound::BoundSampler;
use crate::counters::Counters;
use crate::lod::Jacobian;
use crate::sampler::{Filter, Pipeline, Sampler, Wrap};
use crate::texture::Texture;

mod aniso;
mod bilinear;
mod ewa;
mod feline;
mod line;
mod mipmap;
mod nearest;
pub mod taps;
pub(crate) mod texel4;

pub use aniso::AnisoKernel;
pub use bilinear::BilinearKernel;
pub use ewa::{
    ewa_plan, level_conic, weight_table, Conic, EwaKernel, EwaPlan, MAX_RADIUS, WEIGHT_TABLE_SIZE,
};
pub use feline::{feline_plan, FelineKernel, FelinePlan};
pub use mipmap::MipmapKernel;
pub use nearest::{nearest_index, NearestKernel};

/// A level-0 texture filter kernel (one lookup).
pub trait Kernel: Copy + Send + Sync + 'static {
    /// Texel fetches per lookup (counted even when a weight is zero).
    const FETCHES: u64;

    /// The sampler [`Filter`] this kernel implements.
    const FILTER: Filter;

    /// Filters `tex` at normalized coordinates `(s, t)` (scalar reference path).
    ///
    /// Returns R, G, B, A in `[0, 1]`. Never panics: every `f32` coordinate,
    /// including NaN (addressed like `0.0`) and infinities, gives a defined
    /// texel blend. `sub_texel_bits` is clamped to
    /// [`MAX_SUB_TEXEL_BITS`](crate::sampler::MAX_SUB_TEXEL_BITS). Valid for
    /// `Repeat` and `ClampToEdge` on UNORM8 textures.
    fn sample(
        tex: &Texture,
        wrap_s: Wrap,
        wrap_t: Wrap,
        sub_texel_bits: u8,
        s: f32,
        t: f32,
    ) -> Vec4;

    /// Samples the four lanes of a quad at once (`s[i], t[i]` for lane `i`) at level 0.
    /// Lanes outside `mask` return zero. On UNORM8 textures without border wraps this
    /// is bit-identical to [`Kernel::sample`] per live lane; other formats and wraps
    /// take the general tap path.
    fn sample4<C: Counters>(
        tex: &Texture,
        sampler: &Sampler,
        s: [f32; 4],
        t: [f32; 4],
        mask: u8,
        counters: &mut C,
    ) -> [Vec4; 4];
}

/// What a lookup knows about its footprint.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Footprint {
    /// Derivatives (implicit from the quad, or explicit gradients).
    Jacobian(Jacobian),
    /// An explicit LOD (`lambda_base`; bias and clamps still apply); the derivatives are
    /// zero, so anisotropic filters reduce to the isotropic one.
    Lod(f32),
}

/// A complete sampling pipeline for the four lanes of a quad sharing one footprint.
pub trait QuadKernel: Copy + Send + Sync + 'static {
    /// The pipeline this kernel implements.
    const PIPELINE: Pipeline;

    /// Whether [`QuadKernel::sample4_pair`] overlaps its two lookups (else it is two
    /// calls, and a renderer gains nothing by pairing quads; holding one back costs a
    /// little).
    const PAIRS: bool = false;

    /// Samples lanes `mask` at normalized `(s, t)` with the draw's bound sampler `b`;
    /// dead lanes return zero. Counts probes, taps and texel fetches (the caller counts
    /// lookups).
    fn sample4<C: Counters>(
        b: &BoundSampler<'_>,
        s: Vec4,
        t: Vec4,
        fp: &Footprint,
        mask: u8,
        c: &mut C,
    ) -> [Vec4; 4];

    /// Two quads' lookups, `[0]` then `[1]` (counters in that order): the same values
    /// as two [`QuadKernel::sample4`] calls. Kernels whose lookups are one long chain
    /// of dependent steps (LOD, levels, taps) override it to start the second quad's
    /// chain before the first one's taps, so the two overlap.
    #[inline]
    fn sample4_pair<C: Counters>(
        b: &BoundSampler<'_>,
        s: [Vec4; 2],
        t: [Vec4; 2],
        fp: [&Footprint; 2],
        mask: [u8; 2],
        c: &mut C,
    ) -> [[Vec4; 4]; 2] {
        let first = Self::sample4(b, s[0], t[0], fp[0], mask[0], c);
        [first, Self::sample4(b, s[1], t[1], fp[1], mask[1], c)]
    }
}

/// The level-0 kernels are whole pipelines too: no footprint, one tap per live lane.
impl<K: Kernel> QuadKernel for K {
    const PIPELINE: Pipeline = match K::FILTER {
        Filter::Nearest => Pipeline::Nearest,
        Filter::Linear => Pipeline::Bilinear,
    };

    #[inline]
    fn sample4<C: Counters>(
        b: &BoundSampler<'_>,
        s: Vec4,
        t: Vec4,
        _fp: &Footprint,
        mask: u8,
        c: &mut C,
    ) -> [Vec4; 4] {
        let live = u64::from(mask.count_ones());
        c.probes(live);
        c.taps(live);
        <K as Kernel>::sample4(b.texture(), b.sampler(), s.into(), t.into(), mask, c)
    }
}
