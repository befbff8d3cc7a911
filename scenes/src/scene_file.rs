//! Loading a TOML scene file ([`crate::format`]) into a [`Scene`]: parse, validate every
//! value, read the OBJ, MTL and image files it names (relative to the scene file's
//! folder), build the primitives and procedural textures, place the camera.

use std::collections::HashMap;
use std::path::{Path, PathBuf};
use std::sync::Arc;

use glam::{DMat4, DVec3, DVec4};

use crate::builtin::{checker_material, CLEAR_RGBA8, DEFAULT_HEIGHT, DEFAULT_WIDTH};
use crate::color::Rgba;
use crate::format::{CameraSpec, MaterialSpec, MeshSpec, SceneFile};
use crate::image_texture::{decode_image_texture, MAX_IMAGE_SIDE};
use crate::obj::{fit_camera, parse_obj, ObjMaterial};
use crate::primitive::Primitive;
use crate::procedural::{Procedural, Solid};
use crate::scene::{check_size, Camera, ColorSpace, Material, Mesh, Scene};
use crate::SceneError;

/// Default resolution of a rasterised procedural texture.
pub const DEFAULT_RESOLUTION: u32 = 1024;
/// Default vertical field of view of a look-at camera, degrees.
pub const DEFAULT_FOV_Y: f64 = 60.0;
/// Default near plane.
pub const DEFAULT_NEAR: f64 = 0.1;
/// Default far plane.
pub const DEFAULT_FAR: f64 = 1000.0;

/// Image size requested from outside the file (the command line): each side, when
/// given, wins over the file's `render.width` / `render.height`.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct SizeOverride {
    /// Width in pixels.
    pub width: Option<u32>,
    /// Height in pixels.
    pub height: Option<u32>,
}

/// Where a scene's files come from: a folder, or files compiled into the program (the
/// built-in scenes).
#[derive(Clone, Copy, Debug)]
pub(crate) enum Files<'a> {
    /// Relative paths resolve against this folder.
    Dir(&'a Path),
    /// `(relative path, bytes)`.
    Embedded(&'static [(&'static str, &'static [u8])]),
}

impl Files<'_> {
    fn path(&self, rel: &Path) -> PathBuf {
        match self {
            Self::Dir(d) => d.join(rel),
            Self::Embedded(_) => Path::new("<built-in>").join(rel),
        }
    }

    fn read(&self, rel: &Path) -> Result<Vec<u8>, SceneError> {
        match self {
            Self::Dir(d) => {
                let p = d.join(rel);
                std::fs::read(&p).map_err(|source| SceneError::Io { path: p, source })
            }
            Self::Embedded(files) => files
                .iter()
                .find(|(name, _)| Path::new(name) == rel)
                .map(|(_, b)| b.to_vec())
                .ok_or_else(|| SceneError::Io {
                    path: self.path(rel),
                    source: std::io::ErrorKind::NotFound.into(),
                }),
        }
    }
}

/// Loads a TOML scene file. Relative paths inside it resolve against its folder.
///
/// # Errors
/// [`SceneError::Io`] (the file or one it names cannot be read),
/// [`SceneError::SceneSyntax`] (TOML syntax, unknown keys, wrong types: with line and
/// column), [`SceneError::SceneValue`] (a value out of range, named), and the OBJ and
/// texture errors of the files it names.
pub fn load_scene_file(path: &Path, size: SizeOverride) -> Result<Scene, SceneError> {
    let bytes = std::fs::read(path).map_err(|source| SceneError::Io {
        path: path.to_path_buf(),
        source,
    })?;
    let text = String::from_utf8(bytes).map_err(|_| SceneError::SceneValue {
        path: path.to_path_buf(),
        message: "not UTF-8 text".to_string(),
    })?;
    let dir = path.parent().unwrap_or(Path::new(""));
    let stem = path
        .file_stem()
        .map_or_else(|| "scene".to_string(), |s| s.to_string_lossy().into_owned());
    parse_scene(&text, path, &stem, Files::Dir(dir), size)
}

/// 1-based line and column of byte `offset` in `text`.
fn line_column(text: &str, offset: usize) -> (usize, usize) {
    let mut end = offset.min(text.len());
    while !text.is_char_boundary(end) {
        end -= 1;
    }
    let before = &text[..end];
    let line = before.matches('\n').count() + 1;
    let column = before.rsplit('\n').next().map_or(0, |l| l.chars().count()) + 1;
    (line, column)
}

/// Parses and builds a scene from TOML text. `path` names the file in messages.
pub(crate) fn parse_scene(
    text: &str,
    path: &Path,
    default_name: &str,
    files: Files<'_>,
    size: SizeOverride,
) -> Result<Scene, SceneError> {
    let file: SceneFile = toml::from_str(text).map_err(|e| {
        let (line, column) = e.span().map_or((1, 1), |s| line_column(text, s.start));
        SceneError::SceneSyntax {
            path: path.to_path_buf(),
            line,
            column,
            message: e.message().trim().replace('\n', " "),
        }
    })?;
    let value = |message: String| SceneError::SceneValue {
        path: path.to_path_buf(),
        message,
    };
    file.render
        .validate()
        .map_err(|m| value(format!("render.{m}")))?;
    let width = size.width.or(file.render.width).unwrap_or(DEFAULT_WIDTH);
    let height = size.height.or(file.render.height).unwrap_or(DEFAULT_HEIGHT);
    check_size(width, height)?;

    let mut materials = Vec::new();
    let mut by_name = HashMap::new();
    for (name, spec) in &file.materials {
        let m = build_material(name, spec, files).map_err(|e| match e {
            Built::Value(m) => value(format!("materials.{name}: {m}")),
            Built::Scene(e) => e,
        })?;
        by_name.insert(name.clone(), materials.len());
        materials.push(m);
    }
    let mut builder = MeshBuilder {
        files,
        materials,
        by_name,
        checker: None,
        meshes: Vec::new(),
    };
    if file.meshes.is_empty() {
        return Err(value(
            "the scene has no meshes (add a [[meshes]] table)".to_string(),
        ));
    }
    for (k, spec) in file.meshes.iter().enumerate() {
        builder.add(spec).map_err(|e| match e {
            Built::Value(m) => value(format!("meshes[{k}]: {m}")),
            Built::Scene(e) => e,
        })?;
    }
    // Before framing them, and so that an error names the scene file.
    for m in &builder.meshes {
        m.validate(path)?;
    }
    let aspect = f64::from(width) / f64::from(height);
    let camera = match &file.camera {
        Some(c) => camera(c, aspect).map_err(|m| value(format!("camera: {m}")))?,
        None => fit_camera(&builder.meshes, aspect)
            .ok_or_else(|| value("cannot frame the meshes: give a [camera]".to_string()))?,
    };
    let scene = Scene {
        name: file
            .name
            .clone()
            .unwrap_or_else(|| default_name.to_string()),
        width,
        height,
        clear_rgba8: file.background.map_or(CLEAR_RGBA8, Rgba::to_rgba8),
        camera,
        meshes: builder.meshes,
        materials: builder.materials,
        render: file.render,
    };
    scene.validate()?;
    Ok(scene)
}

/// A build step's failure: a value message (prefixed with its key path by the caller)
/// or a complete error (file errors name their own file).
enum Built {
    Value(String),
    Scene(SceneError),
}

impl From<SceneError> for Built {
    fn from(e: SceneError) -> Self {
        Self::Scene(e)
    }
}

impl From<String> for Built {
    fn from(m: String) -> Self {
        Self::Value(m)
    }
}

fn check_resolution(w: u32, h: u32) -> Result<(), String> {
    if w == 0 || h == 0 || w > MAX_IMAGE_SIDE || h > MAX_IMAGE_SIDE {
        Err(format!(
            "resolution {w}x{h} must be between 1 and {MAX_IMAGE_SIDE} per side"
        ))
    } else {
        Ok(())
    }
}

fn build_material(name: &str, spec: &MaterialSpec, files: Files<'_>) -> Result<Material, Built> {
    spec.sampler
        .validate()
        .map_err(|m| format!("sampler.{m}"))?;
    let material = match (&spec.image, &spec.procedural) {
        (Some(_), Some(_)) => {
            return Err("give either `image` or `procedural`, not both"
                .to_string()
                .into())
        }
        (None, None) => {
            return Err("needs an `image` file or a `procedural` texture"
                .to_string()
                .into())
        }
        (Some(image), None) => {
            if spec.resolution.is_some() {
                return Err("`resolution` applies to procedural textures only"
                    .to_string()
                    .into());
            }
            let rel = Path::new(image);
            let bytes = files.read(rel)?;
            let path = files.path(rel);
            let color_space = spec.color_space.unwrap_or(ColorSpace::Srgb);
            let texture = in_color_space(decode_image_texture(&bytes, &path)?, color_space)?;
            Material {
                color_space,
                source: Some(path),
                ..Material::new(name, Arc::new(texture))
            }
        }
        (None, Some(p)) => {
            p.validate()?;
            let (w, h) = spec
                .resolution
                .map_or((DEFAULT_RESOLUTION, DEFAULT_RESOLUTION), |r| r.size());
            check_resolution(w, h)?;
            let color_space = spec.color_space.unwrap_or(ColorSpace::Linear);
            let texture = in_color_space(p.texture(w, h).map_err(SceneError::from)?, color_space)?;
            Material {
                color_space,
                procedural: Some(p.clone()),
                ..Material::new(name, Arc::new(texture))
            }
        }
    };
    Ok(material.with_sampler(spec.sampler))
}

/// The texture with the format of `color_space`: sRGB textures are decoded to linear
/// by the texture unit before filtering, linear (UNORM) ones are filtered as stored.
fn in_color_space(
    texture: texunit::Texture,
    color_space: ColorSpace,
) -> Result<texunit::Texture, SceneError> {
    match color_space {
        ColorSpace::Linear => Ok(texture),
        ColorSpace::Srgb => Ok(texunit::Texture::from_rgba8_as(
            texture.width(),
            texture.height(),
            texture.as_bytes().to_vec(),
            texunit::Format::Rgba8Srgb,
        )?),
    }
}

struct MeshBuilder<'a> {
    files: Files<'a>,
    materials: Vec<Material>,
    by_name: HashMap<String, usize>,
    /// Index of the default checker material, once added.
    checker: Option<usize>,
    meshes: Vec<Mesh>,
}

impl MeshBuilder<'_> {
    fn named_material(&self, name: &str) -> Result<usize, String> {
        self.by_name.get(name).copied().ok_or_else(|| {
            let mut known: Vec<&str> = self.by_name.keys().map(String::as_str).collect();
            known.sort_unstable();
            format!(
                "material {name:?} is not defined (defined: {})",
                if known.is_empty() {
                    "none".to_string()
                } else {
                    known.join(", ")
                }
            )
        })
    }

    fn checker(&mut self) -> usize {
        *self.checker.get_or_insert_with(|| {
            self.materials.push(checker_material());
            self.materials.len() - 1
        })
    }

    fn add(&mut self, spec: &MeshSpec) -> Result<(), Built> {
        spec.transform.validate()?;
        let primitives = [
            spec.plane.map(Primitive::Plane),
            spec.quad.map(Primitive::Quad),
            spec.sphere.map(Primitive::Sphere),
            spec.cube.map(Primitive::Cube),
            spec.torus.map(Primitive::Torus),
        ];
        let mut given: Vec<Primitive> = primitives.into_iter().flatten().collect();
        let material = spec
            .material
            .as_deref()
            .map(|n| self.named_material(n))
            .transpose()?;
        match (&spec.obj, given.len()) {
            (None, 0) => Err(
                "needs `obj = \"file.obj\"` or one primitive (plane, quad, sphere, cube, torus)"
                    .to_string()
                    .into(),
            ),
            (Some(_), n) if n > 0 => Err("give either `obj` or a primitive, not both"
                .to_string()
                .into()),
            (None, n) if n > 1 => Err(format!(
                "give one primitive per mesh, found {}",
                given
                    .iter()
                    .map(Primitive::kind)
                    .collect::<Vec<_>>()
                    .join(" and ")
            )
            .into()),
            (None, _) => {
                let p = given.remove(0);
                if spec.uv_projection.is_some() {
                    return Err("uv_projection applies to OBJ meshes only"
                        .to_string()
                        .into());
                }
                p.validate().map_err(|m| format!("{}.{m}", p.kind()))?;
                let mut mesh = p.mesh(spec.name.as_deref().unwrap_or(p.kind()));
                spec.transform.apply(&mut mesh);
                mesh.material = match material {
                    Some(m) => m,
                    None => self.checker(),
                };
                self.meshes.push(mesh);
                Ok(())
            }
            (Some(obj), _) => self.add_obj(obj, spec, material),
        }
    }

    fn add_obj(
        &mut self,
        obj: &str,
        spec: &MeshSpec,
        material: Option<usize>,
    ) -> Result<(), Built> {
        let rel = Path::new(obj);
        let bytes = self.files.read(rel)?;
        let path = self.files.path(rel);
        let obj_dir = rel.parent().unwrap_or(Path::new("")).to_path_buf();
        let files = self.files;
        let data = parse_obj(&bytes, &path, spec.uv_projection, |mtl| {
            files.read(&obj_dir.join(mtl)).map_err(|e| e.to_string())
        })?;
        // One scene material per MTL material that a mesh uses.
        let mut mtl_index: HashMap<usize, usize> = HashMap::new();
        for (k, (mut mesh, mtl)) in data.meshes.into_iter().zip(data.mesh_materials).enumerate() {
            spec.transform.apply(&mut mesh);
            if let Some(name) = &spec.name {
                mesh.name = if k == 0 {
                    name.clone()
                } else {
                    format!("{name}#{k}")
                };
            }
            mesh.material = match (material, mtl) {
                (Some(m), _) => m,
                (None, Some(i)) => match mtl_index.get(&i) {
                    Some(&m) => m,
                    None => {
                        let m = self.mtl_material(&data.materials[i], &obj_dir)?;
                        self.materials.push(m);
                        mtl_index.insert(i, self.materials.len() - 1);
                        self.materials.len() - 1
                    }
                },
                (None, None) => self.checker(),
            };
            self.meshes.push(mesh);
        }
        Ok(())
    }

    /// An MTL material: its `map_Kd` texture (sRGB), else a 1x1 texture of its `Kd`
    /// colour, else the checker.
    fn mtl_material(&self, m: &ObjMaterial, obj_dir: &Path) -> Result<Material, Built> {
        if let Some(map) = &m.diffuse_map {
            let rel = obj_dir.join(map);
            let bytes = self.files.read(&rel)?;
            let path = self.files.path(&rel);
            let texture = in_color_space(decode_image_texture(&bytes, &path)?, ColorSpace::Srgb)?;
            return Ok(Material {
                color_space: ColorSpace::Srgb,
                source: Some(path),
                ..Material::new(&m.name, Arc::new(texture))
            });
        }
        if let Some(kd) = m.diffuse {
            let clamp = |x: f32| {
                if x.is_finite() {
                    x.clamp(0.0, 1.0)
                } else {
                    0.0
                }
            };
            let p = Procedural::Solid(Solid {
                color: Rgba([clamp(kd[0]), clamp(kd[1]), clamp(kd[2]), 1.0]),
            });
            let texture = p.texture(1, 1).map_err(SceneError::from)?;
            return Ok(Material {
                procedural: Some(p),
                ..Material::new(&m.name, Arc::new(texture))
            });
        }
        Ok(Material {
            name: m.name.clone(),
            ..checker_material()
        })
    }
}

fn finite<const N: usize>(name: &str, v: [f64; N]) -> Result<[f64; N], String> {
    if v.iter().all(|x| x.is_finite()) {
        Ok(v)
    } else {
        Err(format!("{name} = {v:?} is not finite"))
    }
}

fn rows_to_matrix(name: &str, rows: [[f64; 4]; 4]) -> Result<DMat4, String> {
    for r in rows {
        finite(name, r)?;
    }
    // Rows as written; glam stores columns.
    Ok(DMat4::from_cols_array_2d(&rows).transpose())
}

fn camera(c: &CameraSpec, aspect: f64) -> Result<Camera, String> {
    let look_at = c.eye.is_some()
        || c.target.is_some()
        || c.up.is_some()
        || c.fov_y.is_some()
        || c.near.is_some()
        || c.far.is_some();
    match (c.view, c.projection) {
        (Some(view), Some(proj)) if !look_at => {
            let view = rows_to_matrix("view", view)?;
            let proj = rows_to_matrix("projection", proj)?;
            if view.determinant() == 0.0 || !view.determinant().is_finite() {
                return Err("view matrix is singular".to_string());
            }
            Ok(Camera { view, proj })
        }
        (None, None) => {
            let eye = DVec3::from_array(finite("eye", c.eye.ok_or("needs `eye`")?)?);
            let target = DVec3::from_array(finite("target", c.target.ok_or("needs `target`")?)?);
            let up = DVec3::from_array(finite("up", c.up.unwrap_or([0.0, 1.0, 0.0]))?);
            let [fov] = finite("fov_y", [c.fov_y.unwrap_or(DEFAULT_FOV_Y)])?;
            let [near] = finite("near", [c.near.unwrap_or(DEFAULT_NEAR)])?;
            let [far] = finite("far", [c.far.unwrap_or(DEFAULT_FAR)])?;
            if !(fov > 0.0 && fov < 180.0) {
                return Err(format!("fov_y = {fov} must be between 0 and 180 degrees"));
            }
            if !(near > 0.0 && far > near) {
                return Err(format!("near = {near} and far = {far} need 0 < near < far"));
            }
            let dir = target - eye;
            if dir.length() == 0.0 {
                return Err("eye and target are the same point".to_string());
            }
            if dir.cross(up).length() <= 1e-12 * dir.length() * up.length() {
                return Err("up is parallel to the view direction (or zero)".to_string());
            }
            let cam = Camera::look_at_perspective(eye, target, up, fov, aspect, near, far);
            let probe = cam.view_proj() * DVec4::new(target.x, target.y, target.z, 1.0);
            if !probe.is_finite() {
                return Err("the camera matrices are not finite".to_string());
            }
            Ok(cam)
        }
        _ => Err(
            "give either eye/target (with optional up, fov_y, near, far) or both view and projection"
                .to_string(),
        ),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn parse(text: &str) -> Result<Scene, SceneError> {
        parse_scene(
            text,
            Path::new("test.toml"),
            "test",
            Files::Embedded(&[]),
            SizeOverride::default(),
        )
    }

    fn err(text: &str) -> String {
        let e = parse(text).unwrap_err().to_string();
        assert!(!e.contains('\n'), "multi-line error: {e}");
        e
    }

    const MIN: &str = "[[meshes]]\ncube = {}\n";

    #[test]
    fn minimal_scene_gets_defaults() {
        let s = parse(MIN).unwrap();
        assert_eq!(s.name, "test");
        assert_eq!((s.width, s.height), (1920, 1080));
        assert_eq!(s.clear_rgba8, CLEAR_RGBA8);
        assert_eq!(s.triangle_count(), 12);
        assert_eq!(s.materials.len(), 1);
        assert!(*s.materials[0].texture == crate::checker_texture());
        assert_eq!(s.render, crate::SceneRender::default());
    }

    #[test]
    fn toml_syntax_errors_have_line_and_column() {
        let e = err("name = \"x\"\n[camera\neye = [0, 0, 1]\n");
        assert!(e.starts_with("test.toml:2:"), "{e}");
        let e = err("[[meshes]]\ncube = { size = }\n");
        assert!(e.starts_with("test.toml:2:"), "{e}");
    }

    #[test]
    fn unknown_keys_are_named_with_the_valid_ones() {
        let e = err("nmae = \"x\"\n[[meshes]]\ncube = {}\n");
        assert!(e.contains("test.toml:1:1") && e.contains("nmae"), "{e}");
        assert!(
            e.contains("name") && e.contains("meshes") && e.contains("camera"),
            "{e}"
        );
        let e = err("[[meshes]]\nsphere = { slice = 3 }\n");
        assert!(
            e.contains("test.toml:2:") && e.contains("slice") && e.contains("slices"),
            "{e}"
        );
        let e = err("[render]\nssa = 4\n[[meshes]]\ncube = {}\n");
        assert!(
            e.contains("ssa") && e.contains("ssaa") && e.contains("msaa"),
            "{e}"
        );
    }

    #[test]
    fn values_are_checked_and_named() {
        for (text, words) in [
            (format!("[render]\nssaa = 0\n{MIN}"), &["render.ssaa"][..]),
            (format!("[render]\nwidth = 0\n{MIN}"), &["render.width"]),
            (format!("[render]\nmsaa = 3\n{MIN}"), &["render.msaa"]),
            (
                format!("[materials.m]\nprocedural = {{ kind = \"solid\", color = [1, 1, 1] }}\nsampler = {{ max_aniso = 0 }}\n{MIN}"),
                &["materials.m", "max_aniso"],
            ),
            (
                format!("[materials.m]\nprocedural = {{ kind = \"checker\" }}\nresolution = 100000\n{MIN}"),
                &["materials.m", "resolution"],
            ),
            ("[[meshes]]\nsphere = { slices = 2 }\n".to_string(), &["meshes[0]", "sphere.slices"]),
            ("[[meshes]]\ncube = {}\nsphere = {}\n".to_string(), &["meshes[0]", "sphere and cube"]),
            ("[[meshes]]\nmaterial = \"nope\"\ncube = {}\n".to_string(), &["meshes[0]", "nope"]),
            ("[[meshes]]\n".to_string(), &["meshes[0]", "obj"]),
            ("name = \"x\"\n".to_string(), &["no meshes"]),
            (
                "[[meshes]]\ncube = {}\ntransform = { scale = 0 }\n".to_string(),
                &["meshes[0]", "scale"],
            ),
            (
                "[[meshes]]\ncube = {}\ntransform = { scale = 1e300 }\n".to_string(),
                &["test.toml", "non-finite"],
            ),
        ] {
            let e = err(&text);
            for w in words {
                assert!(e.contains(w), "{text:?}: {e}");
            }
        }
    }

    #[test]
    fn camera_values_are_checked() {
        let cam = |c: &str| format!("[camera]\n{c}\n{MIN}");
        for (c, word) in [
            ("eye = [nan, 0, 3]\ntarget = [0, 0, 0]", "eye"),
            ("eye = [0, 0, 3]\ntarget = [0, inf, 0]", "target"),
            ("eye = [0, 0, 3]\ntarget = [0, 0, 0]\nfov_y = nan", "fov_y"),
            ("eye = [0, 0, 3]\ntarget = [0, 0, 0]\nfov_y = 180", "fov_y"),
            ("eye = [0, 0, 3]\ntarget = [0, 0, 0]\nnear = 0", "near"),
            ("eye = [0, 0, 3]\ntarget = [0, 0, 3]", "same point"),
            ("eye = [0, 3, 0]\ntarget = [0, 0, 0]", "parallel"),
            ("target = [0, 0, 0]", "eye"),
            (
                "view = [[1,0,0,0],[0,1,0,0],[0,0,1,0],[0,0,0,1]]\nprojection = [[1,0,0,0],[0,1,0,0],[0,0,1,0],[0,0,nan,1]]",
                "projection",
            ),
            ("view = [[1,0,0,0],[0,1,0,0],[0,0,1,0],[0,0,0,1]]", "both view and projection"),
        ] {
            let e = err(&cam(c));
            assert!(e.contains("camera") && e.contains(word), "{c}: {e}");
        }
        // Explicit matrices are taken as rows.
        let s = parse(&cam(
            "view = [[1,0,0,5],[0,1,0,0],[0,0,1,0],[0,0,0,1]]\nprojection = [[1,0,0,0],[0,1,0,0],[0,0,-1,-0.2],[0,0,-1,0]]",
        ))
        .unwrap();
        assert_eq!(s.camera.view.w_axis.x, 5.0);
        assert_eq!(s.camera.proj.z_axis.w, -1.0);
    }

    #[test]
    fn size_override_and_settings_are_carried() {
        let text = "[render]\nwidth = 640\nheight = 480\nfilter = \"trilinear\"\nssaa = 2\n\
             [materials.z]\nprocedural = { kind = \"zone-plate\" }\nresolution = [64, 32]\n\
             sampler = { wrap = \"clamp-to-edge\", filter = \"nearest\" }\n\
             [[meshes]]\nplane = {}\nmaterial = \"z\"\n";
        let s = parse(text).unwrap();
        assert_eq!((s.width, s.height), (640, 480));
        assert_eq!(s.render.ssaa, Some(2));
        assert_eq!(s.render.filter, Some(crate::FilterMode::Trilinear));
        let m = &s.materials[0];
        assert_eq!((m.texture.width(), m.texture.height()), (64, 32));
        assert_eq!(m.wrap, texunit::Wrap::ClampToEdge);
        assert_eq!(m.color_space, ColorSpace::Linear);
        assert_eq!(m.texture.format(), texunit::Format::Rgba8Unorm);
        assert!(matches!(m.procedural, Some(Procedural::ZonePlate(_))));
        let s = parse_scene(
            text,
            Path::new("t.toml"),
            "t",
            Files::Embedded(&[]),
            SizeOverride {
                width: Some(100),
                height: None,
            },
        )
        .unwrap();
        assert_eq!((s.width, s.height), (100, 480));
        assert!((s.camera.proj.y_axis.y / s.camera.proj.x_axis.x - 100.0 / 480.0).abs() < 1e-12);
    }

    #[test]
    fn missing_files_are_named() {
        let e =
            err("[materials.m]\nimage = \"gone.png\"\n[[meshes]]\ncube = {}\nmaterial = \"m\"\n");
        assert!(e.contains("gone.png"), "{e}");
        let e = err("[[meshes]]\nobj = \"gone.obj\"\n");
        assert!(e.contains("gone.obj"), "{e}");
    }

    #[test]
    fn line_column_counts_from_one() {
        assert_eq!(line_column("ab\ncd", 0), (1, 1));
        assert_eq!(line_column("ab\ncd", 4), (2, 2));
        assert_eq!(line_column("ab\n", 3), (2, 1));
        assert_eq!(line_column("é\nx", 1), (1, 1));
        assert_eq!(line_column("x", 99), (1, 2));
    }
}
