//! The quad shader of a textured mesh and its per-tile statistics.
//!
//! The sampled texel is the colour (no lighting), like the peer scenes' fragment shader
//! `texture(u_tex, v_uv)`. What a frame measures is chosen once per frame by the
//! per-tile state type ([`Local`]): nothing ([`NoCounters`], compiled out), the fetch
//! counters ([`FetchCounters`]), the counters plus the texel-cache model
//! ([`CacheLocal`]), or per-pixel values for a heatmap ([`HeatLocal`]).
//!
//! The cache model is one cache per tile, emptied at the tile's start: a render
//! thread's L1 that is flushed between tiles. That keeps every count independent of
//! which thread rendered which tile (bit-identical for any thread count); keeping the
//! cache warm across a thread's tiles would save under 3 % of the misses (measured in
//! `texunit::cache`'s trace test).

use std::marker::PhantomData;

use glam::Vec4;
use rasterizer::{Quad, QuadShader};
use texunit::cache::{CacheConfig, CacheStats, TexelCache, TexelMemory};
use texunit::{
    quad_footprint, BoundSampler, Counters, FetchCounters, NoCounters, QuadCoords, QuadKernel,
};

/// What a heatmap shows per pixel.
#[derive(Clone, Copy, Debug, PartialEq, Eq, clap::ValueEnum, serde::Serialize)]
#[serde(rename_all = "kebab-case")]
pub enum HeatKind {
    /// The LOD `lambda` the pipeline sampled at.
    Lod,
    /// The footprint ellipse's eccentricity (major / minor axis).
    Aniso,
    /// Texel fetches of the pixel's lookup.
    Fetches,
    /// Texel-cache misses of the pixel's lookup.
    Misses,
}

impl HeatKind {
    /// Title of the heatmap legend.
    #[must_use]
    pub fn title(self) -> &'static str {
        match self {
            Self::Lod => "lod (lambda)",
            Self::Aniso => "footprint eccentricity",
            Self::Fetches => "texel fetches per pixel",
            Self::Misses => "cache misses per pixel",
        }
    }
}

/// Everything a draw's shader reads.
#[derive(Debug)]
pub struct ShaderCtx<'a> {
    /// The material's texture and sampler, bound once for the draw.
    pub bound: BoundSampler<'a>,
    /// Where the texture's texels live (for the cache model).
    pub memory: &'a TexelMemory,
    /// The cache model's geometry.
    pub cache: CacheConfig,
    /// The heatmap being recorded, if any.
    pub heat: Option<HeatKind>,
    /// Frame width (pixel index = y * width + x).
    pub width: u32,
    /// The target is sRGB: shaded (linear) colours are encoded on output.
    pub srgb: bool,
}

/// A textured mesh's quad shader with pipeline `K` and per-tile state `L`.
#[derive(Debug)]
pub struct TexShader<'a, K, L> {
    /// What the shader reads.
    pub ctx: ShaderCtx<'a>,
    kernel: PhantomData<fn() -> (K, L)>,
}

impl<'a, K, L> TexShader<'a, K, L> {
    /// A shader over `ctx`.
    #[must_use]
    pub fn new(ctx: ShaderCtx<'a>) -> Self {
        Self {
            ctx,
            kernel: PhantomData,
        }
    }
}

/// Linear RGB to sRGB-encoded values in `[0, 1]` (alpha stays linear), as a GPU writes
/// an sRGB framebuffer.
fn encode_srgb(c: Vec4) -> Vec4 {
    let e = |v: f32| texunit::format::linear_to_srgb(f64::from(v.clamp(0.0, 1.0))) as f32;
    Vec4::new(e(c.x), e(c.y), e(c.z), c.w)
}

/// Samples the quad's live lanes with pipeline `K`, counting into `c`.
#[inline]
fn sample<K: QuadKernel, C: Counters>(ctx: &ShaderCtx<'_>, quad: &Quad<2>, c: &mut C) -> [Vec4; 4] {
    ctx.bound.sample_quad::<K, C>(&coords(quad), quad.mask, c)
}

/// [`sample`] of two quads, `quads[0]` first.
#[inline]
fn sample_pair<K: QuadKernel, C: Counters>(
    ctx: &ShaderCtx<'_>,
    quads: [&Quad<2>; 2],
    c: &mut C,
) -> [[Vec4; 4]; 2] {
    let q = [coords(quads[0]), coords(quads[1])];
    ctx.bound
        .sample_quad_pair::<K, C>([&q[0], &q[1]], [quads[0].mask, quads[1].mask], c)
}

#[inline]
fn coords(quad: &Quad<2>) -> QuadCoords {
    QuadCoords {
        s: quad.attrs[0],
        t: quad.attrs[1],
    }
}

impl<K: QuadKernel, L: Local> QuadShader<2> for TexShader<'_, K, L> {
    type Local = L;
    const PAIRS: bool = K::PAIRS;

    #[inline]
    fn shade(&self, quad: &Quad<2>, local: &mut L) -> [Vec4; 4] {
        let c = local.shade::<K>(&self.ctx, quad);
        if self.ctx.srgb {
            c.map(encode_srgb)
        } else {
            c
        }
    }

    #[inline]
    fn shade_pair(&self, quads: [&Quad<2>; 2], local: &mut L) -> [[Vec4; 4]; 2] {
        let c = local.shade_pair::<K>(&self.ctx, quads);
        if self.ctx.srgb {
            [c[0].map(encode_srgb), c[1].map(encode_srgb)]
        } else {
            c
        }
    }

    fn merge(total: &mut L, part: L) {
        total.merge_from(part);
    }
}

/// Per-tile state of a frame: how a quad is sampled and what is recorded.
pub trait Local: Default + Send {
    /// Samples the quad's live lanes.
    fn shade<K: QuadKernel>(&mut self, ctx: &ShaderCtx<'_>, quad: &Quad<2>) -> [Vec4; 4];
    /// Samples two quads, `quads[0]` first (the same values and records as two
    /// [`Local::shade`] calls).
    #[inline]
    fn shade_pair<K: QuadKernel>(
        &mut self,
        ctx: &ShaderCtx<'_>,
        quads: [&Quad<2>; 2],
    ) -> [[Vec4; 4]; 2] {
        let first = self.shade::<K>(ctx, quads[0]);
        [first, self.shade::<K>(ctx, quads[1])]
    }
    /// Adds `other` (a later part of the frame) into `self`.
    fn merge_from(&mut self, other: Self);
    /// The counts (zero when nothing was counted).
    fn fetch_counters(&self) -> FetchCounters;
    /// The cache model's statistics, when it ran.
    fn cache_stats(&self) -> Option<CacheStats> {
        None
    }
    /// The recorded heatmap values as `(pixel index, value)`, in shading order.
    fn take_heat(&mut self) -> Vec<(u32, f32)> {
        Vec::new()
    }
}

/// Per-tile state that is only a [`Counters`]: the lookups count into it directly.
pub trait CountsOnly: Counters + Default + Send {
    /// Adds `other`'s counts into `self`.
    fn merge_counts(&mut self, other: Self);
    /// The counts.
    fn counts(&self) -> FetchCounters;
}

impl CountsOnly for NoCounters {
    fn merge_counts(&mut self, _other: Self) {}
    fn counts(&self) -> FetchCounters {
        FetchCounters::default()
    }
}

impl CountsOnly for FetchCounters {
    fn merge_counts(&mut self, other: Self) {
        self.merge(&other);
    }
    fn counts(&self) -> FetchCounters {
        *self
    }
}

impl<C: CountsOnly> Local for C {
    #[inline]
    fn shade<K: QuadKernel>(&mut self, ctx: &ShaderCtx<'_>, quad: &Quad<2>) -> [Vec4; 4] {
        sample::<K, _>(ctx, quad, self)
    }
    #[inline]
    fn shade_pair<K: QuadKernel>(
        &mut self,
        ctx: &ShaderCtx<'_>,
        quads: [&Quad<2>; 2],
    ) -> [[Vec4; 4]; 2] {
        sample_pair::<K, _>(ctx, quads, self)
    }
    fn merge_from(&mut self, other: Self) {
        self.merge_counts(other);
    }
    fn fetch_counters(&self) -> FetchCounters {
        self.counts()
    }
}

/// Fetch counters feeding the cache model: every texel read from memory is one cache
/// access at its address under the frame's layout (border texels are not).
struct CacheSink<'a> {
    fetch: &'a mut FetchCounters,
    cache: &'a mut TexelCache,
    memory: &'a TexelMemory,
}

impl Counters for CacheSink<'_> {
    #[inline]
    fn lookups(&mut self, n: u64) {
        self.fetch.lookups(n);
    }
    #[inline]
    fn probes(&mut self, n: u64) {
        self.fetch.probes(n);
    }
    #[inline]
    fn taps(&mut self, n: u64) {
        self.fetch.taps(n);
    }
    #[inline]
    fn texel(&mut self, level: u32, x: u32, y: u32) {
        self.fetch.texel(level, x, y);
        self.cache.access(self.memory.address(level, x, y));
    }
    #[inline]
    fn border(&mut self, n: u64) {
        self.fetch.border(n);
    }
}

/// Counters plus the texel-cache model (one cold cache per tile).
#[derive(Debug, Default)]
pub struct CacheLocal {
    fetch: FetchCounters,
    cache: Option<TexelCache>,
    /// Statistics of merged tiles (a tile's own are in its cache).
    merged: CacheStats,
}

impl CacheLocal {
    fn stats(&self) -> CacheStats {
        let mut s = self.merged;
        if let Some(c) = &self.cache {
            s.merge(c.stats());
        }
        s
    }
}

impl Local for CacheLocal {
    #[inline]
    fn shade<K: QuadKernel>(&mut self, ctx: &ShaderCtx<'_>, quad: &Quad<2>) -> [Vec4; 4] {
        let cache = self.cache.get_or_insert_with(|| TexelCache::new(ctx.cache));
        let mut sink = CacheSink {
            fetch: &mut self.fetch,
            cache,
            memory: ctx.memory,
        };
        sample::<K, _>(ctx, quad, &mut sink)
    }
    fn merge_from(&mut self, other: Self) {
        self.fetch.merge(&other.fetch);
        self.merged.merge(&other.stats());
    }
    fn fetch_counters(&self) -> FetchCounters {
        self.fetch
    }
    fn cache_stats(&self) -> Option<CacheStats> {
        Some(self.stats())
    }
}

/// Per-pixel heatmap values, with the counters and the cache model (every lane sampled
/// on its own, so fetches and misses are the pixel's own; results are unchanged).
#[derive(Debug, Default)]
pub struct HeatLocal {
    inner: CacheLocal,
    values: Vec<(u32, f32)>,
}

impl Local for HeatLocal {
    fn shade<K: QuadKernel>(&mut self, ctx: &ShaderCtx<'_>, quad: &Quad<2>) -> [Vec4; 4] {
        let q = coords(quad);
        let info = quad_footprint(ctx.bound.texture(), ctx.bound.sampler(), &q);
        let mut out = [Vec4::ZERO; 4];
        for (lane, o) in out.iter_mut().enumerate() {
            let bit = 1u8 << lane;
            if quad.mask & bit == 0 {
                continue;
            }
            let (f0, m0) = (
                self.inner.fetch.texel_fetches,
                self.inner.cache.as_ref().map_or(0, |c| c.stats().misses),
            );
            let mut single = *quad;
            single.mask = bit;
            *o = self.inner.shade::<K>(ctx, &single)[lane];
            let value = match ctx.heat {
                Some(HeatKind::Lod) | None => info.lambda,
                Some(HeatKind::Aniso) => info.eccentricity.min(1e6),
                Some(HeatKind::Fetches) => (self.inner.fetch.texel_fetches - f0) as f32,
                Some(HeatKind::Misses) => {
                    (self.inner.cache.as_ref().map_or(0, |c| c.stats().misses) - m0) as f32
                }
            };
            let (x, y) = (quad.x + (lane as u32 & 1), quad.y + (lane as u32 >> 1));
            self.values.push((y * ctx.width + x, value));
        }
        out
    }
    fn merge_from(&mut self, mut other: Self) {
        self.inner.merge_from(core::mem::take(&mut other.inner));
        self.values.append(&mut other.values);
    }
    fn fetch_counters(&self) -> FetchCounters {
        self.inner.fetch
    }
    fn cache_stats(&self) -> Option<CacheStats> {
        self.inner.cache_stats()
    }
    fn take_heat(&mut self) -> Vec<(u32, f32)> {
        core::mem::take(&mut self.values)
    }
}
