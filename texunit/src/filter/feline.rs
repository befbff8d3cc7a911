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
use crate::filter::line::{Probes, MAX_PROBES};
use crate::filter::mipmap::{levels_for, LevelTaps, MipmapKernel};
use crate::filter::{Footprint, QuadKernel};
use crate::lod::{Ellipse, Jacobian};
use crate::sampler::Pipeline;

/// The Feline kernel ([`Pipeline::Feline`]).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash)]
pub struct FelineKernel;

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

/// Step 5's weights `w_k = exp(-2 d_k² / a²)` of `plan`'s probes into `w` (one per
/// probe), returning their sum in probe order.
///
/// With `β = 2 spacing² / a²` and `j = k - (N - 1)/2` (integers for odd `N`,
/// half-integers for even), `w_k = exp(-β j²)`: from the middle outwards each weight is
/// the previous one times `exp(-β (2|j| - 1))`, and each such ratio the previous times
/// `exp(-2β)`. All of them are powers of `e4 = exp(-β / 4)`, so one exponential serves
/// the quad instead of one per probe pair (they were 6 % of a Feline lookup's
/// instructions). `w_k` carries `e4`'s rounding to the power `4 j²` plus one rounding
/// per product: within `(4 j² + 2|j| + 4) ε` relative of its own exponential (tested),
/// 1e-14 at `N = 7`, 9e-13 at `N = 64`, against the `6e-8` of the `f32` result. The
/// weights lie in `[e^-2, 1]`, since `|d_k| <= a`.
fn gaussian_weights(plan: &FelinePlan, w: &mut [f64]) -> f64 {
    let n = w.len();
    let inv_a2 = 1.0 / f64::from(plan.major * plan.major);
    let sp = f64::from(plan.spacing);
    let e4 = (-0.5 * sp * sp * inv_a2).exp();
    let e1 = (e4 * e4) * (e4 * e4);
    let step = e1 * e1;
    // `n` odd: the middle probe `n / 2` weighs 1, the first ratio is `exp(-β)`; even:
    // the two middle probes `n / 2 - 1`, `n / 2` weigh `exp(-β / 4)`, the first ratio
    // is `exp(-2β)`. `lo`, `hi`: the middle probes, from which both halves grow.
    let hi = n / 2;
    let (mut wj, mut ratio, lo) = if n % 2 == 1 {
        (1.0, e1, hi)
    } else {
        (e4, step, hi - 1)
    };
    w[lo] = wj;
    w[hi] = wj;
    for i in 1..=(n - 1) / 2 {
        wj *= ratio;
        ratio *= step;
        w[hi + i] = wj;
        w[lo - i] = wj;
    }
    w.iter().sum()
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
        let sampler = bs.sampler();
        let Footprint::Jacobian(j) = fp else {
            return MipmapKernel::sample4(bs, s, t, fp, mask, c);
        };
        let e = j.ellipse();
        let plan = plan_of(
            &e,
            sampler.effective_max_anisotropy().min(MAX_PROBES as f32),
        );
        let choice = levels_for(bs, plan.lambda_base);
        let n = plan.probes;
        c.probes(u64::from(mask.count_ones()) * u64::from(n));
        let levels = LevelTaps::new(bs, choice);
        if n == 1 {
            return levels.sample4(sampler, s, t, mask, c);
        }
        let dir = bs.to_normalized(e.dir);
        let mut weights = [0.0f64; MAX_PROBES];
        let n_us = n as usize;
        let total = gaussian_weights(&plan, &mut weights[..n_us]);
        let mut d = [0.0f32; MAX_PROBES];
        for (k, d) in d[..n_us].iter_mut().enumerate() {
            *d = (k as f32 - (n - 1) as f32 * 0.5) * plan.spacing;
        }
        let probes = Probes {
            d: &d[..n_us],
            w: Some(&weights[..n_us]),
            total,
        };
        levels.sample_line(sampler, (s, t, mask), dir, &probes, c)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn gaussian_weights_match_the_exponentials() {
        let mut bits = crate::test_rng::xorshift32(0x9e37_79b9);
        let mut next = || f64::from(bits()) / f64::from(u32::MAX);
        for n in 1..=MAX_PROBES {
            for _ in 0..50 {
                let major = (1.0 + 64.0 * next()) as f32;
                let minor = (f64::from(major) * (0.02 + 0.98 * next())).max(1.0) as f32;
                let spacing = if n > 1 {
                    2.0 * (major - minor) / (n - 1) as f32
                } else {
                    0.0
                };
                let plan = FelinePlan {
                    probes: n as u32,
                    minor,
                    major,
                    lambda_base: 0.0,
                    spacing,
                };
                let mut w = [0.0f64; MAX_PROBES];
                let total = gaussian_weights(&plan, &mut w[..n]);
                let inv_a2 = 1.0 / f64::from(major * major);
                let mut sum = 0.0;
                for (k, &wk) in w[..n].iter().enumerate() {
                    let d = f64::from(k as f32 - (n - 1) as f32 * 0.5) * f64::from(spacing);
                    let want = (-2.0 * d * d * inv_a2).exp();
                    // `e4`'s rounding raised to the power `4 j²`, plus a rounding per
                    // product.
                    let j = (k as f64 - (n - 1) as f64 * 0.5).abs();
                    let bound = (4.0 * j * j + 2.0 * j + 4.0) * f64::EPSILON;
                    assert!(
                        (wk - want).abs() <= bound * want,
                        "n {n} k {k}: {wk} vs {want}"
                    );
                    assert!(wk == w[n - 1 - k], "symmetric");
                    sum += wk;
                }
                assert_eq!(total, sum, "summed in probe order");
            }
        }
    }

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
