//! The isotropic mipmapped filter: LOD, the mag/min choice, one or two levels
//! (`NEAREST`/`LINEAR` × mipmap mode `NONE`/`NEAREST`/`LINEAR`; trilinear is
//! `LINEAR_MIPMAP_LINEAR`).

use glam::{DVec4, Vec2, Vec4};

use crate::bound::BoundSampler;
use crate::counters::Counters;
use crate::filter::texel4::{
    linear4_quad, linear4x2_quad, nearest4_quad, LevelView, Quad4, TapParams,
};
use crate::filter::{Footprint, QuadKernel};
use crate::lanes::for_live_lanes;
use crate::lod::{final_lod, select_levels, LevelChoice};
use crate::sampler::{Filter, Pipeline, Sampler};
use crate::texture::Texture;

/// The general isotropic kernel ([`Pipeline::Mipmapped`]).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash)]
pub struct MipmapKernel;

/// The level(s) of one [`LevelChoice`] for one quad: the bound sampler's tap constants
/// and its level views (made once per draw, see [`BoundSampler`]), shared by every
/// probe of the quad, with the filter and the blend weight. The views are referenced,
/// not copied: copying the 72-byte views per quad compiled to overlapping 32-byte
/// stack moves whose reloads missed store forwarding; referenced, a trilinear quad of
/// `tu_time` takes 56 instead of 63-76 ns (aniso and Feline unchanged, within noise).
#[derive(Clone, Copy, Debug)]
pub(crate) struct LevelTaps<'b, 'a> {
    filter: Filter,
    params: &'b TapParams,
    lo: &'b LevelView<'a>,
    /// The second level and the weight `weight / 2^bits` of it, when two blend.
    hi: Option<(&'b LevelView<'a>, f32)>,
}

impl<'b, 'a> LevelTaps<'b, 'a> {
    /// The mag filter when magnified, else the min filter, on the level(s) of `choice`.
    #[inline(always)]
    pub(crate) fn new(bs: &'b BoundSampler<'a>, choice: LevelChoice) -> Self {
        let sampler = bs.sampler();
        let filter = if choice.magnified {
            sampler.mag_filter
        } else {
            sampler.min_filter
        };
        let hi = choice.blends().then(|| {
            let w = choice.hi_weight();
            (bs.view(choice.hi), w)
        });
        Self {
            filter,
            params: bs.params(),
            lo: bs.view(choice.lo),
            hi,
        }
    }

    /// One nearest or bilinear tap of four lanes on level `v`.
    #[inline(always)]
    fn tap<C: Counters>(
        &self,
        v: &LevelView<'_>,
        sampler: &Sampler,
        lanes: (Vec4, Vec4, u8),
        c: &mut C,
    ) -> Quad4 {
        c.taps(u64::from(lanes.2.count_ones()));
        match self.filter {
            Filter::Nearest => nearest4_quad(v, self.params, sampler, lanes, c),
            Filter::Linear => linear4_quad(v, self.params, sampler, lanes, c),
        }
    }

    /// Samples the level(s) at `(s, t)` and blends two levels in lerp form (a constant
    /// stays exact); dead lanes unspecified.
    #[inline(never)]
    pub(crate) fn sample_quad4<C: Counters>(
        &self,
        sampler: &Sampler,
        s: Vec4,
        t: Vec4,
        mask: u8,
        c: &mut C,
    ) -> Quad4 {
        self.sample_quad4_inlined(sampler, s, t, mask, c)
    }

    /// [`LevelTaps::sample_quad4`] inlined into its caller: the probe loops, where the
    /// taps' constants are hoisted out of the loop (measured with callgrind on
    /// `tu_time`'s passes: 9-10 % fewer instructions for aniso and Feline; the isotropic
    /// lookup took 5 % more inlined, so it keeps the call).
    #[inline(always)]
    fn sample_quad4_inlined<C: Counters>(
        &self,
        sampler: &Sampler,
        s: Vec4,
        t: Vec4,
        mask: u8,
        c: &mut C,
    ) -> Quad4 {
        let Some((hi, w)) = &self.hi else {
            return self.tap(self.lo, sampler, (s, t, mask), c);
        };
        let [a, b] = match self.filter {
            Filter::Linear => linear4x2_quad(self.lo, hi, self.params, sampler, (s, t, mask), c),
            Filter::Nearest => [
                self.tap(self.lo, sampler, (s, t, mask), c),
                self.tap(hi, sampler, (s, t, mask), c),
            ],
        };
        Quad4::lerp(a, b, *w)
    }

    /// A line of probes, the anisotropic filters' shared loop: probe `k` at
    /// `(s, t) + d_k · dir` weighs `w_k`; per-lane sums in `f64`, divided by
    /// `total` (the caller's sum of the weights, in probe order) per live lane, dead
    /// lanes zero. A constant texture comes back exactly: the sum of `w_k c` rounds
    /// back to `c` when divided by the sum of the `w_k`.
    #[inline]
    pub(crate) fn sample_line<C: Counters>(
        &self,
        sampler: &Sampler,
        (s, t, mask): (Vec4, Vec4, u8),
        dir: Vec2,
        probes: impl Iterator<Item = (f32, f64)>,
        total: f64,
        c: &mut C,
    ) -> [Vec4; 4] {
        // acc[i] holds lane i's colour.
        let mut acc = [DVec4::ZERO; 4];
        for (d, w) in probes {
            let r = self.sample_quad4_inlined(sampler, s + d * dir.x, t + d * dir.y, mask, c);
            for (a, r) in acc.iter_mut().zip(r.lane) {
                *a += r.as_dvec4() * w;
            }
        }
        for_live_lanes(mask, |i| (acc[i] / total).as_vec4())
    }

    /// [`LevelTaps::sample_quad4`] per lane, dead lanes zero.
    #[inline]
    pub(crate) fn sample4<C: Counters>(
        &self,
        sampler: &Sampler,
        s: Vec4,
        t: Vec4,
        mask: u8,
        c: &mut C,
    ) -> [Vec4; 4] {
        self.sample_quad4(sampler, s, t, mask, c).to_lanes(mask)
    }
}

/// The level(s) a lookup with `lambda_base` (before bias and clamps) reads: the
/// sampler's bias and LOD clamps, then its mipmap mode on `tex`'s levels. Every
/// pipeline with a LOD chooses its levels here.
#[inline]
pub(crate) fn levels_for(tex: &Texture, sampler: &Sampler, lambda_base: f32) -> LevelChoice {
    select_levels(final_lod(lambda_base, sampler), sampler, tex.level_count())
}

/// `lambda_base` of an isotropic lookup: `log2(rho)`, or the explicit LOD.
#[inline]
pub(crate) fn isotropic_lambda_base(sampler: &Sampler, fp: &Footprint) -> f32 {
    match fp {
        Footprint::Jacobian(j) => j.lambda(sampler.lod_formula),
        Footprint::Lod(l) => *l,
    }
}

impl QuadKernel for MipmapKernel {
    const PIPELINE: Pipeline = Pipeline::Mipmapped;

    #[inline]
    fn sample4<C: Counters>(
        bs: &BoundSampler<'_>,
        s: Vec4,
        t: Vec4,
        fp: &Footprint,
        mask: u8,
        c: &mut C,
    ) -> [Vec4; 4] {
        let (tex, sampler) = (bs.texture(), bs.sampler());
        c.probes(u64::from(mask.count_ones()));
        let choice = levels_for(tex, sampler, isotropic_lambda_base(sampler, fp));
        LevelTaps::new(bs, choice).sample4(sampler, s, t, mask, c)
    }
}
