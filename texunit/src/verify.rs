//! A conformance-style result verifier: given a texture, a sampler and one lookup,
//! decide in `f64` whether a returned colour is one a conforming texture unit may
//! produce (the approach of VK-GL-CTS/dEQP's `tcuTexLookupVerifier`, reimplemented from
//! the Vulkan rules, with per-channel intervals instead of segment searches).
//!
//! # The model
//!
//! A lookup is accepted if **some** admissible configuration reproduces it within the
//! colour threshold. The configurations are enumerated as follows.
//!
//! 1. **LOD range** `[lo, hi]` ([`Verifier::lod_range`]). Explicit LOD: `lod ± e_lod`.
//!    Gradients: the scale factors of the base level, `m_ux = |ds/dx| w_base`, ...;
//!    with [`LodModel::Spec`] the spec's whole allowed range
//!    `max(|m_ux|, |m_vx|) <= f_x <= sqrt(2) (|m_ux| + |m_vx|)` (same for `y`),
//!    `rho in [max(f_x,min, f_y,min), max(f_x,max, f_y,max)]`; with
//!    [`LodModel::Formula`] the sampler's own [`LodFormula`] evaluated in `f64`. The
//!    scale factor is widened by the floating-point error of
//!    [`Precision::derivative_bits`], its `log2` by `e_lod = 2^-lod_bits`; then the
//!    bias (clamped to `±MAX_LOD_BIAS`) is added and the result clamped to
//!    `[min_lod, max(max_lod, min_lod)]` (the spec leaves `min_lod > max_lod`
//!    undefined; texrast raises `max_lod`, and so does the verifier), widened by
//!    `e_lod` again. [`LodModel::Spec`] is sound for every [`LodFormula`]: `Length` and
//!    `MaxAbs` are within the spec's bounds by construction, and the ellipse's major
//!    axis (the largest singular value of `J`) is at least the largest column norm of
//!    `J` and at most `sqrt(|col_x|^2 + |col_y|^2) <= sqrt(2) max(|col_x|, |col_y|)`.
//! 2. **Both filter branches near `lambda = 0`**: the magnification branch (mag filter,
//!    base level) if `lo <= 0`, the minification branch (min filter) if `hi > 0`.
//! 3. **Levels** of the minification branch, with `d' = base + clamp(lambda, 0, q)`:
//!    mipmap mode `None`: the base level; `Nearest`: every level from
//!    `ceil(d'_min + 1/2) - 1` (the preferred rounding) to `floor(d'_max + 1/2)` (the
//!    alternative); `Linear`: every `l = floor(d')` for `d'` in range, blended with
//!    `min(l + 1, last)` by a fraction in `[d'_min - l, d'_max - l]` clamped to
//!    `[0, 1]` and widened by the quantisation step `2^-mipmap_bits` (the spec does not
//!    say how the fraction is rounded, so both directions are allowed).
//! 4. **Texel coordinates** per level: `u = s * width`, with `s` widened by its
//!    floating-point error at [`Precision::coord_bits`] and `u` by the fixed-point error
//!    `2^-uvw_bits`. Nearest: every texel `floor(u)` over that range, each wrapped.
//!    Linear: the range is further widened by the weight quantisation step
//!    `2^-sub_texel_bits` (again in both directions).
//! 5. **Wrap modes** by the spec's integer formulas (reimplemented here, independent of
//!    [`crate::address`]); `ClampToBorder` texels outside read the border colour.
//!
//! # The bounds
//!
//! *Bilinear.* On one level, `f(u, v) = sum w_i(alpha) w_j(beta) T_ij` is, per channel,
//! a continuous function of `(u, v)` that is affine in `u` and in `v` separately on each
//! cell between texel centres (a multi-affine function). A multi-affine function on a
//! rectangle attains its extremes at the rectangle's corners, so the exact per-channel
//! range of `f` over the coordinate rectangle is the min/max of `f` at the grid made of
//! the rectangle's edges and the texel centres inside it. Because `f` is continuous
//! across cells (and the range connected), that min/max is the exact image interval, not
//! just a bound; quantised weights are a subset of the widened continuous range. When
//! the rectangle spans many texels (huge coordinates, whose `f32` error covers many
//! texels) the verifier falls back to the hull of every texel the 2x2 footprint can
//! touch: `f` is a convex combination of those, so the bound stays sound.
//!
//! *Nearest.* Each candidate texel is a separate point; the result must match one (up to
//! 64 candidates; more, which only happens when `f32` coordinates cannot locate a texel,
//! are merged into their hull).
//!
//! *Level blend.* With per-level sets `A` and `B` (boxes; points are degenerate boxes)
//! the blend `(1 - d) a + d b` over `a in A`, `b in B` spans, per channel, exactly
//! `[(1 - d) A_lo + d B_lo, (1 - d) A_hi + d B_hi]`. Requiring the result `r` to be
//! within `thr` of that interval is two linear inequalities in `d` per channel; the
//! configuration is admissible if the intersection of all of them with the fraction
//! range is non-empty. One `d` is shared by all channels (so a wrong level blend is not
//! rescued by a different fraction per channel); the texel coordinates are treated per
//! channel independently, which only enlarges the set (sound).
//!
//! *Colour threshold* ([`Precision`], in linear units, since the unit returns linear
//! colours for sRGB too): 8-bit formats `unorm_threshold` (default a bit
//! over one step, `1/255 + 2^-16`, covering the 8-bit rounding of a render target and
//! the `f32` arithmetic); `Rgba32Float` `float_epsilon * max(1, |r|)` per channel.
//!
//! Anisotropic filters (spec probes, Feline, EWA) have no spec interval;
//! [`Verifier::verify_hull`] checks what every weighted average of texels must satisfy:
//! the result lies in the per-channel hull of the texels of the levels the sampler's
//! LOD clamps allow (plus the border colour if a wrap reads it). With an explicit LOD
//! they filter isotropically, and [`Verifier::verify`] applies.
//!
//! Nothing here panics, whatever the input: non-finite coordinates or derivatives
//! widen the ranges to "anything the texture holds".

use core::fmt;
use std::sync::OnceLock;

use crate::format::Format;
use crate::level::Level;
use crate::sampler::{Filter, LodFormula, MipmapMode, Sampler, Wrap, MAX_LOD_BIAS};
use crate::texture::Texture;

/// A colour in `f64`, R, G, B, A.
pub type Rgba = [f64; 4];

/// How the LOD of a lookup with gradients is bounded.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash)]
pub enum LodModel {
    /// The sampler's [`LodFormula`], evaluated exactly (tight: catches wrong levels).
    #[default]
    Formula,
    /// Anything the spec allows: `max(|m_ux|, |m_vx|) <= f_x <= sqrt(2) (|m_ux| + |m_vx|)`
    /// (conformance: accepts every conforming scale-factor approximation).
    Spec,
}

/// The precision a conforming unit is granted.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Precision {
    /// Mantissa bits of the input coordinates (`s`, `t`) that are trusted.
    pub coord_bits: u8,
    /// Fraction bits of the per-level texel coordinates (`u`, `v`).
    pub uvw_bits: u8,
    /// Mantissa bits of the derivatives / scale factors.
    pub derivative_bits: u8,
    /// Fraction bits of the final LOD.
    pub lod_bits: u8,
    /// How gradient lookups bound the LOD.
    pub lod_model: LodModel,
    /// Colour threshold of the 8-bit formats (linear units).
    pub unorm_threshold: f64,
    /// Relative colour threshold of `Rgba32Float` (times `max(1, |r|)`).
    pub float_epsilon: f64,
}

impl Precision {
    /// Tight bounds for an `f32` texture unit: coordinates trusted to 22 bits, texel
    /// coordinates to 16 fraction bits, derivatives to 22 bits, LOD to 16 fraction bits,
    /// the sampler's own LOD formula.
    ///
    /// One `f32` rounding is a relative error of `2^-24`, below the `2^-22` granted to
    /// coordinates and derivatives; `log2` of an `f32` and the bias addition stay below
    /// `2^-18` for `|lambda| < 64`, below `2^-16`.
    #[must_use]
    pub const fn strict() -> Self {
        Self {
            coord_bits: 22,
            uvw_bits: 16,
            derivative_bits: 22,
            lod_bits: 16,
            lod_model: LodModel::Formula,
            unorm_threshold: 1.0 / 255.0 + 1.0 / 65536.0,
            float_epsilon: 1.0 / 262_144.0,
        }
    }

    /// The settings of VK-GL-CTS' 2D filtering tests (coordinates 20 bits, texel
    /// coordinates 7 fraction bits, derivatives 18 bits, LOD 6 fraction bits) and the
    /// spec's whole scale-factor range.
    #[must_use]
    pub const fn conformance() -> Self {
        Self {
            coord_bits: 20,
            uvw_bits: 7,
            derivative_bits: 18,
            lod_bits: 6,
            lod_model: LodModel::Spec,
            ..Self::strict()
        }
    }
}

impl Default for Precision {
    /// [`Precision::strict`].
    fn default() -> Self {
        Self::strict()
    }
}

/// How a lookup specifies its level of detail.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum LookupLod {
    /// Screen-space gradients of the normalized coordinates (what `sample_grad` takes,
    /// or the quad's finite differences of `sample_quad`).
    Gradients {
        /// `d(s, t)/dx`.
        ddx: [f32; 2],
        /// `d(s, t)/dy`.
        ddy: [f32; 2],
    },
    /// An explicit `lambda_base` (what `sample_lod` takes).
    Explicit(f32),
}

/// One texture lookup.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Lookup {
    /// Normalized `s`.
    pub s: f32,
    /// Normalized `t`.
    pub t: f32,
    /// Its level of detail.
    pub lod: LookupLod,
}

/// A per-channel interval of colours.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ColorBox {
    /// Per-channel minimum.
    pub lo: Rgba,
    /// Per-channel maximum.
    pub hi: Rgba,
}

impl ColorBox {
    /// The empty box (`lo = +inf`, `hi = -inf`).
    pub const EMPTY: Self = Self {
        lo: [f64::INFINITY; 4],
        hi: [f64::NEG_INFINITY; 4],
    };

    /// The box holding exactly `c`.
    #[must_use]
    pub const fn point(c: Rgba) -> Self {
        Self { lo: c, hi: c }
    }

    /// Grows the box to hold `c`.
    pub fn add(&mut self, c: Rgba) {
        for ((lo, hi), v) in self.lo.iter_mut().zip(&mut self.hi).zip(c) {
            *lo = lo.min(v);
            *hi = hi.max(v);
        }
    }

    /// Grows the box to hold `other`.
    pub fn union(&mut self, other: &Self) {
        self.add(other.lo);
        self.add(other.hi);
    }

    /// Whether every channel of `c` is within `thr` of the box.
    #[must_use]
    pub fn contains(&self, c: &Rgba, thr: &Rgba) -> bool {
        (0..4).all(|ch| c[ch] >= self.lo[ch] - thr[ch] && c[ch] <= self.hi[ch] + thr[ch])
    }
}

/// Why a result was rejected.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Rejection {
    /// The returned colour.
    pub result: Rgba,
    /// The threshold applied per channel.
    pub threshold: Rgba,
    /// The LOD range after bias and clamps.
    pub lod: (f64, f64),
    /// The hull of every admissible configuration (the result may lie inside it and
    /// still be rejected: no single configuration reproduces it).
    pub hull: ColorBox,
}

impl fmt::Display for Rejection {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(
            f,
            "result {:?} (threshold {:?}) not reproducible; lod in [{}, {}], hull {:?}..{:?}",
            self.result, self.threshold, self.lod.0, self.lod.1, self.hull.lo, self.hull.hi
        )
    }
}

/// Most grid points of the exact bilinear range before the texel-hull fallback.
const MAX_GRID_POINTS: usize = 1024;
/// Most nearest candidates kept as separate points before they are merged into a hull.
const MAX_POINTS: usize = 64;

/// Candidate texel indices along one axis; `None` is the border.
#[derive(Clone, Debug, PartialEq)]
enum AxisSet {
    /// Every index of the axis (and the border if the wrap reads it).
    All,
    /// These (sorted, deduplicated).
    Some(Vec<Option<u32>>),
}

/// The verifier for one texture and sampler (it caches per-level texel hulls).
#[derive(Debug)]
pub struct Verifier<'a> {
    tex: &'a Texture,
    sampler: Sampler,
    precision: Precision,
    level_hulls: Vec<Option<ColorBox>>,
}

/// `2^(floor(log2 |v|) - bits)`: the size of the untrusted mantissa tail of `v`
/// (`0` for `v = 0`, infinite for non-finite `v`).
#[must_use]
pub fn float_error(v: f64, bits: u8) -> f64 {
    if !v.is_finite() {
        return f64::INFINITY;
    }
    if v == 0.0 {
        return 0.0;
    }
    (v.abs().log2().floor() - f64::from(bits)).exp2()
}

/// `2^-bits`.
#[must_use]
pub fn fixed_error(bits: u8) -> f64 {
    (-f64::from(bits)).exp2()
}

/// The spec's wrap of integer texel coordinate `i` on an axis of `size` texels
/// (`None`: the border), in `i128` arithmetic.
#[must_use]
pub fn spec_wrap(mode: Wrap, i: i64, size: u32) -> Option<u32> {
    let n = i128::from(size.max(1));
    let i = i128::from(i);
    let mirror = |k: i128| if k >= 0 { k } else { -(1 + k) };
    let r = match mode {
        Wrap::Repeat => i.rem_euclid(n),
        Wrap::MirroredRepeat => (n - 1) - mirror(i.rem_euclid(2 * n) - n),
        Wrap::ClampToEdge => i.clamp(0, n - 1),
        Wrap::ClampToBorder => {
            if (0..n).contains(&i) {
                i
            } else {
                return None;
            }
        }
        Wrap::MirrorClampToEdge => mirror(i).clamp(0, n - 1),
    };
    // In 0..n <= 2^32.
    Some(r as u32)
}

/// The sRGB EOTF (IEC 61966-2-1) in `f64`.
fn srgb_eotf(c: f64) -> f64 {
    if c <= 0.04045 {
        c / 12.92
    } else {
        ((c + 0.055) / 1.055).powf(2.4)
    }
}

/// [`srgb_eotf`] of every byte.
fn srgb_table() -> &'static [f64; 256] {
    static T: OnceLock<[f64; 256]> = OnceLock::new();
    T.get_or_init(|| core::array::from_fn(|b| srgb_eotf(b as f64 / 255.0)))
}

/// Texel `(x, y)` of `lvl` as linear `f64` RGBA, decoded from the stored data.
fn texel(lvl: &Level, x: u32, y: u32) -> Rgba {
    let i = (y as usize * lvl.width() as usize + x as usize) * 4;
    if let Some(f) = lvl.floats() {
        return match f.get(i..i + 4) {
            Some(t) => [t[0], t[1], t[2], t[3]].map(f64::from),
            None => [0.0; 4],
        };
    }
    let b = lvl.bytes().and_then(|b| b.get(i..i + 4)).unwrap_or(&[0; 4]);
    let unorm = |v: u8| f64::from(v) / 255.0;
    match lvl.format() {
        Format::Rgba8Srgb => {
            let lut = srgb_table();
            [
                lut[usize::from(b[0])],
                lut[usize::from(b[1])],
                lut[usize::from(b[2])],
                unorm(b[3]),
            ]
        }
        _ => [unorm(b[0]), unorm(b[1]), unorm(b[2]), unorm(b[3])],
    }
}

/// Whether some `d` in `[lo, hi]` satisfies, for every channel, that `r` is within
/// `thr` of `[(1-d) a.lo + d b.lo, (1-d) a.hi + d b.hi]`.
fn blend_admits(
    a: &ColorBox,
    b: &ColorBox,
    (mut lo, mut hi): (f64, f64),
    r: &Rgba,
    thr: &Rgba,
) -> bool {
    // x0 + d k <= bound  (or >= bound when `ge`).
    let mut constrain = |x0: f64, k: f64, bound: f64, ge: bool| {
        let (x0, k, bound) = if ge {
            (-x0, -k, -bound)
        } else {
            (x0, k, bound)
        };
        if k > 0.0 {
            hi = hi.min((bound - x0) / k);
        } else if k < 0.0 {
            lo = lo.max((bound - x0) / k);
        } else if x0 > bound {
            hi = f64::NEG_INFINITY;
        }
    };
    for c in 0..4 {
        constrain(a.lo[c], b.lo[c] - a.lo[c], r[c] + thr[c], false);
        constrain(a.hi[c], b.hi[c] - a.hi[c], r[c] - thr[c], true);
    }
    lo <= hi
}

impl<'a> Verifier<'a> {
    /// A verifier of lookups of `tex` with `sampler` at `precision`.
    #[must_use]
    pub fn new(tex: &'a Texture, sampler: Sampler, precision: Precision) -> Self {
        Self {
            tex,
            sampler,
            precision,
            level_hulls: vec![None; tex.level_count() as usize],
        }
    }

    /// The sampler.
    #[must_use]
    pub fn sampler(&self) -> &Sampler {
        &self.sampler
    }

    /// Switches to another sampler, keeping the cached texel hulls of the texture.
    pub fn set_sampler(&mut self, sampler: Sampler) {
        self.sampler = sampler;
    }

    /// Switches to another precision.
    pub fn set_precision(&mut self, precision: Precision) {
        self.precision = precision;
    }

    fn last_level(&self) -> u32 {
        self.tex.level_count().saturating_sub(1)
    }

    fn base_level(&self) -> u32 {
        self.sampler.base_level.min(self.last_level())
    }

    /// The colour threshold for result `r`.
    #[must_use]
    pub fn threshold(&self, r: &Rgba) -> Rgba {
        match self.tex.format() {
            Format::Rgba32Float => r.map(|v| self.precision.float_epsilon * v.abs().max(1.0)),
            _ => [self.precision.unorm_threshold; 4],
        }
    }

    /// The `lambda` range of `lookup` after bias and clamps (step 1 of the module docs).
    #[must_use]
    pub fn lod_range(&self, lookup: &Lookup) -> (f64, f64) {
        let p = &self.precision;
        let e_lod = fixed_error(p.lod_bits);
        let (lo, hi) = match lookup.lod {
            LookupLod::Explicit(l) => {
                let l = f64::from(l);
                (l - e_lod, l + e_lod)
            }
            LookupLod::Gradients { ddx, ddy } => {
                let base = self.tex.level(self.base_level());
                let (w, h) = (f64::from(base.width()), f64::from(base.height()));
                let (ux, vx) = (f64::from(ddx[0]) * w, f64::from(ddx[1]) * h);
                let (uy, vy) = (f64::from(ddy[0]) * w, f64::from(ddy[1]) * h);
                let (pmin, pmax) = match p.lod_model {
                    LodModel::Spec => {
                        let fx = (ux.abs().max(vx.abs()), 2f64.sqrt() * (ux.abs() + vx.abs()));
                        let fy = (uy.abs().max(vy.abs()), 2f64.sqrt() * (uy.abs() + vy.abs()));
                        (fx.0.max(fy.0), fx.1.max(fy.1))
                    }
                    LodModel::Formula => {
                        let rho = match self.sampler.lod_formula {
                            LodFormula::Length => ux.hypot(vx).max(uy.hypot(vy)),
                            LodFormula::MaxAbs => {
                                ux.abs().max(vx.abs()).max(uy.abs().max(vy.abs()))
                            }
                            LodFormula::Exact => {
                                // Largest singular value of [[ux, uy], [vx, vy]].
                                let (a, b, c, d) = (ux, uy, vx, vy);
                                let pp = a * a + b * b;
                                let rr = c * c + d * d;
                                let qq = a * c + b * d;
                                let disc = ((pp - rr) * (pp - rr) + 4.0 * qq * qq).sqrt();
                                (0.5 * (pp + rr + disc)).sqrt()
                            }
                        };
                        (rho, rho)
                    }
                };
                let pmin = pmin - float_error(pmin, p.derivative_bits);
                let pmax = pmax + float_error(pmax, p.derivative_bits);
                let log = |v: f64| if v > 0.0 { v.log2() } else { f64::NEG_INFINITY };
                (log(pmin) - e_lod, log(pmax) + e_lod)
            }
        };
        let (lo, hi) = if lo.is_nan() || hi.is_nan() {
            (f64::NEG_INFINITY, f64::INFINITY)
        } else {
            (lo, hi)
        };
        let bias = if self.sampler.lod_bias.is_nan() {
            0.0
        } else {
            f64::from(self.sampler.lod_bias.clamp(-MAX_LOD_BIAS, MAX_LOD_BIAS))
        };
        let min_lod = f64::from(self.sampler.min_lod);
        let max_lod = f64::from(self.sampler.max_lod).max(min_lod);
        let clamp = |v: f64| {
            if min_lod.is_nan() || max_lod.is_nan() {
                v
            } else {
                v.max(min_lod).min(max_lod)
            }
        };
        (clamp(lo + bias) - e_lod, clamp(hi + bias) + e_lod)
    }

    /// Texel-coordinate range `[lo, hi]` of normalized `s` on an axis of `size` texels.
    fn coord_range(&self, s: f32, size: u32, extra: f64) -> (f64, f64) {
        let s = f64::from(s);
        let e = float_error(s, self.precision.coord_bits);
        let n = f64::from(size);
        let e_uv = fixed_error(self.precision.uvw_bits) + extra;
        ((s - e) * n - e_uv, (s + e) * n + e_uv)
    }

    /// Wrapped integer coordinates `first..=last` on an axis.
    fn axis_set(first: f64, last: f64, size: u32, mode: Wrap) -> AxisSet {
        if !(first.is_finite() && last.is_finite()) || last - first > 2.0 * f64::from(size) + 4.0 {
            return AxisSet::All;
        }
        // |first|, |last| are finite; saturating casts keep huge values in i64.
        let (a, b) = (first as i64, last as i64);
        let mut v: Vec<Option<u32>> = (a..=b).map(|i| spec_wrap(mode, i, size)).collect();
        v.sort_unstable();
        v.dedup();
        AxisSet::Some(v)
    }

    /// The hull of every texel of level `li` (cached).
    fn level_hull(&mut self, li: u32) -> ColorBox {
        if let Some(Some(h)) = self.level_hulls.get(li as usize) {
            return *h;
        }
        let lvl = self.tex.level(li);
        let mut h = ColorBox::EMPTY;
        for y in 0..lvl.height() {
            for x in 0..lvl.width() {
                h.add(texel(lvl, x, y));
            }
        }
        if let Some(slot) = self.level_hulls.get_mut(li as usize) {
            *slot = Some(h);
        }
        h
    }

    fn border(&self) -> Rgba {
        self.sampler.border.rgba().map(f64::from)
    }

    /// Texel `(x, y)` of level `li`, or the border colour.
    fn fetch(&self, lvl: &Level, x: Option<u32>, y: Option<u32>) -> Rgba {
        match (x, y) {
            (Some(x), Some(y)) => texel(lvl, x, y),
            _ => self.border(),
        }
    }

    /// The hull of the texels `xs x ys` of level `li`.
    fn set_hull(&mut self, li: u32, xs: &AxisSet, ys: &AxisSet) -> ColorBox {
        let lvl = self.tex.level(li);
        let border_s = self.sampler.wrap_s == Wrap::ClampToBorder;
        let border_t = self.sampler.wrap_t == Wrap::ClampToBorder;
        let all = |n: u32, border: bool| -> Vec<Option<u32>> {
            let mut v: Vec<Option<u32>> = (0..n).map(Some).collect();
            if border {
                v.push(None);
            }
            v
        };
        match (xs, ys) {
            (AxisSet::All, AxisSet::All) => {
                let mut h = self.level_hull(li);
                if border_s || border_t {
                    h.add(self.border());
                }
                h
            }
            _ => {
                let xs = match xs {
                    AxisSet::All => all(lvl.width(), border_s),
                    AxisSet::Some(v) => v.clone(),
                };
                let ys = match ys {
                    AxisSet::All => all(lvl.height(), border_t),
                    AxisSet::Some(v) => v.clone(),
                };
                let mut h = ColorBox::EMPTY;
                for &y in &ys {
                    for &x in &xs {
                        h.add(self.fetch(lvl, x, y));
                    }
                }
                h
            }
        }
    }

    /// The bilinear value at texel-space `(u, v)` on level `li` (exact weights).
    fn bilinear_at(&self, lvl: &Level, u: f64, v: f64) -> Rgba {
        let (fu, fv) = ((u - 0.5).floor(), (v - 0.5).floor());
        let (a, b) = (u - 0.5 - fu, v - 0.5 - fv);
        let (i0, j0) = (fu as i64, fv as i64);
        let (w, h) = (lvl.width(), lvl.height());
        let (ws, wt) = (self.sampler.wrap_s, self.sampler.wrap_t);
        let x0 = spec_wrap(ws, i0, w);
        let x1 = spec_wrap(ws, i0.saturating_add(1), w);
        let y0 = spec_wrap(wt, j0, h);
        let y1 = spec_wrap(wt, j0.saturating_add(1), h);
        let t00 = self.fetch(lvl, x0, y0);
        let t10 = self.fetch(lvl, x1, y0);
        let t01 = self.fetch(lvl, x0, y1);
        let t11 = self.fetch(lvl, x1, y1);
        core::array::from_fn(|c| {
            (1.0 - b) * ((1.0 - a) * t00[c] + a * t10[c]) + b * ((1.0 - a) * t01[c] + a * t11[c])
        })
    }

    /// The grid points of the exact bilinear range along one axis: the range's ends and
    /// the texel centres between them (`None` if there are too many).
    fn grid(lo: f64, hi: f64) -> Option<Vec<f64>> {
        if !(lo.is_finite() && hi.is_finite()) || hi - lo > MAX_GRID_POINTS as f64 {
            return None;
        }
        let mut v = vec![lo];
        let mut k = (lo - 0.5).floor() + 1.0;
        while k + 0.5 < hi {
            if k + 0.5 > lo {
                v.push(k + 0.5);
            }
            k += 1.0;
        }
        v.push(hi);
        Some(v)
    }

    /// The set of results of one filter on level `li` at the lookup's coordinates.
    fn level_set(&mut self, li: u32, filter: Filter, lookup: &Lookup) -> Vec<ColorBox> {
        let lvl = self.tex.level(li);
        let (w, h) = (lvl.width(), lvl.height());
        let (ws, wt) = (self.sampler.wrap_s, self.sampler.wrap_t);
        match filter {
            Filter::Nearest => {
                let (u0, u1) = self.coord_range(lookup.s, w, 0.0);
                let (v0, v1) = self.coord_range(lookup.t, h, 0.0);
                let xs = Self::axis_set(u0.floor(), u1.floor(), w, ws);
                let ys = Self::axis_set(v0.floor(), v1.floor(), h, wt);
                if let (AxisSet::Some(xv), AxisSet::Some(yv)) = (&xs, &ys) {
                    if xv.len() * yv.len() <= MAX_POINTS {
                        let mut out = Vec::with_capacity(xv.len() * yv.len());
                        for &y in yv {
                            for &x in xv {
                                out.push(ColorBox::point(self.fetch(lvl, x, y)));
                            }
                        }
                        return out;
                    }
                }
                vec![self.set_hull(li, &xs, &ys)]
            }
            Filter::Linear => {
                let q = fixed_error(self.sampler.effective_sub_texel_bits());
                let (u0, u1) = self.coord_range(lookup.s, w, q);
                let (v0, v1) = self.coord_range(lookup.t, h, q);
                if let (Some(gu), Some(gv)) = (Self::grid(u0, u1), Self::grid(v0, v1)) {
                    if gu.len() * gv.len() <= MAX_GRID_POINTS {
                        let mut b = ColorBox::EMPTY;
                        for &v in &gv {
                            for &u in &gu {
                                b.add(self.bilinear_at(lvl, u, v));
                            }
                        }
                        return vec![b];
                    }
                }
                let xs = Self::axis_set((u0 - 0.5).floor(), (u1 - 0.5).floor() + 1.0, w, ws);
                let ys = Self::axis_set((v0 - 0.5).floor(), (v1 - 0.5).floor() + 1.0, h, wt);
                vec![self.set_hull(li, &xs, &ys)]
            }
        }
    }

    /// Every admissible configuration: `(level a, level b, fraction range, filter)`;
    /// one-level configurations have `a == b` and the range `[0, 0]`.
    fn configurations(&self, lookup: &Lookup) -> Vec<(u32, u32, (f64, f64), Filter)> {
        let (lo, hi) = self.lod_range(lookup);
        let base = self.base_level();
        let last = self.last_level();
        let mut out = Vec::new();
        if lo <= 0.0 {
            out.push((base, base, (0.0, 0.0), self.sampler.mag_filter));
        }
        if hi > 0.0 {
            let filter = self.sampler.min_filter;
            let q = f64::from(last - base);
            let b = f64::from(base);
            let d_min = b + lo.max(0.0).min(q);
            let d_max = b + hi.max(0.0).min(q);
            let clamp_level = |l: f64| (l.max(b).min(f64::from(last))) as u32;
            match self.sampler.mipmap_mode {
                MipmapMode::None => out.push((base, base, (0.0, 0.0), filter)),
                MipmapMode::Nearest => {
                    let first = clamp_level((d_min + 0.5).ceil() - 1.0);
                    let end = clamp_level((d_max + 0.5).floor());
                    for l in first..=end {
                        out.push((l, l, (0.0, 0.0), filter));
                    }
                }
                MipmapMode::Linear => {
                    let step = fixed_error(self.sampler.effective_mipmap_bits());
                    for l in clamp_level(d_min.floor())..=clamp_level(d_max.floor()) {
                        let lf = f64::from(l);
                        let f0 = ((d_min - lf).clamp(0.0, 1.0) - step).max(0.0);
                        let f1 = ((d_max - lf).clamp(0.0, 1.0) + step).min(1.0);
                        if l >= last {
                            out.push((l, l, (0.0, 0.0), filter));
                        } else {
                            out.push((l, l + 1, (f0, f1), filter));
                        }
                    }
                }
            }
        }
        out
    }

    /// Checks `result` (linear RGBA, as the texture unit returned it) against every
    /// admissible configuration of `lookup` (see the module docs).
    ///
    /// # Errors
    ///
    /// A [`Rejection`] if no configuration reproduces `result`.
    pub fn verify(&mut self, lookup: &Lookup, result: [f32; 4]) -> Result<(), Box<Rejection>> {
        let r = result.map(f64::from);
        let thr = self.threshold(&r);
        let mut hull = ColorBox::EMPTY;
        let mut cache: Vec<(u32, Filter, Vec<ColorBox>)> = Vec::new();
        for (la, lb, frac, filter) in self.configurations(lookup) {
            let mut set = |li: u32, this: &mut Self| -> Vec<ColorBox> {
                if let Some((_, _, s)) = cache.iter().find(|(l, f, _)| *l == li && *f == filter) {
                    return s.clone();
                }
                let s = this.level_set(li, filter, lookup);
                cache.push((li, filter, s.clone()));
                s
            };
            let a = set(la, self);
            let b = if lb == la { a.clone() } else { set(lb, self) };
            for ba in &a {
                hull.union(ba);
                if lb == la {
                    if blend_admits(ba, ba, (0.0, 0.0), &r, &thr) {
                        return Ok(());
                    }
                    continue;
                }
                for bb in &b {
                    hull.union(bb);
                    if blend_admits(ba, bb, frac, &r, &thr) {
                        return Ok(());
                    }
                }
            }
        }
        Err(Box::new(Rejection {
            result: r,
            threshold: thr,
            lod: self.lod_range(lookup),
            hull,
        }))
    }

    /// The levels the sampler's LOD clamps allow: `base + floor(clamp(min_lod, 0, q))`
    /// to `base + ceil(clamp(max_lod, 0, q))` (the base level only without mipmaps).
    #[must_use]
    pub fn allowed_levels(&self) -> (u32, u32) {
        let base = self.base_level();
        let last = self.last_level();
        if self.sampler.mipmap_mode == MipmapMode::None {
            return (base, base);
        }
        let q = f64::from(last - base);
        let min_lod = f64::from(self.sampler.min_lod);
        let max_lod = f64::from(self.sampler.max_lod).max(min_lod);
        let lo = if min_lod.is_nan() {
            0.0
        } else {
            min_lod.clamp(0.0, q)
        };
        let hi = if max_lod.is_nan() {
            q
        } else {
            max_lod.clamp(0.0, q)
        };
        (
            base + lo.floor() as u32,
            (base + hi.ceil() as u32).min(last),
        )
    }

    /// The hull check for filters without a spec interval (anisotropic, Feline, EWA):
    /// `result` must lie within `threshold` of the per-channel hull of every texel of
    /// the [`allowed_levels`](Self::allowed_levels), plus the border colour when a wrap
    /// mode reads it. Any normalised non-negative weighting of texels passes.
    ///
    /// # Errors
    ///
    /// A [`Rejection`] (with the LOD range of the sampler's clamps) if it does not.
    pub fn verify_hull(&mut self, result: [f32; 4]) -> Result<(), Box<Rejection>> {
        let r = result.map(f64::from);
        let thr = self.threshold(&r);
        let (lo, hi) = self.allowed_levels();
        let mut hull = ColorBox::EMPTY;
        for l in lo..=hi {
            let h = self.level_hull(l);
            hull.union(&h);
        }
        if self.sampler.uses_border() {
            hull.add(self.border());
        }
        if hull.contains(&r, &thr) {
            Ok(())
        } else {
            Err(Box::new(Rejection {
                result: r,
                threshold: thr,
                lod: (f64::from(lo), f64::from(hi)),
                hull,
            }))
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::sampler::BorderColor;

    /// A 4x4 texture whose texels are all far apart (steps of 16 in R, 64 in G).
    fn distinct() -> Texture {
        Texture::from_fn(4, 4, |x, y| {
            [(x * 16 + y * 64) as u8, (y * 64) as u8, 7, 255]
        })
        .unwrap()
    }

    fn unorm(b: [u8; 4]) -> [f32; 4] {
        b.map(|v| f32::from(v) / 255.0)
    }

    fn at(s: f32, t: f32) -> Lookup {
        Lookup {
            s,
            t,
            lod: LookupLod::Explicit(0.0),
        }
    }

    #[test]
    fn spec_wrap_closed_forms() {
        // Size 3: -4..=6.
        let want: [(Wrap, [Option<u32>; 11]); 5] = [
            (Wrap::Repeat, [2, 0, 1, 2, 0, 1, 2, 0, 1, 2, 0].map(Some)),
            (
                Wrap::MirroredRepeat,
                [2, 2, 1, 0, 0, 1, 2, 2, 1, 0, 0].map(Some),
            ),
            (
                Wrap::ClampToEdge,
                [0, 0, 0, 0, 0, 1, 2, 2, 2, 2, 2].map(Some),
            ),
            (
                Wrap::ClampToBorder,
                [
                    None,
                    None,
                    None,
                    None,
                    Some(0),
                    Some(1),
                    Some(2),
                    None,
                    None,
                    None,
                    None,
                ],
            ),
            (
                Wrap::MirrorClampToEdge,
                [2, 2, 1, 0, 0, 1, 2, 2, 2, 2, 2].map(Some),
            ),
        ];
        for (mode, w) in want {
            for (k, i) in (-4..=6i64).enumerate() {
                assert_eq!(spec_wrap(mode, i, 3), w[k], "{mode:?} {i}");
            }
        }
        assert_eq!(spec_wrap(Wrap::Repeat, i64::MIN, 8), Some(0));
        assert_eq!(spec_wrap(Wrap::MirrorClampToEdge, i64::MIN, 8), Some(7));
    }

    #[test]
    fn float_and_fixed_errors() {
        assert_eq!(float_error(1.0, 22), (-22f64).exp2());
        assert_eq!(float_error(-3.0, 20), (-19f64).exp2());
        assert_eq!(float_error(0.0, 22), 0.0);
        assert_eq!(float_error(f64::NAN, 22), f64::INFINITY);
        assert_eq!(fixed_error(8), 1.0 / 256.0);
    }

    #[test]
    fn nearest_accepts_the_texel_and_rejects_its_neighbours() {
        let tex = distinct();
        let mut v = Verifier::new(&tex, Sampler::nearest(Wrap::Repeat), Precision::strict());
        // Centre of texel (1, 2).
        let l = at(1.5 / 4.0, 2.5 / 4.0);
        assert!(v.verify(&l, unorm(tex.texel(1, 2))).is_ok());
        for (x, y) in [(0, 2), (2, 2), (1, 1), (1, 3)] {
            assert!(v.verify(&l, unorm(tex.texel(x, y))).is_err(), "({x}, {y})");
        }
        // On the edge between texels 1 and 2 both are admissible (coordinate error).
        let l = at(2.0 / 4.0, 2.5 / 4.0);
        assert!(v.verify(&l, unorm(tex.texel(1, 2))).is_ok());
        assert!(v.verify(&l, unorm(tex.texel(2, 2))).is_ok());
        assert!(v.verify(&l, unorm(tex.texel(3, 2))).is_err());
    }

    #[test]
    fn bilinear_range_is_exact_and_swapped_weights_are_rejected() {
        let tex = distinct();
        let mut v = Verifier::new(
            &tex,
            Sampler::bilinear(Wrap::ClampToEdge),
            Precision::strict(),
        );
        // u = 1.75 on row 1's centre: texels 1 and 2 with weights 0.75, 0.25.
        let l = at(1.75 / 4.0, 1.5 / 4.0);
        let (a, b) = (unorm(tex.texel(1, 1)), unorm(tex.texel(2, 1)));
        let mix = |wa: f32| core::array::from_fn::<f32, 4, _>(|c| wa * a[c] + (1.0 - wa) * b[c]);
        assert!(v.verify(&l, mix(0.75)).is_ok());
        assert!(v.verify(&l, mix(0.25)).is_err());
        // Off by 3/255 in one channel.
        let mut off = mix(0.75);
        off[2] += 3.0 / 255.0;
        assert!(v.verify(&l, off).is_err());
        // One step is within the threshold.
        let mut one = mix(0.75);
        one[0] += 1.0 / 255.0;
        assert!(v.verify(&l, one).is_ok());
    }

    #[test]
    fn border_colour_and_wrong_wrap() {
        let tex = distinct();
        let smp = Sampler {
            border: BorderColor::Custom([0.25, 0.5, 0.75, 1.0]),
            ..Sampler::nearest(Wrap::ClampToBorder)
        };
        let mut v = Verifier::new(&tex, smp, Precision::strict());
        let l = at(-0.3, 0.4);
        assert!(v.verify(&l, [0.25, 0.5, 0.75, 1.0]).is_ok());
        // What clamp-to-edge or repeat would give.
        assert!(v.verify(&l, unorm(tex.texel(0, 1))).is_err());
        assert!(v.verify(&l, unorm(tex.texel(2, 1))).is_err());
    }

    #[test]
    fn level_blend_shares_one_fraction() {
        // Two boxes, r = 0.5 everywhere: d = 0.5 works for channel 0 only if the
        // other channels agree.
        let a = ColorBox::point([0.0, 0.0, 0.0, 0.0]);
        let b = ColorBox::point([1.0, 1.0, 1.0, 1.0]);
        let thr = [1e-9; 4];
        assert!(blend_admits(&a, &b, (0.0, 1.0), &[0.5; 4], &thr));
        assert!(!blend_admits(&a, &b, (0.0, 0.4), &[0.5; 4], &thr));
        assert!(!blend_admits(
            &a,
            &b,
            (0.0, 1.0),
            &[0.5, 0.5, 0.25, 0.5],
            &thr
        ));
        assert!(blend_admits(&a, &a, (0.0, 0.0), &[0.0; 4], &thr));
    }

    #[test]
    fn lod_ranges() {
        let tex = Texture::from_fn(64, 32, |x, y| [x as u8, y as u8, 0, 255]).unwrap();
        let smp = Sampler {
            lod_bias: 0.5,
            ..Sampler::trilinear(Wrap::Repeat)
        };
        let v = Verifier::new(&tex, smp, Precision::strict());
        // 4 texels per pixel along x: lambda 2 + bias.
        let l = Lookup {
            s: 0.5,
            t: 0.5,
            lod: LookupLod::Gradients {
                ddx: [4.0 / 64.0, 0.0],
                ddy: [0.0, 1.0 / 32.0],
            },
        };
        let (lo, hi) = v.lod_range(&l);
        assert!(lo < 2.5 && hi > 2.5 && hi - lo < 1e-4, "{lo} {hi}");
        // The spec range of a diagonal footprint: rho in [3, 6 sqrt 2].
        let v = Verifier::new(
            &tex,
            Sampler::trilinear(Wrap::Repeat),
            Precision {
                lod_model: LodModel::Spec,
                ..Precision::strict()
            },
        );
        let l = Lookup {
            lod: LookupLod::Gradients {
                ddx: [3.0 / 64.0, 3.0 / 32.0],
                ddy: [0.0, 0.0],
            },
            ..l
        };
        let (lo, hi) = v.lod_range(&l);
        assert!((lo - 3f64.log2()).abs() < 1e-4 && (hi - (6.0 * 2f64.sqrt()).log2()).abs() < 1e-4);
        // Zero derivatives: magnified, clamped to min_lod.
        let l = Lookup {
            lod: LookupLod::Gradients {
                ddx: [0.0; 2],
                ddy: [0.0; 2],
            },
            ..l
        };
        let (lo, hi) = v.lod_range(&l);
        assert!(lo <= 0.0 && hi.abs() < 1e-4);
    }
}
