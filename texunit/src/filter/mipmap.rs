//! The isotropic mipmapped filter: LOD, the mag/min choice, one or two levels
//! (`NEAREST`/`LINEAR` × mipmap mode `NONE`/`NEAREST`/`LINEAR`; trilinear is
//! `LINEAR_MIPMAP_LINEAR`).

use glam::Vec4;

use crate::counters::Counters;
use crate::filter::texel4::{linear4_soa, nearest4_soa, LevelView, Soa4, TapParams};
use crate::filter::{Footprint, QuadKernel};
use crate::lod::{final_lod, select_levels, LevelChoice};
use crate::sampler::{Filter, Pipeline, Sampler};
use crate::texture::Texture;

/// The general isotropic kernel ([`Pipeline::Mipmapped`]).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash)]
pub struct MipmapKernel;

/// The level(s) of one [`LevelChoice`] prepared once per quad: every probe of the quad
/// (all at the same level pair) reuses the level views, the filter and the blend
/// weight.
#[derive(Clone, Copy, Debug)]
pub(crate) struct LevelTaps<'a> {
    filter: Filter,
    params: TapParams,
    lo: LevelView<'a>,
    /// The second level and the weight `weight / 2^bits` of it, when two blend.
    hi: Option<(LevelView<'a>, f32)>,
}

impl<'a> LevelTaps<'a> {
    /// The mag filter when magnified, else the min filter, on the level(s) of `choice`.
    #[inline]
    pub(crate) fn new(tex: &'a Texture, sampler: &Sampler, choice: LevelChoice) -> Self {
        let filter = if choice.magnified {
            sampler.mag_filter
        } else {
            sampler.min_filter
        };
        let hi = choice.blends().then(|| {
            let w = choice.weight as f32 / (1u32 << choice.bits) as f32;
            (LevelView::new(tex, choice.hi, sampler), w)
        });
        Self {
            filter,
            params: TapParams::new(sampler),
            lo: LevelView::new(tex, choice.lo, sampler),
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
    ) -> Soa4 {
        c.taps(u64::from(lanes.2.count_ones()));
        match self.filter {
            Filter::Nearest => nearest4_soa(v, &self.params, sampler, lanes, c),
            Filter::Linear => linear4_soa(v, &self.params, sampler, lanes, c),
        }
    }

    /// Samples the level(s) at `(s, t)` and blends two levels in lerp form (a constant
    /// stays exact), channel-major; dead lanes unspecified.
    #[inline]
    pub(crate) fn sample_soa<C: Counters>(
        &self,
        sampler: &Sampler,
        s: Vec4,
        t: Vec4,
        mask: u8,
        c: &mut C,
    ) -> Soa4 {
        let a = self.tap(&self.lo, sampler, (s, t, mask), c);
        let Some((hi, w)) = &self.hi else {
            return a;
        };
        let b = self.tap(hi, sampler, (s, t, mask), c);
        Soa4::lerp(a, b, *w)
    }

    /// [`LevelTaps::sample_soa`] per lane, dead lanes zero.
    #[inline]
    pub(crate) fn sample4<C: Counters>(
        &self,
        sampler: &Sampler,
        s: Vec4,
        t: Vec4,
        mask: u8,
        c: &mut C,
    ) -> [Vec4; 4] {
        self.sample_soa(sampler, s, t, mask, c).to_lanes(mask)
    }
}

/// Samples the level(s) of `choice` (mag filter when magnified, else min filter) and
/// blends two levels by `weight / 2^bits` in lerp form (a constant stays exact).
#[inline]
pub(crate) fn sample_levels4<C: Counters>(
    tex: &Texture,
    sampler: &Sampler,
    s: Vec4,
    t: Vec4,
    choice: LevelChoice,
    mask: u8,
    c: &mut C,
) -> [Vec4; 4] {
    LevelTaps::new(tex, sampler, choice).sample4(sampler, s, t, mask, c)
}

/// `lambda` of an isotropic lookup: `log2(rho)` (or the explicit LOD), biased, clamped.
#[inline]
pub(crate) fn isotropic_lod(sampler: &Sampler, fp: &Footprint) -> f32 {
    let base = match fp {
        Footprint::Jacobian(j) => j.rho(sampler.lod_formula).log2(),
        Footprint::Lod(l) => *l,
    };
    final_lod(base, sampler)
}

impl QuadKernel for MipmapKernel {
    const PIPELINE: Pipeline = Pipeline::Mipmapped;

    #[inline]
    fn sample4<C: Counters>(
        tex: &Texture,
        sampler: &Sampler,
        s: Vec4,
        t: Vec4,
        fp: &Footprint,
        mask: u8,
        c: &mut C,
    ) -> [Vec4; 4] {
        c.probes(u64::from(mask.count_ones()));
        let choice = select_levels(isotropic_lod(sampler, fp), sampler, tex.level_count());
        sample_levels4(tex, sampler, s, t, choice, mask, c)
    }
}
