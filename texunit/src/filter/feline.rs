//! Feline (McCormack, Perry, Farkas, Jouppi, SIGGRAPH 1999): isotropic (trilinear)
//! probes along the major axis of the footprint ellipse, Gaussian-weighted.
//!
//! Per quad, from the ellipse of the Jacobian (semi-axes `a >= b`, in base-level
//! texels, each at least 1 texel):
//! 1. the probe count `N = round(2 a / b - 1)`, at least 1 and at most the sampler's
//!    maximum anisotropy;
//! 2. if `N < 2 a / b - 1` the minor axis is lengthened to `b = 2 a / (N + 1)`, so the
//!    `N` probes, each covering a disc of radius `b`, still span the major axis;
//! 3. `lambda = log2(b)` (plus bias, clamped): each probe is an isotropic lookup whose
//!    footprint is the minor axis;
//! 4. the probes sit on the line of length `L = 2 (a - b)` through the centre, at
//!    spacing `L / (N - 1)`, i.e. at distances `d_k = (k - (N - 1)/2) L / (N - 1)`;
//! 5. probe `k` weighs `exp(-2 d_k^2 / a^2)`, normalised: a Gaussian of the pixel's
//!    footprint along the major axis (standard deviation `a / 2`).

use glam::Vec4;

use crate::bound::BoundSampler;
use crate::counters::Counters;
use crate::filter::aniso::to_normalized;
use crate::filter::mipmap::{levels_for, LevelTaps, MipmapKernel};
use crate::filter::{Footprint, QuadKernel};
use crate::lod::{Ellipse, Jacobian};
use crate::sampler::Pipeline;

/// The Feline kernel ([`Pipeline::Feline`]).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash)]
pub struct FelineKernel;

/// Largest probe count (the anisotropy limit, [`MAX_ANISOTROPY`](crate::sampler::MAX_ANISOTROPY)).
const MAX_PROBES: usize = 64;

/// Feline's probe plan for one quad.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct FelinePlan {
    /// Probe count `N`.
    pub probes: u32,
    /// The (possibly lengthened) minor semi-axis `b`, texels.
    pub minor: f32,
    /// The major semi-axis `a`, texels.
    pub major: f32,
    /// `log2(b)` before bias and clamps.
    pub lambda_base: f32,
    /// Distance between neighbouring probes, texels (0 for one probe).
    pub spacing: f32,
}

/// Steps 1–4 of the module docs for Jacobian `j` and anisotropy limit `max_aniso`.
#[must_use]
pub fn feline_plan(j: &Jacobian, max_aniso: f32) -> FelinePlan {
    plan_of(&j.ellipse(), max_aniso)
}

/// [`feline_plan`] of the ellipse `e` (computed once per quad by the kernel, which
/// also needs its direction).
fn plan_of(e: &Ellipse, max_aniso: f32) -> FelinePlan {
    let a = e.major.max(1.0);
    let mut b = e.minor.max(1.0).min(a);
    let wanted = 2.0 * a / b - 1.0;
    let n = if wanted.is_finite() {
        (wanted.round() as u32).clamp(1, max_aniso.max(1.0) as u32)
    } else {
        1
    };
    if (n as f32) < wanted {
        b = 2.0 * a / (n + 1) as f32;
    }
    let spacing = if n > 1 {
        2.0 * (a - b) / (n - 1) as f32
    } else {
        0.0
    };
    FelinePlan {
        probes: n,
        minor: b,
        major: a,
        lambda_base: crate::lod::log2_f32(b),
        spacing,
    }
}

impl QuadKernel for FelineKernel {
    const PIPELINE: Pipeline = Pipeline::Feline;

    fn sample4<C: Counters>(
        bs: &BoundSampler<'_>,
        s: Vec4,
        t: Vec4,
        fp: &Footprint,
        mask: u8,
        c: &mut C,
    ) -> [Vec4; 4] {
        let (tex, sampler) = (bs.texture(), bs.sampler());
        let Footprint::Jacobian(j) = fp else {
            return MipmapKernel::sample4(bs, s, t, fp, mask, c);
        };
        let e = j.ellipse();
        let plan = plan_of(
            &e,
            sampler.effective_max_anisotropy().min(MAX_PROBES as f32),
        );
        let choice = levels_for(tex, sampler, plan.lambda_base);
        let n = plan.probes;
        c.probes(u64::from(mask.count_ones()) * u64::from(n));
        let levels = LevelTaps::new(bs, choice);
        if n == 1 {
            return levels.sample4(sampler, s, t, mask, c);
        }
        let dir = to_normalized(tex, sampler, e.dir);
        let mut weights = [0.0f64; MAX_PROBES];
        let mut total = 0.0;
        let inv_a2 = 1.0 / f64::from(plan.major * plan.major);
        // Symmetric: k - (n - 1) / 2 is an exact half-integer in f32, so probe
        // n - 1 - k has exactly -d and the same weight; one exp per pair. The total is
        // still summed in probe order.
        let n_us = n as usize;
        for k in 0..n_us {
            weights[k] = if k >= n_us.div_ceil(2) {
                weights[n_us - 1 - k]
            } else {
                let d = f64::from(k as f32 - (n - 1) as f32 * 0.5) * f64::from(plan.spacing);
                (-2.0 * d * d * inv_a2).exp()
            };
            total += weights[k];
        }
        // Accumulated in f64: for a constant the quotient rounds back to it exactly.
        let probes = weights
            .iter()
            .enumerate()
            .take(n_us)
            .map(|(k, &w)| ((k as f32 - (n - 1) as f32 * 0.5) * plan.spacing, w));
        levels.sample_line(sampler, (s, t, mask), dir, probes, total, c)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn plan_closed_forms() {
        // Isotropic 4 texels/pixel: one probe at lambda 2.
        let p = feline_plan(
            &Jacobian {
                ux: 4.0,
                vx: 0.0,
                uy: 0.0,
                vy: 4.0,
            },
            16.0,
        );
        assert_eq!(
            (p.probes, p.minor, p.lambda_base, p.spacing),
            (1, 4.0, 2.0, 0.0)
        );
        // 8:1: wanted 15 probes, allowed 16: N = 15, b = 1, L = 14, spacing 1.
        let p = feline_plan(
            &Jacobian {
                ux: 8.0,
                vx: 0.0,
                uy: 0.0,
                vy: 1.0,
            },
            16.0,
        );
        assert_eq!((p.probes, p.minor, p.spacing), (15, 1.0, 1.0));
        // Limit 4: N = 4 < 15, b = 16 / 5 = 3.2, spacing 2 (8 - 3.2) / 3 = 3.2.
        let p = feline_plan(
            &Jacobian {
                ux: 8.0,
                vx: 0.0,
                uy: 0.0,
                vy: 1.0,
            },
            4.0,
        );
        assert_eq!(p.probes, 4);
        assert!((p.minor - 3.2).abs() < 1e-6 && (p.spacing - 3.2).abs() < 1e-6);
        assert!((p.lambda_base - 3.2f32.log2()).abs() < 1e-6);
        // Magnified footprint: radii raised to 1 texel, one probe at lambda 0.
        let p = feline_plan(
            &Jacobian {
                ux: 0.25,
                vx: 0.0,
                uy: 0.0,
                vy: 0.1,
            },
            16.0,
        );
        assert_eq!((p.probes, p.lambda_base), (1, 0.0));
        // Degenerate (zero) Jacobian.
        let p = feline_plan(&Jacobian::default(), 16.0);
        assert_eq!(p.probes, 1);
        // NaN does not panic.
        let p = feline_plan(
            &Jacobian {
                ux: f32::NAN,
                vx: 0.0,
                uy: 0.0,
                vy: 1.0,
            },
            16.0,
        );
        assert!(p.probes >= 1);
    }
}
