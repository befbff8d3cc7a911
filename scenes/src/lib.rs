//! Scene descriptions for texrast: geometry, camera, materials.
//!
//! * [`builtin()`] builds the two reference scenes of the peer benchmark
//!   (`shared/peers/llvmpipe_bench.py`): `"plane"` and `"sphere"` (the peer's `"mesh"`),
//!   vertex for vertex, index for index, with the same camera and texture.
//! * [`load_obj`] / [`obj_scene`] load a user's Wavefront OBJ file.
//! * [`checker_texture`] is the peer's 1024x1024 checker texture.
//!
//! Conventions (the peer's, i.e. OpenGL's): right-handed world, +y up, column vectors,
//! `p_clip = P · V · p`, NDC in [-1, 1]³, front faces counter-clockwise in NDC.
//! Texture coordinate `t = 0` (the `v` of a vertex's `uv`) is texel row 0, the first row
//! of the texture's bytes.

pub mod builtin;
pub mod checker;
pub mod error;
pub mod obj;
pub mod scene;

pub use builtin::{builtin, builtin_names};
pub use checker::checker_texture;
pub use error::SceneError;
pub use obj::{load_obj, obj_scene};
pub use scene::{check_size, Camera, Material, Mesh, Scene, Vertex, MAX_SIZE};
