//! Scene data types: vertices, meshes, materials, camera.

use std::fmt;
use std::path::{Path, PathBuf};
use std::sync::Arc;

use glam::{DMat4, DVec3, DVec4, Mat4, Vec2, Vec3};

use crate::procedural::Procedural;
use crate::settings::{SamplerSettings, SceneRender};
use crate::SceneError;

/// Largest accepted image width or height, in pixels.
pub const MAX_SIZE: u32 = 16384;

/// Checks an image size: both sides must be in `1..=MAX_SIZE`.
pub fn check_size(width: u32, height: u32) -> Result<(), SceneError> {
    if width == 0 || height == 0 || width > MAX_SIZE || height > MAX_SIZE {
        Err(SceneError::BadSize { width, height })
    } else {
        Ok(())
    }
}

/// One vertex: object-space position (the model matrix is the identity) and texture
/// coordinates. `uv.y` (GL's `t`) = 0 is texel row 0.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Vertex {
    /// Position in world space.
    pub position: Vec3,
    /// Texture coordinates (u, v); not wrapped, the material's [`texunit::Wrap`] applies.
    pub uv: Vec2,
}

/// An indexed triangle list.
#[derive(Clone, Debug, PartialEq)]
pub struct Mesh {
    /// Name (OBJ object/group name, or the built-in scene's part).
    pub name: String,
    /// The vertices.
    pub vertices: Vec<Vertex>,
    /// Three indices into `vertices` per triangle; front faces are counter-clockwise
    /// as seen by the viewer (OpenGL convention).
    pub indices: Vec<u32>,
    /// Index into [`Scene::materials`].
    pub material: usize,
}

impl Mesh {
    /// Number of triangles (`indices.len() / 3`).
    pub fn triangle_count(&self) -> usize {
        self.indices.len() / 3
    }

    /// The triangles as index triples.
    pub fn triangles(&self) -> impl Iterator<Item = [u32; 3]> + '_ {
        self.indices.chunks_exact(3).map(|t| [t[0], t[1], t[2]])
    }

    /// Checks that the mesh can be drawn: index count a multiple of 3, every index in
    /// range, every position and texture coordinate finite. `path` is only used in the
    /// error (pass an empty path for meshes not loaded from a file).
    pub fn validate(&self, path: &Path) -> Result<(), SceneError> {
        let err = |message: String| SceneError::InvalidMesh {
            path: path.to_path_buf(),
            mesh: self.name.clone(),
            message,
        };
        if self.indices.len() % 3 != 0 {
            return Err(err(format!(
                "index count {} is not a multiple of 3",
                self.indices.len()
            )));
        }
        let n = self.vertices.len();
        if let Some((k, &i)) = self
            .indices
            .iter()
            .enumerate()
            .find(|&(_, &i)| i as usize >= n)
        {
            return Err(err(format!(
                "index {i} (at position {k}) is out of range: the mesh has {n} vertices"
            )));
        }
        if let Some((k, v)) = self
            .vertices
            .iter()
            .enumerate()
            .find(|(_, v)| !v.position.is_finite())
        {
            return Err(err(format!(
                "vertex {k} has a non-finite position {:?}",
                v.position
            )));
        }
        if let Some((k, v)) = self
            .vertices
            .iter()
            .enumerate()
            .find(|(_, v)| !v.uv.is_finite())
        {
            return Err(err(format!(
                "vertex {k} has non-finite texture coordinates {:?}",
                v.uv
            )));
        }
        Ok(())
    }
}

/// How a texture's bytes are to be decoded before filtering.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash, serde::Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum ColorSpace {
    /// sRGB-encoded: decode to linear before filtering (image files, by default).
    Srgb,
    /// Filtered as stored (UNORM): data textures and the procedural ones, by default.
    #[default]
    Linear,
}

impl ColorSpace {
    /// The name used in scene files.
    #[must_use]
    pub fn name(self) -> &'static str {
        match self {
            Self::Srgb => "srgb",
            Self::Linear => "linear",
        }
    }
}

/// A texture plus how it is addressed and sampled.
#[derive(Clone)]
pub struct Material {
    /// Name (for messages).
    pub name: String,
    /// The level-0 texture (shared between scenes and threads).
    pub texture: Arc<texunit::Texture>,
    /// Wrap mode, in u and in v: the texture unit's mode for
    /// [`SamplerSettings::wrap_s`] (repeat by default; the renderer uses one mode for
    /// both axes, `sampler` keeps both).
    pub wrap: texunit::Wrap,
    /// Everything the scene says about sampling this texture (`None` = not set).
    pub sampler: SamplerSettings,
    /// How the texture's bytes are decoded.
    pub color_space: ColorSpace,
    /// The exact signal behind `texture`, for procedural textures.
    pub procedural: Option<Procedural>,
    /// The file the texture came from, for image textures.
    pub source: Option<PathBuf>,
}

impl Material {
    /// A linear (UNORM) texture with default sampler settings (repeat).
    #[must_use]
    pub fn new(name: impl Into<String>, texture: Arc<texunit::Texture>) -> Self {
        Self {
            name: name.into(),
            texture,
            wrap: texunit::Wrap::Repeat,
            sampler: SamplerSettings::default(),
            color_space: ColorSpace::Linear,
            procedural: None,
            source: None,
        }
    }

    /// Sets the sampler settings and derives [`Material::wrap`] from them.
    #[must_use]
    pub fn with_sampler(mut self, sampler: SamplerSettings) -> Self {
        self.wrap = sampler.wrap_s().to_texunit();
        self.sampler = sampler;
        self
    }
}

impl fmt::Debug for Material {
    // Never prints the texels: only the size.
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.debug_struct("Material")
            .field("name", &self.name)
            .field(
                "texture",
                &format_args!("{}x{} RGBA8", self.texture.width(), self.texture.height()),
            )
            .field("wrap", &self.wrap)
            .field("sampler", &self.sampler)
            .field("color_space", &self.color_space)
            .field(
                "procedural",
                &self.procedural.as_ref().map(Procedural::kind),
            )
            .field("source", &self.source)
            .finish()
    }
}

/// View and projection matrices, in f64 (the peer computes them with numpy in f64).
/// OpenGL conventions: right-handed eye space looking down -z, clip z in [-w, w].
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Camera {
    /// World -> eye (gluLookAt).
    pub view: DMat4,
    /// Eye -> clip (gluPerspective).
    pub proj: DMat4,
}

impl Camera {
    /// gluLookAt(eye, target, up) + gluPerspective(fovy_deg, aspect, near, far), the same as
    /// glam's `DMat4::look_at_rh` / `DMat4::perspective_rh_gl`, but evaluated with the
    /// operation order of the peer's `look_at` / `perspective` (numpy) so the rounding
    /// matches it.
    pub fn look_at_perspective(
        eye: DVec3,
        target: DVec3,
        up: DVec3,
        fovy_deg: f64,
        aspect: f64,
        near: f64,
        far: f64,
    ) -> Camera {
        Camera {
            view: look_at(eye, target, up),
            proj: perspective(fovy_deg, aspect, near, far),
        }
    }

    /// `proj * view` in f64.
    pub fn view_proj(&self) -> DMat4 {
        self.proj * self.view
    }

    /// `proj * view` computed in f64, then rounded to f32: what the peer uploads as
    /// `u_mvp` (`(proj @ view).astype("f4")`; the model matrix is the identity).
    pub fn view_proj_f32(&self) -> Mat4 {
        self.view_proj().as_mat4()
    }

    /// The eye position in world space (recovered from the view matrix).
    pub fn eye(&self) -> DVec3 {
        self.view.inverse().w_axis.truncate()
    }
}

/// The peer's `look_at` (gluLookAt): `f = normalize(target - eye)`,
/// `s = normalize(f × up)`, `u = s × f`; rows `s, u, -f`, translation
/// `-s·eye, -u·eye, f·eye`.
fn look_at(eye: DVec3, target: DVec3, up: DVec3) -> DMat4 {
    let f = target - eye;
    let f = f / norm(f);
    let s = cross(f, up);
    let s = s / norm(s);
    let u = cross(s, f);
    // Row-major rows, transposed into glam's columns.
    DMat4::from_cols(
        DVec4::new(s.x, u.x, -f.x, 0.0),
        DVec4::new(s.y, u.y, -f.y, 0.0),
        DVec4::new(s.z, u.z, -f.z, 0.0),
        DVec4::new(-dot(s, eye), -dot(u, eye), dot(f, eye), 1.0),
    )
}

/// The peer's `perspective` (gluPerspective).
fn perspective(fovy_deg: f64, aspect: f64, near: f64, far: f64) -> DMat4 {
    let f = 1.0 / (fovy_deg.to_radians() / 2.0).tan();
    let m00 = f / aspect;
    let m11 = f;
    let m22 = (far + near) / (near - far);
    let m23 = 2.0 * far * near / (near - far);
    DMat4::from_cols(
        DVec4::new(m00, 0.0, 0.0, 0.0),
        DVec4::new(0.0, m11, 0.0, 0.0),
        DVec4::new(0.0, 0.0, m22, -1.0),
        DVec4::new(0.0, 0.0, m23, 0.0),
    )
}

fn dot(a: DVec3, b: DVec3) -> f64 {
    a.x * b.x + a.y * b.y + a.z * b.z
}

fn norm(a: DVec3) -> f64 {
    dot(a, a).sqrt()
}

/// numpy's `np.cross` for 3-vectors.
fn cross(a: DVec3, b: DVec3) -> DVec3 {
    DVec3::new(
        a.y * b.z - a.z * b.y,
        a.z * b.x - a.x * b.z,
        a.x * b.y - a.y * b.x,
    )
}

/// Everything needed to render one frame.
#[derive(Clone, Debug)]
pub struct Scene {
    /// Scene name.
    pub name: String,
    /// Image width in pixels.
    pub width: u32,
    /// Image height in pixels.
    pub height: u32,
    /// Clear colour, RGBA8 bytes.
    pub clear_rgba8: [u8; 4],
    /// The camera (aspect = width / height).
    pub camera: Camera,
    /// The meshes.
    pub meshes: Vec<Mesh>,
    /// The materials, indexed by [`Mesh::material`].
    pub materials: Vec<Material>,
    /// Render settings the scene asks for (`None` fields: not set).
    pub render: SceneRender,
}

impl Scene {
    /// Whether the scene renders to an sRGB target: some material has an sRGB
    /// texture. Colours are then filtered and resolved in linear light and stored
    /// encoded (the renderer and the reference both follow this rule).
    #[must_use]
    pub fn srgb_target(&self) -> bool {
        self.materials
            .iter()
            .any(|m| m.texture.format() == texunit::Format::Rgba8Srgb)
    }

    /// Total number of triangles over all meshes.
    pub fn triangle_count(&self) -> usize {
        self.meshes.iter().map(Mesh::triangle_count).sum()
    }

    /// Total number of vertices over all meshes.
    pub fn vertex_count(&self) -> usize {
        self.meshes.iter().map(|m| m.vertices.len()).sum()
    }

    /// Checks the size, every mesh ([`Mesh::validate`]) and every mesh's material index.
    pub fn validate(&self) -> Result<(), SceneError> {
        check_size(self.width, self.height)?;
        for m in &self.meshes {
            m.validate(Path::new(""))?;
            if m.material >= self.materials.len() {
                return Err(SceneError::InvalidMesh {
                    path: Default::default(),
                    mesh: m.name.clone(),
                    message: format!(
                        "material index {} out of range: the scene has {} materials",
                        m.material,
                        self.materials.len()
                    ),
                });
            }
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn close(a: DMat4, b: DMat4, tol: f64) -> bool {
        a.to_cols_array()
            .iter()
            .zip(b.to_cols_array().iter())
            .all(|(x, y)| (x - y).abs() <= tol)
    }

    #[test]
    fn camera_agrees_with_glam_gl_matrices() {
        let eye = DVec3::new(0.3, 1.7, 2.9);
        let target = DVec3::new(-0.5, 0.2, -1.0);
        let up = DVec3::Y;
        let cam = Camera::look_at_perspective(eye, target, up, 55.0, 1.5, 0.05, 300.0);
        assert!(close(cam.view, DMat4::look_at_rh(eye, target, up), 1e-12));
        let p = DMat4::perspective_rh_gl(55f64.to_radians(), 1.5, 0.05, 300.0);
        assert!(close(cam.proj, p, 1e-12));
        assert!((cam.eye() - eye).length() < 1e-12);
        // The target lies on the view axis, in front of the eye.
        let t = cam.view.transform_point3(target);
        assert!(t.x.abs() < 1e-12 && t.y.abs() < 1e-12 && t.z < 0.0);
    }

    #[test]
    fn perspective_maps_near_and_far_to_minus_one_and_one() {
        let cam = Camera::look_at_perspective(
            DVec3::ZERO,
            DVec3::NEG_Z,
            DVec3::Y,
            60.0,
            16.0 / 9.0,
            0.1,
            1000.0,
        );
        let n = cam.proj * DVec4::new(0.0, 0.0, -0.1, 1.0);
        let f = cam.proj * DVec4::new(0.0, 0.0, -1000.0, 1.0);
        assert!((n.z / n.w + 1.0).abs() < 1e-9);
        assert!((f.z / f.w - 1.0).abs() < 1e-9);
        // gluPerspective constants from the peer README.
        assert!((cam.proj.y_axis.y - 1.7320508).abs() < 1e-7);
        assert!((cam.proj.x_axis.x - 0.9742786).abs() < 1e-7);
        assert!((cam.proj.z_axis.z + 1.0002000).abs() < 1e-7);
        assert!((cam.proj.w_axis.z + 0.2000200).abs() < 1e-7);
        assert_eq!(cam.proj.z_axis.w, -1.0);
    }

    #[test]
    fn size_limits() {
        assert!(check_size(1, 1).is_ok());
        assert!(check_size(MAX_SIZE, MAX_SIZE).is_ok());
        for (w, h) in [(0, 10), (10, 0), (MAX_SIZE + 1, 10), (10, MAX_SIZE + 1)] {
            match check_size(w, h) {
                Err(SceneError::BadSize { width, height }) => assert_eq!((width, height), (w, h)),
                other => panic!("expected BadSize, got {other:?}"),
            }
        }
    }

    #[test]
    fn validate_catches_bad_meshes() {
        let v = |x: f32| Vertex {
            position: Vec3::new(x, 0.0, 0.0),
            uv: Vec2::ZERO,
        };
        let good = Mesh {
            name: "m".into(),
            vertices: vec![v(0.0), v(1.0), v(2.0)],
            indices: vec![0, 1, 2],
            material: 0,
        };
        assert!(good.validate(Path::new("")).is_ok());
        let mut bad = good.clone();
        bad.indices = vec![0, 1, 3];
        let e = bad.validate(Path::new("x.obj")).unwrap_err().to_string();
        assert!(e.contains("out of range") && e.contains("x.obj"), "{e}");
        let mut bad = good.clone();
        bad.vertices[1].position.y = f32::NAN;
        assert!(matches!(
            bad.validate(Path::new("")),
            Err(SceneError::InvalidMesh { .. })
        ));
        let mut bad = good.clone();
        bad.vertices[2].uv.x = f32::INFINITY;
        assert!(bad.validate(Path::new("")).is_err());
        let mut bad = good;
        bad.indices.push(0);
        assert!(bad.validate(Path::new("")).is_err());
    }
}
