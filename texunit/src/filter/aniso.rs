//! Spec-style anisotropic filtering (Vulkan "Texel Anisotropic Filtering", the
//! `EXT_texture_filter_anisotropic` example): `N = ceil(eta)` isotropic probes spread
//! over the footprint's major axis, box weights `1/N`, each probe at
//! `lambda = log2(rho_max / eta)` with the sampler's mipmap mode (trilinear probes for
//! `LINEAR`).

use glam::{DVec4, Vec2, Vec4};

use crate::counters::Counters;
use crate::filter::mipmap::{LevelTaps, MipmapKernel};
use crate::filter::{Footprint, QuadKernel};
use crate::lanes::for_live_lanes;
use crate::lod::{anisotropy, final_lod, select_levels};
use crate::sampler::{Pipeline, Sampler};
use crate::texture::Texture;

/// The spec-style anisotropic kernel ([`Pipeline::Aniso`]).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash)]
pub struct AnisoKernel;

/// Texel-space vector `v` (base-level texels) in normalized coordinates.
#[inline]
pub(crate) fn to_normalized(tex: &Texture, sampler: &Sampler, v: Vec2) -> Vec2 {
    let base = tex.level(sampler.base_level);
    v / Vec2::new(base.axis_s().size_f32(), base.axis_t().size_f32())
}

impl QuadKernel for AnisoKernel {
    const PIPELINE: Pipeline = Pipeline::Aniso;

    fn sample4<C: Counters>(
        tex: &Texture,
        sampler: &Sampler,
        s: Vec4,
        t: Vec4,
        fp: &Footprint,
        mask: u8,
        c: &mut C,
    ) -> [Vec4; 4] {
        let Footprint::Jacobian(j) = fp else {
            return MipmapKernel::sample4(tex, sampler, s, t, fp, mask, c);
        };
        let a = anisotropy(j, sampler.lod_formula, sampler.effective_max_anisotropy());
        let choice = select_levels(
            final_lod(a.lambda_base, sampler),
            sampler,
            tex.level_count(),
        );
        let n = a.probes;
        c.probes(u64::from(mask.count_ones()) * u64::from(n));
        let levels = LevelTaps::new(tex, sampler, choice);
        if n == 1 {
            return levels.sample4(sampler, s, t, mask, c);
        }
        let axis = to_normalized(tex, sampler, a.axis);
        // Channel-major: acc[k] holds channel k of the four lanes.
        let mut acc = [DVec4::ZERO; 4];
        for i in 1..=n {
            let off = i as f32 / (n + 1) as f32 - 0.5;
            let r = levels.sample_soa(sampler, s + off * axis.x, t + off * axis.y, mask, c);
            for (a, r) in acc.iter_mut().zip(r.ch) {
                *a += r.as_dvec4();
            }
        }
        // A sum of N equal f32 values is exact in f64, so a constant stays exact.
        let n = f64::from(n);
        for_live_lanes(mask, |i| {
            (DVec4::new(acc[0][i], acc[1][i], acc[2][i], acc[3][i]) / n).as_vec4()
        })
    }
}
