//! Sampler and render settings a scene may carry.
//!
//! These are plain, validated values: every field is optional (`None` = the scene does
//! not say, so the command line or the renderer's default decides). The scenes crate
//! does not interpret them; the renderer maps them onto the texture unit and the
//! rasterizer. Names follow the command line and the TOML format (kebab-case).

use serde::Deserialize;

use crate::color::Rgba;

/// Texture filter.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum FilterMode {
    /// Nearest texel.
    Nearest,
    /// Bilinear, level 0 (or the selected level).
    Bilinear,
    /// Bilinear in the two nearest mip levels, blended.
    Trilinear,
    /// Anisotropic: several trilinear probes along the footprint's major axis.
    Aniso,
    /// Feline (McCormack et al. 1999): Gaussian-weighted probes along the major axis.
    Feline,
    /// Elliptical weighted average (Heckbert).
    Ewa,
}

impl FilterMode {
    /// The name used in scene files and on the command line.
    #[must_use]
    pub fn name(self) -> &'static str {
        match self {
            Self::Nearest => "nearest",
            Self::Bilinear => "bilinear",
            Self::Trilinear => "trilinear",
            Self::Aniso => "aniso",
            Self::Feline => "feline",
            Self::Ewa => "ewa",
        }
    }

    /// Whether the filter reads mip levels above 0.
    #[must_use]
    pub fn uses_mipmaps(self) -> bool {
        !matches!(self, Self::Nearest | Self::Bilinear)
    }
}

/// How the level of detail is computed from the texel-space derivatives.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum LodFormula {
    /// From the axes of the exact footprint ellipse.
    Exact,
    /// `sqrt((du/dx)² + (dv/dx)²)` per screen axis, the larger of the two.
    Length,
    /// The largest absolute derivative.
    MaxAbs,
}

/// Wrap mode of one texture axis (Vulkan's five).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum WrapMode {
    /// Tile the texture.
    #[default]
    Repeat,
    /// Tile, mirroring every other copy.
    MirroredRepeat,
    /// Clamp to the edge texels.
    ClampToEdge,
    /// Outside the texture, use the border colour.
    ClampToBorder,
    /// Mirror once around 0, then clamp.
    MirrorClampToEdge,
}

impl WrapMode {
    /// The name used in scene files.
    #[must_use]
    pub fn name(self) -> &'static str {
        match self {
            Self::Repeat => "repeat",
            Self::MirroredRepeat => "mirrored-repeat",
            Self::ClampToEdge => "clamp-to-edge",
            Self::ClampToBorder => "clamp-to-border",
            Self::MirrorClampToEdge => "mirror-clamp-to-edge",
        }
    }

    /// The texture unit's wrap mode.
    #[must_use]
    pub fn to_texunit(self) -> texunit::Wrap {
        match self {
            Self::Repeat => texunit::Wrap::Repeat,
            Self::MirroredRepeat => texunit::Wrap::MirroredRepeat,
            Self::ClampToEdge => texunit::Wrap::ClampToEdge,
            Self::ClampToBorder => texunit::Wrap::ClampToBorder,
            Self::MirrorClampToEdge => texunit::Wrap::MirrorClampToEdge,
        }
    }
}

/// A border colour: one of Vulkan's named ones or any RGBA value.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum BorderColor {
    /// (0, 0, 0, 0).
    TransparentBlack,
    /// (0, 0, 0, 1).
    OpaqueBlack,
    /// (1, 1, 1, 1).
    OpaqueWhite,
    /// Any colour, components in [0, 1].
    Custom([f32; 4]),
}

impl BorderColor {
    /// The colour as RGBA in [0, 1].
    #[must_use]
    pub fn rgba(self) -> [f32; 4] {
        match self {
            Self::TransparentBlack => [0.0; 4],
            Self::OpaqueBlack => [0.0, 0.0, 0.0, 1.0],
            Self::OpaqueWhite => [1.0; 4],
            Self::Custom(c) => c,
        }
    }
}

impl<'de> Deserialize<'de> for BorderColor {
    fn deserialize<D: serde::Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        #[derive(Deserialize)]
        #[serde(
            untagged,
            expecting = "a border colour: \"transparent-black\", \"opaque-black\", \"opaque-white\", \"#rrggbbaa\" or [r, g, b, a] in 0..1"
        )]
        enum Repr {
            Name(String),
            List(Vec<f64>),
        }
        let colour = match Repr::deserialize(d)? {
            Repr::Name(n) => match n.as_str() {
                "transparent-black" => return Ok(Self::TransparentBlack),
                "opaque-black" => return Ok(Self::OpaqueBlack),
                "opaque-white" => return Ok(Self::OpaqueWhite),
                _ => Rgba::parse_hex(&n).map_err(|e| {
                    format!("border_color {n:?}: {e}, or one of transparent-black, opaque-black, opaque-white")
                }),
            },
            Repr::List(v) => Rgba::from_list(&v).map_err(|e| format!("border_color: {e}")),
        };
        colour
            .map(|c| Self::Custom(c.0))
            .map_err(serde::de::Error::custom)
    }
}

/// The filter that builds mip levels from level 0.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum MipFilter {
    /// 2x2 average.
    Box,
    /// Mitchell–Netravali cubic.
    Mitchell,
    /// Lanczos (windowed sinc).
    Lanczos,
}

/// Everything a material may say about how its texture is sampled. `None` = not set.
#[derive(Clone, Copy, Debug, Default, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SamplerSettings {
    /// Texture filter.
    pub filter: Option<FilterMode>,
    /// Largest anisotropy ratio (≥ 1).
    pub max_aniso: Option<f32>,
    /// LOD formula.
    pub lod: Option<LodFormula>,
    /// Wrap mode for both axes (`wrap_s`/`wrap_t` override it per axis).
    pub wrap: Option<WrapMode>,
    /// Wrap mode across columns (s).
    pub wrap_s: Option<WrapMode>,
    /// Wrap mode down rows (t).
    pub wrap_t: Option<WrapMode>,
    /// Border colour for `clamp-to-border`.
    pub border_color: Option<BorderColor>,
    /// Added to the computed LOD.
    pub lod_bias: Option<f32>,
    /// Lower LOD clamp.
    pub min_lod: Option<f32>,
    /// Upper LOD clamp.
    pub max_lod: Option<f32>,
    /// First mip level used.
    pub base_level: Option<u32>,
    /// Filter that builds the mip levels.
    pub mip_filter: Option<MipFilter>,
    /// Fraction bits of the bilinear weights (0..=8).
    pub sub_texel_bits: Option<u8>,
    /// Fraction bits of the mip blend weight (0..=8).
    pub mipmap_bits: Option<u8>,
}

impl SamplerSettings {
    /// The wrap mode across columns: `wrap_s`, else `wrap`, else repeat.
    #[must_use]
    pub fn wrap_s(&self) -> WrapMode {
        self.wrap_s.or(self.wrap).unwrap_or_default()
    }

    /// The wrap mode down rows: `wrap_t`, else `wrap`, else repeat.
    #[must_use]
    pub fn wrap_t(&self) -> WrapMode {
        self.wrap_t.or(self.wrap).unwrap_or_default()
    }

    /// Checks every set value; the error names the field and the accepted range.
    ///
    /// # Errors
    /// A message such as `max_aniso = 0 must be at least 1`.
    pub fn validate(&self) -> Result<(), String> {
        if let Some(a) = self.max_aniso {
            if !(a >= 1.0 && a.is_finite()) {
                return Err(format!("max_aniso = {a} must be a finite number ≥ 1"));
            }
        }
        for (name, v) in [
            ("lod_bias", self.lod_bias),
            ("min_lod", self.min_lod),
            ("max_lod", self.max_lod),
        ] {
            if let Some(v) = v {
                if !v.is_finite() {
                    return Err(format!("{name} = {v} must be finite"));
                }
            }
        }
        if let (Some(lo), Some(hi)) = (self.min_lod, self.max_lod) {
            if lo > hi {
                return Err(format!("min_lod = {lo} is above max_lod = {hi}"));
            }
        }
        if let Some(b) = self.base_level {
            if b > 15 {
                return Err(format!(
                    "base_level = {b} is too high (textures have at most 16 levels)"
                ));
            }
        }
        for (name, v) in [
            ("sub_texel_bits", self.sub_texel_bits),
            ("mipmap_bits", self.mipmap_bits),
        ] {
            if let Some(v) = v {
                if v > 8 {
                    return Err(format!("{name} = {v} must be between 0 and 8"));
                }
            }
        }
        Ok(())
    }
}

/// Face culling.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum CullSetting {
    /// Drop faces clockwise on screen.
    Back,
    /// Drop faces counter-clockwise on screen.
    Front,
    /// Draw both.
    None,
}

/// The filter that turns samples into pixels.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum ResolveFilter {
    /// Average of the pixel's samples.
    Box,
    /// Triangle (tent) filter.
    Tent,
    /// Gaussian.
    Gaussian,
    /// Mitchell–Netravali cubic with parameters B and C.
    Mitchell,
    /// Catmull–Rom cubic (B = 0, C = 1/2).
    CatmullRom,
    /// Lanczos windowed sinc with parameter a.
    Lanczos,
}

/// How the scene wants to be rendered. `None` = not set. Called `SceneRender` so it does
/// not clash with the rasterizer's `RenderSettings`.
#[derive(Clone, Copy, Debug, Default, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SceneRender {
    /// Image width in pixels.
    pub width: Option<u32>,
    /// Image height in pixels.
    pub height: Option<u32>,
    /// Texture filter for every material without its own.
    pub filter: Option<FilterMode>,
    /// Supersampling factor per axis (1..=8).
    pub ssaa: Option<u32>,
    /// Sample jitter, 0 = regular grid, 1 = stratified.
    pub jitter: Option<f32>,
    /// Seed of the jitter hash.
    pub seed: Option<u64>,
    /// Multisample count (1, 2, 4 or 8).
    pub msaa: Option<u32>,
    /// Resolve filter.
    pub resolve: Option<ResolveFilter>,
    /// Resolve filter radius in pixels (> 0).
    pub filter_radius: Option<f32>,
    /// Gaussian standard deviation in pixels (> 0).
    pub gaussian_sigma: Option<f32>,
    /// Mitchell–Netravali B.
    pub mitchell_b: Option<f32>,
    /// Mitchell–Netravali C.
    pub mitchell_c: Option<f32>,
    /// Lanczos lobes (≥ 1).
    pub lanczos_a: Option<u32>,
    /// Face culling.
    pub cull: Option<CullSetting>,
}

impl SceneRender {
    /// Checks every set value; the error names the field and the accepted range.
    ///
    /// # Errors
    /// A message such as `ssaa = 0 must be between 1 and 8`.
    pub fn validate(&self) -> Result<(), String> {
        for (name, v) in [("width", self.width), ("height", self.height)] {
            if let Some(v) = v {
                if v == 0 || v > crate::MAX_SIZE {
                    return Err(format!(
                        "{name} = {v} must be between 1 and {}",
                        crate::MAX_SIZE
                    ));
                }
            }
        }
        if let Some(k) = self.ssaa {
            if !(1..=8).contains(&k) {
                return Err(format!("ssaa = {k} must be between 1 and 8"));
            }
        }
        if let Some(m) = self.msaa {
            if ![1, 2, 4, 8].contains(&m) {
                return Err(format!("msaa = {m} must be 1, 2, 4 or 8"));
            }
        }
        if let Some(j) = self.jitter {
            if !(0.0..=1.0).contains(&j) {
                return Err(format!("jitter = {j} must be between 0 and 1"));
            }
        }
        for (name, v) in [
            ("filter_radius", self.filter_radius),
            ("gaussian_sigma", self.gaussian_sigma),
        ] {
            if let Some(v) = v {
                if !(v > 0.0 && v.is_finite()) {
                    return Err(format!("{name} = {v} must be a finite number > 0"));
                }
            }
        }
        for (name, v) in [
            ("mitchell_b", self.mitchell_b),
            ("mitchell_c", self.mitchell_c),
        ] {
            if let Some(v) = v {
                if !v.is_finite() {
                    return Err(format!("{name} = {v} must be finite"));
                }
            }
        }
        if let Some(a) = self.lanczos_a {
            if !(1..=8).contains(&a) {
                return Err(format!("lanczos_a = {a} must be between 1 and 8"));
            }
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn sampler(text: &str) -> Result<SamplerSettings, String> {
        toml::from_str::<SamplerSettings>(text).map_err(|e| e.message().to_string())
    }

    #[test]
    fn every_sampler_field_parses() {
        let s = sampler(
            r#"filter = "feline"
max_aniso = 16
lod = "max-abs"
wrap = "mirrored-repeat"
wrap_t = "clamp-to-border"
border_color = "opaque-white"
lod_bias = -0.5
min_lod = 0
max_lod = 10
base_level = 1
mip_filter = "lanczos"
sub_texel_bits = 4
mipmap_bits = 0
"#,
        )
        .unwrap();
        assert_eq!(s.filter, Some(FilterMode::Feline));
        assert_eq!(s.max_aniso, Some(16.0));
        assert_eq!(s.lod, Some(LodFormula::MaxAbs));
        assert_eq!(s.wrap_s(), WrapMode::MirroredRepeat);
        assert_eq!(s.wrap_t(), WrapMode::ClampToBorder);
        assert_eq!(s.border_color.unwrap().rgba(), [1.0; 4]);
        assert_eq!(s.mip_filter, Some(MipFilter::Lanczos));
        assert!(s.validate().is_ok());
        assert_eq!(SamplerSettings::default().wrap_s(), WrapMode::Repeat);
    }

    #[test]
    fn border_colours() {
        let s = sampler("border_color = [0.5, 0.25, 0, 1]").unwrap();
        assert_eq!(
            s.border_color,
            Some(BorderColor::Custom([0.5, 0.25, 0.0, 1.0]))
        );
        let s = sampler("border_color = \"#ff000080\"").unwrap();
        let c = s.border_color.unwrap().rgba();
        assert_eq!(c[0], 1.0);
        assert!((c[3] - 128.0 / 255.0).abs() < 1e-7);
        let e = sampler("border_color = \"pink\"").unwrap_err();
        assert!(e.contains("pink") && e.contains("opaque-white"), "{e}");
        let e = sampler("border_color = [2, 0, 0, 1]").unwrap_err();
        assert!(e.contains("border_color") && e.contains("0..1"), "{e}");
    }

    #[test]
    fn bad_sampler_values_are_named() {
        for (text, word) in [
            ("max_aniso = 0", "max_aniso"),
            ("max_aniso = nan", "max_aniso"),
            ("lod_bias = inf", "lod_bias"),
            ("min_lod = 3\nmax_lod = 1", "min_lod"),
            ("sub_texel_bits = 9", "sub_texel_bits"),
            ("mipmap_bits = 12", "mipmap_bits"),
            ("base_level = 40", "base_level"),
        ] {
            let e = sampler(text).unwrap().validate().unwrap_err();
            assert!(e.contains(word), "{text}: {e}");
        }
        let e = sampler("filter = \"cubic\"").unwrap_err();
        assert!(e.contains("cubic") && e.contains("trilinear"), "{e}");
        let e = sampler("wrapp = \"repeat\"").unwrap_err();
        assert!(e.contains("wrapp") && e.contains("wrap_s"), "{e}");
    }

    #[test]
    fn render_settings_validate() {
        let r: SceneRender = toml::from_str(
            "width = 640\nheight = 480\nfilter = \"ewa\"\nssaa = 4\njitter = 0.5\nseed = 7\n\
             msaa = 4\nresolve = \"catmull-rom\"\nfilter_radius = 2\ngaussian_sigma = 0.5\n\
             mitchell_b = 0.3333\nmitchell_c = 0.3333\nlanczos_a = 3\ncull = \"none\"",
        )
        .unwrap();
        assert!(r.validate().is_ok());
        assert_eq!(r.resolve, Some(ResolveFilter::CatmullRom));
        assert_eq!(r.cull, Some(CullSetting::None));
        for (text, word) in [
            ("ssaa = 0", "ssaa"),
            ("ssaa = 9", "ssaa"),
            ("msaa = 3", "msaa"),
            ("jitter = 1.5", "jitter"),
            ("width = 0", "width"),
            ("height = 100000", "height"),
            ("gaussian_sigma = 0", "gaussian_sigma"),
            ("lanczos_a = 0", "lanczos_a"),
        ] {
            let r: SceneRender = toml::from_str(text).unwrap();
            let e = r.validate().unwrap_err();
            assert!(e.starts_with(word), "{text}: {e}");
        }
    }
}
