//! Scene descriptions for texrast: geometry, camera, materials, settings.
//!
//! * [`builtin()`] builds the built-in scenes: the two reference scenes of the peer
//!   benchmark (`"plane"` and `"sphere"`, the peer's `"mesh"`, vertex for vertex, with
//!   the same camera and texture), the aliasing test scenes (`"zoneplate"`, `"jaggies"`,
//!   `"moire"`, `"curves"`) and a textured OBJ mesh shipped with the crate (`"knot"`).
//! * [`load_scene_file`] reads a TOML scene file (format: `docs/scene-format.md`).
//! * [`load_obj`] / [`obj_scene`] load a user's Wavefront OBJ file.
//! * [`checker_texture`] is the peer's 1024x1024 checker texture; [`Procedural`] holds
//!   the procedural textures, continuous and rasterised.
//!
//! Conventions (the peer's, i.e. OpenGL's): right-handed world, +y up, column vectors,
//! `p_clip = P · V · p`, NDC in [-1, 1]³, front faces counter-clockwise in NDC.
//! Texture coordinate `t = 0` (the `v` of a vertex's `uv`) is texel row 0, the first row
//! of the texture's bytes.

pub mod builtin;
pub mod checker;
pub mod color;
pub mod error;
pub mod format;
pub mod image_texture;
pub mod knot_asset;
pub mod obj;
pub mod primitive;
pub mod procedural;
pub mod scene;
pub mod scene_file;
pub mod settings;
pub mod uv_projection;

pub use builtin::{builtin, builtin_names};
pub use checker::checker_texture;
pub use error::SceneError;
pub use obj::{load_obj, obj_scene};
pub use procedural::Procedural;
pub use scene::{check_size, Camera, ColorSpace, Material, Mesh, Scene, Vertex, MAX_SIZE};
pub use scene_file::{load_scene_file, SizeOverride};
pub use settings::{
    BorderColor, CullSetting, FilterMode, LodFormula, MipFilter, ResolveFilter, SamplerSettings,
    SceneRender, WrapMode,
};
