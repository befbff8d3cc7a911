//! Level of detail: from the quad's texture-coordinate derivatives to the footprint,
//! `lambda`, and the mip level(s) and blend weight (Vulkan "Scale Factor Operation",
//! "LOD Operation", "Image Level(s) Selection").

use glam::Vec2;

use crate::quad::{QuadCoords, LANE_BL, LANE_TL, LANE_TR};

#[cfg(all(
    target_arch = "x86_64",
    target_feature = "avx2",
    target_feature = "fma"
))]
#[path = "lod_avx2.rs"]
mod avx2;
use crate::sampler::{LodFormula, MipmapMode, Sampler};

/// The Jacobian of the texel-space coordinates `(u, v)` with respect to the screen,
/// in base-level texels per pixel: `ux = du/dx`, `vx = dv/dx`, `uy = du/dy`, `vy = dv/dy`.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Jacobian {
    /// `du/dx`.
    pub ux: f32,
    /// `dv/dx`.
    pub vx: f32,
    /// `du/dy`.
    pub uy: f32,
    /// `dv/dy`.
    pub vy: f32,
}

/// The singular-value decomposition of a [`Jacobian`]: the footprint ellipse (image of
/// the unit pixel disc) has semi-axes `major >= minor >= 0` texels, the major one along
/// the unit texel-space vector `dir`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Ellipse {
    /// Major semi-axis (largest singular value), texels.
    pub major: f32,
    /// Minor semi-axis (smallest singular value), texels.
    pub minor: f32,
    /// Unit direction of the major axis in texel space (`(1, 0)` when circular).
    pub dir: Vec2,
}

impl Jacobian {
    /// Coarse derivatives of quad `q` (`TR - TL`, `BL - TL`) on a `width x height` level.
    #[inline]
    #[must_use]
    pub fn coarse(q: &QuadCoords, width: f32, height: f32) -> Self {
        Self::from_gradients(
            [q.s[LANE_TR] - q.s[LANE_TL], q.t[LANE_TR] - q.t[LANE_TL]],
            [q.s[LANE_BL] - q.s[LANE_TL], q.t[LANE_BL] - q.t[LANE_TL]],
            width,
            height,
        )
    }

    /// From explicit gradients `d(s, t)/dx` and `d(s, t)/dy` (normalized coordinates)
    /// on a `width x height` level.
    #[inline]
    #[must_use]
    pub fn from_gradients(ddx: [f32; 2], ddy: [f32; 2], width: f32, height: f32) -> Self {
        Self {
            ux: ddx[0] * width,
            vx: ddx[1] * height,
            uy: ddy[0] * width,
            vy: ddy[1] * height,
        }
    }

    /// The scale factors `(rho_x, rho_y)` of `formula` (for `Exact`, the ellipse's
    /// `(major, minor)`, which is not per screen axis).
    #[inline]
    #[must_use]
    pub fn scale_factors(&self, formula: LodFormula) -> (f32, f32) {
        match formula {
            LodFormula::Length => (
                hypot(self.ux, self.vx).max(0.0),
                hypot(self.uy, self.vy).max(0.0),
            ),
            LodFormula::MaxAbs => (
                self.ux.abs().max(self.vx.abs()),
                self.uy.abs().max(self.vy.abs()),
            ),
            LodFormula::Exact => {
                let e = self.ellipse();
                (e.major, e.minor)
            }
        }
    }

    /// `rho = max(rho_x, rho_y)` of `formula`: the isotropic scale factor.
    #[inline]
    #[must_use]
    pub fn rho(&self, formula: LodFormula) -> f32 {
        if formula == LodFormula::Length {
            if let Some(m) = self.larger_length_sq() {
                // `max(hypot(a, b), hypot(c, d))` with one root: the square root and the
                // rounding to `f32` are monotonic, so the larger of the two rounded roots
                // is the rounded root of the larger sum (bit-identical, tested).
                return m.sqrt() as f32;
            }
        }
        let (x, y) = self.scale_factors(formula);
        x.max(y)
    }

    /// `log2(rho)` of `formula`: the isotropic `lambda_base`. For `Length` with finite,
    /// not all zero derivatives it is `log2` of the larger squared length, halved, in
    /// `f64` ([`log2_f64`]) and rounded once: no square root, no libm call, and closer to
    /// `log2` of the exact `rho` than `rho(formula).log2()`, which rounds `rho` to `f32`
    /// first (up to 8.6e-8 off; this is within 3e-10 plus the final rounding, tested).
    /// Every other case is `rho(formula).log2()`.
    #[inline]
    #[must_use]
    pub fn lambda(&self, formula: LodFormula) -> f32 {
        if formula == LodFormula::Length {
            // Squares of `f32` values are exact and normal in `f64` (at least 2^-298):
            // only an all-zero Jacobian reaches `log2(0)`.
            if let Some(m) = self.larger_length_sq().filter(|&m| m > 0.0) {
                return (0.5 * log2_f64(m)) as f32;
            }
        }
        self.rho(formula).log2()
    }

    /// `[a.lambda(formula), b.lambda(formula)]`, bit for bit: for `Length` on AVX2
    /// builds the two in one register (`lod_avx2.rs`), else one after the other.
    #[inline(always)]
    #[must_use]
    pub fn lambda_pair(a: &Self, b: &Self, formula: LodFormula) -> [f32; 2] {
        #[cfg(all(
            target_arch = "x86_64",
            target_feature = "avx2",
            target_feature = "fma"
        ))]
        if formula == LodFormula::Length {
            if let Some(l) = avx2::lambda_length_pair(a, b) {
                return l;
            }
        }
        [a.lambda(formula), b.lambda(formula)]
    }

    /// `max(ux² + vx², uy² + vy²)` in `f64` (the squares exact) when all four
    /// derivatives are finite: the `Length` formula's `rho²`, shared by [`Self::rho`]
    /// and [`Self::lambda`].
    #[inline(always)]
    fn larger_length_sq(&self) -> Option<f64> {
        let (a, b, c, d) = (self.ux, self.vx, self.uy, self.vy);
        (a.is_finite() && b.is_finite() && c.is_finite() && d.is_finite()).then(|| {
            let (a, b, c, d) = (f64::from(a), f64::from(b), f64::from(c), f64::from(d));
            (a * a + b * b).max(c * c + d * d)
        })
    }

    /// The footprint ellipse (singular values in `f64`, so a nearly singular Jacobian
    /// keeps an accurate minor axis: `minor = |det| / major`).
    #[must_use]
    pub fn ellipse(&self) -> Ellipse {
        let (a, b, c, d) = (
            f64::from(self.ux),
            f64::from(self.uy),
            f64::from(self.vx),
            f64::from(self.vy),
        );
        // J Jᵀ = [[p, q], [q, r]] in texel space.
        let p = a * a + b * b;
        let r = c * c + d * d;
        let q = a * c + b * d;
        let sum = p + r;
        let det = (a * d - b * c).abs();
        let disc = ((p - r) * (p - r) + 4.0 * q * q).sqrt();
        let major2 = 0.5 * (sum + disc);
        let major = major2.sqrt();
        let minor = if major > 0.0 { det / major } else { 0.0 };
        Ellipse {
            major: major as f32,
            minor: (minor as f32).min(major as f32),
            dir: major_dir(p - r, 2.0 * q, disc),
        }
    }
}

/// The unit major-axis direction `(cos θ, sin θ)`, `θ = atan2(sin2, cos2) / 2`, of a
/// footprint with `cos2 = p - r`, `sin2 = 2q` and `disc = hypot(cos2, sin2)`, by the
/// half-angle formulas instead of `atan2`, `cos` and `sin` (three libm calls per lookup
/// for Feline and EWA): `cos θ = √((1 + c) / 2)` for `c = cos2 / disc >= 0`, else `|sin
/// θ| = √((1 - c) / 2)`, the other from `sin 2θ = 2 sin θ cos θ`, so neither is found by
/// cancellation. Equal to the trigonometric form within 2 ulp of `f32` (tested); `θ`'s
/// range `(-π/2, π/2]` is kept (`cos θ >= 0`), and `(1, 0)` when the footprint is
/// circular or not finite.
#[inline]
#[must_use]
fn major_dir(cos2: f64, sin2: f64, disc: f64) -> Vec2 {
    if !(disc > 0.0 && disc.is_finite()) {
        return Vec2::X;
    }
    let (c, s) = (cos2 / disc, sin2 / disc);
    let (x, y) = if c >= 0.0 {
        let x = (0.5 * (1.0 + c)).sqrt();
        (x, s / (2.0 * x))
    } else {
        // `θ` near ±π/2: `atan2` gives `+π/2` for `sin2 = +0` and `-π/2` for `-0`.
        let y = (0.5 * (1.0 - c)).sqrt().copysign(s);
        (s / (2.0 * y), y)
    };
    Vec2::new(x as f32, y as f32)
}

/// `√½`'s bits: [`log2_f64`]'s offset of the exponent step.
pub(crate) const SQRT_HALF_BITS: u64 = 0x3FE6_A09E_667F_3BCD;

/// [`log2_f64`]'s polynomial `q`, constant term first.
pub(crate) const LOG2_COEFFS: [f64; 11] = [
    1.442_695_046_054_079,
    -0.721_347_503_099_87,
    0.480_897_307_750_621_23,
    -0.360_674_908_564_526,
    0.288_598_353_320_838_1,
    -0.240_460_312_731_930_66,
    0.204_713_316_954_929_48,
    -0.178_783_367_817_338_06,
    0.173_898_803_993_543_18,
    -0.170_492_244_474_100_94,
    0.095_210_587_500_401_01,
];

/// `log2(x)` of a positive, finite, normal `x`, within 3e-10 (tested), inline and
/// short in latency (the libm call and `rho`'s square root in front of it were on the
/// critical path of every isotropic lookup).
///
/// `x = 2^k · m` with `m` in `[√½, √2)`, from the bits: offsetting them by `√½`'s puts
/// the exponent step where `m` crosses `√2`. Then `log2 m = r · q(r)`, `r = m - 1` in
/// `[-0.293, 0.414]`, `q` a degree-10 polynomial fitted to `log2(1 + r) / r` on that
/// interval (weighted least squares on Chebyshev nodes; its error there is 1.8e-10,
/// measured against 40-digit `log2` on 20,001 points). `q` is evaluated by Estrin's
/// scheme with fused multiply-adds: a chain of five instead of Horner's ten.
#[inline(always)]
#[must_use]
pub(crate) fn log2_f64(x: f64) -> f64 {
    debug_assert!(x.is_normal() && x > 0.0);
    let bits = x.to_bits();
    let k = (bits.wrapping_sub(SQRT_HALF_BITS) as i64) >> 52;
    let r = f64::from_bits(bits.wrapping_sub((k << 52) as u64)) - 1.0;
    let r2 = r * r;
    let r4 = r2 * r2;
    let r8 = r4 * r4;
    let p = |i: usize| LOG2_COEFFS[i + 1].mul_add(r, LOG2_COEFFS[i]);
    let q0 = r2.mul_add(p(2), p(0));
    let q1 = r2.mul_add(p(6), p(4));
    let q2 = r2.mul_add(LOG2_COEFFS[10], p(8));
    let q = r8.mul_add(q2, r4.mul_add(q1, q0));
    r.mul_add(q, k as f64)
}

/// `x.log2()` through [`log2_f64`] for positive normal `x` (the value exact in `f64`,
/// one rounding back: within 1.8e-10 plus half an ulp, so almost always the correctly
/// rounded `log2`, as libm's); zero, subnormals, negatives, infinities and NaN go to
/// [`f32::log2`].
#[inline(always)]
#[must_use]
pub(crate) fn log2_f32(x: f32) -> f32 {
    if x.is_normal() && x > 0.0 {
        log2_f64(f64::from(x)) as f32
    } else {
        x.log2()
    }
}

/// `x.hypot(y)` without the libm call for finite inputs: the squares are exact in
/// `f64`, summed and rooted there and rounded once to `f32`, which is how glibc (2.35
/// and later, the `hypotf@@GLIBC_2.35` symbol) computes `hypotf`; so on glibc this is
/// bit-identical to [`f32::hypot`] (tested), and within an ulp of the correctly
/// rounded value anywhere. Infinities and NaN go to [`f32::hypot`].
#[inline]
#[must_use]
pub(crate) fn hypot(x: f32, y: f32) -> f32 {
    if x.is_finite() && y.is_finite() {
        let (x, y) = (f64::from(x), f64::from(y));
        (x * x + y * y).sqrt() as f32
    } else {
        x.hypot(y)
    }
}

/// The anisotropic footprint of the spec (`eta`, `N`, `lambda_base`) and the probe axis.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Anisotropy {
    /// `rho_max`, texels.
    pub rho_max: f32,
    /// `rho_min`, texels.
    pub rho_min: f32,
    /// `eta = min(rho_max / rho_min, max_aniso)`, further limited to `max(rho_max, 1)`
    /// so the probes never shrink the minor axis below one texel (the spec allows a
    /// smaller `eta` "whenever the footprint is small").
    pub eta: f32,
    /// Probe count `N = ceil(eta)` (at least 1).
    pub probes: u32,
    /// `log2(rho_max / eta)` before bias and clamps.
    pub lambda_base: f32,
    /// The probe line: its full extent in texels (the major derivative for `Length`
    /// and `MaxAbs`, the ellipse's major diameter for `Exact`); probes sit at
    /// `(i / (N + 1) - 1/2) * axis`, `i = 1..=N`.
    pub axis: Vec2,
}

/// The spec-style anisotropic footprint of `j` with `formula`, up to `max_aniso`.
///
/// Degenerate cases as the spec says: `rho_max = rho_min = 0` gives `eta = 1`;
/// `rho_min = 0 < rho_max` gives `eta = max_aniso` (then limited as [`Anisotropy::eta`]
/// says).
#[must_use]
pub fn anisotropy(j: &Jacobian, formula: LodFormula, max_aniso: f32) -> Anisotropy {
    let (rho_max, rho_min, axis) = match formula {
        LodFormula::Exact => {
            let e = j.ellipse();
            (e.major, e.minor, e.dir * (2.0 * e.major))
        }
        f => {
            let (x, y) = j.scale_factors(f);
            if x > y {
                (x, y, Vec2::new(j.ux, j.vx))
            } else {
                (y, x, Vec2::new(j.uy, j.vy))
            }
        }
    };
    let ratio = if rho_max == 0.0 {
        1.0
    } else if rho_min == 0.0 {
        max_aniso
    } else {
        rho_max / rho_min
    };
    let eta = if ratio.is_nan() {
        1.0
    } else {
        ratio.min(max_aniso).min(rho_max.max(1.0)).max(1.0)
    };
    Anisotropy {
        rho_max,
        rho_min,
        eta,
        probes: eta.ceil() as u32,
        lambda_base: log2_f32(rho_max / eta),
        axis,
    }
}

/// `lambda = clamp(lambda_base + bias, min_lod, max_lod)` (NaN gives `min_lod`).
#[inline]
#[must_use]
pub fn final_lod(lambda_base: f32, sampler: &Sampler) -> f32 {
    // The clamps do not depend on the texture's levels.
    LevelSelector::new(sampler, 1).final_lod(lambda_base)
}

/// The mip level(s) of one lookup and the blend between them.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct LevelChoice {
    /// Magnified (`lambda <= 0`): the mag filter at the base level.
    pub magnified: bool,
    /// The first (finer) level.
    pub lo: u32,
    /// The second level (equal to `lo` when only one level is read).
    pub hi: u32,
    /// Weight of `hi` in units of `2^-bits`, `0..2^bits` (`0` when one level is read).
    pub weight: u32,
    /// Fraction bits of `weight`.
    pub bits: u8,
}

impl LevelChoice {
    /// Whether two levels are blended.
    #[inline]
    #[must_use]
    pub const fn blends(&self) -> bool {
        self.weight != 0
    }

    /// The weight of `hi` as a fraction, `weight · 2^-bits`: exact (`weight < 2^bits`
    /// and `bits` at most [`MAX_MIPMAP_BITS`](crate::sampler::MAX_MIPMAP_BITS), so both
    /// factors and the product are exact `f32`), by a multiply instead of a division.
    #[inline]
    #[must_use]
    pub fn hi_weight(&self) -> f32 {
        self.weight as f32 * f32::from_bits((127 - u32::from(self.bits)) << 23)
    }
}

/// Levels for `lambda` (already biased and clamped) on a texture of `levels` levels:
/// [`LevelSelector::select`] of the sampler on those levels.
#[inline]
#[must_use]
pub fn select_levels(lambda: f32, sampler: &Sampler, levels: u32) -> LevelChoice {
    LevelSelector::new(sampler, levels).select(lambda)
}

/// The sampler's part of a lookup's level choice on a texture, read once: a bound
/// sampler makes one per draw and every lookup of the draw chooses its levels with it
/// ([`final_lod`] and [`select_levels`] make one per call). Per lookup that leaves the
/// arithmetic on `lambda`; the sampler's fields, the NaN-safe bias and the level
/// bounds are not looked up again.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct LevelSelector {
    /// The effective LOD bias.
    bias: f32,
    /// `min_lod`.
    min_lod: f32,
    /// `max(max_lod, min_lod)`.
    max_lod: f32,
    /// The base level (clamped to the last).
    base: u32,
    /// The last level.
    last: u32,
    /// `last - base` as `f32`.
    q: f32,
    /// `2^bits` as `f32`.
    one: f32,
    /// The mipmap precision bits.
    bits: u8,
    /// The mipmap mode.
    mode: MipmapMode,
}

impl LevelSelector {
    /// For `sampler` on a texture of `levels` levels.
    #[must_use]
    pub fn new(sampler: &Sampler, levels: u32) -> Self {
        let last = levels.saturating_sub(1);
        let base = sampler.base_level.min(last);
        let bits = sampler.effective_mipmap_bits();
        Self {
            bias: sampler.effective_lod_bias(),
            min_lod: sampler.min_lod,
            max_lod: sampler.max_lod.max(sampler.min_lod),
            base,
            last,
            q: (last - base) as f32,
            one: (1u32 << bits) as f32,
            bits,
            mode: sampler.mipmap_mode,
        }
    }

    /// The levels of a lookup with `lambda_base` (before bias and clamps).
    #[inline(always)]
    #[must_use]
    pub fn choose(&self, lambda_base: f32) -> LevelChoice {
        self.select(self.final_lod(lambda_base))
    }

    /// `lambda = clamp(lambda_base + bias, min_lod, max_lod)` (NaN gives `min_lod`).
    #[inline(always)]
    #[must_use]
    pub fn final_lod(&self, lambda_base: f32) -> f32 {
        let l = lambda_base + self.bias;
        if l.is_nan() {
            self.min_lod
        } else {
            l.max(self.min_lod).min(self.max_lod)
        }
    }

    /// Levels for `lambda` (already biased and clamped).
    ///
    /// `d' = base + clamp(lambda, 0, q)` with `q` the last level above the base;
    /// `Nearest`: `d = ceil(d' + 1/2) - 1`; `Linear`: `floor(d')` and the next level,
    /// weighted by `frac(d')` truncated to `mipmap_bits`; `None`: the base level.
    #[inline(always)]
    #[must_use]
    pub fn select(&self, lambda: f32) -> LevelChoice {
        let one = |level| LevelChoice {
            magnified: false,
            lo: level,
            hi: level,
            weight: 0,
            bits: self.bits,
        };
        if lambda.is_nan() || lambda <= 0.0 {
            return LevelChoice {
                magnified: true,
                ..one(self.base)
            };
        }
        let d = lambda.min(self.q);
        match self.mode {
            MipmapMode::None => one(self.base),
            MipmapMode::Nearest => {
                let n = ((d + 0.5).ceil() - 1.0).max(0.0) as u32;
                one(self.base + n.min(self.last - self.base))
            }
            MipmapMode::Linear => {
                let lo = d.floor();
                let frac = d - lo;
                let lo = self.base + lo as u32;
                let weight = (frac * self.one) as u32;
                if lo >= self.last || weight == 0 {
                    one(lo.min(self.last))
                } else {
                    LevelChoice {
                        magnified: false,
                        lo,
                        hi: lo + 1,
                        weight,
                        bits: self.bits,
                    }
                }
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::sampler::Wrap;

    fn jac(ux: f32, vx: f32, uy: f32, vy: f32) -> Jacobian {
        Jacobian { ux, vx, uy, vy }
    }

    /// A 64-bit xorshift stream from `seed` (non-zero), 32 bits per call.
    fn xorshift64(mut seed: u64) -> impl FnMut() -> u32 {
        move || {
            seed ^= seed << 13;
            seed ^= seed >> 7;
            seed ^= seed << 17;
            seed as u32
        }
    }

    /// A random Jacobian from `bits`: any `f32` bit patterns (NaN, infinities and
    /// subnormals included) when `raw`, else uniform in `±range / 2`.
    fn random_jac(bits: &mut impl FnMut() -> u32, raw: bool, range: f32) -> Jacobian {
        let mut v = || {
            let b = bits();
            if raw {
                f32::from_bits(b)
            } else {
                (b as f32 / u32::MAX as f32 - 0.5) * range
            }
        };
        jac(v(), v(), v(), v())
    }

    #[test]
    fn length_rho_is_the_larger_scale_factor_bit_for_bit() {
        let mut bits = xorshift64(0x9e37_79b9_7f4a_7c15);
        for i in 0..400_000 {
            let j = random_jac(&mut bits, i % 2 == 0, 2048.0);
            let (x, y) = j.scale_factors(LodFormula::Length);
            let (got, want) = (j.rho(LodFormula::Length), x.max(y));
            assert!(
                got.to_bits() == want.to_bits() || (got.is_nan() && want.is_nan()),
                "{j:?}"
            );
        }
    }

    #[test]
    fn log2_f64_is_within_its_bound() {
        let mut bits = xorshift64(0x6a09_e667_f3bc_c909);
        let mut worst = 0f64;
        for i in 0..1_000_000u64 {
            // Random bit patterns over every binade a squared `f32` reaches, and
            // values around the range boundaries (`√2`, powers of two).
            let x = match i % 3 {
                0 => f64::from_bits((u64::from(bits()) << 32 | u64::from(bits())) % (1 << 62))
                    .max(f64::MIN_POSITIVE),
                1 => {
                    std::f64::consts::SQRT_2
                        * 2f64.powi((i % 200) as i32 - 100)
                        * (1.0 + (f64::from(bits()) - 2e9) * 1e-19)
                }
                _ => 2f64.powi((i % 600) as i32 - 300) * (1.0 + f64::from(bits()) * 1e-18),
            };
            if !x.is_normal() {
                continue;
            }
            let err = (log2_f64(x) - x.log2()).abs();
            worst = worst.max(err);
        }
        assert!(worst < 3e-10, "worst {worst:e}");
        // Exact at powers of two (`t = 0`).
        for k in -1000..1000 {
            assert_eq!(log2_f64(2f64.powi(k)), f64::from(k));
        }
    }

    #[test]
    fn log2_f32_matches_libm_within_an_ulp() {
        let mut bits = xorshift64(0xbb67_ae85_84ca_a73b);
        let (mut same, mut n) = (0u32, 0u32);
        for _ in 0..1_000_000 {
            let x = f32::from_bits(bits() & 0x7fff_ffff);
            let (got, want) = (log2_f32(x), x.log2());
            if !x.is_normal() {
                assert!(got.to_bits() == want.to_bits() || (got.is_nan() && want.is_nan()));
                continue;
            }
            let ulp = f32::from_bits(want.abs().to_bits() + 1) - want.abs();
            assert!((got - want).abs() <= ulp, "{x:e}: {got} vs {want}");
            n += 1;
            same += u32::from(got == want);
        }
        assert!(f64::from(same) > 0.999 * f64::from(n), "{same} of {n}");
        assert_eq!(log2_f32(-1.0).to_bits(), (-1f32).log2().to_bits());
    }

    #[test]
    fn lambda_pairs_equal_two_lambdas_bit_for_bit() {
        let mut bits = xorshift64(0x9b05_688c_2b3e_6c1f);
        let specials = [
            0.0,
            -0.0,
            f32::INFINITY,
            f32::NAN,
            f32::MIN_POSITIVE,
            1e-45,
            3e38,
        ];
        // How often the vector form answered (else both sides are the scalar path); a
        // cell, as only builds with the vector form count.
        let vector = core::cell::Cell::new(0u32);
        for i in 0..300_000u32 {
            let mut j = || match i % 5 {
                // Random bit patterns (every exponent, subnormals, NaN, infinities).
                0 => jac(
                    f32::from_bits(bits()),
                    f32::from_bits(bits()),
                    f32::from_bits(bits()),
                    f32::from_bits(bits()),
                ),
                // A special value among ordinary derivatives.
                1 => {
                    let mut v = [0.5f32, -2.0, 3.0, 0.25].map(|x| x * (bits() % 97) as f32);
                    v[(bits() % 4) as usize] = specials[(bits() % 7) as usize];
                    jac(v[0], v[1], v[2], v[3])
                }
                _ => random_jac(&mut bits, i % 2 == 0, 4096.0),
            };
            let (a, b) = (j(), j());
            for formula in [LodFormula::Length, LodFormula::MaxAbs, LodFormula::Exact] {
                let got = Jacobian::lambda_pair(&a, &b, formula);
                let want = [a.lambda(formula), b.lambda(formula)];
                assert_eq!(
                    got.map(f32::to_bits),
                    want.map(f32::to_bits),
                    "{a:?} {b:?} {formula:?}"
                );
            }
            #[cfg(all(
                target_arch = "x86_64",
                target_feature = "avx2",
                target_feature = "fma"
            ))]
            {
                vector.set(vector.get() + u32::from(avx2::lambda_length_pair(&a, &b).is_some()));
            }
        }
        // The ordinary derivatives (three cases in five) reach the vector form.
        if cfg!(all(
            target_arch = "x86_64",
            target_feature = "avx2",
            target_feature = "fma"
        )) {
            assert!(vector.get() > 150_000, "{}", vector.get());
        }
    }

    #[test]
    fn hi_weight_is_the_exact_fraction() {
        for bits in 0..=crate::sampler::MAX_MIPMAP_BITS {
            for weight in 0..1u32 << bits {
                let c = LevelChoice {
                    magnified: false,
                    lo: 0,
                    hi: 1,
                    weight,
                    bits,
                };
                let want = weight as f32 / (1u32 << bits) as f32;
                assert_eq!(c.hi_weight().to_bits(), want.to_bits(), "{weight}/2^{bits}");
            }
        }
    }

    #[test]
    fn lambda_is_log2_of_rho_rounded_once() {
        let mut bits = xorshift64(0x510e_527f_ade6_82d1);
        let (mut same, mut n) = (0u32, 0u32);
        for i in 0..400_000 {
            let j = random_jac(&mut bits, i % 2 == 0, 2048.0);
            let got = j.lambda(LodFormula::Length);
            let old = j.rho(LodFormula::Length).log2();
            let (a, b, c, d) = (
                f64::from(j.ux),
                f64::from(j.vx),
                f64::from(j.uy),
                f64::from(j.vy),
            );
            let m = (a * a + b * b).max(c * c + d * d);
            let finite = [j.ux, j.vx, j.uy, j.vy].iter().all(|v| v.is_finite());
            if !finite || m == 0.0 {
                // Infinite, NaN and all-zero Jacobians take `rho().log2()` itself.
                assert!(got.to_bits() == old.to_bits() || (got.is_nan() && old.is_nan()));
                continue;
            }
            let exact = 0.5 * m.log2();
            // Rounded once: within half an ulp of the exact value plus the 3e-10 of
            // `log2_f64`.
            let ulp = f64::from(f32::from_bits(got.abs().to_bits() + 1) - got.abs());
            assert!(
                (f64::from(got) - exact).abs() <= 0.5 * ulp + 3e-10,
                "{j:?}: {got} vs {exact}"
            );
            // And the old path's double rounding stays within 8.6e-8 + its ulp while
            // `rho` is a normal `f32` (a subnormal or infinite `rho` loses more; this
            // path does not round `rho`).
            if j.rho(LodFormula::Length).is_normal() {
                assert!((f64::from(old) - exact).abs() <= 8.6e-8 + ulp, "{j:?}");
            }
            n += 1;
            same += u32::from(got == old);
        }
        // Mostly the very same `f32`.
        assert!(f64::from(same) > 0.9 * f64::from(n), "{same} of {n}");
    }

    #[test]
    fn hypot_matches_libm() {
        let mut bits = xorshift64(0x2545_f491_4f6c_dd1d);
        let check = |x: f32, y: f32| {
            let (got, want) = (hypot(x, y), x.hypot(y));
            if cfg!(all(target_os = "linux", target_env = "gnu")) {
                assert_eq!(got.to_bits(), want.to_bits(), "hypot({x:e}, {y:e})");
            } else {
                assert!(got.to_bits().abs_diff(want.to_bits()) <= 1 || got == want);
            }
        };
        for _ in 0..2_000_000 {
            // Random bit patterns (every exponent, subnormals included)...
            let (x, y) = (f32::from_bits(bits()), f32::from_bits(bits()));
            check(x, y);
            // ... and derivative-like magnitudes.
            let (a, b) = (bits() as f32 / 2e5, (bits() >> 8) as f32 / 3e4);
            check(a, -b);
        }
        for (x, y) in [
            (0.0, 0.0),
            (-0.0, 0.0),
            (3.0, 4.0),
            (f32::MAX, f32::MAX),
            (f32::MIN_POSITIVE, 1e-45),
            (f32::INFINITY, f32::NAN),
            (f32::NAN, 1.0),
            (f32::NEG_INFINITY, 0.0),
        ] {
            check(x, y);
        }
    }

    #[test]
    fn coarse_uses_tl_tr_bl() {
        let q = QuadCoords {
            s: [0.0, 0.25, 0.5, 100.0],
            t: [0.0, 0.125, 0.75, -100.0],
        };
        let j = Jacobian::coarse(&q, 16.0, 8.0);
        assert_eq!(j, jac(4.0, 1.0, 8.0, 6.0));
        // rho = max(sqrt(17), sqrt(100)) = 10.
        assert_eq!(j.rho(LodFormula::Length), 10.0);
        assert_eq!(j.rho(LodFormula::MaxAbs), 8.0);
    }

    #[test]
    fn lambda_doubles_with_uv_scale() {
        // Scaling uv by 2 adds exactly 1 to lambda, for every formula.
        for formula in [LodFormula::Length, LodFormula::MaxAbs, LodFormula::Exact] {
            for j in [
                jac(3.0, 0.5, -0.25, 2.0),
                jac(1.0, 0.0, 0.0, 1.0),
                jac(0.1, 7.0, 2.0, -0.3),
            ] {
                let j2 = jac(2.0 * j.ux, 2.0 * j.vx, 2.0 * j.uy, 2.0 * j.vy);
                let l1 = j.rho(formula).log2();
                let l2 = j2.rho(formula).log2();
                assert!((l2 - l1 - 1.0).abs() < 1e-6, "{formula:?} {j:?}");
            }
        }
    }

    #[test]
    fn major_dir_is_the_trigonometric_half_angle() {
        let mut bits = xorshift64(0x3c6e_f372_fe94_f82b);
        let mut worst = 0u32;
        for i in 0..400_000 {
            let mut j = random_jac(&mut bits, i % 4 == 0, 64.0);
            if i % 8 == 1 {
                // Nearly circular and nearly degenerate footprints.
                j.vy = j.ux;
                j.uy = -j.vx * (1.0 + 1e-6 * (bits() as f32 / u32::MAX as f32 - 0.5) * 64.0);
            }
            let (a, b, c, d) = (
                f64::from(j.ux),
                f64::from(j.uy),
                f64::from(j.vx),
                f64::from(j.vy),
            );
            let (p, r, q) = (a * a + b * b, c * c + d * d, a * c + b * d);
            let theta = 0.5 * (2.0 * q).atan2(p - r);
            let want = if theta.is_finite() {
                Vec2::new(theta.cos() as f32, theta.sin() as f32)
            } else {
                Vec2::X
            };
            let got = j.ellipse().dir;
            let disc = ((p - r) * (p - r) + 4.0 * q * q).sqrt();
            if !(disc > 0.0 && disc.is_finite()) {
                assert_eq!(got, Vec2::X, "{j:?}");
                continue;
            }
            let ulps = |g: f32, w: f32| {
                let k = |x: f32| {
                    let b = x.to_bits() as i32;
                    if b < 0 {
                        i32::MIN - b
                    } else {
                        b
                    }
                };
                (k(g) - k(w)).unsigned_abs()
            };
            // Components within 2 ulp, or within 1e-7 absolute near zero.
            for (g, w) in [(got.x, want.x), (got.y, want.y)] {
                if (g - w).abs() > 1e-7 {
                    let u = ulps(g, w);
                    assert!(u <= 2, "{j:?}: {got} vs {want}");
                    worst = worst.max(u);
                }
            }
            assert!((got.length() - 1.0).abs() < 1e-6);
            assert!(got.x >= 0.0);
        }
        assert!(worst <= 2);
    }

    #[test]
    fn ellipse_closed_forms() {
        // Axis-aligned: semi-axes are the derivative lengths.
        let e = jac(4.0, 0.0, 0.0, 1.0).ellipse();
        assert_eq!((e.major, e.minor), (4.0, 1.0));
        assert!((e.dir - Vec2::X).length() < 1e-6 || (e.dir + Vec2::X).length() < 1e-6);
        // A rotation by 30 degrees of diag(3, 0.5).
        let (c, s) = (30f32.to_radians().cos(), 30f32.to_radians().sin());
        let e = jac(3.0 * c, 3.0 * s, -0.5 * s, 0.5 * c).ellipse();
        assert!((e.major - 3.0).abs() < 1e-5 && (e.minor - 0.5).abs() < 1e-5);
        assert!((e.dir.x.abs() - c).abs() < 1e-5 && (e.dir.y.abs() - s).abs() < 1e-5);
        // Shear: J = [[1, 1], [0, 1]] has singular values golden ratio and its inverse.
        let phi = (1.0 + 5f32.sqrt()) / 2.0;
        let e = jac(1.0, 0.0, 1.0, 1.0).ellipse();
        assert!((e.major - phi).abs() < 1e-5 && (e.minor - 1.0 / phi).abs() < 1e-5);
        // Exact never exceeds Length and at least MaxAbs per the spec's bounds.
        let j = jac(0.3, -2.0, 1.5, 0.7);
        let e = j.ellipse();
        assert!(e.major >= j.rho(LodFormula::MaxAbs) - 1e-6);
        assert!(e.major <= 2f32.sqrt() * (0.3 + 2.0 + 1.5 + 0.7));
        // Singular: minor 0.
        let e = jac(2.0, 1.0, 4.0, 2.0).ellipse();
        assert_eq!(e.minor, 0.0);
        assert_eq!(jac(0.0, 0.0, 0.0, 0.0).ellipse().major, 0.0);
    }

    #[test]
    fn anisotropy_rules() {
        // 8:1 footprint, limit 16: eta 8, N 8, lambda_base = log2(8 / 8) = 0.
        let a = anisotropy(&jac(8.0, 0.0, 0.0, 1.0), LodFormula::Length, 16.0);
        assert_eq!((a.eta, a.probes, a.lambda_base), (8.0, 8, 0.0));
        assert_eq!(a.axis, Vec2::new(8.0, 0.0));
        // Limit 4: eta 4, lambda = log2(2) = 1.
        let a = anisotropy(&jac(8.0, 0.0, 0.0, 1.0), LodFormula::Length, 4.0);
        assert_eq!((a.eta, a.probes, a.lambda_base), (4.0, 4, 1.0));
        // Major along y.
        let a = anisotropy(&jac(1.0, 0.0, 0.0, 5.5), LodFormula::Length, 16.0);
        assert_eq!((a.eta, a.probes), (5.5, 6));
        assert_eq!(a.axis, Vec2::new(0.0, 5.5));
        // Degenerate: all zero -> 1; minor zero -> max_aniso (limited by rho_max).
        let a = anisotropy(&jac(0.0, 0.0, 0.0, 0.0), LodFormula::Length, 16.0);
        assert_eq!((a.eta, a.probes), (1.0, 1));
        let a = anisotropy(&jac(32.0, 0.0, 0.0, 0.0), LodFormula::Length, 16.0);
        assert_eq!((a.eta, a.probes, a.lambda_base), (16.0, 16, 1.0));
        // A small footprint never gets more probes than texels along its major axis.
        let a = anisotropy(&jac(0.5, 0.0, 0.0, 0.01), LodFormula::Length, 16.0);
        assert_eq!((a.eta, a.probes), (1.0, 1));
        // Exact: the probe line is the major diameter.
        let a = anisotropy(&jac(8.0, 0.0, 0.0, 1.0), LodFormula::Exact, 16.0);
        assert_eq!(a.probes, 8);
        assert!((a.axis.length() - 16.0).abs() < 1e-5);
    }

    #[test]
    fn lod_bias_and_clamps() {
        let s = Sampler {
            lod_bias: 1.5,
            min_lod: 0.5,
            max_lod: 3.0,
            ..Sampler::trilinear(Wrap::Repeat)
        };
        assert_eq!(final_lod(1.0, &s), 2.5);
        assert_eq!(final_lod(-5.0, &s), 0.5);
        assert_eq!(final_lod(10.0, &s), 3.0);
        assert_eq!(final_lod(f32::NAN, &s), 0.5);
        assert_eq!(final_lod(f32::INFINITY, &s), 3.0);
        // min > max: max is raised to min.
        let s = Sampler {
            min_lod: 2.0,
            max_lod: 1.0,
            ..Sampler::trilinear(Wrap::Repeat)
        };
        assert_eq!(final_lod(0.0, &s), 2.0);
    }

    #[test]
    fn level_selection() {
        let lin = Sampler::trilinear(Wrap::Repeat);
        // Magnified: base level, mag filter.
        let c = select_levels(0.0, &lin, 11);
        assert!(c.magnified && c.lo == 0 && !c.blends());
        // 2.25: levels 2 and 3, weight 0.25 * 256 = 64.
        let c = select_levels(2.25, &lin, 11);
        assert_eq!((c.magnified, c.lo, c.hi, c.weight), (false, 2, 3, 64));
        // Beyond the last level: clamped, one level.
        let c = select_levels(30.0, &lin, 11);
        assert_eq!((c.lo, c.hi, c.weight), (10, 10, 0));
        // Exactly an integer: one level.
        let c = select_levels(3.0, &lin, 11);
        assert_eq!((c.lo, c.weight), (3, 0));
        // Mipmap precision: 2 bits truncates 0.7 to 0.5.
        let s = Sampler {
            mipmap_bits: 2,
            ..lin
        };
        assert_eq!(select_levels(1.7, &s, 11).weight, 2);
        // Nearest: ceil(d + 0.5) - 1: 1.5 -> 1, 1.51 -> 2, 0.4 -> 0.
        let near = Sampler {
            mipmap_mode: MipmapMode::Nearest,
            ..lin
        };
        assert_eq!(select_levels(1.5, &near, 11).lo, 1);
        assert_eq!(select_levels(1.51, &near, 11).lo, 2);
        assert_eq!(select_levels(0.4, &near, 11).lo, 0);
        // Base level 2 shifts everything.
        let b = Sampler {
            base_level: 2,
            ..lin
        };
        assert_eq!(select_levels(1.25, &b, 11).lo, 3);
        assert_eq!(select_levels(-1.0, &b, 11).lo, 2);
        assert_eq!(select_levels(100.0, &b, 11).lo, 10);
        // None: always the base.
        let none = Sampler {
            mipmap_mode: MipmapMode::None,
            ..lin
        };
        assert_eq!(select_levels(5.0, &none, 11).lo, 0);
        // A one-level texture.
        assert_eq!(select_levels(5.0, &lin, 1).lo, 0);
    }
}
