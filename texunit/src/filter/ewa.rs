//! Elliptical weighted average (Greene & Heckbert 1986, Heckbert 1989): every texel
//! whose centre lies inside the footprint ellipse, weighted by a Gaussian of its
//! elliptical radius, on the level(s) chosen from the ellipse's minor axis: the
//! quality reference of the texture unit.
//!
//! Per quad, from the Jacobian's ellipse (semi-axes `a >= b`, base-level texels, the
//! image of the unit pixel disc):
//! 1. eccentricity clamp: `b = max(b, a / max_aniso)` (lengthens the minor axis, i.e.
//!    blurs, never shortens the major one);
//! 2. `lambda = log2(b)` (plus bias, clamped), levels by the sampler's mipmap mode
//!    (two levels blended for `LINEAR`);
//! 3. per level, the ellipse in that level's texels, convolved with a small
//!    reconstruction Gaussian (Heckbert's "higher quality" variant adds `I` to the
//!    covariance; we add [`RECONSTRUCTION`]` · I`, enough for the ellipse to always
//!    hold a texel centre, and much less blur on the minor axis);
//! 4. per lane, texels `(i, j)` with elliptical radius `r^2 = Q(i + 1/2 - u, j + 1/2 - v)
//!    < E^2` (`E` = [`EXTENT`] = 1.5: the Gaussian σ = 1/2 pixel cut at 3 σ) weigh
//!    `W(r^2) = (exp(-2 r^2) - exp(-2 E^2)) / (1 - exp(-2 E^2))`, from a
//!    [`WEIGHT_TABLE_SIZE`]-entry table; the result is `sum W texel / sum W` (in `f64`).
//!
//! Cost: each texel read is counted as a fetch; the bilinear unit is charged one tap
//! per four texels of a lane's loop (as a hardware EWA built on a bilinear engine
//! would pair them).
//!
//! The texel loop is bounded: the ellipse's bounding box is clamped to
//! [`MAX_RADIUS`] texels per side (reached only when the LOD clamps stop the level
//! from following the footprint, e.g. `max_lod = 0` under strong minification).

use std::sync::OnceLock;

use glam::{DVec4, Vec4};

use crate::address::BORDER;
use crate::counters::Counters;
use crate::filter::mipmap::MipmapKernel;
use crate::filter::{Footprint, QuadKernel};
use crate::format::Format;
use crate::lanes::for_live_lanes;
use crate::level::{Level, Texels};
use crate::lod::{final_lod, select_levels, Jacobian};
use crate::sampler::{Pipeline, Sampler};
use crate::texture::Texture;
use crate::unorm::texel_to_vec4_raw;

/// The EWA kernel ([`Pipeline::Ewa`]).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash)]
pub struct EwaKernel;

/// Entries of the Gaussian weight table, indexed by `floor(r^2 / EXTENT^2 * size)`.
pub const WEIGHT_TABLE_SIZE: usize = 256;

/// Where the Gaussian is cut, in elliptical radii (1 = the image of one pixel step):
/// the weight `exp(-2 r^2)` is a Gaussian of standard deviation 1/2 pixel, cut at
/// `r = 1.5`, i.e. 3 σ: the pixel filter of a Gaussian-filtered ground truth
/// (σ = 0.5 px truncated at 1.5 px). Heckbert's and pbrt's cut at `r = 1` (2 σ) drops
/// 14 % of the Gaussian's mass: on `plane` against that ground truth it measured
/// 32.8 dB, against 35.0 dB with this cut (and 38.8 dB with [`RECONSTRUCTION`] = 1/4
/// instead of Heckbert's 1).
pub const EXTENT: f32 = 1.5;

/// The reconstruction filter's covariance added to the footprint's, in texels² of the
/// level (Heckbert's "higher quality" EWA adds 1). With the cut at [`EXTENT`], any
/// ellipse then reaches at least `EXTENT * sqrt(RECONSTRUCTION)` texels from its centre,
/// and since every point is within `sqrt(1/2)` of a texel centre, `RECONSTRUCTION >=
/// 1/2 / EXTENT^2` guarantees a non-empty loop.
pub const RECONSTRUCTION: f64 = 0.25;

/// `EXTENT^2`: texels with `Q < EXTENT2` are inside.
const EXTENT2: f32 = EXTENT * EXTENT;

/// Half-width limit of the texel loop's bounding box, texels per side.
pub const MAX_RADIUS: f32 = 64.0;

/// `W(r^2) = (exp(-2 r^2) - exp(-2 E^2)) / (1 - exp(-2 E^2))`, `E` = [`EXTENT`], at the
/// centre of each table bin: `1` at the centre, `0` at the cut.
#[must_use]
pub fn weight_table() -> &'static [f32; WEIGHT_TABLE_SIZE] {
    static T: OnceLock<[f32; WEIGHT_TABLE_SIZE]> = OnceLock::new();
    T.get_or_init(|| {
        let e2 = f64::from(EXTENT2);
        let edge = (-2.0 * e2).exp();
        core::array::from_fn(|i| {
            let r2 = (i as f64 + 0.5) / WEIGHT_TABLE_SIZE as f64 * e2;
            (((-2.0 * r2).exp() - edge) / (1.0 - edge)) as f32
        })
    })
}

/// The conic of one level: `Q(x, y) = A x^2 + B x y + C y^2`, inside for `Q < EXTENT^2`, and
/// its bounding box half-widths.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Conic {
    /// Coefficient of `x^2`.
    pub a: f32,
    /// Coefficient of `x y`.
    pub b: f32,
    /// Coefficient of `y^2`.
    pub c: f32,
    /// Bounding-box half-width along x, texels.
    pub du: f32,
    /// Bounding-box half-width along y, texels.
    pub dv: f32,
}

/// The EWA parameters of one quad: the clamped ellipse and `lambda` before bias.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct EwaPlan {
    /// Covariance of the (clamped) footprint in base-level texels: `[xx, xy, yy]`.
    pub cov: [f64; 3],
    /// `log2` of the clamped minor semi-axis.
    pub lambda_base: f32,
}

/// Steps 1–2 of the module docs.
#[must_use]
pub fn ewa_plan(j: &Jacobian, max_aniso: f32) -> EwaPlan {
    let e = j.ellipse();
    let a = f64::from(e.major);
    let b = f64::from(e.minor).max(a / f64::from(max_aniso.max(1.0)));
    let (cx, cy) = (f64::from(e.dir.x), f64::from(e.dir.y));
    // R diag(a², b²) Rᵀ with R's first column the major direction.
    let (a2, b2) = (a * a, b * b);
    let cov = [
        a2 * cx * cx + b2 * cy * cy,
        (a2 - b2) * cx * cy,
        a2 * cy * cy + b2 * cx * cx,
    ];
    EwaPlan {
        cov: if cov.iter().all(|v| v.is_finite()) {
            cov
        } else {
            [0.0; 3]
        },
        lambda_base: (b as f32).log2(),
    }
}

/// Step 3: the conic of the plan on a level scaled by `(sx, sy)` from the base level.
#[must_use]
pub fn level_conic(plan: &EwaPlan, sx: f64, sy: f64) -> Conic {
    let xx = plan.cov[0] * sx * sx + RECONSTRUCTION;
    let xy = plan.cov[1] * sx * sy;
    let yy = plan.cov[2] * sy * sy + RECONSTRUCTION;
    let det = (xx * yy - xy * xy).max(1e-12);
    Conic {
        a: (yy / det) as f32,
        b: (-2.0 * xy / det) as f32,
        c: (xx / det) as f32,
        du: (xx.sqrt() as f32 * EXTENT).min(MAX_RADIUS),
        dv: (yy.sqrt() as f32 * EXTENT).min(MAX_RADIUS),
    }
}

/// Step 4 on one level for one lane centred at texel-space `(u, v)`; `fetch` returns
/// raw texel values (scaled by `scale` to linear) and counts.
#[inline]
fn ewa_lane(
    lvl: &Level,
    sampler: &Sampler,
    k: &Conic,
    u: f32,
    v: f32,
    mut fetch: impl FnMut(u32, u32) -> Vec4,
) -> (DVec4, f64) {
    let table = weight_table();
    let (ax, ay) = (lvl.axis_s(), lvl.axis_t());
    // Texel centres at i + 1/2: shift so they sit at integers.
    let (u, v) = (u - 0.5, v - 0.5);
    if !(u.is_finite() && v.is_finite()) {
        return (DVec4::ZERO, 0.0);
    }
    let (x0, x1) = ((u - k.du).ceil() as i64, (u + k.du).floor() as i64);
    let (y0, y1) = ((v - k.dv).ceil() as i64, (v + k.dv).floor() as i64);
    let mut acc = DVec4::ZERO;
    let mut total = 0.0f64;
    for y in y0..=y1 {
        let dy = (y as f64 - f64::from(v)) as f32;
        let ty = ay.wrap(sampler.wrap_t, y);
        for x in x0..=x1 {
            let dx = (x as f64 - f64::from(u)) as f32;
            let q = k.a * dx * dx + k.b * dx * dy + k.c * dy * dy;
            if q < EXTENT2 {
                let bin = (q * (WEIGHT_TABLE_SIZE as f32 / EXTENT2)) as usize;
                let w = table[bin.min(WEIGHT_TABLE_SIZE - 1)];
                let tx = ax.wrap(sampler.wrap_s, x);
                acc += fetch(tx, ty).as_dvec4() * f64::from(w);
                total += f64::from(w);
            }
        }
    }
    (acc, total)
}

/// EWA of four lanes on level `li`.
fn ewa_level4<C: Counters>(
    tex: &Texture,
    sampler: &Sampler,
    plan: &EwaPlan,
    li: u32,
    (s, t, mask): (Vec4, Vec4, u8),
    c: &mut C,
) -> [Vec4; 4] {
    let base = tex.level(sampler.base_level);
    let lvl = tex.level(li);
    let sx = f64::from(lvl.width()) / f64::from(base.width());
    let sy = f64::from(lvl.height()) / f64::from(base.height());
    let k = level_conic(plan, sx, sy);
    let (w, h) = (lvl.axis_s().size_f32(), lvl.axis_t().size_f32());
    let border = Vec4::from(sampler.border.rgba());
    let (s, t) = (s.to_array(), t.to_array());
    for_live_lanes(mask, |i| {
        let (u, v) = (s[i] * w, t[i] * h);
        let mut taps = 0u64;
        let (acc, total) = match (lvl.texels(), lvl.format()) {
            (Texels::Bytes(bytes), Format::Rgba8Unorm) => {
                let width = lvl.width();
                let border = border * 255.0;
                let (acc, total) = ewa_lane(lvl, sampler, &k, u, v, |x, y| {
                    taps += 1;
                    if x == BORDER || y == BORDER {
                        c.border(1);
                        border
                    } else {
                        c.texel(li, x, y);
                        texel_to_vec4_raw(Level::fetch_bytes(bytes, width, x, y))
                    }
                });
                (acc / 255.0, total)
            }
            _ => ewa_lane(lvl, sampler, &k, u, v, |x, y| {
                taps += 1;
                if x == BORDER || y == BORDER {
                    c.border(1);
                    border
                } else {
                    c.texel(li, x, y);
                    lvl.texel_linear(x, y)
                }
            }),
        };
        // The bilinear unit takes four texels per operation.
        c.taps(taps.div_ceil(4));
        if total > 0.0 {
            (acc / total).as_vec4()
        } else {
            Vec4::ZERO
        }
    })
}

impl QuadKernel for EwaKernel {
    const PIPELINE: Pipeline = Pipeline::Ewa;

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
        c.probes(u64::from(mask.count_ones()));
        let plan = ewa_plan(j, sampler.effective_max_anisotropy());
        let choice = select_levels(
            final_lod(plan.lambda_base, sampler),
            sampler,
            tex.level_count(),
        );
        let a = ewa_level4(tex, sampler, &plan, choice.lo, (s, t, mask), c);
        if !choice.blends() {
            return a;
        }
        let b = ewa_level4(tex, sampler, &plan, choice.hi, (s, t, mask), c);
        let w = choice.weight as f32 / (1u32 << choice.bits) as f32;
        for_live_lanes(mask, |i| a[i] + (b[i] - a[i]) * w)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn weight_table_is_a_normalised_gaussian() {
        let t = weight_table();
        assert!((t[0] - 1.0).abs() < 0.01 && t[0] < 1.0);
        assert!(t[WEIGHT_TABLE_SIZE - 1] > 0.0 && t[WEIGHT_TABLE_SIZE - 1] < 0.005);
        assert!(t.windows(2).all(|w| w[0] > w[1]));
        // Bin 128's centre is r² = (128.5 / 256) · 2.25; the weight is normalised to the
        // cut at r² = 2.25.
        let r2 = 128.5 / 256.0 * 2.25;
        let edge = (-2.0f64 * 2.25).exp();
        let want = ((-2.0f64 * r2).exp() - edge) / (1.0 - edge);
        assert!((f64::from(t[128]) - want).abs() < 1e-7);
    }

    #[test]
    fn plan_and_conic_closed_forms() {
        // Axis-aligned 8 x 1 footprint, limit 16: cov diag(64, 1), lambda 0.
        let p = ewa_plan(
            &Jacobian {
                ux: 8.0,
                vx: 0.0,
                uy: 0.0,
                vy: 1.0,
            },
            16.0,
        );
        assert!(
            (p.cov[0] - 64.0).abs() < 1e-9
                && p.cov[1].abs() < 1e-9
                && (p.cov[2] - 1.0).abs() < 1e-9
        );
        assert_eq!(p.lambda_base, 0.0);
        // Limit 4: minor raised to 2, lambda 1.
        let p = ewa_plan(
            &Jacobian {
                ux: 8.0,
                vx: 0.0,
                uy: 0.0,
                vy: 1.0,
            },
            4.0,
        );
        assert!((p.cov[2] - 4.0).abs() < 1e-9);
        assert_eq!(p.lambda_base, 1.0);
        // Conic at level 1 (scale 1/2): cov diag(16 + 1/4, 1 + 1/4) -> A = 4/65, C = 4/5;
        // the box reaches 1.5 radii.
        let k = level_conic(&p, 0.5, 0.5);
        assert!((k.a - 4.0 / 65.0).abs() < 1e-7 && k.b.abs() < 1e-7 && (k.c - 0.8).abs() < 1e-7);
        assert!((k.du - 1.5 * 16.25f32.sqrt()).abs() < 1e-5);
        assert!((k.dv - 1.5 * 1.25f32.sqrt()).abs() < 1e-5);
        // Zero Jacobian: the reconstruction filter alone, radius sqrt(1/4) = 1/2 texel,
        // cut at 0.75 texel: every point is within sqrt(1/2) < 0.75 of a texel centre.
        let p = ewa_plan(&Jacobian::default(), 16.0);
        let k = level_conic(&p, 1.0, 1.0);
        assert_eq!((k.a, k.b, k.c), (4.0, 0.0, 4.0));
        assert!(EXTENT * (RECONSTRUCTION as f32).sqrt() > 0.5f32.sqrt());
    }
}
