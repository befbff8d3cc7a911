//! Spec-style anisotropic filtering (Vulkan "Texel Anisotropic Filtering", the
//! `EXT_texture_filter_anisotropic` example): `N = ceil(eta)` isotropic probes spread
//! over the footprint's major axis, box weights `1/N`, each probe at
//! `lambda = log2(rho_max / eta)` with the sampler's mipmap mode (trilinear probes for
//! `LINEAR`).

use glam::Vec4;

use crate::bound::BoundSampler;
use crate::counters::Counters;
use crate::filter::line::{Probes, MAX_PROBES};
use crate::filter::mipmap::{levels_for, LevelTaps, MipmapKernel};
use crate::filter::{Footprint, QuadKernel};
use crate::lod::anisotropy;
use crate::sampler::Pipeline;

/// `OFFSETS[n - 1][i]`: the distance of probe `i` of `n` along the major axis,
/// `(i + 1) / (n + 1) - 0.5` in `f32` (evenly spaced, the ends a spacing inside the
/// footprint), computed once at compile time: the divisions were 4 % of an anisotropic
/// lookup's instructions.
static OFFSETS: [[f32; MAX_PROBES]; MAX_PROBES] = offsets();

/// The table [`OFFSETS`].
const fn offsets() -> [[f32; MAX_PROBES]; MAX_PROBES] {
    let mut t = [[0.0; MAX_PROBES]; MAX_PROBES];
    let mut n = 1;
    while n <= MAX_PROBES {
        let mut i = 0;
        while i < n {
            t[n - 1][i] = (i + 1) as f32 / (n + 1) as f32 - 0.5;
            i += 1;
        }
        n += 1;
    }
    t
}

/// The spec-style anisotropic kernel ([`Pipeline::Aniso`]).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash)]
pub struct AnisoKernel;

impl QuadKernel for AnisoKernel {
    const PIPELINE: Pipeline = Pipeline::Aniso;

    fn sample4<C: Counters>(
        bs: &BoundSampler<'_>,
        s: Vec4,
        t: Vec4,
        fp: &Footprint,
        mask: u8,
        c: &mut C,
    ) -> [Vec4; 4] {
        let sampler = bs.sampler();
        let Footprint::Jacobian(j) = fp else {
            return MipmapKernel::sample4(bs, s, t, fp, mask, c);
        };
        let a = anisotropy(j, sampler.lod_formula, sampler.effective_max_anisotropy());
        let choice = levels_for(bs, a.lambda_base);
        let n = a.probes;
        c.probes(u64::from(mask.count_ones()) * u64::from(n));
        let levels = LevelTaps::new(bs, choice);
        if n == 1 {
            return levels.sample4(sampler, s, t, mask, c);
        }
        let axis = bs.to_normalized(a.axis);
        let n_us = (n as usize).clamp(1, MAX_PROBES);
        let probes = Probes {
            d: &OFFSETS[n_us - 1][..n_us],
            w: None,
            total: n_us as f64,
        };
        levels.sample_line(sampler, (s, t, mask), axis, &probes, c)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The compile-time table holds the same `f32` values as the division at run time.
    #[test]
    fn offsets_are_the_runtime_divisions() {
        for (n, row) in (1..=MAX_PROBES).zip(&OFFSETS) {
            for (i, d) in row.iter().enumerate() {
                let want = if i < n {
                    (i + 1) as f32 / (n + 1) as f32 - 0.5
                } else {
                    0.0
                };
                assert_eq!(d.to_bits(), want.to_bits(), "{n} {i}");
            }
        }
    }
}
