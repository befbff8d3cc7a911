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
use crate::lod::{Jacobian, LevelSelector};
use crate::quad::{QuadCoords, ALL_LANES};
use crate::sampler::{Pipeline, Sampler};
use crate::texture::Texture;

/// A texture and the sampler that reads it, prepared for a draw's lookups.
#[derive(Debug)]
pub struct BoundSampler<'a> {
    tex: &'a Texture,
    sampler: Sampler,
    params: TapParams,
    /// The draw's level selection.
    levels: LevelSelector,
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
            levels: LevelSelector::new(sampler, tex.level_count()),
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

    /// The draw's level selection (bias, LOD clamps, mipmap mode on the texture's
    /// levels).
    #[inline(always)]
    pub(crate) fn levels(&self) -> &LevelSelector {
        &self.levels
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
        let fp = self.footprint::<K>(q);
        K::sample4(self, Vec4::from(q.s), Vec4::from(q.t), &fp, mask, counters)
    }

    /// The footprint pipeline `K` reads for quad `q`: its Jacobian, or nothing for the
    /// level-0 pipelines, which never look at it.
    #[inline(always)]
    fn footprint<K: QuadKernel>(&self, q: &QuadCoords) -> Footprint {
        match K::PIPELINE {
            Pipeline::Nearest | Pipeline::Bilinear => Footprint::Lod(0.0),
            _ => Footprint::Jacobian(self.jacobian(q)),
        }
    }

    /// [`BoundSampler::sample_quad`] of two quads, `q[0]` then `q[1]`: the same values
    /// and counts as two calls, computed together where the kernel overlaps them
    /// ([`QuadKernel::sample4_pair`]).
    #[inline]
    pub fn sample_quad_pair<K: QuadKernel, C: Counters>(
        &self,
        q: [&QuadCoords; 2],
        mask: [u8; 2],
        counters: &mut C,
    ) -> [[Vec4; 4]; 2] {
        let mask = [mask[0] & ALL_LANES, mask[1] & ALL_LANES];
        counters.lookups(u64::from(mask[0].count_ones() + mask[1].count_ones()));
        let fp = [self.footprint::<K>(q[0]), self.footprint::<K>(q[1])];
        K::sample4_pair(
            self,
            [Vec4::from(q[0].s), Vec4::from(q[1].s)],
            [Vec4::from(q[0].t), Vec4::from(q[1].t)],
            [&fp[0], &fp[1]],
            mask,
            counters,
        )
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::counters::Log;
    use crate::filter::MipmapKernel;
    use crate::sampler::Wrap;
    use crate::NoCounters;

    fn pairs_equal_two_lookups<K: QuadKernel>(smp: &Sampler, tex: &Texture, seed: u32) {
        let mut bits = crate::test_rng::xorshift32(seed);
        let mut next = move || bits() as f32 / u32::MAX as f32;
        let b = BoundSampler::new(tex, smp);
        for i in 0..3000 {
            // Footprints from magnified to far minified, anisotropic ones included;
            // the second quad of a pair on another scale than the first.
            let mut quad = |k: usize| {
                let (s0, t0) = ((next() - 0.5) * 6.0, (next() - 0.5) * 6.0);
                let scale = [1e-4f32, 1e-3, 0.01, 0.05, 0.3][(i + 2 * k) % 5];
                let (a, c) = ((next() - 0.5) * scale, (next() - 0.5) * scale);
                let (d, e) = ((next() - 0.5) * scale * 8.0, (next() - 0.5) * scale);
                QuadCoords::new(
                    [s0, s0 + a, s0 + d, s0 + a + d],
                    [t0, t0 + c, t0 + e, t0 + c + e],
                )
            };
            let q = [quad(0), quad(1)];
            let mask = [(i % 16) as u8, (i / 16 % 16) as u8 | 1];
            let (mut one, mut two) = (Log::default(), Log::default());
            let single = [
                b.sample_quad::<K, _>(&q[0], mask[0], &mut one),
                b.sample_quad::<K, _>(&q[1], mask[1], &mut one),
            ];
            let pair = b.sample_quad_pair::<K, _>([&q[0], &q[1]], mask, &mut two);
            let same = |a: &[[Vec4; 4]; 2], b: &[[Vec4; 4]; 2]| {
                a.iter()
                    .flatten()
                    .zip(b.iter().flatten())
                    .all(|(x, y)| x.to_array().map(f32::to_bits) == y.to_array().map(f32::to_bits))
            };
            assert!(same(&single, &pair), "{:?} {q:?} {mask:?}", K::PIPELINE);
            assert_eq!(
                one.memory(),
                two.memory(),
                "{:?} {q:?} {mask:?}",
                K::PIPELINE
            );
            assert_eq!(one.sums(), two.sums(), "{:?} {q:?} {mask:?}", K::PIPELINE);
        }
    }

    #[test]
    fn quad_pairs_equal_two_lookups_in_values_counts_and_texel_order() {
        use crate::filter::{AnisoKernel, BilinearKernel, EwaKernel, FelineKernel, NearestKernel};
        use crate::sampler::AnisoMethod;
        let unorm = Texture::test_pattern(64, 32);
        let npot = Texture::test_pattern(37, 23);
        let bytes = Texture::test_pattern(16, 16).as_bytes().to_vec();
        let srgb =
            Texture::from_rgba8_as(16, 16, bytes, crate::Format::Rgba8Srgb).expect("texture");
        for (ti, tex) in [&unorm, &npot, &srgb].into_iter().enumerate() {
            for wrap in [
                Wrap::Repeat,
                Wrap::ClampToEdge,
                Wrap::ClampToBorder,
                Wrap::MirroredRepeat,
            ] {
                let seed = 0x9e37_79b9 ^ (ti as u32 * 7 + wrap as u32);
                pairs_equal_two_lookups::<NearestKernel>(&Sampler::nearest(wrap), tex, seed);
                pairs_equal_two_lookups::<BilinearKernel>(&Sampler::bilinear(wrap), tex, seed);
                let mut tri = Sampler::trilinear(wrap);
                pairs_equal_two_lookups::<MipmapKernel>(&tri, tex, seed);
                // Nearest filters and mip modes on the isotropic path.
                tri.mipmap_mode = crate::sampler::MipmapMode::Nearest;
                tri.min_filter = crate::sampler::Filter::Nearest;
                pairs_equal_two_lookups::<MipmapKernel>(&tri, tex, seed);
                let aniso = |m| Sampler::anisotropic(wrap, m, 16.0);
                pairs_equal_two_lookups::<AnisoKernel>(&aniso(AnisoMethod::Spec), tex, seed);
                pairs_equal_two_lookups::<FelineKernel>(&aniso(AnisoMethod::Feline), tex, seed);
                pairs_equal_two_lookups::<EwaKernel>(&aniso(AnisoMethod::Ewa), tex, seed);
            }
        }
    }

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
