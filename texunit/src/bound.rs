//! A sampler bound to its texture once per draw: what every lookup of the draw would
//! otherwise derive again per quad.
//!
//! Per quad, a lookup used to rebuild the tap constants of the sampler (sub-texel
//! bits, border, the AVX2 taps' wrap decision) and, per level it read, the level's
//! view (level lookup, format check, wrap masks). [`BoundSampler`] derives the constants
//! once and keeps each level's view in a [`OnceLock`], made on the first lookup that
//! reads the level, so levels are still built lazily (a draw that never minifies
//! builds none) and the views are shared by the render threads. Measured with
//! callgrind on `tu_time`'s passes: a trilinear quad took 603 instructions before,
//! 504 now; aniso 3 % and Feline 1 % fewer (their probes dominate).
//!
//! The entry points in [`crate::quad`] that take a texture and a sampler bind them on
//! each call; renderers bind once per draw and call [`BoundSampler::sample_quad`].

use std::sync::OnceLock;

use glam::{Vec2, Vec4};

use crate::counters::Counters;
use crate::filter::texel4::{LevelView, TapParams};
use crate::filter::{Footprint, QuadKernel};
use crate::lod::Jacobian;
use crate::quad::{QuadCoords, ALL_LANES};
use crate::sampler::{Pipeline, Sampler};
use crate::texture::Texture;

/// A texture and the sampler that reads it, prepared for a draw's lookups.
#[derive(Debug)]
pub struct BoundSampler<'a> {
    tex: &'a Texture,
    sampler: Sampler,
    params: TapParams,
    /// The base level's size in texels (`s`, `t`): the derivatives' scale.
    base_size: (f32, f32),
    /// Per level, its view, made on first use.
    views: Box<[OnceLock<LevelView<'a>>]>,
}

impl<'a> BoundSampler<'a> {
    /// Binds `sampler` to `tex`: one small allocation (the level views' slots); builds
    /// no mip level above the sampler's base level. (A fixed array of slots instead
    /// measured 4 % more instructions per Feline lookup, callgrind on `tu_time`.)
    #[must_use]
    pub fn new(tex: &'a Texture, sampler: &Sampler) -> Self {
        let base = tex.level(sampler.base_level);
        Self {
            tex,
            sampler: *sampler,
            params: TapParams::new(sampler),
            base_size: (base.axis_s().size_f32(), base.axis_t().size_f32()),
            views: (0..tex.level_count()).map(|_| OnceLock::new()).collect(),
        }
    }

    /// The texture.
    #[inline]
    #[must_use]
    pub fn texture(&self) -> &'a Texture {
        self.tex
    }

    /// The sampler.
    #[inline]
    #[must_use]
    pub fn sampler(&self) -> &Sampler {
        &self.sampler
    }

    /// The tap constants of the sampler.
    #[inline(always)]
    pub(crate) fn params(&self) -> &TapParams {
        &self.params
    }

    /// The view of level `li` (clamped to the last level, as [`Texture::level`]
    /// clamps), made (and the level built) on first use.
    #[inline(always)]
    pub(crate) fn view(&self, li: u32) -> &LevelView<'a> {
        let i = (li as usize).min(self.views.len() - 1);
        let slot = &self.views[i];
        match slot.get() {
            Some(v) => v,
            None => self.make_view(i),
        }
    }

    #[cold]
    #[inline(never)]
    fn make_view(&self, i: usize) -> &LevelView<'a> {
        self.views[i].get_or_init(|| LevelView::new(self.tex, i as u32, &self.params))
    }

    /// The coarse Jacobian of `q` in base-level texels (what the LOD is computed from).
    #[inline]
    #[must_use]
    pub fn jacobian(&self, q: &QuadCoords) -> Jacobian {
        Jacobian::coarse(q, self.base_size.0, self.base_size.1)
    }

    /// Texel-space vector `v` (base-level texels) in normalized coordinates.
    #[inline]
    #[must_use]
    pub(crate) fn to_normalized(&self, v: Vec2) -> Vec2 {
        v / Vec2::new(self.base_size.0, self.base_size.1)
    }

    /// The explicit-gradient Jacobian: `ddx = d(s, t)/dx`, `ddy = d(s, t)/dy`.
    #[inline]
    #[must_use]
    pub fn gradient_jacobian(&self, ddx: [f32; 2], ddy: [f32; 2]) -> Jacobian {
        Jacobian::from_gradients(ddx, ddy, self.base_size.0, self.base_size.1)
    }

    /// Samples the live lanes of a quad with pipeline `K` (implicit LOD from the quad's
    /// coarse derivatives, taken on the base level); `K` must be the sampler's
    /// [`Sampler::pipeline`] kernel or one that reads the same state.
    ///
    /// Bit `i` of `mask` marks lane `i` live (bits above 3 are ignored); dead lanes
    /// return [`Vec4::ZERO`] but their coordinates still feed the derivatives. Counts
    /// one lookup per live lane.
    #[inline]
    pub fn sample_quad<K: QuadKernel, C: Counters>(
        &self,
        q: &QuadCoords,
        mask: u8,
        counters: &mut C,
    ) -> [Vec4; 4] {
        let mask = mask & ALL_LANES;
        counters.lookups(u64::from(mask.count_ones()));
        let fp = match K::PIPELINE {
            // The level-0 pipelines never look at the footprint.
            Pipeline::Nearest | Pipeline::Bilinear => Footprint::Lod(0.0),
            _ => Footprint::Jacobian(self.jacobian(q)),
        };
        K::sample4(self, Vec4::from(q.s), Vec4::from(q.t), &fp, mask, counters)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::filter::MipmapKernel;
    use crate::sampler::Wrap;
    use crate::NoCounters;

    #[test]
    fn binding_builds_no_level_and_views_build_on_first_use() {
        let tex = Texture::from_fn(64, 32, |x, y| [x as u8, y as u8, 0, 255]).expect("texture");
        let smp = Sampler::trilinear(Wrap::Repeat);
        let b = BoundSampler::new(&tex, &smp);
        assert_eq!(tex.levels_built(), 1);
        // Magnified: still only the base level.
        let q = QuadCoords::new([0.1, 0.11, 0.1, 0.11], [0.2, 0.2, 0.21, 0.21]);
        let _ = b.sample_quad::<MipmapKernel, _>(&q, ALL_LANES, &mut NoCounters);
        assert_eq!(tex.levels_built(), 1);
        // A footprint of 4 texels per pixel: lambda 2 exactly, level 2 alone (built
        // from level 1).
        let d = 4.0 / 64.0;
        let q = QuadCoords::new([0.1, 0.1 + d, 0.1, 0.1 + d], [0.2, 0.2, 0.2 + d, 0.2 + d]);
        let _ = b.sample_quad::<MipmapKernel, _>(&q, ALL_LANES, &mut NoCounters);
        assert_eq!(tex.levels_built(), 3);
        // Views clamp like `Texture::level`.
        assert_eq!(b.view(99).li, tex.level_count() - 1);
    }
}
