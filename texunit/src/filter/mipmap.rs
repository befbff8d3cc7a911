//! The isotropic mipmapped filter: LOD, the mag/min choice, one or two levels
//! (`NEAREST`/`LINEAR` × mipmap mode `NONE`/`NEAREST`/`LINEAR`; trilinear is
//! `LINEAR_MIPMAP_LINEAR`).

use glam::{DVec4, Vec2, Vec4};

use crate::bound::BoundSampler;
use crate::counters::Counters;
use crate::filter::line::{self, Probes};
use crate::filter::texel4::{
    linear4_quad, linear4x2_quad, linear4x2_quad_pair, nearest4_quad, LevelView, Quad4, TapParams,
};
use crate::filter::{Footprint, QuadKernel};
use crate::lanes::for_live_lanes;
use crate::lod::{Jacobian, LevelChoice};
use crate::sampler::{Filter, Pipeline, Sampler};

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

    /// [`LevelTaps::sample_quad4`] inlined into its caller: the probe loop of the
    /// formats the integer line does not take, where the taps' constants are hoisted out
    /// of the loop (measured with callgrind on `tu_time`'s passes when the UNORM8 lines
    /// took it too: 9-10 % fewer instructions for aniso and Feline), and the isotropic
    /// quad pair; a single isotropic lookup took 5 % more inlined, so it keeps the call.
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
    /// `(s, t) + d_k · dir` weighs `w_k`; dead lanes zero. With bilinear taps on UNORM8
    /// levels the probes are summed per level as exact integers ([`line`]); otherwise
    /// per-lane sums of the probes' colours in `f64`, divided by `total` per live lane.
    /// A constant texture comes back exactly either way: here the sum of `w_k c`
    /// rounds back to `c` when divided by the sum of the `w_k`.
    #[inline]
    pub(crate) fn sample_line<C: Counters>(
        &self,
        sampler: &Sampler,
        (s, t, mask): (Vec4, Vec4, u8),
        dir: Vec2,
        probes: &Probes<'_>,
        c: &mut C,
    ) -> [Vec4; 4] {
        if self.filter == Filter::Linear {
            if let Some(out) = line::unorm8_line(
                self.params,
                (self.lo, self.hi),
                sampler,
                (s, t, mask),
                dir,
                probes,
                c,
            ) {
                return out;
            }
        }
        // acc[i] holds lane i's colour.
        let mut acc = [DVec4::ZERO; 4];
        for (k, &d) in probes.d.iter().enumerate() {
            let r = self.sample_quad4_inlined(sampler, s + d * dir.x, t + d * dir.y, mask, c);
            let w = probes.weight(k);
            for (a, r) in acc.iter_mut().zip(r.lane) {
                *a += r.as_dvec4() * w;
            }
        }
        for_live_lanes(mask, |i| (acc[i] / probes.total).as_vec4())
    }

    /// The probes of `probes` one at a time with [`LevelTaps::sample_quad4`], their
    /// colours summed in `f64` in probe order and divided by the total: the reference the
    /// tests hold `sample_line` to.
    #[cfg(test)]
    pub(crate) fn probes_one_at_a_time<C: Counters>(
        &self,
        sampler: &Sampler,
        (s, t, mask): (Vec4, Vec4, u8),
        dir: Vec2,
        probes: &Probes<'_>,
        c: &mut C,
    ) -> [Vec4; 4] {
        let mut acc = [DVec4::ZERO; 4];
        for (k, &d) in probes.d.iter().enumerate() {
            let r = self.sample_quad4(sampler, s + d * dir.x, t + d * dir.y, mask, c);
            for (a, r) in acc.iter_mut().zip(r.lane) {
                *a += r.as_dvec4() * probes.weight(k);
            }
        }
        for_live_lanes(mask, |i| (acc[i] / probes.total).as_vec4())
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
/// sampler's bias and LOD clamps, then its mipmap mode on the texture's levels, by the
/// draw's [`LevelSelector`](crate::lod::LevelSelector). Every pipeline with a LOD
/// chooses its levels here.
#[inline(always)]
pub(crate) fn levels_for(bs: &BoundSampler<'_>, lambda_base: f32) -> LevelChoice {
    bs.levels().choose(lambda_base)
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
    const PAIRS: bool = true;

    #[inline]
    fn sample4<C: Counters>(
        bs: &BoundSampler<'_>,
        s: Vec4,
        t: Vec4,
        fp: &Footprint,
        mask: u8,
        c: &mut C,
    ) -> [Vec4; 4] {
        let sampler = bs.sampler();
        c.probes(u64::from(mask.count_ones()));
        let choice = levels_for(bs, isotropic_lambda_base(sampler, fp));
        LevelTaps::new(bs, choice).sample4(sampler, s, t, mask, c)
    }

    #[inline]
    fn sample4_pair<C: Counters>(
        bs: &BoundSampler<'_>,
        s: [Vec4; 2],
        t: [Vec4; 2],
        fp: [&Footprint; 2],
        mask: [u8; 2],
        c: &mut C,
    ) -> [[Vec4; 4]; 2] {
        let sampler = bs.sampler();
        // Both quads' LODs (in one sequence where the formula allows it) and levels
        // first, then their taps: the second quad's LOD is done by the time the first
        // one's taps wait on their texels.
        let lambda = match (fp[0], fp[1]) {
            (Footprint::Jacobian(a), Footprint::Jacobian(b)) => {
                Jacobian::lambda_pair(a, b, sampler.lod_formula)
            }
            _ => [
                isotropic_lambda_base(sampler, fp[0]),
                isotropic_lambda_base(sampler, fp[1]),
            ],
        };
        // Written out, not `map`ped: the closure of an array `map` is not inlined.
        let taps = [
            LevelTaps::new(bs, levels_for(bs, lambda[0])),
            LevelTaps::new(bs, levels_for(bs, lambda[1])),
        ];
        if let (Filter::Linear, Filter::Linear, Some((a_hi, a_w)), Some((b_hi, b_w))) =
            (taps[0].filter, taps[1].filter, taps[0].hi, taps[1].hi)
        {
            // Both trilinear: the four levels' taps in one run.
            c.probes(u64::from(mask[0].count_ones()));
            c.probes(u64::from(mask[1].count_ones()));
            let [a, b] = linear4x2_quad_pair(
                [(taps[0].lo, a_hi), (taps[1].lo, b_hi)],
                bs.params(),
                sampler,
                [(s[0], t[0], mask[0]), (s[1], t[1], mask[1])],
                c,
            );
            return [
                Quad4::lerp(a[0], a[1], a_w).to_lanes(mask[0]),
                Quad4::lerp(b[0], b[1], b_w).to_lanes(mask[1]),
            ];
        }
        c.probes(u64::from(mask[0].count_ones()));
        let first = taps[0].sample_quad4_inlined(sampler, s[0], t[0], mask[0], c);
        c.probes(u64::from(mask[1].count_ones()));
        let second = taps[1].sample_quad4_inlined(sampler, s[1], t[1], mask[1], c);
        [first.to_lanes(mask[0]), second.to_lanes(mask[1])]
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::counters::Log;
    use crate::sampler::Wrap;
    use crate::texture::Texture;

    /// `sample_line` on a float texture (the path that sums the probes' colours)
    /// against the same probes one at a time, summed in the same order: bit-identical
    /// colours and the same counts and texel reads in the same order, for 1 to 16
    /// probes on blended and single levels.
    #[test]
    fn float_probe_lines_equal_their_probes_one_at_a_time() {
        let mut bits = crate::test_rng::xorshift32(0x2545_f491);
        let mut next = move || bits() as f32 / u32::MAX as f32;
        let (mut blended, mut single_level) = (0, 0);
        for (w, h) in [(64, 64), (37, 23)] {
            let unorm = Texture::test_pattern(w, h);
            let texels = unorm
                .as_bytes()
                .iter()
                .map(|&b| f32::from(b) / 255.0)
                .collect();
            let tex = Texture::from_rgba32f(w, h, texels).unwrap();
            for wrap in [Wrap::Repeat, Wrap::ClampToEdge, Wrap::ClampToBorder] {
                let smp = Sampler::trilinear(wrap);
                let bs = BoundSampler::new(&tex, &smp);
                for i in 0..300 {
                    let lambda = next() * 7.0 - 0.5;
                    let taps = LevelTaps::new(&bs, levels_for(&bs, lambda));
                    single_level += usize::from(taps.hi.is_none());
                    let n = i % 16 + 1;
                    let d: Vec<f32> = (0..n).map(|k| k as f32 * 0.01 - 0.05).collect();
                    let mut w: Vec<f64> = (0..n).map(|_| f64::from(next()) + 0.1).collect();
                    for k in 0..n / 2 {
                        w[n - 1 - k] = w[k];
                    }
                    let total: f64 = w.iter().sum();
                    let probes = Probes {
                        d: &d,
                        w: Some(&w),
                        total,
                    };
                    let s = Vec4::from_array(core::array::from_fn(|_| next() * 3.0 - 1.0));
                    let t = Vec4::from_array(core::array::from_fn(|_| next() * 3.0 - 1.0));
                    let dir = Vec2::new(next() - 0.5, next() - 0.5);
                    let mask = (i % 15 + 1) as u8;
                    let (mut one, mut two) = (Log::default(), Log::default());
                    let got = taps.sample_line(&smp, (s, t, mask), dir, &probes, &mut two);
                    let want =
                        taps.probes_one_at_a_time(&smp, (s, t, mask), dir, &probes, &mut one);
                    let bits = |v: [Vec4; 4]| v.map(|c| c.to_array().map(f32::to_bits));
                    assert_eq!(bits(got), bits(want), "{w:?} {wrap:?} {lambda} {n}");
                    assert_eq!(one, two, "{w:?} {wrap:?} {lambda} {n}");
                    blended += usize::from(taps.hi.is_some());
                }
            }
        }
        // Both the blended and the single-level lines ran, many times each.
        assert!(
            blended > 1000 && single_level > 250,
            "{blended} {single_level}"
        );
    }
}
