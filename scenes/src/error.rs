//! The crate's error type.

use std::path::PathBuf;

/// Everything that can go wrong while building or loading a scene.
#[derive(Debug, thiserror::Error)]
pub enum SceneError {
    /// [`builtin`](crate::builtin()) was asked for a scene it does not know.
    #[error("unknown scene {name:?} (known scenes: {})", .known.join(", "))]
    UnknownScene {
        /// The name that was asked for.
        name: String,
        /// The names that exist.
        known: Vec<String>,
    },
    /// A file could not be read.
    #[error("cannot read {}", .path.display())]
    Io {
        /// The file.
        path: PathBuf,
        /// The underlying error.
        #[source]
        source: std::io::Error,
    },
    /// An OBJ file could not be parsed, or holds nothing to draw.
    #[error("invalid OBJ file {}: {message}", .path.display())]
    Obj {
        /// The file.
        path: PathBuf,
        /// What is wrong with it.
        message: String,
    },
    /// A mesh of an OBJ file has no texture coordinates (`vt`) on every face vertex.
    #[error(
        "mesh {mesh:?} in {} has no texture coordinates on every vertex (texrast needs `vt` for each face vertex)",
        .path.display()
    )]
    MissingUvs {
        /// The file.
        path: PathBuf,
        /// The mesh (OBJ object/group name).
        mesh: String,
    },
    /// A mesh's data is unusable (non-finite values, out-of-range indices, ...).
    #[error("invalid mesh {mesh:?} in {}: {message}", .path.display())]
    InvalidMesh {
        /// The file the mesh came from (empty for meshes not loaded from a file).
        path: PathBuf,
        /// The mesh.
        mesh: String,
        /// What is wrong with it.
        message: String,
    },
    /// The texture unit refused a texture.
    #[error("texture error: {0}")]
    Texture(#[from] texunit::TextureError),
    /// The requested image size is 0 or larger than [`MAX_SIZE`](crate::MAX_SIZE).
    #[error(
        "bad image size {width}x{height}: width and height must be between 1 and {}",
        crate::MAX_SIZE
    )]
    BadSize {
        /// Requested width in pixels.
        width: u32,
        /// Requested height in pixels.
        height: u32,
    },
    /// A texture file is not a readable image.
    #[error("cannot decode texture {}: {message}", .path.display())]
    TextureFile {
        /// The file.
        path: PathBuf,
        /// What is wrong with it.
        message: String,
    },
    /// A texture file is larger than the limit.
    #[error(
        "texture {} is {width}x{height}, larger than the limit of {max} pixels per side",
        .path.display()
    )]
    TextureTooLarge {
        /// The file.
        path: PathBuf,
        /// Its width.
        width: u32,
        /// Its height.
        height: u32,
        /// The limit ([`MAX_IMAGE_SIDE`](crate::image_texture::MAX_IMAGE_SIDE)).
        max: u32,
    },
    /// A scene file is not valid TOML or does not match the scene format.
    #[error("{}:{line}:{column}: {message}", .path.display())]
    SceneSyntax {
        /// The scene file.
        path: PathBuf,
        /// 1-based line of the error.
        line: usize,
        /// 1-based column of the error.
        column: usize,
        /// What is wrong.
        message: String,
    },
    /// A scene file parses but a value is unusable.
    #[error("{}: {message}", .path.display())]
    SceneValue {
        /// The scene file.
        path: PathBuf,
        /// What is wrong (names the key).
        message: String,
    },
}
