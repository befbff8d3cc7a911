//! `texunit`: an emulated GPU texture unit for the `texrast` CPU rasterizer.
//!
//! Textures in RGBA8 UNORM, RGBA8 sRGB (decoded to linear before filtering) and
//! RGBA32F, any size, with lazily built mip pyramids ([`mip`]); Vulkan-style sampler
//! state ([`Sampler`]: mag/min filter, mipmap mode, the five wrap modes and border
//! colours, LOD bias and clamps, base level, anisotropy, precision bits); LOD from the
//! quad's derivatives with a selectable formula ([`lod`]); and the filters: nearest,
//! bilinear, every isotropic mipmapped combination (trilinear), spec-style
//! anisotropic probes, Feline and EWA ([`filter`]). Every texel read goes through a
//! [`Counters`] sink, which compiles to nothing when statistics are off.
//!
//! # Conventions
//!
//! - Normalized coordinates `(s, t)` map to a level's texel space as
//!   `u = s * width`, `v = t * height`; texel `(i, j)` covers
//!   `[i, i + 1) x [j, j + 1)` in texel space.
//! - Row `0` of a [`Texture`] is at `t` near `0`.
//! - Filtered colours are linear [`glam::Vec4`] (R, G, B, A); UNORM8 channels are
//!   `byte / 255` (see [`unorm`]).
//! - The rasterizer feeds 2x2 quads ([`QuadCoords`]): lane `0` = top-left,
//!   `1` = top-right, `2` = bottom-left, `3` = bottom-right.
//!
//! # Per-draw dispatch
//!
//! The pipeline is a type parameter ([`QuadKernel`]) so the per-pixel path is
//! monomorphised, allocation-free and has no dynamic dispatch. Pick it once per draw
//! from [`Sampler::pipeline`]:
//!
//! ```
//! use texunit::{
//!     sample_quad_with, MipmapKernel, NoCounters, Pipeline, QuadCoords, Sampler, Texture, Wrap,
//! };
//!
//! let tex = Texture::from_fn(64, 64, |x, y| [(x * 4) as u8, (y * 4) as u8, 0, 255]).unwrap();
//! let sampler = Sampler::trilinear(Wrap::Repeat);
//! assert_eq!(sampler.pipeline(), Pipeline::Mipmapped);
//! // A quad minified 4x: trilinear reads level 2.
//! let d = 4.0 / 64.0;
//! let quad = QuadCoords::new([0.3, 0.3 + d, 0.3, 0.3 + d], [0.6, 0.6, 0.6 + d, 0.6 + d]);
//! let colours = sample_quad_with::<MipmapKernel, _>(&tex, &sampler, &quad, 0b1111, &mut NoCounters);
//! assert_eq!(tex.levels_built(), 3);
//! assert!(colours[0].w == 1.0);
//! ```

pub mod address;
pub mod bound;
pub mod cache;
pub mod counters;
pub mod filter;
pub mod format;
pub mod kernel;
pub mod lanes;
pub mod level;
pub mod lod;
pub mod mip;
pub mod quad;
pub mod sampler;
pub mod texture;
pub mod unorm;
pub mod verify;

#[cfg(test)]
mod test_rng;

pub use bound::BoundSampler;
pub use counters::{Counters, FetchCounters, NoCounters};
pub use filter::{
    AnisoKernel, BilinearKernel, EwaKernel, FelineKernel, Footprint, Kernel, MipmapKernel,
    NearestKernel, QuadKernel,
};
pub use format::Format;
pub use kernel::Kernel1d;
pub use level::Level;
pub use lod::Jacobian;
pub use mip::MipFilter;
pub use quad::{
    quad_footprint, sample_grad, sample_lod, sample_quad, sample_quad_with, FootprintInfo,
    QuadCoords,
};
pub use sampler::{
    AnisoMethod, BorderColor, Filter, LodFormula, MipmapMode, Pipeline, Sampler, Wrap,
};
pub use texture::{Texture, TextureError};
