//! The texel-cache model: where texels live in memory ([`Layout`],
//! [`TexelMemory`]) and a set-associative LRU cache of lines ([`TexelCache`])
//! that counts hits, misses and bytes read from memory ([`CacheStats`]).
//!
//! # Feeding it
//!
//! - Place every texture once per frame (or once per scene) in one
//!   [`AddressSpace`], with its per-level sizes, bytes per texel (4 for RGBA8
//!   and sRGB, 16 for RGBA32F) and the chosen [`Layout`]. Levels get addresses
//!   whether or not they are ever built, so lazily built mips need no
//!   re-placement.
//! - Give each render thread its own [`TexelCache`] (like a per-core L1), used
//!   for the tiles that thread renders in the order it renders them;
//!   [`CacheStats::merge`] the threads' stats at the end of the frame. Note
//!   that the counts then depend on which tiles each thread got; for
//!   thread-count-invariant numbers, invalidate the cache at each tile start or
//!   run the model on one thread.
//! - One [`TexelCache::access`] per texel fetch, with the address of the texel
//!   *after* wrapping: `mem.address(level, x, y)`. A bilinear tap is
//!   [`TexelCache::access4`] of its 2x2 texels (TL, TR, BL, BR). Texels
//!   replaced by the border colour (clamp-to-border outside the level) are not
//!   memory fetches: skip them. Only the lanes that are actually sampled
//!   (including helper lanes, which hardware also samples) are fed.
//! - The model is tags only (no data), O(ways) per access, allocation-free; when
//!   it is off, do not call it at all (keep it behind the same compile-time
//!   switch as the counters).
//!
//! ```
//! use texunit::cache::{AddressSpace, CacheConfig, Layout, TexelCache};
//!
//! let mut space = AddressSpace::new();
//! let mem = space.place(&[(256, 256), (128, 128)], 4, Layout::Blocked).unwrap();
//! let mut cache = TexelCache::new("16K,64,4".parse::<CacheConfig>().unwrap());
//! // A bilinear tap at texels (10..=11, 20..=21) of level 0: one 4x4 block.
//! let a = |x, y| mem.address(0, x, y);
//! assert_eq!(cache.access4([a(10, 20), a(11, 20), a(10, 21), a(11, 21)]), 3);
//! assert_eq!(cache.stats().misses, 1);
//! assert_eq!(cache.stats().bytes_from_memory, 64);
//! ```
//!
//! # Measured
//!
//! The test `blocked_and_morton_layouts_and_tile_order_miss_less` (module
//! `trace`, run it with `--nocapture` for the table) replays a 512x512-pixel
//! screen sampling a 1024x1024 RGBA8 texture bilinearly at 2 texels per pixel,
//! rotated 30°, through the default `16K,64,4` cache (1,048,576 texel
//! accesses; about 57,000 distinct lines, the compulsory misses):
//!
//! | misses            | linear  | blocked | morton  |
//! |-------------------|---------|---------|---------|
//! | tile order        | 203,711 |  67,820 |  74,698 |
//! | scanline order    | 186,385 | 130,810 | 130,810 |
//! | tiles, cold cache | 203,769 |  69,620 |  74,698 |
//!
//! Blocked or Morton layouts in tile order miss 3x less than linear; tile
//! order halves the misses of the 2-D layouts but not of the linear one; a
//! cache emptied at each 64x64 tile (for thread-count-invariant numbers) costs
//! under 3 % more misses.

pub mod config;
pub mod layout;
pub mod lru;
pub mod memory;
pub mod stats;
#[cfg(test)]
mod trace;

pub use config::{CacheConfig, CacheConfigError, ConfigPart};
pub use layout::{Layout, LayoutParseError, LevelMap};
pub use lru::TexelCache;
pub use memory::{mip_chain, AddressSpace, MemoryError, TexelMemory};
pub use stats::CacheStats;
