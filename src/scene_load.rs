//! From the command line's `--scene` value to a [`scenes::Scene`], and from the scene's
//! own settings to the renderer's options (a flag the user gave wins over the file,
//! the file wins over the defaults).

use std::path::Path;

use rasterizer::CullMode;
use scenes::{
    CullSetting, FilterMode, LodFormula, MipFilter, SamplerSettings, Scene, SceneError,
    SizeOverride,
};

use crate::render::{FilterChoice, RenderOptions};

/// What `--scene` names.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum SceneKind {
    /// A TOML scene file.
    Toml,
    /// A Wavefront OBJ file (framed automatically, checker texture).
    Obj,
    /// A built-in scene name.
    Builtin,
}

/// Classifies a `--scene` value by its extension (`.toml`, `.obj`, else a built-in name).
#[must_use]
pub fn scene_kind(spec: &str) -> SceneKind {
    match Path::new(spec)
        .extension()
        .map(|e| e.to_string_lossy().to_ascii_lowercase())
        .as_deref()
    {
        Some("toml") => SceneKind::Toml,
        Some("obj") => SceneKind::Obj,
        _ => SceneKind::Builtin,
    }
}

/// Default image size when neither the command line nor the scene file gives one.
pub const DEFAULT_SIZE: (u32, u32) = (
    scenes::builtin::DEFAULT_WIDTH,
    scenes::builtin::DEFAULT_HEIGHT,
);

/// Loads the scene `spec` names. `size` holds the sides given on the command line;
/// a scene file's `render.width`/`height` fill in the others, then [`DEFAULT_SIZE`].
///
/// # Errors
/// The scene's [`SceneError`] (unknown name, unreadable or invalid file, ...).
pub fn load_scene(spec: &str, size: SizeOverride) -> Result<Scene, SceneError> {
    let w = size.width.unwrap_or(DEFAULT_SIZE.0);
    let h = size.height.unwrap_or(DEFAULT_SIZE.1);
    match scene_kind(spec) {
        SceneKind::Toml => scenes::load_scene_file(Path::new(spec), size),
        SceneKind::Obj => scenes::obj_scene(Path::new(spec), w, h),
        SceneKind::Builtin => scenes::builtin(spec, w, h),
    }
}

/// The renderer's filter for a scene filter.
#[must_use]
pub fn filter_choice(f: FilterMode) -> FilterChoice {
    match f {
        FilterMode::Nearest => FilterChoice::Nearest,
        FilterMode::Bilinear => FilterChoice::Bilinear,
        FilterMode::Trilinear => FilterChoice::Trilinear,
        FilterMode::Aniso => FilterChoice::Aniso,
        FilterMode::Feline => FilterChoice::Feline,
        FilterMode::Ewa => FilterChoice::Ewa,
    }
}

/// The rasterizer's cull mode for a scene's.
#[must_use]
pub fn cull_mode(c: CullSetting) -> CullMode {
    match c {
        CullSetting::Back => CullMode::Back,
        CullSetting::Front => CullMode::Front,
        CullSetting::None => CullMode::None,
    }
}

/// The one value every material that sets it agrees on (`None`: no material sets it,
/// or two disagree).
fn agreed<T: PartialEq + Copy>(
    scene: &Scene,
    get: impl Fn(&SamplerSettings) -> Option<T>,
) -> Option<T> {
    let mut set = scene.materials.iter().filter_map(|m| get(&m.sampler));
    let first = set.next()?;
    set.all(|v| v == first).then_some(first)
}

/// Whether two materials set different values.
fn disagree<T: PartialEq + Copy>(
    scene: &Scene,
    get: impl Fn(&SamplerSettings) -> Option<T>,
) -> bool {
    let set: Vec<T> = scene
        .materials
        .iter()
        .filter_map(|m| get(&m.sampler))
        .collect();
    set.windows(2).any(|w| w[0] != w[1])
}

/// The filter the scene asks for: `render.filter`, else the one filter the materials'
/// samplers agree on.
#[must_use]
pub fn scene_filter(scene: &Scene) -> Option<FilterMode> {
    scene.render.filter.or_else(|| agreed(scene, |s| s.filter))
}

/// Applies the scene's sampler settings that the renderer takes per frame (anisotropy
/// limit, LOD formula, LOD bias, mip filter) to `opts`, each only when its flag was not
/// typed (`given(flag id)`) and the scene's materials agree on one value.
pub fn apply_scene_sampler(scene: &Scene, opts: &mut RenderOptions, given: impl Fn(&str) -> bool) {
    if !given("max_aniso") {
        if let Some(a) = agreed(scene, |s| s.max_aniso) {
            opts.max_aniso = a.min(texunit::sampler::MAX_ANISOTROPY);
        }
    }
    if !given("lod") {
        if let Some(l) = agreed(scene, |s| s.lod) {
            opts.lod = match l {
                LodFormula::Exact => texunit::LodFormula::Exact,
                LodFormula::Length => texunit::LodFormula::Length,
                LodFormula::MaxAbs => texunit::LodFormula::MaxAbs,
            };
        }
    }
    if !given("lod_bias") {
        if let Some(b) = agreed(scene, |s| s.lod_bias) {
            opts.lod_bias = b;
        }
    }
    if !given("mip_filter") {
        if let Some(f) = agreed(scene, |s| s.mip_filter) {
            opts.mip_filter = match f {
                MipFilter::Box => None,
                MipFilter::Mitchell => Some(texunit::MipFilter::mitchell()),
                MipFilter::Lanczos => Some(texunit::MipFilter::lanczos()),
            };
        }
    }
}

/// Settings in the scene that this build does not apply, one message each (the command
/// line prints them as warnings).
#[must_use]
pub fn unapplied_settings(scene: &Scene) -> Vec<String> {
    let mut out = Vec::new();
    let r = &scene.render;
    let per_frame = [
        (
            "filter",
            disagree(scene, |s| s.filter) && r.filter.is_none(),
        ),
        ("max_aniso", disagree(scene, |s| s.max_aniso)),
        ("lod", disagree(scene, |s| s.lod)),
        ("lod_bias", disagree(scene, |s| s.lod_bias)),
        ("mip_filter", disagree(scene, |s| s.mip_filter)),
    ];
    for (name, differs) in per_frame {
        if differs {
            out.push(format!(
                "materials set different sampler.{name} values; the renderer takes one per frame (the default or the flag)"
            ));
        }
    }
    out
}

/// The scene file's anti-aliasing settings, for every AA flag that was not typed
/// (`given` says which were).
#[must_use]
pub fn apply_scene_aa(
    scene: &Scene,
    mut aa: crate::aa_args::AaArgs,
    given: impl Fn(&str) -> bool,
) -> crate::aa_args::AaArgs {
    use crate::aa_args::ResolveArg;
    let r = &scene.render;
    macro_rules! fill {
        ($field:ident) => {
            if !given(stringify!($field)) && r.$field.is_some() {
                aa.$field = r.$field;
            }
        };
    }
    // A typed mode replaces the file's mode (SSAA and MSAA exclude each other).
    if !given("msaa") {
        fill!(ssaa);
    }
    // `msaa = 1` in a file means "off".
    if !given("msaa") && !given("ssaa") {
        if let Some(n) = r.msaa.filter(|&n| n > 1) {
            aa.msaa = Some(n);
        }
    }
    if !given("seed") {
        if let Some(seed) = r.seed {
            aa.seed = seed;
        }
    }
    if !given("resolve") {
        if let Some(f) = r.resolve {
            aa.resolve = match f {
                scenes::ResolveFilter::Box => ResolveArg::Box,
                scenes::ResolveFilter::Tent => ResolveArg::Tent,
                scenes::ResolveFilter::Gaussian => ResolveArg::Gaussian,
                scenes::ResolveFilter::Mitchell => ResolveArg::Mitchell,
                scenes::ResolveFilter::CatmullRom => ResolveArg::CatmullRom,
                scenes::ResolveFilter::Lanczos => ResolveArg::Lanczos,
            };
        }
    }
    // A file may set every parameter; only those of the chosen mode and filter apply
    // (on the command line the others are errors).
    if aa.ssaa.is_some() && aa.msaa.is_none() {
        fill!(jitter);
    }
    match aa.resolve {
        ResolveArg::Box | ResolveArg::Tent => fill!(filter_radius),
        ResolveArg::Gaussian => {
            fill!(filter_radius);
            fill!(gaussian_sigma);
        }
        ResolveArg::Mitchell => {
            fill!(mitchell_b);
            fill!(mitchell_c);
        }
        ResolveArg::CatmullRom => {}
        ResolveArg::Lanczos => fill!(lanczos_a),
    }
    aa
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn scene_samplers_fill_in_unless_the_flag_was_given() {
        let mut s = scenes::builtin("plane", 64, 64).unwrap();
        s.materials[0].sampler = SamplerSettings {
            max_aniso: Some(4.0),
            lod: Some(LodFormula::Exact),
            lod_bias: Some(0.5),
            mip_filter: Some(MipFilter::Lanczos),
            filter: Some(FilterMode::Feline),
            ..SamplerSettings::default()
        };
        assert_eq!(scene_filter(&s), Some(FilterMode::Feline));
        let mut opts = RenderOptions::default();
        apply_scene_sampler(&s, &mut opts, |_| false);
        assert_eq!(opts.max_aniso, 4.0);
        assert_eq!(opts.lod, texunit::LodFormula::Exact);
        assert_eq!(opts.lod_bias, 0.5);
        assert!(opts.mip_filter.is_some());
        let mut opts = RenderOptions::default();
        apply_scene_sampler(&s, &mut opts, |id| id == "lod_bias" || id == "max_aniso");
        assert_eq!((opts.max_aniso, opts.lod_bias), (16.0, 0.0));
        assert_eq!(opts.lod, texunit::LodFormula::Exact);
        // Two materials that disagree: nothing is applied, and a warning says so.
        let mut other = s.materials[0].clone();
        other.sampler.max_aniso = Some(2.0);
        s.materials.push(other);
        let mut opts = RenderOptions::default();
        apply_scene_sampler(&s, &mut opts, |_| false);
        assert_eq!(opts.max_aniso, 16.0);
        assert!(unapplied_settings(&s)
            .iter()
            .any(|w| w.contains("max_aniso")));
    }

    #[test]
    fn kinds_by_extension() {
        assert_eq!(scene_kind("a/b.toml"), SceneKind::Toml);
        assert_eq!(scene_kind("B.TOML"), SceneKind::Toml);
        assert_eq!(scene_kind("m.obj"), SceneKind::Obj);
        assert_eq!(scene_kind("plane"), SceneKind::Builtin);
    }

    #[test]
    fn builtins_keep_the_requested_size_and_report_nothing_unapplied() {
        let s = load_scene(
            "plane",
            SizeOverride {
                width: Some(320),
                height: None,
            },
        )
        .unwrap();
        assert_eq!((s.width, s.height), (320, 1080));
        assert!(unapplied_settings(&s).is_empty());
        assert_eq!(scene_filter(&s), None);
    }
}
