//! Sampler state: a `VkSamplerCreateInfo`-like description of one texture unit
//! configuration, plus the study knobs (LOD formula, precision bits, anisotropic
//! method).
//!
//! Construct with [`Sampler::nearest`], [`Sampler::bilinear`], [`Sampler::trilinear`],
//! [`Sampler::anisotropic`], [`Sampler::default`] or struct-update syntax
//! (`..Sampler::default()`). [`Sampler::pipeline`] picks, once per draw, the
//! monomorphised path every quad of the draw takes.

/// Texel filter used for magnification or minification.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Filter {
    /// Nearest texel: `i = floor(u)`, one texel fetch.
    Nearest,
    /// Bilinear blend of the 2x2 texels around `u - 0.5`, four texel fetches.
    Linear,
}

/// How mip levels are chosen when minified (Vulkan `VkSamplerMipmapMode`, plus
/// `None` for "level `base_level` only", GL's non-mipmapped min filters).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash)]
pub enum MipmapMode {
    /// Always the base level.
    #[default]
    None,
    /// The nearest level: `d = ceil(d' + 0.5) - 1`.
    Nearest,
    /// Blend of levels `floor(d')` and `floor(d') + 1` by `frac(d')` quantised to
    /// [`Sampler::mipmap_bits`].
    Linear,
}

/// Wrap mode applied to integer texel coordinates (Vulkan "Wrapping Operation").
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash)]
pub enum Wrap {
    /// `i mod size` (euclidean, so `-1` maps to `size - 1`).
    #[default]
    Repeat,
    /// `(size - 1) - mirror((i mod 2 size) - size)`.
    MirroredRepeat,
    /// `clamp(i, 0, size - 1)`.
    ClampToEdge,
    /// `clamp(i, -1, size)`; `-1` and `size` read the border colour.
    ClampToBorder,
    /// `clamp(mirror(i), 0, size - 1)`.
    MirrorClampToEdge,
}

/// The border colour read by [`Wrap::ClampToBorder`] outside the texture.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub enum BorderColor {
    /// `(0, 0, 0, 0)`.
    #[default]
    TransparentBlack,
    /// `(0, 0, 0, 1)`.
    OpaqueBlack,
    /// `(1, 1, 1, 1)`.
    OpaqueWhite,
    /// Any linear RGBA colour.
    Custom([f32; 4]),
}

impl BorderColor {
    /// The colour as linear RGBA.
    #[inline]
    #[must_use]
    pub const fn rgba(self) -> [f32; 4] {
        match self {
            Self::TransparentBlack => [0.0; 4],
            Self::OpaqueBlack => [0.0, 0.0, 0.0, 1.0],
            Self::OpaqueWhite => [1.0; 4],
            Self::Custom(c) => c,
        }
    }
}

/// How the scale factors `rho_x`, `rho_y` (or the footprint axes) are computed from the
/// Jacobian `J = [[du/dx, du/dy], [dv/dx, dv/dy]]` (level-0 texels per pixel).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash)]
pub enum LodFormula {
    /// The footprint ellipse's axes: the singular values of `J` (the spec's "should").
    Exact,
    /// Per screen axis the length of `(du, dv)` (GL's `rho`, the notes' first formula).
    #[default]
    Length,
    /// Per screen axis the largest absolute component (the notes' second formula;
    /// what llvmpipe computes for isotropic filtering).
    MaxAbs,
}

/// Which anisotropic filter runs when [`Sampler::max_anisotropy`] exceeds 1.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash)]
pub enum AnisoMethod {
    /// The Vulkan/EXT example: `N = ceil(eta)` box-weighted probes along the major axis,
    /// LOD from `rho_max / eta`.
    #[default]
    Spec,
    /// Feline (McCormack et al. 1999): Gaussian-weighted trilinear probes along the
    /// ellipse's major axis, LOD from the (lengthened) minor axis.
    Feline,
    /// Elliptical weighted average (Heckbert 1989): every texel inside the ellipse,
    /// Gaussian weights from a table, two levels blended.
    Ewa,
}

/// The per-draw pipeline a sampler selects (see [`Sampler::pipeline`]).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Pipeline {
    /// Nearest at the base level, no LOD (mag = min = nearest, no mipmaps).
    Nearest,
    /// Bilinear at the base level, no LOD (mag = min = linear, no mipmaps).
    Bilinear,
    /// The general isotropic path: LOD, mag/min choice, mip levels (trilinear & co.).
    Mipmapped,
    /// Spec-style anisotropic probes.
    Aniso,
    /// Feline.
    Feline,
    /// EWA.
    Ewa,
}

/// Default number of sub-texel fraction bits for linear filtering weights.
pub const DEFAULT_SUB_TEXEL_BITS: u8 = 8;

/// Largest supported number of sub-texel fraction bits; larger requests are
/// clamped to this value (see [`Sampler::effective_sub_texel_bits`]).
///
/// With at most 8 bits every bilinear weight product and partial sum of UNORM8 texels
/// is an integer below `2^24`, so filtering is exact in `f32`.
pub const MAX_SUB_TEXEL_BITS: u8 = 8;

/// Default number of fraction bits of the mip-level blend weight.
pub const DEFAULT_MIPMAP_BITS: u8 = 8;

/// Largest supported mipmap precision; larger requests are clamped.
pub const MAX_MIPMAP_BITS: u8 = 8;

/// Absolute limit on the LOD bias (Vulkan `maxSamplerLodBias`; 14 in Roadmap 2022, we
/// allow 16 so every level of a 32768² texture is reachable from level 0).
pub const MAX_LOD_BIAS: f32 = 16.0;

/// Largest accepted anisotropy (16 is the hardware norm; more is for study).
pub const MAX_ANISOTROPY: f32 = 64.0;

/// Sampler state.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Sampler {
    /// Filter used when the quad is magnified (`lambda <= 0`).
    pub mag_filter: Filter,
    /// Filter used when the quad is minified (`lambda > 0`).
    pub min_filter: Filter,
    /// How mip levels are chosen when minified.
    pub mipmap_mode: MipmapMode,
    /// Wrap mode along `s` (texture x).
    pub wrap_s: Wrap,
    /// Wrap mode along `t` (texture y).
    pub wrap_t: Wrap,
    /// Colour outside the texture for [`Wrap::ClampToBorder`].
    pub border: BorderColor,
    /// Added to the computed LOD, clamped to `±`[`MAX_LOD_BIAS`].
    pub lod_bias: f32,
    /// Lower LOD clamp.
    pub min_lod: f32,
    /// Upper LOD clamp (`1000.0`, Vulkan's `VK_LOD_CLAMP_NONE`, means none).
    pub max_lod: f32,
    /// First level used (the view's `baseMipLevel`); clamped to the texture's last level.
    pub base_level: u32,
    /// Anisotropy limit: `1` turns anisotropic filtering off; clamped to
    /// `1..=`[`MAX_ANISOTROPY`]; NaN counts as 1.
    pub max_anisotropy: f32,
    /// The anisotropic filter used when `max_anisotropy > 1`.
    pub aniso: AnisoMethod,
    /// How the footprint's scale factors are computed.
    pub lod_formula: LodFormula,
    /// Fraction bits kept in the linear filter weights (Vulkan
    /// `subTexelPrecisionBits`); clamped to [`MAX_SUB_TEXEL_BITS`].
    pub sub_texel_bits: u8,
    /// Fraction bits of the mip blend weight (Vulkan `mipmapPrecisionBits`); clamped
    /// to [`MAX_MIPMAP_BITS`].
    pub mipmap_bits: u8,
}

impl Sampler {
    /// Nearest filtering for both magnification and minification, `wrap` on both axes.
    #[inline]
    #[must_use]
    pub const fn nearest(wrap: Wrap) -> Self {
        Self::with_filter(Filter::Nearest, wrap)
    }

    /// Bilinear filtering for both magnification and minification, `wrap` on both axes.
    #[inline]
    #[must_use]
    pub const fn bilinear(wrap: Wrap) -> Self {
        Self::with_filter(Filter::Linear, wrap)
    }

    /// Trilinear (`LINEAR_MIPMAP_LINEAR`, mag `LINEAR`), `wrap` on both axes.
    #[inline]
    #[must_use]
    pub const fn trilinear(wrap: Wrap) -> Self {
        let mut s = Self::with_filter(Filter::Linear, wrap);
        s.mipmap_mode = MipmapMode::Linear;
        s
    }

    /// Trilinear with anisotropic filtering `method` up to `max_anisotropy`.
    #[inline]
    #[must_use]
    pub const fn anisotropic(wrap: Wrap, method: AnisoMethod, max_anisotropy: f32) -> Self {
        let mut s = Self::trilinear(wrap);
        s.aniso = method;
        s.max_anisotropy = max_anisotropy;
        s
    }

    /// `filter` for both magnification and minification, `wrap` on both axes, no
    /// mipmaps, default precision.
    #[inline]
    #[must_use]
    pub const fn with_filter(filter: Filter, wrap: Wrap) -> Self {
        Self {
            mag_filter: filter,
            min_filter: filter,
            mipmap_mode: MipmapMode::None,
            wrap_s: wrap,
            wrap_t: wrap,
            border: BorderColor::TransparentBlack,
            lod_bias: 0.0,
            min_lod: 0.0,
            max_lod: 1000.0,
            base_level: 0,
            max_anisotropy: 1.0,
            aniso: AnisoMethod::Spec,
            lod_formula: LodFormula::Length,
            sub_texel_bits: DEFAULT_SUB_TEXEL_BITS,
            mipmap_bits: DEFAULT_MIPMAP_BITS,
        }
    }

    /// Returns `self` with the given magnification and minification filters.
    #[inline]
    #[must_use]
    pub const fn with_filters(mut self, mag_filter: Filter, min_filter: Filter) -> Self {
        self.mag_filter = mag_filter;
        self.min_filter = min_filter;
        self
    }

    /// Returns `self` with the given wrap modes along `s` and `t`.
    #[inline]
    #[must_use]
    pub const fn with_wrap(mut self, wrap_s: Wrap, wrap_t: Wrap) -> Self {
        self.wrap_s = wrap_s;
        self.wrap_t = wrap_t;
        self
    }

    /// Returns `self` with the given number of sub-texel fraction bits.
    #[inline]
    #[must_use]
    pub const fn with_sub_texel_bits(mut self, bits: u8) -> Self {
        self.sub_texel_bits = bits;
        self
    }

    /// The single filter used for every quad when `mag_filter == min_filter`,
    /// `None` otherwise.
    #[inline]
    #[must_use]
    pub const fn uniform_filter(&self) -> Option<Filter> {
        match (self.mag_filter, self.min_filter) {
            (Filter::Nearest, Filter::Nearest) => Some(Filter::Nearest),
            (Filter::Linear, Filter::Linear) => Some(Filter::Linear),
            _ => None,
        }
    }

    /// `max_anisotropy` clamped to `1..=`[`MAX_ANISOTROPY`] (NaN gives 1).
    #[inline]
    #[must_use]
    pub fn effective_max_anisotropy(&self) -> f32 {
        if self.max_anisotropy.is_nan() {
            1.0
        } else {
            self.max_anisotropy.clamp(1.0, MAX_ANISOTROPY)
        }
    }

    /// `lod_bias` clamped to `±`[`MAX_LOD_BIAS`] (NaN gives 0).
    #[inline]
    #[must_use]
    pub fn effective_lod_bias(&self) -> f32 {
        if self.lod_bias.is_nan() {
            0.0
        } else {
            self.lod_bias.clamp(-MAX_LOD_BIAS, MAX_LOD_BIAS)
        }
    }

    /// Whether a wrap mode reads the border colour.
    #[inline]
    #[must_use]
    pub fn uses_border(&self) -> bool {
        self.wrap_s == Wrap::ClampToBorder || self.wrap_t == Wrap::ClampToBorder
    }

    /// The per-draw pipeline: anisotropic filtering when `max_anisotropy > 1` (by
    /// [`Sampler::aniso`]); the two level-0 fast paths when no LOD is needed (same mag
    /// and min filter, no mipmaps, base level 0, `Repeat`/`ClampToEdge` wraps);
    /// otherwise [`Pipeline::Mipmapped`].
    #[must_use]
    pub fn pipeline(&self) -> Pipeline {
        if self.effective_max_anisotropy() > 1.0 {
            return match self.aniso {
                AnisoMethod::Spec => Pipeline::Aniso,
                AnisoMethod::Feline => Pipeline::Feline,
                AnisoMethod::Ewa => Pipeline::Ewa,
            };
        }
        let simple_wrap = |w: Wrap| matches!(w, Wrap::Repeat | Wrap::ClampToEdge);
        let level0 = self.mipmap_mode == MipmapMode::None
            && self.base_level == 0
            && simple_wrap(self.wrap_s)
            && simple_wrap(self.wrap_t);
        match self.uniform_filter() {
            Some(Filter::Nearest) if level0 => Pipeline::Nearest,
            Some(Filter::Linear) if level0 => Pipeline::Bilinear,
            _ => Pipeline::Mipmapped,
        }
    }

    /// `sub_texel_bits` clamped to [`MAX_SUB_TEXEL_BITS`]; the value the kernels use.
    #[inline]
    #[must_use]
    pub const fn effective_sub_texel_bits(&self) -> u8 {
        clamp_sub_texel_bits(self.sub_texel_bits)
    }

    /// `mipmap_bits` clamped to [`MAX_MIPMAP_BITS`].
    #[inline]
    #[must_use]
    pub const fn effective_mipmap_bits(&self) -> u8 {
        if self.mipmap_bits > MAX_MIPMAP_BITS {
            MAX_MIPMAP_BITS
        } else {
            self.mipmap_bits
        }
    }
}

impl Default for Sampler {
    /// Bilinear, [`Wrap::Repeat`] on both axes, no mipmaps, default precision.
    #[inline]
    fn default() -> Self {
        Self::bilinear(Wrap::Repeat)
    }
}

/// Clamps a sub-texel bit count to [`MAX_SUB_TEXEL_BITS`].
#[inline]
#[must_use]
pub const fn clamp_sub_texel_bits(bits: u8) -> u8 {
    if bits > MAX_SUB_TEXEL_BITS {
        MAX_SUB_TEXEL_BITS
    } else {
        bits
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn default_is_bilinear_repeat_8_bits() {
        let s = Sampler::default();
        assert_eq!(s.mag_filter, Filter::Linear);
        assert_eq!(s.min_filter, Filter::Linear);
        assert_eq!(s.mipmap_mode, MipmapMode::None);
        assert_eq!(s.wrap_s, Wrap::Repeat);
        assert_eq!(s.wrap_t, Wrap::Repeat);
        assert_eq!(s.sub_texel_bits, 8);
        assert_eq!(s.mipmap_bits, 8);
        assert_eq!(s.max_anisotropy, 1.0);
        assert_eq!(s, Sampler::bilinear(Wrap::Repeat));
        assert_eq!(s.pipeline(), Pipeline::Bilinear);
    }

    #[test]
    fn pipelines() {
        assert_eq!(
            Sampler::nearest(Wrap::ClampToEdge).pipeline(),
            Pipeline::Nearest
        );
        assert_eq!(
            Sampler::trilinear(Wrap::Repeat).pipeline(),
            Pipeline::Mipmapped
        );
        assert_eq!(
            Sampler::bilinear(Wrap::ClampToBorder).pipeline(),
            Pipeline::Mipmapped
        );
        assert_eq!(
            Sampler::bilinear(Wrap::MirroredRepeat).pipeline(),
            Pipeline::Mipmapped
        );
        let mixed = Sampler::default().with_filters(Filter::Nearest, Filter::Linear);
        assert_eq!(mixed.pipeline(), Pipeline::Mipmapped);
        for (m, p) in [
            (AnisoMethod::Spec, Pipeline::Aniso),
            (AnisoMethod::Feline, Pipeline::Feline),
            (AnisoMethod::Ewa, Pipeline::Ewa),
        ] {
            assert_eq!(Sampler::anisotropic(Wrap::Repeat, m, 16.0).pipeline(), p);
            // Anisotropy 1 (or NaN, or below 1) is off.
            assert_eq!(
                Sampler::anisotropic(Wrap::Repeat, m, 1.0).pipeline(),
                Pipeline::Mipmapped
            );
            assert_eq!(
                Sampler::anisotropic(Wrap::Repeat, m, f32::NAN).pipeline(),
                Pipeline::Mipmapped
            );
            assert_eq!(
                Sampler::anisotropic(Wrap::Repeat, m, 0.0).pipeline(),
                Pipeline::Mipmapped
            );
        }
        let base1 = Sampler {
            base_level: 1,
            ..Sampler::default()
        };
        assert_eq!(base1.pipeline(), Pipeline::Mipmapped);
    }

    #[test]
    fn clamps() {
        let s = Sampler {
            lod_bias: 100.0,
            max_anisotropy: 1e9,
            sub_texel_bits: 200,
            mipmap_bits: 99,
            ..Sampler::default()
        };
        assert_eq!(s.effective_lod_bias(), MAX_LOD_BIAS);
        assert_eq!(s.effective_max_anisotropy(), MAX_ANISOTROPY);
        assert_eq!(s.effective_sub_texel_bits(), 8);
        assert_eq!(s.effective_mipmap_bits(), 8);
        let s = Sampler {
            lod_bias: f32::NAN,
            ..Sampler::default()
        };
        assert_eq!(s.effective_lod_bias(), 0.0);
        for bits in 0..=MAX_SUB_TEXEL_BITS {
            assert_eq!(clamp_sub_texel_bits(bits), bits);
        }
    }

    #[test]
    fn border_colours() {
        assert_eq!(BorderColor::TransparentBlack.rgba(), [0.0; 4]);
        assert_eq!(BorderColor::OpaqueBlack.rgba(), [0.0, 0.0, 0.0, 1.0]);
        assert_eq!(BorderColor::OpaqueWhite.rgba(), [1.0; 4]);
        assert_eq!(
            BorderColor::Custom([0.1, 0.2, 0.3, 0.4]).rgba(),
            [0.1, 0.2, 0.3, 0.4]
        );
        assert!(Sampler::bilinear(Wrap::ClampToBorder).uses_border());
        assert!(!Sampler::bilinear(Wrap::ClampToEdge).uses_border());
    }
}
