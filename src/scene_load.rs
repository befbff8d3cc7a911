//! From the command line's `--scene` value to a [`scenes::Scene`], and from the scene's
//! own settings to the renderer's options (a flag the user gave wins over the file,
//! the file wins over the defaults).

use std::path::Path;

use rasterizer::CullMode;
use scenes::{CullSetting, FilterMode, Scene, SceneError, SizeOverride};

use crate::render::FilterChoice;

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

/// The renderer's filter for a scene filter, where this build has it.
#[must_use]
pub fn filter_choice(f: FilterMode) -> Option<FilterChoice> {
    match f {
        FilterMode::Nearest => Some(FilterChoice::Nearest),
        FilterMode::Bilinear => Some(FilterChoice::Bilinear),
        FilterMode::Trilinear | FilterMode::Aniso | FilterMode::Feline | FilterMode::Ewa => None,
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

/// The filter the scene asks for: `render.filter`, else the one filter every material's
/// sampler names (`None` when unset or when the materials disagree).
#[must_use]
pub fn scene_filter(scene: &Scene) -> Option<FilterMode> {
    scene.render.filter.or_else(|| {
        let mut filters = scene.materials.iter().map(|m| m.sampler.filter);
        let first = filters.next()??;
        filters.all(|f| f == Some(first)).then_some(first)
    })
}

/// Settings in the scene that this build does not apply yet, one message each (the
/// command line prints them as warnings). `filter_applied` says whether the filter in
/// effect came from the command line (then the scene's is overridden, not ignored).
#[must_use]
pub fn unapplied_settings(scene: &Scene, filter_from_cli: bool) -> Vec<String> {
    let mut out = Vec::new();
    let r = &scene.render;
    if !filter_from_cli {
        if let Some(f) = scene_filter(scene) {
            if filter_choice(f).is_none() {
                out.push(format!(
                    "filter {} is not available in this build; rendering with bilinear",
                    f.name()
                ));
            }
        }
    }
    let aa = [
        ("ssaa", r.ssaa.is_some_and(|k| k > 1)),
        ("msaa", r.msaa.is_some_and(|k| k > 1)),
        ("jitter", r.jitter.is_some()),
        ("resolve", r.resolve.is_some()),
    ];
    for (name, set) in aa {
        if set {
            out.push(format!("render.{name} is not applied by this build"));
        }
    }
    for m in &scene.materials {
        let s = &m.sampler;
        for (axis, w) in [("s", s.wrap_s()), ("t", s.wrap_t())] {
            if w.to_texunit().is_none() {
                out.push(format!(
                    "material {:?}: wrap_{axis} = {} is not available in this build; using repeat",
                    m.name,
                    w.name()
                ));
            }
        }
        if s.wrap_s() != s.wrap_t() {
            out.push(format!(
                "material {:?}: separate wrap_s/wrap_t are not applied by this build (wrap_s is used for both)",
                m.name
            ));
        }
        if m.color_space == scenes::ColorSpace::Srgb {
            out.push(format!(
                "material {:?}: sRGB decoding is not applied by this build (filtered as stored)",
                m.name
            ));
        }
    }
    out.dedup();
    out
}

#[cfg(test)]
mod tests {
    use super::*;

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
        assert!(unapplied_settings(&s, false).is_empty());
        assert_eq!(scene_filter(&s), None);
    }
}
