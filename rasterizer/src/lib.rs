//! `rasterizer`: the geometry half of texrast.
//!
//! Data flow, one module per stage:
//!
//! ```text
//! vertex (transform) → clip (homogeneous near/far + guard band) → setup (24.8 snap,
//! edge functions, top-left rule, cull, attribute planes) → bin (64x64 tiles) →
//! raster (16x16 → 4x4 trivial accept/reject → 2x2 quads) → interp (perspective-correct
//! attributes per quad) → shader (one call per quad) → target (depth test, colour)
//! ```
//!
//! [`frame::render`] runs the whole pipeline for a list of draws. Tiles are rendered in
//! parallel with rayon, one tile per task, so colour and depth need no locks and the
//! output is bit-identical for any thread count.
//!
//! The rasterizer does not know how texturing works: it hands each 2x2 [`quad::Quad`]
//! (attributes of all four pixels plus a coverage mask) to a [`shader::QuadShader`].

pub mod aa;
pub mod bin;
pub mod clip;
pub mod fixed;
pub mod frame;
mod fused;
pub mod gl_plane;
pub mod hash;
pub mod interp;
pub mod multisample;
pub mod positions;
pub mod quad;
pub mod raster;
pub mod resolve;
pub mod sample_buffer;
pub mod setup;
pub mod shader;
pub mod stats;
pub mod target;
pub mod vertex;

pub use frame::{render, Draw, FrameError, RenderSettings};
pub use gl_plane::PlaneArithmetic;
pub use quad::{Derivatives, Quad};
pub use setup::CullMode;
pub use shader::QuadShader;
pub use stats::FrameStats;
pub use target::Target;
pub use vertex::{transform, ClipVertex};
