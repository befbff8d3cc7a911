//! `texunit`: an emulated GPU texture unit for the `texrast` CPU rasterizer.
//!
//! This first part implements RGBA8 UNORM textures at level 0, nearest and
//! bilinear filtering (for both magnification and minification), the
//! `Repeat` and `ClampToEdge` wrap modes, and texel-fetch counting. The
//! addressing and filtering rules follow the Vulkan specification
//! ("Texel Coordinate Systems", "Wrapping Operation", "Texel Filtering").
//!
//! # Conventions
//!
//! - Normalized coordinates `(s, t)` map to texel space as
//!   `u = s * width`, `v = t * height`; texel `(i, j)` covers
//!   `[i, i + 1) x [j, j + 1)` in texel space.
//! - Row `0` of a [`Texture`] is at `t` near `0`.
//! - Filtered colours are [`glam::Vec4`] in `[0, 1]` (R, G, B, A), each channel
//!   being `byte / 255` (see [`unorm`]).
//! - The rasterizer feeds 2x2 quads ([`QuadCoords`]): lane `0` = top-left,
//!   `1` = top-right, `2` = bottom-left, `3` = bottom-right.
//!
//! # Per-draw dispatch
//!
//! The filter kernel is a type parameter ([`Kernel`]) so the per-pixel path is
//! monomorphised, allocation-free and has no dynamic dispatch. Pick it once per
//! draw:
//!
//! ```
//! use texunit::{
//!     sample_quad, sample_quad_with, BilinearKernel, Filter, NearestKernel, NoCounters,
//!     QuadCoords, Sampler, Texture, Wrap,
//! };
//!
//! let tex = Texture::from_fn(4, 4, |x, y| [(x * 60) as u8, (y * 60) as u8, 0, 255]).unwrap();
//! let sampler = Sampler::nearest(Wrap::Repeat);
//! let quad = QuadCoords::splat(0.3, 0.6);
//! let mut counters = NoCounters;
//! let colours = match sampler.uniform_filter() {
//!     Some(Filter::Nearest) => {
//!         sample_quad_with::<NearestKernel, _>(&tex, &sampler, &quad, 0b1111, &mut counters)
//!     }
//!     Some(Filter::Linear) => {
//!         sample_quad_with::<BilinearKernel, _>(&tex, &sampler, &quad, 0b1111, &mut counters)
//!     }
//!     None => sample_quad(&tex, &sampler, &quad, 0b1111, &mut counters),
//! };
//! assert_eq!(colours[0], texunit::unorm::texel_to_vec4(tex.texel(1, 2)));
//! ```

pub mod address;
pub mod counters;
pub mod filter;
pub mod kernel;
pub mod lanes;
pub mod lod;
pub mod quad;
pub mod sampler;
pub mod texture;
pub mod unorm;

pub use counters::{Counters, FetchCounters, NoCounters};
pub use filter::{BilinearKernel, Kernel, NearestKernel};
pub use quad::{sample_quad, sample_quad_with, QuadCoords};
pub use sampler::{Filter, Sampler, Wrap};
pub use texture::{Texture, TextureError};
