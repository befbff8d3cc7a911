//! The TOML scene format, as parsed (`docs/scene-format.md` describes it for users).
//!
//! Every table refuses keys it does not know; the error names the key and lists the
//! valid ones. [`crate::load_scene_file`] turns a parsed [`SceneFile`] into a
//! [`crate::Scene`].

use std::collections::BTreeMap;

use serde::Deserialize;

use crate::color::Rgba;
use crate::primitive::{CubeSpec, PlaneSpec, QuadSpec, SphereSpec, TorusSpec, Transform};
use crate::procedural::Procedural;
use crate::scene::ColorSpace;
use crate::settings::{SamplerSettings, SceneRender};
use crate::uv_projection::UvProjection;

/// A whole scene file.
#[derive(Clone, Debug, Default, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SceneFile {
    /// Scene name (default: the file name without extension).
    pub name: Option<String>,
    /// Clear colour (default: the peer scenes' (64, 128, 192)).
    pub background: Option<Rgba>,
    /// Camera (default: framing every mesh from +z, 20° above).
    pub camera: Option<CameraSpec>,
    /// Output size and render settings.
    #[serde(default)]
    pub render: SceneRender,
    /// Named materials.
    #[serde(default)]
    pub materials: BTreeMap<String, MaterialSpec>,
    /// The meshes, drawn in this order.
    #[serde(default)]
    pub meshes: Vec<MeshSpec>,
}

/// A camera: look-at + perspective, or explicit matrices.
#[derive(Clone, Copy, Debug, Default, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct CameraSpec {
    /// Eye position.
    pub eye: Option<[f64; 3]>,
    /// Point looked at.
    pub target: Option<[f64; 3]>,
    /// Up direction (default +y).
    pub up: Option<[f64; 3]>,
    /// Vertical field of view, degrees (default 60).
    pub fov_y: Option<f64>,
    /// Near plane distance (default 0.1).
    pub near: Option<f64>,
    /// Far plane distance (default 1000).
    pub far: Option<f64>,
    /// Explicit world-to-eye matrix, four rows.
    pub view: Option<[[f64; 4]; 4]>,
    /// Explicit eye-to-clip matrix (OpenGL clip space), four rows.
    pub projection: Option<[[f64; 4]; 4]>,
}

/// Texture resolution: one side for a square, or `[width, height]`.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Deserialize)]
#[serde(
    untagged,
    expecting = "a resolution: a number of texels or [width, height]"
)]
pub enum Resolution {
    /// Square.
    Square(u32),
    /// Width and height.
    Size([u32; 2]),
}

impl Resolution {
    /// Width and height.
    #[must_use]
    pub fn size(self) -> (u32, u32) {
        match self {
            Self::Square(n) => (n, n),
            Self::Size([w, h]) => (w, h),
        }
    }
}

/// A material: an image file or a procedural texture, plus sampler settings.
#[derive(Clone, Debug, Default, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct MaterialSpec {
    /// Image file (PNG), relative to the scene file's folder.
    pub image: Option<String>,
    /// Procedural texture.
    pub procedural: Option<Procedural>,
    /// Resolution of the rasterised procedural texture (default 1024).
    pub resolution: Option<Resolution>,
    /// How the texture's bytes are decoded (default: srgb for images, linear for
    /// procedural textures).
    pub color_space: Option<ColorSpace>,
    /// Sampler settings.
    #[serde(default)]
    pub sampler: SamplerSettings,
}

/// A mesh: an OBJ file or one primitive, with a material and a transform.
#[derive(Clone, Debug, Default, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct MeshSpec {
    /// Name (default: the primitive's kind or the OBJ object names).
    pub name: Option<String>,
    /// OBJ file, relative to the scene file's folder.
    pub obj: Option<String>,
    /// Ground plane.
    pub plane: Option<PlaneSpec>,
    /// Upright rectangle.
    pub quad: Option<QuadSpec>,
    /// UV sphere.
    pub sphere: Option<SphereSpec>,
    /// Cube.
    pub cube: Option<CubeSpec>,
    /// Torus.
    pub torus: Option<TorusSpec>,
    /// Material name (OBJ meshes: overrides the MTL materials).
    pub material: Option<String>,
    /// Model transform.
    #[serde(default)]
    pub transform: Transform,
    /// Texture coordinates for OBJ meshes that have none.
    pub uv_projection: Option<UvProjection>,
}
