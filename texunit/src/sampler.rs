//! Sampler state (Vulkan-like `VkSamplerCreateInfo` subset).
//!
//! Construct samplers with [`Sampler::nearest`], [`Sampler::bilinear`],
//! [`Sampler::default`] or struct-update syntax (`..Sampler::default()`), so
//! that code keeps compiling when later stages add fields (mipmap mode, LOD
//! bias and clamps, anisotropy).

/// Texel filter used for magnification or minification.
///
/// Closed set; later stages add no variants here (mipmapping is a separate
/// sampler field).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Filter {
    /// Nearest texel: `i = floor(u)`, one texel fetch.
    Nearest,
    /// Bilinear blend of the 2x2 texels around `u - 0.5`, four texel fetches.
    Linear,
}

/// Wrap mode applied to integer texel coordinates (Vulkan "Wrapping Operation").
///
/// Closed set; later stages add `MirroredRepeat`, `ClampToBorder` and
/// `MirrorClampToEdge`.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash)]
pub enum Wrap {
    /// `i mod size` (euclidean, so `-1` maps to `size - 1`).
    #[default]
    Repeat,
    /// `clamp(i, 0, size - 1)`.
    ClampToEdge,
}

/// Default number of sub-texel fraction bits for linear filtering weights.
pub const DEFAULT_SUB_TEXEL_BITS: u8 = 8;

/// Largest supported number of sub-texel fraction bits; larger requests are
/// clamped to this value (see [`Sampler::effective_sub_texel_bits`]).
///
/// With at most 8 bits every bilinear weight product and partial sum is an
/// integer below `2^24`, so filtering is exact in `f32` (see
/// [`BilinearKernel`](crate::BilinearKernel)).
pub const MAX_SUB_TEXEL_BITS: u8 = 8;

/// Sampler state.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub struct Sampler {
    /// Filter used when the quad is magnified (`lambda <= 0`).
    pub mag_filter: Filter,
    /// Filter used when the quad is minified (`lambda > 0`).
    pub min_filter: Filter,
    /// Wrap mode along `s` (texture x).
    pub wrap_s: Wrap,
    /// Wrap mode along `t` (texture y).
    pub wrap_t: Wrap,
    /// Fraction bits kept in the linear filter weights (Vulkan
    /// `subTexelPrecisionBits`); clamped to [`MAX_SUB_TEXEL_BITS`].
    pub sub_texel_bits: u8,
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

    /// `filter` for both magnification and minification, `wrap` on both axes,
    /// [`DEFAULT_SUB_TEXEL_BITS`].
    #[inline]
    #[must_use]
    pub const fn with_filter(filter: Filter, wrap: Wrap) -> Self {
        Self {
            mag_filter: filter,
            min_filter: filter,
            wrap_s: wrap,
            wrap_t: wrap,
            sub_texel_bits: DEFAULT_SUB_TEXEL_BITS,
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
    ///
    /// `Some` means the LOD computation can be skipped for the whole draw: call
    /// [`sample_quad_with`](crate::sample_quad_with) with the matching kernel.
    #[inline]
    #[must_use]
    pub const fn uniform_filter(&self) -> Option<Filter> {
        match (self.mag_filter, self.min_filter) {
            (Filter::Nearest, Filter::Nearest) => Some(Filter::Nearest),
            (Filter::Linear, Filter::Linear) => Some(Filter::Linear),
            _ => None,
        }
    }

    /// `sub_texel_bits` clamped to [`MAX_SUB_TEXEL_BITS`]; the value the kernels use.
    #[inline]
    #[must_use]
    pub const fn effective_sub_texel_bits(&self) -> u8 {
        clamp_sub_texel_bits(self.sub_texel_bits)
    }
}

impl Default for Sampler {
    /// Bilinear, [`Wrap::Repeat`] on both axes, [`DEFAULT_SUB_TEXEL_BITS`].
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
        assert_eq!(s.wrap_s, Wrap::Repeat);
        assert_eq!(s.wrap_t, Wrap::Repeat);
        assert_eq!(s.sub_texel_bits, 8);
        assert_eq!(s, Sampler::bilinear(Wrap::Repeat));
    }

    #[test]
    fn constructors_set_both_filters_and_wraps() {
        let n = Sampler::nearest(Wrap::ClampToEdge);
        assert_eq!(
            (n.mag_filter, n.min_filter),
            (Filter::Nearest, Filter::Nearest)
        );
        assert_eq!((n.wrap_s, n.wrap_t), (Wrap::ClampToEdge, Wrap::ClampToEdge));
        assert_eq!(n.sub_texel_bits, DEFAULT_SUB_TEXEL_BITS);

        let b = Sampler::bilinear(Wrap::ClampToEdge);
        assert_eq!(
            (b.mag_filter, b.min_filter),
            (Filter::Linear, Filter::Linear)
        );
    }

    #[test]
    fn builders_replace_only_their_fields() {
        let s = Sampler::default()
            .with_filters(Filter::Nearest, Filter::Linear)
            .with_wrap(Wrap::Repeat, Wrap::ClampToEdge)
            .with_sub_texel_bits(4);
        assert_eq!(
            s,
            Sampler {
                mag_filter: Filter::Nearest,
                min_filter: Filter::Linear,
                wrap_s: Wrap::Repeat,
                wrap_t: Wrap::ClampToEdge,
                sub_texel_bits: 4,
            }
        );
    }

    #[test]
    fn uniform_filter_only_when_equal() {
        assert_eq!(
            Sampler::nearest(Wrap::Repeat).uniform_filter(),
            Some(Filter::Nearest)
        );
        assert_eq!(
            Sampler::bilinear(Wrap::Repeat).uniform_filter(),
            Some(Filter::Linear)
        );
        let mixed = Sampler::default().with_filters(Filter::Nearest, Filter::Linear);
        assert_eq!(mixed.uniform_filter(), None);
        let mixed = Sampler::default().with_filters(Filter::Linear, Filter::Nearest);
        assert_eq!(mixed.uniform_filter(), None);
    }

    #[test]
    fn sub_texel_bits_clamp() {
        for bits in 0..=MAX_SUB_TEXEL_BITS {
            assert_eq!(clamp_sub_texel_bits(bits), bits);
        }
        for bits in MAX_SUB_TEXEL_BITS + 1..=u8::MAX {
            assert_eq!(clamp_sub_texel_bits(bits), MAX_SUB_TEXEL_BITS);
        }
        assert_eq!(
            Sampler::default()
                .with_sub_texel_bits(200)
                .effective_sub_texel_bits(),
            8
        );
    }
}
