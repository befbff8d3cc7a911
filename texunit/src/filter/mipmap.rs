//! The isotropic mipmapped filter: LOD, the mag/min choice, one or two levels
//! (`NEAREST`/`LINEAR` × mipmap mode `NONE`/`NEAREST`/`LINEAR`; trilinear is
//! `LINEAR_MIPMAP_LINEAR`).

use glam::Vec4;

use crate::counters::Counters;
use crate::filter::texel4::{linear4, nearest4};
use crate::filter::{Footprint, QuadKernel};
use crate::lanes::for_live_lanes;
use crate::lod::{final_lod, select_levels, LevelChoice};
use crate::sampler::{Filter, Pipeline, Sampler};
use crate::texture::Texture;

/// The general isotropic kernel ([`Pipeline::Mipmapped`]).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash)]
pub struct MipmapKernel;

/// One nearest or bilinear tap of four lanes on level `li`.
#[inline]
fn tap4<C: Counters>(
    tex: &Texture,
    li: u32,
    filter: Filter,
    sampler: &Sampler,
    (s, t, mask): (Vec4, Vec4, u8),
    c: &mut C,
) -> [Vec4; 4] {
    c.taps(u64::from(mask.count_ones()));
    let lvl = tex.level(li);
    match filter {
        Filter::Nearest => nearest4(lvl, li, sampler, s, t, mask, c),
        Filter::Linear => linear4(lvl, li, sampler, s, t, mask, c),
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
    let filter = if choice.magnified {
        sampler.mag_filter
    } else {
        sampler.min_filter
    };
    let a = tap4(tex, choice.lo, filter, sampler, (s, t, mask), c);
    if !choice.blends() {
        return a;
    }
    let b = tap4(tex, choice.hi, filter, sampler, (s, t, mask), c);
    let w = choice.weight as f32 / (1u32 << choice.bits) as f32;
    for_live_lanes(mask, |i| a[i] + (b[i] - a[i]) * w)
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
